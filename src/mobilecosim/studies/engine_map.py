"""Engine map: brake torque, fuel and the engine's other operating figures over speed and fuel per cycle,
tabulated from the crank-angle model; used by the fast path of the study and by ``mobilecosim engine map``.

Each node is a cyclic-converged :meth:`Engine.run_point` at constant speed with the calibrated MBT SOI, at the
speeds of the engine's calibrated tables (its data sheet's full-load range); the nodes of one speed are run from
low to high fuel, each warm-started from the previous state. Besides the torque
the fast path needs, every node keeps the figures of the fuel map (indicated efficiency, air excess ratio, peak
pressure, exhaust temperature, ...: ``MAP_EXTRA_FIELDS``), so that one cache serves both. The map is cached on disk
keyed by a hash of the engine parameter set, the grid and the engine model's source code (and the compiler flags
of :mod:`mobilecosim.jit`), so that the fast path runs in seconds and a changed model never reads a stale map.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr
from scipy.interpolate import RectBivariateSpline
from scipy.optimize import brentq

from mobilecosim.engine.engine import Engine
from mobilecosim.engine.kinematics import bmep_bar
from mobilecosim.errors import InputError
from mobilecosim.units import G_KWH_PER_KG_J, KW_W, MG_KG, RPM_RAD_S

MAP_FUEL_FRACTIONS = np.linspace(0.1, 1.0, 10)  # of the full-load fuel at each speed

# figures of every node besides the torque: PointResult attribute -> (map variable, units, long name)
MAP_EXTRA_FIELDS = {
    "indicated_efficiency": ("indicated_efficiency_1", "1", "indicated work / fuel energy injected"),
    "lambda_": ("lambda_1", "1", "air excess ratio: air trapped / (fuel x stoichiometric air/fuel ratio)"),
    "pmax_bar": ("pmax_bar", "bar", "peak cylinder pressure of the cycle"),
    "exhaust_temperature_K": ("exhaust_temperature_K", "K", "time-mean exhaust-manifold gas temperature"),
    "imep_bar": ("imep_bar", "bar", "indicated mean effective pressure"),
    "fmep_bar": ("fmep_bar", "bar", "friction mean effective pressure"),
    "volumetric_efficiency": ("volumetric_efficiency_1", "1", "air mass in / (ambient density x displacement)"),
    "soi_deg_btdc": ("soi_deg_btdc", "deg BTDC", "start of injection (calibrated MBT table)"),
}


def cache_dir() -> Path:
    """Folder for cached maps: $MOBILECOSIM_CACHE, else ~/.cache/mobilecosim."""
    return Path(os.environ.get("MOBILECOSIM_CACHE", Path.home() / ".cache" / "mobilecosim"))


@dataclass
class EngineMap:
    """Brake torque T(n, f) on a grid of speed [r/min] x fuel fraction of full load; fuel per cylinder and cycle."""

    speeds_rpm: np.ndarray
    fractions: np.ndarray
    fuel_mg: np.ndarray  # (n_speed, n_frac) fuel per cylinder and cycle [mg]
    torque_Nm: np.ndarray  # (n_speed, n_frac) brake torque [N m]
    n_cylinders: int
    extra: dict = field(default_factory=dict)  # PointResult attribute (MAP_EXTRA_FIELDS) -> (n_speed, n_frac)
    from_cache: bool = field(default=False, compare=False)  # loaded from the disk cache (not part of the data)

    def __post_init__(self):
        self._spl = RectBivariateSpline(self.speeds_rpm, self.fractions, self.torque_Nm, kx=3, ky=3)
        self._fl = np.interp  # full-load fuel is linear in speed between nodes, as the engine's own table

    def full_load_fuel_mg(self, speed_rpm: float) -> float:
        return float(np.interp(speed_rpm, self.speeds_rpm, self.fuel_mg[:, -1]))

    def torque(self, speed_rpm: float, fraction: float) -> float:
        """Brake torque [N m] at speed [r/min] and fuel fraction of full load (bicubic spline)."""
        return float(self._spl(speed_rpm, fraction)[0, 0])

    def full_load_torque(self, speed_rpm: float) -> float:
        return self.torque(speed_rpm, self.fractions[-1])

    def covers_speed(self, speed_rpm: float) -> bool:
        """True when ``speed_rpm`` lies within the map's speed nodes (outside them the map is never used)."""
        return bool(self.speeds_rpm[0] <= speed_rpm <= self.speeds_rpm[-1])

    def below_lowest_node(self, speed_rpm: float, torque_Nm: float) -> bool:
        """True when ``torque_Nm`` lies below the torque of the lowest fuel node at ``speed_rpm``: there
        :meth:`fraction_for_torque` extrapolates along the Willans line through the two lowest nodes."""
        return self.torque(speed_rpm, self.fractions[0]) > torque_Nm

    def fraction_for_torque(self, speed_rpm: float, torque_Nm: float) -> float | None:
        """Fuel fraction giving ``torque_Nm`` at ``speed_rpm``; None if above full load. Below the lowest node
        (:meth:`below_lowest_node`) the fraction is the Willans-line extrapolation from the two lowest nodes."""
        lo, hi = self.fractions[0], self.fractions[-1]
        f = lambda x: self.torque(speed_rpm, x) - torque_Nm  # noqa: E731
        if f(hi) < 0:
            return None
        if f(lo) > 0:
            # below the lowest node: extrapolate linearly from the two lowest nodes (torque ~ linear in fuel)
            t0, t1 = self.torque(speed_rpm, lo), self.torque(speed_rpm, self.fractions[1])
            return float(lo + (torque_Nm - t0) * (self.fractions[1] - lo) / (t1 - t0))
        return float(brentq(f, lo, hi, xtol=1e-10))

    def fuel_rate_g_s(self, speed_rpm: float, fraction: float) -> float:
        """Fuel mass flow [g/s]: fuel per cylinder and cycle x cylinders x cycles per second (n/120)."""
        mg = fraction * self.full_load_fuel_mg(speed_rpm)
        return mg * 1e-3 * self.n_cylinders * speed_rpm / 120.0

    def to_dict(self) -> dict:
        return {
            "speeds_rpm": self.speeds_rpm.tolist(),
            "fractions": self.fractions.tolist(),
            "fuel_mg": self.fuel_mg.tolist(),
            "torque_Nm": self.torque_Nm.tolist(),
            "n_cylinders": self.n_cylinders,
            "extra": {k: np.asarray(v).tolist() for k, v in self.extra.items()},
        }

    @classmethod
    def from_dict(cls, d: dict) -> "EngineMap":
        """Inverse of :meth:`to_dict`; KeyError when a figure of ``MAP_EXTRA_FIELDS`` is missing (an older cache)."""
        extra = {k: np.asarray(d["extra"][k]) for k in MAP_EXTRA_FIELDS}
        return cls(
            np.asarray(d["speeds_rpm"]),
            np.asarray(d["fractions"]),
            np.asarray(d["fuel_mg"]),
            np.asarray(d["torque_Nm"]),
            int(d["n_cylinders"]),
            extra,
        )


def _engine_code_hash() -> str:
    """Hash of the engine model's source files and of the compiler flags (mobilecosim.jit): a cached map is stale
    when the model's code changes."""
    from mobilecosim.provenance import source_hash

    return source_hash(("engine", "jit.py"))


def _key(engine: Engine, speeds, fracs, ca_step_deg) -> str:
    blob = json.dumps(
        {
            "p": engine.params.model_dump(),
            "n": list(map(float, speeds)),
            "f": list(map(float, fracs)),
            "ca": ca_step_deg,
            "code": _engine_code_hash(),
        },
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def build_engine_map(
    engine: Engine,
    *,
    speeds_rpm=None,
    fractions=MAP_FUEL_FRACTIONS,
    ca_step_deg: float = 1.0,
    use_cache: bool = True,
    progress=None,
) -> EngineMap:
    """Tabulate (or load from cache) the engine map on the grid; speeds default to the engine's table speeds."""
    if speeds_rpm is None:
        speeds_rpm = engine.params.table_speed_rpm
    speeds_rpm, fractions = np.asarray(speeds_rpm, float), np.asarray(fractions, float)
    lo, hi = engine.speed_range_rpm
    if speeds_rpm.min() < lo or speeds_rpm.max() > hi:
        raise InputError(
            f"engine map speeds {speeds_rpm.min():g}-{speeds_rpm.max():g} r/min outside the engine's "
            f"range [{lo:g}, {hi:g}] r/min"
        )
    path = cache_dir() / f"engine_map_{_key(engine, speeds_rpm, fractions, ca_step_deg)}.json"
    if use_cache and path.exists():
        try:
            m = EngineMap.from_dict(json.loads(path.read_text()))
            m.from_cache = True
            return m
        except (OSError, ValueError, KeyError, TypeError):
            pass  # unreadable or from an older version without the extra figures: rebuild and overwrite
    fuel = np.zeros((speeds_rpm.size, fractions.size))
    torque = np.zeros_like(fuel)
    extra = {k: np.zeros_like(fuel) for k in MAP_EXTRA_FIELDS}
    for i, n in enumerate(speeds_rpm):
        st = None
        fl = engine.full_load_fuel_mg(float(n))
        for j, x in enumerate(fractions):
            r = engine.run_point(float(n), x * fl, ca_step_deg=ca_step_deg, state=st)
            st = r.state
            fuel[i, j], torque[i, j] = x * fl, r.torque_Nm
            for k in MAP_EXTRA_FIELDS:
                extra[k][i, j] = getattr(r, k)
        if progress:
            progress(i + 1, speeds_rpm.size)
    m = EngineMap(speeds_rpm, fractions, fuel, torque, engine.n_cylinders, extra)
    if use_cache:
        from mobilecosim.fileio import atomic_write_text

        try:
            atomic_write_text(path, json.dumps(m.to_dict()))
        except OSError:
            pass
    return m


# ------------------------------------------------------------------------------------------------------------
# the fuel map as a Dataset (`mobilecosim engine map`)
# ------------------------------------------------------------------------------------------------------------
def engine_map_dataset(engine: Engine, m: EngineMap, attrs: dict | None = None) -> xr.Dataset:
    """The engine's fuel map on the nodes of ``m``: dims (speed_rpm, fuel_fraction), engineering units in the names.

    Brake figures from the node's brake torque T [N m] at speed n: power P = T omega, BMEP = 4 pi T / V_d (four
    strokes), fuel rate = fuel per cylinder and cycle x cylinders x n/120, BSFC = fuel rate / P, brake efficiency
    = P / (fuel rate x LHV), air/fuel ratio = lambda x stoichiometric AFR. BSFC and brake efficiency are defined
    where P > 0 (every node of the shipped engine; a node with P <= 0 would be stored as the fill value and
    named in ``attrs['nodes_without_brake_power']``).
    """
    n, f = m.speeds_rpm, m.fractions
    omega = n[:, None] * RPM_RAD_S
    torque = m.torque_Nm
    power_w = torque * omega
    fuel_kg_s = m.fuel_mg * MG_KG * m.n_cylinders * n[:, None] / 120.0
    has_power = power_w > 0.0
    safe_p = np.where(has_power, power_w, 1.0)
    bsfc = np.where(has_power, fuel_kg_s / safe_p * G_KWH_PER_KG_J, np.nan)
    eta_b = np.where(has_power, power_w / (fuel_kg_s * engine.params.fuel_lhv_J_kg), np.nan)
    d2 = ("speed_rpm", "fuel_fraction")
    ds = xr.Dataset(
        coords={
            "speed_rpm": ("speed_rpm", n, {"units": "r/min", "long_name": "engine speed"}),
            "fuel_fraction": ("fuel_fraction", f, {"units": "1", "long_name": "fuel per cycle / full-load fuel"}),
        }
    )
    ds["fuel_mg_per_cycle"] = (d2, m.fuel_mg, {"units": "mg", "long_name": "fuel per cylinder and cycle"})
    ds["torque_Nm"] = (d2, torque, {"units": "N m", "long_name": "brake torque"})
    ds["bmep_bar"] = (
        d2,
        bmep_bar(torque, engine.displacement_m3),
        {"units": "bar", "long_name": "brake mean effective pressure"},
    )
    ds["power_kW"] = (d2, power_w / KW_W, {"units": "kW", "long_name": "brake power"})
    ds["fuel_rate_g_s"] = (d2, fuel_kg_s * 1e3, {"units": "g/s", "long_name": "fuel mass flow"})
    ds["bsfc_g_kWh"] = (d2, bsfc, {"units": "g/kWh", "long_name": "brake specific fuel consumption"})
    ds["brake_efficiency_1"] = (d2, eta_b, {"units": "1", "long_name": "brake power / (fuel mass flow x LHV)"})
    for k, (name, units, long_name) in MAP_EXTRA_FIELDS.items():
        ds[name] = (d2, np.asarray(m.extra[k]), {"units": units, "long_name": long_name})
    ds["air_fuel_ratio_1"] = (
        d2,
        ds.lambda_1.values * engine.afr_stoich,
        {"units": "1", "long_name": "air/fuel mass ratio (lambda x stoichiometric AFR)"},
    )
    ds["full_load_torque_Nm"] = ("speed_rpm", torque[:, -1], {"units": "N m", "long_name": "full-load brake torque"})
    ds["full_load_power_kW"] = ("speed_rpm", power_w[:, -1] / KW_W, {"units": "kW", "long_name": "full-load power"})
    lo = bsfc_minimum(ds, m)
    from mobilecosim._version import __version__

    ds.attrs.update(
        {
            "title": "engine fuel map (crank-angle model, calibrated MBT timing)",
            "engine_set": engine.params.name,
            "software_version": __version__,
            "n_cylinders": m.n_cylinders,
            "displacement_m3": engine.displacement_m3,
            "nodes_without_brake_power": int((~has_power).sum()),
            **{f"bsfc_min_{k}": v for k, v in lo.items()},
        }
    )
    if attrs:
        ds.attrs.update(attrs)
    return ds


def bsfc_minimum(ds: xr.Dataset, m: EngineMap) -> dict:
    """Least BSFC of the map: at the nodes, and refined on a bicubic spline of BSFC over (speed, fuel fraction).

    Returns g_kWh, speed_rpm, torque_Nm (refined; the torque from the map's torque spline at the refined point)
    and node_g_kWh, node_speed_rpm, node_torque_Nm (the least node).
    """
    from scipy.optimize import minimize

    b = ds.bsfc_g_kWh.values
    i, j = np.unravel_index(np.nanargmin(b), b.shape)
    out = {
        "node_g_kWh": float(b[i, j]),
        "node_speed_rpm": float(m.speeds_rpm[i]),
        "node_torque_Nm": float(m.torque_Nm[i, j]),
    }
    n, f = m.speeds_rpm, m.fractions
    # the spline spans the fuel levels from the lowest one at which every speed gives brake power up to full load
    bad = np.flatnonzero(~np.isfinite(b).all(axis=0))
    j0 = int(bad[-1]) + 1 if bad.size else 0
    f, b = f[j0:], b[:, j0:]
    if n.size >= 4 and f.size >= 4 and j >= j0:
        spl = RectBivariateSpline(n, f, b, kx=3, ky=3)
        j -= j0
        # scaled coordinates so that the optimiser sees a round problem
        x0 = np.array([(n[i] - n[0]) / (n[-1] - n[0]), (f[j] - f[0]) / (f[-1] - f[0])])
        to = lambda x: (n[0] + x[0] * (n[-1] - n[0]), f[0] + x[1] * (f[-1] - f[0]))  # noqa: E731
        r = minimize(lambda x: float(spl(*to(x))[0, 0]), x0, bounds=[(0.0, 1.0), (0.0, 1.0)], method="L-BFGS-B")
        nn, ff = to(r.x)
        val = float(spl(nn, ff)[0, 0])
        if r.success and val <= out["node_g_kWh"]:
            out.update(g_kWh=val, speed_rpm=float(nn), torque_Nm=m.torque(nn, ff))
    out.setdefault("g_kWh", out["node_g_kWh"])
    out.setdefault("speed_rpm", out["node_speed_rpm"])
    out.setdefault("torque_Nm", out["node_torque_Nm"])
    return out


def run_engine_map(
    engine: Engine,
    out_dir,
    *,
    speeds_rpm=None,
    fractions=MAP_FUEL_FRACTIONS,
    ca_step_deg: float = 1.0,
    study=None,
    run=None,
    attrs: dict | None = None,
    progress=None,
) -> dict:
    """Tabulate (or load from the fast path's cache) the fuel map, write ``engine_map.nc`` and ``engine_map.png``
    into ``out_dir`` (default speeds: the engine's calibrated table, the fast path's grid); ``study``: a steady-study
    NetCDF whose optima are drawn on the map; ``run``: a simulate
    ``run.nc`` whose time at each point is drawn as a density. Returns a summary (least BSFC, files, timing)."""
    import time

    from mobilecosim.cosim.recorder import write_netcdf
    from mobilecosim.plots.engine_map import (
        DENSITY_SPEED_BIN_RPM,
        DENSITY_TORQUE_BIN_NM,
        engine_map_figure,
        run_time_density,
    )
    from mobilecosim.studies.overlays import open_result, study_optimum_points

    optima = density = None
    labels = []
    # read the overlays first: a wrong file is reported before the map is computed
    if study is not None:
        optima = study_optimum_points(open_result(study, "steady-study file (--study)"))
        labels.append(f"optima of {Path(study).name}")
    if run is not None:
        run_ds = open_result(run, "run file (--run)")
    t0 = time.perf_counter()
    m = build_engine_map(engine, speeds_rpm=speeds_rpm, fractions=fractions, ca_step_deg=ca_step_deg, progress=progress)
    t_map = time.perf_counter() - t0
    ds = engine_map_dataset(engine, m, attrs={"ca_step_deg": ca_step_deg, **(attrs or {})})
    if run is not None:
        n = ds.speed_rpm.values
        t_top = 1.08 * float(ds.full_load_torque_Nm.max())
        dn, dt = DENSITY_SPEED_BIN_RPM, DENSITY_TORQUE_BIN_NM
        # cells centred on round speeds and torques (a run held at 2000 r/min falls in one cell, not on an edge)
        density = run_time_density(run_ds, np.arange(n[0] - dn / 2, n[-1] + dn, dn), np.arange(-dt / 2, t_top + dt, dt))
        scen = run_ds.attrs.get("scenario")
        name = json.loads(scen).get("name", "") if isinstance(scen, str) and scen.startswith("{") else ""
        labels.append(f"time density of {Path(run).name}" + (f" (scenario {name})" if name else ""))
    out_dir = Path(out_dir)
    nc = write_netcdf(ds, out_dir / "engine_map.nc")
    png = engine_map_figure(
        ds, out_dir / "engine_map.png", optima=optima, density=density, run_label="; ".join(labels) or "no overlay"
    )
    a = ds.attrs
    summary = {
        "bsfc_min_g_kWh": a["bsfc_min_g_kWh"],
        "bsfc_min_speed_rpm": a["bsfc_min_speed_rpm"],
        "bsfc_min_torque_Nm": a["bsfc_min_torque_Nm"],
        "bsfc_min_node_g_kWh": a["bsfc_min_node_g_kWh"],
        "bsfc_min_node_speed_rpm": a["bsfc_min_node_speed_rpm"],
        "bsfc_min_node_torque_Nm": a["bsfc_min_node_torque_Nm"],
        "max_torque_Nm": float(ds.full_load_torque_Nm.max()),
        "max_power_kW": float(ds.full_load_power_kW.max()),
        "nodes": int(ds.torque_Nm.size),
        "map_s": t_map,
        "map_from_cache": bool(m.from_cache),
        "variables": [v for v in ds.data_vars],
        "netcdf": str(nc),
        "figure": str(png),
    }
    if optima is not None:
        summary["study_points"] = int(optima["speed_rpm"].size)
    if density is not None:
        summary["run_time_counted_s"] = density["time_counted_s"]
        summary["run_time_outside_map_s"] = density["time_outside_s"]
    return summary


MAP_SPEED_STEP_RPM = (25.0, 500.0)  # accepted speed spacing of a map [r/min]
MAP_FUEL_STEPS = (4, 40)  # accepted fuel levels per speed


def map_grid(engine: Engine, *, speed_step_rpm: float = 100.0, fuel_steps: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Speeds over the range of the engine's calibrated full-load table (both ends included, at most
    ``speed_step_rpm`` apart) and fuel fractions 1/N .. 1 (N = ``fuel_steps``). The defaults give the fast path's
    grid on the shipped engine, whose cache is then shared."""
    from mobilecosim.errors import check_range

    check_range("speed_step_rpm", speed_step_rpm, *MAP_SPEED_STEP_RPM, unit="r/min")
    check_range("fuel_steps", fuel_steps, *MAP_FUEL_STEPS)
    lo, hi = float(min(engine.params.table_speed_rpm)), float(max(engine.params.table_speed_rpm))
    k = int(np.ceil((hi - lo) / speed_step_rpm - 1e-9))
    speeds = np.linspace(lo, hi, k + 1)
    fractions = np.linspace(1.0 / int(fuel_steps), 1.0, int(fuel_steps))
    return speeds, fractions
