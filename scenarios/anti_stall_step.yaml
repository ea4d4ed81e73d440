name: anti_stall_step
description: >
  Anti-stall check (issue 9): at 1200 r/min the valve opens 30 -> 180 l/min at 1 s against 250 bar. The pump
  saturates at full displacement and asks about 340 N m, more than the engine gives at this speed: without
  anti-stall the engine stalls (a stall event, the run stops). Here the under-speed function is on; set
  underspeed_cut_on_1: 0 and/or pump_torque_limit_Nm (e.g. 200) to compare (docs/scenarios.md).
duration_s: 4
target_speed_rpm: 1200
flow_demand_l_min: [[0, 30], [1, 30], [1, 180]]
load_pressure_bar: 250
underspeed_cut_on_1: 1
pump_torque_limit_Nm: 0
