"""Figures of the sensitivity study: the tornado of one-at-a-time changes and Morris' mu* against sigma."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from mobilecosim.plots._common import save_png, source_line  # noqa: E402

FIGURE_TEXT = {"mean_pct": "mean saving", "max_pct": "maximum saving"}


def figure_title(name: str) -> str:
    """'mean saving against 2000 r/min [%]' for 'improvement_vs_2000_mean_pct' (and the share figures)."""
    if name.startswith("improvement_vs_"):
        tag, kind = name[len("improvement_vs_") :].split("_", 1)
        return f"{FIGURE_TEXT.get(kind, kind)} against {tag} r/min [%]"
    if name.startswith("served_by_"):
        return f"points served at {name[len('served_by_') : -len('_pct')]} r/min [%]"
    return "points served at the optimum [%]" if name == "points_served_pct" else name


def run_label(ds: xr.Dataset) -> str:
    """The run a figure shows: the study grid, the ranges file and the Morris design."""
    cfg = json.loads(ds.attrs.get("study_config", "{}"))
    grid = (
        (
            f"p_LS {cfg.get('p_ls_min_bar', '?'):g}-{cfg.get('p_ls_max_bar', '?'):g} bar x Q "
            f"{cfg.get('flow_min_l_min', '?'):g}-{cfg.get('flow_max_l_min', '?'):g} l/min "
            f"({cfg.get('n_p_ls', '?')} x {cfg.get('n_flow', '?')})"
        )
        if cfg
        else ""
    )
    mor = f", Morris {ds.attrs.get('morris_trajectories_used', 0)} trajectories" if "morris_mu_star" in ds else ""
    return f"fast path {grid}; ranges '{ds.attrs.get('ranges_name', '?')}'{mor}"


def _value_text(v: float, unit: str) -> str:
    u = "" if unit in ("", "1") else f" {unit}"
    return f"{v:.3g}{u}"


def tornado_figure(ds: xr.Dataset, path, figures) -> Path:
    """One panel per headline figure of ``figures``: for every parameter the change of the figure with the
    parameter at the low (blue) and high (red) end of its range, against the nominal; parameters sorted by their
    largest change in the first figure, the largest on top; the end values written beside the bars."""
    figures = list(figures)
    f0 = figures[0]
    eff0 = ds.oat_effect.sel(figure=f0).values
    order = np.argsort(np.nanmax(np.abs(np.nan_to_num(eff0, nan=0.0)), axis=1))  # largest last = top
    k = ds.parameter.size
    fig, axes = plt.subplots(1, len(figures), figsize=(6.2 * len(figures), 0.36 * k + 1.8), squeeze=False)
    y = np.arange(k)
    for ax, f in zip(axes[0], figures):
        eff = ds.oat_effect.sel(figure=f).values[order]
        nominal = float(ds.nominal.sel(figure=f))
        for j, (end, color) in enumerate((("low", "tab:blue"), ("high", "tab:red"))):
            ax.barh(
                y + (0.19 if j else -0.19),
                np.nan_to_num(eff[:, j]),
                height=0.38,
                left=0.0,
                color=color,
                alpha=0.8,
                label=f"parameter at the {end} end",
            )
        for i, idx in enumerate(order):
            for j in (0, 1):
                e = eff[i, j]
                if not np.isfinite(e):
                    ax.text(0.0, y[i] + (0.19 if j else -0.19), " failed", va="center", fontsize=6.5)
                    continue
                ax.text(
                    e,
                    y[i] + (0.19 if j else -0.19),
                    f" {_value_text(float(ds.value.values[idx, j]), str(ds.unit.values[idx]))} ",
                    va="center",
                    ha="left" if e >= 0 else "right",
                    fontsize=6.5,
                )
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_yticks(y)
        ax.set_yticklabels(
            [str(ds.label.values[i]) + ("*" if ds.recalibrated.values[i] else "") for i in order], fontsize=7.5
        )
        ax.set_xlabel(
            f"change of the {figure_title(f).replace(' [%]', '')} [percentage points]\n(nominal {nominal:.2f} %)",
            fontsize=8,
        )
        lo, hi = np.nanmin(np.append(eff, 0.0)), np.nanmax(np.append(eff, 0.0))
        pad = 0.35 * max(hi - lo, 1e-6)
        ax.set_xlim(lo - pad, hi + pad)
        ax.grid(axis="x", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        ax.set_title(
            f"{figure_title(f)}: one parameter at a time\n{source_line(ds.attrs, run_label(ds))}", fontsize=8.5
        )
    fig.text(0.01, 0.005, "* engine re-calibrated to the data sheet after the change", fontsize=7)
    fig.tight_layout()
    return save_png(fig, path)


def morris_figure(ds: xr.Dataset, path, figure: str) -> Path:
    """Morris' mu* (with its 95 % bootstrap interval) against sigma for one headline figure; each parameter
    labelled."""
    ms = ds.morris_mu_star.sel(figure=figure).values
    sg = ds.morris_sigma.sel(figure=figure).values
    cf = ds.morris_mu_star_conf.sel(figure=figure).values
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    ax.errorbar(ms, sg, xerr=cf, fmt="o", ms=4, color="tab:blue", ecolor="0.6", lw=0.8)
    for i in range(ms.size):
        ax.annotate(str(ds.label.values[i]), (ms[i], sg[i]), fontsize=6.5, xytext=(3, 2), textcoords="offset points")
    top = max(float(np.nanmax(ms + cf)), float(np.nanmax(sg)), 1e-6) * 1.1
    ax.plot([0, top], [0, top], "k:", lw=0.8, label="sigma = mu*")
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("mu* [percentage points over the range]")
    ax.set_ylabel("sigma [percentage points over the range]")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax.set_title(
        f"Morris screening of the {figure_title(figure)}\n{source_line(ds.attrs, run_label(ds))}", fontsize=8.5
    )
    fig.tight_layout()
    return save_png(fig, path)
