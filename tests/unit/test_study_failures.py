"""Issue 19: failed tasks of a steady study are failures (counted, named, exit 1 unless --allow-failed), not points
"not served"; the speed sweep follows the machine; the paper's headline is quoted only for the paper's machine."""

from __future__ import annotations

import json

import pytest
import yaml
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.errors import InputError
from mobilecosim.machine import Machine
from mobilecosim.studies.config import PAPER_SPEED_RANGE_RPM, StudyConfig, default_speed_range_rpm, is_paper_machine
from mobilecosim.studies.report import PAPER_HEADLINE, write_report
from mobilecosim.studies.steady_map import assemble, headline
from mobilecosim.studies.tasks import RESULT_FIELDS, STATUS_FAILED, STATUS_OK, all_tasks

TINY = dict(
    n_p_ls=2,
    n_flow=2,
    p_ls_min_bar=50.0,
    p_ls_max_bar=100.0,
    flow_min_l_min=30.0,
    flow_max_l_min=60.0,
    speed_step_rpm=500.0,
)
FAIL_SPEED = 1500.0  # the fake evaluator's tasks at this speed fail (it is a baseline speed too)


def _ok(speed):
    r = {f: 1.0 for f in RESULT_FIELDS}
    r.update(status=STATUS_OK, fuel_rate_g_s=1.0 + 1e-6 * (speed - 1700.0) ** 2)
    return r


class _FakeEvaluator:
    def __call__(self, p_ls_bar, flow_l_min, speed_rpm):
        if speed_rpm == FAIL_SPEED:
            return {"status": STATUS_FAILED, "reason": "over-speed: t=0.0000 s: (fake)"}
        return _ok(speed_rpm)


def test_an_over_speed_is_a_failed_task_not_an_infeasible_point():
    """The target above the driveline's over-speed limit trips at t = 0 (in the start run that sets the shaft's
    phase): status failed with the event's message, never a property of the working point (the study then counts
    and names it, below)."""
    from mobilecosim.studies.evaluators import SimulatedEvaluator

    m = Machine.load().with_params("driveline", speed_max_rpm=2000.0)
    ev = SimulatedEvaluator(StudyConfig(**TINY), CoupledSystem.from_machine(m))
    r = ev(50.0, 30.0, 2200.0)
    assert r["status"] == STATUS_FAILED and r["reason"].startswith("over-speed: t=0.0000 s"), r


@pytest.fixture
def fake_evaluator(monkeypatch):
    monkeypatch.setattr("mobilecosim.studies.evaluators.make_evaluator", lambda *a, **k: _FakeEvaluator())


@pytest.mark.parametrize("allow", [False, True])
def test_failed_tasks_are_counted_named_and_exit_1(tmp_path, fake_evaluator, allow):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(TINY))
    out = tmp_path / "o"
    r = CliRunner().invoke(
        app,
        [
            "study",
            "steady-map",
            "--fast",
            "--config",
            str(cfg),
            "--out",
            str(out),
            "--json",
            *(["--allow-failed"] if allow else []),
        ],
    )
    assert r.exit_code == (0 if allow else 1), r.output
    summ = json.loads(r.stdout)
    failed = summ["failed_tasks"]
    # every task at 1500 r/min failed: the four grid points and the Fig. 15 point (50 bar, 90 l/min)
    assert sorted((f["p_ls_bar"], f["flow_l_min"], f["speed_rpm"]) for f in failed) == [
        (50.0, 30.0, 1500.0),
        (50.0, 60.0, 1500.0),
        (50.0, 90.0, 1500.0),
        (100.0, 30.0, 1500.0),
        (100.0, 60.0, 1500.0),
    ]
    assert summ["timing"]["tasks_failed"] == len(failed) == 5
    assert all(f["reason"] == "over-speed: t=0.0000 s: (fake)" for f in failed)
    assert "study incomplete: 5 of" in r.stderr and "1500 r/min: over-speed" in r.stderr
    # a failed baseline run is not a point "not served" by that speed
    assert summ["headline"]["share_not_served_by_1500_pct"] == 0.0
    report = (out / "report.md").read_text()
    assert "**5 tasks failed**" in report and "| 100 | 30 | 1500 | over-speed: t=0.0000 s: (fake) |" in report


def test_a_study_without_failures_exits_0_and_names_none(tmp_path, monkeypatch):
    class Ok:
        def __call__(self, p, q, n):
            return _ok(n)

    monkeypatch.setattr("mobilecosim.studies.evaluators.make_evaluator", lambda *a, **k: Ok())
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(TINY))
    r = CliRunner().invoke(
        app, ["study", "steady-map", "--fast", "--config", str(cfg), "--out", str(tmp_path / "o"), "--json"]
    )
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["failed_tasks"] == [] and "tasks failed" not in (tmp_path / "o/report.md").read_text()


def test_the_default_speed_sweep_is_the_machines():
    """Before: 1200-2200 r/min whatever the machine. The Perkins machine: data sheet full-load range from
    1000 r/min, rated 2000 r/min (the pump's 800-2600 and the engine model's 800-2400 r/min do not narrow it)."""
    paper, perkins = Machine.load(), Machine.load("perkins_ad3152_ls45")
    assert default_speed_range_rpm(paper) == PAPER_SPEED_RANGE_RPM == (1200.0, 2200.0)
    assert default_speed_range_rpm(perkins) == (1000.0, 2000.0)
    cfg = StudyConfig(**TINY).for_machine(perkins)
    assert (cfg.speed_min_rpm, cfg.speed_max_rpm) == (1000.0, 2000.0)
    # an end the config sets is kept; the other is the machine's
    half = StudyConfig(**TINY, speed_min_rpm=1100.0).for_machine(perkins)
    assert (half.speed_min_rpm, half.speed_max_rpm) == (1100.0, 2000.0)
    with pytest.raises(InputError, match="speed_min_rpm=2100 r/min is beyond the machine's default speed_max_rpm"):
        StudyConfig(**TINY, speed_min_rpm=2100.0).for_machine(perkins)
    # the paper's machine keeps the paper's sweep, and so the study key of its shipped runs
    assert (
        StudyConfig(**TINY).for_machine(paper).model_dump()
        == StudyConfig(**TINY, speed_min_rpm=1200.0, speed_max_rpm=2200.0).model_dump()
    )


def test_the_pump_narrows_the_default_sweep():
    m = Machine.load("perkins_ad3152_ls45").with_params("pump", speed_max_rpm=1800.0)
    assert default_speed_range_rpm(m) == (1000.0, 1800.0)


def test_the_paper_machine_is_recognised_by_its_engine_and_pump():
    paper = Machine.load()
    assert is_paper_machine(paper)
    assert is_paper_machine(paper.with_params("circuit", margin_setting_Pa=20e5))  # a study margin
    assert not is_paper_machine(paper.with_params("pump", displacement_max_m3_rev=63e-6))
    assert not is_paper_machine(Machine.load("perkins_ad3152_ls45"))


@pytest.mark.parametrize("name,quoted", [("paper_yanmar_casappa", True), ("perkins_ad3152_ls45", False)])
def test_the_papers_headline_is_quoted_only_for_its_machine(tmp_path, name, quoted):
    """Before: every report quoted the paper's "up to 10 %" whatever the machine."""
    cfg = StudyConfig(**TINY)
    ds = assemble(cfg, {t.key: _ok(t.speed_rpm) for t in all_tasks(cfg)}, method="fast")
    path = write_report(ds, headline(ds, cfg), {}, tmp_path, machine=Machine.load(name))
    assert (PAPER_HEADLINE in path.read_text()) is quoted
