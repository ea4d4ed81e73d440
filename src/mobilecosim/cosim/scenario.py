"""Scenario files: what a coupled run is asked to do, validated like parameter sets.

YAML, engineering units in the names. A profile is a constant or a list of ``[t_s, value]`` points, linearly
interpolated, with a step written as two points at the same time::

    name: load_step
    duration_s: 10
    target_speed_rpm: 2200
    flow_demand_l_min: [[0, 20], [3, 20], [3, 120]]
    load_pressure_bar: 150
    external_torque_Nm: 0
"""

from __future__ import annotations

from pathlib import Path
from typing import Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationInfo, field_validator, model_validator

from mobilecosim.errors import InputError, range_text
from mobilecosim.hydraulics.limits import P_LS_MAX_BAR, PUMP_TORQUE_LIMIT_MAX_NM
from mobilecosim.params.validation import read_yaml, validate_mapping
from mobilecosim.units import unit_of_key

Profile = Union[float, list[tuple[float, float]]]

# allowed value range of each profile in the file, in the field's unit, whatever system runs it (the system's own
# limits, e.g. its engine's speed range, are checked when it runs the scenario: scenario_limits)
# speeds: any engine the model accepts (engine.params: speed_min_rpm >= 300, speed_max_rpm <= 6000 r/min); the
# machine's own range (engine, driveline) is checked by scenario_limits
SPEED_RANGE_RPM = (300.0, 6000.0)
PROFILE_RANGES = {
    "target_speed_rpm": SPEED_RANGE_RPM,
    "flow_demand_l_min": (0.0, 250.0),
    "valve_opening_1": (0.0, 1.0),
    "load_pressure_bar": (0.0, P_LS_MAX_BAR),
    "external_torque_Nm": (-500.0, 1000.0),
    "pump_torque_limit_Nm": (0.0, PUMP_TORQUE_LIMIT_MAX_NM),
    "underspeed_cut_on_1": (0.0, 1.0),
}


def _points(v) -> list[tuple[float, float]]:
    return [(0.0, float(v))] if isinstance(v, (int, float)) else [(float(a), float(b)) for a, b in v]


def profile_range_error(name: str, v, lo: float, hi: float, why: str = "") -> str | None:
    """Message naming the first point of profile ``name`` outside [lo, hi] (in the key's unit, with its time), or
    None when every point is inside."""
    unit = unit_of_key(name)
    u = f" {unit}" if unit else ""
    pts = _points(v)
    for t, val in pts:
        if not (lo <= val <= hi) or not np.isfinite(val):
            at = f" at t={t:g} s" if len(pts) > 1 or t != 0.0 else ""
            return f"{name}={val:g}{u}{at} is out of range: allowed {range_text(lo, hi, unit=unit)}" + (
                f" ({why})" if why else ""
            )
    return None


def _check_profile(name: str, v, lo: float, hi: float):
    pts = _points(v)
    if not pts:
        raise ValueError("empty profile")
    ts = [p[0] for p in pts]
    if any(b < a for a, b in zip(ts, ts[1:])):
        raise ValueError(f"profile times must be non-decreasing, got {ts}")
    if ts[0] < 0:
        raise ValueError(f"profile time {ts[0]} s < 0")
    msg = profile_range_error(name, v, lo, hi)
    if msg:
        raise ValueError(msg)
    return pts


class ExternalFMU(BaseModel):
    """An FMU (FMI 2.0 co-simulation) the master drives at its communication step (docs/fmi.md).

    ``inputs`` maps each FMU input variable to the master signal it is set from, ``outputs`` each FMU output
    variable to the master destination it writes (docs/fmi.md lists both), ``start`` FMU variables set from master
    signals at the start (in initialization mode), ``parameters`` FMU variables set to fixed values (SI). The file
    must exist when the scenario is read; ``allow_unit_mismatch`` accepts declared units that differ from the
    signals' (checked when the FMU is opened)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    fmu: str = Field(description="path of the .fmu file (relative paths: from the scenario file's folder)")
    name: str | None = Field(
        default=None, pattern=r"^[A-Za-z_][A-Za-z0-9_]*$", description="block name (default: the FMU's model name)"
    )
    period_s: float = Field(gt=0.0, le=10.0, description="communication step [s], a multiple of the macro step")
    inputs: dict[str, str] = Field(default_factory=dict, description="FMU input variable: master signal")
    outputs: dict[str, str] = Field(description="FMU output variable: master destination")
    start: dict[str, str] = Field(default_factory=dict, description="FMU variable: master signal at the start")
    parameters: dict[str, Union[bool, int, float, str]] = Field(default_factory=dict, description="FMU variable: value")
    record: list[str] = Field(default_factory=list, description="further FMU outputs to record")
    allow_unit_mismatch: bool = Field(
        default=False,
        description="accept FMU variables whose declared unit is not the unit of the signal they are wired to",
    )

    @field_validator("fmu")
    @classmethod
    def _v_fmu_file(cls, v: str) -> str:
        # here, while the scenario is read, not after the machine is built and FMPy imported
        if not Path(v).is_file():
            raise ValueError(f"FMU file {v} does not exist" if not Path(v).exists() else f"{v} is not a file")
        return v


class Scenario(BaseModel):
    """A coupled run: duration and input profiles (engineering units at this edge)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = "scenario"
    description: str = ""
    duration_s: float = Field(gt=0.0, le=3600.0, description="physical time to simulate [s]")
    initial_speed_rpm: float | None = Field(
        default=None,
        ge=SPEED_RANGE_RPM[0],
        le=SPEED_RANGE_RPM[1],
        description="initial shaft speed; default: target speed at t=0",
    )
    target_speed_rpm: Profile = Field(description="governor target speed [r/min]")
    flow_demand_l_min: Profile | None = Field(
        default=None, description="valve opening expressed as the flow it passes at the nominal margin [l/min]"
    )
    valve_opening_1: Profile | None = Field(
        default=None, description="flow-control valve opening, fraction of full area"
    )
    load_pressure_bar: Profile = Field(default=0.0, description="load-sensing (load) pressure boundary [bar]")
    external_torque_Nm: Profile = Field(default=0.0, description="extra load torque on the shaft [N m]")
    pump_torque_limit_Nm: Profile | None = Field(
        default=None, description="pump torque (power) limiter setting [N m], 0 = off (docs/theory/pump.md, anti-stall)"
    )
    underspeed_cut_on_1: Profile | None = Field(
        default=None,
        description="engine-speed-sensing under-speed function: 1 = on, 0 = off (docs/theory/pump.md, anti-stall)",
    )
    pump: bool = Field(default=True, description="pump connected (false: engine on the shaft alone)")
    external: list[ExternalFMU] = Field(
        default_factory=list, description="FMUs driven by the master (governor, load, whole circuit)"
    )
    _origin: str = PrivateAttr(default="")

    @field_validator(*PROFILE_RANGES)
    @classmethod
    def _v_profiles(cls, v, info: ValidationInfo):
        if v is not None:
            _check_profile(info.field_name, v, *PROFILE_RANGES[info.field_name])
        return v

    @model_validator(mode="after")
    def _one_valve_input(self):
        if self.flow_demand_l_min is not None and self.valve_opening_1 is not None:
            raise ValueError("give either flow_demand_l_min or valve_opening_1, not both")
        return self

    def profile(self, field: str) -> np.ndarray:
        """A profile as an (n, 2) array of (t_s, value) in the file's units."""
        v = getattr(self, field)
        if v is None:
            raise KeyError(field)
        return np.asarray(_points(v), dtype=float)

    def check_limits(self, limits: dict[str, tuple[float, float, str]], origin: str = "") -> None:
        """Check the profiles against the limits of the system that will run them: ``{key: (lo, hi, why)}`` in
        the scenario's units (e.g. ``load_pressure_bar: (0, 350, "the circuit's accepted load pressure")``).
        InputError naming the key, the value in the key's unit, its time and what is allowed."""
        for key, (lo, hi, why) in limits.items():
            v = getattr(self, key)
            if v is None:
                continue
            msg = profile_range_error(key, v, lo, hi, why)
            if msg:
                raise InputError(f"scenario {origin or self._origin or self.name}: {msg}")

    @classmethod
    def from_dict(cls, d: dict, origin: str = "<dict>") -> "Scenario":
        """Validate a mapping; raises InputError naming the field, value and what is allowed."""
        sc = validate_mapping(cls, d, f"scenario {origin}")
        sc._origin = origin
        return sc

    @classmethod
    def from_yaml(cls, path) -> "Scenario":
        """Load and validate a scenario YAML file (relative FMU paths are taken from the file's folder)."""
        d = read_yaml(path, "scenario file")
        if isinstance(d, dict) and isinstance(d.get("external"), list):
            base = Path(path).resolve().parent
            d["external"] = [
                {**e, "fmu": str(base / e["fmu"])}
                if isinstance(e, dict) and isinstance(e.get("fmu"), str) and not Path(e["fmu"]).is_absolute()
                else e
                for e in d["external"]
            ]
        return cls.from_dict(d, origin=str(path))


def scenario_limits(system) -> dict[str, tuple[float, float, str]]:
    """What a :class:`~mobilecosim.cosim.system.CoupledSystem` accepts, in scenario keys and units (for
    :meth:`Scenario.check_limits`): the engine's speed range, the circuit's load-pressure range and the flow the
    fully open valve passes at the nominal margin."""
    from mobilecosim.units import L_MIN_M3_S

    lo, hi = system.engine.speed_range_rpm
    why = "the engine's speed range"
    s_lo, s_hi = getattr(system, "speed_limits_rpm", (lo, hi))  # the driveline's stall / over-speed limits
    if s_lo > lo or s_hi < hi:
        lo, hi = max(lo, s_lo), min(hi, s_hi)
        why = "the engine's speed range within the driveline's speed_min_rpm / speed_max_rpm"
    c = system.circuit
    probe = L_MIN_M3_S  # the orifice flow is linear in the area: scale the area of a 1 l/min demand
    q_max = c.circuit.valve_area_max_m2 / c.valve_area_for_flow(probe)
    return {
        "target_speed_rpm": (lo, hi, why),
        "initial_speed_rpm": (lo, hi, why),
        "load_pressure_bar": (0.0, P_LS_MAX_BAR, "the circuit's accepted load pressure"),
        "flow_demand_l_min": (
            0.0,
            float(np.floor(q_max * 10.0) / 10.0),
            "the flow of the fully open valve at the nominal margin",
        ),
    }
