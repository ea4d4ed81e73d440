"""Where the coupled model's time goes (issue 12): share of the loop time per part, one core.

Method (numba-compatible, no instrumentation inside the kernels):

1. Component split by timing each part alone in a compiled loop over the same ticks, from the steady state of the
   cosim benchmark (2000 r/min, 120 l/min at 150 bar, 1 deg CA, 2 ms ticks, circuit 20 x 0.1 ms per tick):
   the whole coupled loop (``run_ticks`` with both kernels), the engine kernel alone (the master's inputs held),
   the circuit kernel alone, and ``run_ticks`` with a null engine and a null circuit (profiles, governor, shaft,
   status checks and the record row: the master's own overhead and recording).
2. Inside the engine kernel: sampling with ``perf`` (when installed and allowed) of the engine-alone loop; the
   libm functions (exp, log, pow, sin/cos) show under their own symbols, numba's generated code as one anonymous
   block, so the table gives the transcendental share against everything else.
3. Per-call costs (micro-benchmarks in compiled loops over typical arguments) of the engine's sub-models: the
   temperature Newton solve, the orifice flow, the Woschni coefficient, the Watson burned fraction, the volume;
   multiplied by the calls per inner step they give each part's estimated share of the engine time.

Run:  python benchmarks/profile.py [--seconds S] [--no-perf]   (pins itself to one core; prints the table and writes
benchmarks/results/profile.json). Nothing is asserted; timings depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)
from numba import njit

from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.engine import kernel as EK
from mobilecosim.engine.combustion import watson_fraction_raw
from mobilecosim.engine.gas import newton_u_coeffs
from mobilecosim.engine.heat_transfer import woschni_h_pre_pt
from mobilecosim.engine.kinematics import cylinder_volume_sc
from mobilecosim.engine.valves import orifice_mass_flow

OUT = Path(__file__).with_name("results") / "profile.json"
SCEN = {
    "name": "profile",
    "duration_s": 1.0,
    "target_speed_rpm": 2000,
    "flow_demand_l_min": 120,
    "load_pressure_bar": 150,
}
REPEATS = 3


@njit(cache=False)
def _engine_loop(fn, state, p, tab, omega, fuel, soi, h, dth, acc, n):
    s = 0.0
    for _ in range(n):
        s += fn(state, p, tab, omega, fuel, soi, h, dth, acc)
    return s


@njit(cache=False)
def _circuit_loop(fn, x, p, tab, omega, u, dt, n_sub, acc, n):
    s = 0.0
    for _ in range(n):
        s += fn(x, p, tab, omega, u, dt, n_sub, acc)
    return s


@njit(cache=False)
def null_engine(state, p, tables, omega, fuel, soi, dt, dth, acc):
    """An engine that gives a constant torque (the master's overhead alone)."""
    return 0.0


def _best(f, repeats=REPEATS):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def _setup():
    sysm = CoupledSystem.default()
    sc = Scenario.from_dict(SCEN)
    st = sysm.scenario_start(sc)
    m = sysm.master(st.e0, st.x0, st.u0)
    # one second of steady running: the states the parts are timed from
    res = m.run(1.0, st.omega_start, st.profiles, rack0=st.rack0, omega_history_rad_s=st.omega0, as_dataset=False)
    return sysm, st, m, res


def component_split(seconds: float) -> dict:
    sysm, st, m, res = _setup()
    fs = res.final_state
    n = int(round(seconds / m.h))
    e, c = m.engine, m.circuit
    omega = float(fs["shaft"][0])
    row = res.rec[-1]
    fuel, soi = float(row[CK.RC_FUEL_KG]), float(row[CK.RC_SOI_RAD])
    u = np.array(c.u, dtype=float)
    # the circuit inputs the profiles set at the end of the run (steady values)
    for prof in st.profiles:
        if prof.dest >= CK.DEST_HYD_U0:
            u[prof.dest - CK.DEST_HYD_U0] = prof.v[-1]
    h = m.h

    def loop_wall_s() -> float:
        """Best master-loop wall time of REPEATS runs (after one run that loads or compiles the loop)."""

        def once():
            return m.run(
                seconds,
                omega,
                st.profiles,
                rack0=st.rack0,
                state={k: v.copy() for k, v in fs.items()},
                as_dataset=False,
            ).wall_s

        once()
        return min(once() for _ in range(REPEATS))

    coupled_s = loop_wall_s()

    es = fs["engine"].copy()
    acc = np.zeros(EK.N_ACC)
    _engine_loop(e.fn, es.copy(), e.p, e.tables, omega, fuel, soi, h, e.ca_step_rad, acc, 2)
    engine_s = _best(
        lambda: _engine_loop(e.fn, es.copy(), e.p, e.tables, omega, fuel, soi, h, e.ca_step_rad, np.zeros(EK.N_ACC), n)
    )
    xs = fs["circuit"].copy()
    hacc = np.zeros(max(1, len(c.acc_names)))
    _circuit_loop(c.fn, xs.copy(), c.p, c.tables, omega, u, h / c.n_sub, c.n_sub, hacc, 2)
    circuit_s = _best(
        lambda: _circuit_loop(c.fn, xs.copy(), c.p, c.tables, omega, u, h / c.n_sub, c.n_sub, np.zeros(hacc.size), n)
    )
    # master alone: null engine and null circuit (same profiles, governor, shaft, record row)
    e_fn, c_fn = e.fn, c.fn
    e.fn, c.fn = null_engine, CK.null_circuit
    try:
        master_s = loop_wall_s()
    finally:
        e.fn, c.fn = e_fn, c_fn
    rest = coupled_s - engine_s - circuit_s - master_s
    return {
        "physical_s": seconds,
        "ticks": n,
        "coupled_wall_s": coupled_s,
        "coupled_realtime_ratio": coupled_s / seconds,
        "parts_s": {
            "engine kernel": engine_s,
            "circuit kernel": circuit_s,
            "master loop (profiles, governor, shaft, checks, record row)": master_s,
            "rest (interaction: caches, call overhead)": rest,
        },
        "engine_inner_steps_per_tick": float(omega * h / e.ca_step_rad),
        "engine_ns_per_cylinder_degree": engine_s / (n * 4 * math.degrees(omega * h)) * 1e9,
        "circuit_ns_per_step": circuit_s / (n * c.n_sub) * 1e9,
        "operating_point": {"speed_rpm": omega * 30 / math.pi, "fuel_mg": fuel * 1e6, "soi_deg": math.degrees(soi)},
    }


# ---------------------------------------------------------------- per-call micro-benchmarks of the sub-models
@njit(cache=False)
def _mb_newton(n, th):
    s = 0.0
    for i in range(n):
        u = 4.0e5 + (i % 100) * 10.0  # about 800 K: the Newton start one step off (~1-2 its)
        T, cv, rcv, R = newton_u_coeffs(
            th[0],
            th[1],
            th[2],
            th[3],
            th[4],
            th[5],
            th[14],
            th[15],
            th[16],
            th[17],
            th[18],
            th[19],
            th[7],
            th[8],
            th[9],
            th[10],
            th[11],
            th[12],
            th[21],
            th[22],
            th[23],
            th[24],
            th[25],
            th[26],
            th[28],
            th[29],
            0.02,
            u,
            800.0,
        )
        s += T
    return s


@njit(cache=False)
def _mb_orifice(n):
    s = 0.0
    for i in range(n):
        s += orifice_mass_flow(1e-4, 2.0e5 + i % 100, 800.0, 287.0, 1.35, 1.5e5, 100.0)
    return s


@njit(cache=False)
def _mb_woschni(n):
    s = 0.0
    for i in range(n):
        s += woschni_h_pre_pt(200.0, 5.0e6 / 1200.0 + (i % 100), 1200.0, 15.0)
    return s


@njit(cache=False)
def _mb_watson(n):
    s = 0.0
    for i in range(n):
        s += watson_fraction_raw(0.3 + (i % 100) * 1e-3, 0.0, 2.5, 5000.0, 10.0, 1.5)
    return s


@njit(cache=False)
def _mb_volume(n):
    s = 0.0
    for i in range(n):
        a = (i % 360) * 0.0174
        s += cylinder_volume_sc(math.sin(a), math.cos(a), 0.098, 0.11, 0.165, 18.0)
    return s


@njit(cache=False)
def _mb_empty(n):
    s = 0.0
    for i in range(n):
        s += (i % 100) * 1e-3
    return s


def micro(per_step_engine_ns: float, counts: dict) -> dict:
    from mobilecosim.engine.engine import Engine

    p, _ = Engine.from_set().kernel_args()
    th = p[EK.P_TH :].copy()
    n = 2_000_000
    funcs = {
        "temperature Newton solve": lambda: _mb_newton(n, th),
        "orifice mass flow": lambda: _mb_orifice(n),
        "Woschni coefficient": lambda: _mb_woschni(n),
        "Watson burned fraction": lambda: _mb_watson(n),
        "loop baseline": lambda: _mb_empty(n),
    }
    funcs["cylinder volume (incl. sin, cos)"] = lambda: _mb_volume(n)
    ns = {}
    for k, f in funcs.items():
        f()
        ns[k] = _best(f) / n * 1e9
    base = ns.pop("loop baseline")
    rows = {}
    for k, v in ns.items():
        c = counts.get(k, 0.0)
        rows[k] = {
            "ns_per_call": v - base,
            "calls_per_inner_step": c,
            "share_of_engine_pct": 100.0 * (v - base) * c / per_step_engine_ns,
        }
    return rows


def call_counts(sysm) -> dict:
    """Calls per inner step (all cylinders and manifolds, both Heun stages) over a whole engine cycle: the volumes'
    Newton solves and Woschni terms always; orifices: air filter and exhaust always, each valve while open; the
    Watson fraction while burning (from the trace of one cycle); the volume: once per cylinder and step."""
    eng = sysm.engine
    ncyl = eng.n_cylinders
    p, _ = eng.kernel_args()
    deg = np.arange(720)
    iv_open = ((deg - math.degrees(p[EK.P_IVO])) % 720) < math.degrees(p[EK.P_IV_DUR])
    ev_open = ((deg - math.degrees(p[EK.P_EVO])) % 720) < math.degrees(p[EK.P_EV_DUR])
    burn_frac = math.degrees(p[EK.P_WDUR]) / 720.0 * 1.2  # burning steps per cycle (about the duration)
    return {
        "temperature Newton solve": 2.0 * (ncyl + 2),
        "orifice mass flow": 2.0 * (2 + ncyl * (iv_open.mean() + ev_open.mean())),
        "Woschni coefficient": 2.0 * ncyl,
        "Watson burned fraction": ncyl * burn_frac,
        "cylinder volume (incl. sin, cos)": float(ncyl) / 3.0,
    }  # rotation (4 mults) ~ 1/3 of sin+cos+sqrt


def perf_engine(seconds: float) -> dict | None:
    """libm share of the engine-alone loop by perf sampling (None when perf is missing or not allowed)."""
    if shutil.which("perf") is None:
        return None
    with tempfile.TemporaryDirectory() as d:
        data = Path(d) / "perf.data"
        cmd = [
            "perf",
            "record",
            "-q",
            "-F",
            "2000",
            "-o",
            str(data),
            "--",
            sys.executable,
            __file__,
            "--engine-only",
            "--seconds",
            str(seconds),
        ]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return None
        rep = subprocess.run(
            ["perf", "report", "-i", str(data), "--stdio", "--sort", "dso,sym"], capture_output=True, text=True
        ).stdout
    # only the compiled code counts (the process also imports and compiles): numba's generated code (perf shows
    # it as one anonymous "[JIT]" object) and the libm functions it calls, as shares of their sum
    groups = {
        "numba-generated code (arithmetic, loads/stores, branches, sqrt, divisions)": 0.0,
        "libm exp": 0.0,
        "libm log": 0.0,
        "libm pow": 0.0,
        "libm sin/cos": 0.0,
        "libm other": 0.0,
    }
    for line in rep.splitlines():
        parts = line.split()
        if not parts or parts[0].startswith("#") or not parts[0].endswith("%"):
            continue
        try:
            pct = float(parts[0].rstrip("%"))
        except ValueError:
            continue
        rest = " ".join(parts[1:])
        if rest.startswith("[JIT]"):
            groups["numba-generated code (arithmetic, loads/stores, branches, sqrt, divisions)"] += pct
        elif rest.startswith("libm"):
            sym = parts[-1]
            key = (
                "libm exp"
                if "exp" in sym
                else "libm log"
                if "log" in sym
                else "libm pow"
                if "pow" in sym
                else "libm sin/cos"
                if ("sin" in sym or "cos" in sym)
                else "libm other"
            )
            groups[key] += pct
    total = sum(groups.values())
    if total <= 0.0:
        return None
    return {k: 100.0 * v / total for k, v in groups.items()}


def engine_only(seconds: float) -> None:
    """The engine-alone loop for perf (setup excluded as far as possible: it runs long)."""
    sysm, st, m, res = _setup()
    fs = res.final_state
    e = m.engine
    row = res.rec[-1]
    n = int(round(seconds / m.h))
    _engine_loop(
        e.fn,
        fs["engine"].copy(),
        e.p,
        e.tables,
        float(fs["shaft"][0]),
        float(row[CK.RC_FUEL_KG]),
        float(row[CK.RC_SOI_RAD]),
        m.h,
        e.ca_step_rad,
        np.zeros(EK.N_ACC),
        n,
    )


def main() -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=5.0, help="physical seconds per timed run")
    ap.add_argument("--no-perf", action="store_true")
    ap.add_argument("--engine-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    if a.engine_only:
        engine_only(a.seconds)
        return {}
    split = component_split(a.seconds)
    sysm = CoupledSystem.default()
    steps = split["engine_inner_steps_per_tick"] * split["ticks"]
    per_step_ns = split["parts_s"]["engine kernel"] / steps * 1e9
    mic = micro(per_step_ns, call_counts(sysm))
    prof = None if a.no_perf else perf_engine(max(60.0, 6.0 * a.seconds))
    total = split["coupled_wall_s"]
    print(
        f"coupled loop: {total:.3f} s for {a.seconds:g} s physical (realtime_ratio {total / a.seconds:.4f}), "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    print(f"{'part':60s} {'wall s':>8s} {'share %':>8s}")
    for k, v in split["parts_s"].items():
        print(f"{k:60s} {v:8.3f} {100 * v / total:8.1f}")
    print(
        f"engine: {split['engine_ns_per_cylinder_degree']:.1f} ns per cylinder-degree, {per_step_ns:.0f} ns per "
        f"inner step; circuit: {split['circuit_ns_per_step']:.0f} ns per step"
    )
    print(f"{'engine sub-model (micro-benchmark x calls per step)':60s} {'ns/call':>8s} {'calls':>6s} {'% eng':>6s}")
    for k, r in mic.items():
        print(f"{k:60s} {r['ns_per_call']:8.1f} {r['calls_per_inner_step']:6.2f} {r['share_of_engine_pct']:6.1f}")
    if prof:
        print("perf samples of the engine-alone loop, compiled code only (share of its samples):")
        for k, v in prof.items():
            print(f"  {v:6.1f} %  {k}")
    doc = {
        "benchmark": "profile of the coupled model (issue 12)",
        "cpu": platform.processor() or platform.machine(),
        "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_average_1min": os.getloadavg()[0],
        "split": split,
        "shares_pct": {k: 100 * v / total for k, v in split["parts_s"].items()},
        "engine_ns_per_inner_step": per_step_ns,
        "engine_submodels": mic,
        "perf_engine_pct": prof,
    }
    write_json(doc, a.out)
    return doc


if __name__ == "__main__":
    main()
