"""Coupled co-simulation benchmark: real-time ratio (compute time / physical time) on one core.

The coupled model of paper section 3: crank-angle engine at 1 deg CA inside 2 ms macro steps, governor, shaft, and
the LS circuit at its default fixed step, all in the compiled master loop. Scenario: steady running at 2000 r/min
with 120 l/min at 150 bar (about 36 kW at the shaft). The paper's figure is 0.9 (AMESim + Simulink, explicit Euler
at 80 ns); the goal here is <= 0.01. Also measured: the same coupled model with the paper's 80 ns explicit
Euler hydraulic step (a short run, extrapolated: the cost per physical second is constant).

Run:  python benchmarks/cosim.py   (pins itself to one core; prints figures, writes benchmarks/results/cosim.json)
"""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.engine.engine import Engine
from mobilecosim.hydraulics.circuit import EULER_PAPER_DT_S, Circuit

OUT = Path(__file__).with_name("results") / "cosim.json"
PAPER_REALTIME_RATIO = 0.9  # paper section 3
SCEN = {
    "name": "bench",
    "duration_s": 10.0,
    "target_speed_rpm": 2000,
    "flow_demand_l_min": 120,
    "load_pressure_bar": 150,
}


def _ratio(system: CoupledSystem, duration_s: float, repeats: int) -> tuple[float, dict]:
    sc = Scenario.from_dict({**SCEN, "duration_s": duration_s})
    system.simulate(Scenario.from_dict({**SCEN, "duration_s": 0.01}))  # compile
    best, ds = float("inf"), None
    for _ in range(repeats):
        ds = system.simulate(sc)
        best = min(best, ds.attrs["realtime_ratio"])  # loop time only (no start-up solve)
    return best, {
        "energy_balance_error_pct": float(ds.attrs["energy_balance_error_pct"]),
        "mean_speed_rpm": float(ds.speed_rpm.mean()),
        "mean_pump_torque_Nm": float(ds.pump_torque_Nm.mean()),
    }


def main() -> dict:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    default = CoupledSystem.default()
    r_def, info = _ratio(default, 10.0, 3)
    euler = CoupledSystem(
        Engine.from_set(), Circuit.from_sets(method="euler"), default.governor, default.shaft, hyd_dt_s=EULER_PAPER_DT_S
    )
    r_eul, _ = _ratio(euler, 0.02, 1)
    res = {
        "benchmark": "coupled engine + LS pump co-simulation, one core",
        "cpu": platform.processor() or platform.machine(),
        "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "scenario": SCEN,
        "ca_step_deg": default.ca_step_deg,
        "macro_step_s": default.h,
        "hydraulic_step_s": default.h / default.n_sub,
        "hydraulic_method": default.circuit.method,
        "realtime_ratio": r_def,
        "realtime_factor": 1.0 / r_def,
        "goal_realtime_ratio": 0.01,
        "paper_realtime_ratio": PAPER_REALTIME_RATIO,
        "realtime_ratio_paper_euler_80ns": r_eul,
        "euler_physical_s_measured": 0.02,
        **info,
    }
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(res, indent=2))
    print(
        f"coupled model, default solver (hydraulic step {res['hydraulic_step_s']:g} s, {res['hydraulic_method']}): "
        f"realtime_ratio = {r_def:.4f}  ({1 / r_def:.0f}x faster than real time; goal <= 0.01, paper 0.9)"
    )
    print(f"coupled model, paper's explicit Euler at 80 ns: realtime_ratio = {r_eul:.2f}")
    print(f"energy balance error over the run: {info['energy_balance_error_pct']:.2e} %")
    print(f"written {OUT}")
    return res


if __name__ == "__main__":
    main()
