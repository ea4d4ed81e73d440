"""Woschni in-cylinder heat-transfer coefficient (Woschni 1967; Heywood 1988, eq. 12.19).

h [W/m^2K] = 3.26 B^-0.2 p^0.8 T^-0.55 w^0.8    (B in m, p in kPa, T in K, w in m/s)
w = C1 Sp + C2 (V_d T_r / (p_r V_r)) (p - p_mot),   p_mot = p_r (V_r / V)^n
"""

import math

from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.units import KPA_PA

WOSCHNI_CONST = 3.26  # Woschni: leading constant (SI form with p in kPa) [-]
WOSCHNI_B_EXP = -0.2  # Woschni: bore exponent
WOSCHNI_P_EXP = 0.8  # Woschni: pressure exponent
WOSCHNI_T_EXP = -0.55  # Woschni: temperature exponent
WOSCHNI_W_EXP = 0.8  # Woschni: velocity exponent
KPA_PER_PA = 1.0 / KPA_PA  # kPa per Pa (a product in the hot loop instead of a division)


@njit(cache=True, error_model="numpy")
def woschni_prefactor(bore_m):
    """Bore-dependent factor 3.26 B^-0.2 of the Woschni correlation (computed once per kernel call)."""
    return WOSCHNI_CONST * bore_m**WOSCHNI_B_EXP


@njit(cache=True, inline="always", error_model="numpy")
def woschni_h_pre(pre, p_Pa, T_K, w_m_s):
    """Woschni coefficient [W/(m^2 K)] from the prefactor of :func:`woschni_prefactor`."""
    if w_m_s <= 0.0:
        return 0.0
    return pre * math.exp(WOSCHNI_P_EXP * math.log(p_Pa / KPA_PA * w_m_s) + WOSCHNI_T_EXP * math.log(T_K))


# p^0.8 T^-0.55 = (p/T)^0.8 T^0.25: with the exponents summing to 1/4, T^0.25 = sqrt(sqrt(T)) replaces a logarithm
assert abs(WOSCHNI_P_EXP + WOSCHNI_T_EXP - 0.25) < 1e-12


@njit(cache=True, inline="always", error_model="numpy")
def woschni_h_pre_pt(pre, p_over_T, T_K, w_m_s):
    """:func:`woschni_h_pre` rearranged as pre (p/T [Pa/K] / 1000 w)^0.8 T^0.25: one logarithm and two square
    roots instead of two logarithms (the same value to round-off; the kernel's hot loop)."""
    if w_m_s <= 0.0:
        return 0.0
    return pre * math.exp(WOSCHNI_P_EXP * math.log(p_over_T * KPA_PER_PA * w_m_s)) * math.sqrt(math.sqrt(T_K))


@njit(cache=True, error_model="numpy")
def woschni_h(bore_m, p_Pa, T_K, w_m_s):
    """Woschni heat-transfer coefficient [W/(m^2 K)] for characteristic gas velocity ``w_m_s`` [m/s]."""
    return woschni_h_pre(woschni_prefactor(bore_m), p_Pa, T_K, w_m_s)


@njit(cache=True, inline="always", error_model="numpy")
def motored_pressure(p_ref_Pa, V_ref_m3, V_m3, n_poly):
    """Motored pressure [Pa] at volume ``V_m3``: polytropic (exponent ``n_poly``) from the reference state."""
    return p_ref_Pa * (V_ref_m3 / V_m3) ** n_poly


@njit(cache=True, inline="always", error_model="numpy")
def woschni_c2_factor(c2, vd_m3, p_ref_Pa, T_ref_K, V_ref_m3):
    """Factor C2 V_d T_r / (p_r V_r) [m/(s Pa)] of the combustion term of the Woschni velocity (constant per cycle)."""
    return c2 * vd_m3 * T_ref_K / (p_ref_Pa * V_ref_m3)


@njit(cache=True, inline="always", error_model="numpy")
def woschni_velocity(c1, c2, sp_m_s, vd_m3, p_Pa, p_ref_Pa, T_ref_K, V_ref_m3, V_m3, n_poly):
    """Woschni characteristic velocity w [m/s] with the motored pressure polytropic from the reference state."""
    w = c1 * sp_m_s
    if c2 != 0.0:
        p_mot = motored_pressure(p_ref_Pa, V_ref_m3, V_m3, n_poly)
        w += woschni_c2_factor(c2, vd_m3, p_ref_Pa, T_ref_K, V_ref_m3) * (p_Pa - p_mot)
    return w
