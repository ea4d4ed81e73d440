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
from mobilecosim.cycles.cycle import Cycle, Segment, profile_value
from mobilecosim.units import BAR_PA, L_MIN_M3_S

# a segment clock that has reached its duration within this fraction of the period has ended (rounding of t_k)
CLOCK_TOL_PERIODS = 1e-6


@dataclass
class SegmentRecord:
    """What happened in one segment: times [s], per actuator delivered / commanded / missed volume [m^3]."""

    index: int
    name: str
    kind: str                      # 'volume', 'time' or 'idle'
    t_start_s: float
    t_end_s: float = math.nan      # the exchange at which it ended
    t_end_interp_s: float = math.nan   # volume-given: when the last volume was reached (interpolated in the period)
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
        return {"index": self.index, "name": self.name, "kind": self.kind, "t_start_s": self.t_start_s,
                "t_end_s": self.t_end_s, "duration_s": self.duration_s,
                "delivered_l": {a: v * 1e3 for a, v in self.delivered_m3.items()},
                "missed_l": {a: v * 1e3 for a, v in self.missed_m3().items()}}


class Operator(ExternalBlock):
    """Virtual operator + flow-sharing valve block of a :class:`~mobilecosim.cycles.cycle.Cycle` (module docstring).

    Writes ``flow_demand_m3_s`` (the sum of the section demands, as a valve opening at the nominal margin) and
    ``p_load_Pa`` (the highest section pressure); reads ``time_s`` and ``circuit_acc.valve_volume_m3``. Records per
    tick the segment index and each section's demand and pressure (``demand_<act>_m3_s``, ``p_<act>_Pa``), from
    which the section flows and energies follow (:func:`mobilecosim.cycles.run.section_account`)."""

    name = "operator"
    inputs = ("time_s", "circuit_acc.valve_volume_m3")
    outputs = ("flow_demand_m3_s", "p_load_Pa")

    def __init__(self, cycle: Cycle):
        self.cycle = cycle
        self.period_s = cycle.operator.period_s
        self.acts = list(cycle.actuators)
        self.record = ("segment_1", *(f"demand_{a}_m3_s" for a in self.acts), *(f"p_{a}_Pa" for a in self.acts))
        self.segments: list[Segment] = cycle.flat_segments()
        self.ramp = cycle.operator.lever_ramp_1_s
        self.release = cycle.operator.lever_release_1_s
        self.reaction = cycle.operator.reaction_time_s
        # per-period lever steps [m^3/s per exchange] and recorded names, fixed for the run (not rebuilt per step)
        q_full = {a: cycle.actuators[a].max_flow_l_min for a in self.acts}
        self.ramp_step = {a: self.ramp * q_full[a] * L_MIN_M3_S * self.period_s for a in self.acts}
        self.release_step = {a: self.release * q_full[a] * L_MIN_M3_S * self.period_s for a in self.acts}
        self._demand_keys = [(f"demand_{a}_m3_s", a) for a in self.acts]
        self._p_keys = [(f"p_{a}_Pa", a) for a in self.acts]
        self.reset()

    def reset(self) -> None:
        """Back to the start of the cycle (no segment run yet)."""
        self.i_seg = 0
        self.phase = "seg"           # 'seg' or 'react' (levers in neutral before segment i_seg) or 'done'
        self.t_seg0 = 0.0
        self.t_react_end = 0.0
        self.cmd = {a: 0.0 for a in self.acts}       # commanded (ramped) section flow [m^3/s]
        self.p = {a: 0.0 for a in self.acts}
        self.v_prev = 0.0
        self.done_acts: set[str] = set()
        self.releasing: set[str] = set()
        self.q_del = {a: 0.0 for a in self.acts}      # delivered section flow over the last interval [m^3/s]
        self.records: list[SegmentRecord] = []
        self.done = False
        self.t_last = 0.0
        self._open(0.0)

    # ---- segment logic -------------------------------------------------------------------------------------
    def _open(self, t: float) -> None:
        seg = self.segments[self.i_seg]
        kind = "idle" if seg.idle else ("volume" if seg.volume_given else "time")
        rec = SegmentRecord(self.i_seg, seg.name, kind, t)
        for a, m in seg.actuators.items():
            rec.delivered_m3[a] = 0.0
            rec.commanded_m3[a] = 0.0
            if m.volume_l is not None:
                rec.target_m3[a] = m.volume_l * 1e-3
        self.records.append(rec)
        self.phase, self.t_seg0 = "seg", t
        self.done_acts = set()
        self.releasing = set()

    def _close(self, t: float) -> None:
        self.records[-1].t_end_s = t
        self.i_seg += 1
        if self.i_seg >= len(self.segments):
            self.phase, self.done = "done", True
        elif self.reaction > 0.0:
            self.phase, self.t_react_end = "react", t + self.reaction
        else:
            self._open(t)

    def _account(self, dv: float, t: float) -> None:
        """Split the valve volume delivered since the last exchange by the shares held over it; advance volumes."""
        q_sum = sum(self.cmd.values())
        dt = t - self.t_last
        rec = self.records[-1] if self.phase == "seg" else None
        for a in self.acts:
            share = self.cmd[a] / q_sum if q_sum > 0.0 else 0.0
            dva = dv * share
            self.q_del[a] = dva / dt if dt > 0.0 else 0.0
            if rec is not None and a in rec.delivered_m3:
                before = rec.delivered_m3[a]
                rec.delivered_m3[a] = before + dva
                rec.commanded_m3[a] += self.cmd[a] * dt
                target = rec.target_m3.get(a)
                if target is not None and a not in self.done_acts:
                    if rec.delivered_m3[a] >= target:
                        self.done_acts.add(a)
                        frac = (target - before) / dva if dva > 0.0 else 1.0
                        rec.t_end_interp_s = self.t_last + frac * dt     # the last one reached sets the end
                    elif a in self.releasing and self.cmd[a] <= 0.0:
                        self.done_acts.add(a)                            # lever back in neutral
                        rec.t_end_interp_s = t

    def _advance(self, t: float) -> None:
        if self.phase == "react" and t >= self.t_react_end - CLOCK_TOL_PERIODS * self.period_s:
            self._open(t)
        if self.phase != "seg":
            return
        seg = self.segments[self.i_seg]
        rec = self.records[-1]
        if seg.volume_given:
            if set(rec.target_m3) <= self.done_acts:
                self._close(t)
        elif t - self.t_seg0 >= seg.duration_s - CLOCK_TOL_PERIODS * self.period_s:
            self._close(t)
        if self.phase == "react" and self.reaction <= 0.0:
            self._open(t)

    def _command(self, t: float) -> None:
        """Lever targets of the running segment, applied at the ramp rate, released at the release rate."""
        seg = self.segments[self.i_seg] if self.phase == "seg" else None
        ts = t - self.t_seg0
        for a in self.acts:
            m = seg.actuators.get(a) if seg is not None else None
            if m is None or a in self.done_acts or a in self.releasing:
                self.cmd[a] = max(self.cmd[a] - self.release_step[a], 0.0)
                if self.cmd[a] <= 0.0:
                    self.p[a] = 0.0
                continue
            q_target = self.cycle.flow_m3_s(a, m, ts)
            if q_target >= self.cmd[a]:
                self.cmd[a] = min(q_target, self.cmd[a] + self.ramp_step[a])
            else:
                self.cmd[a] = max(q_target, self.cmd[a] - self.release_step[a])
            self.p[a] = profile_value(m.p_bar, ts) * BAR_PA
            if m.volume_l is not None:
                # release ahead of the end: the flow of the release (about half the delivered flow over the
                # release time) and one period before it acts complete the volume
                rec = self.records[-1]
                remaining = rec.target_m3[a] - rec.delivered_m3.get(a, 0.0)
                t_rel = self.cmd[a] / (self.release_step[a] / self.period_s)
                if remaining <= self.q_del[a] * (0.5 * t_rel + self.period_s):
                    self.releasing.add(a)

    def _outputs(self) -> dict[str, float]:
        moving = [self.p[a] for a in self.acts if self.cmd[a] > 0.0]
        out = {"flow_demand_m3_s": sum(self.cmd.values()), "p_load_Pa": max(moving) if moving else 0.0,
               "segment_1": float(self.i_seg)}
        for k, a in self._demand_keys:
            out[k] = self.cmd[a]
        for k, a in self._p_keys:
            out[k] = self.p[a]
        return out

    # ---- ExternalBlock ------------------------------------------------------------------------------------
    def start(self, t_s, values):
        self.reset()
        self.t_last = t_s
        self.t_seg0 = t_s
        self.records[-1].t_start_s = t_s
        return self._outputs()   # levers in neutral at the start (they ramp from zero)

    def step(self, t_s, values):
        v = float(values.get("circuit_acc.valve_volume_m3", 0.0))
        if self.phase != "done":
            self._account(v - self.v_prev, t_s)
            self._advance(t_s)
            if self.phase != "done":
                self._command(t_s)
        self.v_prev, self.t_last = v, t_s
        return self._outputs()

    # ---- results ------------------------------------------------------------------------------------------
    def results(self) -> list[dict]:
        """Per segment: name, kind, start, end, duration, delivered and missed volume per actuator [l]."""
        return [r.to_dict() for r in self.records]
