kind: datasheet
name: advisor_ci119
description: >
  6.54 l 8-cylinder (V) air-cooled naturally aspirated DI Diesel of the measured fuel map FC_CI119 in NREL's
  ADVISOR vehicle simulator (2003 release, non-proprietary; ADVISOR's source: Heywood, Internal Combustion Engine
  Fundamentals, 1988, p. 859, Fig. 15-21). A data sheet derived from that map and its notes
  (measured_maps/advisor_fc_ci119.csv): geometry and the rated point from the notes, the full-load curve from the
  map, the BSFC at rated interpolated in the map. The map says nothing of the injection timing: it is assumed.
parameters:
  n_cylinders_1: {value: 8, source: "ADVISOR FC_CI119 notes: 8 cylinders (V)"}
  bore_mm: {value: 102.0, source: "ADVISOR FC_CI119 notes: bore 102 mm"}
  stroke_mm: {value: 100.0, source: "ADVISOR FC_CI119 notes: stroke 100 mm"}
  compression_ratio_1: {value: 18.0, source: "ADVISOR FC_CI119 notes: compression ratio 18"}
  displacement_cm3: {value: 6540.0, source: "ADVISOR FC_CI119 notes: 6.54 l"}
  rated_power_kW: {value: 119.0, source: "ADVISOR FC_CI119 notes: 119 kW at 3200 r/min"}
  rated_speed_rpm: {value: 3200.0, source: "ADVISOR FC_CI119 notes: 119 kW at 3200 r/min"}
  max_torque_Nm: {value: 400.0, source: "ADVISOR FC_CI119 notes and map: 400 N m at 2000 r/min"}
  max_torque_speed_rpm: {value: 2000.0, source: "ADVISOR FC_CI119 notes and map: 400 N m at 2000 r/min"}
  bsfc_rated_g_kWh: {value: 241.0, source: "assumed, derived from the ADVISOR FC_CI119 map (no cell at the rated point): linear in speed between the highest data cells at 3000 r/min (236 g/kWh at 340 N m) and 3500 r/min (249 g/kWh at 300 N m)"}
  soi_rated_deg_btdc: {value: 18.0, source: "assumed (not in the map or its notes): static pump timing of a high-speed DI Diesel at 3200 r/min, where the assumed 0.4 ms injection delay is 7.7 deg CA"}
  full_load_speed_min_rpm: {value: 1000.0, source: "ADVISOR FC_CI119 map: lowest speed of the map"}
  full_load_speed_max_rpm: {value: 3500.0, source: "ADVISOR FC_CI119 map: highest speed of the map"}
  full_load_points_rpm_Nm:
    value: [[1000, 310], [1500, 380], [2500, 392], [3000, 368], [3500, 330]]
    source: "ADVISOR FC_CI119 map: full-load torque (fc_max_trq) at 1000-3500 r/min"
