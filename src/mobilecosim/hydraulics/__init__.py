"""Hydraulic domain: load-sensing axial piston pump and circuit (paper section 2.2 and Fig. 13).

Public API:

* :class:`mobilecosim.hydraulics.circuit.Circuit` - parameters -> kernel arrays, inputs, initial and steady states,
  fixed-step runs; ``steady_state(p_ls_bar, flow_l_min, speed_rpm, method='algebraic'|'run')``;
* :func:`mobilecosim.hydraulics.kernel.circuit_advance` - the compiled kernel of docs/architecture.md;
* :mod:`mobilecosim.hydraulics.pump` - flow, torque, efficiency maps, ISO 4409 loss fit;
* :mod:`mobilecosim.hydraulics.spool` - the compensator spool block (used for the FC and the PC);
* :mod:`mobilecosim.hydraulics.netlist` - the circuit's netlist and component declarations; its ``generate``
  writes the kernel's right-hand side and the state layout (:mod:`mobilecosim.hydraulics.topology`: states,
  Jacobian pattern); :mod:`mobilecosim.hydraulics.solve_gen` writes the structured solve
  :mod:`mobilecosim.hydraulics.solve_unrolled`;
* :mod:`mobilecosim.hydraulics.barrel` - piston-level barrel model and the p_act surface fit;
* :mod:`mobilecosim.hydraulics.steptest` - step test and the scipy Radau reference.

Theory: docs/theory/pump.md, docs/theory/hydraulics.md.
"""
