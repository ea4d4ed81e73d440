"""FMI 2.0 model-description helpers for pythonfmu slaves: units (with display units) and unit-carrying variables.

pythonfmu writes a ``<Real>`` element with a start value only; :class:`UnitReal` adds ``unit`` (and the model
description gets a ``<UnitDefinitions>`` entry for every unit used, with SI base-unit exponents and the
engineering display units of this project: r/min, bar, l/min, mg, deg).
"""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Real

from mobilecosim.units import BAR_PA, DEG_RAD, L_MIN_M3_S, MG_KG, RPM_RAD_S

# unit name -> (SI base-unit exponents, [(display unit, factor display/SI)])
UNITS: dict[str, tuple[dict[str, int], list[tuple[str, float]]]] = {
    "s": ({"s": 1}, []),
    "1": ({}, []),
    "rad": ({"rad": 1}, [("deg", 1.0 / DEG_RAD)]),
    "rad/s": ({"rad": 1, "s": -1}, [("rpm", 1.0 / RPM_RAD_S)]),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, []),
    "Pa": ({"kg": 1, "m": -1, "s": -2}, [("bar", 1.0 / BAR_PA)]),
    "kg": ({"kg": 1}, [("mg", 1.0 / MG_KG), ("g", 1.0e3)]),
    "kg/s": ({"kg": 1, "s": -1}, [("g/s", 1.0e3)]),
    "m3/s": ({"m": 3, "s": -1}, [("l/min", 1.0 / L_MIN_M3_S)]),
    "m2": ({"m": 2}, [("mm2", 1.0e6)]),
    "J": ({"kg": 1, "m": 2, "s": -2}, [("kJ", 1.0e-3)]),
    "W": ({"kg": 1, "m": 2, "s": -3}, [("kW", 1.0e-3)]),
    "K": ({"K": 1}, []),
    "kg.m2": ({"kg": 1, "m": 2}, []),
    "1/(rad/s)": ({"rad": -1, "s": 1}, []),
    "1/rad": ({"rad": -1}, []),
}


class UnitReal(Real):
    """A pythonfmu Real that also writes ``unit`` (one of :data:`UNITS`)."""

    def __init__(self, name: str, unit: str | None = None, **kwargs):
        super().__init__(name, **kwargs)
        if unit is not None and unit not in UNITS:
            raise ValueError(f"unit '{unit}' not in mobilecosim.fmi.variables.UNITS")
        self.unit = unit

    def to_xml(self) -> Element:
        el = super().to_xml()
        if self.unit is not None:
            el.find("Real").set("unit", self.unit)
        return el


def unit_definitions(units: set[str]) -> Element:
    """The ``<UnitDefinitions>`` element for the units used."""
    root = Element("UnitDefinitions")
    for name in sorted(units):
        base, display = UNITS[name]
        u = SubElement(root, "Unit", {"name": name})
        SubElement(u, "BaseUnit", {k: str(v) for k, v in base.items()})
        for dname, factor in display:
            SubElement(u, "DisplayUnit", {"name": dname, "factor": f"{factor:.16g}"})
    return root
