"""Barrel torque on the swash plate (paper Eq. 3) as a black-box surface p_act(p_D, alpha, n).

Two parts:

* a piston-level model of the rotating group (:func:`barrel_torque`): one piston chamber integrated over a
  revolution through the valve-plate kidneys and relief grooves (chamber pressure ODE, implicit Euler in the
  shaft angle), the swash moment of the piston pressure forces, the piston inertia moment and the bias spring.
  It produces the "measurements" the black box is fitted to, as the paper measured p_act on a test bench;
* the black-box surface itself (:func:`fit_pact_surface`, :func:`pact_eval`): a tensor polynomial

      p_act = sum_{i<=dp, j<=da, k<=dn} c_ijk (p_D/p_ref)^i (alpha/alpha_max)^j (n/n_ref)^k        [Pa]

  fitted by linear least squares, to the piston model or to measured data from a CSV (columns ``p_D_bar``,
  ``alpha_frac``, ``speed_rpm``, ``p_act_bar``). The coefficients are shipped in the pump parameter set.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from mobilecosim.errors import InputError
from mobilecosim.hydraulics.fluid import bulk_modulus, orifice
from mobilecosim.jit import FASTMATH
from mobilecosim.units import BAR_PA, RPM_RAD_S

PIVOT_STEPS_PER_REV = 1440  # shaft-angle steps per revolution of the piston model (0.25 deg; convergence in tests)
REVOLUTIONS = 3  # revolutions integrated; the last one is averaged (periodic state reached after ~1)
NEWTON_ITERS = 100  # max safeguarded-Newton iterations of the implicit chamber step
NEWTON_TOL_PA = 1e-2  # Newton tolerance on the chamber pressure [Pa]
BRACKET_PA = 1e7  # upper bracket margin of the chamber pressure solve [Pa]


@njit(cache=True)
def _port_areas(phi, delta, theta_d, a_groove, a_port):
    """Delivery and suction opening areas [m^2] at shaft angle phi (0 = BDC, max chamber volume)."""
    two_pi = 2.0 * math.pi
    ph = (phi + delta) % two_pi
    a_d = 0.0
    a_s = 0.0
    if ph < math.pi:  # delivery half
        if ph < theta_d:
            a_d = a_groove  # relief groove ahead of the kidney (pre-compression)
        elif ph <= math.pi - theta_d:
            a_d = a_port
        else:
            a_d = a_port * (math.pi - ph) / theta_d  # kidney closes toward TDC
    else:  # suction half
        ps = ph - math.pi
        if ps < theta_d:
            a_s = a_groove
        elif ps <= math.pi - theta_d:
            a_s = a_port
        else:
            a_s = a_port * (math.pi - ps) / theta_d
    return a_d, a_s


@njit(cache=True)
def barrel_torque(p_D, p_in, alpha, omega, geo, fluid):
    """Mean torque on the swash plate [N m] (positive = stroking) from the piston-level model.

    p_D, p_in: delivery and inlet gauge pressures [Pa]; alpha [rad]; omega shaft speed [rad/s];
    geo = [N, A_p, R, V_dead, m_piston, index, theta_d, A_groove, A_port, T_bias, k_bias, alpha_max, Cd];
    fluid = [rho, E_l, air, n_poly, p_atm, p_abs_min, dp_tr].
    Returns (T_total, T_pressure, T_inertia, T_spring).
    """
    N = geo[0]
    A_p = geo[1]
    R = geo[2]
    V0 = geo[3]
    m_p = geo[4]
    delta = geo[5]
    theta_d = geo[6]
    a_groove = geo[7]
    a_port = geo[8]
    T_bias = geo[9]
    k_bias = geo[10]
    alpha_max = geo[11]
    cd = geo[12]
    rho = fluid[0]
    K = cd * math.sqrt(2.0 / rho)
    dp_tr = fluid[6]
    ta = math.tan(alpha)
    c2 = math.cos(alpha) ** 2
    nst = PIVOT_STEPS_PER_REV
    dphi = 2.0 * math.pi / nst
    p = p_in
    moment = 0.0
    for rev in range(REVOLUTIONS):
        for k in range(nst):
            phi1 = (k + 1) * dphi
            V = V0 + A_p * R * ta * (1.0 + math.cos(phi1))
            dVdphi = -A_p * R * ta * math.sin(phi1)
            a_d, a_s = _port_areas(phi1, delta, theta_d, a_groove, a_port)
            # implicit Euler in phi: r(p1) = p1 - p0 - dphi * E(p1)/V * (-dV/dphi - (Q_d + Q_s)/omega) = 0,
            # Newton safeguarded by bisection on a bracket (the orifice law is steep near dp = 0)
            p0 = p
            lo = fluid[5] - fluid[4]
            hi = 4.0 * max(p_D, p0, p_in) + BRACKET_PA
            p1 = p
            for it in range(NEWTON_ITERS):
                E, dE = bulk_modulus(p1, fluid[1], fluid[2], fluid[3], fluid[4], fluid[5])
                qd, dqd, _ = orifice(K, a_d, p1 - p_D, dp_tr)
                qs, dqs, _ = orifice(K, a_s, p1 - p_in, dp_tr)
                g = -dVdphi - (qd + qs) / omega
                r = p1 - p0 - dphi * E / V * g
                if r > 0.0:
                    hi = p1
                else:
                    lo = p1
                dr = 1.0 - dphi / V * (dE * g - E * (dqd + dqs) / omega)
                pn = p1 - r / dr if dr > 0.0 else 0.5 * (lo + hi)
                if pn <= lo or pn >= hi:
                    pn = 0.5 * (lo + hi)
                if abs(pn - p1) < NEWTON_TOL_PA or hi - lo < NEWTON_TOL_PA:
                    p1 = pn
                    break
                p1 = pn
            p = p1
            if rev == REVOLUTIONS - 1:
                moment += p * math.cos(phi1) * dphi
    T_press = N * A_p * R / c2 * moment / (2.0 * math.pi)
    # reciprocating piston inertia: axial acceleration R tan(a) w^2 cos(phi); mean moment over a revolution
    T_inert = -N * m_p * R * R * omega * omega * ta / (2.0 * c2)
    T_spring = T_bias + k_bias * (alpha_max - alpha)
    return T_press + T_inert + T_spring, T_press, T_inert, T_spring


def _geo_fluid(pump, fluid, dp_tr_Pa, cd):
    A_p = math.pi * pump.piston_diameter_m**2 / 4.0
    geo = np.array(
        [
            pump.pistons_1,
            A_p,
            pump.pitch_radius_m,
            pump.piston_dead_volume_m3,
            pump.piston_mass_kg,
            pump.valve_plate_index_rad,
            pump.valve_plate_dead_angle_rad,
            pump.relief_groove_area_m2,
            pump.port_area_m2,
            pump.bias_spring_torque_Nm,
            pump.bias_spring_rate_Nm_rad,
            pump.alpha_max_rad,
            cd,
        ],
        dtype=np.float64,
    )
    fl = np.array(
        [
            fluid.density_kg_m3,
            fluid.bulk_modulus_liquid_Pa,
            fluid.air_fraction_1,
            fluid.polytropic_index_1,
            fluid.p_atm_Pa,
            fluid.p_abs_min_Pa,
            dp_tr_Pa,
        ],
        dtype=np.float64,
    )
    return geo, fl


def piston_model_pact(pump, fluid, p_D_Pa, alpha_frac, speed_rpm, *, dp_tr_Pa=1e4, cd=0.7):
    """p_act [Pa] holding the swash plate at rest (Eq. 2 with alpha'' = alpha' = 0) from the piston model.

    pump: PumpParams; fluid: FluidParams; p_D_Pa [Pa], alpha_frac = alpha/alpha_max [-], speed_rpm [r/min]
    (arrays broadcast). p_act = T_barrel / (A_act d_act)."""
    geo, fl = _geo_fluid(pump, fluid, dp_tr_Pa, cd)
    pD, af, n = np.broadcast_arrays(
        np.asarray(p_D_Pa, float), np.asarray(alpha_frac, float), np.asarray(speed_rpm, float)
    )
    out = np.empty(pD.shape)
    lever = pump.actuator_area_m2 * pump.actuator_arm_m
    for idx in np.ndindex(pD.shape):
        T = barrel_torque(pD[idx], pump.p_inlet_Pa, af[idx] * pump.alpha_max_rad, n[idx] * RPM_RAD_S, geo, fl)[0]
        out[idx] = T / lever
    return out


# ---- black-box surface ------------------------------------------------------------------------------------


def _design(P, A, N, degrees):
    dp, da, dn = degrees
    cols = []
    for i in range(dp + 1):
        for j in range(da + 1):
            for k in range(dn + 1):
                cols.append(P**i * A**j * N**k)
    return np.column_stack(cols)


@dataclass(frozen=True)
class PactFit:
    """Fitted p_act surface: degrees (p_D, alpha, n), scales, coefficients [Pa] and residuals of the fit."""

    degrees: tuple[int, int, int]
    p_ref_Pa: float
    n_ref_rpm: float
    coeffs_Pa: np.ndarray
    rms_residual_Pa: float
    max_residual_Pa: float
    n_points: int

    def __call__(self, p_D_Pa, alpha_frac, speed_rpm):
        """p_act [Pa] of the surface at p_D [Pa], alpha/alpha_max [-], speed [r/min]."""
        P, A, N = np.broadcast_arrays(
            np.asarray(p_D_Pa, float) / self.p_ref_Pa,
            np.asarray(alpha_frac, float),
            np.asarray(speed_rpm, float) / self.n_ref_rpm,
        )
        return (_design(P.ravel(), A.ravel(), N.ravel(), self.degrees) @ self.coeffs_Pa).reshape(P.shape)


def fit_pact_surface(
    p_D_Pa, alpha_frac, speed_rpm, p_act_Pa, *, degrees=(2, 2, 2), p_ref_Pa=1e7, n_ref_rpm=2000.0
) -> PactFit:
    """Least-squares tensor-polynomial fit of p_act [Pa] over (p_D [Pa], alpha/alpha_max, speed [r/min])."""
    P = np.asarray(p_D_Pa, float).ravel() / p_ref_Pa
    A = np.asarray(alpha_frac, float).ravel()
    N = np.asarray(speed_rpm, float).ravel() / n_ref_rpm
    y = np.asarray(p_act_Pa, float).ravel()
    X = _design(P, A, N, degrees)
    if len(y) < X.shape[1]:
        raise InputError(f"p_act fit needs at least {X.shape[1]} points for degrees {degrees}, got {len(y)}")
    c, *_ = np.linalg.lstsq(X, y, rcond=None)
    res = X @ c - y
    return PactFit(
        tuple(int(d) for d in degrees),
        float(p_ref_Pa),
        float(n_ref_rpm),
        c,
        float(np.sqrt(np.mean(res**2))),
        float(np.max(np.abs(res))),
        len(y),
    )


def piston_model_grid(pump, fluid, *, n_p=8, n_a=6, n_n=5):
    """The data grid the shipped surface is fitted to: p_D 20-300 bar, alpha/alpha_max 0.1-1,
    speed over the map range of the pump set. Returns (p_D_Pa, alpha_frac, speed_rpm, p_act_Pa), flat."""
    pD = np.linspace(20e5, 300e5, n_p)
    af = np.linspace(0.1, 1.0, n_a)
    n = np.linspace(pump.speed_min_rpm, pump.speed_max_rpm, n_n)
    G = np.meshgrid(pD, af, n, indexing="ij")
    pact = piston_model_pact(pump, fluid, *G)
    return G[0].ravel(), G[1].ravel(), G[2].ravel(), pact.ravel()


def fit_from_piston_model(pump, fluid, degrees=(2, 2, 2)) -> tuple[PactFit, tuple]:
    """Fit the surface to the piston-model grid; returns the fit and the data."""
    data = piston_model_grid(pump, fluid)
    return fit_pact_surface(
        *data, degrees=degrees, p_ref_Pa=pump.pact_fit_p_ref_Pa, n_ref_rpm=pump.pact_fit_n_ref_rpm
    ), data


_PACT_COLUMNS = ("p_D_bar", "alpha_frac", "speed_rpm", "p_act_bar")


def read_pact_csv(path) -> tuple[np.ndarray, ...]:
    """Measured actuator pressures from a CSV with columns p_D_bar, alpha_frac, speed_rpm, p_act_bar.
    Raises InputError naming the row and column of any bad entry."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read p_act CSV {path}: {exc}") from None
    rows = list(csv.DictReader(text.splitlines()))
    if not rows or any(c not in rows[0] for c in _PACT_COLUMNS):
        raise InputError(f"p_act CSV {path}: needs columns {', '.join(_PACT_COLUMNS)}")
    cols = {c: [] for c in _PACT_COLUMNS}
    for i, r in enumerate(rows, start=2):
        for c in _PACT_COLUMNS:
            try:
                v = float(r[c])
            except (TypeError, ValueError):
                raise InputError(f"p_act CSV {path} line {i}: column {c}={r[c]!r} is not a number") from None
            if not math.isfinite(v):
                raise InputError(f"p_act CSV {path} line {i}: column {c}={r[c]!r} is not finite")
            cols[c].append(v)
    return (
        np.array(cols["p_D_bar"]) * BAR_PA,
        np.array(cols["alpha_frac"]),
        np.array(cols["speed_rpm"]),
        np.array(cols["p_act_bar"]) * BAR_PA,
    )


# ---- compiled evaluation (used by the circuit kernel) -------------------------------------------------------
# table layout: [dp, da, dn, p_ref_Pa, omega_ref_rad_s, alpha_max_rad, c_000, c_001, ...]
TAB_DP, TAB_DA, TAB_DN, TAB_PREF, TAB_WREF, TAB_AMAX, TAB_C0 = 0, 1, 2, 3, 4, 5, 6


def pack_table(degrees, p_ref_Pa, n_ref_rpm, alpha_max_rad, coeffs_Pa) -> np.ndarray:
    """Pack a p_act surface into the float64 table the kernels read."""
    return np.concatenate(
        [
            [degrees[0], degrees[1], degrees[2], p_ref_Pa, n_ref_rpm * RPM_RAD_S, alpha_max_rad],
            np.asarray(coeffs_Pa, float),
        ]
    ).astype(np.float64)


@njit(inline="always")
def pact_poly(arr, idx, P, A, N, dp, da, dn):
    """Tensor polynomial sum_ijk c_ijk P^i A^j N^k with coefficients arr[idx:] (k fastest), and its derivatives in
    the scaled P and A. Shared by :func:`pact_eval_at` and the circuit kernel (inlined: with literal degrees the
    loops unroll)."""
    val = 0.0
    dP = 0.0
    dA = 0.0
    Pi = 1.0
    dPi = 0.0
    for i in range(dp + 1):
        Aj = 1.0
        dAj = 0.0
        for j in range(da + 1):
            s = 0.0
            Nk = 1.0
            for k in range(dn + 1):
                s += arr[idx] * Nk
                Nk *= N
                idx += 1
            val += s * Pi * Aj
            dP += s * dPi * Aj
            dA += s * Pi * dAj
            dAj = dAj * A + Aj
            Aj *= A
        dPi = dPi * P + Pi
        Pi *= P
    return val, dP, dA


@njit(cache=True, fastmath=FASTMATH)
def pact_eval_at(tab, off, p_D, alpha, omega):
    """p_act [Pa] of the surface packed at tab[off:], and its derivatives d/dp_D [-] and d/dalpha [Pa/rad]."""
    dp = int(tab[off])
    da = int(tab[off + 1])
    dn = int(tab[off + 2])
    P = p_D / tab[off + 3]
    A = alpha / tab[off + 5]
    N = omega / tab[off + 4]
    val, dP, dA = pact_poly(tab, off + TAB_C0, P, A, N, dp, da, dn)
    return val, dP / tab[off + 3], dA / tab[off + 5]


@njit(cache=True)
def pact_eval(tab, p_D, alpha, omega):
    """p_act [Pa] of the packed surface and its derivatives d/dp_D [-] and d/dalpha [Pa/rad]."""
    return pact_eval_at(tab, 0, p_D, alpha, omega)
