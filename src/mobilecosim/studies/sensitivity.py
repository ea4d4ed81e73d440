"""How much each uncertain assumption moves the steady study's headline.

On the fast path of the steady study (:class:`~mobilecosim.studies.evaluators.FastEvaluator`: engine map +
algebraic pump steady state), the headline (mean and maximum saving against each baseline speed, share of points
served) is computed

* at the nominal machine,
* one at a time (OAT) with each uncertain parameter at the low and the high end of its documented range,
* over a Morris design (elementary effects, SALib) of all of them together (global screening).

The parameters, their ranges and the sources of the ranges come from a shipped YAML file
(``params/sets/sensitivity/<name>.yaml``, :data:`DEFAULT_RANGES`), never from this code.

Re-calibration (docs/theory/steady_study.md, "Sensitivity"): a parameter of an engine sub-model whose value is
uncertain (friction constants, Woschni scale and swirl, burn-duration exponents, injection delay) is followed by
re-calibration to the machine's data sheet (:func:`mobilecosim.engine.calibration.calibrate`): the data sheet is
what was measured, so the engine must still deliver it; an uncertain sub-model is replaced and the engine re-fitted.
The reference duration, itself a calibrated value, is varied as a factor on the one the calibration finds
(``watson_duration_scale_1``; the friction constant and the full-load tables are then fitted to that burn). An
operating condition (ambient temperature) changes the engine as calibrated (the data sheet holds at its reference
conditions). Pump, circuit and study parameters do not touch the engine's calibration.

Infeasible joint samples: a Morris trajectory with a run that cannot be evaluated (the calibration finds no engine
that meets the data sheet with those sub-model values, or no point is served) lies partly outside the domain of
engines consistent with the data sheet; it is rejected and replaced by the next trajectory of the same design
(acceptance-rejection sampling of a non-rectangular input domain, as Kucherenko, Klymenko & Shah, Reliab. Eng.
Syst. Saf. 2017, do for Sobol' indices), up to :data:`MORRIS_SPARE_PER_TRAJECTORY` spares per requested
trajectory. The rejected trajectories, their failing runs and the reasons are part of the result (the infeasible
joint region), never dropped silently.

Execution: every case is a task; tasks run on a Dask cluster (:mod:`mobilecosim.studies.parallel`), each
result saved as its own JSON file (``<out>/partial_sensitivity/``, keyed by a hash of the case's values, under a
folder key of machine, study config and model code: :func:`~mobilecosim.studies.steady_map.prepare_partials`), so
an interrupted run resumes. Re-calibrated engines and their maps are cached on disk keyed by their parameters.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Literal

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field, model_validator

from mobilecosim.errors import InputError, MobilecosimError
from mobilecosim.fileio import atomic_write_text
from mobilecosim.params.schema import sets_dir
from mobilecosim.params.validation import read_yaml, validate_mapping
from mobilecosim.studies.config import StudyConfig
from mobilecosim.units import BAR_PA

RANGES_KIND = "sensitivity"
DEFAULT_RANGES = "default_ranges"
PARTIAL = "partial_sensitivity"
METHOD = "sensitivity-fast"  # the study key's method: the fast path of the steady study

# derived parameters (no key of a set): handled by :func:`apply_case`
SPLIT_KEY = "loss_speed_neutral_share_1"  # pump: share of the loss power at the reference point in the
# speed-neutral terms (total held)
DURATION_SCALE_KEY = "watson_duration_scale_1"  # engine: factor on the calibrated Watson reference duration
DERIVED = {"pump": (SPLIT_KEY,), "engine": (DURATION_SCALE_KEY,)}

# headline figures of every case (keys of steady_map.headline plus the share served); the first is the tornado's
MORRIS_LEVELS_DEFAULT = 4
MORRIS_TRAJECTORIES_DEFAULT = 10
MORRIS_SEED_DEFAULT = 10
# spare trajectories drawn per requested one, in the same design (seed): a trajectory with an infeasible run (the
# data sheet cannot be met with its parameters, or no point is served) is replaced by the next spare (rejection
# sampling of the feasible domain; docs/theory/steady_study.md, "Infeasible joint samples")
MORRIS_SPARE_PER_TRAJECTORY = 1


# ------------------------------------------------------------------------------------------------------------
# the ranges file
# ------------------------------------------------------------------------------------------------------------
class ParameterRange(BaseModel):
    """One uncertain parameter: where it lives, its range (absolute or as factors on the machine's value) and the
    source of the range."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    label: str = Field(min_length=1, description="short name for tables and figures")
    component: Literal["engine", "pump", "study"]
    key: str = Field(
        min_length=1,
        description="set key (SI or in a unit of params.user_units), a derived key, or 'margin_bar' (study)",
    )
    low: float | None = None
    high: float | None = None
    factor: tuple[float, float] | None = Field(default=None, description="(low, high) x the machine's value")
    recalibrate: bool = Field(description="re-calibrate the engine to the data sheet after the change")
    source: str = Field(min_length=3, description="where the range comes from")

    @model_validator(mode="after")
    def _one_range(self):
        if (self.factor is None) == (self.low is None or self.high is None):
            raise ValueError("give either low and high or factor")
        lo, hi = self.factor if self.factor is not None else (self.low, self.high)
        if not lo < hi:
            raise ValueError(f"range reversed or empty: {lo:g} >= {hi:g}")
        if self.recalibrate and self.component != "engine":
            raise ValueError("recalibrate applies to engine parameters only")
        return self


class SplitReference(BaseModel):
    """The operating point at which the pump-loss split is measured (and the total loss power held)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    p_delivery_bar: float = Field(gt=0.0, le=400.0)
    speed_rpm: float = Field(gt=0.0, le=5000.0)
    displacement_frac: float = Field(gt=0.0, le=1.0)
    source: str = Field(min_length=3)


class RangesFile(BaseModel):
    """The validated content of a sensitivity ranges file."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    kind: Literal["sensitivity"] = "sensitivity"
    name: str = Field(min_length=1)
    description: str = ""
    split_reference: SplitReference
    parameters: dict[str, ParameterRange]

    @model_validator(mode="after")
    def _some(self):
        if not self.parameters:
            raise ValueError("no parameters")
        return self


def load_ranges(name_or_path: str | Path = DEFAULT_RANGES) -> RangesFile:
    """A shipped ranges file by name or a path; InputError naming the key and value when invalid."""
    p = Path(name_or_path)
    if p.suffix not in (".yaml", ".yml") and not p.exists():
        p = sets_dir() / RANGES_KIND / f"{name_or_path}.yaml"
    return validate_mapping(RangesFile, read_yaml(p, "sensitivity ranges file"), f"sensitivity ranges file {p}")


@dataclass(frozen=True)
class Param:
    """An uncertain parameter resolved on a machine: values in the unit of the key as written (``unit``)."""

    name: str
    label: str
    component: str
    key: str  # as written in the ranges file
    si_key: str  # the set key (or the derived key)
    unit: str
    factor_to_si: float
    offset_to_si: float
    nominal: float
    low: float
    high: float
    recalibrate: bool
    source: str

    def to_si(self, v: float) -> float:
        return v * self.factor_to_si + self.offset_to_si


def _unit_of_key(key: str) -> str:
    for suffix, unit in (
        ("_Pa_s2_m2", "Pa s2/m2"),
        ("_Pa_s_m", "Pa s/m"),
        ("_Nm", "N m"),
        ("_ms", "ms"),
        ("_bar", "bar"),
        ("_degC", "degC"),
        ("_K", "K"),
        ("_deg", "deg"),
        ("_rpm", "r/min"),
        ("_Pa", "Pa"),
        ("_1", "1"),
    ):
        if key.endswith(suffix):
            return unit
    return ""


def resolve_params(ranges: RangesFile, machine, cfg: StudyConfig) -> list[Param]:
    """The parameters of ``ranges`` on ``machine``: nominal values and absolute ranges in the unit of the key as
    written. InputError when a key is unknown or the machine's value lies outside its range."""
    from mobilecosim.params.user_units import to_si_key

    out = []
    for name, r in ranges.parameters.items():
        fac, off, si_key = 1.0, 0.0, r.key
        if r.component == "study":
            if r.key != "margin_bar":
                raise InputError(f"sensitivity parameter '{name}': study key '{r.key}' unknown; allowed: margin_bar")
            nominal = (
                cfg.margin_bar if cfg.margin_bar is not None else machine.params("circuit").margin_setting_Pa / BAR_PA
            )
        elif r.key in DERIVED[r.component]:
            nominal = (
                1.0
                if r.key == DURATION_SCALE_KEY
                else split_share(machine.params("pump"), machine.params("fluid"), ranges.split_reference)
            )
        else:
            ps = machine.params(r.component)
            fields = type(ps).model_fields
            if r.key not in fields:
                uk = to_si_key(r.key, fields)
                if uk is None:
                    raise InputError(f"sensitivity parameter '{name}': {r.component} key '{r.key}' unknown")
                fac, off, si_key = uk.factor, uk.offset, uk.si_key
            nominal = (float(getattr(ps, si_key)) - off) / fac
        lo, hi = (r.factor[0] * nominal, r.factor[1] * nominal) if r.factor is not None else (r.low, r.high)
        unit = _unit_of_key(r.key)
        if not lo <= nominal <= hi:
            raise InputError(
                f"sensitivity parameter '{name}' ({r.component}.{r.key}): the machine's value "
                f"{nominal:g} {unit} lies outside its range [{lo:g}, {hi:g}] {unit}"
            )
        if r.component != "study" and r.key not in DERIVED[r.component]:
            # an end the parameter set refuses is a wrong range, not an infeasible case: refused here
            for end, v in (("low", lo), ("high", hi)):
                try:
                    ps.replace(source="sensitivity range check", **{si_key: v * fac + off})
                except MobilecosimError as exc:
                    raise InputError(
                        f"sensitivity parameter '{name}' ({r.component}.{r.key}): {end} end {v:g} {unit} is "
                        f"refused by the machine's {r.component} set: {exc}"
                    ) from None
        out.append(
            Param(
                name,
                r.label,
                r.component,
                r.key,
                si_key,
                unit,
                fac,
                off,
                float(nominal),
                float(lo),
                float(hi),
                r.recalibrate or r.key == DURATION_SCALE_KEY,
                r.source,
            )
        )
    return out


# ------------------------------------------------------------------------------------------------------------
# the pump-loss split
# ------------------------------------------------------------------------------------------------------------
def loss_powers(pump, fluid, ref: SplitReference) -> dict[str, float]:
    """Loss power [W] proportional to each coefficient of :data:`~mobilecosim.hydraulics.pump.LOSS_TERMS` at the
    reference point: flow losses times the pressure rise, torque losses times the shaft speed. Of the
    compressibility term only its dead-volume part (V_r of V_r + (1 + x)/2) counts: the compression of the swept
    oil is geometry, not a loss coefficient."""
    from mobilecosim.hydraulics.pump import LOSS_TERMS, loss_terms, pack_loss
    from mobilecosim.units import RPM_RAD_S

    lp = pack_loss(pump, fluid)
    p_d, omega = ref.p_delivery_bar * BAR_PA, ref.speed_rpm * RPM_RAD_S
    terms = loss_terms(lp, ref.displacement_frac, p_d, omega)
    out = {k: terms[k] * ((p_d - pump.p_inlet_Pa) if LOSS_TERMS[k][1] == "flow" else omega) for k in LOSS_TERMS}
    v_r = pump.compress_Vr_1
    out["compressibility"] *= v_r / (v_r + 0.5 * (1.0 + ref.displacement_frac))
    return out


def split_share(pump, fluid, ref: SplitReference) -> float:
    """Share of the coefficient loss power at the reference point (:func:`loss_powers`) carried by the
    speed-neutral terms (leakage, Coulomb, constant torque)."""
    from mobilecosim.hydraulics.pump import LOSS_TERMS

    pw = loss_powers(pump, fluid, ref)
    return sum(v for k, v in pw.items() if LOSS_TERMS[k][2] == "speed-neutral") / sum(pw.values())


def with_split(pump, fluid, ref: SplitReference, share: float):
    """The pump set with its speed-neutral coefficients (C_s, C_f, T_c) scaled by k_n and its speed-dependent ones
    (V_r, C_v, C_h) by k_d so that the speed-neutral share of the loss power at the reference point is ``share`` and
    the total (:func:`loss_powers`) is unchanged: k_n = share/s0, k_d = (1 - share)/(1 - s0), s0 the set's own
    share (each power is linear in its coefficient)."""
    from mobilecosim.hydraulics.pump import LOSS_TERMS

    if not 0.0 < share < 1.0:
        raise InputError(f"{SPLIT_KEY}={share:g} is out of range: allowed (0, 1)")
    s0 = split_share(pump, fluid, ref)
    k_n, k_d = share / s0, (1.0 - share) / (1.0 - s0)
    changes = {
        key: (k_n if dep == "speed-neutral" else k_d) * getattr(pump, key) for key, _kind, dep in LOSS_TERMS.values()
    }
    return pump.replace(source=f"sensitivity: loss split {SPLIT_KEY}={share:g}", **changes)


# ------------------------------------------------------------------------------------------------------------
# one case
# ------------------------------------------------------------------------------------------------------------
def _calibration_cache_path(params, datasheet, scale: float) -> Path:
    from mobilecosim.provenance import source_hash
    from mobilecosim.studies.engine_map import cache_dir

    blob = json.dumps(
        {
            "p": params.model_dump(),
            "ds": datasheet.model_dump(),
            "scale": scale,
            "code": source_hash(("engine", "jit.py")),
        },
        sort_keys=True,
        default=str,
    )
    return cache_dir() / f"calibration_{hashlib.sha256(blob.encode()).hexdigest()[:16]}.json"


def recalibrated_params(params, datasheet, duration_scale: float = 1.0):
    """The engine set re-calibrated to ``datasheet`` (:func:`mobilecosim.engine.calibration.calibrate`, the
    paper's procedure) with a Watson reference duration ``duration_scale`` x the MBT-fitted one; cached on disk
    keyed by the parameters, the data sheet, the factor and the engine code."""
    from mobilecosim.engine.calibration import calibrate
    from mobilecosim.engine.engine import Engine

    path = _calibration_cache_path(params, datasheet, duration_scale)
    if path.exists():
        try:
            d = json.loads(path.read_text())
            return type(params).from_values(
                d["values"], sources=d["sources"], name=params.name, origin="re-calibrated (sensitivity study, cached)"
            )
        except (OSError, ValueError, KeyError, TypeError, MobilecosimError):
            pass
    eng, _res = calibrate(Engine(params), datasheet, duration_scale=duration_scale, log=None)
    out = eng.params
    try:
        atomic_write_text(path, json.dumps({"values": out.model_dump(), "sources": out.sources}, default=str))
    except OSError:
        pass
    return out


def apply_case(
    machine,
    cfg: StudyConfig,
    params: list[Param],
    values: dict[str, float],
    ref: SplitReference,
    *,
    force_recalibration: bool = False,
):
    """The machine and study config of one case: ``values`` (parameter name -> value in the unit of its key)
    applied to the nominal machine. Engine sub-model parameters are set, then the engine is re-calibrated to the
    data sheet (once, whatever how many changed), then the operating conditions are set; pump coefficients are
    set, then the loss split; the margin goes into the study config. Returns (machine, cfg, info)."""
    by = {p.name: p for p in params}
    unknown = [k for k in values if k not in by]
    if unknown:
        raise InputError(f"sensitivity case: parameter '{unknown[0]}' unknown; known: {', '.join(by)}")
    info: dict = {}
    eng_sub, eng_cond, pump_direct = {}, {}, {}
    scale, share = 1.0, None
    for name, v in values.items():
        p = by[name]
        if p.component == "study":
            cfg = cfg.model_copy(update={"margin_bar": float(v)})
        elif p.si_key == DURATION_SCALE_KEY:
            scale = float(v)
        elif p.si_key == SPLIT_KEY:
            share = float(v)
        elif p.component == "engine":
            (eng_sub if p.recalibrate else eng_cond)[p.si_key] = p.to_si(float(v))
        else:
            pump_direct[p.si_key] = p.to_si(float(v))
    src = "sensitivity case"
    if eng_sub or scale != 1.0 or force_recalibration or eng_cond:
        ep = machine.params("engine")
        if eng_sub or scale != 1.0 or force_recalibration:
            if machine.datasheet is None:
                raise InputError(
                    f"machine '{machine.name}' has no engine data sheet: the sensitivity study cannot "
                    f"re-calibrate its engine"
                )
            ep = recalibrated_params(ep.replace(source=src, **eng_sub) if eng_sub else ep, machine.datasheet, scale)
            info.update(watson_duration_deg=float(ep.watson_duration_deg), cf_a_Pa=float(ep.cf_a_Pa), recalibrated=True)
        if eng_cond:
            ep = ep.replace(source=src, **eng_cond)
        machine = machine.with_set("engine", ep)
    if pump_direct or share is not None:
        pp = machine.params("pump")
        if pump_direct:
            pp = pp.replace(source=src, **pump_direct)
        if share is not None:
            pp = with_split(pp, machine.params("fluid"), ref, share)
        machine = machine.with_set("pump", pp)
    return machine, cfg, info


def headline_figures(head: dict, baselines) -> dict[str, float]:
    """The figures of a case: mean and max saving against each baseline, share of points served (by the optimum
    and by each baseline) [%]."""
    n = max(int(head["n_points"]), 1)
    out = {"points_served_pct": 100.0 * head["n_points_feasible"] / n}
    for b in baselines:
        tag = f"{int(round(b))}"
        for k in (f"improvement_vs_{tag}_mean_pct", f"improvement_vs_{tag}_max_pct"):
            out[k] = float("nan") if head.get(k) is None else float(head[k])
        out[f"served_by_{tag}_pct"] = 100.0 - float(head[f"share_not_served_by_{tag}_pct"])
    return out


def figure_names(cfg: StudyConfig) -> list[str]:
    """Names of the headline figures, the mean saving against the highest baseline first (the tornado's)."""
    tags = [f"{int(round(b))}" for b in sorted(cfg.baselines_rpm, reverse=True)]
    return (
        [f"improvement_vs_{t}_mean_pct" for t in tags]
        + [f"improvement_vs_{t}_max_pct" for t in tags]
        + ["points_served_pct"]
        + [f"served_by_{t}_pct" for t in tags]
    )


def evaluate_case(
    machine,
    cfg: StudyConfig,
    params: list[Param],
    values: dict[str, float],
    ref: SplitReference,
    *,
    force_recalibration: bool = False,
) -> dict:
    """The steady study's headline (fast path) of one case; ``status`` 'ok' or 'failed' with the reason."""
    from mobilecosim.studies.steady_map import run_steady_map

    t0 = time.perf_counter()
    try:
        m, c, info = apply_case(machine, cfg, params, values, ref, force_recalibration=force_recalibration)
        _ds, summ = run_steady_map(c, None, machine=m, method="fast", in_process=True, figures=False)
        figs = headline_figures(summ["headline"], c.baselines_rpm)
        bad = [k for k, v in figs.items() if not math.isfinite(v)]
        if bad:
            return {"status": "failed", "reason": f"no point served for {bad[0]}", "wall_s": time.perf_counter() - t0}
    except MobilecosimError as exc:
        return {"status": "failed", "reason": str(exc), "wall_s": time.perf_counter() - t0}
    return {"status": "ok", **figs, **info, "wall_s": time.perf_counter() - t0}


# ------------------------------------------------------------------------------------------------------------
# the design: nominal, one at a time, Morris
# ------------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One evaluation: a name, the changed values and whether the unchanged engine is re-calibrated."""

    name: str
    values: tuple[tuple[str, float], ...]
    force_recalibration: bool = False

    @property
    def key(self) -> str:
        """File-name key: a hash of what decides the result (the values and the re-calibration flag)."""
        blob = json.dumps({"v": [[k, repr(float(v))] for k, v in sorted(self.values)], "r": self.force_recalibration})
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def morris_problem(params: list[Param]) -> dict:
    """The SALib problem: names and bounds (in the unit of each key)."""
    return {"num_vars": len(params), "names": [p.name for p in params], "bounds": [[p.low, p.high] for p in params]}


def morris_design(params: list[Param], trajectories: int, levels: int, seed: int) -> np.ndarray:
    """Morris' trajectories (SALib ``sample.morris``): (trajectories x (k+1)) rows of parameter values."""
    from SALib.sample import morris as morris_sample

    return morris_sample.sample(morris_problem(params), N=int(trajectories), num_levels=int(levels), seed=int(seed))


def design(params: list[Param], trajectories: int, levels: int, seed: int) -> tuple[list[Case], np.ndarray]:
    """Every case: nominal, nominal re-calibrated (the check that the calibration itself moves nothing), each
    parameter at its low and high end, and the Morris rows of the drawn pool (none when ``trajectories`` is 0):
    ``trajectories`` x (1 + :data:`MORRIS_SPARE_PER_TRAJECTORY`) trajectories of one SALib design, the requested
    ones first and the spares that replace an infeasible one after them (SALib draws trajectory after trajectory,
    so the first ``trajectories`` are the design of that size). Only the spares needed are evaluated."""
    cases = [Case("nominal", ()), Case("nominal_recalibrated", (), force_recalibration=True)]
    for p in params:
        cases += [Case(f"{p.name}:low", ((p.name, p.low),)), Case(f"{p.name}:high", ((p.name, p.high),))]
    n_pool = trajectories * (1 + MORRIS_SPARE_PER_TRAJECTORY)
    X = morris_design(params, n_pool, levels, seed) if trajectories > 0 else np.zeros((0, len(params)))
    for i, row in enumerate(X):
        cases.append(Case(f"morris:{i}", tuple((p.name, float(v)) for p, v in zip(params, row))))
    return cases, X


def trajectory_feasible(results: list[dict]) -> bool:
    """A trajectory can be used when every one of its runs was evaluated (status 'ok')."""
    return all(r["status"] == "ok" for r in results)


def select_trajectories(n_wanted: int, n_pool: int, evaluate: Callable[[list[int]], list[list[dict]]]):
    """The rejection rule: the first ``n_wanted`` trajectories of the pool (in design order) whose every run is
    feasible. ``evaluate(trajectory indices)`` returns the results of their runs; it is called first for the
    requested trajectories, then for as many spares as trajectories were rejected, until ``n_wanted`` are feasible
    or the pool is spent. Returns (used trajectory indices, rejected trajectory indices)."""
    used, rejected = [], []
    nxt = min(n_wanted, n_pool)
    batch = list(range(nxt))
    while batch:
        for t, res in zip(batch, evaluate(batch)):
            (used if trajectory_feasible(res) else rejected).append(t)
        more = min(n_wanted - len(used), n_pool - nxt)
        batch = list(range(nxt, nxt + more))
        nxt += more
    return used, rejected


_CONTEXT: dict[str, tuple] = {}


def run_case_task(
    machine_json: str, cfg_json: str, ranges_json: str, case: Case, partial_dir: str | None, study_key: str
) -> tuple[str, dict]:
    """Evaluate one case on a worker (machine rebuilt from its resolved content) and save its result."""
    from mobilecosim.machine import Machine
    from mobilecosim.studies.steady_map import save_partial

    ck = "|".join((machine_json, cfg_json, ranges_json))
    ctx = _CONTEXT.get(ck)
    if ctx is None:
        machine = Machine.from_resolved(json.loads(machine_json))
        cfg = StudyConfig.model_validate_json(cfg_json)
        ranges = RangesFile.model_validate_json(ranges_json)
        ctx = (machine, cfg, ranges, resolve_params(ranges, machine, cfg))
        _CONTEXT.clear()
        _CONTEXT[ck] = ctx
    machine, cfg, ranges, params = ctx
    res = evaluate_case(
        machine, cfg, params, dict(case.values), ranges.split_reference, force_recalibration=case.force_recalibration
    )
    res.update(case=case.name, study_key=study_key)
    if partial_dir is not None:
        save_partial(Path(partial_dir), case.key, res)
    return case.key, res


# ------------------------------------------------------------------------------------------------------------
# the whole study
# ------------------------------------------------------------------------------------------------------------
def _analyse_morris(
    params: list[Param], X: np.ndarray, results: list[dict], figs: list[str], levels: int, seed: int
) -> dict:
    """Morris' mu, mu*, sigma and the 95 % bootstrap interval of mu* per figure (SALib ``analyze.morris``), over
    the trajectories whose every row was evaluated (after :func:`select_trajectories`, all of them)."""
    from SALib.analyze import morris as morris_analyze

    k = len(params)
    n_traj = X.shape[0] // (k + 1)
    ok = [all(results[t * (k + 1) + j]["status"] == "ok" for j in range(k + 1)) for t in range(n_traj)]
    keep = [t for t in range(n_traj) if ok[t]]
    out = {"trajectories": n_traj, "trajectories_used": len(keep)}
    if len(keep) < 2:
        return out
    rows = np.concatenate([np.arange(t * (k + 1), (t + 1) * (k + 1)) for t in keep])
    for f in figs:
        Y = np.array([results[i][f] for i in rows], dtype=float)
        si = morris_analyze.analyze(
            morris_problem(params), X[rows], Y, num_levels=levels, seed=seed, print_to_console=False
        )
        out[f] = {m: np.asarray(si[m], dtype=float) for m in ("mu", "mu_star", "sigma", "mu_star_conf")}
    return out


def run_sensitivity(
    cfg: StudyConfig | None = None,
    out_dir: Path | None = None,
    *,
    machine=None,
    ranges: str | Path | RangesFile = DEFAULT_RANGES,
    trajectories: int = MORRIS_TRAJECTORIES_DEFAULT,
    levels: int = MORRIS_LEVELS_DEFAULT,
    seed: int = MORRIS_SEED_DEFAULT,
    workers: int | None = None,
    scheduler: str | None = None,
    in_process: bool = False,
    progress: Callable[[int, int], None] | None = None,
    force: bool = False,
    figures: bool = True,
) -> tuple[xr.Dataset, dict]:
    """The sensitivity of the steady study's headline (fast path) on a machine (name, file or Machine; default the
    paper's) over the parameters of ``ranges`` (a shipped name, a file, or a RangesFile).

    With ``out_dir``: resumes from the case results saved there (same machine, study config and model code; else
    StaleResultsError unless ``force``), writes ``sensitivity.nc``, ``sensitivity_tornado.png``,
    ``sensitivity_table.csv`` and ``report.md``. ``trajectories``: Morris trajectories (0: one-at-a-time only).
    Cases run on Dask worker processes unless ``in_process`` (a script needs the ``__main__`` guard).
    Returns (Dataset, summary)."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.errors import check_range
    from mobilecosim.machine import Machine
    from mobilecosim.studies.steady_map import save_partial, saved_results, study_key_parts

    cfg = cfg if cfg is not None else StudyConfig()
    m = machine if isinstance(machine, Machine) else Machine.load(machine) if machine is not None else Machine.load()
    cfg = cfg.for_machine(m)
    rf = ranges if isinstance(ranges, RangesFile) else load_ranges(ranges)
    check_range("trajectories", trajectories, 0, 1000)
    check_range("levels", levels, 2, 20)
    if trajectories and levels % 2:
        raise InputError(f"levels={levels} is out of range: Morris needs an even number of levels")
    cfg.check_system(CoupledSystem.from_machine(m), "fast")
    params = resolve_params(rf, m, cfg)
    cases, X = design(params, int(trajectories), int(levels), int(seed))
    figs = figure_names(cfg)
    t0 = time.perf_counter()
    partial, study_key, done = saved_results(
        out_dir, PARTIAL, study_key_parts(METHOD, cfg, m), {c.key for c in cases}, force=force
    )
    k = len(params)
    base = [c for c in cases if not c.name.startswith("morris:")]
    pool = cases[len(base) :]
    n_pool = len(pool) // (k + 1)
    traj = lambda t: pool[t * (k + 1) : (t + 1) * (k + 1)]  # noqa: E731
    n_total, n_loaded, n_done = 0, 0, 0
    machine_json = json.dumps(m.resolved(), sort_keys=True)
    cfg_json, ranges_json = cfg.model_dump_json(), rf.model_dump_json()
    pdir = str(partial.resolve()) if partial is not None else None

    def on_result(kr):
        nonlocal n_done
        key, r = kr
        if partial is not None:
            save_partial(partial, key, r)
        done[key] = r
        n_done += 1
        if progress:
            progress(n_done, n_total)

    def run(batch: list[Case]) -> None:
        """Evaluate the cases of ``batch`` not yet done (saved ones were loaded)."""
        nonlocal n_total, n_loaded, n_done
        new = {c.key: c for c in batch if c.key not in done and c.key not in counted}
        old = {c.key for c in batch if c.key in done and c.key not in counted}
        counted.update(new)
        counted.update(dict.fromkeys(old))
        n_total += len(new) + len(old)
        n_loaded += len(old)
        n_done += len(old)
        if progress:
            progress(n_done, n_total)
        todo = list(new.values())
        if in_process:
            for c in todo:
                on_result(run_case_task(machine_json, cfg_json, ranges_json, c, pdir, study_key))
        elif todo:
            from mobilecosim.studies.parallel import run_on_cluster

            run_on_cluster(
                run_case_task,
                [
                    (f"sensitivity-{study_key}-{c.key}", (machine_json, cfg_json, ranges_json, c, pdir, study_key))
                    for c in todo
                ],
                on_result,
                workers=workers,
                scheduler=scheduler,
            )

    counted: dict = {}

    def evaluate(ts: list[int]) -> list[list[dict]]:
        run((base if not counted else []) + [c for t in ts for c in traj(t)])
        return [[done[c.key] for c in traj(t)] for t in ts]

    used, rejected = select_trajectories(int(trajectories), n_pool, evaluate)
    if not counted:  # no Morris design: the base cases alone
        run(base)
    wall = time.perf_counter() - t0
    evaluated = base + [c for t in sorted(used + rejected) for c in traj(t)]
    results = [done[c.key] for c in evaluated]
    rows = np.array([t * (k + 1) + j for t in used for j in range(k + 1)], dtype=int)
    ds = assemble(
        params,
        base + [c for t in used for c in traj(t)],
        [done[c.key] for c in base] + [done[c.key] for t in used for c in traj(t)],
        X[rows] if rows.size else np.zeros((0, k)),
        figs,
        cfg,
        m,
        rf,
        levels=int(levels),
        seed=int(seed),
        trajectories=int(trajectories),
        used=used,
        rejected=[(t, X[t * (k + 1) : (t + 1) * (k + 1)], [done[c.key] for c in traj(t)]) for t in rejected],
    )
    timing = timing_figures(evaluated, results, wall, n_loaded)
    ds.attrs.update({f"timing_{k}": v for k, v in timing.items()})
    summary = summarise(ds, params, figs, timing)
    if out_dir is None:
        return ds, summary
    from mobilecosim.cosim.recorder import write_netcdf

    out_dir = Path(out_dir)
    summary["netcdf"] = str(write_netcdf(ds, out_dir / "sensitivity.nc"))
    summary["table_csv"] = str(write_table_csv(summary, out_dir / "sensitivity_table.csv"))
    figures_out = {}
    if figures:
        from mobilecosim.plots.sensitivity import morris_figure, tornado_figure

        figures_out["tornado"] = tornado_figure(ds, out_dir / "sensitivity_tornado.png", figs[:2])
        if "morris_mu_star" in ds:
            figures_out["morris"] = morris_figure(ds, out_dir / "sensitivity_morris.png", figs[0])
    from mobilecosim.studies.report import write_sensitivity_report

    summary["report"] = str(write_sensitivity_report(ds, summary, figures_out, out_dir, machine=m))
    return ds, summary


def timing_figures(cases: list[Case], results: list[dict], wall_s: float, n_loaded: int) -> dict:
    """Run time: wall time, cases, cost per evaluation (with and without re-calibration)."""
    w_cal = [r["wall_s"] for c, r in zip(cases, results) if r.get("recalibrated")]
    w_no = [r["wall_s"] for c, r in zip(cases, results) if not r.get("recalibrated")]
    return {
        "wall_s": wall_s,
        "cases": len(cases),
        "cases_loaded_from_previous_run": n_loaded,
        "cases_failed": sum(r["status"] != "ok" for r in results),
        "evaluation_s_mean_recalibrated": float(np.mean(w_cal)) if w_cal else 0.0,
        "evaluation_s_mean_not_recalibrated": float(np.mean(w_no)) if w_no else 0.0,
        "evaluations_recalibrated": len(w_cal),
        "evaluation_s_total": float(sum(w_cal) + sum(w_no)),
    }


def assemble(
    params: list[Param],
    cases: list[Case],
    results: list[dict],
    X: np.ndarray,
    figs: list[str],
    cfg: StudyConfig,
    machine,
    ranges: RangesFile,
    *,
    levels: int,
    seed: int,
    trajectories: int | None = None,
    used: list[int] | None = None,
    rejected: list[tuple[int, np.ndarray, list[dict]]] = (),
) -> xr.Dataset:
    """The Dataset: nominal figures, one-at-a-time figures (figure x parameter x end), Morris design (the used
    trajectories: ``X`` and the ``morris:`` cases), figures and indices, the rejected trajectories (pool index,
    rows, feasibility and reason of each run: the infeasible joint region); the machine and the ranges in the
    attributes. ``trajectories``: the number requested; ``used``: the pool index of each used trajectory."""
    from mobilecosim._version import __version__

    by = {c.name: r for c, r in zip(cases, results)}
    names = [p.name for p in params]
    val = lambda r, f: r.get(f, np.nan) if r.get("status") == "ok" else np.nan  # noqa: E731
    nominal = np.array([val(by["nominal"], f) for f in figs])
    oat = np.array([[[val(by[f"{p.name}:{e}"], f) for e in ("low", "high")] for p in params] for f in figs])
    ds = xr.Dataset(
        coords={"figure": ("figure", figs), "parameter": ("parameter", names), "end": ("end", ["low", "high"])}
    )
    ds["label"] = ("parameter", [p.label for p in params])
    ds["unit"] = ("parameter", [p.unit for p in params])
    ds["component"] = ("parameter", [p.component for p in params])
    ds["recalibrated"] = (
        "parameter",
        np.array([p.recalibrate for p in params], dtype=np.int8),
        {"long_name": "the engine is re-calibrated to the data sheet after the change"},
    )
    ds["source"] = ("parameter", [p.source for p in params])
    ds["nominal_value"] = ("parameter", [p.nominal for p in params], {"long_name": "machine's value (unit of 'unit')"})
    ds["value"] = (
        ("parameter", "end"),
        [[p.low, p.high] for p in params],
        {"long_name": "parameter value at the end of its range (unit of 'unit')"},
    )
    ds["nominal"] = ("figure", nominal, {"units": "%", "long_name": "headline figure of the nominal machine"})
    ds["nominal_recalibrated"] = (
        "figure",
        np.array([val(by["nominal_recalibrated"], f) for f in figs]),
        {"units": "%", "long_name": "nominal machine with its engine re-calibrated"},
    )
    ds["oat"] = (
        ("figure", "parameter", "end"),
        oat,
        {"units": "%", "long_name": "headline figure with one parameter at an end of its range"},
    )
    ds["oat_effect"] = (
        ("figure", "parameter", "end"),
        oat - nominal[:, None, None],
        {"units": "percentage points", "long_name": "one-at-a-time change against the nominal"},
    )
    ds["oat_failed"] = (
        ("parameter", "end"),
        np.array([[by[f"{p.name}:{e}"]["status"] != "ok" for e in ("low", "high")] for p in params], dtype=np.int8),
    )
    k = len(params)
    mor = [r for c, r in zip(cases, results) if c.name.startswith("morris:")]
    if X.shape[0]:
        ds["morris_x"] = (("morris_run", "parameter"), X, {"long_name": "Morris design (unit of 'unit')"})
        ds["morris_y"] = (("figure", "morris_run"), np.array([[val(r, f) for r in mor] for f in figs]), {"units": "%"})
        an = _analyse_morris(params, X, mor, figs, levels, seed)
        ds.attrs.update(
            morris_trajectories=an["trajectories"] if trajectories is None else int(trajectories),
            morris_trajectories_used=an["trajectories_used"],
            morris_trajectories_rejected=len(rejected),
            morris_spares_per_trajectory=MORRIS_SPARE_PER_TRAJECTORY,
        )
        if used is not None:
            ds["morris_trajectory"] = (
                "morris_used",
                np.asarray(used, dtype=np.int64),
                {"long_name": "index of each used trajectory in the drawn design (requested ones first, spares after)"},
            )
        if an["trajectories_used"] >= 2:
            for m_ in ("mu", "mu_star", "sigma", "mu_star_conf"):
                ds[f"morris_{m_}"] = (
                    ("figure", "parameter"),
                    np.array([an[f][m_] for f in figs]),
                    {
                        "units": "percentage points per range",
                        "long_name": f"Morris {m_} (elementary effect over the whole range)",
                    },
                )
    if not X.shape[0] and trajectories:
        # Morris asked for, no trajectory feasible: the counts still go into the result, so that the summary and
        # the report say that there is no ranking and why (the rejected runs below), instead of leaving it out
        ds.attrs.update(
            morris_trajectories=int(trajectories),
            morris_trajectories_used=0,
            morris_trajectories_rejected=len(rejected),
            morris_spares_per_trajectory=MORRIS_SPARE_PER_TRAJECTORY,
        )
    if len(rejected):
        rx = np.concatenate([x for _t, x, _r in rejected])
        ds["morris_rejected_x"] = (
            ("morris_rejected_run", "parameter"),
            rx,
            {"long_name": "runs of the rejected trajectories (unit of 'unit')"},
        )
        ds["morris_rejected_trajectory"] = (
            "morris_rejected_run",
            np.array([t for t, x, _r in rejected for _ in range(len(x))], dtype=np.int64),
            {"long_name": "index of the rejected trajectory in the drawn design"},
        )
        ds["morris_rejected_feasible"] = (
            "morris_rejected_run",
            np.array([r["status"] == "ok" for _t, _x, rs in rejected for r in rs], dtype=np.int8),
            {"long_name": "1: the run was evaluated; 0: infeasible (morris_rejected_reason)"},
        )
        ds["morris_rejected_reason"] = (
            "morris_rejected_run",
            np.array([r.get("reason", "") if r["status"] != "ok" else "" for _t, _x, rs in rejected for r in rs]),
        )
    ds.attrs.update(
        {
            **machine.attrs(),
            "title": "sensitivity of the steady study's headline (fast path)",
            "software_version": __version__,
            "study_config": cfg.model_dump_json(),
            "ranges": ranges.model_dump_json(),
            "ranges_name": ranges.name,
            "morris_levels": levels,
            "morris_seed": seed,
            "n_parameters": k,
            "margin_bar": cfg.margin_bar
            if cfg.margin_bar is not None
            else machine.params("circuit").margin_setting_Pa / BAR_PA,
        }
    )
    for f, v in zip(figs, nominal):
        ds.attrs[f"nominal_{f}"] = float(v)
    return ds


def summarise(ds: xr.Dataset, params: list[Param], figs: list[str], timing: dict) -> dict:
    """Nominal headline, the one-at-a-time table (ranked by the largest change of the first figure), the top
    three, Morris' indices and the timing."""
    f0 = figs[0]
    rows = []
    for i, p in enumerate(params):
        eff = ds.oat_effect.sel(figure=f0).values[i]
        row = {
            "parameter": p.name,
            "label": p.label,
            "unit": p.unit,
            "nominal": p.nominal,
            "low": p.low,
            "high": p.high,
            "recalibrated": p.recalibrate,
            "source": p.source,
        }
        for f in figs:
            lo, hi = ds.oat.sel(figure=f).values[i]
            row[f"{f}_low"], row[f"{f}_high"] = float(lo), float(hi)
        row["largest_change_pp"] = float(np.nanmax(np.abs(eff))) if np.isfinite(eff).any() else float("nan")
        if "morris_mu_star" in ds:
            row["morris_mu_star_pp"] = float(ds.morris_mu_star.sel(figure=f0).values[i])
            row["morris_sigma_pp"] = float(ds.morris_sigma.sel(figure=f0).values[i])
            row["morris_mu_star_conf_pp"] = float(ds.morris_mu_star_conf.sel(figure=f0).values[i])
        rows.append(row)
    rows.sort(key=lambda r: -r["largest_change_pp"] if math.isfinite(r["largest_change_pp"]) else 0.0)
    top = [
        {
            "parameter": r["parameter"],
            "label": r["label"],
            "largest_change_pp": r["largest_change_pp"],
            "low": r[f"{f0}_low"],
            "high": r[f"{f0}_high"],
        }
        for r in rows[:3]
    ]
    nominal = {f: float(v) for f, v in zip(figs, ds.nominal.values)}
    recal = {f: float(v) for f, v in zip(figs, ds.nominal_recalibrated.values)}
    for r in rows:  # a failed case is None in the summary (JSON has no NaN), NaN in the Dataset
        r.update({k: None for k, v in r.items() if isinstance(v, float) and not math.isfinite(v)})
    for t in top:
        t.update({k: None for k, v in t.items() if isinstance(v, float) and not math.isfinite(v)})
    out = {
        "machine": ds.attrs["machine"],
        "machine_hash": ds.attrs["machine_hash"],
        "figure": f0,
        "nominal": nominal,
        "nominal_recalibrated_change_pp": {f: recal[f] - nominal[f] for f in figs},
        "table": rows,
        "top_three": top,
        "timing": timing,
    }
    if "morris_mu_star" in ds:
        order = np.argsort(-ds.morris_mu_star.sel(figure=f0).values)
        out["morris_top_three"] = [params[i].name for i in order[:3]]
        out["morris_trajectories_used"] = int(ds.attrs["morris_trajectories_used"])
    if "morris_trajectories" in ds.attrs:
        out["morris_trajectories"] = int(ds.attrs["morris_trajectories"])
        out["morris_trajectories_used"] = int(ds.attrs.get("morris_trajectories_used", 0))
        out["morris_trajectories_rejected"] = int(ds.attrs.get("morris_trajectories_rejected", 0))
        out["morris_rejected"] = rejected_runs(ds)
    return out


def rejected_runs(ds: xr.Dataset) -> list[dict]:
    """The infeasible runs of the rejected Morris trajectories: trajectory (index in the drawn design), run within
    it, the reason and the parameter values (unit of each key)."""
    if "morris_rejected_x" not in ds:
        return []
    names = [str(n) for n in ds.parameter.values]
    tr = ds.morris_rejected_trajectory.values
    out = []
    for i in np.flatnonzero(ds.morris_rejected_feasible.values == 0):
        run = int(i - np.flatnonzero(tr == tr[i])[0])
        out.append(
            {
                "trajectory": int(tr[i]),
                "run": run,
                "reason": str(ds.morris_rejected_reason.values[i]),
                "values": {n: float(v) for n, v in zip(names, ds.morris_rejected_x.values[i])},
            }
        )
    return out


def write_table_csv(summary: dict, path: Path) -> Path:
    """The one-at-a-time table (one row per parameter) as CSV, atomically."""
    import csv
    import io

    rows = summary["table"]
    keys = [k for k in rows[0] if k != "source"] + ["source"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys)
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in keys})
    atomic_write_text(path, buf.getvalue())
    return Path(path)
