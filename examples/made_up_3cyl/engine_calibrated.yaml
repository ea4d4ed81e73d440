kind: engine
name: made_up_3cyl_1p6
description: engine from data sheet 'made_up_3cyl_1p6' (size rules of engine.scaling)
parameters:
  n_cylinders_1:
    value: 3
    source: data sheet made_up_3cyl_1p6
  bore_m:
    value: 0.08600000000000001
    source: 'data sheet made_up_3cyl_1p6: 86 mm'
  stroke_m:
    value: 0.092
    source: 'data sheet made_up_3cyl_1p6: 92 mm'
  conrod_m:
    value: 0.161
    source: 'size rule: l/a = 3.5 x crank radius (correlations.md: 3.3-3.6)'
  compression_ratio_1:
    value: 19.0
    source: data sheet made_up_3cyl_1p6
  p_ambient_Pa:
    value: 101325.0
    source: ISO standard atmosphere (assumed)
  T_ambient_K:
    value: 298.15
    source: assumed typical (ISO 3046 reference 298 K)
  intake_manifold_volume_m3:
    value: 0.0009619380776103347
    source: 'size rule: 0.6 x displacement incl. air-filter box (assumed typical)'
  exhaust_manifold_volume_m3:
    value: 0.000721453558207751
    source: 'size rule: 0.45 x displacement (assumed typical)'
  air_filter_area_m2:
    value: 0.0006206037955838501
    source: 'size rule: 2 kPa intake depression at the rated air flow (vol. eff. 0.9), assumed typical'
  exhaust_restriction_area_m2:
    value: 0.0005284190148047118
    source: 'size rule: 8 kPa back pressure at the rated exhaust flow (850 K), assumed typical'
  flow_laminar_dp_Pa:
    value: 1000.0
    source: 'numerical regularisation (correlations.md: laminar transition near dp -> 0); keeps the explicit 1 deg CA step
      stable at low speed'
  intake_valve_diameter_m:
    value: 0.037840000000000006
    source: 'size rule: 0.44 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_diameter_m:
    value: 0.03268
    source: 'size rule: 0.38 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  intake_valve_max_lift_m:
    value: 0.009460000000000001
    source: 'size rule: L/D = 0.25, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_max_lift_m:
    value: 0.00817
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
    value: 6.164195788051117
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
    value: 149.3875
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'made_up_3cyl_1p6' (paper sec. 2.1.1
      procedure, see engine.calibration)
  watson_duration_phi_exp_1:
    value: 0.6
    source: 'Woschni & Anisits 1974 (SAE 740086; Merker et al., Simulating Combustion, 2006): combustion duration proportional
      to (phi/phi_ref)^0.6'
  watson_duration_speed_exp_1:
    value: 0.5
    source: 'Woschni & Anisits 1974 (SAE 740086): combustion duration in crank degrees proportional to (n/n_ref)^0.5'
  watson_duration_ref_speed_rpm:
    value: 3000.0
    source: reference speed of the combustion duration = the calibration point, rated speed (data sheet made_up_3cyl_1p6)
  injection_delay_ms:
    value: 0.4
    source: 'assumed typical for a mechanical pump-line-nozzle system (as the paper''s engine set): pressure-wave transit
      of a high-pressure pipe of about 0.45 m at about 1.4 km/s (0.32 ms) plus about 0.1 ms to the nozzle opening pressure;
      the data-sheet timing is the static (port-closing) timing of the pump'
  smoke_loss_scale_1:
    value: 0.0
    source: '0 (complete combustion of every injected gram; assumed): no published law of the combustion efficiency of four-stroke
      NA DI Diesels against lambda was found (docs/theory/engine.md, ''Combustion efficiency near the smoke limit''); 0.216
      puts Blair''s (1996, SAE R-161) CI shape at Heywood''s (1988, sect. 3.5.5) typical Diesel 98 % at lambda 1.4, the upper
      end of the sensitivity range'
  cf_a_Pa:
    value: 76221.35
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'made_up_3cyl_1p6' (paper sec. 2.1.1
      procedure, see engine.calibration)
  cf_b_1:
    value: 0.005
    source: Chen & Flynn 1965 (correlations.md)
  cf_c_Pa_s_m:
    value: 9000.0
    source: 'Chen & Flynn 1965 (correlations.md: 0.09 bar s/m)'
  cf_d_Pa_s2_m2:
    value: 90.0
    source: 'Chen & Flynn 1965 (correlations.md: 9e-4 bar s^2/m^2)'
  speed_min_rpm:
    value: 800.0
    source: data sheet made_up_3cyl_1p6 full-load range minus 200 r/min (assumed margin)
  speed_max_rpm:
    value: 3400.0
    source: data sheet made_up_3cyl_1p6 full-load range plus 200 r/min (assumed margin)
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
    - 2300.0
    - 2400.0
    - 2500.0
    - 2600.0
    - 2700.0
    - 2800.0
    - 2900.0
    - 3000.0
    - 3100.0
    - 3200.0
    source: data sheet 'made_up_3cyl_1p6' full-load range and data points
  full_load_fuel_mg_per_cycle:
    value:
    - 22.06439
    - 22.82381
    - 23.52404
    - 24.1599
    - 24.72981
    - 25.23236
    - 25.66263
    - 26.02147
    - 26.30487
    - 26.50496
    - 26.636
    - 26.69068
    - 26.65588
    - 26.54362
    - 26.34996
    - 26.0702
    - 25.70883
    - 25.26289
    - 24.73474
    - 24.12083
    - 23.42222
    - 22.64197
    - 21.77975
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''made_up_3cyl_1p6'' (paper sec.
      2.1.1 procedure, see engine.calibration): fuel for which the model gives target_torque_Nm at MBT; at the rated speed
      = data-sheet BSFC x rated power'
  mbt_soi_deg_btdc:
    value:
    - -5.015
    - -3.63
    - -2.358
    - -1.142
    - 0.315
    - 1.39
    - 2.424
    - 3.63
    - 4.572
    - 5.559
    - 6.56
    - 7.518
    - 8.275
    - 9.173
    - 9.998
    - 10.834
    - 11.57
    - 12.112
    - 12.718
    - 13.43
    - 14.0
    - 14.436
    - 14.896
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''made_up_3cyl_1p6'' (paper sec.
      2.1.1 procedure, see engine.calibration): minimum advance for maximum torque (MBT); the data-sheet timing at the rated
      speed by the Watson tuning'
  target_torque_Nm:
    value:
    - 78.9409
    - 82.5621
    - 85.8021
    - 88.661
    - 91.1387
    - 93.2352
    - 94.9505
    - 96.2847
    - 97.2376
    - 97.8094
    - 98.0
    - 97.8094
    - 97.2376
    - 96.2847
    - 94.9505
    - 93.2352
    - 91.1387
    - 88.661
    - 85.8021
    - 82.5621
    - 78.9409
    - 74.9384
    - 70.5548
    source: 'data sheet: 98 N m at 2000 r/min, 78.94 N m at 3000 r/min; between and beyond them parabola with its vertex at
      the maximum torque through the rated point (values at other speeds assumed)'
