"""Directional control valve section (hydraulics/components/section.py): the series-orifice feed path against two
orifices in series solved for their intermediate pressure, the pre-compensated section's load-independent flow and
the post-compensated (LUDV) sections' flow sharing in closed form, partial derivatives against central
differences, and a rig (supply pressure, section, a load volume with an outlet orifice, the LS line with its bleed)
integrated by scipy's Radau against a fixed-step implicit Euler on the section's own Jacobian entries."""

import math

import numpy as np
import pytest
from component_rig import central_differences, implicit_euler, stiff_reference
from numba import njit
from scipy.optimize import brentq

from mobilecosim.hydraulics.components.laws import orifice
from mobilecosim.hydraulics.components.line import node_pressure_rate
from mobilecosim.hydraulics.components.section import (
    COMP_NONE,
    COMP_POST,
    COMP_PRE,
    N_VS,
    ValveSectionParams,
    section_flow,
    section_port_flows,
)
from mobilecosim.hydraulics.fluid import bulk_modulus
from mobilecosim.params.schema import load_set

RHO = 865.0
CD = 0.7
K = CD * math.sqrt(2.0 / RHO)
DP_TR = 2e4
FLUID = (1.5e9, 0.005, 1.0, 101325.0, 2000.0)  # iso_vg46_50C
BAR = 1e5


def _set(name, **over):
    base = load_set(ValveSectionParams, name)
    vals = {k: getattr(base, k) for k in ValveSectionParams.model_fields}
    vals.update(over)
    return ValveSectionParams.from_values(vals)


@njit
def _sec(w, pP, pA, pB, pT, pLS, xi, s):
    return section_flow(w, 0, pP, pA, pB, pT, pLS, xi, s, K, DP_TR)


def _reg(dp):
    """Relative tolerance of the sqrt law against the regularised one at a drop dp: the factor
    (1 + (dp_tr/dp)^2)^(-1/4) differs from 1 by below (dp_tr/dp)^2/4."""
    return 0.3 * (DP_TR / dp) ** 2


def _sqrt_q(a, dp):
    return CD * a * math.sqrt(2.0 * abs(dp) / RHO) * math.copysign(1.0, dp)


def test_shipped_sets_and_opening():
    for name, comp in (("ludv_90l_min", COMP_POST), ("ls_pre_90l_min", COMP_PRE)):
        v = load_set(ValveSectionParams, name)
        assert v.compensator_1 == comp and v.pack().shape == (N_VS,)
        assert v.state_names() == ("compensator_opening_1",)
    w = _set("ls_pre_90l_min", compensator_1=COMP_NONE).pack()
    # overlap 0.2: closed up to |s| = 0.2, area grows linearly to full at |s| = 1
    assert _sec(w, 200 * BAR, 100 * BAR, 0.0, 0.0, 0.0, 1.0, 0.19)[:2] == (0.0, 0.0)
    r = _sec(w, 120 * BAR, 100 * BAR, 5 * BAR, 0.0, 0.0, 1.0, 0.6)  # feeds A, returns B
    assert r[0] == 1.0
    assert r[1] == pytest.approx(_sqrt_q(3.8e-5 * 0.5, 20 * BAR), rel=_reg(20 * BAR))
    assert r[7] == pytest.approx(_sqrt_q(1e-4 * 0.5, 5 * BAR), rel=_reg(5 * BAR))
    r = _sec(w, 120 * BAR, 5 * BAR, 100 * BAR, 0.0, 0.0, 1.0, -1.0)  # feeds B, returns A
    assert r[0] == -1.0
    assert r[1] == pytest.approx(_sqrt_q(3.8e-5, 20 * BAR), rel=_reg(20 * BAR))
    assert r[7] == pytest.approx(_sqrt_q(1e-4, 5 * BAR), rel=_reg(5 * BAR))


@pytest.mark.parametrize("xi", [0.05, 0.3, 1.0])
@pytest.mark.parametrize("s", [0.35, 0.7, 1.0])
def test_feed_path_is_two_orifices_in_series(xi, s):
    """The equivalent area against the metering edge and compensator as two sqrt-law orifices in series, their
    intermediate pressure solved by brentq (tolerance: the regularisation at the smaller drop, _reg)."""
    v = load_set(ValveSectionParams, "ls_pre_90l_min")
    w = v.pack()
    pP, pW = 250 * BAR, 210 * BAR
    a_m = v.area_PA_m2 * (s - v.overlap_1) / (1 - v.overlap_1)
    a_c = v.compensator_area_m2 * xi
    # pre-compensated: P -> (compensator) -> p_x -> (metering) -> W
    p_x = brentq(lambda p: _sqrt_q(a_c, pP - p) - _sqrt_q(a_m, p - pW), pW, pP, xtol=1e-6)
    r = _sec(w, pP, pW, 0.0, 0.0, 0.0, xi, s)
    tol = _reg(min(pP - p_x, p_x - pW))
    assert r[1] == pytest.approx(_sqrt_q(a_m, p_x - pW), rel=tol)
    assert r[6] == pytest.approx(p_x - pW, rel=tol)  # the metering edge's share of the drop


def _steady_xi(w, *p, s):
    """Compensator opening where xi' = 0 (brentq on [0, 1]; fully open or closed at the ends)."""
    f = lambda xi: _sec(w, *p, xi, s)[14]  # noqa: E731
    if f(1.0) >= 0.0:
        return 1.0
    if f(1e-9) <= 0.0:
        return 0.0
    return brentq(f, 1e-9, 1.0, xtol=1e-14)


def test_pre_compensated_flow_is_load_independent():
    """Pre-compensated section, loads from 30 to 300 bar and the supply 15 to 100 bar above the load: at the steady
    compensator opening the metering drop is dp_c + dp_band (1 - xi), within [10, 13] bar at every point,
    and the flow is the metering edge's sqrt law at that drop (tolerance: the regularisation, _reg)."""
    v = load_set(ValveSectionParams, "ls_pre_90l_min")
    w = v.pack()
    s = 0.8
    a_m = v.area_PA_m2 * (s - v.overlap_1) / (1 - v.overlap_1)
    qs = []
    for pW, margin in zip(np.linspace(30 * BAR, 300 * BAR, 10), np.linspace(100 * BAR, 15 * BAR, 10)):
        pP = pW + margin
        xi = _steady_xi(w, pP, pW, 0.0, 0.0, 0.0, s=s)
        assert 0.0 < xi < 1.0
        r = _sec(w, pP, pW, 0.0, 0.0, 0.0, xi, s)
        dp_m = v.compensator_setting_Pa + v.compensator_band_Pa * (1.0 - xi)
        assert r[6] == pytest.approx(dp_m, rel=1e-9)
        assert r[1] == pytest.approx(_sqrt_q(a_m, dp_m), rel=_reg(dp_m))
        qs.append(r[1])
    lo, hi = _sqrt_q(a_m, v.compensator_setting_Pa), _sqrt_q(a_m, v.compensator_setting_Pa + v.compensator_band_Pa)
    assert lo * (1 - _reg(v.compensator_setting_Pa)) < min(qs) and max(qs) < hi
    print(
        f"pre-compensated flow, loads 30-300 bar, supply margin 100-15 bar: "
        f"{min(qs) * 6e4:.3f}-{max(qs) * 6e4:.3f} l/min"
    )


def test_post_compensated_sections_share_flow_in_proportion_to_their_openings():
    """Two LUDV sections, loads 100 and 200 bar (LS line at the higher), the supply only 6 bar above the LS line
    (pump saturated): both meter on the same drop p_P - p_LS - dp_c - dp_band xi, so their flows keep the ratio of
    their metering areas (within the band's share: sqrt of the ratio of the two drops), and each flow is the sqrt
    law at its own metering drop."""
    v = load_set(ValveSectionParams, "ludv_90l_min")
    w = v.pack()
    pLS = 200 * BAR
    pP = pLS + 6 * BAR
    out = []
    for pW, s in ((100 * BAR, 0.9), (200 * BAR, 0.5)):
        xi = _steady_xi(w, pP, pW, 0.0, 0.0, pLS, s=s)
        r = _sec(w, pP, pW, 0.0, 0.0, pLS, xi, s)
        a_m = v.area_PA_m2 * (s - v.overlap_1) / (1 - v.overlap_1)
        dp_m = pP - pLS - v.compensator_setting_Pa - v.compensator_band_Pa * xi
        if 0.0 < xi < 1.0:
            assert r[6] == pytest.approx(dp_m, rel=1e-9)
        assert pP - pLS - v.compensator_setting_Pa - v.compensator_band_Pa <= r[6] <= pP - pLS + 1.0
        assert r[1] == pytest.approx(_sqrt_q(a_m, r[6]), rel=_reg(r[6]))
        out.append((r[1], a_m, r[6]))
    (q1, a1, d1), (q2, a2, d2) = out
    assert q1 / q2 == pytest.approx(a1 / a2 * math.sqrt(d1 / d2), rel=_reg(d1) + _reg(d2))
    assert abs(q1 / q2 / (a1 / a2) - 1.0) < 1.0 - math.sqrt(1.0 - v.compensator_band_Pa / (pP - pLS))
    print(f"LUDV sharing: q1/q2 {q1 / q2:.4f}, area ratio {a1 / a2:.4f}")


POINTS = [
    (250 * BAR, 210 * BAR, 3 * BAR, 0.0, 205 * BAR, 0.4, 0.7),
    (250 * BAR, 4 * BAR, 180 * BAR, 1 * BAR, 170 * BAR, 0.8, -0.55),
    (100 * BAR, 99.9 * BAR, 2 * BAR, 0.0, 90 * BAR, 0.6, 0.9),  # on the check's ramp
    (180 * BAR, 120 * BAR, 1 * BAR, 0.0, 120.1 * BAR, 0.95, 0.4),  # on the LS shuttle's ramp
]


@pytest.mark.parametrize("comp", [COMP_NONE, COMP_PRE, COMP_POST])
@pytest.mark.parametrize("pt", POINTS)
def test_partials_vs_central_differences(comp, pt):
    w = _set("ludv_90l_min", compensator_1=comp, compensator_band_Pa=3e6).pack()  # wide band: off its clip
    r = np.array(_sec(w, *pt))
    side = r[0]
    iW, iR = (2, 3) if side > 0 else (3, 2)
    d = {
        i: central_differences(_sec, (w, *pt), i, sc)
        for i, sc in ((1, 1.0), (2, 1.0), (3, 1.0), (4, 1.0), (5, 1.0), (6, 1e-7), (7, 1e-7))
    }
    rel = 1e-5
    # feed: d/dp_P, d/dp_W, d/dxi, d/ds
    assert r[2] == pytest.approx(d[1][1], rel=rel, abs=1e-16)
    assert r[3] == pytest.approx(d[iW][1], rel=rel, abs=1e-16)
    assert r[4] == pytest.approx(d[6][1], rel=rel, abs=1e-12)
    assert r[5] == pytest.approx(d[7][1], rel=rel, abs=1e-12)
    # return: d/dp_R, d/dp_T, d/ds
    assert r[8] == pytest.approx(d[iR][7], rel=rel) and r[9] == pytest.approx(d[4][7], rel=rel)
    assert r[10] == pytest.approx(d[7][7], rel=rel)
    # LS: d/dp_W, d/dp_LS
    assert r[12] == pytest.approx(d[iW][11], rel=rel, abs=1e-16)
    assert r[13] == pytest.approx(d[5][11], rel=rel, abs=1e-16)
    # compensator: d/dxi, d/dp_P, d/dp_W, d/dp_LS, d/ds
    assert r[15] == pytest.approx(d[6][14], rel=rel, abs=1e-9)
    assert r[16] == pytest.approx(d[1][14], rel=rel, abs=1e-12)
    assert r[17] == pytest.approx(d[iW][14], rel=rel, abs=1e-12)
    assert r[18] == pytest.approx(d[5][14], rel=rel, abs=1e-12)
    assert r[19] == pytest.approx(d[7][14], rel=rel, abs=1e-6)


def _rig(w, p_s, s, a_load, p_back, V_A, V_LS, a_bleed):
    """Supply p_s at P, tank 0 at T and B; A -> volume V_A -> orifice a_load -> p_back; LS node V_LS with a bleed
    orifice to tank. State (p_A, p_LS, xi)."""

    def fun_jac(x):
        pA, pLS, xi = x
        r = _sec(w, p_s, pA, 0.0, 0.0, pLS, xi, s)
        q_o, g_o, _ = orifice(K, a_load, pA - p_back, DP_TR)
        q_b, g_b, _ = orifice(K, a_bleed, pLS, DP_TR)
        EA, dEA = bulk_modulus(pA, *FLUID)
        EL, dEL = bulk_modulus(pLS, *FLUID)
        fa, fa_q, fa_p, _ = node_pressure_rate(r[1] - r[11] - q_o, V_A, 0.0, EA, dEA)
        fl, fl_q, fl_p, _ = node_pressure_rate(r[11] - q_b, V_LS, 0.0, EL, dEL)
        f = np.array([fa, fl, r[14]])
        J = np.array(
            [
                [fa_p + fa_q * (r[3] - r[12] - g_o), fa_q * (-r[13]), fa_q * r[4]],
                [fl_q * r[12], fl_p + fl_q * (r[13] - g_b), 0.0],
                [r[17], r[18], r[15]],
            ]
        )
        return f, J

    return fun_jac


@pytest.mark.parametrize("name", ["ls_pre_90l_min", "ludv_90l_min"])
def test_rig_spool_step(name):
    """Spool stepped to 0.8 with the supply at 180 bar and a load behind an orifice at 100 bar: the load volume
    fills, the LS line follows the load, the compensator settles. Implicit Euler at h and h/2 against Radau
    (rtol 1e-10): the error halves (first-order convergence, ratio 0.5 within 0.1), and the end state balances
    the load orifice's flow."""
    v = load_set(ValveSectionParams, name)
    w = v.pack()
    fj = _rig(w, 180 * BAR, 0.8, 3e-5, 100 * BAR, 2e-3, 5e-5, 2e-7)
    x0 = [100 * BAR, 0.0, 1.0]
    t_end, h = 0.15, 5e-5
    scale = [1e7, 1e7, 1.0]
    t1, X1, _ = implicit_euler(fj, x0, t_end, h, scale)
    _, X2, _ = implicit_euler(fj, x0, t_end, h / 2, scale)
    ref = stiff_reference(lambda x: fj(x)[0], x0, t_end, t1, atol=np.array([1.0, 1.0, 1e-10]))
    e1 = np.max(np.abs(X1[:, 0] - ref[:, 0]))
    e2 = np.max(np.abs(X2[::2, 0] - ref[:, 0]))
    assert 0.4 < e2 / e1 < 0.6, (e1, e2)
    f_end, _ = fj(ref[-1])
    assert np.all(np.abs(f_end[:2]) < 1e3) and abs(f_end[2]) < 1e-3  # settled (Pa/s, 1/s)
    pA, pLS, xi = ref[-1]
    r = _sec(w, 180 * BAR, pA, 0.0, 0.0, pLS, xi, 0.8)
    q_o, _, _ = orifice(K, 3e-5, pA - 100 * BAR, DP_TR)
    assert r[1] - r[11] == pytest.approx(q_o, rel=1e-6)
    print(
        f"{name}: p_A {pA / BAR:.3f} bar, p_LS {pLS / BAR:.3f} bar, xi {xi:.4f}, q {r[1] * 6e4:.3f} l/min, "
        f"IE error h {e1 / BAR:.4f} bar, h/2 {e2 / BAR:.4f} bar"
    )


@njit
def _ports(w, pP, pA, pB, pT, pLS, xi, s):
    return section_port_flows(w, 0, pP, pA, pB, pT, pLS, xi, s, K, DP_TR)


@pytest.mark.parametrize("comp", [COMP_PRE, COMP_POST])
@pytest.mark.parametrize("pt", POINTS + [(250 * BAR, 210 * BAR, 3 * BAR, 0.0, 205 * BAR, 0.4, 0.1)])
def test_port_form_conserves_flow_and_matches_central_differences(comp, pt):
    """The port form: the flows into the five ports sum to zero (the section stores no oil), and every partial
    with respect to the five port pressures and xi matches central differences (the last point: spool in its
    overlap)."""
    w = _set("ludv_90l_min", compensator_1=comp, compensator_band_Pa=3e6).pack()
    r = np.array(_ports(w, *pt))
    assert abs(r[:5].sum()) <= 1e-15 * max(1e-12, np.abs(r[:5]).max())
    for j, sc in enumerate((1.0, 1.0, 1.0, 1.0, 1.0, 1e-7)):
        d = central_differences(_ports, (w, *pt), 1 + j, sc)
        for port in range(5):
            assert r[5 + 6 * port + j] == pytest.approx(d[port], rel=1e-5, abs=1e-15), (port, j)
        assert r[36 + j] == pytest.approx(d[35], rel=1e-5, abs=1e-9), j
