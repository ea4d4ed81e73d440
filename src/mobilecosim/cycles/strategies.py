"""Engine-speed strategies: what sets the governor's target speed while the machine works (docs/cycles.md).

One interface: a strategy is called at its ECU period with :class:`StrategyInputs` (time, the operator's demanded
flow, the measured shaft speed, the measured load-sensing pressure; SI) and returns the governor's target speed
[rad/s]. Any Python callable ``fn(inputs) -> target_speed_rad_s`` is a strategy (:class:`CallableStrategy`);
the shipped ones are classes with named parameters in engineering units, addressable as ``NAME[:PARAMS]``
(:func:`parse_strategy`): ``constant:2200``, ``auto_idle:delay_s=4,idle_rpm=1000``.

Shipped: ``constant`` (any speed), ``eco`` (a lower constant speed and a pump power limit), ``auto_idle`` (idle
speed after a delay without demand, back at a set rate when a lever moves), ``map_based`` (the speed of least fuel
for the current demand, from the steady study's fast path on the machine: engine map + algebraic circuit, with a
torque reserve and a rate limit), ``feed_forward`` (the speed the demanded flow needs, from the lever demand, before
the pressure arrives), ``bound_rule`` (feed_forward's law with coefficients fitted to the bound's optimal
trajectories); ``schedule:FILE`` follows a time-indexed speed table.

A strategy may also ask for a pump power limit (``pump_power_limit_W``): the block writes the pump's torque limit
P / omega when the machine's circuit has the input ``pump_torque_limit_Nm`` (the pump control's power limiter).
"""

from __future__ import annotations

import inspect
import json
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from mobilecosim.cosim.external import ExternalBlock
from mobilecosim.errors import InputError
from mobilecosim.units import BAR_PA, KW_W, L_MIN_M3_S, RPM_RAD_S

ECU_PERIOD_S = 0.01  # ECU-like rate, 10-20 ms
TORQUE_LIMIT_INPUT = "pump_torque_limit_Nm"  # the pump control's limiter (<= 0: off)
UNDERSPEED_INPUT = "underspeed_cut_on_1"  # the engine-speed-sensing displacement cut (1 on / 0 off)


@dataclass(frozen=True)
class StrategyInputs:
    """What a strategy sees at an ECU step (SI): time [s], the operator's demanded flow (sum of the sections)
    [m^3/s], the measured shaft speed [rad/s], the measured load-sensing pressure [Pa]."""

    time_s: float
    demand_flow_m3_s: float
    speed_rad_s: float
    p_load_Pa: float


class Strategy:
    """Base class: ``__call__(inputs) -> target speed [rad/s]``; ``prepare(system)`` once before a run (tables,
    limits); ``reset()`` before each run; ``spec`` the ``NAME:PARAMS`` text; ``params`` the parameters."""

    name = "strategy"
    period_s = ECU_PERIOD_S
    pump_power_limit_W: float | None = None

    def __init__(self, **params):
        self.params = params

    @property
    def spec(self) -> str:
        if not self.params:
            return self.name
        return self.name + ":" + ",".join(f"{k}={_fmt(v)}" for k, v in self.params.items())

    def prepare(self, system) -> None:
        """Called once with the coupled system the strategy will run on."""
        lo, hi = system.engine.speed_range_rpm
        self.speed_lo_rad_s, self.speed_hi_rad_s = lo * RPM_RAD_S, hi * RPM_RAD_S
        for k, v in self.params.items():
            if k.endswith("_rpm") and not (lo <= v <= hi):
                raise InputError(
                    f"strategy {self.spec}: {k}={v:g} r/min outside the engine's speed range [{lo:g}, {hi:g}] r/min",
                    key=k,
                    value=v,
                )

    def reset(self) -> None:
        """Called at the start of each run."""

    def start_speed_rad_s(self, inputs: StrategyInputs) -> float:
        """The target speed at the start of the run (the steady start's speed)."""
        return self(inputs)

    def __call__(self, inputs: StrategyInputs) -> float:
        raise NotImplementedError


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


class Constant(Strategy):
    """Constant target speed ``speed_rpm`` (any value in the engine's range)."""

    name = "constant"

    def __init__(self, speed_rpm: float = 2200.0):
        super().__init__(speed_rpm=float(speed_rpm))

    def __call__(self, inputs):
        return self.params["speed_rpm"] * RPM_RAD_S


class Eco(Strategy):
    """ECO work mode: a lower constant speed ``speed_rpm`` and a pump power limit ``power_limit_kW`` (written as
    the pump's torque limit P / omega when the circuit has that input; cycles.md: work modes lower both)."""

    name = "eco"

    def __init__(self, speed_rpm: float = 1800.0, power_limit_kW: float = 30.0):
        if power_limit_kW <= 0:
            raise InputError(
                f"strategy eco: power_limit_kW={power_limit_kW:g} kW must be > 0",
                key="power_limit_kW",
                value=power_limit_kW,
            )
        super().__init__(speed_rpm=float(speed_rpm), power_limit_kW=float(power_limit_kW))
        self.pump_power_limit_W = self.params["power_limit_kW"] * KW_W

    def __call__(self, inputs):
        return self.params["speed_rpm"] * RPM_RAD_S


class _RateLimited(Strategy):
    """A strategy whose target moves at most at ``up`` / ``down`` [r/min per s] per ECU step."""

    def reset(self):
        self._last: float | None = None
        self._t_last = 0.0

    def _limit(self, t: float, target: float, up_rpm_s: float, down_rpm_s: float) -> float:
        target = min(max(target, self.speed_lo_rad_s), self.speed_hi_rad_s)
        if self._last is None:
            self._last, self._t_last = target, t
            return target
        dt = max(t - self._t_last, 0.0)
        d = target - self._last
        d = min(d, up_rpm_s * RPM_RAD_S * dt) if d > 0 else max(d, -down_rpm_s * RPM_RAD_S * dt)
        self._last, self._t_last = self._last + d, t
        return self._last


class AutoIdle(_RateLimited):
    """Auto-idle: the dial speed ``speed_rpm`` while a lever moves; after ``delay_s`` without demand the idle
    speed ``idle_rpm``; back to the dial speed at ``return_rpm_s`` [r/min per s] when a lever moves (cycles.md:
    Hitachi ZX70 about 4 s; 3-10 s timers, 1000-1200 r/min idle, recovery 1-2 s)."""

    name = "auto_idle"
    NO_DEMAND_M3_S = 1e-7  # below this demanded flow [m^3/s] the levers are in neutral (0.006 l/min)

    def __init__(
        self,
        speed_rpm: float = 2200.0,
        idle_rpm: float = 1000.0,
        delay_s: float = 4.0,
        return_rpm_s: float = 1000.0,
        drop_rpm_s: float = 1000.0,
    ):
        for k, v in (("delay_s", delay_s), ("return_rpm_s", return_rpm_s), ("drop_rpm_s", drop_rpm_s)):
            if v <= 0:
                raise InputError(f"strategy auto_idle: {k}={v:g} must be > 0", key=k, value=v)
        super().__init__(
            speed_rpm=float(speed_rpm),
            idle_rpm=float(idle_rpm),
            delay_s=float(delay_s),
            return_rpm_s=float(return_rpm_s),
            drop_rpm_s=float(drop_rpm_s),
        )

    def reset(self):
        super().reset()
        self._t_demand = 0.0

    def __call__(self, inputs):
        p = self.params
        if inputs.demand_flow_m3_s > self.NO_DEMAND_M3_S:
            self._t_demand = inputs.time_s
        idle = inputs.time_s - self._t_demand >= p["delay_s"]
        target = (p["idle_rpm"] if idle else p["speed_rpm"]) * RPM_RAD_S
        return self._limit(inputs.time_s, target, p["return_rpm_s"], p["drop_rpm_s"])


class FeedForward(_RateLimited):
    """Demand feed-forward: the speed at which the pump's full displacement delivers the demanded flow with a
    ``flow_reserve_pct`` reserve, from the lever demand (before the pressure arrives), within [``min_rpm``,
    ``max_rpm``]; up at ``up_rpm_s``, down at ``down_rpm_s``."""

    name = "feed_forward"

    def __init__(
        self,
        min_rpm: float = 1200.0,
        max_rpm: float = 2200.0,
        flow_reserve_pct: float = 10.0,
        up_rpm_s: float = 3000.0,
        down_rpm_s: float = 500.0,
    ):
        if not (0.0 <= flow_reserve_pct <= 100.0):
            raise InputError(
                f"strategy {self.name}: flow_reserve_pct={flow_reserve_pct:g} % outside [0, 100] %",
                key="flow_reserve_pct",
                value=flow_reserve_pct,
            )
        super().__init__(
            min_rpm=float(min_rpm),
            max_rpm=float(max_rpm),
            flow_reserve_pct=float(flow_reserve_pct),
            up_rpm_s=float(up_rpm_s),
            down_rpm_s=float(down_rpm_s),
        )

    def prepare(self, system):
        super().prepare(system)
        # full-displacement flow per speed at a mid-range pressure (the delivery flow is nearly linear in speed)
        c = system.circuit
        self._q_per_rad = c.max_flow_m3_s(1000.0, 100.0 * BAR_PA) / (1000.0 * RPM_RAD_S)

    def __call__(self, inputs):
        p = self.params
        need = inputs.demand_flow_m3_s * (1.0 + p["flow_reserve_pct"] / 100.0) / self._q_per_rad
        target = min(max(need, p["min_rpm"] * RPM_RAD_S), p["max_rpm"] * RPM_RAD_S)
        return self._limit(inputs.time_s, target, p["up_rpm_s"], p["down_rpm_s"])


class BoundRule(FeedForward):
    """The causal rule distilled from the bound: feed_forward's law n = max(``min_rpm``, (1 + ``flow_reserve_pct``
    /100) x the flow-limit speed of the demand) with its coefficients fitted to the bound's trajectories on
    dig_dump and levelling on the default machine (:func:`mobilecosim.cycles.bound.fit_speed_rule`; mixed_shift
    held out); up at ``up_rpm_s``, down at ``down_rpm_s`` (the optimum's 99th percentile rates)."""

    name = "bound_rule"

    # fit_speed_rule(["dig_dump", "levelling"], default machine, default grid) (docs/cycles.md, "A rule from the
    # bound"; tests/unit/test_bound.py refits them)
    def __init__(
        self,
        min_rpm: float = 1205.0,
        max_rpm: float = 2200.0,
        flow_reserve_pct: float = 1.0,
        up_rpm_s: float = 2200.0,
        down_rpm_s: float = 3300.0,
    ):
        super().__init__(min_rpm, max_rpm, flow_reserve_pct, up_rpm_s, down_rpm_s)


class MapBased(_RateLimited):
    """Speed of least fuel for the current demand (the operator's flow, the measured LS pressure) from the steady
    study's fast path on the machine (:func:`fuel_table`, computed once per machine and cached), among the speeds
    whose pump torque leaves a ``torque_reserve_pct`` reserve to the full-load torque; rate limited."""

    name = "map_based"

    def __init__(
        self,
        torque_reserve_pct: float = 20.0,
        min_rpm: float = 1200.0,
        max_rpm: float = 2200.0,
        up_rpm_s: float = 2000.0,
        down_rpm_s: float = 500.0,
    ):
        if not (0.0 <= torque_reserve_pct < 100.0):
            raise InputError(
                f"strategy map_based: torque_reserve_pct={torque_reserve_pct:g} % outside [0, 100) %",
                key="torque_reserve_pct",
                value=torque_reserve_pct,
            )
        super().__init__(
            torque_reserve_pct=float(torque_reserve_pct),
            min_rpm=float(min_rpm),
            max_rpm=float(max_rpm),
            up_rpm_s=float(up_rpm_s),
            down_rpm_s=float(down_rpm_s),
        )

    def prepare(self, system):
        super().prepare(system)
        t = fuel_table(system)
        p = self.params
        keep = (t["speeds_rpm"] >= p["min_rpm"] - 1e-9) & (t["speeds_rpm"] <= p["max_rpm"] + 1e-9)
        if not keep.any():
            raise InputError(
                f"strategy {self.spec}: no speed of the fuel table "
                f"({t['speeds_rpm'].min():g}-{t['speeds_rpm'].max():g} r/min) in [min_rpm, max_rpm]"
            )
        self._n = t["speeds_rpm"][keep]
        self._p = t["p_ls_bar"]
        self._q = t["flow_l_min"]
        fuel = t["fuel_rate_g_s"][:, :, keep]
        ok = t["pump_torque_Nm"][:, :, keep] <= (1.0 - p["torque_reserve_pct"] / 100.0) * t["full_load_Nm"][keep]
        self._fuel = np.where(ok, fuel, np.nan)

    def best_speed_rpm(self, p_bar: float, q_l_min: float) -> float:
        """Feasible speed of least fuel at (p_LS, Q) [r/min]; the highest speed when none is feasible."""
        p_bar = min(max(p_bar, self._p[0]), self._p[-1])
        q_l_min = min(max(q_l_min, self._q[0]), self._q[-1])
        i = min(max(int(np.searchsorted(self._p, p_bar)) - 1, 0), self._p.size - 2)
        j = min(max(int(np.searchsorted(self._q, q_l_min)) - 1, 0), self._q.size - 2)
        # a corner that is infeasible (NaN) makes the speed infeasible: the conservative choice
        i1 = i + 1 if p_bar > self._p[i] else i
        j1 = j + 1 if q_l_min > self._q[j] else j
        a = (p_bar - self._p[i]) / (self._p[i + 1] - self._p[i])
        b = (q_l_min - self._q[j]) / (self._q[j + 1] - self._q[j])
        f = (
            (1 - a) * (1 - b) * self._fuel[i, j]
            + a * (1 - b) * self._fuel[i1, j]
            + (1 - a) * b * self._fuel[i, j1]
            + a * b * self._fuel[i1, j1]
        )
        if not np.isfinite(f).any():
            return float(self._n[-1])
        return float(self._n[int(np.nanargmin(f))])

    def __call__(self, inputs):
        n = self.best_speed_rpm(inputs.p_load_Pa / BAR_PA, inputs.demand_flow_m3_s / L_MIN_M3_S)
        p = self.params
        return self._limit(inputs.time_s, n * RPM_RAD_S, p["up_rpm_s"], p["down_rpm_s"])


def _check_points(t: np.ndarray, n: np.ndarray, label: str) -> None:
    """The one check of a schedule's points, from a file or from arrays (InputError naming ``schedule:label``)."""
    if t.size == 0 or t.shape != n.shape or not (np.all(np.isfinite(t)) and np.all(np.isfinite(n))):
        msg = f"strategy schedule:{label}: t_s and speed_rpm must be finite arrays of one length"
        raise InputError(msg, key="file")
    if np.any(np.diff(t) <= 0) or t[0] < 0:
        raise InputError(f"strategy schedule:{label}: t_s must be >= 0 and increasing", key="file")


class Schedule(Strategy):
    """A time-indexed speed schedule ``schedule:FILE``: a CSV table with columns ``t_s`` and ``speed_rpm``
    (times from the start of the run, increasing), linearly interpolated, held after its last point; e.g. the
    optimal trajectory of :func:`mobilecosim.cycles.bound.optimal_speed_bound` re-simulated in the co-simulation."""

    name = "schedule"

    def __init__(self, file: str):
        import csv
        from pathlib import Path

        path = Path(file)
        try:
            with path.open(newline="") as fh:
                rows = list(csv.DictReader(fh))
        except OSError as exc:
            raise InputError(f"strategy schedule:{file}: cannot read the file ({exc.strerror})", key="file") from None
        if not rows or not {"t_s", "speed_rpm"} <= set(rows[0]):
            raise InputError(f"strategy schedule:{file}: a CSV table with columns t_s, speed_rpm is needed", key="file")
        try:
            t = np.array([float(r["t_s"]) for r in rows])
            n = np.array([float(r["speed_rpm"]) for r in rows])
        except (TypeError, ValueError):
            raise InputError(f"strategy schedule:{file}: t_s and speed_rpm must be numbers", key="file") from None
        _check_points(t, n, str(file))
        super().__init__(file=str(file))
        self._t, self._n = t, n

    @classmethod
    def from_points(cls, t_s, speed_rpm, label: str) -> "Schedule":
        """A schedule from arrays of time [s] and speed [r/min] (checked as a file's), named ``schedule:label``."""
        t, n = np.asarray(t_s, dtype=float), np.asarray(speed_rpm, dtype=float)
        _check_points(t, n, label)
        obj = cls.__new__(cls)
        Strategy.__init__(obj, file=str(label))
        obj._t, obj._n = t.copy(), n.copy()
        return obj

    @property
    def spec(self) -> str:
        return f"{self.name}:{self.params['file']}"

    def prepare(self, system):
        super().prepare(system)
        lo, hi = system.engine.speed_range_rpm
        if self._n.min() < lo or self._n.max() > hi:
            raise InputError(
                f"strategy {self.spec}: speed_rpm {self._n.min():g}-{self._n.max():g} r/min outside the engine's "
                f"speed range [{lo:g}, {hi:g}] r/min",
                key="speed_rpm",
            )

    def __call__(self, inputs):
        return float(np.interp(inputs.time_s, self._t, self._n)) * RPM_RAD_S


class CallableStrategy(Strategy):
    """Any Python callable ``fn(StrategyInputs) -> target speed [rad/s]`` as a strategy."""

    def __init__(
        self,
        fn: Callable[[StrategyInputs], float],
        name: str | None = None,
        period_s: float = ECU_PERIOD_S,
        pump_power_limit_W: float | None = None,
    ):
        super().__init__()
        self.fn = fn
        self.name = name or getattr(fn, "__name__", "callable")
        self.period_s = float(period_s)
        self.pump_power_limit_W = pump_power_limit_W

    @property
    def spec(self) -> str:
        return self.name

    def __call__(self, inputs):
        return float(self.fn(inputs))


SHIPPED = {c.name: c for c in (Constant, Eco, AutoIdle, MapBased, FeedForward, BoundRule)}
DEFAULT_STRATEGIES = ("constant:2200", "eco", "auto_idle", "map_based", "feed_forward")


def _params_of(cls) -> dict[str, float]:
    sig = inspect.signature(cls.__init__)
    return {k: p.default for k, p in sig.parameters.items() if k != "self"}


def short_label(spec: str) -> str:
    """``spec`` without the parameters at their defaults but the first (``auto_idle:speed_rpm=2200,delay_s=2`` for
    a full auto_idle spec), for figures; a spec that is not a shipped strategy's is returned as it is."""
    name, _, rest = spec.partition(":")
    cls = SHIPPED.get(name)
    if cls is None or not rest:
        return spec
    defaults = _params_of(cls)
    first = next(iter(defaults), None)
    keep = []
    for tok in rest.split(","):
        k, _, v = tok.partition("=")
        try:
            same = k != first and k in defaults and float(v) == float(defaults[k])
        except ValueError:
            same = False
        if not same:
            keep.append(tok)
    return name + (":" + ",".join(keep) if keep else "")


def strategy_listing() -> list[dict]:
    """Shipped strategies with their parameters and defaults and their description (the docstring on one line),
    then ``schedule`` (its ``file`` has no default: the CSV table to follow), for ``--list``."""
    rows = [(n, _params_of(c), c.__doc__) for n, c in SHIPPED.items()]
    rows.append((Schedule.name, {"file": "FILE (required: a CSV table t_s, speed_rpm)"}, Schedule.__doc__))
    return [{"name": n, "parameters": params, "description": " ".join((doc or "").split())} for n, params, doc in rows]


def _split_spec(spec: str) -> tuple[str, list[tuple[str | None, list[str]]]]:
    """'name:a=1,b=2,3' -> ('name', [('a', ['1']), ('b', ['2', '3'])]); a leading bare value has key None."""
    name, _, rest = spec.strip().partition(":")
    items: list[tuple[str | None, list[str]]] = []
    for tok in [t.strip() for t in rest.split(",")] if rest.strip() else []:
        if not tok:
            raise InputError(f"strategy '{spec}': empty parameter (write NAME:KEY=VALUE,KEY=VALUE)")
        if "=" in tok:
            k, _, v = tok.partition("=")
            items.append((k.strip(), [v.strip()]))
        elif items:
            items[-1][1].append(tok)
        else:
            items.append((None, [tok]))
    return name.strip(), items


def _number(spec: str, key: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"strategy '{spec}': {key}={text!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"strategy '{spec}': {key}={text!r} is not finite")
    return v


def _build(spec: str, name: str, values: dict[str, float]) -> Strategy:
    cls = SHIPPED.get(name)
    if cls is None:
        raise InputError(
            f"strategy '{name}' unknown; shipped: {', '.join(SHIPPED)}, schedule:FILE "
            "(a Python callable works through the API)"
        )
    allowed = _params_of(cls)
    for k in values:
        if k not in allowed:
            raise InputError(f"strategy '{spec}': unknown parameter '{k}'; {name} takes {', '.join(allowed)}")
    return cls(**values)


def parse_strategy(spec) -> Strategy:
    """A strategy from ``NAME[:PARAMS]`` (``constant:2200``, ``auto_idle:delay_s=4,idle_rpm=1000``: a bare first
    value is the first parameter; ``schedule:FILE`` a speed schedule, :class:`Schedule`), a :class:`Strategy`, or
    a callable (:class:`CallableStrategy`)."""
    if isinstance(spec, Strategy):
        return spec
    if callable(spec):
        return CallableStrategy(spec)
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(f"strategy {spec!r}: expected NAME[:PARAMS], a Strategy or a callable")
    name, _, rest = spec.strip().partition(":")
    if name.strip() == Schedule.name:
        if not rest.strip():
            raise InputError(f"strategy '{spec}': write schedule:FILE (a CSV table t_s, speed_rpm)")
        return Schedule(rest.strip())
    name, items = _split_spec(spec)
    if name not in SHIPPED:
        return _build(spec, name, {})  # the one-line error naming the shipped strategies
    first = next(iter(_params_of(SHIPPED[name])), None)
    values: dict[str, float] = {}
    for k, vs in items:
        key = k if k is not None else first
        if key is None:
            raise InputError(f"strategy '{spec}': {name} takes no parameters")
        if len(vs) != 1:
            raise InputError(f"strategy '{spec}': {key} has {len(vs)} values (a sweep is --sweep)")
        if key in values:
            raise InputError(f"strategy '{spec}': {key} given twice")
        values[key] = _number(spec, key, vs[0])
    return _build(spec, name, values)


def parse_sweep(spec: str) -> tuple[str, list[Strategy]]:
    """``NAME:PARAM=V1,V2,...[,OTHER=V]`` -> (PARAM, one strategy per value); exactly one parameter has several
    values (``auto_idle:delay_s=2,4,8``, ``map_based:torque_reserve_pct=0,10,20,30``)."""
    name, items = _split_spec(spec)
    multi = [(k, vs) for k, vs in items if len(vs) > 1]
    if len(multi) != 1 or multi[0][0] is None:
        raise InputError(
            f"sweep '{spec}': name exactly one parameter with several values, e.g. auto_idle:delay_s=2,4,8"
        )
    key, values = multi[0]
    fixed = {k: _number(spec, k, vs[0]) for k, vs in items if len(vs) == 1 and k is not None}
    return key, [_build(spec, name, {**fixed, key: _number(spec, key, v)}) for v in values]


class StrategyBlock(ExternalBlock):
    """A strategy as an external block of the master: reads time, speed, the operator's demand and the LS
    pressure; writes the target speed (the master passes it on to the pump control, whose under-speed threshold
    follows it) and, where the machine's circuit has them, the pump's torque limit (the strategy's power limit and
    the run's anti-stall limiter, the lower of them) and the under-speed cut switch."""

    name = "strategy"

    def __init__(
        self,
        strategy: Strategy,
        *,
        circuit_inputs,
        torque_limit_Nm: float | None = None,
        power_limit_W: float | None = None,
        underspeed: bool | None = None,
    ):
        self.strategy = strategy
        self.period_s = strategy.period_s
        self.inputs = ("time_s", "speed_rad_s", "flow_demand_m3_s", "circuit.p_LS_Pa")
        self.power_W = [w for w in (strategy.pump_power_limit_W, power_limit_W) if w is not None]
        self.torque_Nm = torque_limit_Nm
        self.has_limit = TORQUE_LIMIT_INPUT in circuit_inputs
        self.has_underspeed = UNDERSPEED_INPUT in circuit_inputs
        self.underspeed = underspeed
        outs = ["target_speed_rad_s"]
        if self.has_limit and (self.power_W or self.torque_Nm is not None):
            outs.append(TORQUE_LIMIT_INPUT)
        if self.has_underspeed and underspeed is not None:
            outs.append(UNDERSPEED_INPUT)
        self.outputs = tuple(outs)
        # what _out writes at every ECU step, fixed for the run
        self._write_limit = TORQUE_LIMIT_INPUT in self.outputs
        self._write_underspeed = UNDERSPEED_INPUT in self.outputs
        self._underspeed_1 = 1.0 if underspeed else 0.0
        self.applied = {
            "pump_power_limit_W": self.power_W if self.has_limit else [],
            "pump_torque_limit_Nm": self.torque_Nm if self.has_limit else None,
            "underspeed_cut": underspeed if self.has_underspeed else None,
        }
        self.not_applied = []
        if (self.power_W or self.torque_Nm is not None) and not self.has_limit:
            self.not_applied.append(f"pump torque/power limit (the circuit has no input {TORQUE_LIMIT_INPUT})")
        if underspeed is not None and not self.has_underspeed:
            self.not_applied.append(f"under-speed cut (the circuit has no input {UNDERSPEED_INPUT})")

    def _inputs(self, t, v) -> StrategyInputs:
        return StrategyInputs(
            float(t),
            float(v.get("flow_demand_m3_s", 0.0)),
            float(v["speed_rad_s"]),
            float(v.get("circuit.p_LS_Pa", 0.0)),
        )

    def _torque_limit(self, omega: float) -> float:
        """The pump torque limit [N m] at shaft speed ``omega`` [rad/s]: the lowest of the power limits over speed and
        the torque limit."""
        lims = [w / max(omega, 1.0) for w in self.power_W]
        if self.torque_Nm is not None:
            lims.append(self.torque_Nm)
        return min(lims)

    def _out(self, target: float, omega: float) -> dict[str, float]:
        out = {"target_speed_rad_s": float(target)}
        if self._write_limit:
            out[TORQUE_LIMIT_INPUT] = self._torque_limit(omega)
        if self._write_underspeed:
            out[UNDERSPEED_INPUT] = self._underspeed_1
        return out

    def start(self, t_s, values):
        self.strategy.reset()
        inp = self._inputs(t_s, values)
        return self._out(self.strategy.start_speed_rad_s(inp), inp.speed_rad_s)

    def step(self, t_s, values):
        inp = self._inputs(t_s, values)
        return self._out(self._target(inp, t_s), inp.speed_rad_s)

    def step_values(self, t_s, values):
        """:meth:`step` on sequences (the master's fast form, :mod:`mobilecosim.cosim.external`): ``values`` in the
        order of ``inputs`` (time, speed, demand, p_LS); returns the values of ``outputs`` in their order."""
        inp = StrategyInputs(float(t_s), float(values[2]), float(values[1]), float(values[3]))
        target = float(self._target(inp, t_s))
        out = [target]
        if self._write_limit:
            out.append(self._torque_limit(inp.speed_rad_s))
        if self._write_underspeed:
            out.append(self._underspeed_1)
        return tuple(out)

    def _target(self, inp: StrategyInputs, t_s: float) -> float:
        target = self.strategy(inp)
        if not math.isfinite(target) or target <= 0:
            raise InputError(
                f"strategy {self.strategy.spec}: target speed {target!r} rad/s at t={t_s:.3f} s is not "
                f"a positive number"
            )
        return target


# ---- the fast-path fuel table of map_based ------------------------------------------------------------------
TABLE_P_LS_BAR = (0.0, 20.0, 40.0, 70.0, 100.0, 130.0, 160.0, 190.0, 220.0, 250.0, 265.0)
TABLE_FLOW_FRACTIONS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)  # of the highest speed's full flow
TABLE_SPEED_STEP_RPM = 100.0
_TABLES: dict[str, dict] = {}


def fuel_table(system, *, use_cache: bool = True) -> dict:
    """Fuel rate [g/s] and pump torque [N m] over (p_LS, Q, speed) from the steady study's fast path (engine map
    + algebraic circuit) on ``system``'s machine, and the full-load torque per speed; NaN where the flow or the
    power is infeasible. Computed once per machine (in memory and in the engine-map cache folder)."""
    import hashlib

    from mobilecosim.fileio import atomic_write_text
    from mobilecosim.provenance import model_code_hash
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.engine_map import cache_dir
    from mobilecosim.studies.evaluators import FastEvaluator
    from mobilecosim.studies.tasks import STATUS_OK

    key_src = json.dumps(
        {
            "machine": system.machine.content_hash(),
            "p": TABLE_P_LS_BAR,
            "q": TABLE_FLOW_FRACTIONS,
            "step": TABLE_SPEED_STEP_RPM,
            "code": model_code_hash(),
            "ca": system.ca_step_deg,
        }
    )
    key = hashlib.sha256(key_src.encode()).hexdigest()[:16]
    if key in _TABLES:
        return _TABLES[key]
    path = cache_dir() / f"cycle_fuel_table_{key}.json"
    if use_cache and path.exists():
        try:
            d = json.loads(path.read_text())
            t = {k: np.array(v, dtype=float) for k, v in d.items()}
            _TABLES[key] = t
            return t
        except (OSError, ValueError, KeyError, TypeError):
            pass
    lo, hi = system.engine.speed_range_rpm
    ds = system.machine.datasheet
    n_hi = min(hi, float(ds.rated_speed_rpm)) if ds is not None else hi
    speeds = np.arange(math.ceil(lo / TABLE_SPEED_STEP_RPM) * TABLE_SPEED_STEP_RPM, n_hi + 1e-9, TABLE_SPEED_STEP_RPM)
    fe = FastEvaluator(StudyConfig(margin_bar=None), system)
    q_top = system.circuit.max_flow_l_min(system.pump_drive_ratio * float(speeds[-1]), 100.0)  # pump speed
    P, Q = np.array(TABLE_P_LS_BAR), np.array(TABLE_FLOW_FRACTIONS) * q_top
    fuel = np.full((P.size, Q.size, speeds.size), np.nan)
    torque = np.full_like(fuel, np.nan)
    for i, p in enumerate(P):
        for j, q in enumerate(Q):
            for k, n in enumerate(speeds):
                r = fe(float(p), float(q), float(n))
                if r["status"] == STATUS_OK:
                    fuel[i, j, k], torque[i, j, k] = r["fuel_rate_g_s"], r["pump_torque_Nm"]
    full = np.array([fe.map.full_load_torque(float(n)) for n in speeds])
    t = {
        "p_ls_bar": P,
        "flow_l_min": Q,
        "speeds_rpm": speeds,
        "fuel_rate_g_s": fuel,
        "pump_torque_Nm": torque,
        "full_load_Nm": full,
    }
    if use_cache:
        atomic_write_text(
            path,
            json.dumps(
                {
                    k: np.where(np.isfinite(v), v, None).tolist() if v.dtype.kind == "f" else v.tolist()
                    for k, v in t.items()
                }
            ),
        )
    _TABLES[key] = t
    return t
