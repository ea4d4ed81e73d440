"""What a cycle file's clock means and what a cycle study counts: ``start_s`` as a time from the start of the
repetition, idle segments that cost their duration (no reaction time added around a pause), the valve-capacity
check on the flows that run at the same time, and a Pareto set that counts the volume a run did not deliver."""

import pytest

from mobilecosim.cycles.cycle import Cycle
from mobilecosim.cycles.operator import Operator
from mobilecosim.errors import InputError

PERIOD_S = 0.01  # the operator's default sampling period: segment starts fall on its exchanges
ROUND_OFF = 1e-9  # the clock is a sum of exact periods: equal up to round-off

ACTS = {"boom": {"max_flow_l_min": 100}, "arm": {"max_flow_l_min": 120}}


def _cycle(*segs, reaction_s=0.3, repetitions=1):
    return Cycle.from_dict(
        {
            "name": "c",
            "actuators": ACTS,
            "repetitions": repetitions,
            "operator": {"reaction_time_s": reaction_s},
            "segments": list(segs),
        }
    )


def _starts(cyc, t_end=30.0):
    """Drive the operator alone (the stand-in circuit delivers every demand); start time of every segment."""
    op = Operator(cyc)
    op.start(0.0, {})
    v, k = 0.0, 0
    while not op.done and k * PERIOD_S < t_end:
        t = k * PERIOD_S
        out = op.step(t, {"time_s": t, "circuit_acc.valve_volume_m3": v})
        v += out["flow_demand_m3_s"] * PERIOD_S
        k += 1
    return {r.name: r.t_start_s for r in op.records}


MOVE_A = {"name": "a", "duration_s": 2.0, "actuators": {"boom": {"flow_l_min": 60, "p_bar": 50}}}


def test_start_s_is_the_time_from_the_start_of_the_repetition():
    """Before: the gap was an idle segment with the reaction time added before and after it, so a segment given
    at 5 s started at 2 + 0.3 + 3 + 0.3 = 5.6 s."""
    cyc = _cycle(
        MOVE_A,
        {"name": "b", "start_s": 5.0, "duration_s": 1.0, "actuators": {"arm": {"lever_1": 0.5, "p_bar": 50}}},
        repetitions=2,
    )
    op = Operator(cyc)
    op.start(0.0, {})
    v, k = 0.0, 0
    starts = []
    while not op.done and k < 3000:
        t = k * PERIOD_S
        out = op.step(t, {"time_s": t, "circuit_acc.valve_volume_m3": v})
        v += out["flow_demand_m3_s"] * PERIOD_S
        k += 1
    starts = [(r.name, r.t_start_s) for r in op.records]
    b = [t for n, t in starts if n == "b"]
    a = [t for n, t in starts if n == "a"]
    assert b[0] == pytest.approx(5.0, abs=ROUND_OFF)
    # the second repetition starts one reaction time after b ends (6 s), and its b 5 s after that
    assert a[1] == pytest.approx(6.3, abs=ROUND_OFF)
    assert b[1] == pytest.approx(a[1] + 5.0, abs=ROUND_OFF)


def test_a_segment_placed_too_close_starts_one_reaction_time_after_its_predecessor():
    cyc = _cycle(
        MOVE_A, {"name": "b", "start_s": 2.1, "duration_s": 1.0, "actuators": {"arm": {"flow_l_min": 40, "p_bar": 50}}}
    )
    assert _starts(cyc)["b"] == pytest.approx(2.3, abs=ROUND_OFF)


@pytest.mark.parametrize("idle_s, b_start_s", [(1.0, 3.0), (0.1, 2.3)])
def test_an_idle_segment_costs_its_duration(idle_s, b_start_s):
    """Before: an idle segment cost its duration plus twice the reaction time (3.6 s and 2.7 s here). A pause
    shorter than the reaction time still leaves the operator one reaction time after the last move."""
    cyc = _cycle(
        MOVE_A,
        {"name": "pause", "idle": True, "duration_s": idle_s},
        {"name": "b", "duration_s": 1.0, "actuators": {"arm": {"flow_l_min": 40, "p_bar": 50}}},
    )
    starts = _starts(cyc)
    assert starts["pause"] == pytest.approx(2.0, abs=ROUND_OFF)
    assert starts["b"] == pytest.approx(b_start_s, abs=ROUND_OFF)


def test_consecutive_moves_keep_the_reaction_time_between_them():
    cyc = _cycle(MOVE_A, {"name": "b", "duration_s": 1.0, "actuators": {"arm": {"flow_l_min": 40, "p_bar": 50}}})
    assert _starts(cyc)["b"] == pytest.approx(2.3, abs=ROUND_OFF)


@pytest.fixture(scope="module")
def paper_system():
    import mobilecosim as mc

    return mc.CoupledSystem.from_machine(mc.load_machine())


def test_valve_capacity_counts_the_flows_that_run_at_the_same_time(paper_system):
    """Two 200 l/min sections used one after the other within a segment: 200 l/min at most at any time, within
    the fully open valve's 296.7 l/min (paper machine). Before, the check added the full-lever flows (400 l/min)
    and refused the schedule."""
    acts = {"boom": {"max_flow_l_min": 200}, "arm": {"max_flow_l_min": 200}}
    seg = {
        "name": "s",
        "duration_s": 4.0,
        "actuators": {
            "boom": {"lever_1": [[0, 1.0], [1.5, 1.0], [2.0, 0.0]], "p_bar": 100},
            "arm": {"lever_1": [[0, 0.0], [2.0, 0.0], [2.5, 1.0]], "p_bar": 100},
        },
    }
    cyc = Cycle.from_dict({"name": "c", "actuators": acts, "segments": [seg]})
    assert cyc.simultaneous_flow_l_min(cyc.segments[0]) == pytest.approx((200.0, 0.0))
    cyc.check_machine(paper_system)  # accepted
    # the same two sections together exceed the valve: refused with the time and the sum
    both = {**seg, "actuators": {"boom": {"lever_1": 1.0, "p_bar": 100}, "arm": {"lever_1": 0.6, "p_bar": 100}}}
    cyc2 = Cycle.from_dict({"name": "c2", "actuators": acts, "segments": [both]})
    with pytest.raises(InputError) as e:
        cyc2.check_machine(paper_system)
    msg = str(e.value)
    assert "320 l/min at t=0 s" in msg and "296.7 l/min" in msg and "\n" not in msg


def _run(strategy, fuel_g, time_s, missed_l):
    """A run's summary and account as the study assembles them (the figures the Pareto set reads)."""
    return {
        "summary": {
            "strategy": strategy,
            "fuel_g_per_cycle": fuel_g,
            "cycle_time_s": time_s,
            "fuel_g_per_h": fuel_g / time_s * 3600.0,
            "volume_missed_l": missed_l,
            "completed": True,
        },
        "account": {"closure_error_pct": 0.0, "fuel": 1.0},
        "segments": [],
    }


def test_the_pareto_set_counts_the_volume_not_delivered():
    """A time-given cycle takes the same time under every strategy: constant 1500 r/min burns less than 2200 but
    misses 4.12 l against 2.21 l (the issue's port of the dig cycle). Before, 1500 r/min alone was the Pareto set;
    a run that burns less and misses more is a trade-off, not a better run."""
    import mobilecosim as mc
    from mobilecosim.cycles.study import assemble

    runs = [
        _run("constant:speed_rpm=2200", 40.0, 20.0, 2.21),
        _run("constant:speed_rpm=1500", 33.0, 20.0, 4.12),
        _run("constant:speed_rpm=1800", 36.0, 20.0, 4.50),
    ]
    _ds, s = assemble(_cycle(MOVE_A), mc.load_machine(), runs, [r["summary"]["strategy"] for r in runs])
    pareto = {r["strategy"]: r["pareto"] for r in s["table"]}
    assert pareto == {
        "constant:speed_rpm=2200": True,
        "constant:speed_rpm=1500": True,
        "constant:speed_rpm=1800": False,
    }
