"""The command line run in the test process (issue 20): the same typer app as the ``mobilecosim`` console script,
called through click's test runner, so a test pays neither a Python start nor a reload of the compiled kernels.

:func:`cli` returns what ``subprocess.run(..., capture_output=True, text=True)`` would: ``returncode``, ``stdout``
and ``stderr`` (separate streams). An exception the app lets escape is written to ``stderr`` as the interpreter
would print it ("Traceback ...") with return code 1, so the tests that a bad input gives one line and exit 2 and
never a traceback still see one. The genuine console script and its exit codes are checked in a subprocess once
(tests/unit/test_engine_params.py).
"""

from __future__ import annotations

import os
import traceback
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class CliResult:
    """What the command printed and returned (the fields of ``subprocess.CompletedProcess`` the tests read)."""

    args: list[str]
    returncode: int
    stdout: str
    stderr: str


@contextmanager
def _cwd(path):
    if path is None:
        yield
        return
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def cli(*args, env: dict | None = None, cwd=None, timeout=None) -> CliResult:
    """Run ``mobilecosim ARGS...`` in this process; ``env`` entries are set for the call only (as a subprocess's
    environment), ``cwd`` is the working folder of the call; ``timeout`` is accepted for the subprocess form's
    signature and not used."""
    from typer.testing import CliRunner

    from mobilecosim.cli import app

    words = [str(a) for a in args]
    extra = None
    if env is not None:  # only what differs from this process's environment (CliRunner sets it for the call)
        extra = {k: v for k, v in env.items() if os.environ.get(k) != v}
        extra.update({k: None for k in os.environ if k not in env})
    with _cwd(cwd):
        r = CliRunner().invoke(app, words, env=extra, prog_name="mobilecosim")
    err = r.stderr
    code = r.exit_code
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        err += "".join(traceback.format_exception(type(r.exception), r.exception, r.exc_info[2]))
        code = 1
    return CliResult(words, code, r.stdout, err)
