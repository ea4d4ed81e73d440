"""Configuration of the steady-state fuel study (paper sections 3-4), validated; engineering units at this edge."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from mobilecosim.errors import InputError
from mobilecosim.hydraulics.limits import P_LS_MAX_BAR
from mobilecosim.params.validation import read_yaml, unknown_key_text, validate_mapping, validation_text

# Study defaults: paper_targets.yaml "study" (p_LS 5-250 bar, Q 15-180 l/min, speeds 1200-2200 r/min, margin 15 bar,
# baselines 1500 and 2000 r/min); the grid counts are the minimum (15 x 12), speed spacing <= 50 r/min. The
# margin is the machine's (its circuit set: 15 bar for the paper's) unless the config sets margin_bar. The speed
# sweep is the machine's (default_speed_range_rpm: the paper's 1200-2200 r/min on the paper's machine) unless the
# config sets speed_min_rpm / speed_max_rpm.
PAPER_SPEED_RANGE_RPM = (1200.0, 2200.0)  # paper section 3 (paper_targets.yaml "study"): its machine's sweep
PAPER_MACHINE_COMPONENTS = ("datasheet", "engine", "pump")  # what makes a machine the paper's (see is_paper_machine)


def _component_values(machine, component: str):
    ps = machine.params(component) if component != "datasheet" else machine.datasheet
    return None if ps is None else ps.model_dump()


_PAPER_VALUES: dict[str, object] = {}


def is_paper_machine(machine) -> bool:
    """True when ``machine`` has the paper's engine (data sheet and calibrated set) and pump, value for value (the
    shipped ``paper_yanmar_casappa``, whatever its name, margin, governor or driveline): the machine the paper's
    figures (its 1200-2200 r/min sweep, its "up to 10 %") are about."""
    if not _PAPER_VALUES:
        from mobilecosim.machine import Machine

        paper = Machine.load()
        _PAPER_VALUES.update({c: _component_values(paper, c) for c in PAPER_MACHINE_COMPONENTS})
    return all(_component_values(machine, c) == _PAPER_VALUES[c] for c in PAPER_MACHINE_COMPONENTS)


def default_speed_range_rpm(machine) -> tuple[float, float]:
    """The speed sweep of a study that does not set one [r/min]: on the paper's machine the paper's 1200-2200 r/min;
    on any other from the lowest speed of its data sheet's full-load curve to its rated speed (without a data
    sheet: its calibrated tables' speeds), within the engine model's and the pump's speed ranges. InputError when
    these do not overlap (the config must then set speed_min_rpm and speed_max_rpm)."""
    if is_paper_machine(machine):
        return PAPER_SPEED_RANGE_RPM
    eng, pump, ds = machine.params("engine"), machine.params("pump"), machine.datasheet
    lo = [("the engine model's speed_min_rpm", eng.speed_min_rpm), ("the pump's speed_min_rpm", pump.speed_min_rpm)]
    hi = [("the engine model's speed_max_rpm", eng.speed_max_rpm), ("the pump's speed_max_rpm", pump.speed_max_rpm)]
    if ds is not None:
        lo.append(("the data sheet's full_load_speed_min_rpm", ds.full_load_speed_min_rpm))
        hi.append(("the data sheet's rated_speed_rpm", ds.rated_speed_rpm))
    else:
        lo.append(("the lowest speed of the engine's tables", min(eng.table_speed_rpm)))
        hi.append(("the highest speed of the engine's tables", max(eng.table_speed_rpm)))
    (lo_what, lo_v), (hi_what, hi_v) = max(lo, key=lambda x: x[1]), min(hi, key=lambda x: x[1])
    if not lo_v < hi_v:
        raise InputError(
            f"machine '{machine.name}': no default speed sweep: {lo_what} {lo_v:g} r/min is not below "
            f"{hi_what} {hi_v:g} r/min; set speed_min_rpm and speed_max_rpm in the study config"
        )
    return float(lo_v), float(hi_v)


class _UserModel(BaseModel):
    """A model built by API users as ``StudyConfig(n_p_ls=20)``: a bad value raises the same one-line InputError as
    in a config file (key, value, allowed range), not pydantic's raw multi-line ValidationError."""

    def __init__(self, **data):
        # (pydantic also calls this __init__ when it validates a mapping, e.g. in from_dict, and there wraps the
        # InputError into its ValidationError: the message is the same one line, prefixed with the file)
        cls = type(self)
        unknown = unknown_key_text(cls, data)
        if unknown:
            raise InputError(unknown)
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise InputError(validation_text(cls, exc)) from None


class SteadyCriterion(_UserModel):
    """When a (point, speed) run counts as steady.

    Averages are taken over windows of ``window_cycles`` engine cycles (720 deg CA each, so that firing pulsation
    averages out). The run is steady when the last two windows differ by less than the tolerances (relative) in
    speed, delivery pressure and fuel rate. A run that is not steady after ``max_time_s`` is reported, not averaged.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    window_cycles: int = Field(default=4, ge=1, le=100)
    speed_tol_rel: float = Field(default=5e-4, gt=0, le=0.05)
    pressure_tol_rel: float = Field(default=2e-3, gt=0, le=0.05)
    fuel_tol_rel: float = Field(default=1e-3, gt=0, le=0.05)
    max_time_s: float = Field(default=8.0, gt=0.1, le=600.0)


class StudyConfig(_UserModel):
    """The working-point grid, speed sweep, margin and baselines of the steady-state study."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    p_ls_min_bar: float = Field(default=5.0, gt=0.0, le=P_LS_MAX_BAR)
    p_ls_max_bar: float = Field(default=250.0, gt=0.0, le=P_LS_MAX_BAR)
    n_p_ls: int = Field(default=15, ge=1, le=200)
    flow_min_l_min: float = Field(default=15.0, gt=0.0, le=400.0)
    flow_max_l_min: float = Field(default=180.0, gt=0.0, le=400.0)
    n_flow: int = Field(default=12, ge=1, le=200)
    speed_min_rpm: float | None = Field(
        default=None,
        gt=0.0,
        description="lowest target speed of the sweep [r/min]; default: the machine's (default_speed_range_rpm)",
    )
    speed_max_rpm: float | None = Field(
        default=None,
        gt=0.0,
        description="highest target speed of the sweep [r/min]; default: the machine's (default_speed_range_rpm)",
    )
    speed_step_rpm: float = Field(default=50.0, gt=0.0, le=500.0)
    margin_bar: float | None = Field(
        default=None,
        description="LS margin of the run (flow-compensator setting, "
        "delivery minus load pressure) [bar]; default: "
        "the machine's circuit set",
    )
    baselines_rpm: tuple[float, ...] = Field(default=(1500.0, 2000.0))
    steady: SteadyCriterion = Field(default_factory=SteadyCriterion)

    _origin: str = PrivateAttr(default="")

    @model_validator(mode="after")
    def _check(self):
        for what, a, b, unit in (
            ("p_ls", "p_ls_min_bar", "p_ls_max_bar", "bar"),
            ("flow", "flow_min_l_min", "flow_max_l_min", "l/min"),
            ("speed", "speed_min_rpm", "speed_max_rpm", "r/min"),
        ):
            if getattr(self, a) is not None and getattr(self, b) is not None and getattr(self, a) > getattr(self, b):
                raise ValueError(
                    f"{what} range reversed: {a}={getattr(self, a):g} {unit} > {b}={getattr(self, b):g} {unit}"
                )
        if self.margin_bar is not None and self.margin_bar <= 0:
            raise ValueError(f"margin_bar={self.margin_bar:g} bar is out of range: allowed > 0 bar")
        return self

    def for_machine(self, machine) -> "StudyConfig":
        """This config with the speed sweep the machine gives where the config leaves it open
        (:func:`default_speed_range_rpm`); the same object when both ends are set."""
        if self.speed_min_rpm is not None and self.speed_max_rpm is not None:
            return self
        lo, hi = default_speed_range_rpm(machine)
        d = self.model_dump()
        d["speed_min_rpm"] = lo if self.speed_min_rpm is None else self.speed_min_rpm
        d["speed_max_rpm"] = hi if self.speed_max_rpm is None else self.speed_max_rpm
        if d["speed_min_rpm"] > d["speed_max_rpm"]:
            where = f"study config {self._origin}".rstrip()
            given, default = (
                ("speed_min_rpm", "speed_max_rpm")
                if self.speed_min_rpm is not None
                else ("speed_max_rpm", "speed_min_rpm")
            )
            raise InputError(
                f"{where}: {given}={d[given]:g} r/min is beyond the machine's default "
                f"{default}={d[default]:g} r/min (sweep {lo:g}-{hi:g} r/min); set both ends",
                key=given,
                value=d[given],
            )
        out = type(self).model_validate(d)
        out._origin = self._origin
        return out

    @property
    def speed_range_rpm(self) -> tuple[float, float]:
        """(speed_min_rpm, speed_max_rpm) of the sweep [r/min]; an end the config leaves open is that of the API's
        default machine, the paper's (1200-2200 r/min), until :meth:`for_machine` sets the machine's (as
        run_steady_map and run_sensitivity do)."""
        lo = self.speed_min_rpm if self.speed_min_rpm is not None else PAPER_SPEED_RANGE_RPM[0]
        hi = self.speed_max_rpm if self.speed_max_rpm is not None else PAPER_SPEED_RANGE_RPM[1]
        return float(lo), float(hi)

    def _speeds(self):
        lo, hi = self.speed_range_rpm
        return [
            ("speed_min_rpm", lo),
            ("speed_max_rpm", hi),
            *[(f"baselines_rpm[{i}]", b) for i, b in enumerate(self.baselines_rpm)],
        ]

    def check_engine_range(self, lo_rpm: float, hi_rpm: float, what: str = "the engine's range") -> None:
        """Raise InputError when the speed sweep or a baseline leaves [lo_rpm, hi_rpm] (``what`` names it)."""
        where = f"study config {self._origin}".rstrip()
        for name, v in self._speeds():
            if not (lo_rpm <= v <= hi_rpm):
                raise InputError(
                    f"{where}: {name}={v:g} r/min is outside {what} [{lo_rpm:g}, {hi_rpm:g}] r/min", key=name, value=v
                )

    def check_system(self, system, method: str = "simulated") -> None:
        """Raise InputError (in the config's keys and units) when the sweep leaves what the system can run: the
        engine's speed range, the pump's speed range (that of its barrel-torque map) and, for the fast path, the
        speed range of the engine map it interpolates (it would be extrapolated beyond)."""
        self.check_engine_range(*system.engine.speed_range_rpm)
        pump = system.circuit.pump
        r = getattr(system, "pump_drive_ratio", 1.0)  # engine speeds at which the pump is in its range
        self.check_engine_range(
            pump.speed_min_rpm / r,
            pump.speed_max_rpm / r,
            "the pump's speed range (its barrel-torque map)"
            if r == 1.0
            else f"the engine speeds that keep the pump in its speed range [{pump.speed_min_rpm:g}, "
            f"{pump.speed_max_rpm:g}] r/min at drive ratio {r:g}",
        )
        if method == "fast":
            table = system.engine.params.table_speed_rpm  # the engine map's speeds (studies.engine_map)
            self.check_engine_range(
                float(min(table)), float(max(table)), "the speed range of the fast path's engine map"
            )

    # ---- grids --------------------------------------------------------------------------------------------
    def p_ls_grid_bar(self) -> np.ndarray:
        return np.linspace(self.p_ls_min_bar, self.p_ls_max_bar, self.n_p_ls)

    def flow_grid_l_min(self) -> np.ndarray:
        return np.linspace(self.flow_min_l_min, self.flow_max_l_min, self.n_flow)

    def speed_grid_rpm(self) -> np.ndarray:
        """Sweep speeds (<= speed_step apart, both ends included) together with the baseline speeds."""
        lo, hi = self.speed_range_rpm
        n = int(np.ceil((hi - lo) / self.speed_step_rpm - 1e-9)) + 1
        grid = np.linspace(lo, hi, max(n, 2) if hi > lo else 1)
        return np.unique(np.round(np.concatenate([grid, np.asarray(self.baselines_rpm, float)]), 6))

    @classmethod
    def from_dict(cls, d: dict | None, origin: str = "<dict>") -> "StudyConfig":
        """Validate a mapping (None = all defaults); InputError naming the field, value and what is allowed."""
        cfg = validate_mapping(cls, d or {}, f"study config {origin}")
        cfg._origin = origin if origin != "<dict>" else ""
        return cfg

    @classmethod
    def from_yaml(cls, path) -> "StudyConfig":
        """Load and validate a study config YAML file."""
        return cls.from_dict(read_yaml(path, "study config"), origin=str(path))
