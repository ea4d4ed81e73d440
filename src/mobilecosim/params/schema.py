"""Parameter-set schema and loader.

A parameter set is a YAML file shipped in ``mobilecosim/params/sets/<kind>/<name>.yaml``::

    kind: engine
    name: yanmar_4tnv98
    description: ...
    parameters:
      bore_m: {value: 0.098, source: "paper Table 1"}

Every parameter has its unit in its name (``_m``, ``_Pa``, ``_K``, ``_kg_m3`` ... or ``_1`` for dimensionless),
a physical range declared in the schema class (:func:`P`), and a non-empty ``source``. Loading is all-or-nothing:
a bad file raises one :class:`~mobilecosim.errors.ParameterError` that names the key, the value and what is
allowed; an unknown key is rejected with the closest valid name.
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path
from typing import Any, ClassVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError

from mobilecosim.errors import ParameterError

# atomic_write_text, default_file_mode, temp_file_beside: defined in mobilecosim.fileio, importable from here too
from mobilecosim.fileio import atomic_write_text, default_file_mode, temp_file_beside  # noqa: F401
from mobilecosim.params.user_units import UserKey, to_si_key, user_form_candidates
from mobilecosim.params.validation import RANGE_ERRORS, error_text, yaml_error_text
from mobilecosim.resolve import did_you_mean, resolve_name_or_path, shipped_names
from mobilecosim.textio import load_yaml

_SETS_DIR = Path(__file__).with_name("sets")


def sets_dir() -> Path:
    """Folder of the parameter sets shipped with the package."""
    return _SETS_DIR


def P(
    *,
    unit: str,
    doc: str,
    ge: float | None = None,
    le: float | None = None,
    gt: float | None = None,
    lt: float | None = None,
    default: Any = ...,
) -> Any:
    """Declare a parameter: its unit (also in its name), a one-line meaning and its physical range."""
    return Field(default, ge=ge, le=le, gt=gt, lt=lt, description=doc, json_schema_extra={"unit": unit})


def _plain(v):
    """Tuples (e.g. [speed, value] pairs) as lists, for YAML and JSON."""
    return [_plain(x) for x in v] if isinstance(v, (list, tuple)) else v


def _bounds(field_info) -> tuple[float | None, str, float | None, str]:
    """(lower bound, '[' or '(', upper bound, ']' or ')') of a field declared with :func:`P`."""
    lo = hi = None
    lo_s = hi_s = ""
    for m in field_info.metadata:
        for attr, sym in (("ge", "["), ("gt", "(")):
            if getattr(m, attr, None) is not None:
                lo, lo_s = getattr(m, attr), sym
        for attr, sym in (("le", "]"), ("lt", ")")):
            if getattr(m, attr, None) is not None:
                hi, hi_s = getattr(m, attr), sym
    return lo, lo_s, hi, hi_s


def _user_unit_message(cls, uk: UserKey, err: dict, key_prefix: str) -> str:
    """One error of a key written in a user unit: key, value and allowed range in that unit."""
    raw = err.get("input")
    number = isinstance(raw, (int, float)) and not isinstance(raw, bool)
    user_val = uk.from_si(raw) if number else raw
    if isinstance(raw, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in raw):
        user_val = [float(f"{uk.from_si(v):.12g}") for v in raw]  # the list as the user wrote it
    val = f"{user_val:g} {uk.unit}" if isinstance(user_val, float) else "null" if raw is None else repr(user_val)
    lo, lo_s, hi, hi_s = _bounds(cls.model_fields[uk.si_key])
    lo_t = f"{lo_s}{uk.from_si(lo):g}" if lo is not None else "(-inf"
    hi_t = f"{uk.from_si(hi):g}{hi_s}" if hi is not None else "inf)"
    allowed = f"{lo_t}, {hi_t} {uk.unit}"
    if not number or err.get("type") not in RANGE_ERRORS:
        # not a number (a string, null, a list where one value is expected): say so, not "out of range"
        what = "is not a number" if not number else err["msg"]
        return f"{key_prefix}{uk.user_key}={val} {what}" + (
            f" (allowed {allowed})" if lo is not None or hi is not None else f" ({uk.unit})"
        )
    return f"{key_prefix}{uk.user_key}={val} is out of range: allowed {allowed}"


# kind -> schema class; each component's module registers its schemas when it is imported (the parameter layer
# knows no component: :func:`mobilecosim.machine.machine.schema_for_kind` imports a machine's components first)
_KINDS: dict[str, type] = {}


def schema_for_kind(kind: str) -> type:
    """The ParameterSet subclass of a kind ('engine', 'pump', ...) among the schemas defined so far (a component's
    schemas are defined when its module is imported); unknown kinds list the defined ones."""
    if kind not in _KINDS:
        raise ParameterError(f"unknown parameter-set kind '{kind}'; allowed: {', '.join(sorted(_KINDS))}")
    return _KINDS[kind]


class ParameterSet(BaseModel):
    """Base class of validated, immutable parameter sets. Subclasses declare fields with :func:`P`."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)
    kind: ClassVar[str] = "generic"
    moved_keys: ClassVar[dict[str, str]] = {}
    """Keys this kind held once and no longer does -> where they live now (an error names it)."""

    _name: str = PrivateAttr(default="unnamed")
    _sources: dict[str, str] = PrivateAttr(default_factory=dict)
    _origin: str = PrivateAttr(default="")
    _description: str = PrivateAttr(default="")

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        kind = cls.__dict__.get("kind")
        if isinstance(kind, str) and kind != "generic":
            _KINDS[kind] = cls

    # ---- construction -------------------------------------------------------------------------------------
    @classmethod
    def from_values(
        cls,
        values: dict[str, Any],
        *,
        sources: dict[str, str] | None = None,
        name: str = "unnamed",
        origin: str = "<dict>",
        description: str = "",
        user_units: bool = False,
        key_prefix: str = "",
    ):
        """Validate plain ``{key: value}`` (SI) into a set; raises ParameterError naming key, value and range.

        ``user_units``: keys may also be written with another unit suffix (``displacement_max_cm3_rev``,
        ``pc_setting_bar``; :mod:`mobilecosim.params.user_units`), converted to the SI key; errors then name the key,
        value and allowed range in the unit the user wrote. ``key_prefix`` (e.g. ``'pump.'``) is put before every key
        named in an error."""
        values = dict(values)
        sources = dict(sources or {})
        written: dict[str, UserKey] = {}
        if user_units:
            for k in list(values):
                uk = to_si_key(k, cls.model_fields)
                if uk is None:
                    continue
                if uk.si_key in values:
                    raise ParameterError(
                        f"{cls.kind} parameter set '{name}' ({origin}): {key_prefix}{k} and "
                        f"{key_prefix}{uk.si_key} name the same parameter; give one of them"
                    )
                values[uk.si_key] = uk.to_si(values.pop(k))
                if k in sources:
                    sources[uk.si_key] = sources.pop(k)
                written[uk.si_key] = uk
        unknown = [k for k in values if k not in cls.model_fields]
        if unknown:
            k = unknown[0]
            uk_moved = to_si_key(k, cls.moved_keys)
            moved = k if k in cls.moved_keys else uk_moved.si_key if uk_moved else None
            if moved is not None:
                raise ParameterError(
                    f"{cls.kind} parameter set '{name}' ({origin}): key '{key_prefix}{k}' is {cls.moved_keys[moved]}"
                )
            # the closest valid key in the form the user wrote it (``displacement_max_cm3_rev``, not the SI key)
            cands = list(user_form_candidates(k, cls.model_fields)) if user_units else list(cls.model_fields)
            close = difflib.get_close_matches(k, cands, n=1, cutoff=0.5)
            hint = f"; did you mean '{close[0]}'?" if close else f"; valid keys: {', '.join(sorted(cls.model_fields))}"
            raise ParameterError(f"{cls.kind} parameter set '{name}' ({origin}): unknown key '{key_prefix}{k}'{hint}")
        try:
            obj = cls.model_validate(values)
        except ValidationError as exc:
            msgs = []
            for e in exc.errors():
                top = str(e["loc"][0]) if e["loc"] else ""
                uk = written.get(top)
                if uk is not None and e["type"] != "missing":
                    msgs.append(_user_unit_message(cls, uk, e, key_prefix))
                    continue
                key = key_prefix + (".".join(str(x) for x in e["loc"]) or "<set>")
                if e["type"] == "missing":
                    msgs.append(f"key '{key}' is missing")
                else:
                    msgs.append(key_prefix + error_text(cls, e))
            raise ParameterError(f"{cls.kind} parameter set '{name}' ({origin}): " + "; ".join(msgs)) from None
        for k in cls.model_fields:
            if k not in values:
                sources.setdefault(k, "not given: default of the schema")
        obj._name = name
        obj._origin = origin
        obj._description = description
        obj._sources = sources
        return obj

    @classmethod
    def from_yaml(cls, path: str | os.PathLike):
        """Load and validate a parameter-set YAML file (format in the module docstring)."""
        path = Path(path)
        try:
            doc = load_yaml(path.read_text())
        except FileNotFoundError:
            raise ParameterError(f"parameter file not found: {path}") from None
        except yaml.YAMLError as exc:
            raise ParameterError(yaml_error_text("parameter file", path, exc)) from None
        if not isinstance(doc, dict) or "parameters" not in doc:
            raise ParameterError(f"parameter file {path}: expected a mapping with keys 'kind', 'name', 'parameters'")
        kind = doc.get("kind")
        if kind != cls.kind:
            raise ParameterError(f"parameter file {path}: kind '{kind}' given, '{cls.kind}' expected")
        name = str(doc.get("name", path.stem))
        params = doc["parameters"]
        if not isinstance(params, dict):
            raise ParameterError(f"parameter file {path}: 'parameters' must be a mapping of key -> {{value, source}}")
        values, sources = {}, {}
        for k, entry in params.items():
            if not isinstance(entry, dict) or "value" not in entry:
                raise ParameterError(
                    f"{cls.kind} parameter set '{name}' ({path}): key '{k}' must be "
                    f"{{value: ..., source: ...}}, got {entry!r}"
                )
            extra = set(entry) - {"value", "source", "note"}
            if extra:
                raise ParameterError(
                    f"{cls.kind} parameter set '{name}' ({path}): key '{k}' has unknown "
                    f"field(s) {sorted(extra)}; allowed: value, source, note"
                )
            src = entry.get("source")
            if not isinstance(src, str) or not src.strip():
                raise ParameterError(
                    f"{cls.kind} parameter set '{name}' ({path}): key '{k}' has no source "
                    f"(give the data sheet, a reference, or 'assumed typical')"
                )
            values[k], sources[k] = entry["value"], src
        return cls.from_values(
            values, sources=sources, name=name, origin=str(path), description=str(doc.get("description", ""))
        )

    # ---- access -------------------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """Name of the set (file stem or the YAML 'name')."""
        return self._name

    @property
    def sources(self) -> dict[str, str]:
        """Source of every parameter, by key."""
        return dict(self._sources)

    @property
    def origin(self) -> str:
        """File the set was loaded from ('<dict>' when built in code)."""
        return self._origin

    def replace(self, *, source: str = "override", **changes: Any):
        """A new validated set with some values changed (SI); the changed keys get ``source``."""
        vals = self.model_dump()
        vals.update(changes)
        srcs = self.sources
        srcs.update({k: source for k in changes})
        return type(self).from_values(
            vals, sources=srcs, name=self.name, origin=self.origin, description=self._description
        )

    def to_yaml_text(self, description: str | None = None) -> str:
        """Serialise to the parameter-set YAML format, keeping the sources."""
        params = {}
        for k, v in self.model_dump().items():
            params[k] = {"value": _plain(v), "source": self._sources.get(k, "unknown")}
        doc = {
            "kind": self.kind,
            "name": self.name,
            "description": description if description is not None else self._description,
            "parameters": params,
        }
        return yaml.safe_dump(doc, sort_keys=False, width=120)

    def to_yaml(self, path: str | os.PathLike, description: str | None = None) -> None:
        """Write the set to a YAML file atomically (never a half-written file)."""
        atomic_write_text(path, self.to_yaml_text(description))

    def attrs(self) -> dict[str, Any]:
        """Flat {kind.key: value} dict for NetCDF attributes and reports."""
        out = {f"{self.kind}_set": self.name}
        for k, v in self.model_dump().items():
            out[f"{self.kind}.{k}"] = v if not isinstance(v, (list, tuple)) else str(_plain(v))
        return out


def available_sets(kind: str) -> list[str]:
    """Names of the shipped parameter sets of a kind (e.g. 'engine', 'pump')."""
    return shipped_names(_SETS_DIR / kind)


def resolve_set_path(kind: str, name_or_path: str | os.PathLike) -> Path:
    """A shipped set by name, or a file path; unknown names list the valid ones."""
    p = resolve_name_or_path(name_or_path, _SETS_DIR / kind)
    if p is not None:
        return p
    valid = available_sets(kind)
    raise ParameterError(
        f"no {kind} parameter set named '{name_or_path}'; available: {', '.join(valid) or 'none'}."
        f"{did_you_mean(name_or_path, valid)}"
    )


def load_set(kind: str | type[ParameterSet], name_or_path: str | os.PathLike):
    """Load a set by shipped name or path; ``kind`` is the schema class or its kind ('engine', 'pump', 'circuit',
    'fluid', 'governor', 'driveline', 'datasheet': a kind whose component module is imported)."""
    cls = schema_for_kind(kind) if isinstance(kind, str) else kind
    return cls.from_yaml(resolve_set_path(cls.kind, name_or_path))
