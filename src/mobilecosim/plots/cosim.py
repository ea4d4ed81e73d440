"""Time-history figures of a coupled run.

Drawn on matplotlib's Agg canvas directly (:func:`~mobilecosim.plots._common.new_figure`, no pyplot). The run figure
is the one figure of ``simulate``, a short command, and is drawn once: laid out by ``tight_layout`` without leaving
a layout engine on the figure (with one, ``savefig`` draws the figure twice) and written at the figure's own size
(no ``bbox_inches="tight"``, another layout pass), its title wrapped to the figure's width; its PNG is compressed at
zlib level 1 (lossless, about 20 % larger, half the encoding time). Each trace is drawn with every tick (a 0.85 s
run has 425 ticks, a 10 s run 5000: the drawing time is set by the texts, not the lines).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.control.tuning import angle_window_mean
from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.plots._common import fit_suptitle, new_figure, save_png, source_line, tight_layout_once
from mobilecosim.units import RPM_RAD_S

RUN_FIGURE_DPI = 110
"""Resolution of the run figure [dots per inch]: 11 in x 8.5 in at 1210 x 935 pixels."""


def cycle_mean(ds: xr.Dataset, var: str) -> np.ndarray:
    """Mean of ``var`` over the last engine cycle (720 deg CA of shaft travel) at every tick, to show trends under
    the firing ripple; NaN (not drawn) until the shaft has turned one full engine cycle, where a trailing mean
    would average over less than a cycle (at the first tick it is the raw firing torque of one tick)."""
    t, omega = ds.time_s.values, ds.speed_rpm.values * RPM_RAD_S
    mean = angle_window_mean(t, ds[var].values, omega, FOUR_PI)
    h = np.diff(t, append=t[-1] + (t[-1] - t[-2] if t.size > 1 else 1.0))
    turned = np.cumsum(omega * h)  # shaft angle at the end of each tick [rad]
    # a relative tolerance on the comparison: the angle is a float sum of many ticks
    return np.where(turned >= FOUR_PI * (1.0 - 1e-9), mean, np.nan)


def run_figure(ds: xr.Dataset, path: Path, title: str = "") -> Path:
    """Six panels: speed, torques, fuel rate, pressures, flow, swash fraction. Thin: per tick; thick: cycle mean
    (from the end of the first engine cycle on). ``title``: the run (scenario name and description); the machine
    (or its parameter sets) is added from ``ds.attrs``."""
    t = ds.time_s.values
    fig = new_figure((11, 8.5), dpi=RUN_FIGURE_DPI)
    ax = fig.subplots(3, 2, sharex=True)
    a = ax[0, 0]
    a.plot(t, ds.speed_rpm, lw=0.4, color="C0", alpha=0.5, label="shaft (per tick)")
    a.plot(t, cycle_mean(ds, "speed_rpm"), color="C0", label="cycle mean")
    a.plot(t, ds.target_speed_rpm, "--", color="k", lw=1, label="target")
    a.set_ylabel("speed [r/min]")
    a.legend(fontsize=7)
    a = ax[0, 1]
    a.plot(t, cycle_mean(ds, "engine_torque_Nm"), label="engine (cycle mean)")
    a.plot(t, cycle_mean(ds, "pump_torque_Nm"), label="pump")
    if np.any(ds.external_torque_Nm.values != 0):
        a.plot(t, ds.external_torque_Nm, label="external")
    a.set_ylabel("torque [N m]")
    a.legend(fontsize=7)
    a = ax[1, 0]
    a.plot(t, cycle_mean(ds, "fuel_rate_g_s"), label="fuel rate (cycle mean)")
    a.set_ylabel("fuel mass flow [g/s]")
    a2 = a.twinx()
    a2.plot(t, ds.rack_1, color="C3", lw=0.6)
    a2.set_ylabel("rack (governor output) [-]", color="C3")
    if "p_delivery_bar" in ds:
        a = ax[1, 1]
        a.plot(t, ds.p_delivery_bar, label="delivery")
        a.plot(t, ds.p_load_bar, label="load")
        a.set_ylabel("pressure [bar]")
        a.legend(fontsize=7)
        a = ax[2, 0]
        a.plot(t, cycle_mean(ds, "flow_l_min"), label="to load")
        a.plot(t, cycle_mean(ds, "pump_flow_l_min"), label="pump outlet")
        a.set_ylabel("flow [l/min]")
        a.legend(fontsize=7)
        a = ax[2, 1]
        a.plot(t, ds.swash_fraction_1)
        a.set_ylabel("swash angle / max [-]")
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    for a in ax.flat:
        a.grid(alpha=0.3)
    head = f"Coupled run: {title or 'scenario'}\n{source_line(ds.attrs)}"
    fit_suptitle(fig, head, fontsize=9.5)
    tight_layout_once(fig)
    return save_png(fig, path, dpi=RUN_FIGURE_DPI, tight=False, compress_level=1)


def governor_figure(traces: dict[str, xr.Dataset], path: Path, specs: dict, attrs: dict | None = None) -> Path:
    """Load rejection and acceptance: measured (segment-time) speed and rack; ``attrs``: parameter-set names (or
    ``machine``) for the title (default: those of the first trace)."""
    fig = new_figure((11, 6))
    ax = fig.subplots(2, 2, sharex=True)
    for j, (kind, d) in enumerate(traces.items()):
        t = d.time_s.values
        a = ax[0, j]
        a.plot(t, d.speed_rpm, lw=0.3, alpha=0.5, label="shaft (per tick)")
        a.plot(t, d.speed_measured_rpm, label="measured (segment time)")
        tgt = float(d.target_speed_rpm.values[0])
        a.axhline(tgt * (1 + specs["max_overshoot_pct"] / 100), color="C3", ls=":", label="overshoot limit")
        a.axhspan(tgt * 0.99, tgt * 1.01, color="0.85", label="recovery band +-1 %")
        a.set_title(f"load {kind}", fontsize=10)
        a.set_ylabel("speed [r/min]")
        a.legend(fontsize=7)
        ax[1, j].plot(t, d.rack_1)
        ax[1, j].set_ylabel("rack (governor output) [-]")
        ax[1, j].set_xlabel("time [s]")
    first = next(iter(traces.values()))
    tgt = float(first.target_speed_rpm.values[0])
    fig.suptitle(
        f"Governor check: load rejection and acceptance at {tgt:.0f} r/min\n"
        + source_line(attrs if attrs is not None else dict(first.attrs)),
        fontsize=9.5,
    )
    fig.tight_layout()
    return save_png(fig, path, dpi=110)
