"""The engine model held against a measured fuel map (`mobilecosim engine compare-map`, ``mc.compare_map``).

At every data cell of the map (at or below its full-load curve; docs/measured_maps.md) the model runs the steady
point at the cell's speed and brake torque: the engine's calibrated timing (the MBT table, as the engine map and the
steady study run it), the fuel found by a secant search until the cyclic-converged brake torque is the measured one
(:func:`model_at_points`). Then

* BSFC error (model - measured) in g/kWh and %, RMS and largest overall and by load band (load = torque /
  full-load torque of the map at the cell's speed; bands < 50 %, 50-80 %, > 80 %);
* at every measured speed the least BSFC over the data cells, its load and the rise from it to the highest data
  cell (the rise to full load), model beside measured on the same cells;
* along constant power (levels given, or shares of the map's largest full-load power), BSFC against speed at
  every measured speed where the power lies within the data cells: the measured value linear in torque between
  the two neighbouring data cells, the model's run at that speed and torque.

:func:`compare_map` returns a :class:`MapComparison` (figures, NetCDF, report: :meth:`MapComparison.write`).
:func:`model_at_points` is the model side alone, for any list of (speed, torque) points (the residuals of an
identification).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.engine.datasheet import DISPLACEMENT_REL_TOL
from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, Engine
from mobilecosim.engine.kinematics import bmep_bar
from mobilecosim.engine.measured_map import MeasuredMap, load_measured_map
from mobilecosim.errors import InputError, SimulationError
from mobilecosim.units import KW_W, RPM_RAD_S

BAND_EDGES = (0.5, 0.8)  # load bands of the error statistics (issue 21): < 50 %, 50-80 %, > 80 % of full load
BAND_NAMES = ("below_50pct", "50_to_80pct", "above_80pct")
POWER_SHARES = (0.25, 0.5, 0.75)  # default constant-power levels: shares of the map's largest full-load power
POWER_LEVEL_DIGITS = 2  # default levels rounded to 2 significant digits (10 kW, 18 kW, ...)
TORQUE_REL_TOL = 1.0e-5  # fuel search: the model's brake torque within this share of the measured torque
CONV_REL_TOL = 1.0e-6  # cyclic convergence of every point: BSFC reproducible to well below the 0.1 g/kWh printed
FUEL_SECANT_ITERATIONS = 20  # fuel search steps before the point is reported as not found
MIN_FUEL_SHARE = 0.02  # the fuel search never goes below this share of the full-load fuel at that speed


# ---------------------------------------------------------------------------------------------------------------
# the model at given (speed, torque) points
# ---------------------------------------------------------------------------------------------------------------
def _solve_speed(engine: Engine, n: float, targets: np.ndarray, ca_step_deg: float, rel_tol: float) -> list[dict]:
    """Points at one speed, ascending torque, each warm-started from the previous one."""
    fl = engine.full_load_fuel_mg(n)
    t_fl = float(np.interp(n, engine.params.table_speed_rpm, engine.params.target_torque_Nm))
    out, state, prev = [], None, []  # prev: solved (fuel, torque) pairs at this speed
    for t_star in targets:
        if len(prev) >= 2:
            (f1, t1), (f2, t2) = prev[-2], prev[-1]
            f0 = f2 + (t_star - t2) * (f2 - f1) / (t2 - t1)
        elif prev:
            f0 = prev[-1][0] * (t_star + 0.1 * t_fl) / (prev[-1][1] + 0.1 * t_fl)
        else:
            f0 = fl * t_star / t_fl
        f0 = max(f0, MIN_FUEL_SHARE * fl)
        rec = {"speed_rpm": n, "torque_target_Nm": float(t_star), "ok": False, "reason": ""}
        try:
            pts = []
            f = f0
            for _ in range(FUEL_SECANT_ITERATIONS):
                r = engine.run_point(n, f, None, ca_step_deg, state=state, rel_tol=rel_tol)
                state = r.state
                pts.append((f, r.torque_Nm))
                if len(pts) == 1:  # first step: brake torque ~ fuel - friction (Willans), slope from the full load
                    slope = (t_fl + 0.1 * t_fl) / fl
                else:
                    (fa, ta), (fb, tb) = pts[-2], pts[-1]
                    slope = (tb - ta) / (fb - fa) if fb != fa else t_fl / fl
                if abs(r.torque_Nm - t_star) <= TORQUE_REL_TOL * t_star:
                    # BSFC at the target torque itself: the last secant step's fuel, first order along the slope
                    # (what is left is second order in the torque miss, below 1e-9, plus the cycle convergence)
                    f_exact = f + (t_star - r.torque_Nm) / slope
                    rec.update(ok=True, result=r, bsfc=r.bsfc_g_kWh * (f_exact / f) * (r.torque_Nm / t_star))
                    break
                if slope <= 0:
                    raise SimulationError(f"brake torque does not grow with fuel near {f:.3f} mg")
                f = max(f + (t_star - r.torque_Nm) / slope, MIN_FUEL_SHARE * fl)
            else:
                rec["reason"] = f"no fuel found for {t_star:.4g} N m in {FUEL_SECANT_ITERATIONS} steps"
        except (SimulationError, InputError) as exc:
            rec["reason"] = str(exc)
            state = None
        if rec["ok"]:
            prev.append((rec["result"].fuel_mg_per_cycle, rec["result"].torque_Nm))
        out.append(rec)
    return out


def model_at_points(
    engine: Engine,
    speeds_rpm,
    torques_Nm,
    *,
    ca_step_deg: float = DEFAULT_CA_STEP_DEG,
    rel_tol: float = CONV_REL_TOL,
) -> dict[str, np.ndarray]:
    """The model's steady operation at each (speed [r/min], brake torque [N m]) point at the calibrated timing.

    Returns arrays in the points' order: ``bsfc_g_kWh`` (at the given torque: the converged point's, carried to
    it along the secant's slope), ``torque_Nm`` (reached, within TORQUE_REL_TOL; the other figures are at it),
    ``fuel_mg_per_cycle``, ``lambda_1``, ``soi_deg_btdc``, ``indicated_efficiency_1``, ``fmep_bar``, ``ok``
    (bool) and ``reason`` (why a point failed: no converged cycle, fuel beyond stoichiometric); a failed point
    has NaN figures. The points of one speed run in ascending torque, warm-started (deterministic)."""
    n_all = np.asarray(speeds_rpm, float).ravel()
    t_all = np.asarray(torques_Nm, float).ravel()
    if n_all.shape != t_all.shape:
        raise InputError(f"speeds_rpm ({n_all.size}) and torques_Nm ({t_all.size}) must have the same length")
    for name, v in (("speeds_rpm", n_all), ("torques_Nm", t_all)):
        bad = np.flatnonzero(~(np.isfinite(v) & (v > 0.0)))
        if bad.size:
            raise InputError(
                f"{name}[{bad[0]}]={v[bad[0]]:g}: allowed positive finite numbers (BSFC needs brake power)"
            )
    keys = (
        "bsfc_g_kWh",
        "torque_Nm",
        "fuel_mg_per_cycle",
        "lambda_1",
        "soi_deg_btdc",
        "indicated_efficiency_1",
        "fmep_bar",
    )
    out = {k: np.full(n_all.size, np.nan) for k in keys}
    ok = np.zeros(n_all.size, bool)
    reason = np.array([""] * n_all.size, dtype=object)
    attr = {
        "bsfc_g_kWh": "bsfc_g_kWh",
        "torque_Nm": "torque_Nm",
        "fuel_mg_per_cycle": "fuel_mg_per_cycle",
        "lambda_1": "lambda_",
        "soi_deg_btdc": "soi_deg_btdc",
        "indicated_efficiency_1": "indicated_efficiency",
        "fmep_bar": "fmep_bar",
    }
    for n in np.unique(n_all):
        idx = np.flatnonzero(n_all == n)
        idx = idx[np.argsort(t_all[idx], kind="stable")]
        for i, rec in zip(idx, _solve_speed(engine, float(n), t_all[idx], ca_step_deg, rel_tol)):
            ok[i], reason[i] = rec["ok"], rec["reason"]
            if rec["ok"]:
                for k in keys:
                    out[k][i] = getattr(rec["result"], attr[k])
                out["bsfc_g_kWh"][i] = rec["bsfc"]
    out["ok"], out["reason"] = ok, reason
    return out


# ---------------------------------------------------------------------------------------------------------------
# the comparison
# ---------------------------------------------------------------------------------------------------------------
def _stats(err_pct: np.ndarray, err_g: np.ndarray, n: np.ndarray, t: np.ndarray) -> dict:
    if err_pct.size == 0:
        return {"cells": 0}
    k = int(np.argmax(np.abs(err_pct)))
    return {
        "cells": int(err_pct.size),
        "rms_pct": float(np.sqrt(np.mean(err_pct**2))),
        "rms_g_kWh": float(np.sqrt(np.mean(err_g**2))),
        "mean_pct": float(np.mean(err_pct)),
        "max_abs_pct": float(err_pct[k]),  # the error of largest magnitude, with its sign
        "max_abs_g_kWh": float(err_g[k]),
        "max_at_speed_rpm": float(n[k]),
        "max_at_torque_Nm": float(t[k]),
    }


def _speed_summary(load, bsfc) -> dict:
    """Least BSFC over the cells of one speed (ascending load), its load, and the rise to the highest cell."""
    i = int(np.nanargmin(bsfc))
    return {
        "min_g_kWh": float(bsfc[i]),
        "load_at_min": float(load[i]),
        "full_load_g_kWh": float(bsfc[-1]),
        "load_highest": float(load[-1]),
        "rise_pct": float(100.0 * (bsfc[-1] / bsfc[i] - 1.0)),
    }


def default_power_levels_kW(m: MeasuredMap) -> list[float]:
    """Constant-power levels [kW]: POWER_SHARES of the map's largest full-load power, 2 significant digits."""
    p_max = float(np.max(m.full_load_torque_Nm * m.full_load_speed_rad_s)) / KW_W
    out = []
    for s in POWER_SHARES:
        x = s * p_max
        d = POWER_LEVEL_DIGITS - 1 - int(math.floor(math.log10(x)))
        out.append(float(round(x, d)))
    return out


@dataclass
class MapComparison:
    """Model against a measured map: per-cell figures (data cells only), statistics, per-speed and constant-power
    tables (engineering units; :meth:`summary`, :meth:`dataset`, :meth:`report_text`, :meth:`write`)."""

    measured: MeasuredMap
    engine_set: str
    speed_rpm: np.ndarray
    torque_Nm: np.ndarray
    load: np.ndarray
    bsfc_measured_g_kWh: np.ndarray
    bsfc_model_g_kWh: np.ndarray
    model: dict
    full_load_speed_rpm: np.ndarray
    full_load_model_Nm: np.ndarray
    power_levels_kW: list[float]
    cp_speed_rpm: np.ndarray
    cp_measured_g_kWh: np.ndarray  # (power level, speed), NaN where the power lies outside the data cells
    cp_model_g_kWh: np.ndarray
    skipped: list[str] = field(default_factory=list)
    attrs: dict = field(default_factory=dict)

    @property
    def error_g_kWh(self) -> np.ndarray:
        """Model - measured BSFC at each compared cell [g/kWh] (NaN where the model point failed)."""
        return self.bsfc_model_g_kWh - self.bsfc_measured_g_kWh

    @property
    def error_pct(self) -> np.ndarray:
        """(model - measured) / measured BSFC at each compared cell [%]."""
        return 100.0 * self.error_g_kWh / self.bsfc_measured_g_kWh

    def band(self) -> np.ndarray:
        """Load band of every cell: 0 below 50 %, 1 from 50 to 80 %, 2 above 80 % of full load."""
        lo, hi = BAND_EDGES
        return np.where(self.load < lo, 0, np.where(self.load <= hi, 1, 2))

    def statistics(self) -> dict:
        """RMS and largest BSFC error overall and per load band (cells where the model point ran)."""
        ok = np.isfinite(self.bsfc_model_g_kWh)
        e, g, n, t, b = (
            self.error_pct[ok],
            self.error_g_kWh[ok],
            self.speed_rpm[ok],
            self.torque_Nm[ok],
            self.band()[ok],
        )
        out = {"overall": _stats(e, g, n, t)}
        for k, name in enumerate(BAND_NAMES):
            s = b == k
            out[name] = _stats(e[s], g[s], n[s], t[s])
        out["cells_failed"] = int((~ok).sum())
        return out

    def per_speed(self) -> list[dict]:
        """At every measured speed: least BSFC, its load and the rise to the highest data cell, measured and model
        (over the same cells)."""
        rows = []
        for n in np.unique(self.speed_rpm):
            i = np.flatnonzero(self.speed_rpm == n)
            i = i[np.argsort(self.load[i])]
            meas = _speed_summary(self.load[i], self.bsfc_measured_g_kWh[i])
            row = {"speed_rpm": float(n), "cells": int(i.size)}
            row.update({f"measured_{k}": v for k, v in meas.items()})
            if np.isfinite(self.bsfc_model_g_kWh[i]).all():
                mod = _speed_summary(self.load[i], self.bsfc_model_g_kWh[i])
                row.update({f"model_{k}": v for k, v in mod.items()})
            rows.append(row)
        return rows

    def constant_power(self) -> list[dict]:
        """Per power level: the speeds where it lies within the data, BSFC model and measured, and the change from
        the lowest to the highest of those speeds [%]."""
        rows = []
        for k, p in enumerate(self.power_levels_kW):
            ok = np.isfinite(self.cp_measured_g_kWh[k]) & np.isfinite(self.cp_model_g_kWh[k])
            row = {
                "power_kW": p,
                "speeds_rpm": self.cp_speed_rpm[ok].tolist(),
                "measured_g_kWh": self.cp_measured_g_kWh[k][ok].tolist(),
                "model_g_kWh": self.cp_model_g_kWh[k][ok].tolist(),
            }
            if ok.sum() >= 2:
                m, s = self.cp_measured_g_kWh[k][ok], self.cp_model_g_kWh[k][ok]
                row["measured_change_pct"] = float(100.0 * (m[-1] / m[0] - 1.0))
                row["model_change_pct"] = float(100.0 * (s[-1] / s[0] - 1.0))
            rows.append(row)
        return rows

    def summary(self) -> dict:
        """Everything of the comparison as plain data (JSON-ready)."""
        return {
            "map": self.measured.name,
            "map_source": self.measured.source,
            "engine_set": self.engine_set,
            "machine": self.attrs.get("machine", ""),
            "statistics": self.statistics(),
            "per_speed": self.per_speed(),
            "constant_power": self.constant_power(),
            "skipped": list(self.skipped),
        }

    # ---- outputs ----------------------------------------------------------------------------------------------
    def dataset(self) -> xr.Dataset:
        """Both maps and the errors at the compared cells (dim ``cell``), the full-load curves (dim
        ``full_load_speed_rpm``), the per-speed table (dim ``speed``) and the constant-power lines (dims
        ``power_kW`` x ``cp_speed_rpm``); statistics in the attributes."""
        c = ("cell",)
        m = self.model
        ds = xr.Dataset(
            coords={
                "speed_rpm": (c, self.speed_rpm, {"units": "r/min", "long_name": "engine speed of the cell"}),
                "torque_Nm": (c, self.torque_Nm, {"units": "N m", "long_name": "brake torque of the cell (measured)"}),
                "full_load_speed_rpm": ("full_load_speed_rpm", self.full_load_speed_rpm, {"units": "r/min"}),
                "power_kW": ("power_kW", np.asarray(self.power_levels_kW, float), {"units": "kW"}),
                "cp_speed_rpm": ("cp_speed_rpm", self.cp_speed_rpm, {"units": "r/min"}),
            }
        )
        vd = self.measured.displacement_m3
        ds["bmep_bar"] = (
            c,
            bmep_bar(self.torque_Nm, vd),
            {"units": "bar", "long_name": "BMEP (map's V_d)"},
        )
        ds["load_1"] = (c, self.load, {"units": "1", "long_name": "torque / measured full-load torque at the speed"})
        ds["load_band"] = (
            c,
            self.band(),
            {"units": "1", "long_name": "load band", "flag_values": "0 1 2", "flag_meanings": " ".join(BAND_NAMES)},
        )
        ds["bsfc_measured_g_kWh"] = (c, self.bsfc_measured_g_kWh, {"units": "g/kWh", "long_name": "measured BSFC"})
        ds["bsfc_model_g_kWh"] = (c, self.bsfc_model_g_kWh, {"units": "g/kWh", "long_name": "model BSFC"})
        ds["bsfc_error_g_kWh"] = (c, self.error_g_kWh, {"units": "g/kWh", "long_name": "model - measured BSFC"})
        ds["bsfc_error_pct"] = (c, self.error_pct, {"units": "%", "long_name": "(model - measured) / measured BSFC"})
        for k, units, ln in (
            ("fuel_mg_per_cycle", "mg", "model fuel per cylinder and cycle"),
            ("lambda_1", "1", "model air excess ratio"),
            ("soi_deg_btdc", "deg BTDC", "model start of injection (calibrated table)"),
            ("indicated_efficiency_1", "1", "model indicated efficiency"),
            ("fmep_bar", "bar", "model friction mean effective pressure"),
        ):
            ds[f"model_{k}"] = (c, m[k], {"units": units, "long_name": ln})
        ds["full_load_measured_Nm"] = (
            "full_load_speed_rpm",
            self.measured.full_load_torque_Nm,
            {"units": "N m", "long_name": "measured"},
        )
        ds["full_load_model_Nm"] = (
            "full_load_speed_rpm",
            self.full_load_model_Nm,
            {"units": "N m", "long_name": "model at its calibrated full-load fuel (NaN outside its speed range)"},
        )
        rows = self.per_speed()
        sp = ("speed",)
        ds = ds.assign_coords(speed=(sp, [r["speed_rpm"] for r in rows], {"units": "r/min"}))
        for key in ("min_g_kWh", "load_at_min", "rise_pct"):
            for who in ("measured", "model"):
                units = {"min_g_kWh": "g/kWh", "load_at_min": "1", "rise_pct": "%"}[key]
                ds[f"{who}_{key}"] = (sp, [r.get(f"{who}_{key}", np.nan) for r in rows], {"units": units})
        cp = ("power_kW", "cp_speed_rpm")
        ds["cp_bsfc_measured_g_kWh"] = (
            cp,
            self.cp_measured_g_kWh,
            {
                "units": "g/kWh",
                "long_name": "measured BSFC at constant power (linear in torque between data cells; "
                "NaN: the power lies outside the data at that speed)",
            },
        )
        ds["cp_bsfc_model_g_kWh"] = (cp, self.cp_model_g_kWh, {"units": "g/kWh", "long_name": "model BSFC"})
        st = self.statistics()
        flat = {"cells_failed": st["cells_failed"]}
        for grp in ("overall", *BAND_NAMES):
            for k, v in st[grp].items():
                flat[f"{grp}_{k}"] = v
        from mobilecosim._version import __version__

        ds.attrs.update(
            {
                "title": "engine model against a measured fuel map",
                "map": self.measured.name,
                "map_source": self.measured.source,
                "map_engine": self.measured.engine,
                "engine_set": self.engine_set,
                "software_version": __version__,
                "skipped": json.dumps(self.skipped),
                **flat,
                **self.attrs,
            }
        )
        return ds

    def report_text(self) -> str:
        """A short plain-text report: the statistics, the per-speed and the constant-power tables."""
        st = self.statistics()
        lines = [
            f"Model against measured map '{self.measured.name}'",
            f"  engine set: {self.engine_set}"
            + (f" (machine '{self.attrs['machine']}')" if self.attrs.get("machine") else ""),
            f"  map source: {self.measured.source}",
            f"  map engine: {self.measured.engine}" if self.measured.engine else "",
            f"  compared: {st['overall'].get('cells', 0)} data cells (cells above the map's full-load curve are not "
            f"data and not compared); model points failed: {st['cells_failed']}",
            "",
            "BSFC error, model - measured:",
            f"  {'cells':>22s} {'n':>4s} {'RMS %':>7s} {'RMS g/kWh':>10s} {'mean %':>7s} {'max %':>7s}  at",
        ]
        names = {
            "overall": "all",
            "below_50pct": "load < 50 %",
            "50_to_80pct": "load 50-80 %",
            "above_80pct": "load > 80 %",
        }
        for grp, label in names.items():
            s = st[grp]
            if not s.get("cells"):
                lines.append(f"  {label:>22s} {0:4d}")
                continue
            lines.append(
                f"  {label:>22s} {s['cells']:4d} {s['rms_pct']:7.1f} {s['rms_g_kWh']:10.1f} {s['mean_pct']:+7.1f} "
                f"{s['max_abs_pct']:+7.1f}  {s['max_at_speed_rpm']:g} r/min, {s['max_at_torque_Nm']:.1f} N m"
            )
        lines += [
            "",
            "Per measured speed: least BSFC over the data cells, its load, rise to the highest data cell",
            f"  {'r/min':>6s} | {'measured: min g/kWh':>19s} {'load %':>6s} {'rise %':>6s} | "
            f"{'model: min g/kWh':>16s} {'load %':>6s} {'rise %':>6s}",
        ]
        for r in self.per_speed():
            mod = (
                f"{r['model_min_g_kWh']:16.1f} {100 * r['model_load_at_min']:6.0f} {r['model_rise_pct']:6.1f}"
                if "model_min_g_kWh" in r
                else f"{'(failed)':>16s}"
            )
            lines.append(
                f"  {r['speed_rpm']:6.0f} | {r['measured_min_g_kWh']:19.1f} "
                f"{100 * r['measured_load_at_min']:6.0f} {r['measured_rise_pct']:6.1f} | {mod}"
            )
        lines += ["", "Constant power: BSFC against speed (measured linear in torque between data cells)"]
        for r in self.constant_power():
            pts = ", ".join(
                f"{n:g}: {a:.1f}/{b:.1f}" for n, a, b in zip(r["speeds_rpm"], r["measured_g_kWh"], r["model_g_kWh"])
            )
            lines.append(f"  {r['power_kW']:g} kW  r/min: measured/model g/kWh  {pts or '(no speed within the data)'}")
            if "measured_change_pct" in r:
                lines.append(
                    f"      from {r['speeds_rpm'][0]:g} to {r['speeds_rpm'][-1]:g} r/min: measured "
                    f"{r['measured_change_pct']:+.1f} %, model {r['model_change_pct']:+.1f} %"
                )
        if self.skipped:
            lines += ["", "Not compared:", *[f"  {s}" for s in self.skipped]]
        return "\n".join(x for x in lines if x is not None) + "\n"

    def write(self, out_dir) -> list[Path]:
        """Write compare_map.nc, compare_map.json, compare_map_report.txt and the figures into ``out_dir``."""
        from mobilecosim.cosim.recorder import write_netcdf
        from mobilecosim.fileio import atomic_write_text
        from mobilecosim.plots.compare_map import write_compare_figures
        from mobilecosim.textio import to_json_text

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = [write_netcdf(self.dataset(), out / "compare_map.nc")]
        atomic_write_text(out / "compare_map.json", to_json_text(self.summary()))
        atomic_write_text(out / "compare_map_report.txt", self.report_text())
        files += [out / "compare_map.json", out / "compare_map_report.txt"]
        files += write_compare_figures(self, out)
        return files


def _engine_of(machine_or_engine, param_set=None) -> tuple[Engine, dict]:
    if isinstance(machine_or_engine, Engine):
        return machine_or_engine, {}
    from mobilecosim.machine import Machine, load_machine

    m = machine_or_engine if isinstance(machine_or_engine, Machine) else load_machine(machine_or_engine)
    eng = Engine.from_set(param_set) if param_set else m.engine()
    return eng, ({"machine": m.name, "machine_hash": m.content_hash()} if param_set is None else {"machine": m.name})


def compare_map(
    machine,
    measured,
    *,
    param_set: str | None = None,
    power_levels_kW=None,
    ca_step_deg: float = DEFAULT_CA_STEP_DEG,
) -> MapComparison:
    """Hold an engine against a measured map (module docstring).

    ``machine``: a Machine, a machine name or file, or an :class:`Engine` (calibrated); ``measured``: a
    :class:`MeasuredMap` or a map name / CSV path; ``param_set``: an engine set instead of the machine's;
    ``power_levels_kW``: the constant-power levels (default :func:`default_power_levels_kW`)."""
    eng, attrs = _engine_of(machine, param_set)
    m = measured if isinstance(measured, MeasuredMap) else load_measured_map(measured)
    vd = eng.displacement_m3
    if abs(vd - m.displacement_m3) > DISPLACEMENT_REL_TOL * vd:
        raise InputError(
            f"map={m.name!r} is of a {m.displacement_m3 * 1e3:.4g} l engine, engine set '{eng.params.name}' has "
            f"{vd * 1e3:.4g} l: compare an engine with its own map",
            key="map",
        )
    lo, hi = eng.speed_range_rpm
    inside = m.inside_full_load()
    n_all, skipped = m.speed_rpm, []
    in_range = (n_all >= lo - 1e-6) & (n_all <= hi + 1e-6)
    for n in np.unique(np.round(n_all[inside & ~in_range], 6)):
        skipped.append(f"{n:g} r/min: outside the engine set's speed range [{lo:g}, {hi:g}] r/min")
    sel = np.flatnonzero(inside & in_range)
    if sel.size == 0:
        raise InputError(
            f"map={m.name!r}: no data cell lies within the engine set's speed range [{lo:g}, {hi:g}] r/min "
            f"(map speeds {n_all.min():g}-{n_all.max():g} r/min)",
            key="map",
        )
    n, t = np.round(n_all[sel], 6), m.torque_Nm[sel]
    load = m.load_fraction()[sel]
    # constant power: at every compared speed, the torque P / omega where it lies within that speed's data cells
    levels = list(power_levels_kW) if power_levels_kW is not None else default_power_levels_kW(m)
    for p in levels:
        if not (isinstance(p, (int, float)) and math.isfinite(p) and p > 0):
            raise InputError(f"power_levels_kW entry {p!r}: allowed positive numbers [kW]")
    speeds = np.unique(n)
    cp_meas = np.full((len(levels), speeds.size), np.nan)
    cp_pts = []  # (level index, speed index, torque)
    for k, p in enumerate(levels):
        for j, s in enumerate(speeds):
            i = np.flatnonzero(n == s)
            i = i[np.argsort(t[i])]
            tq = p * KW_W / (s * RPM_RAD_S)
            if t[i[0]] <= tq <= t[i[-1]]:
                cp_meas[k, j] = float(np.interp(tq, t[i], m.bsfc_g_kWh[sel][i]))
                cp_pts.append((k, j, tq))
    # the cells alone first (their figures do not depend on the power levels), then the constant-power points
    cells = model_at_points(eng, n, t, ca_step_deg=ca_step_deg)
    cp_model = np.full_like(cp_meas, np.nan)
    if cp_pts:
        res = model_at_points(
            eng, [speeds[j] for _, j, _ in cp_pts], [tq for _, _, tq in cp_pts], ca_step_deg=ca_step_deg
        )
        for q, (k, j, _) in enumerate(cp_pts):
            cp_model[k, j] = res["bsfc_g_kWh"][q]
    for i in np.flatnonzero(~cells["ok"]):
        skipped.append(f"{n[i]:g} r/min, {t[i]:.4g} N m: model point failed ({cells['reason'][i]})")
    # the model's full load at the map's full-load speeds (its calibrated full-load fuel)
    fl_n = np.round(m.full_load_speed_rpm, 6)
    fl_model = np.full(fl_n.size, np.nan)
    for j, s in enumerate(fl_n):
        if lo <= s <= hi:
            try:
                fl_model[j] = eng.run_point(float(s), eng.full_load_fuel_mg(float(s)), None, ca_step_deg).torque_Nm
            except (SimulationError, InputError):
                pass
    return MapComparison(
        measured=m,
        engine_set=eng.params.name,
        speed_rpm=n,
        torque_Nm=t,
        load=load,
        bsfc_measured_g_kWh=m.bsfc_g_kWh[sel],
        bsfc_model_g_kWh=cells["bsfc_g_kWh"],
        model=cells,
        full_load_speed_rpm=fl_n,
        full_load_model_Nm=fl_model,
        power_levels_kW=[float(p) for p in levels],
        cp_speed_rpm=speeds,
        cp_measured_g_kWh=cp_meas,
        cp_model_g_kWh=cp_model,
        skipped=skipped,
        attrs=attrs,
    )
