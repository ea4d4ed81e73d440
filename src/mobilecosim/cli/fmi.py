"""`mobilecosim fmu ...` commands: export components as FMI 2.0 co-simulation FMUs (docs/fmi.md)."""

from __future__ import annotations

from pathlib import Path

import typer

from mobilecosim.cli._common import cli_errors, emit_json, load_system, machine_option, output_path, print_table

fmu_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)


@fmu_app.command("export")
@cli_errors
def export_cmd(
    kind: str = typer.Argument(..., help="engine, circuit, governor, shaft or machine"),
    out: Path = typer.Option(..., "--out", help="FMU file to write (.fmu)"),
    start_speed_rpm: float = typer.Option(
        2000.0, "--start-speed-rpm", help="start point speed (an FMU parameter; not governor)"
    ),
    start_torque_nm: float = typer.Option(
        100.0, "--start-torque-Nm", help="engine only: start point brake torque (an FMU parameter)"
    ),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
) -> None:
    """Export KIND of a machine (default: the paper's) as an FMI 2.0 co-simulation FMU (pythonfmu) and validate it
    (FMPy)."""
    from mobilecosim.fmi.export import describe_fmu, export_fmu

    out = output_path(out, kind="file")
    kw = {}
    if kind in ("engine", "circuit", "shaft", "machine"):
        kw["start_speed_rpm"] = start_speed_rpm
    if kind == "engine":
        kw["start_torque_Nm"] = start_torque_nm
    system = load_system(machine)
    path = export_fmu(kind, out, system=system, **kw)
    info = describe_fmu(path)
    if as_json:
        emit_json(info)
    else:
        print_table(
            [{"figure": k, "value": v if not isinstance(v, list) else "; ".join(v) or "none"} for k, v in info.items()],
            title=f"FMU {kind} of machine '{system.machine.name}'",
        )
    if info["validation_problems"]:
        raise typer.Exit(1)
