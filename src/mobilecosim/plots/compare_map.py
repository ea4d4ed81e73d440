"""Figures of a model-against-measured-map comparison (``mobilecosim engine compare-map``): measured and model
iso-BSFC side by side on the same levels with both full-load curves, the difference map, BSFC against load per
measured speed, BSFC against speed at constant power. ``c`` is a :class:`mobilecosim.studies.compare_map.MapComparison`
(its arrays are all these figures read)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mobilecosim.plots._common import plt, save_png
from mobilecosim.plots.engine_map import bsfc_levels

DIFF_LEVEL_STEP_PCT = 2.0  # difference map: contour step [%]


def _title(c, what: str) -> str:
    who = f"machine '{c.attrs['machine']}', " if c.attrs.get("machine") else ""
    return f"{what}\n{who}engine set '{c.engine_set}' against measured map '{c.measured.name}'"


def _triangulation(c, ok=None):
    """Delaunay triangulation of the cells (triangles touching a cell where ``ok`` is False masked); None where
    the cells span no area (one speed, fewer than 3 cells, every triangle masked): the figure then shows the cells
    as coloured dots."""
    import matplotlib.tri as mtri

    if np.unique(c.speed_rpm).size < 2 or c.speed_rpm.size < 3:
        return None
    try:
        tri = mtri.Triangulation(c.speed_rpm, c.torque_Nm)
    except (ValueError, RuntimeError):
        return None
    if ok is not None and not ok.all():
        mask = ~ok[tri.triangles].all(axis=1)
        if mask.all():
            return None
        tri.set_mask(mask)
    return tri


def _field(ax, tri, c, values, levels, cmap, lines: bool, extend: str = "max"):
    """Filled contours of ``values`` on ``tri`` (with labelled lines), or the cells as dots on the same levels."""
    from matplotlib.colors import BoundaryNorm

    if tri is None:
        ok = np.isfinite(values)
        norm = BoundaryNorm(levels, plt.get_cmap(cmap).N, extend=extend)
        return ax.scatter(c.speed_rpm[ok], c.torque_Nm[ok], c=values[ok], cmap=cmap, norm=norm, s=60)
    cf = ax.tricontourf(tri, np.where(np.isfinite(values), values, 0.0), levels=levels, cmap=cmap, extend=extend)
    if lines:
        cs = ax.tricontour(tri, np.where(np.isfinite(values), values, 0.0), levels=levels, colors="k", linewidths=0.5)
        ax.clabel(cs, fmt="%g", fontsize=7)
    return cf


def _full_load(ax, c) -> None:
    ax.plot(c.measured.full_load_speed_rpm, c.measured.full_load_torque_Nm, "k-", lw=1.6, label="full load, measured")
    ok = np.isfinite(c.full_load_model_Nm)
    ax.plot(c.full_load_speed_rpm[ok], c.full_load_model_Nm[ok], "r--", lw=1.2, label="full load, model")


def iso_bsfc_figure(c, path) -> Path:
    """Measured (left) and model (right) iso-BSFC over speed and torque on the same levels, data cells marked."""
    ok = np.isfinite(c.bsfc_model_g_kWh)
    b_all = np.concatenate([c.bsfc_measured_g_kWh, c.bsfc_model_g_kWh[ok]])
    levels = bsfc_levels(float(b_all.min()), float(b_all.max()))
    if len(levels) < 2 or levels[-1] < b_all.max():
        levels = [*levels, float(np.ceil(b_all.max()))]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    tri = _triangulation(c)
    tri_m = _triangulation(c, ok)  # triangles touching a failed model cell are left out of the model panel
    for ax, b, tr, label in (
        (axes[0], c.bsfc_measured_g_kWh, tri, "measured"),
        (axes[1], c.bsfc_model_g_kWh, tri_m, "model"),
    ):
        cf = _field(ax, tr, c, b, levels, "viridis_r", lines=True)
        ax.plot(c.speed_rpm, c.torque_Nm, ".", color="0.3", ms=3)
        _full_load(ax, c)
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("engine speed [r/min]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("brake torque [N m]")
    axes[1].legend(fontsize=8, loc="lower right")
    fig.colorbar(cf, ax=axes, label="BSFC [g/kWh]", shrink=0.9)
    fig.suptitle(_title(c, "Iso-BSFC, measured and model on the same levels (dots: data cells)"), fontsize=10, y=1.04)
    return save_png(fig, path)


def difference_figure(c, path) -> Path:
    """Model - measured BSFC [%] over speed and torque, each cell's value written beside it."""
    ok = np.isfinite(c.error_pct)
    e = c.error_pct
    fig, ax = plt.subplots(figsize=(8, 5.5))
    if ok.any():
        top = DIFF_LEVEL_STEP_PCT * np.ceil(np.nanmax(np.abs(e)) / DIFF_LEVEL_STEP_PCT)
        top = max(top, DIFF_LEVEL_STEP_PCT)
        lv = np.arange(-top, top + 0.5 * DIFF_LEVEL_STEP_PCT, DIFF_LEVEL_STEP_PCT)
        cf = _field(ax, _triangulation(c, ok), c, e, lv, "RdBu_r", lines=False, extend="neither")
        fig.colorbar(cf, ax=ax, label="BSFC model - measured [%]")
    for n, t, v in zip(c.speed_rpm, c.torque_Nm, e):
        ax.annotate(
            "failed" if not np.isfinite(v) else f"{v:+.1f}",
            (n, t),
            fontsize=6.5,
            ha="center",
            va="bottom",
            xytext=(0, 2),
            textcoords="offset points",
        )
    ax.plot(c.speed_rpm, c.torque_Nm, "k.", ms=3)
    _full_load(ax, c)
    st = c.statistics()["overall"]
    ax.set_title(
        _title(
            c,
            f"BSFC difference, model - measured: RMS {st.get('rms_pct', np.nan):.1f} %, largest "
            f"{st.get('max_abs_pct', np.nan):+.1f} %",
        ),
        fontsize=9.5,
    )
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("brake torque [N m]")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    return save_png(fig, path)


def bsfc_vs_load_figure(c, path) -> Path:
    """BSFC against load at every measured speed on one axis: measured (solid, dots), model (dashed, crosses)."""
    fig, ax = plt.subplots(figsize=(8, 6))
    cmap = plt.get_cmap("viridis")
    speeds = np.unique(c.speed_rpm)
    rows = {r["speed_rpm"]: r for r in c.per_speed()}
    for k, n in enumerate(speeds):
        col = cmap(k / max(1, speeds.size - 1))
        i = np.flatnonzero(c.speed_rpm == n)
        i = i[np.argsort(c.load[i])]
        r = rows[float(n)]
        mod = f", model +{r['model_rise_pct']:.1f} %" if "model_rise_pct" in r else ""
        ax.plot(
            100 * c.load[i],
            c.bsfc_measured_g_kWh[i],
            "-o",
            color=col,
            ms=4,
            label=f"{n:g} r/min: rise measured +{r['measured_rise_pct']:.1f} %{mod}",
        )
        ax.plot(100 * c.load[i], c.bsfc_model_g_kWh[i], "--x", color=col, ms=5)
    ax.set_xlabel("load = brake torque / measured full-load torque [%]")
    ax.set_ylabel("BSFC [g/kWh]")
    ax.set_title(_title(c, "BSFC against load: measured (solid, dots), model (dashed, crosses)"), fontsize=9.5)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_png(fig, path)


def constant_power_figure(c, path) -> Path:
    """BSFC against speed along constant power: measured (solid), model (dashed)."""
    fig, ax = plt.subplots(figsize=(8, 5.5))
    cmap = plt.get_cmap("plasma")
    rows = c.constant_power()
    for k, r in enumerate(rows):
        if not r["speeds_rpm"]:
            continue
        col = cmap(0.85 * k / max(1, len(rows) - 1))
        ch = (
            f": measured {r['measured_change_pct']:+.0f} %, model {r['model_change_pct']:+.0f} %"
            if "measured_change_pct" in r
            else ""
        )
        ax.plot(r["speeds_rpm"], r["measured_g_kWh"], "-o", color=col, ms=4, label=f"{r['power_kW']:g} kW{ch}")
        ax.plot(r["speeds_rpm"], r["model_g_kWh"], "--x", color=col, ms=5)
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("BSFC [g/kWh]")
    ax.set_title(_title(c, "BSFC at constant power: measured (solid), model (dashed)"), fontsize=9.5)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, title="change from lowest to highest speed", title_fontsize=7)
    else:
        ax.text(0.5, 0.5, "no power level lies within the data", transform=ax.transAxes, ha="center")
    return save_png(fig, path)


def write_compare_figures(c, out_dir) -> list[Path]:
    """All four figures into ``out_dir``."""
    out = Path(out_dir)
    return [
        iso_bsfc_figure(c, out / "compare_map_iso_bsfc.png"),
        difference_figure(c, out / "compare_map_difference.png"),
        bsfc_vs_load_figure(c, out / "compare_map_bsfc_vs_load.png"),
        constant_power_figure(c, out / "compare_map_constant_power.png"),
    ]
