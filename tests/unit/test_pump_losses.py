"""Pump flow/torque (Eqs. 1, 4, 5), efficiency-map shape, and the ISO 4409 loss fit."""

import math

import numpy as np
import pytest

from mobilecosim.errors import InputError
from mobilecosim.hydraulics.params import FluidParams, PumpParams
from mobilecosim.hydraulics.pump import (
    ISO_COLUMNS,
    efficiency_maps,
    fit_loss_model,
    pack_loss,
    pump_flow,
    pump_torque,
    read_iso4409_csv,
    synthetic_iso4409,
)
from mobilecosim.params.schema import load_set
from mobilecosim.units import RPM_RAD_S


@pytest.fixture(scope="module")
def sets():
    return load_set(PumpParams, "casappa_lvp84"), load_set(FluidParams, "iso_vg46_50C")


@pytest.fixture(scope="module")
def lp(sets):
    return pack_loss(*sets)


def test_theoretical_flow_is_eq1(lp, sets):
    pump, _ = sets
    w = 2200 * RPM_RAD_S
    q, _, _, q_th = pump_flow(lp, 1.0, 0.0, w)  # no pressure: no leakage
    assert q_th == pytest.approx(pump.displacement_max_m3_rev * 2200 / 60, rel=1e-12)
    assert q == pytest.approx(q_th, rel=1e-12)


def test_flow_derivatives_vs_finite_difference(lp):
    w = 1500 * RPM_RAD_S
    for x, p in ((0.3, 5e6), (1.0, 2.5e7)):
        q, dqdp, dqdx, _ = pump_flow(lp, x, p, w)
        fdp = (pump_flow(lp, x, p + 10, w)[0] - pump_flow(lp, x, p - 10, w)[0]) / 20
        fdx = (pump_flow(lp, x + 1e-6, p, w)[0] - pump_flow(lp, x - 1e-6, p, w)[0]) / 2e-6
        assert dqdp == pytest.approx(fdp, rel=1e-5) and dqdx == pytest.approx(fdx, rel=1e-6)


def test_torque_is_theoretical_plus_loss_terms(lp, sets):
    # Eq. 5 with the torque loss of the model written out from the set's coefficients (not from eta_hm = T_th/T)
    pump, fluid = sets
    D = pump.displacement_max_m3_rev / (2 * math.pi)
    mu = fluid.density_kg_m3 * fluid.kinematic_viscosity_m2_s
    for x, p, n in ((1.0, 2e7, 2000), (0.4, 5e6, 1200), (0.0, 2e6, 2000)):
        w = n * RPM_RAD_S
        T, T_th = pump_torque(lp, x, p, w)
        T_loss = (
            pump.torque_viscous_Cv_1 * mu * D * w
            + pump.torque_coulomb_Cf_1 * D * p
            + pump.torque_hydrodynamic_Ch_1 * fluid.density_kg_m3 * D ** (5 / 3) * w**2
            + pump.torque_constant_Nm
        )
        assert T_th == pytest.approx(x * D * p, rel=1e-12, abs=1e-12)
        assert T == pytest.approx(x * D * p + T_loss, rel=1e-12)


def test_efficiency_map_shape(lp):
    # qualitative shape of the loss model (properties of its structure, not of fitted values): eta_v falls with
    # pressure at every speed and rises with speed at every pressure (leakage share falls with speed); eta_hm
    # rises with pressure and falls with speed (viscous torque) at full stroke; both lower at small displacement
    m = efficiency_maps(lp)
    full = m[1.0]
    assert np.all(np.diff(full["eta_v"], axis=0) < 0)
    assert np.all(np.diff(full["eta_v"], axis=1) > 0)
    assert np.all(np.diff(full["eta_hm"], axis=0) > 0)
    assert np.all(np.diff(full["eta_hm"], axis=1) < 0)
    assert np.all(m[0.5]["eta_g"] < full["eta_g"])
    assert 0.0 < m[0.5]["eta_g"].min() and full["eta_g"].max() < 1.0


def _write_csv(path, d, n=None):
    rows = [",".join(ISO_COLUMNS)]
    n = len(d["p_bar"]) if n is None else n
    for i in range(n):
        rows.append(",".join(f"{d[c][i]:.10g}" for c in ISO_COLUMNS))
    path.write_text("\n".join(rows) + "\n")


def test_iso4409_fit_recovers_known_coefficients(tmp_path, sets):
    pump, fluid = sets
    truth = pump.replace(
        leak_laminar_Cs_1=3e-9,
        torque_viscous_Cv_1=7e4,
        torque_coulomb_Cf_1=0.02,
        torque_constant_Nm=3.0,
        torque_hydrodynamic_Ch_1=8.0,
        compress_Vr_1=0.8,
    )
    d = synthetic_iso4409(pack_loss(truth, fluid), [30, 100, 200, 280], [900, 1500, 2200], [0.3, 0.7, 1.0])
    f = tmp_path / "iso.csv"
    _write_csv(f, d)
    fit = fit_loss_model(read_iso4409_csv(f), pump, fluid)
    assert fit.Cs == pytest.approx(3e-9, rel=1e-5) and fit.Vr == pytest.approx(0.8, rel=1e-5)
    assert fit.Cv == pytest.approx(7e4, rel=1e-4) and fit.Cf == pytest.approx(0.02, rel=1e-5)
    assert fit.Tc_Nm == pytest.approx(3.0, rel=1e-4) and fit.Ch == pytest.approx(8.0, rel=1e-3)
    assert fit.flow_rms_residual_l_min < 1e-6 and fit.torque_rms_residual_Nm < 1e-6


def test_iso4409_fit_with_noise_reports_residuals(tmp_path, sets):
    pump, fluid = sets
    d = synthetic_iso4409(pack_loss(pump, fluid), [30, 100, 200, 280], [900, 1500, 2200], [0.3, 0.7, 1.0])
    rng = np.random.default_rng(0)
    d["torque_Nm"] = d["torque_Nm"] + rng.normal(0, 0.5, d["torque_Nm"].size)
    f = tmp_path / "iso.csv"
    _write_csv(f, d)
    fit = fit_loss_model(read_iso4409_csv(f), pump, fluid)
    assert 0.3 < fit.torque_rms_residual_Nm < 0.6  # the residual shows the 0.5 N m noise
    assert fit.Cf == pytest.approx(pump.torque_coulomb_Cf_1, rel=0.1)


@pytest.mark.parametrize(
    "body, match",
    [
        ("p_bar,speed_rpm,displacement_frac,flow_l_min\n100,1500,1,120\n", "missing column"),
        ("p_bar,speed_rpm,displacement_frac,flow_l_min,torque_Nm\n100,1500,abc,120,130\n", "displacement_frac='abc'"),
        ("p_bar,speed_rpm,displacement_frac,flow_l_min,torque_Nm\n-100,1500,1,120,130\n", "p_bar='-100'"),
        ("", "no data rows"),
    ],
)
def test_malformed_iso4409_csv_named(tmp_path, body, match):
    f = tmp_path / "bad.csv"
    f.write_text(body)
    with pytest.raises(InputError, match=match):
        read_iso4409_csv(f)
