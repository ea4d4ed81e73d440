"""Pacing to the wall clock: absolute frame deadlines on the monotonic clock, and the timing record of every frame.

Frame i of a run is released at its deadline d_i = w_0 + i P / F (P the frame period of simulated time [s], F the
real-time factor, w_0 the wall-clock start; ``time.monotonic_ns``, a clock no one sets). The pacer sleeps until
``spin_s`` before the deadline (``time.sleep``: ``clock_nanosleep`` on Linux, woken up late by the timer slack, 50 us
by default, and by the scheduler) and spins on the clock for the rest, so that the release is late by the spin
loop's resolution rather than by the sleep's wake-up jitter.

Per frame it records (ns): the lateness of the release (release - deadline), the compute time (wall time from the
release to the end of the frame's work: the next call of :meth:`Pacer.wait`) and the CPU time of this thread over
the same stretch (``time.thread_time_ns``: the work itself, without the time the process was not running). A frame
whose work ends after the next deadline is an overrun. What follows an overrun is the policy:

- ``catch_up``: the deadlines stay where they were; the next frames are released at once until the run is back on
  its schedule (simulated time keeps its fixed relation to the wall clock; a burst of late frames);
- ``skip``: the deadlines the frame missed are given up: the schedule shifts by whole frame periods to the first
  deadline still ahead (simulated time falls behind the wall clock by the skipped periods, counted in ``skipped``).

Either way the frame's simulated work is done (a model cannot leave out simulated time); the overrun is counted.
"""

from __future__ import annotations

import math
import time
from array import array

import numpy as np

from mobilecosim.errors import InputError

# spin for the last 0.3 ms before a deadline: above the sleep wake-up lateness of a standard Linux kernel (timer slack
# 50 us plus scheduling, measured at a median of about 0.1 ms on the project's shared machine, docs/realtime.md)
SPIN_S = 3.0e-4
OVERRUN_POLICIES = ("catch_up", "skip")
LATENESS_QUANTILES = (50.0, 99.0, 99.9)


class Pacer:
    """Releases frames of ``frame_s`` simulated seconds at their wall-clock deadlines (``rt_factor`` simulated
    seconds per wall second); ``overrun`` 'catch_up' or 'skip' (module docstring)."""

    def __init__(self, frame_s: float, rt_factor: float = 1.0, overrun: str = "catch_up", spin_s: float = SPIN_S):
        if not (math.isfinite(frame_s) and frame_s > 0):
            raise InputError(f"frame_ms={frame_s * 1e3!r} ms must be a positive number of milliseconds")
        if not (math.isfinite(rt_factor) and 0.01 <= rt_factor <= 1000.0):
            raise InputError(
                f"rt_factor={rt_factor!r} outside [0.01, 1000] (simulated seconds per wall second)",
                key="rt_factor",
                value=rt_factor,
            )
        if overrun not in OVERRUN_POLICIES:
            raise InputError(f"overrun={overrun!r} unknown; allowed: {', '.join(OVERRUN_POLICIES)}")
        self.frame_s, self.rt_factor, self.overrun, self.spin_s = float(frame_s), float(rt_factor), overrun, spin_s
        self.period_ns = int(round(frame_s / rt_factor * 1e9))
        self.spin_ns = int(spin_s * 1e9)
        self.lateness_ns = array("q")
        self.compute_ns = array("q")
        self.cpu_ns = array("q")
        self.overrun_flags = array("b")
        self.n_overruns = 0
        self.skipped = 0
        self._t0: int | None = None
        self._next: int = 0  # the deadline of the frame to release next
        self._released: int | None = None  # release time of the frame running now
        self._cpu0 = 0  # thread CPU time at that release

    def start(self) -> None:
        """The wall-clock start: frame 0 is released now."""
        now = time.monotonic_ns()
        self._t0 = now
        self._next = now

    def wait(self) -> int:
        """End the running frame (its compute time and overrun are recorded), wait for the next deadline and
        release the next frame; returns its lateness [ns]."""
        if self._t0 is None:
            self.start()
        now = time.monotonic_ns()
        if self._released is not None:
            self.compute_ns.append(now - self._released)
            self.cpu_ns.append(time.thread_time_ns() - self._cpu0)
            over = now > self._next
            self.overrun_flags.append(1 if over else 0)
            if over:
                self.n_overruns += 1
                if self.overrun == "skip":
                    missed = (now - self._next) // self.period_ns + 1
                    self._next += missed * self.period_ns
                    self.skipped += int(missed)
        deadline = self._next
        rest = deadline - now
        if rest > self.spin_ns:
            time.sleep((rest - self.spin_ns) * 1e-9)
        while True:
            now = time.monotonic_ns()
            if now >= deadline:
                break
        self._released = now
        self._cpu0 = time.thread_time_ns()
        late = now - deadline
        self.lateness_ns.append(late)
        self._next = deadline + self.period_ns
        return late

    def summary(self) -> dict:
        """Timing figures of the run: frames, overruns (and skipped periods), lateness and compute quantiles and
        maxima [ms] (NaN-free: None where there is no frame)."""
        return timing_summary(
            np.frombuffer(self.lateness_ns, dtype=np.int64),
            np.frombuffer(self.compute_ns, dtype=np.int64),
            self.n_overruns,
            self.skipped,
            self.frame_s,
            self.rt_factor,
            self.overrun,
            cpu_ns=np.frombuffer(self.cpu_ns, dtype=np.int64),
        )


def _q(x: np.ndarray, q: float) -> float | None:
    return float(np.percentile(x, q)) if x.size else None


def timing_summary(
    lateness_ns, compute_ns, overruns: int, skipped: int, frame_s: float, rt_factor: float, policy, cpu_ns=()
):
    """The summary of frame timings in ms: lateness, compute (wall) and compute CPU p50/p99/p99.9/max, overruns."""
    lat = np.asarray(lateness_ns, dtype=float) * 1e-6
    comp = np.asarray(compute_ns, dtype=float) * 1e-6
    cpu = np.asarray(cpu_ns, dtype=float) * 1e-6
    out = {
        "frames": int(lat.size),
        "frame_ms": frame_s * 1e3,
        "rt_factor": rt_factor,
        "wall_period_ms": frame_s / rt_factor * 1e3,
        "overrun_policy": policy,
        "overruns": int(overruns),
        "skipped_periods": int(skipped),
    }
    for name, x in (("lateness", lat), ("compute", comp), ("compute_cpu", cpu)):
        for q in LATENESS_QUANTILES:
            out[f"{name}_p{q:g}_ms".replace(".", "_")] = _q(x, q)
        out[f"{name}_max_ms"] = float(x.max()) if x.size else None
    out["compute_mean_ms"] = float(comp.mean()) if comp.size else None
    return out
