"""Engine–pump shaft: one rigid inertia J = J_engine + J_coupling + J_pump, J dω/dt = T_engine − T_pump − T_ext.

The update (:func:`shaft_speed_after`, the one copy that the compiled master loop, ``cosim/kernel.py`` step 5 of
each tick, and the shaft FMU, ``fmi/slaves.py::ShaftSlave``, both call) is an explicit, energy-consistent first-order
step, not explicit Euler. Over a tick of length h the engine and the circuit run at the held speed ω_k and return
their mean torques T̄_e (brake) and T̄_p (pump shaft); the external torque T_ext (positive brakes) is held too. The
net work at the held speed, W = (T̄_e − T̄_p − T_ext) ω_k h, sets the new speed through the kinetic energy:

    ½ J (ω_{k+1}² − ω_k²) = W    →    ω_{k+1} = √(ω_k² + 2 W / J),   ω_{k+1} = 0 when ω_k² + 2 W / J ≤ 0

so the kinetic energy changes by exactly the work the components report for the tick (explicit Euler,
ω_k + h ΔT / J, would create ½ J Δω² per tick). Its angular-momentum residual against J Δω = ΔT h is second order,
−ΔT h Δω / (ω_k + ω_{k+1}) ≈ −J Δω² / (2 ω_k) per tick; the master accumulates it
(``shaft_momentum_residual_N_m_s``; docs/theory/cosim.md).

Limits: the speed itself is never clipped. The master stops the run after a tick whose ω_{k+1} is outside
[``speed_min_rpm``, ``speed_max_rpm``] of this set (or not finite) and reports a stall or over-speed event; the shaft
FMU holds the shaft at 0 (``stalled_1``) once ω falls below ``speed_min_rpm``. With the FMU's ``work_inputs`` W is the
engine's minus the pump's cumulative shaft work over the step (less T_ext ω_k h) instead of the torque form.

A pump drive ratio i (gearbox or belt between engine and pump, ``pump_drive_ratio_1``; lossless, its inertia lumped
in ``coupling_inertia_kg_m2``) runs the pump at ω_pump = i ω and puts T̄_p = i T_pump (the torque at the pump shaft
reflected to the engine shaft) into the balance; ``pump_inertia_kg_m2`` is then the pump's inertia reflected to the
engine shaft (i² J_pump). docs/theory/cosim.md, "Pump drive ratio".
"""

from __future__ import annotations

import math

from numba import njit

from mobilecosim.params.schema import P, ParameterSet, load_set


class ShaftParams(ParameterSet):
    """Rotating inertia of engine (crank, flywheel), coupling and pump rotating group."""

    kind = "driveline"
    engine_inertia_kg_m2: float = P(unit="kg m^2", doc="crankshaft + flywheel inertia", gt=0.0, le=20.0)
    coupling_inertia_kg_m2: float = P(unit="kg m^2", doc="flexible coupling / bell housing", ge=0.0, le=5.0)
    pump_inertia_kg_m2: float = P(unit="kg m^2", doc="pump barrel, pistons, shaft", ge=0.0, le=5.0)
    speed_min_rpm: float = P(unit="r/min", doc="below this the run stops (stall)", ge=0.0, le=2000.0)
    speed_max_rpm: float = P(unit="r/min", doc="above this the run stops (overspeed)", gt=1000.0, le=6000.0)
    pump_drive_ratio_1: float = P(
        unit="1",
        doc="pump drive ratio i = pump speed / engine speed (gearbox or belt; "
        "1: pump on the crankshaft); the pump's torque acts on the engine as i T_pump",
        gt=0.2,
        le=5.0,
        default=1.0,
    )

    @property
    def inertia_kg_m2(self) -> float:
        """Total inertia on the shaft [kg m^2]."""
        return self.engine_inertia_kg_m2 + self.coupling_inertia_kg_m2 + self.pump_inertia_kg_m2


@njit(cache=True, inline="always")
def shaft_speed_after(omega_rad_s, work_net_J, inertia_kg_m2):
    """Shaft speed [rad/s] after a step from ``omega_rad_s`` [rad/s] in which the net work ``work_net_J`` [J] went
    into the inertia ``inertia_kg_m2`` [kg m^2]: √(ω² + 2 W / J), or 0 when that radicand is ≤ 0 (the shaft has
    stopped). Compiled inline into the master loop; the shaft FMU runs the same source as Python (``.py_func``),
    which gives the same IEEE 754 result."""
    w2 = omega_rad_s * omega_rad_s + 2.0 * work_net_J / inertia_kg_m2
    return math.sqrt(w2) if w2 > 0.0 else 0.0


def load_shaft(name_or_path: str = "default") -> ShaftParams:
    """Load a shipped driveline set by name, or a YAML file."""
    return load_set(ShaftParams, name_or_path)
