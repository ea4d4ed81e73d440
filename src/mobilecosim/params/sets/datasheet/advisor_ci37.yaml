kind: datasheet
name: advisor_ci37
description: >
  1.47 l 4-cylinder naturally aspirated DI Diesel (high swirl, single-hole nozzle) of the measured fuel map
  FC_CI37 in NREL's ADVISOR vehicle simulator (2003 release, non-proprietary; ADVISOR's source: Heywood, Internal
  Combustion Engine Fundamentals, 1988, p. 859, Fig. 15-22). A data sheet derived from that map and its notes
  (measured_maps/advisor_fc_ci37.csv): geometry from the notes, the full-load curve and the BSFC at rated from the
  map's own cells. The map says nothing of the injection timing: it is assumed.
parameters:
  n_cylinders_1: {value: 4, source: "ADVISOR FC_CI37 notes: 4 cylinders"}
  bore_mm: {value: 76.5, source: "ADVISOR FC_CI37 notes: bore 76.5 mm"}
  stroke_mm: {value: 80.0, source: "ADVISOR FC_CI37 notes: stroke 80 mm"}
  compression_ratio_1: {value: 18.5, source: "ADVISOR FC_CI37 notes: compression ratio 18.5"}
  displacement_cm3: {value: 1470.0, source: "ADVISOR FC_CI37 notes: 1.47 l"}
  rated_power_kW: {value: 36.75, source: "ADVISOR FC_CI37 map: full-load BMEP 600 kPa at 5000 r/min (70.19 N m from 1.47 l); the notes round it to 37 kW"}
  rated_speed_rpm: {value: 5000.0, source: "ADVISOR FC_CI37 notes: 37 kW at 5000 r/min"}
  max_torque_Nm: {value: 84.81, source: "ADVISOR FC_CI37 map: full-load BMEP 725 kPa at 3000 r/min (the notes round it to 85 N m)"}
  max_torque_speed_rpm: {value: 3000.0, source: "ADVISOR FC_CI37 map and notes: maximum torque at 3000 r/min"}
  bsfc_rated_g_kWh: {value: 295.0, source: "ADVISOR FC_CI37 map: cell at 5000 r/min and 600 kPa (the full-load BMEP there)"}
  soi_rated_deg_btdc: {value: 22.0, source: "assumed (not in the map or its notes): static pump timing of a small high-speed DI Diesel at 5000 r/min, where the assumed 0.4 ms injection delay is 12 deg CA"}
  full_load_speed_min_rpm: {value: 1500.0, source: "ADVISOR FC_CI37 map: lowest speed of the map"}
  full_load_speed_max_rpm: {value: 5000.0, source: "ADVISOR FC_CI37 map: highest speed of the map (= rated)"}
  full_load_points_rpm_Nm:
    value: [[1500, 70.77], [2000, 78.96], [2500, 84.22], [3500, 84.22], [4000, 81.89], [4500, 76.04]]
    source: "ADVISOR FC_CI37 map: full-load BMEP 605, 675, 720, 720, 700, 650 kPa at 1500-4500 r/min, torque = BMEP x 1.47 l / (4 pi)"
