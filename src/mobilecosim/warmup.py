"""Ahead-of-time compile step (``mobilecosim compile``, run by the README's set-up command).

Numba compiles a kernel the first time it is called with a new type signature and caches the machine code on disk
(a per-user folder keyed by the package version, its source hash and the CPU: :mod:`mobilecosim.jit`). Without this
step the first command after an install pays the compilation (tens of seconds; every Dask worker of the first study
too). :func:`compile_all` calls every kernel the README's commands use once, through the same public functions and
hence with the same argument types, on tiny problems: an engine point, the circuit's steady state, a short coupled
run (the master's cached loop), the steady study's task and fast path on a one-point grid (which also builds the
engine map of the fast path into the map cache, ``MOBILECOSIM_CACHE``), a short working cycle under the map-based
strategy (which builds that strategy's fuel table of the machine into the same cache: the first ``study cycle``
would otherwise spend most of its time there), the step test's fixed-step and reference kernels, the pump's
torque and efficiency functions of ``pump maps``, and a matplotlib figure (its font cache). It changes no result:
the kernels are the same whether they are compiled now or at their first use, and the cached tables are the ones
the commands would build.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Callable

WARM_SCENARIO_S = 0.05  # physical time of the short coupled run [s] (25 master ticks)
WARM_STEP_TEST_S = 0.06  # physical time of the short step test [s] (up to its first load step, 0.05 s)
WARM_CYCLE = {  # one actuator, one short time-given segment
    "name": "compile",
    "repetitions": 1,
    "actuators": {"a": {"max_flow_l_min": 40.0}},
    "segments": [{"name": "s", "duration_s": 0.1, "actuators": {"a": {"flow_l_min": 30.0, "p_bar": 50.0}}}],
}


def compile_all(machine: str | None = None, report: Callable[[str], None] = print) -> dict[str, float]:
    """Compile (or load from the cache) every kernel the CLI commands use; returns the wall time per part [s]."""
    from mobilecosim.jit import prune_cache

    times: dict[str, float] = {}

    def part(name: str, fn) -> None:
        t0 = time.perf_counter()
        fn()
        times[name] = time.perf_counter() - t0
        report(f"{name}: {times[name]:.1f} s")

    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.machine import Machine

    m = Machine.load(machine) if machine is not None else Machine.load()
    eng = m.engine()
    n_mid = 0.5 * sum(eng.speed_range_rpm)
    part("engine point", lambda: eng.run_point(n_mid, 0.5 * eng.full_load_fuel_mg(n_mid)))
    part("pump steady state", lambda: m.circuit().steady_state(100.0, 30.0, n_mid))

    def coupled():
        from mobilecosim.cosim.scenario import Scenario

        sysm = CoupledSystem.from_machine(m)
        sysm.simulate(
            Scenario.from_dict(
                {
                    "name": "compile",
                    "duration_s": WARM_SCENARIO_S,
                    "target_speed_rpm": n_mid,
                    "flow_demand_l_min": 30.0,
                    "load_pressure_bar": 50.0,
                }
            )
        )

    part("coupled run", coupled)

    def study():
        from mobilecosim.studies.config import StudyConfig
        from mobilecosim.studies.steady_map import run_steady_map

        sysm = CoupledSystem.from_machine(m)
        cfg = StudyConfig(
            n_p_ls=1,
            n_flow=1,
            p_ls_min_bar=50.0,
            p_ls_max_bar=50.0,
            flow_min_l_min=30.0,
            flow_max_l_min=30.0,
            speed_min_rpm=n_mid,
            speed_max_rpm=n_mid,
            baselines_rpm=(n_mid,),
        )
        run_steady_map(cfg, None, system=sysm, method="fast")
        with tempfile.TemporaryDirectory() as d:
            run_steady_map(cfg, Path(d), system=sysm, method="simulated", in_process=True, figures=False)

    part("steady study (one point)", study)

    def cycle():
        from mobilecosim.cycles import run_cycle
        from mobilecosim.cycles.cycle import Cycle

        run_cycle(Cycle.from_dict(WARM_CYCLE, origin="compile"), "map_based", system=CoupledSystem.from_machine(m))

    part("working cycle (map-based fuel table)", cycle)

    def step_test():
        from mobilecosim.hydraulics.steptest import step_test as run_step_test

        run_step_test(m.circuit(), t_end_s=WARM_STEP_TEST_S)

    part("step test", step_test)

    def pump_maps():
        from mobilecosim.hydraulics.barrel import piston_model_pact
        from mobilecosim.hydraulics.pump import efficiency_maps, pack_loss

        c = m.circuit()
        efficiency_maps(pack_loss(c.pump, c.fluid), p_bar=[100.0], speed_rpm=[n_mid])
        piston_model_pact(c.pump, c.fluid, 100e5, 0.5, n_mid)

    part("pump maps", pump_maps)

    def figures():
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        ax.set_title("compile")
        with tempfile.TemporaryDirectory() as d:
            fig.savefig(Path(d) / "x.png")
        plt.close(fig)

    part("figures", figures)
    gone = prune_cache()
    if gone:
        report(f"removed {len(gone)} old cache folder(s)")
    return times
