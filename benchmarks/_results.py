"""Shared by the benchmark scripts: write a result document as JSON without leaving a half-written file."""

from __future__ import annotations

import json
from pathlib import Path

from mobilecosim.fileio import atomic_write_text


def write_json(doc: dict, out: Path) -> None:
    """Write ``doc`` to ``out`` atomically (:func:`mobilecosim.fileio.atomic_write_text`), and say where."""
    atomic_write_text(out, json.dumps(doc, indent=2))
    print(f"written {out}")
