"""`mobilecosim machine list | show | check`: the shipped machines, a resolved machine, a user's machine file."""

from __future__ import annotations

import typer

from mobilecosim.cli._common import cli_errors, emit_json, load_machine, print_table
from mobilecosim.errors import ParameterError

machine_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)


@machine_app.command("list")
@cli_errors
def list_cmd(as_json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
    """The machines shipped with the package (name and description)."""
    from mobilecosim.machine import available_machines

    rows = []
    for n in available_machines():
        m = load_machine(n)
        rows.append(
            {
                "name": n,
                "description": m.description.strip(),
                "engine": m.params("engine").name,
                "pump": m.params("pump").name,
            }
        )
    emit_json(rows) if as_json else print_table(rows, title="shipped machines")


@machine_app.command("show")
@cli_errors
def show(
    machine: str = typer.Argument(..., help="shipped machine name or machine YAML file"),
    as_json: bool = typer.Option(False, "--json", help="print the resolved machine as JSON"),
) -> None:
    """The resolved machine: every parameter with its value, source and the set it came from."""
    m = load_machine(machine)
    r = m.resolved()
    if as_json:
        emit_json(r)
        return
    typer.echo(
        f"machine {m.name} (hash {m.content_hash()}, {'calibrated' if m.calibrated else 'NOT calibrated'}): "
        f"{m.description.strip()}"
    )
    for comp, rec in r["components"].items():
        rows = [
            {
                "key": k,
                "value": str(e["value"]) if isinstance(e["value"], list) else e["value"],
                "set": e["set"],
                "source": e["source"][:90],
            }
            for k, e in rec["parameters"].items()
        ]
        print_table(rows, title=f"{comp}: {rec['name']} ({rec['origin']})")


@machine_app.command("check")
@cli_errors
def check(machine: str = typer.Argument(..., help="machine YAML file (or shipped name)")) -> None:
    """Validate a machine file: every component resolves and every value is in its range (one line per error)."""
    m = load_machine(machine)
    errors, warns = m.consistency()
    if errors:
        raise ParameterError(errors[0])
    for w in warns:
        typer.echo(f"warning: {w}", err=True)
    state = (
        "calibrated engine"
        if m.calibrated
        else (
            "engine from the data sheet only: run `mobilecosim engine "
            "calibrate --machine FILE --out SET.yaml` before simulating"
        )
    )
    typer.echo(f"machine {m.name}: valid ({state}); content hash {m.content_hash()}")
