"""The engine data sheet as data, and the full-load torque curve built through its points.

A data sheet (:class:`DataSheet`, a parameter set of kind ``datasheet``, YAML in ``params/sets/datasheet/``) holds
what an OEM publishes for a naturally aspirated DI Diesel: cylinders, bore, stroke, compression ratio, rated power
and speed, maximum torque and its speed, BSFC at rated, injection timing at rated, the speed range of the full-load
curve and, when given, more full-load torque points and full-load BSFC points. Every figure has its source; the
calibration (:mod:`mobilecosim.engine.calibration`) takes its targets from here and from nowhere else.

Full-load torque curve (:class:`FullLoadCurve`) through the data points (maximum torque, the rated point
T = P / omega, and every further given point):

* two points (the data sheet gives only maximum torque and rated power, as the paper's Table 1): the lowest-order
  smooth curve with its maximum at the stated maximum-torque point that passes through the rated point, the
  parabola  T(n) = T_max - k (n - n_Tmax)^2,  k = (T_max - T_rated) / (n_rated - n_Tmax)^2;
* more than two points: the shape-preserving piecewise-cubic Hermite interpolant through all of them (scipy
  ``PchipInterpolator``, Fritsch & Carlson 1980: no overshoot, local extrema only at data points), continued
  linearly with its end slopes outside the given points.

The curve passes through every data point exactly; its values elsewhere are assumed (the shape of a naturally
aspirated Diesel full-load curve, Heywood 1988 fig. 15-10). :meth:`FullLoadCurve.is_data` tells which is which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import field_validator, model_validator

from mobilecosim.params.schema import P, ParameterSet, load_set
from mobilecosim.units import KW_W, MG_KG, RPM_RAD_S

FOUR_STROKE_REVS_PER_CYCLE = 2.0  # one working cycle per two crank revolutions
DISPLACEMENT_REL_TOL = 0.015  # stated displacement vs bore, stroke and cylinders (rounding of the sheet)
POINT_SPEED_TOL_RPM = 1e-6  # two data points closer than this in speed are the same point
MAX_TORQUE_REL_TOL = 1e-3  # a further full-load point may exceed the stated maximum by rounding only
DEFAULT_TABLE_STEP_RPM = 100.0  # speed step of the calibrated tables (the shipped sheets: 1000..2400 step 100)


class DataSheet(ParameterSet):
    """Published figures of a naturally aspirated 4-stroke DI Diesel (engineering units, as printed)."""

    kind = "datasheet"

    n_cylinders_1: int = P(unit="1", doc="number of cylinders", ge=1, le=12)
    bore_mm: float = P(unit="mm", doc="cylinder bore", gt=30.0, le=300.0)
    stroke_mm: float = P(unit="mm", doc="piston stroke", gt=30.0, le=400.0)
    compression_ratio_1: float = P(unit="1", doc="geometric compression ratio", gt=8.0, le=25.0)
    displacement_cm3: float | None = P(
        unit="cm^3", doc="stated total displacement (checked against bore, stroke, cylinders)", gt=0.0, default=None
    )
    rated_power_kW: float = P(unit="kW", doc="rated brake power", gt=0.0, le=2000.0)
    rated_speed_rpm: float = P(unit="r/min", doc="rated speed", ge=800.0, le=6000.0)
    max_torque_Nm: float = P(unit="N m", doc="maximum brake torque at full load", gt=0.0, le=10000.0)
    max_torque_speed_rpm: float = P(unit="r/min", doc="speed of the maximum torque", ge=400.0, le=6000.0)
    bsfc_rated_g_kWh: float = P(
        unit="g/kWh", doc="brake specific fuel consumption at the rated point", ge=150.0, le=400.0
    )
    soi_rated_deg_btdc: float = P(
        unit="deg CA",
        doc="injection timing at rated speed (the static pump timing; the "
        "engine's injection delay gives the dynamic start of injection)",
        ge=-10.0,
        le=40.0,
    )
    full_load_speed_min_rpm: float = P(unit="r/min", doc="lowest speed of the full-load curve", ge=400.0, le=6000.0)
    full_load_speed_max_rpm: float = P(unit="r/min", doc="highest speed of the full-load curve", ge=800.0, le=6500.0)
    full_load_points_rpm_Nm: list[tuple[float, float]] = P(
        unit="[r/min, N m]", doc="further full-load torque points [speed, torque] besides maximum and rated", default=[]
    )
    bsfc_points_rpm_g_kWh: list[tuple[float, float]] = P(
        unit="[r/min, g/kWh]", doc="full-load BSFC points [speed, BSFC] (compared with, not fitted)", default=[]
    )

    @field_validator("full_load_points_rpm_Nm", "bsfc_points_rpm_g_kWh")
    @classmethod
    def _positive_pairs(cls, v):
        for n, x in v:
            if not (n > 0.0 and x > 0.0 and math.isfinite(n) and math.isfinite(x)):
                raise ValueError(f"point [{n}, {x}]: speed and value must be positive numbers")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        if self.max_torque_speed_rpm >= self.rated_speed_rpm:
            raise ValueError(
                f"'max_torque_speed_rpm' = {self.max_torque_speed_rpm:g} must be below "
                f"'rated_speed_rpm' = {self.rated_speed_rpm:g}"
            )
        t_r = self.rated_torque_Nm
        if t_r >= self.max_torque_Nm:
            raise ValueError(
                f"rated torque {t_r:.4g} N m (rated_power_kW / rated speed) must be below "
                f"'max_torque_Nm' = {self.max_torque_Nm:g}"
            )
        lo, hi = self.full_load_speed_min_rpm, self.full_load_speed_max_rpm
        if not (lo <= self.max_torque_speed_rpm and self.rated_speed_rpm <= hi):
            raise ValueError(
                f"full-load speed range [{lo:g}, {hi:g}] r/min must contain max_torque_speed_rpm and rated_speed_rpm"
            )
        for n, t in self.full_load_points_rpm_Nm:
            if not lo <= n <= hi:
                raise ValueError(f"full-load point at {n:g} r/min outside the full-load speed range [{lo:g}, {hi:g}]")
            if t > self.max_torque_Nm * (1.0 + MAX_TORQUE_REL_TOL):
                raise ValueError(f"full-load point [{n:g}, {t:g}] exceeds 'max_torque_Nm' = {self.max_torque_Nm:g}")
        for n, _ in self.bsfc_points_rpm_g_kWh:
            if not lo <= n <= hi:
                raise ValueError(f"BSFC point at {n:g} r/min outside the full-load speed range [{lo:g}, {hi:g}]")
        if self.displacement_cm3 is not None:
            v = self.displacement_m3 / 1e-6
            if abs(v - self.displacement_cm3) > DISPLACEMENT_REL_TOL * v:
                raise ValueError(
                    f"'displacement_cm3' = {self.displacement_cm3:g} does not match bore, stroke and "
                    f"cylinders ({v:.0f} cm3)"
                )
        FullLoadCurve.from_datasheet(self)  # raises on contradicting points
        return self

    # ---- derived figures ----------------------------------------------------------------------------------
    @property
    def displacement_m3(self) -> float:
        """Total swept volume from bore, stroke and cylinders [m^3]."""
        return 0.25 * math.pi * (self.bore_mm * 1e-3) ** 2 * self.stroke_mm * 1e-3 * self.n_cylinders_1

    @property
    def rated_torque_Nm(self) -> float:
        """Brake torque at the rated point [N m]: rated power / rated speed."""
        return self.rated_power_kW * KW_W / (self.rated_speed_rpm * RPM_RAD_S)

    def rated_fuel_mg_per_cycle(self) -> float:
        """Fuel per cylinder and cycle at the rated point [mg], from the data-sheet BSFC and power."""
        mdot_kg_s = self.bsfc_rated_g_kWh * self.rated_power_kW / 3.6e6  # g/kWh * kW -> kg/s
        cycles_per_s = self.rated_speed_rpm / 60.0 / FOUR_STROKE_REVS_PER_CYCLE
        return mdot_kg_s / (cycles_per_s * self.n_cylinders_1) / MG_KG

    def full_load_curve(self) -> "FullLoadCurve":
        """The full-load torque curve through every data point (module docstring)."""
        return FullLoadCurve.from_datasheet(self)

    def table_speeds_rpm(self, step_rpm: float = DEFAULT_TABLE_STEP_RPM) -> list[float]:
        """Speeds of the calibrated tables: the full-load range every ``step_rpm``, both ends, and every speed at
        which the data sheet gives a full-load point (so that the tables pass through the data)."""
        lo, hi = self.full_load_speed_min_rpm, self.full_load_speed_max_rpm
        n = int(math.floor((hi - lo) / step_rpm + 1e-9))
        grid = [lo + i * step_rpm for i in range(n + 1)] + [hi]
        grid += [p[0] for p in self.full_load_curve().points]
        out: list[float] = []
        for v in sorted(float(round(x, 6)) for x in grid):
            if not out or v - out[-1] > POINT_SPEED_TOL_RPM:
                out.append(v)
        return out


@dataclass(frozen=True)
class FullLoadCurve:
    """Full-load brake torque vs speed through the data-sheet points (see the module docstring)."""

    points: tuple[tuple[float, float], ...]  # (speed r/min, torque N m) data, ascending in speed
    max_torque_speed_rpm: float

    @classmethod
    def from_datasheet(cls, ds: DataSheet) -> "FullLoadCurve":
        pts = [
            (float(ds.max_torque_speed_rpm), float(ds.max_torque_Nm)),
            (float(ds.rated_speed_rpm), float(ds.rated_torque_Nm)),
        ]
        pts += [(float(n), float(t)) for n, t in ds.full_load_points_rpm_Nm]
        pts.sort()
        merged: list[tuple[float, float]] = []
        for n, t in pts:
            if merged and abs(n - merged[-1][0]) <= POINT_SPEED_TOL_RPM:
                if abs(t - merged[-1][1]) > MAX_TORQUE_REL_TOL * max(t, merged[-1][1]):
                    raise ValueError(f"two full-load torques at {n:g} r/min: {merged[-1][1]:g} and {t:g} N m")
                continue
            merged.append((n, t))
        return cls(tuple(merged), float(ds.max_torque_speed_rpm))

    @property
    def shape(self) -> str:
        """'parabola' (two data points) or 'pchip' (more)."""
        return "parabola" if len(self.points) == 2 else "pchip"

    def torque_Nm(self, speed_rpm):
        """Full-load brake torque [N m] at ``speed_rpm`` [r/min] (scalar or array)."""
        n = np.asarray(speed_rpm, dtype=float)
        if self.shape == "parabola":
            (n0, t0), (n1, t1) = self.points
            n_max = self.max_torque_speed_rpm
            t_max, t_other = (t0, t1) if n0 == n_max else (t1, t0)
            n_other = n1 if n0 == n_max else n0
            k = (t_max - t_other) / (n_other - n_max) ** 2
            out = t_max - k * (n - n_max) ** 2
        else:
            from scipy.interpolate import PchipInterpolator

            xs = np.array([p[0] for p in self.points])
            ys = np.array([p[1] for p in self.points])
            f = PchipInterpolator(xs, ys, extrapolate=False)
            d = f.derivative()
            out = np.where(
                n < xs[0],
                ys[0] + d(xs[0]) * (n - xs[0]),
                np.where(n > xs[-1], ys[-1] + d(xs[-1]) * (n - xs[-1]), f(np.clip(n, xs[0], xs[-1]))),
            )
        return float(out) if out.ndim == 0 else out

    def is_data(self, speed_rpm: float) -> bool:
        """True where the curve's value is a data-sheet figure, False where it is the assumed shape."""
        return any(abs(float(speed_rpm) - n) <= POINT_SPEED_TOL_RPM for n, _ in self.points)

    def describe(self) -> str:
        """One line for the ``source`` of the tabulated curve: which values are data and which are assumed."""
        pts = ", ".join(f"{t:.4g} N m at {n:g} r/min" for n, t in self.points)
        how = (
            "parabola with its vertex at the maximum torque through the rated point"
            if self.shape == "parabola"
            else "shape-preserving PCHIP through the points, linear beyond them"
        )
        return f"data sheet: {pts}; between and beyond them {how} (values at other speeds assumed)"


def load_datasheet(name_or_path) -> DataSheet:
    """A shipped data sheet by name, or a YAML path."""
    return load_set(DataSheet, name_or_path)


# ---- plausibility of a data sheet (machine check, engine set from a data sheet) --------------------------------
# Heywood 1988, Internal Combustion Engine Fundamentals, sec. 2.7: maximum BMEP of naturally aspirated four-stroke
# Diesels 700-900 kPa, about 700 kPa at rated power; turbocharged four-stroke Diesels from 1000 kPa up.
BMEP_TYPICAL_MAX_TORQUE_BAR = (7.0, 9.0)
BMEP_NA_LIMIT_BAR = 10.0  # the lower end of Heywood's turbocharged range: no NA engine of the class reaches it
# Heywood 1988, sec. 2.2: mean piston speed at maximum rated speed 8-15 m/s
MEAN_PISTON_SPEED_TYPICAL_M_S = (8.0, 15.0)
# correlations.md (project reference): minimum BSFC of a NA DI Diesel 215-235 g/kWh; at rated speed about 5 % above
# the minimum (the paper's engine: 240 g/kWh); above 280 g/kWh (20 % over the class minimum) assumed implausible
BSFC_RATED_TYPICAL_G_KWH = (215.0, 280.0)


def bmep_bar(ds: DataSheet, torque_Nm: float) -> float:
    """Brake mean effective pressure [bar] of a brake torque [N m] of this engine (:func:`kinematics.bmep_bar`)."""
    from mobilecosim.engine.kinematics import bmep_bar as bmep

    return bmep(torque_Nm, ds.displacement_m3)


def plausibility(ds: DataSheet) -> tuple[list[str], list[str]]:
    """(errors, warnings): one line each, in the data sheet's own keys, with the figure each value implies and the
    plausible range with its source. Errors: values no naturally aspirated DI Diesel of the class has (the model
    is not built for them); warnings: values outside the typical range."""
    errors: list[str] = []
    warns: list[str] = []
    sheet = f"data sheet '{ds.name}'"
    b_max = bmep_bar(ds, ds.max_torque_Nm)
    lo, hi = BMEP_TYPICAL_MAX_TORQUE_BAR
    line = (
        f"{sheet}: max_torque_Nm = {ds.max_torque_Nm:g} from {ds.displacement_m3 * 1e3:.3g} l implies BMEP "
        f"{b_max:.1f} bar; plausible for a naturally aspirated 4-stroke Diesel {lo:g}-{hi:g} bar (Heywood 1988, "
        f"sec. 2.7)"
    )
    if b_max >= BMEP_NA_LIMIT_BAR:
        errors.append(line + f"; {BMEP_NA_LIMIT_BAR:g} bar and above are turbocharged values")
    elif not lo <= b_max <= hi:
        warns.append(line)
    for n, t in ds.full_load_points_rpm_Nm:
        b = bmep_bar(ds, t)
        if b >= BMEP_NA_LIMIT_BAR:
            errors.append(
                f"{sheet}: full_load_points_rpm_Nm entry [{n:g}, {t:g}] implies BMEP {b:.1f} bar; "
                f"plausible for a naturally aspirated 4-stroke Diesel {lo:g}-{hi:g} bar (Heywood 1988, "
                f"sec. 2.7)"
            )
    curve = ds.full_load_curve()
    speeds = ds.table_speeds_rpm()
    torques = [float(curve.torque_Nm(n)) for n in speeds]
    i = int(np.argmin(torques))
    if torques[i] <= 0.0:
        where = (
            "full_load_speed_min_rpm"
            if speeds[i] == ds.full_load_speed_min_rpm
            else "full_load_speed_max_rpm"
            if speeds[i] == ds.full_load_speed_max_rpm
            else ""
        )
        errors.append(
            f"{sheet}: the full-load curve through max_torque_Nm = {ds.max_torque_Nm:g} at "
            f"max_torque_speed_rpm = {ds.max_torque_speed_rpm:g} and the rated point "
            f"({ds.rated_torque_Nm:.4g} N m at {ds.rated_speed_rpm:g}) falls to {torques[i]:.0f} N m at "
            f"{speeds[i]:g} r/min{' (' + where + ')' if where else ''} ({curve.shape}); give more points "
            f"(full_load_points_rpm_Nm) or check max_torque_speed_rpm and the speed range"
        )
    b_r = bmep_bar(ds, ds.rated_torque_Nm)
    if b_r >= BMEP_NA_LIMIT_BAR:
        errors.append(
            f"{sheet}: rated_power_kW = {ds.rated_power_kW:g} at rated_speed_rpm = {ds.rated_speed_rpm:g} "
            f"implies BMEP {b_r:.1f} bar at rated; plausible about 7 bar (Heywood 1988, sec. 2.7)"
        )
    sp = 2.0 * ds.stroke_mm * 1e-3 * ds.rated_speed_rpm / 60.0
    lo, hi = MEAN_PISTON_SPEED_TYPICAL_M_S
    if not lo <= sp <= hi:
        warns.append(
            f"{sheet}: rated_speed_rpm = {ds.rated_speed_rpm:g} with stroke_mm = {ds.stroke_mm:g} implies a "
            f"mean piston speed of {sp:.1f} m/s; typical at rated speed {lo:g}-{hi:g} m/s (Heywood 1988, "
            f"sec. 2.2)"
        )
    lo, hi = BSFC_RATED_TYPICAL_G_KWH
    if not lo <= ds.bsfc_rated_g_kWh <= hi:
        warns.append(
            f"{sheet}: bsfc_rated_g_kWh = {ds.bsfc_rated_g_kWh:g} is outside {lo:g}-{hi:g} g/kWh (minimum "
            f"BSFC of a NA DI Diesel 215-235 g/kWh, correlations.md; 280 assumed as the upper end)"
        )
    return errors, warns
