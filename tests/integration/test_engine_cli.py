"""The engine CLI end to end: the JSON fields of issue 2 and the figures."""

import json
import math

from typer.testing import CliRunner

from mobilecosim.cli import app

FULL_LOAD_KEYS = {"speed_rpm", "torque_Nm", "power_kW", "bsfc_g_kWh", "soi_deg_btdc", "fuel_mg_per_cycle",
                  "imep_bar", "pmax_bar", "lambda", "volumetric_efficiency", "exhaust_temperature_K"}
BALANCE_KEYS = {"fuel_energy_J", "indicated_work_J", "brake_work_J", "friction_work_J", "wall_heat_J",
                "exhaust_enthalpy_net_J", "mass_balance_error"}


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
    assert pngs == ["engine_bsfc.png", "engine_power_torque.png", "engine_pressure_hrr.png",
                    "engine_soi_vs_speed.png", "engine_torque_vs_soi.png"]
    assert all((tmp_path / p).stat().st_size > 10_000 for p in pngs)
    assert not list(tmp_path.glob(".*"))          # no temporary files left behind


def test_point_json_has_energy_balance():
    r = CliRunner().invoke(app, ["engine", "point", "--speed", "1800", "--fuel", "30", "--soi", "10", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert FULL_LOAD_KEYS | BALANCE_KEYS <= set(d) and _finite(d)
    assert d["soi_deg_btdc"] == 10.0 and d["fuel_mg_per_cycle"] == 30.0
    assert abs(d["mass_balance_error"]) < 1e-3
