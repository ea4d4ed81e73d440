"""What every figure shares: the atomic PNG write and the line of the title that says which machine and which run."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# parameter-set attributes of a result Dataset, in the order they are named in a title
SET_ATTRS = (
    ("engine_set", "engine"),
    ("pump_set", "pump"),
    ("circuit_set", "circuit"),
    ("fluid_set", "fluid"),
    ("governor_set", "governor"),
)


def source_line(attrs: dict, run: str = "") -> str:
    """'machine <name>' (a ``machine`` attribute, when the result has one) or the parameter-set names, and on a
    second line the run (scenario, study, file): the lines of a figure's title that say what is shown."""
    if attrs.get("machine"):
        what = f"machine '{attrs['machine']}'"
    else:
        sets = [f"{label} {attrs[k]}" for k, label in SET_ATTRS if attrs.get(k)]
        what = "sets: " + ", ".join(sets) if sets else "machine: unnamed"
    return f"{what}\n{run}" if run else what


def save_png(fig, path, dpi: int = 120) -> Path:
    """Write ``fig`` to ``path`` through a temporary file (normal file mode, the user's umask) and an atomic rename;
    closes the figure."""
    from mobilecosim.fileio import atomic_output

    path = Path(path)
    try:
        with atomic_output(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path
