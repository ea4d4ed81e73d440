"""Ziegler–Nichols closed-loop tuning and the governor's load-step metrics.

Ziegler & Nichols (1942), "Optimum settings for automatic controllers", Trans. ASME 64: run the loop with
proportional action only, raise the gain until the loop oscillates with constant amplitude (ultimate gain Ku,
ultimate period Tu), then set a PI controller to Kp = 0.45 Ku, Ti = Tu/1.2.

The search is automated: :func:`oscillation_growth` measures the growth per period of a P-only response from the
successive peaks of the deviation, and :func:`find_ultimate_gain` brackets and bisects the gain where the growth is
one (neither growing nor decaying).
The growth is measured by fitting a damped sinusoid, so that measurement noise (the firing pulsation left over in
the speed signal) does not decide it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from mobilecosim.errors import SimulationError


@dataclass
class Oscillation:
    """Measured oscillation of a signal: growth factor per period (>1 grows) and mean period [s]."""

    growth_per_period: float
    period_s: float
    n_peaks: int


def oscillation_growth(
    t: np.ndarray, y: np.ndarray, t_from: float = 0.0, t_to: float | None = None, f_max_hz: float | None = None
) -> Oscillation:
    """Growth factor per period and period of the dominant oscillation of ``y`` in [t_from, t_to].

    ``f_max_hz``: only oscillations below this frequency are considered (e.g. below the firing frequency, whose
    forced residue in a speed signal is not the loop's own oscillation).

    A damped sinusoid y = c + d t + A exp(s t) sin(w t + phi) is fitted by least squares (scipy curve_fit) with
    the initial frequency from the FFT peak of the detrended signal; growth per period = exp(s 2 pi / w).
    A fit is robust to the small residue of the firing pulsation that a zero-crossing count is not.
    """
    from scipy.optimize import curve_fit

    sel = (t >= t_from) & ((t <= t_to) if t_to is not None else True)
    t, y = t[sel], y[sel]
    if t.size < 16:
        return Oscillation(0.0, float("nan"), 0)
    tt = t - t[0]
    lin = np.polyfit(tt, y, 1)
    d = y - np.polyval(lin, tt)
    if np.max(np.abs(d)) == 0.0:
        return Oscillation(0.0, float("nan"), 0)
    dt = float(np.median(np.diff(tt)))
    spec = np.abs(np.fft.rfft(d * np.hanning(d.size)))
    freqs = np.fft.rfftfreq(d.size, dt)
    band = freqs < (f_max_hz if f_max_hz is not None else np.inf)
    band[0] = False
    if not band.any():
        return Oscillation(0.0, float("nan"), 0)
    k = int(np.argmax(np.where(band, spec, -1.0)))
    w0 = 2 * np.pi * freqs[k]
    w_hi = 2 * np.pi * f_max_hz if f_max_hz is not None else np.inf
    a0 = float(np.max(np.abs(d)))

    def model(x, c, dd, A, s, w, ph):
        return c + dd * x + A * np.exp(np.clip(s * x, -700.0, 700.0)) * np.sin(w * x + ph)

    best = None
    for ph0 in (0.0, np.pi / 2, np.pi, 3 * np.pi / 2):
        for s0 in (-2.0 * w0 / (2 * np.pi), 0.0):
            try:
                lo = [-np.inf, -np.inf, -np.inf, -np.inf, 0.0, -np.inf]
                hi = [np.inf, np.inf, np.inf, np.inf, w_hi, np.inf]
                popt, _ = curve_fit(
                    model, tt, y, p0=[lin[1], lin[0], a0, s0, min(w0, 0.99 * w_hi), ph0], bounds=(lo, hi), maxfev=4000
                )
            except (RuntimeError, ValueError):
                continue
            r = float(np.sum((model(tt, *popt) - y) ** 2))
            if best is None or r < best[0]:
                best = (r, popt)
    if best is None:
        return Oscillation(0.0, float("nan"), 0)
    _, (c, dd, A, s, w, ph) = best
    w = abs(w)
    if w <= 0:
        return Oscillation(0.0, float("nan"), 0)
    period = 2 * np.pi / w
    return Oscillation(float(np.exp(s * period)), float(period), int(tt[-1] / period))


K_START_1_PER_RAD_S = 0.05  # first gain of the search [1/(rad/s)] (rack per rad/s of speed error): the
# production start of `governor tune`; the search doubles or halves from there
REL_TOL = 0.01  # the search stops when the bracket of Ku is narrower than this (relative)


def find_ultimate_gain(
    response: Callable[[float], tuple[np.ndarray, np.ndarray]],
    k_start: float = K_START_1_PER_RAD_S,
    *,
    t_from: float = 0.0,
    t_to: float | None = None,
    f_max_hz: float | None = None,
    rel_tol: float = REL_TOL,
    max_iter: int = 40,
) -> tuple[float, float]:
    """Ultimate gain Ku and period Tu of a P-only loop.

    ``response(K)`` runs the loop with proportional gain K (a small disturbance excites it) and returns (t, y);
    a response that raises SimulationError (the state left its range) counts as growing.
    From ``k_start`` (default: the production start :data:`K_START_1_PER_RAD_S`) the gain is scaled by 2 until the
    response grows (or halved until it decays), then bisected (geometrically) to ``rel_tol``; ``max_iter`` bounds
    the doublings, so Ku may lie up to 2**max_iter away from the start.
    """

    def growth(k):
        try:
            t, y = response(k)
        except SimulationError:  # the loop left its range: it grows
            return float("inf"), float("nan")
        osc = oscillation_growth(t, y, t_from=t_from, t_to=t_to, f_max_hz=f_max_hz)
        return osc.growth_per_period, osc.period_s

    lo, hi = None, None
    lo_period = float("nan")
    k = k_start
    for _ in range(max_iter):
        g, per = growth(k)
        if g > 1.0:
            hi = k
            if lo is not None:
                break
            k /= 2.0
        else:
            lo, lo_period = k, per
            if hi is not None:
                break
            k *= 2.0
    if lo is None or hi is None:
        raise SimulationError(
            f"Ziegler-Nichols search found no ultimate gain from K={k_start:g} (bracket lo={lo}, hi={hi})"
        )
    while hi / lo > 1.0 + rel_tol:
        mid = np.sqrt(lo * hi)
        g, per = growth(mid)
        if g > 1.0:
            hi = mid
        else:
            lo, lo_period = mid, per
    ku = np.sqrt(lo * hi)
    # the period is that of the highest gain still decaying (within rel_tol of Ku): a run past Ku may have
    # been stopped by saturation before its period could be measured
    tu = lo_period
    if not np.isfinite(tu):
        raise SimulationError(f"Ziegler-Nichols search: no oscillation period measured at K={lo:g}")
    return float(ku), float(tu)


@dataclass
class LoadStepMetrics:
    """Speed response to a load step (all relative to the target speed)."""

    overshoot_pct: float  # (max speed after the step - target) / target * 100 (rejection) or dip (acceptance)
    steady_state_error_pct: float  # |final - target| / target * 100, final = mean over the last window
    recovery_time_s: float  # from the step until the speed stays inside +-band of the final speed
    final_speed_rpm: float
    extreme_speed_rpm: float


def load_step_metrics(
    t: np.ndarray,
    speed_rpm: np.ndarray,
    t_step: float,
    target_rpm: float,
    *,
    rejection: bool = True,
    band_pct: float = 1.0,
    final_window_s: float = 1.0,
) -> LoadStepMetrics:
    """Metrics of a load step at ``t_step``.

    Recovery time: the time after the step after which the speed stays within +-``band_pct`` % of the final speed
    (the mean over the last ``final_window_s``), to the end of the record. The record must extend at least
    ``final_window_s`` past the last excursion for the figure to mean anything; the caller chooses the length.
    """
    after = t >= t_step
    ta, wa = t[after], speed_rpm[after]
    final = float(np.mean(wa[ta >= ta[-1] - final_window_s]))
    ext = float(wa.max() if rejection else wa.min())
    over = (ext - target_rpm) / target_rpm * 100.0 if rejection else (target_rpm - ext) / target_rpm * 100.0
    sse = abs(final - target_rpm) / target_rpm * 100.0
    outside = np.abs(wa - final) > band_pct / 100.0 * final
    if not outside.any():
        rec = 0.0
    else:
        last = np.nonzero(outside)[0][-1]
        rec = float(ta[min(last + 1, ta.size - 1)] - t_step)
    return LoadStepMetrics(float(over), float(sse), rec, final, ext)


def segment_mean(t: np.ndarray, y: np.ndarray, window_s: float) -> np.ndarray:
    """Mean of ``y`` over the trailing window of ``window_s`` at every sample (exact for piecewise-constant y).

    Used on the shaft speed with the firing interval as the window, it is the segment-time speed an ECU measures
    (angle travelled / time) and removes the firing pulsation completely. Samples closer than ``window_s`` to the
    start average over what is there.
    """
    h = np.diff(t, append=t[-1] + (t[-1] - t[-2] if t.size > 1 else 1.0))
    cum = np.concatenate([[0.0], np.cumsum(y * h)])
    tt = np.concatenate([[t[0]], t + h])
    t_end = t + h
    t_start = np.maximum(t_end - window_s, t[0])
    area = np.interp(t_end, tt, cum) - np.interp(t_start, tt, cum)
    return area / (t_end - t_start)


def angle_window_mean(t: np.ndarray, y: np.ndarray, omega_rad_s: np.ndarray, window_rad: float) -> np.ndarray:
    """Mean of ``y`` over the trailing window of ``window_rad`` of shaft travel, at every sample.

    ``y`` and ``omega_rad_s`` are held over each sample interval (the master's ticks); the window start is found
    on the shaft angle Theta = integral of omega dt, so the window follows the speed (one engine cycle is 4 pi).
    Samples closer to the start than the window average over what is there.
    """
    h = np.diff(t, append=t[-1] + (t[-1] - t[-2] if t.size > 1 else 1.0))
    tt = np.concatenate([[t[0]], t + h])
    theta = np.concatenate([[0.0], np.cumsum(omega_rad_s * h)])
    cum = np.concatenate([[0.0], np.cumsum(y * h)])
    t_start = np.interp(np.maximum(theta[1:] - window_rad, 0.0), theta, tt)
    area = cum[1:] - np.interp(t_start, tt, cum)
    return area / (tt[1:] - t_start)
