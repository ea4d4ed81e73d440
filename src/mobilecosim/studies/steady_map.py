"""The steady-state fuel study: fuel-optimal engine speed over the pump's working range (paper sections 3-4).

For every working point (p_LS, Q) and every target speed of the sweep, an *evaluator* returns the steady state
(fuel mass flow, torques, feasibility). Two evaluators exist (:mod:`mobilecosim.studies.evaluators`): the
simulated one (coupled crank-angle co-simulation to a verified steady state) and the fast path (engine map +
algebraic pump/valve steady state).

Execution: every (point, speed) is a task (:mod:`mobilecosim.studies.tasks`); results are saved one file per task
as they complete (``<out>/partial/``, atomic writes), so an interrupted study resumes where it stopped and
recomputes nothing. Saved results are keyed by a hash of everything that decides them (method, study config,
steady criterion, resolved machine, model code; ``study_key.json``): a rerun into the same folder with any of
these changed is refused with one line naming what changed (``force`` discards the old results), never mixed.
Tasks run on a Dask distributed cluster (a LocalCluster on the local cores by default, or ``scheduler`` address);
the workers rebuild the machine from its resolved content.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from mobilecosim.errors import InputError
from mobilecosim.fileio import atomic_write_text
from mobilecosim.studies.config import StudyConfig
from mobilecosim.studies.tasks import (  # noqa: F401
    RESULT_FIELDS,
    RESULT_UNITS,
    STATUS_FAILED,
    STATUS_INFEASIBLE_FLOW,
    STATUS_INFEASIBLE_POWER,
    STATUS_MEANINGS,
    STATUS_NOT_SETTLED,
    STATUS_OK,
    STATUS_OUTSIDE_MAP,
    Task,
    all_tasks,
    task_key,
)
from mobilecosim.units import BAR_PA, KW_W, L_MIN_M3_S

MANIFEST = "study_key.json"  # in each partial folder: what the saved task results were computed for


class StaleResultsError(InputError):
    """The saved results in an output folder belong to another study, machine, criterion or model code."""


def load_partials(partial_dir: Path, study_key: str | None = None) -> dict[str, dict]:
    """Saved task results by task key (unreadable files are ignored and will be recomputed). With ``study_key``,
    only results saved under that key count (the others belong to another study)."""
    out = {}
    if partial_dir.is_dir():
        for f in partial_dir.glob("*.json"):
            if f.name == MANIFEST:
                continue
            try:
                r = json.loads(f.read_text())
            except (OSError, json.JSONDecodeError):
                continue
            if study_key is None or r.get("study_key") == study_key:
                out[f.stem] = r
    return out


def save_partial(partial_dir: Path, key: str, result: dict) -> None:
    """Save one task's result atomically."""
    atomic_write_text(partial_dir / f"{key}.json", json.dumps(result, allow_nan=True))


# ------------------------------------------------------------------------------------------------------------
# per-point analysis
# ------------------------------------------------------------------------------------------------------------
def refine_minimum(speeds: np.ndarray, fuel: np.ndarray) -> tuple[float, float]:
    """Speed and fuel rate at the minimum of fuel(speed) over feasible samples (NaN = infeasible).

    A parabola through the least sample and its two neighbours gives the refined minimum when the least sample is
    interior and the parabola is convex; at an end of the feasible range the sample itself is returned.
    """
    ok = np.isfinite(fuel)
    if not ok.any():
        return float("nan"), float("nan")
    s, f = speeds[ok], fuel[ok]
    i = int(np.argmin(f))
    if 0 < i < s.size - 1:
        x, y = s[i - 1 : i + 2], f[i - 1 : i + 2]
        a, b, c = np.polyfit(x, y, 2)
        if a > 0:
            xm = -b / (2 * a)
            if x[0] <= xm <= x[2]:
                return float(xm), float(np.polyval([a, b, c], xm))
    return float(s[i]), float(f[i])


def assemble(
    cfg: StudyConfig,
    results: dict[str, dict],
    *,
    method: str,
    attrs: dict | None = None,
    extra_points: list[tuple[float, float]] = (),
) -> xr.Dataset:
    """Build the study Dataset from task results (dims p_ls_bar, flow_l_min, speed_rpm) and derive the maps."""
    P, Q, N = cfg.p_ls_grid_bar(), cfg.flow_grid_l_min(), cfg.speed_grid_rpm()
    shape = (P.size, Q.size, N.size)
    data = {f: np.full(shape, np.nan) for f in RESULT_FIELDS}
    status = np.full(shape, STATUS_FAILED, dtype=np.int8)
    missing = 0
    for i, p in enumerate(P):
        for j, q in enumerate(Q):
            for k, n in enumerate(N):
                r = results.get(task_key(p, q, n))
                if r is None:
                    missing += 1
                    continue
                status[i, j, k] = r["status"]
                for f in RESULT_FIELDS:
                    v = r.get(f)
                    data[f][i, j, k] = np.nan if v is None else v
    units = RESULT_UNITS
    dims = ("p_ls_bar", "flow_l_min", "speed_rpm")
    ds = xr.Dataset(
        coords={
            "p_ls_bar": ("p_ls_bar", P, {"units": "bar", "long_name": "load-sensing pressure"}),
            "flow_l_min": ("flow_l_min", Q, {"units": "l/min", "long_name": "pump flow demand"}),
            "speed_rpm": ("speed_rpm", N, {"units": "r/min", "long_name": "engine target speed"}),
        }
    )
    ok = status == STATUS_OK
    for f in RESULT_FIELDS:
        ds[f] = (
            dims,
            np.where(ok | (f in ("settle_time_s", "sim_time_s", "wall_s")), data[f], np.nan),
            {"units": units[f]},
        )
    ds["status"] = (
        dims,
        status,
        {"flag_values": np.arange(len(STATUS_MEANINGS.split()), dtype=np.int8), "flag_meanings": STATUS_MEANINGS},
    )
    ds["feasible"] = (dims, ok.astype(np.int8), {"units": "1", "long_name": "steady state reached and feasible"})
    derive_maps(ds, cfg)
    ds.attrs.update({"method": method, "missing_tasks": missing, "study_config": cfg.model_dump_json()})
    if cfg.margin_bar is not None:
        ds.attrs["margin_bar"] = cfg.margin_bar
    if attrs:
        ds.attrs.update(attrs)
    return ds


def derive_maps(ds: xr.Dataset, cfg: StudyConfig) -> None:
    """Per-point maps: optimal speed, fuel at optimum, system SFC, baseline fuel and improvements (in place)."""
    P, Q, N = ds.p_ls_bar.values, ds.flow_l_min.values, ds.speed_rpm.values
    fuel = ds.fuel_rate_g_s.values
    n_opt = np.full((P.size, Q.size), np.nan)
    f_opt = np.full((P.size, Q.size), np.nan)
    for i in range(P.size):
        for j in range(Q.size):
            n_opt[i, j], f_opt[i, j] = refine_minimum(N, fuel[i, j])
    p2d = P[:, None] * BAR_PA * np.ones((1, Q.size))
    q2d = Q[None, :] * L_MIN_M3_S * np.ones((P.size, 1))
    hyd_kw = p2d * q2d / KW_W
    d2 = ("p_ls_bar", "flow_l_min")
    ds["optimal_speed_rpm"] = (d2, n_opt, {"units": "r/min", "long_name": "speed of least fuel mass flow (refined)"})
    ds["fuel_rate_opt_g_s"] = (d2, f_opt, {"units": "g/s"})
    ds["load_power_kW"] = (d2, hyd_kw, {"units": "kW", "long_name": "hydraulic power to the load p_LS*Q"})
    ds["system_sfc_g_kWh"] = (
        d2,
        f_opt * 3600.0 / hyd_kw,
        {"units": "g/kWh", "long_name": "fuel mass flow at the optimal speed / (p_LS*Q)"},
    )
    ds["point_feasible"] = (d2, np.isfinite(f_opt).astype(np.int8), {"units": "1"})
    for b in cfg.baselines_rpm:
        k = int(np.argmin(np.abs(N - b)))
        fb = fuel[:, :, k]
        tag = f"{int(round(b))}"
        ds[f"fuel_rate_{tag}_g_s"] = (d2, fb, {"units": "g/s", "long_name": f"fuel mass flow at constant {tag} r/min"})
        ds[f"improvement_vs_{tag}_pct"] = (
            d2,
            (fb - f_opt) / fb * 100.0,
            {
                "units": "%",
                "long_name": f"(m_{tag} - m_opt)/m_{tag}*100; NaN where constant {tag} r/min cannot serve the point",
            },
        )
        ds[f"baseline_{tag}_feasible"] = (d2, np.isfinite(fb).astype(np.int8), {"units": "1"})


POWER_BINS_KW = (0.0, 5.0, 10.0, 20.0, 30.0, 50.0)  # load-power bins of the improvement table


def improvement_by_power(ds: xr.Dataset, cfg: StudyConfig) -> list[dict]:
    """Mean and max improvement against each baseline per bin of load power p_LS*Q (served points only)."""
    P = ds.load_power_kW.values
    rows = []
    for lo, hi in zip(POWER_BINS_KW[:-1], POWER_BINS_KW[1:]):
        row = {"load_power_kW": f"{lo:g}-{hi:g}"}
        for b in cfg.baselines_rpm:
            tag = f"{int(round(b))}"
            imp = ds[f"improvement_vs_{tag}_pct"].values
            sel = np.isfinite(imp) & (P >= lo) & (P < hi)
            row[f"points_{tag}"] = int(sel.sum())
            row[f"mean_vs_{tag}_pct"] = float(np.mean(imp[sel])) if sel.any() else None  # no point in the bin
            row[f"max_vs_{tag}_pct"] = float(np.max(imp[sel])) if sel.any() else None
        rows.append(row)
    return rows


def headline(ds: xr.Dataset, cfg: StudyConfig) -> dict:
    """Headline numbers: mean and max improvement against each baseline, share of points each baseline cannot serve."""
    out = {"n_points": int(ds.p_ls_bar.size * ds.flow_l_min.size), "n_points_feasible": int(ds.point_feasible.sum())}
    feas = ds.point_feasible.values.astype(bool)
    N = ds.speed_rpm.values
    for b in cfg.baselines_rpm:
        tag = f"{int(round(b))}"
        imp = ds[f"improvement_vs_{tag}_pct"].values
        served = np.isfinite(imp) & feas
        # a baseline run that failed is a failure (counted in the timing, named in the summary), not "not served"
        failed = ds.status.values[:, :, int(np.argmin(np.abs(N - b)))] == STATUS_FAILED
        out[f"improvement_vs_{tag}_mean_pct"] = float(np.mean(imp[served])) if served.any() else None
        out[f"improvement_vs_{tag}_max_pct"] = float(np.max(imp[served])) if served.any() else None
        out[f"share_not_served_by_{tag}_pct"] = float(100.0 * (feas & ~served & ~failed).sum() / max(feas.sum(), 1))
    return out


# ------------------------------------------------------------------------------------------------------------
# execution
# ------------------------------------------------------------------------------------------------------------
_EVALUATORS: dict[str, object] = {}
SYSTEM_OPTIONS = ("h_s", "hyd_dt_s", "ca_step_deg", "method")  # what a worker needs besides the machine


def system_options(system) -> dict:
    """The solver settings of a system, for a worker to rebuild the same system from its machine."""
    return {
        "h_s": system.h,
        "hyd_dt_s": system.h / system.n_sub,
        "ca_step_deg": system.ca_step_deg,
        "method": system.circuit.method,
    }


def _worker_evaluator(method: str, cfg_json: str, machine_json: str, options_json: str):
    key = "|".join((method, cfg_json, machine_json, options_json))
    ev = _EVALUATORS.get(key)
    if ev is None:
        from mobilecosim.cosim.system import CoupledSystem
        from mobilecosim.machine import Machine
        from mobilecosim.studies.evaluators import make_evaluator

        system = CoupledSystem.from_machine(Machine.from_resolved(json.loads(machine_json)), **json.loads(options_json))
        ev = make_evaluator(method, StudyConfig.model_validate_json(cfg_json), system)
        _EVALUATORS.clear()  # one study per worker at a time: do not keep old systems alive
        _EVALUATORS[key] = ev
    return ev


def run_task(
    method: str,
    cfg_json: str,
    machine_json: str,
    options_json: str,
    task: Task,
    partial_dir: str | None,
    study_key: str,
) -> tuple[str, dict]:
    """Evaluate one (point, speed) on the machine rebuilt from its resolved content, and save it (on a worker)."""
    ev = _worker_evaluator(method, cfg_json, machine_json, options_json)
    t0 = time.perf_counter()
    res = ev(task.p_ls_bar, task.flow_l_min, task.speed_rpm)
    res.setdefault("wall_s", time.perf_counter() - t0)
    res["study_key"] = study_key
    if partial_dir is not None:
        save_partial(Path(partial_dir), task.key, res)
    return task.key, res


def run_task_batch(
    method: str,
    cfg_json: str,
    machine_json: str,
    options_json: str,
    tasks: list[Task],
    partial_dir: str | None,
    study_key: str,
) -> list[tuple[str, dict]]:
    """:func:`run_task` for several tasks in one Dask job (each saved on the worker as it completes)."""
    return [run_task(method, cfg_json, machine_json, options_json, t, partial_dir, study_key) for t in tasks]


# Tasks per Dask job. A job costs the scheduler a few ms and carries the resolved machine (~32 kB of JSON); one job
# per task made that overhead larger than the tasks themselves (~15 ms each): 3801 jobs, ~120 MB pickled. Jobs
# of up to 32 tasks (~0.5 s of work) keep at least JOBS_PER_WORKER_MIN jobs per worker so that small studies still
# spread over every worker. Results do not depend on the grouping (each task's result depends on its inputs only).
TASKS_PER_JOB_MAX = 32
JOBS_PER_WORKER_MIN = 8


def job_batches(tasks: list[Task], n_workers: int) -> list[list[Task]]:
    """Consecutive groups of ``tasks`` for the Dask jobs (see ``TASKS_PER_JOB_MAX``)."""
    per = max(1, min(TASKS_PER_JOB_MAX, len(tasks) // (JOBS_PER_WORKER_MIN * max(1, n_workers))))
    return [tasks[i : i + per] for i in range(0, len(tasks), per)]


def study_key_parts(method: str, cfg: StudyConfig, machine) -> dict:
    """Everything that decides a task's result: method, study config (grid, margin, baselines), steady criterion,
    resolved machine (its content hash) and the model code (source hash of the physics)."""
    from mobilecosim.provenance import model_code_hash

    cfg_d = json.loads(cfg.model_dump_json())
    steady = cfg_d.pop("steady")
    return {
        "method": method,
        "study_config": cfg_d,
        "steady_criterion": steady,
        "machine": machine.name,
        "machine_hash": machine.content_hash(),
        "model_code": model_code_hash(),
    }


def _key_of(parts: dict) -> str:
    import hashlib

    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:16]


def _what_changed(old: dict, new: dict) -> str:
    """One phrase per part that differs between two study keys."""
    out = []
    if old.get("method") != new.get("method"):
        out.append(f"method ({old.get('method')} -> {new.get('method')})")
    for part, label in (("study_config", "study config"), ("steady_criterion", "steady criterion")):
        a, b = old.get(part) or {}, new.get(part) or {}
        diff = [f"{k}: {a.get(k)!r} -> {b.get(k)!r}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
        if diff:
            out.append(f"{label} ({', '.join(diff[:3])}{', ...' if len(diff) > 3 else ''})")
    if old.get("machine_hash") != new.get("machine_hash"):
        out.append(
            f"machine ({old.get('machine')} {old.get('machine_hash')} -> {new.get('machine')} "
            f"{new.get('machine_hash')})"
        )
    if old.get("model_code") != new.get("model_code"):
        out.append(f"model code ({old.get('model_code')} -> {new.get('model_code')})")
    return "; ".join(out) or "unknown"


def prepare_partials(partial: Path, parts: dict, *, force: bool = False) -> str:
    """Check (or, with ``force``, reset) the saved results in ``partial`` against the study key ``parts``; write the
    key. Raises StaleResultsError naming what changed when the saved results belong to another study."""
    key = _key_of(parts)
    mpath = partial / MANIFEST
    saved = [f for f in partial.glob("*.json") if f.name != MANIFEST] if partial.is_dir() else []
    old = None
    if mpath.exists():
        try:
            old = json.loads(mpath.read_text())
        except (OSError, json.JSONDecodeError):
            old = {}
    stale = (old is not None and old.get("key") != key) or (old is None and saved)
    if stale and not force:
        what = (
            _what_changed(old.get("parts", {}), parts)
            if old
            else "results saved without a study key (an older version)"
        )
        raise StaleResultsError(
            f"{partial} holds {len(saved)} task results of another study: {what} changed; "
            f"rerun with --force to discard them, or choose another --out"
        )
    if stale:
        for f in saved:
            f.unlink()
    partial.mkdir(parents=True, exist_ok=True)
    atomic_write_text(mpath, json.dumps({"key": key, "parts": parts}, indent=1, sort_keys=True))
    return key


def saved_results(
    out_dir: Path | None, partial_name: str, parts: dict, keys: set[str], *, force: bool = False
) -> tuple[Path | None, str, dict[str, dict]]:
    """(partial folder, study key, saved results of ``keys``) of a study keyed by ``parts`` in
    ``out_dir/partial_name`` (:func:`prepare_partials`: StaleResultsError or, with ``force``, a reset when the folder
    holds another study); with ``out_dir=None`` nothing is saved or loaded."""
    if out_dir is None:
        return None, _key_of(parts), {}
    partial = Path(out_dir) / partial_name
    study_key = prepare_partials(partial, parts, force=force)
    return partial, study_key, {k: v for k, v in load_partials(partial, study_key).items() if k in keys}


def run_tasks(
    method: str,
    cfg: StudyConfig,
    tasks: list[Task],
    out_dir: Path | None,
    *,
    system=None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    in_process: bool = False,
    partial_name: str = "partial",
    stats: dict | None = None,
    force: bool = False,
) -> dict[str, dict]:
    """Run every task not already saved under ``out_dir/<partial_name>``; returns all results (saved + new).

    ``system``: the CoupledSystem (default: the paper's machine); Dask workers rebuild it from its resolved
    machine. Saved results count only when they were computed for the same study key (method, study config,
    steady criterion, machine, model code); otherwise StaleResultsError, or with ``force`` they are discarded.
    ``out_dir=None`` saves nothing. ``stats``, if given, receives ``loaded`` and ``computed``."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.studies.evaluators import make_evaluator, study_machine

    system = system or CoupledSystem.default()
    cfg = cfg.for_machine(system.machine)
    machine = study_machine(system.machine, cfg)
    parts = study_key_parts(method, cfg, machine)
    partial, study_key, done = saved_results(out_dir, partial_name, parts, {t.key for t in tasks}, force=force)
    todo = [t for t in tasks if t.key not in done]
    if stats is not None:
        stats.update(loaded=len(done), computed=len(todo))
    n_total, n_done = len(tasks), len(tasks) - len(todo)
    if progress:
        progress(n_done, n_total)
    if not todo:
        return done
    cfg_json = cfg.model_dump_json()
    if in_process:
        ev = make_evaluator(method, cfg, system)
        for t in todo:
            t0 = time.perf_counter()
            r = ev(t.p_ls_bar, t.flow_l_min, t.speed_rpm)
            r.setdefault("wall_s", time.perf_counter() - t0)
            r["study_key"] = study_key
            if partial is not None:
                save_partial(partial, t.key, r)
            done[t.key] = r
            n_done += 1
            if progress:
                progress(n_done, n_total)
        return done
    from mobilecosim.studies.parallel import run_on_cluster, worker_count

    machine_json = json.dumps(system.machine.resolved(), sort_keys=True)
    options_json = json.dumps(system_options(system), sort_keys=True)
    pdir = str(partial.resolve()) if partial is not None else None

    def on_result(batch):
        nonlocal n_done
        for k, r in batch:
            if partial is not None:
                save_partial(partial, k, r)  # also on the client side: a remote worker's disk may not be ours
            done[k] = r
            n_done += 1
        if progress:
            progress(n_done, n_total)

    batches = job_batches(todo, worker_count(workers))
    run_on_cluster(
        run_task_batch,
        [
            (
                f"steady-{study_key}-{b[0].key}-{len(b)}",
                (method, cfg_json, machine_json, options_json, b, pdir, study_key),
            )
            for b in batches
        ],
        on_result,
        workers=workers,
        scheduler=scheduler,
    )
    return done


# ------------------------------------------------------------------------------------------------------------
# the whole study
# ------------------------------------------------------------------------------------------------------------
FIG15_POINT = (50.0, 90.0)  # paper Fig. 15: fuel vs speed at 90 l/min, 50 bar (p_ls_bar, flow_l_min)
FAST_CHECK_SAMPLE = 12  # points of the simulated study re-evaluated by the fast path


def run_steady_map(
    cfg: StudyConfig | None = None,
    out_dir: Path | None = None,
    *,
    machine=None,
    system=None,
    method: str = "simulated",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    in_process: bool | None = None,
    figures: bool = True,
    force: bool = False,
) -> tuple[xr.Dataset, dict]:
    """Run the steady study on a machine (a :class:`~mobilecosim.machine.Machine`, a name or file) or a
    ``system``; default the paper's machine and the paper's grid (the speed sweep
    the machine's where the config leaves it open: :meth:`StudyConfig.for_machine`).

    With ``out_dir``: resumes from the results saved there (when they belong to the same study, else
    StaleResultsError; ``force`` discards them), writes ``steady_map.nc``, figures and ``report.md``. With
    ``out_dir=None`` nothing is written. Returns (Dataset, summary dict with headline numbers and timings).
    The simulated method runs on Dask worker processes unless ``in_process``: a script calling it needs the
    ``if __name__ == "__main__":`` guard of Python's multiprocessing.
    """
    from mobilecosim.cosim.recorder import write_netcdf
    from mobilecosim.studies.evaluators import study_system

    cfg = cfg if cfg is not None else StudyConfig()
    if system is None:
        from mobilecosim.cosim.system import CoupledSystem
        from mobilecosim.machine import Machine

        m = (
            machine
            if isinstance(machine, Machine)
            else Machine.load(machine)
            if machine is not None
            else Machine.load()
        )
        system = CoupledSystem.from_machine(m)
    elif machine is not None:
        raise InputError("run_steady_map: give a machine or a system, not both")
    cfg = cfg.for_machine(system.machine)
    system = study_system(system, cfg)
    cfg.check_system(system, method)
    tasks = all_tasks(cfg, extra_points=[FIG15_POINT])
    out_dir = Path(out_dir) if out_dir is not None else None
    t0 = time.perf_counter()
    if in_process is None:
        in_process = method == "fast" and scheduler is None
    stats: dict = {}
    results = run_tasks(
        method,
        cfg,
        tasks,
        out_dir,
        system=system,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        in_process=in_process,
        partial_name="partial" if method == "simulated" else f"partial_{method}",
        stats=stats,
        force=force,
    )
    wall = time.perf_counter() - t0
    attrs = {**system.set_names(), "margin_bar": system.circuit.circuit.margin_setting_Pa / BAR_PA}
    ds = assemble(cfg, results, method=method, attrs=attrs)
    head = headline(ds, cfg)
    sim_s = float(np.nansum(ds.sim_time_s.values))
    failures = failed_tasks(tasks, results)
    timing = {
        "wall_s": wall,
        "tasks": len(tasks),
        "tasks_loaded_from_previous_run": stats["loaded"],
        "simulated_time_s": sim_s,
        "tasks_not_settled": int((ds.status.values == STATUS_NOT_SETTLED).sum()),
        "tasks_failed": len(failures),
        "tasks_outside_engine_map": int((ds.status.values == STATUS_OUTSIDE_MAP).sum()),
        "tasks_map_extrapolated": int(np.nansum(ds.map_extrapolated_1.values)),
    }
    ds.attrs.update({f"headline_{k}": v for k, v in head.items() if v is not None})
    summary = {
        "machine": system.machine.name,
        "machine_hash": system.machine.content_hash(),
        "headline": head,
        "timing": timing,
        "improvement_by_load_power": improvement_by_power(ds, cfg),
        "failed_tasks": failures,
    }
    check = fast_vs_simulated(cfg, ds, results, system) if method == "simulated" else None
    if check:
        summary["fast_check"] = check
    if out_dir is None:
        return ds, summary
    out_dir.mkdir(parents=True, exist_ok=True)
    nc = write_netcdf(ds, out_dir / ("steady_map.nc" if method == "simulated" else f"steady_map_{method}.nc"))
    summary["netcdf"] = str(nc)
    if figures:
        from mobilecosim.plots.study import fuel_vs_speed, study_figures

        figs = study_figures(ds, out_dir)
        sp = cfg.speed_grid_rpm()
        f15 = np.array(
            [
                results.get(task_key(*FIG15_POINT, n), {}).get("fuel_rate_g_s", np.nan)
                if results.get(task_key(*FIG15_POINT, n), {}).get("status") == STATUS_OK
                else np.nan
                for n in sp
            ],
            dtype=float,
        )
        n_opt, f_opt = refine_minimum(sp, f15)
        f15_fast = None
        if method == "simulated":
            from mobilecosim.studies.evaluators import FastEvaluator

            fe = FastEvaluator(cfg, system)
            rr = [fe(*FIG15_POINT, float(n)) for n in sp]
            f15_fast = np.array([r["fuel_rate_g_s"] if r["status"] == STATUS_OK else np.nan for r in rr])
        figs = {
            "fuel_vs_speed": fuel_vs_speed(
                sp, f15, *FIG15_POINT, n_opt, f_opt, out_dir / "fig15_fuel_vs_speed.png", fuel_fast_g_s=f15_fast, ds=ds
            ),
            **figs,
        }
        summary["fig15_optimal_speed_rpm"] = n_opt if np.isfinite(n_opt) else None
        from mobilecosim.studies.report import write_report

        summary["report"] = str(
            write_report(
                ds,
                head,
                figs,
                out_dir,
                timing=timing,
                check=check,
                by_power=summary["improvement_by_load_power"],
                machine=system.machine,
                failures=failures,
            )
        )
    return ds, summary


def failed_tasks(tasks: list[Task], results: dict[str, dict]) -> list[dict]:
    """Every task that failed (status ``failed``: the run stopped with an error, e.g. an over-speed at t = 0, or no
    result at all), with its point, speed and reason: failures are counted and named, never shown as points the
    machine "cannot serve"."""
    out = []
    for t in tasks:
        r = results.get(t.key)
        if r is None or r.get("status") == STATUS_FAILED:
            out.append(
                {
                    "p_ls_bar": t.p_ls_bar,
                    "flow_l_min": t.flow_l_min,
                    "speed_rpm": t.speed_rpm,
                    "reason": "no result" if r is None else str(r.get("reason", "unknown")),
                }
            )
    return out


def failures_line(failures: list[dict], n_tasks: int) -> str:
    """One line about the failed tasks of a study: how many, the first with its reason, how many share it."""
    if not failures:
        return ""
    f = failures[0]
    same = sum(1 for g in failures if g["reason"] == f["reason"])
    return (
        f"{len(failures)} of {n_tasks} tasks failed; first at p_LS {f['p_ls_bar']:g} bar, Q {f['flow_l_min']:g} "
        f"l/min, {f['speed_rpm']:g} r/min: {f['reason']}" + (f" ({same} tasks with this reason)" if same > 1 else "")
    )


def fast_vs_simulated(cfg: StudyConfig, ds: xr.Dataset, results: dict[str, dict], system=None) -> dict:
    """Re-evaluate a sample of simulated (point, speed) results with the fast path; fuel-rate differences."""
    from mobilecosim.studies.evaluators import FastEvaluator

    ok = [(k, r) for k, r in sorted(results.items()) if r.get("status") == STATUS_OK]
    if not ok:
        return {}
    idx = np.linspace(0, len(ok) - 1, min(FAST_CHECK_SAMPLE, len(ok))).round().astype(int)
    fast = FastEvaluator(cfg, system)
    rows = []
    for i in idx:
        key, r = ok[i]
        p, q, n = (float(x[1:]) for x in key.split("_"))
        f = fast(p, q, n)
        if f.get("status") != STATUS_OK:
            continue
        rows.append((p, q, n, r["fuel_rate_g_s"], f["fuel_rate_g_s"]))
    d = np.array([100.0 * (b - a) / a for *_, a, b in rows])
    return {
        "n_sampled": len(rows),
        "max_abs_fuel_diff_pct": float(np.max(np.abs(d))) if d.size else None,
        "mean_abs_fuel_diff_pct": float(np.mean(np.abs(d))) if d.size else None,
        "points": [
            {"p_ls_bar": p, "flow_l_min": q, "speed_rpm": n, "fuel_sim_g_s": a, "fuel_fast_g_s": b}
            for p, q, n, a, b in rows
        ],
    }
