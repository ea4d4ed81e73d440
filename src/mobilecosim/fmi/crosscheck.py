"""Exported FMUs in external masters against the native coupled run (validation of the FMI export).

- :func:`libcosim_run`: the engine, circuit, governor and shaft FMUs connected in libcosim (the Open Simulation
  Platform's co-simulation master, through libcosimpy) at the macro step, driven by a scenario's profiles;
- :func:`fmpy_single`: one FMU in FMPy's own master, its inputs the native run's recorded inputs, against the
  native component's outputs;
- :func:`compare`: mean speed, fuel, pump torque and delivery pressure of two runs.

libcosim's fixed-step algorithm steps all FMUs over [t_k, t_k + h] with the outputs exchanged at t_k (Jacobi):
each coupling then lags one exchange step behind the native master, which evaluates governor, engine, circuit and
shaft in sequence within the tick. The differences :func:`compare` reports come from that lag.

Why this ships with the package: no CLI command calls it; it is the validation of the FMI export that the FMI
tests and ``benchmarks/fmi.py`` run, shipped so that a user can repeat it against their own FMPy and libcosim
installation (the ``fmi`` extra) before putting the exported FMUs into another master (docs/fmi.md, "Validation").
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from mobilecosim.cosim import kernel as CK
from mobilecosim.hydraulics import kernel as HK
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

NS = 1_000_000_000  # libcosim time unit [ns per s]


def export_set(system, folder) -> dict[str, Path]:
    """Export the engine, circuit, governor and shaft FMUs of ``system`` into ``folder``."""
    from mobilecosim.errors import InputError
    from mobilecosim.fmi.export import export_fmu

    if system.pump_drive_ratio != 1.0:  # the four FMUs share one shaft speed: no gear between engine and pump
        raise InputError(
            f"driveline pump_drive_ratio_1 = {system.pump_drive_ratio:g}: the four-FMU cross-check "
            f"connects the pump to the engine shaft directly; it needs pump_drive_ratio_1 = 1"
        )
    folder = Path(folder)
    return {k: export_fmu(k, folder / f"{k}.fmu", system=system) for k in ("engine", "circuit", "governor", "shaft")}


def _profile_fn(sc, field, scale):
    pts = sc.profile(field)
    t, v = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1] * scale)
    return lambda tt: float(CK.interp_profile(t, v, t.size, tt))


def libcosim_run(system, sc, fmus: dict[str, Path], *, record: bool = True, work_coupling: bool = False) -> dict:
    """Run scenario ``sc`` (flow-demand or valve-opening profile, load pressure, target speed) with the four FMUs
    in libcosim, from the same start as the native run. Returns the recorded signals per step (``record``) and
    the wall time of the co-simulation loop [s]. ``work_coupling``: engine and pump pass their cumulative shaft
    work to the shaft instead of their mean torques (energy-conserving under the exchange lag)."""
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    st = system.scenario_start(sc)
    h = system.h
    n_steps = int(round(sc.duration_s / h))
    ex = CosimExecution.from_step_size(int(round(h * NS)))
    idx, vr = {}, {}
    for k, p in fmus.items():
        idx[k] = ex.add_local_slave(CosimLocalSlave(fmu_path=str(p), instance_name=k))
        vr[k] = {v.name: v.valueReference for v in read_model_description(str(p)).modelVariables}

    def connect(a, av, b, bv):
        if ex.connect_real_variables(idx[a], vr[a][av], idx[b], vr[b][bv]) != 0:
            raise RuntimeError(f"libcosim: cannot connect {a}.{av} -> {b}.{bv}")

    for k in ("engine", "circuit", "governor"):
        connect("shaft", "omega_rad_s", k, "omega_rad_s")
    connect("governor", "rack_1", "engine", "rack_1")
    if work_coupling:
        connect("engine", "brake_work_J", "shaft", "engine_work_J")
        connect("circuit", "shaft_work_J", "shaft", "pump_work_J")
    else:
        connect("engine", "brake_torque_Nm", "shaft", "engine_torque_Nm")
        connect("circuit", "pump_torque_Nm", "shaft", "pump_torque_Nm")
    t_pump0 = system.circuit.outputs(st.x0, st.omega0, st.u0)[HK.AUX_TORQUE]
    target = _profile_fn(sc, "target_speed_rpm", RPM_RAD_S)
    p_load = _profile_fn(sc, "load_pressure_bar", BAR_PA)
    t_ext = _profile_fn(sc, "external_torque_Nm", 1.0)
    if sc.valve_opening_1 is not None:
        valve_var, valve = "valve_opening_1", _profile_fn(sc, "valve_opening_1", 1.0)
    else:
        valve_var, valve = "flow_demand_m3_s", _profile_fn(sc, "flow_demand_l_min", L_MIN_M3_S)
    init = {
        ("engine", "start_omega_rad_s"): st.omega0,
        ("engine", "start_torque_Nm"): t_pump0 + t_ext(0.0),
        ("governor", "start_rack_1"): st.rack0,
        ("governor", "start_omega_rad_s"): st.omega0,
        ("governor", "omega_target_rad_s"): target(0.0),
        ("shaft", "start_omega_rad_s"): st.omega_start,
        ("shaft", "external_torque_Nm"): t_ext(0.0),
        ("circuit", "omega_rad_s"): st.omega0,
        ("circuit", valve_var): valve(0.0),
        ("circuit", "p_load_Pa"): p_load(0.0),
        ("circuit", "start_omega_rad_s"): st.omega0,
        ("engine", "omega_rad_s"): st.omega0,
        ("governor", "omega_rad_s"): st.omega0,
    }
    for (k, n), v in init.items():
        ex.real_initial_value(idx[k], vr[k][n], float(v))
    ex.boolean_initial_value(idx["circuit"], vr["circuit"]["valve_from_flow_demand"], sc.valve_opening_1 is None)
    ex.boolean_initial_value(idx["shaft"], vr["shaft"]["work_inputs"], work_coupling)
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    inputs = [
        ("governor", "omega_target_rad_s", target),
        ("circuit", valve_var, valve),
        ("circuit", "p_load_Pa", p_load),
        ("shaft", "external_torque_Nm", t_ext),
    ]
    held = {(k, n): fn(0.0) for k, n, fn in inputs}

    def apply_inputs(t):
        """Override the scenario inputs that changed at time t (held between changes)."""
        for k, n, fn in inputs:
            v = fn(t)
            if v != held[(k, n)]:
                man.slave_real_values(idx[k], [vr[k][n]], [v])
                held[(k, n)] = v

    watch = {
        "speed_rad_s": ("shaft", "omega_rad_s"),
        "engine_torque_Nm": ("engine", "brake_torque_Nm"),
        "engine_work_J": ("engine", "brake_work_J"),
        "kinetic_energy_J": ("shaft", "kinetic_energy_J"),
        "fuel_injected_kg": ("engine", "fuel_injected_kg"),
        "pump_torque_Nm": ("circuit", "pump_torque_Nm"),
        "p_delivery_Pa": ("circuit", "p_delivery_Pa"),
        "rack_1": ("governor", "rack_1"),
    }
    rec = {k: np.empty(n_steps + 1) for k in watch}

    def read(i):
        for name, (k, n) in watch.items():
            rec[name][i] = obs.last_real_values(idx[k], [vr[k][n]])[0]

    # the step-wise loop (recording) and the segment loop (timing: no Python between breakpoints)
    breaks = sorted(
        {
            float(t)
            for f in (
                "target_speed_rpm",
                "load_pressure_bar",
                "external_torque_Nm",
                "valve_opening_1" if sc.valve_opening_1 is not None else "flow_demand_l_min",
            )
            for t in sc.profile(f)[:, 0]
            if 0.0 < t < sc.duration_s
        }
    )
    if not record:
        # initialization (FMU instances, steady starts) happens at the first step: keep it out of the timing
        if not ex.step(1):
            raise RuntimeError("libcosim: first step failed")
    wall0 = time.perf_counter()
    if record:
        for i in range(n_steps):
            t = i * h
            apply_inputs(t)
            if not ex.step(1):
                raise RuntimeError(f"libcosim step failed at t={t:.4f} s")
            read(i + 1)
        # the start values (libcosim's observer has values only after a step)
        for name in rec:
            rec[name][0] = 0.0
        rec["speed_rad_s"][0], rec["p_delivery_Pa"][0], rec["rack_1"][0] = st.omega_start, st.x0[HK.X_PD], st.rack0
        rec["time_s"] = np.arange(n_steps + 1) * h
    else:
        t_done = 0.0
        for tb in [*breaks, sc.duration_s]:
            k_end = int(round(tb / h))
            if k_end > round(t_done / h) and not ex.simulate_until(k_end * int(round(h * NS))):
                raise RuntimeError(f"libcosim simulate_until({tb}) failed")
            t_done = k_end * h
            apply_inputs(t_done)
        read_last = {name: obs.last_real_values(idx[k], [vr[k][n]])[0] for name, (k, n) in watch.items()}
        rec = {k: np.array([v]) for k, v in read_last.items()}
    wall = time.perf_counter() - wall0
    # timed physical time: the whole run (record) or all but the untimed first step
    return {
        "rec": rec,
        "wall_s": wall,
        "n_steps": n_steps,
        "h_s": h,
        "timed_s": n_steps * h if record else (n_steps - 1) * h,
    }


def native_figures(ds) -> dict:
    """Mean speed [r/min], fuel [g], mean pump torque [N m], mean delivery pressure [bar] of a native run."""
    return {
        "mean_speed_rpm": float(ds.speed_rpm.mean()),
        "fuel_g": float(ds.engine_acc_fuel_injected_kg.values[-1] * 1e3),
        "mean_pump_torque_Nm": float(ds.pump_torque_Nm.mean()),
        "mean_p_delivery_bar": float(ds.p_delivery_bar.mean()),
    }


def coupling_power_error_pct(run: dict) -> float:
    """Work the shaft received from the engine beyond what the engine reports, in percent of the engine's brake
    work: sum T_e,k-1 (w_k - w_k-1) h over the run (the Jacobi lag: the shaft turns the torque of step k-1 through
    the angle of step k). Zero for the native master and for work coupling."""
    r = run["rec"]
    h = run["h_s"]
    te, w = r["engine_torque_Nm"][1:], r["speed_rad_s"]
    # the shaft's step k (w_k -> w_k+1) took the engine torque recorded at k (the mean over the engine's step k-1)
    extra = float(np.sum(te[:-1] * (w[1:-1] - w[:-2]) * h))
    return 100.0 * extra / float(r["engine_work_J"][-1])


def libcosim_figures(run: dict) -> dict:
    """The same figures from :func:`libcosim_run` (records at t_0 .. t_n; means over the ticks 0..n-1 as the
    native record, torques over the step that ends at each record)."""
    r = run["rec"]
    return {
        "mean_speed_rpm": float(np.mean(r["speed_rad_s"][:-1]) / RPM_RAD_S),
        "fuel_g": float(r["fuel_injected_kg"][-1] * 1e3),
        "mean_pump_torque_Nm": float(np.mean(r["pump_torque_Nm"][1:])),
        "mean_p_delivery_bar": float(np.mean(r["p_delivery_Pa"][:-1]) / BAR_PA),
    }


def compare(reference: dict, other: dict) -> dict:
    """Relative differences [%] of each figure (other - reference) / reference."""
    return {f"{k}_diff_pct": 100.0 * (other[k] - reference[k]) / reference[k] for k in reference}


def fmpy_single(kind: str, fmu: Path, ds, system) -> dict:
    """Run one FMU in FMPy's master with the native run's recorded inputs; max and mean relative difference of
    its main output against the native component (engine torque, pump torque, governor rack)."""
    from fmpy import simulate_fmu

    t = ds.time_s.values
    h = system.h
    n = t.size
    omega = ds.speed_rpm.values * RPM_RAD_S
    sc_json = ds.attrs["scenario"]
    from mobilecosim.cosim.scenario import Scenario

    sc = Scenario.model_validate_json(sc_json)
    st = system.scenario_start(sc)
    if kind == "engine":
        names, cols = ["omega_rad_s", "rack_1"], [omega, ds.rack_1.values]
        start = {
            "start_omega_rad_s": st.omega0,
            "start_torque_Nm": float(
                system.circuit.outputs(st.x0, st.omega0, st.u0)[HK.AUX_TORQUE] + ds.external_torque_Nm.values[0]
            ),
        }
        out, ref = "brake_torque_Nm", ds.engine_torque_Nm.values
    elif kind == "circuit":
        opening = _valve_area(system, sc, t) / system.circuit.circuit.valve_area_max_m2
        p_load = _profile_vec(sc, "load_pressure_bar", t) * BAR_PA
        names, cols = ["omega_rad_s", "valve_opening_1", "p_load_Pa"], [omega, opening, p_load]
        start = {"valve_from_flow_demand": False, "start_omega_rad_s": st.omega0}
        out, ref = "pump_torque_Nm", ds.pump_torque_Nm.values
    elif kind == "governor":
        names, cols = ["omega_rad_s", "omega_target_rad_s"], [omega, ds.target_speed_rpm.values * RPM_RAD_S]
        start = {"start_rack_1": st.rack0, "start_omega_rad_s": st.omega0}
        out, ref = "rack_1", ds.rack_1.values
    else:
        raise ValueError(kind)
    sig = np.zeros(n, dtype=[("time", np.float64)] + [(nm, np.float64) for nm in names])
    sig["time"] = t
    for nm, c in zip(names, cols):
        sig[nm] = c
    if kind == "circuit":
        start.update({"omega_rad_s": st.omega0, "valve_opening_1": float(cols[1][0]), "p_load_Pa": float(cols[2][0])})
    wall0 = time.perf_counter()
    res = simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=float(t[-1] + h),
        step_size=h,
        output_interval=h,
        input=sig,
        start_values=start,
        output=[out],
    )
    wall = time.perf_counter() - wall0
    got = res[out][1 : n + 1]  # output after the step that starts at t_k
    scale = max(float(np.max(np.abs(ref))), 1e-12)
    return {
        "kind": kind,
        "output": out,
        "max_abs_diff": float(np.max(np.abs(got - ref))),
        "max_diff_pct_of_range": 100.0 * float(np.max(np.abs(got - ref))) / scale,
        "mean_native": float(np.mean(ref)),
        "mean_fmu": float(np.mean(got)),
        "wall_s": wall,
    }


def _profile_vec(sc, field, t):
    fn = _profile_fn(sc, field, 1.0)
    return np.array([fn(x) for x in t])


def _valve_area(system, sc, t):
    if sc.valve_opening_1 is not None:
        return _profile_vec(sc, "valve_opening_1", t) * system.circuit.circuit.valve_area_max_m2
    q = _profile_vec(sc, "flow_demand_l_min", t) * L_MIN_M3_S
    return np.array([system.circuit.valve_area_for_flow(x) for x in q])


def realtime_ratio(wall_s: float, sim_s: float) -> float:
    """Compute time over physical time."""
    return wall_s / sim_s if sim_s > 0 else math.inf
