kind: sensitivity
name: default_ranges
description: >
  The uncertain assumptions of the steady study's headline with the range each is varied over
  and where the range comes from. Ranges marked "assumed" have no published scatter behind them: they say how far
  the value could plausibly be off, and the study shows what that does to the answer. Engine sub-model parameters
  are followed by re-calibration to the data sheet (recalibrate: true); see docs/theory/steady_study.md.
split_reference:
  p_delivery_bar: 150.0
  speed_rpm: 1700.0
  displacement_frac: 0.5
  source: "middle of the steady study's working range (p_LS 5-250 bar, 1200-2200 r/min) at half stroke; there the shipped McCandlish-Dorey set puts 35 % of the coefficient loss power in the speed-neutral terms"
parameters:
  friction_B:
    label: Chen-Flynn B (peak pressure)
    component: engine
    key: cf_b_1
    low: 0.0025
    high: 0.0075
    recalibrate: true
    source: "assumed +-50 %: Chen & Flynn (1965) 0.005 is a starting value to be calibrated (correlations.md); no published scatter"
  friction_C:
    label: Chen-Flynn C (mean piston speed)
    component: engine
    key: cf_c_Pa_s_m
    low: 270.0
    high: 10600.0
    recalibrate: true
    source: "low end: the speed rise of the computed motored pumping (0.32 bar from 1200 to 2200 r/min, docs/theory/engine.md) taken out of C, i.e. no pumping double count (the model's friction+pumping slope 48 kPa per 1000 r/min); high end: the slope at +30 % of Millington & Hartles (1968) motored DI Diesel correlation (86 kPa per 1000 r/min, the band of tests/validation/test_engine_willans.py); shipped 9000 Pa s/m (Chen & Flynn 1965) gives 80"
  friction_D:
    label: Chen-Flynn D (piston speed squared)
    component: engine
    key: cf_d_Pa_s2_m2
    low: 45.0
    high: 135.0
    recalibrate: true
    source: "assumed +-50 %: Chen & Flynn (1965) 9e-4 bar s2/m2 is a starting value to be calibrated (correlations.md); no published scatter"
  woschni_scale:
    label: Woschni scale
    component: engine
    key: woschni_scale_1
    low: 0.8
    high: 1.2
    recalibrate: true
    source: "assumed +-20 %: no heat-release or wall-heat measurement of this engine; the multiplier of Woschni's correlation is the usual calibration knob of single-zone models"
  swirl_ratio:
    label: swirl ratio
    component: engine
    key: swirl_ratio_1
    low: 1.4
    high: 2.0
    recalibrate: true
    source: "production DI heads measured on a steady-flow rig: 1.4 (Hyundai D4EA, 83 mm bore; Liu et al., Int. J. Hydrogen Energy 57 (2024) 904) and 2.0 (107 mm bore; Heaton et al., Appl. Energy Combust. Sci. 24 (2025) 100382), as in the engine set's source"
  duration_reference:
    label: Watson reference duration (x calibrated)
    component: engine
    key: watson_duration_scale_1
    factor: [0.9, 1.1]
    recalibrate: true
    source: "assumed +-10 % on the duration the calibration fits to the data-sheet timing (13 deg BTDC, a rounded figure; the injection delay's range alone moves the fitted duration by -17/+9 %, docs/theory/engine.md); friction and the full-load tables are re-fitted to the changed burn"
  duration_phi_exponent:
    label: duration phi exponent
    component: engine
    key: watson_duration_phi_exp_1
    low: 0.0
    high: 1.2
    recalibrate: true
    source: "0: Watson's fixed duration (Watson et al. 1980); 1.2: twice Woschni & Anisits (1974) 0.6, the case of docs/theory/engine.md"
  duration_speed_exponent:
    label: duration speed exponent
    component: engine
    key: watson_duration_speed_exp_1
    low: 0.0
    high: 1.0
    recalibrate: true
    source: "the physical limits: 0 = duration fixed in crank angle, 1 = fixed in time; Woschni & Anisits (1974) 0.5"
  injection_delay:
    label: injection delay
    component: engine
    key: injection_delay_ms
    low: 0.3
    high: 0.6
    recalibrate: true
    source: "range of the engine set's source: pump-line-nozzle pressure-wave transit plus nozzle opening, 0.3-0.6 ms (assumed typical)"
  smoke_limit_loss:
    label: smoke-limit combustion loss (scale)
    component: engine
    key: smoke_loss_scale_1
    low: 0.0
    high: 0.216
    recalibrate: true
    source: "scale s on Blair's (1996, SAE R-161) CI combustion-efficiency loss, eta_c = 1 - s (1 - eta_lambda); 0: complete combustion (the shipped model; no published lambda law for four-stroke NA DI Diesels); 0.216: the whole of Heywood's (1988, sect. 3.5.5) typical 2 % Diesel combustion loss placed at lambda 1.4 and none above lambda 2, the largest smoke-limit loss consistent with that figure (docs/theory/engine.md)"
  ambient_temperature:
    label: ambient temperature
    component: engine
    key: T_ambient_degC
    low: 0.0
    high: 45.0
    recalibrate: false
    source: "operating condition, not a sub-model: 0-45 degC around the ISO 3046 reference 25 degC (assumed working range of a mobile machine); the engine keeps its calibration, which holds at the data sheet's reference conditions"
  pump_leakage:
    label: pump leakage C_s
    component: pump
    key: leak_laminar_Cs_1
    low: 9.0e-10
    high: 4.0e-9
    recalibrate: false
    source: "assumed x0.5 to the previous set's 4e-9 (raised until the peak efficiency was 0.908, docs/theory/pump.md): McCandlish & Dorey's 1.8e-9 is for another pump"
  pump_compressibility:
    label: pump dead volume V_r
    component: pump
    key: compress_Vr_1
    low: 0.27
    high: 1.08
    recalibrate: false
    source: "assumed x0.5-x2 on McCandlish & Dorey's 0.54 (dead volume of another pump's design)"
  pump_viscous:
    label: pump viscous torque C_v
    component: pump
    key: torque_viscous_Cv_1
    low: 3.0e+4
    high: 1.2e+5
    recalibrate: false
    source: "assumed x0.5-x2 on McCandlish & Dorey's 6e4 (the previous set had 1e5)"
  pump_coulomb:
    label: pump Coulomb torque C_f
    component: pump
    key: torque_coulomb_Cf_1
    low: 0.0035
    high: 0.015
    recalibrate: false
    source: "assumed x0.5 to the previous set's 0.015 on McCandlish & Dorey's 0.007"
  pump_hydrodynamic:
    label: pump hydrodynamic torque C_h
    component: pump
    key: torque_hydrodynamic_Ch_1
    low: 0.0
    high: 3.0
    recalibrate: false
    source: "assumed: 0 (McCandlish & Dorey's set has no such term) to 3, which gives 1.0 N m at 2200 r/min, a quarter of the viscous torque there (Schloesser's churning term)"
  pump_constant_torque:
    label: pump constant torque T_c
    component: pump
    key: torque_constant_Nm
    low: 0.0
    high: 5.0
    recalibrate: false
    source: "assumed: 0 (not in McCandlish & Dorey's set) to 5 N m, the previous set's seal and bearing drag"
  pump_loss_split:
    label: pump loss share speed-neutral
    component: pump
    key: loss_speed_neutral_share_1
    low: 0.15
    high: 0.60
    recalibrate: false
    source: "share of the coefficient loss power at split_reference in the speed-neutral terms (C_s, C_f, T_c), total held: shipped set 0.354; 0.60 is the share of the previous set (loss coefficients raised to a target efficiency); 0.15 assumed, as far below"
  ls_margin:
    label: LS margin
    component: study
    key: margin_bar
    low: 12.0
    high: 25.0
    recalibrate: false
    source: "assumed range of LS-pump margin settings around the paper's 15 bar (Casoli et al. 2014); the flow-compensator setting of the circuit"
