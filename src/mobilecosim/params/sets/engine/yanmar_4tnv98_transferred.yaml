kind: engine
name: yanmar_4tnv98_transferred
description: 'Yanmar 4-cylinder NA DI Diesel of paper Table 1 (4TNV98 family); with the smoke-limit loss, Chen-Flynn B and
  the two burn-duration exponents transferred from the two measured NA DI maps (studies/transfer_identified.py) and re-calibrated
  to its data sheet; not the shipped default (docs/theory/engine.md, ''Carried into the shipped engines: measured, not adopted'')'
parameters:
  n_cylinders_1:
    value: 4
    source: paper Table 1
  bore_m:
    value: 0.098
    source: paper Table 1
  stroke_m:
    value: 0.11
    source: paper Table 1
  conrod_m:
    value: 0.1925
    source: 'assumed typical: l/a = 3.5 (correlations.md: 3.3-3.6 for this class)'
  compression_ratio_1:
    value: 18.5
    source: paper Table 1
  p_ambient_Pa:
    value: 101325.0
    source: 'ISO standard atmosphere (assumed; paper: ambient constant)'
  T_ambient_K:
    value: 298.15
    source: 'assumed typical (ISO 3046 reference 298 K; paper: ambient constant)'
  intake_manifold_volume_m3:
    value: 0.002
    source: 'assumed typical: about 0.6 x displacement incl. air-filter box'
  exhaust_manifold_volume_m3:
    value: 0.0015
    source: 'assumed typical: about 0.45 x displacement'
  air_filter_area_m2:
    value: 0.001
    source: 'assumed typical: gives about 2 kPa intake depression at rated flow'
  exhaust_restriction_area_m2:
    value: 0.0008
    source: 'assumed typical: gives about 8 kPa exhaust back pressure at rated flow'
  flow_laminar_dp_Pa:
    value: 1000.0
    source: 'numerical regularisation (correlations.md: laminar transition near dp -> 0); chosen so that the explicit 1 deg
      CA step is stable down to speed_min_rpm'
  intake_valve_diameter_m:
    value: 0.043
    source: 'assumed typical: 0.44 x bore, 2-valve head'
  exhaust_valve_diameter_m:
    value: 0.037
    source: 'assumed typical: 0.38 x bore'
  intake_valve_max_lift_m:
    value: 0.0105
    source: 'assumed typical: L/D about 0.25'
  exhaust_valve_max_lift_m:
    value: 0.0095
    source: 'assumed typical: L/D about 0.25'
  ivo_deg_btdc:
    value: 15.0
    source: 'assumed typical (correlations.md: NA Diesel IVO 10-20 BTDC)'
  ivc_deg_abdc:
    value: 40.0
    source: 'assumed typical (correlations.md: IVC 30-45 ABDC)'
  evo_deg_bbdc:
    value: 50.0
    source: 'assumed typical (correlations.md: EVO 45-55 BBDC)'
  evc_deg_atdc:
    value: 15.0
    source: 'assumed typical (correlations.md: EVC 10-20 ATDC)'
  valve_cd_low_lift_1:
    value: 0.68
    source: 'correlations.md / Heywood 1988 fig. 6-19: Cd 0.6-0.7 at low L/D'
  valve_cd_ld025_1:
    value: 0.5
    source: 'correlations.md / Heywood 1988 fig. 6-19: Cd about 0.5 near L/D 0.25'
  woschni_c1_gas_exchange_1:
    value: 6.18
    source: Woschni 1967 (Heywood 1988 eq. 12.19)
  woschni_c1_compression_1:
    value: 2.28
    source: Woschni 1967 (Heywood 1988 eq. 12.19)
  woschni_c2_m_s_K:
    value: 0.00324
    source: Woschni 1967, open-chamber DI (Heywood 1988 eq. 12.19)
  woschni_swirl_coef_gas_exchange_1:
    value: 0.417
    source: 'Woschni 1967 (SAE 670931): C1 = 6.18 + 0.417 c_u/c_m during gas exchange, c_u = pi B n_D (paddle-wheel swirl
      speed)'
  woschni_swirl_coef_closed_1:
    value: 0.308
    source: 'Woschni 1967 (SAE 670931): C1 = 2.28 + 0.308 c_u/c_m during compression, combustion and expansion'
  swirl_ratio_1:
    value: 1.7
    source: 'assumed typical for a small high-speed NA DI Diesel with a swirl intake port: mean of two production DI heads
      measured on a steady-flow rig, 1.4 (Hyundai D4EA, 83 mm bore; Liu et al., Int. J. Hydrogen Energy 57 (2024) 904) and
      2.0 (107 mm bore, manufacturer figure; Heaton et al., Appl. Energy Combust. Sci. 24 (2025) 100382); gives c_u/c_m =
      pi B R_s/(2 S) = 2.38'
  woschni_scale_1:
    value: 1.0
    source: Woschni 1967 (no scaling)
  motored_polytropic_exponent_1:
    value: 1.33
    source: 'correlations.md: 1.32-1.35'
  piston_area_factor_1:
    value: 1.5
    source: 'assumed typical: bowl-in-piston DI crown, bowl and crown together about 1.5 x bore area (Heywood 1988 sec. 12.4:
      heat-transfer area of the piston bowl)'
  exhaust_manifold_ua_W_K:
    value: 10.0
    source: 'assumed typical: uninsulated cast-iron manifold and down pipe, gas-side h about 100 W/(m2 K) on about 0.1 m2,
      outside at ambient'
  T_wall_head_K:
    value: 500.0
    source: assumed typical (correlations.md)
  T_wall_piston_K:
    value: 550.0
    source: assumed typical (correlations.md)
  T_wall_liner_K:
    value: 420.0
    source: assumed typical (correlations.md)
  fuel_lhv_J_kg:
    value: 42500000.0
    source: 'correlations.md: Diesel LHV 42.5-43 MJ/kg (paper_targets derived efficiency uses 42.5)'
  fuel_hc_ratio_1:
    value: 1.8
    source: assumed typical Diesel H/C (CH1.8 gives AFR_st 14.5 as in correlations.md)
  cetane_number_1:
    value: 48.0
    source: 'assumed typical (correlations.md: CN 45-50)'
  watson_a_1:
    value: 0.926
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_b_1:
    value: 0.37
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_c_1:
    value: 0.26
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k1_coef_1:
    value: 1.25e-08
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k1_exp_1:
    value: 2.4
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k2_1:
    value: 5000.0
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k3_coef_1:
    value: 14.2
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k3_exp_1:
    value: 0.644
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k4_coef_1:
    value: 0.79
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_k4_exp_1:
    value: 0.25
    source: Watson, Pilley & Marzouk 1980 (Heywood 1988 eq. 14.43-14.44; correlations.md)
  watson_duration_deg:
    value: 127.0092
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 (paper sec. 2.1.1 procedure, see engine.calibration)
  watson_duration_phi_exp_1:
    value: 0.04795321939148567
    source: 'transferred from measured NA DI maps (NREL ADVISOR FC_CI37 and FC_CI119, digitised from Heywood 1988 Figs. 15-22
      and 15-21): mean of the values `mobilecosim engine identify` found on each map (advisor_fc_ci37 0.07764 (95 % 0..1.597);
      advisor_fc_ci119 0.01827 (95 % 0..1.72)); uncertainty 0..1.72, the interval covering both 95 % intervals (docs/theory/engine.md;
      written by studies/transfer_identified.py)'
  watson_duration_speed_exp_1:
    value: 0.2107579886169479
    source: 'transferred from measured NA DI maps (NREL ADVISOR FC_CI37 and FC_CI119, digitised from Heywood 1988 Figs. 15-22
      and 15-21): mean of the values `mobilecosim engine identify` found on each map (advisor_fc_ci37 1.129e-05 (95 % 0..0.7365);
      advisor_fc_ci119 0.4215 (95 % 0..1.136)); uncertainty 0..1.136, the interval covering both 95 % intervals (docs/theory/engine.md;
      written by studies/transfer_identified.py)'
  watson_duration_ref_speed_rpm:
    value: 2200.0
    source: reference speed of the combustion duration = the calibration point, rated speed (paper Table 1)
  injection_delay_ms:
    value: 0.4
    source: 'assumed typical for a mechanical pump-line-nozzle system: pressure-wave transit of the high-pressure pipe, length
      about 0.45 m at the speed of sound of Diesel fuel about 1.4 km/s (0.32 ms), plus about 0.1 ms for the pressure to reach
      the nozzle opening pressure; the data-sheet timing (13 deg BTDC) is taken as the static (port-closing) timing of the
      pump; range 0.3-0.6 ms for sensitivity'
  smoke_loss_scale_1:
    value: 0.46170000834080505
    source: 'transferred from measured NA DI maps (NREL ADVISOR FC_CI37 and FC_CI119, digitised from Heywood 1988 Figs. 15-22
      and 15-21): mean of the values `mobilecosim engine identify` found on each map (advisor_fc_ci37 0.4554 (95 % 0.1792..0.7315);
      advisor_fc_ci119 0.468 (95 % 0..1)); uncertainty 0..1, the interval covering both 95 % intervals (docs/theory/engine.md;
      written by studies/transfer_identified.py)'
  cf_a_Pa:
    value: 34045.94
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 (paper sec. 2.1.1 procedure, see engine.calibration)
  cf_b_1:
    value: 0.005174913130043307
    source: 'transferred from measured NA DI maps (NREL ADVISOR FC_CI37 and FC_CI119, digitised from Heywood 1988 Figs. 15-22
      and 15-21): mean of the values `mobilecosim engine identify` found on each map (advisor_fc_ci37 0.005294 (95 % 0..0.01764);
      advisor_fc_ci119 0.005056 (95 % 0..0.01138)); uncertainty 0..0.01764, the interval covering both 95 % intervals (docs/theory/engine.md;
      written by studies/transfer_identified.py)'
  cf_c_Pa_s_m:
    value: 9000.0
    source: 'Chen & Flynn 1965 (correlations.md: 0.09 bar s/m)'
  cf_d_Pa_s2_m2:
    value: 90.0
    source: 'Chen & Flynn 1965 (correlations.md: 9e-4 bar s^2/m^2)'
  speed_min_rpm:
    value: 800.0
    source: 'assumed: below the 1000 r/min full-load table, above low idle'
  speed_max_rpm:
    value: 2600.0
    source: 'assumed: above the 2400 r/min end of the full-load table (high idle region)'
  soi_min_deg_btdc:
    value: -10.0
    source: 'assumed: latest injection considered (10 deg ATDC)'
  soi_max_deg_btdc:
    value: 30.0
    source: 'assumed: earliest static (pump) injection timing considered; the fuel enters an injection delay later (at most
      30 deg BTDC in the cylinder), where the Hardenberg-Hase delay at the SOI state (below 15 bar) still leaves time to burn
      before exhaust opening'
  table_speed_rpm:
    value:
    - 1000.0
    - 1100.0
    - 1200.0
    - 1300.0
    - 1400.0
    - 1500.0
    - 1600.0
    - 1700.0
    - 1800.0
    - 1900.0
    - 2000.0
    - 2100.0
    - 2200.0
    - 2300.0
    - 2400.0
    source: the model's full-load sweep (1000..2400 r/min step 100)
  full_load_fuel_mg_per_cycle:
    value:
    - 46.57277
    - 47.14253
    - 47.5798
    - 47.85776
    - 47.93354
    - 47.81841
    - 47.49709
    - 46.97118
    - 46.27323
    - 45.41605
    - 44.4147
    - 43.30088
    - 42.09091
    - 40.77516
    - 39.38146
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 (paper sec. 2.1.1 procedure, see engine.calibration):
      fuel for which the model gives target_torque_Nm at MBT; at 2200 r/min = data-sheet 240 g/kWh x 46.3 kW (paper Table
      1)'
  mbt_soi_deg_btdc:
    value:
    - 2.155
    - 3.338
    - 4.367
    - 5.5
    - 6.359
    - 7.415
    - 8.369
    - 9.079
    - 10.006
    - 10.805
    - 11.632
    - 12.387
    - 13.0
    - 13.761
    - 14.466
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 (paper sec. 2.1.1 procedure, see engine.calibration):
      minimum advance for maximum torque (MBT); 13 deg at 2200 r/min by the Watson tuning'
  target_torque_Nm:
    value:
    - 221.2423
    - 224.1988
    - 226.3106
    - 227.5776
    - 228.0
    - 227.5776
    - 226.3106
    - 224.1988
    - 221.2423
    - 217.4411
    - 212.7952
    - 207.3046
    - 200.9693
    - 193.7893
    - 185.7645
    source: 'quadratic through paper Table 1: maximum 228 N m at 1400 r/min (vertex), 201.0 N m at 2200 r/min (46.3 kW); values
      at other speeds assumed typical'
