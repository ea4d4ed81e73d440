"""Calibration of the engine model to the data sheet, following the paper's procedure (sec. 2.1.1).

1. At 2200 r/min the fuel per cycle is the data-sheet fuel (240 g/kWh x 46.3 kW). The Watson combustion duration
   is tuned so that the maximum of the torque-vs-SOI curve (MBT) lies at the data-sheet SOI of 13 deg BTDC; the
   Chen-Flynn constant A is then set so that the torque there is the rated 201.0 N m (friction is a constant offset
   of the brake torque at a given speed, so this is exact in one step).
2. At every table speed, keeping those parameters, SOI is the MBT timing and the fuel is the one for which the model
   delivers the smooth full-load torque curve of :mod:`mobilecosim.engine.datasheet`.
3. The results (Watson duration, Chen-Flynn A, full-load fuel table, MBT SOI table, target torque) are written into
   the parameter set with the source "calibrated by `mobilecosim engine calibrate` on <date>".
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from mobilecosim.engine import datasheet as ds
from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, Engine
from mobilecosim.errors import SimulationError
from mobilecosim.params.schema import atomic_write_text

SOI_SEARCH_DEG = (-5.0, 30.0)        # bracket of the MBT search [deg BTDC]
SOI_XTOL_DEG = 0.01                  # MBT location tolerance [deg]
CAL_CONV_REL_TOL = 1.0e-7            # cyclic convergence during calibration (MBT needs a smooth torque(SOI))
TORQUE_RTOL = 2.0e-4                 # fuel search: relative torque tolerance
DURATION_BRACKET_DEG = (60.0, 240.0) # bracket of the Watson-duration search [deg CA]
TABLE_SPEEDS_RPM = tuple(float(n) for n in range(1000, 2401, 100))


@dataclass
class CalibrationResult:
    """Calibrated values and the table rows (engineering units)."""

    watson_duration_deg: float
    cf_a_Pa: float
    speeds_rpm: list[float]
    fuel_mg: list[float]
    soi_deg: list[float]
    target_torque_Nm: list[float]
    torque_Nm: list[float]


def mbt(engine: Engine, speed_rpm: float, fuel_mg: float, state=None,
        ca_step_deg: float = DEFAULT_CA_STEP_DEG, rel_tol: float = CAL_CONV_REL_TOL) -> tuple[float, float, np.ndarray]:
    """MBT timing: SOI [deg BTDC] maximising brake torque at fixed speed and fuel; returns (soi, torque, state)."""
    box = {"state": state}

    def neg_torque(soi):
        r = engine.run_point(speed_rpm, fuel_mg, float(soi), ca_step_deg, state=box["state"], rel_tol=rel_tol)
        box["state"] = r.state
        return -r.torque_Nm

    res = minimize_scalar(neg_torque, bounds=SOI_SEARCH_DEG, method="bounded",
                          options={"xatol": SOI_XTOL_DEG})
    soi = float(res.x)
    if soi - SOI_SEARCH_DEG[0] < 0.5 or SOI_SEARCH_DEG[1] - soi < 0.5:
        raise SimulationError(f"MBT search at {speed_rpm:g} r/min hit the SOI bracket {SOI_SEARCH_DEG} deg")
    return soi, -float(res.fun), box["state"]


def fuel_for_torque(engine: Engine, speed_rpm: float, torque_Nm: float, fuel_guess_mg: float, state=None,
                    log=None) -> tuple[float, float, float, np.ndarray]:
    """Fuel [mg] for which the MBT brake torque equals ``torque_Nm``; returns (fuel, soi, torque, state)."""
    f0 = fuel_guess_mg
    soi0, t0, state = mbt(engine, speed_rpm, f0, state)
    f1 = f0 * torque_Nm / t0 if t0 > 0 else f0 * 1.05
    for _ in range(12):
        soi1, t1, state = mbt(engine, speed_rpm, f1, state)
        if log:
            log(f"  {speed_rpm:6.0f} r/min  fuel {f1:8.4f} mg  MBT {soi1:6.2f} deg  torque {t1:8.3f} N m")
        if abs(t1 - torque_Nm) <= TORQUE_RTOL * torque_Nm:
            return f1, soi1, t1, state
        slope = (t1 - t0) / (f1 - f0) if f1 != f0 else t1 / f1
        f0, t0 = f1, t1
        f1 = f1 + (torque_Nm - t1) / slope
    raise SimulationError(f"calibration: no fuel found for {torque_Nm:g} N m at {speed_rpm:g} r/min")


def calibrate(engine: Engine, log=print) -> tuple[Engine, CalibrationResult]:
    """Run the full calibration; returns the calibrated engine and the values (nothing written)."""
    log = log or (lambda *_: None)
    n_r = ds.RATED_SPEED_RPM
    f_r = ds.rated_fuel_mg_per_cycle()
    t_r = ds.rated_torque_Nm()
    base = engine.params
    cache = {}

    def mbt_error(dur):
        e = Engine(base.replace(watson_duration_deg=float(dur)))
        soi, tq, st = mbt(e, n_r, f_r, cache.get("state"))
        cache["state"] = st
        log(f"  Watson duration {dur:7.3f} deg -> MBT {soi:6.3f} deg BTDC, torque {tq:8.3f} N m")
        return soi - ds.SOI_RATED_DEG_BTDC

    log(f"step 1: Watson duration for MBT = {ds.SOI_RATED_DEG_BTDC} deg BTDC at {n_r:g} r/min, fuel {f_r:.4f} mg")
    dur = brentq(mbt_error, *DURATION_BRACKET_DEG, xtol=0.01)
    e1 = Engine(base.replace(watson_duration_deg=float(dur)))
    r = e1.run_point(n_r, f_r, ds.SOI_RATED_DEG_BTDC, state=cache.get("state"), rel_tol=CAL_CONV_REL_TOL)
    d_a = (r.torque_Nm - t_r) * 4.0 * math.pi / e1.displacement_m3
    cf_a = base.cf_a_Pa + d_a
    log(f"  torque {r.torque_Nm:.3f} N m vs rated {t_r:.3f}: Chen-Flynn A {base.cf_a_Pa:.0f} -> {cf_a:.0f} Pa")
    e2 = Engine(base.replace(watson_duration_deg=float(dur), cf_a_Pa=float(cf_a)))
    log("step 2: full-load fuel and MBT SOI per speed")
    speeds, fuels, sois, targets, torques = [], [], [], [], []
    st = cache.get("state")
    guess = f_r
    # sweep downwards then upwards from the rated speed, warm-starting from the neighbour
    order = [n for n in TABLE_SPEEDS_RPM if n <= n_r][::-1] + [n for n in TABLE_SPEEDS_RPM if n > n_r]
    out = {}
    for n in order:
        if n == min(x for x in TABLE_SPEEDS_RPM if x > n_r):
            st = out[n_r][3]
            guess = out[n_r][0]
        tgt = ds.target_torque_Nm(n)
        f, soi, tq, st = fuel_for_torque(e2, n, tgt, guess, st, log)
        out[n] = (f, soi, tq, st, tgt)
        guess = f
    for n in TABLE_SPEEDS_RPM:
        f, soi, tq, _, tgt = out[n]
        speeds.append(n)
        fuels.append(f)
        sois.append(soi)
        targets.append(tgt)
        torques.append(tq)
    res = CalibrationResult(float(dur), float(cf_a), speeds, fuels, sois, targets, torques)
    final = Engine(_apply(base, res, source="calibration (in memory)"))
    return final, res


def _apply(base, res: CalibrationResult, source: str):
    return base.replace(
        source=source,
        watson_duration_deg=round(res.watson_duration_deg, 4),
        cf_a_Pa=round(res.cf_a_Pa, 2),
        full_load_fuel_mg_per_cycle=[round(x, 5) for x in res.fuel_mg],
        mbt_soi_deg_btdc=[round(x, 3) for x in res.soi_deg],
        target_torque_Nm=[round(x, 4) for x in res.target_torque_Nm],
    )


def write_calibrated_set(base, res: CalibrationResult, path: str | Path) -> None:
    """Write the calibrated set (values + sources) atomically to ``path``."""
    day = _dt.date.today().isoformat()
    src = f"calibrated by `mobilecosim engine calibrate` on {day} (paper sec. 2.1.1 procedure, see engine.calibration)"
    new = _apply(base, res, source=src)
    srcs = new.sources
    srcs["target_torque_Nm"] = ("quadratic through paper Table 1: maximum 228 N m at 1400 r/min (vertex), "
                                "201.0 N m at 2200 r/min (46.3 kW); values at other speeds assumed typical")
    srcs["full_load_fuel_mg_per_cycle"] = (src + ": fuel for which the model gives target_torque_Nm at MBT; at "
                                           "2200 r/min = data-sheet 240 g/kWh x 46.3 kW (paper Table 1)")
    srcs["mbt_soi_deg_btdc"] = (src + ": minimum advance for maximum torque (MBT); 13 deg at 2200 r/min by the "
                                "Watson tuning")
    new = type(new).from_values(new.model_dump(), sources=srcs, name=new.name, origin=str(path),
                                description=base._description)
    atomic_write_text(path, new.to_yaml_text())
