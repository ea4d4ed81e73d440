"""Double-acting cylinder (hydraulics/components/cylinder.py): steady velocity and force balance in closed form,
the friction law's shape, the partial derivatives against central differences, and a rig (pressure source through
an orifice into the cap side, rod side through an orifice to tank, a lifted mass running into the end stop)
integrated by scipy's Radau against a fixed-step implicit Euler on the cylinder's own Jacobian entries."""

import math

import numpy as np
import pytest
from component_rig import central_differences, implicit_euler, stiff_reference
from numba import njit
from scipy.optimize import fsolve

from mobilecosim.errors import ParameterError
from mobilecosim.hydraulics.components.cylinder import (
    G_STANDARD_M_S2,
    N_CY,
    CylinderParams,
    cylinder_flow,
)
from mobilecosim.hydraulics.components.laws import orifice
from mobilecosim.hydraulics.components.line import node_pressure_rate
from mobilecosim.hydraulics.fluid import bulk_modulus
from mobilecosim.params.schema import load_set

RHO = 865.0
CD = 0.7
K = CD * math.sqrt(2.0 / RHO)
DP_TR = 2e4
FLUID = (1.5e9, 0.005, 1.0, 101325.0, 2000.0)  # iso_vg46_50C: E_l, air, n, p_atm, p_abs_min
NAMES = ("excavator_boom", "excavator_arm", "excavator_bucket")


def _set(name, **over):
    base = load_set(CylinderParams, name)
    vals = {k: getattr(base, k) for k in CylinderParams.model_fields}
    vals.update(over)
    return CylinderParams.from_values(vals)


@njit
def _cyl(w, p_A, p_B, x, v, f):
    return cylinder_flow(w, 0, p_A, p_B, x, v, f)


def _friction_closed(c, v):
    """The theory page's friction law written out independently."""
    fs = (c.breakaway_friction_N - c.coulomb_friction_N) * math.sqrt(2 * math.e)
    r = v / c.stribeck_velocity_m_s
    return (
        c.coulomb_friction_N * math.tanh(v / c.coulomb_velocity_m_s)
        + fs * r * math.exp(-r * r)
        + c.viscous_friction_Ns_m * v
    )


def test_shipped_sets_geometry_and_checks():
    # OpenHydraulics excavator example sizes: boom 135/50 x 1.25 m, arm 145/50 x 1.64 m, bucket 95/50 x 0.9 m
    for name, (D, d, L) in zip(NAMES, ((0.135, 0.05, 1.25), (0.145, 0.05, 1.64), (0.095, 0.05, 0.9))):
        c = load_set(CylinderParams, name)
        assert (c.piston_diameter_m, c.rod_diameter_m, c.stroke_m) == (D, d, L)
        w = c.pack()
        assert w.shape == (N_CY,)
        r = _cyl(w, 0.0, 0.0, 0.3 * L, 0.0, 0.0)
        assert r[8] == pytest.approx(c.dead_volume_A_m3 + math.pi / 4 * D * D * 0.3 * L, rel=1e-14)
        assert r[9] == pytest.approx(c.dead_volume_B_m3 + math.pi / 4 * (D * D - d * d) * 0.7 * L, rel=1e-14)
    with pytest.raises(ParameterError, match="rod_diameter_m"):
        _set("excavator_boom", rod_diameter_m=0.14).pack()
    with pytest.raises(ParameterError, match="breakaway_friction_N"):
        _set("excavator_boom", breakaway_friction_N=1.0).pack()


def test_friction_law_breakaway_peak_and_sliding_limit():
    c = load_set(CylinderParams, "excavator_boom")
    w = c.pack()
    vs = np.linspace(-0.2, 0.2, 2001)
    F = np.array([-(_cyl(w, 0.0, 0.0, 0.5, v, 0.0)[12] - c.gravity_factor_1 * G_STANDARD_M_S2) * c.mass_kg for v in vs])
    assert np.allclose(F, [_friction_closed(c, v) for v in vs], rtol=1e-12, atol=1e-9)
    # F_brk reached near v_S/sqrt(2) (the Coulomb tanh is saturated there; the viscous term adds b v)
    v_pk = c.stribeck_velocity_m_s / math.sqrt(2)
    assert _friction_closed(c, v_pk) == pytest.approx(c.breakaway_friction_N + c.viscous_friction_Ns_m * v_pk, rel=1e-6)
    # sliding: Coulomb + viscous once the Stribeck term has died out (exp(-400) at 20 v_S)
    assert _friction_closed(c, 0.2) == pytest.approx(c.coulomb_friction_N + c.viscous_friction_Ns_m * 0.2, rel=1e-12)
    assert np.allclose(F, -F[::-1], rtol=0, atol=1e-9)  # odd in v


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("leak", [0.0, 1e-12])
def test_steady_velocity_and_force_balance(name, leak):
    """Flow source Q into A, B to tank through an orifice a_o, constant external force: with no internal leakage
    v = Q/A_A, p_B = rho/2 (A_B v/(Cd a_o))^2 (turbulent orifice) and p_A A_A = p_B A_B - F_ext - gamma m g + F_f(v);
    with leakage the three balance equations are solved by fsolve. The cylinder's rates vanish there: the
    regularised orifice is below the sqrt law by (1 + (dp_tr/dp)^2)^(-1/4), relative 4e-5 at the 15 bar of p_B
    (tolerance 1e-4 on p_B, and on the resulting force residual)."""
    c = _set(name, leak_internal_m3_s_Pa=leak)
    w = c.pack()
    aa, ab, m = c.area_A_m2, c.area_B_m2, c.mass_kg
    Q = 100.0 / 60000.0
    v0 = Q / aa
    a_o = ab * v0 / (CD * math.sqrt(2 * 15e5 / RHO))  # rod-side orifice sized for 15 bar at v0
    F_ext = -2e4  # a digging force against extension
    wt = c.gravity_factor_1 * m * G_STANDARD_M_S2

    def balance(u):
        v, pA, pB = u
        qi = leak * (pA - pB)
        return [
            (Q - aa * v - qi) / Q,
            (ab * v + qi - CD * a_o * math.sqrt(2 * pB / RHO)) / Q,
            (pA * aa - pB * ab + F_ext + wt - _friction_closed(c, v)) / (m * G_STANDARD_M_S2),
        ]

    pB0 = 15e5
    pA0 = (pB0 * ab - F_ext - wt + _friction_closed(c, v0)) / aa
    v, pA, pB = fsolve(balance, [v0, pA0, pB0], xtol=1e-12)
    if leak == 0.0:
        assert (v, pA, pB) == pytest.approx((v0, pA0, pB0), rel=1e-10)
    else:
        assert v < v0  # leakage across the piston costs speed
    r = _cyl(w, pA, pB, 0.5 * c.stroke_m, v, F_ext)
    q_o, _, _ = orifice(K, a_o, pB, DP_TR)
    assert r[0] + Q == pytest.approx(0.0, abs=1e-12 * Q)  # node A balanced: q_A = -Q
    assert (r[1] - q_o) / Q == pytest.approx(0.0, abs=1e-4)  # node B balanced (regularisation)
    assert r[12] == pytest.approx(0.0, abs=1e-9 * G_STANDARD_M_S2)


POINTS = [
    (1.2e7, 2e6, 0.6, 0.1, -2e4),  # sliding out
    (1.2e7, 2e6, 0.6, 0.004, 0.0),  # in the Stribeck range
    (1.2e7, 2e6, 0.6, -3e-4, 1e3),  # near zero speed (Coulomb tanh)
    (2e7, 1e5, 1.2501, 0.02, 0.0),  # against the upper stop
    (1e6, 1.5e7, -1e-4, -0.05, 0.0),  # against the lower stop
]


@pytest.mark.parametrize("pt", POINTS)
def test_partials_vs_central_differences(pt):
    c = _set("excavator_boom", leak_internal_m3_s_Pa=1e-12, leak_external_m3_s_Pa=1e-13)
    w = c.pack()
    args = (w, *pt)
    r = np.array(_cyl(*args))
    d = {i: central_differences(_cyl, args, i, s) for i, s in ((1, 1.0), (2, 1.0), (3, 1e-8), (4, 1e-7), (5, 1e-2))}
    # flows: d/dp_A, d/dp_B, d/dv; volumes: d/dx
    assert r[2] == pytest.approx(d[1][0], rel=1e-6) and r[3] == pytest.approx(d[2][0], rel=1e-6)
    assert r[4] == pytest.approx(d[1][1], rel=1e-6) and r[5] == pytest.approx(d[2][1], rel=1e-6)
    assert r[6] == pytest.approx(d[4][0], rel=1e-8) and r[7] == pytest.approx(d[4][1], rel=1e-8)
    assert d[3][0] == pytest.approx(0.0, abs=1e-12) and d[3][1] == pytest.approx(0.0, abs=1e-12)
    assert r[10] == pytest.approx(d[3][8], rel=1e-6) and r[11] == pytest.approx(d[3][9], rel=1e-6)
    # acceleration
    assert r[13] == pytest.approx(d[1][12], rel=1e-6) and r[14] == pytest.approx(d[2][12], rel=1e-6)
    assert r[15] == pytest.approx(d[3][12], rel=1e-5, abs=1e-9)
    assert r[16] == pytest.approx(d[4][12], rel=1e-5)
    assert r[17] == pytest.approx(d[5][12], rel=1e-8)


def _rig(w, p_s, a_in, a_out):
    """Pressure source p_s through a_in into A, B through a_out to tank (0 bar): state (p_A, p_B, x, v)."""

    def fun_jac(s):
        pA, pB, x, v = s
        r = _cyl(w, pA, pB, x, v, 0.0)
        q_in, g_in, _ = orifice(K, a_in, p_s - pA, DP_TR)
        q_out, g_out, _ = orifice(K, a_out, pB, DP_TR)
        EA, dEA = bulk_modulus(pA, *FLUID)
        EB, dEB = bulk_modulus(pB, *FLUID)
        fa, fa_q, fa_p, fa_V = node_pressure_rate(q_in + r[0], r[8], 0.0, EA, dEA)
        fb, fb_q, fb_p, fb_V = node_pressure_rate(r[1] - q_out, r[9], 0.0, EB, dEB)
        f = np.array([fa, fb, v, r[12]])
        J = np.array(
            [
                [fa_p + fa_q * (-g_in + r[2]), fa_q * r[3], fa_V * r[10], fa_q * r[6]],
                [fb_q * r[4], fb_p + fb_q * (r[5] - g_out), fb_V * r[11], fb_q * r[7]],
                [0.0, 0.0, 0.0, 1.0],
                [r[13], r[14], r[15], r[16]],
            ]
        )
        return f, J

    return fun_jac


def test_rig_lift_into_the_end_stop():
    """The boom cylinder (17.5 t reduced mass, lifted) held at 1.15 m, then fed from 200 bar: it accelerates,
    rings on its oil columns, runs at the orifice-limited speed and stops at the upper end stop, where the cap
    side reaches the source pressure and the contact force balances the rest. Implicit Euler at h and h/2
    against Radau (rtol 1e-10): the error halves (first-order convergence, ratio 0.5 within 0.1); end state on the
    closed-form force balance at the stop (penetration F/k_stop)."""
    c = load_set(CylinderParams, "excavator_boom")
    w = c.pack()
    aa = c.area_A_m2
    wt = c.gravity_factor_1 * c.mass_kg * G_STANDARD_M_S2
    p_s = 2e7
    a_in, a_out = 6e-5, 8e-5
    fj = _rig(w, p_s, a_in, a_out)
    x0 = [-wt / aa, 0.0, 1.15, 0.0]  # holding pressure (friction at rest is 0)
    t_end = 0.8
    h = 2e-4
    scale = [1e7, 1e7, 1.0, 0.1]
    t1, X1, _ = implicit_euler(fj, x0, t_end, h, scale)
    _, X2, _ = implicit_euler(fj, x0, t_end, h / 2, scale)
    ref = stiff_reference(lambda s: fj(s)[0], x0, t_end, t1, atol=np.array([10.0, 10.0, 1e-9, 1e-8]))
    ic = int(np.argmax(ref[:, 2] > c.stroke_m))  # first sample in contact
    assert 0 < ic < len(t1) - 1
    err1 = np.abs(X1[:, 2] - ref[:, 2])
    err2 = np.abs(X2[::2, 2] - ref[:, 2])
    e1, e2 = err1[:ic].max(), err2[:ic].max()
    assert 0.4 < e2 / e1 < 0.6, (e1, e2)  # smooth part: first order
    # after the contact (a switch inside a step): the position error may grow by the step over the contact
    # instant, at most v h at the impact speed
    v_max = ref[:, 3].max()
    assert err1[ic:].max() < e1 + v_max * h and err2[ic:].max() < e2 + v_max * h / 2
    # at rest at the stop: p_A = p_s, p_B = 0, and the contact holds p_s A_A + weight
    x_end = c.stroke_m + (p_s * aa + wt) / c.stop_stiffness_N_m
    assert ref[-1, 0] == pytest.approx(p_s, rel=1e-6)
    assert ref[-1, 1] == pytest.approx(0.0, abs=1e2)
    assert ref[-1, 2] == pytest.approx(x_end, abs=1e-7)
    print(
        f"v_max {v_max:.4f} m/s, x_end {ref[-1, 2]:.7f} m, IE position error h {e1 * 1e3:.3f} mm, h/2 {e2 * 1e3:.3f} mm"
    )
