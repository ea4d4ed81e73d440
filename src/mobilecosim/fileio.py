"""Writing output files: never a half-written file under the requested name, always the normal file mode.

Every writer of the package (parameter sets, reports, JSON, NetCDF, CSV, figures, FMUs) goes through
:func:`atomic_output`: the content is written to a temporary file in the target's folder, created with the mode a
plain ``open(path, 'w')`` would give (0666 minus the user's umask, not mkstemp's 0600), which then replaces the target
by an atomic rename. On any error the temporary file is removed and the target is left as it was.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator


def _umask() -> int:
    """The process umask (read without changing it where /proc tells it; else set and restored at once)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def default_file_mode() -> int:
    """The mode a plain ``open(path, 'w')`` would give a new file: 0o666 minus the user's umask."""
    return 0o666 & ~_umask()


def temp_file_beside(path: str | os.PathLike, suffix: str = ".tmp") -> Path:
    """A new empty temporary file in the folder of ``path`` (created if needed) with the normal file mode (the
    user's umask, not mkstemp's 0600), for writing a result that then replaces ``path`` atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    os.chmod(tmp, default_file_mode())
    return Path(tmp)


@contextmanager
def atomic_output(path: str | os.PathLike, suffix: str = ".tmp") -> Iterator[Path]:
    """Context manager for writing ``path`` atomically: yields an empty temporary file beside it (name ending in
    ``suffix``, for writers that choose the format by the extension); write the content there. On a normal exit
    the temporary file replaces ``path`` (atomic rename); on an error it is removed and ``path`` is untouched."""
    path = Path(path)
    tmp = temp_file_beside(path, suffix=suffix)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write text to ``path`` through a temporary file in the same folder and an atomic rename; the file gets the
    normal mode (the user's umask)."""
    with atomic_output(path) as tmp:
        tmp.write_text(text)
