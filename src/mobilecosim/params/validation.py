"""Validation of user-written YAML mappings (scenarios, study configs) into pydantic models, with errors that name
the key, the value and what is allowed, and the closest valid name for an unknown key."""

from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

from mobilecosim.errors import InputError, range_text
from mobilecosim.textio import load_yaml
from mobilecosim.units import unit_of_key

M = TypeVar("M", bound=BaseModel)


def yaml_error_text(what: str, path: str | Path, exc: yaml.YAMLError) -> str:
    """One line for a YAML syntax error: ``what path:line:col is not valid YAML: problem (context at line:col)``
    (PyYAML's own text runs over several lines, with the offending lines quoted)."""
    mark = getattr(exc, "problem_mark", None)
    where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else f"{path}"
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    ctx, cmark = getattr(exc, "context", None), getattr(exc, "context_mark", None)
    if ctx:
        ctx = f" ({ctx} at {cmark.line + 1}:{cmark.column + 1})" if cmark is not None else f" ({ctx})"
    return f"{what} {where} is not valid YAML: {problem}{ctx or ''}"


def read_yaml(path: str | Path, what: str) -> Any:
    """Parsed YAML of ``path``; InputError naming ``what`` when missing or malformed."""
    path = Path(path)
    try:
        return load_yaml(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{what} not found: {path}") from None
    except yaml.YAMLError as exc:
        raise InputError(yaml_error_text(what, path, exc)) from None


def validate_mapping(cls: type[M], d: Any, what: str) -> M:
    """Validate a mapping into ``cls``; InputError prefixed with ``what`` on an unknown key or a bad value."""
    if not isinstance(d, dict):
        raise InputError(f"{what}: expected a mapping, got {type(d).__name__}")
    unknown = unknown_key_text(cls, d)
    if unknown:
        raise InputError(f"{what}: {unknown}")
    try:
        return cls.model_validate(d)
    except ValidationError as exc:
        raise InputError(validation_text(cls, exc, what)) from None


def unknown_key_text(cls: type[BaseModel], d: dict) -> str | None:
    """``unknown key 'k'; did you mean 'key'?`` for the first key of ``d`` that is not a field of ``cls``, else
    None."""
    unknown = [k for k in d if k not in cls.model_fields]
    if not unknown:
        return None
    close = difflib.get_close_matches(str(unknown[0]), list(cls.model_fields), n=1, cutoff=0.5)
    hint = f"; did you mean '{close[0]}'?" if close else f"; valid keys: {', '.join(cls.model_fields)}"
    return f"unknown key '{unknown[0]}'{hint}"


def validation_text(cls: type[BaseModel], exc: ValidationError, what: str = "") -> str:
    """A pydantic ValidationError of ``cls`` as one line: ``what: key=value unit is out of range: ...; ...``."""
    return (f"{what}: " if what else "") + "; ".join(error_text(cls, e) for e in exc.errors())


RANGE_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")
NOT_A_NUMBER = ("float_type", "float_parsing", "int_type", "int_parsing", "int_from_float")


def field_at(cls: type[BaseModel], loc: tuple) -> FieldInfo | None:
    """The pydantic field at ``loc`` (nested models followed; list indices skipped), or None."""
    info = None
    model = cls
    for part in loc:
        if isinstance(part, int):
            continue
        if model is None or part not in getattr(model, "model_fields", {}):
            return None
        info = model.model_fields[part]
        ann = info.annotation
        model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
    return info


def field_range(info: FieldInfo) -> tuple:
    """(lo, hi, lo_open, hi_open) of a field declared with ge/gt/le/lt (None where unbounded)."""
    lo = hi = None
    lo_open = hi_open = False
    for m in info.metadata:
        if getattr(m, "ge", None) is not None:
            lo, lo_open = m.ge, False
        if getattr(m, "gt", None) is not None:
            lo, lo_open = m.gt, True
        if getattr(m, "le", None) is not None:
            hi, hi_open = m.le, False
        if getattr(m, "lt", None) is not None:
            hi, hi_open = m.lt, True
    return lo, hi, lo_open, hi_open


def field_unit(info: FieldInfo | None, key: str) -> str:
    """Unit declared with the field (``P(unit=...)`` of a parameter set), else the unit its name ends with."""
    extra = getattr(info, "json_schema_extra", None)
    if isinstance(extra, dict) and extra.get("unit") is not None:
        unit = str(extra["unit"])
        return "" if unit in ("1", "-") else unit
    return unit_of_key(key)


def error_text(cls: type[BaseModel], e: dict) -> str:
    """One pydantic error as the user reads it: a value out of its declared range as ``key=value unit is out of
    range: allowed [lo, hi] unit`` (the key and the unit as the user wrote them), else ``key: message``."""
    loc = ".".join(str(x) for x in e["loc"] if not isinstance(x, int)) or "<top>"
    info = field_at(cls, e["loc"])
    unit = field_unit(info, loc)
    msg = e["msg"].removeprefix("Value error, ")
    if e["type"] in RANGE_ERRORS and info is not None and isinstance(e.get("input"), (int, float)):
        u = f" {unit}" if unit else ""
        return f"{loc}={e['input']:g}{u} is out of range: allowed {range_text(*field_range(info), unit=unit)}"
    if e["type"] in NOT_A_NUMBER and info is not None:
        # a string or null where a number belongs: say so (with what is allowed), not pydantic's parser message
        raw = e.get("input")
        shown = "null" if raw is None else repr(raw)
        what = "a whole number" if e["type"].startswith("int") else "a number"
        rng = field_range(info)
        allowed = f" (allowed {range_text(*rng, unit=unit)})" if rng[0] is not None or rng[1] is not None else ""
        return f"{loc}={shown} is not {what}{allowed}"
    got = f" (got {e['input']!r})" if "input" in e and not isinstance(e["input"], dict) else ""
    if e["type"] == "value_error" and (msg.startswith(f"{loc}=") or loc == "<top>"):
        return msg  # the message names its key(s) itself (a model-level check names the keys it compares)
    if (
        e["type"] == "value_error"
        and isinstance(e.get("input"), dict)
        and info is not None
        and re.match(r"^[A-Za-z_][\w.\[\]]*=", msg)
    ):
        return f"{loc}.{msg}"  # a nested model's own one-line error names its key: say it under the parent key
    return f"{loc}: {msg}{got}"
