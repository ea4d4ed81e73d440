"""A measured engine fuel map as data: the file format of docs/measured_maps.md and its one reader.

A measured map is a CSV file with a YAML header in its leading ``#`` comment lines::

    # kind: measured_engine_map
    # name: my_engine
    # source: test bench of ..., 2024 (or the public source of a published map)
    # displacement_l: 1.47
    # full_load: {speed_rpm: [1500, 2000], bmep_kPa: [605, 675]}
    # motored: {speed_rpm: [1500, 2000], torque_Nm: [6.1, 7.9]}      (optional: torque to motor the engine)
    speed_rpm,bmep_kPa,bsfc_g_kWh
    1500,200,320
    ...

One speed column, one load column (brake torque or BMEP) and one fuel column (BSFC or fuel mass flow), each with
its unit in the name (:data:`COLUMNS`), and optionally ``above_full_load`` (0/1, the source's own marks, checked
against the full-load curve). Rows are sorted by speed, and at one speed by load, both ascending.

Cells above the full-load curve (linear in speed between its points) are not data: a source may pad its grid
there. :meth:`MeasuredMap.inside_full_load` tells which cells are data; only those are compared with a model.

Every malformed file raises :class:`~mobilecosim.errors.InputError` with one line naming the file, the line or
column, the value and what is allowed. Inside the class everything is SI (rad/s, N m, Pa, W, kg/J, kg/s); the
engineering-unit views (``speed_rpm``, ``bsfc_g_kWh``, ...) are for the edges.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.errors import InputError
from mobilecosim.params.schema import sets_dir
from mobilecosim.textio import load_yaml
from mobilecosim.units import BAR_PA, G_KWH_PER_KG_J, KPA_PA, RPM_RAD_S

KIND = "measured_engine_map"
MAPS_FOLDER = "measured_maps"  # params/sets/measured_maps/<name>.csv: the shipped maps
SUFFIX = ".csv"
FLAG_COLUMN = "above_full_load"
# a cell's load may exceed the full-load curve by this share and still be at full load: the rounding of printed
# values (a torque given to 4 digits, or converted from BMEP with a displacement rounded to 3 digits)
FULL_LOAD_REL_TOL = 1.0e-3
G_S_KG_S = 1.0e-3  # kg/s per g/s
KG_H_KG_S = 1.0 / 3600.0  # kg/s per kg/h
MPA_PA = 1.0e6  # 1 MPa in Pa
L_M3, CM3_M3 = 1.0e-3, 1.0e-6

# quantity -> {column name: factor to SI}; the SI quantity: speed rad/s, torque N m, bmep Pa, bsfc kg/J, fuel kg/s
COLUMNS = {
    "speed": {"speed_rpm": RPM_RAD_S, "speed_rad_s": 1.0},
    "torque": {"torque_Nm": 1.0},
    "bmep": {"bmep_kPa": KPA_PA, "bmep_bar": BAR_PA, "bmep_MPa": MPA_PA, "bmep_Pa": 1.0},
    "bsfc": {"bsfc_g_kWh": 1.0 / G_KWH_PER_KG_J},
    "fuel_rate": {"fuel_rate_g_s": G_S_KG_S, "fuel_rate_kg_h": KG_H_KG_S, "fuel_rate_kg_s": 1.0},
}
LOAD_QUANTITIES = ("torque", "bmep")
FUEL_QUANTITIES = ("bsfc", "fuel_rate")
HEADER_KEYS = {
    "kind": f"'{KIND}' (required)",
    "name": "the map's name (default: the file name)",
    "source": "where the data come from (required)",
    "engine": "the engine, in words",
    "displacement_l": "total swept volume [l] (or displacement_cm3; one of them required)",
    "displacement_cm3": "total swept volume [cm3]",
    "n_cylinders": "number of cylinders",
    "fuel_lhv_MJ_kg": "lower heating value of the fuel the source used [MJ/kg]",
    "full_load": "the full-load curve: {speed column: [...], load column: [...]} (required)",
    "motored": "motored (friction) torque, positive: {speed column: [...], torque_Nm or fmep column: [...]}",
    "notes": "free text (caveats, conditions)",
}
FMEP_COLUMNS = {"fmep_kPa": KPA_PA, "fmep_bar": BAR_PA, "fmep_Pa": 1.0}  # motored curve given as friction MEP


def _all_columns() -> dict[str, tuple[str, float]]:
    return {col: (q, f) for q, cols in COLUMNS.items() for col, f in cols.items()}


def _allowed_text() -> str:
    return ", ".join([*(_all_columns()), FLAG_COLUMN])


@dataclass(frozen=True)
class MeasuredMap:
    """A measured steady fuel map (SI arrays, one entry per cell of the file, in file order).

    ``inside`` marks the cells at or below the full-load curve: the data. The full-load curve and the optional
    motored torque are given at their own speeds."""

    name: str
    source: str
    path: str
    displacement_m3: float
    speed_rad_s: np.ndarray
    torque_Nm: np.ndarray
    bsfc_kg_J: np.ndarray
    inside: np.ndarray
    full_load_speed_rad_s: np.ndarray
    full_load_torque_Nm: np.ndarray
    motored_speed_rad_s: np.ndarray | None = None
    motored_torque_Nm: np.ndarray | None = None
    engine: str = ""
    n_cylinders: int | None = None
    fuel_lhv_J_kg: float | None = None
    notes: str = ""
    columns: tuple[str, ...] = field(default=())  # the file's columns, as written

    # ---- SI figures -----------------------------------------------------------------------------------------
    @property
    def power_W(self) -> np.ndarray:
        """Brake power [W] of every cell: T omega."""
        return self.torque_Nm * self.speed_rad_s

    @property
    def fuel_rate_kg_s(self) -> np.ndarray:
        """Fuel mass flow [kg/s] of every cell: BSFC x power."""
        return self.bsfc_kg_J * self.power_W

    @property
    def bmep_Pa(self) -> np.ndarray:
        """Brake mean effective pressure [Pa] of every cell: 4 pi T / V_d (four-stroke)."""
        return FOUR_PI * self.torque_Nm / self.displacement_m3

    def inside_full_load(self) -> np.ndarray:
        """Boolean mask of the cells at or below the full-load curve (the data; the others are never compared)."""
        return self.inside.copy()

    def full_load_torque_at(self, speed_rad_s) -> np.ndarray:
        """Full-load brake torque [N m] at ``speed_rad_s`` [rad/s]: linear between the curve's points."""
        return np.interp(speed_rad_s, self.full_load_speed_rad_s, self.full_load_torque_Nm)

    def load_fraction(self) -> np.ndarray:
        """Brake torque / full-load torque at the cell's speed, every cell [-]."""
        return self.torque_Nm / self.full_load_torque_at(self.speed_rad_s)

    def motored_torque_at(self, speed_rad_s) -> np.ndarray | None:
        """Motored (friction) torque [N m] at ``speed_rad_s``, linear between its points; None when not given."""
        if self.motored_torque_Nm is None:
            return None
        return np.interp(speed_rad_s, self.motored_speed_rad_s, self.motored_torque_Nm)

    # ---- engineering-unit views (edges) -----------------------------------------------------------------------
    @property
    def speed_rpm(self) -> np.ndarray:
        """Speed of every cell [r/min]."""
        return self.speed_rad_s / RPM_RAD_S

    @property
    def bsfc_g_kWh(self) -> np.ndarray:
        """BSFC of every cell [g/kWh]."""
        return self.bsfc_kg_J * G_KWH_PER_KG_J

    @property
    def full_load_speed_rpm(self) -> np.ndarray:
        """Speeds of the full-load curve [r/min]."""
        return self.full_load_speed_rad_s / RPM_RAD_S

    def speeds_rpm(self) -> np.ndarray:
        """The distinct speeds of the cells [r/min], ascending."""
        return np.unique(np.round(self.speed_rpm, 6))  # the file's speeds (r/min -> rad/s -> r/min rounding)

    def at_speed(self, speed_rpm: float, data_only: bool = True) -> np.ndarray:
        """Indices of the cells at ``speed_rpm`` (only the data cells unless ``data_only=False``), by load."""
        sel = np.isclose(self.speed_rpm, speed_rpm, rtol=0.0, atol=1e-9 * max(1.0, abs(speed_rpm)))
        if data_only:
            sel &= self.inside
        return np.flatnonzero(sel)

    def describe(self) -> str:
        """One line: name, cells, data cells, speed range, source."""
        n = self.speeds_rpm()
        return (
            f"measured map '{self.name}': {self.inside.sum()} data cells of {self.inside.size}, {n[0]:g}-{n[-1]:g} "
            f"r/min, {self.displacement_m3 / L_M3:g} l; source: {self.source}"
        )


# ---------------------------------------------------------------------------------------------------------------
# the reader
# ---------------------------------------------------------------------------------------------------------------
def available_measured_maps() -> list[str]:
    """Names of the measured maps shipped with the package (``params/sets/measured_maps/*.csv``)."""
    folder = sets_dir() / MAPS_FOLDER
    return sorted(p.stem for p in folder.glob(f"*{SUFFIX}")) if folder.is_dir() else []


def resolve_measured_map(name_or_path: str | os.PathLike) -> Path:
    """The file a user's value means: a path (ending in .csv, or existing), else a shipped map's name."""
    p = Path(name_or_path)
    if p.suffix == SUFFIX or p.exists():
        if not p.is_file():
            raise InputError(f"measured map {p}: no such file", key="map")
        return p
    cand = sets_dir() / MAPS_FOLDER / f"{name_or_path}{SUFFIX}"
    if cand.is_file():
        return cand
    from mobilecosim.resolve import did_you_mean

    valid = available_measured_maps()
    raise InputError(
        f"map={str(name_or_path)!r}: no such file and no shipped measured map of that name; shipped maps: "
        f"{', '.join(valid) or 'none'}.{did_you_mean(name_or_path, valid)}",
        key="map",
    )


def load_measured_map(name_or_path: str | os.PathLike) -> MeasuredMap:
    """Read a measured map (shipped name or CSV path; docs/measured_maps.md); InputError in one line if malformed."""
    path = resolve_measured_map(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"measured map {path}: cannot be read ({exc})") from None
    return parse_measured_map(text, str(path))


def _fail(where: str, msg: str) -> InputError:
    return InputError(f"measured map {where}: {msg}")


def _split_header(text: str, where: str) -> tuple[str, list[tuple[int, str]]]:
    """(YAML text of the leading comment lines, [(line number, line)] of the table)."""
    header, table = [], []
    in_header = True
    for i, line in enumerate(text.splitlines(), start=1):
        if in_header and line.startswith("#"):
            body = line[1:]
            header.append(body[1:] if body.startswith(" ") else body)
            continue
        in_header = False
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            raise _fail(f"{where}:{i}", "comment line inside the table: the header is the leading '#' lines only")
        table.append((i, line))
    return "\n".join(header), table


def _number(text: str, where: str, what: str, *, positive: bool = True) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise _fail(where, f"{what}={text!r} is not a number") from None
    if not math.isfinite(v):
        raise _fail(where, f"{what}={text!r} must be a finite number")
    if positive and v <= 0.0:
        raise _fail(where, f"{what}={v:g} is out of range: allowed > 0")
    return v


def _column_kind(name: str, where: str) -> tuple[str, float]:
    """(quantity, factor to SI) of a column name; one-line errors for a missing or unknown unit or column."""
    cols = _all_columns()
    if name in cols:
        return cols[name]
    for q, options in {**COLUMNS, "fmep": FMEP_COLUMNS}.items():
        if name == q or name.startswith(q + "_"):
            unit = name[len(q) + 1 :]
            if not unit:
                return _raise_unit(where, name, q, options, "has no unit")
            if q != "fmep":
                return _raise_unit(where, name, q, options, f"has the unit '{unit}', not one of")
    raise _fail(where, f"unknown column '{name}'; allowed columns: {_allowed_text()}")


def _raise_unit(where: str, name: str, q: str, options: dict, what: str):
    if what == "has no unit":
        raise _fail(where, f"column '{name}' has no unit: name it {' or '.join(options)}")
    raise _fail(where, f"column '{name}' {what} {', '.join(options)}")


def _curve(header: dict, key: str, where: str, allowed_loads: dict[str, float]) -> tuple[np.ndarray, np.ndarray, str]:
    """(speeds rad/s, values SI, load column name) of a header curve {speed column: [...], load column: [...]}."""
    cur = header[key]
    w = f"{where} header '{key}'"
    if not isinstance(cur, dict) or len(cur) != 2:
        raise _fail(w, f"expected {{speed column: [...], load column: [...]}}, got {cur!r}")
    speed_cols = [k for k in cur if k in COLUMNS["speed"]]
    if len(speed_cols) != 1:
        raise _fail(w, f"needs one speed column ({', '.join(COLUMNS['speed'])}), got {', '.join(map(str, cur))}")
    sc = speed_cols[0]
    (lc,) = [k for k in cur if k != sc]
    if lc not in allowed_loads:
        _column_kind(str(lc), w)  # unknown / unit missing in the usual words
        raise _fail(w, f"column '{lc}' is not allowed here; allowed: {', '.join(allowed_loads)}")
    n, v = cur[sc], cur[lc]
    if not isinstance(n, list) or not isinstance(v, list) or len(n) != len(v) or len(n) < 2:
        raise _fail(w, f"'{sc}' and '{lc}' must be lists of the same length, at least 2 points")
    ns = np.array([_number(x, w, f"{sc}[{i}]") for i, x in enumerate(n)]) * COLUMNS["speed"][sc]
    vs = np.array([_number(x, w, f"{lc}[{i}]") for i, x in enumerate(v)]) * allowed_loads[lc]
    d = np.diff(ns)
    if np.any(d <= 0.0):
        i = int(np.flatnonzero(d <= 0.0)[0]) + 1
        raise _fail(w, f"{sc}[{i}]={n[i]} after {n[i - 1]}: speeds must be strictly ascending")
    return ns, vs, str(lc)


def parse_measured_map(text: str, where: str = "<text>") -> MeasuredMap:
    """Parse the content of a measured-map file (``where`` names it in errors); see the module docstring."""
    htext, table = _split_header(text, where)
    try:
        header = load_yaml(htext) if htext.strip() else None
    except yaml.YAMLError as exc:
        from mobilecosim.params.validation import yaml_error_text

        raise InputError(yaml_error_text("measured map header of", where, exc)) from None
    if not isinstance(header, dict):
        raise _fail(
            where,
            f"no YAML header: the leading '#' lines must hold at least 'kind: {KIND}', 'source', "
            "'displacement_l' and 'full_load' (docs/measured_maps.md)",
        )
    unknown = [k for k in header if k not in HEADER_KEYS]
    if unknown:
        raise _fail(where, f"unknown header key '{unknown[0]}'; allowed: {', '.join(HEADER_KEYS)}")
    if header.get("kind") != KIND:
        raise _fail(where, f"header kind={header.get('kind')!r}: expected '{KIND}'")
    source = header.get("source")
    if not isinstance(source, str) or not source.strip():
        raise _fail(where, "header 'source' is missing or empty: say where the data come from")
    if ("displacement_l" in header) == ("displacement_cm3" in header):
        raise _fail(where, "header needs exactly one of 'displacement_l' and 'displacement_cm3'")
    dkey = "displacement_l" if "displacement_l" in header else "displacement_cm3"
    vd = _number(header[dkey], f"{where} header", dkey) * (L_M3 if dkey == "displacement_l" else CM3_M3)
    n_cyl = header.get("n_cylinders")
    if n_cyl is not None and (not isinstance(n_cyl, int) or isinstance(n_cyl, bool) or not 1 <= n_cyl <= 24):
        raise _fail(f"{where} header", f"n_cylinders={n_cyl!r}: allowed an integer in [1, 24]")
    lhv = header.get("fuel_lhv_MJ_kg")
    lhv_J = None if lhv is None else _number(lhv, f"{where} header", "fuel_lhv_MJ_kg") * 1e6
    if "full_load" not in header:
        raise _fail(
            where,
            "header 'full_load' is missing: give the full-load curve {speed_rpm: [...], torque_Nm: "
            "[...]} (or a bmep column)",
        )
    loads = {**COLUMNS["torque"], **COLUMNS["bmep"]}
    fl_n, fl_v, fl_col = _curve(header, "full_load", where, loads)
    fl_t = fl_v if fl_col in COLUMNS["torque"] else fl_v * vd / FOUR_PI
    mot_n = mot_t = None
    if header.get("motored") is not None:
        mot_n, mot_v, mcol = _curve(header, "motored", where, {**COLUMNS["torque"], **FMEP_COLUMNS})
        mot_t = mot_v if mcol in COLUMNS["torque"] else mot_v * vd / FOUR_PI

    # ---- the table ----------------------------------------------------------------------------------------------
    if not table:
        raise _fail(where, "no table: after the header comes a CSV header line and at least one row")
    rows = list(csv.reader(io.StringIO("\n".join(line for _, line in table))))
    head_line, names = table[0][0], [c.strip() for c in rows[0]]
    hw = f"{where}:{head_line}"
    kinds: dict[str, tuple[str, float, int]] = {}  # quantity -> (column, factor, index)
    flag_idx = None
    for j, name in enumerate(names):
        if name == FLAG_COLUMN:
            if flag_idx is not None:
                raise _fail(hw, f"column '{name}' given twice")
            flag_idx = j
            continue
        q, f = _column_kind(name, hw)
        if q in kinds:
            raise _fail(hw, f"columns '{kinds[q][0]}' and '{name}' give the same quantity: give one")
        kinds[q] = (name, f, j)
    if "speed" not in kinds:
        raise _fail(hw, f"no speed column: add one of {', '.join(COLUMNS['speed'])}")
    lq = [q for q in LOAD_QUANTITIES if q in kinds]
    fq = [q for q in FUEL_QUANTITIES if q in kinds]
    if len(lq) != 1:
        what = "no load column" if not lq else f"two load columns ({kinds[lq[0]][0]}, {kinds[lq[1]][0]})"
        raise _fail(hw, f"{what}: give one of {', '.join([*COLUMNS['torque'], *COLUMNS['bmep']])}")
    if len(fq) != 1:
        what = "no fuel column" if not fq else f"two fuel columns ({kinds[fq[0]][0]}, {kinds[fq[1]][0]})"
        raise _fail(hw, f"{what}: give one of {', '.join([*COLUMNS['bsfc'], *COLUMNS['fuel_rate']])}")
    (sc, sf, si), (lc, lf, li), (fc, ff, fi) = kinds["speed"], kinds[lq[0]], kinds[fq[0]]
    speed, load, fuel, flags = [], [], [], []
    for (lineno, _), cells in zip(table[1:], rows[1:]):
        w = f"{where}:{lineno}"
        if len(cells) != len(names):
            raise _fail(w, f"{len(cells)} cells, the header line has {len(names)} columns ({', '.join(names)})")
        speed.append(_number(cells[si].strip(), w, sc) * sf)
        load.append(_number(cells[li].strip(), w, lc) * lf)
        fuel.append(_number(cells[fi].strip(), w, fc) * ff)
        if flag_idx is not None:
            c = cells[flag_idx].strip()
            if c not in ("0", "1"):
                raise _fail(w, f"{FLAG_COLUMN}={c!r}: allowed 0 or 1")
            flags.append(c == "1")
    if not speed:
        raise _fail(where, "the table has a header line but no rows")
    speed_a, load_a, fuel_a = np.array(speed), np.array(load), np.array(fuel)
    lines = [ln for ln, _ in table[1:]]
    su, lu = sc, lc  # values in the file's units for the messages
    for k in range(1, speed_a.size):
        w = f"{where}:{lines[k]}"
        if speed_a[k] < speed_a[k - 1]:
            raise _fail(
                w,
                f"{su}={speed_a[k] / sf:g} after {speed_a[k - 1] / sf:g}: the grid is not monotonic "
                f"(rows sorted by speed, then by load, both ascending)",
            )
        if speed_a[k] == speed_a[k - 1] and load_a[k] <= load_a[k - 1]:
            raise _fail(
                w,
                f"{lu}={load_a[k] / lf:g} after {load_a[k - 1] / lf:g} at {su}={speed_a[k] / sf:g}: the "
                f"grid is not monotonic (at one speed, loads strictly ascending)",
            )
    torque = load_a if lq[0] == "torque" else load_a * vd / FOUR_PI
    if fq[0] == "bsfc":
        bsfc = fuel_a
    else:
        bsfc = fuel_a / (torque * speed_a)  # kg/s / W
    lo, hi = fl_n[0], fl_n[-1]
    for k in range(speed_a.size):
        if not lo * (1 - 1e-12) <= speed_a[k] <= hi * (1 + 1e-12):
            raise _fail(
                f"{where}:{lines[k]}",
                f"{su}={speed_a[k] / sf:g} lies outside the full-load curve's "
                f"speeds {lo / sf:g}-{hi / sf:g}: extend the header's full_load",
            )
    t_fl = np.interp(speed_a, fl_n, fl_t)
    inside = torque <= t_fl * (1.0 + FULL_LOAD_REL_TOL)
    if flags:
        for k, (f, ins) in enumerate(zip(flags, inside)):
            if f == bool(ins):
                w = f"{where}:{lines[k]}"
                rel = "above" if not ins else "at or below"
                raise _fail(
                    w,
                    f"{FLAG_COLUMN}={int(f)} but {lu}={load_a[k] / lf:g} lies {rel} the full-load curve "
                    f"({t_fl[k]:.4g} N m at {su}={speed_a[k] / sf:g}); the mark must agree with the curve",
                )
    if not inside.any():
        raise _fail(where, "every cell lies above the full-load curve: no data")
    return MeasuredMap(
        name=str(header.get("name") or Path(where).stem),
        source=" ".join(source.split()),
        path=where,
        displacement_m3=vd,
        speed_rad_s=speed_a,
        torque_Nm=torque,
        bsfc_kg_J=bsfc,
        inside=inside,
        full_load_speed_rad_s=fl_n,
        full_load_torque_Nm=fl_t,
        motored_speed_rad_s=mot_n,
        motored_torque_Nm=mot_t,
        engine=" ".join(str(header.get("engine", "")).split()),
        n_cylinders=n_cyl,
        fuel_lhv_J_kg=lhv_J,
        notes=" ".join(str(header.get("notes", "")).split()),
        columns=tuple(names),
    )
