"""The coupled benchmark of ``benchmarks/cosim.py`` in thread CPU time instead of wall time (issue 12).

On the shared project machine several jobs are pinned to the same core, so the wall-clock ``realtime_ratio`` of
``cosim.py`` grows with the number of jobs on that core (seen: 0.013 quiet, 0.07 with four jobs on core 1). The
CPU time of this thread counts only the time it ran; it is still inflated on a loaded machine (seen: 0.026 for the
0.013 loop at load average 4: the virtual cores share physical units and the host's scheduling is not seen by the
guest), so compare trees interleaved, never against a figure of another session. The coupled loop's cost per
simulated second is the difference of two runs of the same scenario (10 s and 1 s simulated), which cancels the
start-up (steady engine state, phase-corrected start speed) that ``cosim.py`` excludes by timing the loop alone.
Minimum over rounds: the least disturbed.

Run:  python benchmarks/cosim_cpu.py [--rounds N]   (pins itself to one core; prints the figure, writes
benchmarks/results/cosim_cpu.json)
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from _results import write_json  # noqa: E402
from cosim import SCEN  # noqa: E402  (benchmarks/cosim.py, beside this script: the same scenario)

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem

OUT = Path(__file__).with_name("results") / "cosim_cpu.json"
LONG_S = 10.0  # simulated seconds of the long run (as cosim.py)
SHORT_S = 1.0  # ... of the short run whose cost (start-up + 1 s) is subtracted


def _cpu(system: CoupledSystem, duration_s: float) -> float:
    sc = Scenario.from_dict({**SCEN, "duration_s": duration_s})
    t0 = time.thread_time()
    system.simulate(sc)
    return time.thread_time() - t0


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    system = CoupledSystem.default()
    system.simulate(Scenario.from_dict({**SCEN, "duration_s": 0.01}))  # compile / load the cache
    ratios = []
    for _ in range(a.rounds):
        long_cpu = _cpu(system, LONG_S)
        short_cpu = _cpu(system, SHORT_S)
        ratios.append((long_cpu - short_cpu) / (LONG_S - SHORT_S))
    best = min(ratios)
    doc = {
        "benchmark": "coupled engine + LS pump co-simulation, thread CPU time per simulated second, one core",
        "scenario": SCEN,
        "rounds": a.rounds,
        "realtime_ratio_cpu": best,
        "realtime_ratio_cpu_all": ratios,
        "goal_realtime_ratio": 0.01,
        "load_average": os.getloadavg(),
    }
    print(
        f"coupled loop, thread CPU time: realtime_ratio = {best:.4f} (min of {a.rounds}; all "
        + ", ".join(f"{r:.4f}" for r in ratios)
        + f"); load average {os.getloadavg()[0]:.2f}"
    )
    write_json(doc, OUT)
    return doc


if __name__ == "__main__":
    main()
