"""Calibration of the engine model to a data sheet, following the paper's procedure (sec. 2.1.1).

The targets come from a :class:`~mobilecosim.engine.datasheet.DataSheet` (the machine's), never from constants:

1. Rated point (:func:`rated_targets`): at the rated speed the fuel per cycle is the data-sheet fuel (BSFC x rated
   power). :func:`tune_burn_duration` tunes the Watson combustion duration so that the maximum of the
   torque-vs-SOI curve (MBT) lies at the data-sheet injection timing; :func:`set_friction_offset` then sets the
   Chen-Flynn constant A so that the torque there is the rated torque (friction is a constant offset of the brake
   torque at a given speed, so this is exact in one step).
2. :func:`full_load_tables`: at every table speed (the data sheet's full-load range and every data point), keeping
   those parameters, SOI is the MBT timing and the fuel is the one for which the model delivers the full-load
   curve through the data-sheet points.
3. :func:`calibrated_params` / :func:`write_calibrated_set`: the results (Watson duration, Chen-Flynn A, the tables)
   go into a new parameter set with the source "calibrated by `mobilecosim engine calibrate` on <date>", written
   where the user says.

:func:`datasheet_check` compares a (calibrated) engine with its data sheet: rated power, maximum torque and its
speed, BSFC at rated, every given full-load point, and the BSFC points (which are compared, not fitted).
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from mobilecosim.engine.datasheet import DEFAULT_TABLE_STEP_RPM, DataSheet
from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, Engine
from mobilecosim.engine.kinematics import FOUR_PI, bmep_bar
from mobilecosim.errors import InputError, SimulationError
from mobilecosim.fileio import atomic_write_text

SOI_SEARCH_DEG = (-5.0, 30.0)  # first bracket of the MBT search [deg BTDC] (then the set's SOI range)
SOI_EDGE_DEG = 0.5  # an optimum this close to a bracket end is "at the end" [deg]
MBT_MAX_RESTARTS = 8  # brackets tried by one MBT search (failed probes, extensions)
DURATION_MAX_HALVINGS = 8  # halvings of the duration bracket after a failed end probe
SOI_XTOL_DEG = 0.01  # MBT location tolerance [deg]
CAL_CONV_REL_TOL = 1.0e-7  # cyclic convergence during calibration (MBT needs a smooth torque(SOI))
TORQUE_RTOL = 2.0e-4  # fuel search: relative torque tolerance
DURATION_BRACKET_DEG = (60.0, 240.0)  # bracket of the Watson-duration search [deg CA]
DURATION_XTOL_DEG = 0.01  # Watson-duration tolerance [deg CA]
FUEL_SECANT_ITERATIONS = 12  # fuel search: secant steps before giving up


@dataclass
class CalibrationResult:
    """Calibrated values and the table rows (engineering units)."""

    watson_duration_deg: float
    cf_a_Pa: float
    speeds_rpm: list[float]
    fuel_mg: list[float]
    soi_deg: list[float]
    target_torque_Nm: list[float]
    torque_Nm: list[float]
    datasheet: str = ""
    curve_source: str = ""
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class RatedTargets:
    """What the data sheet fixes at the rated point."""

    speed_rpm: float
    fuel_mg: float
    torque_Nm: float
    soi_deg_btdc: float


def rated_targets(ds: DataSheet) -> RatedTargets:
    """Rated speed, data-sheet fuel per cylinder and cycle, rated torque and injection timing."""
    return RatedTargets(
        float(ds.rated_speed_rpm), ds.rated_fuel_mg_per_cycle(), ds.rated_torque_Nm, float(ds.soi_rated_deg_btdc)
    )


class MbtOutOfRange(SimulationError):
    """The MBT timing at a point lies beyond the engine set's allowed SOI range (``side``: 'late' or 'early')."""

    def __init__(
        self, message: str, *, speed_rpm: float, fuel_mg: float, side: str, limit_deg: float, torque_Nm: float
    ):
        super().__init__(message)
        self.speed_rpm, self.fuel_mg, self.side, self.limit_deg, self.torque_Nm = (
            speed_rpm,
            fuel_mg,
            side,
            limit_deg,
            torque_Nm,
        )


class _ProbeFailed(Exception):
    def __init__(self, soi: float, reason: str):
        super().__init__(reason)
        self.soi, self.reason = soi, reason


def _bounded_max(neg_torque, lo: float, hi: float) -> tuple[float, float]:
    """(soi, -torque) of scipy's bounded Brent search over [lo, hi] (raises _ProbeFailed from a probe)."""
    res = minimize_scalar(neg_torque, bounds=(lo, hi), method="bounded", options={"xatol": SOI_XTOL_DEG})
    return float(res.x), float(res.fun)


def mbt(
    engine: Engine,
    speed_rpm: float,
    fuel_mg: float,
    state=None,
    ca_step_deg: float = DEFAULT_CA_STEP_DEG,
    rel_tol: float = CAL_CONV_REL_TOL,
) -> tuple[float, float, np.ndarray]:
    """MBT timing: SOI [deg BTDC] maximising brake torque at fixed speed and fuel; returns (soi, torque, state).

    The search runs over SOI_SEARCH_DEG first (where MBT of every shipped engine lies); when the optimum sits at
    an end of that bracket it continues over the engine set's allowed SOI range (``soi_min_deg_btdc``,
    ``soi_max_deg_btdc``). A probe whose cycle fails (run_point's SimulationError or status InputError: no
    converged cycle, combustion not complete at exhaust opening) narrows the bracket to the other side of it and
    the search restarts; it does not abort. An optimum at an end of the allowed range raises :class:`MbtOutOfRange`."""
    box = {"state": state}
    smin, smax = engine.soi_range_deg_btdc

    def neg_torque(soi):
        try:
            r = engine.run_point(speed_rpm, fuel_mg, float(soi), ca_step_deg, state=box["state"], rel_tol=rel_tol)
        except (SimulationError, InputError) as exc:  # the cycle's status (run_point: incomplete combustion at
            raise _ProbeFailed(float(soi), str(exc)) from None  # EVO, fuel beyond stoichiometric) or no cycle
        box["state"] = r.state
        return -r.torque_Nm

    lo, hi = max(SOI_SEARCH_DEG[0], smin), min(SOI_SEARCH_DEG[1], smax)
    soi = neg = None
    failed = ""
    for _ in range(MBT_MAX_RESTARTS):
        try:
            soi, neg = _bounded_max(neg_torque, lo, hi)
        except _ProbeFailed as f:
            # a failed cycle lies towards an end of the bracket: keep the side away from it, and never search
            # beyond it again (the allowed range shrinks to the side that runs)
            if f.soi - lo < hi - f.soi:
                lo = smin = f.soi + SOI_EDGE_DEG
            else:
                hi = smax = f.soi - SOI_EDGE_DEG
            failed = f.reason
            if hi - lo < 2.0 * SOI_EDGE_DEG:
                raise SimulationError(
                    f"MBT search at {speed_rpm:g} r/min, fuel {fuel_mg:.3f} mg: no SOI gives a "
                    f"converged cycle ({f.reason})"
                ) from None
            soi = None
            continue
        if soi - lo < SOI_EDGE_DEG and lo > smin:  # optimum at the late end: extend to the allowed range
            lo, hi = smin, min(lo + 2.0 * SOI_EDGE_DEG, hi)
        elif hi - soi < SOI_EDGE_DEG and hi < smax:  # ... at the early end
            lo, hi = max(hi - 2.0 * SOI_EDGE_DEG, lo), smax
        else:
            break
        soi = None
    if soi is None:
        raise SimulationError(
            f"MBT search at {speed_rpm:g} r/min, fuel {fuel_mg:.3f} mg did not settle in {MBT_MAX_RESTARTS} brackets"
        )
    if soi - smin < SOI_EDGE_DEG or smax - soi < SOI_EDGE_DEG:
        side, limit = ("late", smin) if soi - smin < SOI_EDGE_DEG else ("early", smax)
        if limit not in engine.soi_range_deg_btdc:  # the edge of a failed probe, not of the allowed range
            raise SimulationError(
                f"MBT search at {speed_rpm:g} r/min, fuel {fuel_mg:.3f} mg: the optimum lies "
                f"beyond {limit:.2f} deg BTDC, where the cycle fails ({failed})"
            )
        raise MbtOutOfRange(
            f"MBT search at {speed_rpm:g} r/min hit the engine set's SOI limit {limit:g} deg BTDC "
            f"({'soi_min_deg_btdc' if side == 'late' else 'soi_max_deg_btdc'}): MBT lies "
            f"{'later' if side == 'late' else 'earlier'}",
            speed_rpm=speed_rpm,
            fuel_mg=fuel_mg,
            side=side,
            limit_deg=limit,
            torque_Nm=-neg,
        )
    return soi, -neg, box["state"]


def fuel_for_torque(
    engine: Engine, speed_rpm: float, torque_Nm: float, fuel_guess_mg: float, state=None, log=None
) -> tuple[float, float, float, np.ndarray]:
    """Fuel [mg] for which the MBT brake torque equals ``torque_Nm``; returns (fuel, soi, torque, state)."""
    f0 = fuel_guess_mg
    soi0, t0, state = mbt(engine, speed_rpm, f0, state)
    f1 = f0 * torque_Nm / t0 if t0 > 0 else f0 * 1.05
    for _ in range(FUEL_SECANT_ITERATIONS):
        soi1, t1, state = mbt(engine, speed_rpm, f1, state)
        if log:
            log(f"  {speed_rpm:6.0f} r/min  fuel {f1:8.4f} mg  MBT {soi1:6.2f} deg  torque {t1:8.3f} N m")
        if abs(t1 - torque_Nm) <= TORQUE_RTOL * torque_Nm:
            return f1, soi1, t1, state
        slope = (t1 - t0) / (f1 - f0) if f1 != f0 else t1 / f1
        f0, t0 = f1, t1
        f1 = f1 + (torque_Nm - t1) / slope
    raise SimulationError(f"calibration: no fuel found for {torque_Nm:g} N m at {speed_rpm:g} r/min")


def tune_burn_duration(
    engine: Engine, rated: RatedTargets, log, state=None, ds: DataSheet | None = None
) -> tuple[float, np.ndarray]:
    """Step 1a: the Watson duration [deg CA] that puts MBT at the data-sheet timing at the rated point.
    Returns (duration, warm state).

    Brent's root search over DURATION_BRACKET_DEG. An MBT beyond the engine's SOI range at a probed duration
    counts as MBT at that limit (the sign of the error is known: a longer burn moves MBT earlier); a probe whose
    MBT search fails altogether moves that end of the bracket half-way towards the other end, so a solution
    inside the bracket is still found. Without a solution the error names the data sheet's timing."""
    base = engine.params
    cache = {"state": state}
    memo: dict[float, float] = {}

    def mbt_error(dur):
        dur = float(dur)
        if dur in memo:
            return memo[dur]
        e = Engine(base.replace(watson_duration_deg=dur))
        try:
            soi, tq, st = mbt(e, rated.speed_rpm, rated.fuel_mg, cache["state"])
            cache["state"] = st
            log(f"  Watson duration {dur:7.3f} deg -> MBT {soi:6.3f} deg BTDC, torque {tq:8.3f} N m")
        except MbtOutOfRange as exc:
            soi = exc.limit_deg
            log(
                f"  Watson duration {dur:7.3f} deg -> MBT {'earlier' if exc.side == 'early' else 'later'} than "
                f"the SOI limit {soi:g} deg BTDC"
            )
        memo[dur] = soi - rated.soi_deg_btdc
        return memo[dur]

    log(
        f"step 1: Watson duration for MBT = {rated.soi_deg_btdc:g} deg BTDC at {rated.speed_rpm:g} r/min, "
        f"fuel {rated.fuel_mg:.4f} mg"
    )
    a, b = DURATION_BRACKET_DEG
    for end in ("lower", "upper"):
        for _ in range(DURATION_MAX_HALVINGS):
            x = a if end == "lower" else b
            try:
                mbt_error(x)
                break
            except SimulationError as exc:  # this end gives no MBT at all: move it half-way inwards
                log(f"  Watson duration {x:7.3f} deg: {exc}")
                if end == "lower":
                    a = 0.5 * (a + b)
                else:
                    b = 0.5 * (a + b)
        else:
            raise SimulationError(
                f"calibration: the MBT search fails at every probed Watson duration near the "
                f"{end} end of {DURATION_BRACKET_DEG} deg CA at {rated.speed_rpm:g} r/min"
            )
    fa, fb = mbt_error(a), mbt_error(b)
    if fa * fb > 0:
        what = f"data sheet '{ds.name}': " if ds is not None else "calibration: "
        raise InputError(
            f"{what}soi_rated_deg_btdc = {rated.soi_deg_btdc:g} deg BTDC cannot be the MBT timing at "
            f"rated_speed_rpm = {rated.speed_rpm:g} with the rated fuel (BMEP {_bmep_bar(engine, rated.torque_Nm):.1f} "
            f"bar): Watson durations {a:g}-{b:g} deg CA give MBT {fa + rated.soi_deg_btdc:.1f} to "
            f"{fb + rated.soi_deg_btdc:.1f} deg BTDC"
        ) from None
    dur = brentq(mbt_error, a, b, xtol=DURATION_XTOL_DEG)
    return float(dur), cache["state"]


def _bmep_bar(engine: Engine, torque_Nm: float) -> float:
    """Brake mean effective pressure [bar] of a brake torque [N m]: 4 pi T / V_d (four-stroke)."""
    return bmep_bar(torque_Nm, engine.displacement_m3)


def set_friction_offset(engine: Engine, rated: RatedTargets, log, state=None, clamp: bool = False) -> float:
    """Step 1b: the Chen-Flynn constant A [Pa] that makes the torque at the rated point the rated torque.

    ``clamp``: where that A would be negative, return 0 instead of raising (the rated torque is then reached with
    more than the data-sheet fuel in step 2: `engine identify` holds the data sheet as a constraint there)."""
    r = engine.run_point(rated.speed_rpm, rated.fuel_mg, rated.soi_deg_btdc, state=state, rel_tol=CAL_CONV_REL_TOL)
    cf_a = engine.params.cf_a_Pa + (r.torque_Nm - rated.torque_Nm) * FOUR_PI / engine.displacement_m3
    log(
        f"  torque {r.torque_Nm:.3f} N m vs rated {rated.torque_Nm:.3f}: Chen-Flynn A "
        f"{engine.params.cf_a_Pa:.0f} -> {cf_a:.0f} Pa"
    )
    if cf_a < 0 and clamp:
        log(f"  Chen-Flynn A clamped to 0 (would be {cf_a:.0f} Pa)")
        return 0.0
    if cf_a < 0:
        raise SimulationError(
            f"calibration: the model gives {r.torque_Nm:.1f} N m at the rated point, less than "
            f"the rated {rated.torque_Nm:.1f} N m even without constant friction (Chen-Flynn A "
            f"would be {cf_a:.0f} Pa < 0); check the data sheet's power and BSFC"
        )
    return float(cf_a)


def full_load_tables(
    engine: Engine, ds: DataSheet, speeds: list[float], rated: RatedTargets, log, state=None
) -> dict[float, tuple[float, float, float, float]]:
    """Step 2: per table speed (fuel mg, MBT SOI deg, torque N m, target N m) on the data sheet's full-load curve,
    sweeping down from the rated speed and then up, each speed warm-started from its neighbour."""
    curve = ds.full_load_curve()
    log("step 2: full-load fuel and MBT SOI per speed")
    below = [n for n in speeds if n <= rated.speed_rpm][::-1]
    above = [n for n in speeds if n > rated.speed_rpm]
    out: dict[float, tuple[float, float, float, float]] = {}
    st, guess = state, rated.fuel_mg
    rated_state = None
    for n in below + above:
        if above and n == above[0]:
            st, guess = rated_state, out[below[0]][0]
        tgt = float(curve.torque_Nm(n))
        try:
            f, soi, tq, st = fuel_for_torque(engine, n, tgt, guess, st, log)
        except (SimulationError, InputError) as exc:  # InputError: the fuel it needs is beyond stoichiometric
            raise InputError(_unmet_point_message(engine, ds, n, tgt, exc)) from None
        out[n] = (f, soi, tq, tgt)
        if n == below[0]:
            rated_state = st
        guess = f
    return out


def _torque_origin(ds: DataSheet, speed_rpm: float) -> str:
    """Which data-sheet value fixes the full-load torque at ``speed_rpm``, in the sheet's own keys."""
    n = float(speed_rpm)
    if abs(n - ds.max_torque_speed_rpm) <= 1e-6:
        return f"max_torque_Nm = {ds.max_torque_Nm:g} (at max_torque_speed_rpm = {ds.max_torque_speed_rpm:g})"
    if abs(n - ds.rated_speed_rpm) <= 1e-6:
        return f"rated_power_kW = {ds.rated_power_kW:g} at rated_speed_rpm = {ds.rated_speed_rpm:g}"
    for pn, pt in ds.full_load_points_rpm_Nm:
        if abs(n - pn) <= 1e-6:
            return f"full_load_points_rpm_Nm entry [{pn:g}, {pt:g}]"
    where = (
        "full_load_speed_min_rpm"
        if abs(n - ds.full_load_speed_min_rpm) <= 1e-6
        else "full_load_speed_max_rpm"
        if abs(n - ds.full_load_speed_max_rpm) <= 1e-6
        else ""
    )
    return (
        f"the full-load curve{' at ' + where if where else ''} through max_torque_Nm = {ds.max_torque_Nm:g} "
        f"at {ds.max_torque_speed_rpm:g} r/min"
    )


def _unmet_point_message(engine: Engine, ds: DataSheet, speed_rpm: float, torque_Nm: float, exc: Exception) -> str:
    """One line: the data-sheet point the model cannot meet, in the sheet's keys, its BMEP and a way out."""
    head = (
        f"data sheet '{ds.name}': {torque_Nm:.1f} N m at {speed_rpm:g} r/min ({_torque_origin(ds, speed_rpm)}; "
        f"BMEP {_bmep_bar(engine, torque_Nm):.1f} bar) cannot be met"
    )
    if isinstance(exc, MbtOutOfRange) and exc.side == "late":
        return (
            f"{head}: its MBT timing lies after the engine set's latest injection soi_min_deg_btdc = "
            f"{exc.limit_deg:g} deg BTDC (the model's MBT retards as the speed falls from the rated timing "
            f"soi_rated_deg_btdc = {ds.soi_rated_deg_btdc:g} at {ds.rated_speed_rpm:g} r/min, docs/theory/"
            f"engine.md 'MBT timing at low speed'); raise full_load_speed_min_rpm, or allow later injection "
            f"(engine override soi_min_deg_btdc)"
        )
    if isinstance(exc, MbtOutOfRange):
        return (
            f"{head}: its MBT timing lies before the engine set's earliest injection soi_max_deg_btdc = "
            f"{exc.limit_deg:g} deg BTDC; check soi_rated_deg_btdc = {ds.soi_rated_deg_btdc:g} and the "
            f"speed range (full_load_speed_max_rpm = {ds.full_load_speed_max_rpm:g})"
        )
    return f"{head}: {exc}"


def calibrate(
    engine: Engine,
    datasheet: DataSheet,
    *,
    table_step_rpm: float = DEFAULT_TABLE_STEP_RPM,
    duration_scale: float = 1.0,
    clamp_friction_offset: bool = False,
    log=print,
) -> tuple[Engine, CalibrationResult]:
    """Run the calibration against ``datasheet``; returns the calibrated engine and the values (nothing written).

    ``table_step_rpm``: speed step of the tables over the data sheet's full-load range (data points are always
    nodes). ``duration_scale``: the Watson reference duration used is this factor times the one that puts MBT at
    the data-sheet timing (1: the paper's procedure); with another factor the burn is slower or faster than the
    data-sheet timing implies and the friction constant and the full-load tables are fitted to that burn (the
    sensitivity study's case of an uncertain reference duration). ``clamp_friction_offset``: see
    :func:`set_friction_offset` (False: the paper's procedure, which refuses a negative A)."""
    log = log or (lambda *_: None)
    ds = datasheet
    if (
        int(engine.params.n_cylinders_1) != int(ds.n_cylinders_1)
        or abs(engine.params.bore_m - ds.bore_mm * 1e-3) > 1e-9
        or abs(engine.params.stroke_m - ds.stroke_mm * 1e-3) > 1e-9
    ):
        raise InputError(
            f"engine set '{engine.params.name}' ({engine.params.n_cylinders_1} cyl., bore "
            f"{engine.params.bore_m * 1e3:g} mm, stroke {engine.params.stroke_m * 1e3:g} mm) does not "
            f"match data sheet '{ds.name}' ({ds.n_cylinders_1} cyl., {ds.bore_mm:g} x {ds.stroke_mm:g} mm)"
        )
    rated = rated_targets(ds)
    speeds = ds.table_speeds_rpm(table_step_rpm)
    lo, hi = engine.speed_range_rpm
    if speeds[0] < lo or speeds[-1] > hi:
        raise InputError(
            f"data sheet '{ds.name}' full-load range {speeds[0]:g}-{speeds[-1]:g} r/min is outside the "
            f"engine set's speed range [{lo:g}, {hi:g}] r/min"
        )
    base = engine.params
    if not (0.0 < duration_scale < 10.0):
        raise InputError(f"duration_scale={duration_scale:g} is out of range: allowed (0, 10)")
    dur, st = tune_burn_duration(engine, rated, log, ds=ds)
    if duration_scale != 1.0:
        dur, st = dur * duration_scale, None  # the MBT search's warm state belongs to the tuned duration
    e1 = Engine(base.replace(watson_duration_deg=dur))
    cf_a = set_friction_offset(e1, rated, log, state=st, clamp=clamp_friction_offset)
    e2 = Engine(base.replace(watson_duration_deg=dur, cf_a_Pa=cf_a))
    rows = full_load_tables(e2, ds, speeds, rated, log, state=st)
    res = CalibrationResult(
        dur,
        cf_a,
        list(speeds),
        [rows[n][0] for n in speeds],
        [rows[n][1] for n in speeds],
        [rows[n][3] for n in speeds],
        [rows[n][2] for n in speeds],
        datasheet=ds.name,
        curve_source=ds.full_load_curve().describe(),
    )
    final = Engine(_apply(base, res, source="calibration (in memory)"))
    return final, res


def _apply(base, res: CalibrationResult, source: str):
    return base.replace(
        source=source,
        watson_duration_deg=round(res.watson_duration_deg, 4),
        cf_a_Pa=round(res.cf_a_Pa, 2),
        table_speed_rpm=[float(n) for n in res.speeds_rpm],
        full_load_fuel_mg_per_cycle=[round(x, 5) for x in res.fuel_mg],
        mbt_soi_deg_btdc=[round(x, 3) for x in res.soi_deg],
        target_torque_Nm=[round(x, 4) for x in res.target_torque_Nm],
    )


def calibrated_params(base, res: CalibrationResult, *, name: str | None = None, origin: str = "<calibration>"):
    """The calibrated set (values + sources naming the procedure, the date and the data sheet)."""
    day = _dt.date.today().isoformat()
    src = (
        f"calibrated by `mobilecosim engine calibrate` on {day} against data sheet '{res.datasheet}' "
        f"(paper sec. 2.1.1 procedure, see engine.calibration)"
    )
    new = _apply(base, res, source=src)
    srcs = new.sources
    srcs["table_speed_rpm"] = f"data sheet '{res.datasheet}' full-load range and data points"
    srcs["target_torque_Nm"] = res.curve_source
    srcs["full_load_fuel_mg_per_cycle"] = (
        src + ": fuel for which the model gives target_torque_Nm at MBT; at the "
        "rated speed = data-sheet BSFC x rated power"
    )
    srcs["mbt_soi_deg_btdc"] = (
        src + ": minimum advance for maximum torque (MBT); the data-sheet timing at the "
        "rated speed by the Watson tuning"
    )
    return type(new).from_values(
        new.model_dump(), sources=srcs, name=name or new.name, origin=origin, description=base._description
    )


def write_calibrated_set(base, res: CalibrationResult, path: str | Path, *, name: str | None = None) -> None:
    """Write the calibrated set atomically to ``path``."""
    atomic_write_text(path, calibrated_params(base, res, name=name, origin=str(path)).to_yaml_text())


def datasheet_check(engine: Engine, ds: DataSheet, full_load=None) -> dict:
    """The engine's full-load figures against its data sheet: rated power, maximum torque and its speed (over the
    table speeds), BSFC at rated, every given full-load point and BSFC point; deviations in percent."""
    speeds = sorted(set(float(n) for n in engine.params.table_speed_rpm))
    pts = full_load if full_load is not None else engine.full_load(speeds)
    by_n = {float(p.speed_rpm): p for p in pts}
    rated = by_n.get(float(ds.rated_speed_rpm)) or engine.run_point(
        ds.rated_speed_rpm, engine.full_load_fuel_mg(ds.rated_speed_rpm)
    )
    i = int(np.argmax([p.torque_Nm for p in pts]))

    def pct(model, data):
        return 100.0 * (model - data) / data

    out = {
        "datasheet": ds.name,
        "engine_set": engine.params.name,
        "rated_power_kW": rated.power_kW,
        "rated_power_data_kW": ds.rated_power_kW,
        "rated_power_dev_pct": pct(rated.power_kW, ds.rated_power_kW),
        "max_torque_Nm": pts[i].torque_Nm,
        "max_torque_data_Nm": ds.max_torque_Nm,
        "max_torque_dev_pct": pct(pts[i].torque_Nm, ds.max_torque_Nm),
        "max_torque_speed_rpm": pts[i].speed_rpm,
        "max_torque_speed_data_rpm": ds.max_torque_speed_rpm,
        "max_torque_speed_dev_rpm": pts[i].speed_rpm - ds.max_torque_speed_rpm,
        "bsfc_rated_g_kWh": rated.bsfc_g_kWh,
        "bsfc_rated_data_g_kWh": ds.bsfc_rated_g_kWh,
        "bsfc_rated_dev_pct": pct(rated.bsfc_g_kWh, ds.bsfc_rated_g_kWh),
    }
    rows = []
    for n, t in ds.full_load_curve().points:
        r = by_n.get(float(n)) or engine.run_point(n, engine.full_load_fuel_mg(n))
        rows.append({"speed_rpm": n, "torque_data_Nm": t, "torque_Nm": r.torque_Nm, "dev_pct": pct(r.torque_Nm, t)})
    out["full_load_points"] = rows
    out["bsfc_points"] = []
    for n, b in ds.bsfc_points_rpm_g_kWh:
        r = by_n.get(float(n)) or engine.run_point(n, engine.full_load_fuel_mg(n))
        out["bsfc_points"].append(
            {"speed_rpm": n, "bsfc_data_g_kWh": b, "bsfc_g_kWh": r.bsfc_g_kWh, "dev_pct": pct(r.bsfc_g_kWh, b)}
        )
    return out
