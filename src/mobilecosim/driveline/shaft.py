"""Engine–pump shaft: one rigid inertia, J * domega/dt = T_engine - T_pump - T_external.

Discretised at the master's macro step h with the speed held during the step (the paper's scheme: the engine and the
pump see a constant speed over each 2 ms step), then updated by explicit Euler:

    omega_{k+1} = omega_k + h * (Tbar_engine - Tbar_pump - T_ext) / J

where Tbar are the mean torques the components returned over the step. A pump drive ratio i (gearbox or belt
between engine and pump, ``pump_drive_ratio_1``; lossless, its inertia lumped in ``coupling_inertia_kg_m2``) runs
the pump at omega_pump = i omega and puts Tbar_pump = i T_pump (the torque at the pump shaft reflected to the
engine shaft) into the balance; ``pump_inertia_kg_m2`` is then the pump's inertia reflected to the engine shaft
(i^2 J_pump). docs/theory/cosim.md, "Pump drive ratio". The work each component exchanged in the
step is Tbar * omega_k * h, so the kinetic-energy change differs from the work balance by J*(domega)^2/2 per step
(second order in h); the energy bookkeeping reports it.
"""

from __future__ import annotations

from mobilecosim.params.schema import P, ParameterSet, load_set


class ShaftParams(ParameterSet):
    """Rotating inertia of engine (crank, flywheel), coupling and pump rotating group."""

    kind = "driveline"
    engine_inertia_kg_m2: float = P(unit="kg m^2", doc="crankshaft + flywheel inertia", gt=0.0, le=20.0)
    coupling_inertia_kg_m2: float = P(unit="kg m^2", doc="flexible coupling / bell housing", ge=0.0, le=5.0)
    pump_inertia_kg_m2: float = P(unit="kg m^2", doc="pump barrel, pistons, shaft", ge=0.0, le=5.0)
    speed_min_rpm: float = P(unit="r/min", doc="below this the run stops (stall)", ge=0.0, le=2000.0)
    speed_max_rpm: float = P(unit="r/min", doc="above this the run stops (overspeed)", gt=1000.0, le=6000.0)
    pump_drive_ratio_1: float = P(unit="1", doc="pump drive ratio i = pump speed / engine speed (gearbox or belt; "
                                  "1: pump on the crankshaft); the pump's torque acts on the engine as i T_pump",
                                  gt=0.2, le=5.0, default=1.0)

    @property
    def inertia_kg_m2(self) -> float:
        """Total inertia on the shaft [kg m^2]."""
        return self.engine_inertia_kg_m2 + self.coupling_inertia_kg_m2 + self.pump_inertia_kg_m2


def load_shaft(name_or_path: str = "default") -> ShaftParams:
    """Load a shipped driveline set by name, or a YAML file."""
    return load_set(ShaftParams, name_or_path)
