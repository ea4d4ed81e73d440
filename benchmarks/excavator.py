"""Benchmark of the generated excavator front (hydraulics/netlist/gen_excavator.py) alone: its real-time factor on
one core at the circuit set's default step (and at half of it) over a lever sequence that moves every actuator,
medians of several runs. Prints figures and writes benchmarks/results/excavator.json.
Run (pinned to one core): taskset -c 1 python benchmarks/excavator.py

Nothing here is asserted; timings depend on the machine and its load."""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time

from _results import ROOT, write_json

from mobilecosim.hydraulics.netlist.module_runtime import ModuleCircuit, rest_state, run_levers

OMEGA = 2000.0 * math.pi / 30.0  # pump shaft speed [rad/s]
SEQUENCE = [  # 2 s: boom up, then arm, bucket and swing together, then everything released
    (0.5, {"boom_valve.spool_1": 0.8}),
    (0.5, {"arm_valve.spool_1": 0.7, "bucket_valve.spool_1": -0.6, "swing_valve.spool_1": 0.5}),
    (0.5, {"boom_valve.spool_1": 0.0, "swing_valve.spool_1": -0.5}),
    (0.5, {"arm_valve.spool_1": 0.0, "bucket_valve.spool_1": 0.0, "swing_valve.spool_1": 0.0}),
]
SIM_S = sum(d for d, _ in SEQUENCE)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    mc = ModuleCircuit("excavator")
    mc.x[:] = rest_state(mc)
    run_levers(mc, [(0.5, {})], OMEGA, mc.circuit.dt_default_s, 10**6)  # settle, and compile
    w0 = mc.w.copy()
    rows = []
    for dt in (mc.circuit.dt_default_s, 0.5 * mc.circuit.dt_default_s):
        walls = []
        for _ in range(a.repeats):
            mc.w[:] = w0
            mc.acc[:] = 0.0
            t0 = time.perf_counter()
            run_levers(mc, SEQUENCE, OMEGA, dt, 10**6)  # one call per segment
            walls.append(time.perf_counter() - t0)
            if mc.acc[mc.mod.ACC_STATUS] != 0.0:
                raise RuntimeError(f"dt={dt}: status {mc.acc[mc.mod.ACC_STATUS]}")
        wall = statistics.median(walls)
        steps = round(SIM_S / dt)
        row = {
            "dt_s": dt,
            "sim_s": SIM_S,
            "wall_s_median": wall,
            "wall_s_all": walls,
            "us_per_step": 1e6 * wall / steps,
            "realtime_factor": SIM_S / wall,
        }
        rows.append(row)
        print(f"dt {dt:g} s: {row['us_per_step']:.1f} us/step, real-time factor {row['realtime_factor']:.1f}")
    doc = {
        "what": "generated excavator front (gen_excavator.advance), lever sequence of benchmarks/excavator.py",
        "n_states": mc.mod.N_X,
        "rows": rows,
        "machine": {
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "affinity": sorted(os.sched_getaffinity(0)),
        },
        "note": "medians of the runs; the machine was shared with other jobs",
    }
    write_json(doc, ROOT / "benchmarks" / "results" / "excavator.json")


if __name__ == "__main__":
    main()
