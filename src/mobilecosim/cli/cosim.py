"""`mobilecosim simulate` and `mobilecosim governor ...` commands (on the system of ``--machine``)."""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import typer

from mobilecosim.cli._common import (
    EXIT_CHECK_FAILED,
    EXIT_PHYSICAL_EVENT,
    cli_errors,
    emit_json,
    load_system,
    machine_option,
    output_path,
    print_table,
    startup_heap,
)

gov_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)


def simulate_cmd(
    scenario: Path = typer.Argument(..., help="scenario YAML (see docs/scenarios.md)"),
    out: Path = typer.Option(..., "--out", help="output folder (NetCDF, figures, summary)"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
    csv: bool = typer.Option(False, "--csv", help="also write the time series as CSV"),
    figure: bool = typer.Option(
        True, "--figure/--no-figure", help="draw run.png (--no-figure: not drawn, and matplotlib is not imported)"
    ),
) -> None:
    """Run a coupled engine-pump scenario; writes run.nc, summary.json and run.png in OUT.

    The figure comes last, after the results are written and printed (for a short run it takes more than a third
    of the command's time; --no-figure skips it). Exit code 3 when the engine stalled or over-sped, or an FMU ended
    the run (fmi2Discard): the record up to the event and the summary (what, when, which FMU) are written all the
    same."""
    completed = cli_errors(_simulate)(scenario, out, machine, as_json, csv, figure)
    if completed is False:
        raise typer.Exit(EXIT_PHYSICAL_EVENT)


def scenario_files_check(scenario: Path) -> None:
    """The files a scenario names (itself, its FMUs) exist: checked from the YAML alone, before the model's modules
    are imported (seconds), so that a wrong path is reported at once (InputError naming the key and the path).
    The scenario's full validation comes after, in :meth:`Scenario.from_yaml`."""
    from mobilecosim.errors import InputError
    from mobilecosim.params.validation import read_yaml

    d = read_yaml(scenario, "scenario file")
    ext = d.get("external") if isinstance(d, dict) else None
    if not isinstance(ext, list):
        return
    base = Path(scenario).resolve().parent
    for i, e in enumerate(ext):
        f = e.get("fmu") if isinstance(e, dict) else None
        if isinstance(f, str):
            p = Path(f) if Path(f).is_absolute() else base / f
            if not p.is_file():
                raise InputError(f"scenario {scenario}: external[{i}].fmu={f}: FMU file {p} does not exist")


def _open_fmus(sc):
    """The FMU blocks a scenario file declares (the FMI extra is imported only for such a scenario)."""
    from mobilecosim.fmi.importer import blocks_from_scenario

    return blocks_from_scenario(sc)


def _simulate(scenario: Path, out: Path, machine: str, as_json: bool, csv: bool, figure: bool = True) -> bool:
    out = output_path(out)
    scenario_files_check(scenario)
    from mobilecosim.cosim.scenario import Scenario

    sc = Scenario.from_yaml(scenario)  # a bad scenario is reported before the heavy imports
    with startup_heap():
        from rich.progress import Progress

        from mobilecosim.cosim.recorder import write_csv, write_netcdf
        from mobilecosim.fileio import atomic_write_text
        from mobilecosim.studies.summary import run_summary
        from mobilecosim.textio import to_json_text

        system = load_system(machine)
    t0 = time.perf_counter()
    with Progress(transient=True, disable=as_json) as prog, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        task = prog.add_task(f"simulating {sc.name}", total=sc.duration_s)
        ds = system.simulate(
            sc, progress=lambda k, n: prog.update(task, completed=k * system.h), open_external=_open_fmus
        )
    for w in caught:  # e.g. an FMU's communication step shorter than its own step: one line each
        typer.echo(f"warning: {w.message}", err=True)
    wall = time.perf_counter() - t0
    summ = run_summary(ds, wall)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "run.nc", out / "summary.json"]
    write_netcdf(ds, written[0])
    if csv:
        written.append(write_csv(ds, out / "run.csv"))
    atomic_write_text(written[1], to_json_text(summ))
    if as_json:
        emit_json(summ)
    else:
        rows = [{"figure": k, "value": v} for k, v in summ.items() if k != "event"]
        print_table(rows, title=f"scenario {sc.name}, machine {summ['machine']}")
    if figure:  # last: the results above are complete (and shown) before matplotlib is imported
        from mobilecosim.plots.cosim import run_figure

        title = f"{sc.name}: {sc.description}"
        if not summ["completed"]:
            title += f"  [{summ['event']['kind']} at t = {summ['event']['time_s']:.3f} s]"
        written.append(run_figure(ds, out / "run.png", title=title))
    if not as_json:
        typer.echo("written: " + ", ".join(str(p) for p in written))
    if not summ["completed"]:
        typer.echo(f"run did not complete: {summ['event']['message']}", err=True)
    return summ["completed"]


@gov_app.command("tune")
@cli_errors
def governor_tune(
    out: Path = typer.Option(..., "--out", help="write the tuned governor set here (YAML)"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Ziegler-Nichols tuning on the coupled model of the machine; writes the gains with the parameter set."""
    from mobilecosim.studies.governor_tests import tune_governor, tuned_params, zn_speed_rpm

    path = output_path(out, kind="file")
    system = load_system(machine)
    tr = tune_governor(system)
    newp = tuned_params(system.governor.params, tr)
    newp.to_yaml(
        path,
        description=f"PI speed governor of machine '{system.machine.name}', gains from "
        f"`mobilecosim governor tune` (Ziegler-Nichols at {zn_speed_rpm(system):g} r/min)",
    )
    res = {**tr.__dict__, "zn_speed_rpm": zn_speed_rpm(system), "written": str(path)}
    emit_json(res) if as_json else print_table([{"figure": k, "value": v} for k, v in res.items()], "governor tune")


@gov_app.command("check")
@cli_errors
def governor_check(
    as_json: bool = typer.Option(False, "--json"),
    machine: str = machine_option(),
    plot: Path = typer.Option(None, "--plot", help="folder for the step-response figure"),
) -> None:
    """Load rejection 100 % -> 0 % and acceptance 0 % -> 100 % at the rated speed against the paper's specs."""
    from mobilecosim.plots.cosim import governor_figure
    from mobilecosim.studies.governor_tests import check_governor

    plot = output_path(plot, "--plot") if plot is not None else None
    res = check_governor(load_system(machine), keep_traces=plot is not None)
    traces = res.pop("_traces", None)
    if plot is not None and traces:
        governor_figure(traces, plot / "governor_check.png", res["specs"])
    if as_json:
        emit_json(res)
    else:
        rows = [{"test": k, **{kk: v for kk, v in res[k].items() if kk != "kind"}} for k in ("rejection", "acceptance")]
        print_table(
            rows, title="governor check (specs: overshoot <= 12 %, steady-state error < 6.8 %, recovery <= 6 s)"
        )
    if not res["pass"]:
        raise typer.Exit(EXIT_CHECK_FAILED)
