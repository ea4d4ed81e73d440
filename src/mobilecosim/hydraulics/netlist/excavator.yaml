# Work hydraulics of a mid-size excavator front as a netlist (docs/theory/hydraulics.md, "Generated circuit
# modules"): the shipped load-sensing pump with its DFR control (as in ls_default), a main relief valve, and an LS
# valve block of four pre-compensated sections feeding two boom cylinders in parallel, the arm and the bucket
# cylinder and the swing motor. Generated into hydraulics/netlist/gen_excavator.py by
#   python -m mobilecosim.hydraulics.netlist.generate_module excavator --write
# Loads (no kinematic linkage): each cylinder carries a mass reduced to its rod with its weight along the rod
# (gravity_factor_1 of its set, a constant: the linkage's change of lever arm over the stroke is not modelled) and
# an external force input (a digging force profile); the swing motor drives the upper structure's inertia through
# its gear, with an external torque input. The parameter sets name every assumed value with its reason.
name: excavator
# pressure nodes: a fixed 'volume' expression [m^3] and/or the volumes the instances give (cylinder chambers,
# hoses, the swash actuator chamber)
nodes:
  - {node: D, volume: "w[W_P + P_V_D]"}  # pump delivery line and the valve block's P gallery (circuit set)
  - {node: LS, volume: "w[W_P + P_V_LS]"}  # LS line and the FC spring chamber (circuit set)
  - {node: act}  # swash actuator chamber (its volume from the pump)
  - {node: m, volume: "w[W_P + P_V_M]"}  # passage between the FC output and the PC (circuit set)
  - {node: boom_A}
  - {node: boom_B}
  - {node: arm_A}
  - {node: arm_B}
  - {node: bucket_A}
  - {node: bucket_B}
  - {node: swing_A}
  - {node: swing_B}
boundaries:
  tank: "w[W_P + P_P_TANK]"
instances:
  # the pump and its DFR control, as in ls_default (kernel parameter slots of the pump and circuit sets)
  - {name: pump, type: ls_pump, out: D, act: act}
  - {name: fc, type: compensator_spool, slot: P_FC0, P: D, A: m, T: tank, hi: D, lo: LS}
  - {name: pc, type: compensator_spool, slot: P_PC0, P: D, A: act, T: m, hi: D, lo: tank}
  # main pressure-relief valve, as in ls_default (assumed 350 bar, 20 bar override at 250 l/min: see there)
  - {name: relief, type: relief_valve, a: D, b: tank, p_crack_bar: 350.0, override_bar: 20.0, q_rated_l_min: 250.0}
  # LS line bleed to tank (assumed 0.1 mm^2: a hundredth of the square of a section's 1 mm^2 LS drilling area
  # ratio, so the LS line carries the fed load pressure within 1 % and falls to tank pressure when the spools
  # close)
  - {name: ls_bleed, type: fixed_orifice, a: LS, b: tank, area_mm2: 0.1}
  # valve block: pre-compensated LS sections (assumed: one 90 l/min section each, the shipped set)
  - {name: boom_valve, type: valve_section, set: ls_pre_90l_min, P: D, A: boom_A, B: boom_B, T: tank, LS: LS}
  - {name: arm_valve, type: valve_section, set: ls_pre_90l_min, P: D, A: arm_A, B: arm_B, T: tank, LS: LS}
  - {name: bucket_valve, type: valve_section, set: ls_pre_90l_min, P: D, A: bucket_A, B: bucket_B, T: tank, LS: LS}
  - {name: swing_valve, type: valve_section, set: ls_pre_90l_min, P: D, A: swing_A, B: swing_B, T: tank, LS: LS}
  # actuators: two boom cylinders in parallel (the set is one of the two), arm, bucket (OpenHydraulics sizes)
  - {name: boom1, type: cylinder, set: excavator_boom, A: boom_A, B: boom_B}
  - {name: boom2, type: cylinder, set: excavator_boom, A: boom_A, B: boom_B}
  - {name: arm, type: cylinder, set: excavator_arm, A: arm_A, B: arm_B}
  - {name: bucket, type: cylinder, set: excavator_bucket, A: bucket_A, B: bucket_B}
  - {name: swing, type: hydraulic_motor, set: excavator_swing, A: swing_A, B: swing_B}
  # swing port reliefs with make-up checks (the shipped set port_relief_330bar, assumed: 330 bar, 20 bar override,
  # 60 l/min; it protects the motor's ports when the swing is stopped by its spool: the main relief cannot, the
  # section's check closes the port off the delivery line)
  - {name: swing_relief_A, type: port_relief, set: port_relief_330bar, in: swing_A, out: tank}
  - {name: swing_relief_B, type: port_relief, set: port_relief_330bar, in: swing_B, out: tank}
  # work-port hoses (assumed: one 2 m DN 12 hose per work port, the shipped set)
  - {name: hose_boom_A, type: line_volume, set: hose_12mm_2m, a: boom_A}
  - {name: hose_boom_B, type: line_volume, set: hose_12mm_2m, a: boom_B}
  - {name: hose_arm_A, type: line_volume, set: hose_12mm_2m, a: arm_A}
  - {name: hose_arm_B, type: line_volume, set: hose_12mm_2m, a: arm_B}
  - {name: hose_bucket_A, type: line_volume, set: hose_12mm_2m, a: bucket_A}
  - {name: hose_bucket_B, type: line_volume, set: hose_12mm_2m, a: bucket_B}
  - {name: hose_swing_A, type: line_volume, set: hose_12mm_2m, a: swing_A}
  - {name: hose_swing_B, type: line_volume, set: hose_12mm_2m, a: swing_B}
