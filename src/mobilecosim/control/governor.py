"""Electronic engine governor: PI on shaft speed with tracking anti-windup (back-calculation).

The controller output is the *rack fraction* u in [0, 1]; the injected fuel per cylinder and cycle is
u * m_fl(omega), where m_fl is the engine's calibrated full-load fuel curve. The output is therefore bounded by zero
and by the full-load curve, as the paper's governor is (section 2.1.1). Discrete form at the ECU period dt
(forward Euler on the integrator, Åström & Hägglund 2006, "Advanced PID control", section 3.5):

    w_m = (Theta(t) - Theta(t - T_w)) / T_w      (segment speed: mean over the last window angle)
    e   = omega_target - w_m
    v   = Kp * e + I
    u   = clip(v, 0, 1)
    I  <- I + dt * (Ki * e + (u - v) / Tt)

The speed of a crank-angle engine carries the firing pulsation (two pulses per revolution for four cylinders).
An engine ECU measures speed as segment time: the time the crank takes to travel a fixed angle, usually one
firing interval, which removes the pulsation. The governor does the same: it keeps the shaft angle Theta of the
last GS_NBUF ticks (Theta advances by omega*dt per tick, exact for the master's held speed) and uses the mean speed
over the last window angle, T_w = window/w_m found by interpolation in that history. A window of 0 uses the
instantaneous speed.

Gains come from a Ziegler–Nichols closed-loop test (:mod:`mobilecosim.control.tuning`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.params.schema import P, ParameterSet, load_set

# kernel parameter layout
GP_KP, GP_KI, GP_TT, GP_UMIN, GP_UMAX, GP_WIN = 0, 1, 2, 3, 4, 5
GP_SIZE = 6
# kernel state layout: integrator, ticks seen, write position, then a ring buffer of shaft angle at past ticks
GS_I, GS_N, GS_POS, GS_WPREV, GS_BUF = 0, 1, 2, 3, 4
GS_NBUF = 64  # ring length [ticks]: 128 ms at 2 ms, a 180 deg window down to 235 r/min
GS_SIZE = GS_BUF + GS_NBUF


class GovernorParams(ParameterSet):
    """PI governor gains and limits (rack fraction output)."""

    kind = "governor"
    kp_1_per_rad_s: float = P(unit="1/(rad/s)", doc="proportional gain on speed error", ge=0.0, le=10.0)
    ki_1_per_rad: float = P(unit="1/rad", doc="integral gain on speed error", ge=0.0, le=100.0)
    tracking_time_s: float = P(unit="s", doc="anti-windup tracking time constant Tt", gt=1e-4, le=100.0)
    rack_min_1: float = P(unit="1", doc="lower output bound (fraction of full-load fuel)", ge=0.0, le=1.0)
    rack_max_1: float = P(unit="1", doc="upper output bound (fraction of full-load fuel)", ge=0.0, le=1.0)
    ecu_period_s: float = P(unit="s", doc="controller sample period", gt=1e-5, le=0.1)
    speed_window_deg: float = P(
        unit="deg CA", doc="angle over which the speed is measured (segment time); 0 = none", ge=0.0, le=720.0
    )
    ultimate_gain_1_per_rad_s: float = P(
        unit="1/(rad/s)", doc="Ziegler-Nichols ultimate gain Ku found by test", ge=0.0, le=100.0
    )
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
        gp[GP_WIN] = math.radians(p.speed_window_deg)
        return gp

    @staticmethod
    def initial_state(rack_1: float = 0.0, omega_rad_s: float | None = None, dt_s: float | None = None) -> np.ndarray:
        """State with the integrator preset so that the output is ``rack_1`` at zero error (bumpless start).

        With ``omega_rad_s`` and ``dt_s`` the speed history is filled as if the shaft had run at that speed for
        the whole history (a start from steady running); otherwise the history is empty."""
        gs = np.zeros(GS_SIZE)
        gs[GS_I] = rack_1
        if omega_rad_s is not None and dt_s is not None:
            # angles at the start of the last GS_NBUF ticks, the newest (index GS_NBUF-1) one tick ago
            gs[GS_BUF : GS_BUF + GS_NBUF] = (np.arange(GS_NBUF) - GS_NBUF) * omega_rad_s * dt_s
            gs[GS_N] = GS_NBUF
            gs[GS_POS] = 0
            gs[GS_WPREV] = omega_rad_s
        return gs


@njit(cache=True)
def measured_speed(gs, window_rad, omega, dt):
    """Segment-time speed [rad/s] at the start of a tick: the mean speed over the last ``window_rad`` of travel.

    Called once per tick with the speed ``omega`` [rad/s] the tick will be held at. The shaft angle at the start of
    each tick, Theta_k = Theta_{k-1} + omega_{k-1} dt, is kept in a ring buffer; the window is found by walking
    back until Theta_k - Theta_{k-j} >= window, interpolating linearly inside tick k-j (speed is held in a tick).
    While the history is shorter than the window, the mean over the whole history is used; with no history or
    a window of 0, ``omega`` itself.
    """
    nb = GS_NBUF
    n = int(gs[GS_N])
    pos = int(gs[GS_POS])
    if n == 0:
        theta = 0.0
    else:
        theta = gs[GS_BUF + (pos - 1) % nb] + gs[GS_WPREV] * dt
    gs[GS_BUF + pos] = theta
    pos = (pos + 1) % nb
    gs[GS_POS] = pos
    if n < nb:
        n += 1
        gs[GS_N] = n
    gs[GS_WPREV] = omega
    if window_rad <= 0.0 or n < 2:
        return omega
    # theta_{k-j} is at buffer position pos-1-j
    for j in range(1, n):
        th_j = gs[GS_BUF + (pos - 1 - j) % nb]
        if theta - th_j >= window_rad:
            th_j1 = gs[GS_BUF + (pos - j) % nb]
            d = th_j1 - th_j
            frac = (window_rad - (theta - th_j1)) / d
            return window_rad / ((j - 1 + frac) * dt)
    th_old = gs[GS_BUF + (pos - n) % nb]
    return (theta - th_old) / ((n - 1) * dt)


@njit(cache=True)
def governor_step(gs, gp, omega_target, omega, dt):
    """One ECU step. Returns the rack fraction u in [rack_min, rack_max]; updates the integrator in ``gs``.

    omega_target, omega in rad/s; dt in s.
    """
    e = omega_target - measured_speed(gs, gp[GP_WIN], omega, dt)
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
