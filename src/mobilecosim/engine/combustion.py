"""Hardenberg-Hase ignition delay and Watson premixed + diffusion fuel burned fraction.

Ignition delay (Hardenberg & Hase 1979; Heywood 1988, eq. 10.37), the two exponential factors multiply::

    tau_id [deg CA] = (0.36 + 0.22 Sp) exp[ E_A (1/(R T) - 1/17190) (21.2 / (p - 12.4))^0.63 ],
    E_A = 618840 / (CN + 25) J/mol, p in bar, T in K, Sp in m/s.

Watson burned fraction (Watson, Pilley & Marzouk 1980; Heywood 1988, eq. 14.43-14.44)::

    x_b(t') = beta f1(t') + (1 - beta) f2(t'),   t' = (theta - theta_ign) / dtheta_comb in [0, 1]
    beta = 1 - a phi^b / tau_id^c   (tau_id in ms; clamped to [0, 1])
    f1 = 1 - (1 - t'^K1)^K2,   K1 = 2 + k1c (tau_id N)^k1e,  K2 = 5000
    f2 = 1 - exp(-K3 t'^K4),   K3 = k3c / phi^k3e,  K4 = k4c K3^k4e

x_b is normalised by x_b(1) so that all of the injected fuel burns by t' = 1.

Combustion duration (Woschni & Anisits 1974, SAE 740086; the form restated by Merker et al. 2006 and Ghojel 2010),
with the reference taken at phi = 1 and the reference speed n_ref::

    dtheta_comb = dtheta_ref phi^a (n / n_ref)^b,   a = 0.6, b = 0.5

(Woschni & Anisits write (lambda_ref / lambda)^0.6 with lambda = 1/phi the air excess ratio.)

Combustion efficiency near the smoke limit (a what-if, off in the shipped engines: docs/theory/engine.md)::

    eta_c = 1 - s (1 - eta_lambda(lambda)),   eta_lambda = clip(-4.18 + 8.87 lambda - 5.14 lambda^2 + lambda^3, 0, 1)

eta_lambda is Blair's (1996, Design and Simulation of Two-Stroke Engines, SAE R-161, pp. 303-305) heat-release factor
of compression-ignition engines (1 at lambda >= 2, 0.83 at lambda 1.25); s = ``smoke_loss_scale_1`` scales its loss.
s = 0 is complete combustion; s = 0.216 gives Heywood's (1988, sect. 3.5.5) typical Diesel combustion efficiency of
98 % at lambda 1.4. The heat released per kg of fuel burned is eta_c LHV, latched per cylinder and cycle at SOI.
"""

import math

from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.units import BAR_PA

R_MOLAR_J_MOL_K = 8.3143  # gas constant as written in the correlation [J/(mol K)] (Heywood eq. 10.37)
HH_SP_CONST = 0.36  # Hardenberg-Hase: constant term [deg CA]
HH_SP_COEF = 0.22  # Hardenberg-Hase: mean-piston-speed coefficient [deg CA s/m]
HH_EA_NUM_J_MOL = 618840.0  # Hardenberg-Hase: E_A = 618840/(CN+25) [J/mol]
HH_CN_OFFSET = 25.0  # Hardenberg-Hase: cetane-number offset [-]
HH_T_REF_K = 17190.0  # Hardenberg-Hase: 1/17190 term [K]
HH_P_NUM_BAR = 21.2  # Hardenberg-Hase: pressure numerator [bar]
HH_P_OFFSET_BAR = 12.4  # Hardenberg-Hase: pressure offset [bar]
HH_P_EXP = 0.63  # Hardenberg-Hase: pressure exponent [-]
HH_P_MIN_MARGIN_BAR = 1.0  # keep p - 12.4 bar >= this margin (correlation undefined below 12.4 bar); ours
# Blair (1996) CI eta_lambda = c0 + c1 lambda + c2 lambda^2 + c3 lambda^3 (the cubic through his stated values)
BLAIR_CI_C0 = -4.18
BLAIR_CI_C1 = 8.87
BLAIR_CI_C2 = -5.14
BLAIR_CI_C3 = 1.0


@njit(cache=True, error_model="numpy")
def ignition_delay_deg(p_Pa, T_K, mean_piston_speed_m_s, cetane_number):
    """Hardenberg-Hase ignition delay [deg CA] at cylinder pressure p [Pa] and temperature T [K] at SOI."""
    p_bar = p_Pa / BAR_PA
    dp = p_bar - HH_P_OFFSET_BAR
    if dp < HH_P_MIN_MARGIN_BAR:
        dp = HH_P_MIN_MARGIN_BAR
    ea = HH_EA_NUM_J_MOL / (cetane_number + HH_CN_OFFSET)
    arg = ea * (1.0 / (R_MOLAR_J_MOL_K * T_K) - 1.0 / HH_T_REF_K) * (HH_P_NUM_BAR / dp) ** HH_P_EXP
    return (HH_SP_CONST + HH_SP_COEF * mean_piston_speed_m_s) * math.exp(arg)


@njit(cache=True, error_model="numpy")
def watson_constants(tau_id_ms, phi, speed_rpm, a, b, c, k1c, k1e, k3c, k3e, k4c, k4e):
    """Watson shape constants (beta, K1, K3, K4) from the delay [ms], equivalence ratio [-] and speed [r/min]."""
    beta = 1.0 - a * phi**b / tau_id_ms**c
    if beta < 0.0:
        beta = 0.0
    elif beta > 1.0:
        beta = 1.0
    k1 = 2.0 + k1c * (tau_id_ms * speed_rpm) ** k1e
    k3 = k3c / phi**k3e
    k4 = k4c * k3**k4e
    return beta, k1, k3, k4


@njit(cache=True, inline="always", error_model="numpy")
def watson_fraction_raw(tp, beta, k1, k2, k3, k4):
    """Un-normalised Watson burned fraction at normalised time t' (clamped to [0, 1])."""
    if tp <= 0.0:
        return 0.0
    if tp > 1.0:
        tp = 1.0
    ln_tp = math.log(tp)
    # beta clamps to exactly 0 (all-diffusion burn, the usual case at full load) or 1; the vanishing term is then
    # skipped: 0 * f + g == g exactly for the finite f in [0, 1], so the result is bit-identical
    f1 = 0.0
    if beta != 0.0:
        u = math.exp(k1 * ln_tp)
        f1 = 1.0 - math.exp(k2 * math.log1p(-u)) if u < 1.0 else 1.0
    f2 = 0.0
    if beta != 1.0:
        f2 = 1.0 - math.exp(-k3 * math.exp(k4 * ln_tp))
    return beta * f1 + (1.0 - beta) * f2


@njit(cache=True, inline="always", error_model="numpy")
def burn_duration(dtheta_ref, phi, speed_ratio, phi_exp, speed_exp):
    """Woschni-Anisits combustion duration [unit of ``dtheta_ref``] at equivalence ratio ``phi`` [-] and
    ``speed_ratio`` = n / n_ref [-]: dtheta_ref phi^phi_exp speed_ratio^speed_exp (evaluated once per cycle)."""
    return dtheta_ref * math.exp(phi_exp * math.log(phi) + speed_exp * math.log(speed_ratio))


@njit(cache=True, inline="always", error_model="numpy")
def combustion_efficiency(phi, loss_scale):
    """Fraction of the fuel's heating value released [-] at equivalence ratio ``phi`` (0 < phi <= 1) [-]:
    1 - loss_scale (1 - eta_lambda(1/phi)) with Blair's CI eta_lambda clamped to [0, 1]. Exactly 1 when
    ``loss_scale`` is 0 (the shipped engines), so the result is then bit-identical to complete combustion."""
    if loss_scale == 0.0:
        return 1.0
    lam = 1.0 / phi
    eta = BLAIR_CI_C0 + lam * (BLAIR_CI_C1 + lam * (BLAIR_CI_C2 + lam * BLAIR_CI_C3))
    if eta > 1.0:
        eta = 1.0
    elif eta < 0.0:
        eta = 0.0
    return 1.0 - loss_scale * (1.0 - eta)
