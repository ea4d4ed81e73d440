"""JSON text of results, shared by the library and the CLI: plain Python values (numpy arrays and scalars
converted), and never NaN or inf (a result with NaN is a bug, never output)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from mobilecosim.errors import MobilecosimError


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def to_json_text(obj: Any) -> str:
    """JSON text of results (indent 2); refuses NaN/inf with a :class:`MobilecosimError`."""
    plain = _plain(obj)
    try:
        return json.dumps(plain, indent=2, allow_nan=False)
    except ValueError as exc:
        raise MobilecosimError(f"internal error: non-finite value in results ({exc})") from None


def load_yaml(text: str) -> Any:
    """``yaml.safe_load(text)``, parsed by libyaml where PyYAML was built with it (``CSafeLoader``: the same safe
    constructor and resolver, the same objects, about ten times faster than the pure-Python parser; a shipped
    machine's files take 0.03 s instead of 0.3 s). A text libyaml refuses is parsed again by the pure-Python
    loader, so that every ``yaml.YAMLError`` raised, and its message and marks that the error lines quote, are
    PyYAML's own as before."""
    import yaml

    fast = getattr(yaml, "CSafeLoader", None)
    if fast is not None:
        try:
            return yaml.load(text, Loader=fast)
        except yaml.YAMLError:
            pass
    return yaml.safe_load(text)
