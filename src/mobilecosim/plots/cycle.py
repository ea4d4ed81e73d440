"""Figures of the cycle study: traces overlaid per strategy, fuel per cycle against cycle time (Pareto set), and
the energy account as stacked bars.

The figures know nothing of the cycle package (which calls them): the caller gives how a strategy spec is labelled
(``label``, e.g. :func:`mobilecosim.cycles.strategies.short_label`) and the energy account's terms in the order of
the chain (``chain_terms``)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mobilecosim.plots._common import save_png  # noqa: E402

# a missed volume below what the label's two decimals show is not written on the point [l]
MISSED_LABEL_L = 0.005


def _title(summary: dict, what: str) -> str:
    return f"{what}\nmachine '{summary['machine']}', cycle '{summary['cycle']}', anti-stall {summary['anti_stall']}"


def traces_figure(runs: list[dict], path, summary: dict, *, label=str) -> Path:
    """Speed (and its target), LS pressure, delivered and demanded flow, fuel rate against time, one colour per
    strategy (``label``: a strategy spec -> its legend text); a fifth panel with the under-speed displacement cut
    when it acted in any run."""
    cut = any("underspeed_cut_1" in r["traces"] and float(r["traces"]["underspeed_cut_1"].max()) > 0.0 for r in runs)
    fig, axes = plt.subplots(5 if cut else 4, 1, figsize=(11, 12 if cut else 10), sharex=True)
    for i, r in enumerate(runs):
        tr, lab, c = r["traces"], label(r["summary"]["strategy"]), f"C{i % 10}"
        t = tr.time_s.values
        axes[0].plot(t, tr.speed_rpm.values, color=c, lw=1.0, label=lab)
        axes[0].plot(t, tr.target_speed_rpm.values, color=c, lw=0.7, ls="--")
        axes[1].plot(t, tr.p_delivery_bar.values, color=c, lw=0.8)
        axes[1].plot(t, tr.p_load_bar.values, color=c, lw=0.6, ls=":")
        axes[2].plot(t, tr.flow_l_min.values, color=c, lw=0.8)
        axes[2].plot(t, tr.demand_flow_l_min.values, color=c, lw=0.6, ls="--")
        # fuel rate averaged over 0.1 s (the per-tick rate pulses with the injections)
        n = max(1, int(round(0.1 / max(float(t[1] - t[0]) if t.size > 1 else 0.1, 1e-9))))
        f = np.convolve(tr.fuel_rate_g_s.values, np.ones(n) / n, mode="same")
        axes[3].plot(t, f, color=c, lw=0.8)
        if cut and "underspeed_cut_1" in tr:
            axes[4].plot(t, tr.underspeed_cut_1.values, color=c, lw=0.8)
    axes[0].set_ylabel("speed [r/min]\n(dashed: target)")
    axes[1].set_ylabel("pressure [bar]\n(delivery; dotted: load)")
    axes[2].set_ylabel("flow [l/min]\n(delivered; dashed: demand)")
    axes[3].set_ylabel("fuel rate [g/s]\n(0.1 s mean)")
    if cut:
        axes[4].set_ylabel("under-speed cut [1]\n(of full displacement)")
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(_title(summary, "traces per strategy"), fontsize=9)
    return save_png(fig, path)


def tradeoff_figure(summary: dict, path, *, label=str) -> Path:
    """Fuel per cycle against cycle time, one point per run, labelled with the volume it did not deliver where it
    missed any; the Pareto set (no run better in fuel, time and missed volume,
    :func:`mobilecosim.cycles.study.pareto_mask`) marked and joined; runs that did not complete drawn hollow
    (``label``: a strategy spec -> its annotation); with ``summary['bound']`` the optimal front and the bound."""
    rows = summary["table"]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    for i, r in enumerate(rows):
        ok = r["completed"]
        ax.scatter(
            r["cycle_time_s"],
            r["fuel_g_per_cycle"],
            s=70 if r["pareto"] else 35,
            facecolors=f"C{i % 10}" if ok else "none",
            edgecolors=f"C{i % 10}",
            marker="D" if r["pareto"] else "o",
            zorder=3,
        )
    # runs that land on the same point (e.g. auto-idle on a cycle without idle periods equals constant speed) get
    # one label joining their names instead of overprinted text
    labels: dict[tuple[float, float], list[str]] = {}
    for r in rows:
        missed = r.get("volume_missed_l") or 0.0
        name = label(r["strategy"]) + (f" (missed {missed:.2f} l)" if missed >= MISSED_LABEL_L else "")
        labels.setdefault((r["cycle_time_s"], r["fuel_g_per_cycle"]), []).append(name)
    for (t_s, fuel_g), names in labels.items():
        ax.annotate(" = ".join(names), (t_s, fuel_g), fontsize=7, xytext=(4, 4), textcoords="offset points")
    par = sorted((r["cycle_time_s"], r["fuel_g_per_cycle"]) for r in rows if r["pareto"])
    if par:
        ax.plot(*zip(*par), color="k", lw=0.8, ls="--", label="Pareto set over fuel, time and missed volume (diamonds)")
    b = summary.get("bound")
    if b and b.get("front"):
        # the optimal front, carried to the coupled model as the table's gaps are (docs/cycles.md, "The bound")
        kf = b["cosim_equivalent_fuel_g_per_cycle"] / b["fuel_g_per_cycle"]
        kt = b["cosim_equivalent_cycle_time_s"] / b["cycle_time_s"]
        pts = sorted((p["cycle_time_s"] * kt, p["fuel_g_per_cycle"] * kf) for p in b["front"])
        ax.plot(*zip(*pts), color="C3", lw=1.2, marker=".", label="optimal front (bound, carried to the coupled model)")
        ax.scatter(
            [b["cosim_equivalent_cycle_time_s"]],
            [b["cosim_equivalent_fuel_g_per_cycle"]],
            marker="*",
            s=140,
            color="C3",
            zorder=4,
            label="bound at the reference's cycle time",
        )
    if par or (b and b.get("front")):
        ax.legend(fontsize=8)
    ax.set_xlabel("cycle time [s]")
    ax.set_ylabel("fuel per cycle [g]")
    ax.grid(alpha=0.3)
    ax.set_title(_title(summary, "fuel against productivity"), fontsize=9)
    return save_png(fig, path)


def energy_figure(ds, path, summary: dict, *, chain_terms, label=str) -> Path:
    """The energy account per run as stacked bars [kJ]: engine losses by kind, shaft and pump losses, margin loss
    (``chain_terms``, in that order), compensator throttling per section (hatched) and load work per section; the
    fuel energy as a marker (``label``: a strategy spec -> its tick text)."""
    terms = [str(t) for t in ds.term.values]
    order = [t for t in chain_terms if t in terms]
    order += sorted(t for t in terms if t.startswith("compensator_"))
    order += sorted(t for t in terms if t.startswith("load_"))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.4 * ds.sizes["run"] + 3), 6))
    x = np.arange(ds.sizes["run"])
    cmap = plt.get_cmap("tab20")
    bottom_pos = np.zeros(x.size)
    bottom_neg = np.zeros(x.size)
    for j, t in enumerate(order):
        v = ds.energy_J.sel(term=t).values / 1e3
        pos = np.where(v > 0, v, 0.0)
        neg = np.where(v < 0, v, 0.0)
        hatch = "//" if t.startswith("compensator_") else None
        ax.bar(
            x,
            pos,
            bottom=bottom_pos,
            color=cmap(j % 20),
            label=t.replace("_", " "),
            hatch=hatch,
            edgecolor="white",
            lw=0.3,
        )
        ax.bar(x, neg, bottom=bottom_neg, color=cmap(j % 20), hatch=hatch, edgecolor="white", lw=0.3)
        bottom_pos += pos
        bottom_neg += neg
    ax.scatter(
        x, ds.energy_J.sel(term="fuel").values / 1e3, marker="_", s=600, color="k", zorder=4, label="fuel energy"
    )
    ax.set_xticks(x, [label(str(s)) for s in ds.strategy.values], rotation=20, ha="right", fontsize=7)
    ax.set_ylabel("energy over the run [kJ]")
    ax.legend(fontsize=6, ncol=2, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(_title(summary, "energy account from fuel to load work"), fontsize=9)
    return save_png(fig, path)
