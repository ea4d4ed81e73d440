"""The calibrated engine at full load against typical figures of a naturally aspirated DI Diesel of this size that
the calibration did not fit (typical ranges for the class, assumed, not measured on this engine; the textbook
background is Heywood, Internal Combustion Engine Fundamentals, 1988): air excess ratio, volumetric efficiency,
indicated efficiency, exhaust temperature, friction, and the minimum of the full-load BSFC curve (only the rated
BSFC is a data-sheet figure). The peak cylinder pressure (typical 90-130 bar) is below that range for a stated
reason (docs/theory/engine.md) and is not asserted here."""

import numpy as np
import pytest

from mobilecosim.engine import Engine

LAMBDA_RANGE = (1.3, 1.6)
VOL_EFF_RANGE = (0.85, 0.92)
INDICATED_EFF_RANGE = (0.42, 0.47)
EXHAUST_T_RATED_RANGE_K = (750.0, 900.0)
FMEP_RATED_RANGE_BAR = (1.5, 2.0)  # typical Diesel FMEP at rated speed 1.5-2 bar (assumed)
MIN_BSFC_RANGE_G_KWH = (215.0, 235.0)
MIN_BSFC_SPEED_RANGE_RPM = (1400.0, 1800.0)


@pytest.fixture(scope="module")
def full_load():
    return Engine.from_set().full_load()


def test_full_load_air_excess_and_breathing(full_load):
    for p in full_load:
        assert LAMBDA_RANGE[0] <= p.lambda_ <= LAMBDA_RANGE[1], p.speed_rpm
        assert VOL_EFF_RANGE[0] <= p.volumetric_efficiency <= VOL_EFF_RANGE[1], p.speed_rpm


def test_rated_point_efficiency_exhaust_and_friction(full_load):
    rated = next(p for p in full_load if p.speed_rpm == 2200.0)
    assert INDICATED_EFF_RANGE[0] <= rated.indicated_efficiency <= INDICATED_EFF_RANGE[1]
    assert EXHAUST_T_RATED_RANGE_K[0] <= rated.exhaust_temperature_K <= EXHAUST_T_RATED_RANGE_K[1]
    assert FMEP_RATED_RANGE_BAR[0] <= rated.fmep_bar <= FMEP_RATED_RANGE_BAR[1]


def test_minimum_of_the_full_load_bsfc_curve(full_load):
    bsfc = np.array([p.bsfc_g_kWh for p in full_load])
    n = np.array([p.speed_rpm for p in full_load])
    assert MIN_BSFC_RANGE_G_KWH[0] <= bsfc.min() <= MIN_BSFC_RANGE_G_KWH[1]
    assert MIN_BSFC_SPEED_RANGE_RPM[0] <= n[bsfc.argmin()] <= MIN_BSFC_SPEED_RANGE_RPM[1]
