"""The cycle study end to end on a short cycle (in process), its outputs and their atomicity, the command's list
and its one-line errors; a user's callable as a strategy."""

import json

import numpy as np
import pytest
import xarray as xr
from cli_helpers import cli as _cli

from mobilecosim.cycles import Cycle, StrategyInputs
from mobilecosim.cycles.study import FIGURES, NETCDF, REPORT, SUMMARY, read_traces, run_cycle_study
from mobilecosim.units import RPM_RAD_S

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


def _step_up(inp: StrategyInputs) -> float:
    """A user's strategy: 1600 r/min at rest, 2000 r/min while a lever moves."""
    return (2000.0 if inp.demand_flow_m3_s > 0 else 1600.0) * RPM_RAD_S


def test_study_outputs_table_traces_and_report(tmp_path):
    cyc = Cycle.from_dict(SHORT, origin="short")
    out = tmp_path / "study"
    ds, s = run_cycle_study(cyc, ["constant:2200", "constant:1500", _step_up], out, in_process=True)
    assert [r["strategy"] for r in s["table"]] == ["constant:speed_rpm=2200", "constant:speed_rpm=1500", "_step_up"]
    ref = s["table"][0]
    assert ref["fuel_vs_reference_pct"] == 0.0 and ref["cycle_time_vs_reference_pct"] == 0.0
    for r in s["table"]:
        assert r["completed"] and r["account_closure_error_pct"] < 1.0
    # 1500 r/min: 120 l/min asked while full displacement gives about 123 l/min at 1500 r/min minus leakage...
    # lower speed burns less per cycle here and takes at least as long
    assert s["table"][1]["fuel_g_per_cycle"] < ref["fuel_g_per_cycle"]
    assert s["table"][1]["cycle_time_s"] >= ref["cycle_time_s"] - 0.011
    # Pareto: no run on the set is beaten in both figures by another run
    par = [r for r in s["table"] if r["pareto"]]
    assert par and all(
        not (o["fuel_g_per_cycle"] < p["fuel_g_per_cycle"] and o["cycle_time_s"] < p["cycle_time_s"])
        for p in par
        for o in s["table"]
    )
    # the callable saw the demand: its target is 2000 r/min while a lever moves, one ECU period (10 ms = 5 ticks)
    # after the operator's sample (the blocks exchange the values held at the exchange tick)
    tr = read_traces(out / NETCDF, 2)
    d = tr.demand_flow_l_min.values > 0
    lag = 5
    moving = d[lag:] & d[:-lag]
    assert np.allclose(tr.target_speed_rpm.values[lag:][moving], 2000.0)
    assert np.allclose(tr.target_speed_rpm.values[lag:][~d[lag:] & ~d[:-lag]], 1600.0)
    table = xr.load_dataset(out / NETCDF, engine="h5netcdf")
    assert table.sizes["run"] == 3 and "energy_J" in table and "load_boom" in list(table.term.values)
    for f in (REPORT, SUMMARY, *FIGURES):
        assert (out / f).stat().st_size > 500, f
    assert "## Energy account" in (out / REPORT).read_text()
    assert json.loads((out / SUMMARY).read_text())["cycle"] == "short"
    assert not list(out.glob(".cycle_study.*"))


def test_a_failed_run_leaves_the_previous_outputs(tmp_path):
    cyc = Cycle.from_dict(SHORT, origin="short")
    out = tmp_path / "study"
    run_cycle_study(cyc, ["constant:2000"], out, in_process=True, figures=False)
    before = (out / SUMMARY).read_text()

    def broken(inp):
        raise RuntimeError("strategy bug")

    with pytest.raises(RuntimeError, match="strategy bug"):
        run_cycle_study(cyc, ["constant:1800", broken], out, in_process=True, figures=False)
    assert (out / SUMMARY).read_text() == before
    assert not list(out.glob(".cycle_study.*"))


def test_command_lists_and_refuses_bad_input(tmp_path):
    r = _cli("study", "cycle", "--list", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert {"dig_dump", "levelling", "mixed_shift"} <= {c["name"] for c in d["cycles"]}
    assert {s["name"] for s in d["strategies"]} == {
        "constant",
        "eco",
        "auto_idle",
        "map_based",
        "feed_forward",
        "bound_rule",
        "schedule",
    }
    r = _cli("study", "cycle", "--list")
    assert r.returncode == 0, r.stderr
    assert "schedule" in r.stdout and "r/min per s" in r.stdout  # a docstring's [..] printed, not taken as markup
    (tmp_path / "bad.yaml").write_text(
        "name: bad\nactuators: {boom: {max_flow_l_min: 100}}\nsegments:\n"
        "  - {name: lift, actuators: {boom: {flow_l_min: 50, p_bar: 100, volume_l: -2}}}\n"
    )
    for args, words in (
        ((("--cycle", tmp_path / "bad.yaml")), "segment 'lift', actuator 'boom': volume_l=-2 l"),
        (("--cycle", "dig_dump", "--strategy", "warp:9"), "strategy 'warp' unknown"),
    ):
        r = _cli("study", "cycle", *args, "--out", tmp_path / "o")
        assert r.returncode == 2, (args, r.stderr)
        err = [ln for ln in r.stderr.splitlines() if ln.startswith("error:")]
        assert len(err) == 1 and words in err[0], r.stderr
        assert "Traceback" not in r.stderr
    assert not (tmp_path / "o" / NETCDF).exists()
