kind: relief_valve
name: main_relief_300bar
description: >
  Direct-acting main pressure-relief valve on the pump delivery line, set 20 bar above the pump's pressure
  compensator (ls_default: 280 bar) so that the compensator governs and the relief takes the transients. Poppet
  dynamics (order 2). No published valve stands behind these values: each is assumed, with its reason.
parameters:
  cracking_pressure_Pa: {value: 3.0e7, source: "assumed: 20 bar above the pressure-compensator setting of the ls_default circuit (280 bar)"}
  override_pressure_Pa: {value: 2.0e6, source: "assumed: 20 bar from cracking to rated flow (direct-acting relief valves; the Wolfram System Modeler Hydraulic library's PressureReliefValve default has 10 bar from pMin to pMax)"}
  rated_flow_m3_s: {value: 2.0e-3, source: "assumed: 120 l/min, above the largest pump flow of the shipped pumps (45 cm3/rev at 2300 r/min = 104 l/min)"}
  lift_max_1: {value: 1.5, source: "assumed: the poppet lifts 1.5 times its rated lift before its stop"}
  order_1: {value: 2, source: "poppet dynamics (mass-spring-damper), docs/theory/hydraulics_components.md"}
  time_constant_s: {value: 2.0e-3, source: "assumed (used by order 1 only): a few ms; the Wolfram System Modeler Hydraulic library's lumped PressureReliefValve uses 0.01 s"}
  natural_frequency_rad_s: {value: 1257.0, source: "assumed: 200 Hz poppet natural frequency (small direct-acting poppet, spring rate over moving mass)"}
  damping_ratio_1: {value: 0.7, source: "assumed: damped poppet (damping orifice or piston); an undamped poppet chatters"}
  stop_stiffness_ratio_1: {value: 100.0, source: "assumed: seat and stop contact 100 times stiffer than the spring"}
  stop_damping_ratio_1: {value: 1.0, source: "assumed: critically damped contact (no bounce)"}
  leak_conductance_m3_s_Pa: {value: 1.0e-14, source: "assumed: 0.06 cm3/min per bar of seat leakage (a poppet seat is nearly tight)"}
  makeup_area_m2: {value: 0.0, source: "main relief: no make-up check"}
  makeup_crack_Pa: {value: 5.0e4, source: "unused (no make-up check)"}
