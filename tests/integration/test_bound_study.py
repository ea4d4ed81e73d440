"""``study cycle --bound`` end to end on a short cycle (in process): the bound's run ``schedule:bound`` from the
written schedule, every run's gap to the bound and the share of the saving, the report's section, and the
command's one-line error for bound options without ``--bound``."""

import json

import numpy as np
from cli_helpers import cli as _cli

from mobilecosim.cycles import Cycle
from mobilecosim.cycles.strategies import parse_strategy
from mobilecosim.cycles.study import BOUND_LABEL, BOUND_SCHEDULE, REPORT, SUMMARY, run_cycle_study

SHORT = {
    "name": "short",
    "operator": {"reaction_time_s": 0.2, "lever_ramp_1_s": 5.0},
    "actuators": {"boom": {"max_flow_l_min": 100}, "swing": {"max_flow_l_min": 80}},
    "segments": [
        {
            "name": "lift",
            "actuators": {
                "boom": {"flow_l_min": 80, "p_bar": 120, "volume_l": 2.0},
                "swing": {"flow_l_min": 40, "p_bar": 80},
            },
        },
        {"name": "wait", "idle": True, "duration_s": 0.5},
        {"name": "turn", "duration_s": 1.0, "actuators": {"swing": {"flow_l_min": 60, "p_bar": 90}}},
    ],
}


def test_study_with_the_bound(tmp_path):
    out = tmp_path / "study"
    ds, s = run_cycle_study(
        Cycle.from_dict(SHORT, origin="short"),
        ["constant:2200"],
        out,
        in_process=True,
        figures=False,
        bound={"speed_step_rpm": 40.0, "stage_s": 0.2},  # a coarse grid: the test is of the study's plumbing
    )
    rows = {r["strategy"]: r for r in s["table"]}
    assert BOUND_LABEL in rows and rows[BOUND_LABEL]["completed"]
    b = s["bound"]
    # the optimum on the quasi-static plant is below the constant highest speed there, and the re-simulated run
    # below the constant-speed run of the coupled model
    assert b["fuel_g_per_cycle"] < b["reference_fuel_g_per_cycle"]
    assert rows[BOUND_LABEL]["fuel_g_per_cycle"] < rows["constant:speed_rpm=2200"]["fuel_g_per_cycle"]
    assert rows["constant:speed_rpm=2200"]["saving_reached_pct"] == 0.0
    assert np.all(np.isfinite(ds["fuel_vs_bound_pct"].values))
    # the written schedule runs as a strategy and gives the bound's speeds
    sched = parse_strategy(f"schedule:{out / BOUND_SCHEDULE}")
    assert sched._n.min() >= b["min_rpm"] and sched._n.max() <= b["max_rpm"]
    assert "## The bound" in (out / REPORT).read_text()
    assert json.loads((out / SUMMARY).read_text())["bound"]["fuel_g_per_cycle"] == b["fuel_g_per_cycle"]


def test_bound_options_need_the_flag(tmp_path):
    r = _cli("study", "cycle", "--cycle", "dig_dump", "--out", tmp_path / "o", "--bound-options", "stage_s=0.05")
    assert r.returncode == 2
    assert "--bound-options given without --bound" in r.stderr + r.stdout
    r = _cli("study", "cycle", "--cycle", "dig_dump", "--out", tmp_path / "o", "--bound", "--bound-options", "stage=1")
    assert r.returncode == 2
    assert "bound option 'stage=1'" in r.stderr + r.stdout
    assert not (tmp_path / "o" / REPORT).exists()
