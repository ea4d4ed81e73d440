"""Engine figures (PNG): full-load power/torque and BSFC vs speed with the data-sheet points (paper Figs. 1, 2, 7),
torque vs SOI at several speeds (Fig. 5), SOI vs speed (Fig. 6), cylinder pressure and heat-release rate vs crank
angle. Every file is written atomically (temporary file + rename)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mobilecosim.engine import kernel as K
from mobilecosim.plots._common import save_png as _save
from mobilecosim.plots._common import source_line
from mobilecosim.units import BAR_PA


def soi_sweep_speeds_rpm(ds) -> tuple[float, ...]:
    """Speeds of the torque-vs-SOI figure: low end of the full-load curve, maximum torque, midway, rated
    (1000, 1400, 1800, 2200 r/min for the paper's engine)."""
    mid = 0.5 * (ds.max_torque_speed_rpm + ds.rated_speed_rpm)
    return tuple(
        float(round(x, -1)) for x in (ds.full_load_speed_min_rpm, ds.max_torque_speed_rpm, mid, ds.rated_speed_rpm)
    )


SOI_SWEEP_DEG = tuple(float(x) for x in np.arange(0.0, 26.0, 2.0))
SOI_SWEEP_STEP_DEG = 2.0
SOI_SWEEP_MARGIN_DEG = 4.0  # the sweep reaches this far beyond the earliest and the latest calibrated MBT


def soi_sweep_deg(mbt_deg) -> tuple[float, ...]:
    """SOI values of the torque-vs-SOI figure [deg BTDC]: the paper's 0-24 deg, widened in steps of
    SOI_SWEEP_STEP_DEG so that every calibrated MBT in ``mbt_deg`` lies inside it with SOI_SWEEP_MARGIN_DEG on
    both sides (an MBT after TDC or beyond 24 deg would otherwise leave its star off the curve)."""
    st = SOI_SWEEP_STEP_DEG
    lo = min(SOI_SWEEP_DEG[0], st * np.floor((min(mbt_deg) - SOI_SWEEP_MARGIN_DEG) / st))
    hi = max(SOI_SWEEP_DEG[-1], st * np.ceil((max(mbt_deg) + SOI_SWEEP_MARGIN_DEG) / st))
    return tuple(float(x) for x in np.arange(lo, hi + 0.5 * st, st))


def write_engine_figures(engine, out_dir, full_load=None, datasheet=None) -> list[Path]:
    """Write the engine figures into ``out_dir``; ``full_load`` = results of ``engine.full_load()`` (run if None);
    ``datasheet``: the engine's data sheet (default: the shipped sheet of the engine set's name)."""
    if datasheet is None:
        from mobilecosim.engine.datasheet import load_datasheet

        datasheet = load_datasheet(engine.params.name)
    ds = datasheet
    curve = ds.full_load_curve()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    pts = full_load if full_load is not None else engine.full_load()
    who = source_line({"engine_set": engine.params.name})

    def title(ax, first: str) -> None:
        ax.set_title(f"{first}\n{who}; crank-angle model", fontsize=9.5)

    n = np.array([p.speed_rpm for p in pts])
    tq = np.array([p.torque_Nm for p in pts])
    pw = np.array([p.power_kW for p in pts])
    bsfc = np.array([p.bsfc_g_kWh for p in pts])
    files = []

    # power and torque vs speed (Figs. 1, 7)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(n, tq, "b-o", ms=3, label="model torque")
    ax.plot(n, curve.torque_Nm(n), "b--", lw=0.8, label="full-load curve through data sheet")
    ax.plot([p[0] for p in curve.points], [p[1] for p in curve.points], "ks", label=f"data sheet ({ds.name})")
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("brake torque [N m]", color="b")
    ax2 = ax.twinx()
    ax2.plot(n, pw, "r-o", ms=3, label="model power")
    ax2.plot([ds.rated_speed_rpm], [ds.rated_power_kW], "k^", label="data sheet rated power")
    ax2.set_ylabel("brake power [kW]", color="r")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower center", fontsize=8)
    title(ax, "Full load: torque and power")
    ax.grid(alpha=0.3)
    files.append(_save(fig, out / "engine_power_torque.png"))
    plt.close(fig)

    # BSFC vs speed (Fig. 2)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(n, bsfc, "g-o", ms=3, label="model")
    ax.plot([ds.rated_speed_rpm], [ds.bsfc_rated_g_kWh], "ks", label=f"data sheet ({ds.name})")
    if ds.bsfc_points_rpm_g_kWh:
        ax.plot(
            [p[0] for p in ds.bsfc_points_rpm_g_kWh],
            [p[1] for p in ds.bsfc_points_rpm_g_kWh],
            "kx",
            label="data sheet BSFC points",
        )
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("BSFC [g/kWh]")
    title(ax, "Full load: brake specific fuel consumption")
    ax.grid(alpha=0.3)
    ax.legend()
    files.append(_save(fig, out / "engine_bsfc.png"))
    plt.close(fig)

    # torque vs SOI at several speeds (Fig. 5)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    sweep_speeds = soi_sweep_speeds_rpm(ds)
    sweep = soi_sweep_deg([engine.mbt_soi_deg(sp) for sp in sweep_speeds])
    for sp in sweep_speeds:
        f = engine.full_load_fuel_mg(sp)
        st = None
        t_soi = []
        for soi in sweep:
            r = engine.run_point(sp, f, soi, state=st)
            st = r.state
            t_soi.append(r.torque_Nm)
        (line,) = ax.plot(sweep, t_soi, "-o", ms=3, label=f"{sp:.0f} r/min")
        s_mbt = engine.mbt_soi_deg(sp)
        ax.plot([s_mbt], [engine.run_point(sp, f, s_mbt, state=st).torque_Nm], "*", ms=10, color=line.get_color())
    ax.set_xlabel("start of injection [deg BTDC]")
    ax.set_ylabel("brake torque [N m]")
    title(ax, "Torque vs SOI at full-load fuel (stars: calibrated MBT)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    files.append(_save(fig, out / "engine_torque_vs_soi.png"))
    plt.close(fig)

    # SOI vs speed (Fig. 6)
    q = engine.params
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(q.table_speed_rpm, q.mbt_soi_deg_btdc, "m-o", ms=3, label="calibrated MBT SOI")
    ax.plot([ds.rated_speed_rpm], [ds.soi_rated_deg_btdc], "ks", label=f"data sheet ({ds.name})")
    ax.set_xlabel("engine speed [r/min]")
    ax.set_ylabel("start of injection [deg BTDC]")
    title(ax, "Start of injection vs speed")
    ax.grid(alpha=0.3)
    ax.legend()
    files.append(_save(fig, out / "engine_soi_vs_speed.png"))
    plt.close(fig)

    # cylinder pressure and heat-release rate vs crank angle
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
    for sp in (ds.max_torque_speed_rpm, ds.rated_speed_rpm):
        r = engine.run_point(sp, engine.full_load_fuel_mg(sp), trace=True)
        tr = r.trace
        ang = np.degrees(tr[:, K.TR_ANGLE])
        ang = np.where(ang >= 360.0, ang - 720.0, ang)
        o = np.argsort(ang)
        dth = r.ca_step_deg
        ax1.plot(ang[o], tr[o, K.TR_P] / BAR_PA, label=f"{sp:.0f} r/min, {r.fuel_mg_per_cycle:.1f} mg")
        ax2.plot(ang[o], tr[o, K.TR_HRR] / dth, label=f"{sp:.0f} r/min")
    ax1.set_ylabel("cylinder pressure [bar]")
    title(ax1, "Cylinder 1 at full load")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    ax2.set_ylabel("heat-release rate [J/deg]")
    ax2.set_xlabel("crank angle [deg after firing TDC]")
    ax2.set_xlim(-60, 120)
    ax2.grid(alpha=0.3)
    ax1.set_xlim(-180, 180)
    files.append(_save(fig, out / "engine_pressure_hrr.png"))
    plt.close(fig)
    return files


def part_load_figure(curves, out_dir, engine_set: str | None = None, filename: str = "engine_bsfc_vs_load.png") -> Path:
    """BSFC against load at fixed speeds (top) and the two efficiencies that make its shape (bottom):
    indicated efficiency and mechanical efficiency (brake / net indicated work). ``curves`` from
    :func:`mobilecosim.engine.part_load.part_load`; ``engine_set``: its name, for the title; written as
    ``out_dir/filename``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 7.5), sharex=True)
    ax3 = ax2.twinx()
    for c in curves:
        ld = 100.0 * c.load
        b = c.bsfc_g_kWh
        ok = np.isfinite(b) & (ld >= 20.0)
        s = c.summary()
        (line,) = ax1.plot(
            ld[ok],
            b[ok],
            "-o",
            ms=3,
            label=f"{c.speed_rpm:.0f} r/min: min {s['min_bsfc_g_kWh']:.1f} at {100 * s['load_at_min']:.0f} %,"
            f" +{s['rise_to_full_load_pct']:.2f} % to full load",
        )
        ax1.plot([100.0 * s["load_at_min"]], [s["min_bsfc_g_kWh"]], "*", ms=11, color=line.get_color())
        rows = c.rows()
        eta_i = np.array([r["indicated_efficiency"] for r in rows])
        eta_m = np.array([r["mechanical_efficiency"] or np.nan for r in rows])
        ax2.plot(ld[ok], eta_i[ok], "-", color=line.get_color(), label=f"indicated, {c.speed_rpm:.0f} r/min")
        ax3.plot(ld[ok], eta_m[ok], "--", color=line.get_color(), label=f"mechanical, {c.speed_rpm:.0f} r/min")
    ax1.set_ylabel("BSFC [g/kWh]")
    ax1.set_title(
        "Load characteristic (stars: minimum BSFC)"
        + (f"\n{source_line({'engine_set': engine_set})}; crank-angle model" if engine_set else ""),
        fontsize=9.5,
    )
    ax1.set_ylim(top=min(ax1.get_ylim()[1], 330.0))
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    ax2.set_xlabel("load = brake torque / full-load torque [%]")
    ax2.set_ylabel("indicated efficiency (solid) [-]")
    ax3.set_ylabel("mechanical efficiency (dashed) [-]")
    ax2.grid(alpha=0.3)
    h2, l2 = ax2.get_legend_handles_labels()
    h3, l3 = ax3.get_legend_handles_labels()
    ax2.legend(h2 + h3, l2 + l3, fontsize=7, ncol=2, loc="lower right")
    path = _save(fig, Path(out_dir) / filename)
    plt.close(fig)
    return path
