"""Direct-acting pressure-relief valve: main relief (pump delivery to tank) or port (secondary) relief (a work
port to tank, with an optional anti-cavitation make-up check). Theory: docs/theory/hydraulics_components.md,
"Pressure-relief valve".

Steady characteristic: closed below the cracking pressure difference p_cr, the opening grows linearly with the
pressure above it and reaches the rated flow Q_r at p_cr + dp_ov (dp_ov: the override),

    s(dp) = (dp - p_cr) / dp_ov,    A = A_r clip(y, 0, y_max),    q = orifice(K, A, dp) + G_leak dp + q_makeup

with dp = p_in - p_out and A_r the area that passes Q_r at dp_r = p_cr + dp_ov (so the rated point is met
exactly by the circuit's orifice law). The opening y [-] (poppet lift over the lift at the rated flow) follows s
with first-order dynamics, tau y' = clip(s, 0, y_max) - y (order 1), or as a poppet, mass-spring-damper
normalised by the lift at the rated point (order 2):

    y'' = omega_n^2 (s(dp) - y) - 2 zeta omega_n y' + F_stop(y, y')

(the spring balance A_p dp = F_0 + k x written per unit lift: omega_n^2 = k/m, F_0 = A_p p_cr, k x_r = A_p dp_ov),
with penalty contacts at the seat (y = 0) and at the full lift y_max. The make-up check (port relief) passes flow
backwards, out -> in, through A_mk check_ramp(p_out - p_in, dp_mk) when the port pressure falls below the outlet's.

Flow functions (inlined; parameters at w[o:o+N_RV], layout RV_*):
    :func:`relief_flow_1` (order 1, state y) and :func:`relief_flow_2` (order 2, states y, v = y').

One copy of the law: the linear opening over cracking (:func:`relief_opening`) and the rated area
(:func:`relief_rated_area_m2`) are used both here and by the static relief valve of the circuit netlist
(:func:`relief_static_flow`, the valve without dynamics: y = s, no upper lift limit, no leakage; netlist type
``relief_valve`` of :mod:`mobilecosim.hydraulics.netlist.components`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.hydraulics.components.laws import check_ramp, clip_edge, orifice, stop_contact
from mobilecosim.params.schema import P, ParameterSet

(
    RV_P_CRACK,
    RV_INV_DP_OV,
    RV_A_RATED,
    RV_Y_MAX,
    RV_INV_TAU,
    RV_W2,
    RV_2ZW,
    RV_K_STOP,
    RV_C_STOP,
    RV_G_LEAK,
    RV_A_MK,
    RV_DP_MK,
    RV_ORDER,
) = range(13)
N_RV = 13
PORTS = ("in", "out")  # q leaves "in" and enters "out"
INPUTS: tuple[str, ...] = ()


def relief_rated_area_m2(orifice_K, dp_laminar_Pa, p_crack_Pa, dp_override_Pa, q_rated_m3_s):
    """Area A_r [m^2] that passes the rated flow q_rated_m3_s [m^3/s] at the pressure difference p_crack_Pa +
    dp_override_Pa [Pa] under the circuit's orifice law (orifice constant K = Cd sqrt(2/rho), laminar width
    dp_laminar_Pa [Pa]): the orifice law Q = K A dp (dp^2 + dp_tr^2)^(-1/4) solved for A at the rated point,
    A_r = Q_r (dp_r^2 + dp_tr^2)^(1/4) / (K dp_r), dp_r = p_crack + dp_override."""
    dp_r = p_crack_Pa + dp_override_Pa
    return q_rated_m3_s * (dp_r * dp_r + dp_laminar_Pa * dp_laminar_Pa) ** 0.25 / (orifice_K * dp_r)


@njit(inline="always")
def relief_opening(dp, p_crack, gain):
    """Opening of the steady characteristic, linear in the pressure over cracking: gain (dp - p_crack). With
    gain = 1/dp_ov [1/Pa] it is s(dp) [-] (1 at the rated point); with gain = A_r/dp_ov [m^2/Pa] the area [m^2].
    Negative below cracking (the caller clips it, or drives the poppet towards its seat with it)."""
    return gain * (dp - p_crack)


@njit(inline="always")
def relief_static_flow(K, area_gain, p_crack, dp, dp_tr):
    """Static relief valve (no dynamics, no lift limit, no leakage): flow q [m^3/s] in -> out at the pressure
    difference dp [Pa] and dq/d dp [m^3/(s Pa)]. Closed (q = dq = 0 exactly) while dp <= p_crack [Pa]; above,
    the orifice of area relief_opening(dp, p_crack, area_gain) (area_gain = A_r / dp_ov [m^2/Pa]), whose
    derivative includes the area's growth with dp."""
    q = 0.0
    dq = 0.0
    if dp > p_crack:
        q, dq, qa = orifice(K, relief_opening(dp, p_crack, area_gain), dp, dp_tr)
        dq = dq + qa * area_gain
    return q, dq


class ReliefValveParams(ParameterSet):
    """Parameters of one pressure-relief valve (SI). ``order_1`` selects the opening dynamics: 1 (first order,
    one state) or 2 (poppet, two states)."""

    kind = "relief_valve"
    cracking_pressure_Pa: float = P(
        unit="Pa", doc="pressure difference in - out at which the valve starts to open", gt=1e5, lt=1e8
    )
    override_pressure_Pa: float = P(
        unit="Pa", doc="pressure rise above cracking at the rated flow (override)", gt=1e4, lt=2e7
    )
    rated_flow_m3_s: float = P(unit="m^3/s", doc="flow at cracking + override pressure", gt=1e-7, lt=0.1)
    lift_max_1: float = P(unit="1", doc="largest opening relative to the opening at the rated flow", ge=1.0, le=20.0)
    order_1: int = P(unit="1", doc="opening dynamics: 1 first order, 2 poppet (mass-spring-damper)", ge=1, le=2)
    time_constant_s: float = P(unit="s", doc="time constant of the first-order opening (order 1)", gt=1e-5, lt=1.0)
    natural_frequency_rad_s: float = P(
        unit="rad/s", doc="poppet natural frequency sqrt(k/m) (order 2)", gt=10.0, lt=1e5
    )
    damping_ratio_1: float = P(unit="1", doc="poppet damping ratio c/(2 sqrt(k m)) (order 2)", gt=0.0, lt=10.0)
    stop_stiffness_ratio_1: float = P(
        unit="1", doc="seat and full-lift contact stiffness over the spring rate (order 2)", gt=1.0, lt=1e6
    )
    stop_damping_ratio_1: float = P(unit="1", doc="damping ratio of the stop contact (order 2)", ge=0.0, lt=10.0)
    leak_conductance_m3_s_Pa: float = P(
        unit="m^3/(s Pa)", doc="laminar leakage in -> out (closed valve)", ge=0.0, lt=1e-9
    )
    makeup_area_m2: float = P(
        unit="m^2", doc="anti-cavitation make-up check area out -> in (0: none; port relief)", ge=0.0, lt=1e-2
    )
    makeup_crack_Pa: float = P(
        unit="Pa", doc="make-up check: fully open above this pressure difference out - in", gt=0.0, lt=1e6
    )

    def state_names(self) -> tuple[str, ...]:
        """Names of the own states: ('opening_1',) for order 1, ('opening_1', 'opening_rate_1_s') for order 2."""
        return ("opening_1",) if self.order_1 == 1 else ("opening_1", "opening_rate_1_s")

    def rated_area_m2(self, orifice_K: float, dp_laminar_Pa: float) -> float:
        """Area A_r [m^2] that passes the rated flow at cracking + override pressure under the circuit's orifice
        law (orifice constant K = Cd sqrt(2/rho), laminar width dp_laminar_Pa)."""
        return relief_rated_area_m2(
            orifice_K, dp_laminar_Pa, self.cracking_pressure_Pa, self.override_pressure_Pa, self.rated_flow_m3_s
        )

    def pack(self, orifice_K: float, dp_laminar_Pa: float) -> np.ndarray:
        """Slice of the circuit's packed parameter vector (layout RV_*), for the circuit's orifice constant
        K = Cd sqrt(2/rho) and laminar width [Pa]."""
        s = np.zeros(N_RV)
        wn = self.natural_frequency_rad_s
        r = self.stop_stiffness_ratio_1
        s[RV_P_CRACK] = self.cracking_pressure_Pa
        s[RV_INV_DP_OV] = 1.0 / self.override_pressure_Pa
        s[RV_A_RATED] = self.rated_area_m2(orifice_K, dp_laminar_Pa)
        s[RV_Y_MAX] = self.lift_max_1
        s[RV_INV_TAU] = 1.0 / self.time_constant_s
        s[RV_W2] = wn * wn
        s[RV_2ZW] = 2.0 * self.damping_ratio_1 * wn
        s[RV_K_STOP] = r * wn * wn
        s[RV_C_STOP] = 2.0 * self.stop_damping_ratio_1 * math.sqrt(r) * wn
        s[RV_G_LEAK] = self.leak_conductance_m3_s_Pa
        s[RV_A_MK] = self.makeup_area_m2
        s[RV_DP_MK] = self.makeup_crack_Pa
        s[RV_ORDER] = float(self.order_1)
        return s


@njit(inline="always")
def relief_q(w, o, p_in, p_out, y, K, dp_tr):
    """Flow q [m^3/s] in -> out of the relief valve at opening y [-] and its partials (dq/dp_in, dq/dp_out, dq/dy):
    main orifice A_r clip(y, 0, y_max), laminar leakage and the make-up check (negative q)."""
    dp = p_in - p_out
    a, da = clip_edge(y, w[o + RV_Y_MAX])
    g_leak = w[o + RV_G_LEAK]
    q = g_leak * dp
    g = g_leak
    qy = 0.0
    if a > 0.0:
        qm, gm, qa = orifice(K, w[o + RV_A_RATED] * a, dp, dp_tr)
        q += qm
        g += gm
        qy = qa * w[o + RV_A_RATED] * da
    a_mk = w[o + RV_A_MK]
    if a_mk > 0.0:
        r, dr = check_ramp(-dp, w[o + RV_DP_MK])  # opens as the outlet rises above the inlet
        if r > 0.0:
            qk, gk, qka = orifice(K, a_mk * r, dp, dp_tr)
            q += qk
            g += gk - qka * a_mk * dr  # d(a_mk r)/d dp = -a_mk dr
    return q, g, -g, qy


@njit(inline="always")
def relief_flow_1(w, o, p_in, p_out, y, K, dp_tr):
    """First-order relief valve (order_1 = 1): parameters at w[o:o+N_RV], inlet and outlet pressures p_in, p_out
    [Pa], opening y [-], orifice constant K = Cd sqrt(2/rho) and laminar width dp_tr [Pa].

    Returns (q, dq/dp_in, dq/dp_out, dq/dy, y', dy'/dy, dy'/dp_in, dy'/dp_out): q [m^3/s] leaves the inlet node
    and enters the outlet node (flows into the ports: -q, +q); y' [1/s]."""
    q, q_pi, q_po, q_y = relief_q(w, o, p_in, p_out, y, K, dp_tr)
    it = w[o + RV_INV_TAU]
    s = relief_opening(p_in - p_out, w[o + RV_P_CRACK], w[o + RV_INV_DP_OV])
    s_c, ds = clip_edge(s, w[o + RV_Y_MAX])
    d_dp = ds * w[o + RV_INV_DP_OV] * it
    return q, q_pi, q_po, q_y, (s_c - y) * it, -it, d_dp, -d_dp


@njit(inline="always")
def relief_flow_2(w, o, p_in, p_out, y, v, K, dp_tr):
    """Poppet relief valve (order_1 = 2): as :func:`relief_flow_1` with the opening rate v = y' [1/s] as a second
    state.

    Returns (q, dq/dp_in, dq/dp_out, dq/dy, v', dv'/dy, dv'/dv, dv'/dp_in, dv'/dp_out); y' = v. v' [1/s^2]."""
    q, q_pi, q_po, q_y = relief_q(w, o, p_in, p_out, y, K, dp_tr)
    w2 = w[o + RV_W2]
    c = w[o + RV_2ZW]
    F, dF_dy, dF_dv = stop_contact(y, v, 0.0, w[o + RV_Y_MAX], w[o + RV_K_STOP], w[o + RV_C_STOP])
    s = relief_opening(p_in - p_out, w[o + RV_P_CRACK], w[o + RV_INV_DP_OV])
    a = w2 * (s - y) - c * v + F
    d_dp = w2 * w[o + RV_INV_DP_OV]
    return q, q_pi, q_po, q_y, a, dF_dy - w2, dF_dv - c, d_dp, -d_dp
