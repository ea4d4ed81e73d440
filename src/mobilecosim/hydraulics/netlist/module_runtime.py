"""Running a generated circuit module (:mod:`.generate_module`, e.g. ``gen_excavator``): its parameter packer with
the range checks, the work array and a fixed-step run with inputs held over each call.

The module's parameter block is packed instance by instance in the order of its ``PARAM_BLOCKS``: a component
with a shipped parameter set (cylinder, valve section, hydraulic motor, line) by its set's own schema (range
checks of :mod:`mobilecosim.params.schema`, ParameterError naming the set's key) and ``pack``; a component with
netlist parameters in user units (relief valve, fixed orifice) by
:func:`mobilecosim.hydraulics.netlist.pack_netlist_params` (InputError naming ``instance.key``). The pump and its
control are the kernel's packed parameters of a :class:`~mobilecosim.hydraulics.circuit.Circuit` (its pump,
circuit and fluid sets), ahead of the module's own region in the one work array."""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.components.cylinder import G_STANDARD_M_S2
from mobilecosim.hydraulics.netlist import load_netlist, pack_netlist_params

_SCHEMAS = {
    "cylinder": ("mobilecosim.hydraulics.components.cylinder", "CylinderParams"),
    "valve_section": ("mobilecosim.hydraulics.components.section", "ValveSectionParams"),
    "hydraulic_motor": ("mobilecosim.hydraulics.components.motor", "MotorParams"),
    "line_volume": ("mobilecosim.hydraulics.components.line", "LineParams"),
    "port_relief": ("mobilecosim.hydraulics.components.relief", "ReliefValveParams"),
}


def generated_module(name: str) -> ModuleType:
    """The generated module of netlist ``name`` (hydraulics/netlist/gen_<name>.py)."""
    return importlib.import_module(f"mobilecosim.hydraulics.netlist.gen_{name}")


def instance_params(net: dict, inst_name: str):
    """The parameter set (a ParameterSet) of a set-based instance of the netlist."""
    from mobilecosim.params.schema import load_set

    inst = next(i for i in net["instances"] if i["name"] == inst_name)
    mod, cls = _SCHEMAS[inst["type"]]
    return load_set(getattr(importlib.import_module(mod), cls), inst["set"])


def pack_module_params(mod: ModuleType, circuit) -> np.ndarray:
    """The module's parameter block (N_MP values, layout PARAM_BLOCKS) for the fluid and orifice constants of
    ``circuit`` (a :class:`~mobilecosim.hydraulics.circuit.Circuit`)."""
    net = load_netlist(mod.NETLIST)
    fl = circuit.fluid
    mu = fl.density_kg_m3 * fl.kinematic_viscosity_m2_s
    p, _ = circuit.kernel_args()
    out = np.zeros(mod.N_MP)
    for name, typ, set_name, off, n in mod.PARAM_BLOCKS:
        if set_name:
            ps = instance_params(net, name)
            if typ == "hydraulic_motor":
                s = ps.pack(fl.density_kg_m3, mu)
            elif typ == "line_volume":
                s = ps.pack(mu)
            elif typ == "port_relief":
                s = ps.pack(p[K.P_K_OR], p[K.P_DP_TR])
            else:
                s = ps.pack()
        else:
            inst = next(i for i in net["instances"] if i["name"] == name)
            s = pack_netlist_params({"name": net["name"], "instances": [inst]}, p[K.P_K_OR], p[K.P_DP_TR])
        if len(s) != n:
            raise RuntimeError(f"{mod.__name__}: block {name} packs {len(s)} values, the layout has {n} (stale?)")
        out[off : off + n] = s
    return out


class ModuleCircuit:
    """A generated circuit module with its parameters packed into one work array ``w`` (from offset ``b`` the
    module's own region). State and inputs are read and written through :attr:`x` and :meth:`set_inputs`."""

    def __init__(self, name: str, circuit=None):
        from mobilecosim.hydraulics.circuit import Circuit

        self.mod = mod = generated_module(name)
        self.circuit = circuit if circuit is not None else Circuit.from_sets()
        p, tab = self.circuit.kernel_args()
        pf = K.pack_flat(p, tab, np.zeros(K.N_U))  # kernel inputs 0: torque limiter and under-speed off
        self.b = K.W_P + len(pf)
        self.w = np.zeros(self.b + mod.M_N)
        self.w[K.W_P : K.W_P + len(pf)] = pf
        K.fill_recip(self.w)  # reciprocals of the pump's parameters at W_R, as the kernel's
        self.w[self.b : self.b + mod.N_MP] = pack_module_params(mod, self.circuit)
        self.acc = np.zeros(mod.N_ACC)

    @property
    def x(self) -> np.ndarray:
        """The state (a view into the work array)."""
        m = self.mod
        return self.w[self.b + m.M_X : self.b + m.M_X + m.N_X]

    def set_inputs(self, **values: float) -> None:
        """Set inputs by name, with dots as double underscores or by U_* constant name (e.g. boom_valve.spool_1 as
        boom_valve__spool_1). An unknown name or a value that is not a finite number raises InputError in one line
        naming the input, the value and what is allowed."""
        from mobilecosim.errors import InputError

        m = self.mod
        for key, v in values.items():
            name = key.replace("__", ".")
            if name not in m.INPUT_NAMES:
                raise InputError(f"input '{name}' unknown; inputs: {', '.join(m.INPUT_NAMES)}")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"input '{name}' = {v!r}; allowed: a finite number")
            self.w[self.b + m.M_U + m.INPUT_NAMES.index(name)] = float(v)

    def advance(self, omega_rad_s: float, dt_s: float, n_steps: int) -> int:
        """n_steps fixed steps of dt_s [s] at shaft speed omega_rad_s [rad/s]; returns the steps done."""
        return self.mod.advance(self.w, self.b, omega_rad_s, dt_s, n_steps, self.acc)

    def rhs(self, x: np.ndarray, omega_rad_s: float, want_jac: bool = True):
        """(f, J, aux) at the state x (copies; the inputs as set)."""
        m, b, w = self.mod, self.b, self.w.copy()
        w[b + m.M_X : b + m.M_X + m.N_X] = x
        w[b + m.M_J : b + m.M_J + m.N_X * m.N_X] = 0.0
        m.rhs_jac(w, b, b + m.M_X, omega_rad_s, want_jac)
        f = w[b + m.M_F : b + m.M_F + m.N_X].copy()
        J = w[b + m.M_J : b + m.M_J + m.N_X * m.N_X].reshape(m.N_X, m.N_X).copy()
        aux = w[b + m.M_AUX : b + m.M_AUX + m.N_AUX].copy()
        return f, J, aux


def rest_state(mc: ModuleCircuit, stroke_fraction: float = 0.5) -> np.ndarray:
    """A state of the excavator-type module at rest: every cylinder at ``stroke_fraction`` of its stroke with its
    cap side at the pressure that holds its weight (rod side at tank pressure, friction zero at rest), every other
    pressure at tank pressure, the pump at zero swash angle. A start for a settling run with the spools centred."""
    m = mc.mod
    net = load_netlist(m.NETLIST)
    x = np.zeros(m.N_X)
    held = {}
    for inst in net["instances"]:
        if inst["type"] != "cylinder":
            continue
        ps = instance_params(net, inst["name"])
        x[getattr(m, f"X_{inst['name'].upper()}_X")] = stroke_fraction * ps.stroke_m
        weight = -ps.gravity_factor_1 * ps.mass_kg * G_STANDARD_M_S2
        a, f = held.get(inst["A"], (0.0, 0.0))
        held[inst["A"]] = (a + ps.area_A_m2, f + weight)
    for node, (a, f) in held.items():
        x[getattr(m, f"X_P_{node.upper()}")] = f / a
    return x


def run_levers(mc: ModuleCircuit, segments, omega_rad_s: float, dt_s: float, record_every: int = 1):
    """Run the module through segments ``(duration_s, {input name: value})`` (inputs held within a segment, as set
    before; names as INPUT_NAMES). Returns (t [s], states [n, N_X]) at every ``record_every``-th step and the
    segment ends; stops early at a status (mc.acc[ACC_STATUS] != 0)."""
    m = mc.mod
    t, X = [0.0], [mc.x.copy()]
    now = 0.0
    for duration, inputs in segments:
        for k, v in inputs.items():
            mc.set_inputs(**{k.replace(".", "__"): v})
        n = round(duration / dt_s)
        while n > 0:
            k = min(record_every, n)
            done = mc.advance(omega_rad_s, dt_s, k)
            now += done * dt_s
            t.append(now)
            X.append(mc.x.copy())
            if mc.acc[m.ACC_STATUS] != 0.0:
                return np.array(t), np.array(X)
            n -= k
    return np.array(t), np.array(X)


@dataclass
class NetlistRun:
    """Result of :func:`run_netlist`: times t_s [s], the states by name (STATE_NAMES: SI), the inputs in force
    per segment, the energies [J] by accumulator name (ACC_NAMES, trapezoidal integrals of the power outputs), and
    the status (0 ok; 1 non-finite state, 2 a pressure beyond the guard or below vacuum: a physical result, the run
    stops there, with ``fail_state`` naming the state)."""

    netlist: str
    t_s: np.ndarray
    states: dict
    energies_J: dict
    status: int
    fail_state: str | None


def run_netlist(
    netlist: str,
    segments,
    speed_rpm: float = 2000.0,
    dt_s: float | None = None,
    settle_s: float = 0.5,
    stroke_fraction: float = 0.5,
    record_every: int = 40,
) -> NetlistRun:
    """Run a generated circuit module standalone (e.g. ``netlist="excavator"``) at a constant pump speed
    ``speed_rpm`` [r/min] through lever segments ``[(duration_s, {input: value}), ...]`` (inputs by their names,
    ``INPUT_NAMES`` of the module, e.g. ``"boom_valve.spool_1"`` in [-1, 1], ``"arm.force_N"`` [N]; an input keeps
    its value until a later segment sets it), after ``settle_s`` [s] at rest with the spools centred from
    :func:`rest_state` (cylinders at ``stroke_fraction`` of their strokes). ``dt_s``: the circuit set's default
    step when None. Records every ``record_every``-th step. Bad input: InputError naming the parameter, its value
    and what is allowed."""
    from mobilecosim.errors import InputError

    if netlist not in _generated_names():
        raise InputError(f"netlist '{netlist}' has no generated module; generated: {', '.join(_generated_names())}")
    mc = ModuleCircuit(netlist)
    m = mc.mod
    pump = mc.circuit.pump
    if not (isinstance(speed_rpm, (int, float)) and pump.speed_min_rpm <= speed_rpm <= pump.speed_max_rpm):
        raise InputError(
            f"speed_rpm = {speed_rpm!r}; allowed {pump.speed_min_rpm:g}..{pump.speed_max_rpm:g} r/min (pump set)"
        )
    dt = mc.circuit.dt_default_s if dt_s is None else dt_s
    if not (isinstance(dt, (int, float)) and 1e-6 <= dt <= 1e-2):
        raise InputError(f"dt_s = {dt_s!r}; allowed 1e-06..0.01 s")
    for name, v in (("settle_s", settle_s), ("stroke_fraction", stroke_fraction)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 <= v <= (1.0 if name != "settle_s" else 60.0)):
            raise InputError(f"{name} = {v!r}; allowed 0..{1 if name != 'settle_s' else 60}")
    segs = []
    for k, seg in enumerate(segments):
        try:
            dur, inputs = seg
        except (TypeError, ValueError):
            raise InputError(f"segments[{k}] = {seg!r}; allowed (duration_s, {{input: value}})") from None
        if not (isinstance(dur, (int, float)) and math.isfinite(dur) and dt <= dur <= 3600.0):
            raise InputError(f"segments[{k}] duration_s = {dur!r}; allowed {dt:g}..3600 s")
        for name, v in inputs.items():
            if name not in m.INPUT_NAMES:
                raise InputError(f"segments[{k}] input '{name}' unknown; inputs: {', '.join(m.INPUT_NAMES)}")
            lim = 1.0 if name.endswith(".spool_1") else 1e8
            if not (isinstance(v, (int, float)) and math.isfinite(v) and -lim <= v <= lim):
                raise InputError(f"segments[{k}] {name} = {v!r}; allowed {-lim:g}..{lim:g}")
        segs.append((float(dur), dict(inputs)))
    omega = speed_rpm * math.pi / 30.0
    mc.x[:] = rest_state(mc, stroke_fraction)
    if settle_s > 0:
        run_levers(mc, [(settle_s, {})], omega, dt, 10**9)
    mc.acc[: len(m.ACC_AUX)] = 0.0  # the energies count from the end of the settling
    t, X = run_levers(mc, segs, omega, dt, record_every)
    status = int(mc.acc[m.ACC_STATUS])
    return NetlistRun(
        netlist=netlist,
        t_s=t,
        states={n: X[:, i] for i, n in enumerate(m.STATE_NAMES)},
        energies_J={n: float(mc.acc[i]) for i, n in enumerate(m.ACC_NAMES[: len(m.ACC_AUX)])},
        status=status,
        fail_state=m.STATE_NAMES[int(mc.acc[m.ACC_FAIL_INDEX])] if status else None,
    )


def _generated_names() -> list[str]:
    from pathlib import Path

    return sorted(p.stem[4:] for p in Path(__file__).resolve().parent.glob("gen_*.py"))
