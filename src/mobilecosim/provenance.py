"""What decides a result, as hashes: the source code of the physics, so that saved results and caches know when
the model that made them has changed."""

from __future__ import annotations

import hashlib
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
# the code a simulated or fast steady result depends on: every physics package, the compiler flags and the study
# evaluators
MODEL_CODE = (
    "engine",
    "hydraulics",
    "control",
    "driveline",
    "cosim",
    "jit.py",
    "studies/evaluators.py",
    "studies/engine_map.py",
    "studies/tasks.py",
    "studies/config.py",
)
HASH_CHARS = 16


def source_hash(parts=MODEL_CODE) -> str:
    """SHA-256 (first HASH_CHARS hex digits) of the source files of ``parts`` (sub-packages or files of the
    package), in a fixed order."""
    h = hashlib.sha256()
    for part in parts:
        p = PACKAGE_DIR / part
        files = sorted(p.rglob("*.py")) if p.is_dir() else [p]
        for f in files:
            h.update(str(f.relative_to(PACKAGE_DIR)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:HASH_CHARS]


def model_code_hash() -> str:
    """Hash of the model code (:data:`MODEL_CODE`)."""
    return source_hash(MODEL_CODE)
