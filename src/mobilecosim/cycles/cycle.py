"""Cycle files: what a virtual operator does with the machine's actuators, validated like scenario files.

A cycle is a sequence of segments (YAML, engineering units in the names; docs/cycles.md). Each segment names the
actuators that move and, for each, its demanded flow (``flow_l_min``) or lever command (``lever_1``, mapped to flow
by the actuator's ``max_flow_l_min``) and its load pressure (``p_bar``), as constants or time profiles
(``[[t_s, value], ...]`` from the segment start, linearly interpolated), and either

- a volume to deliver (``volume_l``: a cylinder stroke): the segment ends when every actuator with a volume has
  delivered it, so that its duration is a result; or
- a duration (``duration_s``): the segment keeps its clock and the volume it did not get is recorded as missed.

An idle segment (``idle: true``) has a duration and no demand. A time-given segment may also come from a CSV table
(``table: FILE.csv`` with a ``t_s`` column and ``<actuator>_flow_l_min`` / ``<actuator>_p_bar`` columns).
``start_s`` (optional, on time-given segments after time-given segments only) places a segment at that time from
the start of its repetition: the gap before it is idle (the operator's reaction time lies inside it) and segments
that overlap on the nominal clock are refused; a segment whose predecessor ends later than ``start_s`` minus the
reaction time starts late, one reaction time after it. An idle segment is the pause itself: the operator's
reaction time is not added before or after it (a moving segment after a pause shorter than the reaction time
starts one reaction time after the last moving segment ended). ``repetitions`` repeats the whole sequence;
``operator`` holds the reaction time between segments and the lever ramp rate. Example::

    name: two_moves
    repetitions: 2
    operator: {reaction_time_s: 0.3, lever_ramp_1_s: 4.0}
    actuators:
      boom: {max_flow_l_min: 100}
      swing: {max_flow_l_min: 70}
    segments:
      - name: lift
        actuators:
          boom: {lever_1: 0.9, p_bar: 130, volume_l: 6.0}
          swing: {flow_l_min: 50, p_bar: 100, volume_l: 3.3}
      - {name: wait, idle: true, duration_s: 2.0}

Shipped cycles are addressable by name (:func:`available_cycles`, :func:`load_cycle`).
"""

from __future__ import annotations

import csv
import hashlib
import json
from bisect import bisect_right
from pathlib import Path
from typing import Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, field_validator, model_validator

from mobilecosim.errors import InputError
from mobilecosim.params.validation import read_yaml, validate_mapping
from mobilecosim.resolve import is_file_name, resolve_name_or_path, shipped_names

Profile = Union[float, list[tuple[float, float]]]

SHIPPED_DIR = Path(__file__).resolve().parent / "shipped"
ACTUATOR_FLOW_MAX_L_MIN = 250.0  # highest section flow a cycle file may name (the scenario files' flow range)
PRESSURE_MAX_BAR = 350.0  # highest load pressure of any cycle file (the circuit's accepted range)
# times closer than this are the same instant (profile ends against the segment's duration) [s]
TIME_TOL_S = 1e-9


def _points(v) -> list[tuple[float, float]]:
    return [(0.0, float(v))] if isinstance(v, (int, float)) else [(float(a), float(b)) for a, b in v]


def _profile_check(v, lo: float, hi: float, what: str):
    from mobilecosim.units import unit_of_key

    u = f" {unit_of_key(what)}" if unit_of_key(what) else ""
    pts = _points(v)
    if not pts:
        raise ValueError(f"{what}: empty profile")
    ts = [t for t, _ in pts]
    if ts[0] < 0 or any(b < a for a, b in zip(ts, ts[1:])):
        raise ValueError(f"{what}: profile times must be >= 0 and non-decreasing, got {ts}")
    for t, x in pts:
        if not np.isfinite(x) or not (lo <= x <= hi):
            at = f" at t={t:g} s" if len(pts) > 1 else ""
            raise ValueError(f"{what}={x:g}{u}{at} is out of range: allowed [{lo:g}, {hi:g}]{u}")
    return v


def profile_value(v, t_s: float) -> float:
    """Value of a profile (constant or points) at ``t_s`` from the segment start (held after its last point)."""
    if isinstance(v, (int, float)):
        return float(v)
    ts = [a for a, _ in v]
    xs = [b for _, b in v]
    return float(np.interp(t_s, ts, xs))


def profile_function(v, scale: tuple[float, ...] = ()):
    """``t_s -> profile_value(v, t_s) * scale[0] * scale[1] ...`` as a plain-float callable, bit-identical to it
    (the same operations in the same order), or the constant itself (a float) when ``v`` is a constant.

    For the operator's exchange every 10 ms (docs/cycles.md, "Speed"): the points are converted once, the
    interval is found by bisection and the value is numpy's ``interp`` arithmetic repeated in Python floats
    (the last point at or before t; outside the points the end values; at a point its value; between points
    ``slope * (t - t_j) + x_j`` with ``slope = (x_j+1 - x_j) / (t_j+1 - t_j)``, and numpy's fall-back from the
    other end when that is NaN), so that a run gives the same bits as with :func:`profile_value`."""
    if isinstance(v, (int, float)):
        c = float(v)
        for f in scale:
            c = c * f
        return c
    ts = [float(a) for a, _ in v]
    xs = [float(b) for _, b in v]
    n = len(ts)
    t_first, t_last, x_first, x_last = ts[0], ts[-1], xs[0], xs[-1]
    # np.interp's slope of each interval with distinct ends (an interval of zero length is never interpolated)
    slopes = [(xs[j + 1] - xs[j]) / (ts[j + 1] - ts[j]) if ts[j + 1] != ts[j] else 0.0 for j in range(n - 1)]
    factors = tuple(float(f) for f in scale)

    def value(t_s: float) -> float:
        if t_s < t_first:
            x = x_first
        elif t_s > t_last:
            x = x_last
        else:
            j = bisect_right(ts, t_s) - 1
            if j == n - 1 or ts[j] == t_s:
                x = xs[j]
            else:
                sl = slopes[j]
                x = sl * (t_s - ts[j]) + xs[j]
                if x != x:
                    x = sl * (t_s - ts[j + 1]) + xs[j + 1]
                    if x != x and xs[j] == xs[j + 1]:
                        x = xs[j]
        for f in factors:
            x = x * f
        return x

    return value


def profile_integral(v, t0: float, t1: float) -> float:
    """Integral of a profile over [t0, t1] [value * s] (trapezoids through the points, held outside them)."""
    if t1 <= t0:
        return 0.0
    if isinstance(v, (int, float)):
        return float(v) * (t1 - t0)
    inner = [t for t, _ in v if t0 < t < t1]
    grid = np.array([t0, *inner, t1])
    return float(np.trapezoid([profile_value(v, t) for t in grid], grid))


class ActuatorSpec(BaseModel):
    """One section of the valve block: the flow at full lever (lever -> flow is linear)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    max_flow_l_min: float = Field(gt=0.0, le=ACTUATOR_FLOW_MAX_L_MIN, description="section flow at full lever [l/min]")
    description: str = ""


class Motion(BaseModel):
    """What one actuator does in a segment: flow or lever, load pressure, optional volume to deliver."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    flow_l_min: Profile | None = Field(default=None, description="demanded section flow [l/min]")
    lever_1: Profile | None = Field(default=None, description="lever command, fraction of full travel")
    p_bar: Profile = Field(description="load pressure of the actuator [bar]")
    volume_l: float | None = Field(
        default=None,
        gt=0.0,
        le=1000.0,
        json_schema_extra={"unit": "l"},
        description="volume to deliver (a cylinder stroke) [l]; ends the segment",
    )

    @field_validator("flow_l_min")
    @classmethod
    def _v_flow(cls, v):
        return v if v is None else _profile_check(v, 0.0, ACTUATOR_FLOW_MAX_L_MIN, "flow_l_min")

    @field_validator("lever_1")
    @classmethod
    def _v_lever(cls, v):
        return v if v is None else _profile_check(v, 0.0, 1.0, "lever_1")

    @field_validator("p_bar")
    @classmethod
    def _v_p(cls, v):
        return _profile_check(v, 0.0, PRESSURE_MAX_BAR, "p_bar")

    @model_validator(mode="after")
    def _one_command(self):
        if (self.flow_l_min is None) == (self.lever_1 is None):
            raise ValueError("give exactly one of flow_l_min or lever_1")
        return self

    def last_time_s(self) -> float:
        """Time of the last profile point [s from the segment start]."""
        return max(
            (_points(v)[-1][0] for v in (self.flow_l_min, self.lever_1, self.p_bar) if v is not None), default=0.0
        )


class Segment(BaseModel):
    """One segment of a cycle (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field(min_length=1)
    duration_s: float | None = Field(default=None, gt=0.0, le=3600.0, description="time-given segment [s]")
    start_s: float | None = Field(default=None, ge=0.0, description="start on the nominal clock [s]")
    idle: bool = Field(default=False, description="no demand (levers in neutral) for duration_s")
    table: str | None = Field(
        default=None, description="CSV file of the time profiles (t_s, <act>_flow_l_min, <act>_p_bar)"
    )
    actuators: dict[str, Motion] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _kind(self):
        vols = [a for a, m in self.actuators.items() if m.volume_l is not None]
        if self.idle:
            if self.actuators or self.table:
                raise ValueError("an idle segment has no actuators")
            if self.duration_s is None:
                raise ValueError("an idle segment needs duration_s")
        elif not self.actuators:
            raise ValueError("no actuators (write idle: true for a pause)")
        if vols and self.duration_s is not None:
            raise ValueError(f"give either duration_s or volumes ({', '.join(vols)}), not both")
        if not vols and self.duration_s is None:
            raise ValueError("give duration_s or a volume_l for at least one actuator")
        if vols and self.start_s is not None:
            raise ValueError("start_s is for time-given segments (a volume-given segment's duration is a result)")
        if self.duration_s is not None:
            for a, m in self.actuators.items():
                if m.last_time_s() > self.duration_s + TIME_TOL_S:
                    raise ValueError(
                        f"actuator '{a}': profile point at "
                        f"t={m.last_time_s():g} s beyond the segment's duration_s={self.duration_s:g} s"
                    )
        return self

    @property
    def volume_given(self) -> bool:
        return any(m.volume_l is not None for m in self.actuators.values())


class OperatorSpec(BaseModel):
    """The virtual operator: reaction time between segments, lever ramp rate, sampling period."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    reaction_time_s: float = Field(
        default=0.3, ge=0.0, le=5.0, description="levers in neutral between the end of a segment and the next [s]"
    )
    lever_ramp_1_s: float = Field(
        default=4.0, gt=0.0, le=1000.0, description="lever travel per second when a lever is applied [1/s]"
    )
    lever_release_1_s: float = Field(
        default=4.0, gt=0.0, le=1000.0, description="lever travel per second when a lever is released [1/s]"
    )
    period_s: float = Field(default=0.01, gt=0.0, le=0.1, description="operator sampling period [s]")


class Cycle(BaseModel):
    """A working cycle: actuators, segments, repetitions, operator (docs/cycles.md)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field(min_length=1)
    description: str = ""
    sources: list[str] = Field(default_factory=list, description="where the figures come from")
    assumptions: list[str] = Field(default_factory=list, description="what is assumed")
    repetitions: int = Field(default=1, ge=1, le=1000)
    operator: OperatorSpec = Field(default_factory=OperatorSpec)
    actuators: dict[str, ActuatorSpec] = Field(min_length=1)
    segments: list[Segment] = Field(min_length=1)
    _origin: str = PrivateAttr(default="")

    @model_validator(mode="after")
    def _consistent(self):
        prev_end: float | None = 0.0  # nominal end of the previous segment, None after a volume-given one
        for seg in self.segments:
            for a, m in seg.actuators.items():
                if a not in self.actuators:
                    raise ValueError(
                        f"segment '{seg.name}': unknown actuator '{a}'; declared: {', '.join(self.actuators)}"
                    )
                if m.flow_l_min is not None:
                    q_max = self.actuators[a].max_flow_l_min
                    for t, q in _points(m.flow_l_min):
                        if q > q_max:
                            raise ValueError(
                                f"segment '{seg.name}', actuator '{a}': flow_l_min={q:g} l/min at "
                                f"t={t:g} s above the section's max_flow_l_min={q_max:g} l/min"
                            )
            if seg.start_s is not None:
                if prev_end is None:
                    raise ValueError(
                        f"segment '{seg.name}': start_s after a volume-given segment (whose end is a "
                        f"result) cannot be placed on the clock"
                    )
                if seg.start_s < prev_end - TIME_TOL_S:
                    raise ValueError(
                        f"segment '{seg.name}': start_s={seg.start_s:g} s overlaps the previous "
                        f"segment, which ends at {prev_end:g} s"
                    )
            if seg.volume_given:
                prev_end = None
            elif prev_end is not None:
                prev_end = (seg.start_s if seg.start_s is not None else prev_end) + seg.duration_s
        return self

    # ---- derived -------------------------------------------------------------------------------------------
    def flow_m3_s(self, actuator: str, motion: Motion, t_s: float) -> float:
        """Demanded section flow of ``motion`` at ``t_s`` from the segment start [m^3/s] (lever -> flow linear)."""
        from mobilecosim.units import L_MIN_M3_S

        if motion.flow_l_min is not None:
            return profile_value(motion.flow_l_min, t_s) * L_MIN_M3_S
        return profile_value(motion.lever_1, t_s) * self.actuators[actuator].max_flow_l_min * L_MIN_M3_S

    def flat_segments(self) -> list[Segment]:
        """Segments of all repetitions in order, with the gaps before ``start_s`` as idle segments."""
        return [seg for seg, _until in self.flat_plan()]

    def flat_plan(self) -> list[tuple[Segment, float | None]]:
        """:meth:`flat_segments` with, for each gap inserted before a ``start_s``, that ``start_s`` (the time from
        the start of the repetition at which the gap ends and the placed segment starts; None elsewhere)."""
        one: list[tuple[Segment, float | None]] = []
        clock = 0.0
        for seg in self.segments:
            if seg.start_s is not None and seg.start_s > clock + TIME_TOL_S:
                one.append((Segment(name=f"{seg.name}_gap", idle=True, duration_s=seg.start_s - clock), seg.start_s))
            if seg.volume_given:
                clock = float("nan")
            else:
                clock = (seg.start_s if seg.start_s is not None else clock) + seg.duration_s
            one.append((seg, None))
        return one * self.repetitions

    def idle_time_nominal_s(self) -> float:
        """Time in idle segments over all repetitions [s]."""
        return sum(s.duration_s for s in self.flat_segments() if s.idle)

    def max_pressure_bar(self) -> tuple[float, str]:
        """Highest load pressure in the file [bar] and where (segment, actuator)."""
        best, where = 0.0, ""
        for seg in self.segments:
            for a, m in seg.actuators.items():
                p = max(x for _, x in _points(m.p_bar))
                if p > best:
                    best, where = p, f"segment '{seg.name}', actuator '{a}'"
        return best, where

    def check_machine(self, system) -> None:
        """Check the cycle against a coupled system: every load pressure plus the LS margin must stay below the
        pressure compensator (the pump's cut-off, the circuit's relief), and the sum of the section flows at full
        lever within what the fully open valve passes. InputError naming the segment, the actuator and the value."""
        from mobilecosim.cosim.scenario import scenario_limits
        from mobilecosim.units import BAR_PA

        c = system.circuit.circuit
        p_cut = c.pc_setting_Pa / BAR_PA
        margin = c.margin_setting_Pa / BAR_PA
        for seg in self.segments:
            for a, m in seg.actuators.items():
                for t, p in _points(m.p_bar):
                    if p + margin > p_cut:
                        raise InputError(
                            f"cycle {self.origin}: segment '{seg.name}', actuator '{a}': p_bar={p:g} bar"
                            f"{f' at t={t:g} s' if len(_points(m.p_bar)) > 1 else ''} above the "
                            f"relief: load pressure + LS margin {margin:g} bar must stay <= the pressure "
                            f"compensator {p_cut:g} bar of machine '{system.machine.name}' (allowed "
                            f"<= {p_cut - margin:g} bar)"
                        )
        q_valve = scenario_limits(system)["flow_demand_l_min"][1]
        for seg in self.segments:
            total, t_at = self.simultaneous_flow_l_min(seg)
            if total > q_valve:
                raise InputError(
                    f"cycle {self.origin}: segment '{seg.name}': the section flows that run at the "
                    f"same time add up to {total:g} l/min at t={t_at:g} s, above the {q_valve:g} l/min "
                    f"the fully open valve of machine '{system.machine.name}' passes at the LS margin"
                )

    def simultaneous_flow_l_min(self, seg: Segment) -> tuple[float, float]:
        """Highest sum of the demanded section flows of ``seg`` over its time [l/min] and when it occurs [s from the
        segment start]. The profiles are piecewise linear in time, so their sum is too and its maximum lies at one
        of their points (a constant is a point at 0). A volume-given actuator is counted until its profile ends,
        although it stops when its volume is delivered: the check errs on the safe side."""
        motions = [
            (
                self.actuators[a].max_flow_l_min if m.lever_1 is not None else 1.0,
                m.lever_1 if m.lever_1 is not None else m.flow_l_min,
            )
            for a, m in seg.actuators.items()
        ]
        times = sorted({t for _f, v in motions for t, _ in _points(v)} | {0.0})
        best, t_best = 0.0, 0.0
        for t in times:
            total = sum(f * profile_value(v, t) for f, v in motions)
            if total > best:
                best, t_best = total, t
        return best, t_best

    @property
    def origin(self) -> str:
        return self._origin or self.name

    def content_hash(self) -> str:
        """Hash of the validated content (what decides a run), 16 hex digits."""
        return hashlib.sha256(self.model_dump_json().encode()).hexdigest()[:16]

    # ---- loading -------------------------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict, origin: str = "<dict>", base_dir: str | Path | None = None) -> "Cycle":
        """Validate a mapping (CSV tables are read from ``base_dir``); InputError naming what is wrong."""
        if isinstance(d, dict) and isinstance(d.get("segments"), list):
            d = {**d, "segments": [_expand_table(s, base_dir, origin) for s in d["segments"]]}
            # each segment and motion first, so that a message names the segment and the actuator
            for i, seg in enumerate(d["segments"]):
                if not isinstance(seg, dict):
                    continue
                where = f"cycle {origin}: segment '{seg.get('name', f'#{i + 1}')}'"
                acts = seg.get("actuators")
                if isinstance(acts, dict):
                    for a, m in acts.items():
                        validate_mapping(Motion, m, f"{where}, actuator '{a}'")
                validate_mapping(Segment, seg, where)
        cyc = validate_mapping(cls, d, f"cycle {origin}")
        cyc._origin = origin
        return cyc

    @classmethod
    def from_yaml(cls, path) -> "Cycle":
        """Load and validate a cycle YAML file."""
        path = Path(path)
        return cls.from_dict(read_yaml(path, "cycle file"), origin=str(path), base_dir=path.resolve().parent)


def _expand_table(seg, base_dir, origin: str):
    """A segment with ``table: FILE.csv`` -> the same segment with time profiles from the table's columns."""
    if not isinstance(seg, dict) or not seg.get("table"):
        return seg
    path = Path(seg["table"])
    if not path.is_absolute():
        path = Path(base_dir or ".") / path
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as exc:
        raise InputError(
            f"cycle {origin}: segment '{seg.get('name', '?')}': table {path} cannot be read ({exc.strerror})"
        ) from None
    if not rows or "t_s" not in rows[0]:
        raise InputError(
            f"cycle {origin}: segment '{seg.get('name', '?')}': table {path} needs a header with t_s "
            f"and <actuator>_flow_l_min, <actuator>_p_bar columns"
        )
    try:
        cols = {k: [float(r[k]) for r in rows] for k in rows[0]}
    except (TypeError, ValueError):
        raise InputError(
            f"cycle {origin}: segment '{seg.get('name', '?')}': table {path} has a non-numeric value"
        ) from None
    t = cols.pop("t_s")
    acts: dict[str, dict] = {}
    for k, v in cols.items():
        for suffix, key in (("_flow_l_min", "flow_l_min"), ("_lever_1", "lever_1"), ("_p_bar", "p_bar")):
            if k.endswith(suffix):
                acts.setdefault(k[: -len(suffix)], {})[key] = [[a, b] for a, b in zip(t, v)]
                break
        else:
            raise InputError(
                f"cycle {origin}: segment '{seg.get('name', '?')}': table column '{k}' is not t_s, "
                f"<actuator>_flow_l_min, <actuator>_lever_1 or <actuator>_p_bar"
            )
    out = {k: v for k, v in seg.items() if k != "table"}
    out["actuators"] = {**acts, **(seg.get("actuators") or {})}
    out.setdefault("duration_s", t[-1] - t[0] if t else None)
    return out


def available_cycles() -> list[str]:
    """Names of the shipped cycles."""
    return shipped_names(SHIPPED_DIR)


def load_cycle(name_or_path: str | Path | Cycle) -> Cycle:
    """A shipped cycle by name (:func:`available_cycles`) or a cycle YAML file."""
    if isinstance(name_or_path, Cycle):
        return name_or_path
    s = str(name_or_path)
    p = resolve_name_or_path(s, SHIPPED_DIR)
    if p is None:
        raise InputError(f"cycle '{s}' is neither a file nor a shipped cycle; shipped: {', '.join(available_cycles())}")
    cyc = Cycle.from_yaml(p)
    if not is_file_name(s):
        cyc._origin = s  # a shipped cycle is named by its name
    return cyc


def cycle_listing() -> list[dict]:
    """Shipped cycles with their description, nominal idle time and sources (for ``--list``)."""
    out = []
    for n in available_cycles():
        c = load_cycle(n)
        out.append(
            {
                "name": n,
                "description": c.description,
                "segments": len(c.flat_segments()),
                "repetitions": c.repetitions,
                "idle_time_nominal_s": c.idle_time_nominal_s(),
                "sources": list(c.sources),
            }
        )
    return out


def cycle_json(c: Cycle) -> str:
    """The validated cycle as JSON text (stored with a result)."""
    return json.dumps(c.model_dump(mode="json"), sort_keys=True)
