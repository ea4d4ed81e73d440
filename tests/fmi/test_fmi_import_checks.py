"""FMU blocks in the master: pass-throughs, units, an FMU that ends the run, sources, checks before the run.

The FMUs are the C test block of tests/fmi/c_block (y = u + y0 + rate * time, an Integer step counter, fmi2Discard
past stop_time_s) with model descriptions written per test (tests_fmi_helpers.write_block_fmu)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from tests_fmi_helpers import write_block_fmu

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.errors import InputError
from mobilecosim.fmi.importer import FmuBlock, blocks_from_scenario, same_unit
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

ROUNDING = 1e-9  # same arithmetic in double precision: differences only from the order of operations
BASE = {
    "name": "pass",
    "duration_s": 0.4,
    "target_speed_rpm": [[0, 1900], [0.2, 1900], [0.2, 2000]],
    "flow_demand_l_min": [[0, 60], [0.1, 60], [0.1, 100]],
    "load_pressure_bar": [[0, 150], [0.3, 150], [0.3, 90]],
}


@pytest.fixture(scope="module")
def base_native(system):
    return system.simulate(Scenario.from_dict(BASE))


@pytest.mark.parametrize(
    "signal, unit, var, scale",
    [
        ("p_load_Pa", "Pa", "p_load_bar", BAR_PA),
        ("flow_demand_m3_s", None, "flow_l_min", L_MIN_M3_S),
        ("target_speed_rad_s", "rad/s", "target_speed_rpm", RPM_RAD_S),
    ],
)
def test_a_feedthrough_on_a_signal_passes_the_profile(
    system, c_block_so, tmp_path, base_native, signal, unit, var, scale
):
    """A feedthrough FMU that reads and writes the same signal passes the scenario's profile (it read its own held
    output, 0, before): the run equals the native one to rounding."""
    units = {"u": unit, "y": unit} if unit else {}
    fmu = write_block_fmu(c_block_so, tmp_path / "fb.fmu", units)
    blk = FmuBlock(fmu, period_s=system.h, name="fb", inputs={"u": signal}, outputs={"y": signal})
    try:
        ds = system.simulate(Scenario.from_dict(BASE), external=[blk])
    finally:
        blk.close()
    assert ds.attrs["completed"] == 1
    for v in ("speed_rpm", "p_load_bar", "target_speed_rpm", "flow_l_min", "pump_torque_Nm"):
        x, y = ds[v].values, base_native[v].values
        assert np.max(np.abs(x - y)) <= ROUNDING * np.max(np.abs(y)), v
    held = ds[f"ext_fb_{signal}"].values
    assert np.all(held > 0.0)
    if var != "flow_l_min":  # the profile itself (the flow is recorded as the valve's flow, not its demand)
        np.testing.assert_allclose(held / scale, base_native[var].values, rtol=ROUNDING)


@pytest.mark.parametrize(
    "declared, signal",
    [("m", "p_load_Pa"), ("m/s", "target_speed_rad_s"), ("bar", "p_load_Pa"), ("Pa", "external_torque_Nm")],
)
def test_an_output_in_another_unit_is_refused_in_one_line(c_block_so, tmp_path, declared, signal):
    fmu = write_block_fmu(c_block_so, tmp_path / "u.fmu", {"y": declared})
    with pytest.raises(InputError) as e:
        FmuBlock(fmu, period_s=0.002, outputs={"y": signal})
    msg = str(e.value)
    assert "\n" not in msg and "u.fmu" in msg and "'y'" in msg and f"'{declared}'" in msg and signal in msg
    assert "allow_unit_mismatch" in msg


def test_input_units_are_checked_and_equal_units_in_other_spellings_pass(c_block_so, tmp_path):
    fmu = write_block_fmu(c_block_so, tmp_path / "in.fmu", {"u": "m"})
    with pytest.raises(InputError, match=r"input 'u' is in 'm' but is wired to 'speed_rad_s' in 'rad/s'"):
        FmuBlock(fmu, period_s=0.002, inputs={"u": "speed_rad_s"}, outputs={"y": "rack_1"})
    typed = write_block_fmu(c_block_so, tmp_path / "typed.fmu", typed={"y": "m"})  # the unit of a declaredType
    with pytest.raises(InputError, match=r"output 'y' is in 'm' but is wired to 'p_load_Pa' in 'Pa'"):
        FmuBlock(typed, period_s=0.002, outputs={"y": "p_load_Pa"})
    ok = write_block_fmu(c_block_so, tmp_path / "ok.fmu", {"u": "N.m", "y": "1"})
    blk = FmuBlock(ok, period_s=0.002, inputs={"u": "engine_torque_Nm"}, outputs={"y": "rack_1"})
    assert blk.record_units == {"rack_1": "1"}
    for declared, si in (
        ("kg.m2.s-2", "N.m"),
        ("N*m", "N.m"),
        ("m^3/s", "m3/s"),
        ("rad.s-1", "rad/s"),
        ("kg/(m.s2)", "Pa"),
    ):
        assert same_unit(None, declared, si), declared
    for declared, si in (("bar", "Pa"), ("1/s", "rad/s"), ("l/min", "m3/s"), ("furlong", "m")):
        assert not same_unit(None, declared, si), declared


def test_an_accepted_unit_mismatch_is_recorded_with_the_declared_unit(system, c_block_so, tmp_path):
    """allow_unit_mismatch (the scenario's fmu entry) accepts it; the record says the FMU's unit, not 'SI'."""
    fmu = write_block_fmu(c_block_so, tmp_path / "m.fmu", {"y": "m"})
    sc = Scenario.from_dict(
        {
            **BASE,
            "duration_s": 0.02,
            "external": [
                {
                    "fmu": str(fmu),
                    "name": "len",
                    "period_s": 0.002,
                    "outputs": {"y": "external_torque_Nm"},
                    "parameters": {"y0": 5.0},
                    "record": ["counter"],
                    "allow_unit_mismatch": True,
                }
            ],
        }
    )
    ds = system.simulate(sc, open_external=blocks_from_scenario)
    assert ds["ext_len_external_torque_Nm"].attrs["units"] == "m"
    assert ds["ext_len_counter"].attrs["units"] == ""
    np.testing.assert_array_equal(ds["ext_len_external_torque_Nm"].values, 5.0)


def test_a_source_gives_its_value_at_t_k_from_its_start_value(system, c_block_so, tmp_path):
    """A source FMU (no inputs): the value held from t_k is the FMU's value at t_k (its start value at t_0), not the
    one at t_k + period; the Integer counter under `record` is recorded (as float): k steps done at t_k."""
    fmu = write_block_fmu(c_block_so, tmp_path / "src.fmu", {"y": "N.m"})
    y0, rate, period = 10.0, 100.0, 0.01
    blk = FmuBlock(
        fmu,
        period_s=period,
        name="src",
        outputs={"y": "external_torque_Nm"},
        parameters={"y0": y0, "rate": rate},
        record=["counter"],
    )
    try:
        ds = system.simulate(Scenario.from_dict({**BASE, "duration_s": 0.1}), external=[blk])
    finally:
        blk.close()
    t = ds.time_s.values
    t_k = np.floor(t / period + 1e-9) * period  # the exchange the value at t is held from
    np.testing.assert_allclose(ds["ext_src_external_torque_Nm"].values, y0 + rate * t_k, rtol=1e-12)
    np.testing.assert_allclose(ds.external_torque_Nm.values, y0 + rate * t_k, rtol=1e-12)
    np.testing.assert_array_equal(ds["ext_src_counter"].values, np.round(t_k / period))


def test_a_communication_step_shorter_than_the_fmus_step_is_warned(c_block_so, tmp_path):
    fmu = write_block_fmu(c_block_so, tmp_path / "w.fmu", step_size_s=0.01)
    with pytest.warns(UserWarning, match=r"period_s=0.002 s is shorter than its DefaultExperiment stepSize=0.01 s"):
        FmuBlock(fmu, period_s=0.002, outputs={"y": "rack_1"})
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FmuBlock(fmu, period_s=0.01, outputs={"y": "rack_1"})  # equal: no warning


def test_an_fmu_that_ends_the_run_is_a_result_with_exit_3(tmp_path, c_block_so):
    """fmi2Discard (the FMU terminated) at t = 0.25 s of a 0.5 s run: the record up to 0.25 s is written, the
    summary names the FMU and the time, exit 3 (not 2, the user-error code)."""
    import xarray as xr

    write_block_fmu(c_block_so, tmp_path / "stop.fmu", {"y": "N.m"})
    sc = {
        **BASE,
        "duration_s": 0.5,
        "external": [
            {
                "fmu": "stop.fmu",
                "name": "stopper",
                "period_s": 0.01,
                "inputs": {"u": "external_torque_Nm"},
                "outputs": {"y": "external_torque_Nm"},
                "parameters": {"stop_time_s": 0.25},
                "record": ["counter"],
            }
        ],
    }
    (tmp_path / "sc.yaml").write_text(yaml.safe_dump(sc))
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "mobilecosim.cli",
            "simulate",
            str(tmp_path / "sc.yaml"),
            "--out",
            str(tmp_path / "out"),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert r.returncode == 3, r.stderr[-2000:]
    assert "Traceback" not in r.stderr and "stopper" in r.stderr and "fmi2Discard" in r.stderr
    summ = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summ["completed"] is False
    assert summ["event"]["kind"] == "external_stop" and summ["event"]["block"] == "stopper"
    assert summ["event"]["time_s"] == pytest.approx(0.25, abs=1e-12)
    ds = xr.open_dataset(tmp_path / "out" / "run.nc")
    assert ds.time_s.values[-1] == pytest.approx(0.248, abs=1e-12)  # the ticks before the refused step
    assert ds["ext_stopper_counter"].values[-1] == 25.0  # steps done: 0-0.01 ... 0.24-0.25
    ds.close()


def test_a_missing_fmu_file_is_reported_while_the_scenario_is_read(tmp_path):
    """Scenario validation refuses the missing file before FMPy (or the machine) is loaded."""
    sc = {**BASE, "external": [{"fmu": "nothere.fmu", "period_s": 0.002, "outputs": {"y": "rack_1"}}]}
    (tmp_path / "sc.yaml").write_text(yaml.safe_dump(sc))
    code = (
        "import sys\nfrom mobilecosim.cosim.scenario import Scenario\nfrom mobilecosim.errors import InputError\n"
        f"try:\n    Scenario.from_yaml({str(tmp_path / 'sc.yaml')!r})\nexcept InputError as e:\n"
        "    print(e)\nprint('fmpy' in sys.modules)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False)
    lines = r.stdout.strip().splitlines()
    assert r.returncode == 0, r.stderr[-2000:]
    assert len(lines) == 2 and "nothere.fmu does not exist" in lines[0] and lines[1] == "False", r.stdout
