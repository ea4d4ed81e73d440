name: mixed_shift
description: >
  A short slice of a shift: two truck-loading cycles, a wait for the next truck, one more cycle, two levelling
  passes and a wait, with 30 % of the time in idle periods (levers in neutral), as field data report it for
  compact excavators (20-40 %). About 95 s at 2200 r/min; every idle period is longer than the usual auto-idle
  timers (3-10 s, Hitachi ZX70 about 4 s), so that auto-idle has something to act on.
sources:
  - "idle 20-40 % of engine time on compact excavators (vendor literature); Komatsu telematics: average idle nearly 40 % (Komatsu blog 2022) (reference/cycles.md)"
  - "the motions: the dig_dump and levelling cycles of this package (their sources there)"
assumptions:
  - "the order of the motions and the idle periods (10 s truck exchange, 12 s and 7 s waits) assumed; idle share 29 s of about 97 s"
repetitions: 1
operator: {reaction_time_s: 0.3, lever_ramp_1_s: 4.0}
actuators:
  boom: {max_flow_l_min: 100}
  arm: {max_flow_l_min: 120}
  bucket: {max_flow_l_min: 80}
  swing: {max_flow_l_min: 80}
segments:
  - &dig {name: dig, actuators: {arm: {flow_l_min: 90, p_bar: 150, volume_l: 8.25}, bucket: {flow_l_min: 30, p_bar: 120}}}
  - &swing_loaded {name: swing_loaded, actuators: {boom: {lever_1: 0.9, p_bar: 130, volume_l: 6.0}, swing: {flow_l_min: 50, p_bar: 100, volume_l: 3.33}}}
  - &dump {name: dump, actuators: {bucket: {lever_1: 1.0, p_bar: 60, volume_l: 2.67}, arm: {flow_l_min: 40, p_bar: 50}}}
  - &swing_back {name: swing_back, actuators: {swing: {flow_l_min: 70, p_bar: 90, volume_l: 3.85}, boom: {flow_l_min: 50, p_bar: 30, volume_l: 2.75}}}
  - *dig
  - *swing_loaded
  - *dump
  - *swing_back
  - {name: truck_exchange, idle: true, duration_s: 10.0}
  - *dig
  - *swing_loaded
  - *dump
  - *swing_back
  - &pull {name: pull, actuators: {arm: {flow_l_min: 80, p_bar: 90, volume_l: 6.5}, boom: {flow_l_min: 40, p_bar: 110}}}
  - &reach {name: reach, duration_s: 3.5, actuators: {arm: {flow_l_min: [[0, 90], [3.0, 90], [3.5, 0]], p_bar: 50}, boom: {flow_l_min: 30, p_bar: 25}}}
  - *pull
  - *reach
  - {name: wait, idle: true, duration_s: 12.0}
  - *dig
  - {name: wait_2, idle: true, duration_s: 7.0}
