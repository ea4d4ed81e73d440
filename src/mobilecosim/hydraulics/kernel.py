"""Compiled kernel of the load-sensing circuit (contract in docs/architecture.md).

    torque_Nm = circuit_advance(x, p, tables, omega_rad_s, u, dt_s, n_steps, acc)

Generated parts: the right-hand side and Jacobian (:func:`rhs_jac_flat`), the outputs AUX_* and the netlist
    parameter block (N_NET_P at P_NET0) are written into this file, and the state layout into
    :mod:`mobilecosim.hydraulics.topology`, by :mod:`mobilecosim.hydraulics.netlist.generate` from the netlist
    (hydraulics/netlist/ls_default.yaml) and the component declarations (netlist/components.py), between
    BEGIN/END GENERATED markers; the integrators, the under-speed function, the checks and the steady solver
    below are written by hand.
State ``x`` (gauge pressures [Pa], angles [rad], positions [m]), index constants X_* (generated layout in
    :mod:`mobilecosim.hydraulics.topology`): X_PD delivery pressure, X_PL load-volume pressure,
    X_PLS LS-line pressure, X_PACT actuator pressure, X_ALPHA swash angle, X_OMEGA swash angular rate [rad/s],
    X_XFC/X_VFC flow-compensator spool position [m] and velocity [m/s], X_XPC/X_VPC pressure-compensator spool
    position and velocity, X_PM pressure of the passage from the FC output to the PC (series compensators).
Inputs ``u`` (U_*): U_VALVE_AREA flow-control valve area [m^2]; U_P_LOAD load pressure [Pa] (the boundary
    p_LS in boundary mode, the back pressure behind the load restriction in volume mode); U_LOAD_MODE 0 = pressure
    boundary (X_PL held at U_P_LOAD), 1 = load volume + restriction; U_A_LOAD load restriction area [m^2];
    anti-stall (docs/theory/pump.md): U_TORQUE_LIMIT torque-limiter setting on x D (p_D - p_in) [N m] (<= 0 off),
    U_UNDERSPEED_ON under-speed function on (> 0.5). Both set the upper swash stop (displacement_stop);
    U_TARGET_SPEED the governor's target speed [rad/s] the under-speed threshold is set from (<= 0: none, the
    absolute threshold of the circuit set applies).
Parameters ``p`` (P_*) are packed by :meth:`mobilecosim.hydraulics.circuit.Circuit.kernel_args`; ``tables`` is
    the packed p_act surface (:func:`mobilecosim.hydraulics.barrel.pack_table`).
Accumulators ``acc`` (ACC_*, added to, never reset here): energies [J] (shaft work in, hydraulic work at the pump
    outlet (p_D - p_in) Q, load work p_L Q_valve, valve loss (p_D - p_L) Q_valve, pump losses = shaft - hydraulic,
    pilot flow work p_D Q_pilot), volumes [m^3] (pump outlet, through the valve), elapsed steps, and a status:
    ACC_STATUS = 0 ok, 1 non-finite state, 2 state out of its physical range; then ACC_FAIL_STEP (step index in
    this call) and ACC_FAIL_INDEX (state index) say where; ACC_US_CUT holds the under-speed cut and ACC_US_OMEGA_F
    the under-speed function's filtered shaft speed [rad/s] (held states, updated once per call; 0 = not
    started); then, from ACC_NET0 (generated, names ACC_NET_NAMES), the netlist's own accumulators: ACC_W_RELIEF
    the main relief valve's loss energy [J] (its loss power (p_D - p_tank) Q_relief, written by the right-hand
    side after the outputs, integrated by the same trapezoidal rule). The kernel never raises.
Solvers (P_METHOD): METHOD_EXTRAPOLATED (default: Richardson-extrapolated linearly implicit Euler, 2nd order,
    L-stable: x = 2 LIE(h/2)∘LIE(h/2) - LIE(h), exact Jacobian; a step is redone from its start in
    P_SWITCH_SUBSTEPS sub-steps when a non-smooth element switched on the way (switch_mode: stop contacts,
    metering edges, check ramp) or when the Richardson estimate |LIE(h/2)² - LIE(h)| of a pressure exceeds
    P_RESTEP_TOL), METHOD_ROSENBROCK_EULER (linearly implicit Euler,
    exact Jacobian each step), METHOD_ROS2 (2-stage L-stable Rosenbrock, Verwer et al. 1999; inaccurate at the
    non-smooth events of this circuit, kept for comparison), METHOD_EULER (explicit Euler, the paper's).
Compensators: both spools are the block :func:`mobilecosim.hydraulics.spool.spool_block`, in series as in a
    DFR-type control: the FC meters p_D -> p_m (stroke down) and p_m -> tank (stroke up); the PC at rest
    connects p_m to the actuator (A -> T edge) and, past its setting, cuts it off and feeds p_D -> actuator.
Linear systems (I - g J) d = r are solved by :func:`solve_structured_flat` (Schur complement of the 2x2
    mechanical blocks, 5x5 pressure system), exact for the Jacobian sparsity the blocks declare
    (topology.JAC_PATTERN), generated for it into hydraulics/solve_unrolled.py by hydraulics/solve_gen.py.
Inside circuit_advance the state, right-hand side, Jacobian and work space live in one flat array (W_* offsets)
    and p, u and the p_act table in one packed vector (P_U0, P_TAB0): numba reference-counts every array argument
    of a call with atomic instructions, which cost ~40 % of the step before this layout (perf). The default
    method inlines the right-hand side (numba inline="always": no call, no reference counting; it then compiles
    with circuit_advance's FASTMATH flags, the flags it has as a function) and calls the generated solve, and the
    right-hand side multiplies by reciprocals of parameters computed once per call (W_R).
Note for callers compiling their own loop with cache=True: numba's cache does not notice changes in this file
    from another file; clear __pycache__/*.nbi,*.nbc after updating the package.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.hydraulics import fluid as _fluid
from mobilecosim.hydraulics.barrel import TAB_C0, pact_poly
from mobilecosim.hydraulics.components.relief import relief_static_flow
from mobilecosim.hydraulics.pump import (
    L_AIR,
    L_CF,
    L_CH,
    L_CS,
    L_CV,
    L_D,
    L_D53,
    L_EL,
    L_MU,
    L_NPOLY,
    L_PABSMIN,
    L_PATM,
    L_PHI_IN,
    L_PIN,
    L_RHO,
    L_TC,
    L_VR,
    N_LOSS,
    pump_flow_law,
    pump_torque_s,
)
from mobilecosim.hydraulics.solve_unrolled import solve_structured_flat
from mobilecosim.hydraulics.solver import RESTEP_SUBSTEPS_MAX, RESTEP_Z_MAX
from mobilecosim.hydraulics.spool import (
    N_SPOOL,
    S_AREA,
    S_CENTRE,
    S_OPEN_MAX_AT,
    S_OPEN_MAX_PA,
    S_STOP_HI,
    S_STOP_LO,
    S_UNDERLAP,
    spool_block,
    stop_contact,
)
from mobilecosim.hydraulics.topology import (
    JAC_PATTERN,
    N_X,
    PRESSURE_STATES,
    W_F,
    W_J,
    W_X,
    X_ALPHA,
    X_OMEGA,
    X_PACT,
    X_PD,
    X_PL,
    X_PLS,
    X_PM,
    X_VFC,
    X_VPC,
    X_XFC,
    X_XPC,
)

# re-exported: callers address the layout through this module (K.STATE_NAMES, K.MECH_PAIRS)
from mobilecosim.hydraulics.topology import MECH_PAIRS as MECH_PAIRS
from mobilecosim.hydraulics.topology import STATE_NAMES as STATE_NAMES
from mobilecosim.jit import FASTMATH

# ---- inputs -----------------------------------------------------------------------------------------------
U_VALVE_AREA, U_P_LOAD, U_LOAD_MODE, U_A_LOAD, U_TORQUE_LIMIT, U_UNDERSPEED_ON, U_TARGET_SPEED = range(7)
N_U = 7
LOAD_BOUNDARY = 0.0
LOAD_VOLUME = 1.0

# ---- parameters (the first N_LOSS entries are the pump loss vector of hydraulics.pump) -----------------------
(
    P_ALPHA_MAX,
    P_TAN_AMAX,
    P_J_SW,
    P_C_SW,
    P_K_STOP_SW,
    P_C_STOP_SW,
    P_AD_ACT,
    P_V_ACT0,
    P_K_OR,
    P_DP_TR,
    P_V_D,
    P_V_L,
    P_V_LS,
    P_V_M,
    P_A_LS,
    P_DP_CHK,
    P_P_TANK,
    P_P_GUARD,
    P_METHOD,
) = range(N_LOSS, N_LOSS + 19)
P_FC0 = N_LOSS + 19  # flow-compensator spool: parameter slice (spool.S_*, spool.SpoolParams.pack)
P_PC0 = P_FC0 + N_SPOOL  # pressure-compensator spool
# anti-stall (docs/theory/pump.md, "Anti-stall"): under-speed threshold [rad/s], gain [-], rate limit [1/s] and
# largest cut [-] of the engine-speed-sensing under-speed function
P_US_OMEGA, P_US_GAIN, P_US_RATE, P_US_CUT_MAX = range(P_PC0 + N_SPOOL, P_PC0 + N_SPOOL + 4)
# re-steps of METHOD_EXTRAPOLATED: sub-steps [-] of a redone step (1: none), and the Richardson estimate [Pa] of a
# pressure above which a step is redone (besides a switch of a non-smooth element)
P_SWITCH_SUBSTEPS = P_PC0 + N_SPOOL + 4
P_RESTEP_TOL = P_PC0 + N_SPOOL + 5
# under-speed function, relative threshold and speed sensing (docs/theory/pump.md): the threshold's margin below the
# governor's target [rad/s] and the time constant [s] of the first-order filter of the sensed shaft speed
P_US_MARGIN = P_PC0 + N_SPOOL + 6
P_US_TAU = P_PC0 + N_SPOOL + 7
# parameters of the netlist's own components (N_NET_P slots, names NET_PARAM_NAMES: generated below; packed by
# mobilecosim.hydraulics.netlist.pack_netlist_params)
P_NET0 = P_PC0 + N_SPOOL + 8

METHOD_ROSENBROCK_EULER = 0.0
METHOD_ROS2 = 1.0
METHOD_EULER = 2.0
METHOD_EXTRAPOLATED = 3.0  # Richardson-extrapolated linearly implicit Euler: 2 x (two h/2 steps) - (one h step)
ROS2_GAMMA = 1.0 + 1.0 / math.sqrt(2.0)  # Verwer, Spee, Blom, Hundsdorfer (1999), SIAM J. Sci. Comput. 20

# ---- accumulators -----------------------------------------------------------------------------------------
(
    ACC_W_SHAFT,
    ACC_W_HYD,
    ACC_W_LOAD,
    ACC_W_VALVE,
    ACC_W_PUMP_LOSS,
    ACC_W_PILOT,
    ACC_V_PUMP,
    ACC_V_VALVE,
    ACC_STEPS,
    ACC_STATUS,
    ACC_FAIL_STEP,
    ACC_FAIL_INDEX,
    ACC_US_CUT,
    ACC_US_OMEGA_F,
) = range(14)
N_ACC_KERNEL = 14  # the kernel's own; the netlist's accumulators follow (ACC_NET0, N_ACC: generated below)
# ACC_US_CUT is not an accumulator but the held state of the discrete under-speed function (its displacement cut
# c in [0, cut_max], updated once per circuit_advance call; 0 = no cut): it lives with the accumulators so that
# the master keeps and records it like them without a new argument; ACC_US_OMEGA_F likewise holds the filtered
# shaft speed the function senses (0 until the function first runs, which starts it at the shaft speed)
STATUS_OK = 0.0
STATUS_NONFINITE = 1.0
STATUS_OUT_OF_RANGE = 2.0

# ---- generated: auxiliary outputs, netlist parameter block (hydraulics/netlist/generate.py) -------------
# ---- BEGIN GENERATED by mobilecosim.hydraulics.netlist.generate from netlist ls_default: do not edit ---- [consts]
NETLIST = "ls_default"  # the netlist this kernel is generated from (hydraulics/netlist/)
# auxiliary outputs of the right-hand side (netlist 'outputs')
(
    AUX_Q_PUMP,
    AUX_Q_VALVE,
    AUX_Q_PILOT,
    AUX_Q_LOAD_OUT,
    AUX_TORQUE,
    AUX_TORQUE_TH,
    AUX_Q_TH,
    AUX_XD,
    AUX_Q_DRAIN,
) = range(9)
N_AUX = 9
AUX_NAMES = (
    "q_pump_m3_s",
    "q_valve_m3_s",
    "q_pilot_m3_s",
    "q_load_out_m3_s",
    "torque_Nm",
    "torque_th_Nm",
    "q_th_m3_s",
    "x_d_1",
    "q_drain_m3_s",
)
# netlist parameter block at P_NET0 (instance.key; packed by netlist.pack_netlist_params)
N_NET_P = 4
NET_PARAM_NAMES = (
    "relief.p_crack_bar",
    "relief.override_bar",
    "relief.q_rated_l_min",
    "relief.area_gain",
)
# accumulators of the netlist (netlist 'accumulators'), after the kernel's own N_ACC_KERNEL: trapezoidal
# integrals of instance outputs (their integrands) over the steps, added by accumulate_netlist
ACC_NET0 = N_ACC_KERNEL
(ACC_W_RELIEF,) = range(ACC_NET0, ACC_NET0 + 1)
N_ACC = ACC_NET0 + 1
ACC_NET_NAMES = ("relief_loss_J",)
# outputs of the right-hand side in the work space: AUX_*, then the accumulators' integrands (in their order)
N_AUX_W = N_AUX + 1
# ---- END GENERATED ---- [consts]
N_P = P_NET0 + N_NET_P


# inline copies (numba IR inlining: no call, no reference counting; they compile with the caller's flags, and
# every caller here uses FASTMATH, the flags of hydraulics.fluid)
bulk_modulus = njit(inline="always")(_fluid.bulk_modulus.py_func)
orifice = njit(inline="always")(_fluid.orifice.py_func)
exp_neg_strain_potential = njit(inline="always")(_fluid.exp_neg_strain_potential.py_func)
_pump_torque = njit(inline="always")(pump_torque_s.py_func)


# ---- flat layouts used inside the hot loop (see rhs_jac_flat) --------------------------------------------------
P_U0 = N_P  # inputs u start here in the packed parameter vector
P_TAB0 = N_P + N_U  # the p_act surface table starts here
# work array: W_X state being stepped, W_F right-hand side, W_J Jacobian row-major N_X x N_X (topology.py), then
W_AUX = W_J + N_X * N_X  # auxiliary outputs
W_XS = W_AUX + N_AUX_W  # (outputs, then the netlist accumulators' integrands) stage / full-step states and increments
W_XE = W_XS + N_X
W_K1 = W_XE + N_X
W_K2 = W_K1 + N_X
W_AUX0 = W_K2 + N_X  # outputs at the start of the step (for the accumulators)
W_R = W_AUX0 + N_AUX_W  # reciprocals of parameters (fill_recip), so that the right-hand side multiplies
(R_MU, R_TAN_AMAX, R_DP_CHK, R_V_D, R_V_L, R_V_LS, R_TAB_P, R_TAB_N, R_TAB_A, R_J_SW, R_V_M, R_EXP_PHI_IN, R_X_US) = (
    range(13)
)
N_R = 13  # R_X_US: displacement-fraction limit 1 - c of the under-speed function (set per call)
W_X0 = W_R + N_R  # state at the start of the step (kept for a re-step in sub-steps)
N_W = W_X0 + N_X
W_P = N_W  # the packed parameter vector follows the work space

# re-step sizing (RESTEP_Z_MAX, RESTEP_SUBSTEPS_MAX): solver settings, defined and explained in hydraulics/solver.py
SPOOL_RANGE_FACTOR = 5.0  # a spool more than this many strokes (stop to stop) beyond a stop is out of range
ALPHA_RANGE_RAD = 0.5  # swash angle more than this beyond its stops is reported as out of range


@njit(cache=True)
def pack_flat(p, tab, u):
    """Packed parameter vector for the flat kernels: p, then u at P_U0, then the p_act table at P_TAB0."""
    out = np.empty(P_TAB0 + tab.shape[0])
    for i in range(N_P):
        out[i] = p[i]
    for i in range(N_U):
        out[P_U0 + i] = u[i]
    for i in range(tab.shape[0]):
        out[P_TAB0 + i] = tab[i]
    return out


@njit(inline="always")
def _pact_poly(w, pt_P, pt_A, pt_N, pt_dp, pt_da, pt_dn):
    """p_act surface (barrel.pact_poly) and its derivatives in the scaled p_D and alpha, from the packed table
    in w (inlined: with literal degrees the loops unroll)."""
    return pact_poly(w, W_P + P_TAB0 + TAB_C0, pt_P, pt_A, pt_N, pt_dp, pt_da, pt_dn)


@njit(inline="always")
def fill_recip(w):
    """Reciprocals of the parameters the right-hand side divides by, and exp(Phi(p_in)) of the compressibility
    loss, at w[W_R:] (from the packed vector at w[W_P:]; call after storing it)."""
    w[W_R + R_MU] = 1.0 / w[W_P + L_MU]
    w[W_R + R_TAN_AMAX] = 1.0 / w[W_P + P_TAN_AMAX]
    w[W_R + R_DP_CHK] = 1.0 / w[W_P + P_DP_CHK]
    w[W_R + R_V_D] = 1.0 / w[W_P + P_V_D]
    w[W_R + R_V_L] = 1.0 / w[W_P + P_V_L]
    w[W_R + R_V_LS] = 1.0 / w[W_P + P_V_LS]
    w[W_R + R_TAB_P] = 1.0 / w[W_P + P_TAB0 + 3]
    w[W_R + R_TAB_N] = 1.0 / w[W_P + P_TAB0 + 4]
    w[W_R + R_TAB_A] = 1.0 / w[W_P + P_TAB0 + 5]
    w[W_R + R_J_SW] = 1.0 / w[W_P + P_J_SW]
    w[W_R + R_V_M] = 1.0 / w[W_P + P_V_M]
    w[W_R + R_EXP_PHI_IN] = math.exp(w[W_P + L_PHI_IN])
    w[W_R + R_X_US] = 1.0


@njit(inline="always")
def underspeed_cut_target(omega, omega_thr, gain, cut_max):
    """Displacement cut c* [-] the under-speed function asks for at shaft speed omega [rad/s]: proportional to
    the relative speed deficit below the threshold omega_thr [rad/s], c* = clip(gain (omega_thr - omega) /
    omega_thr, 0, cut_max); zero at or above the threshold (and for a threshold <= 0)."""
    if omega_thr <= 0.0:
        return 0.0
    c = gain * (omega_thr - omega) / omega_thr
    if c < 0.0:
        return 0.0
    if c > cut_max:
        return cut_max
    return c


@njit(inline="always")
def rate_limited(c, c_target, rate, dt):
    """c moved toward c_target by at most rate * dt (rate [1/s], dt [s])."""
    d = c_target - c
    lim = rate * dt
    if d > lim:
        d = lim
    elif d < -lim:
        d = -lim
    return c + d


@njit(inline="always")
def underspeed_threshold(omega_target, p):
    """Under-speed threshold [rad/s]: the governor's target omega_target [rad/s] minus the margin P_US_MARGIN;
    without a target (omega_target <= 0: a circuit run alone) the absolute threshold P_US_OMEGA."""
    if omega_target > 0.0:
        return omega_target - p[P_US_MARGIN]
    return p[P_US_OMEGA]


@njit(inline="always")
def speed_filtered(omega_f, omega, tau, dt):
    """The sensed speed [rad/s] after dt [s] of the first-order filter of time constant tau [s] driven by the shaft
    speed omega held over dt (exact for the held input); omega_f <= 0 (not started) starts it at omega."""
    if omega_f <= 0.0:
        return omega
    return omega + (omega_f - omega) * math.exp(-dt / tau)


@njit(cache=True)
def underspeed_update(c, omega, p, on, dt, omega_target=0.0):
    """One update of the under-speed function over dt [s] (the held cut c, sensed shaft speed omega [rad/s],
    circuit parameters p, on: the input U_UNDERSPEED_ON > 0.5, omega_target: the governor's target [rad/s], <= 0:
    none): the rate-limited cut toward the droop law of the speed deficit below underspeed_threshold; when off,
    the cut is released at the same rate (an off function with no cut stays exactly at 0)."""
    thr = underspeed_threshold(omega_target, p)
    ct = underspeed_cut_target(omega, thr, p[P_US_GAIN], p[P_US_CUT_MAX]) if on else 0.0
    return rate_limited(c, ct, p[P_US_RATE], dt)


@njit(inline="always")
def displacement_stop(w, p_D):
    """Upper swash stop [rad] set by the anti-stall functions and its derivative with respect to p_D [rad/Pa]:
    the displacement-fraction limit x_lim = min(1, T_set / (D (p_D - p_in)) (torque limiter, when its setting
    T_set > 0), 1 - c (under-speed cut)), as angle atan(x_lim tan alpha_max); alpha_max when x_lim = 1."""
    x_lim = 1.0
    dx_dp = 0.0
    t_set = w[W_P + P_U0 + U_TORQUE_LIMIT]
    if t_set > 0.0:
        dp = p_D - w[W_P + L_PIN]
        if dp > 0.0:
            x_t = t_set / (w[W_P + L_D] * dp)
            if x_t < x_lim:
                x_lim = x_t
                dx_dp = -x_t / dp
    x_us = w[W_R + R_X_US]
    if x_us < x_lim:
        x_lim = x_us
        dx_dp = 0.0
    if x_lim >= 1.0:
        return w[W_P + P_ALPHA_MAX], 0.0
    tm = w[W_P + P_TAN_AMAX]
    xt = x_lim * tm
    return math.atan(xt), tm / (1.0 + xt * xt) * dx_dp


@njit(inline="always")
def _spool_mode(w, o, x):
    """Switch states of a spool (parameters at w[o:]) at position x [m] as 6 bits: beyond its lower, upper stop;
    P->A edge open, at its largest opening; A->T edge open, at its largest opening."""
    z = x - w[o + S_CENTRE]
    u = w[o + S_UNDERLAP]
    return (
        (x < w[o + S_STOP_LO]) * 1
        + (x > w[o + S_STOP_HI]) * 2
        + (z + u > 0.0) * 4
        + (z + u > w[o + S_OPEN_MAX_PA]) * 8
        + (u - z > 0.0) * 16
        + (u - z > w[o + S_OPEN_MAX_AT]) * 32
    )


@njit(inline="always")
def switch_mode(w, ox):
    """Which side of each switching surface of the right-hand side the state at w[ox:] is on, as bits: the swash
    plate beyond its lower, upper (anti-stall) stop; each spool's stops and metering edges (_spool_mode); the
    load-holding check closed, on its opening ramp; then the netlist's own components (a relief valve open,
    generated netlist_switch_bits). Equal bits at both ends of a step: no non-smooth element switched on the way
    (for a monotone passage)."""
    p_D = w[ox + X_PD]
    al = w[ox + X_ALPHA]
    a_hi, _ = displacement_stop(w, p_D)
    dpv = p_D - w[ox + X_PL]
    return (
        (al < 0.0) * 1
        + (al > a_hi) * 2
        + (dpv > 0.0) * 4
        + (dpv < w[W_P + P_DP_CHK]) * 8
        + _spool_mode(w, W_P + P_FC0, w[ox + X_XFC]) * 16
        + _spool_mode(w, W_P + P_PC0, w[ox + X_XPC]) * 1024
        + netlist_switch_bits(w, ox) * 65536
    )


@njit(cache=True, fastmath=FASTMATH)
def rhs_jac(x, p, tab, omega, u, f, J, aux, want_jac):
    """Right-hand side f = dx/dt of the circuit, its exact Jacobian J (if want_jac, fully overwritten) and the
    auxiliary outputs aux, at state x (convenience form of :func:`rhs_jac_flat`, not for hot loops)."""
    pf = pack_flat(p, tab, u)
    w = np.zeros(W_P + pf.shape[0])
    for i in range(pf.shape[0]):
        w[W_P + i] = pf[i]
    fill_recip(w)
    for i in range(N_X):
        w[W_X + i] = x[i]
    rhs_jac_flat(w, W_X, omega, want_jac)
    for i in range(N_X):
        f[i] = w[W_F + i]
    for i in range(N_AUX):
        aux[i] = w[W_AUX + i]
    if want_jac:
        for i in range(N_X):
            for j in range(N_X):
                J[i, j] = w[W_J + i * N_X + j]


# ---- BEGIN GENERATED by mobilecosim.hydraulics.netlist.generate from netlist ls_default: do not edit ---- [rhs]
@njit(cache=True, fastmath=FASTMATH)
def rhs_jac_flat(w, ox, omega, want_jac):
    """Right-hand side, exact Jacobian (if want_jac) and auxiliary outputs on flat arrays (generated from the
    netlist ls_default: no array views or extra array arguments, numba reference counting of those costs more
    than the arithmetic). Reads the state at w[ox:ox+N_X]; writes f at w[W_F:], J row-major at w[W_J:] (only
    structural non-zeros: that region must start zeroed), outputs at w[W_AUX:]. The packed parameter vector
    (pack_flat: p, inputs u at P_U0, p_act surface at P_TAB0) is stored at w[W_P:]."""
    p_D = w[ox + X_PD]
    p_L = w[ox + X_PL]
    p_LS = w[ox + X_PLS]
    p_act = w[ox + X_PACT]
    pump_alpha = w[ox + X_ALPHA]
    pump_omega = w[ox + X_OMEGA]
    fc_x = w[ox + X_XFC]
    fc_v = w[ox + X_VFC]
    pc_x = w[ox + X_XPC]
    pc_v = w[ox + X_VPC]
    p_m = w[ox + X_PM]
    K = w[W_P + P_K_OR]
    tr = w[W_P + P_DP_TR]
    El = w[W_P + L_EL]
    air = w[W_P + L_AIR]
    npol = w[W_P + L_NPOLY]
    patm = w[W_P + L_PATM]
    pmin = w[W_P + L_PABSMIN]
    volume_mode = w[W_P + P_U0 + U_LOAD_MODE] > 0.5
    pb_tank = w[W_P + P_P_TANK]
    pb_load_back = w[W_P + P_U0 + U_P_LOAD]
    E_D, dE_D = bulk_modulus(p_D, El, air, npol, patm, pmin)
    E_L, dE_L = bulk_modulus(p_L, El, air, npol, patm, pmin)
    E_LS, dE_LS = bulk_modulus(p_LS, El, air, npol, patm, pmin)
    E_act, dE_act = bulk_modulus(p_act, El, air, npol, patm, pmin)
    E_m, dE_m = bulk_modulus(p_m, El, air, npol, patm, pmin)

    # pump (ls_pump)
    pump_ta = math.tan(pump_alpha)
    pump_xd = pump_ta * w[W_R + R_TAN_AMAX]
    pump_dxd = (1.0 + pump_ta * pump_ta) * w[W_R + R_TAN_AMAX]
    pump_emphi = exp_neg_strain_potential(p_D, El, air, npol, patm, pmin)
    # compression strain 1 - e, e = exp(Phi(p_in)) exp(-Phi(p_D)) (exp(Phi(p_in)) evaluated once, fill_recip)
    pump_Q, pump_dQ_dp, pump_dQ_dx, pump_Qth = pump_flow_law(
        w[W_P + L_D],
        w[W_P + L_CS],
        w[W_P + L_VR],
        w[W_R + R_MU],
        p_D - w[W_P + L_PIN],
        pump_xd,
        omega,
        w[W_R + R_EXP_PHI_IN] * pump_emphi,
        E_D,
    )
    pump_T, pump_Tth = _pump_torque(
        w[W_P + L_D],
        w[W_P + L_CV],
        w[W_P + L_CF],
        w[W_P + L_CH],
        w[W_P + L_TC],
        w[W_P + L_MU],
        w[W_P + L_RHO],
        w[W_P + L_D53],
        w[W_P + L_PIN],
        pump_xd,
        p_D,
        omega,
    )
    pump_AD = w[W_P + P_AD_ACT]
    pump_V_act = w[W_P + P_V_ACT0] + pump_AD * (w[W_P + P_ALPHA_MAX] - pump_alpha)
    pump_iV_act = 1.0 / pump_V_act
    # swash plate (Eq. 2, 3): J a'' + c a' = p_act_fit*A*d - p_act*A*d + T_stop; p_act surface (barrel.pact_poly)
    pump_pt_dp = int(w[W_P + P_TAB0])
    pump_pt_da = int(w[W_P + P_TAB0 + 1])
    pump_pt_dn = int(w[W_P + P_TAB0 + 2])
    pump_pt_P = p_D * w[W_R + R_TAB_P]
    pump_pt_A = pump_alpha * w[W_R + R_TAB_A]
    pump_pt_N = omega * w[W_R + R_TAB_N]
    if pump_pt_dp == 2 and pump_pt_da == 2 and pump_pt_dn == 2:  # the shipped tensor quadratic
        pump_pb, pump_dpb_dp, pump_dpb_da = _pact_poly(w, pump_pt_P, pump_pt_A, pump_pt_N, 2, 2, 2)
    else:
        pump_pb, pump_dpb_dp, pump_dpb_da = _pact_poly(
            w, pump_pt_P, pump_pt_A, pump_pt_N, pump_pt_dp, pump_pt_da, pump_pt_dn
        )
    pump_dpb_dp *= w[W_R + R_TAB_P]
    pump_dpb_da *= w[W_R + R_TAB_A]
    # swash stops: the upper one is the anti-stall displacement limit (alpha_max when both functions are off)
    pump_a_hi, pump_da_hi_dp = displacement_stop(w, p_D)
    pump_Fs, pump_dFs_dz, pump_dFs_dv = stop_contact(
        pump_alpha, pump_omega, 0.0, pump_a_hi, w[W_P + P_K_STOP_SW], w[W_P + P_C_STOP_SW]
    )
    pump_dFs_dp = w[W_P + P_K_STOP_SW] * pump_da_hi_dp if pump_alpha > pump_a_hi else 0.0
    pump_invJ = w[W_R + R_J_SW]

    # valve (metering_valve_check)
    valve_dp = p_D - p_L
    valve_chk = 0.0
    valve_dchk = 0.0
    if valve_dp > 0.0:
        if valve_dp < w[W_P + P_DP_CHK]:
            valve_chk = valve_dp * w[W_R + R_DP_CHK]
            valve_dchk = w[W_R + R_DP_CHK]
        else:
            valve_chk = 1.0
    valve_A = w[W_P + P_U0 + U_VALVE_AREA] * valve_chk
    valve_Q = valve_dQ = valve_qa = 0.0
    if valve_A > 0.0:
        valve_Q, valve_dQ, valve_qa = orifice(K, valve_A, valve_dp, tr)
    valve_dQ = valve_dQ + valve_qa * w[W_P + P_U0 + U_VALVE_AREA] * valve_dchk

    # fc (compensator_spool)
    (fc_a, fc_da_dx, fc_da_dv, fc_da_dp, fc_Qpa, fc_gpa, fc_dQpa_dx, fc_Qat, fc_gat, fc_dQat_dx) = spool_block(
        w, W_P + P_FC0, fc_x, fc_v, p_D, p_LS, 0.0, p_D, p_m, pb_tank, K, tr
    )
    fc_Ar = w[W_P + P_FC0 + S_AREA]

    # pc (compensator_spool)
    (pc_a, pc_da_dx, pc_da_dv, pc_da_dp, pc_Qpa, pc_gpa, pc_dQpa_dx, pc_Qat, pc_gat, pc_dQat_dx) = spool_block(
        w, W_P + P_PC0, pc_x, pc_v, p_D, pb_tank, 0.0, p_D, p_act, p_m, K, tr
    )
    pc_Ar = w[W_P + P_PC0 + S_AREA]

    # load (orifice)
    load_Q = 0.0
    load_dQ = 0.0
    if volume_mode:
        load_Q, load_dQ, _ = orifice(K, w[W_P + P_U0 + U_A_LOAD], p_L - pb_load_back, tr)

    # ls_orifice (orifice)
    ls_orifice_Q, ls_orifice_dQ, _ = orifice(K, w[W_P + P_A_LS], p_L - p_LS, tr)

    # relief (relief_valve)
    relief_dp = p_D - pb_tank
    relief_Q = 0.0
    relief_dQ = 0.0
    relief_P = 0.0
    if relief_dp > w[W_P + P_NET0 + 0]:
        relief_Q, relief_dQ = relief_static_flow(K, w[W_P + P_NET0 + 3], w[W_P + P_NET0 + 0], relief_dp, tr)
        relief_P = relief_dp * relief_Q  # loss power [W]: the pressure energy of its flow, dissipated

    # node continuity: p' = E(p)/V (flows in: port flows in netlist order, then displacement flows)
    S_D = pump_Q - valve_Q - fc_Qpa - pc_Qpa - relief_Q - fc_Ar * fc_v - pc_Ar * pc_v
    S_L = valve_Q - load_Q - ls_orifice_Q
    S_LS = ls_orifice_Q + fc_Ar * fc_v
    S_act = pc_Qpa - pc_Qat + pump_AD * pump_omega
    S_m = fc_Qpa - fc_Qat + pc_Qat
    c_D = E_D * w[W_R + R_V_D]
    c_L = E_L * w[W_R + R_V_L]
    c_LS = E_LS * w[W_R + R_V_LS]
    c_act = E_act * pump_iV_act
    c_m = E_m * w[W_R + R_V_M]
    w[W_F + X_PD] = c_D * S_D
    w[W_F + X_PL] = c_L * S_L if volume_mode else 0.0
    w[W_F + X_PLS] = c_LS * S_LS
    w[W_F + X_PACT] = c_act * S_act
    w[W_F + X_PM] = c_m * S_m
    w[W_F + X_ALPHA] = pump_omega
    w[W_F + X_OMEGA] = (pump_AD * (pump_pb - p_act) + pump_Fs - w[W_P + P_C_SW] * pump_omega) * pump_invJ
    w[W_F + X_XFC] = fc_v
    w[W_F + X_VFC] = fc_a
    w[W_F + X_XPC] = pc_v
    w[W_F + X_VPC] = pc_a

    w[W_AUX + AUX_Q_PUMP] = pump_Q
    w[W_AUX + AUX_Q_VALVE] = valve_Q
    w[W_AUX + AUX_Q_PILOT] = fc_Qpa + pc_Qpa
    w[W_AUX + AUX_Q_LOAD_OUT] = load_Q
    w[W_AUX + AUX_TORQUE] = pump_T
    w[W_AUX + AUX_TORQUE_TH] = pump_Tth
    w[W_AUX + AUX_Q_TH] = pump_Qth
    w[W_AUX + AUX_XD] = pump_xd
    w[W_AUX + AUX_Q_DRAIN] = fc_Qat
    w[W_AUX + N_AUX + 0] = relief_P  # integrand of ACC_W_RELIEF

    if not want_jac:
        return
    # only the structurally non-zero entries are written: J must start as zeros (np.zeros) and is only ever
    # written here, so the other entries stay zero
    # node D
    w[W_J + X_PD * N_X + X_PD] = dE_D * w[W_R + R_V_D] * S_D + c_D * (
        pump_dQ_dp - valve_dQ - fc_gpa - pc_gpa - relief_dQ
    )
    w[W_J + X_PD * N_X + X_PL] = c_D * valve_dQ
    w[W_J + X_PD * N_X + X_PACT] = c_D * pc_gpa
    w[W_J + X_PD * N_X + X_ALPHA] = c_D * pump_dQ_dx * pump_dxd
    w[W_J + X_PD * N_X + X_XFC] = -c_D * fc_dQpa_dx
    w[W_J + X_PD * N_X + X_VFC] = -c_D * fc_Ar
    w[W_J + X_PD * N_X + X_XPC] = -c_D * pc_dQpa_dx
    w[W_J + X_PD * N_X + X_VPC] = -c_D * pc_Ar
    w[W_J + X_PD * N_X + X_PM] = c_D * fc_gpa
    # node L
    if volume_mode:
        w[W_J + X_PL * N_X + X_PD] = c_L * valve_dQ
        w[W_J + X_PL * N_X + X_PL] = dE_L * w[W_R + R_V_L] * S_L - c_L * (valve_dQ + load_dQ + ls_orifice_dQ)
        w[W_J + X_PL * N_X + X_PLS] = c_L * ls_orifice_dQ
    else:
        w[W_J + X_PL * N_X + X_PD] = 0.0
        w[W_J + X_PL * N_X + X_PL] = 0.0
        w[W_J + X_PL * N_X + X_PLS] = 0.0
    # node LS
    w[W_J + X_PLS * N_X + X_PL] = c_LS * ls_orifice_dQ
    w[W_J + X_PLS * N_X + X_PLS] = dE_LS * w[W_R + R_V_LS] * S_LS - c_LS * ls_orifice_dQ
    w[W_J + X_PLS * N_X + X_VFC] = c_LS * fc_Ar
    # node act
    w[W_J + X_PACT * N_X + X_PD] = c_act * pc_gpa
    w[W_J + X_PACT * N_X + X_PACT] = dE_act * pump_iV_act * S_act - c_act * (pc_gpa + pc_gat)
    w[W_J + X_PACT * N_X + X_ALPHA] = c_act * S_act * pump_AD * pump_iV_act
    w[W_J + X_PACT * N_X + X_OMEGA] = c_act * pump_AD
    w[W_J + X_PACT * N_X + X_XPC] = c_act * (pc_dQpa_dx - pc_dQat_dx)
    w[W_J + X_PACT * N_X + X_PM] = c_act * pc_gat
    # node m
    w[W_J + X_PM * N_X + X_PD] = c_m * fc_gpa
    w[W_J + X_PM * N_X + X_PACT] = c_m * pc_gat
    w[W_J + X_PM * N_X + X_XFC] = c_m * (fc_dQpa_dx - fc_dQat_dx)
    w[W_J + X_PM * N_X + X_XPC] = c_m * pc_dQat_dx
    w[W_J + X_PM * N_X + X_PM] = dE_m * w[W_R + R_V_M] * S_m - c_m * (fc_gpa + fc_gat + pc_gat)
    # pump
    w[W_J + X_ALPHA * N_X + X_OMEGA] = 1.0
    w[W_J + X_OMEGA * N_X + X_PD] = (pump_AD * pump_dpb_dp + pump_dFs_dp) * pump_invJ
    w[W_J + X_OMEGA * N_X + X_PACT] = -pump_AD * pump_invJ
    w[W_J + X_OMEGA * N_X + X_ALPHA] = (pump_AD * pump_dpb_da + pump_dFs_dz) * pump_invJ
    w[W_J + X_OMEGA * N_X + X_OMEGA] = (pump_dFs_dv - w[W_P + P_C_SW]) * pump_invJ
    # fc
    w[W_J + X_XFC * N_X + X_VFC] = 1.0
    w[W_J + X_VFC * N_X + X_PD] = fc_da_dp
    w[W_J + X_VFC * N_X + X_PLS] = -fc_da_dp
    w[W_J + X_VFC * N_X + X_XFC] = fc_da_dx
    w[W_J + X_VFC * N_X + X_VFC] = fc_da_dv
    # pc
    w[W_J + X_XPC * N_X + X_VPC] = 1.0
    w[W_J + X_VPC * N_X + X_PD] = pc_da_dp
    w[W_J + X_VPC * N_X + X_XPC] = pc_da_dx
    w[W_J + X_VPC * N_X + X_VPC] = pc_da_dv


@njit(inline="always")
def netlist_switch_bits(w, ox):
    """Bits of the switching surfaces of the netlist's own components at the state w[ox:] (a relief valve open:
    1 bit each, in netlist order; 0 without such components): kernel.switch_mode adds them to its own."""
    return (w[ox + X_PD] - w[W_P + P_P_TANK] > w[W_P + P_NET0 + 0]) * 1


@njit(inline="always")
def accumulate_netlist(acc, wq, w, oa):
    """Add one trapezoidal weight wq [s] of the integrands at w[oa + N_AUX:] (outputs at w[oa:]) to the
    netlist's accumulators (ACC_NET0..: the time integral of each integrand, e.g. a loss power [W] to an energy
    [J])."""
    acc[ACC_W_RELIEF] += wq * w[oa + N_AUX + 0]
    return 0


# ---- END GENERATED ---- [rhs]


@njit(cache=True)
def lu_factor(M, piv):
    """In-place LU factorisation with partial pivoting of the small dense matrix M; returns False if singular."""
    n = M.shape[0]
    for k in range(n):
        imax = k
        vmax = abs(M[k, k])
        for i in range(k + 1, n):
            a = abs(M[i, k])
            if a > vmax:
                vmax = a
                imax = i
        piv[k] = imax
        if vmax == 0.0:
            return False
        if imax != k:
            for j in range(n):
                t = M[k, j]
                M[k, j] = M[imax, j]
                M[imax, j] = t
        inv = 1.0 / M[k, k]
        for i in range(k + 1, n):
            m = M[i, k] * inv
            if m != 0.0:
                M[i, k] = m
                for j in range(k + 1, n):
                    M[i, j] -= m * M[k, j]
            else:
                M[i, k] = 0.0
    return True


@njit(cache=True)
def lu_solve(M, piv, b):
    """Solve with the factors of :func:`lu_factor`, overwriting b with the solution."""
    n = M.shape[0]
    for k in range(n):
        ip = piv[k]
        if ip != k:
            t = b[k]
            b[k] = b[ip]
            b[ip] = t
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= M[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= M[i, j] * b[j]
        b[i] = s / M[i, i]


# structurally non-zero entries of the Jacobian written by rhs_jac_flat, as the blocks declare them
# (topology.JAC_PATTERN); solve_structured_flat is generated for this pattern (hydraulics/solve_unrolled.py);
# solve_structured refuses a Jacobian outside it, so the dense-solve unit test also checks the pattern.
JAC_MASK = np.zeros((N_X, N_X), dtype=np.bool_)
for _i, _cols in enumerate(JAC_PATTERN):
    JAC_MASK[_i, list(_cols)] = True


@njit(cache=True)
def solve_structured(J, g, r):
    """Solve (I - g J) d = r in place of r with :func:`solve_structured_flat` (2-D convenience form); returns
    False if singular or if J has a non-zero outside JAC_PATTERN."""
    w = np.zeros(N_W)
    for i in range(N_X):
        w[W_K1 + i] = r[i]
        for j in range(N_X):
            if J[i, j] != 0.0 and not JAC_MASK[i, j]:
                return False  # outside the pattern solve_structured_flat is unrolled for
            w[W_J + i * N_X + j] = J[i, j]
    ok = solve_structured_flat(w, g, W_K1)
    for i in range(N_X):
        r[i] = w[W_K1 + i]
    return ok


# inline copy of the right-hand side for circuit_advance (compiled with its FASTMATH flags, the flags of the
# original). The generated solve is called, not inlined: with the 5x5 pressure block of the series compensators,
# two inlined copies of it made the step slower (A/B in the same process: ~800 against ~730 ns per step).
_rhs_jac_inl = njit(inline="always")(rhs_jac_flat.py_func)


@njit(inline="always")
def _spool_limits(p, o):
    """Positions beyond which a spool (parameter slice at p[o:]) is reported as out of range."""
    lo = p[o + S_STOP_LO]
    hi = p[o + S_STOP_HI]
    return lo - SPOOL_RANGE_FACTOR * (hi - lo), hi + SPOOL_RANGE_FACTOR * (hi - lo)


@njit(cache=True)
def _check_state(w, ox, p, acc, k):
    """Status check of the state at w[ox:]: sets ACC_STATUS/ACC_FAIL_* and returns False on a bad state."""
    for i in range(N_X):
        if not math.isfinite(w[ox + i]):
            acc[ACC_STATUS] = STATUS_NONFINITE
            acc[ACC_FAIL_STEP] = k
            acc[ACC_FAIL_INDEX] = i
            return False
    for i in PRESSURE_STATES:
        if w[ox + i] > p[P_P_GUARD] or w[ox + i] < -p[L_PATM]:
            acc[ACC_STATUS] = STATUS_OUT_OF_RANGE
            acc[ACC_FAIL_STEP] = k
            acc[ACC_FAIL_INDEX] = i
            return False
    bad = -1
    fc_lo, fc_hi = _spool_limits(p, P_FC0)
    pc_lo, pc_hi = _spool_limits(p, P_PC0)
    if w[ox + X_ALPHA] < -ALPHA_RANGE_RAD or w[ox + X_ALPHA] > p[P_ALPHA_MAX] + ALPHA_RANGE_RAD:
        bad = X_ALPHA
    elif w[ox + X_XFC] < fc_lo or w[ox + X_XFC] > fc_hi:
        bad = X_XFC
    elif w[ox + X_XPC] < pc_lo or w[ox + X_XPC] > pc_hi:
        bad = X_XPC
    if bad >= 0:
        acc[ACC_STATUS] = STATUS_OUT_OF_RANGE
        acc[ACC_FAIL_STEP] = k
        acc[ACC_FAIL_INDEX] = bad
        return False
    return True


@njit(inline="always")
def _accumulate(acc, wq, T, omega, q_pump, q_valve, q_pilot, p_D, p_L, p_in):
    """Add one trapezoidal weight ``wq`` [s] of the outputs at one point (torque T [N m], flows [m^3/s], pressures
    [Pa]) to the energy [J] and volume [m^3] accumulators; returns wq * T [N m s] for the call's mean torque."""
    w_shaft = wq * T * omega
    w_hyd = wq * q_pump * (p_D - p_in)
    acc[ACC_W_SHAFT] += w_shaft
    acc[ACC_W_HYD] += w_hyd
    acc[ACC_W_PUMP_LOSS] += w_shaft - w_hyd
    acc[ACC_W_LOAD] += wq * p_L * q_valve
    acc[ACC_W_VALVE] += wq * (p_D - p_L) * q_valve
    acc[ACC_W_PILOT] += wq * (p_D - p_in) * q_pilot
    acc[ACC_V_PUMP] += wq * q_pump
    acc[ACC_V_VALVE] += wq * q_valve
    return wq * T


@njit(inline="always")
def _positive_pressure_rate(w):
    """The largest positive diagonal entry J_ii of the Jacobian at w[W_J:] over the pressure states [1/s] (0 if none):
    the positive eigenvalue of a node filling at low pressure (re-step sizing, RESTEP_Z_MAX)."""
    lam = 0.0
    for i in PRESSURE_STATES:
        if w[W_J + i * N_X + i] > lam:
            lam = w[W_J + i * N_X + i]
    return lam


@njit(inline="always")
def _restep_count(length_s, lam, n_max):
    """Sub-steps [-] of a stretch of length_s [s] that keep each sub-step's h lam at RESTEP_Z_MAX, at most n_max."""
    return min(math.ceil(length_s * lam / RESTEP_Z_MAX), n_max)


@njit(cache=True, fastmath=FASTMATH)
def circuit_advance(x, p, tab, omega, u, dt, n_steps, acc):
    """Advance the circuit state x in place by n_steps fixed steps of dt [s] at shaft speed omega [rad/s].

    Returns the mean pump shaft torque over the steps [N m] (over the steps done, if stopped by a status).
    The returned mean torque and the energies and volumes are trapezoidal sums over the call's steps (outputs
    at each step's start and, once after the loop, at the final state: second order, as the default method).
    Inside, the state lives in one flat work array and the parameters, inputs and p_act table in one packed
    vector, so that the hot loop passes two arrays per call (numba reference counting costs per array)."""
    pf = pack_flat(p, tab, u)
    w = np.zeros(W_P + pf.shape[0])
    for i in range(pf.shape[0]):
        w[W_P + i] = pf[i]
    fill_recip(w)
    for i in range(N_X):
        w[W_X + i] = x[i]
    # under-speed function: one rate-limited update per call (the call is one master tick at constant omega), on
    # the filtered speed (the filter runs while the function is on or a cut is left)
    cut = acc[ACC_US_CUT]
    if cut != 0.0 or u[U_UNDERSPEED_ON] > 0.5:
        t_call = dt * n_steps
        omega_f = speed_filtered(acc[ACC_US_OMEGA_F], omega, p[P_US_TAU], t_call)
        acc[ACC_US_OMEGA_F] = omega_f
        cut = underspeed_update(cut, omega_f, p, u[U_UNDERSPEED_ON] > 0.5, t_call, u[U_TARGET_SPEED])
        acc[ACC_US_CUT] = cut
        if cut == 0.0 and not u[U_UNDERSPEED_ON] > 0.5:
            acc[ACC_US_OMEGA_F] = 0.0  # off and released: the sensing stops (a later switch-on starts it afresh)
        w[W_R + R_X_US] = 1.0 - cut
    method = p[P_METHOD]
    n_switch = int(p[P_SWITCH_SUBSTEPS])
    restep_tol = p[P_RESTEP_TOL]
    volume_mode = u[U_LOAD_MODE] > 0.5
    if not volume_mode:
        w[W_X + X_PL] = u[U_P_LOAD]
    mode_x = switch_mode(w, W_X) if n_switch > 1 and method == METHOD_EXTRAPOLATED else 0
    if acc[ACC_STATUS] != STATUS_OK or not _check_state(w, W_X, pf, acc, 0):
        for i in range(N_X):
            x[i] = w[W_X + i]
        return 0.0
    torque_sum = 0.0
    p_in = p[L_PIN]
    p_guard = p[P_P_GUARD]
    p_atm = p[L_PATM]
    alpha_hi = p[P_ALPHA_MAX] + ALPHA_RANGE_RAD
    xfc_lo, xfc_hi = _spool_limits(p, P_FC0)
    xpc_lo, xpc_hi = _spool_limits(p, P_PC0)
    h = dt
    done = 0
    for k in range(n_steps):
        p_D0 = w[W_X + X_PD]
        p_L0 = w[W_X + X_PL]
        ok = True
        if method == METHOD_EULER:
            rhs_jac_flat(w, W_X, omega, False)
            for i in range(N_AUX_W):
                w[W_AUX0 + i] = w[W_AUX + i]
            for i in range(N_X):
                w[W_X + i] += h * w[W_F + i]
        elif method == METHOD_ROSENBROCK_EULER:
            rhs_jac_flat(w, W_X, omega, True)
            for i in range(N_AUX_W):
                w[W_AUX0 + i] = w[W_AUX + i]
            for i in range(N_X):
                w[W_K1 + i] = h * w[W_F + i]
            ok = solve_structured_flat(w, h, W_K1)
            for i in range(N_X):
                w[W_X + i] += w[W_K1 + i]
        elif method == METHOD_EXTRAPOLATED:
            # x_a = LIE(h)(x_n) and the first LIE(h/2) share f, J at x_n (stage 0); then LIE(h/2) from the half
            # point x_e (stage 1). One loop body, so that the inlined right-hand side is compiled once.
            # A step across a switch of a non-smooth element (the bits of switch_mode differ at its two ends), or
            # whose Richardson estimate x_b - x_a of a pressure exceeds restep_tol, is done again from x_n in
            # n_switch sub-steps (once: the sub-steps are not checked again). The bits at the end of a step are
            # those at the start of the next (mode_x). The accumulators keep the outputs at x_n (j == 0).
            # The sub-steps of a redone step are sized from J(x_n) when it is redone (its first sub-step evaluates
            # J at the same x_n again, with the same bits), so that a step that is not redone never scans it.
            hs = h
            nsub = 1
            j = 0
            t_sub = 0.0
            redo = False
            if n_switch > 1:
                for i in range(N_X):
                    w[W_X0 + i] = w[W_X + i]
            while j < nsub:
                for stage in range(2):
                    ox = W_X if stage == 0 else W_XE
                    _rhs_jac_inl(w, ox, omega, True)
                    if stage == 0:
                        if j == 0:
                            for i in range(N_AUX_W):
                                w[W_AUX0 + i] = w[W_AUX + i]
                            if redo:
                                # n_switch <= 16 (schema) < RESTEP_SUBSTEPS_MAX
                                lam = _positive_pressure_rate(w)
                                nsub = max(n_switch, _restep_count(h, lam, RESTEP_SUBSTEPS_MAX))
                                hs = h / nsub
                                redo = False
                        elif nsub < RESTEP_SUBSTEPS_MAX:
                            # a sub-step of a redone step: if the positive eigenvalue grew along the step (the
                            # filling node stiffens), the rest of the step is split finer from here
                            lam_j = _positive_pressure_rate(w)
                            if hs * lam_j > RESTEP_Z_MAX:
                                rem = h - t_sub
                                n_new = _restep_count(rem, lam_j, RESTEP_SUBSTEPS_MAX - j)
                                if n_new > nsub - j:
                                    hs = rem / n_new
                                    nsub = j + n_new
                        for i in range(N_X):
                            w[W_K1 + i] = hs * w[W_F + i]
                        ok = solve_structured_flat(w, hs, W_K1) and ok
                    for i in range(N_X):
                        w[W_K2 + i] = 0.5 * hs * w[W_F + i]
                    ok = solve_structured_flat(w, 0.5 * hs, W_K2) and ok
                    if stage == 0:
                        for i in range(N_X):
                            w[W_XS + i] = w[W_X + i] + w[W_K1 + i]
                            w[W_XE + i] = w[W_X + i] + w[W_K2 + i]
                est = 0.0
                for i in PRESSURE_STATES:
                    d = abs(w[W_XE + i] + w[W_K2 + i] - w[W_XS + i])
                    if d > est:
                        est = d
                for i in range(N_X):
                    w[W_X + i] = 2.0 * (w[W_XE + i] + w[W_K2 + i]) - w[W_XS + i]
                j += 1
                t_sub += hs
                if n_switch > 1 and (nsub > 1 and j == nsub or nsub == 1):
                    mode_end = switch_mode(w, W_X)
                    if nsub == 1 and (mode_end != mode_x or est > restep_tol):
                        for i in range(N_X):
                            w[W_X + i] = w[W_X0 + i]
                        redo = True  # sized at its first sub-step (nsub > 1 marks the redone step until then)
                        nsub = n_switch
                        j = 0
                        t_sub = 0.0
                    else:
                        mode_x = mode_end
        else:  # ROS2
            g = ROS2_GAMMA * h
            rhs_jac_flat(w, W_X, omega, True)
            for i in range(N_AUX_W):
                w[W_AUX0 + i] = w[W_AUX + i]
            for i in range(N_X):
                w[W_K1 + i] = w[W_F + i]
            ok = solve_structured_flat(w, g, W_K1)
            for i in range(N_X):
                w[W_XE + i] = w[W_X + i] + h * w[W_K1 + i]
            rhs_jac_flat(w, W_XE, omega, False)
            for i in range(N_X):
                w[W_K2 + i] = w[W_F + i] - 2.0 * w[W_K1 + i]
            ok = solve_structured_flat(w, g, W_K2) and ok
            for i in range(N_X):
                w[W_X + i] += 1.5 * h * w[W_K1 + i] + 0.5 * h * w[W_K2 + i]
        if not ok:
            acc[ACC_STATUS] = STATUS_NONFINITE
            acc[ACC_FAIL_STEP] = k
            acc[ACC_FAIL_INDEX] = -1
            break
        if not volume_mode:
            w[W_X + X_PL] = u[U_P_LOAD]
        # trapezoidal rule over the call: the outputs at x_k (W_AUX0, taken at the start of step k) weigh h/2 at
        # k = 0 and h at the inner points; the end point x_n gets its h/2 after the loop
        wq = 0.5 * h if k == 0 else h
        torque_sum += _accumulate(
            acc,
            wq,
            w[W_AUX0 + AUX_TORQUE],
            omega,
            w[W_AUX0 + AUX_Q_PUMP],
            w[W_AUX0 + AUX_Q_VALVE],
            w[W_AUX0 + AUX_Q_PILOT],
            p_D0,
            p_L0,
            p_in,
        )
        accumulate_netlist(acc, wq, w, W_AUX0)
        acc[ACC_STEPS] += 1.0
        done = k + 1
        # state check (as _check_state, written out: no call with array arguments in the hot loop)
        bad = -1
        status = STATUS_OUT_OF_RANGE
        for i in range(N_X):
            if not math.isfinite(w[W_X + i]):
                bad = i
                status = STATUS_NONFINITE
                break
        if bad < 0:
            for i in PRESSURE_STATES:
                if w[W_X + i] > p_guard or w[W_X + i] < -p_atm:
                    bad = i
                    break
        if bad < 0:
            if w[W_X + X_ALPHA] < -ALPHA_RANGE_RAD or w[W_X + X_ALPHA] > alpha_hi:
                bad = X_ALPHA
            elif w[W_X + X_XFC] < xfc_lo or w[W_X + X_XFC] > xfc_hi:
                bad = X_XFC
            elif w[W_X + X_XPC] < xpc_lo or w[W_X + X_XPC] > xpc_hi:
                bad = X_XPC
        if bad >= 0:
            acc[ACC_STATUS] = status
            acc[ACC_FAIL_STEP] = k
            acc[ACC_FAIL_INDEX] = bad
            break
    for i in range(N_X):
        x[i] = w[W_X + i]
    if done > 0 and done == n_steps:
        # end point of the trapezoidal rule: the outputs at the final state (same omega and inputs as the call)
        rhs_jac_flat(w, W_X, omega, False)
        torque_sum += _accumulate(
            acc,
            0.5 * h,
            w[W_AUX + AUX_TORQUE],
            omega,
            w[W_AUX + AUX_Q_PUMP],
            w[W_AUX + AUX_Q_VALVE],
            w[W_AUX + AUX_Q_PILOT],
            w[W_X + X_PD],
            w[W_X + X_PL],
            p_in,
        )
        accumulate_netlist(acc, 0.5 * h, w, W_AUX)
        return torque_sum / (done * h)
    # stopped by a status (or no step): the mean over the steps done (weights h/2, h, ..., h)
    return torque_sum / ((done - 0.5) * h) if done > 0 else 0.0


@njit(cache=True)
def rhs_only(x, p, tab, omega, u, f):
    """dx/dt of the circuit (for the variable-step reference solver); boundary mode holds X_PL."""
    J = np.zeros((N_X, N_X))
    aux = np.empty(N_AUX)
    rhs_jac(x, p, tab, omega, u, f, J, aux, False)


@njit(cache=True)
def jac_only(x, p, tab, omega, u, J):
    """Exact Jacobian of the circuit right-hand side into J (for the reference solver and tests)."""
    J[:, :] = 0.0
    f = np.empty(N_X)
    aux = np.empty(N_AUX)
    rhs_jac(x, p, tab, omega, u, f, J, aux, True)


@njit(cache=True)
def outputs(x, p, tab, omega, u, aux):
    """Auxiliary outputs (AUX_*: pump flow, valve flow, pilot flow, torque, ...) at state x."""
    f = np.empty(N_X)
    J = np.zeros((N_X, N_X))
    rhs_jac(x, p, tab, omega, u, f, J, aux, False)


# ---- algebraic steady state --------------------------------------------------------------------------------
NEWTON_MAX_ITER = 200
# state scales of the Newton merit norm (typical sizes of the corrections)
NEWTON_STEP_LIMITS = np.array([1.0e6, 1.0e6, 1.0e6, 1.0e6, 0.01, 1.0, 1.0e-4, 1.0e-2, 1.0e-4, 1.0e-2, 1.0e6])
# convergence: every |dx_i| below these (1e-3 Pa, 1e-12 rad, 1e-13 m ...)
NEWTON_TOLERANCES = np.array([1e-3, 1e-3, 1e-3, 1e-3, 1e-12, 1e-10, 1e-13, 1e-10, 1e-13, 1e-10, 1e-3])


@njit(cache=True)
def _steady_residual(x, p, tab, omega, u, f, J, aux, volume_mode):
    for i in range(N_X):
        for j in range(N_X):
            J[i, j] = 0.0
    rhs_jac(x, p, tab, omega, u, f, J, aux, True)
    if not volume_mode:
        for j in range(N_X):
            J[X_PL, j] = 0.0
        J[X_PL, X_PL] = 1.0
        f[X_PL] = x[X_PL] - u[U_P_LOAD]


@njit(cache=True)
def steady_newton(x, p, tab, omega, u, limits, tols, max_iter):
    """Solve f(x) = 0 of the circuit in place: Newton with the exact Jacobian, globalised by the natural
    monotonicity test (Deuflhard): a step is halved until the simplified Newton correction at the trial point,
    -J(x)^-1 f(x_trial), is smaller than the Newton correction, in the norm scaled by ``limits``.

    In boundary mode the load-pressure equation is x_PL = U_P_LOAD. Returns the iteration count (> 0) on
    convergence (every |dx_i| < tols_i), -1 on a singular Jacobian, -2 on a non-finite iterate, -3 without
    convergence in max_iter iterations."""
    f = np.empty(N_X)
    ft = np.empty(N_X)
    dx = np.empty(N_X)
    xt = np.empty(N_X)
    J = np.zeros((N_X, N_X))
    Jt = np.zeros((N_X, N_X))
    aux = np.empty(N_AUX)
    piv = np.empty(N_X, dtype=np.int64)
    volume_mode = u[U_LOAD_MODE] > 0.5
    for it in range(max_iter):
        _steady_residual(x, p, tab, omega, u, f, J, aux, volume_mode)
        for i in range(N_X):
            dx[i] = -f[i]
        if not lu_factor(J, piv):
            return -1
        lu_solve(J, piv, dx)
        norm0 = 0.0
        conv = True
        for i in range(N_X):
            if not math.isfinite(dx[i]):
                return -2
            norm0 += (dx[i] / limits[i]) ** 2
            if abs(dx[i]) > tols[i]:
                conv = False
        if conv:
            for i in range(N_X):
                x[i] += dx[i]
            return it + 1
        lam = 1.0
        for _ in range(30):
            for i in range(N_X):
                xt[i] = x[i] + lam * dx[i]
            _steady_residual(xt, p, tab, omega, u, ft, Jt, aux, volume_mode)
            for i in range(N_X):
                ft[i] = -ft[i]
            lu_solve(J, piv, ft)
            norm1 = 0.0
            for i in range(N_X):
                norm1 += (ft[i] / limits[i]) ** 2
            if math.isfinite(norm1) and norm1 <= (1.0 - 0.25 * lam) ** 2 * norm0:
                break
            lam *= 0.5
        for i in range(N_X):
            x[i] = xt[i]
    return -3


@njit(cache=True)
def run_schedule(x, p, tab, omega, U, seg_end, dt, stride, X, A, acc):
    """Run input segments (U[s] until step seg_end[s]) by circuit_advance, recording x and the outputs every
    ``stride`` steps into X, A (row 0 = start). Stops at the first non-OK status (see acc)."""
    aux = np.empty(N_AUX)
    rec = 0
    X[0, :] = x
    outputs(x.copy(), p, tab, omega, U[0], aux)
    A[0, :] = aux
    rec = 1
    step = 0
    for s in range(seg_end.shape[0]):
        u = U[s]
        while step < seg_end[s]:
            n = stride - (step % stride)
            if step + n > seg_end[s]:
                n = seg_end[s] - step
            circuit_advance(x, p, tab, omega, u, dt, n, acc)
            if acc[ACC_STATUS] != STATUS_OK:
                return
            step += n
            if step % stride == 0 and rec < X.shape[0]:
                X[rec, :] = x
                outputs(x.copy(), p, tab, omega, u, aux)
                A[rec, :] = aux
                rec += 1
