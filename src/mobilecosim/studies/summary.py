"""Summary figures of a coupled run (the `simulate` command's printout)."""

from __future__ import annotations

import numpy as np
import xarray as xr


def run_summary(ds: xr.Dataset, wall_s: float) -> dict:
    """fuel_g, mean shaft power, hydraulic energy to the load, real-time ratio, energy balance error, peak delivery
    pressure and the time above the pressure compensator's setting (with a native circuit); the machine;
    whether the run completed and, if not, the physical event (what, when).

    ``shaft_momentum_residual_N_m_s`` [N m s]: the shaft update conserves kinetic energy exactly, so its angular
    momentum balance J dω = (T_e - T_p - T_ext) dt keeps a second-order residual per tick (-J Δω²/(2ω),
    docs/theory/cosim.md), summed over the run; divided by the duration it is the mean torque [N m] by which the
    torque balance is not closed. A check of the integration, not a loss (docs/scenarios.md)."""
    t_phys = float(ds.time_s.size * ds.attrs["h_s"])
    out = {
        "machine": ds.attrs.get("machine", ""),
        "machine_hash": ds.attrs.get("machine_hash", ""),
        "completed": bool(ds.attrs.get("completed", 1)),
        "duration_s": t_phys,
        "fuel_g": float(ds.engine_acc_fuel_injected_kg.values[-1] * 1e3),
        "mean_shaft_power_kW": float(ds.attrs.get("energy_pump_shaft_J", 0.0) / t_phys / 1e3),
        "hydraulic_energy_load_kJ": float(ds.attrs.get("energy_load_J", 0.0) / 1e3),
        "mean_speed_rpm": float(np.mean(ds.speed_rpm.values)),
        "realtime_ratio": float(ds.attrs["realtime_ratio"]),
        "wall_s": float(wall_s),
        "energy_balance_error_pct": float(ds.attrs["energy_balance_error_pct"]),
        "shaft_momentum_residual_N_m_s": float(ds.attrs["shaft_momentum_residual_N_m_s"]),
    }
    # delivery pressure against the pressure compensator's setting (CoupledSystem.delivery_pressure_figures)
    for k in ("p_delivery_peak_bar", "p_delivery_above_pc_time_s", "pc_setting_bar"):
        if k in ds.attrs:
            out[k] = float(ds.attrs[k])
    if "event_kind" in ds.attrs:
        out["event"] = {
            "kind": str(ds.attrs["event_kind"]),
            "time_s": float(ds.attrs["event_time_s"]),
            "speed_rpm": float(ds.attrs["event_speed_rpm"]),
        }
        if "event_limit_rpm" in ds.attrs:  # a stall or over-speed: the speed limit it crossed
            out["event"]["limit_rpm"] = float(ds.attrs["event_limit_rpm"])
        if "event_block" in ds.attrs:  # an external block (an FMU) ended the run
            out["event"]["block"] = str(ds.attrs["event_block"])
        out["event"]["message"] = str(ds.attrs["event_message"])
    return out
