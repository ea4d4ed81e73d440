"""Regression: `mobilecosim engine calibrate --machine M --out SET.yaml` reproduces its targets on three engines: the
paper's (the shipped set), the second shipped machine's from its data sheet alone (the shipped set), and a made-up
but plausible 6-cylinder data sheet generated here with more full-load points than the two of a Table 1 (so that the
procedure is shown not to depend on the two shipped engines). Figures and tolerances of issue 2 / issue 8: rated
power +-2 %, maximum torque +-2 % at its speed +-100 r/min, BSFC at rated +-3 %, every given full-load point +-2 %.
These reproduce what was fitted: regression tests, not validation."""

import json

import pytest
import yaml
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.engine import Engine, EngineParams
from mobilecosim.engine.calibration import datasheet_check
from mobilecosim.machine import Machine
from mobilecosim.params.schema import load_set

MADE_UP = "made up for the test"
# a 5.7 l 6-cylinder NA DI Diesel: BMEP 8.2 bar at maximum torque, 6.6 bar at rated; more full-load points than a
# Table 1 gives, so that the curve is the PCHIP through four points
MADE_UP_SHEET = {
    k: {"value": v, "source": MADE_UP}
    for k, v in {
        "n_cylinders_1": 6,
        "bore_mm": 100.0,
        "stroke_mm": 120.0,
        "compression_ratio_1": 17.5,
        "rated_power_kW": 75.0,
        "rated_speed_rpm": 2300.0,
        "max_torque_Nm": 370.0,
        "max_torque_speed_rpm": 1500.0,
        "bsfc_rated_g_kWh": 235.0,
        "soi_rated_deg_btdc": 14.0,
        "full_load_speed_min_rpm": 1100.0,
        "full_load_speed_max_rpm": 2500.0,
        "full_load_points_rpm_Nm": [[1100.0, 340.0], [1900.0, 356.0]],
    }.items()
}


def assert_meets_datasheet(chk: dict):
    assert abs(chk["rated_power_dev_pct"]) <= 2.0
    assert abs(chk["max_torque_dev_pct"]) <= 2.0
    assert abs(chk["max_torque_speed_dev_rpm"]) <= 100.0
    assert abs(chk["bsfc_rated_dev_pct"]) <= 3.0
    assert chk["full_load_points"]
    for row in chk["full_load_points"]:
        assert abs(row["dev_pct"]) <= 2.0, row


def _calibrate(args):
    r = CliRunner().invoke(app, ["engine", "calibrate", "--quiet", "--json", *map(str, args)])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_calibrate_reproduces_shipped_set(tmp_path):
    out = tmp_path / "cal.yaml"
    chk = _calibrate(["--out", out])
    assert_meets_datasheet(chk)
    new = load_set(EngineParams, out)
    old = Engine.from_set().params
    assert new.watson_duration_deg == pytest.approx(old.watson_duration_deg, abs=0.05)
    assert new.cf_a_Pa == pytest.approx(old.cf_a_Pa, rel=1e-3)
    assert new.full_load_fuel_mg_per_cycle == pytest.approx(old.full_load_fuel_mg_per_cycle, rel=1e-3)
    # MBT lies on a flat optimum (torque changes < 0.01 % per 0.3 deg there): compare to 0.5 deg
    assert new.mbt_soi_deg_btdc == pytest.approx(old.mbt_soi_deg_btdc, abs=0.5)
    assert "calibrated by `mobilecosim engine calibrate`" in new.sources["watson_duration_deg"]
    assert "yanmar_4tnv98" in new.sources["watson_duration_deg"]
    assert new.sources["bore_m"] == old.sources["bore_m"]  # other provenance kept
    assert new.sources["injection_delay_ms"] == old.sources["injection_delay_ms"]


def test_second_machine_calibrates_from_its_data_sheet_alone(tmp_path):
    """The shipped perkins_ad3152 set is what the command makes from the data sheet and the size rules."""
    mfile = tmp_path / "sheet_only.yaml"
    mfile.write_text(
        yaml.safe_dump(
            {
                "kind": "machine",
                "name": "perkins_sheet_only",
                "engine": {"datasheet": "perkins_ad3152"},
                "pump": "a10vso45_class",
                "circuit": "ls_default",
            }
        )
    )
    out = tmp_path / "perkins.yaml"
    chk = _calibrate(["--machine", mfile, "--out", out, "--name", "perkins_ad3152"])
    assert_meets_datasheet(chk)
    new, shipped = load_set(EngineParams, out), Engine.from_set("perkins_ad3152").params
    assert new.watson_duration_deg == pytest.approx(shipped.watson_duration_deg, abs=0.05)
    assert new.cf_a_Pa == pytest.approx(shipped.cf_a_Pa, rel=1e-3)
    assert new.full_load_fuel_mg_per_cycle == pytest.approx(shipped.full_load_fuel_mg_per_cycle, rel=1e-3)
    assert new.sources["intake_valve_diameter_m"].startswith("size rule")
    # and the shipped machine's own set meets its data sheet
    m = Machine.load("perkins_ad3152_ls45")
    assert_meets_datasheet(datasheet_check(m.engine(), m.datasheet))


def test_made_up_engine_meets_its_data_sheet(tmp_path):
    mfile = tmp_path / "six.yaml"
    mfile.write_text(
        yaml.safe_dump(
            {
                "kind": "machine",
                "name": "made_up_six",
                "description": "a made-up 6-cylinder machine",
                "engine": {"datasheet": {"name": "made_up_six", "parameters": MADE_UP_SHEET}},
                "pump": "casappa_lvp84",
                "circuit": "ls_default",
            }
        )
    )
    out = tmp_path / "six_engine.yaml"
    chk = _calibrate(["--machine", mfile, "--out", out, "--table-step", "200"])
    assert_meets_datasheet(chk)
    assert len(chk["full_load_points"]) == 4  # max torque, rated and the two further points
    eng = Engine.from_set(out)
    assert eng.n_cylinders == 6 and eng.params.table_speed_rpm[0] == 1100.0
    # the calibrated set works in a machine file: the machine is now calibrated
    mfile.write_text(
        yaml.safe_dump(
            {
                **yaml.safe_load(mfile.read_text()),
                "engine": {"set": str(out), "datasheet": {"name": "made_up_six", "parameters": MADE_UP_SHEET}},
            }
        )
    )
    assert Machine.load(mfile).calibrated
