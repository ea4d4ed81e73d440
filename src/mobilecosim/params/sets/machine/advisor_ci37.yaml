kind: machine
name: advisor_ci37
description: >
  The engine of the public measured fuel map advisor_fc_ci37 (1.47 l 4-cylinder NA DI Diesel, 36.75 kW at
  5000 r/min; NREL ADVISOR FC_CI37 after Heywood 1988 Fig. 15-22), calibrated to the data sheet derived from that
  map (engine set and data sheet advisor_ci37), for `mobilecosim engine compare-map --map advisor_fc_ci37`. The
  pump, circuit, governor and driveline are the shipped ones, only so that the machine is complete (assumed; the
  governor is not tuned for this engine).
engine:
  datasheet: advisor_ci37
  set: advisor_ci37
pump: a10vso45_class
circuit: ls_default
driveline:
  set: default
  overrides:
    speed_max_rpm: {value: 5600, source: "assumed: rated 5000 r/min + the engine set's 200 r/min margin + 400 r/min (over-speed trip)"}
    pump_drive_ratio_1: {value: 0.5, source: "assumed: step-down pump drive, pump 2500 r/min at the rated 5000 r/min (pump maximum 2600 r/min)"}
