"""Keys in the user's unit: a parameter may be given with another unit suffix than its SI key, and errors name it
back in the unit and key the user wrote.

Every parameter key ends in its SI unit (``displacement_max_m3_rev``, ``bore_m``, ``pc_setting_Pa``). A user who
writes ``displacement_max_cm3_rev: 45`` or ``pc_setting_bar: 280`` means the same parameter in an engineering unit;
:func:`to_si_key` finds the SI key and the conversion. The table lists the unit suffixes understood; a suffix is
tried only when the key as written is not a parameter of the schema, so native engineering keys
(``watson_duration_deg``, ``speed_min_rpm``) are never converted.
"""

from __future__ import annotations

from dataclasses import dataclass

from mobilecosim.units import BAR_PA, DEG_RAD, KPA_PA

# (user suffix, SI suffix, factor to SI, offset to SI, unit text) -- SI = user * factor + offset.
# Longer suffixes first so that e.g. '_cm3_rev' wins over '_rev'.
_ALIASES: tuple[tuple[str, str, float, float, str], ...] = (
    ("_cm3_rev", "_m3_rev", 1e-6, 0.0, "cm3/rev"),
    ("_l_rev", "_m3_rev", 1e-3, 0.0, "l/rev"),
    ("_MJ_kg", "_J_kg", 1e6, 0.0, "MJ/kg"),
    ("_kJ_kg", "_J_kg", 1e3, 0.0, "kJ/kg"),
    ("_g_cm3", "_kg_m3", 1e3, 0.0, "g/cm3"),
    ("_mm2_s", "_m2_s", 1e-6, 0.0, "mm2/s"),
    ("_cSt", "_m2_s", 1e-6, 0.0, "cSt"),
    ("_mm2", "_m2", 1e-6, 0.0, "mm2"),
    ("_cm2", "_m2", 1e-4, 0.0, "cm2"),
    ("_mm3", "_m3", 1e-9, 0.0, "mm3"),
    ("_cm3", "_m3", 1e-6, 0.0, "cm3"),
    ("_l", "_m3", 1e-3, 0.0, "l"),
    ("_mm", "_m", 1e-3, 0.0, "mm"),
    ("_cm", "_m", 1e-2, 0.0, "cm"),
    ("_bar", "_Pa", BAR_PA, 0.0, "bar"),
    ("_kPa", "_Pa", KPA_PA, 0.0, "kPa"),
    ("_MPa", "_Pa", 1e6, 0.0, "MPa"),
    ("_GPa", "_Pa", 1e9, 0.0, "GPa"),
    ("_degC", "_K", 1.0, 273.15, "degC"),
    ("_ms", "_s", 1e-3, 0.0, "ms"),
    ("_g", "_kg", 1e-3, 0.0, "g"),
    ("_deg", "_rad", DEG_RAD, 0.0, "deg"),
)


@dataclass(frozen=True)
class UserKey:
    """How a key the user wrote maps onto a schema key: SI = user * factor + offset."""

    user_key: str
    si_key: str
    factor: float
    offset: float
    unit: str

    def to_si(self, value):
        """The value in SI (lists element-wise; non-numbers unchanged so that validation reports them)."""
        if isinstance(value, bool):
            return value
        if isinstance(value, (int, float)):
            return value * self.factor + self.offset
        if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                    for v in value):
            return [v * self.factor + self.offset for v in value]
        return value

    def from_si(self, value: float) -> float:
        """A bound or value in SI back in the user's unit."""
        return (value - self.offset) / self.factor


def to_si_key(key: str, fields) -> UserKey | None:
    """The schema key and conversion for a key written with another unit suffix; None when none applies."""
    if key in fields:
        return None
    for usuf, sisuf, factor, offset, unit in _ALIASES:
        if key.endswith(usuf):
            cand = key[: -len(usuf)] + sisuf
            if cand in fields:
                return UserKey(key, cand, factor, offset, unit)
    return None
