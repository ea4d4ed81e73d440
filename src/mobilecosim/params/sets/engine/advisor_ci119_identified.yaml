kind: engine
name: advisor_ci119_identified
description: 'engine of the measured map advisor_fc_ci119 (NREL ADVISOR FC_CI119): built from data sheet ''advisor_ci119''
  alone (size rules of engine.scaling, class defaults engine_defaults/na_di_diesel) and calibrated to it by `mobilecosim engine
  calibrate --machine examples/advisor_maps/ci119_uncalibrated.yaml --out SET.yaml`; nothing fitted to the map''s part load
  Identified from the measured map ''advisor_fc_ci119'' by `mobilecosim engine identify`: smoke_loss_scale_1, cf_b_1, cf_c_Pa_s_m,
  watson_duration_phi_exp_1, watson_duration_speed_exp_1, woschni_scale_1 (values and 95 % intervals in their sources; the
  rest from the data sheet by the usual calibration).'
parameters:
  n_cylinders_1:
    value: 8
    source: data sheet advisor_ci119
  bore_m:
    value: 0.10200000000000001
    source: 'data sheet advisor_ci119: 102 mm'
  stroke_m:
    value: 0.1
    source: 'data sheet advisor_ci119: 100 mm'
  conrod_m:
    value: 0.17500000000000002
    source: 'size rule: l/a = 3.5 x crank radius (correlations.md: 3.3-3.6)'
  compression_ratio_1:
    value: 18.0
    source: data sheet advisor_ci119
  p_ambient_Pa:
    value: 101325.0
    source: ISO standard atmosphere (assumed)
  T_ambient_K:
    value: 298.15
    source: assumed typical (ISO 3046 reference 298 K)
  intake_manifold_volume_m3:
    value: 0.003922215596153786
    source: 'size rule: 0.6 x displacement incl. air-filter box (assumed typical)'
  exhaust_manifold_volume_m3:
    value: 0.0029416616971153398
    source: 'size rule: 0.45 x displacement (assumed typical)'
  air_filter_area_m2:
    value: 0.0026991529623812856
    source: 'size rule: 2 kPa intake depression at the rated air flow (vol. eff. 0.9), assumed typical'
  exhaust_restriction_area_m2:
    value: 0.002298219507096187
    source: 'size rule: 8 kPa back pressure at the rated exhaust flow (850 K), assumed typical'
  flow_laminar_dp_Pa:
    value: 1000.0
    source: 'numerical regularisation (correlations.md: laminar transition near dp -> 0); keeps the explicit 1 deg CA step
      stable at low speed'
  intake_valve_diameter_m:
    value: 0.04488
    source: 'size rule: 0.44 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_diameter_m:
    value: 0.03876
    source: 'size rule: 0.38 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  intake_valve_max_lift_m:
    value: 0.01122
    source: 'size rule: L/D = 0.25, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_max_lift_m:
    value: 0.00969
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
    value: 1.5951607016583065
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci119' (BSFC RMS 7.27
      -> 2.09 %); 95 % interval 1.327..1.864 (Jacobian), 1.366..1.954 (bootstrap over the map points)
  motored_polytropic_exponent_1:
    value: 1.33
    source: 'correlations.md: 1.32-1.35'
  piston_area_factor_1:
    value: 1.5
    source: 'assumed typical: bowl-in-piston DI crown, bowl and crown together about 1.5 x bore area (Heywood 1988 sec. 12.4)'
  exhaust_manifold_ua_W_K:
    value: 15.73255728253208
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
    value: 149.3787
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'advisor_ci119' (paper sec. 2.1.1
      procedure, see engine.calibration)
  watson_duration_phi_exp_1:
    value: 0.018266727785613335
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci119' (BSFC RMS 7.27
      -> 2.09 %); 95 % interval 0..1.72 (Jacobian), 0..0 (bootstrap over the map points)
  watson_duration_speed_exp_1:
    value: 0.42150469101689625
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci119' (BSFC RMS 7.27
      -> 2.09 %); 95 % interval 0..1.136 (Jacobian), 0.4462..2 (bootstrap over the map points)
  watson_duration_ref_speed_rpm:
    value: 3200.0
    source: reference speed of the combustion duration = the calibration point, rated speed (data sheet advisor_ci119)
  injection_delay_ms:
    value: 0.4
    source: 'assumed typical for a mechanical pump-line-nozzle system (as the paper''s engine set): pressure-wave transit
      of a high-pressure pipe of about 0.45 m at about 1.4 km/s (0.32 ms) plus about 0.1 ms to the nozzle opening pressure;
      the data-sheet timing is the static (port-closing) timing of the pump'
  smoke_loss_scale_1:
    value: 0.4680334404875523
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci119' (BSFC RMS 7.27
      -> 2.09 %); 95 % interval 0..1 (Jacobian), 0.4055..1 (bootstrap over the map points)
  cf_a_Pa:
    value: 84.4
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'advisor_ci119' (paper sec. 2.1.1
      procedure, see engine.calibration)
  cf_b_1:
    value: 0.0050560164759533765
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci119' (BSFC RMS 7.27
      -> 2.09 %); 95 % interval 0..0.01138 (Jacobian), 0.003442..0.01664 (bootstrap over the map points)
  cf_c_Pa_s_m:
    value: 1863.7031439779148
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci119' (BSFC RMS 7.27
      -> 2.09 %); 95 % interval 0..6869 (Jacobian), 0..2477 (bootstrap over the map points)
  cf_d_Pa_s2_m2:
    value: 90.0
    source: "Chen & Flynn 1965 (correlations.md: 9e-4 bar s^2/m^2) (held at this value by `engine identify`: correlation -0.995\
      \ with cf_c_Pa_s_m beyond \xB10.95 (the less sensitive of the two))"
  speed_min_rpm:
    value: 800.0
    source: data sheet advisor_ci119 full-load range minus 200 r/min (assumed margin)
  speed_max_rpm:
    value: 3700.0
    source: data sheet advisor_ci119 full-load range plus 200 r/min (assumed margin)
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
    - 3300.0
    - 3400.0
    - 3500.0
    source: data sheet 'advisor_ci119' full-load range and data points
  full_load_fuel_mg_per_cycle:
    value:
    - 31.29601
    - 33.05604
    - 34.63235
    - 36.01846
    - 37.14699
    - 37.93064
    - 38.51053
    - 39.0838
    - 39.58494
    - 39.95606
    - 40.12409
    - 40.1331
    - 40.08507
    - 39.99812
    - 39.89264
    - 39.79997
    - 39.63446
    - 39.34483
    - 38.981
    - 38.58374
    - 38.20693
    - 37.81071
    - 37.34245
    - 36.80095
    - 36.19307
    - 35.51113
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''advisor_ci119'' (paper sec. 2.1.1
      procedure, see engine.calibration): fuel for which the model gives target_torque_Nm at MBT; at the rated speed = data-sheet
      BSFC x rated power'
  mbt_soi_deg_btdc:
    value:
    - -2.708
    - -1.959
    - -1.121
    - 0.496
    - 1.783
    - 2.855
    - 3.836
    - 4.99
    - 6.052
    - 6.992
    - 7.8
    - 8.855
    - 9.779
    - 10.705
    - 11.478
    - 12.383
    - 13.233
    - 13.999
    - 14.809
    - 15.656
    - 16.459
    - 17.282
    - 18.0
    - 18.779
    - 19.595
    - 20.397
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''advisor_ci119'' (paper sec. 2.1.1
      procedure, see engine.calibration): minimum advance for maximum torque (MBT); the data-sheet timing at the rated speed
      by the Watson tuning'
  target_torque_Nm:
    value:
    - 310.0
    - 328.4444
    - 345.3333
    - 360.0
    - 371.7778
    - 380.0
    - 386.0622
    - 391.52
    - 395.9467
    - 398.9156
    - 400.0
    - 399.552
    - 398.336
    - 396.544
    - 394.368
    - 392.0
    - 388.867
    - 384.521
    - 379.3414
    - 373.7079
    - 368.0
    - 361.9573
    - 355.1145
    - 347.5124
    - 339.1419
    - 330.0
    source: 'data sheet: 310 N m at 1000 r/min, 380 N m at 1500 r/min, 400 N m at 2000 r/min, 392 N m at 2500 r/min, 368 N
      m at 3000 r/min, 355.1 N m at 3200 r/min, 330 N m at 3500 r/min; between and beyond them shape-preserving PCHIP through
      the points, linear beyond them (values at other speeds assumed)'
