"""Electronic engine governor: PI on shaft speed with tracking anti-windup (back-calculation).

The controller output is the *rack fraction* u in [0, 1]; the injected fuel per cylinder and cycle is
u * m_fl(omega), where m_fl is the engine's calibrated full-load fuel curve. The output is therefore bounded by zero
and by the full-load curve, as the paper's governor is (section 2.1.1). Discrete form at the ECU period dt
(forward Euler on the integrator, Åström & Hägglund 2006, "Advanced PID control", section 3.5):

    e   = omega_target - omega
    v   = Kp * e + I
    u   = clip(v, 0, 1)
    I  <- I + dt * (Ki * e + (u - v) / Tt)

Gains come from a Ziegler–Nichols closed-loop test (:mod:`mobilecosim.control.tuning`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mobilecosim.params.schema import P, ParameterSet, load_set

# kernel parameter layout
GP_KP, GP_KI, GP_TT, GP_UMIN, GP_UMAX = 0, 1, 2, 3, 4
GP_SIZE = 5
# kernel state layout
GS_I = 0
GS_SIZE = 1


class GovernorParams(ParameterSet):
    """PI governor gains and limits (rack fraction output)."""

    kind = "governor"
    kp_1_per_rad_s: float = P(unit="1/(rad/s)", doc="proportional gain on speed error", ge=0.0, le=10.0)
    ki_1_per_rad: float = P(unit="1/rad", doc="integral gain on speed error", ge=0.0, le=100.0)
    tracking_time_s: float = P(unit="s", doc="anti-windup tracking time constant Tt", gt=1e-4, le=100.0)
    rack_min_1: float = P(unit="1", doc="lower output bound (fraction of full-load fuel)", ge=0.0, le=1.0)
    rack_max_1: float = P(unit="1", doc="upper output bound (fraction of full-load fuel)", ge=0.0, le=1.0)
    ecu_period_s: float = P(unit="s", doc="controller sample period", gt=1e-5, le=0.1)
    ultimate_gain_1_per_rad_s: float = P(unit="1/(rad/s)", doc="Ziegler-Nichols ultimate gain Ku found by test", ge=0.0, le=100.0)
    ultimate_period_s: float = P(unit="s", doc="Ziegler-Nichols ultimate period Tu found by test", ge=0.0, le=100.0)


class Governor:
    """PI speed governor; holds validated gains and packs them for :func:`governor_step`."""

    def __init__(self, params: GovernorParams):
        if params.rack_min_1 >= params.rack_max_1:
            from mobilecosim.errors import ParameterError
            raise ParameterError(f"governor: rack_min_1={params.rack_min_1} must be < rack_max_1={params.rack_max_1}")
        self.params = params

    @classmethod
    def from_set(cls, name_or_path: str = "default") -> "Governor":
        """Load a shipped governor set by name, or a YAML file."""
        return cls(load_set(GovernorParams, name_or_path))

    def kernel_args(self) -> np.ndarray:
        """Packed parameter array for :func:`governor_step`."""
        p = self.params
        gp = np.zeros(GP_SIZE)
        gp[GP_KP], gp[GP_KI], gp[GP_TT] = p.kp_1_per_rad_s, p.ki_1_per_rad, p.tracking_time_s
        gp[GP_UMIN], gp[GP_UMAX] = p.rack_min_1, p.rack_max_1
        return gp

    @staticmethod
    def initial_state(rack_1: float = 0.0) -> np.ndarray:
        """State with the integrator preset so that the output is ``rack_1`` at zero error (bumpless start)."""
        gs = np.zeros(GS_SIZE)
        gs[GS_I] = rack_1
        return gs


@njit(cache=True)
def governor_step(gs, gp, omega_target, omega, dt):
    """One ECU step. Returns the rack fraction u in [rack_min, rack_max]; updates the integrator in ``gs``.

    omega_target, omega in rad/s; dt in s.
    """
    e = omega_target - omega
    v = gp[GP_KP] * e + gs[GS_I]
    u = v
    if u < gp[GP_UMIN]:
        u = gp[GP_UMIN]
    elif u > gp[GP_UMAX]:
        u = gp[GP_UMAX]
    gs[GS_I] += dt * (gp[GP_KI] * e + (u - v) / gp[GP_TT])
    return u


def ziegler_nichols_pi(ku: float, tu: float) -> tuple[float, float]:
    """Ziegler & Nichols (1942) closed-loop rule for PI: Kp = 0.45 Ku, Ti = Tu / 1.2. Returns (Kp, Ki = Kp/Ti)."""
    kp = 0.45 * ku
    ti = tu / 1.2
    return kp, kp / ti
