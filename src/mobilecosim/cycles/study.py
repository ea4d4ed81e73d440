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
) -> tuple[xr.Dataset, dict]:
    """Every strategy on ``cycle`` (a name, file or Cycle) on ``machine``; ``strategies``: ``NAME[:PARAMS]``
    texts, Strategy objects or callables (default: the shipped five); ``sweep``: one strategy parameter over
    values (``auto_idle:delay_s=2,4,8``; ``strategies`` are then added to the sweep's runs); ``anti_stall``:
    the switches of every run. Runs on Dask worker processes unless ``in_process`` (a script needs the
    ``__main__`` guard). Returns (Dataset: table at the root, traces in ``ds.attrs['traces']`` order, and the
    summary dict); with ``out_dir`` writes cycle.nc, the figures, summary.json and report.md."""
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
    summary["timing"] = {
        "wall_s": time.perf_counter() - t0,
        "runs": len(runs),
        "workers": 0 if in_process else worker_count(workers),
    }
    if out_dir is not None:
        write_outputs(Path(out_dir), ds, runs, summary, figures=figures)
    return ds, summary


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


def write_outputs(out_dir: Path, ds: xr.Dataset, runs: list[dict], summary: dict, *, figures: bool = True) -> None:
    """Stage every output in a temporary folder beside ``out_dir``, then move them in (see the module doc)."""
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
