"""`mobilecosim study steady-map` : the steady-state fuel study (paper sections 3-4) on the machine of
``--machine``; `mobilecosim study sensitivity` : how far each uncertain assumption moves its headline;
`mobilecosim study cycle` : engine-speed strategies on a working cycle (fuel against productivity)."""

from __future__ import annotations

from pathlib import Path

import typer

from mobilecosim.cli._common import (
    EXIT_CHECK_FAILED,
    cli_errors,
    emit_json,
    load_machine,
    machine_option,
    output_path,
    print_table,
)

study_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)


@study_app.command("steady-map")
@cli_errors
def steady_map(
    config: Path = typer.Option(
        None,
        "--config",
        help="study config YAML (docs/theory/steady_study.md; "
        "default: the paper's grid over the machine's "
        "speed range)",
    ),
    out: Path = typer.Option(..., "--out", help="output folder: steady_map.nc, figures, report.md"),
    fast: bool = typer.Option(False, "--fast", help="fast path: engine map + algebraic pump steady state"),
    workers: int = typer.Option(None, "--workers", min=1, help="local worker processes (default: cores)"),
    scheduler: str = typer.Option(None, "--scheduler", help="address of a Dask distributed scheduler"),
    machine: str = machine_option(),
    force: bool = typer.Option(
        False, "--force", help="discard results in OUT saved for another study, machine, criterion or model code"
    ),
    allow_failed: bool = typer.Option(
        False, "--allow-failed", help="exit 0 even when tasks failed (they are still counted and named)"
    ),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
) -> None:
    """Fuel-optimal engine speed over the pump's working range; resumes an interrupted run in OUT (a run with a
    changed config, machine, criterion or model code is refused unless --force).

    Exit code 1 when tasks failed (a run stopped with an error, e.g. an over-speed at t = 0): the results and the
    report are written, the failed tasks named in them; --allow-failed accepts them (exit 0)."""
    completed = _steady_map(config, out, fast, workers, scheduler, machine, force, as_json)
    if completed is False and not allow_failed:
        raise typer.Exit(EXIT_CHECK_FAILED)


def _steady_map(config, out, fast, workers, scheduler, machine, force, as_json) -> bool:
    """The steady-map command; False when tasks failed (reported on stderr)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.steady_map import run_steady_map

    out = output_path(out)
    cfg = StudyConfig.from_yaml(config) if config else StudyConfig()
    method = "fast" if fast else "simulated"
    m = load_machine(machine)
    cols = (
        TextColumn(f"steady map ({method})"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("(point, speed)"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
    )
    with Progress(*cols, transient=False, disable=as_json) as prog:
        task = prog.add_task("study", total=None)

        def progress(done, total):
            prog.update(task, completed=done, total=total)

        ds, summ = run_steady_map(
            cfg, out, machine=m, method=method, workers=workers, scheduler=scheduler, progress=progress, force=force
        )
    from mobilecosim.studies.steady_map import failures_line

    failed = failures_line(summ["failed_tasks"], summ["timing"]["tasks"])
    if as_json:
        emit_json(summ)
    else:
        _steady_map_tables(summ)
    if failed:
        typer.echo(f"study incomplete: {failed}", err=True)
    return not failed


def _steady_map_tables(summ: dict) -> None:
    print_table(
        [{"figure": k, "value": v} for k, v in summ["headline"].items()], title=f"headline, machine {summ['machine']}"
    )
    print_table(summ["improvement_by_load_power"], title="improvement [%] by load power")
    print_table([{"figure": k, "value": v} for k, v in summ["timing"].items()], title="run")
    if "fast_check" in summ:
        fc = summ["fast_check"]
        print_table(
            [{"figure": k, "value": v} for k, v in fc.items() if k != "points"],
            title="fast path vs simulation (sampled)",
        )
    typer.echo(f"written: {summ['netcdf']}, {summ.get('report', '')}")


def _progress(label: str, disable: bool):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    cols = (
        TextColumn(label),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
    )
    return Progress(*cols, transient=False, disable=disable)


@study_app.command("sensitivity")
@cli_errors
def sensitivity(
    out: Path = typer.Option(..., "--out", help="output folder: sensitivity.nc, tornado, table, report.md"),
    machine: str = machine_option(),
    config: Path = typer.Option(
        None,
        "--config",
        help="study config YAML (docs/theory/steady_study.md; "
        "default: the paper's grid over the machine's "
        "speed range)",
    ),
    ranges: str = typer.Option(
        "default_ranges", "--ranges", help="parameter ranges: shipped name (params/sets/sensitivity/) or YAML file"
    ),
    trajectories: int = typer.Option(10, "--trajectories", min=0, help="Morris trajectories (0: one at a time only)"),
    seed: int = typer.Option(10, "--seed", help="seed of the Morris design"),
    workers: int = typer.Option(None, "--workers", min=1, help="local worker processes (default: cores)"),
    scheduler: str = typer.Option(None, "--scheduler", help="address of a Dask distributed scheduler"),
    force: bool = typer.Option(
        False, "--force", help="discard results in OUT saved for another machine, study config or model code"
    ),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
) -> None:
    """The steady study's headline (fast path) with each uncertain parameter at the ends of its range, and a Morris
    screening of all of them; resumes an interrupted run in OUT."""
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.sensitivity import run_sensitivity

    out = output_path(out)
    cfg = StudyConfig.from_yaml(config) if config else StudyConfig()
    m = load_machine(machine)
    with _progress("sensitivity (cases)", as_json) as prog:
        task = prog.add_task("cases", total=None)
        ds, summ = run_sensitivity(
            cfg,
            out,
            machine=m,
            ranges=ranges,
            trajectories=trajectories,
            seed=seed,
            workers=workers,
            scheduler=scheduler,
            force=force,
            progress=lambda done, total: prog.update(task, completed=done, total=total),
        )
    if as_json:
        emit_json(
            {k: v for k, v in summ.items() if k != "table"}
            | {"table": [{k: v for k, v in r.items() if k != "source"} for r in summ["table"]]}
        )
        return
    print_table(
        [{"figure": k, "nominal": v} for k, v in summ["nominal"].items()],
        title=f"headline (fast path), machine {summ['machine']}",
    )
    f0 = summ["figure"]
    print_table(
        [
            {
                "parameter": r["label"],
                "low": r["low"],
                "high": r["high"],
                f"{f0} at low": r[f"{f0}_low"],
                f"{f0} at high": r[f"{f0}_high"],
                "largest change [pp]": r["largest_change_pp"],
            }
            for r in summ["table"]
        ],
        title="one at a time",
    )
    print_table([{"figure": k, "value": v} for k, v in summ["timing"].items()], title="run")
    typer.echo(f"written: {summ['netcdf']}, {summ['report']}")


@study_app.command("cycle")
@cli_errors
def cycle(
    cycle_: str = typer.Option(None, "--cycle", help="cycle: shipped name (--list) or cycle YAML file"),
    strategy: list[str] = typer.Option(
        None,
        "--strategy",
        help="NAME[:PARAMS], repeatable (default: the five shipped ones), "
        "e.g. constant:2200, auto_idle:delay_s=4,idle_rpm=1000",
    ),
    sweep: str = typer.Option(
        None,
        "--sweep",
        help="one strategy parameter over values, e.g. auto_idle:delay_s=2,4,8 (adds the --strategy runs)",
    ),
    anti_stall: str = typer.Option(
        None, "--anti-stall", help="anti-stall of every run: torque_limit_Nm=V or power_limit_kW=V, underspeed=on|off"
    ),
    machine: str = machine_option(),
    out: Path = typer.Option(None, "--out", help="output folder: cycle.nc, figures, report.md, summary.json"),
    workers: int = typer.Option(None, "--workers", min=1, help="local worker processes (default: cores)"),
    scheduler: str = typer.Option(None, "--scheduler", help="address of a Dask distributed scheduler"),
    list_: bool = typer.Option(False, "--list", help="list the shipped cycles and strategies"),
    as_json: bool = typer.Option(False, "--json", help="print the results (or the list) as JSON"),
    bound: bool = typer.Option(
        False,
        "--bound",
        help="also the fuel-optimal speed trajectory (dynamic programming), re-simulated as schedule:bound, and "
        "every strategy's gap to it",
    ),
    bound_options: str = typer.Option(
        None,
        "--bound-options",
        help="KEY=VALUE,... of the bound: speed_step_rpm, stage_s, torque_reserve_pct, min_rpm, max_rpm, "
        "up_rpm_s, down_rpm_s, max_time_s, time_price_g_s, start_rpm",
    ),
) -> None:
    """Engine-speed strategies on a working cycle: fuel per cycle and per hour, cycle time, the trade-off and the
    energy account (docs/cycles.md); the strategies run in parallel on Dask."""
    from mobilecosim.cycles.cycle import cycle_listing
    from mobilecosim.cycles.strategies import strategy_listing
    from mobilecosim.errors import InputError

    if list_:
        listing = {"cycles": cycle_listing(), "strategies": strategy_listing()}
        if as_json:
            emit_json(listing)
        else:
            from rich.markup import escape

            print_table([{k: v for k, v in c.items() if k != "sources"} for c in listing["cycles"]], title="cycles")
            print_table(
                [
                    {
                        "name": s["name"],
                        "parameters": ", ".join(f"{k}={v}" for k, v in s["parameters"].items()),
                        "description": escape(s["description"]),  # '[r/min per s]' is text, not rich markup
                    }
                    for s in listing["strategies"]
                ],
                title="strategies",
            )
        return
    if not cycle_:
        raise InputError("--cycle is required (a shipped name from --list or a cycle YAML file)")
    if out is None:
        raise InputError("--out is required (the folder for cycle.nc, the figures and report.md)")
    out = output_path(out)
    from mobilecosim.cycles.study import run_cycle_study

    if bound_options and not bound:
        raise InputError("--bound-options given without --bound")
    from mobilecosim.cycles.bound import parse_bound_options

    bound_arg = parse_bound_options(bound_options) if bound else None
    m = load_machine(machine)
    with _progress("cycle study (runs)", as_json) as prog:
        task = prog.add_task("runs", total=None)
        ds, summ = run_cycle_study(
            cycle_,
            strategy or (),
            out,
            machine=m,
            sweep=sweep,
            anti_stall=anti_stall,
            workers=workers,
            scheduler=scheduler,
            progress=lambda done, total: prog.update(task, completed=done, total=total),
            bound=bound_arg,
        )
    if as_json:
        emit_json(
            {
                "cycle": summ["cycle"],
                "machine": summ["machine"],
                "reference_strategy": summ["reference_strategy"],
                "anti_stall": summ["anti_stall"],
                "sweep": summ["sweep"],
                "runs": summ["table"],
                "outputs": summ["outputs"],
                "timing": summ["timing"],
                **({"bound": summ["bound"]} if "bound" in summ else {}),
            }
        )
        return
    cols = (
        ("strategy", "strategy"),
        ("fuel_g_per_cycle", "g/cycle"),
        ("cycle_time_s", "cycle s"),
        ("fuel_g_per_h", "g/h"),
        ("fuel_vs_reference_pct", "fuel %"),
        ("cycle_time_vs_reference_pct", "time %"),
        ("min_speed_rpm", "min r/min"),
        ("stall_events", "stalls"),
        ("volume_missed_l", "missed l"),
        ("energy_balance_error_pct", "balance %"),
        ("pareto", "Pareto"),
        ("completed", "done"),
    )
    if "bound" in summ:
        cols = (*cols, ("fuel_vs_bound_pct", "vs bound %"), ("saving_reached_pct", "saving reached %"))
    from mobilecosim.cycles.strategies import short_label

    print_table(
        [{label: (short_label(r[k]) if k == "strategy" else r.get(k)) for k, label in cols} for r in summ["table"]],
        title=f"cycle {summ['cycle']}, machine {summ['machine']}, against {summ['reference_strategy']} "
        f"(fuel %, time %)",
    )
    if "bound" in summ:
        b = summ["bound"]
        typer.echo(
            f"bound: {b['fuel_g_per_cycle']:.2f} g/cycle in {b['cycle_time_s']:.2f} s on the quasi-static plant "
            f"({b['fuel_vs_reference_pct']:+.1f} % against constant {b['max_rpm']:g} r/min there); re-simulated "
            f"{b.get('resimulated_fuel_g_per_cycle', float('nan')):.2f} g/cycle"
        )
    typer.echo(f"written: {summ['outputs']['netcdf']}, {summ['outputs']['report']}")
