"""`mobilecosim engine map`: the fuel map from the crank-angle model, checked against the engine's own operating
points (independent call path), the brake balance, the fast path's cache and the CLI output."""

import json

import numpy as np
import pytest
import xarray as xr
from cli_helpers import cli

from mobilecosim.engine import Engine
from mobilecosim.studies import engine_map as EM

SMALL_SPEEDS = np.array([1000.0, 1500.0, 2000.0, 2400.0])
SMALL_FRACS = np.array([0.25, 0.5, 0.75, 1.0])


@pytest.fixture(scope="module")
def eng():
    return Engine.from_set()


@pytest.fixture(scope="module")
def small(eng, tmp_path_factory):
    import os

    os.environ["MOBILECOSIM_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    try:
        m = EM.build_engine_map(eng, speeds_rpm=SMALL_SPEEDS, fractions=SMALL_FRACS)
        m2 = EM.build_engine_map(eng, speeds_rpm=SMALL_SPEEDS, fractions=SMALL_FRACS)
    finally:
        del os.environ["MOBILECOSIM_CACHE"]
    return m, m2, EM.engine_map_dataset(eng, m)


def test_map_nodes_equal_the_engines_own_operating_points(eng, small):
    """A node run on its own (cold start, not warm-started along the fuel sweep) gives the map's figures to the
    cyclic-convergence tolerance of run_point (1e-4 relative change of work and air per cycle)."""
    m, _, ds = small
    for i, j in ((1, 3), (2, 1)):
        n, f = SMALL_SPEEDS[i], SMALL_FRACS[j]
        r = eng.run_point(float(n), f * eng.full_load_fuel_mg(float(n)))
        assert ds.torque_Nm.values[i, j] == pytest.approx(r.torque_Nm, rel=2e-3)
        assert ds.bsfc_g_kWh.values[i, j] == pytest.approx(r.bsfc_g_kWh, rel=2e-3)
        assert ds.pmax_bar.values[i, j] == pytest.approx(r.pmax_bar, rel=2e-3)
        assert ds.exhaust_temperature_K.values[i, j] == pytest.approx(r.exhaust_temperature_K, rel=2e-3)
        assert ds.lambda_1.values[i, j] == pytest.approx(r.lambda_, rel=2e-3)
        assert ds.indicated_efficiency_1.values[i, j] == pytest.approx(r.indicated_efficiency, rel=2e-3)


def test_brake_balance_and_fuel_bookkeeping(eng, small):
    """BMEP = IMEP - FMEP (brake work = indicated - friction, exact in the kernel's bookkeeping), and the map's
    fuel rate (commanded fuel x cylinders x n/120) over its power is the BSFC run_point measures from the fuel the
    kernel injected (1e-6: the two are the same fuel mass, counted two ways)."""
    _, _, ds = small
    np.testing.assert_allclose(ds.bmep_bar.values, ds.imep_bar.values - ds.fmep_bar.values, rtol=1e-9, atol=1e-9)
    r = eng.run_point(1500.0, 0.75 * eng.full_load_fuel_mg(1500.0))
    mdot_g_s = r.fuel_mg_per_cycle * 1e-3 * eng.n_cylinders * 1500.0 / 120.0
    assert mdot_g_s / r.power_kW * 3600.0 == pytest.approx(r.bsfc_g_kWh, rel=1e-6)
    # air/fuel ratio is lambda times the stoichiometric ratio of the fuel surrogate (14.5 for CH1.8)
    assert ds.air_fuel_ratio_1.values[2, 3] / ds.lambda_1.values[2, 3] == pytest.approx(eng.afr_stoich)


def test_full_load_row_is_the_full_load_curve(eng, small):
    _, _, ds = small
    fl = {p.speed_rpm: p.torque_Nm for p in eng.full_load(speeds_rpm=SMALL_SPEEDS)}
    for n, t in zip(SMALL_SPEEDS, ds.full_load_torque_Nm.values):
        assert t == pytest.approx(fl[n], rel=2e-3)


def test_least_bsfc_is_inside_the_map_and_not_above_the_least_node(small):
    m, _, ds = small
    a = ds.attrs
    assert a["bsfc_min_g_kWh"] <= a["bsfc_min_node_g_kWh"]
    assert SMALL_SPEEDS[0] <= a["bsfc_min_speed_rpm"] <= SMALL_SPEEDS[-1]
    # at most the full-load torque of the map's torque spline at that speed (the refined point is at fuel <= 1)
    assert 0.0 < a["bsfc_min_torque_Nm"] <= m.full_load_torque(a["bsfc_min_speed_rpm"]) * (1 + 1e-9)
    # the data sheet's BSFC at rated power is 240 g/kWh (Table 1); the least BSFC of a Diesel lies below it
    assert a["bsfc_min_g_kWh"] < float(ds.bsfc_g_kWh.sel(speed_rpm=2400.0).values[-1])


def test_cache_is_shared_and_an_older_cache_is_rebuilt(eng, small, tmp_path, monkeypatch):
    m, m2, _ = small
    assert not m.from_cache and m2.from_cache
    np.testing.assert_array_equal(m.torque_Nm, m2.torque_Nm)
    for k in EM.MAP_EXTRA_FIELDS:
        np.testing.assert_array_equal(m.extra[k], m2.extra[k])
    # a cache file written before the extra figures existed is read as stale and rebuilt
    monkeypatch.setenv("MOBILECOSIM_CACHE", str(tmp_path))
    sp, fr = np.array([1000.0, 1100.0, 1200.0, 1300.0]), SMALL_FRACS  # the smallest grid a bicubic spline takes
    first = EM.build_engine_map(eng, speeds_rpm=sp, fractions=fr)
    (f,) = tmp_path.glob("engine_map_*.json")
    d = json.loads(f.read_text())
    d.pop("extra")
    f.write_text(json.dumps(d))
    again = EM.build_engine_map(eng, speeds_rpm=sp, fractions=fr)
    assert not again.from_cache and set(again.extra) == set(EM.MAP_EXTRA_FIELDS)
    np.testing.assert_array_equal(first.torque_Nm, again.torque_Nm)


def test_default_grid_is_the_fast_paths(eng):
    s, f = EM.map_grid(eng)
    np.testing.assert_array_equal(s, eng.params.table_speed_rpm)  # build_engine_map's default speeds
    np.testing.assert_array_equal(f, EM.MAP_FUEL_FRACTIONS)


def test_cli_writes_netcdf_figure_and_nan_free_json(tmp_path):
    out = tmp_path / "map"
    env = {**__import__("os").environ, "MOBILECOSIM_CACHE": str(tmp_path / "cache")}
    r = cli("engine", "map", "--out", str(out), "--json", "--speed-step", "500", "--fuel-steps", "4", env=env)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["nodes"] == 16 and not d["map_from_cache"]
    ds = xr.open_dataset(out / "engine_map.nc")
    for v, unit in (
        ("bsfc_g_kWh", "g/kWh"),
        ("fuel_rate_g_s", "g/s"),
        ("indicated_efficiency_1", "1"),
        ("air_fuel_ratio_1", "1"),
        ("pmax_bar", "bar"),
        ("exhaust_temperature_K", "K"),
        ("torque_Nm", "N m"),
        ("bmep_bar", "bar"),
    ):
        assert ds[v].dims == ("speed_rpm", "fuel_fraction") and ds[v].attrs["units"] == unit, v
    assert ds.attrs["engine_set"] == "yanmar_4tnv98"
    assert (out / "engine_map.png").stat().st_size > 20_000
    assert d["bsfc_min_g_kWh"] == pytest.approx(float(np.nanmin(ds.bsfc_g_kWh.values)), rel=0.02)


def test_overlay_of_a_wrong_file_is_one_clear_error(tmp_path):
    bad = tmp_path / "run.nc"
    xr.Dataset({"x": ("t", [1.0, 2.0])}).to_netcdf(bad, engine="h5netcdf")
    for opt, needle in (("--study", "not a steady-study result"), ("--run", "not a run result")):
        r = cli(
            "engine", "map", "--out", str(tmp_path / "o"), opt, str(bad), "--speed-step", "500", "--fuel-steps", "4"
        )
        assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr
        assert not (tmp_path / "o" / "engine_map.nc").exists()
