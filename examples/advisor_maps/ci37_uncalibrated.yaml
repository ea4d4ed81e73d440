kind: machine
name: advisor_ci37
description: >
  The shipped machine advisor_ci37 with its engine from the data sheet advisor_ci37 alone (what `mobilecosim
  engine calibrate` starts from; the shipped engine set advisor_ci37 is what it wrote).
engine:
  datasheet: advisor_ci37
pump: a10vso45_class
circuit: ls_default
driveline:
  set: default
  overrides:
    speed_max_rpm: {value: 5600, source: "assumed: rated 5000 r/min + the engine set's 200 r/min margin + 400 r/min (over-speed trip)"}
    pump_drive_ratio_1: {value: 0.5, source: "assumed: step-down pump drive, pump 2500 r/min at the rated 5000 r/min (pump maximum 2600 r/min)"}
