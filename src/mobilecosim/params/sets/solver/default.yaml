kind: solver
name: default
description: >
  Fixed-step solver of the shipped circuits (hydraulics/solver.py): the step, the re-steps of the extrapolated
  linearly implicit Euler and the divergence guard, chosen against the step test (docs/theory/hydraulics.md).
  Moved here unchanged from the circuit sets ls_default and hopsan_ls_peer, which now hold only physics.
parameters:
  dt_default_s: {value: 2.5e-4, source: "the extrapolated linearly implicit Euler with its re-steps meets the step test at 2.5e-4 s (0.43 bar, 0.30 % vs Radau; 0.17 bar at 1e-4 s), 8 steps per 2 ms macro step; in the coupled model the trapezoidal energy accumulators close the hydraulic link to 8.9e-6 and the stall of the anti-stall load step is that of 2.5e-5 s (t = 1.356 s) (docs/theory/hydraulics.md). 5e-4 s also meets the step test and, since the re-steps size their sub-steps from a positive eigenvalue (the LS line filling from tank), the cycle run of the load step there stalls at 1.356 s as at 2.5e-4 s; before, it never took up the LS signal"}
  switch_substeps_1: {value: 4, source: "a step across a switch of a stop contact, metering edge or the check ramp, or with a Richardson error estimate above restep_tolerance_Pa, is done again in 4 sub-steps; step test at 5e-4 s: 4.7 bar with 2, 0.35 bar with 4 (docs/theory/hydraulics.md)"}
  restep_tolerance_Pa: {value: 3.0e4, source: "0.3 bar, a third of the step test's 1 bar; with 1 bar the step test at 5e-4 s errs 2.4 bar (docs/theory/hydraulics.md)"}
  p_guard_max_Pa: {value: 1.0e9, source: "divergence guard (10 kbar is far beyond any physical state)"}
