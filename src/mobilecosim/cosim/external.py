"""External (Python-side) blocks driven by the master at their own communication step.

An external block is any object with the small interface of :class:`ExternalBlock`: a name, a communication
period, the names of the master signals it reads and of the master destinations it writes, and a ``step`` method.
The master (:meth:`mobilecosim.cosim.master.Master.run`) runs the compiled tick loop in chunks that end at the
next exchange tick of any block; at an exchange tick k (t_k = t0 + k h) it

1. reads the named signals at t_k (shaft speed, time, profile values, circuit states, last tick's torques...),
2. calls ``block.step(t_k, values)``, which returns the block's outputs,
3. holds these outputs in the named destinations from t_k until the block's next exchange (zero-order hold, as
   for native components), where they replace the native value (a profile, the governor's output, the pump
   torque of the native circuit...).

The block is evaluated first in its exchange interval (Gauss-Seidel order): a controller that samples its
inputs at t_k and outputs at once behaves as the native governor; an FMU's outputs after its step t_k -> t_k + P
are applied over that step. With no external block the compiled loop runs exactly as before (one test per tick).

Signals a block can read (``inputs``), all SI:

- ``time_s``; ``speed_rad_s`` (shaft speed at the start of the tick, the speed the tick is held at);
- ``target_speed_rad_s``, ``external_torque_Nm`` and each circuit input (``valve_area_m2``, ``p_load_Pa``,
  the anti-stall inputs ``pump_torque_limit_Nm``, ``underspeed_cut_on_1``): the
  value that applies in the tick (profile at t_k, or another block's held output);
- last tick's results: ``rack_1``, ``fuel_kg_per_cyl_cycle``, ``soi_rad_btdc``, ``engine_torque_Nm``,
  ``pump_torque_Nm`` (means over the tick before t_k; at the first tick the start values);
- ``circuit.<state>`` and ``engine.<state>``: any entry of the component states by its name
  (e.g. ``circuit.p_D_Pa``, ``circuit.alpha_rad``, ``engine.theta_rad``), at t_k;
- ``circuit_acc.<name>``: the circuit's accumulators since the run start (``cosim.system.HYD_ACC_NAMES``, e.g.
  ``circuit_acc.valve_volume_m3``, the volume delivered through the control valve [m^3]), at t_k;
- ``<block>.<output>``: another block's held output.

Destinations a block can write (``outputs``):

- ``target_speed_rad_s`` (a speed strategy), ``rack_1`` (a governor / ECU: fraction of the full-load fuel, clipped
  to the governor's rack limits), ``soi_rad_btdc``, ``external_torque_Nm`` (a torque load);
- each circuit input by name, and the circuit's aliases (``flow_demand_m3_s``, ``valve_opening_1``: a load model);
- ``pump_torque_Nm``: the mean pump shaft torque in place of a native circuit (a whole-circuit block; run the
  master without a native circuit).

Every output, and each name in the block's optional ``record`` tuple (values the block returns but that are not fed
back), is recorded per tick as ``ext_<block>_<name>`` (with the unit of the block's optional ``record_units``
mapping, name -> unit, else labelled "SI"). Two blocks cannot write the same destination.

A pass-through (a block that reads a signal and writes the same destination, e.g. a filter on ``p_load_Pa``) reads
the value the master would apply without it (the profile at t_k), not its own held output. A block ends the run
early by raising :class:`BlockStopped` from ``step`` (an FMU that returns fmi2Discard or has terminated): the master
keeps the record up to that exchange and reports it as the run's event, like a stall.

Sequence form (optional, for blocks exchanged thousands of times per run, like the cycle run's operator and
strategy every 10 ms): a block may also define ``step_values(t_s, values)``, where ``values`` is a sequence in the
order of ``inputs`` and the return is a sequence of the values of ``outputs`` followed by those of ``record``, in
that order. It must give exactly what ``step`` gives; the master then calls it instead of ``step`` (no dicts built
or looked up per exchange), unless a subclass overrides ``step`` below the class that defines ``step_values``.
"""

from __future__ import annotations

import math
from typing import Callable, Mapping

from mobilecosim.errors import InputError, SimulationError

# SI unit of a signal or destination from the end of its name (the package's naming rule), in FMI 2.0 spelling;
# longest suffixes first. Names that end otherwise (``steps``, ``status``) carry no unit that can be checked.
SIGNAL_UNIT_SUFFIXES = (
    ("_kg_per_cyl_cycle", "kg"),
    ("_rad_btdc", "rad"),
    ("_rad_s", "rad/s"),
    ("_m3_s", "m3/s"),
    ("_kg_s", "kg/s"),
    ("_m_s", "m/s"),
    ("_Nm", "N.m"),
    ("_Pa", "Pa"),
    ("_m2", "m2"),
    ("_m3", "m3"),
    ("_kg", "kg"),
    ("_rad", "rad"),
    ("_J", "J"),
    ("_W", "W"),
    ("_K", "K"),
    ("_s", "s"),
    ("_m", "m"),
    ("_1", "1"),
)


def signal_unit(name: str) -> str | None:
    """The SI unit a master signal or destination carries by its name (``p_load_Pa`` -> 'Pa', ``circuit.alpha_rad``
    -> 'rad', ``ecu.rack_1`` -> '1', ``target_speed_rad_s`` -> 'rad/s'); None when the name ends in no unit."""
    base = str(name).rsplit(".", 1)[-1]
    for suffix, unit in SIGNAL_UNIT_SUFFIXES:
        if base.endswith(suffix):
            return unit
    return None


class BlockStopped(SimulationError):
    """Raised by a block's ``step`` to end the run at this exchange (a result, not an error: the master keeps the
    record up to ``time_s`` and reports it as the run's event). ``reason``: what the block said, one line."""

    def __init__(self, block: str, time_s: float, reason: str):
        super().__init__(f"t={time_s:.4f} s: external block '{block}' ended the run: {reason}")
        self.block, self.time_s, self.reason = block, float(time_s), reason


# how close period/h must be to an integer (rounding of decimal periods such as 0.01 / 0.002)
PERIOD_RTOL = 1e-9


class ExternalBlock:
    """Base class (and documentation) of the interface the master drives.

    Attributes: ``name`` (identifier, used in recorded names), ``period_s`` (communication step [s], a positive
    integer multiple of the master's macro step), ``inputs`` (signal names, see the module docstring),
    ``outputs`` (destination names). Methods: ``start`` (optional), ``step``, ``close`` (optional).
    """

    name: str = "external"
    period_s: float = 0.0
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    record: tuple[str, ...] = ()

    def start(self, t_s: float, values: Mapping[str, float]) -> dict[str, float]:
        """Called once before the first exchange with the signals at the start (those of ``inputs`` that exist
        before the run; the last-tick signals hold their start values). Returns the outputs at the start (may be
        empty); a caller that builds a steady start from them (e.g. the pump torque of a whole-circuit block)
        uses them, the master itself does not."""
        return {}

    def step(self, t_s: float, values: Mapping[str, float]) -> dict[str, float]:
        """One exchange at time ``t_s`` [s]: ``values`` maps each name of ``inputs`` to its value at t_s; return
        a value for each name of ``outputs`` (held until the next exchange)."""
        raise NotImplementedError

    def close(self) -> None:
        """Release resources (an FMU instance). Called by whoever created the block."""


class FunctionBlock(ExternalBlock):
    """A block from a plain Python callable ``fn(t_s, values) -> {output: value}``.

    Example: a speed strategy updated every 20 ms::

        FunctionBlock(lambda t, v: {"target_speed_rad_s": 230.0 if v["circuit.p_L_Pa"] > 1e7 else 160.0},
                      period_s=0.02, inputs=("circuit.p_L_Pa",), outputs=("target_speed_rad_s",), name="strategy")
    """

    def __init__(
        self,
        fn: Callable[[float, Mapping[str, float]], Mapping[str, float]],
        *,
        period_s: float,
        inputs: tuple[str, ...],
        outputs: tuple[str, ...],
        name: str = "function",
        start: Callable[[float, Mapping[str, float]], Mapping[str, float]] | None = None,
    ):
        self.fn, self._start = fn, start
        self.period_s, self.inputs, self.outputs, self.name = float(period_s), tuple(inputs), tuple(outputs), name

    def start(self, t_s, values):
        return dict(self._start(t_s, values)) if self._start is not None else {}

    def step(self, t_s, values):
        return dict(self.fn(t_s, values))


class ConstantBlock(ExternalBlock):
    """Holds fixed outputs (e.g. the start values of other blocks during a start-up run)."""

    def __init__(self, values: Mapping[str, float], *, period_s: float, name: str = "constant"):
        self.values = {k: float(v) for k, v in values.items()}
        self.period_s, self.inputs, self.outputs, self.name = float(period_s), (), tuple(self.values), name

    def start(self, t_s, values):
        return dict(self.values)

    def step(self, t_s, values):
        return dict(self.values)


def sequence_form(block) -> Callable | None:
    """The block's ``step_values`` when the master may call it instead of ``step`` (module docstring), else None."""
    f = getattr(block, "step_values", None)
    if f is None:
        return None
    mro = type(block).__mro__
    owner_values = next((c for c in mro if "step_values" in c.__dict__), None)
    owner_step = next((c for c in mro if "step" in c.__dict__), None)
    if owner_values is None or (owner_step is not None and not issubclass(owner_values, owner_step)):
        return None  # an instance attribute, or a step overridden below step_values: use step
    return f


def period_ticks(block: ExternalBlock, h_s: float) -> int:
    """The block's period in master ticks; InputError unless it is a positive integer multiple of ``h_s``."""
    p = float(getattr(block, "period_s", 0.0))
    n = p / h_s
    if not (math.isfinite(n) and n >= 1.0 - PERIOD_RTOL and abs(n - round(n)) <= PERIOD_RTOL * max(n, 1.0)):
        raise InputError(
            f"external block '{block.name}': period_s={p:g} s must be a positive integer multiple of "
            f"the master's macro step h={h_s:g} s"
        )
    return int(round(n))


def check_names(block: ExternalBlock, kind: str, names, allowed) -> None:
    """InputError naming the block, the unknown name and the allowed ones."""
    for n in names:
        if n not in allowed:
            raise InputError(
                f"external block '{block.name}': unknown {kind} '{n}'; allowed: {', '.join(sorted(allowed))}"
            )
