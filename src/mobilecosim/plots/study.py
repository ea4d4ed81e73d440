"""Figures of the steady-state study, as in the paper (Figs. 14-19); infeasible regions are shown, not hidden."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from mobilecosim.plots._common import save_png, source_line  # noqa: E402


def _save(fig, path: Path) -> Path:
    return save_png(fig, path)


def run_label(ds: xr.Dataset) -> str:
    """Which study the figure shows: method and grid, from the Dataset."""
    method = {"fast": "fast path", "simulated": "simulated"}.get(ds.attrs.get("method", ""), ds.attrs.get("method", ""))
    P, Q, N = ds.p_ls_bar.values, ds.flow_l_min.values, ds.speed_rpm.values
    return (
        f"steady study ({method}): p_LS {P.min():g}-{P.max():g} bar x Q {Q.min():g}-{Q.max():g} l/min, "
        f"{N.min():g}-{N.max():g} r/min"
    )


def _title(ax, ds: xr.Dataset, first: str) -> None:
    ax.set_title(f"{first}\n{source_line(ds.attrs, run_label(ds))}", fontsize=8.5)


def extend_into(z: np.ndarray, region: np.ndarray, passes: int = 2) -> np.ndarray:
    """``z`` with its NaN nodes inside ``region`` filled by the mean of their finite 4-neighbours, ``passes``
    times (a node one or two steps into the region). The figure covers the region with the hatch, so that the
    filled contours reach the drawn feasibility boundary (midway between a served and a not-served node) instead
    of stopping at the last whole cell of served nodes and leaving a white band."""
    z = np.array(z, dtype=float)
    for _ in range(passes):
        pad = np.pad(z, 1, constant_values=np.nan)
        nb = np.stack([pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2], pad[1:-1, 2:]])
        cnt = np.isfinite(nb).sum(axis=0)
        mean = np.where(cnt > 0, np.nansum(nb, axis=0) / np.maximum(cnt, 1), np.nan)
        fill = ~np.isfinite(z) & region & (cnt > 0)
        if not fill.any():
            break
        z[fill] = mean[fill]
    return z


def draw_served_map(
    ax, Q: np.ndarray, P: np.ndarray, z: np.ndarray, infeas: np.ndarray, *, levels=None, cmap="viridis", fmt="%.0f"
):
    """Filled contours of ``z`` (p_LS x Q) over the served points and the not-served region hatched, the two
    meeting at the boundary where feasibility changes (the 0.5 level of the served/not-served indicator, midway
    between a served and a not-served node) with no gap between them. Returns the filled contour set (None if
    fewer than 4 values). A grid with one value on an axis has no area to fill: its nodes are drawn as markers
    (served: coloured by ``z``; not served: grey crosses) and the markers are returned (None if none served)."""
    cf = None
    if np.size(Q) < 2 or np.size(P) < 2:
        qq, pp = np.meshgrid(np.atleast_1d(Q), np.atleast_1d(P))
        ok = ~infeas & np.isfinite(z)
        if ok.any():
            lv = np.asarray(levels) if levels is not None else None
            cf = ax.scatter(
                qq[ok],
                pp[ok],
                c=z[ok],
                cmap=cmap,
                vmin=None if lv is None else lv[0],
                vmax=None if lv is None else lv[-1],
                s=60,
                edgecolors="k",
                linewidths=0.5,
                zorder=3,
            )
        if infeas.any():
            ax.scatter(qq[infeas], pp[infeas], marker="x", color="0.35", s=40, zorder=3)
        return cf
    if np.isfinite(z).sum() >= 4:
        zm = np.ma.masked_invalid(extend_into(z, infeas))
        cf = ax.contourf(
            Q,
            P,
            zm,
            levels=levels if levels is not None else 12,
            cmap=cmap,
            extend="max" if levels is not None else "neither",
        )
        cs = ax.contour(
            Q, P, np.ma.masked_invalid(np.where(infeas, np.nan, z)), levels=cf.levels, colors="k", linewidths=0.5
        )
        ax.clabel(cs, fmt=fmt, fontsize=7)
    if infeas.any():
        # opaque under the hatch, so that the colours extended into the region end at its boundary
        ind = infeas.astype(float)
        ax.contourf(Q, P, ind, levels=[0.5, 1.5], colors=["0.93"], zorder=2)
        ax.contourf(Q, P, ind, levels=[0.5, 1.5], colors="none", hatches=["///"], zorder=3)
        ax.contour(Q, P, ind, levels=[0.5], colors="0.25", linewidths=1.0, zorder=4)
    return cf


def _contour(
    ds: xr.Dataset,
    var: str,
    title: str,
    path: Path,
    *,
    levels=None,
    cmap="viridis",
    fmt="%.0f",
    mask_var: str | None = None,
    cbar_label: str = "",
) -> Path:
    Q, P = ds.flow_l_min.values, ds.p_ls_bar.values
    z = ds[var].values
    fig, ax = plt.subplots(figsize=(6.6, 5.0))
    # not served: no speed can serve the point (or, with mask_var, the baseline speed cannot)
    infeas = ds.point_feasible.values == 0
    if mask_var is not None:
        infeas = infeas | (ds[mask_var].values == 0)
    cf = draw_served_map(ax, Q, P, z, infeas, levels=levels, cmap=cmap, fmt=fmt)
    if cf is not None:
        fig.colorbar(cf, ax=ax, label=cbar_label or f"[{ds[var].attrs.get('units', '')}]")
    ax.set_xlabel("pump flow Q [l/min]")
    ax.set_ylabel("load-sensing pressure p_LS [bar]")
    _title(ax, ds, title + (" (hatched: not served)" if infeas.any() else ""))
    return _save(fig, path)


def working_points(ds: xr.Dataset, path: Path) -> Path:
    """Fig. 14: the working points, feasible ones filled, infeasible ones open."""
    Q, P = np.meshgrid(ds.flow_l_min.values, ds.p_ls_bar.values)
    feas = ds.point_feasible.values.astype(bool)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.plot(Q[feas], P[feas], "o", color="C0", label="served (some speed feasible)")
    ax.plot(Q[~feas], P[~feas], "x", color="C3", label="not served (power or flow)")
    ax.set_xlabel("pump flow Q [l/min]")
    ax.set_ylabel("load-sensing pressure p_LS [bar]")
    _title(ax, ds, "Steady-state working points (paper Fig. 14)")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    return _save(fig, path)


def fuel_vs_speed(
    speeds_rpm: np.ndarray,
    fuel_g_s: np.ndarray,
    p_ls_bar: float,
    flow_l_min: float,
    n_opt: float,
    f_opt: float,
    path: Path,
    fuel_fast_g_s: np.ndarray | None = None,
    ds: xr.Dataset | None = None,
) -> Path:
    """Fig. 15: fuel mass flow vs engine speed at one working point, with the refined minimum; ``ds``: the study
    Dataset (for the title's machine and run)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    fast = ds is not None and ds.attrs.get("method") == "fast"
    ax.plot(
        speeds_rpm,
        fuel_g_s,
        "o-",
        label="fast path (engine map + algebraic pump)" if fast else "simulated steady states",
    )
    if fuel_fast_g_s is not None:
        ax.plot(speeds_rpm, fuel_fast_g_s, "--", color="0.4", label="fast path")
    if np.isfinite(n_opt):
        ax.plot([n_opt], [f_opt], "*", ms=14, color="C3", label=f"optimum {n_opt:.0f} r/min")
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("fuel mass flow [g/s]")
    first = f"Fuel vs speed at Q = {flow_l_min:g} l/min, p_LS = {p_ls_bar:g} bar (paper Fig. 15)"
    if ds is not None:
        _title(ax, ds, first)
    else:
        ax.set_title(first, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


SFC_LEVELS_MAX_G_KWH = 2000.0  # above this the map is one colour (points where the load power is tiny)


def _sfc_levels(z: np.ndarray):
    """Contour levels: fine (linear) over the lowest 40 % above the least SFC, where the optimum region is, then
    geometric up to SFC_LEVELS_MAX_G_KWH (the SFC spans two decades towards low load power)."""
    finite = z[np.isfinite(z)]
    if finite.size < 4:
        return None
    lo = float(np.floor(finite.min() / 10.0) * 10.0)
    mid = 1.4 * lo
    hi = max(mid * 1.5, min(SFC_LEVELS_MAX_G_KWH, float(finite.max())))
    return list(np.linspace(lo, mid, 8)) + list(np.geomspace(mid, hi, 7)[1:])


def study_figures(ds: xr.Dataset, out_dir: Path) -> dict[str, Path]:
    """All contour figures of the study into ``out_dir``; returns {name: path}."""
    out_dir = Path(out_dir)
    figs = {
        "working_points": working_points(ds, out_dir / "fig14_working_points.png"),
        "optimal_speed": _contour(
            ds,
            "optimal_speed_rpm",
            "Optimal engine speed [r/min] (paper Fig. 16)",
            out_dir / "fig16_optimal_speed.png",
            cbar_label="optimal engine speed [r/min]",
        ),
        "system_sfc": _contour(
            ds,
            "system_sfc_g_kWh",
            "System specific fuel consumption [g/kWh] (paper Fig. 17)",
            out_dir / "fig17_system_sfc.png",
            levels=_sfc_levels(ds.system_sfc_g_kWh.values),
            cbar_label="fuel / hydraulic load energy [g/kWh]",
        ),
    }
    for name, fig_no in (("1500", 18), ("2000", 19)):
        var = f"improvement_vs_{name}_pct"
        if var in ds:
            figs[f"improvement_{name}"] = _contour(
                ds,
                var,
                f"Improvement vs constant {name} r/min [%] (paper Fig. {fig_no})",
                out_dir / f"fig{fig_no}_improvement_vs_{name}.png",
                cmap="magma",
                fmt="%.1f",
                mask_var=f"baseline_{name}_feasible",
                cbar_label=f"fuel saved vs constant {name} r/min [%]",
            )
    return figs
