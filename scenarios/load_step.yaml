name: load_step
description: "2000 r/min: valve opens 40 -> 120 l/min at 3 s (150 bar load), load pressure 150 -> 60 bar at 7 s"
duration_s: 10
target_speed_rpm: 2000
flow_demand_l_min: [[0, 40], [3, 40], [3, 120]]
load_pressure_bar: [[0, 150], [7, 150], [7, 60]]
