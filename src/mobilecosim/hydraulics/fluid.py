"""Fluid properties: density, viscosity and the pressure-dependent effective bulk modulus of oil with entrained
air (mixture law in docs/theory/hydraulics.md), plus the regularised orifice law used by every restriction.

Compiled kernels (``@njit``) work on gauge pressures [Pa] and plain floats; :class:`Fluid` holds a validated
:class:`~mobilecosim.hydraulics.params.FluidParams` set."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.hydraulics.params import FluidParams
from mobilecosim.jit import FASTMATH
from mobilecosim.params.schema import load_set


@njit(cache=True, fastmath=FASTMATH)
def bulk_modulus(p_Pa, E_l, air, n_poly, p_atm, p_abs_min):
    """Effective bulk modulus [Pa] and its derivative d E/d p [-] at gauge pressure ``p_Pa`` [Pa].

    E = E_l (1 + a r) / (1 + a E_l r / (n p)),  r = (p_atm/p)^(1/n),  p absolute, floored at ``p_abs_min``.
    """
    pa = p_Pa + p_atm
    clamped = False
    if pa < p_abs_min:
        pa = p_abs_min
        clamped = True
    if air <= 0.0:
        return E_l, 0.0
    if n_poly == 1.0:
        # isothermal air: E = E_l p (p + a p_atm) / (p^2 + a E_l p_atm), one division for E and dE/dp
        num = E_l * pa * (pa + air * p_atm)
        den = pa * pa + air * E_l * p_atm
        inv = 1.0 / den
        E = num * inv
        if clamped:
            return E, 0.0
        dnum = E_l * (2.0 * pa + air * p_atm)
        return E, (dnum - E * 2.0 * pa) * inv
    r = (p_atm / pa) ** (1.0 / n_poly)
    num = 1.0 + air * r
    den = 1.0 + air * E_l * r / (n_poly * pa)
    E = E_l * num / den
    if clamped:
        return E, 0.0
    dnum = -air * r / (n_poly * pa)
    dden = -air * E_l / n_poly * (r / (pa * pa)) * (1.0 + 1.0 / n_poly)
    dE = E_l * (dnum * den - num * dden) / (den * den)
    return E, dE


@njit(cache=True, fastmath=FASTMATH)
def strain_potential(p_Pa, E_l, air, n_poly, p_atm, p_abs_min):
    """Phi(p) = integral of dp/E(p) [-] for the bulk-modulus law of :func:`bulk_modulus` (up to a constant), so
    that oil compressed from p1 to p2 keeps the volume fraction V2/V1 = exp(-(Phi(p2) - Phi(p1))) (E = -V dp/dV)
    and its secant bulk modulus is K_s = (p2 - p1) / (1 - exp(-(Phi(p2) - Phi(p1)))).

    With r = (p_atm/p)^(1/n), p absolute: 1/E = 1/(E_l (1 + a r)) + (a r/(n p))/(1 + a r). The second term
    integrates to -ln(1 + a r) exactly. The first: n = 1 exactly, (p - a p_atm ln(p + a p_atm))/E_l; n > 1 to
    first order in a r, (p - a R(p))/E_l with R = p_atm^(1/n) p^(1-1/n)/(1-1/n) (relative error below (a r)^2
    of a term that is itself below 1e-3 of Phi over 1-300 bar). Below p_abs_min (where bulk_modulus holds E at
    E(p_abs_min)) Phi continues linearly with slope 1/E(p_abs_min), so dPhi/dp = 1/E everywhere."""
    pa = p_Pa + p_atm
    below = 0.0
    if pa < p_abs_min:
        below = pa - p_abs_min
        pa = p_abs_min
    if air <= 0.0:
        return (pa + below) / E_l
    c = air * p_atm
    if n_poly == 1.0:
        phi = (pa - c * math.log(pa + c)) / E_l - math.log1p(c / pa)
    else:
        r = (p_atm / pa) ** (1.0 / n_poly)
        phi = (pa - air * r * pa / (1.0 - 1.0 / n_poly)) / E_l - math.log1p(air * r)
    if below != 0.0:
        E_min, _ = bulk_modulus(p_abs_min - p_atm, E_l, air, n_poly, p_atm, p_abs_min)
        phi += below / E_min
    return phi


@njit(cache=True, fastmath=FASTMATH)
def exp_neg_strain_potential(p_Pa, E_l, air, n_poly, p_atm, p_abs_min):
    """exp(-Phi(p)) of :func:`strain_potential` (the volume of oil at p relative to a reference, up to a
    constant factor). For n = 1 above the floor it is exp(-p/E_l) (p + a p_atm)^(a p_atm/E_l) (1 + a p_atm/p),
    one logarithm and one exponential instead of two logarithms and an exponential."""
    pa = p_Pa + p_atm
    if n_poly == 1.0 and air > 0.0 and pa >= p_abs_min:
        c = air * p_atm
        return math.exp((c * math.log(pa + c) - pa) / E_l) * (1.0 + c / pa)
    return math.exp(-strain_potential(p_Pa, E_l, air, n_poly, p_atm, p_abs_min))


@njit(cache=True, fastmath=FASTMATH)
def orifice(K, area_m2, dp_Pa, dp_tr_Pa):
    """Regularised orifice law Q = K A dp / (dp^2 + dp_tr^2)^(1/4)  [m^3/s], with K = Cd sqrt(2/rho).

    Returns (Q, dQ/d dp, dQ/dA). Turbulent sqrt law for |dp| >> dp_tr, linear (laminar) for |dp| << dp_tr,
    smooth everywhere so that Jacobians and Newton steps behave at dp = 0."""
    s = dp_Pa * dp_Pa + dp_tr_Pa * dp_tr_Pa
    inv = 1.0 / math.sqrt(math.sqrt(s))  # s^(-1/4)
    inv2 = inv * inv
    q_a = K * dp_Pa * inv
    Q = area_m2 * q_a
    dQ = K * area_m2 * (0.5 * dp_Pa * dp_Pa + dp_tr_Pa * dp_tr_Pa) * inv * inv2 * inv2  # s^(-5/4)
    return Q, dQ, q_a


class Fluid:
    """Oil properties of a :class:`FluidParams` set (default ``iso_vg46_50C``)."""

    def __init__(self, params: FluidParams):
        self.params = params

    @classmethod
    def from_set(cls, name_or_path: str = "iso_vg46_50C") -> "Fluid":
        """Load a shipped fluid set by name, or a YAML path."""
        return cls(load_set(FluidParams, name_or_path))

    @property
    def density_kg_m3(self) -> float:
        """Density [kg/m^3]."""
        return self.params.density_kg_m3

    @property
    def dynamic_viscosity_Pa_s(self) -> float:
        """Dynamic viscosity mu = rho nu [Pa s]."""
        return self.params.density_kg_m3 * self.params.kinematic_viscosity_m2_s

    def bulk_modulus_Pa(self, p_Pa) -> np.ndarray:
        """Effective bulk modulus [Pa] at gauge pressure(s) ``p_Pa`` [Pa]."""
        f = self.params
        p = np.atleast_1d(np.asarray(p_Pa, dtype=float))
        out = np.array(
            [
                bulk_modulus(
                    v, f.bulk_modulus_liquid_Pa, f.air_fraction_1, f.polytropic_index_1, f.p_atm_Pa, f.p_abs_min_Pa
                )[0]
                for v in p
            ]
        )
        return out if np.ndim(p_Pa) else float(out[0])

    def orifice_K(self, cd: float) -> float:
        """K = Cd sqrt(2/rho) [m^1.5/kg^0.5] of the orifice law."""
        return cd * math.sqrt(2.0 / self.params.density_kg_m3)
