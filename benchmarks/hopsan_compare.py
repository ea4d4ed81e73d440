"""Our LS circuit against Hopsan's two bundled hydraulic examples, timed in one run on one core (issue 12).

Ours: ``circuit_advance`` alone (one compiled call, 2 s of a load-step transient) at the default method and step,
the default method at 5e-4 s, and the other fixed-step methods, with its step-test accuracy against the stiff
reference (< 1 bar, < 1 %) from ``mobilecosim.hydraulics.steptest``. Hopsan (C++, transmission-line method): its
command-line runner on
'Load Sensing System' (53 components, at 1 ms and 0.1 ms) and 'Pressure Controlled Pump' (19 components, 0.1 ms),
run by the peer's own script ``bench.sh`` (hopsancli's own simulation time; logging off), pinned to the same core.
Hopsan is optional: when its runner is not built (see ``$HOPSAN_PEER/README.md``; the product never needs it) the
script says so and times ours alone.

"Per node": our circuit has 11 states (5 pressure nodes, swash plate and two spools with their velocities); Hopsan
counts components. The figures per state and per component are given for orientation only: the models differ.

Run:  python benchmarks/hopsan_compare.py [--cpu N] [--runs N]
      (env HOPSAN_PEER: folder with the peer's bench.sh, default ../shared/peers/hopsan beside the repository;
      HOPSAN_CLI: the hopsancli binary, default: where the peer's build.sh puts it, as bench.sh finds it)
Writes benchmarks/results/hopsan_compare.json. Nothing is asserted; timings depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np
from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

from mobilecosim.errors import SimulationError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import step_scenario, step_test
from mobilecosim.hydraulics.topology import N_X, PRESSURE_STATES

OUT = Path(__file__).with_name("results") / "hopsan_compare.json"
ROOT = Path(__file__).resolve().parents[1]
SIM_TIME_S = 2.0
LARGE_STEP_S = 5.0e-4  # issue 12: the default method's largest step inside the step test (< 1 bar, < 1 %)
COMPARE_STEP_S = 1.0e-4  # issue 3's step, at which the other fixed-step methods are compared (ROS2 diverges in the
# step test at the default 2.5e-4 s: docs/theory/hydraulics.md)
HOPSAN_COMPONENTS = {"lss": 53, "pcp": 19}  # component counts of the two example models (peer README)


def _peer_dir() -> Path | None:
    env = os.environ.get("HOPSAN_PEER")
    for d in ([Path(env)] if env else []) + [ROOT.parent / "shared" / "peers" / "hopsan"]:
        if (d / "bench.sh").is_file():
            return d
    return None


def ours(method: str | None, dt: float | None, repeats: int) -> dict:
    circ = Circuit.from_sets() if method is None else Circuit.from_sets(method=method)
    dt = dt or circ.dt_default_s
    sc = step_scenario(circ)
    p, tab = circ.kernel_args()
    u = sc.u_rows[1].copy()
    n = int(round(SIM_TIME_S / dt))
    best = float("inf")
    for _ in range(repeats + 1):  # the first call compiles or loads
        x = sc.x0.copy()
        acc = np.zeros(K.N_ACC)
        t0 = time.perf_counter()
        K.circuit_advance(x, p, tab, sc.omega_rad_s, u, dt, n, acc)
        best = min(best, time.perf_counter() - t0)
        if acc[K.ACC_STATUS] != K.STATUS_OK:
            raise RuntimeError(f"{circ.method} at {dt} s did not run")
    try:
        st = step_test(circ, dt_s=dt)
    except SimulationError as e:  # a method that diverges in the step test: a result, reported as such
        st = {"max_pressure_error_bar": None, "max_flow_error_pct": None, "diverged": str(e).split(";")[0]}
    us = best / n * 1e6
    return {
        "model": f"mobilecosim LS circuit ({circ.method})",
        "ts": dt,
        "steps": n,
        "sim_s": best,
        "rtf": SIM_TIME_S / best,
        "us_per_step": us,
        "states": N_X,
        "pressure_nodes": len(PRESSURE_STATES),
        "ns_per_step_per_state": us * 1e3 / N_X,
        "max_pressure_error_bar": st["max_pressure_error_bar"],
        "max_flow_error_pct": st["max_flow_error_pct"],
        "step_test_diverged": st.get("diverged"),
    }


def hopsan(cpu: int, runs: int) -> tuple[list[dict] | None, str]:
    peer = _peer_dir()
    cli = os.environ.get("HOPSAN_CLI")
    if peer is None:
        return None, "Hopsan skipped: the peer scripts (bench.sh) were not found (set HOPSAN_PEER)"
    if cli is not None and not Path(cli).is_file():
        return None, f"Hopsan skipped: no hopsancli at HOPSAN_CLI={cli}; build it with the peer's build.sh"
    env = {**os.environ, "CPU": str(cpu), "RUNS": str(runs), **({"CLI": cli} if cli else {})}
    r = subprocess.run(["bash", str(peer / "bench.sh")], env=env, capture_output=True, text=True)
    if r.returncode != 0:
        return None, f"Hopsan skipped: bench.sh failed ({r.returncode}): {r.stderr.strip()[-300:]}"
    doc = json.loads(r.stdout.strip().splitlines()[-1])
    rows = []
    for c in doc["cases"]:
        comp = HOPSAN_COMPONENTS["lss" if c["case"].startswith("lss") else "pcp"]
        rows.append(
            {
                "model": f"Hopsan {c['model'].removesuffix('.hmf')}",
                "ts": c["ts"],
                "steps": c["steps"],
                "sim_s": c["median_sim_s"],
                "rtf": c["rtf_sim"],
                "us_per_step": c["us_per_step_sim"],
                "components": comp,
                "ns_per_step_per_component": c["us_per_step_sim"] * 1e3 / comp,
                "proc_s": c["median_proc_s"],
            }
        )
    return rows, f"Hopsan {doc.get('hopsancore', '?')} via the peer's bench.sh ({runs} runs, medians)"


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cpu", type=int, default=None, help="core to pin both to (default: the first allowed)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args()
    cpu = a.cpu if a.cpu is not None else sorted(os.sched_getaffinity(0))[0]
    os.sched_setaffinity(0, {cpu})
    # the default method at its default step and at LARGE_STEP_S (the largest step inside the step test's accuracy
    # with its re-steps, docs/theory/hydraulics.md) and at COMPARE_STEP_S, then the other fixed-step methods there
    rows = [
        ours(None, None, a.runs),
        ours(None, LARGE_STEP_S, a.runs),
        ours(None, COMPARE_STEP_S, a.runs),
        ours("rosenbrock_euler", COMPARE_STEP_S, a.runs),
        ours("ros2", COMPARE_STEP_S, a.runs),
    ]
    hrows, note = hopsan(cpu, a.runs)
    print(f"one core (cpu {cpu}), load average {os.getloadavg()[0]:.2f}; {note}")
    print(f"{'model':52s} {'step s':>7s} {'us/step':>8s} {'RT factor':>9s} {'ns/step/node':>12s} {'p err bar':>9s}")
    for r in rows:
        print(
            f"{r['model']:52s} {r['ts']:8.2e} {r['us_per_step']:8.3f} {r['rtf']:9.0f} "
            f"{r['ns_per_step_per_state']:9.1f} /st "
            + (f"{r['max_pressure_error_bar']:9.3f}" if r["max_pressure_error_bar"] is not None else "diverged")
        )
    for r in hrows or []:
        print(
            f"{r['model']:52s} {r['ts']:8.2e} {r['us_per_step']:8.3f} {r['rtf']:9.0f} "
            f"{r['ns_per_step_per_component']:9.1f} /cp {'':>9s}"
        )
    doc = {
        "benchmark": "LS circuit vs Hopsan examples, one core, one run",
        "cpu": platform.processor() or platform.machine(),
        "pinned_cpu": cpu,
        "load_average_1min": os.getloadavg()[0],
        "ours": rows,
        "hopsan": hrows,
        "hopsan_note": note,
    }
    write_json(doc, a.out)
    return doc


if __name__ == "__main__":
    main()
