"""Crank-angle Diesel engine: NASA-7 gas mixture, filling-and-emptying manifolds, quasi-steady valves,
single-zone cylinders (Woschni, Hardenberg-Hase, Watson), Chen-Flynn friction. See docs/theory/engine.md.

Public API: :class:`Engine` (``from_set``, ``kernel_args``, ``initial_state``, ``run_point``, ``full_load``),
:class:`PointResult`, :class:`EngineParams`; compiled kernel and table helpers in :mod:`mobilecosim.engine.kernel`
(``engine_advance``, ``full_load_fuel_kg``, ``soi_rad``).
"""

from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, DEFAULT_OUTER_STEP_S, DEFAULT_SET, Engine, PointResult
from mobilecosim.engine.params import EngineParams

__all__ = ["Engine", "PointResult", "EngineParams", "DEFAULT_SET", "DEFAULT_CA_STEP_DEG", "DEFAULT_OUTER_STEP_S"]
