"""SHA-256 of the result arrays of a few shipped runs: evidence that a refactoring left every result bit-identical.

Runs, each short enough for a check after every change:

1. ``circuit_step``: the circuit step test (``mobilecosim hydraulics step-test``): the fixed-step run's time,
   states and outputs and the Radau reference's states and outputs;
2. ``coupled_load_step``: ``scenarios/load_step.yaml`` on the paper's machine (all 10 s, or shortened to
   ``--duration-s``), every recorded signal;
3. ``steady_fast``: ``run_steady_map(StudyConfig(n_p_ls=3, n_flow=3), method="fast")``, every result variable
   except the wall-clock ones;
4. ``steady_simulated``: a one-point simulated study in this process (50 bar, 90 l/min, 1500-1600 r/min), the same
   variables (skipped with ``--no-simulated``);
5. with ``--extra`` (issue 22's migration goldens): ``step_dt``: the step test's fixed-step run at 1e-4, 5e-4 and
   1e-3 s (times, states, outputs; no reference); ``anti_stall_check``: its summary figures; ``dig_dump``: the
   dig_dump cycle under constant:1800 on the paper's machine, every trace and the summary's numbers.

Each hash covers the names, dtypes, shapes and bytes of the arrays, in name order; each array also gets its own
hash (``variables``), so that ``--compare OLD.json`` can tell a changed result from a variable that was added
(a new output leaves every old variable's hash as it was). Wall-clock figures
(``wall_s``, the real-time ratio) are left out: they change from run to run. Compare two runs' JSON files (the
``hashes`` entries); any difference is a changed result. The engine map of the fast path and any calibration are
computed afresh in a temporary ``MOBILECOSIM_CACHE`` (so that a map cached by other code cannot hide a change),
unless ``--reuse-cache``.

Run:  python benchmarks/result_hashes.py [--out FILE] [--duration-s S] [--no-simulated] [--reuse-cache]
      (prints the hashes, writes benchmarks/results/result_hashes.json with the commit of the source tree)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "results" / "result_hashes.json"
SCENARIO = HERE.parent / "scenarios" / "load_step.yaml"
WALL_CLOCK_VARS = {"wall_s"}  # per-task compute time of a study: not a result


def _update(h, name: str, arr) -> None:
    a = np.ascontiguousarray(np.asarray(arr))
    h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
    h.update(a.tobytes())


def hash_arrays(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 over name, dtype, shape and bytes of each array, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        _update(h, name, arrays[name])
    return h.hexdigest()


def variable_hashes(arrays: dict[str, np.ndarray]) -> dict[str, str]:
    """One SHA-256 (16 hex digits) per array, over its name, dtype, shape and bytes."""
    out = {}
    for name in sorted(arrays):
        h = hashlib.sha256()
        _update(h, name, arrays[name])
        out[name] = h.hexdigest()[:16]
    return out


def compare(old: dict, new: dict) -> dict:
    """Per run: how many of the old variables have the same hash, which changed, which were added or removed."""
    out = {}
    for run, nv in new.get("variables", {}).items():
        ov = old.get("variables", {}).get(run)
        if ov is None:
            out[run] = {"same_total_hash": old.get("hashes", {}).get(run) == new["hashes"][run]}
            continue
        out[run] = {
            "same": sum(1 for k in ov if nv.get(k) == ov[k]),
            "changed": sorted(k for k in ov if k in nv and nv[k] != ov[k]),
            "added": sorted(set(nv) - set(ov)),
            "removed": sorted(set(ov) - set(nv)),
        }
    return out


def dataset_arrays(ds, skip=()) -> dict[str, np.ndarray]:
    """Every data variable and coordinate of an xarray Dataset as name -> array (``skip``: names left out)."""
    out = {f"coord:{k}": ds[k].values for k in ds.coords}
    out.update({k: ds[k].values for k in ds.data_vars if k not in skip})
    return out


def circuit_step() -> str:
    from mobilecosim.hydraulics.steptest import step_test

    r = step_test()
    return {k: r[k] for k in ("_t", "_X", "_A", "_Xr", "_Ar")}


def coupled_load_step(duration_s: float | None) -> str:
    import mobilecosim as mc

    sc = mc.Scenario.from_yaml(SCENARIO)
    if duration_s is not None:
        sc = mc.Scenario.from_dict({**sc.model_dump(exclude_none=True), "duration_s": duration_s})
    ds = mc.CoupledSystem.from_machine(mc.load_machine("paper_yanmar_casappa")).simulate(sc)
    return dataset_arrays(ds)


STEP_DTS_S = (1e-4, 5e-4, 1e-3)  # the step test's fixed-step runs of --extra (the default 2.5e-4 s is run 1)


def step_dt() -> dict:
    from mobilecosim.hydraulics.circuit import Circuit
    from mobilecosim.hydraulics.steptest import run_fixed, step_scenario

    c = Circuit.from_sets()
    sc = step_scenario(c)
    out = {}
    for dt in STEP_DTS_S:
        t, X, A, _ = run_fixed(c, sc, dt)
        out.update({f"dt{dt:g}:t": t, f"dt{dt:g}:X": X, f"dt{dt:g}:A": A})
    return out


def _paper_system():
    import mobilecosim as mc

    return mc.CoupledSystem.from_machine(mc.load_machine("paper_yanmar_casappa"))


def _numbers(prefix: str, d: dict, out: dict) -> dict:
    """Every number (bool, int, float) of a nested summary dict as a 0-d array named by its key path."""
    for k, v in d.items():
        if "wall" in k or "realtime" in k:
            continue  # wall-clock figures: not results
        if isinstance(v, dict):
            _numbers(f"{prefix}{k}.", v, out)
        elif isinstance(v, (bool, int, float)) and v is not None:
            out[f"{prefix}{k}"] = np.asarray(float(v))
    return out


def anti_stall() -> dict:
    from mobilecosim.cycles.checks import anti_stall_check

    return _numbers("", anti_stall_check(_paper_system()), {})


def dig_dump() -> dict:
    from mobilecosim.cycles.run import run_cycle

    r = run_cycle("dig_dump", "constant:1800", system=_paper_system())
    out = dataset_arrays(r.traces)
    return _numbers("summary:", r.summary, out)


def steady(method: str) -> str:
    import mobilecosim as mc

    if method == "fast":
        cfg = mc.StudyConfig(n_p_ls=3, n_flow=3)
    else:
        cfg = mc.StudyConfig(
            p_ls_min_bar=50.0,
            p_ls_max_bar=50.0,
            n_p_ls=1,
            flow_min_l_min=90.0,
            flow_max_l_min=90.0,
            n_flow=1,
            speed_min_rpm=1500.0,
            speed_max_rpm=1600.0,
            speed_step_rpm=100.0,
            baselines_rpm=(1500.0,),
        )
    ds, _ = mc.run_steady_map(cfg, out_dir=None, method=method, in_process=True, figures=False)
    return dataset_arrays(ds, skip=WALL_CLOCK_VARS)


def write_json(doc: dict, out: Path) -> None:
    """Write ``doc`` to ``out`` (atomically with the package's writer; a source tree older than
    ``mobilecosim.fileio`` gets a plain write, so that the script runs against any commit), and say where."""
    text = json.dumps(doc, indent=2)
    try:
        from mobilecosim.fileio import atomic_write_text
    except ImportError:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
    else:
        atomic_write_text(out, text)
    print(f"written {out}")


def source_commit() -> str:
    """Commit of the source tree the imported package comes from (+ '-dirty' with uncommitted changes)."""
    import mobilecosim

    where = Path(mobilecosim.__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "."], cwd=where, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + ("-dirty" if dirty else "")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT, help="JSON file to write")
    ap.add_argument(
        "--duration-s",
        type=float,
        default=None,
        help="length of the coupled load-step run [s] (default: the scenario's 10 s)",
    )
    ap.add_argument("--no-simulated", action="store_true", help="skip the simulated one-point study")
    ap.add_argument(
        "--extra", action="store_true", help="also the step test at other steps, anti_stall_check, dig_dump"
    )
    ap.add_argument("--dump", type=Path, default=None, help="also save each run's arrays to DUMP/<run>.npz")
    ap.add_argument("--only", default=None, help="comma-separated run names to do (default: all selected)")
    ap.add_argument(
        "--compare",
        type=Path,
        default=None,
        help="an earlier JSON of this script: print, per run, which variables kept their hash",
    )
    ap.add_argument(
        "--reuse-cache",
        action="store_true",
        help="use the engine maps cached in MOBILECOSIM_CACHE (default: build them afresh)",
    )
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="mc_hash_cache_") as cache:
        if not a.reuse_cache:
            os.environ["MOBILECOSIM_CACHE"] = cache
        return _run(a)


def _run(a) -> dict:
    runs = {
        "circuit_step": circuit_step,
        "coupled_load_step": lambda: coupled_load_step(a.duration_s),
        "steady_fast": lambda: steady("fast"),
    }
    if not a.no_simulated:
        runs["steady_simulated"] = lambda: steady("simulated")
    if a.extra:
        runs.update({"step_dt": step_dt, "anti_stall_check": anti_stall, "dig_dump": dig_dump})
    if a.only:
        runs = {k: v for k, v in runs.items() if k in a.only.split(",")}
    hashes, variables, wall = {}, {}, {}
    for name, run in runs.items():
        t0 = time.perf_counter()
        arrays = run()
        hashes[name], variables[name] = hash_arrays(arrays), variable_hashes(arrays)
        if a.dump is not None:
            a.dump.mkdir(parents=True, exist_ok=True)
            np.savez(a.dump / f"{name}.npz", **{k.replace("/", "_"): v for k, v in arrays.items()})
        wall[name] = round(time.perf_counter() - t0, 1)
        print(f"{name:20s} {hashes[name]}  ({wall[name]} s)", flush=True)
    doc = {
        "commit": source_commit(),
        "coupled_duration_s": a.duration_s or "scenario",
        "fresh_cache": not a.reuse_cache,
        "hashes": hashes,
        "variables": variables,
        "wall_s": wall,
    }
    if a.compare is not None:
        doc["compared_with"] = json.loads(a.compare.read_text()).get("commit", str(a.compare.name))
        doc["comparison"] = compare(json.loads(a.compare.read_text()), doc)
        for run, c in doc["comparison"].items():
            print(f"{run:20s} vs {doc['compared_with'][:10]}: {c}", flush=True)
    write_json(doc, a.out)
    return doc


if __name__ == "__main__":
    main()
