"""Compiled crank-angle kernel of the multi-cylinder Diesel engine (see docs/architecture.md, docs/theory/engine.md).

``engine_advance(state, p, tables, omega_rad_s, fuel_kg_per_cyl_cycle, soi_rad_btdc, dt_s, dtheta_max_rad, acc)``
advances all cylinders and both manifolds by ``dt_s`` at constant speed with inner crank-angle steps of at most
``dtheta_max_rad`` (Heun / explicit trapezoidal rule per inner step) and returns the mean brake torque [N m].

Volumes: 0 = intake manifold, 1 = exhaust manifold, 2.. = cylinders (in firing order, equally spaced).
Each volume has the states m [kg], E = m u_s [J] (sensible internal energy), F [kg] (gas that came from burned
fuel) and T [K] (kept as the Newton start value, a function of the other three).

Crank angles: ``state[S_THETA]`` is the engine angle in [0, 4 pi) and equals the local angle of cylinder 0;
local angle 0 = firing TDC of that cylinder, 2 pi = gas-exchange TDC. Cylinder k lags by k * 4 pi / n_cyl.

Nothing in this module raises: a non-finite or unphysical state sets a bit in ``acc[A_STATUS]`` and the kernel
returns 0.0; the Python wrapper (:class:`mobilecosim.engine.Engine`) turns it into ``SimulationError``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.engine.combustion import (
    burn_duration,
    combustion_efficiency,
    ignition_delay_deg,
    watson_constants,
    watson_fraction_raw,
)
from mobilecosim.engine.friction import chen_flynn_fmep
from mobilecosim.engine.gas import TH_AIR_HIGH, TH_AIR_LOW, TH_D_HIGH, TH_D_LOW, TH_D_R, TH_R_AIR, h_cp, newton_u_coeffs
from mobilecosim.engine.heat_transfer import motored_pressure, woschni_c2_factor, woschni_h_pre_pt, woschni_prefactor
from mobilecosim.engine.kinematics import FOUR_PI, cylinder_volume, cylinder_volume_sc
from mobilecosim.engine.valves import orifice_mass_flow_rho, valve_effective_area, valve_lift
from mobilecosim.jit import FASTMATH

# Every computed index of the hot loop goes through _u (unsigned): numba adds a negative-index wrap-around
# (idx + len if idx < 0: three integer instructions and a live register) to every *signed* array index, about 600
# per inner step here (with Estrin's scheme in the Newton solve -14 % per cylinder-degree; docs/theory/engine.md,
# "Cost"). All indices here are non-negative offsets, so the cast changes no value. The event blocks (IVC, EVO,
# SOI) run once per cycle and keep plain indices.
_u = np.uint64

GX_START_RAD = math.pi  # local angle of the BDC that starts the exhaust stroke [rad]
GX_END_RAD = 3.0 * math.pi  # local angle of the BDC that ends the intake stroke [rad]
OMEGA_MIN_RAD_S = 1.0  # below this the engine is not advanced (no cranking model) [rad/s]
T_MIN_K = 150.0  # state validity window for the status check [K]
T_MAX_K = 3500.0  # upper end of the GRI-Mech polynomial range used [K]
DTHETA_CAP_RAD = math.radians(10.0)  # inner steps are never longer than 10 deg CA (keeps the angle wrapping
# of the hot loop valid; the physics needs about 1 deg anyway)
EVENT_TOL_RAD = 1e-9  # events (IVC, EVO, SOI) this close to a step boundary belong to the step that starts there
# (far above the round-off of the accumulated angle, ~1e-13 rad, far below a step)
STEP_COUNT_RTOL = 1e-9  # omega*dt/dtheta_max within this of an integer is that integer (rounding noise)
X_B_MIN_AT_EVO = 0.99  # burned fraction that must be reached at exhaust opening (else: status, rest dropped);
# ours: the Watson tail beyond it (<1 % of the fuel) may finish during the exhaust stroke

# ---- packed parameters p[...] ------------------------------------------------------------------------------
P_NCYL = 0
P_BORE = 1
P_STROKE = 2
P_CONROD = 3
P_RC = 4
P_VD_CYL = 5
P_P_AMB = 6
P_T_AMB = 7
P_V_IM = 8
P_V_EM = 9
P_A_AF = 10
P_A_EX = 11
P_DP_LAM = 12
P_D_IV = 13
P_D_EV = 14
P_L_IV = 15
P_L_EV = 16
P_IVO = 17  # local angle of intake opening [rad]
P_IV_DUR = 18  # intake opening duration [rad]
P_EVO = 19  # local angle of exhaust opening [rad]
P_EV_DUR = 20
P_IVC = 21  # local angle of intake closing [rad]
P_CD0 = 22
P_CD25 = 23
P_WC1_GX = 24
P_WC1_CP = 25
P_WC2 = 26
P_WSCALE = 27
P_NPOLY = 28
P_TW_HEAD = 29
P_TW_PISTON = 30
P_TW_LINER = 31
P_LHV = 32
P_YO2_AIR = 33  # O2 mass fraction of air [-]
P_NU_O2 = 34  # O2 change per kg fuel burned [kg/kg] (negative)
P_CN = 35
P_WA = 36
P_WB = 37
P_WC = 38
P_K1C = 39
P_K1E = 40
P_K2 = 41
P_K3C = 42
P_K3E = 43
P_K4C = 44
P_K4E = 45
P_WDUR = 46  # Watson duration [rad]
P_CFA = 47
P_CFB = 48
P_CFC = 49
P_CFD = 50
P_AFR_ST = 51
P_PISTON_AF = 52  # piston crown area factor (bowl) [-]
P_UA_EM = 53  # exhaust manifold heat-loss conductance to ambient [W/K]
P_INJ_DELAY = 54  # injection delay: dynamic start of injection = static (pump) timing - omega * delay [s]
P_WDUR_PHI_EXP = 55  # Woschni-Anisits burn-duration exponent on the equivalence ratio [-]
P_WDUR_SPD_EXP = 56  # Woschni-Anisits burn-duration exponent on the engine speed [-]
P_WDUR_REF_OMEGA = 57  # reference speed of the burn duration [rad/s]
P_SMOKE_LOSS = 58  # scale on Blair's CI combustion-efficiency loss 1 - eta_lambda(lambda) [-] (0: complete)
P_TH = 59  # start of the thermo block (mobilecosim.engine.gas, TH_SIZE entries)

# ---- state layout ------------------------------------------------------------------------------------------
S_THETA = 0
S_VOL0 = 1  # volumes start here, NV_VOL entries each
V_M = 0
V_E = 1
V_F = 2
V_T = 3
NV_VOL = 4
# per-cylinder bookkeeping, after all volumes, NC entries each
C_P_REF = 0  # Woschni reference (IVC) pressure [Pa]
C_T_REF = 1  # ... temperature [K]
C_V_REF = 2  # ... volume [m^3]
C_FUEL = 3  # fuel mass latched at SOI [kg]
C_AGE = 4  # crank angle since SOI [rad]
C_TAU = 5  # ignition delay [rad]
C_BETA = 6
C_K1 = 7
C_K3 = 8
C_K4 = 9
C_XB = 10  # normalised burned fraction reached [-]
C_XNORM = 11  # x_b(t'=1) used for normalisation [-]
C_COMB = 12  # 1 while fuel is burning
C_PHASE = 13  # 1 from SOI to EVO (Woschni combustion term active)
C_PMAX_CYC = 14  # running maximum pressure of the current cycle [Pa]
C_PMAX_LAST = 15  # maximum pressure of the last completed cycle [Pa]
C_DUR = 16  # Watson combustion duration of the current cycle, latched at SOI [rad]
C_QB = 17  # heat released per kg of fuel burned in the current cycle, latched at SOI [J/kg]
NC = 18

# ---- accumulators acc[...] (the caller zeroes them) --------------------------------------------------------
A_FUEL_ENERGY = 0  # chemical energy released: eta_c LHV x fuel burned [J] (eta_c = 1 without a smoke-limit loss)
A_IND_WORK = 1  # indicated work, all cylinders, net (p dV) [J]
A_FRIC_WORK = 2  # friction work [J]
A_WALL_HEAT = 3  # heat to the cylinder walls [J]
A_EXH_ENTH = 4  # sensible enthalpy out through the exhaust minus in through the air filter (ref 298.15 K) [J]
A_FUEL_BURNED = 5  # fuel mass burned [kg]
A_AIR_IN = 6  # net mass in through the air filter [kg]
A_EXH_OUT = 7  # net mass out through the exhaust restriction [kg]
A_TIME = 8  # time advanced [s]
A_TEM_DT = 9  # integral of the exhaust manifold temperature [K s]
A_PMAX = 10  # maximum cylinder pressure seen [Pa]
A_STATUS = 11  # bit field: 1 non-finite/unphysical state, 2 fuel clipped to stoichiometric, 4 combustion
# not complete at exhaust valve opening
A_FUEL_INJ = 12  # fuel mass latched at SOI (injected) [kg]
A_NSTEPS = 13  # inner steps taken
A_BRAKE_WORK = 14  # brake work [J]
A_AIR_TRAPPED = 15  # air-equivalent mass (unburned O2 / Y_O2,air) in cylinders at SOI [kg]
A_MAN_HEAT = 16  # heat lost by the exhaust manifold to ambient [J]
A_PUMP_WORK = 17  # p dV work of the gas-exchange strokes (local 180..540 deg, BDC-TDC-BDC), all cylinders [J]
# (negative: pumping loss; part of A_IND_WORK, which is the net work over the whole cycle)
N_ACC = 18

STATUS_BAD_STATE = 1
STATUS_FUEL_CLIPPED = 2
STATUS_INCOMPLETE = 4  # less than X_B_MIN_AT_EVO of the fuel burned at exhaust valve opening; the rest is dropped

# ---- optional per-inner-step trace columns (cylinder 0 and manifolds) -----------------------------------------
TR_ANGLE = 0  # local angle of cylinder 0 at the step end [rad]
TR_P = 1  # cylinder 0 pressure at step end (predictor/corrector mean state) [Pa]
TR_V = 2  # cylinder 0 volume at step end [m^3]
TR_T = 3  # cylinder 0 temperature [K]
TR_HRR = 4  # cylinder 0 heat release in the step [J]
TR_QW = 5  # cylinder 0 wall heat in the step [J]
TR_MDOT_IV = 6  # intake valve mass flow into cylinder 0 [kg/s]
TR_MDOT_EV = 7  # exhaust valve mass flow out of cylinder 0 [kg/s]
TR_P_IM = 8
TR_P_EM = 9
TR_T_EM = 10
TR_TORQUE_IND = 11  # instantaneous indicated torque, all cylinders [N m]
TR_P0 = 12  # cylinder 0 pressure of the state at the step start (node value, not the Heun mean) [Pa]
N_TR = 13


def state_size(n_cyl: int) -> int:
    """Length of the engine state array for ``n_cyl`` cylinders."""
    return S_VOL0 + (2 + n_cyl) * NV_VOL + n_cyl * NC


def vol_base(v: int) -> int:
    """Index of the first entry of volume ``v`` (0 IM, 1 EM, 2+k cylinder k) in the state."""
    return S_VOL0 + v * NV_VOL


def cyl_base(n_cyl: int, k: int) -> int:
    """Index of the first bookkeeping entry (``C_*``) of cylinder ``k`` in the state."""
    return S_VOL0 + (2 + n_cyl) * NV_VOL + k * NC


@njit(cache=True, error_model="numpy")
def _wrap(a):
    """Angle a [rad] mapped into [0, 4 pi)."""
    return a - FOUR_PI * math.floor(a / FOUR_PI)


@njit(cache=True, inline="always", error_model="numpy")
def _wrap_near(a):
    """Like _wrap for -4 pi <= a < 8 pi (two compares instead of a floor and a division, for the hot loop)."""
    if a < 0.0:
        a += FOUR_PI
    if a >= FOUR_PI:
        a -= FOUR_PI
    return a


@njit(cache=True, inline="always", error_model="numpy")
def _ahead(target, psi):
    """Crank angle from ``psi`` forward to the event angle ``target`` [rad], in (-EVENT_TOL_RAD, 4 pi - EVENT_TOL_RAD]:
    an event a round-off behind ``psi`` counts as now. With the test ``d < dth - EVENT_TOL_RAD`` an event that lies
    on a step boundary fires in the step that starts there, never one step early or a cycle late by round-off."""
    d = _wrap_near(target - psi)
    if d > FOUR_PI - EVENT_TOL_RAD:
        d -= FOUR_PI
    return d


@njit(cache=True, inline="always", error_model="numpy")
def _lift(d, duration, max_lift):
    """Valve lift [m] at ``d`` [rad] after opening, closed within EVENT_TOL_RAD of either end (as in the hot loop)."""
    if d <= EVENT_TOL_RAD or d >= duration - EVENT_TOL_RAD:
        return 0.0
    return valve_lift(d, duration, max_lift)


@njit(cache=True, inline="always", error_model="numpy")
def _exchange_rho(cda, pa, rhoa, ga, ya, ha, pb, rhob, gb, yb, hb, dplam):
    """Flow a -> b through an orifice (signed) between states given by pressure [Pa], density [kg/m^3], gamma,
    burned fraction and enthalpy: returns (mdot, enthalpy flow, burned-fraction flow)."""
    if pa >= pb:
        md = orifice_mass_flow_rho(cda, pa, rhoa, ga, pb, dplam)
        return md, md * ha, md * ya
    md = orifice_mass_flow_rho(cda, pb, rhob, gb, pa, dplam)
    return -md, -md * hb, -md * yb


@njit(cache=True, inline="always", error_model="numpy")
def _exchange(cda, pa, Ta, Ra, ga, ya, ha, pb, Tb, Rb, gb, yb, hb, dplam):
    """:func:`_exchange_rho` with each side given by (p, T, R, gamma, y, h), the density taken as p / (R T)."""
    return _exchange_rho(cda, pa, pa / (Ra * Ta), ga, ya, ha, pb, pb / (Rb * Tb), gb, yb, hb, dplam)


@njit(cache=True, error_model="numpy", fastmath=FASTMATH)
def _advance(state, p, tables, omega, fuel, soi, dt, dth_max, acc, trace):
    """Engine advance with an optional per-step trace (rows written at acc[A_NSTEPS] while they fit)."""
    ncyl = int(p[P_NCYL])
    nv = 2 + ncyl
    if not (omega >= OMEGA_MIN_RAD_S) or not (dt > 0.0) or not (dth_max > 0.0):
        return 0.0
    if dth_max > DTHETA_CAP_RAD:
        dth_max = DTHETA_CAP_RAD
    total = omega * dt
    nstep = int(math.ceil(total / dth_max - STEP_COUNT_RTOL))
    if nstep < 1:
        nstep = 1
    dth = total / nstep
    h = dth / omega
    cb0 = S_VOL0 + nv * NV_VOL
    # one flat scratch array per call, addressed by offsets o_*: array views and array arguments cost atomic
    # reference-count operations in numba, which dominated the step time before
    nsmall = 5 + 14
    w = np.zeros(26 * nv + 23 * ncyl + nsmall)
    o = 0
    o_m = o
    o += nv
    o_E = o
    o += nv
    o_F = o
    o += nv
    o_T = o
    o += nv
    o_Uc = o
    o += nv
    o_Cv = o
    o += nv
    o_mS = o
    o += nv
    o_s_h = o
    o += nv
    o_s_R = o
    o += nv
    o_s_g = o
    o += nv
    o_s_y = o
    o += nv
    o_ES = o
    o += nv
    o_FS = o
    o += nv
    o_dm1 = o
    o += nv
    o_dE1 = o
    o += nv
    o_dF1 = o
    o += nv
    o_dm2 = o
    o += nv
    o_dE2 = o
    o += nv
    o_dF2 = o
    o += nv
    o_p1 = o
    o += nv
    o_p2 = o
    o += nv
    o_V0 = o
    o += nv
    o_V1 = o
    o += nv
    o_iV0 = o  # 1 / V at the step start and end (one division per cylinder and step instead of two)
    o += nv
    o_iV1 = o
    o += nv
    o_rho = o  # density of each volume at the current stage [kg/m^3]
    o += nv
    o_pmV = o  # per cylinder: volume at which the cached motored pressure was taken (0: none) [m^3]
    o += ncyl
    o_pm = o  # ... that motored pressure [Pa]
    o += ncyl
    o_pmK = o  # ... and the factor C2 V_d T_r / (p_r V_r) of the Woschni combustion term
    o += ncyl
    o_q1 = o
    o += ncyl
    o_q2 = o
    o += ncyl
    o_ai0 = o
    o += ncyl
    o_ae0 = o
    o += ncyl
    o_ai1 = o
    o += ncyl
    o_ae1 = o
    o += ncyl
    o_dmb = o
    o += ncyl
    o_xb_new = o
    o += ncyl
    o_sin = o  # sin and cos of each cylinder's local angle at the step start (advanced by rotation)
    o += ncyl
    o_cos = o
    o += ncyl
    o_lv = o  # per cylinder and valve (intake 0, exhaust 1): sin, cos of the lift phase, valid flag
    o += 6 * ncyl
    o_phase = o
    o += ncyl
    o_pref = o
    o += ncyl
    o_tref = o
    o += ncyl
    o_vref = o
    o += ncyl
    o_b1 = o
    o += 5
    o_b2 = o
    o += 5
    o_mv1 = o
    o += 2
    o_mv2 = o
    o += 2
    # unpack volumes
    for v in range(nv):
        b = S_VOL0 + v * NV_VOL
        w[_u(o_m + v)] = state[_u(b + V_M)]
        w[_u(o_E + v)] = state[_u(b + V_E)]
        w[_u(o_F + v)] = state[_u(b + V_F)]
        w[_u(o_T + v)] = state[_u(b + V_T)]
    # Newton start values: u and cv at the stored temperatures
    for v in range(nv):
        yv = w[_u(o_F + v)] / w[_u(o_m + v)] if w[_u(o_m + v)] > 0.0 else 0.0
        hv, cpv = h_cp(p, P_TH, yv, w[_u(o_T + v)])
        Rv = p[P_TH + TH_R_AIR] + yv * p[P_TH + TH_D_R]
        w[_u(o_Uc + v)] = hv - Rv * w[_u(o_T + v)]
        w[_u(o_Cv + v)] = 1.0 / (cpv - Rv)  # cached 1/cv
    wpre = woschni_prefactor(p[P_BORE])
    th_off = P_TH
    dplam = p[P_DP_LAM]
    a_pist = 0.25 * math.pi * p[P_BORE] * p[P_BORE]
    lin_per_V = 4.0 / p[P_BORE]  # liner area per cylinder volume (4 V / B) [1/m]
    ta = th_off + TH_AIR_LOW
    td = th_off + TH_D_LOW
    tb = th_off + TH_AIR_HIGH
    te = th_off + TH_D_HIGH
    la0, la1, la2, la3, la4, la5 = p[ta], p[ta + 1], p[ta + 2], p[ta + 3], p[ta + 4], p[ta + 5]
    ld0, ld1, ld2, ld3, ld4, ld5 = p[td], p[td + 1], p[td + 2], p[td + 3], p[td + 4], p[td + 5]
    ha0, ha1, ha2, ha3, ha4, ha5 = p[tb], p[tb + 1], p[tb + 2], p[tb + 3], p[tb + 4], p[tb + 5]
    hd0, hd1, hd2, hd3, hd4, hd5 = p[te], p[te + 1], p[te + 2], p[te + 3], p[te + 4], p[te + 5]
    r_air = p[th_off + TH_R_AIR]
    d_r = p[th_off + TH_D_R]
    # scratch
    bore = p[P_BORE]
    stroke = p[P_STROKE]
    rod = p[P_CONROD]
    rc = p[P_RC]
    w[_u(o_V0 + 0)] = p[P_V_IM]
    w[_u(o_V0 + 1)] = p[P_V_EM]
    w[_u(o_V1 + 0)] = p[P_V_IM]
    w[_u(o_V1 + 1)] = p[P_V_EM]
    for i in range(2):
        w[_u(o_iV0 + i)] = 1.0 / w[_u(o_V0 + i)]
        w[_u(o_iV1 + i)] = w[_u(o_iV0 + i)]
    sp = stroke * omega / math.pi
    speed_rpm = omega * 30.0 / math.pi  # r/min (the Watson K1 correlation uses r/min)
    # ambient gas (air, y = 0)
    o_amb = o
    o += 5
    w[_u(o_amb + 0)] = p[P_P_AMB]
    w[_u(o_amb + 1)] = p[P_T_AMB]
    h_a, cp_a = h_cp(p, P_TH, 0.0, p[P_T_AMB])
    R_a = p[P_TH + TH_R_AIR]
    w[_u(o_amb + 2)] = p[P_P_AMB] / (R_a * p[P_T_AMB])  # density
    w[_u(o_amb + 3)] = cp_a / (cp_a - R_a)
    w[_u(o_amb + 4)] = h_a
    # friction from the peak pressure of the last completed cycles
    pm = 0.0
    for k in range(ncyl):
        pm += state[_u(cb0 + k * NC + C_PMAX_LAST)]
    pm /= ncyl
    fmep = chen_flynn_fmep(pm, sp, p[P_CFA], p[P_CFB], p[P_CFC], p[P_CFD])
    t_fric = fmep * p[P_VD_CYL] * ncyl / FOUR_PI
    w_ind_total = 0.0
    # the input SOI is the static (pump port-closing) timing; fuel enters the cylinder an injection delay later
    soi_loc = _wrap(-(soi - omega * p[P_INJ_DELAY]))
    spacing = FOUR_PI / ncyl
    tau_unit = 1000.0 / (6.0 * speed_rpm)  # ms per deg CA: 1 r/min = 6 deg/s, 1000 ms/s
    th_r = p[P_TH + TH_R_AIR]
    th_dr = p[P_TH + TH_D_R]
    cos_dth = math.cos(dth)
    sin_dth = math.sin(dth)
    cos_iv = math.cos(math.pi * dth / p[P_IV_DUR])  # lift-phase rotation per step, intake and exhaust
    sin_iv = math.sin(math.pi * dth / p[P_IV_DUR])
    cos_ev = math.cos(math.pi * dth / p[P_EV_DUR])
    sin_ev = math.sin(math.pi * dth / p[P_EV_DUR])
    # initial geometry
    theta = _wrap(state[_u(S_THETA)])
    for k in range(ncyl):
        psi = _wrap(theta - k * spacing)
        w[_u(o_sin + k)] = math.sin(psi)
        w[_u(o_cos + k)] = math.cos(psi)
        w[_u(o_V0 + 2 + k)] = cylinder_volume_sc(w[_u(o_sin + k)], w[_u(o_cos + k)], bore, stroke, rod, rc)
        w[_u(o_iV0 + 2 + k)] = 1.0 / w[_u(o_V0 + 2 + k)]
        w[_u(o_ai0 + k)] = valve_effective_area(
            _lift(_wrap(psi - p[P_IVO]), p[P_IV_DUR], p[P_L_IV]), p[P_D_IV], p[P_CD0], p[P_CD25]
        )
        w[_u(o_ae0 + k)] = valve_effective_area(
            _lift(_wrap(psi - p[P_EVO]), p[P_EV_DUR], p[P_L_EV]), p[P_D_EV], p[P_CD0], p[P_CD25]
        )
    for step in range(nstep):
        # ---- events at the step start and combustion increments over the step
        for k in range(ncyl):
            cb = cb0 + k * NC
            c = 2 + k
            psi = _wrap_near(theta - k * spacing)
            # intake valve closing: Woschni reference state (polytropic shift to the exact angle)
            d = _ahead(p[P_IVC], psi)
            if d < dth - EVENT_TOL_RAD:
                v_ivc = cylinder_volume(p[P_IVC], bore, stroke, rod, rc)
                pc = w[o_m + c] * (th_r + th_dr * w[o_F + c] / w[o_m + c]) * w[o_T + c] / w[o_V0 + c]
                ratio = w[o_V0 + c] / v_ivc
                state[cb + C_P_REF] = pc * ratio ** p[P_NPOLY]
                state[cb + C_T_REF] = w[o_T + c] * ratio ** (p[P_NPOLY] - 1.0)
                state[cb + C_V_REF] = v_ivc
                w[o_pmV + k] = 0.0  # the cached motored pressure belongs to the old reference
            # exhaust valve opening: close the cycle's bookkeeping
            d = _ahead(p[P_EVO], psi)
            if d < dth - EVENT_TOL_RAD:
                if state[cb + C_COMB] > 0.5 and state[cb + C_XB] < X_B_MIN_AT_EVO:
                    state[cb + C_COMB] = 0.0
                    acc[A_STATUS] = float(int(acc[A_STATUS]) | STATUS_INCOMPLETE)
                state[cb + C_PMAX_LAST] = state[cb + C_PMAX_CYC]
                state[cb + C_PMAX_CYC] = 0.0
                state[cb + C_PHASE] = 0.0
            # start of injection: latch fuel, ignition delay at the (polytropically shifted) SOI state
            d = _ahead(soi_loc, psi)
            if d < dth - EVENT_TOL_RAD and fuel > 0.0 and state[cb + C_COMB] < 0.5:
                v_soi = cylinder_volume(soi_loc, bore, stroke, rod, rc)
                Rc = th_r + th_dr * w[o_F + c] / w[o_m + c]
                pc = w[o_m + c] * Rc * w[o_T + c] / w[o_V0 + c]
                ratio = w[o_V0 + c] / v_soi
                p_s = pc * ratio ** p[P_NPOLY]
                T_s = w[o_T + c] * ratio ** (p[P_NPOLY] - 1.0)
                tau_deg = ignition_delay_deg(p_s, T_s, sp, p[P_CN])
                tau_ms = tau_deg * tau_unit
                y = w[o_F + c] / w[o_m + c]
                o2 = w[o_m + c] * ((1.0 - y) * p[P_YO2_AIR] + y * p[P_NU_O2])
                burnable = o2 / (-p[P_NU_O2])
                fk = fuel
                if fk > burnable:
                    fk = burnable
                    acc[A_STATUS] = float(int(acc[A_STATUS]) | STATUS_FUEL_CLIPPED)
                if fk > 0.0:
                    phi = fk / burnable
                    beta, k1, k3, k4 = watson_constants(
                        tau_ms,
                        phi,
                        speed_rpm,
                        p[P_WA],
                        p[P_WB],
                        p[P_WC],
                        p[P_K1C],
                        p[P_K1E],
                        p[P_K3C],
                        p[P_K3E],
                        p[P_K4C],
                        p[P_K4E],
                    )
                    state[cb + C_FUEL] = fk
                    state[cb + C_AGE] = -d
                    state[cb + C_TAU] = tau_deg * math.pi / 180.0
                    state[cb + C_BETA] = beta
                    state[cb + C_K1] = k1
                    state[cb + C_K3] = k3
                    state[cb + C_K4] = k4
                    state[cb + C_XB] = 0.0
                    state[cb + C_XNORM] = watson_fraction_raw(1.0, beta, k1, p[P_K2], k3, k4)
                    state[cb + C_DUR] = burn_duration(
                        p[P_WDUR], phi, omega / p[P_WDUR_REF_OMEGA], p[P_WDUR_PHI_EXP], p[P_WDUR_SPD_EXP]
                    )
                    state[cb + C_QB] = p[P_LHV] * combustion_efficiency(phi, p[P_SMOKE_LOSS])
                    state[cb + C_COMB] = 1.0
                    state[cb + C_PHASE] = 1.0
                    acc[A_FUEL_INJ] += fk
                    acc[A_AIR_TRAPPED] += o2 / p[P_YO2_AIR]
            w[_u(o_dmb + k)] = 0.0
            w[_u(o_xb_new + k)] = 0.0
            if state[_u(cb + C_COMB)] > 0.5:
                age1 = state[_u(cb + C_AGE)] + dth
                tp1 = (age1 - state[_u(cb + C_TAU)]) / state[_u(cb + C_DUR)]
                xb1 = (
                    watson_fraction_raw(
                        tp1,
                        state[_u(cb + C_BETA)],
                        state[_u(cb + C_K1)],
                        p[P_K2],
                        state[_u(cb + C_K3)],
                        state[_u(cb + C_K4)],
                    )
                    / state[_u(cb + C_XNORM)]
                )
                if tp1 >= 1.0:
                    xb1 = 1.0
                w[_u(o_dmb + k)] = state[_u(cb + C_FUEL)] * (xb1 - state[_u(cb + C_XB)])
                w[_u(o_xb_new + k)] = xb1
            w[_u(o_phase + k)] = state[_u(cb + C_PHASE)]
            w[_u(o_pref + k)] = state[_u(cb + C_P_REF)]
            w[_u(o_tref + k)] = state[_u(cb + C_T_REF)]
            w[_u(o_vref + k)] = state[_u(cb + C_V_REF)]
            # geometry at the step end
            psi1 = psi + dth
            # rotate (sin, cos) by dtheta: exact identity, round-off only (re-initialised every call)
            s0 = w[_u(o_sin + k)]
            c0 = w[_u(o_cos + k)]
            s1 = s0 * cos_dth + c0 * sin_dth
            c1 = c0 * cos_dth - s0 * sin_dth
            w[_u(o_sin + k)] = s1
            w[_u(o_cos + k)] = c1
            w[_u(o_V1 + c)] = cylinder_volume_sc(s1, c1, bore, stroke, rod, rc)
            w[_u(o_iV1 + c)] = 1.0 / w[_u(o_V1 + c)]
            # valve lifts L sin^2(pi d / duration): the phase is advanced by rotation while the valve stays open
            for iv in range(2):
                lb = o_lv + 6 * k + 3 * iv
                if iv == 0:
                    t_open, dur, lmax, dia = p[P_IVO], p[P_IV_DUR], p[P_L_IV], p[P_D_IV]
                    cr, sr = cos_iv, sin_iv
                else:
                    t_open, dur, lmax, dia = p[P_EVO], p[P_EV_DUR], p[P_L_EV], p[P_D_EV]
                    cr, sr = cos_ev, sin_ev
                d1 = _wrap_near(psi1 - t_open)
                lift = 0.0
                if d1 > EVENT_TOL_RAD and d1 < dur - EVENT_TOL_RAD:  # a valve event on a step boundary: closed there
                    if w[_u(lb + 2)] > 0.5:
                        sp0 = w[_u(lb)]
                        cp0 = w[_u(lb + 1)]
                        w[_u(lb)] = sp0 * cr + cp0 * sr
                        w[_u(lb + 1)] = cp0 * cr - sp0 * sr
                    else:
                        w[_u(lb)] = math.sin(math.pi * d1 / dur)
                        w[_u(lb + 1)] = math.cos(math.pi * d1 / dur)
                        w[_u(lb + 2)] = 1.0
                    lift = lmax * w[_u(lb)] * w[_u(lb)]
                else:
                    w[_u(lb + 2)] = 0.0
                area = valve_effective_area(lift, dia, p[P_CD0], p[P_CD25])
                if iv == 0:
                    w[_u(o_ai1 + k)] = area
                else:
                    w[_u(o_ae1 + k)] = area
        # ---- the two Heun stages: right-hand sides (flows, wall heat) at the step start (stage 0) and at the
        # predictor (stage 1), written in place (no function call: numba reference-counts array arguments with
        # atomic operations, which were a large share of the step time)
        for stage in range(2):
            if stage == 0:
                om, oE, oF, oV, oiV, oaiv, oaev = o_m, o_E, o_F, o_V0, o_iV0, o_ai0, o_ae0
                odm, odE, odF, oqw, opres, obnd, omdv = o_dm1, o_dE1, o_dF1, o_q1, o_p1, o_b1, o_mv1
            else:
                om, oE, oF, oV, oiV, oaiv, oaev = o_mS, o_ES, o_FS, o_V1, o_iV1, o_ai1, o_ae1
                odm, odE, odF, oqw, opres, obnd, omdv = o_dm2, o_dE2, o_dF2, o_q2, o_p2, o_b2, o_mv2
            oT, ophase, opref, otref, ovref, oamb, orho = o_T, o_phase, o_pref, o_tref, o_vref, o_amb, o_rho
            ohh, oRR, ogg, oyy, oUc, oCv = o_s_h, o_s_R, o_s_g, o_s_y, o_Uc, o_Cv

            # volume properties
            for v in range(nv):
                w[_u(odm + v)] = 0.0
                w[_u(odE + v)] = 0.0
                w[_u(odF + v)] = 0.0
            for v in range(nv):
                mv = w[_u(om + v)]
                if not (mv > 0.0):
                    acc[A_STATUS] = float(int(acc[A_STATUS]) | STATUS_BAD_STATE)
                    return 0.0
                inv_m = 1.0 / mv
                y = w[_u(oF + v)] * inv_m
                if y < 0.0:
                    y = 0.0
                u = w[_u(oE + v)] * inv_m
                # start Newton from a first-order extrapolation with the cached u and 1/cv of the last solve
                Tg = w[_u(oT + v)] + (u - w[_u(oUc + v)]) * w[_u(oCv + v)]
                if not (Tg > T_MIN_K and Tg < T_MAX_K):
                    Tg = w[_u(oT + v)]
                Tv, cv, inv_cv, R = newton_u_coeffs(
                    la0,
                    la1,
                    la2,
                    la3,
                    la4,
                    la5,
                    ld0,
                    ld1,
                    ld2,
                    ld3,
                    ld4,
                    ld5,
                    ha0,
                    ha1,
                    ha2,
                    ha3,
                    ha4,
                    ha5,
                    hd0,
                    hd1,
                    hd2,
                    hd3,
                    hd4,
                    hd5,
                    r_air,
                    d_r,
                    y,
                    u,
                    Tg,
                )
                if not (Tv > T_MIN_K and Tv < T_MAX_K):
                    acc[A_STATUS] = float(int(acc[A_STATUS]) | STATUS_BAD_STATE)
                    return 0.0
                w[_u(oT + v)] = Tv
                w[_u(oUc + v)] = u
                w[_u(oCv + v)] = inv_cv
                rho = mv * w[_u(oiV + v)]
                w[_u(orho + v)] = rho
                w[_u(opres + v)] = rho * R * Tv
                w[_u(ohh + v)] = u + R * Tv
                w[_u(oRR + v)] = R
                w[_u(ogg + v)] = 1.0 + R * inv_cv
                w[_u(oyy + v)] = y
            p_amb = w[_u(oamb)]
            T_amb = w[_u(oamb + 1)]
            rho_amb = w[_u(oamb + 2)]
            g_amb = w[_u(oamb + 3)]
            h_amb = w[_u(oamb + 4)]
            # air filter: ambient -> intake manifold
            md, hd, fd = _exchange_rho(
                p[P_A_AF],
                p_amb,
                rho_amb,
                g_amb,
                0.0,
                h_amb,
                w[_u(opres + 0)],
                w[_u(orho + 0)],
                w[_u(ogg + 0)],
                w[_u(oyy + 0)],
                w[_u(ohh + 0)],
                dplam,
            )
            w[_u(odm + 0)] += md
            w[_u(odE + 0)] += hd
            w[_u(odF + 0)] += fd
            w[_u(obnd + 0)] = md
            w[_u(obnd + 1)] = hd
            # exhaust restriction: exhaust manifold -> ambient
            md, hd, fd = _exchange_rho(
                p[P_A_EX],
                w[_u(opres + 1)],
                w[_u(orho + 1)],
                w[_u(ogg + 1)],
                w[_u(oyy + 1)],
                w[_u(ohh + 1)],
                p_amb,
                rho_amb,
                g_amb,
                0.0,
                h_amb,
                dplam,
            )
            w[_u(odm + 1)] -= md
            w[_u(odE + 1)] -= hd
            w[_u(odF + 1)] -= fd
            w[_u(obnd + 2)] = md
            w[_u(obnd + 3)] = hd
            q_em = p[P_UA_EM] * (w[_u(oT + 1)] - T_amb)
            w[_u(odE + 1)] -= q_em
            w[_u(obnd + 4)] = q_em
            for k in range(ncyl):
                c = 2 + k
                if w[_u(oaiv + k)] > 0.0:
                    md, hd, fd = _exchange_rho(
                        w[_u(oaiv + k)],
                        w[_u(opres + 0)],
                        w[_u(orho + 0)],
                        w[_u(ogg + 0)],
                        w[_u(oyy + 0)],
                        w[_u(ohh + 0)],
                        w[_u(opres + c)],
                        w[_u(orho + c)],
                        w[_u(ogg + c)],
                        w[_u(oyy + c)],
                        w[_u(ohh + c)],
                        dplam,
                    )
                    w[_u(odm + 0)] -= md
                    w[_u(odE + 0)] -= hd
                    w[_u(odF + 0)] -= fd
                    w[_u(odm + c)] += md
                    w[_u(odE + c)] += hd
                    w[_u(odF + c)] += fd
                    if k == 0:
                        w[_u(omdv + 0)] = md
                elif k == 0:
                    w[_u(omdv + 0)] = 0.0
                if w[_u(oaev + k)] > 0.0:
                    md, hd, fd = _exchange_rho(
                        w[_u(oaev + k)],
                        w[_u(opres + c)],
                        w[_u(orho + c)],
                        w[_u(ogg + c)],
                        w[_u(oyy + c)],
                        w[_u(ohh + c)],
                        w[_u(opres + 1)],
                        w[_u(orho + 1)],
                        w[_u(ogg + 1)],
                        w[_u(oyy + 1)],
                        w[_u(ohh + 1)],
                        dplam,
                    )
                    w[_u(odm + c)] -= md
                    w[_u(odE + c)] -= hd
                    w[_u(odF + c)] -= fd
                    w[_u(odm + 1)] += md
                    w[_u(odE + 1)] += hd
                    w[_u(odF + 1)] += fd
                    if k == 0:
                        w[_u(omdv + 1)] = md
                elif k == 0:
                    w[_u(omdv + 1)] = 0.0
                # Woschni wall heat; the phase (gas exchange or closed) is one per step, the same in both Heun
                # stages: gas exchange when a valve is open at either end of the step. A phase taken per stage
                # would integrate the jump of C1 at valve opening/closing with the trapezoid rule, an O(h) error.
                pc = w[_u(opres + c)]
                wv = p[P_WC1_CP] * sp
                if w[_u(o_ai0 + k)] > 0.0 or w[_u(o_ae0 + k)] > 0.0 or w[_u(o_ai1 + k)] > 0.0 or w[_u(o_ae1 + k)] > 0.0:
                    wv = p[P_WC1_GX] * sp
                elif w[_u(ophase + k)] > 0.5 and p[P_WC2] != 0.0:
                    # combustion term; the motored pressure at this volume and the term's factor are kept while
                    # the volume and the IVC reference stay (stage 1 of a step and stage 0 of the next share V)
                    Vc = w[_u(oV + c)]
                    if w[_u(o_pmV + k)] != Vc:
                        w[_u(o_pmV + k)] = Vc
                        w[_u(o_pm + k)] = motored_pressure(w[_u(opref + k)], w[_u(ovref + k)], Vc, p[P_NPOLY])
                        w[_u(o_pmK + k)] = woschni_c2_factor(
                            p[P_WC2], p[P_VD_CYL], w[_u(opref + k)], w[_u(otref + k)], w[_u(ovref + k)]
                        )
                    wv += w[_u(o_pmK + k)] * (pc - w[_u(o_pm + k)])
                # p / T = R rho
                Tc = w[_u(oT + c)]
                hc = p[P_WSCALE] * woschni_h_pre_pt(wpre, w[_u(oRR + c)] * w[_u(orho + c)], Tc, wv)
                a_lin = w[_u(oV + c)] * lin_per_V
                q = hc * (
                    a_pist * (Tc - p[P_TW_HEAD])
                    + a_pist * p[P_PISTON_AF] * (Tc - p[P_TW_PISTON])
                    + a_lin * (Tc - p[P_TW_LINER])
                )
                w[_u(oqw + k)] = q
                w[_u(odE + c)] -= q
            if stage == 0:
                # Euler predictor
                for v in range(nv):
                    w[_u(o_mS + v)] = w[_u(o_m + v)] + h * w[_u(o_dm1 + v)]
                    w[_u(o_ES + v)] = w[_u(o_E + v)] + h * w[_u(o_dE1 + v)]
                    w[_u(o_FS + v)] = w[_u(o_F + v)] + h * w[_u(o_dF1 + v)]
                for k in range(ncyl):
                    c = 2 + k
                    w[_u(o_mS + c)] += w[_u(o_dmb + k)]
                    w[_u(o_FS + c)] += w[_u(o_dmb + k)]
                    w[_u(o_ES + c)] += state[_u(cb0 + k * NC + C_QB)] * w[_u(o_dmb + k)] - w[_u(o_p1 + c)] * (
                        w[_u(o_V1 + c)] - w[_u(o_V0 + c)]
                    )
        hh = 0.5 * h
        for v in range(nv):
            w[_u(o_m + v)] += hh * (w[_u(o_dm1 + v)] + w[_u(o_dm2 + v)])
            w[_u(o_E + v)] += hh * (w[_u(o_dE1 + v)] + w[_u(o_dE2 + v)])
            w[_u(o_F + v)] += hh * (w[_u(o_dF1 + v)] + w[_u(o_dF2 + v)])
        w_step = 0.0
        q_step = 0.0
        fb_step = 0.0
        qf_step = 0.0
        pump_step = 0.0
        for k in range(ncyl):
            c = 2 + k
            cb = cb0 + k * NC
            wk = 0.5 * (w[_u(o_p1 + c)] + w[_u(o_p2 + c)]) * (w[_u(o_V1 + c)] - w[_u(o_V0 + c)])
            w[_u(o_m + c)] += w[_u(o_dmb + k)]
            w[_u(o_F + c)] += w[_u(o_dmb + k)]
            q_rel = state[_u(cb + C_QB)] * w[_u(o_dmb + k)]
            w[_u(o_E + c)] += q_rel - wk
            w_step += wk
            # gas-exchange strokes (BDC-TDC-BDC) by the step-start angle; dV -> 0 at BDC, so the step that
            # straddles BDC contributes almost nothing either way
            psi_k = _wrap_near(theta - k * spacing)
            if psi_k >= GX_START_RAD and psi_k < GX_END_RAD:
                pump_step += wk
            q_step += hh * (w[_u(o_q1 + k)] + w[_u(o_q2 + k)])
            fb_step += w[_u(o_dmb + k)]
            qf_step += q_rel
            if state[_u(cb + C_COMB)] > 0.5:
                state[_u(cb + C_AGE)] += dth
                state[_u(cb + C_XB)] = w[_u(o_xb_new + k)]
                if w[_u(o_xb_new + k)] >= 1.0:
                    state[_u(cb + C_COMB)] = 0.0
            if w[_u(o_p1 + c)] > state[_u(cb + C_PMAX_CYC)]:
                state[_u(cb + C_PMAX_CYC)] = w[_u(o_p1 + c)]
            if w[_u(o_p1 + c)] > acc[A_PMAX]:
                acc[A_PMAX] = w[_u(o_p1 + c)]
        w_ind_total += w_step
        acc[A_IND_WORK] += w_step
        acc[A_WALL_HEAT] += q_step
        acc[A_FUEL_BURNED] += fb_step
        acc[A_FUEL_ENERGY] += qf_step
        acc[A_AIR_IN] += hh * (w[_u(o_b1 + 0)] + w[_u(o_b2 + 0)])
        acc[A_EXH_OUT] += hh * (w[_u(o_b1 + 2)] + w[_u(o_b2 + 2)])
        acc[A_EXH_ENTH] += hh * (w[_u(o_b1 + 3)] + w[_u(o_b2 + 3)]) - hh * (w[_u(o_b1 + 1)] + w[_u(o_b2 + 1)])
        acc[A_MAN_HEAT] += hh * (w[_u(o_b1 + 4)] + w[_u(o_b2 + 4)])
        acc[A_PUMP_WORK] += pump_step
        acc[A_TEM_DT] += h * w[_u(o_T + 1)]
        # trace
        row = int(acc[A_NSTEPS])
        if row < trace.shape[0]:
            trace[row, TR_ANGLE] = _wrap(theta + dth)
            trace[row, TR_P] = 0.5 * (w[_u(o_p1 + 2)] + w[_u(o_p2 + 2)])
            trace[row, TR_V] = w[_u(o_V1 + 2)]
            trace[row, TR_T] = w[_u(o_T + 2)]
            trace[row, TR_HRR] = state[_u(cb0 + C_QB)] * w[_u(o_dmb + 0)]
            trace[row, TR_QW] = hh * (w[_u(o_q1 + 0)] + w[_u(o_q2 + 0)])
            trace[row, TR_MDOT_IV] = 0.5 * (w[_u(o_mv1 + 0)] + w[_u(o_mv2 + 0)])
            trace[row, TR_MDOT_EV] = 0.5 * (w[_u(o_mv1 + 1)] + w[_u(o_mv2 + 1)])
            trace[row, TR_P_IM] = w[_u(o_p2 + 0)]
            trace[row, TR_P_EM] = w[_u(o_p2 + 1)]
            trace[row, TR_T_EM] = w[_u(o_T + 1)]
            trace[row, TR_TORQUE_IND] = w_step / dth
            trace[row, TR_P0] = w[_u(o_p1 + 2)]
        acc[A_NSTEPS] += 1.0
        # advance the angle; step-end geometry becomes the next start
        theta = _wrap_near(theta + dth)
        for k in range(ncyl):
            w[_u(o_V0 + 2 + k)] = w[_u(o_V1 + 2 + k)]
            w[_u(o_iV0 + 2 + k)] = w[_u(o_iV1 + 2 + k)]
            w[_u(o_ai0 + k)] = w[_u(o_ai1 + k)]
            w[_u(o_ae0 + k)] = w[_u(o_ae1 + k)]
    # store back
    state[_u(S_THETA)] = theta
    for v in range(nv):
        b = S_VOL0 + v * NV_VOL
        state[_u(b + V_M)] = w[_u(o_m + v)]
        state[_u(b + V_E)] = w[_u(o_E + v)]
        state[_u(b + V_F)] = w[_u(o_F + v)]
        state[_u(b + V_T)] = w[_u(o_T + v)]
    w_fric = t_fric * total
    acc[A_FRIC_WORK] += w_fric
    acc[A_BRAKE_WORK] += w_ind_total - w_fric
    acc[A_TIME] += dt
    return (w_ind_total - w_fric) / total


@njit(cache=True, error_model="numpy")
def engine_advance(state, p, tables, omega_rad_s, fuel_kg_per_cyl_cycle, soi_rad_btdc, dt_s, dtheta_max_rad, acc):
    """Advance the engine ``state`` in place by ``dt_s`` [s] at constant speed ``omega_rad_s`` [rad/s].

    Inputs per outer step: fuel mass per cylinder and cycle [kg] (latched by each cylinder at its SOI) and the
    static (pump) start of injection [rad before firing TDC]; the fuel enters the cylinder ``omega * delay`` later
    (packed ``P_INJ_DELAY`` [s]). Inner steps of at most ``dtheta_max_rad`` [rad]. Returns the mean
    brake torque [N m] over the step; ``acc`` (length ``N_ACC``) accumulates energies, masses and a status field.
    """
    return _advance(
        state,
        p,
        tables,
        omega_rad_s,
        fuel_kg_per_cyl_cycle,
        soi_rad_btdc,
        dt_s,
        dtheta_max_rad,
        acc,
        acc[:0].reshape((0, N_TR)),
    )  # empty trace: a view, no allocation


# ---- table helpers for the governor / master (callable from @njit code) --------------------------------------
# tables layout: [n, omega nodes (n) [rad/s], full-load fuel (n) [kg per cyl and cycle], MBT SOI (n) [rad BTDC]]
TB_N = 0
TB_DATA = 1


@njit(cache=True, error_model="numpy")
def _interp_table(tables, col, omega):
    n = int(tables[TB_N])
    xs = TB_DATA
    ys = TB_DATA + col * n
    if omega <= tables[xs]:
        return tables[ys]
    if omega >= tables[xs + n - 1]:
        return tables[ys + n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tables[xs + mid] <= omega:
            lo = mid
        else:
            hi = mid
    x0 = tables[xs + lo]
    x1 = tables[xs + hi]
    w = (omega - x0) / (x1 - x0)
    return tables[ys + lo] * (1.0 - w) + tables[ys + hi] * w


@njit(cache=True, error_model="numpy")
def full_load_fuel_kg(tables, omega_rad_s):
    """Full-load fuel mass per cylinder and cycle [kg] at speed ``omega_rad_s`` [rad/s] (linear, clamped)."""
    return _interp_table(tables, 1, omega_rad_s)


@njit(cache=True, error_model="numpy")
def soi_rad(tables, omega_rad_s):
    """Calibrated (MBT) start of injection [rad BTDC] at speed ``omega_rad_s`` [rad/s] (linear, clamped)."""
    return _interp_table(tables, 2, omega_rad_s)
