kind: cylinder
name: excavator_arm
description: >
  Excavator arm cylinder: bore, rod and stroke of the public OpenHydraulics excavator example (Modelica library
  OpenHydraulics, Examples.Excavator, HydraulicsSubSyst); the load is a mass reduced to the rod with its weight
  along the rod (no kinematic linkage). Every other value is assumed, with its reason.
parameters:
  piston_diameter_m: {value: 0.145, source: "OpenHydraulics excavator example: boreDiameter"}
  rod_diameter_m: {value: 0.05, source: "OpenHydraulics excavator example: rodDiameter"}
  stroke_m: {value: 1.64, source: "OpenHydraulics excavator example: strokeLength"}
  dead_volume_A_m3: {value: 3.3026e-04, source: "assumed: 20 mm of bore length (port, cushion pocket) at the retracted end"}
  dead_volume_B_m3: {value: 2.9099e-04, source: "assumed: 20 mm of annulus length at the extended end"}
  leak_internal_m3_s_Pa: {value: 1.0e-14, source: "assumed: 0.06 cm3/min per bar across the piston seal (a good seal leaks little; OpenHydraulics' default seal gap leaks less)"}
  leak_external_m3_s_Pa: {value: 0.0, source: "assumed: tight rod seal"}
  mass_kg: {value: 3000.0, source: "assumed: the arm and bucket reduced to the arm cylinder, 3 t (18 bar holding pressure on the 145 mm bore; the arm's weight acts mostly across the cylinder)"}
  gravity_factor_1: {value: -1.0, source: "assumed: the reduced weight opposes extension (extending lifts the load)"}
  viscous_friction_Ns_m: {value: 1.0e4, source: "OpenHydraulics DoubleActingCylinder default damping 1e4 N s/m"}
  coulomb_friction_N: {value: 2477, source: "assumed: seal friction 0.5 % of the force at 300 bar on the bore"}
  breakaway_friction_N: {value: 3715, source: "assumed: breakaway 1.5 times the sliding friction"}
  stribeck_velocity_m_s: {value: 0.01, source: "assumed: friction falls to the sliding value within about 1 cm/s"}
  coulomb_velocity_m_s: {value: 1.0e-3, source: "assumed: sign smoothed over 1 mm/s (regularisation, well below working speeds)"}
  stop_stiffness_N_m: {value: 1.0e9, source: "OpenHydraulics DoubleActingCylinder default stopStiffness 1e9 N/m"}
  stop_damping_Ns_m: {value: 3.460e+06, source: "assumed: about critical damping of the contact with the reduced mass, 2 sqrt(k m)"}
