kind: datasheet
name: made_up_3cyl_1p6
description: >
  Made-up test engine (not a real product): a 3-cylinder naturally aspirated DI Diesel of about 1.6 l rated near
  3000 r/min, of the size of compact-equipment engines. Every figure is made up to be plausible for the class
  (issue 19: a machine a little outside the paper's box); none is a measurement.
parameters:
  n_cylinders_1: {value: 3, source: "made-up test engine"}
  bore_mm: {value: 86.0, source: "made-up test engine"}
  stroke_mm: {value: 92.0, source: "made-up test engine"}
  compression_ratio_1: {value: 19.0, source: "made-up test engine"}
  displacement_cm3: {value: 1603.0, source: "made-up test engine (3 x pi/4 x 86^2 x 92 mm^3)"}
  rated_power_kW: {value: 24.8, source: "made-up test engine"}
  rated_speed_rpm: {value: 3000.0, source: "made-up test engine"}
  max_torque_Nm: {value: 98.0, source: "made-up test engine (BMEP 7.7 bar)"}
  max_torque_speed_rpm: {value: 2000.0, source: "made-up test engine"}
  bsfc_rated_g_kWh: {value: 255.0, source: "made-up test engine"}
  soi_rated_deg_btdc: {value: 14.0, source: "made-up test engine"}
  full_load_speed_min_rpm: {value: 1000.0, source: "made-up test engine (as the shipped sheets)"}
  full_load_speed_max_rpm: {value: 3200.0, source: "made-up test engine (rated + 200 r/min)"}
