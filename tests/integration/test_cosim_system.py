"""The coupled engine-pump system: energy bookkeeping, determinism, governor specs, CLI, failures."""

import json

import numpy as np
import pytest
import xarray as xr
from cli_helpers import cli

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.studies.governor_tests import (
    SPEC_MAX_OVERSHOOT_PCT,
    SPEC_MAX_RECOVERY_TIME_S,
    SPEC_MAX_STEADY_STATE_ERROR_PCT,
    check_governor,
)

STEP = {
    "name": "t",
    "duration_s": 3.0,
    "target_speed_rpm": 1800,
    "flow_demand_l_min": [[0, 40], [1, 40], [1, 110]],
    "load_pressure_bar": [[0, 120], [2, 120], [2, 60]],
}


@pytest.fixture(scope="module")
def system():
    return CoupledSystem.default()


@pytest.fixture(scope="module")
def step_run(system):
    return system.simulate(Scenario.from_dict(STEP))


# Links that are exact by construction (docs/theory/cosim.md): the engine's accumulators and its gas content are
# updated with the same flux values (fuel = wall + exhaust + manifold heat + gas content change + indicated work);
# the master's shaft update changes the kinetic energy by exactly the work of the tick, J/2 (w1^2 - w0^2) =
# (Te - Tp - Text) w0 h; the master's pump work and the circuit's shaft work sum the same torques at the same
# held speed. What is left is the round-off of summing some 1500 ticks of float64 terms (n eps = 1500 x 1.1e-16 =
# 1.7e-13 relative for terms of one sign; measured 4e-15, 2e-15 and 8e-15 relative on this run): asserted at
# 1e-12 relative, the order of that bound (it was 1e-9, five orders above what was measured; issue 20).
EXACT_REL = 1e-12
# The hydraulic link of energy_balance is not exact by construction: the circuit's works are trapezoidal sums over
# its sub-steps (second order in the step, like the default method), while the elastic energy of the delivery
# volume is taken from its pressures at the run's two ends; the delivery node also exchanges the volume swept by the
# FC and PC spools (area x spool velocity), which the pilot flow does not count. Measured on this run 9.8e-7 relative
# at 1e-4 s, 6.1e-6 at 2e-4 s, 8.9e-6 at the default 2.5e-4 s, 2.0e-5 at 5e-4 s (with the earlier left-rectangle
# sums: 5.2e-5, 1.1e-4, -, 2.7e-4: first order). The bound of 1e-4 is kept from then (the elastic energy of the
# other volumes, V p^2/(2E) of about 1e-4 m3 at 120 bar = 5 J, 1e-4 of the 46 kJ of hydraulic work, was its
# stated scale); the trapezoidal sums stay an order of magnitude below it at the default step.
HYD_LINK_REL = 1e-4


def test_links_exact_by_construction_close_to_round_off(step_run):
    """fuel -> (wall heat, exhaust, manifold heat, gas energy change, indicated work); brake -> master shaft work;
    brake -> pump shaft + external + kinetic energy change; master pump work -> circuit shaft work."""
    a = step_run.attrs
    for link in ("engine_link_error_pct", "brake_link_error_pct", "shaft_link_error_pct", "pump_shaft_link_error_pct"):
        assert a[link] / 100.0 < EXACT_REL, link
    assert a["hydraulic_link_error_pct"] / 100.0 < HYD_LINK_REL
    # the whole chain closes to the hydraulic link's residual (the other links are exact)
    resid_hyd_J = a["hydraulic_link_error_pct"] / 100.0 * a["energy_hydraulic_J"]
    assert a["energy_balance_error_pct"] / 100.0 * a["energy_fuel_J"] <= resid_hyd_J * (1 + 1e-6) + 1e-6
    # the run did transfer energy to the load through the whole chain
    assert a["energy_load_J"] > 0.3 * a["energy_pump_shaft_J"] > 0
    assert a["energy_fuel_J"] > 2.0 * a["energy_brake_J"]


def _trace_work(p_Pa: np.ndarray, volume_m3: np.ndarray) -> tuple[float, float]:
    """Work of a flow at pressure p from the record: sum over ticks of the mean of the recorded pressures at the
    tick's ends times the volume that passed in the tick, and the bound of that estimate, 1/2 sum |dV| |dp| (exact
    for a pressure monotone within each tick)."""
    dv, dp = np.diff(volume_m3), np.diff(p_Pa)
    return float(np.sum(0.5 * (p_Pa[1:] + p_Pa[:-1]) * dv)), float(0.5 * np.sum(np.abs(dv) * np.abs(dp)))


def test_hydraulic_energy_from_the_recorded_pressures_and_flows(step_run):
    """The circuit's accumulated works (at its 0.25 ms sub-steps) against the recorded delivery pressure and the
    volumes recorded at every 2 ms tick: hydraulic work at the pump outlet (p_D x pump flow) and the work delivered
    through the control valve (load work + valve loss = p_D x valve flow)."""
    d = step_run
    p_d = d.p_delivery_bar.values * 1e5
    assert np.ptp(p_d) > 50e5  # a transient: the estimate is not trivially exact
    for acc, vol in (
        ("hyd_acc_hydraulic_work_J", "hyd_acc_pump_volume_m3"),
        (("hyd_acc_load_work_J", "hyd_acc_valve_loss_J"), "hyd_acc_valve_volume_m3"),
    ):
        w = sum(d[a].values for a in acc) if isinstance(acc, tuple) else d[acc].values
        est, bound = _trace_work(p_d, d[vol].values)
        assert abs((w[-1] - w[0]) - est) <= bound, acc
        assert bound < 2e-3 * (w[-1] - w[0])  # the bound is tight enough to mean something


def test_steady_parts_hold_margin_flow_and_speed(step_run):
    d = step_run
    late = d.time_s > 1.6
    assert float(d.margin_bar[late].mean()) == pytest.approx(15.0, abs=0.5)
    assert float(d.flow_l_min[late & (d.time_s < 2.0)].mean()) == pytest.approx(110.0, rel=0.01)
    # cycle-mean speed held by the governor (the per-tick speed carries the firing ripple)
    assert float(d.speed_rpm[late].mean()) == pytest.approx(1800.0, rel=0.005)


def test_same_inputs_same_outputs_bit_for_bit(system, step_run):
    again = system.simulate(Scenario.from_dict(STEP))
    for v in step_run.data_vars:
        np.testing.assert_array_equal(again[v].values, step_run[v].values, err_msg=v)


def test_governor_meets_paper_specs_on_load_rejection(system):
    r = check_governor(system)
    rej = r["rejection"]
    assert rej["overshoot_pct"] <= SPEC_MAX_OVERSHOOT_PCT
    assert rej["steady_state_error_pct"] < SPEC_MAX_STEADY_STATE_ERROR_PCT
    assert rej["recovery_time_s"] <= SPEC_MAX_RECOVERY_TIME_S
    assert rej["overshoot_pct"] > 0.1  # the step did disturb the speed
    assert r["acceptance"]["steady_state_error_pct"] < SPEC_MAX_STEADY_STATE_ERROR_PCT


OVERLOAD = {
    "name": "overload",
    "duration_s": 6.0,
    "target_speed_rpm": 2000,
    "flow_demand_l_min": 150,
    "load_pressure_bar": [[0, 20], [0.5, 20], [0.5, 230]],
}


def test_overload_stall_is_a_recorded_result(system):
    """150 l/min at 230 bar needs ~60 kW: the engine (46 kW) lugs down and stalls. The stall is a result: the record
    up to it with what happened and when (regression of issue 8: it used to raise SimulationError)."""
    ds = system.simulate(Scenario.from_dict(OVERLOAD))
    a = ds.attrs
    assert a["completed"] == 0 and a["event_kind"] == "stall"
    assert 0.5 < a["event_time_s"] < 6.0  # after the load step, before the end
    assert float(ds.time_s.values[-1]) == a["event_time_s"]  # the record ends at the event
    assert a["event_speed_rpm"] < a["event_limit_rpm"] == system.shaft.speed_min_rpm
    assert "component 'shaft', state 'speed'" in a["event_message"]
    # the recorded speed (start of each tick) falls from the target towards the limit the last tick crossed
    assert ds.speed_rpm.values[0] > 1900.0 and ds.speed_rpm.values[-1] < 0.9 * ds.speed_rpm.values[0]


def test_simulate_cli_stall_writes_results_and_exits_3(tmp_path):
    """Exit code 3 (documented: run did not complete, physical event), not 2 (user error); outputs written."""
    sc = tmp_path / "overload.yaml"
    sc.write_text(json.dumps(OVERLOAD))
    out = tmp_path / "out"
    r = cli("simulate", str(sc), "--out", str(out), "--json")
    assert r.returncode == 3, r.stderr
    summ = json.loads(r.stdout)
    assert summ["completed"] is False and summ["event"]["kind"] == "stall"
    assert "did not complete" in r.stderr and "Traceback" not in r.stderr
    ds = xr.open_dataset(out / "run.nc")
    assert ds.attrs["event_kind"] == "stall" and float(ds.time_s.values[-1]) == summ["event"]["time_s"]
    assert json.loads((out / "summary.json").read_text())["event"]["time_s"] == summ["event"]["time_s"]
    assert (out / "run.png").stat().st_size > 10_000


def test_simulate_cli_writes_results(tmp_path):
    sc = tmp_path / "s.yaml"
    sc.write_text(json.dumps({**STEP, "duration_s": 0.5}))
    out = tmp_path / "out"
    r = cli("simulate", str(sc), "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    summ = json.loads(r.stdout)
    assert summ["duration_s"] == pytest.approx(0.5) and summ["fuel_g"] > 0
    ds = xr.open_dataset(out / "run.nc")
    assert ds.speed_rpm.attrs["units"] == "r/min" and ds.time_s.size == 250
    assert (out / "run.png").stat().st_size > 10_000
    assert not list(out.glob(".*tmp*"))


def test_simulate_cli_no_figure_writes_the_results_without_matplotlib(tmp_path):
    # --no-figure: run.nc and summary.json as always, no run.png, and (a short command) matplotlib is never imported;
    # the figure is otherwise drawn last, after the results are written and printed
    import subprocess
    import sys

    sc = tmp_path / "s.yaml"
    sc.write_text(json.dumps({**STEP, "duration_s": 0.2}))
    out = tmp_path / "out"
    r = cli("simulate", str(sc), "--out", str(out), "--no-figure")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["run.nc", "summary.json"]
    assert r.stdout.strip().splitlines()[-1] == f"written: {out / 'run.nc'}, {out / 'summary.json'}"
    code = (
        "import sys\nfrom mobilecosim.cli import main\nsys.argv = ['mobilecosim', *sys.argv[1:]]\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
        "print('matplotlib' in sys.modules)"
    )
    for flag, imported in (("--no-figure", "False"), ("--figure", "True")):
        p = subprocess.run(
            [sys.executable, "-c", code, "simulate", str(sc), "--out", str(tmp_path / flag), "--json", flag],
            capture_output=True,
            text=True,
        )
        assert p.returncode == 0, p.stderr
        assert p.stdout.split()[-1] == imported, (flag, p.stdout[-200:])
    assert (tmp_path / "--figure" / "run.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"duration_s": -1, "target_speed_rpm": 2000}, "duration_s"),
        ({"duration_s": 1, "target_speed_rpm": 5000}, "target_speed_rpm=5000 r/min is out of range"),
        ({"duration_s": 1, "target_speed_rpm": 2000, "flow_demand_l_min": [[1, 10], [0, 20]]}, "non-decreasing"),
        ({"duration_s": 1, "target_sped_rpm": 2000}, "did you mean 'target_speed_rpm'"),
        (
            {"duration_s": 1, "target_speed_rpm": 1200, "pump_torque_limit_Nm": -5},
            "pump_torque_limit_Nm=-5 N m is out of range: allowed [0, 5000] N m",
        ),
        (
            {"duration_s": 1, "target_speed_rpm": 1200, "underspeed_cut_on_1": [[0, 0], [1, 2]]},
            "underspeed_cut_on_1=2 at t=1 s is out of range: allowed [0, 1]",
        ),
    ],
)
def test_simulate_cli_rejects_bad_scenarios(tmp_path, bad, message):
    sc = tmp_path / "bad.yaml"
    sc.write_text(json.dumps(bad))
    r = cli("simulate", str(sc), "--out", str(tmp_path / "o"))
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr


def test_a_scenario_declaring_fmus_needs_the_opener(system, tmp_path):
    """The core does not import the FMI layer: a scenario that declares FMUs runs only with an opener
    (``open_external``; `mobilecosim simulate` passes the FMI importer), else one error naming the FMU, and
    nothing has run. The opener is called with the scenario."""
    from mobilecosim.errors import InputError

    fmu = tmp_path / "gov.fmu"
    fmu.write_bytes(b"")  # the scenario checks that the file exists; nothing opens it here
    sc = Scenario.from_dict(
        {
            **STEP,
            "duration_s": 0.1,
            "external": [{"fmu": str(fmu), "name": "ecu", "period_s": 0.002, "outputs": {"rack_1": "rack_1"}}],
        }
    )
    with pytest.raises(InputError, match=r"declares FMUs \(external: ecu\).*open_external"):
        system.simulate(sc)
    seen = []

    def opener(s):
        seen.append(s)
        raise InputError("opener called")

    with pytest.raises(InputError, match="opener called"):
        system.simulate(sc, open_external=opener)
    assert seen == [sc]
