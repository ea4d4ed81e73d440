"""Validation of user-written YAML mappings (scenarios, study configs) into pydantic models, with errors that name
the key, the value and what is allowed, and the closest valid name for an unknown key."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from mobilecosim.errors import InputError

M = TypeVar("M", bound=BaseModel)


def read_yaml(path: str | Path, what: str) -> Any:
    """Parsed YAML of ``path``; InputError naming ``what`` when missing or malformed."""
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{what} not found: {path}") from None
    except yaml.YAMLError as exc:
        raise InputError(f"{what} {path} is not valid YAML: {exc}") from None


def validate_mapping(cls: type[M], d: Any, what: str) -> M:
    """Validate a mapping into ``cls``; InputError prefixed with ``what`` on an unknown key or a bad value."""
    if not isinstance(d, dict):
        raise InputError(f"{what}: expected a mapping, got {type(d).__name__}")
    unknown = [k for k in d if k not in cls.model_fields]
    if unknown:
        close = difflib.get_close_matches(str(unknown[0]), list(cls.model_fields), n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else f"; valid keys: {', '.join(cls.model_fields)}"
        raise InputError(f"{what}: unknown key '{unknown[0]}'{hint}")
    try:
        return cls.model_validate(d)
    except ValidationError as exc:
        msgs = []
        for e in exc.errors():
            loc = ".".join(str(x) for x in e["loc"] if not isinstance(x, int)) or "<top>"
            msg = e["msg"].removeprefix("Value error, ")
            msgs.append(f"{loc}: {msg}" + (f" (got {e['input']!r})" if e["type"] != "value_error" and "input" in e else ""))
        raise InputError(f"{what}: " + "; ".join(msgs)) from None
