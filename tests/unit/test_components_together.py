"""The components in one small circuit (no generator): a fixed-flow pump into a supply volume with the main relief
valve, an LUDV valve section at full stroke, the boom cylinder lifting its load into the end stop, the LS line
with its bleed. Integrated by scipy's Radau (its own Jacobian); checked against closed forms: the mean rod
speed while lifting is the pump flow over the cap area (less the LS bleed), and at the stop the whole pump flow
goes over the relief, at the pressure of its steady characteristic; no pressure exceeds the relief setting plus
twice its override."""

import math

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from mobilecosim.hydraulics.components.cylinder import G_STANDARD_M_S2, CylinderParams, cylinder_flow
from mobilecosim.hydraulics.components.laws import orifice
from mobilecosim.hydraulics.components.line import node_pressure_rate
from mobilecosim.hydraulics.components.relief import ReliefValveParams, relief_flow_2
from mobilecosim.hydraulics.components.section import ValveSectionParams, section_flow
from mobilecosim.hydraulics.fluid import bulk_modulus
from mobilecosim.params.schema import load_set

RHO = 865.0
CD = 0.7
K = CD * math.sqrt(2.0 / RHO)
DP_TR = 2e4
E_L, AIR, NPOL, PATM, PMIN = 1.5e9, 0.005, 1.0, 101325.0, 2000.0  # iso_vg46_50C
BAR = 1e5
Q_PUMP = 90.0 / 60000.0
V_P, V_HOSE, V_LS, A_BLEED = 1e-3, 5e-4, 5e-5, 2e-7


@njit
def _rhs(x, wr, ws, wc, s):
    pP, yr, vr, xi, pLS, pA, pB, xc, vc = x
    r = relief_flow_2(wr, 0, pP, 0.0, yr, vr, K, DP_TR)
    v = section_flow(ws, 0, pP, pA, pB, 0.0, pLS, xi, s, K, DP_TR)
    c = cylinder_flow(wc, 0, pA, pB, xc, vc, 0.0)
    q_b, _, _ = orifice(K, A_BLEED, pLS, DP_TR)
    qf, qr, qls = v[1], v[7], v[11]  # s > 0: feeds A, returns B
    out = np.empty(9)
    E, dE = bulk_modulus(pP, E_L, AIR, NPOL, PATM, PMIN)
    out[0] = node_pressure_rate(Q_PUMP - r[0] - qf, V_P, 0.0, E, dE)[0]
    out[1] = vr
    out[2] = r[4]
    out[3] = v[14]
    E, dE = bulk_modulus(pLS, E_L, AIR, NPOL, PATM, PMIN)
    out[4] = node_pressure_rate(qls - q_b, V_LS, 0.0, E, dE)[0]
    E, dE = bulk_modulus(pA, E_L, AIR, NPOL, PATM, PMIN)
    out[5] = node_pressure_rate(qf - qls + c[0], V_HOSE + c[8], 0.0, E, dE)[0]
    E, dE = bulk_modulus(pB, E_L, AIR, NPOL, PATM, PMIN)
    out[6] = node_pressure_rate(c[1] - qr, V_HOSE + c[9], 0.0, E, dE)[0]
    out[7] = vc
    out[8] = c[12]
    return out


def test_pump_section_cylinder_relief():
    rv = load_set(ReliefValveParams, "main_relief_300bar")
    cy = load_set(CylinderParams, "excavator_boom")
    wr, ws, wc = rv.pack(K, DP_TR), load_set(ValveSectionParams, "ludv_90l_min").pack(), cy.pack()
    p_hold = -cy.gravity_factor_1 * cy.mass_kg * G_STANDARD_M_S2 / cy.area_A_m2  # 120 bar
    x0 = np.array([p_hold, 0.0, 0.0, 0.0, p_hold, p_hold, 0.0, 1.05, 0.0])
    t_end = 2.5
    t = np.linspace(0.0, t_end, 2501)
    sol = solve_ivp(
        lambda _t, x: _rhs(x, wr, ws, wc, 1.0),
        (0.0, t_end),
        x0,
        method="Radau",
        t_eval=t,
        rtol=1e-8,
        atol=np.array([10.0, 1e-8, 1e-5, 1e-8, 10.0, 10.0, 10.0, 1e-9, 1e-8]),
    )
    assert sol.success, sol.message
    pP, pA, xc, vc = sol.y[0], sol.y[5], sol.y[7], sol.y[8]
    # lifting: the mean rod speed from the start to the stop is (pump flow - LS bleed) / cap area, the relief shut.
    # The 17.5 t load rings on its oil column (about 5 Hz, lightly damped by the rod friction), so the position
    # at the stop is off the mean motion by up to the ringing's amplitude: v_amp / omega_n, omega_n^2 = E A_A^2 /
    # (V_A m) at the lifting pressure; that bounds the mean speed's error (twice it, for start and end)
    i_stop = int(np.argmax(xc > cy.stroke_m))
    t_stop = t[i_stop]
    lift = t < t_stop
    q_b = np.mean([orifice(K, A_BLEED, p, DP_TR)[0] for p in sol.y[4][lift]])
    v_mean = (cy.stroke_m - x0[7]) / t_stop
    v_closed = (Q_PUMP - q_b) / cy.area_A_m2
    E_lift, _ = bulk_modulus(p_hold, E_L, AIR, NPOL, PATM, PMIN)
    V_A = V_HOSE + cy.dead_volume_A_m3 + cy.area_A_m2 * 0.5 * (x0[7] + cy.stroke_m)
    omega_n = math.sqrt(E_lift * cy.area_A_m2**2 / (V_A * cy.mass_kg))
    x_amp = 0.5 * np.ptp(vc[(t > 0.3) & lift]) / omega_n
    assert v_mean == pytest.approx(v_closed, abs=2 * x_amp / t_stop + 1e-3 * v_closed / t_stop)  # + t_eval's 1 ms
    assert np.all(sol.y[1][lift] <= 0.0)  # relief closed while lifting
    # at the stop: all of the pump flow over the relief, p_P on its closed-form steady characteristic
    assert xc[-1] > cy.stroke_m
    p_cr, dp_ov = rv.cracking_pressure_Pa, rv.override_pressure_Pa
    a_r = rv.rated_flow_m3_s / (CD * math.sqrt(2.0 * (p_cr + dp_ov) / RHO))
    g = rv.leak_conductance_m3_s_Pa
    q_bleed_end = orifice(K, A_BLEED, sol.y[4][-1], DP_TR)[0]
    p_ss = brentq(
        lambda p: CD * a_r * (p - p_cr) / dp_ov * math.sqrt(2 * p / RHO) + g * p - (Q_PUMP - q_bleed_end),
        p_cr,
        p_cr + dp_ov,
    )
    assert pP[-1] == pytest.approx(p_ss, abs=1e3)
    assert np.all(pA <= pP + 1e3)  # the work port never above the supply (check, compensator)
    assert pP.max() < p_cr + 2 * dp_ov
    print(
        f"mean lift speed {v_mean:.5f} m/s (closed form {v_closed:.5f}, ringing bound {2 * x_amp / t_stop:.5f}), "
        f"stop at {t_stop:.3f} s, "
        f"p_P peak {pP.max() / BAR:.2f} bar, end {pP[-1] / BAR:.3f} bar (relief characteristic {p_ss / BAR:.3f}), "
        f"p_A end {pA[-1] / BAR:.3f} bar"
    )
