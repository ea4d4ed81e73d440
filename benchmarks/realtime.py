"""Benchmark of the paced run (issue 24, docs/realtime.md): the dig cycle paced to the wall clock at 10 ms frames,
the machine a J1939 node publishing on python-can's virtual bus, with each hydraulic solver setting (adaptive:
the machine's re-steps; bounded: none, fixed work per frame): lateness of the frame releases (p50, p99, p99.9, max),
overruns and frame compute (p50, p99.9, max); the accuracy cost of the bounded setting (the hydraulic step test
against the Radau reference, and the cycle's fuel and time); and the two-process closed loop (the feed-forward
strategy in a controller process of its own, over a loopback hub) beside the same strategy in process.

Run (the paced runs on one core; the closed loop's controller process on the other):

    taskset -c 1 python benchmarks/realtime.py [--duration 60] [--repeats 3] [--skip-closed-loop]

Prints the figures and writes benchmarks/results/realtime.json. Nothing here is asserted: timings depend on the
machine and its load (the project's machine is shared)."""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from _results import ROOT, write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

import mobilecosim as mc  # noqa: E402
from mobilecosim.cycles.run import run_cycle  # noqa: E402
from mobilecosim.hydraulics.steptest import step_test  # noqa: E402
from mobilecosim.realtime.run import SOLVERS, run_realtime, with_solver  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "realtime.json"
CYCLE = "dig_dump"
STRATEGY = "feed_forward"
FIGURES = (
    "lateness_p50_ms",
    "lateness_p99_ms",
    "lateness_p99_9_ms",
    "lateness_max_ms",
    "overruns",
    "compute_p50_ms",
    "compute_p99_9_ms",
    "compute_max_ms",
    "compute_mean_ms",
    "compute_cpu_p50_ms",
    "compute_cpu_p99_9_ms",
    "compute_cpu_max_ms",
)


def paced(duration_s: float, repeats: int) -> dict:
    """The paced runs, the settings interleaved (adaptive, bounded, adaptive, ...) so that both see the same load of
    the shared machine; per setting every run and the medians."""
    runs = {s: [] for s in SOLVERS}
    for i in range(repeats):
        for solver in SOLVERS:
            r = run_realtime(CYCLE, strategy=STRATEGY, duration_s=duration_s, solver=solver, bus=f"virtual:b{i}")
            t = r.summary["timing"]
            runs[solver].append({k: t[k] for k in ("frames", *FIGURES)})
            print(f"  {solver} run {i + 1}: " + ", ".join(f"{k} {t[k]:.4g}" for k in FIGURES), flush=True)
    return {
        s: {"median": {k: statistics.median(r[k] for r in runs[s]) for k in FIGURES}, "runs": runs[s]} for s in SOLVERS
    }


def accuracy(system) -> dict:
    out = {}
    for solver in SOLVERS:
        s = with_solver(system, solver)
        dt = s.h / s.n_sub
        st = step_test(s.circuit, dt_s=dt)
        cy = run_cycle(CYCLE, STRATEGY, system=s).summary
        out[solver] = {
            "hyd_dt_s": dt,
            "step_test_max_pressure_error_bar": st["max_pressure_error_bar"],
            "step_test_max_flow_error_pct": st["max_flow_error_pct"],
            "cycle_fuel_g_per_cycle": cy["fuel_g_per_cycle"],
            "cycle_time_s": cy["cycle_time_s"],
            "cycle_wall_s_unpaced": cy["wall_s"],
        }
        print(f"  {solver}: {out[solver]}", flush=True)
    a, b = out["adaptive"], out["bounded"]
    out["bounded_minus_adaptive_fuel_pct"] = 100.0 * (b["cycle_fuel_g_per_cycle"] / a["cycle_fuel_g_per_cycle"] - 1.0)
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def closed_loop() -> dict:
    """The machine (core 1) and the controller (core 0) in two processes over a loopback hub, one dig cycle at
    the wall clock's pace; the in-process run of the same strategy beside it. The machine's own strategy is the
    same feed-forward strategy, so that both runs start alike (a cycle run starts steady at its strategy's first
    target); the controller's TSC1 overrides it from the first frame (--wait-controller)."""
    port = _free_port()
    env = dict(os.environ)
    pin = (lambda c: ["taskset", "-c", c]) if shutil.which("taskset") else (lambda c: [])
    with tempfile.TemporaryDirectory() as d:
        nc = Path(d) / "machine.nc"
        machine = subprocess.Popen(
            [*pin("1"), sys.executable, "-m", "mobilecosim", "realtime", CYCLE, "--bus", f"hub:{port}"]
            + ["--strategy", STRATEGY, "--wait-controller", "120", "--json", "--no-live", "--out", str(nc)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        time.sleep(1.0)
        ctl = subprocess.run(
            [*pin("0"), sys.executable, str(ROOT / "examples" / "bus_controller.py"), "--bus", f"tcp:127.0.0.1:{port}"],
            capture_output=True,
            text=True,
            env=env,
            timeout=600,
        )
        m_out, m_err = machine.communicate(timeout=600)
        if machine.returncode != 0 or ctl.returncode != 0:
            raise RuntimeError(
                f"closed loop failed: machine {machine.returncode} {m_err[-500:]}; ctl {ctl.stderr[-500:]}"
            )
        m, c = json.loads(m_out), json.loads(ctl.stdout)["controller"]
        with xr.open_dataset(nc) as ds:
            bus_tr = {k: ds[k].values.copy() for k in ("time_s", "target_speed_rpm", "speed_rpm")}
            frame_over = ds["frame_override_1"].values.copy()
    cr = run_cycle(CYCLE, STRATEGY)
    inproc = cr.summary
    tr = cr.traces
    n = min(tr.sizes["time_s"], bus_tr["time_s"].size)
    d_target = bus_tr["target_speed_rpm"][:n] - tr["target_speed_rpm"].values[:n]
    return {
        "bus": f"hub:{port} (python-can serial interface on socket://127.0.0.1)",
        "two_process": {
            "fuel_g_per_cycle": m["fuel_g_per_cycle"],
            "cycle_time_s": m["cycle_time_s"],
            "completed": m["completed"],
            "timing": m["timing"],
            "j1939": m["j1939"],
        },
        "controller": c,
        "in_process": {"fuel_g_per_cycle": inproc["fuel_g_per_cycle"], "cycle_time_s": inproc["cycle_time_s"]},
        "fuel_difference_pct": 100.0 * (m["fuel_g_per_cycle"] / inproc["fuel_g_per_cycle"] - 1.0),
        "frames_in_override": int(frame_over.sum()),
        "frames": int(frame_over.size),
        "target_difference_rpm": {
            "mean": float(d_target.mean()),
            "mean_abs": float(np.abs(d_target).mean()),
            "max_abs": float(np.abs(d_target).max()),
        },
        "mean_speed_rpm": {
            "two_process": float(bus_tr["speed_rpm"].mean()),
            "in_process": float(tr["speed_rpm"].mean()),
        },
    }


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-closed-loop", action="store_true")
    ap.add_argument("--closed-loop-only", action="store_true", help="redo the closed loop into the existing JSON")
    ap.add_argument("--note", default="machine load not stated", help="what else ran on the machine (kept in the JSON)")
    args = ap.parse_args()
    if args.closed_loop_only:
        res = json.loads(OUT.read_text())
        res["closed_loop"] = closed_loop()
        res["closed_loop_command"] = "taskset -c 1 python benchmarks/realtime.py --closed-loop-only"
        print(json.dumps(res["closed_loop"], indent=1))
        write_json(res, OUT)
        return res
    system = mc.CoupledSystem.from_machine(mc.load_machine())
    run_cycle(CYCLE, STRATEGY, system=system)  # compile / load the kernels before any timing
    res = {
        "what": f"{args.duration:g} s paced run of {CYCLE} ({STRATEGY}) at 10 ms frames, rt factor 1, virtual bus",
        "machine": system.machine.name,
        "python": platform.python_version(),
        "cpu_affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "note": f"{args.note}; medians of the repeats",
        "command": "taskset -c 1 python benchmarks/realtime.py " + " ".join(sys.argv[1:]),
    }
    print(f"paced {CYCLE}:", flush=True)
    res["paced"] = paced(args.duration, args.repeats)
    print("accuracy:", flush=True)
    res["accuracy"] = accuracy(system)
    if not args.skip_closed_loop:
        print("closed loop:", flush=True)
        res["closed_loop"] = closed_loop()
        cl = res["closed_loop"]
        print(
            f"  two-process fuel {cl['two_process']['fuel_g_per_cycle']:.3f} g/cycle, time "
            f"{cl['two_process']['cycle_time_s']:.2f} s; in process {cl['in_process']['fuel_g_per_cycle']:.3f} g, "
            f"{cl['in_process']['cycle_time_s']:.2f} s; {cl['two_process']['j1939']}",
            flush=True,
        )
    write_json(res, OUT)
    return res


if __name__ == "__main__":
    main()
