"""FMUs in the mobilecosim master: an FMI 2.0 co-simulation FMU as an external block (FMPy).

:class:`FmuBlock` is one implementation of :class:`mobilecosim.cosim.external.ExternalBlock`: at each of its
exchange points t_k the master sets the FMU inputs from named master signals, calls ``fmi2DoStep(t_k, period)``
and holds the FMU outputs in named master destinations until the next exchange (docs/fmi.md). A source (an FMU
block with no inputs) gives at t_k its outputs at t_k (read before the step; at t_0 the values after
initialization), so that its value recorded at t_k is the FMU's value at t_k.

Units: each exchanged variable's declared unit (its ``unit``, or that of its ``declaredType``) must be the SI unit
of the master signal it is wired to (the end of the signal's name, :func:`mobilecosim.cosim.external.signal_unit`);
a variable without a declared unit is taken as in the signal's unit.
"""

from __future__ import annotations

import math
import re
import shutil
import warnings
from pathlib import Path
from typing import Mapping

from mobilecosim.cosim.external import BlockStopped, ExternalBlock, signal_unit
from mobilecosim.errors import InputError, SimulationError
from mobilecosim.units import BAR_PA, DEG_RAD

_SETTABLE_AT_START = ("parameter", "input")
_FMI2_DISCARD = 2  # fmi2Status
_FMI2_TERMINATED = 3  # fmi2StatusKind fmi2Terminated
# FMI 2.0 types a ``record`` entry may have (recorded as float: Boolean 0/1, Enumeration its integer value)
_RECORDABLE = ("Real", "Integer", "Enumeration", "Boolean")

# SI base units (FMI 2.0 <BaseUnit>: exponents of kg, m, s, A, K, mol, cd, rad; factor) of the unit symbols a
# declared unit string is read with when the FMU gives no <UnitDefinitions> entry for it
_BASE_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
_SYMBOLS: dict[str, tuple[tuple[int, ...], float]] = {
    "1": ((0,) * 8, 1.0),
    "kg": ((1, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "g": ((1, 0, 0, 0, 0, 0, 0, 0), 1e-3),
    "m": ((0, 1, 0, 0, 0, 0, 0, 0), 1.0),
    "s": ((0, 0, 1, 0, 0, 0, 0, 0), 1.0),
    "A": ((0, 0, 0, 1, 0, 0, 0, 0), 1.0),
    "K": ((0, 0, 0, 0, 1, 0, 0, 0), 1.0),
    "mol": ((0, 0, 0, 0, 0, 1, 0, 0), 1.0),
    "cd": ((0, 0, 0, 0, 0, 0, 1, 0), 1.0),
    "rad": ((0, 0, 0, 0, 0, 0, 0, 1), 1.0),
    "N": ((1, 1, -2, 0, 0, 0, 0, 0), 1.0),
    "Nm": ((1, 2, -2, 0, 0, 0, 0, 0), 1.0),
    "Pa": ((1, -1, -2, 0, 0, 0, 0, 0), 1.0),
    "bar": ((1, -1, -2, 0, 0, 0, 0, 0), BAR_PA),
    "J": ((1, 2, -2, 0, 0, 0, 0, 0), 1.0),
    "W": ((1, 2, -3, 0, 0, 0, 0, 0), 1.0),
    "min": ((0, 0, 1, 0, 0, 0, 0, 0), 60.0),
    "h": ((0, 0, 1, 0, 0, 0, 0, 0), 3600.0),
    "l": ((0, 3, 0, 0, 0, 0, 0, 0), 1e-3),
    "L": ((0, 3, 0, 0, 0, 0, 0, 0), 1e-3),
    "deg": ((0, 0, 0, 0, 0, 0, 0, 1), DEG_RAD),
}
_FACTOR_RTOL = 1e-12  # factors equal but for the rounding of their decimal writing


def _parse_unit(text: str) -> tuple[tuple[int, ...], float] | None:
    """Base-unit exponents and factor of a unit string such as 'N.m', 'm3/s', 'rad.s-1', 'kg*m^2' ('1/(rad/s)'
    with one level of parentheses); None when a symbol is not known."""
    text = text.strip()
    num, _, den = text.partition("/")
    if den.startswith("(") and den.endswith(")"):
        inner = _parse_unit(den[1:-1])
        if inner is None:
            return None
        den_part = (tuple(-e for e in inner[0]), 1.0 / inner[1])
    elif den:
        d = _parse_unit(den)
        if d is None or "/" in den:
            return None
        den_part = (tuple(-e for e in d[0]), 1.0 / d[1])
    else:
        den_part = ((0,) * 8, 1.0)
    exps, factor = list(den_part[0]), den_part[1]
    for tok in re.split(r"[.* ]+", num):
        if not tok:
            continue
        m = re.fullmatch(r"([A-Za-z]+|1)\^?(-?\d+)?", tok)
        if m is None or m.group(1) not in _SYMBOLS:
            return None
        e = int(m.group(2) or 1)
        base, f = _SYMBOLS[m.group(1)]
        exps = [a + e * b for a, b in zip(exps, base)]
        factor *= f**e
    return tuple(exps), factor


def _base_unit(md, unit: str) -> tuple[tuple[int, ...], float, float] | None:
    """(exponents, factor, offset) of a declared unit: the FMU's <UnitDefinitions> entry, else the unit string."""
    for u in getattr(md, "unitDefinitions", None) or ():
        if u.name == unit and u.baseUnit is not None:
            b = u.baseUnit
            return (tuple(int(getattr(b, n) or 0) for n in _BASE_ORDER), float(b.factor or 1.0), float(b.offset or 0.0))
    parsed = _parse_unit(unit)
    return None if parsed is None else (parsed[0], parsed[1], 0.0)


def same_unit(md, declared: str, si: str) -> bool:
    """True when the FMU's declared unit is the SI unit ``si`` (same base-unit exponents, factor 1, offset 0)."""
    if declared == si:
        return True
    a, b = _base_unit(md, declared), _parse_unit(si)
    return (
        a is not None
        and b is not None
        and a[0] == b[0]
        and a[2] == 0.0
        and abs(a[1] - b[1]) <= _FACTOR_RTOL * abs(b[1])
    )


def declared_unit(v) -> str | None:
    """An FMU variable's unit: its own ``unit`` attribute, else that of its declared type (None: not declared)."""
    u = getattr(v, "unit", None)
    if not u and getattr(v, "declaredType", None) is not None:
        u = getattr(v.declaredType, "unit", None)
    return u or None


class FmuBlock(ExternalBlock):
    """An FMI 2.0 co-simulation FMU driven by the master every ``period_s``.

    inputs: {FMU input variable: master signal}; outputs: {FMU output variable: master destination};
    start: {FMU variable: master signal} set in initialization mode; parameters: {FMU variable: value};
    record: further FMU variables recorded (not fed back; Integer, Enumeration and Boolean ones as floats).
    Names, causalities and types are checked against the model description, and the declared units of inputs,
    outputs and start variables against the signals' units (``allow_unit_mismatch``: accept a difference).
    A communication step shorter than the FMU's DefaultExperiment stepSize gets a warning (:attr:`warnings`).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        period_s: float,
        outputs: Mapping[str, str],
        inputs: Mapping[str, str] | None = None,
        start: Mapping[str, str] | None = None,
        parameters: Mapping[str, object] | None = None,
        record=(),
        name: str | None = None,
        allow_unit_mismatch: bool = False,
    ):
        self.path = Path(path)
        if not self.path.is_file():  # before importing FMPy (a second or more on a loaded machine)
            raise InputError(f"FMU file {self.path} does not exist")
        from fmpy import read_model_description

        try:
            md = read_model_description(str(self.path), validate=False)
        except Exception as exc:  # noqa: BLE001 - FMPy raises many kinds for a bad file
            raise InputError(f"FMU {self.path}: cannot read its model description ({exc})") from None
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            raise InputError(
                f"FMU {self.path}: FMI {md.fmiVersion} without co-simulation; an FMI 2.0 co-simulation FMU is needed"
            )
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.name = name or re.sub(r"\W", "_", md.modelName)
        self.period_s = float(period_s)
        self.fmu_in = dict(inputs or {})
        self.fmu_out = dict(outputs)
        self.fmu_start = dict(start or {})
        self.parameters = dict(parameters or {})
        self._check("input", self.fmu_in, ("input",))
        self._check("output", self.fmu_out, ("output",))
        self._check("start", self.fmu_start, _SETTABLE_AT_START)
        self._check("parameter", self.parameters, _SETTABLE_AT_START)
        self._check("record", dict.fromkeys(record, ""), ("output", "local", "calculatedParameter", "parameter"))
        if not allow_unit_mismatch:
            for what, wired in (("input", self.fmu_in), ("output", self.fmu_out), ("start", self.fmu_start)):
                self._check_units(what, wired)
        self.inputs = tuple(dict.fromkeys([*self.fmu_in.values(), *self.fmu_start.values()]))
        self.outputs = tuple(self.fmu_out.values())
        self.record = tuple(record)
        self.source = not self.fmu_in  # no inputs: its value at t_k is read before the step from t_k
        # unit labels of the recorded values: the declared unit, else (an output) the destination's SI unit
        self.record_units = {
            sig: declared_unit(self.vars[n]) or signal_unit(sig) or "" for n, sig in self.fmu_out.items()
        }
        self.record_units.update({n: declared_unit(self.vars[n]) or "" for n in self.record})
        self._in_vr = [self.vars[n].valueReference for n in self.fmu_in]
        self._in_sig = list(self.fmu_in.values())
        self._out_names = [*self.fmu_out, *self.record]
        self._out_vr = [self.vars[n].valueReference for n in self._out_names]
        self._out_keys = [*self.fmu_out.values(), *self.record]
        # positions of the values that are not Real (record only), read with getInteger / getBoolean
        self._other = [(j, self.vars[n].type) for j, n in enumerate(self._out_names) if self.vars[n].type != "Real"]
        self._real_vr = [vr for vr, n in zip(self._out_vr, self._out_names) if self.vars[n].type == "Real"]
        self.warnings: list[str] = []
        step = getattr(md.defaultExperiment, "stepSize", None) if md.defaultExperiment is not None else None
        if step is not None and self.period_s < float(step) * (1.0 - 1e-9):
            msg = (
                f"FMU {self.path.name}: communication step period_s={self.period_s:g} s is shorter than its "
                f"DefaultExperiment stepSize={float(step):g} s (its own step); it may not compute within a step "
                f"that short"
            )
            self.warnings.append(msg)
            warnings.warn(msg, UserWarning, stacklevel=2)
        self._unzip = None
        self.fmu = None

    def _check_units(self, what: str, wired: Mapping[str, str]) -> None:
        """InputError naming the FMU, the variable, its declared unit, the signal and its unit on a mismatch."""
        for n, sig in wired.items():
            declared, si = declared_unit(self.vars[n]), signal_unit(sig)
            if declared is None or si is None or same_unit(self.md, declared, si):
                continue
            raise InputError(
                f"FMU {self.path.name}: {what} '{n}' is in '{declared}' but is wired to '{sig}' in "
                f"'{si}'; convert it in the FMU, or accept it with allow_unit_mismatch: true in the "
                f"scenario's fmu entry"
            )

    def _check(self, what: str, names: Mapping[str, object], causalities) -> None:
        for n in names:
            v = self.vars.get(n)
            if v is None:
                raise InputError(
                    f"FMU {self.path.name}: no variable '{n}' ({what}); variables: {', '.join(sorted(self.vars))}"
                )
            if v.causality not in causalities:
                raise InputError(
                    f"FMU {self.path.name}: variable '{n}' has causality '{v.causality}', a {what} "
                    f"must be {' or '.join(causalities)}"
                )
            if what in ("input", "output", "start") and v.type != "Real":
                raise InputError(
                    f"FMU {self.path.name}: variable '{n}' is {v.type}; {what}s exchanged with the master are Real"
                )
            if what == "record" and v.type not in _RECORDABLE:
                raise InputError(
                    f"FMU {self.path.name}: variable '{n}' is {v.type}; a record entry must be {', '.join(_RECORDABLE)}"
                )

    # ---- life cycle ----------------------------------------------------------------------------------------
    def start(self, t_s: float, values: Mapping[str, float]) -> dict[str, float]:
        """Instantiate, set parameters and start values, initialize at ``t_s``; returns the outputs at t_s."""
        from fmpy import extract
        from fmpy.fmi2 import FMU2Slave

        self.close()
        self._unzip = extract(str(self.path))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self._unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self._call("instantiate", t_s, self.fmu.instantiate)
        self._call("setupExperiment", t_s, lambda: self.fmu.setupExperiment(startTime=t_s))
        for n, val in self.parameters.items():
            self._set(n, val, t_s)
        self._call("enterInitializationMode", t_s, self.fmu.enterInitializationMode)
        for n, sig in self.fmu_start.items():
            if sig not in values:
                raise InputError(
                    f"FMU block '{self.name}': start value of '{n}' from signal '{sig}', which has no "
                    f"value at the start (available: {', '.join(sorted(values))})"
                )
            self._set(n, float(values[sig]), t_s)
        for n, sig in self.fmu_in.items():
            if sig in values:
                self._set(n, float(values[sig]), t_s)
        self._call("exitInitializationMode", t_s, self.fmu.exitInitializationMode)
        return self._outputs(t_s)

    def step(self, t_s: float, values: Mapping[str, float]) -> dict[str, float]:
        """One exchange at ``t_s`` [s]: set the inputs, step to t_s + period; returns the outputs after the step
        (a source: those at t_s, before the step). fmi2Discard (or a terminated FMU) raises BlockStopped."""
        if self.fmu is None:
            raise SimulationError(f"FMU block '{self.name}' stepped before start()")
        if self._in_vr:
            self._call("setReal", t_s, lambda: self.fmu.setReal(self._in_vr, [float(values[s]) for s in self._in_sig]))
        before = self._outputs(t_s) if self.source else None
        try:
            self.fmu.doStep(currentCommunicationPoint=t_s, communicationStepSize=self.period_s)
        except Exception as exc:  # noqa: BLE001 - FMPy raises FMICallException (with .status) for a bad status
            if getattr(exc, "status", None) != _FMI2_DISCARD:
                raise SimulationError(
                    f"t={t_s:.4f} s: FMU block '{self.name}' ({self.path.name}): doStep failed ({exc})"
                ) from None
            try:
                terminated = bool(self.fmu.getBooleanStatus(_FMI2_TERMINATED))
            except Exception:  # noqa: BLE001 - the status query is optional for the FMU
                terminated = False
            why = "it has terminated" if terminated else "it could not complete the step"
            raise BlockStopped(
                self.name,
                t_s,
                f"FMU {self.path.name}: fmi2DoStep({t_s:g} s, {self.period_s:g} s) returned fmi2Discard ({why})",
            ) from None
        return before if before is not None else self._outputs(t_s)

    def close(self) -> None:
        """Terminate and free the instance, remove the unpacked files."""
        if self.fmu is not None:
            try:
                self.fmu.terminate()
            except Exception:  # noqa: BLE001 - freeing must go on after a failed terminate
                pass
            self.fmu.freeInstance()
            self.fmu = None
        if self._unzip is not None:
            shutil.rmtree(self._unzip, ignore_errors=True)
            self._unzip = None

    # ---- helpers -------------------------------------------------------------------------------------------
    def _outputs(self, t_s: float) -> dict[str, float]:
        if not self._other:
            vals = self._call("getReal", t_s, lambda: self.fmu.getReal(self._out_vr))
        else:
            real = iter(self._call("getReal", t_s, lambda: self.fmu.getReal(self._real_vr)) if self._real_vr else ())
            other = {}
            for j, typ in self._other:
                get = self.fmu.getBoolean if typ == "Boolean" else self.fmu.getInteger
                other[j] = float(
                    self._call(f"get {self._out_names[j]}", t_s, lambda get=get, vr=self._out_vr[j]: get([vr]))[0]
                )
            vals = [other[j] if j in other else next(real) for j in range(len(self._out_names))]
        out = {}
        for k, n, v in zip(self._out_keys, self._out_names, vals):
            if not math.isfinite(v):
                raise SimulationError(f"t={t_s:.4f} s: FMU block '{self.name}' output '{n}' = {v!r}")
            out[k] = float(v)
        return out

    def _set(self, n: str, val, t_s: float) -> None:
        v = self.vars[n]
        setter = {
            "Real": (self.fmu.setReal, float),
            "Integer": (self.fmu.setInteger, int),
            "Enumeration": (self.fmu.setInteger, int),
            "Boolean": (self.fmu.setBoolean, bool),
            "String": (self.fmu.setString, lambda s: str(s).encode()),
        }[v.type]
        self._call(f"set {n}", t_s, lambda: setter[0]([v.valueReference], [setter[1](val)]))

    def _call(self, what: str, t_s: float, fn):
        try:
            return fn()
        except Exception as exc:  # noqa: BLE001 - FMPy raises a generic exception for fmi2Error/Discard
            raise SimulationError(
                f"t={t_s:.4f} s: FMU block '{self.name}' ({self.path.name}): {what} failed ({exc})"
            ) from None


def blocks_from_scenario(sc) -> list[FmuBlock]:
    """The FMU blocks a scenario declares (``sc.external``)."""
    return [
        FmuBlock(
            e.fmu,
            period_s=e.period_s,
            inputs=e.inputs,
            outputs=e.outputs,
            start=e.start,
            parameters=e.parameters,
            record=e.record,
            name=e.name,
            allow_unit_mismatch=e.allow_unit_mismatch,
        )
        for e in sc.external
    ]
