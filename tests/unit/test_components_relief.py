"""Pressure-relief valve (hydraulics/components/relief.py): the steady characteristic against the closed form of
the turbulent orifice law, its partial derivatives against central differences, and a rig (flow source into a
volume, relieved to tank) integrated by scipy's Radau against a fixed-step implicit Euler on the valve's own
Jacobian entries."""

import math

import numpy as np
import pytest
from component_rig import central_differences, implicit_euler, stiff_reference
from numba import njit
from scipy.optimize import brentq

from mobilecosim.errors import ParameterError
from mobilecosim.hydraulics.components.line import node_pressure_rate
from mobilecosim.hydraulics.components.relief import (
    N_RV,
    ReliefValveParams,
    relief_flow_1,
    relief_flow_2,
)
from mobilecosim.hydraulics.fluid import bulk_modulus
from mobilecosim.params.schema import load_set

RHO = 865.0
CD = 0.7
K = CD * math.sqrt(2.0 / RHO)
DP_TR = 2e4  # the ls_default circuit's laminar width (0.2 bar)


def _set(name, **over):
    base = load_set(ReliefValveParams, name)
    vals = {k: getattr(base, k) for k in ReliefValveParams.model_fields}
    vals.update(over)
    return ReliefValveParams.from_values(vals)


@njit
def _f1(w, p_in, p_out, y):
    return relief_flow_1(w, 0, p_in, p_out, y, K, DP_TR)


@njit
def _f2(w, p_in, p_out, y, v):
    return relief_flow_2(w, 0, p_in, p_out, y, v, K, DP_TR)


def test_shipped_sets_and_schema():
    for name in ("main_relief_300bar", "port_relief_330bar"):
        rv = load_set(ReliefValveParams, name)
        assert rv.pack(K, DP_TR).shape == (N_RV,)
    assert load_set(ReliefValveParams, "main_relief_300bar").state_names() == ("opening_1", "opening_rate_1_s")
    with pytest.raises(ParameterError, match="order_1"):
        _set("main_relief_300bar", order_1=3)


@pytest.mark.parametrize("name", ["main_relief_300bar", "port_relief_330bar"])
def test_steady_characteristic_is_the_turbulent_orifice_closed_form(name):
    """At steady state y = (dp - p_cr)/dp_ov and q = Cd A_r y sqrt(2 dp / rho) (the turbulent orifice law,
    Merritt, Hydraulic Control Systems, 1967), with A_r from the rated point. The regularised law differs from
    the sqrt law by the factor (1 + (dp_tr/dp)^2)^(-1/4), below 1e-7 at dp >= 100 bar: tolerance 1e-6."""
    rv = load_set(ReliefValveParams, name)
    w = rv.pack(K, DP_TR)
    p_cr, dp_ov, q_r = rv.cracking_pressure_Pa, rv.override_pressure_Pa, rv.rated_flow_m3_s
    a_r = q_r / (CD * math.sqrt(2.0 * (p_cr + dp_ov) / RHO))  # closed form, pure sqrt law
    g_leak = rv.leak_conductance_m3_s_Pa
    for dp in np.linspace(p_cr + 1e4, p_cr + rv.lift_max_1 * dp_ov, 9):
        y = (dp - p_cr) / dp_ov
        q_closed = CD * a_r * y * math.sqrt(2.0 * dp / RHO) + g_leak * dp
        assert _f1(w, dp + 2e5, 2e5, y)[0] == pytest.approx(q_closed, rel=1e-6)
        r1 = _f1(w, dp + 2e5, 2e5, y)
        assert r1[4] == pytest.approx(0.0, abs=1e-9)  # y is the steady opening of the first-order law
        r2 = _f2(w, dp + 2e5, 2e5, y, 0.0)
        assert r2[4] == pytest.approx(0.0, abs=1e-6 * rv.natural_frequency_rad_s**2)  # and of the poppet
    # the rated point is met exactly under the circuit's own (regularised) law
    assert _f1(w, p_cr + dp_ov, 0.0, 1.0)[0] == pytest.approx(q_r + g_leak * (p_cr + dp_ov), rel=1e-12)
    # closed below cracking: the steady opening is 0 and only the seat leaks
    r = _f1(w, p_cr - 1e5, 0.0, 0.0)
    assert r[0] == pytest.approx(g_leak * (p_cr - 1e5), rel=1e-12) and r[4] == 0.0


def test_makeup_check_feeds_the_port_from_tank():
    rv = load_set(ReliefValveParams, "port_relief_330bar")
    w = rv.pack(K, DP_TR)
    dp = -3e5  # port 3 bar below tank: the check is fully open (0.5 bar)
    q = _f1(w, 0.0, -dp, 0.0)[0]
    # the regularised orifice law in closed form, K A dp (dp^2 + dp_tr^2)^(-1/4) (hydraulics.fluid.orifice), plus the
    # seat leakage: the same expression evaluated in another order, so equal to rounding
    q_closed = CD * math.sqrt(2.0 / RHO) * rv.makeup_area_m2 * dp / (dp * dp + DP_TR * DP_TR) ** 0.25
    q_closed += rv.leak_conductance_m3_s_Pa * dp
    assert q == pytest.approx(q_closed, rel=1e-12)
    main = load_set(ReliefValveParams, "main_relief_300bar")  # no make-up check: only the seat leaks backwards
    assert _f1(main.pack(K, DP_TR), 0.0, -dp, 0.0)[0] == pytest.approx(main.leak_conductance_m3_s_Pa * dp, rel=1e-12)


@pytest.mark.parametrize(
    "p_in,p_out,y,v",
    [
        (3.05e7, 1e5, 0.4, 3.0),  # opening, on the law
        (3.3e7, 2e5, 1.6, -2.0),  # beyond the full-lift stop
        (2.0e7, 0.0, -0.01, -1.0),  # on the seat, closed
        (1e5, 2.5e5, -1e-3, 0.0),  # make-up check on its ramp (port relief), valve seated
        (0.0, 9e5, -1e-3, 0.0),  # make-up fully open
    ],
)
@pytest.mark.parametrize("name", ["main_relief_300bar", "port_relief_330bar"])
def test_partials_vs_central_differences(name, p_in, p_out, y, v):
    w = _set(name, makeup_area_m2=5e-5).pack(K, DP_TR)
    args1 = (w, p_in, p_out, y)
    r = np.array(_f1(*args1))
    d_pi = central_differences(_f1, args1, 1, 1.0)
    d_po = central_differences(_f1, args1, 2, 1.0)
    d_y = central_differences(_f1, args1, 3, 1e-7)
    assert r[1] == pytest.approx(d_pi[0], rel=1e-5, abs=1e-15)
    assert r[2] == pytest.approx(d_po[0], rel=1e-5, abs=1e-15)
    assert r[3] == pytest.approx(d_y[0], rel=1e-5, abs=1e-12)
    assert r[5] == pytest.approx(d_y[4], rel=1e-6)
    assert r[6] == pytest.approx(d_pi[4], rel=1e-5, abs=1e-12)
    assert r[7] == pytest.approx(d_po[4], rel=1e-5, abs=1e-12)
    args2 = (w, p_in, p_out, y, v)
    r = np.array(_f2(*args2))
    d = [central_differences(_f2, args2, i, s) for i, s in ((1, 1.0), (2, 1.0), (3, 1e-7), (4, 1e-5))]
    assert r[5] == pytest.approx(d[2][4], rel=1e-6)
    assert r[6] == pytest.approx(d[3][4], rel=1e-6)
    assert r[7] == pytest.approx(d[0][4], rel=1e-5)
    assert r[8] == pytest.approx(d[1][4], rel=1e-5)


FLUID = (1.5e9, 0.005, 1.0, 101325.0, 2000.0)  # iso_vg46_50C: E_l, air, n, p_atm, p_abs_min


def _rig(w, order, q_src, volume):
    """Flow source q_src into a volume, relief valve from it to tank (0 bar): state (p, y[, v])."""

    def fun_jac(x):
        p, y = x[0], x[1]
        E, dE = bulk_modulus(p, *FLUID)
        if order == 1:
            q, q_pi, _, q_y, yd, yd_y, yd_pi, _ = _f1(w, p, 0.0, y)
        else:
            q, q_pi, _, q_y, a, a_y, a_v, a_pi, _ = _f2(w, p, 0.0, y, x[2])
        rate, r_q, r_p, _ = node_pressure_rate(q_src - q, volume, 0.0, E, dE)
        if order == 1:
            return np.array([rate, yd]), np.array([[r_p - r_q * q_pi, -r_q * q_y], [yd_pi, yd_y]])
        f = np.array([rate, x[2], a])
        J = np.array([[r_p - r_q * q_pi, -r_q * q_y, 0.0], [0.0, 0.0, 1.0], [a_pi, a_y, a_v]])
        return f, J

    return fun_jac


@pytest.mark.parametrize("order", [1, 2])
def test_rig_pressure_build_up_and_relief(order):
    """100 l/min into 1 l of oil from 0 bar: the pressure builds up in about 20 ms, overshoots the cracking
    pressure while the valve opens and settles on the steady characteristic (order 2: the poppet and the oil
    volume ring at 190 Hz, decaying at 62 1/s, the eigenvalues of the rig's Jacobian at the end state).
    Implicit Euler (first order) at h and h/2 against Radau at rtol 1e-10: its error halves with h (ratio 0.5
    within 0.1: first-order convergence), a check of the flows and state derivatives (the Jacobian entries are
    checked by test_partials_vs_central_differences)."""
    rv = _set("main_relief_300bar", order_1=order)
    w = rv.pack(K, DP_TR)
    q_src, volume, t_end = 100.0 / 60000.0, 1e-3, 0.2
    fj = _rig(w, order, q_src, volume)
    x0 = [0.0, 0.0] + ([0.0] if order == 2 else [])
    h = 4e-5
    scale = [1e7, 1.0, 100.0][: order + 1]
    t1, X1, _ = implicit_euler(fj, x0, t_end, h, scale)
    _, X2, _ = implicit_euler(fj, x0, t_end, h / 2, scale)
    ref = stiff_reference(lambda x: fj(x)[0], x0, t_end, t1, atol=np.array([1.0, 1e-9] + [1e-7] * (order - 1)))
    X2c = X2[::2]
    e1 = np.max(np.abs(X1[:, 0] - ref[:, 0]))
    e2 = np.max(np.abs(X2c[:, 0] - ref[:, 0]))
    assert 0.4 < e2 / e1 < 0.6, (e1, e2)
    # the pressure peak, and the end state on the closed-form steady characteristic (sqrt law, leakage)
    p_cr, dp_ov = rv.cracking_pressure_Pa, rv.override_pressure_Pa
    a_r = rv.rated_flow_m3_s / (CD * math.sqrt(2.0 * (p_cr + dp_ov) / RHO))
    g = rv.leak_conductance_m3_s_Pa
    p_ss = brentq(lambda p: CD * a_r * (p - p_cr) / dp_ov * math.sqrt(2 * p / RHO) + g * p - q_src, p_cr, p_cr + dp_ov)
    assert ref[-1, 0] == pytest.approx(p_ss, abs=1e3)  # settled to 0.01 bar (decay checked: last 10 ms below)
    assert np.ptp(ref[t1 > t_end - 0.01, 0]) < 1e4
    peak = ref[:, 0].max()
    assert p_ss < peak < p_cr + 2 * dp_ov  # overshoot while the poppet opens, below the override band
    print(
        f"order {order}: p_ss {p_ss / 1e5:.3f} bar, peak {peak / 1e5:.3f} bar, IE error h {e1 / 1e5:.4f} bar, "
        f"h/2 {e2 / 1e5:.4f} bar"
    )
