"""Step-test scenario of the circuit and the variable-step stiff reference (scipy ``solve_ivp``, Radau) on the
same equations, to measure the error of the fixed-step solvers; and the observed order of accuracy of each
fixed-step method on a smooth scenario.

Step test (load volume + restriction, speed held): steady start with a back pressure of 100 bar and the valve
passing STEP_FLOW0_SHARE of the pump's geometric full-displacement flow at 1500 r/min (100 l/min for the paper's
84 cm3/rev pump) at the nominal margin, then at 0.05 s the load pressure +80 bar, at 0.20 s the valve opening
halved, at 0.35 s the load pressure -120 bar; end at 0.50 s.

Order scenario (:func:`smooth_scenario`): the pump saturated at 1500 r/min (valve opened for 10 l/min more than
full displacement gives), so the swash plate stays on its maximum stop, the FC between its stops with its drain
edge open and the PC on its rest stop: every contact persists and no metering edge opens or closes, so the
right-hand side is smooth. The back pressure rises by 20 bar at t = 0; the fixed-step runs start from the
reference state at 10 ms (past the stiff initial layer of the input step) and run to 50 ms.

Why this ships with the package: ``mobilecosim hydraulics step-test`` runs :func:`step_test`, so that a user can
check the fixed-step solver against the stiff reference on their own machine and parameter set (docs/theory/
hydraulics.md, "Step test"); ``benchmarks/hydraulics.py`` and ``benchmarks/hopsan_compare.py`` report its errors
beside their timings, and the validation tests assert on it."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from mobilecosim.errors import InputError, SimulationError, check_range
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import EULER_PAPER_DT_S, Circuit
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

STEP_SPEED_RPM = 1500.0
STEP_P_BACK0_BAR = 100.0
STEP_FLOW0_SHARE = 100.0 / 126.0  # 100 l/min of the 126 l/min geometric flow of the paper's pump at 1500 r/min
STEP_EVENTS = ((0.05, "p_load", +80.0), (0.20, "valve_factor", 0.5), (0.35, "p_load", -120.0))
STEP_T_END_S = 0.50
RECORD_DT_S = 1.0e-4  # comparison grid (or the step, when larger)
REFERENCE_RTOL = 1e-9  # scipy Radau tolerances of the reference
ORDER_SPEED_RPM = 1500.0
ORDER_P_BACK_BAR = 100.0
ORDER_EXTRA_FLOW_L_MIN = 10.0  # valve opened for this much more than full displacement delivers (saturated)
ORDER_DP_BACK_BAR = 20.0
ORDER_T_START_S = 0.01
ORDER_T_END_S = 0.05
ORDER_RECORD_DT_S = 1.0e-3
ORDER_REFERENCE_RTOL = 1e-11
ORDER_REFERENCE_ATOL_FACTOR = 1e-4  # absolute tolerances 1e-4 of the step test's (1e-4 Pa on pressures)
# steps of the order fit per method: inside each method's asymptotic range on this scenario (explicit Euler needs
# steps below its stability limit of a few microseconds here)
ORDER_STEPS_S = {
    "rosenbrock_euler": (1e-4, 5e-5, 2.5e-5, 1.25e-5),
    "extrapolated": (1e-4, 5e-5, 2.5e-5, 1.25e-5),
    "ros2": (1e-4, 5e-5, 2.5e-5, 1.25e-5),
    "euler": (4e-6, 2e-6, 1e-6, 5e-7),
}
CLASSICAL_ORDER = {"rosenbrock_euler": 1, "extrapolated": 2, "ros2": 2, "euler": 1}
REFERENCE_ATOL = np.array([1.0, 1.0, 1.0, 1.0, 1e-10, 1e-8, 1e-12, 1e-9, 1e-12, 1e-9, 1.0])  # per state


@dataclass
class Scenario:
    """Piecewise-constant inputs: u_rows[i] holds from t_starts[i] to t_ends[i] [s]."""

    x0: np.ndarray
    omega_rad_s: float
    t_starts: np.ndarray
    t_ends: np.ndarray
    u_rows: np.ndarray


def step_scenario(circuit: Circuit, t_end_s: float = STEP_T_END_S) -> Scenario:
    """The step-test scenario (module docstring), truncated at ``t_end_s``, starting from its steady state."""
    omega = STEP_SPEED_RPM * RPM_RAD_S
    q0 = STEP_FLOW0_SHARE * circuit.pump.displacement_max_m3_rev * STEP_SPEED_RPM / 60.0
    x0, u0 = circuit.initial_state(STEP_P_BACK0_BAR * BAR_PA, q0, omega, load_mode="volume")
    rows, starts = [u0.copy()], [0.0]
    u = u0.copy()
    for t, what, val in STEP_EVENTS:
        if t >= t_end_s:
            break
        u = u.copy()
        if what == "p_load":
            u[K.U_P_LOAD] += val * BAR_PA
        else:
            u[K.U_VALVE_AREA] *= val
        rows.append(u)
        starts.append(t)
    starts = np.array(starts)
    ends = np.append(starts[1:], t_end_s)
    return Scenario(x0, omega, starts, ends, np.array(rows))


def run_fixed(circuit: Circuit, sc: Scenario, dt_s: float, record_dt_s: float = RECORD_DT_S):
    """Fixed-step run of a scenario; returns (t, X, AUX, wall_s). Event times must be multiples of dt_s."""
    stride = max(1, int(round(record_dt_s / dt_s)))
    seg_end = np.rint(sc.t_ends / dt_s).astype(np.int64)
    if np.any(np.abs(seg_end * dt_s - sc.t_ends) > 1e-9 * max(1.0, sc.t_ends.max())):
        raise InputError(
            f"dt={dt_s:g} s does not divide the scenario event times {[float(t) for t in sc.t_ends]} s",
            key="dt",
            value=dt_s,
        )
    # compile (cached) and warm up outside the timed call
    circuit.run_schedule(sc.x0, sc.omega_rad_s, sc.u_rows[:1], np.array([stride]), dt_s, stride)
    w0 = time.perf_counter()
    t, X, A, acc = circuit.run_schedule(sc.x0, sc.omega_rad_s, sc.u_rows, seg_end, dt_s, stride)
    wall = time.perf_counter() - w0
    return t, X, A, wall


def run_reference(
    circuit: Circuit, sc: Scenario, t_eval: np.ndarray, rtol: float = REFERENCE_RTOL, atol: np.ndarray = REFERENCE_ATOL
):
    """Variable-step stiff reference (scipy Radau, exact Jacobian) on the kernel's own equations, tolerances
    rtol and atol (per state). Returns (X, AUX) at t_eval [s]."""
    from scipy.integrate import solve_ivp

    p, tab = circuit.kernel_args()
    X = np.empty((len(t_eval), K.N_X))
    AUX = np.empty((len(t_eval), K.N_AUX))
    x = np.array(sc.x0, float)
    for t0, t1, u in zip(sc.t_starts, sc.t_ends, sc.u_rows):
        u = np.array(u, float)
        if u[K.U_LOAD_MODE] < 0.5:
            x[K.X_PL] = u[K.U_P_LOAD]

        def fun(t, y, u=u):
            f = np.empty(K.N_X)
            K.rhs_only(np.ascontiguousarray(y), p, tab, sc.omega_rad_s, u, f)
            return f

        def jac(t, y, u=u):
            J = np.empty((K.N_X, K.N_X))
            K.jac_only(np.ascontiguousarray(y), p, tab, sc.omega_rad_s, u, J)
            return J

        # a sample at an event time belongs to the segment that ends there (as in the fixed-step run)
        first = t0 == sc.t_starts[0]
        mask = ((t_eval > t0 + 1e-12) | (first & (t_eval >= t0 - 1e-12))) & (t_eval <= t1 + 1e-12)
        te_in = np.clip(t_eval[mask], t0, t1)
        te = np.append(te_in, t1) if (len(te_in) == 0 or te_in[-1] < t1) else te_in
        sol = solve_ivp(fun, (t0, t1), x, method="Radau", jac=jac, rtol=rtol, atol=atol, t_eval=te)
        if not sol.success:
            raise SimulationError(f"reference solver failed on [{t0}, {t1}] s: {sol.message}")
        X[mask] = sol.y[:, : len(te_in)].T
        for i in np.flatnonzero(mask):
            aux = np.empty(K.N_AUX)
            K.outputs(np.ascontiguousarray(X[i]), p, tab, sc.omega_rad_s, u, aux)
            AUX[i] = aux
        x = sol.y[:, -1].copy()
    return X, AUX


def compare(X, A, Xr, Ar) -> tuple[float, float]:
    """(max pressure error [bar] over every pressure node (kernel.PRESSURE_STATES), max flow error [%]) of a run
    against the reference. Flow error: valve and pump flows, |Q - Q_ref| relative to the largest reference valve
    flow of the scenario (full-scale percent)."""
    P = list(K.PRESSURE_STATES)
    dp = np.max(np.abs(X[:, P] - Xr[:, P])) / BAR_PA
    q_scale = np.max(np.abs(Ar[:, K.AUX_Q_VALVE]))
    dq = max(
        np.max(np.abs(A[:, K.AUX_Q_VALVE] - Ar[:, K.AUX_Q_VALVE])),
        np.max(np.abs(A[:, K.AUX_Q_PUMP] - Ar[:, K.AUX_Q_PUMP])),
    )
    return float(dp), float(100.0 * dq / q_scale)


def step_test(
    circuit: Circuit | None = None,
    *,
    solver: str = "default",
    dt_s: float | None = None,
    t_end_s: float = STEP_T_END_S,
    reference_cache: dict | None = None,
) -> dict:
    """Run the step test with ``solver`` ('default' = the circuit's method, normally the extrapolated linearly
    implicit Euler; 'rosenbrock_euler', 'ros2', 'extrapolated'; 'euler' = explicit Euler, default step 80 ns as in
    the paper; 'reference' = the Radau reference itself) and compare it
    with the reference. Returns max_pressure_error_bar, max_flow_error_pct, wall_s, realtime_factor, dt_s ..."""
    circuit = Circuit.from_sets() if circuit is None else circuit
    method = {
        "default": circuit.method,
        "rosenbrock_euler": "rosenbrock_euler",
        "ros2": "ros2",
        "euler": "euler",
        "extrapolated": "extrapolated",
        "reference": "reference",
    }.get(solver)
    if method is None:
        raise InputError(
            f"solver '{solver}' unknown; allowed: default, extrapolated, rosenbrock_euler, ros2, euler, reference"
        )
    if dt_s is None:
        dt_s = EULER_PAPER_DT_S if method == "euler" else circuit.dt_default_s
    check_range("dt", dt_s, 1e-9, 1e-2, unit="s")
    sc = step_scenario(circuit, t_end_s)
    stride = max(1, int(round(RECORD_DT_S / dt_s)))
    rec_dt = stride * dt_s
    if method == "reference":
        t = np.arange(int(round(t_end_s / rec_dt)) + 1) * rec_dt
        w0 = time.perf_counter()
        X, A = run_reference(circuit, sc, t)
        wall = time.perf_counter() - w0
        Xr, Ar = X, A
    else:
        c = circuit.with_method(method)
        t, X, A, wall = run_fixed(c, sc, dt_s)
        key = (round(rec_dt, 15), t_end_s)
        if reference_cache is not None and key in reference_cache:
            Xr, Ar = reference_cache[key]
        else:
            Xr, Ar = run_reference(circuit, sc, t)
            if reference_cache is not None:
                reference_cache[key] = (Xr, Ar)
    dp, dq = compare(X, A, Xr, Ar)
    by_node = {
        K.STATE_NAMES[i].replace("_Pa", "_bar"): float(np.max(np.abs(X[:, i] - Xr[:, i])) / BAR_PA)
        for i in K.PRESSURE_STATES
    }
    return {
        "solver": solver,
        "method": method,
        "dt_s": dt_s,
        "t_end_s": t_end_s,
        "max_pressure_error_bar": dp,
        "max_flow_error_pct": dq,
        "pressure_error_by_node_bar": by_node,
        "wall_s": wall,
        "realtime_factor": t_end_s / wall if wall > 0 else float("inf"),
        "steps": int(round(t_end_s / dt_s)),
        "ns_per_step": wall / (t_end_s / dt_s) * 1e9,
        "_t": t,
        "_X": X,
        "_A": A,
        "_Xr": Xr,
        "_Ar": Ar,
    }


def smooth_scenario(circuit: Circuit) -> tuple[Scenario, np.ndarray, np.ndarray, np.ndarray]:
    """The order scenario (module docstring): returns (scenario from ORDER_T_START_S, comparison times t [s] from
    its start, reference states X_ref and outputs A_ref at t). Raises SimulationError if a contact would change
    during the run (the scenario would not be smooth)."""
    omega = ORDER_SPEED_RPM * RPM_RAD_S
    q = circuit.max_flow_l_min(ORDER_SPEED_RPM, ORDER_P_BACK_BAR) + ORDER_EXTRA_FLOW_L_MIN
    x0, u0 = circuit.initial_state(ORDER_P_BACK_BAR * BAR_PA, q * L_MIN_M3_S, omega, load_mode="volume")
    u = u0.copy()
    u[K.U_P_LOAD] += ORDER_DP_BACK_BAR * BAR_PA
    head = Scenario(x0, omega, np.array([0.0]), np.array([ORDER_T_START_S]), np.array([u]))
    atol = REFERENCE_ATOL * ORDER_REFERENCE_ATOL_FACTOR
    Xh, _ = run_reference(circuit, head, np.array([ORDER_T_START_S]), rtol=ORDER_REFERENCE_RTOL, atol=atol)
    T = ORDER_T_END_S - ORDER_T_START_S
    sc = Scenario(Xh[-1].copy(), omega, np.array([0.0]), np.array([T]), np.array([u]))
    t = np.arange(int(round(T / ORDER_RECORD_DT_S)) + 1) * ORDER_RECORD_DT_S
    Xr, Ar = run_reference(circuit, sc, t, rtol=ORDER_REFERENCE_RTOL, atol=atol)
    fc, pc = circuit.circuit.fc_stroke_m, circuit.pump.alpha_max_rad
    smooth = (
        np.all(Xr[:, K.X_ALPHA] > pc)
        and np.all(np.abs(Xr[:, K.X_XFC]) < fc)
        and np.all(Xr[:, K.X_XFC] < -circuit.circuit.fc_underlap_m)
        and np.all(Xr[:, K.X_XPC] < 0.0)
        and np.all(Xr[:, K.X_PD] - Xr[:, K.X_PL] > circuit.circuit.check_crack_dp_Pa)
    )
    if not smooth:
        raise SimulationError("order scenario is not smooth: a contact or the check-valve ramp changes during the run")
    return sc, t, Xr, Ar


def observed_order(circuit: Circuit, method: str, steps_s=None, reference=None) -> dict:
    """Observed order of accuracy of a fixed-step method: the slope of log(error) against log(step) fitted by
    least squares over ``steps_s`` (default ORDER_STEPS_S[method]) on :func:`smooth_scenario`; error = max over
    the comparison times of |p - p_ref| over the pressure nodes [bar]. ``reference``: a smooth_scenario() result
    to reuse."""
    if method not in CLASSICAL_ORDER:
        raise InputError(f"method '{method}' unknown; allowed: {', '.join(CLASSICAL_ORDER)}")
    sc, t, Xr, _ = smooth_scenario(circuit) if reference is None else reference
    steps = np.asarray(ORDER_STEPS_S[method] if steps_s is None else steps_s, float)
    P = list(K.PRESSURE_STATES)
    c = circuit.with_method(method)
    errs = []
    for h in steps:
        _, X, _, _ = run_fixed(c, sc, float(h), record_dt_s=ORDER_RECORD_DT_S)
        errs.append(float(np.max(np.abs(X[:, P] - Xr[:, P])) / BAR_PA))
    errs = np.array(errs)
    slope = float(np.polyfit(np.log(steps), np.log(errs), 1)[0])
    return {
        "method": method,
        "steps_s": [float(h) for h in steps],
        "max_pressure_error_bar": errs.tolist(),
        "observed_order": slope,
        "classical_order": CLASSICAL_ORDER[method],
    }
