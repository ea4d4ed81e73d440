kind: governor
name: default
description: PI speed governor, gains from `mobilecosim governor tune` (Ziegler-Nichols)
parameters:
  kp_1_per_rad_s:
    value: 0.0801085511931941
    source: Ziegler-Nichols closed-loop test on the coupled model (mobilecosim governor tune, 2026-12-13)
  ki_1_per_rad:
    value: 1.081668626333031
    source: Ziegler-Nichols closed-loop test on the coupled model (mobilecosim governor tune, 2026-12-13)
  tracking_time_s:
    value: 0.07406015968566122
    source: Ziegler-Nichols closed-loop test on the coupled model (mobilecosim governor tune, 2026-12-13)
  rack_min_1:
    value: 0.0
    source: 'paper 2.1.1: fuel bounded by zero'
  rack_max_1:
    value: 1.0
    source: 'paper 2.1.1: fuel bounded by the full-load curve'
  ecu_period_s:
    value: 0.002
    source: 'paper section 3: engine/ECU sample time 2 ms'
  speed_window_deg:
    value: 180.0
    source: 'assumed: segment-time speed over one firing interval of the 4-cylinder engine (720/4 deg CA)'
  ultimate_gain_1_per_rad_s:
    value: 0.17801900265154244
    source: Ziegler-Nichols closed-loop test on the coupled model (mobilecosim governor tune, 2026-12-13)
  ultimate_period_s:
    value: 0.08887219162279346
    source: Ziegler-Nichols closed-loop test on the coupled model (mobilecosim governor tune, 2026-12-13)
