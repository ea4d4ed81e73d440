"""Compiled multi-rate co-simulation loop (the master's inner loop).

Time is an integer tick count k; t_k = t0 + k*h (never t += h). Per tick, in this order:

1. inputs: every profile i is interpolated (piecewise linear, steps as repeated times) at t_k and routed to its
   destination (target speed, external torque, or an entry of the hydraulic input vector u);
2. governor (ECU, period h): rack u_r = PI(omega_target - omega); fuel per cylinder and cycle = u_r * m_fl(omega);
   SOI from the engine's MBT table at omega;
3. engine: ``eng_fn`` advances one outer step h at constant omega (crank-angle inner steps), returns mean torque;
4. hydraulics: ``hyd_fn`` advances ``n_sub`` fixed steps of h/n_sub at constant omega, returns mean pump torque;
5. shaft, energy-consistent: J/2 (omega_{k+1}^2 - omega_k^2) = (T_eng - T_pump - T_ext) omega_k h, so that the
   kinetic energy changes by exactly the work the components report for the tick (docs/theory/cosim.md);
6. record one row.

The component kernels are passed as first-class numba functions so that the wiring is data (a test or a later
FMU wrapper passes other kernels with the same signature). ``run_ticks`` itself is not cached on disk: numba's
cache index cannot hold signatures that contain dispatcher types across processes ("underlying object has
vanished"). It compiles in about 2 s per process (the component kernels themselves are cached). The package's own
engine and circuit kernels run in :func:`mobilecosim.cosim.native.run_ticks_native`, the same body with the kernels
fixed (an argument list without function types, cached on disk; a changed kernel cannot leave a stale copy in it
because the cache folder is keyed by the hash of the package's sources, :mod:`mobilecosim.jit`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.control.governor import governor_step
from mobilecosim.driveline.shaft import shaft_speed_after

# profile destinations
DEST_TARGET_SPEED = 0  # rad/s
DEST_EXT_TORQUE = 1  # N m, load torque on the shaft (positive brakes the shaft)
DEST_HYD_U0 = 2  # DEST_HYD_U0 + j -> hydraulic input u[j]

# external-block overrides (cosim/external.py): ext_v[i] replaces the native value of slot i where ext_on[i] != 0.
# A Python-side block (an FMU, a speed strategy) writes them between chunks; the loop holds them (zero-order hold).
EXT_TARGET_SPEED = 0  # rad/s, replaces the target-speed profile
EXT_EXT_TORQUE = 1  # N m, replaces the external-torque profile
EXT_RACK = 2  # 1, replaces the governor output (the governor keeps running, its output is unused)
EXT_SOI = 3  # rad BTDC, replaces the engine's MBT start-of-injection table
EXT_PUMP_TORQUE = 4  # N m, replaces the circuit's mean pump torque at the pump shaft (a whole-circuit block)
EXT_HYD_U0 = 5  # EXT_HYD_U0 + j replaces hydraulic input u[j] (after the profiles)

# shaft parameter layout; SP_RATIO: pump drive ratio i = pump speed / engine speed (docs/theory/cosim.md,
# "Pump drive ratio"): the circuit runs at i omega and its torque reaches the engine shaft as i T_pump
SP_J, SP_OMEGA_MIN, SP_OMEGA_MAX, SP_RATIO = 0, 1, 2, 3
SP_SIZE = 4

# master accumulators [J]
MA_W_ENGINE, MA_W_PUMP, MA_W_EXT, MA_KE_RESID = 0, 1, 2, 3  # [J], [J], [J], MA_KE_RESID: momentum residual [N m s]
MA_SIZE = 4

# fixed record columns, then hydraulic state entries, then cumulative engine acc, then cumulative hydraulic acc
RC_T, RC_OMEGA, RC_OMEGA_TARGET, RC_RACK, RC_FUEL_KG, RC_SOI_RAD, RC_T_ENG, RC_T_PUMP, RC_T_EXT = range(9)
RC_FIXED = 9

# status codes
ST_OK = 0
ST_SHAFT_RANGE = 1
ST_ENGINE_NONFINITE = 2
ST_HYD_NONFINITE = 3
ST_HYD_STATUS = 4
ST_ENGINE_STATUS = 5


@njit(cache=True)
def interp_profile(pt, pv, n, t):
    """Piecewise-linear interpolation of one profile (times pt[:n] non-decreasing, values pv[:n]) at time t.

    Constant extrapolation outside; where two points share a time the later one holds from that time on (a step).
    """
    if t <= pt[0]:
        # at a repeated first time, the last of the repeated values holds
        j = 0
        while j + 1 < n and pt[j + 1] <= t:
            j += 1
        return pv[j]
    if t >= pt[n - 1]:
        return pv[n - 1]
    # find i with pt[i] <= t < pt[i+1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if pt[mid] <= t:
            lo = mid
        else:
            hi = mid
    dt = pt[hi] - pt[lo]
    if dt <= 0.0:
        return pv[hi]
    w = (t - pt[lo]) / dt
    return pv[lo] + w * (pv[hi] - pv[lo])


def _ticks(eng_fn, hyd_fn, flfuel_fn, soi_fn, eng, hyd, ctl, prof, run):
    # the arguments grouped in tuples (a call with more than 30 arguments compiles to CALL_FUNCTION_EX, which numba
    # cannot inline): eng, hyd, ctl, prof, run as unpacked below; see run_ticks for their meaning
    eng_state, eng_p, eng_tab, eng_acc, eng_status_idx = eng
    hyd_x, hyd_p, hyd_tab, hyd_u, hyd_acc, hyd_status_idx = hyd
    gov_state, gov_p, shaft_state, shaft_p = ctl
    prof_t, prof_v, prof_n, prof_dest = prof
    t0, k0, n_ticks, h, n_sub, dtheta_max, hyd_rec_idx, rec, m_acc, ext_v, ext_on = run
    omega_target = 0.0
    t_ext = 0.0
    n_prof = prof_n.size
    n_hr = hyd_rec_idx.size
    n_ea = eng_acc.size
    n_ha = hyd_acc.size
    J = shaft_p[SP_J]
    ratio = shaft_p[SP_RATIO]
    n_u = hyd_u.size
    any_ext = False
    for i in range(ext_on.size):
        if ext_on[i] != 0:
            any_ext = True
    for r in range(n_ticks):
        t = t0 + (k0 + r) * h
        for i in range(n_prof):
            v = interp_profile(prof_t[i], prof_v[i], prof_n[i], t)
            d = prof_dest[i]
            if d == DEST_TARGET_SPEED:
                omega_target = v
            elif d == DEST_EXT_TORQUE:
                t_ext = v
            else:
                hyd_u[d - DEST_HYD_U0] = v
        if any_ext:
            if ext_on[EXT_TARGET_SPEED] != 0:
                omega_target = ext_v[EXT_TARGET_SPEED]
            if ext_on[EXT_EXT_TORQUE] != 0:
                t_ext = ext_v[EXT_EXT_TORQUE]
            for j in range(n_u):
                if ext_on[EXT_HYD_U0 + j] != 0:
                    hyd_u[j] = ext_v[EXT_HYD_U0 + j]
        omega = shaft_state[0]
        rack = governor_step(gov_state, gov_p, omega_target, omega, h)
        soi = soi_fn(eng_tab, omega)
        if any_ext:
            if ext_on[EXT_RACK] != 0:
                rack = ext_v[EXT_RACK]
            if ext_on[EXT_SOI] != 0:
                soi = ext_v[EXT_SOI]
        fuel = rack * flfuel_fn(eng_tab, omega)
        te = eng_fn(eng_state, eng_p, eng_tab, omega, fuel, soi, h, dtheta_max, eng_acc)
        # pump torque reflected to the engine shaft (exact at ratio 1: 1.0 * x == x)
        tp = ratio * hyd_fn(hyd_x, hyd_p, hyd_tab, ratio * omega, hyd_u, h / n_sub, n_sub, hyd_acc)
        if any_ext and ext_on[EXT_PUMP_TORQUE] != 0:
            tp = ratio * ext_v[EXT_PUMP_TORQUE]
        rec[r, RC_T] = t
        rec[r, RC_OMEGA] = omega
        rec[r, RC_OMEGA_TARGET] = omega_target
        rec[r, RC_RACK] = rack
        rec[r, RC_FUEL_KG] = fuel
        rec[r, RC_SOI_RAD] = soi
        rec[r, RC_T_ENG] = te
        rec[r, RC_T_PUMP] = tp
        rec[r, RC_T_EXT] = t_ext
        for j in range(n_hr):
            rec[r, RC_FIXED + j] = hyd_x[hyd_rec_idx[j]]
        for j in range(n_ea):
            rec[r, RC_FIXED + n_hr + j] = eng_acc[j]
        for j in range(n_ha):
            rec[r, RC_FIXED + n_hr + n_ea + j] = hyd_acc[j]
        if not np.isfinite(te):
            return ST_ENGINE_NONFINITE, r
        if eng_status_idx >= 0 and eng_acc[eng_status_idx] != 0.0:
            return ST_ENGINE_STATUS, r
        if not np.isfinite(tp):
            return ST_HYD_NONFINITE, r
        if hyd_status_idx >= 0 and hyd_acc[hyd_status_idx] != 0.0:
            return ST_HYD_STATUS, r
        # energy-consistent update: the kinetic energy changes by exactly the work the components exchanged
        # over the tick at the held speed, J/2 (w1^2 - w0^2) = (Te - Tp - Text) w0 h
        w_net = (te - tp - t_ext) * omega * h
        m_acc[MA_W_ENGINE] += te * omega * h
        m_acc[MA_W_PUMP] += tp * omega * h
        m_acc[MA_W_EXT] += t_ext * omega * h
        omega_new = shaft_speed_after(omega, w_net, J)
        # angular-momentum residual of this update against J dw = (Te - Tp - Text) h (first order, diagnostic)
        m_acc[MA_KE_RESID] += J * (omega_new - omega) - (te - tp - t_ext) * h
        shaft_state[0] = omega_new
        if not (omega_new >= shaft_p[SP_OMEGA_MIN] and omega_new <= shaft_p[SP_OMEGA_MAX]):
            return ST_SHAFT_RANGE, r
    return ST_OK, n_ticks


ticks_inline = njit(inline="always")(_ticks)
"""The loop body, inlined (numba IR level) into :func:`run_ticks` and into the specialisation with fixed kernels
(:mod:`mobilecosim.cosim.native`), whose signature holds arrays and scalars only and can therefore be cached."""


@njit(cache=False)
def run_ticks(
    eng_fn,
    eng_state,
    eng_p,
    eng_tab,
    eng_acc,
    eng_status_idx,
    hyd_fn,
    hyd_x,
    hyd_p,
    hyd_tab,
    hyd_u,
    hyd_acc,
    hyd_status_idx,
    flfuel_fn,
    soi_fn,
    gov_state,
    gov_p,
    shaft_state,
    shaft_p,
    prof_t,
    prof_v,
    prof_n,
    prof_dest,
    t0,
    k0,
    n_ticks,
    h,
    n_sub,
    dtheta_max,
    hyd_rec_idx,
    rec,
    m_acc,
    ext_v,
    ext_on,
):
    """Run ticks k0 .. k0+n_ticks-1 in place on all state arrays; fill ``rec`` rows 0..n_ticks-1.

    ``ext_v``/``ext_on`` (float64 / int64, EXT_HYD_U0 + hyd_u.size entries): held values of external blocks that
    replace the native value of a slot (EXT_*) where ext_on is non-zero; with no flag set the loop does only one
    test per tick more than without the mechanism.
    Returns (status, row) where row is the index of the failing row (or n_ticks when all ran).
    """
    return ticks_inline(
        eng_fn,
        hyd_fn,
        flfuel_fn,
        soi_fn,
        (eng_state, eng_p, eng_tab, eng_acc, eng_status_idx),
        (hyd_x, hyd_p, hyd_tab, hyd_u, hyd_acc, hyd_status_idx),
        (gov_state, gov_p, shaft_state, shaft_p),
        (prof_t, prof_v, prof_n, prof_dest),
        (t0, k0, n_ticks, h, n_sub, dtheta_max, hyd_rec_idx, rec, m_acc, ext_v, ext_on),
    )


@njit(cache=True)
def null_circuit(x, p, tables, omega, u, dt, n_steps, acc):
    """A circuit that takes no torque (engine on the shaft alone, e.g. a dynamometer test)."""
    return 0.0
