"""Benchmark of the hydraulic circuit alone: real-time factor per fixed-step method at its step (one core), the
step-test accuracy table against the Radau reference and the observed order of accuracy of each method. Prints
figures and writes benchmarks/results/hydraulics.json. Run: python benchmarks/hydraulics.py [--quick]

Nothing here is asserted; timings depend on the machine and its load."""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from mobilecosim.fileio import atomic_write_text
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import EULER_PAPER_DT_S, Circuit
from mobilecosim.hydraulics.steptest import CLASSICAL_ORDER, observed_order, smooth_scenario, step_scenario, step_test

SIM_TIME_S = 2.0  # simulated time per timing run (circuit alone, steady-state start, one long call)
REPEATS = 5  # best of (the machine may be shared)


def time_circuit(circ: Circuit, dt: float, sim_time: float) -> dict:
    """Best-of wall time of circuit_advance over sim_time [s] in one compiled call (after a warm-up call)."""
    sc = step_scenario(circ)
    p, tab = circ.kernel_args()
    u = sc.u_rows[1].copy()  # load step at t = 0: a transient, not a resting state
    n = int(round(sim_time / dt))
    best = float("inf")
    best_cpu = float("inf")
    for _ in range(REPEATS + 1):
        x = sc.x0.copy()
        acc = np.zeros(K.N_ACC)
        t0 = time.perf_counter()
        c0 = time.process_time()
        K.circuit_advance(x, p, tab, sc.omega_rad_s, u, dt, n, acc)
        w = time.perf_counter() - t0
        c = time.process_time() - c0
        if acc[K.ACC_STATUS] != K.STATUS_OK:
            raise RuntimeError(f"{circ.method} dt={dt} diverged")
        best = min(best, w)
        best_cpu = min(best_cpu, c)
    return {
        "method": circ.method,
        "dt_s": dt,
        "steps": n,
        "wall_s": best,
        "cpu_s": best_cpu,
        "ns_per_step": best / n * 1e9,
        "realtime_factor": sim_time / best,
        "realtime_factor_cpu": sim_time / best_cpu,
        "load_average_1min": os.getloadavg()[0],
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    base = Circuit.from_sets()
    sim = 0.5 if args.quick else SIM_TIME_S
    rt = []
    for method, dt in (
        ("extrapolated", base.dt_default_s),
        ("extrapolated", 2.5e-4),
        ("extrapolated", 5e-4),
        ("rosenbrock_euler", base.dt_default_s),
        ("ros2", base.dt_default_s),
        ("euler", EULER_PAPER_DT_S),
    ):
        r = time_circuit(base.with_method(method), dt, sim if method != "euler" else min(sim, 0.2))
        rt.append(r)
        print(
            f"real time  {method:17s} dt={dt:8.1e} s  {r['ns_per_step']:8.1f} ns/step  "
            f"real-time factor {r['realtime_factor']:9.2f} (CPU time: {r['realtime_factor_cpu']:9.2f}; "
            f"load average {r['load_average_1min']:.2f})"
        )
    table = []
    cache: dict = {}
    cases = [
        ("default", None, 0.5),
        ("extrapolated", 5e-5, 0.5),
        ("extrapolated", 2e-4, 0.5),
        ("extrapolated", 2.5e-4, 0.5),
        ("extrapolated", 5e-4, 0.5),
        ("extrapolated", 1e-3, 0.5),
        ("rosenbrock_euler", 2.5e-5, 0.5),
        ("rosenbrock_euler", 1e-4, 0.5),
        ("rosenbrock_euler", 5e-4, 0.5),
        ("ros2", 1e-4, 0.5),
        ("euler", None, 0.1),
    ]
    for solver, dt, t_end in cases:
        try:
            r = step_test(base, solver=solver, dt_s=dt, t_end_s=t_end, reference_cache=cache)
            row = {k: v for k, v in r.items() if not k.startswith("_")}
        except Exception as exc:  # a diverging method is a result, not a crash of the benchmark
            row = {"solver": solver, "dt_s": dt, "t_end_s": t_end, "error": str(exc)[:200]}
        table.append(row)
        if "error" in row:
            print(f"step test  {solver:17s} dt={dt}: {row['error']}")
        else:
            print(
                f"step test  {row['method']:17s} dt={row['dt_s']:8.1e} s  t_end={t_end:4.2f} s  "
                f"max dp {row['max_pressure_error_bar']:8.4f} bar  max dQ {row['max_flow_error_pct']:8.4f} %  "
                f"nodes {', '.join(f'{k}={v:.3f}' for k, v in row['pressure_error_by_node_bar'].items())}"
            )
    orders = []
    ref = smooth_scenario(base)
    for method in CLASSICAL_ORDER:
        r = observed_order(base, method, reference=ref)
        orders.append(r)
        print(
            f"order      {method:17s} observed {r['observed_order']:.3f} (classical {r['classical_order']}) "
            f"steps {', '.join(f'{h:.3g}' for h in r['steps_s'])} s -> max dp "
            f"{', '.join(f'{e:.3g}' for e in r['max_pressure_error_bar'])} bar"
        )
    out = {
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "python": platform.python_version(),
            "cores_used": 1,
        },
        "default": {"method": base.method, "dt_s": base.dt_default_s},
        "realtime": rt,
        "step_test": table,
        "observed_order": orders,
        "notes": "real-time factor = simulated time / wall time of circuit_advance alone (one compiled call, "
        "transient start); step-test errors vs scipy Radau rtol 1e-9 on the same equations.",
    }
    path = Path(__file__).with_name("results") / "hydraulics.json"
    atomic_write_text(path, json.dumps(out, indent=2))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
