"""The virtual operator and the valve block it drives, as one external block of the master.

Valve block (equivalent load, docs/cycles.md): each section i has a demanded flow Q_d,i (its lever) and a load
pressure p_i. The single-load circuit of the machine sees the highest section pressure p_L = max_i p_i (over the
sections that move) and a valve opening for the sum of the section flows at the circuit's own LS margin; the pump
then delivers Q (measured by the circuit's valve-volume accumulator). The sections share what is delivered in
proportion to their demands (flow-sharing valve block, post-compensated):

    Q_i = Q * Q_d,i / sum_j Q_d,j

so that, when the pump cannot deliver the sum (displacement or power limit), every section gets the same fraction
of its demand and the shortfall sum_j Q_d,j - Q is recorded. Each section's compensator throttles its pressure
difference to the highest load, (p_L - p_i) Q_i (reported per section); the load work of section i is p_i Q_i;
both sum to the circuit's load work p_L Q exactly (the circuit's valve loss (p_D - p_L) Q is the margin loss).

Virtual operator: at every period it reads the valve volume delivered since the last exchange, splits it over the
sections by the shares it held, and advances its segment logic:

- a volume-given segment ends when every actuator with a volume has delivered it (that section's flow stops at the
  stroke end); its duration is a result;
- a time-given segment keeps its clock; the volume its levers asked for and did not get is recorded as missed;
- levers are applied at the ramp rate and released at the release rate (lever travel per second); an actuator
  with a volume is released ahead of its end so that the flow of the release completes the volume (the operator
  slows the cylinder before its end of stroke): the release starts when the remaining volume is at most the
  section's delivered flow times (half the release time + one period); the actuator is done when its volume is
  delivered or its lever is back in neutral. Levers not used by the next segment are released during the
  reaction time (a lever let go at once would close the valve in a tick: with no relief valve in the circuit the
  delivery pressure would overshoot the compensator's setting by hundreds of bar).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from mobilecosim.cosim.external import ExternalBlock
from mobilecosim.cycles.cycle import Cycle, Segment, profile_function
from mobilecosim.units import BAR_PA, L_MIN_M3_S

# a segment clock that has reached its duration within this fraction of the period has ended (rounding of t_k)
CLOCK_TOL_PERIODS = 1e-6


@dataclass
class SegmentRecord:
    """What happened in one segment: times [s], per actuator delivered / commanded / missed volume [m^3]."""

    index: int
    name: str
    kind: str  # 'volume', 'time' or 'idle'
    t_start_s: float
    t_end_s: float = math.nan  # the exchange at which it ended
    t_end_interp_s: float = math.nan  # volume-given: when the last volume was reached (interpolated in the period)
    delivered_m3: dict[str, float] = field(default_factory=dict)
    commanded_m3: dict[str, float] = field(default_factory=dict)
    target_m3: dict[str, float] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        end = self.t_end_interp_s if math.isfinite(self.t_end_interp_s) else self.t_end_s
        return end - self.t_start_s

    def missed_m3(self) -> dict[str, float]:
        """Time-given: commanded minus delivered per actuator (>= 0); volume-given: zero (the clock waits)."""
        if self.kind != "time":
            return {a: 0.0 for a in self.delivered_m3}
        return {a: max(self.commanded_m3.get(a, 0.0) - v, 0.0) for a, v in self.delivered_m3.items()}

    def to_dict(self) -> dict:
        return {
            "index": self.index,
            "name": self.name,
            "kind": self.kind,
            "t_start_s": self.t_start_s,
            "t_end_s": self.t_end_s,
            "duration_s": self.duration_s,
            "delivered_l": {a: v * 1e3 for a, v in self.delivered_m3.items()},
            "missed_l": {a: v * 1e3 for a, v in self.missed_m3().items()},
        }


class _Motion:
    """One actuator's motion in one segment, compiled once per run for the 10 ms exchange: the demanded flow and
    the load pressure as constants [m^3/s, Pa] or plain-float callables of the segment time
    (:func:`~mobilecosim.cycles.cycle.profile_function`, bit-identical to ``Cycle.flow_m3_s`` and
    ``profile_value(p_bar) * BAR_PA``), and the volume to deliver [m^3] (None: none)."""

    __slots__ = ("q", "q_fn", "p", "p_fn", "target")

    def __init__(self, cycle: Cycle, actuator: str, m):
        if m.flow_l_min is not None:
            q = profile_function(m.flow_l_min, (L_MIN_M3_S,))
        else:
            q = profile_function(m.lever_1, (cycle.actuators[actuator].max_flow_l_min, L_MIN_M3_S))
        p = profile_function(m.p_bar, (BAR_PA,))
        self.q, self.q_fn = (None, q) if callable(q) else (q, None)
        self.p, self.p_fn = (None, p) if callable(p) else (p, None)
        self.target = m.volume_l * 1e-3 if m.volume_l is not None else None


class _Plan:
    """A segment compiled once per run: its kind, its end test and each actuator's :class:`_Motion` (None where
    the actuator does not move in it), in the order of the cycle's actuators."""

    __slots__ = ("segment", "kind", "volume_given", "end_s", "until_s", "n_targets", "motions")

    def __init__(self, cycle: Cycle, seg: Segment, acts: list[str], tol_s: float, until_s: float | None = None):
        self.segment = seg
        # a gap before a ``start_s``: it ends at that time from the start of the repetition (minus tol)
        self.until_s = until_s - tol_s if until_s is not None else None
        self.volume_given = seg.volume_given
        self.kind = "idle" if seg.idle else ("volume" if self.volume_given else "time")
        # a time-given segment has ended once its clock reaches duration - tol (the test of every exchange)
        self.end_s = seg.duration_s - tol_s if seg.duration_s is not None else math.inf
        self.motions = [_Motion(cycle, a, seg.actuators[a]) if a in seg.actuators else None for a in acts]
        self.n_targets = sum(1 for mo in self.motions if mo is not None and mo.target is not None)


class Operator(ExternalBlock):
    """Virtual operator + flow-sharing valve block of a :class:`~mobilecosim.cycles.cycle.Cycle` (module docstring).

    Writes ``flow_demand_m3_s`` (the sum of the section demands, as a valve opening at the nominal margin) and
    ``p_load_Pa`` (the highest section pressure); reads ``time_s`` and ``circuit_acc.valve_volume_m3``. Records per
    tick the segment index and each section's demand and pressure (``demand_<act>_m3_s``, ``p_<act>_Pa``), from
    which the section flows and energies follow (:func:`mobilecosim.cycles.run.section_account`).

    Per exchange it works on plain floats in lists indexed like ``acts``, with every segment's profiles compiled
    at construction (:class:`_Plan`): docs/cycles.md, "Speed"."""

    name = "operator"
    inputs = ("time_s", "circuit_acc.valve_volume_m3")
    outputs = ("flow_demand_m3_s", "p_load_Pa")

    def __init__(self, cycle: Cycle):
        self.cycle = cycle
        self.period_s = cycle.operator.period_s
        self.acts = list(cycle.actuators)
        self.record = ("segment_1", *(f"demand_{a}_m3_s" for a in self.acts), *(f"p_{a}_Pa" for a in self.acts))
        self._out_keys = (*self.outputs, *self.record)
        flat = cycle.flat_plan()
        self.segments: list[Segment] = [seg for seg, _u in flat]
        n_one = len(flat) // cycle.repetitions
        self._rep_first = [i % n_one == 0 for i in range(len(flat))]  # first segment of a repetition
        self.ramp = cycle.operator.lever_ramp_1_s
        self.release = cycle.operator.lever_release_1_s
        self.reaction = cycle.operator.reaction_time_s
        self._tol_s = CLOCK_TOL_PERIODS * self.period_s
        # per-period lever steps [m^3/s per exchange], fixed for the run (not rebuilt per step)
        q_full = {a: cycle.actuators[a].max_flow_l_min for a in self.acts}
        self.ramp_step = {a: self.ramp * q_full[a] * L_MIN_M3_S * self.period_s for a in self.acts}
        self.release_step = {a: self.release * q_full[a] * L_MIN_M3_S * self.period_s for a in self.acts}
        self._ramp = [self.ramp_step[a] for a in self.acts]
        self._rel_step = [self.release_step[a] for a in self.acts]
        self._rel_rate = [self.release_step[a] / self.period_s for a in self.acts]  # [m^3/s per s]
        plans: dict[int, _Plan] = {}  # the repetitions share their segments' plans
        self._plans = [
            plans.setdefault(id(seg), _Plan(cycle, seg, self.acts, self._tol_s, until)) for seg, until in flat
        ]
        self.reset()

    def reset(self) -> None:
        """Back to the start of the cycle (no segment run yet)."""
        n = len(self.acts)
        self.i_seg = 0
        self.phase = "seg"  # 'seg' or 'react' (levers in neutral before segment i_seg) or 'done'
        self.t_seg0 = 0.0
        self.t_react_end = 0.0
        self.t_rep0 = 0.0  # when the running repetition's first segment opened
        self.t_move_end = -math.inf  # when the last segment with moving levers ended
        self._cmd = [0.0] * n  # commanded (ramped) section flow [m^3/s]
        self._p = [0.0] * n  # section load pressure [Pa]
        self._q_del = [0.0] * n  # delivered section flow over the last interval [m^3/s]
        self._done = [False] * n  # volume delivered or lever back in neutral (this segment)
        self._releasing = [False] * n
        self._n_done = 0
        self._deliv = [0.0] * n  # delivered / commanded volume of the open segment [m^3] (its record's)
        self._comm = [0.0] * n
        self.v_prev = 0.0
        self._records: list[SegmentRecord] = []
        self.done = False
        self.t_last = 0.0
        self._open(0.0)

    @property
    def records(self) -> list[SegmentRecord]:
        """Per segment record so far (the open segment's volumes as of the last exchange)."""
        self._sync()
        return self._records

    def _sync(self) -> None:
        """Write the open segment's volumes (kept in lists during the exchanges) into its record."""
        if self._records and self._open_rec is not None:
            rec = self._open_rec
            for i, a in enumerate(self.acts):
                if self._plan.motions[i] is not None:
                    rec.delivered_m3[a] = self._deliv[i]
                    rec.commanded_m3[a] = self._comm[i]

    # the state by actuator name (for callers and tests; the exchange works on the lists)
    @property
    def cmd(self) -> dict[str, float]:
        """Commanded (ramped) section flow per actuator [m^3/s]."""
        return dict(zip(self.acts, self._cmd))

    @property
    def p(self) -> dict[str, float]:
        """Load pressure per actuator [Pa] (zero once its lever is back in neutral)."""
        return dict(zip(self.acts, self._p))

    @property
    def q_del(self) -> dict[str, float]:
        """Delivered section flow over the last interval per actuator [m^3/s]."""
        return dict(zip(self.acts, self._q_del))

    @property
    def done_acts(self) -> set[str]:
        """Actuators of the running segment that are done (volume delivered or lever back in neutral)."""
        return {a for a, d in zip(self.acts, self._done) if d}

    @property
    def releasing(self) -> set[str]:
        """Actuators of the running segment whose lever is being released ahead of the stroke end."""
        return {a for a, r in zip(self.acts, self._releasing) if r}

    # ---- segment logic -------------------------------------------------------------------------------------
    def _open(self, t: float) -> None:
        plan = self._plans[self.i_seg]
        seg = plan.segment
        rec = SegmentRecord(self.i_seg, seg.name, plan.kind, t)
        for a, m in seg.actuators.items():
            rec.delivered_m3[a] = 0.0
            rec.commanded_m3[a] = 0.0
            if m.volume_l is not None:
                rec.target_m3[a] = m.volume_l * 1e-3
        self._records.append(rec)
        self._open_rec = rec
        self._plan = plan
        self.phase, self.t_seg0 = "seg", t
        if self._rep_first[self.i_seg]:
            self.t_rep0 = t
        n = len(self.acts)
        self._done = [False] * n
        self._releasing = [False] * n
        self._n_done = 0
        self._deliv = [0.0] * n
        self._comm = [0.0] * n

    def _close(self, t: float) -> None:
        self._sync()
        self._open_rec = None
        self._records[-1].t_end_s = t
        if self._plan.kind != "idle":
            self.t_move_end = t
        self.i_seg += 1
        if self.i_seg >= len(self.segments):
            self.phase, self.done = "done", True
            return
        # an idle segment is the pause itself (its levers go to neutral in it); a moving segment starts one
        # reaction time after the last moving one ended, or at once after a pause at least that long
        t_open = t if self._plans[self.i_seg].kind == "idle" else max(t, self.t_move_end + self.reaction)
        if t_open > t + self._tol_s:
            self.phase, self.t_react_end = "react", t_open
        else:
            self._open(t)

    def _account(self, dv: float, t: float) -> None:
        """Split the valve volume delivered since the last exchange by the shares held over it; advance volumes."""
        cmd, q_del, done = self._cmd, self._q_del, self._done
        q_sum = sum(cmd)
        dt = t - self.t_last
        in_seg = self.phase == "seg"
        motions = self._plan.motions
        deliv, comm = self._deliv, self._comm
        for i in range(len(cmd)):
            c = cmd[i]
            share = c / q_sum if q_sum > 0.0 else 0.0
            dva = dv * share
            q_del[i] = dva / dt if dt > 0.0 else 0.0
            if not in_seg:
                continue
            mo = motions[i]
            if mo is None:
                continue
            before = deliv[i]
            after = before + dva
            deliv[i] = after
            comm[i] += c * dt
            target = mo.target
            if target is not None and not done[i]:
                if after >= target:
                    done[i] = True
                    self._n_done += 1
                    frac = (target - before) / dva if dva > 0.0 else 1.0
                    self._open_rec.t_end_interp_s = self.t_last + frac * dt  # the last one reached sets the end
                elif self._releasing[i] and c <= 0.0:
                    done[i] = True  # lever back in neutral
                    self._n_done += 1
                    self._open_rec.t_end_interp_s = t

    def _advance(self, t: float) -> None:
        if self.phase == "react" and t >= self.t_react_end - self._tol_s:
            self._open(t)
        if self.phase != "seg":
            return
        plan = self._plan
        if plan.volume_given:
            # every actuator with a volume is done (only those are ever marked done)
            if self._n_done >= plan.n_targets:
                self._close(t)
        elif plan.until_s is not None:
            if t - self.t_rep0 >= plan.until_s:
                self._close(t)
        elif t - self.t_seg0 >= plan.end_s:
            self._close(t)

    def _command(self, t: float) -> None:
        """Lever targets of the running segment, applied at the ramp rate, released at the release rate."""
        motions = self._plan.motions if self.phase == "seg" else None
        ts = t - self.t_seg0
        cmd, p, done, releasing = self._cmd, self._p, self._done, self._releasing
        ramp, rel_step = self._ramp, self._rel_step
        # min(a, b) is b if b < a else a, max(a, b) is b if b > a else a (CPython's builtins, written out)
        for i in range(len(cmd)):
            mo = motions[i] if motions is not None else None
            c = cmd[i]
            if mo is None or done[i] or releasing[i]:
                c = c - rel_step[i]
                c = 0.0 if 0.0 > c else c
                cmd[i] = c
                if c <= 0.0:
                    p[i] = 0.0
                continue
            q_target = mo.q if mo.q_fn is None else mo.q_fn(ts)
            if q_target >= c:
                up = c + ramp[i]
                c = up if up < q_target else q_target
            else:
                down = c - rel_step[i]
                c = down if down > q_target else q_target
            cmd[i] = c
            p[i] = mo.p if mo.p_fn is None else mo.p_fn(ts)
            if mo.target is not None:
                # release ahead of the end: the flow of the release (about half the delivered flow over the
                # release time) and one period before it acts complete the volume
                remaining = mo.target - self._deliv[i]
                t_rel = c / self._rel_rate[i]
                if remaining <= self._q_del[i] * (0.5 * t_rel + self.period_s):
                    releasing[i] = True

    def _values(self) -> list[float]:
        """The outputs and recorded values in the order of ``outputs`` + ``record``."""
        cmd, p = self._cmd, self._p
        p_load = 0.0
        first = True
        for c, pa in zip(cmd, p):  # max over the moving sections (the first of equal values, as max())
            if c > 0.0 and (first or pa > p_load):
                p_load, first = pa, False
        return [sum(cmd), p_load, float(self.i_seg), *cmd, *p]

    def _outputs(self) -> dict[str, float]:
        return dict(zip(self._out_keys, self._values()))

    # ---- ExternalBlock ------------------------------------------------------------------------------------
    def start(self, t_s, values):
        self.reset()
        self.t_last = t_s
        self.t_seg0 = t_s
        self.t_rep0 = t_s
        self._records[-1].t_start_s = t_s
        return self._outputs()  # levers in neutral at the start (they ramp from zero)

    def step(self, t_s, values):
        return dict(zip(self._out_keys, self.step_values(t_s, (t_s, values.get("circuit_acc.valve_volume_m3", 0.0)))))

    def step_values(self, t_s, values):
        """:meth:`step` on sequences (the master's fast form, :mod:`mobilecosim.cosim.external`): ``values`` in the
        order of ``inputs``; returns the outputs then the recorded values, in the order of ``outputs`` +
        ``record``."""
        v = float(values[1])
        if self.phase != "done":
            self._account(v - self.v_prev, t_s)
            self._advance(t_s)
            if self.phase != "done":
                self._command(t_s)
        self.v_prev, self.t_last = v, t_s
        return self._values()

    # ---- results ------------------------------------------------------------------------------------------
    def results(self) -> list[dict]:
        """Per segment: name, kind, start, end, duration, delivered and missed volume per actuator [l]."""
        return [r.to_dict() for r in self.records]
