"""pythonfmu slaves (FMI 2.0 co-simulation) of the mobilecosim components.

Each exported FMU holds a three-line script (``resources/<module>.py``, written by :mod:`mobilecosim.fmi.export`)
that subclasses one of the classes below, the component's parameter sets as YAML, and ``mobilecosim_fmu.json``
(which sets, steps and start point). The FMU runs the installed ``mobilecosim`` package: the same compiled
kernels as the native master, called once per communication step (no Python per crank degree or hydraulic step).

Common rules (docs/fmi.md):

- all variables SI, with units (and engineering display units) in the model description;
- the communication step must be a positive integer multiple of the component's own step (engine: outer step
  2 ms, with crank-angle inner steps; circuit: its fixed hydraulic step; governor: its ECU period); a larger step
  is sub-stepped with the inputs held, any other step is refused (fmi2Discard with a log line naming it);
- the start is computed in ``exitInitializationMode`` from the inputs and start parameters set before it;
- the whole state lives in float arrays, so ``canGetAndSetFMUstate`` and ``canSerializeFMUstate`` are true;
  reset re-creates the instance (pythonfmu), several instances live side by side.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any
from xml.etree.ElementTree import SubElement

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

from mobilecosim._version import __version__
from mobilecosim.fmi.variables import UnitReal, unit_definitions

META_FILE = "mobilecosim_fmu.json"
STEP_RTOL = 1e-9  # a communication step within this (relative) of an integer multiple of the base step is one

P, I, O, CP, LOCAL = (
    Fmi2Causality.parameter,
    Fmi2Causality.input,
    Fmi2Causality.output,
    Fmi2Causality.calculatedParameter,
    Fmi2Causality.local,
)


def _drop_resources_from_sys_path(resources: str | None) -> None:
    """pythonfmu inserts the resources folder into sys.path at every instantiation; the slaves import nothing
    from there after the class is found, so the entry is removed (sys.path would grow by one per instance).
    Only in an unpacked FMU (it has slavemodule.txt): pythonfmu's builder removes its own entry itself."""
    if resources and (Path(resources) / "slavemodule.txt").exists():
        while resources in sys.path:
            sys.path.remove(resources)


_LOADED_BINARIES: dict[str, object] = {}


def _finalize_pythonfmu_binaries() -> None:
    """atexit (Python hosts): let each pythonfmu binary release its interpreter helper while Python is alive.

    pythonfmu 0.7's binary keeps a worker thread (which also keeps the library loaded after the host unloads it)
    and tears it down in the library's destructor, at process exit after the interpreter has finalized; that
    intermittently corrupted the heap ("corrupted double-linked list" at exit). Its exported
    ``finalizePythonInterpreter`` does the same tear-down; called here, before finalization, the destructor later
    finds nothing to do."""
    for lib in _LOADED_BINARIES.values():
        try:
            lib.finalizePythonInterpreter()
        except Exception:  # noqa: BLE001 - exiting: nothing to report to
            pass
    _LOADED_BINARIES.clear()


def _register_binary(resources: Path, model_identifier: str) -> None:
    """Remember the FMU binary that runs this slave (Python hosts only; see _finalize_pythonfmu_binaries)."""
    import atexit
    import ctypes
    import os

    if not os.path.basename(sys.executable or "").startswith("python"):
        return  # embedded by pythonfmu in a non-Python host: the interpreter is pythonfmu's own
    sub = {"linux": "linux64", "win32": "win64", "darwin": "darwin64"}.get(sys.platform)
    ext = {"linux": ".so", "win32": ".dll", "darwin": ".dylib"}.get(sys.platform)
    if sub is None:
        return
    path = resources.parent / "binaries" / sub / f"{model_identifier}{ext}"
    if str(path) in _LOADED_BINARIES or not path.is_file():
        return
    try:
        lib = ctypes.CDLL(str(path))  # the library the host loaded (same handle), kept loaded until exit anyway
        lib.finalizePythonInterpreter.restype = None
    except (OSError, AttributeError):
        return
    if not _LOADED_BINARIES:
        atexit.register(_finalize_pythonfmu_binaries)
    _LOADED_BINARIES[str(path)] = lib


class MobilecosimSlave(Fmi2Slave):
    """Base: variables with units kept in ``self.v``, metadata, step checks, state snapshot/restore."""

    author = "mobilecosim"
    license = "MIT"
    version = __version__
    kind = ""
    start_depends: tuple[str, ...] | None = None  # variables the start depends on (None: all)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _drop_resources_from_sys_path(self.resources)
        self.res = Path(self.resources)
        if (self.res / "slavemodule.txt").exists():  # an unpacked FMU (not pythonfmu's builder)
            _register_binary(self.res, type(self).__name__)
        self.meta = json.loads((self.res / META_FILE).read_text())
        self.v: dict[str, Any] = {}
        self._units: set[str] = set()
        self.t = 0.0
        self.initialized = False
        self.in_init = False  # in initialization mode
        self.dirty = True  # an input or parameter changed since the start was last computed
        self.base_step_s = float(self.meta["base_step_s"])
        self.description = self.meta["description"]
        self.default_experiment = DefaultExperiment(
            start_time=0.0, stop_time=float(self.meta.get("stop_s", 1.0)), step_size=self.base_step_s
        )

    # ---- declarations --------------------------------------------------------------------------------------
    def real(
        self, name: str, causality, unit: str, description: str, start: float = 0.0, *, variability=None, initial=None
    ) -> None:
        """Declare a Real variable (SI, ``unit`` from mobilecosim.fmi.variables.UNITS)."""
        if variability is None:
            variability = Fmi2Variability.fixed if causality in (P, CP) else Fmi2Variability.continuous
        if initial is None and causality == P:
            initial = Fmi2Initial.exact
        if initial is None and causality == CP:
            initial = Fmi2Initial.calculated
        self.v[name] = float(start)
        self._units.add(unit)
        self.register_variable(
            UnitReal(
                name,
                unit=unit,
                causality=causality,
                description=description,
                variability=variability,
                initial=initial,
                getter=(lambda n=name: self._get(n)) if causality in (O, CP) else (lambda n=name: self.v[n]),
                setter=lambda x, n=name: self._set(n, float(x)),
            )
        )

    def load_inputs(self) -> None:
        """The circuit's load inputs (valve as opening or as flow demand, load pressure), shared by the circuit
        and machine FMUs."""
        self.real("valve_opening_1", I, "1", "flow-control valve opening, fraction of its full area [0, 1]", 0.3)
        self.real("flow_demand_m3_s", I, "m3/s", "valve opening as the flow it passes at the nominal margin", 1e-3)
        self.real("p_load_Pa", I, "Pa", "load (load-sensing) pressure boundary", 1.0e7)

    def boolean(self, name: str, description: str, start: bool) -> None:
        """Declare a Boolean structural parameter."""
        self.v[name] = bool(start)
        self.register_variable(
            Boolean(
                name,
                causality=P,
                description=description,
                variability=Fmi2Variability.fixed,
                initial=Fmi2Initial.exact,
                getter=lambda n=name: self.v[n],
                setter=lambda x, n=name: self._set(n, bool(x)),
            )
        )

    def _set(self, name: str, value) -> None:
        if self.v.get(name) != value and (self.start_depends is None or name in self.start_depends):
            self.dirty = True
        self.v[name] = value

    def _get(self, name: str):
        # FMI 2.0: outputs can be read in initialization mode after inputs were set (a master iterating the
        # connections there, as libcosim does): the start is computed on demand
        if self.in_init and self.dirty:
            self.initialize()
            self.dirty = False
        return self.v[name]

    def to_xml(self, model_options: dict[str, str] = dict()):
        root = super().to_xml(model_options)
        children = list(root)
        idx = next(i for i, c in enumerate(children) if c.tag == "CoSimulation")
        root.insert(idx + 1, unit_definitions(self._units))
        # FMI 2.0 sec. 2.2.8: outputs and calculated parameters computed in initialization mode are InitialUnknowns
        structure = root.find("ModelStructure")
        init = SubElement(structure, "InitialUnknowns")
        for i, var in enumerate(self.vars.values()):
            if var.causality == CP or (
                var.causality == O and var.initial not in (Fmi2Initial.exact, Fmi2Initial.approx)
            ):
                SubElement(init, "Unknown", {"index": str(i + 1)})
        return root

    # ---- life cycle ------------------------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time, tolerance):
        self.t = float(start_time)

    def enter_initialization_mode(self):
        self.in_init = True

    def exit_initialization_mode(self):
        if self.dirty or not self.initialized:
            self.initialize()
        self.in_init, self.dirty, self.initialized = False, False, True

    def initialize(self) -> None:
        """Compute the start from the inputs and start parameters (subclasses)."""

    def n_sub(self, step_size: float) -> int | None:
        """Number of base steps in ``step_size``; None (and an error log) unless it is a positive multiple."""
        n = step_size / self.base_step_s
        if not (n >= 1.0 - STEP_RTOL and abs(n - round(n)) <= STEP_RTOL * max(n, 1.0)):
            self.log(
                f"communication step {step_size:g} s refused: it must be a positive integer multiple of this "
                f"FMU's base step {self.base_step_s:g} s ({self.meta['base_step_doc']})",
                Fmi2Status.error,
            )
            return None
        return int(round(n))

    def fail(self, message: str) -> bool:
        """Log a physical/numerical failure of a step and refuse it."""
        self.log(f"t={self.t:.6f} s: {message}", Fmi2Status.error)
        return False

    # ---- FMU state (all arrays) ------------------------------------------------------------------------------
    def arrays(self) -> dict[str, np.ndarray]:
        """The component's state arrays by name (subclasses)."""
        return {}

    def _get_fmu_state(self) -> dict[str, Any]:
        return {
            "t": self.t,
            "initialized": self.initialized,
            "v": dict(self.v),
            "arrays": {k: [float(x) for x in a] for k, a in self.arrays().items()},
        }

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        self.t = float(state["t"])
        self.v.update(state["v"])
        if state["initialized"] and not self.initialized:
            self.initialize()
            self.initialized = True
        for k, vals in state["arrays"].items():
            self.arrays()[k][:] = np.asarray(vals, dtype=float)


# ---------------------------------------------------------------------------------------------------------------
class EngineSlave(MobilecosimSlave):
    """Crank-angle Diesel engine: shaft speed, fuel (rack or mass) and SOI in; mean brake torque out."""

    kind = "engine"
    start_depends = ("ca_step_rad", "start_omega_rad_s", "start_torque_Nm")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from mobilecosim.engine import kernel as EK
        from mobilecosim.engine.engine import Engine

        self.EK = EK
        self.engine = Engine.from_set(self.res / self.meta["sets"]["engine"])
        self.p, self.tab = self.engine.kernel_args()
        m = self.meta
        self.real(
            "outer_step_s",
            LOCAL,
            "s",
            "outer step: speed held, fuel and SOI set once per step; the communication step must be a multiple of it",
            m["base_step_s"],
            variability=Fmi2Variability.constant,
            initial=Fmi2Initial.exact,
        )
        self.real(
            "ca_step_rad",
            P,
            "rad",
            "crank-angle inner step of the cylinder model (at most)",
            math.radians(m["ca_step_deg"]),
        )
        self.real("start_omega_rad_s", P, "rad/s", "speed of the cyclic-converged start point", m["start_omega_rad_s"])
        self.real("start_torque_Nm", P, "N.m", "brake torque of the cyclic-converged start point", m["start_torque_Nm"])
        self.boolean(
            "fuel_from_rack",
            "true: fuel = rack_1 x full-load fuel at the speed; false: the fuel_kg_per_cyl_cycle input",
            True,
        )
        self.boolean(
            "soi_from_table",
            "true: calibrated static injection timing (MBT table) at the speed; false: the soi_rad_btdc input",
            True,
        )
        self.real("omega_rad_s", I, "rad/s", "shaft speed, held over the step", m["start_omega_rad_s"])
        self.real("rack_1", I, "1", "governor output: fraction of the full-load fuel [0, 1]", 0.5)
        self.real("fuel_kg_per_cyl_cycle", I, "kg", "injected fuel per cylinder and cycle (fuel_from_rack=false)", 0.0)
        self.real(
            "soi_rad_btdc", I, "rad", "static (pump) start of injection before firing TDC (soi_from_table=false)", 0.2
        )
        self.real("brake_torque_Nm", O, "N.m", "mean brake torque over the last step")
        self.real("fuel_used_kg_per_cyl_cycle", O, "kg", "fuel per cylinder and cycle applied in the last step")
        self.real("soi_used_rad_btdc", O, "rad", "start of injection applied in the last step")
        self.real("full_load_fuel_kg_per_cyl_cycle", O, "kg", "calibrated full-load fuel at the input speed")
        self.real("fuel_rate_kg_s", O, "kg/s", "fuel mass injected over the last step / step")
        self.real("fuel_injected_kg", O, "kg", "fuel mass injected since the start")
        self.real(
            "fuel_energy_J",
            O,
            "J",
            "fuel energy released since the start (eta_c LHV x fuel burned; eta_c = 1 without a smoke-limit loss)",
        )
        self.real("indicated_work_J", O, "J", "indicated work since the start")
        self.real("friction_work_J", O, "J", "friction work since the start")
        self.real("wall_heat_J", O, "J", "heat to the cylinder walls since the start")
        self.real("brake_work_J", O, "J", "brake work since the start")
        self.real("crank_angle_rad", O, "rad", "crank angle in the engine cycle [0, 4 pi)")
        self.real("T_intake_manifold_K", O, "K", "intake manifold gas temperature")
        self.real("T_exhaust_manifold_K", O, "K", "exhaust manifold gas temperature")
        self.real("p_max_last_cycle_Pa", O, "Pa", "highest peak cylinder pressure of the last completed cycles")
        self.real("start_rack_1", CP, "1", "rack of the start point (preset the governor with it)")
        self.real("start_fuel_kg_per_cyl_cycle", CP, "kg", "fuel per cylinder and cycle of the start point")
        self.state = self.engine.initial_state()
        self.acc = np.zeros(EK.N_ACC)

    def arrays(self):
        return {"state": self.state, "acc": self.acc}

    def initialize(self):
        from mobilecosim.cosim.system import CoupledSystem

        v = self.v
        speed_rpm = v["start_omega_rad_s"] * 30.0 / math.pi
        # the same converged start as the native coupled run (CoupledSystem.engine_state_at needs only these two)
        shim = SimpleNamespace(engine=self.engine, ca_step_deg=math.degrees(v["ca_step_rad"]))
        st, fuel_mg = CoupledSystem.engine_state_at(shim, speed_rpm, v["start_torque_Nm"])
        self.state[:] = st
        self.acc[:] = 0.0
        v["start_fuel_kg_per_cyl_cycle"] = fuel_mg * 1e-6
        v["start_rack_1"] = fuel_mg / self.engine.full_load_fuel_mg(speed_rpm)
        self._outputs(0.0, 0.0, 0.0, 0.0, 0.0)

    def _outputs(self, torque, fuel, soi, fuel_step, h):
        EK, v, st = self.EK, self.v, self.state
        v["brake_torque_Nm"], v["fuel_used_kg_per_cyl_cycle"], v["soi_used_rad_btdc"] = torque, fuel, soi
        v["full_load_fuel_kg_per_cyl_cycle"] = EK.full_load_fuel_kg(self.tab, v["omega_rad_s"])
        v["fuel_rate_kg_s"] = fuel_step / h if h > 0 else 0.0
        a = self.acc
        v["fuel_injected_kg"], v["fuel_energy_J"] = a[EK.A_FUEL_INJ], a[EK.A_FUEL_ENERGY]
        v["indicated_work_J"], v["friction_work_J"] = a[EK.A_IND_WORK], a[EK.A_FRIC_WORK]
        v["wall_heat_J"], v["brake_work_J"] = a[EK.A_WALL_HEAT], a[EK.A_BRAKE_WORK]
        v["crank_angle_rad"] = st[EK.S_THETA]
        v["T_intake_manifold_K"] = st[EK.vol_base(0) + EK.V_T]
        v["T_exhaust_manifold_K"] = st[EK.vol_base(1) + EK.V_T]
        n = self.engine.n_cylinders
        v["p_max_last_cycle_Pa"] = max(st[EK.cyl_base(n, k) + EK.C_PMAX_LAST] for k in range(n))

    def do_step(self, current_time, step_size):
        n = self.n_sub(step_size)
        if n is None:
            return False
        EK, v = self.EK, self.v
        omega = v["omega_rad_s"]
        lo, hi = self.engine.speed_range_rpm
        if not (0.5 * lo * math.pi / 30.0 <= omega <= 1.5 * hi * math.pi / 30.0):
            return self.fail(f"input omega_rad_s={omega:g} rad/s far outside the engine's range [{lo:g}, {hi:g}] r/min")
        h = self.base_step_s
        fl = EK.full_load_fuel_kg(self.tab, omega)
        fuel = min(max(v["rack_1"], 0.0), 1.0) * fl if v["fuel_from_rack"] else max(v["fuel_kg_per_cyl_cycle"], 0.0)
        soi = EK.soi_rad(self.tab, omega) if v["soi_from_table"] else v["soi_rad_btdc"]
        f0 = self.acc[EK.A_FUEL_INJ]
        tsum = 0.0
        for _ in range(n):
            tsum += EK.engine_advance(self.state, self.p, self.tab, omega, fuel, soi, h, v["ca_step_rad"], self.acc)
            if self.acc[EK.A_STATUS] != 0.0 or not math.isfinite(tsum):
                return self.fail(
                    f"engine kernel status {int(self.acc[EK.A_STATUS])} at {omega * 30 / math.pi:.1f} "
                    f"r/min, fuel {fuel * 1e6:.2f} mg (unphysical state, fuel richer than "
                    f"stoichiometric, or combustion incomplete)"
                )
        self.t = current_time + step_size
        self._outputs(tsum / n, fuel, soi, self.acc[EK.A_FUEL_INJ] - f0, step_size)
        return True


# ---------------------------------------------------------------------------------------------------------------
class CircuitSlave(MobilecosimSlave):
    """Load-sensing pump circuit: shaft speed, valve and load pressure in; pump torque, pressures, flows out."""

    kind = "circuit"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from mobilecosim.hydraulics import kernel as HK
        from mobilecosim.hydraulics.circuit import Circuit

        self.HK = HK
        s = self.meta["sets"]
        self.circuit = Circuit.from_sets(
            self.res / s["pump"],
            self.res / s["circuit"],
            self.res / s["fluid"],
            method=self.meta["method"],
            solver=self.res / s["solver"],
        )
        self.p, self.tab = self.circuit.kernel_args()
        q_ref = 1.0e-3
        self.area_per_flow = self.circuit.valve_area_for_flow(q_ref) / q_ref
        self.area_max = self.circuit.circuit.valve_area_max_m2
        m = self.meta
        self.real(
            "hyd_step_s",
            LOCAL,
            "s",
            "fixed step of the circuit solver; the communication step must be a multiple",
            m["base_step_s"],
            variability=Fmi2Variability.constant,
            initial=Fmi2Initial.exact,
        )
        self.boolean(
            "valve_from_flow_demand",
            "true: the valve area from flow_demand_m3_s (the flow it passes at "
            "the nominal margin); false: from valve_opening_1",
            False,
        )
        self.real(
            "start_omega_rad_s",
            P,
            "rad/s",
            "speed of the steady start (algebraic steady state at the start "
            "inputs); 0: the omega_rad_s input at initialization",
            0.0,
        )
        self.real("omega_rad_s", I, "rad/s", "pump shaft speed, held over the step", m["start_omega_rad_s"])
        self.load_inputs()
        self.real("pump_torque_Nm", O, "N.m", "mean pump shaft torque over the last step")
        self.real("p_delivery_Pa", O, "Pa", "pump delivery pressure")
        self.real("p_load_line_Pa", O, "Pa", "pressure in the load line after the valve")
        self.real("p_ls_Pa", O, "Pa", "load-sensing line pressure at the compensator")
        self.real("p_actuator_Pa", O, "Pa", "swash-plate actuator pressure")
        self.real("swash_angle_rad", O, "rad", "swash-plate angle")
        self.real("swash_fraction_1", O, "1", "swash-plate angle / its maximum (displacement fraction)")
        self.real("pump_flow_m3_s", O, "m3/s", "mean pump outlet flow over the last step")
        self.real("valve_flow_m3_s", O, "m3/s", "mean flow through the valve to the load over the last step")
        self.real("valve_area_m2", O, "m2", "valve area applied")
        self.real("shaft_work_J", O, "J", "pump shaft work since the start")
        self.real("load_work_J", O, "J", "work delivered to the load since the start")
        self.real("valve_loss_J", O, "J", "throttling loss in the valve since the start")
        self.real("pump_loss_J", O, "J", "pump losses since the start")
        self.x = np.zeros(HK.N_X)
        self.u = np.zeros(HK.N_U)
        self.acc = np.zeros(HK.N_ACC)

    def arrays(self):
        return {"x": self.x, "u": self.u, "acc": self.acc}

    def _inputs(self) -> bool:
        HK, v = self.HK, self.v
        area = (
            v["flow_demand_m3_s"] * self.area_per_flow
            if v["valve_from_flow_demand"]
            else v["valve_opening_1"] * self.area_max
        )
        if not (0.0 <= area <= self.area_max * (1 + 1e-12)) or not (0.0 <= v["p_load_Pa"] <= 4.0e7):
            return False
        self.u[HK.U_VALVE_AREA], self.u[HK.U_P_LOAD] = area, v["p_load_Pa"]
        return True

    def initialize(self):
        HK = self.HK
        self.u[:] = self.circuit.inputs(p_load_Pa=1e5, valve_area_m2=0.0)
        if not self._inputs():
            raise ValueError(
                f"circuit FMU: start inputs out of range (valve {self.v['valve_opening_1']:g}, "
                f"flow {self.v['flow_demand_m3_s']:g} m3/s, p_load {self.v['p_load_Pa']:g} Pa)"
            )
        w = self.v["start_omega_rad_s"] if self.v["start_omega_rad_s"] > 0 else self.v["omega_rad_s"]
        self.x[:] = self.circuit.solve_steady(self.u, w)
        self.acc[:] = 0.0
        aux = self.circuit.outputs(self.x, w, self.u)
        self._outputs(aux[HK.AUX_TORQUE], aux[HK.AUX_Q_PUMP], aux[HK.AUX_Q_VALVE])

    def _outputs(self, torque, q_pump, q_valve):
        HK, v, x, a = self.HK, self.v, self.x, self.acc
        v["pump_torque_Nm"], v["pump_flow_m3_s"], v["valve_flow_m3_s"] = torque, q_pump, q_valve
        v["p_delivery_Pa"], v["p_load_line_Pa"], v["p_ls_Pa"] = x[HK.X_PD], x[HK.X_PL], x[HK.X_PLS]
        v["p_actuator_Pa"], v["swash_angle_rad"] = x[HK.X_PACT], x[HK.X_ALPHA]
        v["swash_fraction_1"] = x[HK.X_ALPHA] / self.circuit.pump.alpha_max_rad
        v["valve_area_m2"] = self.u[HK.U_VALVE_AREA]
        v["shaft_work_J"], v["load_work_J"] = a[HK.ACC_W_SHAFT], a[HK.ACC_W_LOAD]
        v["valve_loss_J"], v["pump_loss_J"] = a[HK.ACC_W_VALVE], a[HK.ACC_W_PUMP_LOSS]

    def do_step(self, current_time, step_size):
        n = self.n_sub(step_size)
        if n is None:
            return False
        HK, a = self.HK, self.acc
        if not self._inputs():
            return self.fail(
                f"inputs out of range: valve_opening_1={self.v['valve_opening_1']:g} (allowed [0, 1]) "
                f"or flow_demand_m3_s={self.v['flow_demand_m3_s']:g}, p_load_Pa="
                f"{self.v['p_load_Pa']:g} (allowed [0, 4e7])"
            )
        vp, vv = a[HK.ACC_V_PUMP], a[HK.ACC_V_VALVE]
        tq = HK.circuit_advance(self.x, self.p, self.tab, self.v["omega_rad_s"], self.u, self.base_step_s, n, a)
        if a[HK.ACC_STATUS] != HK.STATUS_OK or not math.isfinite(tq):
            return self.fail(
                f"hydraulic circuit diverged (status {a[HK.ACC_STATUS]:g}); state: {self.circuit.describe(self.x)}"
            )
        self.t = current_time + step_size
        self._outputs(tq, (a[HK.ACC_V_PUMP] - vp) / step_size, (a[HK.ACC_V_VALVE] - vv) / step_size)
        return True


# ---------------------------------------------------------------------------------------------------------------
class GovernorSlave(MobilecosimSlave):
    """PI speed governor (segment-time speed, tracking anti-windup): speed and target in, rack out.

    At each ECU period it samples the inputs, computes the rack and holds it as its output over the period."""

    kind = "governor"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from mobilecosim.control import governor as G

        self.G = G
        gp = G.Governor.from_set(self.res / self.meta["sets"]["governor"]).params
        self.real(
            "ecu_period_s",
            LOCAL,
            "s",
            "controller sample period; the communication step must be a multiple",
            gp.ecu_period_s,
            variability=Fmi2Variability.constant,
            initial=Fmi2Initial.exact,
        )
        self.real("kp_1_per_rad_s", P, "1/(rad/s)", "proportional gain on speed error", gp.kp_1_per_rad_s)
        self.real("ki_1_per_rad", P, "1/rad", "integral gain on speed error", gp.ki_1_per_rad)
        self.real("tracking_time_s", P, "s", "anti-windup tracking time constant", gp.tracking_time_s)
        self.real("rack_min_1", P, "1", "lower output bound", gp.rack_min_1)
        self.real("rack_max_1", P, "1", "upper output bound", gp.rack_max_1)
        self.real(
            "speed_window_rad",
            P,
            "rad",
            "angle over which the speed is measured (segment time); 0 = none",
            math.radians(gp.speed_window_deg),
        )
        self.real("start_rack_1", P, "1", "integrator preset: the output at zero error at the start (bumpless)", 0.5)
        self.real(
            "start_omega_rad_s",
            P,
            "rad/s",
            "speed the measurement history is filled with at the start (steady running before it); 0: empty history",
            0.0,
        )
        self.real("omega_rad_s", I, "rad/s", "measured shaft speed", 209.0)
        self.real("omega_target_rad_s", I, "rad/s", "target speed", 209.0)
        self.real("rack_1", O, "1", "fraction of the full-load fuel, held over the period")
        self.gs = np.zeros(G.GS_SIZE)
        self.gp = np.zeros(G.GP_SIZE)

    def arrays(self):
        return {"gs": self.gs, "gp": self.gp}

    def initialize(self):
        G, v = self.G, self.v
        self.gp[G.GP_KP], self.gp[G.GP_KI], self.gp[G.GP_TT] = (
            v["kp_1_per_rad_s"],
            v["ki_1_per_rad"],
            v["tracking_time_s"],
        )
        self.gp[G.GP_UMIN], self.gp[G.GP_UMAX], self.gp[G.GP_WIN] = (
            v["rack_min_1"],
            v["rack_max_1"],
            v["speed_window_rad"],
        )
        w = v["start_omega_rad_s"]
        self.gs[:] = G.Governor.initial_state(
            v["start_rack_1"], w if w > 0 else None, self.base_step_s if w > 0 else None
        )
        v["rack_1"] = min(max(v["start_rack_1"], v["rack_min_1"]), v["rack_max_1"])

    def do_step(self, current_time, step_size):
        n = self.n_sub(step_size)
        if n is None:
            return False
        v = self.v
        for _ in range(n):
            v["rack_1"] = self.G.governor_step(
                self.gs, self.gp, v["omega_target_rad_s"], v["omega_rad_s"], self.base_step_s
            )
        self.t = current_time + step_size
        return True


# ---------------------------------------------------------------------------------------------------------------
class ShaftSlave(MobilecosimSlave):
    """One rigid inertia: engine, pump and external torques in, speed out (energy-consistent update).

    With ``work_inputs`` the engine and pump exchange their cumulative shaft work instead of their mean torques:
    J/2 (w1^2 - w0^2) is then exactly the work the components report for the step they last completed, so a
    master that lags the exchange by a step (Jacobi) cannot create or destroy energy on the shaft."""

    kind = "shaft"
    start_depends = ("inertia_kg_m2", "start_omega_rad_s", "omega_min_rad_s")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from mobilecosim.driveline.shaft import load_shaft, shaft_speed_after

        self._speed_after = shaft_speed_after.py_func  # the master's update, run as Python (same IEEE result)
        sh = load_shaft(self.res / self.meta["sets"]["driveline"])
        self.real("inertia_kg_m2", P, "kg.m2", "total inertia on the shaft", sh.inertia_kg_m2)
        self.real("start_omega_rad_s", P, "rad/s", "speed at the start", self.meta["start_omega_rad_s"])
        self.real(
            "omega_min_rad_s",
            P,
            "rad/s",
            "below this speed the shaft is stalled (held at 0)",
            sh.speed_min_rpm * math.pi / 30.0,
        )
        self.boolean(
            "work_inputs",
            "true: engine_work_J and pump_work_J (cumulative shaft work) drive the shaft; false: the mean torques",
            False,
        )
        self.real("engine_torque_Nm", I, "N.m", "mean engine brake torque over the step", 0.0)
        self.real("pump_torque_Nm", I, "N.m", "mean pump shaft torque over the step", 0.0)
        self.real("external_torque_Nm", I, "N.m", "external load torque (positive brakes the shaft)", 0.0)
        self.real("engine_work_J", I, "J", "engine brake work since the start (work_inputs=true)", 0.0)
        self.real("pump_work_J", I, "J", "pump shaft work since the start (work_inputs=true)", 0.0)
        self.real("omega_rad_s", O, "rad/s", "shaft speed")
        self.real("stalled_1", O, "1", "1 once the speed fell below omega_min_rad_s (the shaft then stays at 0)")
        self.real("kinetic_energy_J", O, "J", "kinetic energy of the shaft")
        self.w = np.zeros(4)  # speed [rad/s], stalled flag, engine and pump work seen at the last step [J]

    def arrays(self):
        return {"w": self.w}

    def initialize(self):
        self.w[:] = (self.v["start_omega_rad_s"], 0.0, 0.0, 0.0)
        self._outputs()

    def _outputs(self):
        v = self.v
        v["omega_rad_s"], v["stalled_1"] = self.w[0], self.w[1]
        v["kinetic_energy_J"] = 0.5 * v["inertia_kg_m2"] * self.w[0] ** 2

    def do_step(self, current_time, step_size):
        v, w = self.v, self.w[0]
        if v["work_inputs"]:
            w_net = (v["engine_work_J"] - self.w[2]) - (v["pump_work_J"] - self.w[3])
            self.w[2], self.w[3] = v["engine_work_J"], v["pump_work_J"]
        else:
            w_net = (v["engine_torque_Nm"] - v["pump_torque_Nm"]) * w * step_size
        w_net -= v["external_torque_Nm"] * w * step_size
        if self.w[1] == 0.0:
            # J/2 (w1^2 - w0^2) = W_net (docs/theory/cosim.md), torques held over the step
            w = self._speed_after(w, w_net, v["inertia_kg_m2"])
            if w < v["omega_min_rad_s"]:
                self.w[1] = 1.0
                w = 0.0
                self.log(
                    f"t={current_time + step_size:.4f} s: shaft stalled (speed below {v['omega_min_rad_s']:g} rad/s)",
                    Fmi2Status.warning,
                )
            self.w[0] = w
        self.t = current_time + step_size
        self._outputs()
        return True


# ---------------------------------------------------------------------------------------------------------------
class MachineSlave(MobilecosimSlave):
    """The whole coupled system (engine, governor, shaft, circuit) in the native compiled master.

    The operator's inputs (target speed, valve, load pressure, external torque) are held over each communication
    step; the start is the native steady start at the inputs given before initialization."""

    kind = "machine"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from mobilecosim.control.governor import Governor
        from mobilecosim.cosim.system import CoupledSystem
        from mobilecosim.driveline.shaft import load_shaft
        from mobilecosim.engine.engine import Engine
        from mobilecosim.hydraulics.circuit import Circuit

        s = {k: str(self.res / f) for k, f in self.meta["sets"].items()}
        self.system = CoupledSystem(
            Engine.from_set(s["engine"]),
            Circuit.from_sets(s["pump"], s["circuit"], s["fluid"], solver=s["solver"]),
            Governor.from_set(s["governor"]),
            load_shaft(s["driveline"]),
            h_s=self.meta["base_step_s"],
            ca_step_deg=self.meta["ca_step_deg"],
        )
        m = self.meta
        self.real(
            "macro_step_s",
            LOCAL,
            "s",
            "master macro step (engine outer step, ECU period); the communication step must be a multiple",
            m["base_step_s"],
            variability=Fmi2Variability.constant,
            initial=Fmi2Initial.exact,
        )
        self.boolean("valve_from_flow_demand", "true: the valve from flow_demand_m3_s; false: valve_opening_1", True)
        self.real("target_speed_rad_s", I, "rad/s", "governor target speed", m["start_omega_rad_s"])
        self.load_inputs()
        self.real("external_torque_Nm", I, "N.m", "extra load torque on the shaft", 0.0)
        self.real("speed_rad_s", O, "rad/s", "shaft speed at the end of the step")
        self.real("engine_torque_Nm", O, "N.m", "mean engine brake torque over the last step")
        self.real("pump_torque_Nm", O, "N.m", "mean pump shaft torque over the last step")
        self.real("rack_1", O, "1", "governor output in the last macro step")
        self.real("fuel_rate_kg_s", O, "kg/s", "fuel mass injected over the last step / step")
        self.real("fuel_injected_kg", O, "kg", "fuel mass injected since the start")
        self.real("p_delivery_Pa", O, "Pa", "pump delivery pressure")
        self.real("p_load_line_Pa", O, "Pa", "pressure in the load line after the valve")
        self.real("p_ls_Pa", O, "Pa", "load-sensing line pressure")
        self.real("swash_angle_rad", O, "rad", "swash-plate angle")
        self.real("valve_flow_m3_s", O, "m3/s", "mean flow to the load over the last step")
        self.arr: dict[str, np.ndarray] = {}

    def arrays(self):
        return self.arr

    def _scenario(self):
        from mobilecosim.cosim.scenario import Scenario

        v = self.v
        d = {
            "name": "fmu",
            "duration_s": 1.0,
            "target_speed_rpm": v["target_speed_rad_s"] * 30.0 / math.pi,
            "load_pressure_bar": v["p_load_Pa"] * 1e-5,
            "external_torque_Nm": v["external_torque_Nm"],
        }
        if v["valve_from_flow_demand"]:
            d["flow_demand_l_min"] = v["flow_demand_m3_s"] * 6.0e4
        else:
            d["valve_opening_1"] = v["valve_opening_1"]
        return Scenario.from_dict(d, origin="machine FMU inputs")

    def initialize(self):
        from mobilecosim.control.governor import Governor
        from mobilecosim.hydraulics import kernel as HK

        st = self.system.scenario_start(self._scenario())
        self.master = self.system.master(st.e0, st.x0, st.u0)
        self.rack0 = st.rack0
        self.arr = {
            "engine": st.e0.copy(),
            "circuit": st.x0.copy(),
            "governor": Governor.initial_state(st.rack0, st.omega0, self.system.h),
            "shaft": np.array([st.omega_start]),
            "fuel": np.zeros(1),
        }
        v = self.v
        v["speed_rad_s"], v["rack_1"] = st.omega_start, st.rack0
        r = self.system.pump_drive_ratio  # torque on the engine shaft of a pump at r * omega
        v["pump_torque_Nm"] = r * self.system.circuit.outputs(st.x0, r * st.omega0, st.u0)[HK.AUX_TORQUE]
        v["engine_torque_Nm"] = v["pump_torque_Nm"] + v["external_torque_Nm"]
        self._circuit_outputs(st.x0)

    def _circuit_outputs(self, x):
        from mobilecosim.hydraulics import kernel as HK

        v = self.v
        v["p_delivery_Pa"], v["p_load_line_Pa"], v["p_ls_Pa"] = x[HK.X_PD], x[HK.X_PL], x[HK.X_PLS]
        v["swash_angle_rad"] = x[HK.X_ALPHA]

    def do_step(self, current_time, step_size):
        from mobilecosim.cosim import kernel as CK
        from mobilecosim.cosim.master import Profile
        from mobilecosim.errors import MobilecosimError
        from mobilecosim.hydraulics import kernel as HK

        n = self.n_sub(step_size)
        if n is None:
            return False
        v = self.v
        c = self.system.circuit
        area = (
            c.valve_area_for_flow(v["flow_demand_m3_s"])
            if v["valve_from_flow_demand"]
            else v["valve_opening_1"] * c.circuit.valve_area_max_m2
        )
        one = np.array([0.0])
        prof = [
            Profile(one, np.array([v["target_speed_rad_s"]]), CK.DEST_TARGET_SPEED),
            Profile(one, np.array([v["external_torque_Nm"]]), CK.DEST_EXT_TORQUE),
            Profile(one, np.array([v["p_load_Pa"]]), CK.DEST_HYD_U0 + HK.U_P_LOAD),
            Profile(one, np.array([area]), CK.DEST_HYD_U0 + HK.U_VALVE_AREA),
        ]
        a = self.arr
        try:
            res = self.master.run(
                n * self.system.h,
                a["shaft"][0],
                prof,
                rack0=self.rack0,
                t0_s=current_time,
                state={k: a[k] for k in ("engine", "circuit", "governor", "shaft")},
                as_dataset=False,
            )
        except MobilecosimError as exc:
            return self.fail(str(exc))
        for k, arr in res.final_state.items():
            a[k][:] = arr
        rec, col = res.rec, res.columns
        fuel_step = rec[-1, col["engine_acc_fuel_injected_kg"]]
        a["fuel"][0] += fuel_step
        v["speed_rad_s"] = a["shaft"][0]
        v["engine_torque_Nm"] = float(np.mean(rec[:, col["torque_engine"]]))
        v["pump_torque_Nm"] = float(np.mean(rec[:, col["torque_pump"]]))
        v["rack_1"] = float(rec[-1, col["rack"]])
        v["fuel_rate_kg_s"] = fuel_step / step_size
        v["fuel_injected_kg"] = a["fuel"][0]
        v["valve_flow_m3_s"] = rec[-1, col["hyd_acc_valve_volume_m3"]] / step_size
        self._circuit_outputs(a["circuit"])
        self.t = current_time + step_size
        return True
