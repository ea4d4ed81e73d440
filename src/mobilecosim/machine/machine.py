"""The machine: one YAML file naming the engine (set + data sheet), pump, circuit, fluid, governor and driveline.

File format (``params/sets/machine/<name>.yaml`` for shipped machines, or any path; docs/machines.md)::

    kind: machine
    name: my_loader
    description: 3-cylinder loader with a 45 cm3/rev LS pump
    engine:
      datasheet: my_engine_sheet.yaml     # shipped name, path (relative to this file) or inline {parameters: ...}
      set: my_engine_calibrated.yaml      # optional: without it the engine is built from the data sheet alone
    pump: {set: casappa_lvp84, overrides: {displacement_max_cm3_rev: 63}}
    circuit: ls_default                   # or {netlist: ls_default, set: ls_default, overrides: {...}}
    fluid: iso_vg46_50C                   # optional (default iso_vg46_50C)
    governor: default                     # optional (default 'default')
    driveline: default                    # optional (default 'default')
    solver: default                       # optional (default 'default'): step, re-steps, divergence guard

A component is a shipped set name, a path, or a mapping with ``set`` (name or path) and optional ``overrides``
(``key: value`` or ``key: {value, source}``), or with inline ``parameters`` (``key: {value, source}``, as in a set
file). Override and inline keys may be written in another unit (``displacement_max_cm3_rev``, ``pc_setting_bar``);
errors name them back in that unit and key. The circuit may also name its netlist (``netlist``: a shipped name or
a YAML path relative to this file; default the one the shipped kernel is generated from): a netlist without a
generated kernel is refused (:func:`mobilecosim.hydraulics.netlist.generated_netlist`); without ``set`` or
``parameters`` the circuit set is the shipped one of the netlist's name.

The *resolved* machine (:meth:`Machine.resolved`) lists every parameter with its value, its source and the set it
came from; it is JSON, goes into the attributes of every result, and rebuilds the same machine anywhere
(:meth:`Machine.from_resolved`, used by the workers of a Dask study). :meth:`Machine.content_hash` hashes the
values (not the sources or file paths), so two files describing the same machine give the same hash.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, model_validator

from mobilecosim.errors import InputError, ParameterError
from mobilecosim.params.schema import ParameterSet, resolve_set_path, sets_dir
from mobilecosim.params.user_units import to_si_key
from mobilecosim.params.validation import validate_mapping, yaml_error_text
from mobilecosim.resolve import did_you_mean, resolve_name_or_path, shipped_names
from mobilecosim.textio import load_yaml

DEFAULT_MACHINE = "paper_yanmar_casappa"


def _component_schemas() -> dict[str, type]:
    """kind -> schema class of every set a machine names (imported here, on first use: the machine is the layer
    that knows the components)."""
    from mobilecosim.control.governor import GovernorParams
    from mobilecosim.driveline.shaft import ShaftParams
    from mobilecosim.engine.datasheet import DataSheet
    from mobilecosim.engine.params import EngineParams
    from mobilecosim.hydraulics.params import CircuitParams, FluidParams, PumpParams
    from mobilecosim.hydraulics.solver import SolverSettings

    return {
        c.kind: c
        for c in (
            EngineParams,
            DataSheet,
            PumpParams,
            CircuitParams,
            FluidParams,
            GovernorParams,
            ShaftParams,
            SolverSettings,
        )
    }


def schema_for_kind(kind: str) -> type:
    """The schema class of a machine component's set kind ('engine', 'datasheet', 'pump', 'circuit', 'fluid',
    'governor', 'driveline', 'solver'); unknown kinds list the valid ones."""
    known = _component_schemas()
    if kind not in known:
        raise ParameterError(f"unknown parameter-set kind '{kind}'; allowed: {', '.join(sorted(known))}")
    return known[kind]


MACHINE_KIND = "machine"
COMPONENTS = ("engine", "pump", "circuit", "fluid", "governor", "driveline", "solver")
OPTIONAL_DEFAULTS = {"fluid": "iso_vg46_50C", "governor": "default", "driveline": "default", "solver": "default"}
HASH_CHARS = 16


class ComponentSpec(BaseModel):
    """One component of a machine file: a set (name or path) with overrides, or inline parameters."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    set: str | None = Field(default=None, description="shipped set name or path (relative to the machine file)")
    overrides: dict[str, Any] = Field(default_factory=dict, description="key: value or key: {value, source}")
    parameters: dict[str, Any] | None = Field(default=None, description="inline set: key: {value, source}")
    name: str | None = Field(default=None, description="name of an inline set")

    @model_validator(mode="after")
    def _one_base(self):
        if self.set is not None and self.parameters is not None:
            raise ValueError("give either 'set' or inline 'parameters', not both")
        return self


class EngineSpec(ComponentSpec):
    """The engine: its data sheet (required) and, once calibrated, its engine set."""

    datasheet: str | ComponentSpec = Field(description="data sheet: shipped name, path, or inline mapping")


class CircuitSpec(ComponentSpec):
    """The circuit: its parameter set (as any component) and the netlist it is a circuit of."""

    netlist: str | None = Field(
        default=None, description="netlist: shipped name or path (relative to the machine file)"
    )


class MachineFile(BaseModel):
    """The validated content of a machine YAML file."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    kind: str = MACHINE_KIND
    name: str = Field(min_length=1)
    description: str = ""
    engine: EngineSpec
    pump: str | ComponentSpec
    circuit: str | CircuitSpec
    fluid: str | ComponentSpec = OPTIONAL_DEFAULTS["fluid"]
    governor: str | ComponentSpec = OPTIONAL_DEFAULTS["governor"]
    driveline: str | ComponentSpec = OPTIONAL_DEFAULTS["driveline"]
    solver: str | ComponentSpec = OPTIONAL_DEFAULTS["solver"]

    @model_validator(mode="after")
    def _kind(self):
        if self.kind != MACHINE_KIND:
            raise ValueError(f"kind '{self.kind}' given, '{MACHINE_KIND}' expected")
        return self


def available_machines() -> list[str]:
    """Names of the machines shipped with the package."""
    return shipped_names(sets_dir() / MACHINE_KIND)


def resolve_machine_path(name_or_path: str | os.PathLike) -> Path:
    """A shipped machine by name, or a machine file path; an unknown name lists the shipped ones."""
    p = resolve_name_or_path(name_or_path, sets_dir() / MACHINE_KIND)
    if p is None:
        valid = available_machines()
        raise ParameterError(
            f"no machine named '{name_or_path}'; shipped machines: {', '.join(valid) or 'none'}."
            f"{did_you_mean(name_or_path, valid)}"
        )
    if not p.exists():
        raise ParameterError(f"machine file not found: {p}")
    return p


def _plain(v):
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _set_record(ps: ParameterSet, set_of: dict[str, str]) -> dict:
    """JSON record of one resolved set: kind, name, description, every parameter with value, source and set."""
    params = {}
    for k, v in ps.model_dump().items():
        params[k] = {"value": _plain(v), "source": ps.sources.get(k, "unknown"), "set": set_of.get(k, ps.name)}
    return {"kind": ps.kind, "name": ps.name, "origin": ps.origin, "description": ps._description, "parameters": params}


class Machine:
    """A machine: validated parameter sets of every component plus the engine's data sheet.

    Build with :meth:`load` (shipped name or file), :meth:`from_dict` (the file's content), :meth:`from_resolved`
    (a resolved record) or :meth:`from_components` (sets or objects already built); then :meth:`engine`,
    :meth:`circuit`, :meth:`governor` and :meth:`shaft` build the components. The coupled system of a machine is
    :meth:`mobilecosim.cosim.system.CoupledSystem.from_machine` (the machine is the layer below it).
    """

    def __init__(
        self,
        name: str,
        description: str,
        sets: dict[str, ParameterSet],
        *,
        calibrated: bool = True,
        origin: str = "<memory>",
        set_of: dict[str, dict[str, str]] | None = None,
        netlist: str | None = None,
    ):
        from mobilecosim.hydraulics.netlist import SHIPPED, generated_netlist

        missing = [c for c in COMPONENTS if c not in sets]
        if missing:
            raise ParameterError(f"machine '{name}': missing component(s) {', '.join(missing)}")
        try:
            self._netlist = SHIPPED if netlist is None else generated_netlist(netlist)
        except InputError as exc:
            raise ParameterError(f"machine '{name}': circuit.netlist: {exc}") from None
        self._name, self._description, self._sets = name, description, dict(sets)
        self._sets.setdefault("datasheet", None)
        self.calibrated = bool(calibrated)
        self.origin = origin
        self._set_of = set_of or {}
        self._check_engine_matches_datasheet()

    # ---- construction -------------------------------------------------------------------------------------
    @classmethod
    def load(cls, name_or_path: str | os.PathLike = DEFAULT_MACHINE) -> "Machine":
        """A shipped machine by name, or a machine YAML file (validated; ParameterError naming key and value)."""
        path = resolve_machine_path(name_or_path)
        try:
            doc = load_yaml(path.read_text())
        except yaml.YAMLError as exc:
            raise ParameterError(yaml_error_text("machine file", path, exc)) from None
        return cls.from_dict(doc, origin=str(path), base_dir=path.parent)

    @classmethod
    def from_dict(cls, d: dict, *, origin: str = "<dict>", base_dir: str | os.PathLike | None = None) -> "Machine":
        """A machine from the content of a machine file (paths relative to ``base_dir``)."""
        if isinstance(d, dict) and "kind" not in d:
            d = {"kind": MACHINE_KIND, **d}
        spec = validate_mapping(MachineFile, d, f"machine file {origin}")
        base = Path(base_dir) if base_dir is not None else Path.cwd()
        res = _Resolver(spec, origin, base)
        sets = {c: res.component(c) for c in ("datasheet", *COMPONENTS)}
        return cls(
            spec.name,
            spec.description,
            sets,
            calibrated=res.calibrated,
            origin=origin,
            set_of=res.set_of,
            netlist=res.netlist,
        )

    @classmethod
    def from_resolved(cls, d: dict) -> "Machine":
        """Rebuild a machine from :meth:`resolved` (values and sources; nothing is looked up by name)."""
        try:
            comps = d["components"]
            sets = {}
            for c in ("datasheet", *COMPONENTS):
                rec = comps.get(c)
                if rec is None and c == "datasheet":
                    continue
                schema = schema_for_kind(rec["kind"])
                vals = {k: e["value"] for k, e in rec["parameters"].items()}
                srcs = {k: e["source"] for k, e in rec["parameters"].items()}
                sets[c] = schema.from_values(
                    vals,
                    sources=srcs,
                    name=rec["name"],
                    origin=rec.get("origin", ""),
                    description=rec.get("description", ""),
                )
            set_of = {
                c: {k: e.get("set", comps[c]["name"]) for k, e in comps[c]["parameters"].items()}
                for c in comps
                if comps[c] is not None
            }
            return cls(
                d["name"],
                d.get("description", ""),
                sets,
                calibrated=bool(d.get("calibrated", True)),
                origin=d.get("origin", "<resolved>"),
                set_of=set_of,
                netlist=d.get("netlist"),
            )
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"resolved machine record is incomplete: missing {exc}") from None

    @classmethod
    def from_components(
        cls,
        *,
        engine,
        circuit,
        governor,
        shaft,
        datasheet=None,
        name: str = "custom",
        description: str = "built in code",
    ) -> "Machine":
        """A machine from component objects (Engine, Circuit, Governor, ShaftParams) built in code; the data sheet is
        the given one, else the shipped one of the engine set's name, else none (then :attr:`datasheet` is None)."""
        from mobilecosim.engine.datasheet import load_datasheet

        ds = (
            datasheet
            if datasheet is not None
            else load_datasheet(engine.params.name)
            if (sets_dir() / "datasheet" / f"{engine.params.name}.yaml").exists()
            else None
        )
        sets = {
            "engine": engine.params,
            "datasheet": ds,
            "pump": circuit.pump,
            "circuit": circuit.circuit,
            "fluid": circuit.fluid,
            "governor": governor.params,
            "driveline": shaft,
            "solver": circuit.solver,
        }
        return cls(name, description, sets, origin="<components>")

    # ---- access ---------------------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """Machine name."""
        return self._name

    @property
    def description(self) -> str:
        """One-line description."""
        return self._description

    @property
    def netlist(self) -> str:
        """Name of the circuit's netlist (one a generated kernel exists for; hydraulics/netlist/)."""
        return self._netlist

    @property
    def datasheet(self):
        """The engine's :class:`~mobilecosim.engine.datasheet.DataSheet` (None only for a machine assembled in code
        from components without one)."""
        return self._sets["datasheet"]

    def _parts(self) -> tuple[str, ...]:
        return tuple(c for c in ("datasheet", *COMPONENTS) if self._sets.get(c) is not None)

    def params(self, component: str) -> ParameterSet:
        """The validated parameter set of a component ('engine', 'pump', 'circuit', 'fluid', 'governor',
        'driveline', 'solver', 'datasheet')."""
        if component not in self._sets:
            raise ParameterError(f"machine component '{component}' unknown; allowed: {', '.join(self._sets)}")
        return self._sets[component]

    def engine(self, *, calibrated: bool = True):
        """The :class:`~mobilecosim.engine.Engine`. ``calibrated=False`` also accepts an engine built from the data
        sheet alone (what ``engine calibrate`` starts from)."""
        from mobilecosim.engine.engine import Engine

        if calibrated and not self.calibrated:
            raise ParameterError(
                f"machine '{self.name}': the engine has only a data sheet, no calibrated set; run "
                f"`mobilecosim engine calibrate --machine {self.origin} --out ENGINE.yaml` and give "
                f"it as `engine: {{set: ENGINE.yaml}}` in the machine file"
            )
        return Engine(self._sets["engine"])

    def circuit(self, method: str | None = None):
        """The :class:`~mobilecosim.hydraulics.circuit.Circuit` (pump + circuit + fluid, with the solver set);
        ``method``: fixed-step method (default: the circuit's own)."""
        from mobilecosim.hydraulics.circuit import Circuit

        kw = {} if method is None else {"method": method}
        return Circuit(
            self._sets["pump"], self._sets["circuit"], self._sets["fluid"], solver=self._sets["solver"], **kw
        )

    def governor(self):
        """The :class:`~mobilecosim.control.governor.Governor`."""
        from mobilecosim.control.governor import Governor

        return Governor(self._sets["governor"])

    def shaft(self):
        """The driveline :class:`~mobilecosim.driveline.shaft.ShaftParams`."""
        return self._sets["driveline"]

    def with_set(self, component: str, params: ParameterSet) -> "Machine":
        """A copy with one component's parameter set replaced."""
        sets = dict(self._sets)
        sets[component] = params
        set_of = {c: dict(v) for c, v in self._set_of.items()}
        set_of[component] = {k: params.name for k in type(params).model_fields}
        return Machine(
            self.name,
            self.description,
            sets,
            calibrated=self.calibrated,
            origin=self.origin,
            set_of=set_of,
            netlist=self._netlist,
        )

    def with_params(self, component: str, **changes) -> "Machine":
        """A copy with some values of one component changed (SI keys; the changed keys get source 'override')."""
        sets = dict(self._sets)
        sets[component] = sets[component].replace(source=f"override of machine '{self.name}'", **changes)
        set_of = {c: dict(v) for c, v in self._set_of.items()}
        set_of.setdefault(component, {}).update({k: "override" for k in changes})
        return Machine(
            self.name,
            self.description,
            sets,
            calibrated=self.calibrated,
            origin=self.origin,
            set_of=set_of,
            netlist=self._netlist,
        )

    # ---- provenance ----------------------------------------------------------------------------------------
    def resolved(self) -> dict:
        """Every parameter of every component with its value, source and the set it came from (JSON-ready)."""
        comps = {c: _set_record(self._sets[c], self._set_of.get(c, {})) for c in self._parts()}
        return {
            "kind": MACHINE_KIND,
            "name": self.name,
            "description": self.description,
            "origin": self.origin,
            "calibrated": self.calibrated,
            "content_hash": self.content_hash(),
            "netlist": self.netlist,
            "components": comps,
        }

    def content_hash(self) -> str:
        """Hash of the parameter values of every component and of the circuit's netlist name (not of sources, set
        names or paths)."""
        blob = {c: {k: _plain(v) for k, v in self._sets[c].model_dump().items()} for c in self._parts()}
        blob["netlist"] = self.netlist
        text = json.dumps(blob, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:HASH_CHARS]

    def attrs(self) -> dict:
        """Attributes for a NetCDF result or a report: name, hash, sets and the resolved machine as JSON."""
        out = {
            "machine": self.name,
            "machine_hash": self.content_hash(),
            "machine_resolved": json.dumps(self.resolved(), sort_keys=True),
        }
        for c in COMPONENTS:
            out[f"{c}_set"] = self._sets[c].name
        out["datasheet"] = self.datasheet.name if self.datasheet is not None else "none"
        out["circuit_netlist"] = self.netlist
        return out

    def summary(self) -> list[dict]:
        """One row per component: set name and where it came from."""
        return [{"component": c, "set": self._sets[c].name, "origin": self._sets[c].origin} for c in self._parts()]

    def consistency(self) -> tuple[list[str], list[str]]:
        """(errors, warnings) of ``machine check``, one line each: the data sheet's plausibility in its own keys
        (:func:`mobilecosim.engine.datasheet.plausibility`), and limits that do not fit together: the engine's
        speed range beyond the driveline's stall / over-speed limits or, through the pump drive ratio, beyond the
        pump's speed range; a governor speed window that is not a whole number of firing intervals (720 deg /
        cylinders) of this engine."""
        from mobilecosim.engine.datasheet import plausibility

        errors, warns = plausibility(self.datasheet) if self.datasheet is not None else ([], [])
        e, sh, pump, gov = self._sets["engine"], self._sets["driveline"], self._sets["pump"], self._sets["governor"]
        lo, hi = float(e.speed_min_rpm), float(e.speed_max_rpm)
        if hi > sh.speed_max_rpm:
            warns.append(
                f"engine set '{e.name}': speed_max_rpm = {hi:g} lies beyond the driveline's over-speed "
                f"limit speed_max_rpm = {sh.speed_max_rpm:g} r/min (driveline '{sh.name}')"
            )
        if lo < sh.speed_min_rpm:
            warns.append(
                f"engine set '{e.name}': speed_min_rpm = {lo:g} lies below the driveline's stall limit "
                f"speed_min_rpm = {sh.speed_min_rpm:g} r/min (driveline '{sh.name}')"
            )
        r = float(sh.pump_drive_ratio_1)
        if hi * r > pump.speed_max_rpm or lo * r < pump.speed_min_rpm:
            warns.append(
                f"engine speed range [{lo:g}, {hi:g}] r/min at pump_drive_ratio_1 = {r:g} runs the pump at "
                f"[{lo * r:g}, {hi * r:g}] r/min, beyond pump '{pump.name}' speed_min_rpm / speed_max_rpm "
                f"[{pump.speed_min_rpm:g}, {pump.speed_max_rpm:g}] r/min (a drive ratio of at most "
                f"{pump.speed_max_rpm / hi:.3g} keeps it below its maximum)"
            )
        n_cyl = int(e.n_cylinders_1)
        firing = 720.0 / n_cyl
        w = float(gov.speed_window_deg)
        if w > 0 and abs(w / firing - round(w / firing)) > 1e-6:
            warns.append(
                f"governor '{gov.name}': speed_window_deg = {w:g} is not a whole number of firing intervals "
                f"of the {n_cyl}-cylinder engine ({firing:g} deg CA); the measured speed then ripples at "
                f"the firing frequency"
            )
        return errors, warns

    def _check_engine_matches_datasheet(self) -> None:
        e, ds = self._sets["engine"], self._sets["datasheet"]
        if ds is None:
            return
        pairs = [
            ("n_cylinders_1", e.n_cylinders_1, ds.n_cylinders_1),
            ("bore", e.bore_m, ds.bore_mm * 1e-3),
            ("stroke", e.stroke_m, ds.stroke_mm * 1e-3),
            ("compression_ratio_1", e.compression_ratio_1, ds.compression_ratio_1),
        ]
        for what, a, b in pairs:
            if abs(float(a) - float(b)) > 1e-9 * max(abs(float(b)), 1.0):
                raise ParameterError(
                    f"machine '{self.name}': engine set '{e.name}' and data sheet '{ds.name}' "
                    f"disagree on {what} ({a:g} vs {b:g}); they must describe the same engine"
                )


class _Resolver:
    """Turns a validated :class:`MachineFile` into parameter sets, remembering the set every value came from."""

    def __init__(self, spec: MachineFile, origin: str, base_dir: Path):
        self.spec, self.origin, self.base = spec, origin, base_dir
        self.set_of: dict[str, dict[str, str]] = {}
        self.calibrated = spec.engine.set is not None or spec.engine.parameters is not None
        self._built: dict[str, ParameterSet] = {}
        self.netlist: str | None = None

    def _path_or_name(self, s: str) -> str:
        p = Path(s)
        if p.suffix in (".yaml", ".yml") and not p.is_absolute():
            return str(self.base / p)
        return s

    def _from_spec(self, component: str, kind: str, spec: str | ComponentSpec, *, derive=None) -> ParameterSet:
        schema = schema_for_kind(kind)
        if isinstance(spec, str):
            spec = ComponentSpec(set=spec)
        if spec.set is not None:
            base = schema.from_yaml(resolve_set_path(kind, self._path_or_name(spec.set)))
        elif spec.parameters is not None:
            base = self._inline(component, schema, spec)
        elif derive is not None:
            base = derive()
        else:
            raise ParameterError(f"machine file {self.origin}: {component} needs 'set' or inline 'parameters'")
        set_of = {k: base.name for k in type(base).model_fields}
        if not spec.overrides:
            self.set_of[component] = set_of
            return base
        vals, srcs = base.model_dump(), base.sources
        for k, v in spec.overrides.items():
            value, source = self._entry(component, k, v, default_source=f"override in machine file {self.origin}")
            uk = to_si_key(k, schema.model_fields)
            si = uk.si_key if uk else k
            vals.pop(si, None)
            srcs.pop(si, None)
            vals[k], srcs[k] = value, source
            set_of[si] = "override"
        out = schema.from_values(
            vals,
            sources=srcs,
            name=base.name,
            origin=f"{base.origin} + overrides in {self.origin}",
            description=base._description,
            user_units=True,
            key_prefix=f"{component}.",
        )
        self.set_of[component] = set_of
        return out

    def _entry(self, component: str, key: str, v, default_source: str):
        if isinstance(v, dict):
            extra = set(v) - {"value", "source", "note"}
            if "value" not in v or extra:
                raise ParameterError(
                    f"machine file {self.origin}: {component}.{key} must be a value or "
                    f"{{value: ..., source: ...}}, got {v!r}"
                )
            src = v.get("source")
            if not isinstance(src, str) or not src.strip():
                src = default_source
            return v["value"], src
        return v, default_source

    def _inline(self, component: str, schema, spec: ComponentSpec) -> ParameterSet:
        vals, srcs = {}, {}
        for k, v in (spec.parameters or {}).items():
            if not isinstance(v, dict) or not str(v.get("source", "")).strip():
                raise ParameterError(
                    f"machine file {self.origin}: inline {component}.{k} must be "
                    f"{{value: ..., source: ...}} (give the data sheet, a reference, or "
                    f"'assumed typical')"
                )
            vals[k], srcs[k] = self._entry(component, k, v, default_source="")
        return schema.from_values(
            vals,
            sources=srcs,
            name=spec.name or f"{self.spec.name}_{component}",
            origin=f"inline in {self.origin}",
            user_units=True,
            key_prefix=f"{component}.",
        )

    def _circuit_spec(self) -> str | ComponentSpec:
        """The circuit's set spec; checks its netlist (self.netlist) and, with a netlist and no set or parameters,
        takes the shipped circuit set of the netlist's name."""
        spec = self.spec.circuit
        if not isinstance(spec, CircuitSpec) or spec.netlist is None:
            return spec
        from mobilecosim.hydraulics.netlist import generated_netlist

        try:
            self.netlist = generated_netlist(self._path_or_name(spec.netlist))
        except InputError as exc:
            raise ParameterError(f"machine file {self.origin}: circuit.netlist: {exc}") from None
        if spec.set is None and spec.parameters is None:
            return spec.model_copy(update={"set": self.netlist})
        return spec

    def component(self, c: str) -> ParameterSet:
        if c in self._built:
            return self._built[c]
        if c == "datasheet":
            out = self._from_spec("datasheet", "datasheet", self.spec.engine.datasheet)
        elif c == "engine":
            ds = self.component("datasheet")

            def derive():
                from mobilecosim.engine.scaling import engine_params_from_datasheet

                return engine_params_from_datasheet(ds)

            eng = self.spec.engine
            out = self._from_spec(
                "engine",
                "engine",
                ComponentSpec(set=eng.set, overrides=eng.overrides, parameters=eng.parameters, name=eng.name),
                derive=derive,
            )
        elif c == "circuit":
            out = self._from_spec(c, c, self._circuit_spec())
        else:
            out = self._from_spec(c, c, getattr(self.spec, c))
        self._built[c] = out
        return out


def load_machine(name_or_path: str | os.PathLike = DEFAULT_MACHINE) -> Machine:
    """A shipped machine by name, or a machine YAML file (same as :meth:`Machine.load`)."""
    return Machine.load(name_or_path)
