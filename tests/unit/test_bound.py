"""The fuel-optimal speed trajectory (cycles/bound.py): on a constant demand it is the best steady speed found
independently (the steady study's fast path, minimised over the feasible speeds of the grid); on a demand step
its speed change respects the rate limit; on the shipped dig_dump cycle it is never worse than any shipped
strategy run on the same quasi-static plant and grid; the schedule strategy it is re-simulated with."""

import numpy as np
import pytest

from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.cycles.bound import (
    bound_problem,
    fit_speed_rule,
    front_fuel,
    optimal_speed_bound,
    parse_bound_options,
    strategy_path,
)
from mobilecosim.cycles.cycle import Cycle
from mobilecosim.cycles.strategies import DEFAULT_STRATEGIES, BoundRule, Schedule, StrategyInputs, parse_strategy
from mobilecosim.errors import InputError
from mobilecosim.machine import Machine
from mobilecosim.units import RPM_RAD_S

STEP_RPM = 20.0  # the default speed grid
RESERVE_PCT = 20.0  # map_based's torque reserve (the bound's default is none): the optimum may sit on it


@pytest.fixture(scope="module")
def system():
    return CoupledSystem.from_machine(Machine.load())


def _one_segment(q_l_min, p_bar, duration_s, idle_s=0.0):
    segs = [{"name": "idle", "idle": True, "duration_s": idle_s}] if idle_s else []
    segs.append(
        {"name": "work", "duration_s": duration_s, "actuators": {"arm": {"flow_l_min": q_l_min, "p_bar": p_bar}}}
    )
    return Cycle.from_dict(
        {"name": "c", "actuators": {"arm": {"max_flow_l_min": 150}}, "segments": segs}, origin="test"
    )


def _best_steady_speed(system, p_bar, q_l_min, speeds):
    """Independently: the steady study's fast path at each grid speed; the least fuel among the speeds that deliver
    the flow with the torque reserve."""
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.evaluators import FastEvaluator
    from mobilecosim.studies.tasks import STATUS_OK

    fe = FastEvaluator(StudyConfig(margin_bar=None), system)
    best, n_best = np.inf, None
    for n in speeds:
        r = fe(p_bar, q_l_min, float(n))
        if r["status"] != STATUS_OK:
            continue
        if r["pump_torque_Nm"] > (1.0 - RESERVE_PCT / 100.0) * fe.map.full_load_torque(float(n)):
            continue
        if r["fuel_rate_g_s"] < best:
            best, n_best = r["fuel_rate_g_s"], float(n)
    return n_best


@pytest.mark.parametrize("q_l_min, p_bar", [(100.0, 120.0), (150.0, 60.0), (140.0, 130.0)])
def test_constant_demand_gives_the_best_steady_speed(system, q_l_min, p_bar):
    b = optimal_speed_bound(_one_segment(q_l_min, p_bar, 6.0), system=system, torque_reserve_pct=RESERVE_PCT)
    n_best = _best_steady_speed(system, p_bar, q_l_min, b.problem.speeds_rpm)
    assert n_best is not None
    # away from the lever ramp at the start and the chaining end (speed back to the start's)
    hold = (b.time_s_points > 1.0) & (b.time_s_points < 5.0)
    n_hold = np.median(b.speed_rpm[hold])
    assert abs(n_hold - n_best) <= STEP_RPM + 1e-9, (n_hold, n_best)


def test_demand_step_respects_the_rate_limit(system):
    up = 800.0  # r/min per s, below the physical rate (full-load torque over the inertia: thousands)
    cyc = _one_segment(150.0, 100.0, 3.0, idle_s=2.0)  # at rest, then a flow only high speeds deliver
    b = optimal_speed_bound(cyc, system=system, up_rpm_s=up, down_rpm_s=up)
    rate = np.diff(b.speed_rpm) / np.diff(b.time_s_points)
    assert np.all(np.abs(rate) <= up * (1.0 + 1e-9))
    assert rate.max() > 0.5 * up  # the step makes it climb (the limit binds)
    free = optimal_speed_bound(cyc, system=system)  # the physical limit alone: faster, never cheaper
    assert free.fuel_g <= b.fuel_g
    J = b.settings["inertia_kg_m2"]
    rate_free = np.diff(free.speed_rpm) / np.diff(free.time_s_points)
    assert rate_free.max() * RPM_RAD_S * J <= b.problem.plant.full_load_Nm.max()


def test_never_worse_than_a_shipped_strategy_on_the_same_plant(system):
    # reserve 0: the shipped strategies keep none (the map-based one its own); a price on time so that a run that
    # is short of flow pays for its longer strokes; the start fixed at the strategy's, the end free, as the run's
    prob = bound_problem("dig_dump", system, torque_reserve_pct=0.0)
    top = prob.speeds_rpm.size - 1
    ref = prob.path_figures([top] * (prob.fuel.shape[0] + 1))
    price = ref["fuel_g"] / ref["time_s"]
    compared = 0
    for spec in (*DEFAULT_STRATEGIES, "bound_rule"):
        path = strategy_path(prob, spec, system)
        fig = prob.path_figures(path)
        assert np.isfinite(fig["fuel_g"]), spec
        opt = prob.solve(time_price_g_s=price, start_rpm=prob.speeds_rpm[path[0]], terminal="free")
        assert opt["fuel_g"] + price * opt["time_s"] <= fig["fuel_g"] + price * fig["time_s"] + 1e-9, spec
        compared += 1
    assert compared == len(DEFAULT_STRATEGIES) + 1


def test_bound_rule_is_the_fit_to_the_bound(system):
    # the shipped bound_rule's defaults are what fit_speed_rule gives on its two training cycles (a change of the
    # bound, the plant or the machine that moves the fit fails here until the defaults are refitted)
    fit = fit_speed_rule(["dig_dump", "levelling"], system)
    rule = parse_strategy("bound_rule")
    assert isinstance(rule, BoundRule)
    assert rule.params == {k: fit[k] for k in rule.params}


def test_schedule_strategy(tmp_path, system):
    f = tmp_path / "s.csv"
    f.write_text("t_s,speed_rpm\n0,1500\n2,2100\n")
    s = parse_strategy(f"schedule:{f}")
    s.prepare(system)
    at = lambda t: s(StrategyInputs(t, 0.0, 0.0, 0.0)) / RPM_RAD_S  # noqa: E731
    assert at(1.0) == pytest.approx(1800.0, rel=1e-12)
    assert at(5.0) == pytest.approx(2100.0, rel=1e-12)  # held after the last point
    assert Schedule.from_points([0.0, 1.0], [1500.0, 1600.0], "x").spec == "schedule:x"
    with pytest.raises(InputError, match="cannot read"):
        parse_strategy(f"schedule:{tmp_path / 'missing.csv'}")
    f.write_text("t_s,speed_rpm\n0,1500\n0,2100\n")
    with pytest.raises(InputError, match="increasing"):
        parse_strategy(f"schedule:{f}")


def test_bound_options_are_checked():
    assert parse_bound_options("speed_step_rpm=10,stage_s=0.05") == {"speed_step_rpm": 10.0, "stage_s": 0.05}
    with pytest.raises(InputError, match="speed_step"):
        parse_bound_options("speed_stp_rpm=10")
    with pytest.raises(InputError, match="give one"):
        parse_bound_options("max_time_s=20,time_price_g_s=1")


def test_front_fuel_is_the_lower_hull():
    front = [
        {"cycle_time_s": 10.0, "fuel_g_per_cycle": 30.0},
        {"cycle_time_s": 11.0, "fuel_g_per_cycle": 29.8},  # above the chord from 10 s to 12 s: not on the hull
        {"cycle_time_s": 12.0, "fuel_g_per_cycle": 29.0},
        {"cycle_time_s": 14.0, "fuel_g_per_cycle": 28.8},
    ]
    assert front_fuel(front, 11.0) == pytest.approx(29.5, rel=1e-12)
    assert front_fuel(front, 9.0) == 30.0  # faster than the fastest optimum: its fuel
    assert front_fuel(front, 20.0) == 28.8  # slower than the slowest: the least fuel of all
    assert all(front_fuel(front, p["cycle_time_s"]) <= p["fuel_g_per_cycle"] for p in front)


def test_time_constraint_through_the_price(system):
    prob = bound_problem("dig_dump", system, speed_step_rpm=40.0, stage_s=0.2)  # coarse: many solves follow
    hard = optimal_speed_bound("dig_dump", problem=prob)  # the default: every demanded flow delivered in time
    t_max = 1.03 * hard.time_s  # 3 % more time allowed
    b = optimal_speed_bound("dig_dump", problem=prob, max_time_s=t_max)
    assert b.time_s <= t_max * (1.0 + 1e-12)
    assert b.fuel_g < hard.fuel_g  # the time it may take more is worth fuel
    assert b.dual_fuel_g <= b.fuel_g + 1e-9  # the dual bound lies below the trajectory it comes with
    free = optimal_speed_bound("dig_dump", problem=prob, time_price_g_s=0.0)  # time free: the least fuel
    assert free.fuel_g <= b.fuel_g
    with pytest.raises(InputError, match="max_time_s=15 s per cycle is below"):
        optimal_speed_bound("dig_dump", problem=prob, max_time_s=15.0)  # the cycle takes 16.6 s at the least
