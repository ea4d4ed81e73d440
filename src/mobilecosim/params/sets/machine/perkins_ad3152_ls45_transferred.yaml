kind: machine
name: perkins_ad3152_ls45_transferred
description: >
  Machine perkins_ad3152_ls45 with the engine set perkins_ad3152_transferred (values carried from the measured NA DI maps; issue 21
  sec. 5, not the default).
  Compact machine: Perkins AD3.152 3-cylinder NA DI Diesel (91.44 x 127 mm, 33.9 kW at 2000 r/min) driving a
  45 cm3/rev load-sensing swash-plate pump (A10VSO 45 class) through the paper's LS circuit, margin 15 bar.
engine:
  set: perkins_ad3152_transferred
  datasheet: perkins_ad3152
pump: a10vso45_class
circuit: ls_default
fluid: iso_vg46_50C
governor: perkins_ad3152
driveline: perkins_ad3152
