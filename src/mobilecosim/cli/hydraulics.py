"""`mobilecosim pump ...` and `mobilecosim hydraulics ...` commands (filled by the hydraulics model)."""

import typer

pump_app = typer.Typer(no_args_is_help=True)
hyd_app = typer.Typer(no_args_is_help=True)
