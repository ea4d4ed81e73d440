"""BSFC against load at fixed speed (the engine's load characteristic), from the crank-angle model.

At each speed the fuel per cycle is stepped from a fraction of the calibrated full-load fuel up to full load, with
the calibrated (static) injection timing of that speed, each point warm-started from the previous one. Load is the
brake torque over the full-load brake torque at that speed (= BMEP over full-load BMEP). The summary gives the
minimum BSFC on the grid, the load where it lies, and the rise from that minimum to full load; points with no
positive brake torque have no BSFC and are left out of the minimum.

The physics that shapes the curve (docs/theory/engine.md, "Load characteristic"): the friction and pumping losses
are nearly independent of load, so the mechanical efficiency rises with load, while the indicated efficiency falls
as the combustion gets longer with the equivalence ratio (Woschni-Anisits duration, Watson's slower diffusion burn).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, Engine, PointResult
from mobilecosim.errors import InputError

DEFAULT_SPEEDS_RPM = (1200.0, 1700.0, 2200.0)
DEFAULT_FUEL_FRACTIONS = tuple(round(0.25 + 0.05 * i, 2) for i in range(16))  # 0.25 .. 1.00 of full-load fuel


@dataclass
class PartLoadCurve:
    """Points of one speed (ascending fuel) with their load fraction and the BSFC summary."""

    speed_rpm: float
    fuel_fractions: np.ndarray
    points: list[PointResult] = field(repr=False)

    @property
    def load(self) -> np.ndarray:
        """Brake torque / full-load brake torque [-] of every point."""
        tq = np.array([p.torque_Nm for p in self.points])
        return tq / tq[-1]

    @property
    def bsfc_g_kWh(self) -> np.ndarray:
        """BSFC [g/kWh] of every point; NaN where the brake torque is not positive."""
        return np.array([p.bsfc_g_kWh if p.torque_Nm > 0.0 else np.nan for p in self.points])

    def summary(self) -> dict:
        """Minimum BSFC [g/kWh], the load [-] where it lies, full-load BSFC and the rise to full load [%]."""
        b = self.bsfc_g_kWh
        i = int(np.nanargmin(b))
        return {
            "speed_rpm": self.speed_rpm,
            "min_bsfc_g_kWh": float(b[i]),
            "load_at_min": float(self.load[i]),
            "fuel_fraction_at_min": float(self.fuel_fractions[i]),
            "bsfc_full_load_g_kWh": float(b[-1]),
            "rise_to_full_load_pct": float(100.0 * (b[-1] / b[i] - 1.0)),
        }

    def rows(self) -> list[dict]:
        """One plain dict per point (engineering units)."""
        out = []
        for x, ld, p in zip(self.fuel_fractions, self.load, self.points):
            out.append(
                {
                    "fuel_fraction": float(x),
                    "load": float(ld),
                    "torque_Nm": p.torque_Nm,
                    "power_kW": p.power_kW,
                    "bsfc_g_kWh": p.bsfc_g_kWh if p.torque_Nm > 0 else None,
                    "fuel_mg_per_cycle": p.fuel_mg_per_cycle,
                    "lambda": p.lambda_,
                    "pmax_bar": p.pmax_bar,
                    "burn_duration_deg": p.burn_duration_deg,
                    "indicated_efficiency": p.indicated_efficiency,
                    "combustion_efficiency": p.combustion_efficiency,
                    "mechanical_efficiency": p.brake_work_J / p.indicated_work_J if p.indicated_work_J > 0 else None,
                    "fmep_bar": p.fmep_bar,
                    "pmep_bar": p.pmep_bar,
                }
            )
        return out

    def to_dict(self) -> dict:
        return {**self.summary(), "points": self.rows()}


def part_load(
    engine: Engine,
    speeds_rpm=DEFAULT_SPEEDS_RPM,
    fuel_fractions=DEFAULT_FUEL_FRACTIONS,
    ca_step_deg: float = DEFAULT_CA_STEP_DEG,
) -> list[PartLoadCurve]:
    """Load sweep at each speed [r/min]; ``fuel_fractions`` of the calibrated full-load fuel, ascending, ending at 1."""
    fr = np.asarray(fuel_fractions, dtype=float)
    if fr.size < 3 or np.any(np.diff(fr) <= 0) or not (0.0 < fr[0]) or fr[-1] != 1.0:
        raise InputError(f"fuel_fractions={fr.tolist()}: need at least 3 ascending fractions in (0, 1] ending at 1.0")
    curves = []
    for n in speeds_rpm:
        n = float(n)
        fl = engine.full_load_fuel_mg(n)
        st = None
        pts = []
        for x in fr:
            r = engine.run_point(n, float(x) * fl, None, ca_step_deg, state=st)
            st = r.state
            pts.append(r)
        curves.append(PartLoadCurve(n, fr, pts))
    return curves
