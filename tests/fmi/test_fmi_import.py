"""FMUs and Python blocks in the master (mobilecosim.cosim.external, mobilecosim.fmi.importer).

References are native runs of the same scenario: a block that computes what the native component computes, at the
macro step, must give the native run to rounding (the mechanism adds no delay and no hold error); a block at a
longer period must change its destination only at its exchange ticks."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from cli_helpers import cli

from mobilecosim.cosim.external import ConstantBlock, FunctionBlock
from mobilecosim.cosim.scenario import Scenario
from mobilecosim.errors import InputError, SimulationError
from mobilecosim.fmi.importer import FmuBlock
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

SIGNALS = ["speed_rpm", "fuel_rate_g_s", "pump_torque_Nm", "p_delivery_bar", "rack_1"]
ROUNDING = 1e-9  # same arithmetic in double precision: differences only from the order of operations


def _c_governor(path, system, period_s=2e-3):
    g = system.governor.params
    return FmuBlock(
        path,
        period_s=period_s,
        inputs={"omega_rad_s": "speed_rad_s", "omega_target_rad_s": "target_speed_rad_s"},
        outputs={"rack_1": "rack_1"},
        start={"start_rack_1": "rack_1", "start_omega_rad_s": "speed_rad_s"},
        parameters={
            "kp_1_per_rad_s": g.kp_1_per_rad_s,
            "ki_1_per_rad": g.ki_1_per_rad,
            "tracking_time_s": g.tracking_time_s,
            "rack_min_1": g.rack_min_1,
            "rack_max_1": g.rack_max_1,
            "speed_window_rad": math.radians(g.speed_window_deg),
        },
    )


def _max_rel(a, b, v):
    x, y = a[v].values, b[v].values
    return float(np.max(np.abs(x - y)) / max(np.max(np.abs(x)), 1e-12))


def test_c_governor_fmu_in_the_load_step_matches_the_native_governor(system, c_governor_fmu):
    """Acceptance: scenarios/load_step.yaml with the C PI governor FMU (same gains) in place of the native one;
    mean speed and fuel within 0.5 %; the same control law in the same double arithmetic agrees to rounding."""
    from pathlib import Path

    sc = Scenario.from_yaml(Path(__file__).parents[2] / "scenarios" / "load_step.yaml")
    nat = system.simulate(sc)
    blk = _c_governor(c_governor_fmu, system)
    try:
        ext = system.simulate(sc, external=[blk])
    finally:
        blk.close()
    d_speed = abs(ext.speed_rpm.mean() / nat.speed_rpm.mean() - 1)
    fuel_n, fuel_e = nat.engine_acc_fuel_injected_kg.values[-1], ext.engine_acc_fuel_injected_kg.values[-1]
    assert d_speed < 5e-3 and abs(fuel_e / fuel_n - 1) < 5e-3
    for v in SIGNALS:
        assert _max_rel(nat, ext, v) < ROUNDING, v
    np.testing.assert_allclose(ext["ext_PIGovernor_rack_1"].values, nat.rack_1.values, rtol=ROUNDING)


def test_exported_governor_fmu_replaces_the_native_governor(system, fmus, short_scenario, short_native):
    blk = FmuBlock(
        fmus["governor"],
        period_s=2e-3,
        name="gov",
        inputs={"omega_rad_s": "speed_rad_s", "omega_target_rad_s": "target_speed_rad_s"},
        outputs={"rack_1": "rack_1"},
        start={"start_rack_1": "rack_1", "start_omega_rad_s": "speed_rad_s"},
    )
    try:
        ext = system.simulate(short_scenario, external=[blk])
    finally:
        blk.close()
    for v in SIGNALS:
        assert _max_rel(short_native, ext, v) < ROUNDING, v


def _circuit_fmu_block(fmus, **start):
    return FmuBlock(
        fmus["circuit"],
        period_s=2e-3,
        name="pump",
        inputs={"omega_rad_s": "speed_rad_s", "flow_demand_m3_s": "flow_demand_m3_s", "p_load_Pa": "p_load_Pa"},
        outputs={"pump_torque_Nm": "pump_torque_Nm"},
        record=["p_delivery_Pa"],
        parameters={"valve_from_flow_demand": True, **start},
        start={} if start else {"start_omega_rad_s": "speed_rad_s"},
    )


def test_whole_circuit_fmu_in_the_master_reproduces_the_native_circuit(system, fmus, short_scenario):
    """The exported circuit FMU in place of the native circuit (the block writes the pump torque), from the same
    start as a native master run: its inputs are the scenario's valve and load profiles as master signals; the FMU
    runs the same kernel at the same held speed, so the runs agree to rounding."""
    st = system.scenario_start(short_scenario)
    run = dict(
        duration_s=short_scenario.duration_s,
        omega0_rad_s=st.omega_start,
        profiles=st.profiles,
        rack0=st.rack0,
        omega_history_rad_s=st.omega0,
    )
    nat = system.master(st.e0, st.x0, st.u0).run(**run).data
    blk = _circuit_fmu_block(fmus, start_omega_rad_s=st.omega0)  # the speed the native x0 is steady at
    try:
        ext = system.master(st.e0, st.x0, st.u0, pump=False, external_circuit=True).run(**run, external=[blk]).data
    finally:
        blk.close()
    for v in ("speed_rpm", "rack_1", "pump_torque_Nm", "engine_acc_fuel_injected_kg"):
        assert _max_rel(nat, ext, v) < ROUNDING, v
    # the FMU's delivery pressure after its step over tick k is the native state recorded at the end of tick k
    np.testing.assert_allclose(ext["ext_pump_p_delivery_Pa"].values / BAR_PA, nat.p_delivery_bar.values, rtol=ROUNDING)


def test_scenario_with_a_whole_circuit_fmu(system, fmus, short_scenario, short_native):
    """End to end through simulate(): the FMU's steady start gives the start torque, and the energy account closes
    (the shaft work into the FMU leaves the system). The start's one-cycle phase correction holds the block at its
    start torque (the native start runs the circuit in that cycle), which shifts the start speed by ~1e-4: the
    runs then agree to 1e-3 in speed and 0.1 % in mean fuel rate and pump torque."""
    blk = _circuit_fmu_block(fmus)
    try:
        ext = system.simulate(short_scenario, external=[blk])
    finally:
        blk.close()
    assert _max_rel(short_native, ext, "speed_rpm") < 1e-3
    for v in ("fuel_rate_g_s", "pump_torque_Nm"):
        assert float(ext[v].mean() / short_native[v].mean()) == pytest.approx(1.0, abs=1e-3), v
    # exact by construction but for round-off: with the circuit outside, its shaft work is a sink of the account
    # (1000 ticks: n eps = 1.1e-13 relative; it was held to 0.1 %)
    assert ext.attrs["energy_balance_error_pct"] / 100.0 < 1e-12
    assert "p_delivery_bar" not in ext and "ext_pump_p_delivery_Pa" in ext


def test_python_load_block_reproduces_the_scenario_profiles(system, short_scenario, short_native):
    """A load model as a Python block (load pressure and flow demand) writing what the profiles give."""

    def load(t, v):
        return {
            "p_load_Pa": (150.0 if t < 1.5 else 60.0) * BAR_PA,
            "flow_demand_m3_s": (40.0 if t < 1.0 else 120.0) * L_MIN_M3_S,
        }

    blk = FunctionBlock(
        load, start=load, period_s=2e-3, inputs=(), outputs=("p_load_Pa", "flow_demand_m3_s"), name="load"
    )
    sc = Scenario.from_dict(
        {**short_scenario.model_dump(exclude={"external"}), "flow_demand_l_min": 0.0, "load_pressure_bar": 0.0}
    )  # the profiles are replaced by the block
    ext = system.simulate(sc, external=[blk])
    for v in SIGNALS:
        assert _max_rel(short_native, ext, v) < ROUNDING, v


def test_speed_strategy_block_holds_its_output_between_exchanges(system):
    """A strategy at 20 ms (10 macro steps): the target changes only at exchange ticks and is the value the block
    returned there; it sees the speed of the tick it is called at."""
    seen = []

    def strategy(t, v):
        seen.append((t, v["speed_rad_s"], v["circuit.p_L_Pa"]))
        return {"target_speed_rad_s": (1800.0 if t < 0.3 else 2000.0) * RPM_RAD_S + 0.01 * len(seen)}

    blk = FunctionBlock(
        strategy,
        period_s=0.02,
        inputs=("speed_rad_s", "circuit.p_L_Pa"),
        outputs=("target_speed_rad_s",),
        name="strategy",
    )
    sc = Scenario.from_dict(
        {"name": "s", "duration_s": 0.6, "target_speed_rpm": 1800, "flow_demand_l_min": 60, "load_pressure_bar": 100}
    )
    ds = system.simulate(sc, external=[blk])
    tgt = ds.target_speed_rpm.values * RPM_RAD_S
    assert len(seen) == 30
    for j, (t, w, p_l) in enumerate(seen):
        k = int(round(t / system.h))
        assert k == 10 * j
        np.testing.assert_allclose(tgt[k : k + 10], tgt[k], rtol=0, atol=0)
        assert tgt[k] == pytest.approx((1800.0 if t < 0.3 else 2000.0) * RPM_RAD_S + 0.01 * (j + 1), rel=1e-14)
        assert w == pytest.approx(ds.speed_rpm.values[k] * RPM_RAD_S, rel=1e-14)
        assert p_l == pytest.approx(ds.p_load_bar.values[k] * BAR_PA, rel=1e-14)
    assert ds.speed_rpm.values[-1] > 1900.0  # the engine followed the raised target
    # the account closes to its hydraulic link's residual (tests/integration/test_cosim_system.py; it was 0.1 %)
    a = ds.attrs
    resid_hyd_J = a["hydraulic_link_error_pct"] / 100.0 * a["energy_hydraulic_J"]
    assert a["energy_balance_error_pct"] / 100.0 * a["energy_fuel_J"] <= resid_hyd_J * (1 + 1e-6) + 1e-6


def test_external_torque_block_equals_the_torque_profile(system):
    base = {"name": "t", "duration_s": 0.4, "target_speed_rpm": 1800, "flow_demand_l_min": 60, "load_pressure_bar": 100}
    nat = system.simulate(Scenario.from_dict({**base, "external_torque_Nm": 50.0}))
    blk = ConstantBlock({"external_torque_Nm": 50.0}, period_s=0.01, name="brake")
    ext = system.simulate(Scenario.from_dict(base), external=[blk])
    for v in SIGNALS:
        assert _max_rel(nat, ext, v) < ROUNDING, v


def test_bad_blocks_get_one_clear_error(system, fmus, short_scenario):
    def f(t, v):
        return {"rack_1": 0.5}

    cases = [
        (FunctionBlock(f, period_s=0.003, inputs=(), outputs=("rack_1",)), "integer multiple"),
        (FunctionBlock(f, period_s=0.002, inputs=("sped_rad_s",), outputs=("rack_1",)), "unknown input signal"),
        (FunctionBlock(f, period_s=0.002, inputs=(), outputs=("rack",)), "unknown output destination 'rack'"),
    ]
    for blk, msg in cases:
        with pytest.raises(InputError, match=msg):
            system.simulate(short_scenario, external=[blk])
    st = system.scenario_start(short_scenario)
    torque = FunctionBlock(lambda t, v: {"pump_torque_Nm": 1.0}, period_s=0.002, inputs=(), outputs=("pump_torque_Nm",))
    with pytest.raises(InputError, match="without the native circuit"):
        system.master(st.e0, st.x0, st.u0).run(0.1, st.omega0, st.profiles, rack0=st.rack0, external=[torque])
    with pytest.raises(SimulationError, match="returned no value for 'rack_1'"):
        system.simulate(
            short_scenario, external=[FunctionBlock(lambda t, v: {}, period_s=0.002, inputs=(), outputs=("rack_1",))]
        )
    two = [FunctionBlock(f, period_s=0.002, inputs=(), outputs=("rack_1",), name=n) for n in ("a", "b")]
    with pytest.raises(InputError, match="both write 'rack_1'"):
        system.simulate(short_scenario, external=two)
    with pytest.raises(InputError, match="no variable 'rack'"):
        FmuBlock(fmus["governor"], period_s=0.002, outputs={"rack": "rack_1"})
    with pytest.raises(InputError, match="causality 'input'"):
        FmuBlock(fmus["governor"], period_s=0.002, outputs={"omega_rad_s": "rack_1"})
    with pytest.raises(InputError, match="does not exist"):
        FmuBlock(fmus["governor"].with_name("missing.fmu"), period_s=0.002, outputs={"rack_1": "rack_1"})


def test_scenario_file_with_the_c_governor_fmu_runs_from_the_cli(tmp_path, system, c_governor_fmu):
    """A scenario file declares the FMU (path relative to the file); `mobilecosim simulate` runs it and records the
    FMU's output; a missing FMU file is one error line, exit 2."""
    import shutil

    import xarray as xr

    shutil.copy(c_governor_fmu, tmp_path / "gov.fmu")
    g = system.governor.params
    sc = {
        "name": "fmu_gov",
        "duration_s": 0.5,
        "target_speed_rpm": 1900,
        "flow_demand_l_min": 80,
        "load_pressure_bar": 120,
        "external": [
            {
                "fmu": "gov.fmu",
                "name": "ecu",
                "period_s": 0.002,
                "inputs": {"omega_rad_s": "speed_rad_s", "omega_target_rad_s": "target_speed_rad_s"},
                "outputs": {"rack_1": "rack_1"},
                "start": {"start_rack_1": "rack_1", "start_omega_rad_s": "speed_rad_s"},
                "parameters": {"kp_1_per_rad_s": g.kp_1_per_rad_s, "ki_1_per_rad": g.ki_1_per_rad},
            }
        ],
    }
    (tmp_path / "sc.yaml").write_text(yaml.safe_dump(sc))
    r = cli("simulate", str(tmp_path / "sc.yaml"), "--out", str(tmp_path / "out"), "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    ds = xr.open_dataset(tmp_path / "out" / "run.nc")
    np.testing.assert_array_equal(ds["ext_ecu_rack_1"].values, ds.rack_1.values)
    sc["external"][0]["fmu"] = "nothere.fmu"
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(sc))
    r = cli("simulate", str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "out2"))
    assert r.returncode == 2 and "nothere.fmu does not exist" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "out2" / "run.nc").exists()
