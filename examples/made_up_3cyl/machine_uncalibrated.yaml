kind: machine
name: made_up_3cyl
description: >
  Made-up test engine (3 cylinders, 1.6 l, 24.8 kW at 3000 r/min; datasheet.yaml) driving a 45 cm3/rev LS pump.
  The data sheet alone: what `mobilecosim engine calibrate` starts from.
engine:
  datasheet: datasheet.yaml
pump: a10vso45_class
circuit: ls_default
governor: perkins_ad3152
driveline: perkins_ad3152
