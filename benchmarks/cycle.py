"""Cycle benchmark: a 20 s working cycle of the coupled model on one core, and the cycle study of five strategies
on the three shipped cycles on two Dask workers, with a warm and a cold compile cache.

1. One core (the script pins itself to the first core of its affinity; run it under ``taskset -c 1``): the
   dig_dump cycle followed by 3.5 s of idle (about 20 s of physical time) with constant 2200 r/min, five runs in
   one process after a first (compiling) run; the median wall time of the whole ``run_cycle`` call (steady start,
   the master's loop with the operator and strategy blocks, the energy account) and of the loop alone. Issue 9
   target: < 0.5 s.
2. The five shipped strategies on dig_dump, levelling and mixed_shift (15 runs) on a LocalCluster of two worker
   processes, in a fresh Python process: ``warm`` with the numba cache and the fuel-table cache filled, ``cold``
   with both empty (every kernel compiled in every worker). The wall time includes starting the cluster. Issue 9
   target: < 60 s warm.

Run:  taskset -c 1 python benchmarks/cycle.py [--skip-study]   (prints figures, writes benchmarks/results/cycle.json;
      --skip-study keeps the study figures of an earlier run in the file and replaces the one-core figures)
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

OUT = Path(__file__).with_name("results") / "cycle.json"
TARGET_ONE_CORE_S = 0.5
TARGET_STUDY_S = 60.0
REPEATS = 5
CYCLES = ("dig_dump", "levelling", "mixed_shift")

STUDY_SCRIPT = r"""
import json, sys, time
t0 = time.perf_counter()
from dask.distributed import Client, LocalCluster
from mobilecosim.cycles.study import run_cycle_study
if __name__ == "__main__":
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    out = {}
    for c in sys.argv[1].split(","):
        t = time.perf_counter()
        ds, s = run_cycle_study(c, (), None, scheduler=cluster.scheduler_address)
        out[c] = {"wall_s": time.perf_counter() - t,
                  "runs": [{k: r[k] for k in ("strategy", "fuel_g_per_cycle", "cycle_time_s", "fuel_g_per_h",
                                              "fuel_vs_reference_pct", "cycle_time_vs_reference_pct",
                                              "energy_balance_error_pct", "account_closure_error_pct",
                                              "min_speed_rpm", "max_droop_rpm", "stall_events", "completed")}
                           for r in s["table"]]}
    client.close(); cluster.close()
    print(json.dumps({"total_wall_s": time.perf_counter() - t0, "cycles": out}))
"""


def twenty_second_cycle():
    from mobilecosim.cycles.cycle import Cycle, load_cycle

    d = load_cycle("dig_dump").model_dump(mode="json")
    d["name"] = "dig_dump_20s"
    d["segments"].append({"name": "wait", "idle": True, "duration_s": 3.5})
    return Cycle.from_dict(d, origin="dig_dump + 3.5 s idle")


def one_core() -> dict:
    import mobilecosim as mc
    from mobilecosim.cycles import run_cycle

    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    system = mc.CoupledSystem.from_machine(mc.load_machine())
    cyc = twenty_second_cycle()
    t = time.perf_counter()
    first = run_cycle(cyc, "constant:2200", system=system)
    first_s = time.perf_counter() - t
    walls, loops = [], []
    for _ in range(REPEATS):
        t = time.perf_counter()
        r = run_cycle(cyc, "constant:2200", system=system)
        walls.append(time.perf_counter() - t)
        loops.append(r.summary["wall_s"])
    return {
        "cycle": cyc.name,
        "physical_s": r.summary["run_time_s"],
        "strategy": r.summary["strategy"],
        "first_run_s_with_compile": first_s,
        "run_cycle_s": walls,
        "median_run_cycle_s": statistics.median(walls),
        "median_loop_s": statistics.median(loops),
        # the steady start (circuit and engine steady solve, one engine cycle for the start phase) and the
        # post-processing (derived signals, energy account, traces): in the run_cycle figure, outside the loop
        "median_outside_loop_s": statistics.median(w - lp for w, lp in zip(walls, loops)),
        "median_realtime_ratio": statistics.median(walls) / r.summary["run_time_s"],
        "target_s": TARGET_ONE_CORE_S,
        "energy_balance_error_pct": first.summary["energy_balance_error_pct"],
        "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
    }


def study(cold: bool) -> dict:
    env = dict(os.environ)
    tmp = None
    if cold:
        tmp = tempfile.mkdtemp(prefix="mc_cold_")
        env["NUMBA_CACHE_DIR"] = os.path.join(tmp, "numba")
        env["MOBILECOSIM_CACHE"] = os.path.join(tmp, "mc")
    # the study runs on two workers: it must not inherit this process's one-core affinity
    pre = ["taskset", "-c", "0,1"] if sys.platform.startswith("linux") else []
    t = time.perf_counter()
    p = subprocess.run(
        [*pre, sys.executable, "-c", STUDY_SCRIPT, ",".join(CYCLES)], capture_output=True, text=True, env=env
    )
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError(p.stderr[-2000:])
    res = json.loads(p.stdout.strip().splitlines()[-1])
    res["process_wall_s"] = wall
    return res


def main() -> dict:
    skip_study = "--skip-study" in sys.argv
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    res = {"benchmark": "working cycles (issue 9)", "cpu": platform.processor() or platform.machine()}
    if skip_study and OUT.exists():
        res = {**json.loads(OUT.read_text()), **res}
    res["load_average_at_start"] = load
    res["one_core"] = one_core()
    oc = res["one_core"]
    print(
        f"20 s cycle on one core: median {oc['median_run_cycle_s']:.3f} s per run_cycle "
        f"(loop {oc['median_loop_s']:.3f} s, "
        f"start and post-processing {oc['median_outside_loop_s']:.3f} s) "
        f"for {oc['physical_s']:.2f} s physical; target < {TARGET_ONE_CORE_S} s; first run with compile "
        f"{oc['first_run_s_with_compile']:.1f} s"
    )
    if not skip_study:
        study(cold=False)  # fills the caches (numba, fuel table) so that the next run is warm
        res["study_warm"] = study(cold=False)
        res["study_cold"] = study(cold=True)
        for k in ("study_warm", "study_cold"):
            print(
                f"5 strategies x 3 cycles on 2 workers, {k[6:]}: {res[k]['process_wall_s']:.1f} s "
                f"(target < {TARGET_STUDY_S} s warm)"
            )
        for c, d in res["study_warm"]["cycles"].items():
            for r in d["runs"]:
                print(
                    f"  {c:12s} {r['strategy'][:44]:44s} fuel {r['fuel_g_per_cycle']:7.2f} g/cycle "
                    f"({r['fuel_vs_reference_pct']:+5.1f} %), cycle {r['cycle_time_s']:6.2f} s "
                    f"({r['cycle_time_vs_reference_pct']:+5.1f} %), {r['fuel_g_per_h']:6.0f} g/h, "
                    f"balance {r['account_closure_error_pct']:.3f} %"
                )
    res["load_average_at_end"] = os.getloadavg() if hasattr(os, "getloadavg") else None
    print(f"load average at start {load}, at end {res['load_average_at_end']}")
    write_json(res, OUT)
    return res


if __name__ == "__main__":
    main()
