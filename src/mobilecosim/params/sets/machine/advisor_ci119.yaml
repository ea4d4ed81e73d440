kind: machine
name: advisor_ci119
description: >
  The engine of the public measured fuel map advisor_fc_ci119 (6.54 l V8 air-cooled NA DI Diesel, 119 kW at
  3200 r/min; NREL ADVISOR FC_CI119 after Heywood 1988 Fig. 15-21), calibrated to the data sheet derived from that
  map (engine set and data sheet advisor_ci119), for `mobilecosim engine compare-map --map advisor_fc_ci119`. The
  pump, circuit, governor and driveline are the shipped ones, only so that the machine is complete (assumed; the
  governor is not tuned for this engine).
engine:
  datasheet: advisor_ci119
  set: advisor_ci119
pump: a10vso45_class
circuit: ls_default
driveline:
  set: default
  overrides:
    speed_max_rpm: {value: 4100, source: "assumed: the engine set's 3700 r/min + 400 r/min (over-speed trip)"}
    pump_drive_ratio_1: {value: 0.7, source: "assumed: step-down pump drive, pump 2450 r/min at 3500 r/min (pump maximum 2600 r/min)"}
