"""Medians of the interleaved before/after runs of benchmarks/before_after.sh (issue 12).

Run:  python benchmarks/before_after.py --dir OUTDIR   (OUTDIR of before_after.sh; writes
      benchmarks/results/before_after.json)
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
from pathlib import Path

from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

OUT = Path(__file__).with_name("results") / "before_after.json"
FIGURES = {
    "cosim": {"realtime_ratio": lambda d: d["realtime_ratio"]},
    "engine": {
        "real_time_factor_2200rpm_1deg": lambda d: d["results"][0]["real_time_factor"],
        "ns_per_cylinder_degree_2200rpm_1deg": lambda d: d["results"][0]["ns_per_cylinder_degree"],
    },
    "hydraulics": {
        "realtime_factor_default": lambda d: d["realtime"][0]["realtime_factor"],
        "ns_per_step_default": lambda d: d["realtime"][0]["ns_per_step"],
    },
    "cycle": {
        "median_run_cycle_s": lambda d: d["one_core"]["median_run_cycle_s"],
        "median_loop_s": lambda d: d["one_core"]["median_loop_s"],
    },
    "steady_map": {
        "simulated_wall_s": lambda d: d["simulated_wall_s"],
        "fast_path_wall_s_map_cached": lambda d: d["fast_path_wall_s_map_cached"],
    },
}


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", type=Path, required=True, help="the OUTDIR of benchmarks/before_after.sh")
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args()
    runs: dict = {}
    for f in sorted(a.dir.glob("*_*_*.json")):
        m = re.match(r"^(.*)_(" + "|".join(FIGURES) + r")_(\d+)$", f.stem)
        if m is None:
            continue
        tree, bench = m.group(1), m.group(2)
        d = json.loads(f.read_text())
        for name, get in FIGURES[bench].items():
            try:
                runs.setdefault(bench, {}).setdefault(name, {}).setdefault(tree, []).append(float(get(d)))
            except (KeyError, IndexError, TypeError):
                pass
    out = {
        "benchmark": "before/after, interleaved runs, medians",
        "runs": runs,
        "medians": {
            b: {n: {t: statistics.median(v) for t, v in tv.items()} for n, tv in nv.items()} for b, nv in runs.items()
        },
        "uptime_log": (a.dir / "uptime.log").read_text().splitlines() if (a.dir / "uptime.log").exists() else [],
    }
    for b, nv in out["medians"].items():
        for n, tv in nv.items():
            print(f"{b:11s} {n:38s} " + "  ".join(f"{t}: {v:.4g} ({len(runs[b][n][t])} runs)" for t, v in tv.items()))
    write_json(out, a.out)
    return out


if __name__ == "__main__":
    main()
