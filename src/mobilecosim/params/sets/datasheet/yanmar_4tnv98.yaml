kind: datasheet
name: yanmar_4tnv98
description: >
  Yanmar 4-cylinder NA DI Diesel of the paper's Table 1 (4TNV98 family gross rating). The calibration targets of
  the paper's engine, from Table 1 of Casoli et al., Energy Procedia (2014).
parameters:
  n_cylinders_1: {value: 4, source: "paper Table 1"}
  bore_mm: {value: 98.0, source: "paper Table 1"}
  stroke_mm: {value: 110.0, source: "paper Table 1"}
  compression_ratio_1: {value: 18.5, source: "paper Table 1"}
  displacement_cm3: {value: 3319.0, source: "paper Table 1"}
  rated_power_kW: {value: 46.3, source: "paper Table 1 (gross rating at rated speed)"}
  rated_speed_rpm: {value: 2200.0, source: "paper Table 1"}
  max_torque_Nm: {value: 228.0, source: "paper Table 1"}
  max_torque_speed_rpm: {value: 1400.0, source: "paper Table 1"}
  bsfc_rated_g_kWh: {value: 240.0, source: "paper Table 1"}
  soi_rated_deg_btdc: {value: 13.0, source: "paper Table 1 (fuel injection timing at 2200 r/min)"}
  full_load_speed_min_rpm: {value: 1000.0, source: "range of the model's full-load sweep (1000..2400 r/min); the paper's Figs. 1-2 cover this range"}
  full_load_speed_max_rpm: {value: 2400.0, source: "range of the model's full-load sweep (1000..2400 r/min); the paper's Figs. 1-2 cover this range"}
