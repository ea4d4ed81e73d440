"""Results that cannot go stale and options that are honoured (issue 8 section 3): the study's saved task results are
keyed by study config, steady criterion, resolved machine and model code; the config's LS margin is the margin of the
run; every result names the machine that made it."""

import json

import numpy as np
import pytest
import xarray as xr
import yaml
from cli_helpers import cli as _cli

from mobilecosim.machine import Machine
from mobilecosim.studies.config import StudyConfig
from mobilecosim.studies.steady_map import StaleResultsError, run_steady_map, run_tasks
from mobilecosim.studies.tasks import STATUS_OK, Task
from mobilecosim.units import BAR_PA, L_MIN_M3_S

TINY = dict(
    p_ls_min_bar=50.0,
    p_ls_max_bar=150.0,
    n_p_ls=2,
    flow_min_l_min=40.0,
    flow_max_l_min=80.0,
    n_flow=2,
    speed_min_rpm=1500.0,
    speed_max_rpm=2000.0,
    speed_step_rpm=500.0,
)


def _write(path, doc):
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("method", ["fast", "simulated"])
def test_study_margin_bar_is_applied_to_the_circuit(method):
    """margin_bar = 10 bar in the study config: the FC holds 10 bar (not the circuit set's 15) and the valve loss is
    10 bar x Q. The simulated valve loss is the kernel's accumulated valve-loss energy over the window, independent
    of the margin the evaluator reports (regression: before issue 8 the option was ignored: 15 bar, 1.5 kW)."""
    cfg = StudyConfig(**{**TINY, "margin_bar": 10.0})
    q, p = 60.0, 100.0
    tasks = [Task(p, q, 1500.0), Task(p, q, 2000.0)]
    res = run_tasks(method, cfg, tasks, None, in_process=True)
    for t in tasks:
        r = res[t.key]
        assert r["status"] == STATUS_OK, r
        tol = 0.05 if method == "fast" else 0.5  # algebraic FC balance vs a run averaged over 4 cycles
        assert r["margin_bar"] == pytest.approx(10.0, abs=tol)
        assert r["delivered_flow_l_min"] == pytest.approx(q, rel=0.01)
        assert r["valve_loss_kW"] == pytest.approx(10.0 * BAR_PA * q * L_MIN_M3_S / 1e3, rel=0.05)


def test_rerun_with_another_machine_refuses_then_force_recomputes(tmp_path):
    """A rerun into the same --out with a changed machine is refused with one line naming what changed; --force
    discards the old results and recomputes (regression: before issue 8 the old results were silently reused)."""
    cfg = _write(tmp_path / "cfg.yaml", TINY)
    out = tmp_path / "out"
    r = _cli("study", "steady-map", "--config", cfg, "--out", out, "--fast", "--json")
    assert r.returncode == 0, r.stderr
    n_tasks = json.loads(r.stdout)["timing"]["tasks"]
    bigger = _write(
        tmp_path / "bigger_pump.yaml",
        {
            "kind": "machine",
            "name": "paper_bigger_pump",
            "description": "the paper's machine with a 100 cm3 pump",
            "engine": {"set": "yanmar_4tnv98", "datasheet": "yanmar_4tnv98"},
            "pump": {"set": "casappa_lvp84", "overrides": {"displacement_max_cm3_rev": 100}},
            "circuit": "ls_default",
        },
    )
    r = _cli("study", "steady-map", "--config", cfg, "--out", out, "--fast", "--machine", bigger)
    assert r.returncode == 2
    line = r.stderr.strip()
    assert "\n" not in line and "Traceback" not in line
    assert "machine (paper_yanmar_casappa" in line and "paper_bigger_pump" in line and "--force" in line
    r = _cli("study", "steady-map", "--config", cfg, "--out", out, "--fast", "--machine", bigger, "--force", "--json")
    assert r.returncode == 0, r.stderr
    summ = json.loads(r.stdout)
    assert summ["timing"]["tasks_loaded_from_previous_run"] == 0 and summ["timing"]["tasks"] == n_tasks
    assert summ["machine"] == "paper_bigger_pump"
    ds = xr.open_dataset(out / "steady_map_fast.nc")
    assert ds.attrs["machine"] == "paper_bigger_pump"
    m = Machine.from_resolved(json.loads(ds.attrs["machine_resolved"]))
    assert m.params("pump").displacement_max_m3_rev == pytest.approx(100e-6)
    assert m.content_hash() == ds.attrs["machine_hash"]


@pytest.mark.parametrize(
    "change, needle",
    [
        ({"steady": {"max_time_s": 9.0}}, "steady criterion (max_time_s: 8.0 -> 9.0)"),
        ({"n_flow": 3}, "study config (n_flow: 2 -> 3)"),
        ({"margin_bar": 12.0}, "study config (margin_bar: None -> 12.0)"),
    ],
)
def test_rerun_with_changed_config_or_criterion_is_refused(tmp_path, change, needle):
    out = tmp_path / "out"
    run_steady_map(StudyConfig(**TINY), out, method="fast", figures=False)
    with pytest.raises(StaleResultsError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        run_steady_map(StudyConfig(**{**TINY, **change}), out, method="fast", figures=False)


def test_rerun_with_changed_model_code_is_refused(tmp_path, monkeypatch):
    out = tmp_path / "out"
    run_steady_map(StudyConfig(**TINY), out, method="fast", figures=False)
    import mobilecosim.provenance as prov

    monkeypatch.setattr(prov, "model_code_hash", lambda: "0123456789abcdef")
    with pytest.raises(StaleResultsError, match="model code"):
        run_steady_map(StudyConfig(**TINY), out, method="fast", figures=False)
    ds, summ = run_steady_map(StudyConfig(**TINY), out, method="fast", figures=False, force=True)
    assert summ["timing"]["tasks_loaded_from_previous_run"] == 0


def test_results_without_a_study_key_are_not_mixed_in(tmp_path):
    """Task files of an older version (no study key) in the folder: refused, not loaded."""
    part = tmp_path / "out" / "partial_fast"
    part.mkdir(parents=True)
    (part / "p50_q40_n1500.json").write_text(json.dumps({"status": 0, "fuel_rate_g_s": 1.0}))
    with pytest.raises(StaleResultsError, match="without a study key"):
        run_steady_map(StudyConfig(**TINY), tmp_path / "out", method="fast", figures=False)


def test_same_study_resumes_and_result_names_its_machine(tmp_path):
    out = tmp_path / "out"
    ds1, s1 = run_steady_map(StudyConfig(**TINY), out, method="fast")
    ds2, s2 = run_steady_map(StudyConfig(**TINY), out, method="fast")
    assert s2["timing"]["tasks_loaded_from_previous_run"] == s2["timing"]["tasks"] > 0
    np.testing.assert_array_equal(ds1.fuel_rate_g_s.values, ds2.fuel_rate_g_s.values)
    report = (out / "report.md").read_text()
    assert "## Machine" in report and "paper_yanmar_casappa" in report
    resolved = json.loads((out / "machine.json").read_text())
    assert resolved["components"]["engine"]["parameters"]["bore_m"] == {
        "value": 0.098,
        "source": "paper Table 1",
        "set": "yanmar_4tnv98",
    }
    assert Machine.from_resolved(resolved).content_hash() == Machine.load().content_hash()


def test_api_without_out_dir_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ds, summ = run_steady_map(StudyConfig(**TINY), None, method="fast")
    assert list(tmp_path.iterdir()) == []
    assert ds.fuel_rate_g_s.dims == ("p_ls_bar", "flow_l_min", "speed_rpm") and "netcdf" not in summ
