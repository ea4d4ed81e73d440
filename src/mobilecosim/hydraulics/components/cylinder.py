"""Double-acting hydraulic cylinder with a mass load. Theory: docs/theory/hydraulics_components.md, "Double-acting
cylinder".

Ports A (cap side, extends the rod) and B (rod side); states: rod position x [m] (0 = fully retracted, stroke L)
and velocity v [m/s]; input: external force F_ext [N] (positive along extension). Chamber volumes with dead
volumes V_A0, V_B0 (ports, cushion pockets, the chamber left at the end of stroke):

    V_A = V_A0 + A_A x,   V_B = V_B0 + A_B (L - x),   A_A = pi D^2/4,  A_B = pi (D^2 - d^2)/4

Flows into the port nodes (the moving piston's volume change, internal leakage A -> B and external leakage of
each chamber to drain, laminar; the leakage coefficients of Merritt, Hydraulic Control Systems, 1967):

    q_A = -A_A v - G_i (p_A - p_B) - G_e p_A,     q_B = A_B v + G_i (p_A - p_B) - G_e p_B

Motion of the rod with the reduced load mass m (Newton), friction F_f(v) and the end-stop contact F_s(x, v):

    m v' = p_A A_A - p_B A_B + F_ext + gamma m g - F_f(v) + F_s(x, v),     x' = v

gamma: the weight of the load along +x over m g (-1: a mass lifted vertically by extending; a linkage reduces
the weight and the mass to the rod by different ratios, so gamma may have any sign and size). Friction: viscous,
Coulomb (smoothed by tanh) and a Stribeck peak that raises the force near zero speed to the breakaway force,
smooth everywhere (the form of the Simscape "Translational Friction" documentation; Armstrong-Helouvry 1991):

    F_f = F_C tanh(v/v_C) + (F_brk - F_C) sqrt(2e) (v/v_S) exp(-(v/v_S)^2) + b v

(the Stribeck term peaks at v = v_S/sqrt(2) with exactly F_brk - F_C). End stops: the penalty spring-damper of
:func:`mobilecosim.hydraulics.spool.stop_contact` at x = 0 and x = L.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.errors import ParameterError
from mobilecosim.hydraulics.components.laws import smooth_sign, stop_contact
from mobilecosim.params.schema import P, ParameterSet

G_STANDARD_M_S2 = 9.80665  # standard acceleration of gravity (3rd CGPM, 1901)
SQRT_2E = math.sqrt(2.0 * math.e)  # the Stribeck term's scale: its peak is F_brk - F_C

(
    CY_AREA_A,
    CY_AREA_B,
    CY_STROKE,
    CY_V0_A,
    CY_V0_B,
    CY_G_INT,
    CY_G_EXT,
    CY_INV_MASS,
    CY_WEIGHT,
    CY_B_VISC,
    CY_F_C,
    CY_F_STRIBECK,
    CY_V_S,
    CY_V_C,
    CY_K_STOP,
    CY_C_STOP,
) = range(16)
N_CY = 16
PORTS = ("A", "B")  # cap side, rod side
INPUTS = ("force_N",)  # external force along extension


class CylinderParams(ParameterSet):
    """Parameters of one double-acting cylinder and the load reduced to its rod (SI)."""

    kind = "cylinder"
    piston_diameter_m: float = P(unit="m", doc="bore (piston) diameter D", gt=5e-3, lt=1.0)
    rod_diameter_m: float = P(unit="m", doc="rod diameter d (< D)", gt=2e-3, lt=1.0)
    stroke_m: float = P(unit="m", doc="stroke L", gt=1e-2, lt=10.0)
    dead_volume_A_m3: float = P(unit="m^3", doc="cap-side volume at x = 0 (ports, pockets)", gt=1e-7, lt=0.1)
    dead_volume_B_m3: float = P(unit="m^3", doc="rod-side volume at x = L (ports, pockets)", gt=1e-7, lt=0.1)
    leak_internal_m3_s_Pa: float = P(
        unit="m^3/(s Pa)", doc="laminar leakage across the piston, A -> B", ge=0.0, lt=1e-9
    )
    leak_external_m3_s_Pa: float = P(
        unit="m^3/(s Pa)", doc="laminar leakage of each chamber past the rod seal to drain", ge=0.0, lt=1e-9
    )
    mass_kg: float = P(unit="kg", doc="moving mass: piston, rod and the load reduced to the rod", gt=0.1, lt=1e6)
    gravity_factor_1: float = P(
        unit="1",
        doc="weight of the load along extension over m g (-1: lifted vertically by extending)",
        ge=-50.0,
        le=50.0,
    )
    viscous_friction_Ns_m: float = P(unit="N s/m", doc="viscous friction coefficient b", ge=0.0, lt=1e7)
    coulomb_friction_N: float = P(unit="N", doc="Coulomb (sliding) friction force F_C", ge=0.0, lt=1e6)
    breakaway_friction_N: float = P(unit="N", doc="breakaway (static) friction force F_brk, >= F_C", ge=0.0, lt=1e6)
    stribeck_velocity_m_s: float = P(unit="m/s", doc="Stribeck velocity v_S", gt=1e-5, lt=1.0)
    coulomb_velocity_m_s: float = P(
        unit="m/s", doc="width v_C of the tanh that smooths the Coulomb force's sign", gt=1e-6, lt=0.1
    )
    stop_stiffness_N_m: float = P(unit="N/m", doc="end-stop contact stiffness", gt=1e3, lt=1e12)
    stop_damping_Ns_m: float = P(unit="N s/m", doc="end-stop contact damping", ge=0.0, lt=1e9)

    @property
    def area_A_m2(self) -> float:
        """Cap-side piston area pi D^2/4 [m^2]."""
        return 0.25 * math.pi * self.piston_diameter_m**2

    @property
    def area_B_m2(self) -> float:
        """Rod-side annulus area pi (D^2 - d^2)/4 [m^2]."""
        return 0.25 * math.pi * (self.piston_diameter_m**2 - self.rod_diameter_m**2)

    def state_names(self) -> tuple[str, ...]:
        """Names of the own states."""
        return ("position_m", "velocity_m_s")

    def pack(self) -> np.ndarray:
        """Slice of the circuit's packed parameter vector (layout CY_*); checks d < D and F_brk >= F_C."""
        if not self.rod_diameter_m < self.piston_diameter_m:
            raise ParameterError(
                f"cylinder '{self.name}': rod_diameter_m={self.rod_diameter_m:g} m must be smaller than "
                f"piston_diameter_m={self.piston_diameter_m:g} m"
            )
        if self.breakaway_friction_N < self.coulomb_friction_N:
            raise ParameterError(
                f"cylinder '{self.name}': breakaway_friction_N={self.breakaway_friction_N:g} N must be at least "
                f"coulomb_friction_N={self.coulomb_friction_N:g} N"
            )
        s = np.zeros(N_CY)
        s[CY_AREA_A] = self.area_A_m2
        s[CY_AREA_B] = self.area_B_m2
        s[CY_STROKE] = self.stroke_m
        s[CY_V0_A] = self.dead_volume_A_m3
        s[CY_V0_B] = self.dead_volume_B_m3
        s[CY_G_INT] = self.leak_internal_m3_s_Pa
        s[CY_G_EXT] = self.leak_external_m3_s_Pa
        s[CY_INV_MASS] = 1.0 / self.mass_kg
        s[CY_WEIGHT] = self.gravity_factor_1 * self.mass_kg * G_STANDARD_M_S2
        s[CY_B_VISC] = self.viscous_friction_Ns_m
        s[CY_F_C] = self.coulomb_friction_N
        s[CY_F_STRIBECK] = (self.breakaway_friction_N - self.coulomb_friction_N) * SQRT_2E
        s[CY_V_S] = self.stribeck_velocity_m_s
        s[CY_V_C] = self.coulomb_velocity_m_s
        s[CY_K_STOP] = self.stop_stiffness_N_m
        s[CY_C_STOP] = self.stop_damping_Ns_m
        return s


@njit(inline="always")
def friction_force(v, f_c, f_st, v_s, v_c, b):
    """Friction force [N] opposing the velocity v [m/s] and dF/dv [N s/m]: F_C tanh(v/v_C) + f_st (v/v_S)
    exp(-(v/v_S)^2) + b v, with f_st = (F_brk - F_C) sqrt(2e) (module docstring)."""
    t, dt = smooth_sign(v, v_c)
    r = v / v_s
    e = math.exp(-r * r)
    return f_c * t + f_st * r * e + b * v, f_c * dt + f_st * e * (1.0 - 2.0 * r * r) / v_s + b


@njit(inline="always")
def cylinder_friction(w, o, v):
    """Friction force [N] and dF/dv of the cylinder with parameters at w[o:o+N_CY] at rod velocity v [m/s] (its
    power F v is the friction loss of the energy account)."""
    return friction_force(v, w[o + CY_F_C], w[o + CY_F_STRIBECK], w[o + CY_V_S], w[o + CY_V_C], w[o + CY_B_VISC])


@njit(inline="always")
def cylinder_flow(w, o, p_A, p_B, x, v, f_ext):
    """Double-acting cylinder: parameters at w[o:o+N_CY] (layout CY_*), chamber (port) pressures p_A, p_B [Pa],
    rod position x [m], velocity v [m/s], external force f_ext [N] (along extension).

    Returns a tuple of 18:
      q_A, q_B                         flows into the port nodes [m^3/s]
      dq_A/dp_A, dq_A/dp_B, dq_B/dp_A, dq_B/dp_B   [m^3/(s Pa)]
      dq_A/dv, dq_B/dv                 (-A_A, A_B) [m^2]; no flow depends on x
      V_A, V_B, dV_A/dx, dV_B/dx       chamber volumes [m^3] the port nodes hold, and their slopes [m^2]
      v', dv'/dp_A, dv'/dp_B, dv'/dx, dv'/dv, dv'/df_ext    acceleration [m/s^2] and its partials
    and x' = v."""
    aa = w[o + CY_AREA_A]
    ab = w[o + CY_AREA_B]
    gi = w[o + CY_G_INT]
    ge = w[o + CY_G_EXT]
    im = w[o + CY_INV_MASS]
    q_i = gi * (p_A - p_B)
    q_A = -aa * v - q_i - ge * p_A
    q_B = ab * v + q_i - ge * p_B
    V_A = w[o + CY_V0_A] + aa * x
    V_B = w[o + CY_V0_B] + ab * (w[o + CY_STROKE] - x)
    Ff, dFf = cylinder_friction(w, o, v)
    Fs, dFs_dx, dFs_dv = stop_contact(x, v, 0.0, w[o + CY_STROKE], w[o + CY_K_STOP], w[o + CY_C_STOP])
    acc = (p_A * aa - p_B * ab + f_ext + w[o + CY_WEIGHT] - Ff + Fs) * im
    return (
        q_A,
        q_B,
        -gi - ge,
        gi,
        gi,
        -gi - ge,
        -aa,
        ab,
        V_A,
        V_B,
        aa,
        -ab,
        acc,
        aa * im,
        -ab * im,
        dFs_dx * im,
        (dFs_dv - dFf) * im,
        im,
    )
