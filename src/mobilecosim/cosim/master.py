"""Co-simulation master: owns time (integer ticks) and every state array, and runs the compiled loop per chunk.

Components are described to the master by small data classes (:class:`EngineBlock`, :class:`CircuitBlock`): a
compiled kernel with the signature of ``docs/architecture.md``, its packed parameters, its initial state, the names
of its inputs, accumulators and recorded states. The wiring (which scenario profile drives which input) is data
(:class:`Profile` destinations), so that a component can be replaced by another with the same interface.

A shaft speed that leaves its range (stall below the driveline's minimum, over-speed above its maximum) is a
physical event, a result: the run stops at that tick and returns the record up to it with
:attr:`RunResult.event` set. A numerical failure (non-finite torque, a component's status code) is an error:
:class:`~mobilecosim.errors.SimulationError` naming time, component and state.

External (Python-side) blocks -- an FMU, a speed strategy -- are driven at their own communication step through
:mod:`mobilecosim.cosim.external`: ``Master.run(..., external=[block, ...])`` runs the compiled loop in chunks up
to the next exchange tick, exchanges named signals with the blocks there, and holds their outputs in the loop's
override slots (``kernel.EXT_*``). Without external blocks the loop runs per chunk exactly as before.
"""

from __future__ import annotations

import math
import time
from array import array
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import xarray as xr

from mobilecosim.control.governor import GP_UMAX, GP_UMIN, GS_I, Governor
from mobilecosim.cosim import kernel as K
from mobilecosim.cosim.external import BlockStopped, ExternalBlock, check_names, period_ticks, sequence_form
from mobilecosim.cosim.recorder import defer_dask_imports
from mobilecosim.errors import InputError, SimulationError
from mobilecosim.units import RPM_RAD_S

defer_dask_imports()  # the run's Dataset of NumPy arrays needs no dask (recorder.py)


@dataclass
class EngineBlock:
    """What the master needs of an engine model (all SI)."""

    fn: Callable  # engine_advance(state, p, tables, omega, fuel_kg, soi_rad, dt, dtheta_max, acc)
    p: np.ndarray
    tables: np.ndarray
    state: np.ndarray  # initial state (copied by the master)
    acc_names: list[str]  # names (with units) of the accumulator entries
    full_load_fuel_fn: Callable  # (tables, omega) -> kg per cylinder and cycle
    soi_fn: Callable  # (tables, omega) -> SOI [rad BTDC]
    status_index: int = -1
    ca_step_rad: float = np.deg2rad(1.0)
    name: str = "engine"
    state_names: list[str] = field(default_factory=list)  # names of the state entries (engine.<name> signals)


@dataclass
class CircuitBlock:
    """What the master needs of a hydraulic circuit model (all SI)."""

    fn: Callable  # circuit_advance(x, p, tables, omega, u, dt, n_steps, acc)
    p: np.ndarray
    tables: np.ndarray
    state: np.ndarray
    u: np.ndarray  # default inputs
    input_index: dict[str, int]  # input name -> index in u
    # recorded states: (raw column name in SI, state index, Dataset name, scale raw -> Dataset, Dataset unit)
    record: list[tuple[str, int, str, float, str]] = field(default_factory=list)
    acc_names: list[str] = field(default_factory=list)
    status_index: int = -1
    n_sub: int = 20  # hydraulic steps per master tick (its own step is h / n_sub)
    state_names: list[str] = field(default_factory=list)
    name: str = "hydraulics"
    # other names an external block may write an input under: alias -> (input name, factor to the input's unit)
    input_alias: dict[str, tuple[str, float]] = field(default_factory=dict)
    native: bool = True  # False: a stand-in (null kernel) whose pump torque an external block provides
    # the input that carries the governor's effective target speed [rad/s] to the circuit (the under-speed
    # threshold follows it): the master writes it, from the target-speed profile or the block that writes
    # target_speed_rad_s; nothing else may (Master.run refuses a profile or a block that writes it)
    target_input: str | None = None


@dataclass
class Profile:
    """A piecewise-linear input profile in SI: times [s], values [SI unit of the destination]."""

    t: np.ndarray
    v: np.ndarray
    dest: int


def pack_profiles(profiles: list[Profile]):
    """Pack profiles into the padded arrays the compiled loop reads."""
    if not profiles:
        profiles = [Profile(np.array([0.0]), np.array([0.0]), K.DEST_EXT_TORQUE)]
    n = max(p.t.size for p in profiles)
    pt = np.zeros((len(profiles), n))
    pv = np.zeros((len(profiles), n))
    pn = np.zeros(len(profiles), dtype=np.int64)
    pd = np.zeros(len(profiles), dtype=np.int64)
    for i, p in enumerate(profiles):
        m = p.t.size
        pt[i, :m], pv[i, :m], pn[i], pd[i] = p.t, p.v, m, p.dest
        pt[i, m:], pv[i, m:] = p.t[-1], p.v[-1]
    return pt, pv, pn, pd


def with_target_mirror(profiles: list[Profile], dest: int, name: str) -> list[Profile]:
    """``profiles`` with a copy of each target-speed profile (``DEST_TARGET_SPEED``) right after it, sent to the
    circuit input destination ``dest`` (the circuit's ``target_input``, named ``name``): the circuit sees the
    governor's target, one path. A profile that writes ``dest`` itself is refused (InputError)."""
    out: list[Profile] = []
    for p in profiles:
        if p.dest == dest:
            raise InputError(
                f"a profile writes the circuit input {name}: the master sets it from the target-speed profile "
                f"(give target_speed_rpm)"
            )
        out.append(p)
        if p.dest == K.DEST_TARGET_SPEED:
            out.append(Profile(p.t, p.v, dest))
    return out


@dataclass(frozen=True)
class PhysicalEvent:
    """What ended a run early: ``kind`` 'stall' (shaft speed below the minimum), 'over_speed' (above the maximum),
    or 'external_stop' (an external block ended it, e.g. an FMU that returned fmi2Discard: ``block`` names it,
    ``limit_rpm`` is None). ``time_s``: when [s]; ``speed_rpm``: the shaft speed then."""

    kind: str
    time_s: float
    speed_rpm: float
    limit_rpm: float | None
    message: str
    block: str = ""

    def to_dict(self) -> dict:
        """Plain dict (JSON, NetCDF attributes); ``limit_rpm`` and ``block`` only where they apply."""
        d = {
            "kind": self.kind,
            "time_s": self.time_s,
            "speed_rpm": self.speed_rpm,
            "limit_rpm": self.limit_rpm,
            "message": self.message,
        }
        if d["limit_rpm"] is None:
            del d["limit_rpm"]
        if self.block:
            d["block"] = self.block
        return d


# signals of the last tick (recorded row k-1), by name -> record column
_LAST_TICK_SIGNALS = {
    "rack_1": K.RC_RACK,
    "fuel_kg_per_cyl_cycle": K.RC_FUEL_KG,
    "soi_rad_btdc": K.RC_SOI_RAD,
    "engine_torque_Nm": K.RC_T_ENG,
    "pump_torque_Nm": K.RC_T_PUMP,
}
# output destinations of external blocks -> override slot (kernel.EXT_*, before the hydraulic inputs)
FIXED_DESTINATIONS = {
    "target_speed_rad_s": K.EXT_TARGET_SPEED,
    "external_torque_Nm": K.EXT_EXT_TORQUE,
    "rack_1": K.EXT_RACK,
    "soi_rad_btdc": K.EXT_SOI,
    "pump_torque_Nm": K.EXT_PUMP_TORQUE,
}
# master accumulators -> Dataset attribute (kernel.MA_*)
MASTER_ACC_ATTRS = {
    "shaft_work_engine_J": K.MA_W_ENGINE,
    "shaft_work_pump_J": K.MA_W_PUMP,
    "shaft_work_external_J": K.MA_W_EXT,
    "shaft_momentum_residual_N_m_s": K.MA_KE_RESID,
}


class ExternalWiring:
    """Resolves the names of external blocks against one master run and exchanges values at exchange ticks.

    Holds the override arrays the compiled loop reads (``ext_v``, ``ext_on``) and the per-tick record of every
    block's held outputs. Built by :meth:`Master.run` (which starts the blocks unless its caller has, with
    ``external_started``)."""

    def __init__(
        self,
        master: "Master",
        blocks: Sequence[ExternalBlock],
        n_u: int,
        h_u_names: dict[str, int],
        h_alias: dict[str, tuple[str, float]],
        h_state_names: list[str],
        e_state_names: list[str],
        native_circuit: bool,
        h_acc_names: Sequence[str] = (),
        target_input: str | None = None,
    ):
        self.blocks = list(blocks)
        self.h = master.h
        self.rack_lim = (master.gov_p[GP_UMIN], master.gov_p[GP_UMAX])
        self.periods = [period_ticks(b, self.h) for b in self.blocks]
        self.ext_v = np.zeros(K.EXT_HYD_U0 + n_u)
        self.ext_on = np.zeros(K.EXT_HYD_U0 + n_u, dtype=np.int64)
        dest = {k: (v, 1.0) for k, v in FIXED_DESTINATIONS.items()}
        for name, j in h_u_names.items():
            dest[name] = (K.EXT_HYD_U0 + j, 1.0)
        for alias, (target, factor) in h_alias.items():
            dest[alias] = (dest[target][0], float(factor))
        self.u_names = dict(h_u_names)
        self.u_alias = {a: (h_u_names[t], float(f)) for a, (t, f) in h_alias.items()}
        self.h_state = {f"circuit.{n}": i for i, n in enumerate(h_state_names)}
        self.e_state = {f"engine.{n}": i for i, n in enumerate(e_state_names)}
        self.h_acc = {f"circuit_acc.{n}": i for i, n in enumerate(h_acc_names)}
        names = set(self.block_names())
        if len(names) != len(self.blocks):
            raise InputError(f"external blocks need distinct names, got {self.block_names()}")
        owner: dict[int, str] = {}
        self.writes: list[list[tuple[str, int, float]]] = []
        held_names = [f"{b.name}.{o}" for b in self.blocks for o in b.outputs]
        allowed_in = [
            "time_s",
            "speed_rad_s",
            "target_speed_rad_s",
            "external_torque_Nm",
            *_LAST_TICK_SIGNALS,
            *self.u_names,
            *self.u_alias,
            *self.h_state,
            *self.e_state,
            *self.h_acc,
            *held_names,
        ]
        self.rec_names: list[str] = []
        self.rec_units: list[str] = []  # unit labels of the recorded values (a block's record_units, or "SI")
        for b in self.blocks:
            check_names(b, "input signal", b.inputs, allowed_in)
            check_names(b, "output destination", b.outputs, dest)
            if target_input is not None and target_input in b.outputs:
                raise InputError(
                    f"external block '{b.name}' writes {target_input}: the master sets that circuit input from "
                    f"the governor's target speed; write target_speed_rad_s"
                )
            w = []
            for o in b.outputs:
                slot, factor = dest[o]
                if slot in owner:
                    raise InputError(
                        f"external blocks '{owner[slot]}' and '{b.name}' both write '{o}' (the same destination)"
                    )
                if slot == K.EXT_PUMP_TORQUE and native_circuit:
                    raise InputError(
                        f"external block '{b.name}' writes pump_torque_Nm (a whole circuit): run it "
                        f"without the native circuit"
                    )
                owner[slot] = b.name
                self.ext_on[slot] = 1
                w.append((o, slot, factor))
                if o == "target_speed_rad_s" and target_input is not None:
                    # the circuit sees the same target as the governor (one path, see CircuitBlock.target_input)
                    mirror = K.EXT_HYD_U0 + h_u_names[target_input]
                    owner[mirror] = b.name
                    self.ext_on[mirror] = 1
                    w.append((o, mirror, 1.0))
            self.writes.append(w)
            self.rec_names += [f"ext_{b.name}_{n}" for n in (*b.outputs, *getattr(b, "record", ()))]
            units = getattr(b, "record_units", None) or {}
            self.rec_units += [units.get(n, "SI") for n in (*b.outputs, *getattr(b, "record", ()))]
        self.held = {n: 0.0 for n in held_names}
        self.rec_now = [0.0] * len(self.rec_names)  # every block's returned values as held now
        # the record of the held values: the row after each exchange_at and its tick (see held_record), in flat
        # arrays of C doubles / integers (per-exchange lists would be objects the cyclic garbage collector scans)
        self.row_ticks = array("q")
        self.rows = array("d")
        # per block, fixed for the run: the names it returns (outputs, then record), their first record column,
        # and per output its slot, factor and held-signal name (exchange_at does no name building per exchange)
        self._returns: list[tuple[str, ...]] = []
        self._rec_col: list[int] = []
        self._held_writes: list[list[tuple[int, int, float, bool, str]]] = []
        c = 0
        for b, w in zip(self.blocks, self.writes):
            names = (*b.outputs, *getattr(b, "record", ()))
            self._returns.append(names)
            self._rec_col.append(c)
            # (index in names, slot, factor, clip to the rack limits, held-signal name)
            self._held_writes.append(
                [(names.index(o), slot, factor, slot == K.EXT_RACK, f"{b.name}.{o}") for o, slot, factor in w]
            )
            c += len(names)
        self._readers: list[list[Callable[[int, float], float]]] | None = None
        # blocks with the sequence form of step (external.py): inputs and returns in the order of the names
        self._seq = [sequence_form(b) for b in self.blocks]
        # one period for every block (the cycle run's operator and strategy): every block is due at each exchange
        self._one_period = self.periods[0] if self.periods and len(set(self.periods)) == 1 else 0
        self._all = list(range(len(self.blocks)))

    def block_names(self) -> list[str]:
        return [b.name for b in self.blocks]

    def next_exchange(self, k: int) -> int:
        """The first exchange tick > k of any block (or a very large number without blocks)."""
        if self._one_period:
            return ((k // self._one_period) + 1) * self._one_period
        return min(((k // p) + 1) * p for p in self.periods) if self.blocks else 1 << 62

    def bind(
        self,
        t0_s: float,
        pt,
        pv,
        pn,
        pd,
        h_u: np.ndarray,
        h_x: np.ndarray,
        e_state: np.ndarray,
        h_acc: np.ndarray,
        shaft: np.ndarray,
        rec: np.ndarray,
        start_last: dict[str, float],
    ) -> None:
        """Readers of the blocks' inputs for :meth:`exchange_at`, on the arrays the compiled loop updates in place
        (profiles, circuit inputs, states, accumulators, shaft, the raw record; ``start_last``: the last-tick
        signals at tick 0). Each reader gives the value of its signal at tick k, time t: the profile value as the
        loop will apply it, unless another block's held output overrides it (a block that writes the signal it
        reads, a pass-through, gets the value without its own output); reading only what the name needs (the blocks
        of a cycle run read 5 signals of the ~40 there are)."""
        on, ev = self.ext_on, self.ext_v
        last_prof: dict[int, int] = {}  # destination -> the profile that writes it (the last one wins)
        for i in range(pn.size):
            last_prof[int(pd[i])] = i

        def overridden(slot: int, dest: int, default, own: frozenset):
            """The value that applies in the tick: the held output, else the profile at t, else the default; for
            the block that writes the slot itself (a pass-through) the value without its output."""
            if on[slot] and slot not in own:
                return lambda k, t: float(ev[slot])
            if dest in last_prof:
                i = last_prof[dest]
                ti, vi, ni = pt[i], pv[i], pn[i]
                return lambda k, t: float(K.interp_profile(ti, vi, ni, t))
            return default

        def element(arr: np.ndarray, i: int, name: str):
            if i < arr.size:
                return lambda k, t: float(arr[i])

            def missing(k, t):
                raise KeyError(name)

            return missing

        def reader(name: str, own: frozenset):
            # where names coincide, the first source in this order wins: held outputs, circuit accumulators,
            # engine states, circuit states, circuit inputs (aliases over names), last-tick signals, the fixed ones
            if name in self.held:
                held = self.held
                return lambda k, t: held[name]
            if name in self.h_acc:
                return element(h_acc, self.h_acc[name], name)
            if name in self.e_state:
                return element(e_state, self.e_state[name], name)
            if name in self.h_state:
                return element(h_x, self.h_state[name], name)
            if name in self.u_alias or name in self.u_names:
                j, f = self.u_alias[name] if name in self.u_alias else (self.u_names[name], None)
                if j >= h_u.size:
                    return element(h_u, j, name)
                r = overridden(K.EXT_HYD_U0 + j, K.DEST_HYD_U0 + j, element(h_u, j, name), own)
                if f is None:
                    return r
                return lambda k, t: r(k, t) / f
            if name in _LAST_TICK_SIGNALS:
                c, v0 = _LAST_TICK_SIGNALS[name], start_last[name]
                return lambda k, t: v0 if k == 0 else float(rec[k - 1, c])
            if name == "external_torque_Nm":
                return overridden(K.EXT_EXT_TORQUE, K.DEST_EXT_TORQUE, lambda k, t: 0.0, own)
            if name == "target_speed_rad_s":
                return overridden(K.EXT_TARGET_SPEED, K.DEST_TARGET_SPEED, lambda k, t: 0.0, own)
            if name == "speed_rad_s":
                return lambda k, t: float(shaft[0])
            if name == "time_s":
                return lambda k, t: t
            return element(np.zeros(0), 0, name)  # not a signal (check_names has refused it already)

        self._t0 = float(t0_s)
        self._input_names = [tuple(b.inputs) for b in self.blocks]
        self._readers = [
            [reader(n, frozenset(slot for _o, slot, _f in w)) for n in b.inputs]
            for b, w in zip(self.blocks, self.writes)
        ]

    def start_values(self, i: int) -> dict[str, float]:
        """Block ``i``'s inputs at the run start (tick 0, through :meth:`bind`'s readers), for its ``start``; a
        name with no value there (an input beyond the circuit's inputs) is left out."""
        out = {}
        for name, r in zip(self._input_names[i], self._readers[i]):
            try:
                out[name] = r(0, self._t0)
            except KeyError:
                pass
        return out

    def exchange_at(self, k: int) -> None:
        """Exchange at tick k (a tick :meth:`next_exchange` gave), the signals read through :meth:`bind`'s
        readers: every block due at k first gets its inputs (all read before any block steps), then the
        blocks step in order and their outputs go to the override slots; the row of held values is logged for
        :meth:`held_record`."""
        t = self._t0 + k * self.h
        due = self._all if self._one_period else [i for i, p in enumerate(self.periods) if k % p == 0]
        readers, seq = self._readers, self._seq
        inputs = [[r(k, t) for r in readers[i]] for i in due]
        rec_now, ext_v, held = self.rec_now, self.ext_v, self.held
        isfinite = math.isfinite
        for i, values in zip(due, inputs):
            b = self.blocks[i]
            names = self._returns[i]
            if seq[i] is not None:
                vals = list(map(float, seq[i](t, values)))
                if len(vals) != len(names):
                    raise SimulationError(
                        f"t={t:.4f} s: external block '{b.name}' returned {len(vals)} values for "
                        f"{len(names)} names ({', '.join(names)})"
                    )
                if not all(map(isfinite, vals)):
                    self._bad_output(b, names, dict(zip(names, vals)), t)
            else:
                out = b.step(t, dict(zip(self._input_names[i], values)))
                try:
                    vals = [float(out[n]) for n in names]
                except KeyError:
                    vals = []
                if len(vals) != len(names) or not all(map(isfinite, vals)):
                    self._bad_output(b, names, out, t)
            c = self._rec_col[i]
            rec_now[c : c + len(vals)] = vals
            for j, slot, factor, clip, key in self._held_writes[i]:
                v = vals[j]
                x = v * factor
                if clip:
                    x = min(max(x, self.rack_lim[0]), self.rack_lim[1])
                ext_v[slot] = x
                held[key] = v
        self.row_ticks.append(k)
        self.rows.extend(rec_now)

    @staticmethod
    def _bad_output(b: ExternalBlock, names, out, t: float) -> None:
        for name in names:
            if name not in out:
                raise SimulationError(f"t={t:.4f} s: external block '{b.name}' returned no value for '{name}'")
            v = float(out[name])
            if not math.isfinite(v):
                raise SimulationError(f"t={t:.4f} s: external block '{b.name}' output '{name}' = {v!r} is not finite")

    def held_record(self, n_ticks: int) -> np.ndarray:
        """The blocks' held values per tick for ticks 0..n_ticks-1 (rows x ``rec_names``): at each tick the row
        of the last :meth:`exchange_at` at or before it (zeros before the first one)."""
        n_rec = len(self.rec_names)
        if not self.row_ticks or not n_rec or n_ticks == 0:
            return np.zeros((n_ticks, n_rec))
        rows = np.vstack([np.zeros(n_rec), np.frombuffer(self.rows, dtype=float).reshape(-1, n_rec)])
        idx = np.searchsorted(np.frombuffer(self.row_ticks, dtype=np.int64), np.arange(n_ticks), side="right")
        return rows[idx]


@dataclass
class RunResult:
    """Outcome of :meth:`Master.run`: the recorded Dataset, the final state, timings and the physical event (None
    when the run completed)."""

    data: xr.Dataset
    wall_s: float
    status: int
    message: str = ""
    event: PhysicalEvent | None = None

    @property
    def rec(self) -> np.ndarray:
        """The raw record (rows = ticks, columns as ``columns``: the loop's columns, then the external blocks'
        held values), joined on first use (most callers read ``data``)."""
        if getattr(self, "_rec", None) is None:
            parts = self._rec_parts
            self._rec = parts[0] if len(parts) == 1 else np.hstack(parts)
        return self._rec

    @property
    def completed(self) -> bool:
        """True when the run reached its end (no stall or over-speed)."""
        return self.event is None

    def raise_on_event(self) -> "RunResult":
        """For callers that treat a stall or over-speed as a failure: raise SimulationError with its message."""
        if self.event is not None:
            raise SimulationError(self.event.message)
        return self


class Master:
    """Multi-rate fixed-step master. ``h`` is the macro (engine/ECU) step; the circuit takes ``n_sub`` steps per
    tick."""

    def __init__(
        self,
        engine: EngineBlock,
        circuit: CircuitBlock | None,
        governor_p: np.ndarray,
        shaft_inertia_kg_m2: float,
        speed_limits_rpm: tuple[float, float],
        h_s: float = 2.0e-3,
        pump_drive_ratio: float = 1.0,
    ):
        if h_s <= 0:
            raise InputError(f"macro step h_s={h_s} must be > 0")
        self.engine = engine
        self.circuit = circuit
        self.gov_p = np.asarray(governor_p, dtype=float)
        self.h = float(h_s)
        self.shaft_p = np.zeros(K.SP_SIZE)
        self.shaft_p[K.SP_J] = shaft_inertia_kg_m2
        self.shaft_p[K.SP_OMEGA_MIN] = speed_limits_rpm[0] * RPM_RAD_S
        self.shaft_p[K.SP_OMEGA_MAX] = speed_limits_rpm[1] * RPM_RAD_S
        self.shaft_p[K.SP_RATIO] = pump_drive_ratio  # pump speed / engine speed (circuit sees ratio * omega)

    def run(
        self,
        duration_s: float,
        omega0_rad_s: float,
        profiles: list[Profile],
        *,
        rack0: float,
        chunk_ticks: int = 500,
        progress: Callable[[int, int], None] | None = None,
        stop: Callable[[np.ndarray, dict], bool] | None = None,
        t0_s: float = 0.0,
        state: dict | None = None,
        omega_history_rad_s: float | None = None,
        as_dataset: bool = True,
        external: Sequence[ExternalBlock] = (),
        external_started: bool = False,
        until: Callable[[], bool] | None = None,
    ) -> RunResult:
        """Run ``duration_s`` of physical time from the given start; returns the recorded signals.

        ``stop(rec_so_far, columns)`` is called after each chunk with the raw record (rows = ticks) and the column
        index of every signal name; returning True ends the run early (e.g. steady state reached).
        ``as_dataset=False`` skips building the xarray Dataset (``RunResult.data`` is None; use ``rec``/``columns``).
        ``state`` may carry arrays from a previous run to continue it (keys as in ``RunResult.final_state``).
        ``omega_history_rad_s``: the mean speed the governor's speed history is filled with (steady running before
        the start); default ``omega0_rad_s``.
        A stall or over-speed ends the run at that tick: the record holds the ticks up to and including it and
        ``RunResult.event`` says what and when; so does an external block that ends the run
        (:class:`~mobilecosim.cosim.external.BlockStopped`, event 'external_stop': the record holds the ticks
        before that exchange). Numerical failures raise SimulationError.
        ``external``: blocks driven at their own period (:mod:`mobilecosim.cosim.external`); their held outputs are
        recorded as ``ext_<block>_<name>`` columns/variables. ``external_started``: the caller has already called
        each block's ``start`` (otherwise the master does, with the signals at the start).
        ``until()``: asked after every exchange of the external blocks; True ends the run at that exchange tick
        (e.g. a virtual operator that has finished its cycle), without looking at the record.
        """
        n_total = int(round(duration_s / self.h))
        if n_total < 1:
            raise InputError(f"duration_s={duration_s} is shorter than one macro step h={self.h} s")
        eng, cir = self.engine, self.circuit
        st = state or {}
        e_state = np.array(st.get("engine", eng.state), dtype=float)
        e_acc = np.zeros(len(eng.acc_names))
        target_j = cir.input_index.get(cir.target_input) if cir is not None and cir.target_input else None
        if target_j is not None:
            profiles = with_target_mirror(profiles, K.DEST_HYD_U0 + target_j, cir.target_input)
        pt, pv, pn, pd = pack_profiles(profiles)
        if cir is None:
            # profiles may still address hydraulic inputs: u must hold every entry they write
            n_u = max([int(d) - K.DEST_HYD_U0 + 1 for d in pd if d >= K.DEST_HYD_U0] + [1])
            h_fn, h_x, h_p, h_tab, h_u, h_acc, h_stat, n_sub = (
                K.null_circuit,
                np.zeros(1),
                np.zeros(1),
                np.zeros(1),
                np.zeros(n_u),
                np.zeros(1),
                -1,
                1,
            )
            rec_idx = np.zeros(0, dtype=np.int64)
            rec_sig: list[tuple[str, int, str, float, str]] = []
            h_names: list[str] = []
        else:
            h_fn, h_p, h_tab = cir.fn, cir.p, cir.tables
            h_x = np.array(st.get("circuit", cir.state), dtype=float)
            h_u = np.array(cir.u, dtype=float)
            h_acc = np.zeros(max(1, len(cir.acc_names)))
            h_stat, n_sub = cir.status_index, cir.n_sub
            rec_sig = cir.record
            rec_idx = np.array([r[1] for r in rec_sig], dtype=np.int64)
            h_names = cir.acc_names
        gov_s = (
            np.array(st["governor"], dtype=float)
            if "governor" in st
            else Governor.initial_state(
                rack0, omega0_rad_s if omega_history_rad_s is None else omega_history_rad_s, self.h
            )
        )
        shaft = np.array(st.get("shaft", [omega0_rad_s]), dtype=float)
        m_acc = np.zeros(K.MA_SIZE)
        n_cols = K.RC_FIXED + rec_idx.size + e_acc.size + h_acc.size
        rec = np.empty((n_total, n_cols))
        columns = self.columns(rec_sig, eng.acc_names, h_names)
        wiring = ExternalWiring(
            self,
            external,
            h_u.size,
            cir.input_index if cir else {},
            cir.input_alias if cir else {},
            cir.state_names if cir else [],
            eng.state_names,
            cir is not None and cir.native,
            cir.acc_names if cir else (),
            target_input=cir.target_input if cir is not None and target_j is not None else None,
        )
        n_ext = len(wiring.rec_names)
        for j, name in enumerate(wiring.rec_names):
            columns[name] = n_cols + j
        # the governor output at zero error (its integrator, clipped): the rack of the start
        rack_start = float(min(max(gov_s[GS_I], self.gov_p[GP_UMIN]), self.gov_p[GP_UMAX]))
        start_last = {
            "rack_1": rack_start,
            "fuel_kg_per_cyl_cycle": 0.0,
            "soi_rad_btdc": 0.0,
            "engine_torque_Nm": 0.0,
            "pump_torque_Nm": 0.0,
        }

        wiring.bind(t0_s, pt, pv, pn, pd, h_u, h_x, e_state, h_acc, shaft, rec, start_last)
        if not external_started:
            for i, b in enumerate(wiring.blocks):
                b.start(t0_s, wiring.start_values(i))
        from mobilecosim.cosim import native

        fixed = native.is_native(eng.fn, h_fn, eng.full_load_fuel_fn, eng.soi_fn)  # cached specialisation
        k, status, row = 0, K.ST_OK, 0
        wall0 = time.perf_counter()
        ended = False
        stopped: BlockStopped | None = None
        k_next = wiring.next_exchange(k - 1)  # the next exchange tick (k itself when k is one)
        while k < n_total and not ended:
            k_report = min(k + chunk_ticks, n_total)
            while k < k_report:
                if k == k_next:
                    try:
                        wiring.exchange_at(k)
                    except BlockStopped as exc:
                        if k == 0:
                            raise SimulationError(f"{exc} (at its first step: nothing was simulated)") from None
                        stopped, ended = exc, True
                        break
                    k_next = wiring.next_exchange(k)
                    if until is not None and until():
                        ended = True
                        break
                n = min(k_report, k_next) - k
                eng_args = (e_state, eng.p, eng.tables, e_acc, eng.status_index)
                hyd_args = (h_x, h_p, h_tab, h_u, h_acc, h_stat)
                tail = (gov_s, self.gov_p, shaft, self.shaft_p, pt, pv, pn, pd, t0_s, k, n, self.h, n_sub)
                tail += (eng.ca_step_rad, rec_idx, rec[k : k + n], m_acc, wiring.ext_v, wiring.ext_on)
                if fixed:  # the built-in kernels, inlined into one compiled loop
                    status, row = native.run_ticks_native(*eng_args, *hyd_args, *tail)
                else:
                    status, row = K.run_ticks(
                        eng.fn, *eng_args, h_fn, *hyd_args, eng.full_load_fuel_fn, eng.soi_fn, *tail
                    )
                if status != K.ST_OK:
                    k += row + 1
                    break
                k += n
            if status != K.ST_OK or ended:
                break
            if progress is not None:
                progress(k, n_total)
            if stop is not None and stop(
                rec[:k] if not n_ext else np.hstack([rec[:k], wiring.held_record(k)]), columns
            ):
                break
        ext_rec = wiring.held_record(k)  # the held outputs per tick, from the rows logged at the exchanges
        wall = time.perf_counter() - wall0
        ds = None
        if as_dataset:
            # the held outputs go into the Dataset as it is built (an assignment per variable merged it each time)
            held_vars = {
                name: (
                    "time_s",
                    ext_rec[:, j].copy(),
                    {"units": wiring.rec_units[j], "long_name": "external block value held over the tick"},
                )
                for j, name in enumerate(wiring.rec_names)
            }
            ds = self._dataset(rec[:k], rec_sig, eng.acc_names, h_names, m_acc, held_vars)
            ds.attrs["wall_s"] = wall
            ds.attrs["realtime_ratio"] = wall / max(k * self.h, 1e-300)
        final = {"engine": e_state, "circuit": h_x, "governor": gov_s, "shaft": shaft}
        msg = ""
        event = None
        if status != K.ST_OK:
            t_fail = float(rec[k - 1, K.RC_T])
            msg = self._failure_message(status, t_fail, rec[k - 1], shaft[0], h_x, rec_sig)
            if status != K.ST_SHAFT_RANGE:
                raise SimulationError(msg)
            event = self._shaft_event(t_fail, shaft[0], msg)
        elif stopped is not None:
            msg = str(stopped)
            event = PhysicalEvent(
                "external_stop", stopped.time_s, float(shaft[0] / RPM_RAD_S), None, msg, stopped.block
            )
        if event is not None and ds is not None:
            ds.attrs.update({f"event_{k_}": v for k_, v in event.to_dict().items()})
        res = RunResult(ds, wall, status, msg, event)
        res.final_state = final  # type: ignore[attr-defined]
        res._rec_parts = (rec[:k], ext_rec) if n_ext else (rec[:k],)  # res.rec joins them when asked
        res.columns, res.m_acc = columns, m_acc  # type: ignore[attr-defined]
        return res

    @staticmethod
    def columns(rec_sig, e_names, h_names) -> dict[str, int]:
        """Column index of every recorded signal (fixed columns, circuit states, engine acc, hydraulic acc)."""
        cols = {
            "t": K.RC_T,
            "omega": K.RC_OMEGA,
            "omega_target": K.RC_OMEGA_TARGET,
            "rack": K.RC_RACK,
            "fuel_kg": K.RC_FUEL_KG,
            "soi_rad": K.RC_SOI_RAD,
            "torque_engine": K.RC_T_ENG,
            "torque_pump": K.RC_T_PUMP,
            "torque_ext": K.RC_T_EXT,
        }
        c = K.RC_FIXED
        for name, *_ in rec_sig:
            cols[name] = c
            c += 1
        for name in e_names:
            cols[f"engine_acc_{name}"] = c
            c += 1
        for name in h_names:
            cols[f"hyd_acc_{name}"] = c
            c += 1
        return cols

    def _shaft_event(self, t: float, omega: float, msg: str) -> PhysicalEvent:
        lo = self.shaft_p[K.SP_OMEGA_MIN] / RPM_RAD_S
        hi = self.shaft_p[K.SP_OMEGA_MAX] / RPM_RAD_S
        n = omega / RPM_RAD_S
        kind, limit = ("stall", lo) if n < lo else ("over_speed", hi)
        return PhysicalEvent(kind, float(t), float(n), float(limit), f"{kind.replace('_', '-')}: {msg}")

    def _failure_message(self, status, t, row, omega, h_x, rec_sig) -> str:
        if status == K.ST_SHAFT_RANGE:
            return (
                f"t={t:.4f} s: component 'shaft', state 'speed' = {omega / RPM_RAD_S:.1f} r/min left its range "
                f"[{self.shaft_p[K.SP_OMEGA_MIN] / RPM_RAD_S:g}, {self.shaft_p[K.SP_OMEGA_MAX] / RPM_RAD_S:g}] r/min"
            )
        if status in (K.ST_ENGINE_NONFINITE, K.ST_ENGINE_STATUS):
            return (
                f"t={t:.4f} s: component 'engine' failed (status {status}); torque={row[K.RC_T_ENG]!r} N m, "
                f"speed={row[K.RC_OMEGA] / RPM_RAD_S:.1f} r/min, fuel={row[K.RC_FUEL_KG] * 1e6:.2f} mg/cycle"
            )
        names = self.circuit.state_names if self.circuit is not None else []
        bad = [f"{names[i] if i < len(names) else i}={v!r}" for i, v in enumerate(h_x) if not np.isfinite(v)]
        return (
            f"t={t:.4f} s: component 'hydraulics' failed (status {status}); "
            f"non-finite states: {', '.join(bad) or 'none'}; states: "
            + ", ".join(f"{names[i] if i < len(names) else i}={v:.6g}" for i, v in enumerate(h_x))
        )

    def _dataset(self, rec: np.ndarray, rec_sig, e_names, h_names, m_acc, extra: dict | None = None) -> xr.Dataset:
        t = rec[:, K.RC_T]
        coords = {"time_s": ("time_s", t, {"units": "s"})}
        dv = {
            "speed_rpm": (rec[:, K.RC_OMEGA] / RPM_RAD_S, "r/min", "shaft speed at the start of the tick"),
            "target_speed_rpm": (rec[:, K.RC_OMEGA_TARGET] / RPM_RAD_S, "r/min", "governor target speed"),
            "rack_1": (rec[:, K.RC_RACK], "1", "governor output, fraction of full-load fuel"),
            "fuel_mg_per_cycle": (rec[:, K.RC_FUEL_KG] * 1e6, "mg", "injected fuel per cylinder and cycle"),
            "soi_deg_btdc": (np.rad2deg(rec[:, K.RC_SOI_RAD]), "deg CA", "start of injection before TDC"),
            "engine_torque_Nm": (rec[:, K.RC_T_ENG], "N m", "mean engine brake torque over the tick"),
            "pump_torque_Nm": (rec[:, K.RC_T_PUMP], "N m", "mean pump shaft torque over the tick"),
            "external_torque_Nm": (rec[:, K.RC_T_EXT], "N m", "external load torque"),
        }
        c = K.RC_FIXED
        for _raw, _idx, name, scale, unit in rec_sig:
            dv[name] = (rec[:, c] * scale, unit, f"circuit state, scaled to {unit}")
            c += 1
        for name in e_names:
            dv[f"engine_acc_{name}"] = (rec[:, c], "", "engine accumulator (cumulative from run start)")
            c += 1
        for name in h_names:
            dv[f"hyd_acc_{name}"] = (rec[:, c], "", "hydraulic accumulator (cumulative from run start)")
            c += 1
        data = {k: ("time_s", v, {"units": u, "long_name": d}) for k, (v, u, d) in dv.items()}
        data.update(extra or {})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({"h_s": self.h, **{a: m_acc[i] for a, i in MASTER_ACC_ATTRS.items()}})
        return ds
