"""Quasi-steady compressible orifice flow and poppet-valve lift / discharge laws (Heywood 1988, app. C, sec. 6.3).

    mdot = Cd A p0 / sqrt(R T0) * Psi(pr, gamma),   pr = p_down / p_up
    Psi  = sqrt(2 gamma/(gamma-1) (pr^(2/gamma) - pr^((gamma+1)/gamma)))        pr >= pr_crit
    Psi  = sqrt(gamma) (2/(gamma+1))^((gamma+1)/(2(gamma-1)))                    pr <  pr_crit (choked)

Near pr -> 1 the square-root law has an infinite slope; below a pressure difference ``dp_lam`` the flow is taken
linear in the pressure difference (laminar transition) and continuous with the orifice law at ``dp_lam``.
Reverse flow: the roles of up- and downstream swap and the sign of mdot changes.
"""

import math

from numba import njit


PR_NEVER_CHOKED = 0.6   # pressure ratio above which no gas with gamma >= 1.1 is choked ((2/2.1)^11 = 0.585)


@njit(cache=True, inline="always", error_model="numpy")
def _psi2(pr, gamma):
    """Square of the flow function for a subcritical pressure ratio: with a = pr^(1/gamma),
    pr^(2/gamma) - pr^((gamma+1)/gamma) = a^2 - pr a (one exp and one log)."""
    return _psi2_lnr(pr, math.log(pr), gamma, 1.0 / (gamma * (gamma - 1.0)))


@njit(cache=True, inline="always", error_model="numpy")
def _psi2_lnr(pr, ln_pr, gamma, r):
    """:func:`_psi2` with the logarithm of the pressure ratio (``ln_pr = log(pr)``) and r = 1 / (gamma (gamma - 1))
    already known: 1/gamma = (gamma - 1) r and gamma/(gamma - 1) = gamma^2 r (no division)."""
    a = math.exp(ln_pr * ((gamma - 1.0) * r))
    v = 2.0 * gamma * gamma * r * (a * a - pr * a)
    return v if v > 0.0 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def orifice_mass_flow(cda_m2, p_up_Pa, T_up_K, R_up, gamma_up, p_down_Pa, dp_lam_Pa):
    """Mass flow [kg/s] from 'up' to 'down' through an orifice of effective area ``cda_m2`` [m^2].

    ``p_up_Pa`` [Pa], ``T_up_K`` [K], ``R_up`` [J/(kg K)] and ``gamma_up`` [-] describe the upstream gas; returns a
    flow >= 0, and 0 when p_up <= p_down. Reverse flow is handled by the caller, which orders the two sides by
    pressure and passes the properties of the higher-pressure side (``mobilecosim.engine.kernel._exchange``).
    """
    return orifice_mass_flow_rho(cda_m2, p_up_Pa, p_up_Pa / (R_up * T_up_K), gamma_up, p_down_Pa, dp_lam_Pa)


@njit(cache=True, inline="always", error_model="numpy")
def orifice_mass_flow_rho(cda_m2, p_up_Pa, rho_up_kg_m3, gamma_up, p_down_Pa, dp_lam_Pa):
    """:func:`orifice_mass_flow` with the upstream density ``rho_up_kg_m3`` = p_up / (R T_up) [kg/m^3] in place of
    R and T: Cd A p0 / sqrt(R T0) = Cd A sqrt(p0 rho0). The kernel knows rho = m / V of every volume, which saves
    a division per orifice. One more division serves both 1/p_up and 1/(gamma (gamma - 1)): q = 1 / (p_up gamma
    (gamma - 1)), 1/p_up = gamma (gamma - 1) q, 1/(gamma (gamma - 1)) = p_up q."""
    dp = p_up_Pa - p_down_Pa
    if cda_m2 <= 0.0 or dp <= 0.0:
        return 0.0
    g = gamma_up
    gg1 = g * (g - 1.0)
    q = 1.0 / (p_up_Pa * gg1)
    inv_p_up = gg1 * q
    r = p_up_Pa * q
    if dp < dp_lam_Pa:
        s = dp / dp_lam_Pa
        pr = 1.0 - dp_lam_Pa * inv_p_up
        psi2 = _psi2_lnr(pr, math.log(pr), g, r) * s * s
    else:
        pr = p_down_Pa * inv_p_up
        ln_pr = math.log(pr)
        if pr > PR_NEVER_CHOKED:
            psi2 = _psi2_lnr(pr, ln_pr, g, r)
        else:
            ln_c = math.log(2.0 / (g + 1.0))
            if ln_pr < g * g * r * ln_c:                       # g/(g-1) = g^2 r
                psi2 = g * math.exp((g + 1.0) * g * r * ln_c)  # (g+1)/(g-1) = (g+1) g r
            else:
                psi2 = _psi2_lnr(pr, ln_pr, g, r)     # the same log(pr), computed once
    # Cd A p0 / sqrt(R T0) * Psi = Cd A sqrt(p0 rho0 Psi^2), a single square root
    return cda_m2 * math.sqrt(p_up_Pa * rho_up_kg_m3 * psi2)


@njit(cache=True, error_model="numpy")
def valve_lift(angle_since_open_rad, duration_rad, max_lift_m):
    """Valve lift [m]: L_max sin^2(pi * angle / duration) for 0 <= angle <= duration, else 0."""
    if angle_since_open_rad <= 0.0 or angle_since_open_rad >= duration_rad:
        return 0.0
    s = math.sin(math.pi * angle_since_open_rad / duration_rad)
    return max_lift_m * s * s


@njit(cache=True, inline="always", error_model="numpy")
def valve_effective_area(lift_m, diameter_m, cd_low, cd_ld025):
    """Effective flow area Cd * pi D L [m^2]; Cd falls linearly with L/D from ``cd_low`` (L = 0) to ``cd_ld025``
    (L/D = 0.25)."""
    if lift_m <= 0.0:
        return 0.0
    # cd pi D L with cd = cd_low + (cd_ld025 - cd_low) (L/D) / 0.25, multiplied out: no division
    return math.pi * lift_m * (cd_low * diameter_m + (cd_ld025 - cd_low) * lift_m / 0.25)
