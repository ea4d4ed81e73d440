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

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)

PR_NEVER_CHOKED = 0.6  # pressure ratio above which no gas with gamma >= 1.1 is choked ((2/2.1)^11 = 0.585)


@njit(cache=True, inline="always", error_model="numpy")
def _psi2(pr, gamma):
    """Square of the flow function for a subcritical pressure ratio: with a = pr^(1/gamma),
    pr^(2/gamma) - pr^((gamma+1)/gamma) = a^2 - pr a (one exp and one log)."""
    return _psi2_ln(pr, math.log(pr), gamma)


@njit(cache=True, inline="always", error_model="numpy")
def _psi2_ln(pr, ln_pr, gamma):
    """:func:`_psi2` with the logarithm of the pressure ratio already known (``ln_pr = log(pr)``)."""
    a = math.exp(ln_pr / gamma)
    v = 2.0 * gamma / (gamma - 1.0) * (a * a - pr * a)
    return v if v > 0.0 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def orifice_mass_flow_rho(cda_m2, p_up_Pa, rho_up_kg_m3, gamma_up, p_down_Pa, dp_lam_Pa):
    """Mass flow [kg/s] from 'up' to 'down' through an orifice of effective area ``cda_m2`` [m^2], with the upstream
    state given by its density: Cd A p0 / sqrt(R T0) Psi = Cd A sqrt(p0 rho0 Psi^2) (the kernel has rho = m / V
    at hand; one division fewer than :func:`orifice_mass_flow`).

    ``p_up_Pa`` [Pa], ``rho_up_kg_m3`` [kg/m^3] and ``gamma_up`` [-] describe the upstream gas; returns a
    flow >= 0, and 0 when p_up <= p_down. Reverse flow is handled by the caller, which orders the two sides by
    pressure and passes the properties of the higher-pressure side (``mobilecosim.engine.kernel._exchange``).
    """
    dp = p_up_Pa - p_down_Pa
    if cda_m2 <= 0.0 or dp <= 0.0:
        return 0.0
    g = gamma_up
    if dp < dp_lam_Pa:
        s = dp / dp_lam_Pa
        psi2 = _psi2(1.0 - dp_lam_Pa / p_up_Pa, g) * s * s
    else:
        pr = p_down_Pa / p_up_Pa
        if pr > PR_NEVER_CHOKED:
            psi2 = _psi2(pr, g)
        else:
            ln_c = math.log(2.0 / (g + 1.0))
            ln_pr = math.log(pr)
            if ln_pr < g / (g - 1.0) * ln_c:
                psi2 = g * math.exp((g + 1.0) / (g - 1.0) * ln_c)
            else:
                psi2 = _psi2_ln(pr, ln_pr, g)  # the same log(pr), computed once
    # Cd A p0 / sqrt(R T0) * Psi = Cd A sqrt(p0 rho0 Psi^2) with a single square root
    return cda_m2 * math.sqrt(p_up_Pa * rho_up_kg_m3 * psi2)


@njit(cache=True, inline="always", error_model="numpy")
def orifice_mass_flow(cda_m2, p_up_Pa, T_up_K, R_up, gamma_up, p_down_Pa, dp_lam_Pa):
    """Mass flow [kg/s] from 'up' to 'down' through an orifice of effective area ``cda_m2`` [m^2].

    ``p_up_Pa`` [Pa], ``T_up_K`` [K], ``R_up`` [J/(kg K)] and ``gamma_up`` [-] describe the upstream gas; returns a
    flow >= 0, and 0 when p_up <= p_down (:func:`orifice_mass_flow_rho` with rho = p / (R T)).
    """
    return orifice_mass_flow_rho(cda_m2, p_up_Pa, p_up_Pa / (R_up * T_up_K), gamma_up, p_down_Pa, dp_lam_Pa)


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
    ld = lift_m / diameter_m
    cd = cd_low + (cd_ld025 - cd_low) * ld / 0.25
    return cd * math.pi * diameter_m * lift_m
