"""A controller in the loop: the coupled model paced to the wall clock, a node on a CAN bus talking SAE J1939.

- :mod:`mobilecosim.realtime.pacing`: absolute frame deadlines, lateness / compute / overrun record;
- :mod:`mobilecosim.realtime.j1939`: identifiers, the shipped DBC (``mobilecosim_j1939.dbc``), TSC1 semantics;
- :mod:`mobilecosim.realtime.node`: the machine as an external block of the master that paces and talks on the bus;
- :mod:`mobilecosim.realtime.bus`: python-can buses from a short spec, a loopback hub joining processes;
- :mod:`mobilecosim.realtime.controller`: a speed strategy as an external bus node sending TSC1;
- :mod:`mobilecosim.realtime.run`: :func:`run_realtime`, a paced scenario or cycle run (docs/realtime.md).
"""

from mobilecosim.realtime.run import SOLVERS, RealtimeRun, run_realtime, with_solver

__all__ = ["SOLVERS", "RealtimeRun", "run_realtime", "with_solver"]
