"""The shipped, calibrated engine set against the data sheet (paper Table 1, via paper_targets.yaml when present).
These tests run the model with the stored tables; they do not re-run the calibration."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from mobilecosim.engine import Engine
from mobilecosim.engine import datasheet as ds

TARGETS = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "paper_targets.yaml"


def _targets():
    if TARGETS.exists():
        e = yaml.safe_load(TARGETS.read_text())["engine"]
        return dict(power=e["rated_power_kW"], speed=e["rated_speed_rpm"], bsfc=e["bsfc_at_rated_g_per_kWh"],
                    tmax=e["max_torque_Nm"], n_tmax=e["max_torque_speed_rpm"],
                    soi=e["injection_timing_at_rated_deg_btdc"])
    return dict(power=ds.RATED_POWER_KW, speed=ds.RATED_SPEED_RPM, bsfc=ds.BSFC_RATED_G_KWH, tmax=ds.MAX_TORQUE_NM,
                n_tmax=ds.MAX_TORQUE_SPEED_RPM, soi=ds.SOI_RATED_DEG_BTDC)


@pytest.fixture(scope="module")
def full_load():
    eng = Engine.from_set()
    return eng, eng.full_load()


def test_rated_point(full_load):
    t = _targets()
    eng, pts = full_load
    r = next(p for p in pts if p.speed_rpm == t["speed"])
    assert r.power_kW == pytest.approx(t["power"], rel=0.02)
    assert r.bsfc_g_kWh == pytest.approx(t["bsfc"], rel=0.03)
    assert r.soi_deg_btdc == pytest.approx(t["soi"], abs=0.05)


def test_max_torque_value_and_location(full_load):
    t = _targets()
    _, pts = full_load
    tq = np.array([p.torque_Nm for p in pts])
    n = np.array([p.speed_rpm for p in pts])
    assert tq.max() == pytest.approx(t["tmax"], rel=0.02)
    assert abs(n[tq.argmax()] - t["n_tmax"]) <= 100.0


def test_soi_13_is_mbt_at_rated():
    """Calibration condition: at 2200 r/min with the data-sheet fuel, 13 deg BTDC gives the maximum torque."""
    t = _targets()
    eng = Engine.from_set()
    f = eng.full_load_fuel_mg(t["speed"])
    mid = eng.run_point(t["speed"], f, t["soi"], rel_tol=1e-7)
    for d in (-1.0, 1.0):
        side = eng.run_point(t["speed"], f, t["soi"] + d, state=mid.state, rel_tol=1e-7)
        assert side.torque_Nm < mid.torque_Nm


def test_full_load_plausibility(full_load):
    """Typical ranges of correlations.md for a NA DI Diesel at full load (peak pressure: see docs/theory/engine.md)."""
    _, pts = full_load
    for p in pts:
        assert 1.3 <= p.lambda_ <= 1.6, p.speed_rpm
        assert 0.85 <= p.volumetric_efficiency <= 0.92, p.speed_rpm
    rated = next(p for p in pts if p.speed_rpm == 2200.0)
    assert 0.42 <= rated.indicated_efficiency <= 0.47
    assert 750.0 <= rated.exhaust_temperature_K <= 900.0
    assert 1.5 <= rated.fmep_bar <= 2.0
    bsfc = np.array([p.bsfc_g_kWh for p in pts])
    n = np.array([p.speed_rpm for p in pts])
    assert 215.0 <= bsfc.min() <= 235.0
    assert 1400.0 <= n[bsfc.argmin()] <= 1800.0
