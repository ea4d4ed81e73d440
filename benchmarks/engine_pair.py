"""Paired engine-kernel timing of several source trees on one shared core (issue 12).

On the project's shared machine wall time and even CPU time of one run depend on what else runs (the same figure
varied by 2x within minutes). Here each tree gets its own process (``PYTHONPATH=<tree>/src``), all pinned to the
*same* core and timing over the *same* wall-clock interval, so the load hits every tree alike; each process runs
the engine kernel from a compiled loop of 2 ms calls (as the master calls it) at 2000 r/min and 80 % of full-load
fuel, 1 deg CA, and records the thread CPU time of each window of 30 calls.

Run:  python benchmarks/engine_pair.py TREE [TREE ...] [--seconds 60] [--cpu 0]
      (prints median, 10th percentile and min ns per cylinder-degree per tree; writes
      benchmarks/results/engine_pair.json)
"""

from __future__ import annotations

import os
from pathlib import Path

from _pair import pair_args, run_pair  # noqa: E402  (benchmarks/_pair.py, beside this script)
from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

OUT = Path(__file__).with_name("results") / "engine_pair.json"
SPEED_RPM = 2000.0  # the cosim benchmark's speed
FUEL_FRACTION = 0.8  # of full-load fuel (part load as in the coupled benchmark)
CALLS_PER_WINDOW = 30  # 60 ms simulated per window
OUTER_STEP_S = 2e-3  # the master's macro step

CHILD = r"""
import json, math, sys, time
import numpy as np
from numba import njit
from mobilecosim.engine import Engine
from mobilecosim.engine import kernel as K

@njit
def loop(state, p, tables, omega, fuel, soi, n, dt, dth, acc):
    s = 0.0
    for _ in range(n):
        s += K.engine_advance(state, p, tables, omega, fuel, soi, dt, dth, acc)
    return s

start, dur, rpm, frac, calls, dt = (float(a) for a in sys.argv[1:7])
eng = Engine.from_set()
p, tables = eng.kernel_args()
omega = rpm * math.pi / 30.0
fuel = K.full_load_fuel_kg(tables, omega) * frac
soi = K.soi_rad(tables, omega)
st = eng.initial_state()
acc = np.zeros(K.N_ACC)
dth = math.radians(1.0)
loop(st, p, tables, omega, fuel, soi, 1000, dt, dth, acc)
cyl_deg = eng.n_cylinders * math.degrees(omega * calls * dt)
while time.time() < start:
    time.sleep(0.01)
v = []
while time.time() < start + dur:
    t0 = time.thread_time()
    loop(st, p, tables, omega, fuel, soi, int(calls), dt, dth, acc)
    v.append((time.thread_time() - t0) / cyl_deg * 1e9)
print(json.dumps({"late": len(v) == 0, "ns": v}))
"""


def main() -> dict:
    a = pair_args()
    rows, _ = run_pair(
        a.trees,
        CHILD,
        [str(SPEED_RPM), str(FUEL_FRACTION), str(CALLS_PER_WINDOW), str(OUTER_STEP_S)],
        a.seconds,
        a.cpu,
        "cylinder-degree",
    )
    doc = {
        "benchmark": "engine kernel, trees concurrently on one core, thread CPU time per window",
        "speed_rpm": SPEED_RPM,
        "fuel_fraction": FUEL_FRACTION,
        "seconds": a.seconds,
        "cpu": a.cpu,
        "load_average": os.getloadavg(),
        "trees": rows,
    }
    print(f"load average {os.getloadavg()[0]:.2f}")
    write_json(doc, OUT)
    return doc


if __name__ == "__main__":
    main()
