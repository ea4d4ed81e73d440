kind: machine
name: made_up_3cyl
description: >
  Made-up test engine (3 cylinders, 1.6 l NA DI, 24.8 kW at 3000 r/min; datasheet.yaml, calibrated set
  engine_calibrated.yaml) driving a 45 cm3/rev LS pump through a 0.8 step-down pump drive, so that the pump
  (2600 r/min maximum) stays in its range at the engine's rated 3000 r/min (pump 2400 r/min).
engine:
  datasheet: datasheet.yaml
  set: engine_calibrated.yaml
pump: a10vso45_class
circuit: ls_default
governor: perkins_ad3152
driveline:
  name: made_up_3cyl_driveline
  parameters:
    engine_inertia_kg_m2: {value: 0.3, source: "made-up test engine: crank train + small SAE J620 flywheel of a 1.6 l 3-cylinder (assumed)"}
    coupling_inertia_kg_m2: {value: 0.02, source: "assumed typical: flexible coupling and pump drive gears (as the paper's machine)"}
    pump_inertia_kg_m2: {value: 0.0021, source: "Bosch Rexroth RE 92711 size 45 rotary group 0.0033 kg m2 reflected through the drive ratio: 0.8^2 x 0.0033"}
    speed_min_rpm: {value: 600, source: "assumed: below low idle the engine would stall; the run stops (as the shipped machines)"}
    speed_max_rpm: {value: 3600, source: "assumed: 120 % of the rated 3000 r/min (over-speed trip)"}
    pump_drive_ratio_1: {value: 0.8, source: "made-up test machine: step-down gear pump drive, pump 2400 r/min at the engine's rated 3000 r/min (pump maximum 2600 r/min)"}
