"""The fuel-optimal engine-speed trajectory of a cycle by dynamic programming: the bound for every strategy.

A non-causal optimum over the whole known cycle (deterministic dynamic programming as in Sundström & Guzzella's
DPM, IEEE CCA 2009), on a quasi-static plant built from the same models the strategies see (docs/cycles.md,
"The bound"):

- the demand: the virtual operator's section flows and pressures over time (:func:`cycle_demand`: the operator
  run with every demanded flow delivered, at its own period), as the sum flow Q_d(tau) and the highest pressure
  p_L(tau) on the operator's clock tau;
- the delivered flow Q = min(Q_d, Q_max(n, p_L)), Q_max the pump's full-displacement flow
  (:meth:`~mobilecosim.hydraulics.circuit.Circuit.max_flow_m3_s`, the steady study's flow limit);
- the pump torque on the engine shaft from the algebraic circuit (the steady study's fast path,
  :meth:`~mobilecosim.studies.evaluators.FastEvaluator.pump_point`), tabulated over (p_L, Q / Q_max, n);
- the engine torque T_e = T_p + J dω/dt (J the shaft's inertia) and the fuel rate from the engine's steady map at
  (n, T_e) (the crank-angle model's map that ``map_based`` uses); T_e between the motoring torque (zero fuel) and
  the full-load torque (the achievable rate of speed change), the pump torque at most (1 - r) of the full-load
  torque (a reserve r against lugging, ``torque_reserve_pct``, default 0 so that the bound holds for every
  strategy that does not stall; ``map_based``'s rule: where no speed of the grid meets it, the highest);
  optionally a rate limit on the speed change (``up_rpm_s``, ``down_rpm_s``);
- productivity: where Q < Q_d in a volume-given segment the operator's clock runs slower (dt = dtau Q_d / Q: the
  stroke takes longer); in a time-given segment the clock keeps time and the volume is missed. The cycle time of
  the bound is the effective time sum(dtau Q_d / Q) (real time plus, in time-given segments, the time the missed
  volume would take at the delivered flow). Either a constraint (``max_time_s``; default the constant-rated-speed
  cycle time on the same plant) or a price per second (``time_price_g_s``): cost = fuel + price x time; sweeping
  the price traces the fuel-against-cycle-time front (:func:`bound_front`);
- the terminal speed equals the initial one (cycles chain); the initial speed is free (the best one) unless given.

State: engine speed on a grid (``speed_step_rpm``) within the engine map's speeds up to the rated speed; stage:
``stage_s`` of the operator's clock; within a stage the speed moves linearly and the cost is summed over the
operator's samples. A constraint on time is met through the price (Lagrange multiplier, bisection): the figure is
that of a trajectory that meets it (a feasible point), and the dual bound (fuel + price (time - max time), a lower
bound of the constrained optimum on the grid) is reported beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.errors import InputError
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

DEFAULT_SPEED_STEP_RPM = 20.0
DEFAULT_STAGE_S = 0.1
# reserve against lugging [% of full-load torque]: none by default, so that the bound bounds every strategy that
# does not stall (the shipped feed_forward and eco keep none); map_based's 20 % is the other figure of the study
DEFAULT_TORQUE_RESERVE_PCT = 0.0
# the plant's tables: pump torque over (p_L, Q / Q_max, n), engine fuel over (n, T_e)
PUMP_TABLE_P_STEP_BAR = 25.0
PUMP_TABLE_FRACTIONS = tuple(np.round(np.linspace(0.0, 1.0, 11), 10))
PUMP_TABLE_SPEED_STEP_RPM = 100.0
# the algebraic circuit has no steady state at exactly full stroke (the flow control saturates): the last node's
# torque is extrapolated linearly from 90 % and 99 % of Q_max (the torque is linear in flow at full stroke)
PUMP_TABLE_NEAR_FULL = 0.99
ENGINE_TABLE_FRACTIONS = 41  # fuel fractions 0..1 per map speed (fuel is linear in the fraction)
ENGINE_TABLE_TORQUE_STEP_NM = 2.0
BISECTION_STEPS = 40
# the bisection stops when the price is known to this fraction (the trajectory meets the constraint at the upper end)
PRICE_TOL_REL = 1e-4
PRICE_CAP_G_S = 1e4  # a price per second above this is the hard constraint (no missed flow anywhere)
TIME_TOL_REL = 1e-9  # a stage whose effective time exceeds its nominal time by this is short of flow


@dataclass(frozen=True)
class Demand:
    """The cycle's demand on the operator's clock: samples every ``h_s`` [s] of the summed demanded flow
    ``q_m3_s``, the highest section pressure ``p_Pa`` and whether the sample lies in a volume-given segment
    (``volume_given``: its clock stretches when the flow is short)."""

    h_s: float
    q_m3_s: np.ndarray
    p_Pa: np.ndarray
    volume_given: np.ndarray

    @property
    def duration_s(self) -> float:
        return self.h_s * self.q_m3_s.size


def cycle_demand(cycle) -> Demand:
    """The virtual operator's demand with every demanded flow delivered (the cycle's nominal timeline)."""
    from mobilecosim.cycles.cycle import load_cycle
    from mobilecosim.cycles.operator import Operator
    from mobilecosim.cycles.run import TIME_CAP_MIN_S, nominal_time_s

    cyc = load_cycle(cycle)
    op = Operator(cyc)
    h = op.period_s
    out = op.start(0.0, {})
    q, p = out["flow_demand_m3_s"], out["p_load_Pa"]
    cap = int(math.ceil(max(4.0 * nominal_time_s(cyc), TIME_CAP_MIN_S) / h))
    qs, ps, vg = [], [], []
    v, k = 0.0, 0
    while not op.done:
        if k > cap:
            raise InputError(f"cycle {cyc.name}: the operator does not finish within {cap * h:g} s")
        qs.append(q)
        ps.append(p)
        vg.append(op.phase == "seg" and op._plan.volume_given)
        v += q * h  # every demanded flow delivered over the period
        k += 1
        vals = op.step_values(k * h, (k * h, v))
        q, p = vals[0], vals[1]
    return Demand(h, np.array(qs), np.array(ps), np.array(vg, dtype=np.bool_))


@dataclass
class Plant:
    """The quasi-static plant's tables (module docstring): speeds [r/min], pump torque on the engine shaft [N m]
    over (p [bar], Q/Q_max, n), Q_max [m^3/s] over (p, n), engine fuel [g/s] over (n, T_e [N m]), full-load and
    motoring torque over n, the shaft inertia [kg m^2], the speed range of the bound [r/min]."""

    p_bar: np.ndarray
    fractions: np.ndarray
    speeds_rpm: np.ndarray
    pump_torque_Nm: np.ndarray
    q_max_m3_s: np.ndarray
    e_speeds_rpm: np.ndarray
    torques_Nm: np.ndarray
    fuel_g_s: np.ndarray
    full_load_Nm: np.ndarray
    motoring_Nm: np.ndarray
    inertia_kg_m2: float
    speed_lo_rpm: float
    speed_hi_rpm: float
    fe: object = field(default=None, repr=False)


_PLANTS: dict[tuple, Plant] = {}


def build_plant(system, p_max_bar: float) -> Plant:
    """The plant tables for ``system`` up to load pressure ``p_max_bar`` (cached per machine and pressure)."""
    from mobilecosim.errors import MobilecosimError
    from mobilecosim.hydraulics import kernel as HK
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.evaluators import FastEvaluator

    p_top = max(PUMP_TABLE_P_STEP_BAR, math.ceil(p_max_bar / PUMP_TABLE_P_STEP_BAR) * PUMP_TABLE_P_STEP_BAR)
    key = (system.machine.content_hash(), system.ca_step_deg, p_top)
    if key in _PLANTS:
        return _PLANTS[key]
    fe = FastEvaluator(StudyConfig(margin_bar=None), system)
    emap = fe.map
    lo, hi = system.engine.speed_range_rpm
    ds = system.machine.datasheet
    n_hi = min(hi, float(ds.rated_speed_rpm) if ds is not None else hi, float(emap.speeds_rpm[-1]))
    n_lo = max(lo, float(emap.speeds_rpm[0]))
    ratio = system.pump_drive_ratio
    P = np.arange(0.0, p_top + 1e-9, PUMP_TABLE_P_STEP_BAR)
    F = np.array(PUMP_TABLE_FRACTIONS)
    N = np.unique(np.append(np.arange(n_lo, n_hi, PUMP_TABLE_SPEED_STEP_RPM), n_hi))
    qmax = np.array([[system.circuit.max_flow_m3_s(ratio * n, p * BAR_PA) for n in N] for p in P])
    tp = np.full((P.size, F.size, N.size), np.nan)
    for a, p in enumerate(P):
        for c, n in enumerate(N):
            qm = qmax[a, c] / L_MIN_M3_S
            for b, f in enumerate(F):
                ff = PUMP_TABLE_NEAR_FULL if f == 1.0 else f
                try:
                    _x, _u, aux = fe.pump_point(float(p), float(ff * qm), float(n))
                except MobilecosimError as exc:
                    raise InputError(
                        f"bound: no steady state of the circuit at p_LS={p:g} bar, {ff * qm:.1f} l/min, {n:g} r/min "
                        f"({exc}); the bound needs the cycle's pressures below the pump's cut-off"
                    ) from None
                tp[a, b, c] = float(aux[HK.AUX_TORQUE])
            t90, t99 = tp[a, -2, c], tp[a, -1, c]
            tp[a, -1, c] = t90 + (t99 - t90) * (F[-1] - F[-2]) / (PUMP_TABLE_NEAR_FULL - F[-2])
    # engine: brake torque over fuel fraction per map speed (the map's spline; below its lowest fuel node the
    # Willans line through the two lowest nodes, as EngineMap.fraction_for_torque), fuel linear in the fraction
    es = np.array([s for s in emap.speeds_rpm if n_lo - 1e-9 <= s <= n_hi + 1e-9], dtype=float)
    if es[0] > n_lo or es[-1] < n_hi:
        es = np.unique(np.concatenate([[n_lo], es, [n_hi]]))
    fr = np.linspace(0.0, 1.0, ENGINE_TABLE_FRACTIONS)
    f0, f1 = emap.fractions[0], emap.fractions[1]
    tq = np.empty((es.size, fr.size))
    fuel_fr = np.empty_like(tq)
    for i, n in enumerate(es):
        t0, t1 = emap.torque(n, f0), emap.torque(n, f1)
        for j, f in enumerate(fr):
            tq[i, j] = emap.torque(n, f) if f >= f0 else t0 + (f - f0) * (t1 - t0) / (f1 - f0)
            fuel_fr[i, j] = emap.fuel_rate_g_s(n, f)
    t_lo, t_hi = float(tq[:, 0].min()), float(tq[:, -1].max())
    T = np.arange(
        math.floor(t_lo / ENGINE_TABLE_TORQUE_STEP_NM) * ENGINE_TABLE_TORQUE_STEP_NM,
        t_hi + ENGINE_TABLE_TORQUE_STEP_NM,
        ENGINE_TABLE_TORQUE_STEP_NM,
    )
    fuel = np.empty((es.size, T.size))
    for i in range(es.size):
        # fuel against torque, linear beyond the ends (feasibility is checked against the torques, not here)
        x, y = tq[i], fuel_fr[i]
        v = np.interp(T, x, y)
        lo_s = (y[1] - y[0]) / (x[1] - x[0])
        hi_s = (y[-1] - y[-2]) / (x[-1] - x[-2])
        v = np.where(T < x[0], y[0] + (T - x[0]) * lo_s, v)
        v = np.where(T > x[-1], y[-1] + (T - x[-1]) * hi_s, v)
        fuel[i] = np.maximum(v, 0.0)
    plant = Plant(
        P,
        F,
        N,
        tp,
        qmax,
        es,
        T,
        fuel,
        tq[:, -1].copy(),
        tq[:, 0].copy(),
        float(system.shaft.inertia_kg_m2),
        float(n_lo),
        float(n_hi),
        fe,
    )
    _PLANTS[key] = plant
    return plant


# ---- kernels ----------------------------------------------------------------------------------------------------
@njit(cache=True)
def _locate(x, v):
    """Index i and weight a with v = (1-a) x[i] + a x[i+1] on a sorted grid (clamped to its ends)."""
    n = x.size
    if v <= x[0]:
        return 0, 0.0
    if v >= x[n - 1]:
        return n - 2, 1.0
    lo = np.searchsorted(x, v, side="right") - 1  # the last node at or below v
    return lo, (v - x[lo]) / (x[lo + 1] - x[lo])


@njit(cache=True)
def _pump_at(P, F, N, TP, QM, p_bar, q, n):
    """Full-displacement flow [m^3/s], delivered flow min(q, Q_max) and pump torque [N m] at (p_L, q, n)."""
    a_p, w_p = _locate(P, p_bar)
    c, w_n = _locate(N, n)
    qm = (1 - w_p) * ((1 - w_n) * QM[a_p, c] + w_n * QM[a_p, c + 1]) + w_p * (
        (1 - w_n) * QM[a_p + 1, c] + w_n * QM[a_p + 1, c + 1]
    )
    qq = min(q, qm)
    b, w_f = _locate(F, qq / qm)
    tp = 0.0
    for da in range(2):
        for db in range(2):
            for dc in range(2):
                wt = (w_p if da else 1 - w_p) * (w_f if db else 1 - w_f) * (w_n if dc else 1 - w_n)
                tp += wt * TP[a_p + da, b + db, c + dc]
    return qm, qq, tp


@njit(cache=True)
def _stage_arrays(q, p_bar, vol, h, m, speeds, w, P, F, N, TP, QM, ES, TQ, FU, TFL, TMO, inertia, reserve, up, down):
    """Per stage k, start node i and move t (end node i + t - w): fuel [g], effective time [s], real time [s]
    (NaN: infeasible). Module docstring for the plant."""
    n_s = q.size
    K = (n_s + m - 1) // m
    NN = speeds.size
    W = 2 * w + 1
    fuel = np.full((K, NN, W), np.nan)
    teff = np.full((K, NN, W), np.nan)
    treal = np.full((K, NN, W), np.nan)
    n_top = speeds[NN - 1]
    # per sample: does any grid speed meet the torque reserve (else the highest speed is allowed)
    any_ok = np.zeros(n_s, dtype=np.bool_)
    for g in range(n_s):
        for s_i in range(NN):
            n = speeds[s_i]
            qm, qq, tp = _pump_at(P, F, N, TP, QM, p_bar[g], q[g], n)
            e, w_e = _locate(ES, n)
            tfl = (1 - w_e) * TFL[e] + w_e * TFL[e + 1]
            if tp <= (1.0 - reserve) * tfl:
                any_ok[g] = True
                break
    n_samp = np.empty(m)
    tp_s = np.empty(m)
    dt_s = np.empty(m)
    for k in range(K):
        g0 = k * m
        ms = min(m, n_s - g0)
        for i in range(NN):
            for t in range(W):
                j = i + t - w
                if j < 0 or j >= NN:
                    continue
                ni, nj = speeds[i], speeds[j]
                D = 0.0
                Teff = 0.0
                for s in range(ms):
                    g = g0 + s
                    n = ni + (nj - ni) * (s + 0.5) / ms
                    n_samp[s] = n
                    qm, qq, tp = _pump_at(P, F, N, TP, QM, p_bar[g], q[g], n)
                    st = q[g] / qq if q[g] > 0.0 else 1.0
                    dt = h * st if vol[g] else h
                    dt_s[s] = dt
                    D += dt
                    Teff += h * st
                    tp_s[s] = tp
                rate = (nj - ni) / D  # [r/min per s]
                if rate > up or -rate > down:
                    continue
                alpha = rate * RPM_RAD_S
                fsum = 0.0
                feasible = True
                for s in range(ms):
                    n = n_samp[s]
                    e, w_e = _locate(ES, n)
                    tfl = (1 - w_e) * TFL[e] + w_e * TFL[e + 1]
                    tmo = (1 - w_e) * TMO[e] + w_e * TMO[e + 1]
                    tp = tp_s[s]
                    if tp > (1.0 - reserve) * tfl and (any_ok[g0 + s] or n < n_top - 1e-9):
                        feasible = False
                        break
                    te = tp + inertia * alpha
                    if te > tfl or te < tmo:
                        feasible = False
                        break
                    u, w_t = _locate(TQ, te)
                    fr = (1 - w_e) * ((1 - w_t) * FU[e, u] + w_t * FU[e, u + 1]) + w_e * (
                        (1 - w_t) * FU[e + 1, u] + w_t * FU[e + 1, u + 1]
                    )
                    fsum += fr * dt_s[s]
                if feasible:
                    fuel[k, i, t] = fsum
                    teff[k, i, t] = Teff
                    treal[k, i, t] = D
    return fuel, teff, treal


@njit(cache=True)
def _costs(fuel, teff, nominal, price, hard):
    """fuel + price x effective time; infinite where infeasible or (``hard``) where the flow is short."""
    K, NN, W = fuel.shape
    c = np.full((K, NN, W), np.inf)
    for k in range(K):
        lim = nominal[k] * (1.0 + TIME_TOL_REL)
        for i in range(NN):
            for t in range(W):
                f = fuel[k, i, t]
                if f == f:  # not NaN
                    te = teff[k, i, t]
                    if hard and te > lim:
                        continue
                    c[k, i, t] = f + price * te
    return c


@njit(cache=True)
def _dp(cost, w, terminal):
    """Backward DP with terminal cost ``terminal`` (N,): value at stage 0 (N,) and the best move per (k, i)."""
    K, NN, W = cost.shape
    V = terminal.copy()
    pol = np.zeros((K, NN), dtype=np.int32)
    for k in range(K - 1, -1, -1):
        Vn = np.full(NN, np.inf)
        for i in range(NN):
            best, bt = np.inf, -1
            for t in range(W):
                j = i + t - w
                if j < 0 or j >= NN:
                    continue
                v = cost[k, i, t] + V[j]
                if v < best:
                    best, bt = v, t
            Vn[i] = best
            pol[k, i] = bt
        V = Vn
    return V, pol


@njit(cache=True)
def _dp_periodic(cost, w):
    """For every node e: the least cost of a trajectory that starts and ends at e (the diagonal of the DP over all
    terminal nodes at once)."""
    K, NN, W = cost.shape
    V = np.full((NN, NN), np.inf)
    for e in range(NN):
        V[e, e] = 0.0
    Vn = np.empty((NN, NN))
    for k in range(K - 1, -1, -1):
        for e in range(NN):
            for i in range(NN):
                best = np.inf
                for t in range(W):
                    j = i + t - w
                    if j < 0 or j >= NN:
                        continue
                    v = cost[k, i, t] + V[e, j]
                    if v < best:
                        best = v
                Vn[e, i] = best
        V, Vn = Vn, V
    out = np.empty(NN)
    for e in range(NN):
        out[e] = V[e, e]
    return out


# ---- the problem ------------------------------------------------------------------------------------------------
@dataclass
class BoundProblem:
    """A cycle's DP on a grid: the demand, the plant, the stage arrays (fuel, effective and real time per stage,
    start node and move), the grid. Solve with :meth:`solve`; evaluate any node path with :meth:`path_figures`."""

    demand: Demand
    plant: Plant
    speeds_rpm: np.ndarray
    m: int
    w: int
    fuel: np.ndarray
    teff: np.ndarray
    treal: np.ndarray
    nominal: np.ndarray
    settings: dict

    @property
    def stage_s(self) -> float:
        return self.m * self.demand.h_s

    def node(self, speed_rpm: float) -> int:
        """The grid node nearest ``speed_rpm``."""
        return int(np.argmin(np.abs(self.speeds_rpm - speed_rpm)))

    def path_figures(self, path) -> dict:
        """Fuel [g], effective and real time [s] of a node path (K + 1 nodes); inf where a move is infeasible."""
        path = np.asarray(path, dtype=int)
        f = te = tr = 0.0
        for k in range(self.fuel.shape[0]):
            t = path[k + 1] - path[k] + self.w
            if not (0 <= t < 2 * self.w + 1) or not np.isfinite(self.fuel[k, path[k], t]):
                return {"fuel_g": math.inf, "time_s": math.inf, "real_time_s": math.inf}
            f += self.fuel[k, path[k], t]
            te += self.teff[k, path[k], t]
            tr += self.treal[k, path[k], t]
        return {"fuel_g": f, "time_s": te, "real_time_s": tr}

    def _solve_price(self, price: float, hard: bool, start: int | None, terminal: str):
        cost = _costs(self.fuel, self.teff, self.nominal, float(price), bool(hard))
        NN = self.speeds_rpm.size
        if terminal == "initial" and start is None:
            diag = _dp_periodic(cost, self.w)
            e = int(np.argmin(diag))
            if not np.isfinite(diag[e]):
                return None
            start = e
        if terminal == "initial":
            term = np.full(NN, np.inf)
            term[start] = 0.0
        else:
            term = np.zeros(NN)
        V0, pol = _dp(cost, self.w, term)
        i = start if start is not None else int(np.argmin(V0))
        if not np.isfinite(V0[i]):
            return None
        path = [i]
        for k in range(cost.shape[0]):
            i = i + int(pol[k, i]) - self.w
            path.append(i)
        return np.array(path)

    def solve(
        self,
        *,
        max_time_s: float | None = None,
        time_price_g_s: float | None = None,
        start_rpm: float | None = None,
        terminal: str = "initial",
    ) -> dict:
        """The optimal path under a time constraint (``max_time_s``) or a price per second (``time_price_g_s``);
        ``start_rpm`` the initial speed (None: free), ``terminal`` 'initial' (end = start) or 'free'. Returns the
        path (nodes), its figures, the price and the dual bound (constraint mode)."""
        if terminal not in ("initial", "free"):
            raise InputError(f"bound: terminal={terminal!r}; allowed: initial, free")
        start = None if start_rpm is None else self.node(start_rpm)
        nominal_T = float(self.nominal.sum())
        if time_price_g_s is not None:
            path = self._solve_price(time_price_g_s, False, start, terminal)
            if path is None:
                raise InputError("bound: no feasible speed trajectory on the grid (the demand exceeds the plant)")
            return {"path": path, **self.path_figures(path), "price_g_s": float(time_price_g_s), "dual_fuel_g": None}
        if max_time_s is None:
            raise InputError("bound: give max_time_s or time_price_g_s")
        if max_time_s < nominal_T * (1.0 - TIME_TOL_REL):
            reps = self.settings["repetitions"]
            raise InputError(
                f"bound: max_time_s={max_time_s / reps:g} s per cycle is below the cycle's time with every demanded "
                f"flow delivered ({nominal_T / reps:g} s); allowed: at least that",
                key="max_time_s",
                value=max_time_s / reps,
            )
        if max_time_s <= nominal_T * (1.0 + TIME_TOL_REL):
            path = self._solve_price(0.0, True, start, terminal)
            if path is None:
                raise InputError(
                    f"bound: no trajectory delivers every demanded flow in {max_time_s:g} s (the highest speed "
                    f"{self.speeds_rpm[-1]:g} r/min cannot)"
                )
            return {"path": path, **self.path_figures(path), "price_g_s": math.inf, "dual_fuel_g": None}
        path0 = self._solve_price(0.0, False, start, terminal)
        if path0 is None:
            raise InputError("bound: no feasible speed trajectory on the grid (the demand exceeds the plant)")
        fig0 = self.path_figures(path0)
        if fig0["time_s"] <= max_time_s:
            return {"path": path0, **fig0, "price_g_s": 0.0, "dual_fuel_g": fig0["fuel_g"]}
        lo, hi = 0.0, 1.0
        best = None
        while hi <= PRICE_CAP_G_S:
            path = self._solve_price(hi, False, start, terminal)
            fig = self.path_figures(path)
            if fig["time_s"] <= max_time_s:
                best = (hi, path, fig)
                break
            lo, hi = hi, 4.0 * hi
        if best is None:
            return self.solve(max_time_s=nominal_T, start_rpm=start_rpm, terminal=terminal)
        dual = -math.inf
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            path = self._solve_price(mid, False, start, terminal)
            fig = self.path_figures(path)
            dual = max(dual, fig["fuel_g"] + mid * (fig["time_s"] - max_time_s))
            if fig["time_s"] <= max_time_s:
                hi, best = mid, (mid, path, fig)
            else:
                lo = mid
            if hi - lo <= PRICE_TOL_REL * hi:
                break
        price, path, fig = best
        dual = max(dual, fig["fuel_g"] + price * (fig["time_s"] - max_time_s))
        return {"path": path, **fig, "price_g_s": price, "dual_fuel_g": dual}


def bound_problem(
    cycle,
    system,
    *,
    speed_step_rpm: float = DEFAULT_SPEED_STEP_RPM,
    stage_s: float = DEFAULT_STAGE_S,
    torque_reserve_pct: float = DEFAULT_TORQUE_RESERVE_PCT,
    min_rpm: float | None = None,
    max_rpm: float | None = None,
    up_rpm_s: float | None = None,
    down_rpm_s: float | None = None,
) -> BoundProblem:
    """The DP of ``cycle`` on ``system``'s machine on a grid (module docstring; every parameter in its unit)."""
    for k, v in (("speed_step_rpm", speed_step_rpm), ("stage_s", stage_s)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"bound: {k}={v:g} must be > 0", key=k, value=v)
    if not (0.0 <= torque_reserve_pct < 100.0):
        raise InputError(
            f"bound: torque_reserve_pct={torque_reserve_pct:g} % outside [0, 100) %",
            key="torque_reserve_pct",
            value=torque_reserve_pct,
        )
    for k, v in (("up_rpm_s", up_rpm_s), ("down_rpm_s", down_rpm_s)):
        if v is not None and not (v > 0):
            raise InputError(f"bound: {k}={v:g} r/min/s must be > 0", key=k, value=v)
    from mobilecosim.cycles.cycle import load_cycle

    cyc = load_cycle(cycle)
    dem = cycle_demand(cyc)
    plant = build_plant(system, float(dem.p_Pa.max()) / BAR_PA)
    lo = plant.speed_lo_rpm if min_rpm is None else float(min_rpm)
    hi = plant.speed_hi_rpm if max_rpm is None else float(max_rpm)
    if not (plant.speed_lo_rpm <= lo < hi <= plant.speed_hi_rpm):
        raise InputError(
            f"bound: speeds [{lo:g}, {hi:g}] r/min outside the plant's range "
            f"[{plant.speed_lo_rpm:g}, {plant.speed_hi_rpm:g}] r/min (the engine map up to the rated speed)"
        )
    nn = max(int(round((hi - lo) / speed_step_rpm)), 1)
    speeds = np.linspace(lo, hi, nn + 1)
    m = max(int(round(stage_s / dem.h_s)), 1)
    n_s = dem.q_m3_s.size
    K = (n_s + m - 1) // m
    nominal = np.array([dem.h_s * min(m, n_s - k * m) for k in range(K)])
    # the widest move any stage can need: the largest physical rate (full load or the largest braking torque over
    # the inertia, or the given limits) over the longest stage (stretched where the flow is short)
    J = plant.inertia_kg_m2
    acc = float(plant.full_load_Nm.max()) / J / RPM_RAD_S
    dec = (float(np.nanmax(plant.pump_torque_Nm)) - float(plant.motoring_Nm.min())) / J / RPM_RAD_S
    rate = max(min(acc, up_rpm_s or math.inf), min(dec, down_rpm_s or math.inf))
    qlo = np.array([np.interp(p / BAR_PA, plant.p_bar, plant.q_max_m3_s[:, 0]) for p in dem.p_Pa])
    stretch = float(np.max(np.where(dem.volume_given, np.maximum(dem.q_m3_s / qlo, 1.0), 1.0)))
    w = min(nn, int(math.ceil(rate * m * dem.h_s * stretch / (speeds[1] - speeds[0]))) + 1)
    fuel, teff, treal = _stage_arrays(
        dem.q_m3_s,
        dem.p_Pa / BAR_PA,
        dem.volume_given,
        dem.h_s,
        m,
        speeds,
        w,
        plant.p_bar,
        plant.fractions,
        plant.speeds_rpm,
        plant.pump_torque_Nm,
        plant.q_max_m3_s,
        plant.e_speeds_rpm,
        plant.torques_Nm,
        plant.fuel_g_s,
        plant.full_load_Nm,
        plant.motoring_Nm,
        J,
        torque_reserve_pct / 100.0,
        math.inf if up_rpm_s is None else float(up_rpm_s),
        math.inf if down_rpm_s is None else float(down_rpm_s),
    )
    settings = {
        "speed_step_rpm": float(speeds[1] - speeds[0]),
        "stage_s": m * dem.h_s,
        "torque_reserve_pct": float(torque_reserve_pct),
        "min_rpm": float(lo),
        "max_rpm": float(hi),
        "up_rpm_s": up_rpm_s,
        "down_rpm_s": down_rpm_s,
        "inertia_kg_m2": J,
        "repetitions": int(cyc.repetitions),
    }
    return BoundProblem(dem, plant, speeds, m, w, fuel, teff, treal, nominal, settings)


@dataclass
class Bound:
    """Result of :func:`optimal_speed_bound`: fuel [g] and (effective) time [s] of the optimum over the whole run
    (every repetition of the cycle; :meth:`summary` per cycle), the reference (constant highest speed on the same
    plant), the trajectory (``time_s_points`` real time, ``speed_rpm``) and the settings; ``dual_fuel_g`` a lower
    bound of the constrained optimum on the grid (constraint mode)."""

    fuel_g: float
    time_s: float
    real_time_s: float
    reference_fuel_g: float
    reference_time_s: float
    max_time_s: float | None
    price_g_s: float
    dual_fuel_g: float | None
    time_s_points: np.ndarray
    speed_rpm: np.ndarray
    settings: dict
    problem: BoundProblem = field(repr=False)

    def summary(self) -> dict:
        """The figures per cycle (the run's over its repetitions) and the settings."""
        r = self.settings["repetitions"]
        return {
            "fuel_g_per_cycle": self.fuel_g / r,
            "cycle_time_s": self.time_s / r,
            "real_time_s": self.real_time_s / r,
            "reference_fuel_g_per_cycle": self.reference_fuel_g / r,
            "reference_cycle_time_s": self.reference_time_s / r,
            "fuel_vs_reference_pct": 100.0 * (self.fuel_g / self.reference_fuel_g - 1.0),
            "max_time_s": None if self.max_time_s is None else self.max_time_s / r,
            "time_price_g_s": None if math.isinf(self.price_g_s) else self.price_g_s,
            "dual_fuel_g_per_cycle": None if self.dual_fuel_g is None else self.dual_fuel_g / r,
            "start_speed_rpm": float(self.speed_rpm[0]),
            **self.settings,
        }

    def write_schedule(self, path) -> None:
        """The trajectory as a ``schedule:FILE`` CSV (``t_s,speed_rpm``, real time)."""
        from mobilecosim.fileio import atomic_write_text

        rows = ["t_s,speed_rpm"] + [f"{t:.6f},{n:.6f}" for t, n in zip(self.time_s_points, self.speed_rpm)]
        atomic_write_text(path, "\n".join(rows) + "\n")


def _trajectory(prob: BoundProblem, path) -> tuple[np.ndarray, np.ndarray]:
    t = [0.0]
    for k in range(prob.fuel.shape[0]):
        t.append(t[-1] + prob.treal[k, path[k], path[k + 1] - path[k] + prob.w])
    return np.array(t), prob.speeds_rpm[np.asarray(path)]


def _system_of(machine, system):
    if system is not None:
        return system
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.machine import Machine

    m = machine if isinstance(machine, Machine) else Machine.load(machine) if machine else Machine.load()
    return CoupledSystem.from_machine(m)


def optimal_speed_bound(
    cycle,
    machine=None,
    *,
    system=None,
    max_time_s: float | None = None,
    time_price_g_s: float | None = None,
    start_rpm: float | None = None,
    terminal: str = "initial",
    problem: BoundProblem | None = None,
    **grid,
) -> Bound:
    """The fuel-optimal engine-speed trajectory of ``cycle`` (name, file or Cycle) on ``machine`` (or ``system``),
    by dynamic programming on the quasi-static plant (module docstring). Productivity: ``max_time_s`` per cycle
    (default: the constant-highest-speed cycle time on the same plant) or ``time_price_g_s`` [g per s]; ``start_rpm``
    (None: the best), ``terminal`` 'initial' (end speed = start speed) or 'free'; ``grid``: ``speed_step_rpm``,
    ``stage_s``, ``torque_reserve_pct``, ``min_rpm``, ``max_rpm``, ``up_rpm_s``, ``down_rpm_s``."""
    if max_time_s is not None and time_price_g_s is not None:
        raise InputError("bound: give max_time_s or time_price_g_s, not both (a constraint or a price)")
    prob = problem or bound_problem(cycle, _system_of(machine, system), **grid)
    if start_rpm is not None and not (prob.speeds_rpm[0] <= start_rpm <= prob.speeds_rpm[-1]):
        raise InputError(
            f"bound: start_rpm={start_rpm:g} r/min outside the grid [{prob.speeds_rpm[0]:g}, "
            f"{prob.speeds_rpm[-1]:g}] r/min",
            key="start_rpm",
            value=start_rpm,
        )
    top = prob.speeds_rpm.size - 1
    ref = prob.path_figures([top] * (prob.fuel.shape[0] + 1))
    if time_price_g_s is None and max_time_s is None:
        if not math.isfinite(ref["time_s"]):
            raise InputError("bound: constant highest speed is infeasible on the plant; give max_time_s")
        max_time_s = ref["time_s"]
    elif max_time_s is not None:
        if not (max_time_s > 0):
            raise InputError(f"bound: max_time_s={max_time_s:g} s must be > 0", key="max_time_s", value=max_time_s)
        max_time_s = max_time_s * prob.settings["repetitions"]  # per cycle -> the whole run
    if time_price_g_s is not None and not (time_price_g_s >= 0):
        raise InputError(f"bound: time_price_g_s={time_price_g_s:g} g/s must be >= 0", key="time_price_g_s")
    r = prob.solve(max_time_s=max_time_s, time_price_g_s=time_price_g_s, start_rpm=start_rpm, terminal=terminal)
    t, n = _trajectory(prob, r["path"])
    return Bound(
        r["fuel_g"],
        r["time_s"],
        r["real_time_s"],
        ref["fuel_g"],
        ref["time_s"],
        max_time_s if time_price_g_s is None else None,
        r["price_g_s"],
        r["dual_fuel_g"],
        t,
        n,
        dict(prob.settings),
        prob,
    )


def front_fuel(front: list[dict], time_s: float) -> float:
    """The least fuel per cycle [g] at cycle time ``time_s`` [s] on a front (points of :func:`bound_front`): the
    lower convex hull through the points, linear between them, the fastest point's fuel below its time and the
    slowest's beyond. Each point is an optimum at a price, so the hull is a lower bound of the constrained optimum
    on the grid at any time between them."""
    pts = sorted((p["cycle_time_s"], p["fuel_g_per_cycle"]) for p in front)
    hull: list[tuple[float, float]] = []
    for p in pts:  # lower hull (monotone chain)
        while (
            len(hull) >= 2
            and (hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1]) - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])
            <= 0
        ):
            hull.pop()
        hull.append(p)
    ts, fs = np.array([h[0] for h in hull]), np.array([h[1] for h in hull])
    # the fuel never rises with more time (the slowest optimum is the least fuel at any longer time)
    fs = np.minimum.accumulate(fs)
    return float(np.interp(time_s, ts, fs))


def bound_front(problem: BoundProblem, prices_g_s) -> list[dict]:
    """The fuel-against-cycle-time front: the optimum (end speed = start speed) for each price per second [g/s],
    per cycle."""
    out = []
    reps = problem.settings["repetitions"]
    for pr in prices_g_s:
        r = problem.solve(time_price_g_s=float(pr))
        out.append(
            {"time_price_g_s": float(pr), "fuel_g_per_cycle": r["fuel_g"] / reps, "cycle_time_s": r["time_s"] / reps}
        )
    return out


def strategy_path(problem: BoundProblem, strategy, system) -> np.ndarray:
    """A strategy run on the quasi-static plant and put on the grid: its target followed at once within the
    physical rate (full-load torque less the pump's over the inertia up, the pump's less the motoring torque
    down), at each stage end the grid node nearest the speed among those the plant can reach from the last node
    (a feasible move of the stage arrays). A node path to compare with the optimum on the same plant and grid. A
    strategy's pump power limit (``eco``) is not applied: the plant has no torque limiter."""
    from mobilecosim.cycles.strategies import StrategyInputs, parse_strategy

    strat = parse_strategy(strategy)
    strat.prepare(system)
    strat.reset()
    pl, dem = problem.plant, problem.demand
    rated = system.rated_speed_rpm * RPM_RAD_S
    n = strat.start_speed_rad_s(StrategyInputs(0.0, 0.0, rated, 0.0)) / RPM_RAD_S
    n = min(max(n, problem.speeds_rpm[0]), problem.speeds_rpm[-1])
    J = pl.inertia_kg_m2
    nodes = [problem.node(n)]
    h = dem.h_s
    tnext = 0.0
    target = n
    k = 0
    for g in range(dem.q_m3_s.size):
        t = g * h
        if t >= tnext - 1e-12:
            target = strat(StrategyInputs(t, float(dem.q_m3_s[g]), n * RPM_RAD_S, float(dem.p_Pa[g]))) / RPM_RAD_S
            tnext = t + strat.period_s
        p_bar = float(dem.p_Pa[g]) / BAR_PA
        _qm, _q, tp = _pump_at(
            pl.p_bar, pl.fractions, pl.speeds_rpm, pl.pump_torque_Nm, pl.q_max_m3_s, p_bar, float(dem.q_m3_s[g]), n
        )
        tfl = float(np.interp(n, pl.e_speeds_rpm, pl.full_load_Nm))
        tmo = float(np.interp(n, pl.e_speeds_rpm, pl.motoring_Nm))
        up = max(tfl - tp, 0.0) / J / RPM_RAD_S * h
        down = max(tp - tmo, 0.0) / J / RPM_RAD_S * h
        n = min(max(target, n - down), n + up)
        n = min(max(n, problem.speeds_rpm[0]), problem.speeds_rpm[-1])
        if (g + 1) % problem.m == 0 or g + 1 == dem.q_m3_s.size:
            i = nodes[-1]
            moves = np.flatnonzero(np.isfinite(problem.fuel[k, i]))
            if moves.size == 0:
                nodes.append(problem.node(n))  # no feasible move: the path is infeasible (path_figures: inf)
            else:
                js = i + moves - problem.w
                nodes.append(int(js[np.argmin(np.abs(problem.speeds_rpm[js] - n))]))
            k += 1
    return np.array(nodes)


BOUND_OPTIONS = (
    "speed_step_rpm",
    "stage_s",
    "torque_reserve_pct",
    "min_rpm",
    "max_rpm",
    "up_rpm_s",
    "down_rpm_s",
    "max_time_s",
    "time_price_g_s",
    "start_rpm",
)


def parse_bound_options(text: str | None) -> dict:
    """``KEY=VALUE,...`` (keys :data:`BOUND_OPTIONS`, numbers in the keys' units) -> options of
    :func:`optimal_speed_bound`; '' or None: the defaults."""
    out: dict[str, float] = {}
    for tok in [t.strip() for t in (text or "").split(",") if t.strip()]:
        k, eq, v = tok.partition("=")
        k = k.strip()
        if not eq or k not in BOUND_OPTIONS:
            raise InputError(f"bound option '{tok}': write KEY=VALUE with KEY one of {', '.join(BOUND_OPTIONS)}")
        try:
            x = float(v)
        except ValueError:
            raise InputError(f"bound option {k}={v.strip()!r} is not a number", key=k) from None
        if not math.isfinite(x):
            raise InputError(f"bound option {k}={v.strip()!r} is not finite", key=k)
        if k in out:
            raise InputError(f"bound option {k} given twice", key=k)
        out[k] = x
    if "max_time_s" in out and "time_price_g_s" in out:
        raise InputError("bound options max_time_s and time_price_g_s: give one (a constraint or a price)")
    return out


# the causal rule distilled from the bound (docs/cycles.md, "A rule from the bound"): the fit's search grid
RULE_FLOOR_STEP_RPM = 5.0
RULE_RESERVE_STEP_PCT = 0.25
RULE_RESERVE_MAX_PCT = 20.0
RULE_RATE_PERCENTILE = 99.0  # the rule's rate limits: this percentile of the optimum's own rates
RULE_RATE_ROUND_RPM_S = 100.0


def rule_samples(bound: Bound, q_per_rad_m3: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per stage of ``bound``'s trajectory: the flow-limit speed of the stage's mean demanded flow
    (Q_d / ``q_per_rad_m3`` [m^3 per rad], feed_forward's), the stage's highest pressure [Pa], the optimum's mean
    speed over the stage [r/min] and its rate of change [r/min per s] (real time)."""
    prob = bound.problem
    d, m = prob.demand, prob.m
    K = prob.fuel.shape[0]
    q = np.array([d.q_m3_s[k * m : (k + 1) * m].mean() for k in range(K)])
    p = np.array([d.p_Pa[k * m : (k + 1) * m].max() for k in range(K)])
    n = bound.speed_rpm
    n_flow = q / q_per_rad_m3 / RPM_RAD_S
    rate = np.diff(n) / np.diff(bound.time_s_points)
    return n_flow, p, 0.5 * (n[1:] + n[:-1]), rate


def fit_speed_rule(cycles, system, **grid) -> dict:
    """The causal rule n = max(``min_rpm``, (1 + ``flow_reserve_pct``/100) n_flow(Q_d)) fitted by least squares
    (over a grid of ``RULE_FLOOR_STEP_RPM`` and ``RULE_RESERVE_STEP_PCT``) to the bound's stage speeds on
    ``cycles`` (names or files) on ``system``; the rate limits ``up_rpm_s``, ``down_rpm_s`` are the
    ``RULE_RATE_PERCENTILE`` percentile of the optimum's rates up and down, rounded to ``RULE_RATE_ROUND_RPM_S``.
    Returns the parameters of ``bound_rule`` and the fit's rms speed error [r/min]."""
    from mobilecosim.cycles.strategies import FeedForward

    ff = FeedForward()
    ff.prepare(system)
    bounds = [optimal_speed_bound(c, system=system, **grid) for c in cycles]
    parts = [rule_samples(b, ff._q_per_rad) for b in bounds]
    n_flow = np.concatenate([s[0] for s in parts])
    n_opt = np.concatenate([s[2] for s in parts])
    rate = np.concatenate([s[3] for s in parts])
    lo, hi = float(bounds[0].problem.speeds_rpm[0]), float(bounds[0].problem.speeds_rpm[-1])  # the bound's range
    floors = np.arange(lo, hi + 1e-9, RULE_FLOOR_STEP_RPM)
    reserves = np.arange(0.0, RULE_RESERVE_MAX_PCT + 1e-9, RULE_RESERVE_STEP_PCT)
    best = (math.inf, floors[0], reserves[0])
    for r in reserves:
        pred = np.minimum(np.maximum(floors[:, None], (1.0 + r / 100.0) * n_flow[None, :]), hi)
        sse = ((pred - n_opt[None, :]) ** 2).sum(axis=1)
        i = int(np.argmin(sse))
        if sse[i] < best[0]:
            best = (float(sse[i]), float(floors[i]), float(r))
    sse, floor, reserve = best

    def rounded(x):
        return float(max(RULE_RATE_ROUND_RPM_S, round(x / RULE_RATE_ROUND_RPM_S) * RULE_RATE_ROUND_RPM_S))

    return {
        "min_rpm": floor,
        "max_rpm": float(hi),
        "flow_reserve_pct": reserve,
        "up_rpm_s": rounded(np.percentile(rate[rate > 0], RULE_RATE_PERCENTILE)),
        "down_rpm_s": rounded(np.percentile(-rate[rate < 0], RULE_RATE_PERCENTILE)),
        "rms_error_rpm": math.sqrt(sse / n_opt.size),
        "samples": int(n_opt.size),
    }
