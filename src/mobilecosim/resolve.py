"""A user's "shipped name or file path": the one rule for parameter sets, machines, cycles and engine defaults.

A value names a file when it ends in ``.yaml``/``.yml`` or is an existing path; otherwise it is the name of a file
``<name>.yaml`` shipped in the package folder of its kind. The callers word their own errors (which kind, which
error class); :func:`did_you_mean` gives them the closest shipped name.
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path


def is_file_name(name_or_path: str | os.PathLike) -> bool:
    """True when ``name_or_path`` means a file (a ``.yaml``/``.yml`` suffix, or an existing path), not a name."""
    p = Path(name_or_path)
    return p.suffix in (".yaml", ".yml") or p.exists()


def shipped_names(folder: Path) -> list[str]:
    """Names of the files ``<name>.yaml`` shipped in ``folder`` (sorted; none when the folder does not exist)."""
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def resolve_name_or_path(name_or_path: str | os.PathLike, folder: Path) -> Path | None:
    """The file a user's value means: the path itself when it names a file (:func:`is_file_name`; it need not
    exist), else ``folder/<name>.yaml`` when shipped, else None (an unknown name)."""
    if is_file_name(name_or_path):
        return Path(name_or_path)
    cand = folder / f"{name_or_path}.yaml"
    return cand if cand.exists() else None


def did_you_mean(name: str | os.PathLike, valid: list[str]) -> str:
    """`` Did you mean 'x'?`` with the closest of ``valid`` to ``name``, or '' when none is close."""
    close = difflib.get_close_matches(str(name), valid, n=1)
    return f" Did you mean '{close[0]}'?" if close else ""
