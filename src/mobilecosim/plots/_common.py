"""What every figure shares: the atomic PNG write, a figure without pyplot, and the line of the title that says
which machine and which run.

``plt`` (``matplotlib.pyplot``, on the Agg backend) is imported on first use of ``_common.plt``: a command whose
figures are made by :func:`new_figure` (``simulate``'s run figure) does not import pyplot at all."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")


def __getattr__(name: str):
    if name == "plt":  # ``from mobilecosim.plots._common import plt``: pyplot on first use
        import matplotlib.pyplot as plt

        globals()["plt"] = plt
        return plt
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def new_figure(figsize: tuple[float, float], dpi: float = 100.0):
    """A matplotlib ``Figure`` of ``figsize`` [in] at ``dpi`` with its own Agg canvas, made without pyplot (no figure
    manager, nothing to close; it is freed with its last reference). Give the ``dpi`` it will be saved at when its
    texts are measured before (:func:`fit_suptitle`): text widths do not scale exactly with the dpi (the glyphs are
    hinted to whole pixels; a 9.5 pt line 10.6 in wide at 100 dpi is 11.4 in at 110 dpi)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def tight_layout_once(fig) -> None:
    """``fig.tight_layout()`` without the placeholder layout engine it leaves on the figure: with any layout engine
    set, ``savefig`` draws the whole figure once more before it renders (so that a constrained layout can run), a
    draw that costs as much as the layout itself. The subplot parameters set are the same."""
    from matplotlib.layout_engine import TightLayoutEngine

    TightLayoutEngine().execute(fig)


def fit_suptitle(fig, text: str, fontsize: float, margin_in: float = 0.1):
    """``fig.suptitle(text)`` with each line of ``text`` wrapped at spaces where it is wider than the figure less
    ``margin_in`` [in] on each side, measured on the figure's canvas at the figure's dpi (save it at that dpi: a
    figure written at its own size, ``save_png(..., tight=False)``, is not enlarged to a long title). Returns the
    title's ``Text``."""
    renderer = fig.canvas.get_renderer()
    room = (fig.get_figwidth() - 2.0 * margin_in) * fig.dpi  # [px at the figure's dpi]
    title = fig.suptitle(text, fontsize=fontsize)
    lines = []
    for line in text.split("\n"):
        chars = len(line)
        while True:
            wrapped = textwrap.wrap(line, chars) or [line]
            title.set_text("\n".join(wrapped))
            wide = title.get_window_extent(renderer).width
            if wide <= room or chars <= 20:
                break
            chars = min(chars - 1, int(chars * room / wide))
        lines.extend(wrapped)
    title.set_text("\n".join(lines))
    return title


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


def save_png(fig, path, dpi: int = 120, *, tight: bool = True, compress_level: int | None = None) -> Path:
    """Write ``fig`` to ``path`` through a temporary file (normal file mode, the user's umask) and an atomic rename;
    closes the figure (a pyplot one). ``tight``: the image is cropped or enlarged to the figure's contents
    (``bbox_inches="tight"``, one more layout pass over every text); without it the image is the figure's own size,
    for a figure laid out to fit (``tight_layout``). ``compress_level``: PNG zlib level 0-9 (lossless; default:
    Pillow's, 6)."""
    from mobilecosim.fileio import atomic_output

    path = Path(path)
    kw = {"bbox_inches": "tight"} if tight else {}
    if compress_level is not None:
        kw["pil_kwargs"] = {"compress_level": compress_level}
    try:
        with atomic_output(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=dpi, **kw)
    finally:
        if "matplotlib.pyplot" in sys.modules:  # a figure of new_figure() was never known to pyplot
            sys.modules["matplotlib.pyplot"].close(fig)
    return path
