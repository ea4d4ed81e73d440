"""Shared by the benchmark scripts: write a result document as JSON without leaving a half-written file."""

from __future__ import annotations

import json
from pathlib import Path


def write_json(doc: dict, out: Path) -> None:
    """Write ``doc`` to ``out`` through a temporary file beside it (renamed into place), and say where."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=2))
    tmp.replace(out)
    print(f"written {out}")
