"""Pump flow and torque with a physical loss model (paper Eqs. 1, 4, 5), efficiency maps, and the fit of the
loss coefficients to ISO 4409 measurements from a CSV.

Loss model (D = V_max/(2 pi) per radian, x = V_d(alpha)/V_max, dp = p_D - p_in, omega shaft speed; Wilson's
form with McCandlish & Dorey's compressibility term, docs/theory/pump.md):

    Q_th = x D omega                                                   (Eq. 1)
    Q_L  = Cs D dp / mu  +  omega D (Vr + (1+x)/2) eps(p_in, p_D)       (laminar leakage + compressibility)
    eps  = 1 - exp(-(Phi(p_D) - Phi(p_in))) = dp / K_s                  (K_s: secant bulk modulus, fluid.py)
    Q    = Q_th - Q_L = eta_v Q_th                                      (Eq. 4)
    T_th = x D dp
    T_L  = Cv mu D omega + Ch rho D^(5/3) omega^2 + Cf D |dp| + Tc
    T    = T_th + T_L = dp V_d/(2 pi) / eta_hm                           (Eq. 5)

Every coefficient is dimensionless except Tc, and each loss scales with the displacement as the model says
(leakage, viscous and Coulomb torque with D, compressibility with D, hydrodynamic torque with D^(5/3)), so the
same coefficients apply to another pump of similar design. The terms split into speed-dependent ones (the
compressibility loss and the viscous and hydrodynamic torques, which grow with omega) and speed-neutral ones
(laminar leakage, Coulomb torque, constant torque): LOSS_TERMS lists them, :func:`loss_terms` evaluates each.
The model is linear in its coefficients, so fitting it to measured (p, n, x, Q, T) is a linear least-squares
problem (:func:`fit_loss_model`).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from mobilecosim.errors import InputError
from mobilecosim.hydraulics.fluid import bulk_modulus, strain_potential
from mobilecosim.jit import FASTMATH
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

# loss-parameter vector layout used by the kernels
L_D, L_CS, L_VR, L_CV, L_CF, L_CH, L_TC, L_MU, L_RHO, L_PIN = range(10)
L_EL, L_AIR, L_NPOLY, L_PATM, L_PABSMIN, L_D53, L_PHI_IN = range(10, 17)
N_LOSS = 17

# the loss terms: (pump-set key of the coefficient, loss kind, speed dependence). Speed-dependent terms grow with
# the shaft speed at a given pressure and displacement; speed-neutral ones do not.
LOSS_TERMS = {
    "leakage": ("leak_laminar_Cs_1", "flow", "speed-neutral"),
    "compressibility": ("compress_Vr_1", "flow", "speed-dependent"),
    "viscous": ("torque_viscous_Cv_1", "torque", "speed-dependent"),
    "hydrodynamic": ("torque_hydrodynamic_Ch_1", "torque", "speed-dependent"),
    "coulomb": ("torque_coulomb_Cf_1", "torque", "speed-neutral"),
    "constant": ("torque_constant_Nm", "torque", "speed-neutral"),
}


@njit(inline="always")
def strain_complement(p_D, phi_in, El, air, npoly, patm, pmin):
    """e = exp(-I) = 1 - eps [-], I = Phi(p_D) - Phi(p_in) (phi_in = Phi(p_in)), and the bulk modulus E(p_D) [Pa]
    at delivery pressure p_D [Pa], fluid parameters as :func:`~mobilecosim.hydraulics.fluid.bulk_modulus`."""
    E, _ = bulk_modulus(p_D, El, air, npoly, patm, pmin)
    return math.exp(-(strain_potential(p_D, El, air, npoly, patm, pmin) - phi_in)), E


@njit(cache=True, fastmath=FASTMATH)
def compression_strain(p_D, p_in, phi_in, El, air, npoly, patm, pmin):
    """Volume fraction eps [-] lost by oil compressed from the inlet to the delivery pressure (secant bulk
    modulus: eps = (p_D - p_in)/K_s) and d eps/d p_D = exp(-I)/E(p_D) [1/Pa]; phi_in = Phi(p_in)."""
    e, E = strain_complement(p_D, phi_in, El, air, npoly, patm, pmin)
    return 1.0 - e, e / E


@njit(inline="always")
def loss_flows(D, Cs, Vr, inv_mu, dp, x, omega, eps):
    """The two flow losses of the model [m^3/s]: laminar leakage Cs D dp / mu and compressibility
    omega D (Vr + (1+x)/2) eps, for D [m^3/rad], 1/mu [1/(Pa s)], dp = p_D - p_in [Pa], displacement fraction x,
    omega [rad/s] and compression strain eps [-]. Inlined (numba IR) into every caller, the circuit kernel's
    right-hand side included: one copy of the law, the same arithmetic everywhere."""
    return Cs * D * dp * inv_mu, omega * D * (Vr + 0.5 * (1.0 + x)) * eps


@njit(inline="always")
def pump_flow_law(D, Cs, Vr, inv_mu, dp, x, omega, e, E):
    """Outlet flow of the loss model (module docstring) and its derivatives: (Q, dQ/dp_D, dQ/dx, Q_th) [m^3/s,
    m^3/(s Pa), m^3/s, m^3/s], from dp = p_D - p_in [Pa], e = exp(-(Phi(p_D) - Phi(p_in))) = 1 - eps [-] and the
    bulk modulus E(p_D) [Pa] (d eps/d p_D = e / E); other arguments as :func:`loss_flows`. Inlined into the
    circuit kernel and into :func:`pump_flow_s`."""
    eps = 1.0 - e
    q_leak, q_comp = loss_flows(D, Cs, Vr, inv_mu, dp, x, omega, eps)
    q_th = x * D * omega
    q_l = q_leak + q_comp
    dq_l_dp = Cs * D * inv_mu + omega * D * (Vr + 0.5 * (1.0 + x)) * e / E
    dq_l_dx = omega * D * 0.5 * eps
    return q_th - q_l, -dq_l_dp, D * omega - dq_l_dx, q_th


@njit(cache=True, fastmath=FASTMATH)
def pump_flow_s(D, Cs, Vr, mu, p_in, phi_in, El, air, npoly, patm, pmin, x, p_D, omega):
    """Scalar form of :func:`pump_flow` (no array argument) [m^3/s]: :func:`pump_flow_law` at delivery pressure
    p_D [Pa], inlet pressure p_in [Pa] with phi_in = Phi(p_in), viscosity mu [Pa s], fluid parameters El, air,
    npoly, patm, pmin (:func:`~mobilecosim.hydraulics.fluid.bulk_modulus`)."""
    e, E = strain_complement(p_D, phi_in, El, air, npoly, patm, pmin)
    return pump_flow_law(D, Cs, Vr, 1.0 / mu, p_D - p_in, x, omega, e, E)


@njit(cache=True, fastmath=FASTMATH)
def torque_terms_s(D, Cv, Cf, Ch, Tc, mu, rho, D53, p_in, x, p_D, omega):
    """Theoretical torque x D dp and the four loss torques [N m]: viscous, hydrodynamic, Coulomb, constant."""
    dp = p_D - p_in
    return (x * D * dp, Cv * mu * D * abs(omega), Ch * rho * D53 * omega * omega, Cf * D * abs(dp), Tc)


@njit(cache=True, fastmath=FASTMATH)
def pump_torque_s(D, Cv, Cf, Ch, Tc, mu, rho, D53, p_in, x, p_D, omega):
    """Scalar form of :func:`pump_torque`."""
    t_th, t_v, t_h, t_f, t_c = torque_terms_s(D, Cv, Cf, Ch, Tc, mu, rho, D53, p_in, x, p_D, omega)
    return t_th + t_v + t_h + t_f + t_c, t_th


@njit(cache=True)
def pump_flow(lp, x, p_D, omega):
    """Pump outlet flow Q [m^3/s] at displacement fraction x [-], delivery gauge pressure p_D [Pa] and shaft
    speed omega [rad/s]; returns (Q, dQ/dp_D, dQ/dx, Q_th). lp: loss vector of :func:`pack_loss`."""
    return pump_flow_s(
        lp[L_D],
        lp[L_CS],
        lp[L_VR],
        lp[L_MU],
        lp[L_PIN],
        lp[L_PHI_IN],
        lp[L_EL],
        lp[L_AIR],
        lp[L_NPOLY],
        lp[L_PATM],
        lp[L_PABSMIN],
        x,
        p_D,
        omega,
    )


@njit(cache=True)
def pump_torque(lp, x, p_D, omega):
    """Pump shaft torque T [N m] and the theoretical torque x D dp [N m] (Eq. 5: eta_hm = T_th / T)."""
    return pump_torque_s(
        lp[L_D], lp[L_CV], lp[L_CF], lp[L_CH], lp[L_TC], lp[L_MU], lp[L_RHO], lp[L_D53], lp[L_PIN], x, p_D, omega
    )


def loss_terms(lp, x: float, p_D_Pa: float, omega_rad_s: float) -> dict[str, float]:
    """Each loss term of LOSS_TERMS at one operating point: flows [m^3/s] and torques [N m]."""
    D = lp[L_D]
    eps, _ = compression_strain(
        p_D_Pa, lp[L_PIN], lp[L_PHI_IN], lp[L_EL], lp[L_AIR], lp[L_NPOLY], lp[L_PATM], lp[L_PABSMIN]
    )
    _, t_v, t_h, t_f, t_c = torque_terms_s(
        D, lp[L_CV], lp[L_CF], lp[L_CH], lp[L_TC], lp[L_MU], lp[L_RHO], lp[L_D53], lp[L_PIN], x, p_D_Pa, omega_rad_s
    )
    q_leak, q_comp = loss_flows(D, lp[L_CS], lp[L_VR], 1.0 / lp[L_MU], p_D_Pa - lp[L_PIN], x, omega_rad_s, eps)
    return {
        "leakage": q_leak,
        "compressibility": q_comp,
        "viscous": t_v,
        "hydrodynamic": t_h,
        "coulomb": t_f,
        "constant": t_c,
    }


def pack_loss(pump, fluid) -> np.ndarray:
    """Loss-model parameter vector of a PumpParams + FluidParams pair (layout L_* in this module)."""
    lp = np.zeros(N_LOSS)
    lp[L_D] = pump.displacement_max_m3_rev / (2.0 * math.pi)
    lp[L_CS] = pump.leak_laminar_Cs_1
    lp[L_VR] = pump.compress_Vr_1
    lp[L_CV] = pump.torque_viscous_Cv_1
    lp[L_CF] = pump.torque_coulomb_Cf_1
    lp[L_CH] = pump.torque_hydrodynamic_Ch_1
    lp[L_TC] = pump.torque_constant_Nm
    lp[L_MU] = fluid.density_kg_m3 * fluid.kinematic_viscosity_m2_s
    lp[L_RHO] = fluid.density_kg_m3
    lp[L_PIN] = pump.p_inlet_Pa
    lp[L_EL] = fluid.bulk_modulus_liquid_Pa
    lp[L_AIR] = fluid.air_fraction_1
    lp[L_NPOLY] = fluid.polytropic_index_1
    lp[L_PATM] = fluid.p_atm_Pa
    lp[L_PABSMIN] = fluid.p_abs_min_Pa
    lp[L_D53] = lp[L_D] ** (5.0 / 3.0)
    lp[L_PHI_IN] = strain_potential(pump.p_inlet_Pa, lp[L_EL], lp[L_AIR], lp[L_NPOLY], lp[L_PATM], lp[L_PABSMIN])
    return lp


def efficiencies(lp, x, p_D_Pa, speed_rpm):
    """(eta_v, eta_hm, eta_g) at displacement fraction x, delivery pressure [Pa], speed [r/min] (arrays ok)."""
    x, p, n = np.broadcast_arrays(np.asarray(x, float), np.asarray(p_D_Pa, float), np.asarray(speed_rpm, float))
    ev = np.empty(x.shape)
    eh = np.empty(x.shape)
    for i in np.ndindex(x.shape):
        w = n[i] * RPM_RAD_S
        q, _, _, q_th = pump_flow(lp, x[i], p[i], w)
        T, T_th = pump_torque(lp, x[i], p[i], w)
        ev[i] = q / q_th
        eh[i] = T_th / T
    return ev, eh, ev * eh


def efficiency_maps(lp, x_fracs=(0.5, 1.0), p_bar=None, speed_rpm=None):
    """Overall-efficiency maps for the paper's Figs. 11-12: dict x -> (p_bar grid, speed grid, eta_g, eta_v,
    eta_hm), with eta_g normalised by its maximum over the map in ``eta_g_norm``."""
    p_bar = np.linspace(20, 280, 27) if p_bar is None else np.asarray(p_bar, float)
    speed_rpm = np.linspace(850, 2300, 30) if speed_rpm is None else np.asarray(speed_rpm, float)
    Pg, Ng = np.meshgrid(p_bar, speed_rpm, indexing="ij")
    out = {}
    for x in x_fracs:
        ev, eh, eg = efficiencies(lp, x, Pg * BAR_PA, Ng)
        out[float(x)] = {
            "p_bar": Pg,
            "speed_rpm": Ng,
            "eta_v": ev,
            "eta_hm": eh,
            "eta_g": eg,
            "eta_g_norm": eg / eg.max(),
        }
    return out


# ---- ISO 4409 data: read and fit ---------------------------------------------------------------------------
ISO_COLUMNS = ("p_bar", "speed_rpm", "displacement_frac", "flow_l_min", "torque_Nm")


@dataclass(frozen=True)
class LossFit:
    """Loss coefficients fitted to ISO 4409 data and the residuals of the fit."""

    Cs: float
    Vr: float
    Cv: float
    Cf: float
    Ch: float
    Tc_Nm: float
    flow_rms_residual_l_min: float
    flow_max_residual_l_min: float
    torque_rms_residual_Nm: float
    torque_max_residual_Nm: float
    n_points: int


def read_iso4409_csv(path) -> dict[str, np.ndarray]:
    """Read measured pump data: columns p_bar, speed_rpm, displacement_frac, flow_l_min, torque_Nm.

    Raises InputError naming the file, line and column of a missing column or a bad entry."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read ISO 4409 CSV {path}: {exc}") from None
    rows = list(csv.DictReader(text.splitlines()))
    if not rows:
        raise InputError(f"ISO 4409 CSV {path}: no data rows (need columns {', '.join(ISO_COLUMNS)})")
    missing = [c for c in ISO_COLUMNS if c not in rows[0]]
    if missing:
        raise InputError(f"ISO 4409 CSV {path}: missing column(s) {', '.join(missing)}; need {', '.join(ISO_COLUMNS)}")
    out = {c: np.empty(len(rows)) for c in ISO_COLUMNS}
    lims = {
        "p_bar": (0.0, 1000.0),
        "speed_rpm": (1.0, 10000.0),
        "displacement_frac": (0.0, 1.0),
        "flow_l_min": (-1e4, 1e4),
        "torque_Nm": (-1e5, 1e5),
    }
    for i, r in enumerate(rows):
        for c in ISO_COLUMNS:
            raw = r.get(c)
            try:
                v = float(raw)
            except (TypeError, ValueError):
                raise InputError(f"ISO 4409 CSV {path} line {i + 2}: column {c}={raw!r} is not a number") from None
            lo, hi = lims[c]
            if not (math.isfinite(v) and lo <= v <= hi):
                raise InputError(f"ISO 4409 CSV {path} line {i + 2}: column {c}={raw!r} out of range [{lo:g}, {hi:g}]")
            out[c][i] = v
    if len(rows) < 8:
        raise InputError(f"ISO 4409 CSV {path}: {len(rows)} rows, need at least 8 to fit 6 coefficients")
    return out


def fit_loss_model(data: dict[str, np.ndarray], pump, fluid) -> LossFit:
    """Fit Cs, Vr, Cv, Cf, Ch, Tc to measured data (dict as from :func:`read_iso4409_csv`, inlet at p_inlet).

    Flow:  Q_th - Q = Cs (D dp/mu) + omega D (Vr + (1+x)/2) eps  -> linear in (Cs, Vr) after moving the known
    (1+x)/2 part to the left (eps: compression strain of :func:`compression_strain`). Torque:
    T - x D dp = Cv mu D omega + Cf D |dp| + Ch rho D^(5/3) omega^2 + Tc.
    Non-negative least squares (scipy.optimize.nnls) on each, columns scaled to unit norm."""
    from scipy.optimize import nnls

    lp = pack_loss(pump, fluid)
    D, mu, rho = lp[L_D], lp[L_MU], lp[L_RHO]
    p = data["p_bar"] * BAR_PA
    dp = p - lp[L_PIN]
    w = data["speed_rpm"] * RPM_RAD_S
    x = data["displacement_frac"]
    Q = data["flow_l_min"] * L_MIN_M3_S
    T = data["torque_Nm"]
    eps = np.array(
        [
            compression_strain(v, lp[L_PIN], lp[L_PHI_IN], lp[L_EL], lp[L_AIR], lp[L_NPOLY], lp[L_PATM], lp[L_PABSMIN])[
                0
            ]
            for v in p
        ]
    )
    yq = x * D * w - Q - w * D * 0.5 * (1.0 + x) * eps
    Xq = np.column_stack([D * dp / mu, w * D * eps])
    sq = np.linalg.norm(Xq, axis=0)
    sq[sq == 0] = 1.0
    cq, _ = nnls(Xq / sq, yq)
    cq /= sq
    yt = T - x * D * dp
    Xt = np.column_stack([mu * D * w, D * np.abs(dp), rho * D ** (5 / 3) * w * w, np.ones_like(w)])
    st = np.linalg.norm(Xt, axis=0)
    ct, _ = nnls(Xt / st, yt)
    ct /= st
    rq = (Xq @ cq - yq) / L_MIN_M3_S
    rt = Xt @ ct - yt
    return LossFit(
        float(cq[0]),
        float(cq[1]),
        float(ct[0]),
        float(ct[1]),
        float(ct[2]),
        float(ct[3]),
        float(np.sqrt(np.mean(rq**2))),
        float(np.max(np.abs(rq))),
        float(np.sqrt(np.mean(rt**2))),
        float(np.max(np.abs(rt))),
        len(p),
    )


def synthetic_iso4409(lp, p_bar, speed_rpm, x_frac):
    """ISO 4409-style table (dict of columns) evaluated from a loss-parameter vector on a grid (for tests and
    examples; no noise added here)."""
    Pg, Ng, Xg = (
        a.ravel()
        for a in np.meshgrid(
            np.asarray(p_bar, float), np.asarray(speed_rpm, float), np.asarray(x_frac, float), indexing="ij"
        )
    )
    q = np.empty(Pg.size)
    t = np.empty(Pg.size)
    for i in range(Pg.size):
        w = Ng[i] * RPM_RAD_S
        q[i] = pump_flow(lp, Xg[i], Pg[i] * BAR_PA, w)[0] / L_MIN_M3_S
        t[i] = pump_torque(lp, Xg[i], Pg[i] * BAR_PA, w)[0]
    return {"p_bar": Pg, "speed_rpm": Ng, "displacement_frac": Xg, "flow_l_min": q, "torque_Nm": t}
