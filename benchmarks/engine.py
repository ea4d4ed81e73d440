"""Engine kernel benchmark: real-time factor (physical seconds per wall second, one core) at 2200 r/min full load,
1 deg CA inner step, 2 ms outer steps called from a compiled loop as the co-simulation master does. Timed windows
are whole engine cycles, so the printed mean torque is the cycle mean.

Run:  taskset -c 0 python benchmarks/engine.py     (prints figures, writes benchmarks/results/engine.json)
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
from numba import njit

from mobilecosim.engine import Engine
from mobilecosim.engine import kernel as K

OUT = Path(__file__).with_name("results") / "engine.json"


@njit  # not cached: numba's cache would keep a stale copy of the kernel it calls after the kernel changes
def _loop(state, p, tables, omega, n_steps, dt, dth, acc):
    fuel = K.full_load_fuel_kg(tables, omega)
    soi = K.soi_rad(tables, omega)
    s = 0.0
    for _ in range(n_steps):
        s += K.engine_advance(state, p, tables, omega, fuel, soi, dt, dth, acc)
    return s / n_steps


def bench(speed_rpm=2200.0, ca_step_deg=1.0, physical_s=3.0, outer_step_s=2e-3, repeats=9):
    eng = Engine.from_set()
    p, tables = eng.kernel_args()
    omega = speed_rpm * math.pi / 30.0
    st = eng.initial_state()
    acc = np.zeros(K.N_ACC)
    n = int(round(physical_s / outer_step_s))
    n_warm = int(round(2.0 / outer_step_s))  # compile + 2 s warm-up
    _loop(st, p, tables, omega, n_warm, outer_step_s, math.radians(ca_step_deg), acc)
    walls = []
    torque = 0.0
    for _ in range(repeats):
        acc[:] = 0.0
        t0 = time.perf_counter()
        torque = _loop(st, p, tables, omega, n, outer_step_s, math.radians(ca_step_deg), acc)
        walls.append(time.perf_counter() - t0)
    best = min(walls)  # the machine is shared: the fastest repeat is the least disturbed one
    median = float(np.median(walls))
    steps = acc[K.A_NSTEPS]
    cyl_deg = eng.n_cylinders * math.degrees(omega * physical_s)
    return {
        "speed_rpm": speed_rpm,
        "ca_step_deg": ca_step_deg,
        "outer_step_s": outer_step_s,
        "physical_s": physical_s,
        "wall_s": best,
        "real_time_factor": physical_s / best,
        "real_time_factor_median": physical_s / median,
        "repeats": repeats,
        "ns_per_cylinder_degree": best / cyl_deg * 1e9,
        "inner_steps": int(steps),
        "mean_torque_Nm": torque,
    }


def main():
    rows = [bench(), bench(ca_step_deg=0.5, physical_s=1.2), bench(speed_rpm=1000.0)]
    for r in rows:
        print(
            f"{r['speed_rpm']:6.0f} r/min  {r['ca_step_deg']:4.2f} deg CA: "
            f"real-time factor {r['real_time_factor']:7.1f}"
            f" (median {r['real_time_factor_median']:6.1f})"
            f"  ({r['ns_per_cylinder_degree']:6.1f} ns per cylinder-degree, torque {r['mean_torque_Nm']:.2f} N m)"
        )
    doc = {
        "benchmark": "engine kernel, full load, compiled 2 ms outer loop, one core",
        "cpu": platform.processor() or platform.machine(),
        "affinity": sorted(os.sched_getaffinity(0)),
        "results": rows,
        "goal_real_time_factor_2200rpm_1deg": 100.0,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(doc, indent=2))
    print(f"written {OUT}")


if __name__ == "__main__":
    main()
