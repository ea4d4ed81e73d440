"""Cold start against warm (issue 12): the first CLI commands in a fresh clone, then the same commands again.

For a git tree (default: this checkout) it clones it into a temporary folder (fresh ``__pycache__``), points the
numba cache (``NUMBA_CACHE_DIR``, and the package's own ``MOBILECOSIM_NUMBA_CACHE`` where the tree knows it) and the
map cache (``MOBILECOSIM_CACHE``) at empty folders, runs the README's compile step when the tree has one
(``mobilecosim compile``, timed on its own), then runs each command once (cold: the first after install) and again
(warm), ``PYTHONPATH`` at the clone's ``src``. Commands: ``engine point``, ``pump steady``, ``simulate
scenarios/load_step.yaml`` and, with ``--study``, the default simulated ``study steady-map`` (about 1-2 min each).

Run:  python benchmarks/cold_start.py [--tree PATH_OR_REV] [--study] [--out FILE]
Writes benchmarks/results/cold_start.json (or --out). Timings depend on the machine and its load (printed).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).with_name("results") / "cold_start.json"
COMMANDS = {
    "engine point": ["engine", "point", "--speed", "1800", "--fuel", "40", "--json"],
    "pump steady": ["pump", "steady", "--p-ls", "150", "--flow", "100", "--speed", "2000", "--json"],
    "simulate load_step": ["simulate", "scenarios/load_step.yaml", "--out", "{tmp}/sim"],
}
STUDY = {"study steady-map": ["study", "steady-map", "--out", "{tmp}/study"]}


def _run(clone: Path, env: dict, args: list[str], tmp: Path) -> float:
    cmd = [sys.executable, "-m", "mobilecosim.cli", *[a.format(tmp=tmp) for a in args]]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=clone, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed ({r.returncode}): {r.stderr[-2000:]}")
    return wall


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", default=str(ROOT), help="git repository (or worktree) to clone")
    ap.add_argument("--rev", default="HEAD", help="revision to check out in the clone")
    ap.add_argument("--study", action="store_true", help="also the default simulated study (minutes)")
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args()
    cmds = {**COMMANDS, **(STUDY if a.study else {})}
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        clone = d / "clone"
        subprocess.run(["git", "clone", "-q", a.tree, str(clone)], check=True)
        subprocess.run(["git", "-C", str(clone), "checkout", "-q", a.rev], check=True)
        rev = subprocess.run(
            ["git", "-C", str(clone), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
        ).stdout.strip()
        env = {
            **os.environ,
            "PYTHONPATH": str(clone / "src"),
            "NUMBA_CACHE_DIR": str(d / "numba"),
            "MOBILECOSIM_NUMBA_CACHE": str(d / "numba"),
            "MOBILECOSIM_CACHE": str(d / "mcache"),
        }
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        has_compile = (
            "compile"
            in subprocess.run(
                [sys.executable, "-m", "mobilecosim.cli", "--help"], cwd=clone, env=env, capture_output=True, text=True
            ).stdout
        )
        compile_s = None
        if has_compile:
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "mobilecosim.cli", "compile"],
                cwd=clone,
                env=env,
                check=True,
                capture_output=True,
            )
            compile_s = time.perf_counter() - t0
        rows = {}
        for name, args in cmds.items():
            cold = _run(clone, env, args, d)
            warm = _run(clone, env, args, d / "w")
            rows[name] = {"cold_s": cold, "warm_s": warm, "cold_over_warm": cold / warm}
            print(f"{name:22s} cold {cold:7.2f} s  warm {warm:7.2f} s  ratio {cold / warm:5.2f}", flush=True)
    doc = {
        "benchmark": "cold start vs warm, fresh clone (issue 12)",
        "rev": rev,
        "compile_step_s": compile_s,
        "load_average_1min": os.getloadavg()[0],
        "commands": rows,
        "goals": {"first command": "<= 1.5x warm", "first study": "<= 1.2x warm"},
    }
    if compile_s is not None:
        print(f"compile step (README set-up): {compile_s:.1f} s")
    print(f"load average {os.getloadavg()[0]:.2f}")
    write_json(doc, a.out)
    return doc


if __name__ == "__main__":
    main()
