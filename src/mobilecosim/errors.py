"""Exception types. Every error a user can provoke is one of these, with a message that names the
parameter, its value and what is allowed. The CLI turns them into one line on stderr and exit code 2."""


class MobilecosimError(Exception):
    """Base class of all errors raised on purpose by mobilecosim."""


class ParameterError(MobilecosimError, ValueError):
    """A parameter file or parameter value is invalid (names the key, value and allowed range)."""


class InputError(MobilecosimError, ValueError):
    """An input of a run (CLI argument, operating point, scenario) is out of its allowed range."""


class SimulationError(MobilecosimError, RuntimeError):
    """A run diverged or a state left its physical range; the message names time, component and state."""


def check_range(name: str, value: float, lo: float | None = None, hi: float | None = None,
                *, lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Check ``lo <= value <= hi`` (or open bounds) and that value is finite; raise InputError naming it.

    Returns the value as float so that calls can be chained.
    """
    import math

    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}={value!r} is not a number") from None
    u = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise InputError(f"{name}={value!r} must be a finite number")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        rel = ">" if lo_open else ">="
        allowed = f"{rel} {lo:g}{u}" if hi is None else f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{']' if not hi_open else ')'}{u}"
        raise InputError(f"{name}={v:g}{u} is out of range: allowed {allowed}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        rel = "<" if hi_open else "<="
        allowed = f"{rel} {hi:g}{u}" if lo is None else f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{']' if not hi_open else ')'}{u}"
        raise InputError(f"{name}={v:g}{u} is out of range: allowed {allowed}")
    return v
