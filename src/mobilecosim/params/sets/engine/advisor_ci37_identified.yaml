kind: engine
name: advisor_ci37_identified
description: 'engine of the measured map advisor_fc_ci37 (NREL ADVISOR FC_CI37): built from data sheet ''advisor_ci37'' alone
  (size rules of engine.scaling, class defaults engine_defaults/na_di_diesel) and calibrated to it by `mobilecosim engine
  calibrate --machine examples/advisor_maps/ci37_uncalibrated.yaml --out SET.yaml`; nothing fitted to the map''s part load
  Identified from the measured map ''advisor_fc_ci37'' by `mobilecosim engine identify`: smoke_loss_scale_1, cf_b_1, cf_c_Pa_s_m,
  watson_duration_phi_exp_1, watson_duration_speed_exp_1, woschni_scale_1 (values and 95 % intervals in their sources; the
  rest from the data sheet by the usual calibration).'
parameters:
  n_cylinders_1:
    value: 4
    source: data sheet advisor_ci37
  bore_m:
    value: 0.0765
    source: 'data sheet advisor_ci37: 76.5 mm'
  stroke_m:
    value: 0.08
    source: 'data sheet advisor_ci37: 80 mm'
  conrod_m:
    value: 0.14
    source: 'size rule: l/a = 3.5 x crank radius (correlations.md: 3.3-3.6)'
  compression_ratio_1:
    value: 18.5
    source: data sheet advisor_ci37
  p_ambient_Pa:
    value: 101325.0
    source: ISO standard atmosphere (assumed)
  T_ambient_K:
    value: 298.15
    source: assumed typical (ISO 3046 reference 298 K)
  intake_manifold_volume_m3:
    value: 0.0008824985091346017
    source: 'size rule: 0.6 x displacement incl. air-filter box (assumed typical)'
  exhaust_manifold_volume_m3:
    value: 0.0006618738818509513
    source: 'size rule: 0.45 x displacement (assumed typical)'
  air_filter_area_m2:
    value: 0.0009489209633371705
    source: 'size rule: 2 kPa intake depression at the rated air flow (vol. eff. 0.9), assumed typical'
  exhaust_restriction_area_m2:
    value: 0.0008079677954635029
    source: 'size rule: 8 kPa back pressure at the rated exhaust flow (850 K), assumed typical'
  flow_laminar_dp_Pa:
    value: 1000.0
    source: 'numerical regularisation (correlations.md: laminar transition near dp -> 0); keeps the explicit 1 deg CA step
      stable at low speed'
  intake_valve_diameter_m:
    value: 0.03366
    source: 'size rule: 0.44 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_diameter_m:
    value: 0.02907
    source: 'size rule: 0.38 x bore, Heywood 1988 sec. 6.3 (2-valve DI head)'
  intake_valve_max_lift_m:
    value: 0.008415
    source: 'size rule: L/D = 0.25, Heywood 1988 sec. 6.3 (2-valve DI head)'
  exhaust_valve_max_lift_m:
    value: 0.0072675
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
    value: 1.532587603907654
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci37' (BSFC RMS 8.39 ->
      1.68 %); 95 % interval 1.099..1.967 (Jacobian), 0.5524..1.477 (bootstrap over the map points)
  motored_polytropic_exponent_1:
    value: 1.33
    source: 'correlations.md: 1.32-1.35'
  piston_area_factor_1:
    value: 1.5
    source: 'assumed typical: bowl-in-piston DI crown, bowl and crown together about 1.5 x bore area (Heywood 1988 sec. 12.4)'
  exhaust_manifold_ua_W_K:
    value: 5.819973409541457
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
    value: 135.508
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'advisor_ci37' (paper sec. 2.1.1
      procedure, see engine.calibration)
  watson_duration_phi_exp_1:
    value: 0.077639710997358
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci37' (BSFC RMS 8.39 ->
      1.68 %); 95 % interval 0..1.597 (Jacobian), 0..1.321 (bootstrap over the map points)
  watson_duration_speed_exp_1:
    value: 1.1286216999528698e-05
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci37' (BSFC RMS 8.39 ->
      1.68 %); 95 % interval 0..0.7365 (Jacobian), 0..0 (bootstrap over the map points)
  watson_duration_ref_speed_rpm:
    value: 5000.0
    source: reference speed of the combustion duration = the calibration point, rated speed (data sheet advisor_ci37)
  injection_delay_ms:
    value: 0.4
    source: 'assumed typical for a mechanical pump-line-nozzle system (as the paper''s engine set): pressure-wave transit
      of a high-pressure pipe of about 0.45 m at about 1.4 km/s (0.32 ms) plus about 0.1 ms to the nozzle opening pressure;
      the data-sheet timing is the static (port-closing) timing of the pump'
  smoke_loss_scale_1:
    value: 0.45536657619405774
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci37' (BSFC RMS 8.39 ->
      1.68 %); 95 % interval 0.1792..0.7315 (Jacobian), 0.3126..0.8796 (bootstrap over the map points)
  cf_a_Pa:
    value: 40278.6
    source: calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet 'advisor_ci37' (paper sec. 2.1.1
      procedure, see engine.calibration)
  cf_b_1:
    value: 0.005293809784133237
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci37' (BSFC RMS 8.39 ->
      1.68 %); 95 % interval 0..0.01764 (Jacobian), 0..0.01922 (bootstrap over the map points)
  cf_c_Pa_s_m:
    value: 4539.239423057918
    source: identified by `mobilecosim engine identify` on 2026-12-22 from measured map 'advisor_fc_ci37' (BSFC RMS 8.39 ->
      1.68 %); 95 % interval 1306..7773 (Jacobian), 4221..1.327e+04 (bootstrap over the map points)
  cf_d_Pa_s2_m2:
    value: 90.0
    source: "Chen & Flynn 1965 (correlations.md: 9e-4 bar s^2/m^2) (held at this value by `engine identify`: correlation -0.993\
      \ with cf_c_Pa_s_m beyond \xB10.95 (the less sensitive of the two))"
  speed_min_rpm:
    value: 1300.0
    source: data sheet advisor_ci37 full-load range minus 200 r/min (assumed margin)
  speed_max_rpm:
    value: 5200.0
    source: data sheet advisor_ci37 full-load range plus 200 r/min (assumed margin)
  soi_min_deg_btdc:
    value: -10.0
    source: 'assumed: latest injection considered (10 deg ATDC)'
  soi_max_deg_btdc:
    value: 30.0
    source: 'assumed: earliest injection considered; earlier than 30 deg BTDC the Hardenberg-Hase delay at the SOI state exceeds
      the combustion window at low speed'
  table_speed_rpm:
    value:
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
    - 3600.0
    - 3700.0
    - 3800.0
    - 3900.0
    - 4000.0
    - 4100.0
    - 4200.0
    - 4300.0
    - 4400.0
    - 4500.0
    - 4600.0
    - 4700.0
    - 4800.0
    - 4900.0
    - 5000.0
    source: data sheet 'advisor_ci37' full-load range and data points
  full_load_fuel_mg_per_cycle:
    value:
    - 15.78736
    - 16.11699
    - 16.44184
    - 16.75135
    - 17.04625
    - 17.32072
    - 17.6088
    - 17.91502
    - 18.20593
    - 18.4422
    - 18.57121
    - 18.63475
    - 18.70394
    - 18.77165
    - 18.83953
    - 18.90719
    - 18.96798
    - 19.02588
    - 19.08498
    - 19.14612
    - 19.21398
    - 19.27366
    - 19.31373
    - 19.32297
    - 19.32101
    - 19.31516
    - 19.25108
    - 19.10093
    - 18.90922
    - 18.71732
    - 18.56271
    - 18.44766
    - 18.33867
    - 18.24049
    - 18.14936
    - 18.06875
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''advisor_ci37'' (paper sec. 2.1.1
      procedure, see engine.calibration): fuel for which the model gives target_torque_Nm at MBT; at the rated speed = data-sheet
      BSFC x rated power'
  mbt_soi_deg_btdc:
    value:
    - 3.182
    - 3.839
    - 4.688
    - 5.317
    - 6.03
    - 6.681
    - 7.35
    - 7.969
    - 8.519
    - 9.235
    - 9.815
    - 10.238
    - 10.966
    - 11.41
    - 11.959
    - 12.493
    - 13.005
    - 13.543
    - 14.062
    - 14.598
    - 15.085
    - 15.579
    - 16.074
    - 16.561
    - 17.07
    - 17.475
    - 17.907
    - 18.363
    - 18.82
    - 19.264
    - 19.747
    - 20.222
    - 20.707
    - 21.205
    - 21.678
    - 22.0
    source: 'calibrated by `mobilecosim engine calibrate` on 2026-12-22 against data sheet ''advisor_ci37'' (paper sec. 2.1.1
      procedure, see engine.calibration): minimum advance for maximum torque (MBT); the data-sheet timing at the rated speed
      by the Watson tuning'
  target_torque_Nm:
    value:
    - 70.77
    - 72.6526
    - 74.4282
    - 76.0816
    - 77.5973
    - 78.96
    - 80.293
    - 81.6321
    - 82.8307
    - 83.7421
    - 84.22
    - 84.4172
    - 84.5805
    - 84.7042
    - 84.7826
    - 84.81
    - 84.7788
    - 84.6927
    - 84.5633
    - 84.4019
    - 84.22
    - 83.9638
    - 83.5842
    - 83.0997
    - 82.5288
    - 81.89
    - 81.0423
    - 79.9126
    - 78.6219
    - 77.2907
    - 76.04
    - 74.8697
    - 73.6993
    - 72.5287
    - 71.3581
    - 70.1873
    source: 'data sheet: 70.77 N m at 1500 r/min, 78.96 N m at 2000 r/min, 84.22 N m at 2500 r/min, 84.81 N m at 3000 r/min,
      84.22 N m at 3500 r/min, 81.89 N m at 4000 r/min, 76.04 N m at 4500 r/min, 70.19 N m at 5000 r/min; between and beyond
      them shape-preserving PCHIP through the points, linear beyond them (values at other speeds assumed)'
