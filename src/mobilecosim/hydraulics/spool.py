"""The compensator spool: one block for every spool valve of the pump control (flow compensator, pressure
compensator; a power limiter or an under-speed function is another use of the same block).

Physics (docs/theory/hydraulics.md, "Compensator spool block"): a spool of end area A, mass m, spring rate k and
viscous damping c between end stops, pushed by the pressure difference of its two end chambers (hi, lo) and an
optional external force, against a spring preloaded so that the spool sits at its metering position x_c when
p_hi - p_lo equals its setting:

    m v' = A (p_hi - p_lo) + F_ext - [A p_set + k (x - x_c)] - c v + F_stop(x, v),     x' = v

It meters like a 3-way valve around x_c with underlap u (u > 0: both edges open by u at x_c):

    a_PA = w_PA clip(x - x_c + u, 0, x_hi - x_c + u)       (P -> A opens as the spool moves up)
    a_AT = w_AT clip(x_c - x + u, 0, x_c - x_lo + u)       (A -> T opens as the spool moves down)
    Q_PA = orifice(a_PA, p_P - p_A),  Q_AT = orifice(a_AT, p_A - p_T)

The openings stop growing at the end stops; F_stop is the penalty contact of :func:`stop_contact`.

:func:`spool_block` returns the acceleration, the metering flows and every partial derivative the circuit
Jacobian needs; the circuit supplies the port pressures (its connections are declared in
:mod:`mobilecosim.hydraulics.topology`). :class:`SpoolParams` is the parameter schema of one spool and
:meth:`SpoolParams.pack` its slice of the kernel's parameter vector (layout S_*).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mobilecosim.hydraulics.fluid import orifice as _orifice
from mobilecosim.params.schema import P, ParameterSet

# parameter slice of one spool in the kernel's packed parameter vector
(
    S_AREA,
    S_INV_MASS,
    S_SPRING,
    S_DAMPING,
    S_PRELOAD,
    S_CENTRE,
    S_UNDERLAP,
    S_W_PA,
    S_W_AT,
    S_OPEN_MAX_PA,
    S_OPEN_MAX_AT,
    S_STOP_LO,
    S_STOP_HI,
    S_K_STOP,
    S_C_STOP,
) = range(15)
N_SPOOL = 15

_orifice_inl = njit(inline="always")(_orifice.py_func)


class SpoolParams(ParameterSet):
    """Parameters of one compensator spool (SI). Built by the component that uses the spool from its own set
    (e.g. :class:`mobilecosim.hydraulics.circuit.Circuit` from the fc_* and pc_* keys of the circuit set)."""

    kind = "spool"
    area_m2: float = P(unit="m^2", doc="spool end area (both ends)", gt=1e-7, lt=1e-3)
    mass_kg: float = P(unit="kg", doc="spool mass", gt=1e-4, lt=1)
    spring_N_m: float = P(unit="N/m", doc="spring rate", gt=0, lt=1e7)
    damping_Ns_m: float = P(unit="N s/m", doc="viscous damping", ge=0, lt=1e4)
    setting_Pa: float = P(unit="Pa", doc="p_hi - p_lo at which the spool sits at its metering position", gt=0, lt=1e8)
    centre_m: float = P(
        unit="m",
        doc="metering position x_c (the spring preload is set so that it is reached at the setting)",
        ge=-1e-2,
        le=1e-2,
    )
    underlap_m: float = P(
        unit="m", doc="underlap u of the metering edges at x_c (negative: overlap)", ge=-1e-3, le=1e-3
    )
    width_PA_m: float = P(unit="m", doc="area gradient of the P->A edge", gt=1e-6, lt=0.1)
    width_AT_m: float = P(unit="m", doc="area gradient of the A->T edge", gt=1e-6, lt=0.1)
    stop_low_m: float = P(unit="m", doc="lower end stop (the side where A->T is open)", ge=-1e-2, le=1e-2)
    stop_high_m: float = P(unit="m", doc="upper end stop (the side where P->A is open)", ge=-1e-2, le=1e-2)
    stop_stiffness_N_m: float = P(unit="N/m", doc="end-stop contact stiffness", gt=1e3, lt=1e11)
    stop_damping_Ns_m: float = P(unit="N s/m", doc="end-stop contact damping", ge=0, lt=1e5)

    def pack(self) -> np.ndarray:
        """Slice of the kernel parameter vector (layout S_*); checks that the stops bracket x_c."""
        from mobilecosim.errors import ParameterError

        if not (self.stop_low_m <= self.centre_m <= self.stop_high_m and self.stop_low_m < self.stop_high_m):
            raise ParameterError(
                f"spool '{self.name}': stops [{self.stop_low_m:g}, {self.stop_high_m:g}] m must "
                f"bracket the metering position centre_m={self.centre_m:g} m"
            )
        s = np.zeros(N_SPOOL)
        s[S_AREA] = self.area_m2
        s[S_INV_MASS] = 1.0 / self.mass_kg
        s[S_SPRING] = self.spring_N_m
        s[S_DAMPING] = self.damping_Ns_m
        s[S_PRELOAD] = self.setting_Pa * self.area_m2 - self.spring_N_m * self.centre_m
        s[S_CENTRE] = self.centre_m
        s[S_UNDERLAP] = self.underlap_m
        s[S_W_PA] = self.width_PA_m
        s[S_W_AT] = self.width_AT_m
        s[S_OPEN_MAX_PA] = max(self.stop_high_m - self.centre_m + self.underlap_m, 0.0)
        s[S_OPEN_MAX_AT] = max(self.centre_m - self.stop_low_m + self.underlap_m, 0.0)
        s[S_STOP_LO] = self.stop_low_m
        s[S_STOP_HI] = self.stop_high_m
        s[S_K_STOP] = self.stop_stiffness_N_m
        s[S_C_STOP] = self.stop_damping_Ns_m
        return s


@njit(inline="always")
def stop_contact(z, v, lo, hi, k, c):
    """End-stop contact force (penalty spring-damper while beyond a stop) and its derivatives d/dz, d/dv."""
    if z < lo:
        return k * (lo - z) - c * v, -k, -c
    if z > hi:
        return -k * (z - hi) - c * v, -k, -c
    return 0.0, 0.0, 0.0


@njit(inline="always")
def _edge(width, opening, open_max):
    """Area and d area/d opening of a metering edge whose opening stops growing at open_max."""
    if opening > open_max:
        return width * open_max, 0.0
    if opening > 0.0:
        return width * opening, width
    return 0.0, 0.0


@njit(inline="always")
def spool_block(w, o, x, v, p_hi, p_lo, f_ext, p_P, p_A, p_T, K, dp_tr):
    """Spool block: parameters at w[o:o+N_SPOOL] (layout S_*), position x [m], velocity v [m/s], end-chamber
    pressures p_hi, p_lo [Pa], external force f_ext [N] (0 if none), port pressures p_P, p_A, p_T [Pa],
    orifice constant K = Cd sqrt(2/rho) and the orifice law's laminar width dp_tr [Pa].

    Returns (dv/dt, d(dv/dt)/dx, d(dv/dt)/dv, d(dv/dt)/dp_hi (= -d/dp_lo = A/m; d/df_ext = 1/m = this/A),
    Q_PA, dQ_PA/dp_P (= -dQ_PA/dp_A), dQ_PA/dx, Q_AT, dQ_AT/dp_A (= -dQ_AT/dp_T), dQ_AT/dx). Closed edges return
    zero flow and derivatives without evaluating the orifice law."""
    A = w[o + S_AREA]
    im = w[o + S_INV_MASS]
    k = w[o + S_SPRING]
    c = w[o + S_DAMPING]
    F, dF_dx, dF_dv = stop_contact(x, v, w[o + S_STOP_LO], w[o + S_STOP_HI], w[o + S_K_STOP], w[o + S_C_STOP])
    dvdt = (A * (p_hi - p_lo) + f_ext - w[o + S_PRELOAD] - k * x - c * v + F) * im
    z = x - w[o + S_CENTRE]
    u = w[o + S_UNDERLAP]
    a_pa, da_pa = _edge(w[o + S_W_PA], z + u, w[o + S_OPEN_MAX_PA])
    a_at, da_at = _edge(w[o + S_W_AT], u - z, w[o + S_OPEN_MAX_AT])
    q_pa = g_pa = qa_pa = 0.0
    if a_pa > 0.0:
        q_pa, g_pa, qa_pa = _orifice_inl(K, a_pa, p_P - p_A, dp_tr)
    q_at = g_at = qa_at = 0.0
    if a_at > 0.0:
        q_at, g_at, qa_at = _orifice_inl(K, a_at, p_A - p_T, dp_tr)
    return (dvdt, (dF_dx - k) * im, (dF_dv - c) * im, A * im, q_pa, g_pa, qa_pa * da_pa, q_at, g_at, -qa_at * da_at)
