"""Unit conversion factors used at the edges (CLI, files, reports). Inside the package everything is SI."""

import math

BAR_PA = 1.0e5  # 1 bar in Pa
L_MIN_M3_S = 1.0e-3 / 60.0  # 1 l/min in m^3/s
RPM_RAD_S = 2.0 * math.pi / 60.0  # 1 r/min in rad/s
DEG_RAD = math.pi / 180.0  # 1 deg in rad
KPA_PA = 1.0e3  # 1 kPa in Pa
MG_KG = 1.0e-6  # 1 mg in kg
KW_W = 1.0e3  # 1 kW in W
G_KWH_PER_KG_J = 3.6e9  # bsfc [g/kWh] = mdot [kg/s] / P [W] * 3.6e9


# unit of a user-facing key from its suffix (the package's naming rule: the unit is the end of the name);
# longest suffixes first. '_1' and '_rel' are dimensionless.
KEY_UNIT_SUFFIXES = (
    ("_deg_btdc", "deg BTDC"),
    ("_l_min", "l/min"),
    ("_m3_rev", "m^3/rev"),
    ("_g_kWh", "g/kWh"),
    ("_bar", "bar"),
    ("_rpm", "r/min"),
    ("_Nm", "N m"),
    ("_kW", "kW"),
    ("_pct", "%"),
    ("_deg", "deg"),
    ("_mg", "mg"),
    ("_Pa", "Pa"),
    ("_m3", "m^3"),
    ("_m2", "m^2"),
    ("_kg", "kg"),
    ("_K", "K"),
    ("_s", "s"),
    ("_m", "m"),
    ("_cycles", "engine cycles"),
    ("_1", ""),
    ("_rel", ""),
)


def unit_of_key(key: str) -> str:
    """Unit of a key named by the package's rule (``p_ls_bar`` -> 'bar', ``flow_l_min`` -> 'l/min', ``speed_rpm``
    -> 'r/min', ``rack_1`` -> ''); '' when the name carries no known unit."""
    name = str(key).rsplit(".", 1)[-1]
    for suffix, unit in KEY_UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return ""
