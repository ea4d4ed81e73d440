"""Hydraulic motor with an inertia load through a gear (a swing drive). Theory: docs/theory/hydraulics_components.md,
"Hydraulic motor with an inertia load".

Ports A, B (p_A > p_B drives positive rotation); states: load angle theta [rad] (the swing angle) and load speed
Omega [rad/s]; input: external torque T_ext [N m] on the load (positive along +theta). The motor turns at
omega = i Omega (i: gear ratio, motor over load). Its flows and losses are the pump's loss model of
:mod:`mobilecosim.hydraulics.pump` run as a motor (one copy of each law: Wilson's laminar leakage of
:func:`~mobilecosim.hydraulics.pump.loss_flows`, the loss torques of
:func:`~mobilecosim.hydraulics.pump.torque_terms_s`), with D = V_d/(2 pi) per radian and dp = p_A - p_B:

    q_A = -(D omega + Cs D dp/mu),     q_B = +(D omega + Cs D dp/mu)
    T_m = D dp - tanh(omega/omega_e) (Cv mu D |omega| + Ch rho D^(5/3) omega^2 + Cf D |dp| + T_c)
    (J_L + i^2 J_m) Omega' = i T_m - b_L Omega + T_ext,    theta' = Omega

The loss torque opposes the rotation; its sign is smoothed by tanh over |omega| < omega_e (a motor reverses and
stands still, where the pump's loss torques, written for one direction, would jump). The compressibility flow loss
of the pump model is left out (the port volumes hold the oil's compliance).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mobilecosim.hydraulics.components.laws import smooth_sign
from mobilecosim.hydraulics.pump import loss_flows, torque_terms_s
from mobilecosim.params.schema import P, ParameterSet

_torque_terms = njit(inline="always")(torque_terms_s.py_func)

(
    MO_D,
    MO_CS,
    MO_CV,
    MO_CF,
    MO_CH,
    MO_TC,
    MO_MU,
    MO_INV_MU,
    MO_RHO,
    MO_D53,
    MO_W_EPS,
    MO_RATIO,
    MO_INV_J,
    MO_B_LOAD,
) = range(14)
N_MO = 14
PORTS = ("A", "B")  # p_A > p_B turns it forward
INPUTS = ("torque_Nm",)  # external torque on the load


class MotorParams(ParameterSet):
    """Parameters of one hydraulic motor with its gear and inertia load (SI). Loss coefficients in the pump model's
    dimensionless form (:class:`~mobilecosim.hydraulics.params.PumpParams`)."""

    kind = "hydraulic_motor"
    displacement_m3_rev: float = P(unit="m^3/rev", doc="motor displacement", gt=1e-7, lt=1e-2)
    leak_laminar_Cs_1: float = P(unit="1", doc="laminar leakage A -> B: Q_L = Cs*D*dp/mu", ge=0, lt=1e-6)
    torque_viscous_Cv_1: float = P(unit="1", doc="viscous torque loss: T = Cv*mu*D*omega", ge=0, lt=1e7)
    torque_coulomb_Cf_1: float = P(unit="1", doc="pressure-proportional torque loss: T = Cf*D*|dp|", ge=0, lt=0.5)
    torque_hydrodynamic_Ch_1: float = P(
        unit="1", doc="hydrodynamic torque loss: T = Ch*rho*D^(5/3)*omega^2", ge=0, lt=1e3
    )
    torque_constant_Nm: float = P(unit="N m", doc="constant torque loss (seals, bearings)", ge=0, lt=1e3)
    speed_smoothing_rad_s: float = P(
        unit="rad/s", doc="motor speed over which the loss torque's sign is smoothed (tanh)", gt=1e-4, lt=10.0
    )
    gear_ratio_1: float = P(unit="1", doc="motor speed over load speed", gt=0.01, lt=1e4)
    motor_inertia_kg_m2: float = P(unit="kg m^2", doc="rotor inertia at the motor shaft", gt=0, lt=10.0)
    load_inertia_kg_m2: float = P(unit="kg m^2", doc="load inertia at the load (swing) axis", ge=0, lt=1e8)
    load_viscous_Nms_rad: float = P(unit="N m s/rad", doc="viscous friction of the load axis", ge=0, lt=1e7)

    def state_names(self) -> tuple[str, ...]:
        """Names of the own states."""
        return ("load_angle_rad", "load_speed_rad_s")

    @property
    def inertia_at_load_kg_m2(self) -> float:
        """Inertia J_L + i^2 J_m at the load axis [kg m^2]."""
        return self.load_inertia_kg_m2 + self.gear_ratio_1**2 * self.motor_inertia_kg_m2

    def pack(self, density_kg_m3: float, dynamic_viscosity_Pa_s: float) -> np.ndarray:
        """Slice of the circuit's packed parameter vector (layout MO_*), at the oil's density [kg/m^3] and dynamic
        viscosity [Pa s]."""
        s = np.zeros(N_MO)
        D = self.displacement_m3_rev / (2.0 * math.pi)
        s[MO_D] = D
        s[MO_CS] = self.leak_laminar_Cs_1
        s[MO_CV] = self.torque_viscous_Cv_1
        s[MO_CF] = self.torque_coulomb_Cf_1
        s[MO_CH] = self.torque_hydrodynamic_Ch_1
        s[MO_TC] = self.torque_constant_Nm
        s[MO_MU] = dynamic_viscosity_Pa_s
        s[MO_INV_MU] = 1.0 / dynamic_viscosity_Pa_s
        s[MO_RHO] = density_kg_m3
        s[MO_D53] = D ** (5.0 / 3.0)
        s[MO_W_EPS] = self.speed_smoothing_rad_s
        s[MO_RATIO] = self.gear_ratio_1
        s[MO_INV_J] = 1.0 / self.inertia_at_load_kg_m2
        s[MO_B_LOAD] = self.load_viscous_Nms_rad
        return s


@njit(inline="always")
def motor_loss_torque(w, o, omega, dp):
    """Loss torque [N m] at motor speed omega [rad/s] and dp = p_A - p_B [Pa] (opposes the rotation), and its
    partials d/d omega [N m s/rad], d/d dp [m^3/rad]."""
    D = w[o + MO_D]
    _, t_v, t_h, t_f, t_c = _torque_terms(
        D,
        w[o + MO_CV],
        w[o + MO_CF],
        w[o + MO_CH],
        w[o + MO_TC],
        w[o + MO_MU],
        w[o + MO_RHO],
        w[o + MO_D53],
        0.0,
        1.0,
        dp,
        omega,
    )
    m = t_v + t_h + t_f + t_c
    sw = 1.0 if omega >= 0.0 else -1.0
    sp = 1.0 if dp >= 0.0 else -1.0
    dm_dw = w[o + MO_CV] * w[o + MO_MU] * D * sw + 2.0 * w[o + MO_CH] * w[o + MO_RHO] * w[o + MO_D53] * omega
    dm_dp = w[o + MO_CF] * D * sp
    sg, dsg = smooth_sign(omega, w[o + MO_W_EPS])
    return sg * m, dsg * m + sg * dm_dw, sg * dm_dp


@njit(inline="always")
def motor_flow(w, o, p_A, p_B, theta, Omega, t_ext):
    """Hydraulic motor with a geared inertia load: parameters at w[o:o+N_MO] (layout MO_*), port pressures p_A, p_B
    [Pa], load angle theta [rad] (no law depends on it), load speed Omega [rad/s], external torque t_ext [N m] on
    the load.

    Returns a tuple of 11:
      q_A, q_B                         flows into the port nodes [m^3/s] (q_B = -q_A)
      dq_A/dp_A (= -dq_A/dp_B = -dq_B/dp_A = dq_B/dp_B)  [m^3/(s Pa)]
      dq_A/dOmega (= -dq_B/dOmega)     [m^3/rad]
      Omega', dOmega'/dp_A (= -dOmega'/dp_B), dOmega'/dOmega, dOmega'/dt_ext    [rad/s^2 ...]
      T_m, omega, T_loss               motor torque [N m], motor speed [rad/s], loss torque [N m] (outputs)
    and theta' = Omega."""
    D = w[o + MO_D]
    i = w[o + MO_RATIO]
    ij = w[o + MO_INV_J]
    dp = p_A - p_B
    omega = i * Omega
    q_leak, _ = loss_flows(D, w[o + MO_CS], 0.0, w[o + MO_INV_MU], dp, 1.0, omega, 0.0)
    g_leak = w[o + MO_CS] * D * w[o + MO_INV_MU]
    q = D * omega + q_leak
    tl, dtl_dw, dtl_dp = motor_loss_torque(w, o, omega, dp)
    t_m = D * dp - tl
    acc = (i * t_m - w[o + MO_B_LOAD] * Omega + t_ext) * ij
    return (
        -q,
        q,
        -g_leak,
        -D * i,
        acc,
        i * (D - dtl_dp) * ij,
        (-i * i * dtl_dw - w[o + MO_B_LOAD]) * ij,
        ij,
        t_m,
        omega,
        tl,
    )
