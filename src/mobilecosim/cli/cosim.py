"""`mobilecosim simulate` and `mobilecosim governor ...` commands."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from mobilecosim.cli._common import cli_errors, emit_json, print_table

gov_app = typer.Typer(no_args_is_help=True)


def simulate_cmd(scenario: Path = typer.Argument(..., help="scenario YAML (see docs/scenarios.md)"),
                 out: Path = typer.Option(..., "--out", help="output folder (NetCDF, figures, summary)"),
                 as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
                 csv: bool = typer.Option(False, "--csv", help="also write the time series as CSV")) -> None:
    """Run a coupled engine-pump scenario; writes run.nc, run.png, summary.json in OUT."""
    cli_errors(_simulate)(scenario, out, as_json, csv)


def _simulate(scenario: Path, out: Path, as_json: bool, csv: bool) -> None:
    from rich.progress import Progress

    from mobilecosim.cli._common import to_json_text
    from mobilecosim.cosim.recorder import write_csv, write_netcdf
    from mobilecosim.cosim.scenario import Scenario
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.params.schema import atomic_write_text
    from mobilecosim.plots.cosim import run_figure
    from mobilecosim.studies.summary import run_summary

    sc = Scenario.from_yaml(scenario)
    system = CoupledSystem.default()
    t0 = time.perf_counter()
    with Progress(transient=True, disable=as_json) as prog:
        task = prog.add_task(f"simulating {sc.name}", total=sc.duration_s)
        ds = system.simulate(sc, progress=lambda k, n: prog.update(task, completed=k * system.h))
    wall = time.perf_counter() - t0
    summ = run_summary(ds, wall)
    out.mkdir(parents=True, exist_ok=True)
    write_netcdf(ds, out / "run.nc")
    if csv:
        write_csv(ds, out / "run.csv")
    run_figure(ds, out / "run.png", title=f"{sc.name}: {sc.description}")
    atomic_write_text(out / "summary.json", to_json_text(summ))
    if as_json:
        emit_json(summ)
    else:
        print_table([{"figure": k, "value": v} for k, v in summ.items()], title=f"scenario {sc.name}")
        typer.echo(f"written: {out / 'run.nc'}, {out / 'run.png'}, {out / 'summary.json'}")


@gov_app.command("tune")
@cli_errors
def governor_tune(out: Path = typer.Option(None, "--out", help="write the tuned set here (default: the shipped "
                                                                "'default' governor set)"),
                  as_json: bool = typer.Option(False, "--json")) -> None:
    """Ziegler-Nichols tuning on the coupled model; writes the gains with the parameter set."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.params.schema import resolve_set_path
    from mobilecosim.studies.governor_tests import tune_governor, tuned_params

    system = CoupledSystem.default()
    tr = tune_governor(system)
    newp = tuned_params(system.governor.params, tr)
    path = out or resolve_set_path("governor", "default")
    newp.to_yaml(path, description="PI speed governor, gains from `mobilecosim governor tune` (Ziegler-Nichols)")
    res = {**tr.__dict__, "written": str(path)}
    emit_json(res) if as_json else print_table([{"figure": k, "value": v} for k, v in res.items()], "governor tune")


@gov_app.command("check")
@cli_errors
def governor_check(as_json: bool = typer.Option(False, "--json"),
                   plot: Path = typer.Option(None, "--plot", help="folder for the step-response figure")) -> None:
    """Load rejection 100 % -> 0 % and acceptance 0 % -> 100 % at 2200 r/min against the paper's specs."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.plots.cosim import governor_figure
    from mobilecosim.studies.governor_tests import check_governor

    res = check_governor(CoupledSystem.default(), keep_traces=plot is not None)
    traces = res.pop("_traces", None)
    if plot is not None and traces:
        governor_figure(traces, Path(plot) / "governor_check.png", res["specs"])
    if as_json:
        emit_json(res)
    else:
        rows = [{"test": k, **{kk: v for kk, v in res[k].items() if kk != "kind"}} for k in ("rejection", "acceptance")]
        print_table(rows, title="governor check (specs: overshoot <= 12 %, steady-state error < 6.8 %, recovery <= 6 s)")
    if not res["pass"]:
        raise typer.Exit(1)
