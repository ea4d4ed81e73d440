"""Steady-state fuel study benchmark: wall time of the default study, simulated and fast path.

The simulated study runs every (working point, speed) of the default grid (15 x 12 points, 1200-2200 r/min every
50 r/min, plus the paper's Fig. 15 point) with the coupled model to a verified steady state, on a Dask LocalCluster
with one worker per core (the acceptance figure is for this 2-core machine: <= 2 minutes). The fast path (engine
map + algebraic pump steady state) runs in one process (goal <= 10 s); it is timed with the engine map already
cached and, separately, the map build itself.

Run:  python benchmarks/steady_map.py [--workers N]   (prints figures, writes benchmarks/results/steady_map.json)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.studies.config import StudyConfig
from mobilecosim.studies.engine_map import build_engine_map
from mobilecosim.studies.steady_map import run_steady_map

OUT = Path(__file__).with_name("results") / "steady_map.json"


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    cfg = StudyConfig()
    system = CoupledSystem.default()
    with tempfile.TemporaryDirectory() as cache:
        os.environ["MOBILECOSIM_CACHE"] = cache  # a cold map cache: time the map build
        t0 = time.perf_counter()
        build_engine_map(system.engine, ca_step_deg=system.ca_step_deg)
        t_map = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            _, fast = run_steady_map(cfg, Path(d), method="fast")
            t_fast = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            _, sim = run_steady_map(cfg, Path(d), method="simulated", workers=args.workers)
            t_sim = time.perf_counter() - t0
    res = {
        "benchmark": "default steady-state fuel study",
        "cpu": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "workers": args.workers,
        "tasks": sim["timing"]["tasks"],
        "simulated_wall_s": t_sim,
        "simulated_time_s": sim["timing"]["simulated_time_s"],
        "simulated_s_per_wall_s": sim["timing"]["simulated_time_s"] / t_sim,
        "fast_path_wall_s_map_cached": t_fast,
        "engine_map_build_s": t_map,
        "fast_vs_simulated": {k: v for k, v in sim.get("fast_check", {}).items() if k != "points"},
        "headline_simulated": sim["headline"],
        "headline_fast": fast["headline"],
        "tasks_not_settled": sim["timing"]["tasks_not_settled"],
        "tasks_failed": sim["timing"]["tasks_failed"],
        "goal_simulated_wall_s": 120.0,
        "goal_fast_wall_s": 10.0,
    }
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(res, indent=2))
    print(
        f"simulated study: {t_sim:.1f} s wall on {args.workers} workers, {res['tasks']} (point, speed) runs, "
        f"{res['simulated_time_s']:.0f} s simulated (goal <= 120 s)"
    )
    print(f"fast path: {t_fast:.1f} s with the engine map cached (map build {t_map:.1f} s; goal <= 10 s)")
    print(f"fast vs simulated on the sample: {res['fast_vs_simulated']}")
    print(f"written {OUT}")
    return res


if __name__ == "__main__":
    main()
