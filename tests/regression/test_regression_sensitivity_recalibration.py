"""Regression (reproduces what the calibration fits): an engine re-calibrated by the sensitivity study with a
Watson reference duration 10 % longer than the MBT-fitted one still meets the data sheet's rated power and maximum
torque at the calibration's own tolerance; the duration is the factor times the fitted one. The friction constant
is fitted at the data-sheet timing and the full-load table at MBT, which now lies off that timing: the rated fuel
is then at most the data sheet's (MBT gives at least the torque of any other timing)."""

import pytest

import mobilecosim as mc
from mobilecosim.engine.calibration import DURATION_XTOL_DEG, TORQUE_RTOL
from mobilecosim.engine.engine import Engine
from mobilecosim.studies.sensitivity import recalibrated_params


def test_duration_factor_recalibration_meets_the_rated_point():
    m = mc.load_machine()
    base = m.params("engine")
    p = recalibrated_params(base, m.datasheet, 1.1)
    assert p.watson_duration_deg == pytest.approx(1.1 * base.watson_duration_deg, abs=1.1 * DURATION_XTOL_DEG)
    assert p.cf_a_Pa != base.cf_a_Pa  # friction re-fitted to the slower burn
    ds = m.datasheet
    r = Engine(p).run_point(ds.rated_speed_rpm, Engine(p).full_load_fuel_mg(ds.rated_speed_rpm))
    assert r.power_kW == pytest.approx(ds.rated_power_kW, rel=TORQUE_RTOL)
    assert r.bsfc_g_kWh <= ds.bsfc_rated_g_kWh * (1 + TORQUE_RTOL)
    (peak,) = Engine(p).full_load([ds.max_torque_speed_rpm])
    assert peak.torque_Nm == pytest.approx(ds.max_torque_Nm, rel=TORQUE_RTOL)
