"""Shared runner of the paired benchmarks (engine_pair.py, circuit_pair.py; issue 12): one process per source tree
(``PYTHONPATH=<tree>/src``), all pinned to the same core and timing over the same wall-clock interval, so that the
load of a shared machine hits every tree alike.

The child script gets ``argv = [start_epoch_s, seconds, *child_args]``, waits for the start, times its windows and
prints one JSON line ``{"late": bool, "ns": [...], ...}`` (``late``: not ready by the start, e.g. still compiling).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

START_LEAD_S = 150.0  # time for every process to import and load (or compile) its kernels before the start


def run_pair(
    trees: list[Path], child_src: str, child_args: list[str], seconds: float, cpu: int, unit: str
) -> tuple[dict, dict]:
    """Run ``child_src`` once per tree concurrently on core ``cpu``; returns (rows, docs): per tree the median,
    10th percentile and minimum of the child's ``ns`` windows [ns per ``unit``] and the tree's commit, and the
    child's whole JSON. Trees are keyed by their folder's name (a label; the path is not recorded)."""
    from _results import commit_of

    labels = [t.resolve().name for t in trees]
    if len(set(labels)) != len(labels):
        raise SystemExit(f"trees need distinct folder names (they label the results): {', '.join(labels)}")
    start = time.time() + START_LEAD_S
    procs = {}
    for t, label in zip(trees, labels):
        env = {**os.environ, "PYTHONPATH": str(t.resolve() / "src")}
        procs[label] = (
            commit_of(t),
            subprocess.Popen(
                ["taskset", "-c", str(cpu), sys.executable, "-c", child_src, str(start), str(seconds), *child_args],
                env=env,
                stdout=subprocess.PIPE,
                text=True,
            ),
        )
    rows, docs = {}, {}
    for t, (commit, pr) in procs.items():
        out, _ = pr.communicate()
        d = json.loads(out.strip().splitlines()[-1])
        if d["late"]:
            print(f"{t}: not ready within {START_LEAD_S:.0f} s (compile); run again")
            continue
        ns = np.array(d["ns"])
        docs[t] = d
        rows[t] = {
            "commit": commit,
            "windows": len(ns),
            "median_ns": float(np.median(ns)),
            "p10_ns": float(np.percentile(ns, 10)),
            "min_ns": float(ns.min()),
        }
        print(
            f"{t}: ns per {unit} median {rows[t]['median_ns']:.1f}  p10 {rows[t]['p10_ns']:.1f}  "
            f"min {rows[t]['min_ns']:.1f}  ({len(ns)} windows)"
        )
    return rows, docs


def pair_args() -> argparse.Namespace:
    """Command line of a paired benchmark: TREE [TREE ...] [--seconds S] [--cpu N]."""
    ap = argparse.ArgumentParser()
    ap.add_argument("trees", nargs="+", type=Path)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--cpu", type=int, default=0)
    return ap.parse_args()
