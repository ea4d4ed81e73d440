kind: hydraulic_motor
name: excavator_swing
description: >
  Swing drive of a mid-size excavator: a fixed-displacement axial piston motor through the swing gear to the upper
  structure. Loss coefficients of the shipped pump class (the same model run as a motor); every other value is
  assumed, with its reason.
parameters:
  displacement_m3_rev: {value: 6.0e-5, source: "assumed: 60 cm3/rev, so that 90 l/min (the 45 cm3/rev pump at 2000 r/min) turns it at 1500 r/min"}
  leak_laminar_Cs_1: {value: 1.8e-09, source: "as the pump set a10vso45_class: McCandlish & Dorey (1984), Proc. IMechE 198B(10) 165-174, Wilson's dimensionless form with D per radian (same model and design class, run as a motor)"}
  torque_viscous_Cv_1: {value: 60000.0, source: "as the pump set a10vso45_class (McCandlish & Dorey 1984)"}
  torque_coulomb_Cf_1: {value: 0.007, source: "as the pump set a10vso45_class (McCandlish & Dorey 1984)"}
  torque_hydrodynamic_Ch_1: {value: 0.0, source: "as the pump set a10vso45_class (not in McCandlish & Dorey's set)"}
  torque_constant_Nm: {value: 2.0, source: "assumed: seal and bearing drag of the motor and the swing gear at the motor shaft"}
  speed_smoothing_rad_s: {value: 0.5, source: "assumed: loss torque sign smoothed over 5 r/min of the motor (regularisation, well below working speeds)"}
  gear_ratio_1: {value: 120.0, source: "assumed: planetary swing gear times pinion/ring gear, so that 1500 r/min of the motor swings at 12.5 r/min (mid-size excavators swing at 11-13 r/min)"}
  motor_inertia_kg_m2: {value: 0.01, source: "assumed: rotor and first gear stage of a 60 cm3/rev motor"}
  load_inertia_kg_m2: {value: 6.0e4, source: "assumed: upper structure with the front at mid reach of a 20 t excavator about the swing axis"}
  load_viscous_Nms_rad: {value: 1.0e3, source: "assumed: slewing ring and gear drag"}
