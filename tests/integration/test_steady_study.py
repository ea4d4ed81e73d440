"""The steady-state fuel study: fast path vs simulation, resume after a kill, Dask cluster, config errors."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from cli_helpers import cli

from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.studies.config import StudyConfig
from mobilecosim.studies.steady_map import MANIFEST, STATUS_OK, all_tasks, assemble, run_tasks

MACHINE_MARGIN_BAR = 15.0  # the paper machine's circuit set (ls_default: margin_setting_Pa = 15 bar)
SMALL = dict(
    p_ls_min_bar=30.0,
    p_ls_max_bar=200.0,
    n_p_ls=2,
    flow_min_l_min=40.0,
    flow_max_l_min=120.0,
    n_flow=2,
    speed_min_rpm=1500.0,
    speed_max_rpm=2200.0,
    speed_step_rpm=350.0,
)


def _assert_fast_agrees_with_simulated(cfg, system=None, out=None):
    """Both evaluators on every task of ``cfg``: same status, fuel rate within 1 % (the crank-angle engine runs at
    a rippling speed in the coupled model, the map at constant speed), the governor holds the target speed, the FC
    the machine's margin and the valve the demanded flow."""
    tasks = all_tasks(cfg)
    sim = run_tasks("simulated", cfg, tasks, out and out / "s", system=system, in_process=True)
    fast = run_tasks("fast", cfg, tasks, out and out / "f", system=system, in_process=True)
    n_ok = 0
    for t in tasks:
        a, b = sim[t.key], fast[t.key]
        assert a["status"] == b["status"], (t, a, b)
        if a["status"] == STATUS_OK:
            n_ok += 1
            assert abs(b["fuel_rate_g_s"] - a["fuel_rate_g_s"]) <= 0.01 * a["fuel_rate_g_s"], (t, a, b)
            assert a["speed_mean_rpm"] == pytest.approx(t.speed_rpm, rel=1e-3)
            assert a["margin_bar"] == pytest.approx(MACHINE_MARGIN_BAR, abs=0.5)
            assert a["delivered_flow_l_min"] == pytest.approx(t.flow_l_min, rel=0.01)
    assert n_ok >= 8  # the check did compare a useful number of points


def test_fast_path_agrees_with_simulation_within_1pct(tmp_path):
    """Acceptance of issue 5 on the paper's machine, with the results saved (the resumable path)."""
    _assert_fast_agrees_with_simulated(StudyConfig(**SMALL), out=tmp_path)


def test_second_machine_fast_path_agrees_with_simulation_within_1pct():
    """The same acceptance on the second machine (3-cylinder engine, 45 cm3/rev pump), from the API, in memory."""
    from mobilecosim.machine import Machine

    cfg = StudyConfig(
        p_ls_min_bar=50.0,
        p_ls_max_bar=150.0,
        n_p_ls=2,
        flow_min_l_min=30.0,
        flow_max_l_min=70.0,
        n_flow=2,
        speed_min_rpm=1300.0,
        speed_max_rpm=2000.0,
        speed_step_rpm=350.0,
    )
    _assert_fast_agrees_with_simulated(cfg, system=CoupledSystem.from_machine(Machine.load("perkins_ad3152_ls45")))


def _write_cfg(path, **kw):
    path.write_text(yaml.safe_dump(kw))
    return path


RESUME = dict(
    p_ls_min_bar=20.0,
    p_ls_max_bar=220.0,
    n_p_ls=4,
    flow_min_l_min=30.0,
    flow_max_l_min=150.0,
    n_flow=4,
    speed_min_rpm=1200.0,
    speed_max_rpm=2200.0,
    speed_step_rpm=125.0,
)


def _task_files(partial):
    """Saved task results (not the study-key manifest)."""
    return [f for f in partial.glob("*.json") if f.name != MANIFEST] if partial.exists() else []


def _cli_study(cfg_file, out, *extra):
    return [
        sys.executable,
        "-m",
        "mobilecosim.cli",
        "study",
        "steady-map",
        "--config",
        str(cfg_file),
        "--out",
        str(out),
        "--workers",
        "1",
        "--json",
        *extra,
    ]


def test_killed_study_resumes_to_the_same_dataset(tmp_path):
    """Kill a running study (SIGKILL to its process group), restart it: nothing recomputed, same Dataset.

    The runs use the numba cache as it is (cold after a change of the kernels, warm otherwise): results do not
    depend on whether a kernel was compiled in the running process or loaded from the cache (mobilecosim.jit;
    tests/integration/test_determinism.py checks that directly with an empty cache)."""
    import xarray as xr

    cfg_file = _write_cfg(tmp_path / "cfg.yaml", **RESUME)
    cfg = StudyConfig(**RESUME)
    out = tmp_path / "killed"
    n_total = len(all_tasks(cfg, extra_points=[(50.0, 90.0)]))
    proc = subprocess.Popen(
        _cli_study(cfg_file, out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    n_at_kill = 0
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        n_at_kill = len(_task_files(out / "partial"))
        if n_at_kill >= 20:
            os.killpg(proc.pid, signal.SIGKILL)
            break
        time.sleep(0.02)
    proc.wait(timeout=60)
    assert 20 <= n_at_kill < n_total, f"the kill did not land mid-run ({n_at_kill} of {n_total})"
    saved = len(_task_files(out / "partial"))
    # the restart and the uninterrupted reference run in this process (the killed run needed its own)
    r = cli(*_cli_study(cfg_file, out)[3:])
    assert r.returncode == 0, r.stderr
    import json

    assert json.loads(r.stdout)["timing"]["tasks_loaded_from_previous_run"] == saved
    r = cli(*_cli_study(cfg_file, tmp_path / "full")[3:])
    assert r.returncode == 0, r.stderr
    ds_resumed = xr.open_dataset(out / "steady_map.nc")
    ds_full = xr.open_dataset(tmp_path / "full" / "steady_map.nc")
    for v in ("fuel_rate_g_s", "status", "optimal_speed_rpm", "improvement_vs_1500_pct", "improvement_vs_2000_pct"):
        np.testing.assert_array_equal(ds_resumed[v].values, ds_full[v].values, err_msg=v)


def test_runs_on_a_dask_cluster_with_the_machine_rebuilt_from_its_content(tmp_path):
    """--scheduler path on the second machine: the workers rebuild it from its resolved content (not from a name)
    and give the same results as in-process."""
    from dask.distributed import LocalCluster

    from mobilecosim.machine import Machine

    system = CoupledSystem.from_machine(Machine.load("perkins_ad3152_ls45"))
    cfg = StudyConfig(**{**SMALL, "flow_max_l_min": 80.0, "speed_min_rpm": 1300.0, "speed_max_rpm": 2000.0})
    tasks = all_tasks(cfg)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = run_tasks("fast", cfg, tasks, tmp_path / "d", system=system, scheduler=cluster.scheduler_address)
    local = run_tasks("fast", cfg, tasks, tmp_path / "l", system=system, in_process=True)
    a = assemble(cfg, remote, method="fast")
    b = assemble(cfg, local, method="fast")
    np.testing.assert_array_equal(a.fuel_rate_g_s.values, b.fuel_rate_g_s.values)
    assert np.isfinite(a.fuel_rate_g_s.values).sum() >= 4


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"p_ls_min_bar": 300}, "p_ls range reversed"),
        ({"margin_bar": 0}, "margin_bar=0"),
        ({"speed_min_rpm": 500}, "speed_min_rpm=500 r/min is outside the engine's range"),
        ({"n_flows": 3}, "did you mean 'n_flow'"),
    ],
)
def test_invalid_config_is_a_clear_error(tmp_path, bad, message):
    cfg_file = _write_cfg(tmp_path / "bad.yaml", **bad)
    r = cli("study", "steady-map", "--config", str(cfg_file), "--out", str(tmp_path / "o"), "--fast")
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr


def test_fast_cli_json_figures_and_report(tmp_path):
    """The CLI on the fast path: JSON summary (NaN-free), NetCDF with units, the paper's figures and the report."""
    import json

    import xarray as xr

    cfg_file = _write_cfg(tmp_path / "cfg.yaml", **SMALL)
    out = tmp_path / "fast"
    r = cli("study", "steady-map", "--config", str(cfg_file), "--out", str(out), "--fast", "--json")
    assert r.returncode == 0, r.stderr
    summ = json.loads(r.stdout)
    assert summ["headline"]["n_points"] == 4 and summ["timing"]["tasks"] > 0
    ds = xr.open_dataset(out / "steady_map_fast.nc")
    assert ds.fuel_rate_g_s.dims == ("p_ls_bar", "flow_l_min", "speed_rpm")
    assert ds.system_sfc_g_kWh.attrs["units"] == "g/kWh" and "software_version" in ds.attrs
    for f in (
        "fig14_working_points",
        "fig15_fuel_vs_speed",
        "fig16_optimal_speed",
        "fig17_system_sfc",
        "fig18_improvement_vs_1500",
        "fig19_improvement_vs_2000",
    ):
        assert (out / f"{f}.png").stat().st_size > 5_000, f
    assert "Headline" in (out / "report.md").read_text()
