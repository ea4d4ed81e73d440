"""Crank-angle Diesel engine: NASA-7 gas mixture, filling-and-emptying manifolds, quasi-steady valves,
single-zone cylinders (Woschni, Hardenberg-Hase, Watson), Chen-Flynn friction. See docs/theory/engine.md.

Public API: :class:`Engine` (``from_set``, ``kernel_args``, ``initial_state``, ``run_point``, ``full_load``),
:class:`PointResult`, :class:`EngineParams`; the data sheet :class:`DataSheet` (:mod:`mobilecosim.engine.datasheet`,
with its full-load curve); the calibration against it (:mod:`mobilecosim.engine.calibration`: ``calibrate``,
``datasheet_check``); an engine set from a data sheet alone (:mod:`mobilecosim.engine.scaling`); compiled kernel and
table helpers in :mod:`mobilecosim.engine.kernel` (``engine_advance``, ``full_load_fuel_kg``, ``soi_rad``).
"""

from mobilecosim.engine.datasheet import DataSheet, FullLoadCurve, load_datasheet
from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, DEFAULT_OUTER_STEP_S, DEFAULT_SET, Engine, PointResult
from mobilecosim.engine.params import EngineParams

__all__ = [
    "Engine",
    "PointResult",
    "EngineParams",
    "DataSheet",
    "FullLoadCurve",
    "load_datasheet",
    "DEFAULT_SET",
    "DEFAULT_CA_STEP_DEG",
    "DEFAULT_OUTER_STEP_S",
]
