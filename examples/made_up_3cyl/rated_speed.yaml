name: made_up_3cyl_rated
description: >
  The made-up test machine at its engine's rated speed (3000 r/min): a 120 bar load at 60 l/min switched on at 0.3 s.
duration_s: 1.0
target_speed_rpm: 3000
flow_demand_l_min: [[0.0, 5.0], [0.3, 5.0], [0.3, 60.0]]
load_pressure_bar: [[0.0, 20.0], [0.3, 20.0], [0.3, 120.0]]
