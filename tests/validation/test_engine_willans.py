"""Friction and pumping of the engine model against an independent correlation, through the Willans line.

At fixed speed the fuel per cycle of a Diesel is close to linear in brake power over the low and middle load range;
extrapolated to zero fuel, the line gives minus the friction-plus-pumping mean effective pressure (the Willans-line
method, Heywood 1988 ch. 13). Reference: Millington & Hartles (1968, SAE 680590), motored friction of DI Diesels,
which contains the pumping work (as given in SI units in Heywood 1988 ch. 13):

    mfmep [kPa] = 100 (r_c - 4) / 14.5 + 48 N/1000 + 0.4 Sp^2        (N in r/min, Sp mean piston speed in m/s)

The model's friction (Chen-Flynn) and its pumping (computed through the gas exchange) were not fitted to it; the
calibration sets only the constant A of Chen-Flynn at rated speed, which does not change the slope with speed. The
30 % band is the scatter of motored-friction correlations between engines of one class (issue 10)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mobilecosim.engine import Engine

SPEEDS_RPM = (1200.0, 1700.0, 2200.0)
WILLANS_FRACTIONS = np.round(np.arange(0.25, 0.751, 0.05), 3)  # of full-load fuel: the straight part of the line
LINEARITY_TOL = 0.02  # max deviation from the straight line, share of the full-load fuel rate
CORRELATION_BAND = 0.30
ETA_GROSS_TYPICAL = 0.45  # gross indicated efficiency at no load: middle of the typical 0.42-0.47 band
# (correlations.md), used to turn the motored friction into fuel


def millington_hartles_kPa(q, speed_rpm):
    """Motored fmep [kPa] of a DI Diesel (Millington & Hartles 1968, incl. pumping)."""
    sp = 2.0 * q.stroke_m * speed_rpm / 60.0
    return 100.0 * (q.compression_ratio_1 - 4.0) / 14.5 + 48.0 * speed_rpm / 1000.0 + 0.4 * sp * sp


@pytest.fixture(scope="module")
def sweeps():
    eng = Engine.from_set()
    out = {}
    for n in SPEEDS_RPM:
        fl = eng.full_load_fuel_mg(n)
        st = None
        pts = []
        for x in WILLANS_FRACTIONS:
            r = eng.run_point(n, float(x) * fl, state=st)
            st = r.state
            pts.append(r)
        out[n] = (fl, pts)
    return eng, out


def _fuel_rate_kg_h(eng, fuel_mg, speed_rpm):
    return fuel_mg * 1e-6 * eng.n_cylinders * speed_rpm / 120.0 * 3600.0


def test_fuel_rate_is_linear_in_brake_power(sweeps):
    eng, data = sweeps
    for n, (fl, pts) in data.items():
        power = np.array([p.power_kW for p in pts])
        fuel = np.array([_fuel_rate_kg_h(eng, p.fuel_mg_per_cycle, n) for p in pts])
        fit = np.polyfit(power, fuel, 1)
        dev = np.abs(fuel - np.polyval(fit, power)).max()
        assert dev < LINEARITY_TOL * _fuel_rate_kg_h(eng, fl, n), n
        assert fit[1] > 0.0  # fuel at zero brake power: friction and pumping


def test_willans_friction_rises_with_speed_like_millington_hartles(sweeps):
    eng, data = sweeps
    vd = eng.displacement_m3
    fmep_w = []
    for n, (_, pts) in data.items():
        bmep = np.array([p.torque_Nm * 4.0 * math.pi / vd for p in pts])
        fuel = np.array([p.fuel_mg_per_cycle for p in pts])
        fmep_w.append(-np.polyval(np.polyfit(fuel, bmep, 1), 0.0) / 1e3)  # kPa at zero fuel
    fmep_w = np.array(fmep_w)
    assert np.all(np.diff(fmep_w) > 0.0)
    n = np.array(SPEEDS_RPM)
    slope_model = np.polyfit(n / 1000.0, fmep_w, 1)[0]  # kPa per 1000 r/min
    mh = np.array([millington_hartles_kPa(eng.params, x) for x in n])
    slope_mh = np.polyfit(n / 1000.0, mh, 1)[0]
    assert slope_model == pytest.approx(slope_mh, rel=CORRELATION_BAND)
    # the level too (the calibrated A sets it at rated speed; Millington-Hartles was not used for it)
    assert fmep_w == pytest.approx(mh, rel=CORRELATION_BAND)


@pytest.mark.parametrize("speed", [1200.0, 2200.0])
def test_no_load_fuel_in_the_typical_range(speed):
    """Fuel per cylinder and cycle with zero brake torque, against the Millington-Hartles work at the typical
    gross indicated efficiency (0.98 kg/h at 1200 r/min and 2.4 kg/h at 2200 r/min in the model)."""
    eng = Engine.from_set()
    fl = eng.full_load_fuel_mg(speed)
    st = eng.run_point(speed, 0.2 * fl).state
    f0 = brentq(lambda f: eng.run_point(speed, f, state=st).torque_Nm, 0.05 * fl, 0.4 * fl, xtol=1e-4)
    w_mh = millington_hartles_kPa(eng.params, speed) * 1e3 * eng.displacement_m3
    f_typ = w_mh / (ETA_GROSS_TYPICAL * eng.params.fuel_lhv_J_kg) / eng.n_cylinders * 1e6
    assert f0 == pytest.approx(f_typ, rel=CORRELATION_BAND)
