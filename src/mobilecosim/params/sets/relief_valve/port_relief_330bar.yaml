kind: relief_valve
name: port_relief_330bar
description: >
  Secondary (port) relief valve of a work port to tank with an anti-cavitation make-up check, set above the main
  relief so that it only takes shocks from the load. First-order opening. Each value is assumed, with its reason.
parameters:
  cracking_pressure_Pa: {value: 3.3e7, source: "assumed: 30 bar above the main relief (main_relief_300bar), so the port relief takes load shocks only"}
  override_pressure_Pa: {value: 2.0e6, source: "assumed: 20 bar from cracking to rated flow"}
  rated_flow_m3_s: {value: 1.0e-3, source: "assumed: 60 l/min"}
  lift_max_1: {value: 1.5, source: "assumed: the poppet lifts 1.5 times its rated lift before its stop"}
  order_1: {value: 1, source: "first-order opening (docs/theory/hydraulics_components.md)"}
  time_constant_s: {value: 2.0e-3, source: "assumed: a few ms; the Wolfram System Modeler Hydraulic library's lumped PressureReliefValve uses 0.01 s"}
  natural_frequency_rad_s: {value: 1257.0, source: "assumed (used by order 2 only): 200 Hz"}
  damping_ratio_1: {value: 0.7, source: "assumed (used by order 2 only)"}
  stop_stiffness_ratio_1: {value: 100.0, source: "assumed (used by order 2 only)"}
  stop_damping_ratio_1: {value: 1.0, source: "assumed (used by order 2 only)"}
  leak_conductance_m3_s_Pa: {value: 1.0e-14, source: "assumed: 0.06 cm3/min per bar of seat leakage"}
  makeup_area_m2: {value: 5.0e-5, source: "assumed: make-up check of 8 mm diameter (anti-cavitation, work port from tank)"}
  makeup_crack_Pa: {value: 5.0e4, source: "assumed: make-up check fully open at 0.5 bar"}
