name: load_step
description: "10 s at 2000 r/min: the valve opens from 40 to 150 l/min at 3 s under 150 bar load, then the load pressure drops to 60 bar at 7 s"
duration_s: 10
target_speed_rpm: 2000
flow_demand_l_min: [[0, 40], [3, 40], [3, 150]]
load_pressure_bar: [[0, 150], [7, 150], [7, 60]]
