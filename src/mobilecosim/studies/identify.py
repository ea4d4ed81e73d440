"""Identification of uncertain engine parameters from a measured BSFC map, with the data sheet still met.

The problem (docs/theory/engine.md, "Identification from a measured map")::

    minimise  sum_i ((b_model,i(theta) - b_meas,i) / sigma_i)^2     over the measured points i inside full load

``theta`` is a chosen subset of :data:`CANDIDATES` (the smoke-limit loss scale, the Chen-Flynn constants B, C, D, the
two exponents of the Woschni-Anisits burn duration, the Woschni scale). For every ``theta`` the engine is first
calibrated to its data sheet (:func:`mobilecosim.engine.calibration.calibrate`: Watson reference duration for MBT at
the data-sheet timing, Chen-Flynn A for the rated torque, the full-load fuel and MBT tables), so the data sheet is
met at every iterate: the calibration is nested inside the residual. Where the calibration would need a negative
Chen-Flynn A, A stays at its bound 0 and the data sheet's rated BSFC becomes one more residual row (a stiff constraint,
:data:`DATASHEET_SIGMA_REL`). ``b_model,i`` is the model's BSFC at the measured
speed and brake torque, with the calibrated (static) injection timing of that speed, as the engine runs at part load
(:mod:`mobilecosim.engine.part_load`): the fuel is found by a secant search on the torque.

``sigma_i`` = :data:`SIGMA_REL` x the measured BSFC (the digitised maps' stated cell accuracy, ±1-2 %): the weights
are equal in relative terms. The parameter covariance is the Gauss-Newton one scaled by the residual variance
(``s^2 (J^T J)^-1``, s^2 = SSR / (m - p)), because the model error, not the stated cell accuracy, dominates the
residual; the bootstrap (resampling the map points) gives a second interval that does not rest on equal variances.

Which parameters the map can determine is decided from the Jacobian at the start values (:func:`choose_identifiable`):
columns normalised, a parameter whose normalised sensitivity is below :data:`MIN_SENSITIVITY` or that makes the
normalised Jacobian ill-conditioned (smallest singular value below :data:`MIN_SINGULAR_VALUE`, or a correlation with
another above :data:`MAX_CORRELATION`) is held at its source value and reported as such.
"""

from __future__ import annotations

import datetime as _dt
import math
import re
import time
from dataclasses import dataclass, field

import numpy as np

from mobilecosim.engine.calibration import calibrate
from mobilecosim.engine.engine import Engine
from mobilecosim.engine.measured_map import MeasuredMap, load_measured_map
from mobilecosim.errors import InputError, SimulationError
from mobilecosim.studies.compare_map import model_at_points

# candidate parameters: key -> scale of the optimiser's variable x = (theta - theta_source) / scale [unit of the key]
# (the scale is a typical size of a plausible change: it conditions the problem and sets the finite-difference step,
# the result does not depend on it)
CANDIDATES: dict[str, float] = {
    "smoke_loss_scale_1": 0.1,  # Heywood's typical 2 % loss at lambda 1.4 is s = 0.216 (combustion.py)
    "cf_b_1": 0.005,  # Chen & Flynn 1965 source value 0.005
    "cf_c_Pa_s_m": 9000.0,  # Chen & Flynn 1965 source value 9000 Pa s/m
    "cf_d_Pa_s2_m2": 90.0,  # Chen & Flynn 1965 source value 90 Pa s^2/m^2
    "watson_duration_phi_exp_1": 0.3,  # Woschni & Anisits 1974: 0.6
    "watson_duration_speed_exp_1": 0.25,  # Woschni & Anisits 1974: 0.5
    "woschni_scale_1": 0.2,  # Woschni 1967: 1 (no scaling)
}
# dimensionless parameters of the combustion laws, not of one engine's build: the ones a cross-prediction carries
# from one engine to another. Not carried: the Chen-Flynn C, D (MEP per piston speed of one engine's mechanism) and
# the Woschni scale (it absorbs the chamber, swirl and cooling of one engine: carried from the high-swirl CI37 to the
# air-cooled CI119 it makes CI119's data sheet unreachable, rated BSFC 14 % off; docs/theory/engine.md)
TRANSFERABLE = (
    "smoke_loss_scale_1",
    "cf_b_1",
    "watson_duration_phi_exp_1",
    "watson_duration_speed_exp_1",
)
SIGMA_REL = 0.015  # stated accuracy of a digitised map cell: ±1-2 % (ADVISOR/Heywood maps), the middle
FD_STEP = 0.1  # forward-difference step in x (a tenth of the scale): BSFC changes of 0.1-1 %, far above the
# evaluation noise (compare_map: cyclic convergence 1e-6, torque 1e-5; calibration tolerances ~1e-5)
MIN_SENSITIVITY = 1.0  # ||J_j|| in sigma units per scale: a change of one scale moves the fit by less than one
# sigma overall -> not determinable from this map
MIN_SINGULAR_VALUE = 0.05  # of the column-normalised Jacobian: a direction this weak has its variance inflated
# by 1/0.05^2 = 400 against an orthogonal design
MAX_CORRELATION = 0.95  # |correlation| of two estimates above which one of them is held (conventional bound)
CONFIDENCE = 0.95
N_BOOTSTRAP = 2000  # resamples of the map points (percentile interval; the error of a 2.5 % quantile ~0.4 %)
BOOTSTRAP_SEED = 20261222
DEFAULT_TABLE_STEP_RPM = 500.0  # calibration table step inside the fit (the maps' speed step: every measured speed
# is a table node, so the part-load timing there is the calibrated one, not an interpolation)
MAX_NFEV = 20  # least_squares: residual evaluations (each one a calibration + the map)
DATASHEET_SIGMA_REL = 2.0e-4  # the rated BSFC as a constraint: the calibration's own torque tolerance (TORQUE_RTOL);
# nonzero only where the Chen-Flynn A is clamped at 0 (the data want less constant friction than the rated point
# leaves), which keeps the problem continuous across that bound instead of refusing the iterate
PENALTY = 1.0e3  # residual [sigma] of every point at an iterate where the data sheet cannot be met (far above any
# real residual: the step is rejected)
START_OFFSET = 0.5  # a source value on a bound (the smoke-limit loss scale's 0) starts this far inside it, in x:
# the trust-region reflective method scales steps by the distance to the bound and would not leave it


@dataclass(frozen=True)
class MapData:
    """Measured points inside the full-load curve: speed [r/min], brake torque [N m], BSFC [g/kWh]."""

    speed_rpm: np.ndarray
    torque_Nm: np.ndarray
    bsfc_g_kWh: np.ndarray
    name: str = ""

    def __post_init__(self):
        n = len(self.speed_rpm)
        if n == 0 or len(self.torque_Nm) != n or len(self.bsfc_g_kWh) != n:
            raise InputError("measured map: speed, torque and BSFC need the same, non-zero number of points")

    @classmethod
    def from_measured(cls, mm: MeasuredMap) -> "MapData":
        """The data cells (at or below the full-load curve) of a measured map; the others are never compared."""
        i = mm.inside_full_load()
        return cls(mm.speed_rpm[i], mm.torque_Nm[i], mm.bsfc_g_kWh[i], name=mm.name)

    def subset(self, idx) -> "MapData":
        return MapData(self.speed_rpm[idx], self.torque_Nm[idx], self.bsfc_g_kWh[idx], self.name)


def model_bsfc(engine: Engine, data: MapData) -> np.ndarray:
    """The model's BSFC [g/kWh] at every measured (speed, torque), at the calibrated timing
    (:func:`mobilecosim.studies.compare_map.model_at_points`); raises :class:`_Infeasible` naming the first point
    the model cannot run."""
    out = model_at_points(engine, data.speed_rpm, data.torque_Nm)
    if not np.all(out["ok"]):
        i = int(np.flatnonzero(~out["ok"])[0])
        raise _Infeasible(
            f"measured point {data.torque_Nm[i]:g} N m at {data.speed_rpm[i]:g} r/min: {out['reason'][i]}"
        )
    return out["bsfc_g_kWh"]


class _Infeasible(Exception):
    """The calibration or a map point fails at these parameter values (the data sheet cannot be met there)."""


class _Budget(Exception):
    """The identification's time budget is spent."""


class MapModel:
    """theta (a dict of candidate values) -> calibrated engine -> model BSFC at the map points, cached."""

    def __init__(self, base_params, datasheet, data: MapData, *, table_step_rpm: float = DEFAULT_TABLE_STEP_RPM):
        self.base, self.ds, self.data, self.table_step = base_params, datasheet, data, table_step_rpm
        self._cache: dict[tuple, tuple[np.ndarray, Engine]] = {}
        self.evaluations = 0
        self.seconds = 0.0

    def engine(self, theta: dict) -> Engine:
        return self._eval(theta)[1]

    def bsfc(self, theta: dict) -> np.ndarray:
        return self._eval(theta)[0]

    def _eval(self, theta: dict):
        key = tuple(sorted((k, float(v)) for k, v in theta.items()))
        if key not in self._cache:
            t = time.perf_counter()
            try:
                e0 = Engine(self.base.replace(**{k: float(v) for k, v in theta.items()}))
                eng, cal = calibrate(e0, self.ds, table_step_rpm=self.table_step, clamp_friction_offset=True, log=None)
                b = model_bsfc(eng, self.data)
                self._cache[key] = (b, eng, rated_fuel_deviation(cal, self.ds))
            except (SimulationError, InputError, _Infeasible) as exc:
                self._cache[key] = (None, str(exc), None)
            finally:
                self.seconds += time.perf_counter() - t
            self.evaluations += 1
        b, eng, dev = self._cache[key]
        if b is None:
            raise _Infeasible(eng)
        return b, eng

    def rated_deviation(self, theta: dict) -> float:
        """Relative deviation of the rated-point fuel (= BSFC at rated) from the data sheet's [-]: 0 unless the
        Chen-Flynn A had to be clamped at 0."""
        self._eval(theta)
        key = tuple(sorted((k, float(v)) for k, v in theta.items()))
        return self._cache[key][2]


def rated_fuel_deviation(cal, ds) -> float:
    """(calibrated full-load fuel at the rated speed) / (data-sheet fuel) - 1 of a calibration result [-]."""
    i = int(np.argmin(np.abs(np.asarray(cal.speeds_rpm) - ds.rated_speed_rpm)))
    return float(cal.fuel_mg[i] / ds.rated_fuel_mg_per_cycle() - 1.0)


def _bounds(key: str) -> tuple[float, float]:
    """The parameter schema's allowed range of ``key`` (ge/le or gt/lt)."""
    from mobilecosim.engine.params import EngineParams

    lo, hi = -math.inf, math.inf
    for m in EngineParams.model_fields[key].metadata:
        for a, side in (("ge", 0), ("gt", 0), ("le", 1), ("lt", 1)):
            v = getattr(m, a, None)
            if v is not None:
                if side == 0:
                    lo = float(v)
                else:
                    hi = float(v)
    return lo, hi


@dataclass
class Identifiability:
    """Sensitivities, singular values and correlations of the Jacobian at the start values (column-normalised)."""

    keys: list[str]
    sensitivity: dict[str, float]  # ||J_j|| [sigma per scale]
    singular_values: list[float]  # of the column-normalised Jacobian, descending
    correlation: list[list[float]]  # of the estimates of all candidates ((J^T J)^-1; NaN if singular)
    chosen: list[str]
    held: dict[str, str]  # key -> why it is held at its source value


def _jacobian(fun, x: np.ndarray, f0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Forward differences with the step FD_STEP in x, taken backwards where the forward step leaves the bounds."""
    J = np.empty((len(f0), len(x)))
    for j in range(len(x)):
        h = FD_STEP if x[j] + FD_STEP <= hi[j] else -FD_STEP
        for hh in (h, -h):  # the other side when the data sheet cannot be met on the first
            if not (lo[j] <= x[j] + hh <= hi[j]):
                continue
            xp = x.copy()
            xp[j] += hh
            try:
                J[:, j] = (fun(xp) - f0) / hh
                break
            except _Infeasible:
                continue
        else:
            raise SimulationError(f"identify: no finite-difference step of parameter {j} meets the data sheet")
    return J


def _correlation(J: np.ndarray) -> np.ndarray:
    try:
        cov = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        return np.full((J.shape[1], J.shape[1]), np.nan)
    d = np.sqrt(np.abs(np.diag(cov)))
    return cov / np.outer(d, d)


def choose_identifiable(J: np.ndarray, keys: list[str]) -> Identifiability:
    """Choose the parameters the map can determine from the Jacobian ``J`` (sigma units per scale, columns = keys)."""
    sens = np.linalg.norm(J, axis=0)
    held: dict[str, str] = {}
    chosen = [k for k, s in zip(keys, sens) if s >= MIN_SENSITIVITY]
    for k, s in zip(keys, sens):
        if s < MIN_SENSITIVITY:
            held[k] = f"sensitivity {s:.3g} sigma per scale < {MIN_SENSITIVITY:g}"
    while len(chosen) > 1:
        cols = [keys.index(k) for k in chosen]
        Jn = J[:, cols] / sens[cols]
        _, sv, vt = np.linalg.svd(Jn, full_matrices=False)
        corr = _correlation(Jn)
        np.fill_diagonal(corr, 0.0)
        if np.nanmax(np.abs(corr)) > MAX_CORRELATION:
            i, j = np.unravel_index(int(np.nanargmax(np.abs(corr))), corr.shape)
            drop = i if sens[cols[i]] < sens[cols[j]] else j
            other = chosen[j if drop == i else i]
            held[chosen[drop]] = (
                f"correlation {corr[i, j]:+.3f} with {other} beyond ±{MAX_CORRELATION:g}"
                " (the less sensitive of the two)"
            )
        elif sv[-1] < MIN_SINGULAR_VALUE:
            drop = int(np.argmax(np.abs(vt[-1])))
            held[chosen[drop]] = (
                f"smallest normalised singular value {sv[-1]:.3g} < {MIN_SINGULAR_VALUE:g}; this parameter has the "
                f"largest share ({abs(vt[-1][drop]):.2f}) of that direction"
            )
        else:
            break
        chosen.pop(drop)
    Jn_all = J / np.where(sens > 0, sens, 1.0)
    sv_all = np.linalg.svd(Jn_all, compute_uv=False)
    return Identifiability(
        list(keys),
        {k: float(s) for k, s in zip(keys, sens)},
        [float(s) for s in sv_all],
        _correlation(Jn_all).tolist(),
        chosen,
        held,
    )


@dataclass
class IdentifyResult:
    """What :func:`identify` found (engineering units of each key)."""

    map_name: str
    source_values: dict[str, float]
    values: dict[str, float]
    jacobian_interval: dict[str, tuple[float, float]]
    bootstrap_interval: dict[str, tuple[float, float]]
    correlation: list[list[float]]  # of the identified parameters (order: identified)
    identified: list[str]
    held: dict[str, str]
    identifiability: Identifiability
    rms_before_pct: float
    rms_after_pct: float
    max_before_pct: float
    max_after_pct: float
    residuals: list[dict]  # per point: speed, torque, measured, before, after, errors
    evaluations: int
    seconds: float
    seconds_per_evaluation: float
    engine: Engine = field(repr=False)
    status: str = ""
    rated_bsfc_deviation_pct: float = 0.0  # model - data sheet at the rated point (0 unless A is at its bound 0)

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("engine", "identifiability")}
        d["identifiability"] = self.identifiability.__dict__
        return d


def rms_pct(model: np.ndarray, meas: np.ndarray) -> float:
    """RMS of the relative BSFC error [%]."""
    return float(100.0 * np.sqrt(np.mean(((model - meas) / meas) ** 2)))


def identify(
    base_params,
    datasheet,
    data: MapData,
    *,
    candidates=tuple(CANDIDATES),
    fixed: dict | None = None,
    table_step_rpm: float = DEFAULT_TABLE_STEP_RPM,
    max_nfev: int = MAX_NFEV,
    max_seconds: float | None = None,
    log=None,
) -> IdentifyResult:
    """Identify the determinable ones of ``candidates`` from the measured map ``data``, the engine calibrated to
    ``datasheet`` at every iterate. ``base_params``: the (uncalibrated or calibrated) engine set the candidates
    start from (their source values); ``fixed``: values set before anything (e.g. transferred ones);
    ``max_seconds``: stop at the best iterate so far once the evaluations have cost this long (the status says so)."""
    from scipy.optimize import least_squares
    from scipy.stats import t as student_t

    log = log or (lambda *_: None)
    for k in candidates:
        if k not in CANDIDATES:
            raise InputError(f"identify: unknown parameter '{k}'; allowed: {', '.join(CANDIDATES)}")
    base = base_params.replace(**fixed) if fixed else base_params
    model = MapModel(base, datasheet, data, table_step_rpm=table_step_rpm)
    keys = list(candidates)
    src = {k: float(getattr(base, k)) for k in keys}
    lo_all = np.array([(_bounds(k)[0] - src[k]) / CANDIDATES[k] for k in keys])
    hi_all = np.array([(_bounds(k)[1] - src[k]) / CANDIDATES[k] for k in keys])
    meas = data.bsfc_g_kWh
    sigma = SIGMA_REL * meas

    def theta_of(x, ks):
        return {k: src[k] + xi * CANDIDATES[k] for k, xi in zip(ks, x)}

    def resid(x, ks):  # the map's cells, then the data sheet's rated BSFC as a constraint row
        th = theta_of(x, ks)
        return np.append((model.bsfc(th) - meas) / sigma, model.rated_deviation(th) / DATASHEET_SIGMA_REL)

    x0 = np.zeros(len(keys))
    try:
        r0 = resid(x0, keys)
    except _Infeasible as exc:
        raise SimulationError(f"identify: the engine cannot be calibrated at the source values ({exc})") from None
    b0 = model.bsfc(theta_of(x0, keys))
    log(
        f"start (source values, calibrated to the data sheet): RMS {rms_pct(b0, meas):.2f} %; one evaluation "
        f"(calibration + {len(meas)} points) {model.seconds:.1f} s"
    )
    J0 = _jacobian(lambda x: resid(x, keys), x0, r0, lo_all, hi_all)
    ident = choose_identifiable(J0, keys)
    for k, why in ident.held.items():
        log(f"  held at source {k} = {src[k]:g}: {why}")
    ks = ident.chosen
    if not ks:
        raise SimulationError("identify: the map determines none of the candidate parameters")
    cols = [keys.index(k) for k in ks]
    lo, hi = lo_all[cols], hi_all[cols]
    log(f"identifying {', '.join(ks)}")

    jac_cache: dict[tuple, np.ndarray] = {}
    best = {"x": None, "cost": math.inf}

    def f(x):  # an iterate where the data sheet cannot be met costs PENALTY: the trust region shrinks away from it
        if max_seconds is not None and model.seconds > max_seconds and best["x"] is not None:
            raise _Budget()
        try:
            r = resid(x, ks)
            if float(r @ r) < best["cost"]:
                best.update(x=np.array(x, float), cost=float(r @ r))
            rms = 100.0 * float(np.sqrt(np.mean((SIGMA_REL * r[:-1]) ** 2)))
            log(f"  iterate: map RMS {rms:.3f} %, {model.evaluations} evaluations")
            return r
        except _Infeasible as exc:
            log(f"  iterate {theta_of(x, ks)} rejected: {exc}")
            return np.full(len(meas) + 1, PENALTY)

    def fj(x):
        return resid(x, ks)

    def jac(x):
        key = tuple(np.round(x, 12))
        if key not in jac_cache:
            jac_cache[key] = _jacobian(fj, x, fj(x), lo, hi)
        return jac_cache[key]

    status = ""
    xs = np.clip(x0[cols], lo + START_OFFSET, hi - START_OFFSET)
    try:
        sol = least_squares(
            f, xs, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0, max_nfev=max_nfev, xtol=1e-3, ftol=1e-4
        )
        x = sol.x
        status = sol.message
    except _Budget:
        x = best["x"]
        status = f"stopped at the time budget of {max_seconds:g} s: the best iterate so far (not converged)"
    except _Infeasible as exc:
        raise SimulationError(f"identify: the data sheet cannot be met at the start values ({exc})") from None
    log(f"  {status}; {model.evaluations} evaluations, {model.seconds:.0f} s")
    r = fj(x)
    J = jac(x)
    m, p = len(meas), len(ks)
    dof = max(m - p, 1)
    s2 = float(r[:m] @ r[:m]) / dof  # the map cells' residual variance (the constraint row is no measurement)
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        cov = np.full((p, p), np.nan)
    tq = float(student_t.ppf(0.5 + CONFIDENCE / 2, dof))
    half = tq * np.sqrt(np.abs(np.diag(cov)))
    d = np.sqrt(np.abs(np.diag(cov)))
    corr = (cov / np.outer(d, d)).tolist()
    # bootstrap over the map points, linearised at the optimum: each resample takes one Gauss-Newton step from x
    # with the optimum's Jacobian rows of the drawn points (a full refit per resample costs a whole identification)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    xb = np.empty((N_BOOTSTRAP, p))
    for b in range(N_BOOTSTRAP):
        idx = np.append(rng.integers(0, m, m), m)  # the data-sheet row is always in
        step, *_ = np.linalg.lstsq(J[idx], -r[idx], rcond=None)
        xb[b] = np.clip(x + step, lo, hi)
    qlo, qhi = np.percentile(xb, [100 * (1 - CONFIDENCE) / 2, 100 * (1 + CONFIDENCE) / 2], axis=0)
    theta = theta_of(x, ks)
    values = {k: theta.get(k, src[k]) for k in keys}
    # intervals end at the parameter's allowed range (a loss scale below 0 is no value of the model)
    ji = {
        k: (
            max(theta[k] - half[i] * CANDIDATES[k], _bounds(k)[0]),
            min(theta[k] + half[i] * CANDIDATES[k], _bounds(k)[1]),
        )
        for i, k in enumerate(ks)
    }
    bi = {k: (src[k] + qlo[i] * CANDIDATES[k], src[k] + qhi[i] * CANDIDATES[k]) for i, k in enumerate(ks)}
    b1 = model.bsfc(theta)
    rows = []
    for i in range(m):
        rows.append(
            {
                "speed_rpm": float(data.speed_rpm[i]),
                "torque_Nm": float(data.torque_Nm[i]),
                "bsfc_measured_g_kWh": float(meas[i]),
                "bsfc_before_g_kWh": float(b0[i]),
                "bsfc_after_g_kWh": float(b1[i]),
                "error_before_pct": float(100 * (b0[i] / meas[i] - 1)),
                "error_after_pct": float(100 * (b1[i] / meas[i] - 1)),
            }
        )
    return IdentifyResult(
        map_name=data.name,
        source_values=src,
        values=values,
        jacobian_interval=ji,
        bootstrap_interval=bi,
        correlation=corr,
        identified=list(ks),
        held=ident.held,
        identifiability=ident,
        rms_before_pct=rms_pct(b0, meas),
        rms_after_pct=rms_pct(b1, meas),
        max_before_pct=float(100 * np.max(np.abs(b0 / meas - 1))),
        max_after_pct=float(100 * np.max(np.abs(b1 / meas - 1))),
        residuals=rows,
        evaluations=model.evaluations,
        seconds=model.seconds,
        seconds_per_evaluation=model.seconds / max(model.evaluations, 1),
        engine=model.engine(theta),
        status=status,
        rated_bsfc_deviation_pct=100.0 * model.rated_deviation(theta),
    )


def identified_params(base_params, datasheet, res: IdentifyResult, *, table_step_rpm: float, name: str | None = None):
    """The engine set with the identified values (sources give the map, the date and the 95 % intervals), calibrated
    to ``datasheet`` at ``table_step_rpm``."""
    from mobilecosim.engine.calibration import calibrated_params

    theta = {k: res.values[k] for k in res.identified}
    e0 = Engine(base_params.replace(**theta))
    _, cal = calibrate(e0, datasheet, table_step_rpm=table_step_rpm, clamp_friction_offset=True, log=None)
    new = calibrated_params(e0.params, cal, name=name)
    srcs = new.sources
    day = _dt.date.today().isoformat()
    for k in res.identified:
        a, b = res.jacobian_interval[k]
        c, d = res.bootstrap_interval[k]
        srcs[k] = (
            f"identified by `mobilecosim engine identify` on {day} from measured map '{res.map_name}' "
            f"(BSFC RMS {res.rms_before_pct:.2f} -> {res.rms_after_pct:.2f} %); 95 % interval {a:.4g}..{b:.4g} "
            f"(Jacobian), {c:.4g}..{d:.4g} (bootstrap over the map points)"
        )
    for k, why in res.held.items():
        srcs[k] = f"{srcs.get(k, '')} (held at this value by `engine identify`: {why})"
    if cal.cf_a_Pa == 0.0:
        srcs["cf_a_Pa"] = (
            f"{srcs.get('cf_a_Pa', '')}; at its bound 0 (`engine identify`: the map wants less constant friction "
            f"than the rated point leaves; rated BSFC {rated_fuel_deviation(cal, datasheet) * 100:+.3f} % off the "
            f"data sheet)"
        )
    desc = (
        f"{(base_params._description or '').strip()} Identified from the measured map '{res.map_name}' by `mobilecosim "
        f"engine identify`: {', '.join(res.identified)} (values and 95 % intervals in their sources; the rest from the "
        f"data sheet by the usual calibration)."
    ).strip()
    return type(new).from_values(
        new.model_dump(), sources=srcs, name=name or new.name, origin="<identify>", description=desc
    )


def per_speed_summary(data: MapData, bsfc_g_kWh: np.ndarray) -> list[dict]:
    """At every measured speed, over the data cells (full load excluded as data says): the minimum BSFC [g/kWh], its
    torque [N m] and grid index, the highest cell's torque and the rise [%] from the minimum to it. ``bsfc_g_kWh``:
    the values to summarise at the map's points (the measured ones or a model's)."""
    out = []
    for n in np.unique(data.speed_rpm):
        idx = np.flatnonzero(data.speed_rpm == n)
        idx = idx[np.argsort(data.torque_Nm[idx])]
        b = bsfc_g_kWh[idx]
        i = int(np.argmin(b))
        out.append(
            {
                "speed_rpm": float(n),
                "min_bsfc_g_kWh": float(b[i]),
                "torque_at_min_Nm": float(data.torque_Nm[idx[i]]),
                "grid_index_at_min": i,
                "torque_top_Nm": float(data.torque_Nm[idx[-1]]),
                "bsfc_top_g_kWh": float(b[-1]),
                "rise_to_top_pct": float(100.0 * (b[-1] / b[i] - 1.0)),
            }
        )
    return out


def compare_shape(data: MapData, model_bsfc_g_kWh: np.ndarray) -> dict:
    """Model against measured over the map: RMS and max |error| [%], and per speed the minimum's torque (grid steps
    apart) and the rise to the highest cell, model beside measured (percentage points apart)."""
    meas = data.bsfc_g_kWh
    sm, sb = per_speed_summary(data, meas), per_speed_summary(data, model_bsfc_g_kWh)
    rows = []
    for a, b in zip(sm, sb):
        rows.append(
            {
                "speed_rpm": a["speed_rpm"],
                "min_measured_g_kWh": a["min_bsfc_g_kWh"],
                "min_model_g_kWh": b["min_bsfc_g_kWh"],
                "torque_at_min_measured_Nm": a["torque_at_min_Nm"],
                "torque_at_min_model_Nm": b["torque_at_min_Nm"],
                "min_grid_steps_apart": abs(a["grid_index_at_min"] - b["grid_index_at_min"]),
                "rise_measured_pct": a["rise_to_top_pct"],
                "rise_model_pct": b["rise_to_top_pct"],
                "rise_diff_points": b["rise_to_top_pct"] - a["rise_to_top_pct"],
            }
        )
    err = model_bsfc_g_kWh / meas - 1.0
    return {
        "rms_pct": rms_pct(model_bsfc_g_kWh, meas),
        "max_abs_pct": float(100 * np.max(np.abs(err))),
        "max_signed_pct": float(100 * err[int(np.argmax(np.abs(err)))]),
        "per_speed": rows,
    }


def transfer(res: IdentifyResult, keys=TRANSFERABLE) -> dict[str, float]:
    """The identified values of the transferable (dimensionless) parameters among ``keys``."""
    return {k: float(res.values[k]) for k in res.identified if k in keys}


def predict(base_params, datasheet, data: MapData, values: dict, *, table_step_rpm=DEFAULT_TABLE_STEP_RPM):
    """Engine ``base_params`` with ``values`` set, calibrated to its own ``datasheet``, against the map ``data``:
    (calibrated engine, model BSFC [g/kWh] at the map points, :func:`compare_shape` of the two)."""
    m = MapModel(base_params, datasheet, data, table_step_rpm=table_step_rpm)
    try:
        b, eng = m._eval(values)
    except _Infeasible as exc:
        raise SimulationError(f"predict: the engine cannot be calibrated with {values} ({exc})") from None
    shape = compare_shape(data, b)
    shape["rated_bsfc_deviation_pct"] = 100.0 * m.rated_deviation(values)  # 0 unless Chen-Flynn A is at 0
    return eng, b, shape


def load_map_data(name_or_path) -> MapData:
    """The data cells of a measured map (shipped name or CSV path; :func:`mobilecosim.engine.load_measured_map`)."""
    return MapData.from_measured(load_measured_map(name_or_path))


def identify_map(machine, measured_map, *, candidates=tuple(CANDIDATES), log=None) -> IdentifyResult:
    """:func:`identify` for a machine (name, path or :class:`~mobilecosim.machine.Machine`) and a measured map (shipped
    name, path or :class:`~mobilecosim.engine.measured_map.MeasuredMap`): its engine set's values are the start,
    its data sheet is met at every iterate. Nothing is written (:func:`identified_params` gives the set)."""
    from mobilecosim.machine import Machine, load_machine

    m = machine if isinstance(machine, Machine) else load_machine(machine)
    if m.datasheet is None:
        raise InputError(f"machine '{m.name}' has no data sheet: identify calibrates to it at every iterate")
    data = MapData.from_measured(measured_map) if isinstance(measured_map, MeasuredMap) else load_map_data(measured_map)
    return identify(m.engine(calibrated=False).params, m.datasheet, data, candidates=candidates, log=log)


def transferred_values(identified_set, keys=TRANSFERABLE) -> dict[str, float]:
    """The transferable (dimensionless) values of an engine set (name, path or EngineParams), e.g. one written by
    `engine identify`: what a cross-prediction carries to another engine."""
    from mobilecosim.engine.params import EngineParams
    from mobilecosim.params.schema import load_set

    p = identified_set if isinstance(identified_set, EngineParams) else load_set("engine", identified_set)
    return {k: float(getattr(p, k)) for k in keys}


def predict_map(machine, measured_map, values: dict, *, table_step_rpm=DEFAULT_TABLE_STEP_RPM) -> dict:
    """The machine's engine with ``values`` set (e.g. :func:`transferred_values` of another engine's identified set),
    calibrated to its own data sheet, against a measured map: :func:`compare_shape` plus the values, the per-point
    model and measured BSFC, and the data-sheet-only RMS (the source values) for reference."""
    from mobilecosim.machine import Machine, load_machine

    m = machine if isinstance(machine, Machine) else load_machine(machine)
    if m.datasheet is None:
        raise InputError(f"machine '{m.name}' has no data sheet: the prediction calibrates to it")
    data = MapData.from_measured(measured_map) if isinstance(measured_map, MeasuredMap) else load_map_data(measured_map)
    for k in values:
        if k not in CANDIDATES:
            raise InputError(f"predict: unknown parameter '{k}'; allowed: {', '.join(CANDIDATES)}")
    base = m.engine(calibrated=False).params
    _, b, shape = predict(base, m.datasheet, data, values, table_step_rpm=table_step_rpm)
    _, b0, shape0 = predict(base, m.datasheet, data, {}, table_step_rpm=table_step_rpm)
    return {
        "map": data.name,
        "machine": m.name,
        "values": dict(values),
        **shape,
        "rms_data_sheet_only_pct": shape0["rms_pct"],
        "per_speed_data_sheet_only": shape0["per_speed"],
        "points": [
            {
                "speed_rpm": float(n),
                "torque_Nm": float(t),
                "bsfc_measured_g_kWh": float(bm),
                "bsfc_model_g_kWh": float(bb),
                "error_pct": float(100 * (bb / bm - 1)),
            }
            for n, t, bm, bb in zip(data.speed_rpm, data.torque_Nm, data.bsfc_g_kWh, b)
        ],
    }


# ---- carrying identified values into other engines (issue 21 sec. 5) --------------------------------------------
TRANSFER_MARK = "transferred from measured NA DI maps"
# what identified_params writes into an identified key's source: the map, then the Jacobian interval
_MAP_RE = re.compile(r"from measured map '([^']+)'")
_JAC_RE = re.compile(r"95 % interval ([-+0-9.eE]+?)\.\.([-+0-9.eE]+) \(Jacobian\)")


@dataclass(frozen=True)
class Transferred:
    """A value carried from identified sets: the combination (``value``, ``low``..``high``) and each map's
    identification (map name, value, 95 % Jacobian interval), in the key's unit."""

    key: str
    value: float
    low: float
    high: float
    per_map: tuple[tuple[str, float, float, float], ...]


def identified_interval(params, key: str) -> tuple[str, float, float] | None:
    """(map name, low, high) of the 95 % Jacobian interval that `engine identify` wrote into the source of ``key``
    of the engine set ``params``; None where the key was not identified there (held, or not a candidate)."""
    src = params.sources.get(key, "")
    m, j = _MAP_RE.search(src), _JAC_RE.search(src)
    if not (src.startswith("identified by") and m and j):
        return None
    return m.group(1), float(j.group(1)), float(j.group(2))


def combine_identified(sets, keys=TRANSFERABLE) -> dict[str, Transferred]:
    """The values to carry from identified engine sets (names, paths or EngineParams; e.g. the shipped
    ``advisor_ci37_identified`` and ``advisor_ci119_identified``), for the ``keys`` every set identified.

    Rule (docs/theory/engine.md, "Carried into the shipped engines"): the value is the mean of the identified
    values (equal weights: each map is one engine of the class, none is the engine they are carried to); the stated
    uncertainty is the smallest interval that covers every map's 95 % (Jacobian) interval, which are already cut at
    the parameter's allowed range. A key that some set did not identify is not carried (listed nowhere)."""
    from mobilecosim.engine.params import EngineParams
    from mobilecosim.params.schema import load_set

    ps = [p if isinstance(p, EngineParams) else load_set("engine", p) for p in sets]
    if len(ps) < 2:
        raise InputError(f"combine_identified: needs at least two identified sets, got {len(ps)}")
    out = {}
    for k in keys:
        rows = []
        for p in ps:
            iv = identified_interval(p, k)
            if iv is None:
                break
            rows.append((iv[0], float(getattr(p, k)), iv[1], iv[2]))
        else:
            out[k] = Transferred(
                key=k,
                value=float(np.mean([r[1] for r in rows])),
                low=min(r[2] for r in rows),
                high=max(r[3] for r in rows),
                per_map=tuple(rows),
            )
    return out


def transferred_source(t: Transferred) -> str:
    """The source text of a carried value: the mark, the maps, the rule, the interval (:func:`combine_identified`)."""
    maps = "; ".join(f"{name} {v:.4g} (95 % {lo:.4g}..{hi:.4g})" for name, v, lo, hi in t.per_map)
    return (
        f"{TRANSFER_MARK} (NREL ADVISOR FC_CI37 and FC_CI119, digitised from Heywood 1988 Figs. 15-22 and 15-21): "
        f"mean of the values `mobilecosim engine identify` found on each map ({maps}); uncertainty "
        f"{t.low:.4g}..{t.high:.4g}, the interval covering both 95 % intervals (docs/theory/engine.md; written by "
        f"studies/transfer_identified.py)"
    )
