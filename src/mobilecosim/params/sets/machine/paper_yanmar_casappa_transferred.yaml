kind: machine
name: paper_yanmar_casappa_transferred
description: >
  Machine paper_yanmar_casappa with the engine set yanmar_4tnv98_transferred (values carried from the measured NA DI maps; issue 21
  sec. 5, not the default).
  The paper's machine (Casoli et al., Energy Procedia 2014): Yanmar 4-cylinder NA DI Diesel (98 x 110 mm,
  46.3 kW at 2200 r/min) driving an 84 cm3/rev Casappa-type load-sensing swash-plate pump, margin 15 bar.
engine:
  set: yanmar_4tnv98_transferred
  datasheet: yanmar_4tnv98
pump: casappa_lvp84
circuit: ls_default
fluid: iso_vg46_50C
governor: default
driveline: default
