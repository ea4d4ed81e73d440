"""Cycle files and strategy specs: validation (one line naming what is wrong), the shipped cycles, parsing, and
the virtual operator's segment logic on a stand-in circuit (no engine)."""

import math

import pytest

from mobilecosim.cycles.cycle import (
    Cycle,
    available_cycles,
    load_cycle,
    profile_function,
    profile_integral,
    profile_value,
)
from mobilecosim.cycles.operator import Operator
from mobilecosim.cycles.strategies import (
    AutoIdle,
    CallableStrategy,
    Constant,
    StrategyInputs,
    parse_strategy,
    parse_sweep,
    short_label,
    strategy_listing,
)
from mobilecosim.errors import InputError
from mobilecosim.units import L_MIN_M3_S, RPM_RAD_S

ROUND_OFF = 1e-9  # relative/absolute bound where the stand-in circuit makes a result exact by construction


@pytest.fixture(scope="module")
def paper_system():
    import mobilecosim as mc

    return mc.CoupledSystem.from_machine(mc.load_machine())


BASE = {
    "name": "t",
    "actuators": {"boom": {"max_flow_l_min": 100}, "arm": {"max_flow_l_min": 120}},
    "segments": [{"name": "lift", "actuators": {"boom": {"flow_l_min": 60, "p_bar": 100, "volume_l": 2.0}}}],
}


def _with_segments(*segs, **top):
    return {**BASE, **top, "segments": list(segs)}


@pytest.mark.parametrize(
    "bad, words",
    [
        (
            _with_segments({"name": "s", "actuators": {"boom": {"flow_l_min": 60, "p_bar": 100, "volume_l": -1.0}}}),
            ["segment 's', actuator 'boom': volume_l=-1 l is out of range"],
        ),
        (
            _with_segments({"name": "s", "actuators": {"stick": {"flow_l_min": 60, "p_bar": 100, "volume_l": 1.0}}}),
            ["unknown actuator 'stick'", "boom, arm"],
        ),
        (
            _with_segments(
                {"name": "a", "duration_s": 3.0, "actuators": {"boom": {"flow_l_min": 60, "p_bar": 50}}},
                {"name": "b", "start_s": 2.0, "duration_s": 1.0, "actuators": {"arm": {"flow_l_min": 60, "p_bar": 50}}},
            ),
            ["segment 'b'", "start_s=2", "overlaps", "ends at 3"],
        ),
        (
            _with_segments({"name": "s", "actuators": {"boom": {"flow_l_min": 60, "p_bar": 400, "volume_l": 1.0}}}),
            ["segment 's', actuator 'boom': p_bar=400 bar is out of range"],
        ),
        (
            _with_segments({"name": "s", "actuators": {"boom": {"flow_l_min": 160, "p_bar": 100, "volume_l": 1.0}}}),
            ["flow_l_min=160", "max_flow_l_min=100"],
        ),
        (
            _with_segments(
                {
                    "name": "s",
                    "duration_s": 2.0,
                    "actuators": {"boom": {"flow_l_min": 60, "p_bar": 100, "volume_l": 1.0}},
                }
            ),
            ["either duration_s or volumes"],
        ),
        (
            _with_segments({"name": "s", "actuators": {"boom": {"flow_l_min": 60, "p_bar": 100}}}),
            ["give duration_s or a volume_l"],
        ),
        (
            _with_segments(
                {"name": "s", "idle": True, "duration_s": 2.0, "actuators": {"boom": {"flow_l_min": 60, "p_bar": 100}}}
            ),
            ["idle segment has no actuators"],
        ),
        (
            _with_segments(
                {
                    "name": "s",
                    "duration_s": 2.0,
                    "actuators": {"boom": {"flow_l_min": [[0, 10], [3, 10]], "p_bar": 100}},
                }
            ),
            ["segment 's': actuator 'boom': profile point at t=3 s beyond the segment's duration_s=2"],
        ),
        (
            _with_segments(
                {
                    "name": "s",
                    "duration_s": 2.0,
                    "actuators": {"boom": {"flow_l_min": 10, "lever_1": 0.5, "p_bar": 100}},
                }
            ),
            ["exactly one of flow_l_min or lever_1"],
        ),
        ({**BASE, "repetitions": 0}, ["repetitions=0"]),
        ({**BASE, "segmentz": []}, ["unknown key 'segmentz'", "segments"]),
    ],
)
def test_bad_cycle_files_get_one_line_naming_what_is_wrong(bad, words):
    with pytest.raises(InputError) as e:
        Cycle.from_dict(bad, origin="bad.yaml")
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("cycle bad.yaml:")
    for w in words:
        assert w in msg, msg


def test_pressure_above_the_relief_of_the_machine(paper_system):
    c = Cycle.from_dict(
        _with_segments({"name": "s", "actuators": {"boom": {"flow_l_min": 60, "p_bar": 270, "volume_l": 1.0}}}),
        origin="hi.yaml",
    )
    with pytest.raises(InputError) as e:
        c.check_machine(paper_system)
    msg = str(e.value)
    # 280 bar pressure compensator - 15 bar LS margin (ls_default)
    assert "p_bar=270 bar" in msg and "relief" in msg and "<= 265 bar" in msg and "\n" not in msg


def test_shipped_cycles_load_and_name_their_sources():
    names = available_cycles()
    assert {"dig_dump", "levelling", "mixed_shift"} <= set(names)
    for n in names:
        c = load_cycle(n)
        assert c.sources and c.description
    ms = load_cycle("mixed_shift")
    idle = ms.idle_time_nominal_s()
    assert idle == pytest.approx(29.0)  # 10 + 12 + 7 s of idle segments
    with pytest.raises(InputError, match="neither a file nor a shipped cycle"):
        load_cycle("no_such_cycle")


def test_start_s_gap_becomes_idle_and_repetitions_repeat():
    c = Cycle.from_dict(
        _with_segments(
            {"name": "a", "duration_s": 2.0, "actuators": {"boom": {"flow_l_min": 60, "p_bar": 50}}},
            {"name": "b", "start_s": 5.0, "duration_s": 1.0, "actuators": {"arm": {"lever_1": 0.5, "p_bar": 50}}},
            repetitions=2,
        )
    )
    flat = c.flat_segments()
    assert [s.name for s in flat] == ["a", "b_gap", "b"] * 2
    assert flat[1].idle and flat[1].duration_s == pytest.approx(3.0)
    # lever -> flow: half of the arm's 120 l/min
    assert c.flow_m3_s("arm", flat[2].actuators["arm"], 0.0) == pytest.approx(60 * L_MIN_M3_S)


def test_csv_table_segment(tmp_path):
    (tmp_path / "t.csv").write_text("t_s,boom_flow_l_min,boom_p_bar\n0,0,50\n1,60,80\n3,60,80\n")
    (tmp_path / "c.yaml").write_text(
        "name: tab\nactuators: {boom: {max_flow_l_min: 100}}\nsegments:\n  - {name: s, table: t.csv}\n"
    )
    c = Cycle.from_yaml(tmp_path / "c.yaml")
    seg = c.segments[0]
    assert seg.duration_s == pytest.approx(3.0)
    assert profile_integral(seg.actuators["boom"].flow_l_min, 0.0, 3.0) == pytest.approx(30.0 + 120.0)
    (tmp_path / "d.csv").write_text("t_s,stick_flow_x\n0,1\n")
    (tmp_path / "d.yaml").write_text(
        "name: tab\nactuators: {boom: {max_flow_l_min: 100}}\nsegments:\n  - {name: s, table: d.csv}\n"
    )
    with pytest.raises(InputError, match="table column 'stick_flow_x'"):
        Cycle.from_yaml(tmp_path / "d.yaml")


class _FakeCircuit:
    """Delivers a fixed fraction of the demanded flow (a pump at its displacement limit) for the operator."""

    def __init__(self, fraction):
        self.fraction, self.v = fraction, 0.0

    def advance(self, q_demand, dt):
        self.v += self.fraction * q_demand * dt


def _drive(cyc, fraction, t_end=60.0):
    op = Operator(cyc)
    circ = _FakeCircuit(fraction)
    out = op.start(0.0, {})
    t = 0.0
    while not op.done and t < t_end:
        out = op.step(t, {"time_s": t, "circuit_acc.valve_volume_m3": circ.v})
        circ.advance(out["flow_demand_m3_s"], op.period_s)
        t = round(t + op.period_s, 10)
    return op


def test_operator_volume_segment_lasts_longer_when_the_pump_delivers_less():
    cyc = Cycle.from_dict(
        {**BASE, "operator": {"reaction_time_s": 0.0, "lever_ramp_1_s": 1000.0, "lever_release_1_s": 1000.0}}
    )
    full, half = _drive(cyc, 1.0), _drive(cyc, 0.5)
    d_full, d_half = full.records[0].duration_s, half.records[0].duration_s
    # 2 l at 60 l/min = 2 s; at half the flow 4 s. The stand-in circuit delivers a fixed fraction exactly and the
    # end is interpolated inside the 10 ms period, so duration and volume are exact up to round-off
    assert d_full == pytest.approx(2.0, rel=ROUND_OFF)
    assert d_half / d_full == pytest.approx(2.0, rel=ROUND_OFF)
    assert half.records[0].delivered_m3["boom"] == pytest.approx(2e-3, rel=ROUND_OFF)
    assert half.records[0].missed_m3()["boom"] == 0.0


def test_operator_releases_ahead_of_the_stroke_end():
    """Released at 4 /s of 100 l/min: the flow falls from 60 l/min to zero in 0.15 s; the release starts so that
    its flow completes the 2 l (within one 10 ms period of flow): the stroke lasts V/Q + t_rel/2."""
    cyc = Cycle.from_dict(
        {**BASE, "operator": {"reaction_time_s": 0.0, "lever_ramp_1_s": 1000.0, "lever_release_1_s": 4.0}}
    )
    op = _drive(cyc, 1.0)
    r = op.records[0]
    q = 60 * L_MIN_M3_S
    assert r.delivered_m3["boom"] == pytest.approx(2e-3, abs=q * 0.01)
    # the release starts at an exchange, so the stroke ends within one 10 ms operator period of V/Q + t_rel/2
    assert r.duration_s == pytest.approx(2e-3 / q + 0.5 * 0.15, abs=op.period_s)


def test_operator_time_segment_keeps_its_clock_and_records_the_missed_volume():
    cyc = Cycle.from_dict(
        _with_segments(
            {
                "name": "t",
                "duration_s": 3.0,
                "actuators": {"boom": {"flow_l_min": 60, "p_bar": 80}, "arm": {"flow_l_min": 30, "p_bar": 120}},
            },
            operator={"reaction_time_s": 0.5, "lever_ramp_1_s": 1000.0, "lever_release_1_s": 1000.0},
        )
    )
    op = _drive(cyc, 0.6)
    r = op.records[0]
    assert r.duration_s == pytest.approx(3.0, abs=ROUND_OFF)  # 3 s is a whole number of 10 ms periods
    asked = {"boom": 60 * L_MIN_M3_S * 3.0, "arm": 30 * L_MIN_M3_S * 3.0}
    for a in asked:  # flow sharing: each section gets 60 % of its demand; 40 % is missed
        assert r.delivered_m3[a] == pytest.approx(0.6 * asked[a], rel=ROUND_OFF)
        assert r.missed_m3()[a] == pytest.approx(0.4 * asked[a], rel=ROUND_OFF)


def test_operator_lever_ramp_and_load_pressure_of_the_valve_block():
    cyc = Cycle.from_dict(
        _with_segments(
            {
                "name": "t",
                "duration_s": 1.0,
                "actuators": {"boom": {"lever_1": 1.0, "p_bar": 80}, "arm": {"flow_l_min": 30, "p_bar": 120}},
            },
            operator={"reaction_time_s": 0.0, "lever_ramp_1_s": 2.0},
        )
    )
    op = Operator(cyc)
    op.start(0.0, {})
    outs = [op.step(k * 0.01, {"circuit_acc.valve_volume_m3": 0.0}) for k in range(60)]
    # boom ramps at 2 x 100 l/min per s: 1 l/min per 10 ms step... after 0.25 s it carries 50 l/min
    assert outs[25]["demand_boom_m3_s"] == pytest.approx(2.0 * 100 * L_MIN_M3_S * 0.26, rel=1e-6)
    # the pump sees the highest section pressure of the moving sections
    assert outs[30]["p_load_Pa"] == pytest.approx(120e5)


def test_strategy_specs():
    assert parse_strategy("constant:2000")(StrategyInputs(0, 0, 0, 0)) == pytest.approx(2000 * RPM_RAD_S)
    s = parse_strategy("auto_idle:delay_s=3,idle_rpm=1100")
    assert isinstance(s, AutoIdle) and s.params["delay_s"] == 3.0 and s.params["idle_rpm"] == 1100.0
    assert s.spec.startswith("auto_idle:speed_rpm=2200,idle_rpm=1100,delay_s=3")
    key, runs = parse_sweep("auto_idle:delay_s=2,4,8,idle_rpm=1100")
    assert key == "delay_s" and [r.params["delay_s"] for r in runs] == [2.0, 4.0, 8.0]
    assert all(r.params["idle_rpm"] == 1100.0 for r in runs)
    for bad, words in (
        ("nope", "unknown; shipped"),
        ("constant:speed=1", "unknown parameter 'speed'"),
        ("constant:x", "not a number"),
        ("auto_idle:delay_s=-1", "delay_s=-1"),
        ("constant:speed_rpm=1,2", "a sweep is --sweep"),
    ):
        with pytest.raises(InputError, match=words):
            parse_strategy(bad)
    with pytest.raises(InputError, match="exactly one parameter with several values"):
        parse_sweep("auto_idle:delay_s=2")
    assert isinstance(parse_strategy(lambda inp: 200.0), CallableStrategy)
    assert short_label(runs[0].spec) == "auto_idle:speed_rpm=2200,idle_rpm=1100,delay_s=2"
    listing = {d["name"]: d for d in strategy_listing()}
    assert set(listing) == {"constant", "eco", "auto_idle", "map_based", "feed_forward", "bound_rule", "schedule"}
    assert listing["schedule"]["description"].startswith("A time-indexed speed schedule ``schedule:FILE``")
    assert "\n" not in listing["schedule"]["description"]


def test_auto_idle_timer_and_return_rate(paper_system):
    s = AutoIdle(speed_rpm=2000, idle_rpm=1000, delay_s=2.0, return_rpm_s=500.0, drop_rpm_s=1e6)
    s.prepare(paper_system)
    s.reset()
    n = {}
    for k in range(0, 601):
        t = k * 0.01
        demand = 1e-3 if (t < 1.0 or t >= 5.0) else 0.0
        n[round(t, 2)] = s(StrategyInputs(t, demand, 0.0, 0.0)) / RPM_RAD_S
    assert n[2.9] == pytest.approx(2000.0)  # demand ended at 1 s; the 2 s delay runs until 3 s
    assert n[3.1] == pytest.approx(1000.0)
    # a lever moves at 5 s: back at 500 r/min per s, one 10 ms ECU step (5 r/min) already at 5 s
    assert n[5.0] == pytest.approx(1005.0, abs=1e-6)
    assert n[6.0] == pytest.approx(1505.0, abs=1e-6)
    assert math.isclose(max(n.values()), 2000.0)


def test_anti_stall_switches_parse():
    from mobilecosim.cycles.run import AntiStall

    a = AntiStall.parse("torque_limit_Nm=180,underspeed=on")
    assert a.torque_limit_Nm == 180.0 and a.underspeed is True
    assert AntiStall.parse("off") is None and AntiStall.parse(None) is None
    for bad, words in (
        ("limit=3", "unknown key 'limit'"),
        ("torque_limit_Nm=-5", "torque_limit_Nm=-5"),
        ("underspeed", "KEY=VALUE"),
    ):
        with pytest.raises(InputError, match=words):
            AntiStall.parse(bad)


def test_strategy_parameters_checked_against_the_engine(paper_system):
    with pytest.raises(InputError, match="speed_rpm=3000 r/min outside the engine's speed range"):
        Constant(3000).prepare(paper_system)


# ---- the exchange's fast forms give the same bits as the plain ones (docs/cycles.md, "Speed") ----------------
PROFILES = (
    60.0,
    7,
    [[0.0, 40.0]],
    [[0, 90], [3.0, 90], [3.5, 0]],
    [[0.2, 50.0], [1.0, 20.0]],
    [[0, 0.2], [0.3, 0.9], [0.7, 0.9], [0.7, 0.5], [1.1, 0.6], [1.5, 0.1], [1.9, 0.8]],
    [[0, 1e-3], [1 / 3, 2 / 3], [0.5, 0.1], [0.5, 0.3], [2 / 3, 1 / 7], [1, 0.0], [1, 0.0], [2.5, 1e5]],
)


def test_profile_function_gives_the_bits_of_profile_value():
    """The operator's compiled profiles (plain floats, bisection) repeat np.interp's operations in its order, so the
    values are equal bit for bit (no tolerance): at, between, before and after the points, at repeated times (a
    step), with one point, with up to 4 points (numpy's linear search) and more (its bisection), with factors."""
    import struct

    times = [-1.0, 0.0, 1e-12, 0.2, 0.3, 1 / 3, 0.5, 0.7, 0.7 + 1e-15, 1.0, 1.9, 3.0, 3.25, 3.5, 10.0]
    times += [0.01 * k for k in range(400)] + [round(0.01 * k, 10) for k in range(400)]
    for v in PROFILES:
        for scale in ((), (L_MIN_M3_S,), (100.0, L_MIN_M3_S), (1e5,)):
            f = profile_function(v, scale)
            assert callable(f) == (not isinstance(v, (int, float)))
            for t in times:
                ref = profile_value(v, t)
                for s in scale:
                    ref = ref * s
                got = f(t) if callable(f) else f
                assert struct.pack("<d", got) == struct.pack("<d", ref), (v, scale, t, got, ref)


def test_operator_step_values_is_step_in_order():
    """The sequence form the master calls returns what step returns, in the order of outputs + record."""
    cyc = Cycle.from_dict(
        _with_segments(
            {
                "name": "t",
                "duration_s": 1.0,
                "actuators": {
                    "boom": {"lever_1": [[0, 0.2], [0.5, 1.0]], "p_bar": 80},
                    "arm": {"flow_l_min": 30, "p_bar": [[0, 50], [1, 150]]},
                },
            },
            {"name": "v", "actuators": {"boom": {"flow_l_min": 50, "p_bar": 90, "volume_l": 0.3}}},
            operator={"reaction_time_s": 0.1, "lever_ramp_1_s": 3.0},
        )
    )
    a, b = Operator(cyc), Operator(cyc)
    a.start(0.0, {})
    b.start(0.0, {})
    keys = (*a.outputs, *a.record)
    v = 0.0
    for k in range(300):
        t = k * 0.01
        out = a.step(t, {"time_s": t, "circuit_acc.valve_volume_m3": v})
        assert b.step_values(t, (t, v)) == [out[n] for n in keys]
        v += 0.8 * out["flow_demand_m3_s"] * 0.01
    assert a.done and b.done and a.results() == b.results()


def test_cycle_run_through_step_or_step_values_is_the_same(paper_system, monkeypatch):
    """The master calls step_values where a block has it and step otherwise (an operator whose step is overridden
    below step_values): the two runs are equal bit for bit."""
    import numpy as np

    from mobilecosim.cosim.external import sequence_form
    from mobilecosim.cycles import run as run_mod
    from mobilecosim.cycles.run import run_cycle

    class DictOperator(Operator):
        def step(self, t_s, values):
            return super().step(t_s, values)

    cyc = Cycle.from_dict({**BASE, "operator": {"reaction_time_s": 0.0}})
    assert sequence_form(Operator(cyc)) is not None and sequence_form(DictOperator(cyc)) is None
    fast = run_cycle(cyc, "constant:2000", system=paper_system)
    monkeypatch.setattr(run_mod, "Operator", DictOperator)
    plain = run_cycle(cyc, "constant:2000", system=paper_system)
    assert fast.summary["completed"] and fast.segments == plain.segments
    assert {k: v for k, v in fast.summary.items() if k != "wall_s"} == {
        k: v for k, v in plain.summary.items() if k != "wall_s"
    }
    for name in fast.traces.data_vars:
        assert np.array_equal(fast.traces[name].values, plain.traces[name].values), name
