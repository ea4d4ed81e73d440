"""Figures of the hydraulic model: normalised overall-efficiency maps (paper Figs. 11-12), the p_act surface with
its data (Fig. 10) and step-test time histories. Every figure is written atomically (temp file + rename)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mobilecosim.plots._common import save_png, source_line
from mobilecosim.units import BAR_PA, L_MIN_M3_S


def _save(fig, path) -> Path:
    return save_png(fig, path)


def circuit_attrs(circuit) -> dict:
    """Parameter-set names of a :class:`~mobilecosim.hydraulics.circuit.Circuit` (for figure titles)."""
    return {"pump_set": circuit.pump.name, "circuit_set": circuit.circuit.name, "fluid_set": circuit.fluid.name}


def eta_levels(z_max: float) -> list[float]:
    """Contour levels of eta_g/eta_g,max: 0.05 apart from 0.5 to 0.8, 0.02 to 0.9, 0.01 to 0.97 and 0.005 above,
    so that the peak region of each map (full stroke spans about 0.7-1.0) shows its shape; up to ``z_max``."""
    # in thousandths, so that the ranges join without duplicates or rounding noise
    th = list(range(500, 800, 50)) + list(range(800, 900, 20)) + list(range(900, 970, 10)) + list(range(970, 1001, 5))
    lv = [v / 1000.0 for v in th]
    return [v for v in lv if v <= z_max + 1e-12] or lv[:2]


def efficiency_maps_figure(
    maps: dict,
    path,
    *,
    points: dict | None = None,
    displacement_max_m3_rev: float | None = None,
    attrs: dict | None = None,
    run_label: str = "",
) -> Path:
    """Contours of eta_g/eta_g,max over speed [r/min] and delivery pressure [bar], one panel per displacement
    fraction (dict from :func:`mobilecosim.hydraulics.pump.efficiency_maps`), each panel's peak marked.

    ``points``: working points of a steady study at their optimal speed
    (:func:`mobilecosim.studies.overlays.study_optimum_points`), drawn on every panel; filled on the panel whose
    displacement is nearest to the point's flow / full-stroke theoretical flow (needs ``displacement_max_m3_rev``).
    ``attrs``: parameter-set names (or ``machine``) for the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm

    eg_max = max(float(d["eta_g"].max()) for d in maps.values())
    fracs = sorted(maps)
    fig, axes = plt.subplots(1, len(maps), figsize=(6 * len(maps), 4.9), squeeze=False)
    cmap = plt.get_cmap("viridis")
    x_pt = None
    if points is not None and points["speed_rpm"].size and displacement_max_m3_rev:
        q_th_full = displacement_max_m3_rev * points["speed_rpm"] / 60.0 / L_MIN_M3_S
        x_pt = points["delivered_flow_l_min"] / q_th_full
    for ax, x in zip(axes[0], fracs):
        d = maps[x]
        z = d["eta_g"] / eg_max
        lv = eta_levels(float(z.max()))
        # filled bands: the contour levels, closed below at 0 and above just over 1 (z <= 1 by construction)
        bounds = ([0.0] if z.min() < lv[0] else []) + lv + [1.0 + 1e-9]
        cs = ax.contourf(d["speed_rpm"], d["p_bar"], z, levels=bounds, cmap=cmap, norm=BoundaryNorm(bounds, cmap.N))
        cl = ax.contour(d["speed_rpm"], d["p_bar"], z, levels=lv, colors="k", linewidths=0.4)
        ax.clabel(cl, fmt=lambda v: f"{v:.3g}", fontsize=6.5, inline_spacing=2)
        k = np.unravel_index(np.argmax(z), z.shape)
        ax.plot(
            d["speed_rpm"][k],
            d["p_bar"][k],
            "*",
            ms=13,
            color="C3",
            mec="k",
            label=f"peak {z[k]:.3f} at {d['speed_rpm'][k]:.0f} r/min, {d['p_bar'][k]:.0f} bar",
        )
        if x_pt is not None:
            near = np.array([min(fracs, key=lambda f: abs(f - xp)) == x for xp in x_pt])
            ax.plot(
                points["speed_rpm"][~near],
                points["p_delivery_bar"][~near],
                "o",
                ms=3.5,
                mfc="none",
                mec="0.4",
                mew=0.8,
                label="study working points (other displacement)",
            )
            ax.plot(
                points["speed_rpm"][near],
                points["p_delivery_bar"][near],
                "o",
                ms=4.5,
                mfc="w",
                mec="k",
                mew=0.9,
                label=f"study working points, flow/full-stroke flow nearest {x:g}",
            )
        elif points is not None and points["speed_rpm"].size:
            ax.plot(
                points["speed_rpm"],
                points["p_delivery_bar"],
                "o",
                ms=4,
                mfc="w",
                mec="k",
                label="study working points at the optimal speed",
            )
        ax.set_xlim(float(d["speed_rpm"].min()), float(d["speed_rpm"].max()))
        ax.set_ylim(float(d["p_bar"].min()), float(d["p_bar"].max()))  # the map's range (points beyond: clipped)
        ax.set_title(f"displacement alpha/alpha_max = {x:g}", fontsize=10)
        ax.set_xlabel("pump speed [r/min]")
        ax.set_ylabel("delivery pressure [bar]")
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1)
        fig.colorbar(cs, ax=ax, label="eta_g / eta_g,max [-]")
    fig.suptitle(
        f"Pump overall efficiency eta_g normalised by eta_g,max = {eg_max:.3f} (loss model)\n"
        + source_line(attrs or {}, run_label),
        fontsize=10,
        y=1.06,
    )
    return _save(fig, path)


def pact_surface_figure(fit, data, path, alpha_max_rad: float, attrs: dict | None = None) -> Path:
    """p_act surface (lines: fit) and its data (markers) vs delivery pressure, per speed and displacement;
    ``attrs``: parameter-set names for the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pD, af, n, pa = data
    speeds = np.unique(n)
    fig, axes = plt.subplots(1, len(speeds), figsize=(4 * len(speeds), 4), sharey=True, squeeze=False)
    cmap = plt.get_cmap("plasma")
    afs = np.unique(af)
    for ax, sp in zip(axes[0], speeds):
        for k, a in enumerate(afs):
            m = (n == sp) & (af == a)
            col = cmap(k / max(1, len(afs) - 1))
            ax.plot(pD[m] / BAR_PA, pa[m] / BAR_PA, "o", color=col, ms=3)
            pp = np.linspace(pD.min(), pD.max(), 50)
            ax.plot(pp / BAR_PA, fit(pp, a, sp) / BAR_PA, "-", color=col, lw=1, label=f"alpha/alpha_max={a:.2f}")
        ax.set_title(f"{sp:.0f} r/min")
        ax.set_xlabel("delivery pressure p_D [bar]")
    axes[0][0].set_ylabel("actuator pressure p_act [bar]")
    axes[0][-1].legend(fontsize=6)
    fig.suptitle(
        f"Actuator pressure p_act(p_D, alpha, n): fit (lines) to piston-model data (markers); "
        f"rms {fit.rms_residual_Pa / BAR_PA:.2f} bar, max {fit.max_residual_Pa / BAR_PA:.2f} bar\n"
        + source_line(attrs or {}, "barrel-torque surface of the pump set (Eq. 3)"),
        fontsize=10,
    )
    return _save(fig, path)


def step_test_figure(result: dict, path, attrs: dict | None = None) -> Path:
    """Time histories of the step test: pressures, swash angle and flows, fixed-step run vs reference;
    ``attrs``: parameter-set names for the title (default: the shipped sets, which `hydraulics step-test` runs)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mobilecosim.hydraulics import kernel as K

    t, X, A, Xr, Ar = (result[k] for k in ("_t", "_X", "_A", "_Xr", "_Ar"))
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    for i, name in zip((K.X_PD, K.X_PL, K.X_PLS), ("p_D", "p_L", "p_LS")):
        ax[0].plot(t, X[:, i] / BAR_PA, label=f"{name} ({result['method']})")
        ax[0].plot(t, Xr[:, i] / BAR_PA, "k--", lw=0.7)
    ax[0].set_ylabel("pressure [bar]")
    ax[0].legend(fontsize=7)
    ax[1].plot(t, X[:, K.X_PACT] / BAR_PA, label="p_act")
    ax[1].plot(t, Xr[:, K.X_PACT] / BAR_PA, "k--", lw=0.7, label="reference (Radau)")
    ax[1].set_ylabel("actuator pressure [bar]")
    ax[1].legend(fontsize=7)
    ax[2].plot(t, A[:, K.AUX_XD], label="alpha/alpha_max")
    ax[2].plot(t, Ar[:, K.AUX_XD], "k--", lw=0.7)
    ax[2].set_ylabel("displacement alpha/alpha_max [-]")
    ax[3].plot(t, A[:, K.AUX_Q_VALVE] / L_MIN_M3_S, label="valve flow")
    ax[3].plot(t, A[:, K.AUX_Q_PUMP] / L_MIN_M3_S, label="pump flow")
    ax[3].plot(t, Ar[:, K.AUX_Q_VALVE] / L_MIN_M3_S, "k--", lw=0.7)
    ax[3].set_ylabel("flow [l/min]")
    ax[3].set_xlabel("time [s]")
    ax[3].legend(fontsize=7)
    if attrs is None:
        from mobilecosim.hydraulics.circuit import Circuit

        attrs = circuit_attrs(Circuit.from_sets())
    fig.suptitle(
        f"Step test, {result['method']} dt={result['dt_s']:g} s: max pressure error "
        f"{result['max_pressure_error_bar']:.3f} bar, flow error {result['max_flow_error_pct']:.3f} %\n"
        + source_line(attrs, "load +80 bar, valve halved, load -120 bar; dashed: Radau reference"),
        fontsize=10,
    )
    return _save(fig, path)
