"""The engine's fuel map as engine engineers draw it: iso-BSFC contours over speed and brake torque (BMEP on the
right axis) up to the full-load curve, with lines of constant power; optionally the operating points of a steady
study (its optima) or the time a run spends at each point (a density)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm

from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.plots._common import plt, save_png, source_line
from mobilecosim.units import BAR_PA, KW_W, RPM_RAD_S

DENSITY_SPEED_BIN_RPM = 50.0  # cell of the time-density overlay: speed [r/min] ...
DENSITY_TORQUE_BIN_NM = 10.0  # ... x brake torque [N m]
BSFC_LEVELS_MAX_FACTOR = 2.5  # iso-BSFC lines up to this multiple of the least BSFC


def bsfc_levels(b_min: float, b_max: float) -> list[float]:
    """Iso-BSFC levels [g/kWh]: from the minimum rounded down to 5 g/kWh, 5 apart over the first 30, where the
    best region is, 10 apart up to +70, then 25, 50 and 100 apart up to BSFC_LEVELS_MAX_FACTOR x the minimum;
    above that (near zero brake torque, where BSFC climbs without bound) one colour."""
    lo = 5.0 * np.floor(b_min / 5.0)
    levels = list(np.arange(lo, lo + 30.0, 5.0)) + list(np.arange(lo + 30.0, lo + 70.0, 10.0))
    v = lo + 70.0
    for step, upto in ((25.0, 1.6 * lo), (50.0, 2.0 * lo), (100.0, BSFC_LEVELS_MAX_FACTOR * lo)):
        while v <= upto:
            levels.append(v)
            v += step
    return [x for x in levels if x <= b_max]


def _power_levels_kW(p_max_kW: float) -> np.ndarray:
    step = 5.0 if p_max_kW <= 60.0 else 10.0 if p_max_kW <= 150.0 else 25.0
    return np.arange(step, p_max_kW, step)


def run_time_density(run: xr.Dataset, speed_edges: np.ndarray, torque_edges: np.ndarray) -> dict:
    """Time a coupled run (``run.nc`` of ``mobilecosim simulate``) spends in each (speed, brake torque) cell.

    Speed and torque are cycle means (720 deg CA, :func:`mobilecosim.plots.cosim.cycle_mean`): the per-tick torque
    pulses with every firing. Ticks before the first full engine cycle have no cycle mean and are not counted.
    Returns the seconds per cell (n_speed_bins, n_torque_bins), the time counted and the time outside the cells.
    """
    from mobilecosim.errors import InputError
    from mobilecosim.plots.cosim import cycle_mean

    need = ("time_s", "speed_rpm", "engine_torque_Nm")
    missing = [v for v in need if v not in run.variables]
    if missing:
        raise InputError(f"not a run result (run.nc of `mobilecosim simulate`): {', '.join(missing)} missing")
    t = run.time_s.values
    h = np.diff(t, append=t[-1] + (t[-1] - t[-2] if t.size > 1 else 0.0))
    n = cycle_mean(run, "speed_rpm")
    T = cycle_mean(run, "engine_torque_Nm")
    ok = np.isfinite(n) & np.isfinite(T)
    sec, _, _ = np.histogram2d(n[ok], T[ok], bins=[speed_edges, torque_edges], weights=h[ok])
    counted = float(h[ok].sum())
    return {
        "seconds": sec,
        "speed_edges": speed_edges,
        "torque_edges": torque_edges,
        "time_counted_s": counted,
        "time_outside_s": counted - float(sec.sum()),
    }


MAP_FIGURE_SPEEDS = 240  # resampling of the map for the contours: speeds ...
MAP_FIGURE_TORQUES = 300  # ... x brake torques from 0 to above full load


def bsfc_on_torque_grid(ds: xr.Dataset, n_speeds: int = MAP_FIGURE_SPEEDS, n_torques: int = MAP_FIGURE_TORQUES):
    """BSFC [g/kWh] on a regular grid of speed [r/min] x brake torque [N m] from the map's nodes (speed x fuel
    fraction), for contours that neither leave holes nor draw nodes without brake power.

    At each speed node the fuel rate is interpolated linearly in brake torque between the nodes; below the lowest
    node it follows the Willans line through the two lowest nodes (fuel linear in brake torque at constant speed,
    tests/validation/test_engine_willans.py: the fast path's rule, :meth:`EngineMap.fraction_for_torque`); above
    full load it is undefined. Between speed nodes each fuel level's torque and fuel rate are linear in speed.
    BSFC = fuel rate / (T omega), T > 0. Returns (speeds, torques, bsfc (n_speeds, n_torques), lowest-node torque
    at ``speeds``).
    """
    n = ds.speed_rpm.values
    T = ds.torque_Nm.values
    fr = ds.fuel_rate_g_s.values
    t_fl = ds.full_load_torque_Nm.values
    tt = np.linspace(0.0, 1.08 * float(np.max(t_fl)), n_torques + 1)[1:]
    nn = np.linspace(n[0], n[-1], n_speeds)
    # each fuel level's torque and fuel rate, linear in speed between the speed nodes
    Tn = np.stack([np.interp(nn, n, T[:, j]) for j in range(T.shape[1])], axis=1)
    Fn = np.stack([np.interp(nn, n, fr[:, j]) for j in range(T.shape[1])], axis=1)
    fuel = np.empty((nn.size, tt.size))
    for k in range(nn.size):
        f = np.interp(tt, Tn[k], Fn[k])
        below = tt < Tn[k, 0]
        slope = (Fn[k, 1] - Fn[k, 0]) / (Tn[k, 1] - Tn[k, 0])
        f[below] = Fn[k, 0] + slope * (tt[below] - Tn[k, 0])
        f[tt > Tn[k, -1]] = np.nan
        fuel[k] = f
    power_kW = tt[None, :] * (nn[:, None] * RPM_RAD_S) / KW_W
    bsfc = np.where(np.isfinite(fuel) & (fuel > 0.0), fuel * 3600.0 / power_kW, np.nan)
    return nn, tt, bsfc, Tn[:, 0]


def engine_map_figure(
    ds: xr.Dataset, path, *, optima: dict | None = None, density: dict | None = None, run_label: str = ""
) -> Path:
    """Iso-BSFC contours [g/kWh] over engine speed [r/min] and brake torque [N m] (BMEP [bar] on the right axis),
    the full-load curve, lines of constant power [kW] and the least BSFC; ``optima``: {speed_rpm, torque_Nm}
    points
    (:func:`mobilecosim.studies.overlays.study_optimum_points`); ``density``: :func:`run_time_density`."""
    n = ds.speed_rpm.values
    T = ds.torque_Nm.values
    b = ds.bsfc_g_kWh.values
    t_fl = ds.full_load_torque_Nm.values
    fig, ax = plt.subplots(figsize=(9.0, 6.2))
    levels = bsfc_levels(float(np.nanmin(b)), float(np.nanmax(b)))
    cmap = plt.get_cmap("viridis_r")
    # one colour per band (the bands near the minimum are 5 g/kWh wide, those at part load 100)
    norm = BoundaryNorm(levels, ncolors=cmap.N, extend="max")
    gn, gt, gb = bsfc_on_torque_grid(ds)[:3]
    GX, GT = np.meshgrid(gn, gt, indexing="ij")
    cf = ax.contourf(GX, GT, gb, levels=levels, cmap=cmap, norm=norm, alpha=0.6, extend="max")
    cs = ax.contour(GX, GT, gb, levels=levels, colors="k", linewidths=0.6)
    ax.clabel(cs, fmt="%.0f", fontsize=7, inline_spacing=2)
    fig.colorbar(cf, ax=ax, pad=0.1, label="BSFC [g/kWh]")
    ax.plot(n, t_fl, "k-", lw=2.4, label="full load")
    low = T[:, 0]
    if np.any(low > 0.0):
        ax.plot(
            n,
            np.where(low > 0.0, low, np.nan),
            ":",
            color="0.15",
            lw=1.0,
            label=f"lowest map node ({float(ds.fuel_fraction.values[0]):.0%} fuel); below: Willans line",
        )
    # lines of constant power below the full-load curve
    nn = np.linspace(n[0], n[-1], 400)
    tfl = np.interp(nn, n, t_fl)
    t_lo = float(np.nanmin(T))
    p_max = float(np.nanmax(ds.full_load_power_kW.values))
    for p_kW in _power_levels_kW(p_max):
        tp = p_kW * KW_W / (nn * RPM_RAD_S)
        vis = (tp <= tfl) & (tp >= t_lo)
        if vis.sum() < 2:
            continue
        ax.plot(
            np.where(vis, nn, np.nan),
            np.where(vis, tp, np.nan),
            "--",
            color="0.35",
            lw=0.8,
            label="constant brake power" if p_kW == _power_levels_kW(p_max)[0] else None,
        )
        # label inside the axes, near the right end of the visible part of the line
        k = np.flatnonzero(vis)[-1]
        k = max(np.flatnonzero(vis)[0], k - nn.size // 25)
        ax.annotate(
            f"{p_kW:g} kW",
            (nn[k], tp[k]),
            fontsize=7,
            color="0.2",
            ha="right",
            va="bottom",
            xytext=(0, 1),
            textcoords="offset points",
        )
    a = ds.attrs
    ax.plot(
        [a["bsfc_min_speed_rpm"]],
        [a["bsfc_min_torque_Nm"]],
        "*",
        ms=15,
        color="C3",
        mec="k",
        label=f"least BSFC {a['bsfc_min_g_kWh']:.1f} g/kWh at {a['bsfc_min_speed_rpm']:.0f} r/min, "
        f"{a['bsfc_min_torque_Nm']:.0f} N m",
    )
    if density is not None and density["seconds"].sum() > 0:
        sec = density["seconds"]
        share = np.ma.masked_equal(100.0 * sec / density["time_counted_s"], 0.0)
        # log scale: a run dwells for seconds at its working points and passes others in milliseconds; the
        # colour map starts at a visible red so that short transits do not look like holes in the map
        reds = ListedColormap(plt.get_cmap("Reds")(np.linspace(0.3, 1.0, 256)))
        norm = LogNorm(vmin=max(float(share.min()), 1e-3), vmax=float(share.max()))
        pm = ax.pcolormesh(
            density["speed_edges"],
            density["torque_edges"],
            share.T,
            cmap=reds,
            norm=norm,
            alpha=0.9,
            shading="flat",
            zorder=3,
        )
        fig.colorbar(pm, ax=ax, pad=0.13, label="share of run time [%]")
        ax.plot(
            [],
            [],
            "s",
            color="C3",
            alpha=0.6,
            label=f"run: time at each point ({DENSITY_SPEED_BIN_RPM:g} r/min x {DENSITY_TORQUE_BIN_NM:g} N m "
            f"cells, cycle means)",
        )
    if optima is not None and optima["speed_rpm"].size:
        ax.plot(
            optima["speed_rpm"],
            optima["engine_torque_Nm"],
            "o",
            ms=4.5,
            mfc="w",
            mec="C1",
            mew=1.2,
            zorder=4,
            label=f"steady study: engine at the fuel-optimal speed ({optima['speed_rpm'].size} working points)",
        )
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("brake torque [N m]")
    vd = float(a["displacement_m3"])
    sec_ax = ax.secondary_yaxis(
        "right", functions=(lambda t: t * FOUR_PI / vd / BAR_PA, lambda p: p * BAR_PA * vd / FOUR_PI)
    )
    sec_ax.set_ylabel("BMEP [bar]")
    ax.set_xlim(n[0], n[-1])
    ax.set_ylim(max(0.0, t_lo), 1.08 * float(np.max(t_fl)))
    ax.grid(alpha=0.25)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2)
    ax.set_title(
        "Engine fuel map: BSFC [g/kWh], crank-angle model at the calibrated MBT timing\n" + source_line(a, run_label),
        fontsize=9.5,
    )
    return save_png(fig, path)
