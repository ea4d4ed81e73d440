# A small simulated steady study of the made-up test machine at its rated speed (2 x 2 working points, 3000 r/min).
speed_min_rpm: 3000.0
speed_max_rpm: 3000.0
speed_step_rpm: 100.0
baselines_rpm: [3000.0]
p_ls_min_bar: 50.0
p_ls_max_bar: 100.0
n_p_ls: 2
flow_min_l_min: 20.0
flow_max_l_min: 40.0
n_flow: 2
