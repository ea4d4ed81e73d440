"""Start-up of short commands (issue 19): where the wall time of a short ``simulate`` goes, warm.

Runs ``mobilecosim simulate`` of the shipped load_step scenario cut to ``--duration-s`` (default 0.85 s) and
``mobilecosim --help``, each ``--runs`` times in a fresh process (pinned to one core with ``taskset -c CORE`` where
``taskset`` exists), and reports the median walls. One further ``simulate`` run, instrumented, splits the time:

- ``import_s``: all imports (sum of the top-level entries of ``python -X importtime``; this includes the modules
  numba imports when it loads its first kernel, e.g. scipy.linalg for its BLAS check),
- ``kernel_load_s``: numba dispatchers compiling or loading their cached native code (each one named, with its time;
  the first load also starts LLVM),
- ``simulate_s``, ``netcdf_s``, ``figure_s``: the run itself, writing run.nc, drawing and writing run.png,
- ``shutdown_s``: from the end of the command to the end of the process (the interpreter's clean-up, including
  its last garbage collection; measured across processes by the wall clock).

The numba cache must be warm (``mobilecosim compile`` or one earlier run); the first run of the series is dropped when
it compiled (its kernel-load time is printed). Timings depend on the machine and its load (the machine is often
shared: compare trees alternately, in the same period).

Run:  python benchmarks/startup.py [--runs 5] [--core 1] [--duration-s 0.85] [--out FILE]
Writes benchmarks/results/startup.json (or --out).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).with_name("results") / "startup.json"

# The instrumented child: times the numba dispatchers' compile (a cached load is a compile call that finds its
# entry) and, once their modules are imported by the command itself (an import hook, so that the import order and
# the command's own garbage-collector handling stay those of a plain run), the run, NetCDF and figure functions.
PROBE = r"""
import importlib.abc, importlib.machinery, json, sys, time
import numba.core.dispatcher as _d
T = {"kernels": [], "simulate_s": 0.0, "netcdf_s": 0.0, "figure_s": 0.0}
_compile = _d.Dispatcher.compile
def _timed_compile(self, sig):
    t = time.perf_counter()
    try:
        return _compile(self, sig)
    finally:
        T["kernels"].append([self.py_func.__module__ + "." + self.py_func.__qualname__, time.perf_counter() - t])
_d.Dispatcher.compile = _timed_compile
def _timer(f, key):
    def g(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            T[key] += time.perf_counter() - t
    return g
WRAP = {"mobilecosim.plots.cosim": [("run_figure", "figure_s")],
        "mobilecosim.cosim.recorder": [("write_netcdf", "netcdf_s")],
        "mobilecosim.cosim.system": [("CoupledSystem.simulate", "simulate_s")]}
class _Hook(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name not in WRAP:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        exec_module = spec.loader.exec_module
        def wrapped(module):
            exec_module(module)
            for attr, key in WRAP[name]:
                owner, _, fn = attr.rpartition(".")
                obj = getattr(module, owner) if owner else module
                setattr(obj, fn, _timer(getattr(obj, fn), key))
        spec.loader.exec_module = wrapped
        return spec
sys.meta_path.insert(0, _Hook())
sys.argv = ["mobilecosim"] + sys.argv[1:]
from mobilecosim.cli import main
try:
    main()
except SystemExit as e:
    code = e.code
else:
    code = 0
T["end_unix_s"] = time.time()
print("STARTUP_PROBE " + json.dumps(T), file=sys.stderr)
sys.exit(code)
"""


def _pin(core: int | None) -> list[str]:
    return ["taskset", "-c", str(core)] if core is not None and shutil.which("taskset") else []


def _wall(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
    return wall


def _import_s(stderr: str) -> float:
    """Sum of the cumulative times of the top-level imports in ``-X importtime`` output [s]."""
    total = 0
    for line in stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            _, cum, name = line.split("|", 2)
            if cum.strip().isdigit() and not name.startswith("  "):  # top level: one space after the bar
                total += int(cum)
    return total * 1e-6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="runs of each command (median reported)")
    ap.add_argument("--core", type=int, default=1, help="CPU core to pin to (taskset); -1: not pinned")
    ap.add_argument("--duration-s", type=float, default=0.85, help="length of the load_step run [s]")
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args()
    core = None if a.core < 0 else a.core
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    py = [*_pin(core), sys.executable]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        text = (ROOT / "scenarios" / "load_step.yaml").read_text()
        lines = [f"duration_s: {a.duration_s}" if s.startswith("duration_s:") else s for s in text.splitlines()]
        scen = tmp / "load_step_short.yaml"
        scen.write_text("\n".join(lines) + "\n")

        def sim_cmd(k):
            return [*py, "-m", "mobilecosim", "simulate", str(scen), "--out", str(tmp / f"run{k}")]

        # instrumented run first: it also warms the caches (a compile there is reported, not timed as start-up)
        r = subprocess.run(
            [*py, "-X", "importtime", "-c", PROBE, "simulate", str(scen), "--out", str(tmp / "probe")],
            cwd=ROOT, env=env, capture_output=True, text=True,
        )  # fmt: skip
        exited = time.time()
        probe = [s for s in r.stderr.splitlines() if s.startswith("STARTUP_PROBE ")]
        if r.returncode != 0 or not probe:
            sys.exit(f"instrumented simulate failed ({r.returncode}): {r.stderr.strip()[-400:]}")
        t = json.loads(probe[-1].split(" ", 1)[1])
        kernels = t.pop("kernels")
        shutdown = exited - t.pop("end_unix_s")
        phases = {"import_s": _import_s(r.stderr), "kernel_load_s": sum(s for _, s in kernels), **t}
        phases["shutdown_s"] = shutdown
        sim = [_wall(sim_cmd(k), env) for k in range(a.runs)]
        hlp = [_wall([*py, "-m", "mobilecosim", "--help"], env) for _ in range(a.runs)]
    doc = {
        "what": f"warm start-up: simulate of load_step cut to {a.duration_s} s, and --help",
        "pinned_core": core if _pin(core) else None,
        "runs": a.runs,
        "simulate_wall_s": {"median": statistics.median(sim), "runs": sim},
        "help_wall_s": {"median": statistics.median(hlp), "runs": hlp},
        "instrumented_simulate": {
            **phases,
            "kernels": [{"function": n, "s": s} for n, s in kernels],
            "note": "one run under -X importtime (which adds its own overhead); kernel_load_s includes the "
            "imports numba makes at its first load, which import_s counts too",
        },
        "machine_note": "timings depend on the machine and its load; the machine may have been shared",
    }
    print(f"simulate ({a.duration_s} s scenario) wall median {doc['simulate_wall_s']['median']:.2f} s  runs {sim}")
    print(f"--help wall median {doc['help_wall_s']['median']:.2f} s")
    for k, v in phases.items():
        print(f"  {k:15s} {v:6.3f} s")
    for n, s in sorted(kernels, key=lambda x: -x[1]):
        print(f"    kernel {n}: {s:.3f} s")
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
