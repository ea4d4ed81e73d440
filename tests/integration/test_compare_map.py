"""`engine compare-map` and ``mc.compare_map`` (issue 21 sec. 2): the model's side reproduces a map the model
itself made (so an error it reports is the model's, not the comparison's), the statistics, per-speed and
constant-power tables are what their definitions give, and the command writes its files or stops in one line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import cli

import mobilecosim as mc
from mobilecosim.engine.measured_map import parse_measured_map
from mobilecosim.studies.compare_map import CONV_REL_TOL, TORQUE_REL_TOL, MapComparison, model_at_points

MACHINE = "advisor_ci37"
SPEEDS = (2000.0, 3500.0)
FRACTIONS = (0.35, 0.7, 1.0)  # of the calibrated full-load fuel


@pytest.fixture(scope="module")
def self_map(tmp_path_factory):
    """A 'measured' map written from direct model runs at chosen fuels (the independent path: fuel -> torque, BSFC),
    full-load torque from the model's full-load fuel; returns (file, {(speed, torque): bsfc})."""
    eng = mc.load_machine(MACHINE).engine()
    rows, truth, fl = [], {}, []
    for n in SPEEDS:
        st = None
        for x in FRACTIONS:
            r = eng.run_point(n, x * eng.full_load_fuel_mg(n), state=st, rel_tol=CONV_REL_TOL)
            st = r.state
            rows.append(f"{n:g},{float(r.torque_Nm)!r},{float(r.bsfc_g_kWh)!r}")
            truth[(n, float(r.torque_Nm))] = float(r.bsfc_g_kWh)
        fl.append(float(r.torque_Nm))
    text = (
        "# kind: measured_engine_map\n# source: made by the model itself (test)\n# displacement_l: 1.47\n"
        f"# full_load: {{speed_rpm: [{SPEEDS[0]:g}, {SPEEDS[1]:g}], torque_Nm: [{fl[0]!r}, {fl[1]!r}]}}\n"
        "speed_rpm,torque_Nm,bsfc_g_kWh\n" + "\n".join(rows) + "\n"
    )
    path = tmp_path_factory.mktemp("selfmap") / "self_map.csv"
    path.write_text(text)
    return path, truth


def test_the_model_side_reproduces_a_map_the_model_made(self_map):
    path, truth = self_map
    c = mc.compare_map(MACHINE, path, power_levels_kW=[12.0])
    assert c.speed_rpm.size == len(truth) and not c.skipped
    # the secant stops within TORQUE_REL_TOL of the cell's torque and carries the BSFC to the torque itself along
    # its slope (second order: ~1e-10); what is left is the difference of two converged cycles, which the cyclic
    # convergence tolerance CONV_REL_TOL bounds (measured 1e-7)
    assert np.all(np.abs(c.model["torque_Nm"] / c.torque_Nm - 1.0) <= TORQUE_REL_TOL)
    np.testing.assert_allclose(c.bsfc_model_g_kWh, c.bsfc_measured_g_kWh, rtol=CONV_REL_TOL)
    st = c.statistics()
    assert st["overall"]["cells"] == 6 and st["overall"]["rms_pct"] < 100 * CONV_REL_TOL
    # the same measured and model cells give the same per-speed minimum and rise
    for r in c.per_speed():
        # a rise is 100 (b_full / b_min - 1) of two BSFC values each within CONV_REL_TOL: within 300 CONV_REL_TOL
        assert r["model_rise_pct"] == pytest.approx(r["measured_rise_pct"], abs=300 * CONV_REL_TOL)
        assert r["model_load_at_min"] == r["measured_load_at_min"]
    # constant power 12 kW: measured = linear in torque between the cells of each speed, model = its run there
    (cp,) = c.constant_power()
    assert cp["speeds_rpm"] == list(SPEEDS)
    tq = [12e3 / (n * np.pi / 30) for n in SPEEDS]
    for k, n in enumerate(SPEEDS):
        i = np.flatnonzero(c.speed_rpm == n)
        assert cp["measured_g_kWh"][k] == pytest.approx(np.interp(tq[k], c.torque_Nm[i], c.bsfc_measured_g_kWh[i]))
    direct = model_at_points(mc.load_machine(MACHINE).engine(), list(SPEEDS), tq)["bsfc_g_kWh"]
    np.testing.assert_allclose(cp["model_g_kWh"], direct, rtol=1e-12)
    assert cp["model_change_pct"] == pytest.approx(100 * (direct[1] / direct[0] - 1))


def test_model_at_points_keeps_the_order_and_reports_an_impossible_point():
    eng = mc.load_machine(MACHINE).engine()
    t_fl = eng.run_point(3000.0, eng.full_load_fuel_mg(3000.0)).torque_Nm
    res = model_at_points(eng, [3000.0, 3000.0, 3000.0], [0.8 * t_fl, 0.4 * t_fl, 5.0 * t_fl])
    assert res["ok"].tolist() == [True, True, False] and res["reason"][2]
    np.testing.assert_allclose(res["torque_Nm"][:2], [0.8 * t_fl, 0.4 * t_fl], rtol=TORQUE_REL_TOL)
    assert np.isnan(res["bsfc_g_kWh"][2]) and res["bsfc_g_kWh"][1] > res["bsfc_g_kWh"][0]
    with pytest.raises(mc.InputError, match=r"torques_Nm\[1\]=-5: allowed positive"):
        model_at_points(eng, [3000.0, 3000.0], [10.0, -5.0])


def test_statistics_per_speed_and_bands_follow_their_definitions():
    text = (
        "# kind: measured_engine_map\n# source: test\n# displacement_l: 2.0\n"
        "# full_load: {speed_rpm: [1000, 2000], torque_Nm: [100, 100]}\n"
        "speed_rpm,torque_Nm,bsfc_g_kWh\n1000,30,300\n1000,60,250\n1000,90,240\n1000,100,246\n2000,40,320\n"
        "2000,100,260\n"
    )
    m = parse_measured_map(text, "t.csv")
    model = np.array([330.0, 250.0, 228.0, 228.0, 304.0, 273.0])
    z = np.zeros(0)
    c = MapComparison(
        m,
        "x",
        m.speed_rpm.round(6),
        m.torque_Nm,
        m.load_fraction(),
        m.bsfc_g_kWh,
        model,
        {},
        z,
        z,
        [],
        np.zeros(0),
        np.zeros((0, 0)),
        np.zeros((0, 0)),
    )
    err = np.array([10.0, 0.0, -5.0, -7.31707317, -5.0, 5.0])  # % of measured
    st = c.statistics()
    assert st["overall"]["rms_pct"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-6)
    assert st["overall"]["max_abs_pct"] == pytest.approx(10.0) and st["overall"]["max_at_torque_Nm"] == 30.0
    assert st["below_50pct"]["cells"] == 2 and st["below_50pct"]["rms_pct"] == pytest.approx(np.sqrt(62.5))
    assert st["50_to_80pct"]["cells"] == 1 and st["above_80pct"]["cells"] == 3
    r1000, r2000 = c.per_speed()
    assert r1000["measured_min_g_kWh"] == 240.0 and r1000["measured_load_at_min"] == pytest.approx(0.9)
    assert r1000["measured_rise_pct"] == pytest.approx(2.5) and r1000["model_rise_pct"] == 0.0
    assert r1000["model_load_at_min"] == pytest.approx(0.9)  # a tie: the lower load
    assert r2000["model_rise_pct"] == 0.0 and r2000["model_load_at_min"] == 1.0


def test_compare_map_command_writes_its_files(self_map, tmp_path):
    path, _ = self_map
    r = cli("engine", "compare-map", "--machine", MACHINE, "--map", path, "--out", tmp_path, "--powers", "12", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["statistics"]["overall"]["cells"] == 6 and d["map"] == "self_map"
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(
        [
            "compare_map.nc",
            "compare_map.json",
            "compare_map_report.txt",
            "compare_map_iso_bsfc.png",
            "compare_map_difference.png",
            "compare_map_bsfc_vs_load.png",
            "compare_map_constant_power.png",
        ]
    )
    import xarray as xr

    with xr.open_dataset(tmp_path / "compare_map.nc") as ds:
        assert ds.sizes["cell"] == 6 and {"bsfc_measured_g_kWh", "bsfc_model_g_kWh", "bsfc_error_pct"} <= set(ds)
        assert ds.attrs["overall_cells"] == 6


@pytest.mark.parametrize(
    "args,words",
    [
        (["--map", "advisor_fc_ci119"], "--map='advisor_fc_ci119' is of a 6.54 l engine"),
        (["--map", "no_such_map"], "--map='no_such_map': no such file"),
        (["--map", "advisor_fc_ci37", "--powers", "ten"], "--powers='ten'"),
    ],
)
def test_compare_map_command_refuses_in_one_line(args, words, tmp_path):
    r = cli("engine", "compare-map", "--machine", MACHINE, "--out", tmp_path / "o", *args)
    assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "o").exists()


def test_a_malformed_map_file_stops_the_command_in_one_line(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text(
        "# kind: measured_engine_map\n# source: x\n# displacement_l: 1.47\n"
        "# full_load: {speed_rpm: [1000, 2000], torque_Nm: [80, 80]}\nspeed,torque_Nm,bsfc_g_kWh\n"
    )
    r = cli("engine", "compare-map", "--machine", MACHINE, "--map", f, "--out", tmp_path / "o")
    assert r.returncode == 2 and "column 'speed' has no unit" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("machine", ["advisor_ci37", "advisor_ci119"])
def test_the_map_engines_meet_their_derived_data_sheets(machine):
    """The shipped engine sets of the two maps are calibrated to their data sheets (what `engine calibrate` wrote):
    issue 2's tolerances, rated power +-2 %, maximum torque +-2 % at its speed +-100 r/min, BSFC at rated +-3 %,
    every full-load point +-2 % (the calibration meets them to 0.01 %: a regression, not a validation)."""
    from mobilecosim.engine.calibration import datasheet_check

    m = mc.load_machine(machine)
    chk = datasheet_check(m.engine(), m.datasheet)
    assert abs(chk["rated_power_dev_pct"]) <= 2.0 and abs(chk["bsfc_rated_dev_pct"]) <= 3.0
    assert abs(chk["max_torque_dev_pct"]) <= 2.0 and abs(chk["max_torque_speed_dev_rpm"]) <= 100.0
    assert len(chk["full_load_points"]) >= 7
    assert all(abs(r["dev_pct"]) <= 2.0 for r in chk["full_load_points"]), chk["full_load_points"]


def test_a_map_of_one_speed_gives_its_figures(self_map, tmp_path):
    """One speed spans no area: the two maps are drawn as coloured cells instead of contours."""
    path, _ = self_map
    lines = path.read_text().splitlines()
    one = tmp_path / "one_speed.csv"
    one.write_text("\n".join(x for x in lines if not x.startswith(f"{SPEEDS[1]:g},")) + "\n")
    c = mc.compare_map(MACHINE, one, power_levels_kW=[])
    assert np.unique(c.speed_rpm).tolist() == [SPEEDS[0]] and c.constant_power() == []
    files = c.write(tmp_path / "out")
    assert all(f.stat().st_size > 5_000 for f in files if f.suffix == ".png")
