"""Line volume and hose compliance, and the pressure rate of a node. Theory: docs/theory/hydraulics_components.md,
"Line volume and hose compliance".

A node holds the oil volumes V_i its components add (lines, hoses, cylinder chambers, valve passages) and the
wall compliances C_w,i = dV_wall/dp of hoses (Merritt, Hydraulic Control Systems, 1967: the effective bulk modulus of a
container, 1/beta_e = 1/beta_oil + 1/beta_wall). Mass balance of the node, with E(p) the oil's effective bulk
modulus (:func:`mobilecosim.hydraulics.fluid.bulk_modulus`) and sum q the flows into the node (the volume changes
of moving boundaries, -A v of a piston, included):

    (V / E(p) + C_w) p' = sum q,        V = sum V_i,  C_w = sum C_w,i

A line of inner diameter d and length l adds V = pi d^2 l / 4 and, for a hose of wall modulus K_w
(1/K_w = dV/(V dp) of the hose alone), C_w = V / K_w; a two-port line also has the laminar (Hagen-Poiseuille)
resistance q = pi d^4 (p_a - p_b) / (128 mu l) (:func:`line_flow`; fully developed laminar flow, Re < 2300).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.params.schema import P, ParameterSet

LN_VOLUME, LN_C_WALL, LN_G_LAM = range(3)
N_LN = 3
PORTS = ("a", "b")  # a two-port line; a one-port volume uses "a" only
INPUTS: tuple[str, ...] = ()


class LineParams(ParameterSet):
    """Parameters of one line or hose (SI)."""

    kind = "line"
    inner_diameter_m: float = P(unit="m", doc="inner diameter", gt=1e-3, lt=0.2)
    length_m: float = P(unit="m", doc="length", gt=1e-3, lt=100.0)
    wall_modulus_Pa: float = P(
        unit="Pa",
        doc="volumetric stiffness of the wall, V dp/dV of the empty line (steel tube ~1e11, hose ~1e9)",
        gt=1e7,
        lt=1e13,
    )

    @property
    def volume_m3(self) -> float:
        """Oil volume pi d^2 l / 4 [m^3]."""
        return 0.25 * math.pi * self.inner_diameter_m**2 * self.length_m

    def pack(self, dynamic_viscosity_Pa_s: float) -> np.ndarray:
        """Slice of the circuit's packed parameter vector (layout LN_*): volume [m^3], wall compliance [m^3/Pa],
        laminar conductance [m^3/(s Pa)] at the oil's dynamic viscosity [Pa s]."""
        s = np.zeros(N_LN)
        d = self.inner_diameter_m
        s[LN_VOLUME] = self.volume_m3
        s[LN_C_WALL] = self.volume_m3 / self.wall_modulus_Pa
        s[LN_G_LAM] = math.pi * d**4 / (128.0 * dynamic_viscosity_Pa_s * self.length_m)
        return s


@njit(inline="always")
def node_pressure_rate(sum_q, volume, c_wall, E, dE):
    """Pressure rate p' [Pa/s] of a node and its partials: (p', dp'/d sum_q, dp'/dp, dp'/dV), from the sum of the
    flows into it [m^3/s], its oil volume V [m^3], wall compliance C_w [m^3/Pa] and the bulk modulus E(p) [Pa] with
    dE/dp [-] at its pressure. dp'/dV gives the Jacobian entry of a state that moves a boundary (dV/dx dp'/dV)."""
    cap = volume / E + c_wall
    ic = 1.0 / cap
    rate = sum_q * ic
    d_cap_dp = -volume * dE / (E * E)
    return rate, ic, -rate * ic * d_cap_dp, -rate * ic / E


@njit(inline="always")
def line_flow(w, o, p_a, p_b):
    """Laminar flow [m^3/s] a -> b along a two-port line (parameters at w[o:o+N_LN]) and dq/dp_a (= -dq/dp_b)."""
    g = w[o + LN_G_LAM]
    return g * (p_a - p_b), g
