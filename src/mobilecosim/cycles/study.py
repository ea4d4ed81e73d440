"""The cycle study: several strategies (or one strategy's parameter sweep) on one cycle, in parallel on Dask.

:func:`run_cycle_study` runs every strategy on the cycle (each a task on a Dask cluster, as the steady study's
tasks: a LocalCluster of worker processes or a scheduler address; workers rebuild the machine from its resolved
content), and builds one table (fuel per cycle and per hour, cycle time, against the reference strategy, the
Pareto set of fuel per cycle against cycle time), the figures (traces overlaid, the trade-off, the energy
account), the NetCDF file (table at the root, one group of traces per run) and the Markdown report.

Outputs are staged in a temporary folder beside ``out_dir`` and moved in when all are written: a run that fails
leaves the previous outputs as they were, never a mix.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import xarray as xr

from mobilecosim.cycles.cycle import cycle_json, load_cycle
from mobilecosim.cycles.run import AntiStall, run_cycle
from mobilecosim.cycles.strategies import DEFAULT_STRATEGIES, Strategy, parse_strategy, parse_sweep
from mobilecosim.errors import InputError
from mobilecosim.studies.parallel import worker_count

NETCDF = "cycle.nc"
REPORT = "report.md"
SUMMARY = "summary.json"
FIGURES = ("traces.png", "tradeoff.png", "energy_account.png")
REFERENCE_STRATEGY = "constant:speed_rpm=2200"
BOUND_SCHEDULE = "bound_schedule.csv"
BOUND_LABEL = "schedule:bound"
# the front's prices per second of cycle time, in units of the reference's mean fuel rate (0: time is free)
BOUND_FRONT_PRICES = (0.0, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)
BOUND_FIELDS = (
    ("bound_at_own_time_g_per_cycle", "g"),
    ("fuel_vs_bound_pct", "%"),
    ("fuel_g_per_h_vs_bound_pct", "%"),
    ("cycle_time_vs_bound_pct", "%"),
    ("saving_reached_pct", "%"),
)

TABLE_FIELDS = (
    ("fuel_g_per_cycle", "g"),
    ("cycle_time_s", "s"),
    ("fuel_g_per_h", "g/h"),
    ("cycles_per_h", "1/h"),
    ("fuel_vs_reference_pct", "%"),
    ("cycle_time_vs_reference_pct", "%"),
    ("fuel_g_per_h_vs_reference_pct", "%"),
    ("volume_delivered_l", "l"),
    ("volume_missed_l", "l"),
    ("fuel_g_per_l_delivered", "g/l"),
    ("flow_shortfall_l", "l"),
    ("fuel_g_per_kWh_load", "g/kWh"),
    ("min_speed_rpm", "r/min"),
    ("max_droop_rpm", "r/min"),
    ("stall_events", "1"),
    ("margin_short_time_s", "s"),
    ("p_delivery_peak_bar", "bar"),
    ("p_delivery_above_pc_time_s", "s"),
    ("underspeed_cut_max_1", "1"),
    ("underspeed_cut_time_s", "s"),
    ("energy_balance_error_pct", "%"),
    ("account_closure_error_pct", "%"),
    ("pareto", "1"),
    ("completed", "1"),
    ("wall_s", "s"),
)

_SYSTEMS: dict[str, object] = {}


def _system_for(machine_json: str):
    """The coupled system of a resolved machine, built once per worker process."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.machine import Machine

    s = _SYSTEMS.get(machine_json)
    if s is None:
        s = CoupledSystem.from_machine(Machine.from_resolved(json.loads(machine_json)))
        _SYSTEMS[machine_json] = s
    return s


def cycle_task(machine_json: str, cycle_text: str, strategy, anti_stall_json: str | None, label: str) -> dict:
    """One run on a worker: the machine from its resolved content, the cycle from its validated content."""
    from mobilecosim.cycles.cycle import Cycle

    system = _system_for(machine_json)
    cyc = Cycle.from_dict(json.loads(cycle_text), origin=label.split(" | ")[0])
    asl = AntiStall.parse(json.loads(anti_stall_json)) if anti_stall_json else None
    r = run_cycle(cyc, strategy, system=system, anti_stall=asl, label=label.split(" | ")[1])
    return {"summary": r.summary, "segments": r.segments, "traces": r.traces, "account": r.account}


def pareto_mask(*criteria: np.ndarray) -> np.ndarray:
    """True for the runs no other run dominates over ``criteria`` (arrays of one value per run, lower is better):
    run j dominates run i when it is no worse in every criterion and better in one. The cycle study passes fuel
    per cycle, cycle time and the volume not delivered, so that a time-given cycle (same time under every
    strategy) does not make the slowest engine speed look best while it misses part of the work."""
    c = np.vstack([np.asarray(a, dtype=float) for a in criteria])
    n = c.shape[1]
    out = np.ones(n, dtype=bool)
    for i in range(n):
        for j in range(n):
            if j != i and np.all(c[:, j] <= c[:, i]) and np.any(c[:, j] < c[:, i]):
                out[i] = False
                break
    return out


def _strategies(strategies, sweep) -> tuple[list[Strategy], str | None]:
    if sweep:
        key, strats = parse_sweep(sweep)
        extra = [parse_strategy(s) for s in (strategies or ())]
        return extra + strats, key
    strats = [parse_strategy(s) for s in (strategies or DEFAULT_STRATEGIES)]
    specs = [s.spec for s in strats]
    dup = {s for s in specs if specs.count(s) > 1}
    if dup:
        raise InputError(f"strategy {sorted(dup)[0]} given twice")
    return strats, None


def run_cycle_study(
    cycle,
    strategies: Sequence = (),
    out_dir=None,
    *,
    machine=None,
    sweep: str | None = None,
    anti_stall=None,
    workers: int | None = None,
    scheduler: str | None = None,
    in_process: bool = False,
    figures: bool = True,
    progress: Callable[[int, int], None] | None = None,
    bound=None,
) -> tuple[xr.Dataset, dict]:
    """Every strategy on ``cycle`` (a name, file or Cycle) on ``machine``; ``strategies``: ``NAME[:PARAMS]``
    texts, Strategy objects or callables (default: the shipped five); ``sweep``: one strategy parameter over
    values (``auto_idle:delay_s=2,4,8``; ``strategies`` are then added to the sweep's runs); ``anti_stall``:
    the switches of every run. Runs on Dask worker processes unless ``in_process`` (a script needs the
    ``__main__`` guard). ``bound``: True or a dict of :func:`~mobilecosim.cycles.bound.optimal_speed_bound`'s
    options: the fuel-optimal trajectory (dynamic programming on the quasi-static plant), re-simulated as the
    run ``schedule:bound``, every run's gap to it and the fuel-against-cycle-time front (docs/cycles.md, "The
    bound"). Returns (Dataset: table at the root, traces in ``ds.attrs['traces']`` order, and the summary dict);
    with ``out_dir`` writes cycle.nc, the figures, summary.json and report.md (and bound_schedule.csv)."""
    from mobilecosim.machine import Machine

    t0 = time.perf_counter()
    cyc = load_cycle(cycle)
    m = machine if isinstance(machine, Machine) else Machine.load(machine) if machine else Machine.load()
    asl = AntiStall.parse(anti_stall)
    strats, sweep_key = _strategies(strategies, sweep)
    labels = [s.spec for s in strats]
    if len(set(labels)) != len(labels):
        labels = [f"{i}:{s}" for i, s in enumerate(labels)]
    m_json = json.dumps(m.resolved(), sort_keys=True)
    c_text = cycle_json(cyc)
    a_json = asl.model_dump_json() if asl else None
    # check the cycle against the machine before any worker starts (one clear line)
    system = _system_for(m_json)
    cyc.check_machine(system)
    bnd = None
    if bound is not None and bound is not False:  # True or a dict of options ({}: the defaults)
        bnd = _bound(cyc, system, {} if bound is True else dict(bound))
        strats.append(bnd["strategy"])
        labels.append(BOUND_LABEL)
        if len(set(labels)) != len(labels):
            raise InputError(f"strategy {BOUND_LABEL} given and --bound: the bound's run has that name")
    for s in strats:  # each strategy's parameters against the machine, here rather than on a worker
        copy.deepcopy(s).prepare(system)
    jobs = [
        (f"cycle-{cyc.content_hash()}-{i}", (m_json, c_text, s, a_json, f"{cyc.origin} | {lab}"))
        for i, (s, lab) in enumerate(zip(strats, labels))
    ]
    results: dict[str, dict] = {}

    def on_result(r):
        results[r["summary"]["strategy"]] = r
        if progress:
            progress(len(results), len(jobs))

    if in_process:
        for _k, args in jobs:
            on_result(cycle_task(*args))
    else:
        from mobilecosim.studies.parallel import run_on_cluster

        run_on_cluster(cycle_task, jobs, on_result, workers=workers, scheduler=scheduler)
    runs = [results[lab] for lab in labels]
    ds, summary = assemble(cyc, m, runs, labels, sweep_key=sweep_key, anti_stall=asl)
    if bnd is not None:
        add_bound(ds, summary, bnd)
    summary["timing"] = {
        "wall_s": time.perf_counter() - t0,
        "runs": len(runs),
        "workers": 0 if in_process else worker_count(workers),
    }
    if out_dir is not None:
        write_outputs(Path(out_dir), ds, runs, summary, figures=figures, bound=bnd["bound"] if bnd else None)
    return ds, summary


def _bound(cyc, system, opts: dict) -> dict:
    """The bound of ``cyc`` (options of :func:`~mobilecosim.cycles.bound.optimal_speed_bound`), its front and its
    schedule strategy."""
    from mobilecosim.cycles.bound import bound_front, optimal_speed_bound
    from mobilecosim.cycles.strategies import Schedule

    t0 = time.perf_counter()
    b = optimal_speed_bound(cyc, system=system, **opts)
    wall = time.perf_counter() - t0
    rate = b.reference_fuel_g / b.reference_time_s
    front = bound_front(b.problem, [rate * f for f in BOUND_FRONT_PRICES])
    summ = {**b.summary(), "wall_s": wall}
    front.append(
        {"time_price_g_s": None, "fuel_g_per_cycle": summ["fuel_g_per_cycle"], "cycle_time_s": summ["cycle_time_s"]}
    )
    summ["front"] = front
    strat = Schedule.from_points(b.time_s_points, b.speed_rpm, BOUND_LABEL.partition(":")[2])
    # the other reserve: none when the bound keeps one, else map_based's (a run that uses more of the torque
    # than the bound's reserve leaves can come below the bound, never below the no-reserve one)
    from mobilecosim.cycles.strategies import MapBased, _params_of

    other = 0.0 if b.settings["torque_reserve_pct"] > 0 else float(_params_of(MapBased)["torque_reserve_pct"])
    alt = optimal_speed_bound(cyc, system=system, **{**opts, "torque_reserve_pct": other})
    summ["other_reserve_pct"] = other
    summ["other_reserve_fuel_g_per_cycle"] = alt.summary()["fuel_g_per_cycle"]
    summ["other_reserve_fuel_vs_reference_pct"] = 100.0 * (alt.fuel_g / alt.reference_fuel_g - 1.0)
    return {"bound": b, "summary": summ, "strategy": strat}


def add_bound(ds: xr.Dataset, summary: dict, bnd: dict) -> None:
    """Every run's gap to the bound (in the table, the Dataset and the summary). The bound and its front are
    carried to the coupled model: fuel times the reference run's fuel over the reference's on the quasi-static
    plant, time likewise. ``fuel_vs_bound_pct``: fuel per cycle against the front at the run's own cycle time
    (:func:`~mobilecosim.cycles.bound.front_fuel`: a run that takes longer is held to the optimum that may take as
    long); per hour and cycle time against the bound at the reference's cycle time; ``saving_reached_pct``: the
    run's saving against the reference over the saving the front allows at its cycle time."""
    from mobilecosim.cycles.bound import front_fuel

    b = bnd["summary"]
    rows = summary["table"]
    ref = next(r for r in rows if r["strategy"] == summary["reference_strategy"])
    kf = ref["fuel_g_per_cycle"] / b["reference_fuel_g_per_cycle"]
    kt = ref["cycle_time_s"] / b["reference_cycle_time_s"]
    fuel_b = b["fuel_g_per_cycle"] * kf
    time_b = b["cycle_time_s"] * kt
    rate_b = fuel_b / time_b * 3600.0
    for r in rows:
        at_own = front_fuel(b["front"], r["cycle_time_s"] / kt) * kf
        r["fuel_vs_bound_pct"] = 100.0 * (r["fuel_g_per_cycle"] / at_own - 1.0)
        r["fuel_g_per_h_vs_bound_pct"] = 100.0 * (r["fuel_g_per_h"] / rate_b - 1.0)
        r["cycle_time_vs_bound_pct"] = 100.0 * (r["cycle_time_s"] / time_b - 1.0)
        possible = ref["fuel_g_per_cycle"] - at_own
        r["saving_reached_pct"] = (
            100.0 * (ref["fuel_g_per_cycle"] - r["fuel_g_per_cycle"]) / possible if possible > 0 else None
        )
        r["bound_at_own_time_g_per_cycle"] = at_own
    for k, u in BOUND_FIELDS:
        ds[k] = ("run", np.array([np.nan if r[k] is None else float(r[k]) for r in rows]), {"units": u})
    resim = next((r for r in rows if r["strategy"] == BOUND_LABEL), None)
    b["cosim_equivalent_fuel_g_per_cycle"] = fuel_b
    b["cosim_equivalent_cycle_time_s"] = time_b
    if resim is not None:
        b["resimulated_fuel_g_per_cycle"] = resim["fuel_g_per_cycle"]
        b["resimulated_cycle_time_s"] = resim["cycle_time_s"]
        b["resimulated_vs_bound_pct"] = 100.0 * (resim["fuel_g_per_cycle"] / b["fuel_g_per_cycle"] - 1.0)
    summary["bound"] = b
    ds.attrs["bound"] = json.dumps({k: v for k, v in b.items() if k != "front"})
    ds.attrs["bound_front"] = json.dumps(b["front"])


def assemble(cyc, machine, runs: list[dict], labels: list[str], *, sweep_key=None, anti_stall=None):
    """The table Dataset (dim ``run``) and the summary dict of a set of runs."""
    sums = [r["summary"] for r in runs]
    ref_i = next((i for i, s in enumerate(sums) if s["strategy"] == REFERENCE_STRATEGY), 0)
    ref = sums[ref_i]
    fuel = np.array([s["fuel_g_per_cycle"] for s in sums])
    tcyc = np.array([s["cycle_time_s"] for s in sums])
    missed = np.array([s["volume_missed_l"] for s in sums])
    ok = np.array([s["completed"] for s in sums])
    par = np.zeros(len(sums), dtype=bool)
    if ok.any():
        par[ok] = pareto_mask(fuel[ok], tcyc[ok], missed[ok])
    rows = []
    for i, (s, r) in enumerate(zip(sums, runs)):
        row = {"strategy": s["strategy"]}
        for k, _u in TABLE_FIELDS:
            row[k] = s.get(k)
        row["fuel_vs_reference_pct"] = 100.0 * (s["fuel_g_per_cycle"] / ref["fuel_g_per_cycle"] - 1.0)
        row["cycle_time_vs_reference_pct"] = 100.0 * (s["cycle_time_s"] / ref["cycle_time_s"] - 1.0)
        row["fuel_g_per_h_vs_reference_pct"] = 100.0 * (s["fuel_g_per_h"] / ref["fuel_g_per_h"] - 1.0)
        row["account_closure_error_pct"] = float(r["account"]["closure_error_pct"])
        row["pareto"] = bool(par[i])
        row["completed"] = bool(s["completed"])
        if sweep_key:
            row[sweep_key] = _param_of(s["strategy"], sweep_key)
        rows.append(row)
    ds = xr.Dataset(coords={"run": ("run", np.arange(len(rows)))})
    ds["strategy"] = ("run", np.array([r["strategy"] for r in rows], dtype=object))
    for k, u in TABLE_FIELDS:
        vals = [r[k] for r in rows]
        arr = np.array([np.nan if v is None else float(v) for v in vals])
        ds[k] = ("run", arr, {"units": u})
    acc_keys = account_terms(runs)
    ds["energy_J"] = (
        ("run", "term"),
        np.array([[float(r["account"].get(k, 0.0)) for k in acc_keys] for r in runs]),
        {"units": "J", "long_name": "energy account from fuel to load work"},
    )
    ds = ds.assign_coords(term=("term", np.array(acc_keys, dtype=object)))
    ds.attrs.update(
        {
            "cycle": cyc.name,
            "cycle_content": cycle_json(cyc),
            "machine": machine.name,
            "machine_hash": machine.content_hash(),
            "reference_strategy": ref["strategy"],
            "anti_stall": anti_stall.label() if anti_stall else "off",
            "cycle_sources": " | ".join(cyc.sources),
        }
    )
    summary = {
        "cycle": cyc.name,
        "machine": machine.name,
        "reference_strategy": ref["strategy"],
        "anti_stall": anti_stall.label() if anti_stall else "off",
        "sweep": sweep_key,
        "table": rows,
        "runs": sums,
        "segments": {s["strategy"]: r["segments"] for s, r in zip(sums, runs)},
    }
    return ds, summary


def account_terms(runs: list[dict]) -> list[str]:
    """The energy account's terms in the order of the chain: fuel, engine, shaft, pump, oil, margin, sections."""
    from mobilecosim.cycles.run import ACCOUNT_TERMS

    keys = {k for r in runs for k in r["account"] if not k.endswith("_pct") and k != "sinks"}
    order = ["fuel", *(k for _l, k in ACCOUNT_TERMS)]
    order += sorted(k for k in keys if k.startswith("compensator_")) + sorted(k for k in keys if k.startswith("load_"))
    return [k for k in order if k in keys] + sorted(keys - set(order))


def _param_of(spec: str, key: str) -> float | None:
    _, _, rest = spec.partition(":")
    for tok in rest.split(","):
        k, _, v = tok.partition("=")
        if k == key:
            return float(v)
    return None


def write_outputs(
    out_dir: Path, ds: xr.Dataset, runs: list[dict], summary: dict, *, figures: bool = True, bound=None
) -> None:
    """Stage every output in a temporary folder beside ``out_dir``, then move them in (see the module doc);
    ``bound``: the :class:`~mobilecosim.cycles.bound.Bound` whose trajectory is written as bound_schedule.csv."""
    from mobilecosim.cycles.report import write_report
    from mobilecosim.textio import to_json_text

    out_dir.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(dir=out_dir, prefix=".cycle_study."))
    try:
        nc = stage / NETCDF
        ds.to_netcdf(nc, engine="h5netcdf", mode="w")
        for i, r in enumerate(runs):
            tr = r["traces"].copy()
            tr.attrs = {k: v for k, v in tr.attrs.items() if isinstance(v, (str, int, float))}
            tr.to_netcdf(nc, engine="h5netcdf", mode="a", group=f"traces/run_{i}")
        names = [NETCDF]
        if figures:
            from mobilecosim.cycles.run import ACCOUNT_TERMS
            from mobilecosim.cycles.strategies import short_label
            from mobilecosim.plots.cycle import energy_figure, traces_figure, tradeoff_figure

            traces_figure(runs, stage / FIGURES[0], summary, label=short_label)
            tradeoff_figure(summary, stage / FIGURES[1], label=short_label)
            energy_figure(
                ds, stage / FIGURES[2], summary, chain_terms=[k for _l, k in ACCOUNT_TERMS], label=short_label
            )
            names += list(FIGURES)
        summary["outputs"] = {
            "netcdf": str(out_dir / NETCDF),
            "report": str(out_dir / REPORT),
            "figures": [str(out_dir / f) for f in FIGURES] if figures else [],
        }
        if bound is not None:
            bound.write_schedule(stage / BOUND_SCHEDULE)
            names.append(BOUND_SCHEDULE)
            summary["outputs"]["bound_schedule"] = str(out_dir / BOUND_SCHEDULE)
        write_report(stage / REPORT, ds, summary)
        (stage / SUMMARY).write_text(to_json_text({k: v for k, v in summary.items() if k != "segments"}))
        names += [REPORT, SUMMARY]
        for n in names:
            os.replace(stage / n, out_dir / n)
        if not figures:
            for f in FIGURES:  # figures of an earlier run would not belong to these results
                (out_dir / f).unlink(missing_ok=True)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def read_traces(path, run: int) -> xr.Dataset:
    """The traces of run ``run`` from a cycle study's NetCDF file."""
    return xr.load_dataset(path, engine="h5netcdf", group=f"traces/run_{run}")
