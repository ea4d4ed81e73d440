# The shipped load-sensing circuit as a netlist (docs/theory/hydraulics.md, "Netlist"): one pump with its swash
# plate, a DFR-type control (flow compensator and pressure compensator in series), a flow-control valve with a
# load-holding check, an LS orifice, a load restriction and a main pressure-relief valve. Generated into
# hydraulics/kernel.py and topology.py by
#   python -m mobilecosim.hydraulics.netlist.generate --write
name: ls_default
# pressure nodes (states with the bulk-modulus law): constant, state name, inverse volume (a reciprocal slot of
# kernel.fill_recip, or "volume: INSTANCE" for a volume an instance gives, e.g. the swash actuator chamber)
nodes:
  - {node: D, const: X_PD, state: p_D_Pa, inv_volume: "w[W_R + R_V_D]"}
  - {node: L, const: X_PL, state: p_L_Pa, inv_volume: "w[W_R + R_V_L]", active: volume_mode}
  - {node: LS, const: X_PLS, state: p_LS_Pa, inv_volume: "w[W_R + R_V_LS]"}
  - {node: act, const: X_PACT, state: p_act_Pa, volume: pump}
  - {node: m, const: X_PM, state: p_m_Pa, inv_volume: "w[W_R + R_V_M]"}
# boundaries (no state): a port connected to one sees this pressure
boundaries:
  tank: "w[W_P + P_P_TANK]"
  load_back: "w[W_P + P_U0 + U_P_LOAD]"
# switches: named conditions a node or an instance may depend on
switches:
  volume_mode: "w[W_P + P_U0 + U_LOAD_MODE] > 0.5"
# component instances, in the order their flows are summed in every node
instances:
  - {name: pump, type: ls_pump, out: D, act: act, states: {alpha: X_ALPHA, omega: X_OMEGA}}
  - {name: valve, type: metering_valve_check, a: D, b: L, area: "w[W_P + P_U0 + U_VALVE_AREA]"}
  - {name: fc, type: compensator_spool, slot: P_FC0, P: D, A: m, T: tank, hi: D, lo: LS, states: {x: X_XFC, v: X_VFC}}
  - {name: pc, type: compensator_spool, slot: P_PC0, P: D, A: act, T: m, hi: D, lo: tank, states: {x: X_XPC, v: X_VPC}}
  - {name: load, type: orifice, a: L, b: load_back, area: "w[W_P + P_U0 + U_A_LOAD]", when: volume_mode}
  - {name: ls_orifice, type: orifice, a: L, b: LS, area: "w[W_P + P_A_LS]"}
  # main pressure-relief valve, delivery line to tank (assumed setting: 350 bar, 70 bar above the PC setting of
  # 280 bar so that it never cuts into the pump's own pressure limit; 20 bar override at 250 l/min, more than the
  # 84 cm3/rev pump gives at 2500 r/min)
  - {name: relief, type: relief_valve, a: D, b: tank, p_crack_bar: 350.0, override_bar: 20.0, q_rated_l_min: 250.0}
# state order of the layout (X_PM last: the indices of the other states stay those of earlier versions)
order: [X_PD, X_PL, X_PLS, X_PACT, X_ALPHA, X_OMEGA, X_XFC, X_VFC, X_XPC, X_VPC, X_PM]
# auxiliary outputs of the right-hand side (AUX_*), in index order: INSTANCE.OUTPUT terms, summed
outputs:
  - {const: AUX_Q_PUMP, name: q_pump_m3_s, sum: [pump.Q]}
  - {const: AUX_Q_VALVE, name: q_valve_m3_s, sum: [valve.Q]}
  - {const: AUX_Q_PILOT, name: q_pilot_m3_s, sum: [fc.Q_PA, pc.Q_PA]}
  - {const: AUX_Q_LOAD_OUT, name: q_load_out_m3_s, sum: [load.Q]}
  - {const: AUX_TORQUE, name: torque_Nm, sum: [pump.T]}
  - {const: AUX_TORQUE_TH, name: torque_th_Nm, sum: [pump.T_th]}
  - {const: AUX_Q_TH, name: q_th_m3_s, sum: [pump.Q_th]}
  - {const: AUX_XD, name: x_d_1, sum: [pump.xd]}
  - {const: AUX_Q_DRAIN, name: q_drain_m3_s, sum: [fc.Q_AT]}
# accumulators (ACC_*, after the kernel's own): the time integral, by the integrator's trapezoidal rule over its
# steps, of an INSTANCE.OUTPUT (an integrand the right-hand side writes after the outputs AUX_*, not one of them)
accumulators:
  - {const: ACC_W_RELIEF, name: relief_loss_J, integrand: relief.P}
