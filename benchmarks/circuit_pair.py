"""Paired circuit-kernel timing of several source trees on one shared core (issue 12).

As benchmarks/engine_pair.py for the engine: each tree gets its own process (``PYTHONPATH=<tree>/src``), all
pinned to the *same* core and timing over the *same* wall-clock interval, so the load of the shared machine hits
every tree alike. Each process runs ``circuit_advance`` (default method and step) from a compiled loop of 2 ms
calls (as the master calls it) over the first WINDOW_S of the step-test transient (load step at t = 0, from the
step test's steady state, reset at the start of every window so that each window does the same work), and records
the thread CPU time of each window per circuit step.

Run:  python benchmarks/circuit_pair.py TREE [TREE ...] [--seconds 60] [--cpu 0]
      (prints median, 10th percentile and min ns per circuit step per tree; writes
      benchmarks/results/circuit_pair.json)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from _pair import pair_args, run_pair  # noqa: E402  (benchmarks/_pair.py, beside this script)
from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

OUT = Path(__file__).with_name("results") / "circuit_pair.json"
OUTER_STEP_S = 2e-3  # the master's macro step (one circuit_advance call)
WINDOW_S = 0.05  # simulated time per timed window (25 calls): the start of the load-step transient

CHILD = r"""
import json, sys, time
import numpy as np
from numba import njit
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import step_scenario

@njit
def loop(x, p, tab, omega, u, dt, n_per_call, calls, acc):
    s = 0.0
    for _ in range(calls):
        s += K.circuit_advance(x, p, tab, omega, u, dt, n_per_call, acc)
    return s

start, dur, outer, window = (float(a) for a in sys.argv[1:5])
circ = Circuit.from_sets()
dt = circ.dt_default_s
sc = step_scenario(circ)
p, tab = circ.kernel_args()
u = sc.u_rows[1].copy()
n_per_call = int(round(outer / dt))
calls = int(round(window / outer))
x = sc.x0.copy()
acc = np.zeros(K.N_ACC)
loop(x, p, tab, sc.omega_rad_s, u, dt, n_per_call, calls, acc)
steps = n_per_call * calls
while time.time() < start:
    time.sleep(0.01)
v = []
while time.time() < start + dur:
    x = sc.x0.copy()
    acc = np.zeros(K.N_ACC)
    t0 = time.thread_time()
    loop(x, p, tab, sc.omega_rad_s, u, dt, n_per_call, calls, acc)
    v.append((time.thread_time() - t0) / steps * 1e9)
    if acc[K.ACC_STATUS] != K.STATUS_OK:
        raise SystemExit("circuit status not ok")
print(json.dumps({"late": len(v) == 0, "ns": v, "x": [float(a) for a in x], "acc": [float(a) for a in acc]}))
"""


def main() -> dict:
    a = pair_args()
    rows, docs = run_pair(a.trees, CHILD, [str(OUTER_STEP_S), str(WINDOW_S)], a.seconds, a.cpu, "circuit step")
    same = len({json.dumps((d["x"], d["acc"])) for d in docs.values()}) <= 1
    print(f"final state and accumulators of the last window bit-identical across trees: {same}")
    doc = {
        "benchmark": "circuit kernel, trees concurrently on one core, thread CPU time per window",
        "outer_step_s": OUTER_STEP_S,
        "window_s": WINDOW_S,
        "seconds": a.seconds,
        "cpu": a.cpu,
        "load_average": os.getloadavg(),
        "bit_identical": same,
        "trees": rows,
    }
    print(f"load average {os.getloadavg()[0]:.2f}")
    write_json(doc, OUT)
    return doc


if __name__ == "__main__":
    main()
