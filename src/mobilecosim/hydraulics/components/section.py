"""Directional control valve section of a load-sensing valve block with its pressure compensator. Theory:
docs/theory/hydraulics_components.md, "Valve section".

Ports P (supply gallery), A, B (work ports), T (tank), LS (the block's load-sensing line); input: spool position
s in [-1, 1] (signed, as the lever: s > 0 feeds A and returns B -> T, s < 0 feeds B and returns A -> T); own
state: the compensator opening xi in [0, 1] (none for compensator_1 = 0). The metering edges open linearly past
the overlap s_0:

    o(s) = clip((|s| - s_0)/(1 - s_0), 0, 1),   a_m = A_PA o (s > 0) or A_PB o (s < 0),   a_r = A_BT o or A_AT o

Feed path P -> W (W = A for s > 0, B for s < 0): metering edge a_m and compensator a_c = A_C xi in series, with
the load-holding check of the section on it (check_ramp of p_P - p_W). Two orifices in series pass the same flow;
under the turbulent law their drops add, Q^2/K^2 (1/a_m^2 + 1/a_c^2), so the path is one orifice of area
a_eq = a_m a_c / sqrt(a_m^2 + a_c^2) on dp = p_P - p_W, and the metering edge takes the share
dp_m = dp a_c^2/(a_m^2 + a_c^2) (no intermediate node, hence no stiff small volume between the two):

    q_f = orifice(K, a_eq check_ramp(dp, dp_chk), dp)

The compensator is a spool held by its spring against the pressure difference it controls, with first-order
dynamics tau xi' = xi_ss - xi:
  - pre-compensated LS (compensator_1 = 1, ahead of the metering edge): it holds the metering drop at its setting
    dp_c, xi_ss = clip(1 - (dp_m - dp_c)/dp_band, 0, 1), so the flow is set by a_m alone (load-independent) while
    the pump supplies enough: q_f = K a_m sqrt(dp_m), dp_m in [dp_c, dp_c + dp_band];
  - post-compensated flow sharing, LUDV (compensator_1 = 2, after the metering edge): it throttles so that the
    pressure after the metering edge, p_m = p_P - dp_m, stays at the highest load pressure of the block p_LS plus
    its small spring dp_c, xi_ss = clip((p_m - p_LS - dp_c)/dp_band, 0, 1): every section meters on the same
    p_P - p_LS, so at pump saturation all flows fall in proportion (flow sharing);
  - none (compensator_1 = 0): q_f = orifice(K, a_m check_ramp(dp, dp_chk), dp).
Return path R -> T (R = B for s > 0, A for s < 0): q_r = orifice(K, a_r, p_R - p_T). LS signal: the fed port
feeds the LS line through a shuttle (check_ramp of p_W - p_LS, opening dp_ls) and the orifice a_ls while the
spool is open, so the LS line carries the highest fed load pressure of the block (its bleed to tank is another
component).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.hydraulics.components.laws import check_ramp, orifice
from mobilecosim.params.schema import P, ParameterSet

COMP_NONE = 0
COMP_PRE = 1
COMP_POST = 2

(
    VS_OVERLAP,
    VS_INV_SPAN,
    VS_A_PA,
    VS_A_PB,
    VS_A_AT,
    VS_A_BT,
    VS_COMP,
    VS_A_C,
    VS_DP_C,
    VS_INV_BAND,
    VS_INV_TAU,
    VS_DP_CHK,
    VS_A_LS,
    VS_DP_LS,
) = range(14)
N_VS = 14
PORTS = ("P", "A", "B", "T", "LS")
INPUTS = ("spool_1",)  # signed spool position in [-1, 1]


class ValveSectionParams(ParameterSet):
    """Parameters of one directional control valve section with its compensator (SI)."""

    kind = "valve_section"
    overlap_1: float = P(
        unit="1", doc="spool overlap s_0 (fraction of full stroke closed around centre)", ge=0.0, lt=0.9
    )
    area_PA_m2: float = P(unit="m^2", doc="P -> A metering area at full stroke", gt=1e-8, lt=1e-2)
    area_PB_m2: float = P(unit="m^2", doc="P -> B metering area at full stroke", gt=1e-8, lt=1e-2)
    area_AT_m2: float = P(unit="m^2", doc="A -> T return area at full stroke", gt=1e-8, lt=1e-2)
    area_BT_m2: float = P(unit="m^2", doc="B -> T return area at full stroke", gt=1e-8, lt=1e-2)
    compensator_1: int = P(
        unit="1", doc="0 none, 1 pre-compensated LS, 2 post-compensated flow sharing (LUDV)", ge=0, le=2
    )
    compensator_area_m2: float = P(unit="m^2", doc="compensator area fully open", gt=1e-8, lt=1e-2)
    compensator_setting_Pa: float = P(
        unit="Pa", doc="pre: metering drop it holds; post: its spring over the LS pressure", ge=0.0, lt=5e6
    )
    compensator_band_Pa: float = P(
        unit="Pa",
        doc="rise of the controlled pressure from fully open to closed (proportional band)",
        gt=1e3,
        lt=5e6,
    )
    compensator_time_constant_s: float = P(
        unit="s", doc="first-order time constant of the compensator", gt=1e-5, lt=1.0
    )
    check_crack_Pa: float = P(
        unit="Pa", doc="load-holding check: fully open above this drop P -> work port", gt=0.0, lt=1e6
    )
    ls_area_m2: float = P(unit="m^2", doc="orifice from the fed work port to the LS line", gt=1e-10, lt=1e-4)
    ls_check_Pa: float = P(unit="Pa", doc="LS shuttle: fully open above this drop work port -> LS", gt=0.0, lt=1e6)

    def state_names(self) -> tuple[str, ...]:
        """Names of the own states: the compensator opening, none without a compensator."""
        return () if self.compensator_1 == COMP_NONE else ("compensator_opening_1",)

    def pack(self) -> np.ndarray:
        """Slice of the circuit's packed parameter vector (layout VS_*)."""
        s = np.zeros(N_VS)
        s[VS_OVERLAP] = self.overlap_1
        s[VS_INV_SPAN] = 1.0 / (1.0 - self.overlap_1)
        s[VS_A_PA] = self.area_PA_m2
        s[VS_A_PB] = self.area_PB_m2
        s[VS_A_AT] = self.area_AT_m2
        s[VS_A_BT] = self.area_BT_m2
        s[VS_COMP] = float(self.compensator_1)
        s[VS_A_C] = self.compensator_area_m2
        s[VS_DP_C] = self.compensator_setting_Pa
        s[VS_INV_BAND] = 1.0 / self.compensator_band_Pa
        s[VS_INV_TAU] = 1.0 / self.compensator_time_constant_s
        s[VS_DP_CHK] = self.check_crack_Pa
        s[VS_A_LS] = self.ls_area_m2
        s[VS_DP_LS] = self.ls_check_Pa
        return s


@njit(inline="always")
def spool_opening(w, o, s):
    """Metering opening o(|s|) [-] of the section and do/ds [-] (signed: d/ds of o(|s|))."""
    z = (abs(s) - w[o + VS_OVERLAP]) * w[o + VS_INV_SPAN]
    if z <= 0.0:
        return 0.0, 0.0
    if z >= 1.0:
        return 1.0, 0.0
    return z, w[o + VS_INV_SPAN] * (1.0 if s > 0.0 else -1.0)


@njit(inline="always")
def series_areas(a_m, a_c):
    """Equivalent area of two orifices in series under the turbulent law and the metering share of the drop:
    (a_eq, d a_eq/d a_m, d a_eq/d a_c, r = a_c^2/(a_m^2 + a_c^2), dr/d a_m, dr/d a_c). r = 1 if a_m = 0."""
    S = a_m * a_m + a_c * a_c
    if a_m <= 0.0 or a_c <= 0.0:
        return 0.0, 0.0, 0.0, (1.0 if a_m <= 0.0 else 0.0), 0.0, 0.0
    rs = math.sqrt(S)
    i3 = 1.0 / (S * rs)
    iS2 = 1.0 / (S * S)
    return (
        a_m * a_c / rs,
        a_c * a_c * a_c * i3,
        a_m * a_m * a_m * i3,
        a_c * a_c / S,
        -2.0 * a_m * a_c * a_c * iS2,
        2.0 * a_c * a_m * a_m * iS2,
    )


@njit(inline="always")
def section_flow(w, o, p_P, p_A, p_B, p_T, p_LS, xi, s, K, dp_tr):
    """Valve section: parameters at w[o:o+N_VS] (layout VS_*), port pressures p_P, p_A, p_B, p_T, p_LS [Pa],
    compensator opening xi [-] (pass 1.0 without a compensator), spool position s [-] in [-1, 1], orifice
    constant K = Cd sqrt(2/rho) and laminar width dp_tr [Pa].

    Returns a tuple of 20, by flow path (W: the fed work port, R: the returning one, from `side`):
      side                       +1: W = A, R = B;  -1: W = B, R = A;  0: spool in its overlap, every flow 0 and
                                 the compensator relaxes toward closed (xi' = -xi/tau)
      q_f, dq_f/dp_P, dq_f/dp_W, dq_f/dxi, dq_f/ds     feed P -> W [m^3/s] (into P: -q_f, into W: +q_f)
      dp_m                       drop across the metering edge [Pa] (the rest, dp - dp_m, across the compensator)
      q_r, dq_r/dp_R, dq_r/dp_T, dq_r/ds               return R -> T (into R: -q_r, into T: +q_r)
      q_ls, dq_ls/dp_W, dq_ls/dp_LS                    LS signal W -> LS (into W: -q_ls, into LS: +q_ls)
      xi', dxi'/dxi, dxi'/dp_P, dxi'/dp_W, dxi'/dp_LS, dxi'/ds    compensator [1/s] (all 0 without one)
    """
    op, dop = spool_opening(w, o, s)
    if op <= 0.0:
        it = w[o + VS_INV_TAU]
        comp = w[o + VS_COMP]
        # spool in its overlap: no flow; a compensator relaxes toward closed, where it sits at zero flow with the
        # supply above the load by more than its setting and band (pre), or with p_m = p_W <= p_LS (post)
        xd = -xi * it if comp != COMP_NONE else 0.0
        xd_xi = -it if comp != COMP_NONE else 0.0
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, xd, xd_xi, 0.0, 0.0, 0.0, 0.0)
    if s > 0.0:
        side = 1.0
        p_W = p_A
        p_R = p_B
        a_feed = w[o + VS_A_PA]
        a_ret = w[o + VS_A_BT]
    else:
        side = -1.0
        p_W = p_B
        p_R = p_A
        a_feed = w[o + VS_A_PB]
        a_ret = w[o + VS_A_AT]
    a_m = a_feed * op
    da_m = a_feed * dop
    dp = p_P - p_W
    chk, dchk = check_ramp(dp, w[o + VS_DP_CHK])
    comp = w[o + VS_COMP]
    # feed path
    if comp == COMP_NONE:
        a_eq, de_m, de_c, r, dr_m, dr_c = a_m, 1.0, 0.0, 1.0, 0.0, 0.0
    else:
        a_eq, de_m, de_c, r, dr_m, dr_c = series_areas(a_m, w[o + VS_A_C] * xi)
    q_f = g_f = qa_f = 0.0
    a_f = a_eq * chk
    if a_f > 0.0:
        q_f, g_f, qa_f = orifice(K, a_f, dp, dp_tr)
    dq_dp = g_f + qa_f * a_eq * dchk
    dq_dxi = qa_f * chk * de_c * w[o + VS_A_C]
    dq_ds = qa_f * chk * de_m * da_m
    dp_m = dp * r
    # return path
    a_r = a_ret * op
    q_r, g_r, qa_r = orifice(K, a_r, p_R - p_T, dp_tr)
    # LS signal through the shuttle
    sh, dsh = check_ramp(p_W - p_LS, w[o + VS_DP_LS])
    q_ls = g_ls = qa_ls = 0.0
    if sh > 0.0:
        q_ls, g_ls, qa_ls = orifice(K, w[o + VS_A_LS] * sh, p_W - p_LS, dp_tr)
        g_ls = g_ls + qa_ls * w[o + VS_A_LS] * dsh
    # compensator
    xd = dxd_xi = dxd_pP = dxd_pW = dxd_pLS = dxd_s = 0.0
    if comp != COMP_NONE:
        it = w[o + VS_INV_TAU]
        ib = w[o + VS_INV_BAND]
        de_xi = dp * dr_c * w[o + VS_A_C]  # d dp_m / d xi
        de_s = dp * dr_m * da_m  # d dp_m / d s
        if comp == COMP_PRE:
            z = 1.0 - (dp_m - w[o + VS_DP_C]) * ib
            e_pP, e_pW, e_pLS, e_xi, e_s = -r * ib, r * ib, 0.0, -de_xi * ib, -de_s * ib
        else:
            z = (p_P - dp_m - p_LS - w[o + VS_DP_C]) * ib
            e_pP, e_pW, e_pLS, e_xi, e_s = (1.0 - r) * ib, r * ib, -ib, -de_xi * ib, -de_s * ib
        if z <= 0.0 or z >= 1.0:
            z = 0.0 if z <= 0.0 else 1.0
            e_pP = e_pW = e_pLS = e_xi = e_s = 0.0
        xd = (z - xi) * it
        dxd_xi = (e_xi - 1.0) * it
        dxd_pP = e_pP * it
        dxd_pW = e_pW * it
        dxd_pLS = e_pLS * it
        dxd_s = e_s * it
    return (
        side,
        q_f,
        dq_dp,
        -dq_dp,
        dq_dxi,
        dq_ds,
        dp_m,
        q_r,
        g_r,
        -g_r,
        qa_r * a_ret * dop,
        q_ls,
        g_ls,
        -g_ls,
        xd,
        dxd_xi,
        dxd_pP,
        dxd_pW,
        dxd_pLS,
        dxd_s,
    )


@njit(inline="always")
def section_port_flows(w, o, p_P, p_A, p_B, p_T, p_LS, xi, s, K, dp_tr):
    """:func:`section_flow` scattered onto the ports, for a generator that treats every component alike.

    Returns a tuple of 42: the flows into the port nodes (q_P, q_A, q_B, q_T, q_LS) [m^3/s]; then, port by port in
    that order, their partials with respect to (p_P, p_A, p_B, p_T, p_LS, xi) (30 values, row-major); then xi' and
    its partials with respect to (p_P, p_A, p_B, p_T, p_LS, xi) (7 values)."""
    (side, qf, f_P, f_W, f_xi, _, _, qr, r_R, r_T, _, qls, l_W, l_LS, xd, x_xi, x_P, x_W, x_LS, _) = section_flow(
        w, o, p_P, p_A, p_B, p_T, p_LS, xi, s, K, dp_tr
    )
    # work-port rows: W is fed (and feeds the LS line), R returns to tank
    wW_P, wW_W, wW_LS, wW_xi = f_P, f_W - l_W, -l_LS, f_xi
    if side > 0.0:  # W = A, R = B
        return (
            -qf, qf - qls, -qr, qr, qls,
            -f_P, -f_W, 0.0, 0.0, 0.0, -f_xi,
            wW_P, wW_W, 0.0, 0.0, wW_LS, wW_xi,
            0.0, 0.0, -r_R, -r_T, 0.0, 0.0,
            0.0, 0.0, r_R, r_T, 0.0, 0.0,
            0.0, l_W, 0.0, 0.0, l_LS, 0.0,
            xd, x_P, x_W, 0.0, 0.0, x_LS, x_xi,
        )  # fmt: skip
    if side < 0.0:  # W = B, R = A
        return (
            -qf, -qr, qf - qls, qr, qls,
            -f_P, 0.0, -f_W, 0.0, 0.0, -f_xi,
            0.0, -r_R, 0.0, -r_T, 0.0, 0.0,
            wW_P, 0.0, wW_W, 0.0, wW_LS, wW_xi,
            0.0, r_R, 0.0, r_T, 0.0, 0.0,
            0.0, 0.0, l_W, 0.0, l_LS, 0.0,
            xd, x_P, 0.0, x_W, 0.0, x_LS, x_xi,
        )  # fmt: skip
    return (
        0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        xd, 0.0, 0.0, 0.0, 0.0, 0.0, x_xi,
    )  # fmt: skip
