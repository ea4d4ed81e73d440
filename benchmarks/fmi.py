"""FMI benchmark and cross-check on scenarios/load_step.yaml (10 s, valve 40 -> 120 l/min, load 150 -> 60 bar).

1. The engine, circuit, governor and shaft FMUs (exported with pythonfmu) connected in libcosim (the Open
   Simulation Platform's master, libcosimpy) at the 2 ms macro step, against the native coupled run: mean speed,
   fuel, mean pump torque and mean delivery pressure; libcosim's Jacobi exchange lags each coupling by one step.
2. The engine, circuit and governor FMUs one at a time in FMPy's master, driven by the native run's recorded
   inputs, against the native components (largest difference of the main output).
3. Real-time ratio (compute time / physical time) of the four-FMU co-simulation in libcosim and of the native
   master, on one core (the process pins itself to its first allowed core; run it under `taskset -c N` to choose
   which), median of REPEATS runs; min and max are written too, as a measure of the noise of this shared machine.

Run:  taskset -c 1 python benchmarks/fmi.py    (prints figures, writes benchmarks/results/fmi.json)
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.fmi import crosscheck as X

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).with_name("results") / "fmi.json"
REPEATS = int(os.environ.get("FMI_BENCH_REPEATS", "5"))


def main() -> dict:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    system = CoupledSystem.default()
    sc = Scenario.from_yaml(ROOT / "scenarios" / "load_step.yaml")
    res: dict = {
        "benchmark": "FMI: libcosim four-FMU co-simulation and FMPy single FMUs vs the native master",
        "scenario": "scenarios/load_step.yaml",
        "duration_s": sc.duration_s,
        "h_s": system.h,
        "cpu": platform.processor() or platform.machine(),
        "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
    }
    nat_walls, ds = [], None
    for _ in range(REPEATS):
        ds = system.simulate(sc)  # the first one also compiles the loop (not in wall_s)
        nat_walls.append(float(ds.attrs["wall_s"]))
    fig_nat = X.native_figures(ds)
    with tempfile.TemporaryDirectory() as td:
        t0 = time.perf_counter()
        fmus = X.export_set(system, td)
        res["export_s"] = time.perf_counter() - t0
        run = X.libcosim_run(system, sc, fmus, record=True)
        fig_lc = X.libcosim_figures(run)
        run_w = X.libcosim_run(system, sc, fmus, record=True, work_coupling=True)
        fig_lw = X.libcosim_figures(run_w)
        lc_walls = []
        for _ in range(REPEATS):
            r = X.libcosim_run(system, sc, fmus, record=False)
            lc_walls.append(r["wall_s"] * sc.duration_s / r["timed_s"])
        singles = [X.fmpy_single(k, fmus[k], ds, system) for k in ("engine", "circuit", "governor")]
    sim = sc.duration_s
    res.update(
        {
            "native": fig_nat,
            "libcosim": fig_lc,
            "libcosim_vs_native": X.compare(fig_nat, fig_lc),
            "libcosim_coupling_power_error_pct": X.coupling_power_error_pct(run),
            "libcosim_work_coupling": fig_lw,
            "libcosim_work_coupling_vs_native": X.compare(fig_nat, fig_lw),
            "one_injection_fuel_pct": 100.0 / (fig_nat["mean_speed_rpm"] / 120.0 * 4 * sim),
            "fmpy_single_fmu_vs_native": singles,
            "realtime_ratio_native_median": statistics.median(nat_walls) / sim,
            "realtime_ratio_native_min_max": [min(nat_walls) / sim, max(nat_walls) / sim],
            "realtime_ratio_libcosim_median": statistics.median(lc_walls) / sim,
            "realtime_ratio_libcosim_min_max": [min(lc_walls) / sim, max(lc_walls) / sim],
            "repeats": REPEATS,
        }
    )
    res["libcosim_over_native"] = res["realtime_ratio_libcosim_median"] / res["realtime_ratio_native_median"]
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(res, indent=2))
    print(f"load_step, {sim:g} s at h = {system.h * 1e3:g} ms")
    print(f"{'figure':24s} {'native':>12s} {'libcosim':>12s} {'diff %':>9s} {'work-coupled':>13s} {'diff %':>9s}")
    for k in fig_nat:
        print(
            f"{k:24s} {fig_nat[k]:12.5g} {fig_lc[k]:12.5g} {res['libcosim_vs_native'][k + '_diff_pct']:9.4f} "
            f"{fig_lw[k]:13.5g} {res['libcosim_work_coupling_vs_native'][k + '_diff_pct']:9.4f}"
        )
    print(
        f"(one injection = {res['one_injection_fuel_pct']:.3f} % of the run's fuel; torque coupling under the "
        f"one-step exchange lag gives the shaft {res['libcosim_coupling_power_error_pct']:.3f} % more work than the "
        f"engine delivered)"
    )
    for s in singles:
        print(
            f"FMPy, {s['kind']:8s} FMU vs native: largest difference of {s['output']} = {s['max_abs_diff']:.3g} "
            f"({s['max_diff_pct_of_range']:.2g} % of its range)"
        )
    print(
        f"real-time ratio, one core, median of {REPEATS} (min-max): native "
        f"{res['realtime_ratio_native_median']:.4f} ({res['realtime_ratio_native_min_max'][0]:.4f}-"
        f"{res['realtime_ratio_native_min_max'][1]:.4f}), libcosim 4 FMUs "
        f"{res['realtime_ratio_libcosim_median']:.3f} "
        f"({res['realtime_ratio_libcosim_min_max'][0]:.3f}-{res['realtime_ratio_libcosim_min_max'][1]:.3f}); "
        f"libcosim / native = {res['libcosim_over_native']:.0f}"
    )
    print(f"written {OUT}")
    return res


if __name__ == "__main__":
    main()
