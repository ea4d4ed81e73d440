"""Shared by the benchmark scripts: write a result document as JSON without leaving a half-written file."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from mobilecosim.fileio import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]


def commit_of(tree: Path = ROOT) -> str:
    """The commit checked out in git tree ``tree`` (12 hex digits; ``+dirty`` when tracked files differ from it),
    or ``unknown`` outside a git tree. Result documents record this, never the tree's folder."""

    def git(*args):
        return subprocess.run(["git", "-C", str(tree), *args], capture_output=True, text=True)

    head = git("rev-parse", "--short=12", "HEAD")
    if head.returncode != 0:
        return "unknown"
    dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    return head.stdout.strip() + ("+dirty" if dirty else "")


def write_json(doc: dict, out: Path) -> None:
    """Write ``doc`` to ``out`` atomically (:func:`mobilecosim.fileio.atomic_write_text`), and say where. The
    document gets the commit of this checkout (``commit``) unless it names one itself."""
    doc = {**doc, "commit": doc.get("commit", commit_of())}
    atomic_write_text(out, json.dumps(doc, indent=2))
    print(f"written {out}")
