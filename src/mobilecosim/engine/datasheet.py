"""Data-sheet figures of the engine of paper Table 1 (copied from /work/shared/reference/paper_targets.yaml, which
transcribes Table 1 of the paper in /work/shared/seed/), and the smooth full-load torque curve built through them.

Full-load torque curve: the data sheet gives two points of the full-load curve, the maximum torque (228 N m at
1400 r/min) and the rated point (46.3 kW at 2200 r/min, i.e. 201.0 N m). The lowest-order smooth curve that has its
maximum at the stated maximum-torque point and passes through the rated point is the parabola

    T(n) = T_max - k (n - n_Tmax)^2,   k = (T_max - T_rated) / (n_rated - n_Tmax)^2.

It is used from 1000 to 2400 r/min; its values away from the two data-sheet points are "assumed typical"
(the shape of a naturally aspirated Diesel full-load curve, Heywood 1988 fig. 15-10: a broad maximum at 55-65 % of
rated speed, a moderate fall to rated speed). The full-load fuel per cycle at every speed is the fuel with which the
calibrated model delivers this torque at MBT timing; at 2200 r/min it is the data-sheet fuel (240 g/kWh x 46.3 kW).
"""

from __future__ import annotations

import math

N_CYLINDERS = 4                       # paper Table 1
RATED_POWER_KW = 46.3                 # paper Table 1
RATED_SPEED_RPM = 2200.0              # paper Table 1
BSFC_RATED_G_KWH = 240.0              # paper Table 1
MAX_TORQUE_NM = 228.0                 # paper Table 1
MAX_TORQUE_SPEED_RPM = 1400.0         # paper Table 1
SOI_RATED_DEG_BTDC = 13.0             # paper Table 1 (fuel injection timing at 2200 r/min)
DISPLACEMENT_CM3 = 3319.0             # paper Table 1


def rated_torque_Nm() -> float:
    """Brake torque at the rated point [N m] (46.3 kW at 2200 r/min)."""
    return RATED_POWER_KW * 1e3 / (RATED_SPEED_RPM * math.pi / 30.0)


def target_torque_Nm(speed_rpm: float) -> float:
    """Smooth full-load torque curve through the data-sheet points [N m] at ``speed_rpm`` [r/min]."""
    k = (MAX_TORQUE_NM - rated_torque_Nm()) / (RATED_SPEED_RPM - MAX_TORQUE_SPEED_RPM) ** 2
    return MAX_TORQUE_NM - k * (speed_rpm - MAX_TORQUE_SPEED_RPM) ** 2


def rated_fuel_mg_per_cycle() -> float:
    """Fuel per cylinder and cycle at the rated point [mg], from the data-sheet BSFC and power."""
    mdot_kg_s = BSFC_RATED_G_KWH * RATED_POWER_KW / 3.6e6          # g/kWh * kW -> g/h -> kg/s
    cycles_per_s = RATED_SPEED_RPM / 120.0                           # 4-stroke: one cycle per two revolutions
    return mdot_kg_s / (cycles_per_s * N_CYLINDERS) * 1e6
