"""Shared CLI helpers: error handling (one line on stderr, exit code 2), the ``--machine`` option, output paths
that never point into the installed package, and NaN-free JSON output.

Exit codes: 0 done; 1 a check did not pass (e.g. ``governor check``); 2 a user error (bad input, file, option;
one line on stderr); 3 a run that did not complete because of a physical event (stall or over-speed in
``simulate``: the record up to the event and the summary are written).
"""

from __future__ import annotations

import functools
import json
import math
import sys
from typing import Any, Callable

import typer

from mobilecosim.errors import InputError, MobilecosimError

EXIT_CHECK_FAILED = 1
EXIT_USER_ERROR = 2
EXIT_PHYSICAL_EVENT = 3

MACHINE_HELP = "machine: shipped name (`mobilecosim machine list`) or machine YAML file"


def machine_option():
    """The ``--machine NAME_OR_FILE`` option (default: the paper's machine)."""
    from mobilecosim.machine.machine import DEFAULT_MACHINE

    return typer.Option(DEFAULT_MACHINE, "--machine", help=MACHINE_HELP)


def load_machine(name_or_path: str):
    """The machine of a command (ParameterError -> one line, exit 2)."""
    from mobilecosim.machine import Machine

    return Machine.load(name_or_path)


def output_path(path, what: str = "--out"):
    """``path`` as given, refused when it lies inside the installed package (results and fitted sets are written
    where the user says, never into the package)."""
    from pathlib import Path

    from mobilecosim.errors import InputError

    pkg = Path(__file__).resolve().parents[1]
    p = Path(path).resolve()
    if p == pkg or pkg in p.parents:
        raise InputError(f"{what}={path} lies inside the installed package ({pkg}); write it somewhere else")
    return Path(path)


def _plain(obj: Any) -> Any:
    import numpy as np      # here, not at the top: --help and the commands without arrays start without numpy

    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def to_json_text(obj: Any) -> str:
    """JSON text of results; refuses NaN/inf (a result with NaN is a bug, never output)."""
    plain = _plain(obj)
    try:
        return json.dumps(plain, indent=2, allow_nan=False)
    except ValueError as exc:
        raise MobilecosimError(f"internal error: non-finite value in results ({exc})") from None


def emit_json(obj: Any) -> None:
    """Print results as JSON on stdout."""
    typer.echo(to_json_text(obj))


def fail(message: str) -> None:
    """Print one error line and exit with the user-error code."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(EXIT_USER_ERROR)


def _option_flags(fn: Callable) -> dict[str, str]:
    """Python parameter name -> the command-line flag the user types (``speed`` -> ``--speed``)."""
    import inspect

    from typer.models import OptionInfo

    flags = {}
    for name, par in inspect.signature(fn).parameters.items():
        d = par.default
        if isinstance(d, OptionInfo):
            decls = [s for s in (d.param_decls or ()) if s.startswith("--")]
            flags[name] = decls[0] if decls else "--" + name.replace("_", "-")
    return flags


def in_user_words(exc: MobilecosimError, fn: Callable, kwargs: dict[str, Any]) -> MobilecosimError:
    """An InputError about an API input (``speed_rpm=3000 r/min ...``) that is the value the user gave to an option
    of the command ``fn`` (``--speed 3000``, same unit) relabelled with that option (``--speed=3000 r/min ...``).

    The API names its inputs with the unit as suffix (``speed_rpm``, ``p_ls_bar``, ``ca_step_deg``) and the options
    are the same names without it; an error is relabelled only when the name matches and the value is the one the
    user gave, so a message about another, internal quantity keeps its own name."""
    if not isinstance(exc, InputError) or exc.key is None or exc.value is None:
        return exc
    best = None
    for name, flag in _option_flags(fn).items():
        given = kwargs.get(name)
        if isinstance(given, bool) or not isinstance(given, (int, float)):
            continue
        if (exc.key == name or exc.key.startswith(name + "_")) and math.isclose(float(given), exc.value,
                                                                                rel_tol=1e-12, abs_tol=0.0):
            if best is None or len(name) > len(best[0]):
                best = (name, flag)
    return exc.relabeled(best[1]) if best else exc


def cli_errors(fn: Callable) -> Callable:
    """Decorator: turn MobilecosimError into one clear line on stderr and exit code 2, naming an out-of-range option
    value by the option the user typed (:func:`in_user_words`)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except MobilecosimError as exc:
            fail(str(in_user_words(exc, fn, kwargs)))

    return wrapper


def finite_or_fail(name: str, value: float) -> float:
    """Guard for values about to be printed."""
    if not math.isfinite(value):
        fail(f"internal error: {name} is not finite")
    return value


def print_table(rows: list[dict[str, Any]], title: str | None = None) -> None:
    """Print a list of dicts as a rich table (human output)."""
    from rich.console import Console
    from rich.table import Table

    if not rows:
        return
    t = Table(title=title)
    for k in rows[0]:
        t.add_column(k, justify="right")
    for r in rows:
        t.add_row(*[f"{v:.4g}" if isinstance(v, float) else str(v) for v in r.values()])
    # in a terminal rich uses its width; redirected output gets room for wide tables instead of 80 columns
    Console(file=sys.stdout, width=None if sys.stdout.isatty() else 160).print(t)
