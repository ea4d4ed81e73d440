"""Exception types. Every error a user can provoke is one of these, with a message that names the
parameter, its value and what is allowed. The CLI turns them into one line on stderr and exit code 2."""


class MobilecosimError(Exception):
    """Base class of all errors raised on purpose by mobilecosim."""


class ParameterError(MobilecosimError, ValueError):
    """A parameter file or parameter value is invalid (names the key, value and allowed range)."""


class InputError(MobilecosimError, ValueError):
    """An input of a run (CLI argument, operating point, scenario) is out of its allowed range.

    ``key`` and ``value`` (optional) name the input the message starts with (``"key=value unit ..."``), so that an
    edge that knows the input under another name (a CLI option) can say it in the user's words
    (:meth:`relabeled`)."""

    def __init__(self, message: str, *, key: str | None = None, value: float | None = None):
        super().__init__(message)
        self.key = key
        self.value = value

    def relabeled(self, key: str) -> "InputError":
        """The same error with the input named ``key`` (e.g. the CLI option ``--speed`` for ``speed_rpm``)."""
        msg = str(self)
        if self.key is None or not msg.startswith(f"{self.key}="):
            return self
        return type(self)(key + msg[len(self.key) :], key=key, value=self.value)


class SimulationError(MobilecosimError, RuntimeError):
    """A run diverged or a state left its physical range; the message names time, component and state."""


def check_range(
    name: str,
    value: float,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """Check ``lo <= value <= hi`` (or open bounds) and that value is finite; raise InputError naming it.

    Returns the value as float so that calls can be chained.
    """
    import math

    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}={value!r} is not a number", key=name) from None
    u = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise InputError(f"{name}={value!r} must be a finite number", key=name, value=v)
    if (lo is not None and (v < lo or (lo_open and v == lo))) or (hi is not None and (v > hi or (hi_open and v == hi))):
        raise InputError(
            f"{name}={v:g}{u} is out of range: allowed {range_text(lo, hi, lo_open, hi_open, unit)}", key=name, value=v
        )
    return v


def range_text(lo: float | None, hi: float | None, lo_open: bool = False, hi_open: bool = False, unit: str = "") -> str:
    """'[lo, hi] unit', '(lo, hi] unit', '>= lo unit', '< hi unit' ...: the allowed range of an input, as the
    messages of the package write it."""
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{u}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {lo:g}{u}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {hi:g}{u}"
    return f"any finite value{u}"
