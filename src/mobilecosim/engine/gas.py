"""Ideal-gas mixture of N2, O2, Ar, CO2, H2O with NASA 7-coefficient polynomial properties.

The working fluid everywhere in the engine is *air plus the products of the complete oxidation of a CH_y fuel*.
Its composition is therefore fully described by one number, the mass fraction ``y`` of the gas that came from
burned fuel (``y = m_fuel_burned / m_gas``). The species mass fractions are linear in ``y``::

    Y_i(y) = (1 - y) * Y_i,air + y * nu_i

where ``nu_i`` [kg species / kg fuel] is the species change when 1 kg of fuel is burned with oxygen of the gas
(``nu_O2 < 0``, ``sum nu_i = 1`` exactly because the molar masses below are consistent). Because the NASA-7
polynomials are linear in their coefficients, the mass-based coefficients of the mixture are also linear in ``y``:
``c(y) = c_air + y * (c_nu - c_air)``. The kernel only evaluates one polynomial per property call, whatever the
number of species.

Enthalpies are *sensible* (zero at ``T_REF_K`` = 298.15 K for every composition); the chemical energy is added as
``LHV * dm_fuel_burned`` (see docs/theory/engine.md).

Data source: NASA 7-coefficient polynomials of the GRI-Mech 3.0 thermodynamic data base (Smith et al., 1999,
http://combustion.berkeley.edu/gri-mech/), two ranges 200(300)-1000 K and 1000-3500(5000) K, as distributed with
Cantera 3 (``gri30.yaml``), copied here so that the package does not need Cantera at run time.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mobilecosim.jit import FASTMATH

R_UNIVERSAL_J_KMOL_K = 8314.462618  # CODATA 2018 molar gas constant [J/(kmol K)]
T_REF_K = 298.15  # reference temperature of the sensible enthalpy and of LHV [K]
T_MID_K = 1000.0  # common mid temperature of the GRI-Mech 3.0 polynomials [K]

SPECIES = ("N2", "O2", "AR", "CO2", "H2O")
# Molar masses [kg/kmol] as in GRI-Mech 3.0 / Cantera gri30.yaml. Note M_CO2 = M_C + M_O2 and
# M_H2O = 2 M_H + M_O2/2 hold exactly with M_C = 12.011, M_H = 1.008, M_O2 = 31.998: mass is conserved exactly.
MOLAR_MASS_KG_KMOL = np.array([28.014, 31.998, 39.95, 44.009, 18.015])
M_C_KG_KMOL = MOLAR_MASS_KG_KMOL[3] - MOLAR_MASS_KG_KMOL[1]
M_H_KG_KMOL = 0.5 * (MOLAR_MASS_KG_KMOL[4] - 0.5 * MOLAR_MASS_KG_KMOL[1])

# NASA-7 coefficients a1..a7, low range (T < 1000 K) and high range (T >= 1000 K), GRI-Mech 3.0 (gri30.yaml).
_NASA7_LOW = np.array(
    [
        [3.298677, 1.4082404e-03, -3.963222e-06, 5.641515e-09, -2.444854e-12, -1020.8999, 3.950372],  # N2
        [3.78245636, -2.99673416e-03, 9.84730201e-06, -9.68129509e-09, 3.24372837e-12, -1063.94356, 3.65767573],  # O2
        [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366],  # AR
        [2.35677352, 8.98459677e-03, -7.12356269e-06, 2.45919022e-09, -1.43699548e-13, -48371.9697, 9.90105222],  # CO2
        [4.19864056, -2.0364341e-03, 6.52040211e-06, -5.48797062e-09, 1.77197817e-12, -30293.7267, -0.849032208],  # H2O
    ]
)
_NASA7_HIGH = np.array(
    [
        [2.92664, 1.4879768e-03, -5.68476e-07, 1.0097038e-10, -6.753351e-15, -922.7977, 5.980528],  # N2
        [3.28253784, 1.48308754e-03, -7.57966669e-07, 2.09470555e-10, -2.16717794e-14, -1088.45772, 5.45323129],  # O2
        [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366],  # AR
        [3.85746029, 4.41437026e-03, -2.21481404e-06, 5.23490188e-10, -4.72084164e-14, -48759.166, 2.27163806],  # CO2
        [3.03399249, 2.17691804e-03, -1.64072518e-07, -9.7041987e-11, 1.68200992e-14, -30004.2971, 4.9667701],  # H2O
    ]
)

# Dry air, mole fractions (standard composition of dry air, e.g. ISO 2533 / US Standard Atmosphere 1976,
# CO2 updated to present-day 360-420 ppm; the remaining trace gases are lumped into N2).
AIR_MOLE_FRACTIONS = np.array([0.78084, 0.20946, 0.00934, 0.00036, 0.0])

# Layout of the packed thermo block (float64 array) used by the kernels.
TH_AIR_LOW = 0  # 7 mass-based coefficients of air, low range (sensible: h(T_REF_K) = 0)
TH_AIR_HIGH = 7  # 7 of air, high range
TH_D_LOW = 14  # 7 of (nu - air), low range
TH_D_HIGH = 21  # 7 of (nu - air), high range
TH_R_AIR = 28  # gas constant of air [J/(kg K)]
TH_D_R = 29  # gas constant of nu minus that of air [J/(kg K)]
TH_SIZE = 30


def air_mass_fractions() -> np.ndarray:
    """Species mass fractions of dry air (order of ``SPECIES``)."""
    x = AIR_MOLE_FRACTIONS / AIR_MOLE_FRACTIONS.sum()
    w = x * MOLAR_MASS_KG_KMOL
    return w / w.sum()


def fuel_product_vector(hc_ratio: float) -> np.ndarray:
    """Species change ``nu_i`` [kg/kg fuel] when 1 kg of fuel CH_y (y = ``hc_ratio``, molar H/C) burns completely."""
    m_f = M_C_KG_KMOL + hc_ratio * M_H_KG_KMOL
    nu = np.zeros(len(SPECIES))
    nu[1] = -(1.0 + hc_ratio / 4.0) * MOLAR_MASS_KG_KMOL[1] / m_f
    nu[3] = MOLAR_MASS_KG_KMOL[3] / m_f
    nu[4] = 0.5 * hc_ratio * MOLAR_MASS_KG_KMOL[4] / m_f
    return nu


def stoichiometric_afr(hc_ratio: float) -> float:
    """Stoichiometric air/fuel mass ratio [kg air / kg fuel] of CH_y in dry air."""
    nu = fuel_product_vector(hc_ratio)
    return -nu[1] / air_mass_fractions()[1]


def mass_fractions(y_burned: float, hc_ratio: float) -> np.ndarray:
    """Species mass fractions of air + products at burned-fuel mass fraction ``y_burned`` [-]."""
    return (1.0 - y_burned) * air_mass_fractions() + y_burned * fuel_product_vector(hc_ratio)


def _mix_coeffs(Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Mass-based NASA-7 coefficients (J/kg units: h = c1 T + ... + c6) of a mixture of mass fractions Y."""
    w = Y * R_UNIVERSAL_J_KMOL_K / MOLAR_MASS_KG_KMOL  # [J/(kg K)] per species
    low = w @ _NASA7_LOW
    high = w @ _NASA7_HIGH
    return low, high, float(w.sum())


def _h_poly(c: np.ndarray, T: float) -> float:
    return T * (c[0] + T * (c[1] / 2 + T * (c[2] / 3 + T * (c[3] / 4 + T * c[4] / 5)))) + c[5]


def pack_thermo(hc_ratio: float) -> np.ndarray:
    """Pack the thermo block for the kernels (layout ``TH_*``), sensible enthalpy zero at ``T_REF_K``."""
    out = np.zeros(TH_SIZE)
    comps = []
    for Y in (air_mass_fractions(), fuel_product_vector(hc_ratio)):
        low, high, R = _mix_coeffs(Y)
        shift = _h_poly(low, T_REF_K)
        low = low.copy()
        high = high.copy()
        low[5] -= shift
        high[5] -= shift
        comps.append((low, high, R))
    (al, ah, ra), (nl, nh, rn) = comps
    out[TH_AIR_LOW : TH_AIR_LOW + 7] = al
    out[TH_AIR_HIGH : TH_AIR_HIGH + 7] = ah
    out[TH_D_LOW : TH_D_LOW + 7] = nl - al
    out[TH_D_HIGH : TH_D_HIGH + 7] = nh - ah
    out[TH_R_AIR] = ra
    out[TH_D_R] = rn - ra
    return out


# ------------------------------------------------------------------------------------------------ compiled
@njit(cache=True, inline="always", error_model="numpy")
def _coef(th, off, y, T):
    """Coefficient base offset for the range of T: returns (base_air, base_delta)."""
    if T < T_MID_K:
        return off + TH_AIR_LOW, off + TH_D_LOW
    return off + TH_AIR_HIGH, off + TH_D_HIGH


@njit(cache=True, inline="always", error_model="numpy")
def gas_constant(th, off, y):
    """Specific gas constant [J/(kg K)] of the mixture with burned-fuel fraction y; ``th[off:]`` is the thermo block."""
    return th[off + TH_R_AIR] + y * th[off + TH_D_R]


@njit(cache=True, inline="always", error_model="numpy")
def h_cp(th, off, y, T):
    """Sensible enthalpy [J/kg] and cp [J/(kg K)] at temperature T [K] and burned-fuel fraction y [-]."""
    a, d = _coef(th, off, y, T)
    c0 = th[a] + y * th[d]
    c1 = th[a + 1] + y * th[d + 1]
    c2 = th[a + 2] + y * th[d + 2]
    c3 = th[a + 3] + y * th[d + 3]
    c4 = th[a + 4] + y * th[d + 4]
    c5 = th[a + 5] + y * th[d + 5]
    cp = c0 + T * (c1 + T * (c2 + T * (c3 + T * c4)))
    h = T * (c0 + T * (0.5 * c1 + T * (c2 / 3.0 + T * (0.25 * c3 + T * 0.2 * c4)))) + c5
    return h, cp


NEWTON_DT_TOL_K = 1.0e-3  # stop when the Newton correction is below this; the error left is ~(cv'/2cv) dT^2 < 1e-9 K
NEWTON_MAX_IT = 50


@njit(cache=True, inline="always", error_model="numpy", fastmath=FASTMATH)
def newton_u_coeffs(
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
    R_air,
    dR,
    y,
    u,
    T_guess,
):
    """Newton core of :func:`temperature_from_u_coeffs`; returns (T, cv, 1/cv, R). One division per iteration: the
    reciprocal of cv serves both the correction and the caller (which caches 1/cv for the next start value)."""
    R = R_air + y * dR
    T = T_guess
    cv = 0.0
    rcv = 0.0
    rng = -1
    c0 = c1 = c2 = c3 = c4 = c5 = 0.0
    for _ in range(NEWTON_MAX_IT):
        r = 0 if T < T_MID_K else 1
        if r != rng:
            rng = r
            # select the range's coefficients first, then mix once (mixing both ranges and selecting after, which
            # LLVM does when the selection comes last, costs twice the multiply-adds)
            if r == 0:
                a0, a1, a2, a3, a4, a5 = la0, la1, la2, la3, la4, la5
                d0, d1, d2, d3, d4, d5 = ld0, ld1, ld2, ld3, ld4, ld5
            else:
                a0, a1, a2, a3, a4, a5 = ha0, ha1, ha2, ha3, ha4, ha5
                d0, d1, d2, d3, d4, d5 = hd0, hd1, hd2, hd3, hd4, hd5
            c0, c1, c2 = a0 + y * d0 - R, a1 + y * d1, a2 + y * d2
            c3, c4, c5 = a3 + y * d3, a4 + y * d4, a5 + y * d5
        # Estrin's scheme (pairs of terms, then T^2): half the dependent multiply-add chain of Horner's rule
        t2 = T * T
        cv = (c0 + T * c1) + t2 * ((c2 + T * c3) + t2 * c4)
        uu = T * ((c0 + T * (0.5 * c1)) + t2 * ((c2 * (1.0 / 3.0) + T * (0.25 * c3)) + t2 * (0.2 * c4))) + c5
        rcv = 1.0 / cv
        dT = (uu - u) * rcv
        T -= dT
        if abs(dT) < NEWTON_DT_TOL_K:
            break
    return T, cv, rcv, R


@njit(cache=True, inline="always", error_model="numpy", fastmath=FASTMATH)
def temperature_from_u_coeffs(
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
    R_air,
    dR,
    y,
    u,
    T_guess,
):
    """Scalar-argument core of :func:`temperature_from_u` for the kernel's hot loop (no array argument, hence no
    reference counting). l*/h* = low/high range; *a* = air, *d* = (nu - air) coefficients 1..6 of the thermo block;
    R_air, dR [J/(kg K)]. Returns (T [K], cv [J/(kg K)], R [J/(kg K)])."""
    T, cv, rcv, R = newton_u_coeffs(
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
        R_air,
        dR,
        y,
        u,
        T_guess,
    )
    return T, cv, R


@njit(cache=True, error_model="numpy")
def temperature_from_u(th, off, y, u, T_guess):
    """Temperature [K] at which the sensible internal energy is ``u`` [J/kg] (Newton from ``T_guess``), for a
    burned-fuel fraction y [-]; ``th[off:]`` is the thermo block. Returns (T, cv, R). From the previous step's
    temperature two or three iterations reach an error below 1e-9 K."""
    a = off + TH_AIR_LOW
    d = off + TH_D_LOW
    b = off + TH_AIR_HIGH
    e = off + TH_D_HIGH
    return temperature_from_u_coeffs(
        th[a],
        th[a + 1],
        th[a + 2],
        th[a + 3],
        th[a + 4],
        th[a + 5],
        th[d],
        th[d + 1],
        th[d + 2],
        th[d + 3],
        th[d + 4],
        th[d + 5],
        th[b],
        th[b + 1],
        th[b + 2],
        th[b + 3],
        th[b + 4],
        th[b + 5],
        th[e],
        th[e + 1],
        th[e + 2],
        th[e + 3],
        th[e + 4],
        th[e + 5],
        th[off + TH_R_AIR],
        th[off + TH_D_R],
        y,
        u,
        T_guess,
    )
