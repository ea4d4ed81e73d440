"""The engine CLI end to end: the JSON fields of issue 2 and the figures."""

import json
import math

import pytest
from typer.testing import CliRunner

from mobilecosim.cli import app

FULL_LOAD_KEYS = {
    "speed_rpm",
    "torque_Nm",
    "power_kW",
    "bsfc_g_kWh",
    "soi_deg_btdc",
    "fuel_mg_per_cycle",
    "imep_bar",
    "pmax_bar",
    "lambda",
    "volumetric_efficiency",
    "exhaust_temperature_K",
}
BALANCE_KEYS = {
    "fuel_energy_J",
    "indicated_work_J",
    "brake_work_J",
    "friction_work_J",
    "wall_heat_J",
    "exhaust_enthalpy_net_J",
    "mass_balance_error",
}


def _finite(d):
    return all(math.isfinite(v) for v in d.values() if isinstance(v, float))


def test_full_load_json_and_figures(tmp_path):
    r = CliRunner().invoke(app, ["engine", "full-load", "--json", "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)
    assert [row["speed_rpm"] for row in rows] == [float(n) for n in range(1000, 2401, 100)]
    for row in rows:
        assert FULL_LOAD_KEYS <= set(row) and _finite(row)
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == [
        "engine_bsfc.png",
        "engine_power_torque.png",
        "engine_pressure_hrr.png",
        "engine_soi_vs_speed.png",
        "engine_torque_vs_soi.png",
    ]
    assert all((tmp_path / p).stat().st_size > 10_000 for p in pngs)
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_point_json_has_energy_balance():
    r = CliRunner().invoke(app, ["engine", "point", "--speed", "1800", "--fuel", "30", "--soi", "10", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert FULL_LOAD_KEYS | BALANCE_KEYS <= set(d) and _finite(d)
    assert d["soi_deg_btdc"] == 10.0 and d["fuel_mg_per_cycle"] == 30.0
    assert abs(d["mass_balance_error"]) < 1e-3


def test_point_json_reports_the_dynamic_soi():
    """The data-sheet style timing is the static (pump) timing; the fuel enters the injection delay later:
    0.4 ms at 1800 r/min = 4.32 deg."""
    r = CliRunner().invoke(app, ["engine", "point", "--speed", "1800", "--fuel", "30", "--soi", "10", "--json"])
    d = json.loads(r.stdout)
    assert d["soi_dynamic_deg_btdc"] == pytest.approx(10.0 - 0.4e-3 * 1800 * 6.0, rel=1e-12)
    assert 0.0 < d["burn_duration_deg"] < 180.0 and d["pmep_bar"] > 0.0


def test_part_load_json_and_figure(tmp_path):
    r = CliRunner().invoke(app, ["engine", "part-load", "--speeds", "1200,2200", "--json", "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    curves = json.loads(r.stdout)
    assert [c["speed_rpm"] for c in curves] == [1200.0, 2200.0]
    for c in curves:
        pts = c["points"]
        assert pts[-1]["fuel_fraction"] == 1.0 and pts[-1]["load"] == 1.0
        bsfc = [p["bsfc_g_kWh"] for p in pts if p["bsfc_g_kWh"] is not None]
        assert c["min_bsfc_g_kWh"] == min(bsfc)
        assert c["rise_to_full_load_pct"] == 100.0 * (c["bsfc_full_load_g_kWh"] / c["min_bsfc_g_kWh"] - 1.0)
        loads = [p["load"] for p in pts]
        assert loads == sorted(loads)  # more fuel, more torque
    png = tmp_path / "engine_bsfc_vs_load.png"
    assert png.stat().st_size > 10_000 and not list(tmp_path.glob(".*"))


def test_part_load_bad_speed_list_is_one_line_exit_2():
    r = CliRunner().invoke(app, ["engine", "part-load", "--speeds", "1200,fast"])
    assert r.exit_code == 2 and "--speeds" in r.output and "Traceback" not in r.output
