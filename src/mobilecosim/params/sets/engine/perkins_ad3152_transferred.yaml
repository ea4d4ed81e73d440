kind: engine
name: perkins_ad3152_transferred
description: 'engine from data sheet ''perkins_ad3152'' (size rules of engine.scaling); with the smoke-limit loss, Chen-Flynn
  B and the two burn-duration exponents transferred from the two measured NA DI maps (studies/transfer_identified.py) and
  re-calibrated to its data sheet; not the shipped default (docs/theory/engine.md, ''Carried into the shipped engines: measured,
  not adopted'')'
parameters:
  n_cylinders_1:
    value: 3
    source: data sheet perkins_ad3152
  bore_m:
    value: 0.09144
    source: 'data sheet perkins_ad3152: 91.44 mm'
  stroke_m:
    value: 0.127
    source: 'data sheet perkins_ad3152: 127 mm'
  conrod_m:
    value: 0.22225
    source: 'size rule: l/a = 3.5 x crank radius (correlations.md: 3.3-3.6)'
  compression_ratio_1:
    value: 17.4
    source: data sheet perkins_ad3152
  p_ambient_Pa:
    value: 101325.0
    source: ISO standard atmosphere (assumed)
  T_ambient_K:
    value: 298.15
    source: assumed typical (ISO 3046 reference 298 K)
  intake_manifold_volume_m3:
    value: 0.0015011999531930758
    source: 'size rule: 0.6 x displacement incl. air-filter box (assumed typical)'
  exhaust_manifold_volume_m3:
    value: 0.001125899964894807
    source: 'size rule: 0.45 x displacement (assumed typical)'
  air_filter_area_m2:
    value: 0.0006456759262483541
    source: 'size rule: 2 kPa intake depression at the rated air flow (vol. eff. 0.9), assumed typical'
  exhaust_restriction_area_m2:
    value: 0.0005497669193439168
    source: 'size rule: 8 kPa back pressure at the rated exhaust flow (850 K), assumed typical'
  flow_laminar_dp_Pa:
    value: 1000.0
    source: 'numerical regularisation (correlations.md: laminar transition near dp -> 0); keeps the explicit 1 deg CA step
      stable at low speed'
  intake_valve_diameter_m:
    value: 0.040233599999999994
    source: 'size rule: 0.44 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_diameter_m:
    value: 0.0347472
    source: 'size rule: 0.38 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  intake_valve_max_lift_m:
    value: 0.010058399999999999
    source: 'size rule: L/D = 0.25, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_max_lift_m:
    value: 0.0086868
    source: 'size rule: L/D = 0.25, Heywood 1988 sec. 6.3 (2-valve DI head)'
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
    source: 'assumed typical for a small high-speed NA DI Diesel with a swirl intake port, as the paper''s engine set: mean
      of two production DI heads measured on a steady-flow rig, 1.4 (Liu et al., Int. J. Hydrogen Energy 57 (2024) 904) and
      2.0 (Heaton et al., Appl. Energy Combust. Sci. 24 (2025) 100382)'
  woschni_scale_1:
    value: 1.0
    source: Woschni 1967 (no scaling)
  motored_polytropic_exponent_1:
    value: 1.33
    source: 'correlations.md: 1.32-1.35'
  piston_area_factor_1:
    value: 1.5
    source: 'assumed typical: bowl-in-piston DI crown, bowl and crown together about 1.5 x bore area (Heywood 1988 sec. 12.4)'
  exhaust_manifold_ua_W_K:
    value: 8.29349094811146
    source: 'size rule: h = 100 W/(m2 K) on 4.5 x V_d^(2/3) of outer area (assumed typical)'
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
    source: 'correlations.md: Diesel LHV 42.5-43 MJ/kg'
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
    value: 115.292
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'perkins_ad3152' (paper sec. 2.1.1
      procedure, see engine.calibration)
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
    value: 2000.0
    source: reference speed of the combustion duration = the calibration point, rated speed (data sheet perkins_ad3152)
  injection_delay_ms:
    value: 0.4
    source: 'assumed typical for a mechanical pump-line-nozzle system (as the paper''s engine set): pressure-wave transit
      of a high-pressure pipe of about 0.45 m at about 1.4 km/s (0.32 ms) plus about 0.1 ms to the nozzle opening pressure;
      the data-sheet timing is the static (port-closing) timing of the pump'
  smoke_loss_scale_1:
    value: 0.46170000834080505
    source: 'transferred from measured NA DI maps (NREL ADVISOR FC_CI37 and FC_CI119, digitised from Heywood 1988 Figs. 15-22
      and 15-21): mean of the values `mobilecosim engine identify` found on each map (advisor_fc_ci37 0.4554 (95 % 0.1792..0.7315);
      advisor_fc_ci119 0.468 (95 % 0..1)); uncertainty 0..1, the interval covering both 95 % intervals (docs/theory/engine.md;
      written by studies/transfer_identified.py)'
  cf_a_Pa:
    value: 11615.39
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'perkins_ad3152' (paper sec. 2.1.1
      procedure, see engine.calibration)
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
    source: data sheet perkins_ad3152 full-load range minus 200 r/min (assumed margin)
  speed_max_rpm:
    value: 2400.0
    source: data sheet perkins_ad3152 full-load range plus 200 r/min (assumed margin)
  soi_min_deg_btdc:
    value: -10.0
    source: 'assumed: latest injection considered (10 deg ATDC)'
  soi_max_deg_btdc:
    value: 30.0
    source: 'assumed: earliest injection considered; earlier than 30 deg BTDC the Hardenberg-Hase delay at the SOI state exceeds
      the combustion window at low speed'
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
    source: data sheet 'perkins_ad3152' full-load range and data points
  full_load_fuel_mg_per_cycle:
    value:
    - 43.79511
    - 43.74675
    - 43.77115
    - 43.87327
    - 44.03592
    - 44.24097
    - 44.49983
    - 44.81081
    - 45.17269
    - 45.60672
    - 46.14167
    - 46.78849
    - 47.65468
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''perkins_ad3152'' (paper sec.
      2.1.1 procedure, see engine.calibration): fuel for which the model gives target_torque_Nm at MBT; at the rated speed
      = data-sheet BSFC x rated power'
  mbt_soi_deg_btdc:
    value:
    - 2.349
    - 3.476
    - 4.654
    - 5.677
    - 6.704
    - 7.597
    - 8.545
    - 9.466
    - 10.316
    - 11.274
    - 12.0
    - 12.844
    - 13.695
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''perkins_ad3152'' (paper sec.
      2.1.1 procedure, see engine.calibration): minimum advance for maximum torque (MBT); the data-sheet timing at the rated
      speed by the Watson tuning'
  target_torque_Nm:
    value:
    - 164.4234
    - 164.7437
    - 164.9359
    - 165.0
    - 164.9359
    - 164.7437
    - 164.4234
    - 163.9749
    - 163.3983
    - 162.6935
    - 161.8606
    - 160.8995
    - 159.8103
    source: 'data sheet: 165 N m at 1300 r/min, 161.9 N m at 2000 r/min; between and beyond them parabola with its vertex
      at the maximum torque through the rated point (values at other speeds assumed)'
