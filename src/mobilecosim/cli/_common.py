"""Shared CLI helpers: error handling (one line on stderr, exit code 2), the ``--machine`` option, output paths
that never point into the installed package, and NaN-free JSON output.

Exit codes: 0 done; 1 a check did not pass (e.g. ``governor check``); 2 a user error (bad input, file, option;
one line on stderr); 3 a run that did not complete because of a physical event (stall or over-speed in
``simulate``: the record up to the event and the summary are written).
"""

from __future__ import annotations

import contextlib
import functools
import gc
import math
import sys
from typing import Any, Callable

import typer

from mobilecosim.errors import InputError, MobilecosimError
from mobilecosim.textio import to_json_text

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


def load_system(name_or_path: str):
    """The coupled system of a command's machine (ParameterError -> one line, exit 2)."""
    from mobilecosim.cosim.system import CoupledSystem

    return CoupledSystem.from_machine(load_machine(name_or_path))


_startups = 0  # start-ups frozen in this process (the CLI's own, then a command's)


@contextlib.contextmanager
def startup_heap():
    """Hold the garbage collector off while a command imports its modules and loads its kernels and machine, then
    move every object alive into the collector's permanent generation and switch it on again (also when the start-up
    fails): the start-up makes many long-lived objects that every collection would otherwise scan again, during the
    start-up and during the run and figure after it (about 0.3 s of a short ``simulate``, measured by
    benchmarks/startup.py). These objects live as long as the process anyway; objects made later are collected as
    usual."""
    global _startups
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if _startups >= 2:
            # a process that runs command after command (a test calling the CLI in-process): collect what the
            # earlier commands left before freezing, so that frozen garbage does not pile up
            gc.collect()
        gc.freeze()
        _startups += 1
        if was_enabled:
            gc.enable()


def output_path(path, what: str = "--out", kind: str = "folder"):
    """``path`` as given, checked before any work is done: refused when it lies inside the installed package (results
    and fitted sets are written where the user says, never into the package), when a ``kind="folder"`` output is an
    existing file or a ``kind="file"`` output an existing folder, and when a part of its parent path is a file
    (InputError naming the option ``what``: one line, exit code 2, instead of a traceback after the run)."""
    from pathlib import Path

    from mobilecosim.errors import InputError

    if kind not in ("folder", "file"):
        raise ValueError(f"output_path: kind must be 'folder' or 'file', got {kind!r}")
    pkg = Path(__file__).resolve().parents[1]
    p = Path(path).resolve()
    if p == pkg or pkg in p.parents:
        raise InputError(f"{what}={path} lies inside the installed package ({pkg}); write it somewhere else")
    if kind == "folder" and p.exists() and not p.is_dir():
        raise InputError(f"{what}={path} is an existing file, not a folder; give a folder (created if missing)")
    if kind == "file" and p.is_dir():
        raise InputError(f"{what}={path} is an existing folder; give a file name")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"{what}={path}: {parent} is a file, not a folder")
            break
    return Path(path)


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
        if (exc.key == name or exc.key.startswith(name + "_")) and math.isclose(
            float(given), exc.value, rel_tol=1e-12, abs_tol=0.0
        ):
            if best is None or len(name) > len(best[0]):
                best = (name, flag)
    return exc.relabeled(best[1]) if best else exc


def list_in_user_words(exc: MobilecosimError, flag: str, text: str, values: list[float]) -> MobilecosimError:
    """An InputError about one element of a list option (``speed_rpm=500 r/min is out of range ...`` for one of
    ``--speeds 500,1700``) said with the option the user typed: ``--speeds=500,1700: 500 r/min is out of range ...``.
    Other errors are returned unchanged."""
    if not isinstance(exc, InputError) or exc.key is None or exc.value is None:
        return exc
    msg = str(exc)
    if not msg.startswith(f"{exc.key}=") or not any(
        math.isclose(exc.value, float(v), rel_tol=1e-12, abs_tol=0.0) for v in values
    ):
        return exc
    return InputError(f"{flag}={text}: {msg[len(exc.key) + 1 :]}", key=flag, value=exc.value)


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
    """Print a list of dicts as a rich table (human output). Cells, headers and the title are printed as written:
    rich markup in them (a unit such as ``[r/min]``, a path with brackets) is escaped, not interpreted."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    if not rows:
        return
    t = Table(title=None if title is None else escape(title))
    for k in rows[0]:
        t.add_column(escape(str(k)), justify="right")
    for r in rows:
        t.add_row(*[f"{v:.4g}" if isinstance(v, float) else escape(str(v)) for v in r.values()])
    # in a terminal rich uses its width; redirected output gets room for wide tables instead of 80 columns
    Console(file=sys.stdout, width=None if sys.stdout.isatty() else 160).print(t)
