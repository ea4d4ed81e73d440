"""Command-line interface. Each command only parses its arguments and calls the public API."""

from __future__ import annotations

import typer

from mobilecosim.cli._common import startup_heap

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    help="mobilecosim: Diesel engine + load-sensing pump co-simulation toolkit.",
)


def _register() -> None:
    from mobilecosim.cli import engine as _engine
    from mobilecosim.cli import hydraulics as _hyd

    app.add_typer(_engine.app, name="engine", help="Crank-angle Diesel engine model: full-load curve, single points.")
    app.add_typer(_hyd.pump_app, name="pump", help="Load-sensing axial piston pump: steady operating points, maps.")
    app.add_typer(_hyd.hyd_app, name="hydraulics", help="Hydraulic circuit transient tests and solvers.")
    from mobilecosim.cli import cosim as _cosim

    app.command("simulate")(_cosim.simulate_cmd)
    app.add_typer(
        _cosim.gov_app, name="governor", help="Engine speed governor: Ziegler-Nichols tuning, load-step check."
    )
    from mobilecosim.cli import study as _study

    app.add_typer(_study.study_app, name="study", help="Studies: the steady-state fuel map (optimal engine speed).")
    from mobilecosim.cli import machine as _machine

    app.add_typer(_machine.machine_app, name="machine", help="Machines: list the shipped ones, show or check one.")
    from mobilecosim.cli import fmi as _fmi

    app.add_typer(_fmi.fmu_app, name="fmu", help="FMI 2.0 co-simulation: export components as FMUs.")
    from mobilecosim.cli import realtime as _realtime

    app.command("realtime")(_realtime.realtime_cmd)


@app.command("compile")
def compile_cmd(
    machine: str = typer.Option(None, "--machine", help="machine name or file (default: the paper's)"),
) -> None:
    """Compile every kernel ahead of the first command (numba's per-user cache; the README's set-up runs it)."""
    from mobilecosim.cli._common import cli_errors
    from mobilecosim.warmup import compile_all

    cli_errors(lambda: compile_all(machine, report=lambda s: typer.echo(s, err=True)))()


@app.command()
def version() -> None:
    """Print the package version."""
    from mobilecosim import __version__

    typer.echo(__version__)


# the start-up imports of every command, with the garbage collector held off (see startup_heap)
with startup_heap():
    _register()


def main() -> None:  # console entry point
    """Run the command line; when the command has ended (its outputs written and closed), every object still alive is
    frozen so that the interpreter's last garbage collection at exit does not scan them all (0.5 s of a short
    ``simulate`` before, measured by benchmarks/startup.py ``shutdown_s``)."""
    import gc

    try:
        app()
    finally:
        gc.freeze()
