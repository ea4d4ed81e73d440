"""REGRESSION (not validation): the shipped, calibrated engine set reproduces what the calibration fitted to the data
sheet of paper Table 1. The calibration (``mobilecosim engine calibrate``, engine/calibration.py) chose the Watson
duration so that MBT lies at the data-sheet 13 deg BTDC at 2200 r/min, Chen-Flynn A so that the rated torque is met,
and the full-load fuel at every table speed so that the torque is the target curve through the data-sheet points.
These tests run the model with the stored tables and check those fitted figures at the calibration's own tolerance:
the fuel search stops within ``TORQUE_RTOL`` of the target torque and an operating point is converged to
``CONV_REL_TOL`` of its indicated work (brake torque ~1.3 x that relative, at BMEP/IMEP ~ 0.8), so
TORQUE_RTOL + 2 CONV_REL_TOL. The data-sheet tolerances of issue 2 (power +-2 %, BSFC +-3 %, max torque +-2 % at
1400 +-100 r/min) follow from these and are far wider. Nothing here is compared with anything the model was not fitted
to; the independent checks are in tests/validation/."""

import numpy as np
import pytest

from mobilecosim.engine import Engine
from mobilecosim.engine.calibration import TORQUE_RTOL
from mobilecosim.engine.engine import CONV_REL_TOL

# Table 1 of the paper (Casoli et al., Energy Procedia 2014), copied here so that the test needs no file
RATED_POWER_KW = 46.3
RATED_SPEED_RPM = 2200.0
BSFC_RATED_G_KWH = 240.0
MAX_TORQUE_NM = 228.0
MAX_TORQUE_SPEED_RPM = 1400.0
SOI_RATED_DEG_BTDC = 13.0
CAL_RTOL = TORQUE_RTOL + 2.0 * CONV_REL_TOL


def test_shipped_data_sheet_is_paper_table_1():
    """The calibration takes its targets from the shipped data sheet: it must hold the figures of Table 1."""
    from mobilecosim.engine.datasheet import load_datasheet

    ds = load_datasheet("yanmar_4tnv98")
    assert (
        ds.rated_power_kW,
        ds.rated_speed_rpm,
        ds.bsfc_rated_g_kWh,
        ds.max_torque_Nm,
        ds.max_torque_speed_rpm,
        ds.soi_rated_deg_btdc,
    ) == (RATED_POWER_KW, RATED_SPEED_RPM, BSFC_RATED_G_KWH, MAX_TORQUE_NM, MAX_TORQUE_SPEED_RPM, SOI_RATED_DEG_BTDC)
    assert (ds.n_cylinders_1, ds.bore_mm, ds.stroke_mm, ds.compression_ratio_1) == (4, 98.0, 110.0, 18.5)


@pytest.fixture(scope="module")
def full_load():
    eng = Engine.from_set()
    return eng, eng.full_load()


def test_full_load_torque_is_the_calibrated_target_curve(full_load):
    eng, pts = full_load
    assert [p.speed_rpm for p in pts] == list(eng.params.table_speed_rpm)
    tq = np.array([p.torque_Nm for p in pts])
    assert tq == pytest.approx(np.array(eng.params.target_torque_Nm), rel=CAL_RTOL)


def test_rated_point_reproduces_the_data_sheet(full_load):
    _, pts = full_load
    r = next(p for p in pts if p.speed_rpm == RATED_SPEED_RPM)
    assert r.power_kW == pytest.approx(RATED_POWER_KW, rel=CAL_RTOL)
    assert r.bsfc_g_kWh == pytest.approx(BSFC_RATED_G_KWH, rel=CAL_RTOL)
    assert r.soi_deg_btdc == pytest.approx(SOI_RATED_DEG_BTDC, abs=0.005)  # stored table, 3 decimals


def test_max_torque_value_and_location(full_load):
    _, pts = full_load
    tq = np.array([p.torque_Nm for p in pts])
    n = np.array([p.speed_rpm for p in pts])
    assert tq.max() == pytest.approx(MAX_TORQUE_NM, rel=CAL_RTOL)
    assert n[tq.argmax()] == MAX_TORQUE_SPEED_RPM


def test_soi_13_is_mbt_at_rated():
    """Calibration condition: at 2200 r/min with the full-load fuel, the static timing 13 deg BTDC gives the
    maximum torque (the calibration places it within 0.01 deg; +-1 deg is on both sides of the flat optimum)."""
    eng = Engine.from_set()
    f = eng.full_load_fuel_mg(RATED_SPEED_RPM)
    mid = eng.run_point(RATED_SPEED_RPM, f, SOI_RATED_DEG_BTDC, rel_tol=1e-7)
    for d in (-1.0, 1.0):
        side = eng.run_point(RATED_SPEED_RPM, f, SOI_RATED_DEG_BTDC + d, state=mid.state, rel_tol=1e-7)
        assert side.torque_Nm < mid.torque_Nm
