"""Slider-crank kinematics of a reciprocating piston (Heywood 1988, sec. 2.2).

V(theta) = V_c + (pi B^2 / 4) * (l + a - a cos(theta) - sqrt(l^2 - a^2 sin^2(theta))),  a = S/2,
V_c = V_d / (r_c - 1); theta = 0 at top dead centre.
"""

import math

from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.units import BAR_PA

FOUR_PI = 4.0 * math.pi  # crank angle of one four-stroke cycle (720 deg CA) [rad]


def bmep_bar(torque_Nm, displacement_m3: float):
    """Brake mean effective pressure [bar] of a brake torque [N m] (a float or an array): 4 pi T / V_d, the work
    of one four-stroke cycle per swept volume (Heywood 1988, sec. 2.7)."""
    return FOUR_PI * torque_Nm / displacement_m3 / BAR_PA


@njit(cache=True, error_model="numpy")
def cylinder_volume(theta_rad, bore_m, stroke_m, conrod_m, compression_ratio):
    """Cylinder volume [m^3] at crank angle ``theta_rad`` [rad, 0 = TDC]."""
    a = 0.5 * stroke_m
    area = 0.25 * math.pi * bore_m * bore_m
    v_c = area * stroke_m / (compression_ratio - 1.0)
    s = math.sin(theta_rad)
    x = conrod_m + a - a * math.cos(theta_rad) - math.sqrt(conrod_m * conrod_m - a * a * s * s)
    return v_c + area * x


@njit(cache=True, error_model="numpy")
def piston_position(theta_rad, stroke_m, conrod_m):
    """Distance of the piston from its TDC position [m] at crank angle ``theta_rad`` [rad]."""
    a = 0.5 * stroke_m
    s = math.sin(theta_rad)
    return conrod_m + a - a * math.cos(theta_rad) - math.sqrt(conrod_m * conrod_m - a * a * s * s)


@njit(cache=True, inline="always", error_model="numpy")
def cylinder_volume_sc(sin_theta, cos_theta, bore_m, stroke_m, conrod_m, compression_ratio):
    """Cylinder volume [m^3] from sin and cos of the crank angle (the kernel advances them by rotation)."""
    a = 0.5 * stroke_m
    area = 0.25 * math.pi * bore_m * bore_m
    v_c = area * stroke_m / (compression_ratio - 1.0)
    x = conrod_m + a - a * cos_theta - math.sqrt(conrod_m * conrod_m - a * a * sin_theta * sin_theta)
    return v_c + area * x
