"""Hydraulic motor with a geared inertia load (hydraulics/components/motor.py): the steady speed and flow in closed
form, the loss torque against the pump model's terms, partial derivatives against central differences, and a rig
(flow source into port A through a line volume, port B through an orifice to tank, the swing inertia spun up)
integrated by scipy's Radau against a fixed-step implicit Euler on the motor's own Jacobian entries."""

import math

import numpy as np
import pytest
from component_rig import central_differences, implicit_euler, stiff_reference
from numba import njit
from scipy.optimize import brentq

from mobilecosim.hydraulics.components.laws import orifice
from mobilecosim.hydraulics.components.line import node_pressure_rate
from mobilecosim.hydraulics.components.motor import N_MO, MotorParams, motor_flow
from mobilecosim.hydraulics.fluid import bulk_modulus
from mobilecosim.params.schema import load_set

RHO = 865.0
MU = 865.0 * 2.7e-5  # iso_vg46_50C
CD = 0.7
K = CD * math.sqrt(2.0 / RHO)
DP_TR = 2e4
FLUID = (1.5e9, 0.005, 1.0, 101325.0, 2000.0)
BAR = 1e5


def _set(**over):
    base = load_set(MotorParams, "excavator_swing")
    vals = {k: getattr(base, k) for k in MotorParams.model_fields}
    vals.update(over)
    return MotorParams.from_values(vals)


@njit
def _mot(w, pA, pB, th, Om, t):
    return motor_flow(w, 0, pA, pB, th, Om, t)


def test_shipped_set():
    m = load_set(MotorParams, "excavator_swing")
    assert m.pack(RHO, MU).shape == (N_MO,)
    assert m.inertia_at_load_kg_m2 == pytest.approx(6e4 + 120.0**2 * 0.01)


@pytest.mark.parametrize("dp_bar,t_ext", [(10.0, 0.0), (20.0, -800.0), (-15.0, 500.0)])
def test_steady_speed_and_flow_closed_form(dp_bar, t_ext):
    """Ports held at dp: with the loss torque's sign saturated (|omega| >> omega_e: tanh = 1 to 1e-12) and the
    speed in the dp direction, the torque balance i (D dp - Cv mu D omega - Cf D |dp| sgn - T_c sgn) =
    b_L Omega - T_ext is linear in Omega (omega = i Omega):
    Omega = (i (D dp - sgn (Cf D |dp| + T_c)) + T_ext) / (b_L + i^2 Cv mu D), and the flow is D omega + Cs D dp/mu."""
    m = load_set(MotorParams, "excavator_swing")
    w = m.pack(RHO, MU)
    D = m.displacement_m3_rev / (2 * math.pi)
    i, Cv, Cf, Tc, b = (
        m.gear_ratio_1,
        m.torque_viscous_Cv_1,
        m.torque_coulomb_Cf_1,
        m.torque_constant_Nm,
        m.load_viscous_Nms_rad,
    )
    dp = dp_bar * BAR
    sg = math.copysign(1.0, dp)
    Om = (i * (D * dp - sg * (Cf * D * abs(dp) + Tc)) + t_ext) / (b + i * i * Cv * MU * D)
    assert math.tanh(i * Om / m.speed_smoothing_rad_s) == pytest.approx(sg, abs=1e-12)
    r = _mot(w, max(dp, 0.0) + 5 * BAR, max(-dp, 0.0) + 5 * BAR, 0.3, Om, t_ext)
    assert r[4] * m.inertia_at_load_kg_m2 == pytest.approx(0.0, abs=1e-9 * abs(i * D * dp))
    q = D * i * Om + m.leak_laminar_Cs_1 * D * dp / MU
    assert r[1] == pytest.approx(q, rel=1e-12) and r[0] == -r[1]
    print(
        f"dp {dp_bar} bar, T_ext {t_ext} N m: swing speed {Om * 60 / (2 * math.pi):.3f} r/min, flow {q * 6e4:.3f} l/min"
    )


def test_loss_torque_is_the_pump_models_terms_with_a_smooth_sign():
    m = _set(torque_hydrodynamic_Ch_1=0.5)
    w = m.pack(RHO, MU)
    D = m.displacement_m3_rev / (2 * math.pi)
    for om, dp in ((150.0, 2e7), (-80.0, 1.5e7), (0.1, 1e7), (-0.2, -5e6)):
        Om = om / m.gear_ratio_1
        mag = (
            m.torque_viscous_Cv_1 * MU * D * abs(om)
            + m.torque_hydrodynamic_Ch_1 * RHO * D ** (5 / 3) * om * om
            + m.torque_coulomb_Cf_1 * D * abs(dp)
            + m.torque_constant_Nm
        )
        r = _mot(w, dp, 0.0, 0.0, Om, 0.0)
        assert r[10] == pytest.approx(math.tanh(om / m.speed_smoothing_rad_s) * mag, rel=1e-12)
        assert r[8] == pytest.approx(D * dp - r[10], rel=1e-12)


@pytest.mark.parametrize(
    "pt",
    [
        (2.2e7, 3e5, 0.0, 1.1, 0.0),
        (5e5, 1.8e7, 2.0, -0.6, 2e3),
        (1.2e7, 1e7, 0.0, 0.002, 0.0),
        (1e7, 1.2e7, 0.0, -0.003, -1e3),
    ],
)
def test_partials_vs_central_differences(pt):
    w = _set(torque_hydrodynamic_Ch_1=0.5, torque_constant_Nm=5.0).pack(RHO, MU)
    r = np.array(_mot(w, *pt))
    d = {i: central_differences(_mot, (w, *pt), i, s) for i, s in ((1, 1.0), (2, 1.0), (3, 1e-6), (4, 1e-8), (5, 1e-2))}
    assert r[2] == pytest.approx(d[1][0], rel=1e-6) and -r[2] == pytest.approx(d[2][0], rel=1e-6)
    assert r[3] == pytest.approx(d[4][0], rel=1e-8)
    assert np.allclose(d[3][:8], 0.0, atol=1e-12)  # nothing depends on the angle
    assert r[5] == pytest.approx(d[1][4], rel=1e-6) and -r[5] == pytest.approx(d[2][4], rel=1e-6)
    assert r[6] == pytest.approx(d[4][4], rel=1e-5)
    assert r[7] == pytest.approx(d[5][4], rel=1e-8)


def _rig(w, p_s, a_in, a_out, V):
    """Supply p_s through a_in into A (line volume V), B (volume V) through a_out to tank: state
    (p_A, p_B, theta, Omega)."""

    def fun_jac(x):
        pA, pB, th, Om = x
        r = _mot(w, pA, pB, th, Om, 0.0)
        q_i, g_i, _ = orifice(K, a_in, p_s - pA, DP_TR)
        q_o, g_o, _ = orifice(K, a_out, pB, DP_TR)
        EA, dEA = bulk_modulus(pA, *FLUID)
        EB, dEB = bulk_modulus(pB, *FLUID)
        fa, fa_q, fa_p, _ = node_pressure_rate(q_i + r[0], V, 0.0, EA, dEA)
        fb, fb_q, fb_p, _ = node_pressure_rate(r[1] - q_o, V, 0.0, EB, dEB)
        f = np.array([fa, fb, Om, r[4]])
        J = np.array(
            [
                [fa_p + fa_q * (r[2] - g_i), -fa_q * r[2], 0.0, fa_q * r[3]],
                [-fb_q * r[2], fb_p + fb_q * (r[2] - g_o), 0.0, -fb_q * r[3]],
                [0.0, 0.0, 0.0, 1.0],
                [r[5], -r[5], 0.0, r[6]],
            ]
        )
        return f, J

    return fun_jac


def test_rig_spin_up_from_a_pressure_supply():
    """The motor with a 500 kg m^2 load (a test inertia: the excavator's upper structure on this rig takes minutes
    to settle) fed from 150 bar through an orifice, B through an orifice to tank, spun up from rest. Implicit
    Euler at h and h/2 against Radau (rtol 1e-10): the error halves (first-order convergence, ratio 0.5 within
    0.1). End state on the closed-form balance: one flow q = D i Omega + Cs D dp/mu through both orifices (sqrt
    law), p_A = p_s - rho/2 (q/(Cd a_in))^2, p_B = rho/2 (q/(Cd a_out))^2, and the torque balance of
    test_steady_speed_and_flow_closed_form, solved for Omega by brentq (tolerance: the regularisation at the
    orifices' smaller drop)."""
    m = _set(load_inertia_kg_m2=500.0)
    w = m.pack(RHO, MU)
    p_s, a_in, a_out, V = 150 * BAR, 2e-5, 2e-5, 2e-3
    fj = _rig(w, p_s, a_in, a_out, V)
    x0 = [0.0, 0.0, 0.0, 0.0]
    t_end, h = 1.0, 5e-4
    scale = [1e7, 1e7, 1.0, 1.0]
    t1, X1, _ = implicit_euler(fj, x0, t_end, h, scale)
    _, X2, _ = implicit_euler(fj, x0, t_end, h / 2, scale)
    ref = stiff_reference(lambda x: fj(x)[0], x0, t_end, t1, atol=np.array([1.0, 1.0, 1e-10, 1e-10]))
    e1 = np.max(np.abs(X1[:, 3] - ref[:, 3]))
    e2 = np.max(np.abs(X2[::2, 3] - ref[:, 3]))
    assert 0.4 < e2 / e1 < 0.6, (e1, e2)
    D = m.displacement_m3_rev / (2 * math.pi)
    i, Cv, Cf, Tc, b = (
        m.gear_ratio_1,
        m.torque_viscous_Cv_1,
        m.torque_coulomb_Cf_1,
        m.torque_constant_Nm,
        m.load_viscous_Nms_rad,
    )

    def residual(Om):
        q = D * i * Om  # leakage added by fixed point below (it is 1e-4 of q)
        for _ in range(5):
            pA = p_s - RHO / 2 * (q / (CD * a_in)) ** 2
            pB = RHO / 2 * (q / (CD * a_out)) ** 2
            q = D * i * Om + m.leak_laminar_Cs_1 * D * (pA - pB) / MU
        dp = pA - pB
        return i * (D * dp - Cv * MU * D * i * Om - Cf * D * abs(dp) - Tc) - b * Om

    Om_ss = brentq(residual, 1e-3, 10.0, xtol=1e-14)
    q = D * i * Om_ss
    tol = 0.3 * (DP_TR / (RHO / 2 * (q / (CD * a_out)) ** 2)) ** 2
    assert ref[-1, 3] == pytest.approx(Om_ss, rel=tol)
    assert abs(fj(ref[-1])[0][3]) < 1e-6  # settled
    print(
        f"steady speed {Om_ss:.5f} rad/s (closed form), {ref[-1, 3]:.5f} rad/s (Radau); IE speed error h "
        f"{e1:.2e}, h/2 {e2:.2e} rad/s"
    )
