"""Unit conversions used at the edges (CLI, files, reports). Inside the package everything is SI."""

import math

BAR_PA = 1.0e5                      # 1 bar in Pa
L_MIN_M3_S = 1.0e-3 / 60.0          # 1 l/min in m^3/s
RPM_RAD_S = 2.0 * math.pi / 60.0    # 1 r/min in rad/s
CM3_M3 = 1.0e-6                     # 1 cm^3 in m^3
MG_KG = 1.0e-6                      # 1 mg in kg
KW_W = 1.0e3                        # 1 kW in W
G_KWH_PER_KG_J = 3.6e9              # bsfc [g/kWh] = mdot [kg/s] / P [W] * 3.6e9


def bar_to_pa(p_bar: float) -> float:
    """Pressure in bar -> Pa."""
    return p_bar * BAR_PA


def pa_to_bar(p_pa: float) -> float:
    """Pressure in Pa -> bar."""
    return p_pa / BAR_PA


def lmin_to_m3s(q_l_min: float) -> float:
    """Volume flow in l/min -> m^3/s."""
    return q_l_min * L_MIN_M3_S


def m3s_to_lmin(q_m3_s: float) -> float:
    """Volume flow in m^3/s -> l/min."""
    return q_m3_s / L_MIN_M3_S


def rpm_to_rad_s(n_rpm: float) -> float:
    """Rotational speed in r/min -> rad/s."""
    return n_rpm * RPM_RAD_S


def rad_s_to_rpm(omega_rad_s: float) -> float:
    """Rotational speed in rad/s -> r/min."""
    return omega_rad_s / RPM_RAD_S


def bsfc_g_kwh(mdot_fuel_kg_s: float, power_w: float) -> float:
    """Specific fuel consumption in g/kWh from fuel mass flow [kg/s] and power [W] (nan-free: power must be > 0)."""
    return mdot_fuel_kg_s / power_w * G_KWH_PER_KG_J
