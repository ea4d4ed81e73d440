"""1000 instantiate / simulate / free cycles of the engine FMU in one process (FMPy), with the resident memory.

Each cycle loads the FMU's binary, instantiates, initializes (the cyclic-converged start point), simulates
SIM_S of physical time at the 2 ms outer step with a rack input, terminates and frees the instance. The resident
set size (VmRSS) is read after the first cycle (imports, numba caches and the interpreter warmed up) and every
REPORT cycles, as it is and after glibc's malloc_trim(0) (which returns freed heap pages to the system: what is
left after it is memory still in use, what goes is allocator retention); the growth per cycle is the slope of a
least-squares line through the readings after the first.

Run:  python benchmarks/fmi_cycles.py [N]     (prints figures, writes benchmarks/results/fmi_cycles.json)
"""

from __future__ import annotations

import ctypes
import gc
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

OUT = Path(__file__).with_name("results") / "fmi_cycles.json"
SIM_S = 0.02  # physical time per cycle [s] (10 outer steps)
REPORT = 100


def rss_kB() -> int:
    """Resident set size of this process [kB] (Linux /proc)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def main(n_cycles: int = 1000) -> dict:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.fmi.export import export_fmu

    with tempfile.TemporaryDirectory() as td:
        path = export_fmu("engine", Path(td) / "engine.fmu", system=CoupledSystem.default())
        md = read_model_description(str(path))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        unzip = extract(str(path))
        readings, torques = [], []
        t0 = time.perf_counter()
        for i in range(n_cycles):
            fmu = FMU2Slave(
                guid=md.guid,
                unzipDirectory=unzip,
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=f"engine{i}",
            )
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.setReal([vr["rack_1"]], [0.5])
            fmu.exitInitializationMode()
            n = int(round(SIM_S / 2e-3))
            for k in range(n):
                fmu.doStep(currentCommunicationPoint=k * 2e-3, communicationStepSize=2e-3)
            torques.append(fmu.getReal([vr["brake_work_J"]])[0])
            fmu.terminate()
            fmu.freeInstance()
            if i == 0 or (i + 1) % REPORT == 0:
                raw = rss_kB()
                gc.collect()
                ctypes.CDLL("libc.so.6").malloc_trim(0)
                readings.append((i + 1, raw, rss_kB()))
        wall = time.perf_counter() - t0
    cyc = np.array([r[0] for r in readings[1:]], dtype=float)
    fit = lambda col: float(np.polyfit(cyc, [r[col] for r in readings[1:]], 1)[0]) if cyc.size >= 2 else 0.0  # noqa
    slope, slope_trim = fit(1), fit(2)
    res = {
        "benchmark": "engine FMU instantiate/simulate/free cycles in one process (FMPy)",
        "cycles": n_cycles,
        "sim_s_per_cycle": SIM_S,
        "wall_s": wall,
        "wall_per_cycle_s": wall / n_cycles,
        "rss_kB_after_first": readings[0][1],
        "rss_kB_after_last": readings[-1][1],
        "rss_trimmed_kB_after_first": readings[0][2],
        "rss_trimmed_kB_after_last": readings[-1][2],
        "rss_readings_kB_cycle_raw_trimmed": readings,
        "rss_growth_kB_per_cycle": slope,
        "rss_trimmed_growth_kB_per_cycle": slope_trim,
        "identical_results": len(set(torques)) == 1,
    }
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(res, indent=2))
    print(
        f"{n_cycles} cycles in {wall:.1f} s ({wall / n_cycles * 1e3:.0f} ms per cycle), all results identical: "
        f"{res['identical_results']}"
    )
    print(
        f"resident memory after cycle 1: {readings[0][1] / 1024:.1f} MiB, after cycle {n_cycles}: "
        f"{readings[-1][1] / 1024:.1f} MiB, growth {slope:.2f} kB per cycle (fit over cycles {REPORT}..{n_cycles})"
    )
    print(
        f"after malloc_trim: {readings[0][2] / 1024:.1f} MiB -> {readings[-1][2] / 1024:.1f} MiB, growth "
        f"{slope_trim:.2f} kB per cycle"
    )
    print(f"written {OUT}")
    return res


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
