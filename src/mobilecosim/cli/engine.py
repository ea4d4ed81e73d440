"""`mobilecosim engine ...` commands (filled by the engine model)."""

import typer

app = typer.Typer(no_args_is_help=True)
