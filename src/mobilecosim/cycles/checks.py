"""Physics checks of cycle runs against figures independent of the run (docs/cycles.md, "Checks").

- :func:`steady_fuel_check`: the constant-speed strategy on a cycle of long constant segments against the steady
  study's simulated evaluator (the coupled model run to a verified steady state) at the same (p_LS, Q, speed).
- :func:`flow_limited_duration_check`: a volume-given segment that demands more than the pump's full displacement
  at the low speed: its duration ratio between two speeds against the ratio of the steady delivered flows
  (algebraic circuit at full displacement at the low speed, the demand served at the high speed).
- :func:`auto_idle_check`: auto-idle against the dial speed held constant on a cycle with idle periods: fuel
  saved, time lost per idle exit, against the return time the strategy is set to and against the time the flow
  deficit along the measured speed implies.
- :func:`anti_stall_check`: a load step beyond the engine's torque (:func:`load_step_cycle`) without anti-stall,
  with the under-speed cut and with the torque limiter: stall or not, lowest speed, stroke time.

Each returns a dict of figures; ``tests/validation/test_cycle_physics.py`` asserts the tolerances. No CLI command
calls them: they are the validation tests' physics checks, shipped so that a user can run them on their own
machine and parameter sets (``checks.anti_stall_check(mc.CoupledSystem.from_machine(mc.load_machine()))``).
"""

from __future__ import annotations

import math

import numpy as np

from mobilecosim.cycles.cycle import Cycle
from mobilecosim.cycles.run import run_cycle
from mobilecosim.engine.kinematics import FOUR_PI  # crank angle of one four-stroke cycle [rad]
from mobilecosim.units import RPM_RAD_S

STEADY_POINTS = ((100.0, 60.0), (150.0, 120.0), (200.0, 40.0))  # (p_LS bar, Q l/min): inside the study grid
STEADY_SEGMENT_S = 5.0
STEADY_WINDOW_S = 1.0  # mean over the last second of each segment (after the transient of its start)
INSTANT_LEVER_1_S = 1000.0  # lever travel per second of the check cycles: levers applied and released at once
CHECK_SECTION_FLOW_L_MIN = 200.0  # full-lever flow of their one section (above every flow they ask)


def _instant_one_section() -> dict:
    """Operator and valve block of the check cycles: no reaction time, instant levers, one section 'a'."""
    return {
        "operator": {
            "reaction_time_s": 0.0,
            "lever_ramp_1_s": INSTANT_LEVER_1_S,
            "lever_release_1_s": INSTANT_LEVER_1_S,
        },
        "actuators": {"a": {"max_flow_l_min": CHECK_SECTION_FLOW_L_MIN}},
    }


def steady_cycle(points=STEADY_POINTS, segment_s: float = STEADY_SEGMENT_S) -> Cycle:
    """A cycle of long constant time-given segments, one actuator, levers applied at once (very fast ramp)."""
    return Cycle.from_dict(
        {
            "name": "steady_points",
            **_instant_one_section(),
            "segments": [
                {"name": f"p{p:g}_q{q:g}", "duration_s": segment_s, "actuators": {"a": {"flow_l_min": q, "p_bar": p}}}
                for p, q in points
            ],
        },
        origin="steady_points",
    )


def _fuel_rate_g_s(tr, t0: float, t1: float, n_cyl: int) -> float:
    """Mean fuel mass flow [g/s] over [t0, t1): the commanded fuel per cylinder and cycle times the injection rate
    n_cyl omega / 4 pi (the steady evaluator's estimator, insensitive to where a window cuts the injections)."""
    t = tr.time_s.values
    sel = (t >= t0) & (t < t1)
    w = tr.speed_rpm.values[sel] * RPM_RAD_S
    f = tr.fuel_mg_per_cycle.values[sel] * 1e-3  # mg -> g
    return float(np.mean(f * w) * n_cyl / FOUR_PI)


def steady_fuel_check(system, speed_rpm: float = 1800.0, points=STEADY_POINTS) -> dict:
    """Constant ``speed_rpm`` on :func:`steady_cycle` against the simulated steady evaluator at each point."""
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.evaluators import SimulatedEvaluator

    cyc = steady_cycle(points)
    run = run_cycle(cyc, f"constant:{speed_rpm:g}", system=system)
    ev = SimulatedEvaluator(StudyConfig(), system)
    rows = []
    for seg, (p, q) in zip(run.segments, points):
        t1 = seg["t_end_s"]
        cyc_rate = _fuel_rate_g_s(run.traces, t1 - STEADY_WINDOW_S, t1, system.engine.n_cylinders)
        ref = ev(p, q, speed_rpm)
        rows.append(
            {
                "p_ls_bar": p,
                "flow_l_min": q,
                "speed_rpm": speed_rpm,
                "cycle_fuel_g_s": cyc_rate,
                "steady_fuel_g_s": ref.get("fuel_rate_g_s", math.nan),
                "error_pct": 100.0 * (cyc_rate / ref.get("fuel_rate_g_s", math.nan) - 1.0),
            }
        )
    return {
        "points": rows,
        "max_abs_error_pct": max(abs(r["error_pct"]) for r in rows),
        "energy_balance_error_pct": run.summary["energy_balance_error_pct"],
    }


def flow_limited_cycle(flow_l_min: float = 150.0, p_bar: float = 50.0, volume_l: float = 20.0) -> Cycle:
    """One volume-given segment (levers applied at once) of ``flow_l_min`` at ``p_bar``."""
    return Cycle.from_dict(
        {
            "name": "flow_limited",
            **_instant_one_section(),
            "segments": [
                {"name": "stroke", "actuators": {"a": {"flow_l_min": flow_l_min, "p_bar": p_bar, "volume_l": volume_l}}}
            ],
        },
        origin="flow_limited",
    )


def flow_limited_duration_check(
    system,
    low_rpm: float = 1200.0,
    high_rpm: float = 2200.0,
    flow_l_min: float = 150.0,
    p_bar: float = 50.0,
    volume_l: float = 20.0,
) -> dict:
    """Duration of the stroke at ``low_rpm`` (demand above full displacement) over that at ``high_rpm`` (demand
    served), against the ratio of the steady delivered flows: at the high speed the circuit's algebraic steady
    state for the demand, at the low speed its full-displacement flow at the load pressure."""
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.evaluators import FastEvaluator

    cyc = flow_limited_cycle(flow_l_min, p_bar, volume_l)
    lo = run_cycle(cyc, f"constant:{low_rpm:g}", system=system)
    hi = run_cycle(cyc, f"constant:{high_rpm:g}", system=system)
    q_full_lo = system.circuit.max_flow_l_min(system.pump_drive_ratio * low_rpm, p_bar)
    fe = FastEvaluator(StudyConfig(), system)
    q_hi = float(fe(p_bar, flow_l_min, high_rpm)["delivered_flow_l_min"])
    d_lo, d_hi = lo.segments[0]["duration_s"], hi.segments[0]["duration_s"]
    ratio = d_lo / d_hi
    implied = q_hi / q_full_lo
    return {
        "flow_demand_l_min": flow_l_min,
        "p_bar": p_bar,
        "volume_l": volume_l,
        "full_displacement_flow_low_l_min": q_full_lo,
        "delivered_flow_high_l_min": q_hi,
        "duration_low_s": d_lo,
        "duration_high_s": d_hi,
        "duration_ratio": ratio,
        "flow_ratio": implied,
        "error_pct": 100.0 * (ratio / implied - 1.0),
    }


def auto_idle_cycle(idle_s: float = 8.0) -> Cycle:
    """A dig segment, an idle period longer than the auto-idle delay, the same dig again (the dig_dump cycle's
    dig: arm 90 l/min at 150 bar for 8.25 l, bucket 30 l/min at 120 bar)."""
    dig = {
        "name": "dig",
        "actuators": {
            "arm": {"flow_l_min": 90, "p_bar": 150, "volume_l": 8.25},
            "bucket": {"flow_l_min": 30, "p_bar": 120},
        },
    }
    return Cycle.from_dict(
        {
            "name": "dig_idle_dig",
            "operator": {"reaction_time_s": 0.3, "lever_ramp_1_s": 4.0},
            "actuators": {"arm": {"max_flow_l_min": 120}, "bucket": {"max_flow_l_min": 80}},
            "segments": [dig, {"name": "wait", "idle": True, "duration_s": idle_s}, dig],
        },
        origin="dig_idle_dig",
    )


def _deficit_time_s(tr, system, t0: float, t1: float) -> float:
    """Time the flow deficit implies over [t0, t1): the volume the demand asked for beyond the pump's
    full-displacement flow at the measured speed, over the demanded flow once back at speed [s]."""
    t = tr.time_s.values
    sel = (t >= t0) & (t < t1)
    h = float(t[1] - t[0])
    p = tr.p_load_bar.values[sel]
    q_max = np.array(
        [
            system.circuit.max_flow_l_min(system.pump_drive_ratio * max(n, 1.0), pp)
            for n, pp in zip(tr.speed_rpm.values[sel], p)
        ]
    )
    d = tr.demand_flow_l_min.values[sel]
    deficit = np.maximum(d - q_max, 0.0).sum() * h
    q_d = float(np.max(d)) if d.size else 1.0
    return float(deficit / max(q_d, 1e-9))


def auto_idle_check(
    system,
    cycle=None,
    *,
    dial_rpm: float = 2200.0,
    idle_rpm: float = 1000.0,
    delay_s: float = 4.0,
    return_rpm_s: float = 1000.0,
) -> dict:
    """Auto-idle against constant ``dial_rpm`` on ``cycle`` (default :func:`auto_idle_cycle`): fuel saved [%], time
    lost per idle exit [s], the return time it is set to ((dial - idle) / return rate) and the time the flow
    deficit along the measured speed implies after each idle exit."""
    cyc = cycle if cycle is not None else auto_idle_cycle()
    from mobilecosim.cycles.cycle import load_cycle

    cyc = load_cycle(cyc)
    const = run_cycle(cyc, f"constant:{dial_rpm:g}", system=system)
    spec = f"auto_idle:speed_rpm={dial_rpm:g},idle_rpm={idle_rpm:g},delay_s={delay_s:g},return_rpm_s={return_rpm_s:g}"
    ai = run_cycle(cyc, spec, system=system)
    segs = ai.segments
    # idle exits that the strategy acted on: an idle period longer than the delay, followed by a segment
    exits = [segs[i + 1] for i, s in enumerate(segs[:-1]) if s["kind"] == "idle" and s["duration_s"] > delay_s]
    implied = sum(_deficit_time_s(ai.traces, system, s["t_start_s"], s["t_end_s"]) for s in exits)
    implied_const = sum(
        _deficit_time_s(const.traces, system, s2["t_start_s"], s2["t_end_s"])
        for s2 in (const.segments[s["index"]] for s in exits)
    )
    # time lost: the segments after the idle exits last longer (interpolated ends, not the 10 ms exchange grid)
    lost = sum(s["duration_s"] - const.segments[s["index"]]["duration_s"] for s in exits)
    n = max(len(exits), 1)
    return {
        "cycle": cyc.name,
        "strategy": spec,
        "idle_exits": len(exits),
        "fuel_constant_g": const.summary["fuel_g_total"],
        "fuel_auto_idle_g": ai.summary["fuel_g_total"],
        "fuel_saving_pct": 100.0 * (1.0 - ai.summary["fuel_g_total"] / const.summary["fuel_g_total"]),
        "time_constant_s": const.summary["run_time_s"],
        "time_auto_idle_s": ai.summary["run_time_s"],
        "time_lost_per_exit_s": lost / n,
        "return_time_set_s": (dial_rpm - idle_rpm) / return_rpm_s,
        "time_implied_by_deficit_per_exit_s": (implied - implied_const) / n,
        "energy_balance_error_pct": max(
            const.summary["energy_balance_error_pct"], ai.summary["energy_balance_error_pct"]
        ),
    }


def load_step_cycle(
    p_bar: float = 250.0, low_l_min: float = 30.0, high_l_min: float = 180.0, volume_l: float = 4.0
) -> Cycle:
    """A light second at ``low_l_min``, then a stroke asking ``high_l_min`` at ``p_bar`` (the anti-stall step of
    scenarios/anti_stall_step.yaml as a cycle: levers applied at once)."""
    return Cycle.from_dict(
        {
            "name": "load_step",
            **_instant_one_section(),
            "segments": [
                {"name": "light", "duration_s": 1.0, "actuators": {"a": {"flow_l_min": low_l_min, "p_bar": p_bar}}},
                {"name": "step", "actuators": {"a": {"flow_l_min": high_l_min, "p_bar": p_bar, "volume_l": volume_l}}},
            ],
        },
        origin="load_step",
    )


def anti_stall_check(system, speed_rpm: float = 1200.0, torque_limit_Nm: float = 200.0) -> dict:
    """The load step of :func:`load_step_cycle` at constant ``speed_rpm``: without anti-stall, with the
    under-speed cut on, with the torque limiter at ``torque_limit_Nm``: stall events, lowest speed, cycle time."""
    cyc = load_step_cycle()
    out = {}
    for key, asl in (
        ("off", None),
        ("underspeed", "underspeed=on"),
        ("torque_limiter", f"torque_limit_Nm={torque_limit_Nm:g}"),
    ):
        s = run_cycle(cyc, f"constant:{speed_rpm:g}", system=system, anti_stall=asl).summary
        out[key] = {
            k: s[k]
            for k in (
                "completed",
                "stall_events",
                "min_speed_rpm",
                "cycle_time_s",
                "fuel_g_per_cycle",
                "energy_balance_error_pct",
            )
        }
        out[key]["event"] = s["event"]["message"] if s["event"] else None
    return out
