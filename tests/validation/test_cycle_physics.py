"""Cycle runs against figures independent of them (issue 9 acceptance, short cycles; docs/cycles.md)."""

import pytest

import mobilecosim as mc
from mobilecosim.cycles import checks, run_cycle
from mobilecosim.cycles.strategies import DEFAULT_STRATEGIES
from mobilecosim.hydraulics import kernel as HK

# What the construction guarantees (issue 20; the account's closure used to be held to issue 9's 1 % of the fuel
# energy, measured 1.4e-4 to 1.9e-3 %): the coupled model's links are exact but for round-off (engine, brake,
# shaft, pump shaft; tests/integration/test_cosim_system.py), so the chain from fuel to the sinks closes to the
# hydraulic link's residual (trapezoidal sums against the oil's elastic energy, second order in the step, bounded by
# 1e-4 of the hydraulic work: test_cosim_system.HYD_LINK_REL; measured 4.9e-6 and, ECO, 6.2e-5 on dig_dump); the
# account swaps the circuit's load work for the valve block's sections, which sum to it but for round-off.
VALVE_BLOCK_LINK_TOL_PCT = 1e-9  # a sum of the same per-tick products in another order (round-off only)
HYD_LINK_REL = 1e-4  # the hydraulic link's bound (above)
ROUND_OFF_REL = 1e-11  # sums over at most 1e4 ticks: n eps = 1.1e-12 (engine link measured 1.4e-14)


def _closes_to_the_hydraulic_residual(a: dict) -> None:
    """The account of a cycle run closes to its hydraulic link's residual (see above); ``a``: CycleRun.account."""
    fuel = a["fuel"]
    split = sum(v for k, v in a.items() if k.startswith(("load_", "compensator_")))
    net = sum(a[n.removesuffix("_J")] for n in HK.ACC_NET_NAMES)  # the netlist's own sinks (relief loss)
    w_hyd = split + a["margin_loss"] + a["pilot"] + a["oil_storage"] + net  # the hydraulic work to its link residual
    assert a["engine_link_error_pct"] / 100.0 < ROUND_OFF_REL, a
    assert a["hydraulic_link_error_pct"] / 100.0 < HYD_LINK_REL, a
    resid_hyd_J = a["hydraulic_link_error_pct"] / 100.0 * w_hyd
    link_J = a["valve_block_link_error_pct"] / 100.0 * max(abs(split), 1.0)
    assert a["closure_error_pct"] / 100.0 * fuel <= resid_hyd_J * (1.0 + 1e-3) + link_J + ROUND_OFF_REL * fuel, a


@pytest.fixture(scope="module")
def system():
    return mc.CoupledSystem.from_machine(mc.load_machine())


def test_constant_strategy_reproduces_the_steady_study(system):
    """Long constant segments at 1800 r/min against the simulated steady evaluator (coupled model to a verified
    steady state, the steady study's path) at the same (p_LS, Q, speed): within 1 % (issue 9). Measured 0.01 %."""
    r = checks.steady_fuel_check(system)
    assert len(r["points"]) == 3
    assert r["max_abs_error_pct"] < 1.0, r


def test_flow_limited_segment_lasts_longer_by_the_delivered_flow_ratio(system):
    """150 l/min asked at 1200 r/min (full displacement gives about 99 l/min) against 2200 r/min (served): the
    20 l stroke lasts longer by the ratio of the steady delivered flows, within 2 % (issue 9). Measured -1.1 %
    (the swash plate's stroke-up at the start of the segment costs both runs alike, a larger share at 2200)."""
    r = checks.flow_limited_duration_check(system)
    assert r["full_displacement_flow_low_l_min"] < r["flow_demand_l_min"] < r["delivered_flow_high_l_min"] + 1.0
    assert abs(r["error_pct"]) < 2.0, r


def test_auto_idle_saves_fuel_and_costs_time_that_grows_with_its_return_time(system):
    """Dig, 8 s idle, dig: auto-idle (4 s delay, 1000 r/min) burns less than the dial speed held, and the second
    dig lasts longer, by less than the return time it is set to, more with a slower return."""
    slow = checks.auto_idle_check(system, return_rpm_s=500.0)  # 2.4 s back from idle
    fast = checks.auto_idle_check(system, return_rpm_s=2000.0)  # 0.6 s
    for r in (slow, fast):
        assert r["idle_exits"] == 1
        assert r["fuel_saving_pct"] > 0.0
        assert 0.0 < r["time_lost_per_exit_s"] < r["return_time_set_s"]
    assert slow["time_lost_per_exit_s"] > fast["time_lost_per_exit_s"]
    assert slow["fuel_saving_pct"] > fast["fuel_saving_pct"]  # longer at low speed


def test_energy_account_closes_on_dig_dump_for_every_shipped_strategy(system):
    for spec in DEFAULT_STRATEGIES:
        run = run_cycle("dig_dump", spec, system=system)
        s, a = run.summary, run.account
        assert s["completed"], (spec, s["event"])
        _closes_to_the_hydraulic_residual(a)
        assert a["valve_block_link_error_pct"] < VALVE_BLOCK_LINK_TOL_PCT, (spec, a)
        # every section's compensator throttles a non-negative power: p_L is the highest section pressure
        assert all(a[k] >= 0.0 for k in a if k.startswith("compensator_")), (spec, a)
        # the volume strokes were delivered (volume-given segments wait for them)
        assert s["volume_missed_l"] == 0.0
        assert s["volume_delivered_by_actuator_l"]["arm"] >= 8.25  # at least the dig stroke


def test_anti_stall_through_a_cycle_run(system):
    """At 1200 r/min a stroke asking 180 l/min at 250 bar after a light second: the pump at full displacement asks
    more torque than the engine gives; without anti-stall the engine stalls (a result: the run stops, one stall
    event); with the under-speed cut on, or the torque limiter at 200 N m (below the 226 N m full-load torque at
    1200 r/min), it does not, and the stroke is delivered."""
    r = checks.anti_stall_check(system)
    assert r["off"]["stall_events"] == 1 and not r["off"]["completed"]
    for k in ("underspeed", "torque_limiter"):
        assert r[k]["completed"] and r[k]["stall_events"] == 0, (k, r[k])
        assert r[k]["min_speed_rpm"] > 600.0
        # the coupled balance closes to the hydraulic residual, at most HYD_LINK_REL of the hydraulic work, which
        # is less than the fuel energy (measured 3.2e-4 and 2.7e-3 %; it was held to 1 %)
        assert r[k]["energy_balance_error_pct"] / 100.0 < HYD_LINK_REL


def test_eco_mode_writes_its_pump_power_limit(system):
    """ECO (1800 r/min, 30 kW): the torque limit P / omega is written at every ECU step; the dig_dump cycle, whose
    digging asks about 36 kW at the shaft, takes longer than without the limit."""
    with_limit = run_cycle("dig_dump", "eco", system=system).summary
    without = run_cycle("dig_dump", "eco:power_limit_kW=1000", system=system).summary
    assert with_limit["limits_applied"]["pump_power_limit_W"] == [30000.0]
    assert with_limit["cycle_time_s"] > without["cycle_time_s"]
    assert with_limit["completed"] and without["completed"]
