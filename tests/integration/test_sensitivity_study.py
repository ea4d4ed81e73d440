"""The sensitivity study end to end on a tiny grid and a tiny Morris design: its headline is the steady study's,
one-at-a-time changes move it the way the physics says, Morris' indices, files, resume and the command."""

import json

import numpy as np
import pytest
import xarray as xr
from cli_helpers import cli

import mobilecosim as mc
from mobilecosim.studies.sensitivity import load_ranges
from mobilecosim.studies.steady_map import StaleResultsError

CFG = {"n_p_ls": 3, "n_flow": 3, "speed_step_rpm": 250.0}
KEEP = ("pump_viscous", "pump_loss_split", "ls_margin")  # no re-calibration: a few seconds per case


def tiny_ranges():
    d = load_ranges().model_dump()
    d["parameters"] = {k: v for k, v in d["parameters"].items() if k in KEEP}
    return type(load_ranges()).model_validate(d)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("sens")
    cfg = mc.StudyConfig(**CFG)
    ds, summ = mc.run_sensitivity(cfg, out, ranges=tiny_ranges(), trajectories=2, in_process=True)
    return out, cfg, ds, summ


def test_nominal_is_the_steady_studys_fast_headline(study):
    out, cfg, ds, summ = study
    _d, steady = mc.run_steady_map(cfg, None, method="fast", figures=False)
    h = steady["headline"]
    assert summ["nominal"]["improvement_vs_2000_mean_pct"] == pytest.approx(
        h["improvement_vs_2000_mean_pct"], abs=1e-12
    )
    assert summ["nominal"]["improvement_vs_1500_max_pct"] == pytest.approx(h["improvement_vs_1500_max_pct"], abs=1e-12)
    assert summ["nominal"]["points_served_pct"] == pytest.approx(100 * h["n_points_feasible"] / h["n_points"])
    # the unchanged engine re-calibrated to its data sheet gives the shipped set (the calibration is
    # deterministic and the shipped set is its output): the answer does not move
    assert all(abs(v) < 1e-9 for v in summ["nominal_recalibrated_change_pp"].values())


def test_one_at_a_time_changes_move_the_saving_as_the_physics_says(study):
    _out, _cfg, ds, summ = study
    eff = ds.oat_effect.sel(figure="improvement_vs_2000_mean_pct")
    # a larger viscous (speed-dependent) pump loss costs more at 2000 r/min than at the optimum: the saving grows
    assert (
        float(eff.sel(parameter="pump_viscous", end="high")) > 0 > float(eff.sel(parameter="pump_viscous", end="low"))
    )
    # moving the loss into the speed-neutral terms (total held at the reference point) shrinks the saving
    assert (
        float(eff.sel(parameter="pump_loss_split", end="high"))
        < 0
        < float(eff.sel(parameter="pump_loss_split", end="low"))
    )
    # a larger margin adds the same valve loss at every speed: the relative saving falls
    assert float(eff.sel(parameter="ls_margin", end="high")) < 0
    assert summ["table"][0]["largest_change_pp"] >= summ["table"][-1]["largest_change_pp"] > 0
    assert [t["parameter"] for t in summ["top_three"]] == [r["parameter"] for r in summ["table"][:3]]


def test_morris_indices(study):
    _out, _cfg, ds, summ = study
    assert ds.attrs["morris_trajectories_used"] == 2 and ds.morris_x.shape == (2 * (len(KEEP) + 1), len(KEEP))
    ms, mu = ds.morris_mu_star.values, ds.morris_mu.values
    assert np.all(np.isfinite(ms)) and np.all(ms >= np.abs(mu) - 1e-12)
    # every row of a trajectory differs from the previous one in exactly one parameter
    x = ds.morris_x.values.reshape(2, len(KEEP) + 1, len(KEEP))
    assert np.all((np.diff(x, axis=1) != 0).sum(axis=2) == 1)
    # the Morris runs lie inside the ranges and their headline was evaluated
    assert np.all(x >= ds.value.values[:, 0] - 1e-12) and np.all(x <= ds.value.values[:, 1] + 1e-12)
    assert np.all(np.isfinite(ds.morris_y.values))


def test_a_trajectory_with_an_infeasible_run_is_replaced_and_reported(tmp_path, monkeypatch):
    """The rejection rule (docs/theory/steady_study.md, "Infeasible joint samples"): a trajectory with a run that
    cannot be evaluated is replaced by the next of the same design, so every requested trajectory is used, and
    the rejected one is in the Dataset, the summary and the report. The infeasible corner is imposed here (high
    viscous torque with the largest margin) so that the rule runs in seconds: in the default study it is the
    calibration that finds no engine (morris:20-22 of seed 10). Before the rule: 1 of 2 trajectories used."""
    import mobilecosim.studies.sensitivity as sens

    real = sens.evaluate_case

    def corner_fails(machine, cfg, params, values, ref, **kw):
        if values.get("pump_viscous", 0.0) > 1.1e5 and values.get("ls_margin", 0.0) > 24.0:
            return {"status": "failed", "reason": "outside the imposed feasible domain", "wall_s": 0.0}
        return real(machine, cfg, params, values, ref, **kw)

    monkeypatch.setattr(sens, "evaluate_case", corner_fails)
    cfg = mc.StudyConfig(**CFG)
    ds, summ = mc.run_sensitivity(cfg, tmp_path, ranges=tiny_ranges(), trajectories=2, in_process=True, figures=False)
    k = len(KEEP)
    m = mc.load_machine()
    pool = sens.morris_design(sens.resolve_params(tiny_ranges(), m, cfg.for_machine(m)), 4, 4, 10)
    traj = pool.reshape(4, k + 1, k)
    bad = (traj[:, :, 0] > 1.1e5) & (traj[:, :, 2] > 24.0)
    feasible = [t for t in range(4) if not bad[t].any()]
    assert bad[:2].any() and len(feasible) >= 2  # the design holds a rejected trajectory and enough spares
    assert ds.attrs["morris_trajectories_used"] == 2 and summ["morris_trajectories_used"] == 2
    assert list(ds.morris_trajectory.values) == feasible[:2]
    np.testing.assert_array_equal(ds.morris_x.values, traj[feasible[:2]].reshape(-1, k))
    assert np.all(np.isfinite(ds.morris_y.values)) and np.all(np.isfinite(ds.morris_mu_star.values))
    rej = [t for t in range(feasible[1]) if t not in feasible]
    assert summ["morris_trajectories_rejected"] == len(rej)
    np.testing.assert_array_equal(ds.morris_rejected_x.values, traj[rej].reshape(-1, k))
    assert list(ds.morris_rejected_feasible.values) == [int(not b) for t in rej for b in bad[t]]
    assert [(r["trajectory"], r["run"]) for r in summ["morris_rejected"]] == [
        (t, j) for t in rej for j in range(k + 1) if bad[t, j]
    ]
    rep = (tmp_path / "report.md").read_text()
    assert "## Infeasible joint samples" in rep and "outside the imposed feasible domain" in rep
    assert f"{len(rej)} trajectories rejected" in rep


def test_files_resume_and_stale_results(study):
    out, cfg, ds, summ = study
    nc = xr.open_dataset(out / "sensitivity.nc")
    assert nc.attrs["machine"] == "paper_yanmar_casappa" and json.loads(nc.attrs["machine_resolved"])["name"]
    assert (out / "sensitivity_tornado.png").stat().st_size > 20_000
    assert (out / "sensitivity_morris.png").stat().st_size > 20_000
    rep = (out / "report.md").read_text()
    assert "## Headline (nominal machine)" in rep and "most** (nominal" in rep and "## Global screening" in rep
    assert len((out / "sensitivity_table.csv").read_text().strip().splitlines()) == len(KEEP) + 1
    # a rerun loads every case and gives the same Dataset
    ds2, summ2 = mc.run_sensitivity(cfg, out, ranges=tiny_ranges(), trajectories=2, in_process=True)
    assert summ2["timing"]["cases_loaded_from_previous_run"] == summ2["timing"]["cases"]
    xr.testing.assert_identical(ds.drop_attrs(), ds2.drop_attrs())
    # results of another machine are never mixed in
    other = mc.load_machine().with_params("pump", torque_coulomb_Cf_1=0.008)
    with pytest.raises(StaleResultsError, match="machine"):
        mc.run_sensitivity(cfg, out, machine=other, ranges=tiny_ranges(), trajectories=2, in_process=True)


def test_command_writes_results_and_refuses_bad_input(tmp_path):
    rf = tmp_path / "ranges.yaml"
    d = tiny_ranges().model_dump()
    d["parameters"] = {"ls_margin": d["parameters"]["ls_margin"]}
    import yaml

    rf.write_text(yaml.safe_dump(d))
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(yaml.safe_dump({"n_p_ls": 2, "n_flow": 2, "speed_step_rpm": 500.0}))
    out = tmp_path / "o"
    r = cli(
        "study",
        "sensitivity",
        "--out",
        str(out),
        "--config",
        str(cfg),
        "--ranges",
        str(rf),
        "--trajectories",
        "0",
        "--workers",
        "1",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["top_three"][0]["parameter"] == "ls_margin" and (out / "sensitivity.nc").exists()
    d["parameters"]["ls_margin"]["low"] = 16.0
    rf.write_text(yaml.safe_dump(d))
    r = cli(
        "study",
        "sensitivity",
        "--out",
        str(tmp_path / "b"),
        "--config",
        str(cfg),
        "--ranges",
        str(rf),
        "--trajectories",
        "0",
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "ls_margin" in r.stderr and "15 bar lies outside its range [16, 25] bar" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_no_feasible_trajectory_is_said_in_the_summary_and_report(tmp_path, monkeypatch):
    """When every Morris trajectory has an infeasible run, the result says so: the counts in the Dataset and the
    summary, a Morris section that says there is no ranking, and the rejected runs with their reasons (before: no
    Morris count, and a report with no Morris section at all). Infeasibility imposed on every run that moves more
    than one parameter from its nominal value (every Morris row here; the one-at-a-time cases move one)."""
    import mobilecosim.studies.sensitivity as sens

    real = sens.evaluate_case
    cfg = mc.StudyConfig(**CFG)
    m = mc.load_machine()
    nominal = {p.name: p.nominal for p in sens.resolve_params(tiny_ranges(), m, cfg.for_machine(m))}

    first = []

    def joint_fails(machine, cfg_, params, values, ref, **kw):
        if sum(1 for k, v in values.items() if k in nominal and v != nominal[k]) > 1:
            return {"status": "failed", "reason": "no joint sample feasible (imposed)", "wall_s": 0.0}
        if not first:  # one real evaluation; the other base cases reuse it (their values do not matter here)
            first.append(real(machine, cfg_, params, values, ref, **kw))
        return dict(first[0])

    monkeypatch.setattr(sens, "evaluate_case", joint_fails)
    ds, summ = mc.run_sensitivity(cfg, tmp_path, ranges=tiny_ranges(), trajectories=2, in_process=True, figures=False)
    assert "morris_mu_star" not in ds
    assert ds.attrs["morris_trajectories"] == 2 and ds.attrs["morris_trajectories_used"] == 0
    assert summ["morris_trajectories"] == 2 and summ["morris_trajectories_used"] == 0
    assert summ["morris_trajectories_rejected"] == 4  # the pool: two requested + one spare each
    rep = (tmp_path / "report.md").read_text()
    assert "## Global screening (Morris)" in rep and "No ranking: 0 of 2 trajectories are feasible" in rep
    assert "## Infeasible joint samples" in rep and "no joint sample feasible (imposed)" in rep
