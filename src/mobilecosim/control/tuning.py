"""Ziegler–Nichols closed-loop tuning and the governor's load-step metrics.

Ziegler & Nichols (1942), "Optimum settings for automatic controllers", Trans. ASME 64: run the loop with
proportional action only, raise the gain until the loop oscillates with constant amplitude (ultimate gain Ku,
ultimate period Tu), then set a PI controller to Kp = 0.45 Ku, Ti = Tu/1.2.

The search is automated: :func:`oscillation_growth` measures the growth per period of a P-only response from the
successive peaks of the deviation, and :func:`find_ultimate_gain` brackets and bisects the gain where the growth is
one (neither growing nor decaying).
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


def oscillation_growth(t: np.ndarray, y: np.ndarray, t_from: float = 0.0) -> Oscillation:
    """Growth factor per period and period of the oscillation of ``y``, after ``t_from``.

    The extremes of ``y`` between successive crossings of its mean are found (one per half period). The period is
    the mean spacing of extremes of the same sign; the amplitude is taken peak-to-trough (so that an offset of the
    mean does not bias it), and the growth per period is exp(slope * period) of a least-squares line through
    log(amplitude) over time.
    """
    sel = t >= t_from
    t, y = t[sel], y[sel]
    d = y - np.mean(y)
    s = np.signbit(d)
    cross = np.nonzero(s[1:] != s[:-1])[0] + 1
    if cross.size < 6:
        return Oscillation(0.0, float("nan"), 0)
    pt, pv = [], []
    for a, b in zip(cross[:-1], cross[1:]):
        i = a + int(np.argmax(np.abs(d[a:b])))
        pt.append(t[i])
        pv.append(y[i])
    pt, pv = np.array(pt), np.array(pv)
    period = float(np.mean(pt[2:] - pt[:-2]))
    amp = np.abs(np.diff(pv))
    tm = 0.5 * (pt[1:] + pt[:-1])
    ok = amp > 0
    if ok.sum() < 3:
        return Oscillation(0.0, period, int(ok.sum()))
    slope = np.polyfit(tm[ok], np.log(amp[ok]), 1)[0]
    return Oscillation(float(np.exp(slope * period)), period, int(ok.sum()))


def find_ultimate_gain(response: Callable[[float], tuple[np.ndarray, np.ndarray]], k_start: float,
                       *, t_from: float = 0.0, rel_tol: float = 0.01, max_iter: int = 40) -> tuple[float, float]:
    """Ultimate gain Ku and period Tu of a P-only loop.

    ``response(K)`` runs the loop with proportional gain K (a small disturbance excites it) and returns (t, y);
    a response that raises SimulationError (the state left its range) counts as growing.
    The gain is scaled by 2 until the response grows, then bisected (geometrically) to ``rel_tol``.
    """
    def growth(k):
        try:
            t, y = response(k)
        except SimulationError:       # the loop left its range: it grows
            return float("inf"), float("nan")
        osc = oscillation_growth(t, y, t_from=t_from)
        return osc.growth_per_period, osc.period_s

    lo, hi = None, None
    k = k_start
    for _ in range(max_iter):
        g, _ = growth(k)
        if g > 1.0:
            hi = k
            if lo is not None:
                break
            k /= 2.0
        else:
            lo = k
            if hi is not None:
                break
            k *= 2.0
    if lo is None or hi is None:
        raise SimulationError(f"Ziegler-Nichols search found no ultimate gain from K={k_start:g} "
                              f"(bracket lo={lo}, hi={hi})")
    while hi / lo > 1.0 + rel_tol:
        mid = np.sqrt(lo * hi)
        g, _ = growth(mid)
        if g > 1.0:
            hi = mid
        else:
            lo = mid
    ku = np.sqrt(lo * hi)
    _, tu = growth(ku)
    return float(ku), float(tu)


@dataclass
class LoadStepMetrics:
    """Speed response to a load step (all relative to the target speed)."""

    overshoot_pct: float          # (max speed after the step - target) / target * 100 (rejection) or dip (acceptance)
    steady_state_error_pct: float  # |final - target| / target * 100, final = mean over the last window
    recovery_time_s: float        # from the step until the speed stays inside +-band of the final speed
    final_speed_rpm: float
    extreme_speed_rpm: float


def load_step_metrics(t: np.ndarray, speed_rpm: np.ndarray, t_step: float, target_rpm: float, *,
                      rejection: bool = True, band_pct: float = 1.0, final_window_s: float = 1.0) -> LoadStepMetrics:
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
