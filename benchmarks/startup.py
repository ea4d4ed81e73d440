"""Start-up of short commands (issue 19): where the wall time of a short ``simulate`` goes, warm.

Runs ``mobilecosim simulate`` of the shipped load_step scenario cut to ``--duration-s`` (default 0.85 s), the same
with ``--no-figure``, and ``mobilecosim --help``, each ``--runs`` times in a fresh process (pinned to one core with
``taskset -c CORE`` where ``taskset`` exists), and reports the median wall and CPU times (user + system; on a
loaded machine the wall time is mostly the others' work, the CPU time much less so). One further ``simulate`` run,
instrumented, splits the time:

- ``import_s``: all imports (sum of the top-level entries of ``python -X importtime``; this includes the modules
  numba imports when it loads its first kernel, e.g. scipy.linalg for its BLAS check),
- ``kernel_load_s``: numba dispatchers compiling or loading their cached native code (each one named, with its time;
  the first load also starts LLVM),
- ``simulate_s``, ``netcdf_s``, ``figure_s``: the run itself, writing run.nc, drawing and writing run.png
  (``figure_s`` includes matplotlib's import, which the command makes only when it draws and which ``import_s``
  counts too),
- ``shutdown_s``: from the end of the command to the end of the process (the interpreter's clean-up, including
  its last garbage collection; measured across processes by the wall clock).

``--before TREE`` (another source tree, a folder with ``src/``, e.g. ``git archive COMMIT | tar -x -C TREE``): every
run alternates between this tree and that one, so that the load of a shared machine hits both alike; that tree's
figures go to ``--before-out`` (its ``simulate --no-figure`` only if its CLI has the option).

The numba cache must be warm (``mobilecosim compile`` or one earlier run); the instrumented run comes first and
warms it (a compile there is reported, not timed as start-up). Python's bytecode cache counts as warm too: with
``--bytecode-cache`` the children write and read their bytecode in a temporary folder (``PYTHONPYCACHEPREFIX``),
as an installed package or a checkout does by default; without it they inherit the environment, and where that
sets ``PYTHONDONTWRITEBYTECODE`` every run compiles the package's sources again. Timings depend on the machine and
its load (the load average before and after is recorded, and the niceness: on a loaded machine, ``nice -n -10
python benchmarks/startup.py ...`` puts the timed processes ahead of the other work).

Run:  python benchmarks/startup.py [--runs 5] [--core 1] [--duration-s 0.85] [--out FILE] [--bytecode-cache]
          [--before TREE --before-commit HASH --before-out FILE]
Writes benchmarks/results/startup.json (or --out).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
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


def _wall(cmd: list[str], env: dict) -> tuple[float, float]:
    """(wall, CPU) time of ``cmd`` [s]; CPU: user + system of the child (``getrusage``), which the other work of a
    loaded machine changes far less than the wall time."""
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
    return wall, (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)


def _import_s(stderr: str) -> float:
    """Sum of the cumulative times of the top-level imports in ``-X importtime`` output [s]."""
    total = 0
    for line in stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            _, cum, name = line.split("|", 2)
            if cum.strip().isdigit() and not name.startswith("  "):  # top level: one space after the bar
                total += int(cum)
    return total * 1e-6


def _instrumented(py: list[str], env: dict, scen: Path, out: Path) -> dict:
    """One instrumented ``simulate`` (import hook, timed dispatchers, ``-X importtime``): the split of its time."""
    r = subprocess.run(
        [*py, "-X", "importtime", "-c", PROBE, "simulate", str(scen), "--out", str(out)],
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
    return {
        **phases,
        "kernels": [{"function": n, "s": s} for n, s in kernels],
        "note": "one run under -X importtime (which adds its own overhead); kernel_load_s includes the "
        "imports numba makes at its first load, which import_s counts too",
    }


def _median(xs: list[float]) -> dict:
    return {"median": statistics.median(xs), "runs": xs}


def _series(runs: list[tuple[float, float]]) -> dict:
    """Median and runs of the wall times, and of the CPU times under ``cpu_s``."""
    return {**_median([w for w, _ in runs]), "cpu_s": _median([c for _, c in runs])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="runs of each command (median reported)")
    ap.add_argument("--core", type=int, default=1, help="CPU core to pin to (taskset); -1: not pinned")
    ap.add_argument("--duration-s", type=float, default=0.85, help="length of the load_step run [s]")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--bytecode-cache", action="store_true", help="children cache their bytecode (temporary folder)")
    ap.add_argument("--before", type=Path, help="another source tree (with src/) to time in alternation")
    ap.add_argument("--before-commit", default="unknown", help="the commit of --before (recorded in its results)")
    ap.add_argument("--before-out", type=Path, default=OUT.with_name("startup_before.json"))
    a = ap.parse_args()
    core = None if a.core < 0 else a.core
    trees = {"this": ROOT} | ({"before": a.before.resolve()} if a.before else {})
    for label, tree in trees.items():
        if not (tree / "src" / "mobilecosim").is_dir():
            sys.exit(f"--before={tree}: no src/mobilecosim in it")
    py = [*_pin(core), sys.executable]
    load = {"before_runs": os.getloadavg()}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        envs = {}
        for label, tree in trees.items():
            env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree / "src"), os.environ.get("PYTHONPATH", "")])}
            if a.bytecode_cache:
                env.pop("PYTHONDONTWRITEBYTECODE", None)
                env["PYTHONPYCACHEPREFIX"] = str(tmp / "pycache")
            envs[label] = env
        text = (ROOT / "scenarios" / "load_step.yaml").read_text()
        lines = [f"duration_s: {a.duration_s}" if s.startswith("duration_s:") else s for s in text.splitlines()]
        scen = tmp / "load_step_short.yaml"
        scen.write_text("\n".join(lines) + "\n")

        def has_no_figure(label):
            r = subprocess.run(
                [*py, "-m", "mobilecosim", "simulate", "--help"], cwd=ROOT, env=envs[label], capture_output=True,
                text=True,
            )  # fmt: skip
            return "--no-figure" in r.stdout

        # instrumented runs first: they also warm the caches (a compile there is reported, not timed as start-up)
        split = {label: _instrumented(py, envs[label], scen, tmp / f"probe_{label}") for label in trees}
        no_fig = {label: has_no_figure(label) for label in trees}
        walls = {label: {"simulate": [], "simulate_no_figure": [], "help": []} for label in trees}
        for k in range(a.runs):
            for label in trees:
                cmd = [*py, "-m", "mobilecosim", "simulate", str(scen), "--out", str(tmp / f"run_{label}{k}")]
                walls[label]["simulate"].append(_wall(cmd, envs[label]))
            for label in trees:
                if no_fig[label]:
                    cmd = [*py, "-m", "mobilecosim", "simulate", str(scen), "--out", str(tmp / f"nf_{label}{k}")]
                    walls[label]["simulate_no_figure"].append(_wall([*cmd, "--no-figure"], envs[label]))
            for label in trees:
                walls[label]["help"].append(_wall([*py, "-m", "mobilecosim", "--help"], envs[label]))
    load["after_runs"] = os.getloadavg()
    for label in trees:
        w = walls[label]
        role = (
            {
                "before": " (before: run in alternation with the other tree)",
                "this": " (after: run in alternation with the --before tree)",
            }[label]
            if a.before
            else ""
        )
        doc = {
            "what": f"warm start-up: simulate of load_step cut to {a.duration_s} s (default outputs, and with "
            f"--no-figure), and --help{role}",
            "pinned_core": core if _pin(core) else None,
            "runs": a.runs,
            "bytecode_cache": bool(a.bytecode_cache),
            "simulate_wall_s": _series(w["simulate"]),
            **({"simulate_no_figure_wall_s": _series(w["simulate_no_figure"])} if w["simulate_no_figure"] else {}),
            "help_wall_s": _series(w["help"]),
            "instrumented_simulate": split[label],
            "load_average_1_5_15_min": load,
            "nice": os.nice(0),  # the processes' scheduling niceness (negative: ahead of the machine's other work)
            "machine_note": "timings depend on the machine and its load; the machine may have been shared",
            **({"commit": a.before_commit} if label == "before" else {}),
        }
        for key, what in (
            ("simulate_wall_s", f"simulate ({a.duration_s} s scenario)"),
            ("simulate_no_figure_wall_s", "simulate --no-figure"),
            ("help_wall_s", "--help"),
        ):
            if key in doc:
                m = doc[key]
                print(f"[{label}] {what}: median wall {m['median']:.2f} s, CPU {m['cpu_s']['median']:.2f} s")
        for k, v in split[label].items():
            if isinstance(v, float):
                print(f"  {k:15s} {v:6.3f} s")
        for kern in sorted(split[label]["kernels"], key=lambda x: -x["s"]):
            print(f"    kernel {kern['function']}: {kern['s']:.3f} s")
        write_json(doc, a.before_out if label == "before" else a.out)
    print(f"load average (1, 5, 15 min) before {load['before_runs']}, after {load['after_runs']}")


if __name__ == "__main__":
    main()
