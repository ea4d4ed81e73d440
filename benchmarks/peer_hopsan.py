"""The peer case of docs/peer_hopsan.md: our LS circuit against a Hopsan model of the same circuit (issue 22, 4).

Ours: the circuit set ``hopsan_ls_peer`` with the fluid set ``hopsan_peer_oil`` and the default pump set, on the
step test's inputs (``mobilecosim.hydraulics.steptest``: 1500 r/min, back pressure 100 bar, valve for 100/126 of
full flow at the margin; +80 bar at 0.05 s, valve halved at 0.20 s, -120 bar at 0.35 s, end at 0.50 s).

Hopsan: a model written by this script from components of Hopsan's default library, with the pump component and the
regulator values of Hopsan's example 'Load Sensing System' (Hopsan/hopsan, 'Models/Example Models/Load Sensing
System.hmf', commit 0c3995ee4) and the rest of the circuit sized as ours (docs/peer_hopsan.md, table). It starts
from our steady state's pressures and settles for HOPSAN_SETTLE_S before the same input steps. Only Hopsan's
command-line runner is used (its results exported as CSV); no Hopsan code is used or copied.

Steps: each at the largest step of STEPS_S with < 1 bar error on every pressure against its own reference: ours
against the stiff scipy reference (Radau, rtol 1e-9) of the step test; Hopsan against itself at a step 10x smaller.
Speed: the real-time factor of each at that step, pinned to one core (``--cpu``), median of ``--runs`` runs: ours the
compiled run of the scenario (compile and warm-up outside the timing); Hopsan hopsancli's own simulation time.

Run:  python benchmarks/peer_hopsan.py [--hopsancli PATH] [--cpu N] [--runs N] [--out JSON] [--figure PNG]
      (or env HOPSAN_CLI=PATH; without either, ours alone is run and the JSON says Hopsan was skipped)
Writes benchmarks/results/peer_hopsan.json and docs/figures/peer_hopsan.png. Nothing is asserted.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
from _results import write_json  # noqa: E402  (benchmarks/_results.py, beside this script)

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import (
    STEP_EVENTS,
    STEP_P_BACK0_BAR,
    STEP_SPEED_RPM,
    STEP_T_END_S,
    Scenario,
    run_fixed,
    run_reference,
    step_scenario,
    step_test,
)
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).with_name("results") / "peer_hopsan.json"
FIGURE = ROOT / "docs" / "figures" / "peer_hopsan.png"
CIRCUIT_SET, FLUID_SET = "hopsan_ls_peer", "hopsan_peer_oil"
STEPS_S = (1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5)  # candidate steps, largest first (each divides the event times)
RECORD_DT_S = 1e-3  # comparison grid: every step in STEPS_S divides it
ERROR_LIMIT_BAR = 1.0  # issue 22: the step each needs for < 1 bar against its own reference
HOPSAN_HOLD_S = 5.0  # a steady state of Hopsan: its inputs held this long (its slowest pole: the load volume)
HOPSAN_SETTLE_S = 1.0  # Hopsan starts from our steady pressures, its regulator state from rest: settle before the steps
SETTLE_BAND_BAR = 1.0  # settled: within 1 bar of the segment's final value (the error limit above)
STEADY_WINDOW_S = 0.01  # a segment's steady value: mean over its last 10 ms

# Hopsan example 'Load Sensing System' (Hopsan/hopsan, Models/Example Models/Load Sensing System.hmf, commit
# 0c3995ee4): the regulator values of its HydraulicPressureControlledPump, its relief valve's dynamics and leakage
# coefficients, its volumes' wave damping. The pump's nominal speed 125 rad/s is the component's own (its q_max
# is "nominal maximal flow at 125 rad/s", HydraulicPressureControlledPump.hpp in the same repository).
HOPSAN_EXAMPLE = {
    "pump": {"l_p": 7e7, "r_p": 1e9, "omega_p1": 200.0, "C_lp": 1e-12, "tao_v": 0.001, "t_p": 0.0015, "t_m": 0.0012},
    "relief": {"tao": 0.01, "p_h": 5e5, "k_cs": 1e-8, "k_cf": 1e-8, "q_nom": 0.01},
    "volume_alpha": 0.1,
    "tank_p_Pa": 1e5,
}
HOPSAN_PUMP_NOMINAL_SPEED_RAD_S = 125.0
DIAGNOSTIC_R_P = 1e6  # r_p 1000x below the example's: a droop of 0.014 bar at 85 l/min instead of 14 bar


# ----------------------------------------------------------------------------------------------------- ours
def our_circuit() -> Circuit:
    return Circuit.from_sets(circuit=CIRCUIT_SET, fluid=FLUID_SET)


def our_run(circ: Circuit, dt: float):
    """(t [s], p_D, p_L [Pa], Q_valve, Q_pump [m3/s], wall [s]) of our fixed-step run of the step scenario."""
    sc = step_scenario(circ)
    t, X, A, wall = run_fixed(circ, sc, dt, record_dt_s=RECORD_DT_S)
    return t, X[:, K.X_PD], X[:, K.X_PL], A[:, K.AUX_Q_VALVE], A[:, K.AUX_Q_PUMP], wall


def timing_scenario(circ: Circuit) -> Scenario:
    """The step scenario behind a hold of HOPSAN_SETTLE_S at its first inputs: the same simulated time and inputs
    as Hopsan's runs, for the timing."""
    sc = step_scenario(circ)
    starts = np.concatenate(([0.0], HOPSAN_SETTLE_S + sc.t_starts[1:]))
    ends = np.append(starts[1:], HOPSAN_SETTLE_S + STEP_T_END_S)
    return Scenario(sc.x0, sc.omega_rad_s, starts, ends, sc.u_rows)


def our_wall(circ: Circuit, dt: float) -> float:
    """Wall time [s] of our compiled solver on :func:`timing_scenario` at step dt: one ``kernel.circuit_advance``
    call per input segment, nothing recorded (as Hopsan's timed runs log nothing); compiled beforehand."""
    sc = timing_scenario(circ)
    p, tab = circ.kernel_args()
    x, acc = sc.x0.copy(), circ.new_acc()
    wall = 0.0
    for t0, t1, u in zip(sc.t_starts, sc.t_ends, sc.u_rows):
        n = int(round((t1 - t0) / dt))
        w0 = time.perf_counter()
        K.circuit_advance(x, p, tab, sc.omega_rad_s, u, dt, n, acc)
        wall += time.perf_counter() - w0
    circ.check_status(x, acc, 0.0, dt)
    return wall


def our_steady(circ: Circuit) -> list[dict]:
    """Our algebraic steady state (Newton on the circuit equations) at each input segment of the step scenario."""
    sc = step_scenario(circ)
    out, x = [], sc.x0
    for u in sc.u_rows:
        x = circ.solve_steady(u, sc.omega_rad_s, x0=x)
        aux = circ.outputs(x, sc.omega_rad_s, u)
        out.append(
            {
                "p_D_bar": x[K.X_PD] / BAR_PA,
                "p_L_bar": x[K.X_PL] / BAR_PA,
                "q_valve_l_min": aux[K.AUX_Q_VALVE] / L_MIN_M3_S,
                "q_pump_l_min": aux[K.AUX_Q_PUMP] / L_MIN_M3_S,
            }
        )
    return out


def our_reference(circ: Circuit, t: np.ndarray):
    sc = step_scenario(circ)
    X, A = run_reference(circ, sc, t)
    return X[:, K.X_PD], X[:, K.X_PL], A[:, K.AUX_Q_VALVE], A[:, K.AUX_Q_PUMP]


# ----------------------------------------------------------------------------------------------------- Hopsan
def _comp(typename: str, name: str, params: dict) -> str:
    ps = "".join(
        f'<parameter name={quoteattr(k)} value={quoteattr(repr(float(v)))} type="double" unit=""/>'
        for k, v in params.items()
    )
    return f"<component typename={quoteattr(typename)} name={quoteattr(name)}><parameters>{ps}</parameters></component>"


def hopsan_model(circ: Circuit, ts: float, hold: int | None = None, pump_overrides: dict | None = None) -> str:
    """The peer model as Hopsan model-file XML (hmf 0.4) for the step scenario with its settle time in front; with
    ``hold`` = i, the inputs of the scenario's segment i from t = 0 on, for HOPSAN_HOLD_S (a steady state)."""
    sc = step_scenario(circ)
    c, fl = circ.circuit, circ.fluid
    x0, u0 = sc.x0, sc.u_rows[0]
    omega = STEP_SPEED_RPM * RPM_RAD_S
    q_max_nominal = circ.pump.displacement_max_m3_rev / (2 * math.pi) * HOPSAN_PUMP_NOMINAL_SPEED_RAD_S
    beta = fl.bulk_modulus_liquid_Pa
    T0 = HOPSAN_SETTLE_S
    never = 1e9  # a step time after the end of any run

    def when(t_event):  # the time of an event in this model
        if hold is None:
            return T0 + t_event
        return 0.0 if t_event <= [e[0] for e in STEP_EVENTS][hold - 1] and hold > 0 else never

    ev = {what: (t, v) for t, what, v in STEP_EVENTS if what == "valve_factor"}
    p_steps = [(t, v) for t, what, v in STEP_EVENTS if what == "p_load"]
    a0 = float(u0[K.U_VALVE_AREA])
    t_v, f_v = ev["valve_factor"]
    ex = HOPSAN_EXAMPLE
    comps = [
        _comp("HydraulicTankC", "tank_in", {"p": ex["tank_p_Pa"]}),
        _comp("HydraulicTankC", "tank_relief", {"p": ex["tank_p_Pa"]}),
        _comp(
            "HydraulicPressureControlledPump",
            "pump",
            {
                "p_dif#Value": c.margin_setting_Pa,
                "omega_p#Value": omega,
                "q_max#Value": q_max_nominal,
                **{f"{k}#Value": v for k, v in {**ex["pump"], **(pump_overrides or {})}.items()},
                "q_min": 0.0,
            },
        ),
        _comp(
            "HydraulicVolumeMultiPort",
            "vol_delivery",
            {
                "V#Value": c.delivery_volume_m3,
                "Beta_e#Value": beta,
                "alpha#Value": ex["volume_alpha"],
                "P1#Pressure": x0[K.X_PD],
            },
        ),
        _comp(
            "HydraulicPressureReliefValve",
            "relief",
            {
                "p_max#Value": c.pc_setting_Pa,
                "tao#Value": ex["relief"]["tao"],
                "p_h#Value": ex["relief"]["p_h"],
                "k_cs": ex["relief"]["k_cs"],
                "k_cf": ex["relief"]["k_cf"],
                "q_nom": ex["relief"]["q_nom"],
            },
        ),
        _comp(
            "HydraulicTurbulentOrifice",
            "valve",
            {"C_q#Value": c.discharge_coefficient_1, "rho#Value": fl.density_kg_m3},
        ),
        _comp("SignalStep", "valve_area", {"y_0#Value": a0, "y_A#Value": a0 * (f_v - 1.0), "t_step#Value": when(t_v)}),
        _comp(
            "HydraulicVolumeMultiPort",
            "vol_load",
            {
                "V#Value": c.load_volume_m3,
                "Beta_e#Value": beta,
                "alpha#Value": ex["volume_alpha"],
                "P1#Pressure": x0[K.X_PL],
            },
        ),
        _comp(
            "HydraulicTurbulentOrifice",
            "restriction",
            {"A#Value": float(u0[K.U_A_LOAD]), "C_q#Value": c.discharge_coefficient_1, "rho#Value": fl.density_kg_m3},
        ),
        _comp("HydraulicPressureSourceC", "back_pressure", {}),
        _comp(
            "SignalStep",
            "p_back_1",
            {
                "y_0#Value": STEP_P_BACK0_BAR * BAR_PA,
                "y_A#Value": p_steps[0][1] * BAR_PA,
                "t_step#Value": when(p_steps[0][0]),
            },
        ),
        _comp(
            "SignalStep",
            "p_back_2",
            {"y_0#Value": 0.0, "y_A#Value": p_steps[1][1] * BAR_PA, "t_step#Value": when(p_steps[1][0])},
        ),
        _comp("SignalAdd", "p_back", {}),
        _comp(
            "HydraulicTurbulentOrifice",
            "ls_orifice",
            {"A#Value": c.ls_orifice_area_m2, "C_q#Value": c.discharge_coefficient_1, "rho#Value": fl.density_kg_m3},
        ),
        _comp(
            "HydraulicVolumeMultiPort",
            "vol_ls",
            {
                "V#Value": c.ls_volume_m3,
                "Beta_e#Value": beta,
                "alpha#Value": ex["volume_alpha"],
                "P1#Pressure": x0[K.X_PLS],
            },
        ),
    ]
    links = [
        ("tank_in", "P1", "pump", "P1"),
        ("pump", "P2", "vol_delivery", "P1"),
        ("relief", "P1", "vol_delivery", "P1"),
        ("relief", "P2", "tank_relief", "P1"),
        ("valve", "P1", "vol_delivery", "P1"),
        ("valve", "P2", "vol_load", "P1"),
        ("valve_area", "out", "valve", "A"),
        ("restriction", "P1", "vol_load", "P1"),
        ("restriction", "P2", "back_pressure", "P1"),
        ("p_back_1", "out", "p_back", "in1"),
        ("p_back_2", "out", "p_back", "in2"),
        ("p_back", "out", "back_pressure", "p"),
        ("ls_orifice", "P1", "vol_load", "P1"),
        ("ls_orifice", "P2", "vol_ls", "P1"),
        ("pump", "PREF", "vol_ls", "P1"),
    ]
    conns = "".join(
        f"<connect startcomponent={quoteattr(a)} startport={quoteattr(b)} endcomponent={quoteattr(cc)} "
        f"endport={quoteattr(d)}/>"
        for a, b, cc, d in links
    )
    stop = T0 + STEP_T_END_S if hold is None else HOPSAN_HOLD_S
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<hopsanmodelfile hmfversion="0.4" hopsanguiversion="0.6.9" hopsancoreversion="0.6.9">'
        '<system typename="Subsystem" name="peer_ls">'
        f'<simulationtime start="0" timestep="{ts!r}" stop="{stop!r}" inherit_timestep="true"/>'
        f'<simulationlogsettings numsamples="{int(round(stop / RECORD_DT_S)) + 1}" starttime="0"/>'
        f"<parameters/><objects>{''.join(comps)}</objects><connections>{conns}</connections>"
        "</system></hopsanmodelfile>\n"
    )


HOPSAN_SIGNALS = {  # our name -> (component, port, variable) in Hopsan's exported results
    "p_D": ("valve", "P1", "Pressure"),  # the multi-port volumes' ports are not logged: the nodes at the orifice
    "p_L": ("valve", "P2", "Pressure"),
    "p_LS": ("pump", "PREF", "Pressure"),
    "q_valve": ("valve", "P1", "Flow"),
    "q_pump": ("pump", "P2", "Flow"),
}
# (the pressure nodes of Hopsan's model: delivery, load and LS; ours has two more inside the pump's controller)


def hopsan_run(
    cli: str,
    circ: Circuit,
    ts: float,
    cpu: int,
    work: Path,
    nlog: int | None = None,
    keep=True,
    hold=None,
    pump_overrides: dict | None = None,
):
    """Run hopsancli on the peer model at step ts, pinned to ``cpu``. Returns (signals dict on the comparison grid
    from the first step on (t shifted by the settle time), hopsancli's own simulation time [s]); with ``hold`` (see
    :func:`hopsan_model`) the signals are the final values and those 0.5 s before."""
    model = work / f"peer_ls_{ts:.0e}.hmf"
    model.write_text(hopsan_model(circ, ts, hold, pump_overrides))
    stop = HOPSAN_SETTLE_S + STEP_T_END_S if hold is None else HOPSAN_HOLD_S
    n = int(round(stop / RECORD_DT_S)) + 1 if nlog is None else nlog
    res = work / f"peer_ls_{ts:.0e}.csv"
    cmd = ["taskset", "-c", str(cpu), cli, "-m", str(model), "-s", f"0,{ts!r},{stop!r}", "-l", str(n)]
    if keep:
        cmd += ["--resultsFullCSV", str(res), "--resultsCSVSort", "cols"]
    r = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
    out = r.stdout + r.stderr
    sim = [ln.split(":", 1)[1] for ln in out.splitlines() if ln.startswith("SimulationTime:")]
    if r.returncode != 0 or not sim:
        raise RuntimeError(f"hopsancli failed ({r.returncode}): {out.strip()[-800:]}")
    sim_s = float(sim[-1].strip().split()[0])
    if not keep:
        return None, sim_s
    with res.open() as f:
        rows = list(csv.reader(f))
    head = [h.strip() for h in rows[0]]  # rows 0-2: full names, aliases, units (hopsancli --resultsCSVSort cols)
    data = np.array([[float(v) for v in r_] for r_ in rows[3:] if r_], float)
    if len(head) != data.shape[1]:  # header lines of another layout: name the columns found
        raise RuntimeError(f"unexpected CSV layout in {res.name}: {head[:6]}")

    def col(comp, port, var):
        for j, h in enumerate(head):
            if h == f"{comp}#{port}#{var}":
                return data[:, j]
        raise RuntimeError(f"no column {comp}#{port}#{var} in {res.name}: {head}")

    tcol = next(j for j, h in enumerate(head) if h.lower().startswith("time"))
    if hold is not None:
        sign = {"q_valve": -1.0}
        return {
            k: (
                sign.get(k, 1.0) * float(np.interp(stop - 0.5, data[:, tcol], col(*sp))),
                sign.get(k, 1.0) * float(col(*sp)[-1]),
            )
            for k, sp in HOPSAN_SIGNALS.items()
        }, sim_s
    t_h = data[:, tcol] - HOPSAN_SETTLE_S
    grid = np.arange(int(round(STEP_T_END_S / RECORD_DT_S)) + 1) * RECORD_DT_S
    sig = {"t": grid}
    for k, spec in HOPSAN_SIGNALS.items():
        v = col(*spec)
        sig[k] = np.interp(grid, t_h, v)
    sig["q_valve"] = -sig["q_valve"]  # Hopsan counts a port's flow out of the component: the sign of ours
    flip = {"q_valve": -1.0}
    sig["_settle"] = {  # each signal 0.1 s before the first step and at it: the settle hold's end
        k: (
            flip.get(k, 1.0) * float(np.interp(-0.1, t_h, col(*sp))),
            flip.get(k, 1.0) * float(np.interp(0.0, t_h, col(*sp))),
        )
        for k, sp in HOPSAN_SIGNALS.items()
    }
    return sig, sim_s


# ----------------------------------------------------------------------------------------------------- comparison
def segments():
    t = [0.0] + [e[0] for e in STEP_EVENTS] + [STEP_T_END_S]
    return list(zip(t[:-1], t[1:]))


def characterise(t: np.ndarray, s: dict) -> list[dict]:
    """Per input segment: end values (mean over its last STEADY_WINDOW_S) of p_D, p_L [bar], flows [l/min];
    after each step: the largest and smallest p_D and p_L in the segment, the overshoot beyond the end value in the
    direction of the step [bar] and the settling time [s] (the last time outside SETTLE_BAND_BAR of the end value;
    the segment's length when it does not settle)."""
    out = []
    for i, (a, b) in enumerate(segments()):
        m = (t > a + 1e-9) & (t <= b + 1e-9)
        w = m & (t > b - STEADY_WINDOW_S)
        seg = {"t_start_s": a, "t_end_s": b}
        for k, sc in (("p_D", BAR_PA), ("p_L", BAR_PA), ("q_valve", L_MIN_M3_S), ("q_pump", L_MIN_M3_S)):
            unit = "bar" if k.startswith("p") else "l_min"
            seg[f"{k}_end_{unit}"] = float(np.mean(s[k][w]) / sc)
        if i > 0:
            for k in ("p_D", "p_L"):
                v = s[k][m] / BAR_PA
                fin = seg[f"{k}_end_bar"]
                d = 1.0 if fin >= out[-1][f"{k}_end_bar"] else -1.0  # direction of the step
                seg[f"{k}_max_bar"] = float(np.max(v))
                seg[f"{k}_min_bar"] = float(np.min(v))
                seg[f"{k}_overshoot_bar"] = float(max(0.0, np.max(d * (v - fin))))  # beyond the final value
                outside = np.flatnonzero(np.abs(v - fin) > SETTLE_BAND_BAR)
                seg[f"{k}_settling_s"] = float(t[m][outside[-1]] - a) if len(outside) else 0.0
        out.append(seg)
    return out


def figure(path: Path, ours: dict, hops: dict | None, note: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    t = ours["t"]
    for k, ls in (("p_D", "-"), ("p_L", "--")):
        ax[0].plot(t, ours[k] / BAR_PA, "C0" + ls, label=f"ours {k}")
        if hops is not None:
            ax[0].plot(hops["t"], hops[k] / BAR_PA, "C1" + ls, label=f"Hopsan {k}")
    for k, ls in (("q_pump", "-"), ("q_valve", "--")):
        ax[1].plot(t, ours[k] / L_MIN_M3_S, "C0" + ls, label=f"ours {k}")
        if hops is not None:
            ax[1].plot(hops["t"], hops[k] / L_MIN_M3_S, "C1" + ls, label=f"Hopsan {k}")
    ax[0].set_ylabel("pressure [bar]")
    ax[1].set_ylabel("flow [l/min]")
    ax[1].set_xlabel("time [s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8, ncol=2)
    ax[0].set_title(note, fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    print(f"written {path}")


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hopsancli", default=os.environ.get("HOPSAN_CLI"), help="hopsancli binary (or env HOPSAN_CLI)")
    ap.add_argument("--cpu", type=int, default=None, help="core to pin both to (default: the first allowed)")
    ap.add_argument("--runs", type=int, default=7, help="timed runs of each (median)")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--figure", type=Path, default=FIGURE)
    a = ap.parse_args()
    cpu = a.cpu if a.cpu is not None else sorted(os.sched_getaffinity(0))[0]
    os.sched_setaffinity(0, {cpu})
    circ = our_circuit()

    # ours: the largest step with < 1 bar on every pressure node against the stiff reference (the step test's own
    # measure, mobilecosim.hydraulics.steptest.step_test)
    t_ref = np.arange(int(round(STEP_T_END_S / RECORD_DT_S)) + 1) * RECORD_DT_S
    pD, pL, qv, qp = our_reference(circ, t_ref)
    ref = {"t": t_ref, "p_D": pD, "p_L": pL, "q_valve": qv, "q_pump": qp}
    our_err, our_dt, cache = {}, None, {}
    for dt in STEPS_S:
        our_err[dt] = step_test(circ, dt_s=dt, reference_cache=cache)["max_pressure_error_bar"]
        if our_err[dt] < ERROR_LIMIT_BAR:
            our_dt = dt
            break
    if our_dt is None:
        raise SystemExit(f"ours: no step of {STEPS_S} meets {ERROR_LIMIT_BAR} bar: {our_err}")
    t, pD, pL, qv, qp, _ = our_run(circ, our_dt)
    ours = {"t": t, "p_D": pD, "p_L": pL, "q_valve": qv, "q_pump": qp}
    sim_total = HOPSAN_SETTLE_S + STEP_T_END_S  # the simulated time of every timed run, ours and Hopsan's

    def speed(walls, dt):
        med = statistics.median(walls)
        return {
            "dt_s": dt,
            "simulated_s": sim_total,
            "wall_s_runs": walls,
            "median_wall_s": med,
            "rtf": sim_total / med,
            "us_per_step": med / (sim_total / dt) * 1e6,
            "rtf_best_run": sim_total / min(walls),  # the run least disturbed by the machine's other jobs
        }

    doc = {
        "benchmark": "peer case vs Hopsan (docs/peer_hopsan.md), one core",
        "cpu": platform.processor() or platform.machine(),
        "pinned_cpu": cpu,
        "load_average_1min_start": os.getloadavg()[0],
        "circuit_set": CIRCUIT_SET,
        "fluid_set": FLUID_SET,
        "pump_set": circ.pump.name,
        "ours": {
            "step_errors_bar": {repr(k): v for k, v in our_err.items()},
            "dt_s": our_dt,
            "steady": our_steady(circ),
            "segments": characterise(ours["t"], ours),
            "reference_segments": characterise(t_ref, ref),
        },
    }
    hops = None
    if not a.hopsancli:
        our_wall(circ, our_dt)  # loads circuit_advance from numba's cache: outside the timing
        doc["ours"]["speed"] = speed([our_wall(circ, our_dt) for _ in range(a.runs)], our_dt)
        doc["hopsan"] = None
        doc["hopsan_note"] = "Hopsan skipped: give --hopsancli or HOPSAN_CLI"
        note = f"ours at {our_dt:g} s (RTF {doc['ours']['speed']['rtf']:.0f})"
    else:
        with tempfile.TemporaryDirectory(prefix="peer_hopsan_") as wd:
            work = Path(wd)
            h_err, h_dt = {}, None
            for ts in STEPS_S:
                fine, _ = hopsan_run(a.hopsancli, circ, ts / 10, cpu, work)
                coarse, _ = hopsan_run(a.hopsancli, circ, ts, cpu, work)
                h_err[ts] = {k: float(np.max(np.abs(coarse[k] - fine[k])) / BAR_PA) for k in ("p_D", "p_L", "p_LS")}
                if max(h_err[ts].values()) < ERROR_LIMIT_BAR:
                    h_dt, hops, hops_fine = ts, coarse, fine
                    break
            if h_dt is None:
                raise SystemExit(f"Hopsan: no step of {STEPS_S} meets {ERROR_LIMIT_BAR} bar: {h_err}")
            steady, steady_no_droop = [], []
            for i in range(len(STEP_EVENTS) + 1):
                # diagnostic of the steady difference (docs/peer_hopsan.md), not the peer case: the example's pump
                # with its static characteristic r_p (its regulator's droop, Pa per m3/s) made negligible
                v, _ = hopsan_run(a.hopsancli, circ, h_dt, cpu, work, hold=i, pump_overrides={"r_p": DIAGNOSTIC_R_P})
                steady_no_droop.append(
                    {
                        "p_D_bar": v["p_D"][1] / BAR_PA,
                        "p_L_bar": v["p_L"][1] / BAR_PA,
                        "q_valve_l_min": v["q_valve"][1] / L_MIN_M3_S,
                    }
                )
                v, _ = hopsan_run(a.hopsancli, circ, h_dt, cpu, work, hold=i)
                steady.append(
                    {
                        "p_D_bar": v["p_D"][1] / BAR_PA,
                        "p_L_bar": v["p_L"][1] / BAR_PA,
                        "q_valve_l_min": v["q_valve"][1] / L_MIN_M3_S,
                        "q_pump_l_min": v["q_pump"][1] / L_MIN_M3_S,
                        "p_D_change_last_0.5s_bar": (v["p_D"][1] - v["p_D"][0]) / BAR_PA,
                    }
                )
            # timing, ours and Hopsan's runs alternated (the machine's load moves); Hopsan logging two samples only
            # (as the peer's bench.sh), its own simulation time
            our_wall(circ, our_dt)  # loads circuit_advance from numba's cache: outside the timing
            walls, sims = [], []
            for _ in range(a.runs):
                walls.append(our_wall(circ, our_dt))
                sims.append(hopsan_run(a.hopsancli, circ, h_dt, cpu, work, nlog=2, keep=False)[1])
        doc["ours"]["speed"] = speed(walls, our_dt)
        doc["hopsan"] = {
            "step_errors_bar": {repr(k): v for k, v in h_err.items()},
            "dt_s": h_dt,
            "speed": speed(sims, h_dt),
            "settle_check": hops["_settle"],
            "steady": steady,
            "steady_diagnostic_r_p": DIAGNOSTIC_R_P,
            "steady_with_diagnostic_r_p": steady_no_droop,
            "segments": characterise(hops["t"], hops),
            "fine_segments": characterise(hops_fine["t"], hops_fine),
        }
        doc["steady_difference_pct"] = [
            {k: 100.0 * (o[k] - h[k]) / h[k] for k in ("p_D_bar", "p_L_bar", "q_valve_l_min", "q_pump_l_min")}
            for o, h in zip(doc["ours"]["steady"], steady)
        ]
        doc["steady_difference_to_diagnostic_pct"] = [
            {k: 100.0 * (o[k] - h[k]) / h[k] for k in ("p_D_bar", "p_L_bar", "q_valve_l_min")}
            for o, h in zip(doc["ours"]["steady"], steady_no_droop)
        ]
        doc["speed_ratio_ours_over_hopsan"] = doc["ours"]["speed"]["rtf"] / doc["hopsan"]["speed"]["rtf"]
        doc["speed_ratio_best_runs"] = doc["ours"]["speed"]["rtf_best_run"] / doc["hopsan"]["speed"]["rtf_best_run"]
        note = (
            f"ours at {our_dt:g} s (RTF {doc['ours']['speed']['rtf']:.0f}), "
            f"Hopsan at {h_dt:g} s (RTF {doc['hopsan']['speed']['rtf']:.0f})"
        )
    doc["load_average_1min_end"] = os.getloadavg()[0]
    print(note)
    for name in ("ours", "hopsan"):
        if doc.get(name):
            for seg in doc[name]["steady"] + doc[name]["segments"]:
                print(name, {k: round(v, 4) for k, v in seg.items()})
    write_json(doc, a.out)
    figure(a.figure, ours, hops, note)
    return doc


if __name__ == "__main__":
    main()
