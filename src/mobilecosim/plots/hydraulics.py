"""Figures of the hydraulic model: normalised overall-efficiency maps (paper Figs. 11-12), the p_act surface with
its data (Fig. 10) and step-test time histories. Every figure is written atomically (temp file + rename)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from mobilecosim.units import BAR_PA, L_MIN_M3_S


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path


def efficiency_maps_figure(maps: dict, path) -> Path:
    """Contours of eta_g/eta_g,max over delivery pressure [bar] and speed [r/min], one panel per displacement
    fraction (dict from :func:`mobilecosim.hydraulics.pump.efficiency_maps`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    eg_max = max(float(d["eta_g"].max()) for d in maps.values())
    fig, axes = plt.subplots(1, len(maps), figsize=(6 * len(maps), 4.5), squeeze=False)
    for ax, (x, d) in zip(axes[0], sorted(maps.items())):
        z = d["eta_g"] / eg_max
        cs = ax.contourf(d["speed_rpm"], d["p_bar"], z, levels=np.linspace(0.5, 1.0, 11), cmap="viridis",
                         extend="min")
        ax.contour(d["speed_rpm"], d["p_bar"], z, levels=np.linspace(0.5, 1.0, 11), colors="k", linewidths=0.4)
        ax.set_title(f"eta_g / eta_g,max at alpha/alpha_max = {x:g}")
        ax.set_xlabel("speed [r/min]")
        ax.set_ylabel("delivery pressure [bar]")
        fig.colorbar(cs, ax=ax)
    fig.suptitle(f"Pump overall efficiency, normalised by eta_g,max = {eg_max:.3f} (loss model)")
    return _save(fig, path)


def pact_surface_figure(fit, data, path, alpha_max_rad: float) -> Path:
    """p_act surface (lines: fit) and its data (markers) vs delivery pressure, per speed and displacement."""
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
            ax.plot(pp / BAR_PA, fit(pp, a, sp) / BAR_PA, "-", color=col, lw=1,
                    label=f"alpha/alpha_max={a:.2f}")
        ax.set_title(f"{sp:.0f} r/min")
        ax.set_xlabel("p_D [bar]")
    axes[0][0].set_ylabel("p_act [bar]")
    axes[0][-1].legend(fontsize=6)
    fig.suptitle(f"Actuator pressure p_act(p_D, alpha, n): fit (lines) to piston-model data (markers); "
                 f"rms {fit.rms_residual_Pa / BAR_PA:.2f} bar, max {fit.max_residual_Pa / BAR_PA:.2f} bar")
    return _save(fig, path)


def step_test_figure(result: dict, path) -> Path:
    """Time histories of the step test: pressures, swash angle and flows, fixed-step run vs reference."""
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
    ax[1].set_ylabel("actuator [bar]")
    ax[1].legend(fontsize=7)
    ax[2].plot(t, A[:, K.AUX_XD], label="alpha/alpha_max")
    ax[2].plot(t, Ar[:, K.AUX_XD], "k--", lw=0.7)
    ax[2].set_ylabel("displacement [-]")
    ax[3].plot(t, A[:, K.AUX_Q_VALVE] / L_MIN_M3_S, label="valve flow")
    ax[3].plot(t, A[:, K.AUX_Q_PUMP] / L_MIN_M3_S, label="pump flow")
    ax[3].plot(t, Ar[:, K.AUX_Q_VALVE] / L_MIN_M3_S, "k--", lw=0.7)
    ax[3].set_ylabel("flow [l/min]")
    ax[3].set_xlabel("time [s]")
    ax[3].legend(fontsize=7)
    fig.suptitle(f"Step test, {result['method']} dt={result['dt_s']:g} s: max pressure error "
                 f"{result['max_pressure_error_bar']:.3f} bar, flow error {result['max_flow_error_pct']:.3f} %")
    return _save(fig, path)
