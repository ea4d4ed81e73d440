kind: machine
name: advisor_ci119
description: >
  The shipped machine advisor_ci119 with its engine from the data sheet advisor_ci119 alone (what `mobilecosim
  engine calibrate` starts from; the shipped engine set advisor_ci119 is what it wrote).
engine:
  datasheet: advisor_ci119
pump: a10vso45_class
circuit: ls_default
driveline:
  set: default
  overrides:
    speed_max_rpm: {value: 4100, source: "assumed: the engine set's 3700 r/min + 400 r/min (over-speed trip)"}
    pump_drive_ratio_1: {value: 0.7, source: "assumed: step-down pump drive, pump 2450 r/min at 3500 r/min (pump maximum 2600 r/min)"}
