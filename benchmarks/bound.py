"""Bound benchmark (issue 23): the time of the fuel-optimal speed trajectory of a 20 s cycle, and the grid refinement.

1. Speed: the dig_dump cycle followed by 3.4 s of idle (20.0 s of the operator's nominal clock) at the default grid
   (``speed_step_rpm=20``, ``stage_s=0.1``), each run in a fresh Python process (import, machine and coupled system,
   then ``optimal_speed_bound`` twice: the first call builds the plant tables (pump torque from the algebraic
   circuit, fuel from the engine map) and runs the DP, the second reuses the process's tables). Medians of
   ``--repeats`` processes. The numba cache and the engine-map cache are those of the environment (warm after a
   first run: the figure is not a compile time). Issue 23 target: < 10 s on one core.
2. Grid refinement: the bound at the default constraint (the constant-rated-speed cycle time on the same plant) for
   speed step x time stage, against the finest grid of the table; dig_dump the full table, the other cycles
   (``--cycles``) the diagonal (default, 10 r/min and 0.05 s, 5 r/min and 0.02 s). One process, the plant tables
   built once; the wall time of each grid is of one run.

Run:  taskset -c 1 python benchmarks/bound.py [--repeats 3] [--cycles dig_dump,levelling,mixed_shift]
      [--skip-speed | --skip-refine]   (prints figures, writes benchmarks/results/bound.json; a skipped part keeps
      the figures of an earlier run in the file)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

OUT = Path(__file__).with_name("results") / "bound.json"
TARGET_S = 10.0
IDLE_S = 3.4  # dig_dump's demand lasts 16.6 s: with this idle the cycle is 20.0 s
# (speed step [r/min], stage [s]); the first of FULL is the default grid, the last the finest
FULL = [
    (20, 0.1),
    (40, 0.1),
    (10, 0.1),
    (5, 0.1),
    (20, 0.2),
    (20, 0.05),
    (20, 0.02),
    (10, 0.05),
    (10, 0.02),
    (5, 0.05),
    (5, 0.02),
]
DIAGONAL = [(20, 0.1), (10, 0.05), (5, 0.02)]

SPEED_SCRIPT = r"""
import json, time
t0 = time.perf_counter()
import mobilecosim as mc
from mobilecosim.cycles.bound import cycle_demand, optimal_speed_bound
from mobilecosim.cycles.cycle import Cycle, load_cycle
d = load_cycle("dig_dump").model_dump(mode="json")
d["name"] = "dig_dump_20s"
d["segments"].append({"name": "wait", "idle": True, "duration_s": %(idle)r})
cyc = Cycle.from_dict(d, origin="dig_dump + %(idle)r s idle")
system = mc.CoupledSystem.from_machine(mc.load_machine())
t1 = time.perf_counter()
b = optimal_speed_bound(cyc, system=system)
t2 = time.perf_counter()
b2 = optimal_speed_bound(cyc, system=system)
t3 = time.perf_counter()
s = b.summary()
print(json.dumps({"import_and_system_s": t1 - t0, "first_call_s": t2 - t1, "second_call_s": t3 - t2,
                  "demand_s": cycle_demand(cyc).duration_s, "fuel_g_per_cycle": s["fuel_g_per_cycle"],
                  "second_fuel_g_per_cycle": b2.summary()["fuel_g_per_cycle"], "cycle_time_s": s["cycle_time_s"],
                  "speed_step_rpm": s["speed_step_rpm"], "stage_s": s["stage_s"]}))
"""


def speed(repeats: int) -> dict:
    runs = []
    for _ in range(repeats):
        p = subprocess.run([sys.executable, "-c", SPEED_SCRIPT % {"idle": IDLE_S}], capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(p.stderr[-2000:])
        runs.append(json.loads(p.stdout.strip().splitlines()[-1]))
    med = {k: statistics.median(r[k] for r in runs) for k in ("import_and_system_s", "first_call_s", "second_call_s")}
    return {
        "cycle": "dig_dump_20s (dig_dump + %g s idle)" % IDLE_S,
        "demand_s": runs[0]["demand_s"],
        "grid": {"speed_step_rpm": runs[0]["speed_step_rpm"], "stage_s": runs[0]["stage_s"]},
        "fuel_g_per_cycle": runs[0]["fuel_g_per_cycle"],
        "cycle_time_s": runs[0]["cycle_time_s"],
        "runs": runs,
        "median_first_call_s": med["first_call_s"],
        "median_second_call_s": med["second_call_s"],
        "median_import_and_system_s": med["import_and_system_s"],
        "target_s": TARGET_S,
    }


def refine(cycle: str, combos) -> dict:
    import mobilecosim as mc
    from mobilecosim.cycles.bound import optimal_speed_bound

    system = mc.CoupledSystem.from_machine(mc.load_machine())
    rows = []
    for step, stage in combos:
        t = time.perf_counter()
        s = optimal_speed_bound(cycle, system=system, speed_step_rpm=step, stage_s=stage).summary()
        wall = time.perf_counter() - t
        rows.append(
            {
                "speed_step_rpm": step,
                "stage_s": stage,
                "fuel_g_per_cycle": s["fuel_g_per_cycle"],
                "cycle_time_s": s["cycle_time_s"],
                "wall_s": wall,
            }
        )
        print(f"  {cycle} {step:g} r/min, {stage:g} s: {s['fuel_g_per_cycle']:.4f} g/cycle ({wall:.1f} s)", flush=True)
    finest = rows[-1]["fuel_g_per_cycle"]
    for r in rows:
        r["vs_finest_pct"] = 100.0 * (r["fuel_g_per_cycle"] / finest - 1.0)
    return {
        "finest": {"speed_step_rpm": rows[-1]["speed_step_rpm"], "stage_s": rows[-1]["stage_s"]},
        "default_vs_finest_pct": rows[0]["vs_finest_pct"],
        "rows": rows,
    }


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cycles", default="dig_dump")
    ap.add_argument("--skip-speed", action="store_true")
    ap.add_argument("--skip-refine", action="store_true")
    args = ap.parse_args()
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    res = {"benchmark": "fuel-optimal speed trajectory, dynamic programming (issue 23)"}
    if OUT.exists() and (args.skip_speed or args.skip_refine):
        res = {**json.loads(OUT.read_text()), **res}
    res["cpu"] = platform.processor() or platform.machine()
    res["affinity"] = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    res["load_average_at_start"] = load
    if not args.skip_speed:
        res["speed"] = sp = speed(args.repeats)
        print(
            f"20 s cycle ({sp['demand_s']:.1f} s of demand), default grid, fresh process: median first call "
            f"{sp['median_first_call_s']:.2f} s (plant tables and DP), second call {sp['median_second_call_s']:.2f} s, "
            f"import and system {sp['median_import_and_system_s']:.2f} s; target < {TARGET_S:g} s; "
            f"bound {sp['fuel_g_per_cycle']:.3f} g/cycle"
        )
    if not args.skip_refine:
        res["refinement"] = {}
        for c in [c.strip() for c in args.cycles.split(",") if c.strip()]:
            ref = res["refinement"][c] = refine(c, FULL if c == "dig_dump" else DIAGONAL)
            print(f"{c}: grid refinement against {ref['finest']}")
            for r in ref["rows"]:
                print(
                    f"  | {r['speed_step_rpm']:g} | {r['stage_s']:g} | {r['fuel_g_per_cycle']:.4f} | "
                    f"{r['vs_finest_pct']:+.3f} % | {r['wall_s']:.1f} s |"
                )
    res["load_average_at_end"] = os.getloadavg() if hasattr(os, "getloadavg") else None
    print(f"load average at start {load}, at end {res['load_average_at_end']} (2 cores)")
    write_json(res, OUT)
    return res


if __name__ == "__main__":
    main()
