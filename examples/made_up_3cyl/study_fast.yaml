# Steady study of the made-up test machine (examples/made_up_3cyl/machine.yaml): speeds up to the engine's rated
# 3000 r/min, baselines 2000 and 3000 r/min; a coarse working-point grid within the 24.8 kW engine.
speed_min_rpm: 1500.0
speed_max_rpm: 3000.0
speed_step_rpm: 250.0
baselines_rpm: [2000.0, 3000.0]
p_ls_min_bar: 20.0
p_ls_max_bar: 200.0
n_p_ls: 5
flow_min_l_min: 10.0
flow_max_l_min: 70.0
n_flow: 4
