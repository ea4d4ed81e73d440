"""The coupled system of paper Fig. 13: engine + governor + shaft + load-sensing pump circuit, for any machine.

:class:`CoupledSystem` takes the components of a machine (:meth:`CoupledSystem.from_machine`;
:meth:`CoupledSystem.default` is the paper's machine), hands them to the :class:`Master` as kernel blocks, and adds
what a user of the coupled model needs: scenario runs with named signals and an energy balance (:meth:`simulate`),
steady starts (:meth:`engine_state_at`, :meth:`phase_corrected_speed`) and the provenance of every result
(:meth:`set_names`: the resolved machine).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import xarray as xr

from mobilecosim._version import __version__
from mobilecosim.control.governor import Governor
from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim.external import ConstantBlock, ExternalBlock
from mobilecosim.cosim.master import CircuitBlock, EngineBlock, Master, Profile
from mobilecosim.cosim.scenario import Scenario, scenario_limits
from mobilecosim.driveline.shaft import ShaftParams
from mobilecosim.engine import kernel as EK
from mobilecosim.engine.engine import DEFAULT_CA_STEP_DEG, DEFAULT_OUTER_STEP_S, Engine
from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.errors import InputError
from mobilecosim.hydraulics import kernel as HK
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.layouts import names_in_order
from mobilecosim.units import BAR_PA, DEG_RAD, KW_W, L_MIN_M3_S, MG_KG, RPM_RAD_S

VALVE_ALIAS_FLOW_M3_S = 1.0e-3  # any flow: the valve area for a flow demand at the nominal margin is linear in it

# accumulator names keyed by the kernels' index constants (mobilecosim.layouts: a missing name fails at import);
# the master sizes its accumulator arrays from these lists
ENGINE_ACC_NAMES = list(
    names_in_order(
        {
            EK.A_FUEL_ENERGY: "fuel_energy_J",
            EK.A_IND_WORK: "indicated_work_J",
            EK.A_FRIC_WORK: "friction_work_J",
            EK.A_WALL_HEAT: "wall_heat_J",
            EK.A_EXH_ENTH: "exhaust_enthalpy_J",
            EK.A_FUEL_BURNED: "fuel_burned_kg",
            EK.A_AIR_IN: "air_in_kg",
            EK.A_EXH_OUT: "exhaust_out_kg",
            EK.A_TIME: "time_s",
            EK.A_TEM_DT: "T_em_dt_K_s",
            EK.A_PMAX: "pmax_Pa",
            EK.A_STATUS: "status",
            EK.A_FUEL_INJ: "fuel_injected_kg",
            EK.A_NSTEPS: "inner_steps",
            EK.A_BRAKE_WORK: "brake_work_J",
            EK.A_AIR_TRAPPED: "air_trapped_kg",
            EK.A_MAN_HEAT: "manifold_heat_J",
            EK.A_PUMP_WORK: "pumping_work_J",
        },
        EK.N_ACC,
        "the engine accumulators",
    )
)
HYD_ACC_NAMES = list(
    names_in_order(
        {
            HK.ACC_W_SHAFT: "shaft_work_J",
            HK.ACC_W_HYD: "hydraulic_work_J",
            HK.ACC_W_LOAD: "load_work_J",
            HK.ACC_W_VALVE: "valve_loss_J",
            HK.ACC_W_PUMP_LOSS: "pump_loss_J",
            HK.ACC_W_PILOT: "pilot_work_J",
            HK.ACC_V_PUMP: "pump_volume_m3",
            HK.ACC_V_VALVE: "valve_volume_m3",
            HK.ACC_STEPS: "steps",
            HK.ACC_STATUS: "status",
            HK.ACC_FAIL_STEP: "fail_step",
            HK.ACC_FAIL_INDEX: "fail_index",
            HK.ACC_US_CUT: "underspeed_cut_1",
            HK.ACC_US_OMEGA_F: "underspeed_speed_sensed_rad_s",
            # the netlist's own accumulators (generated: the relief valve's loss energy relief_loss_J, ...)
            **{HK.ACC_NET0 + i: name for i, name in enumerate(HK.ACC_NET_NAMES)},
        },
        # ACC_US_CUT, ACC_US_OMEGA_F: held states of the under-speed function, not accumulators
        HK.N_ACC,
        "the circuit accumulators",
    )
)
# circuit inputs a profile or an external block can set, by name (SI); the anti-stall inputs: docs/theory/pump.md
HYD_INPUTS = {
    "valve_area_m2": HK.U_VALVE_AREA,
    "p_load_Pa": HK.U_P_LOAD,
    "pump_torque_limit_Nm": HK.U_TORQUE_LIMIT,
    "underspeed_cut_on_1": HK.U_UNDERSPEED_ON,
    "governor_target_rad_s": HK.U_TARGET_SPEED,
}
# the governor's target speed reaches the pump control as the circuit input governor_target_rad_s (the under-speed
# threshold is set from it): the master writes it from the governor's effective target (the target-speed profile,
# or the block that writes target_speed_rad_s), one path (CircuitBlock.target_input)
GOVERNOR_TARGET_INPUT = "governor_target_rad_s"
# scenario profile keys of the anti-stall inputs (same units as the inputs)
ANTI_STALL_KEYS = ("pump_torque_limit_Nm", "underspeed_cut_on_1")
# recorded circuit states: raw record column (SI), state index, Dataset variable, scale raw -> Dataset, unit
HYD_RECORD = [
    ("p_delivery_Pa", HK.X_PD, "p_delivery_bar", 1.0 / BAR_PA, "bar"),
    ("p_load_Pa", HK.X_PL, "p_load_bar", 1.0 / BAR_PA, "bar"),
    ("p_ls_line_Pa", HK.X_PLS, "p_ls_line_bar", 1.0 / BAR_PA, "bar"),
    ("p_actuator_Pa", HK.X_PACT, "p_actuator_bar", 1.0 / BAR_PA, "bar"),
    ("swash_angle_rad", HK.X_ALPHA, "swash_angle_rad", 1.0, "rad"),
]


@dataclass
class ScenarioStart:
    """Initial conditions of a scenario run: profiles, component states, start rack, speeds [rad/s]."""

    profiles: list[Profile]
    e0: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    rack0: float
    omega0: float  # cycle-mean start speed
    omega_start: float  # instantaneous start speed (phase-corrected)
    pump: bool  # native circuit on the shaft
    external_circuit: bool = False  # an external block gives the pump torque


def _writes_load(block: ExternalBlock) -> bool:
    """A block that writes the load side (circuit inputs, external or pump torque): started before the engine."""
    return any(o not in ("rack_1", "target_speed_rad_s", "soi_rad_btdc") for o in block.outputs)


class CoupledSystem:
    """Engine, governor, shaft and circuit on one shaft, solved by the multi-rate master.

    h_s: macro step (engine/ECU) [s]; hyd_dt_s: hydraulic step [s] (h_s must be an integer multiple);
    ca_step_deg: engine inner crank-angle step [deg CA].
    """

    def __init__(
        self,
        engine: Engine,
        circuit: Circuit,
        governor: Governor,
        shaft: ShaftParams,
        *,
        h_s: float = DEFAULT_OUTER_STEP_S,
        hyd_dt_s: float | None = None,
        ca_step_deg: float = DEFAULT_CA_STEP_DEG,
    ):
        self.engine, self.circuit, self.governor, self.shaft = engine, circuit, governor, shaft
        self.h = float(h_s)
        dt = circuit.dt_default_s if hyd_dt_s is None else float(hyd_dt_s)
        n_sub = self.h / dt
        if dt <= 0 or abs(n_sub - round(n_sub)) > 1e-6 * n_sub or round(n_sub) < 1:
            raise InputError(f"hyd_dt_s={dt:g} s must divide the macro step h_s={self.h:g} s into whole steps")
        self.n_sub = int(round(n_sub))
        if not (0.05 <= ca_step_deg <= 5.0):
            raise InputError(f"ca_step_deg={ca_step_deg:g} out of range, allowed [0.05, 5] deg CA")
        self.ca_step_deg = float(ca_step_deg)
        lo_e, hi_e = engine.speed_range_rpm
        self.speed_limits_rpm = (max(shaft.speed_min_rpm, 0.0), shaft.speed_max_rpm)
        # pump speed / engine speed (driveline pump_drive_ratio_1): the circuit runs at ratio * omega and its
        # torque acts on the engine shaft as ratio * T_pump (docs/theory/cosim.md, "Pump drive ratio")
        self.pump_drive_ratio = float(shaft.pump_drive_ratio_1)
        self.engine_speed_range_rpm = (lo_e, hi_e)

    @classmethod
    def from_machine(cls, machine, *, method: str | None = None, **kw) -> "CoupledSystem":
        """The coupled system of a :class:`~mobilecosim.machine.Machine` (``method``: the hydraulic fixed-step
        method, default the circuit's own; ``kw``: h_s, hyd_dt_s, ca_step_deg)."""
        out = cls(machine.engine(), machine.circuit(method), machine.governor(), machine.shaft(), **kw)
        out._machine = machine
        return out

    @classmethod
    def default(cls, *, method: str | None = None, **kw) -> "CoupledSystem":
        """The paper's machine (:data:`mobilecosim.machine.DEFAULT_MACHINE`)."""
        from mobilecosim.machine import Machine

        return cls.from_machine(Machine.load(), method=method, **kw)

    @property
    def machine(self):
        """The :class:`~mobilecosim.machine.Machine` this system was built from (for a system assembled from
        components in code, a machine made of those components)."""
        m = getattr(self, "_machine", None)
        if m is None:
            from mobilecosim.machine import Machine

            m = Machine.from_components(
                engine=self.engine, circuit=self.circuit, governor=self.governor, shaft=self.shaft
            )
            self._machine = m
        return m

    def with_governor(self, governor: Governor) -> "CoupledSystem":
        """The same system with another governor."""
        out = CoupledSystem(
            self.engine,
            self.circuit,
            governor,
            self.shaft,
            h_s=self.h,
            hyd_dt_s=self.h / self.n_sub,
            ca_step_deg=self.ca_step_deg,
        )
        m = getattr(self, "_machine", None)
        if m is not None:
            out._machine = m.with_set("governor", governor.params)
        return out

    def with_circuit(self, circuit: Circuit) -> "CoupledSystem":
        """The same system with another circuit (e.g. another margin setting)."""
        out = CoupledSystem(
            self.engine,
            circuit,
            self.governor,
            self.shaft,
            h_s=self.h,
            hyd_dt_s=self.h / self.n_sub,
            ca_step_deg=self.ca_step_deg,
        )
        m = getattr(self, "_machine", None)
        if m is not None:
            out._machine = (
                m.with_set("pump", circuit.pump).with_set("circuit", circuit.circuit).with_set("fluid", circuit.fluid)
            )
        return out

    @property
    def rated_speed_rpm(self) -> float:
        """Rated speed of the engine's data sheet [r/min]."""
        ds = self.machine.datasheet
        if ds is None:
            raise InputError(f"machine '{self.machine.name}' has no engine data sheet: give the speed explicitly")
        return float(ds.rated_speed_rpm)

    def set_names(self) -> dict:
        """Provenance of a result: the machine (name, hash, resolved content), the sets, software and steps."""
        return {
            **self.machine.attrs(),
            "engine_set": self.engine.params.name,
            "pump_set": self.circuit.pump.name,
            "circuit_set": self.circuit.circuit.name,
            "fluid_set": self.circuit.fluid.name,
            "governor_set": self.governor.params.name,
            "driveline_set": self.shaft.name,
            "software_version": __version__,
            "h_s": self.h,
            "hyd_dt_s": self.h / self.n_sub,
            "hyd_method": self.circuit.method,
            "ca_step_deg": self.ca_step_deg,
        }

    # ---- blocks --------------------------------------------------------------------------------------------
    def _engine_block(self, state: np.ndarray) -> EngineBlock:
        p, tab = self.engine.kernel_args()
        return EngineBlock(
            EK.engine_advance,
            p,
            tab,
            state,
            ENGINE_ACC_NAMES,
            EK.full_load_fuel_kg,
            EK.soi_rad,
            status_index=EK.A_STATUS,
            ca_step_rad=self.ca_step_deg * DEG_RAD,
            state_names=list(self.engine.state_names),
        )

    def _circuit_block(self, x: np.ndarray, u: np.ndarray) -> CircuitBlock:
        p, tab = self.circuit.kernel_args()
        q_ref = VALVE_ALIAS_FLOW_M3_S
        alias = {
            "flow_demand_m3_s": ("valve_area_m2", self.circuit.valve_area_for_flow(q_ref) / q_ref),
            "valve_opening_1": ("valve_area_m2", self.circuit.circuit.valve_area_max_m2),
        }
        return CircuitBlock(
            HK.circuit_advance,
            p,
            tab,
            x,
            u,
            dict(HYD_INPUTS),
            record=HYD_RECORD,
            acc_names=HYD_ACC_NAMES,
            status_index=HK.ACC_STATUS,
            n_sub=self.n_sub,
            state_names=list(self.circuit.state_names),
            input_alias=alias,
            target_input=GOVERNOR_TARGET_INPUT,
        )

    def master(self, e_state, x, u, pump: bool = True, external_circuit: bool = False) -> Master:
        """The master of this system from the given states; ``external_circuit``: the circuit is replaced by an
        external block (a stand-in keeps the circuit inputs' names and profiles, the block gives the torque)."""
        cir = self._circuit_block(x, u) if pump or external_circuit else None
        if external_circuit:
            cir.fn, cir.record, cir.acc_names, cir.status_index, cir.n_sub = CK.null_circuit, [], [], -1, 1
            cir.state_names, cir.native = [], False
        return Master(
            self._engine_block(e_state),
            cir,
            self.governor.kernel_args(),
            self.shaft.inertia_kg_m2,
            self.speed_limits_rpm,
            h_s=self.h,
            pump_drive_ratio=self.pump_drive_ratio,
        )

    # ---- initial conditions ----------------------------------------------------------------------------------
    def engine_state_at(self, speed_rpm: float, torque_Nm: float, *, cycles: int | None = None):
        """(engine state, fuel mg) of a cyclic-converged engine point giving ``torque_Nm`` at ``speed_rpm``.

        The fuel is found by a secant iteration on run_point torque (brake torque is nearly linear in fuel)."""
        eng = self.engine
        fl = eng.full_load_fuel_mg(speed_rpm)
        f0, f1 = 0.3 * fl, 0.8 * fl
        r0 = eng.run_point(speed_rpm, f0, ca_step_deg=self.ca_step_deg)
        r1 = eng.run_point(speed_rpm, f1, ca_step_deg=self.ca_step_deg, state=r0.state)
        for _ in range(6):
            if abs(r1.torque_Nm - r0.torque_Nm) < 1e-9:
                break
            f2 = f1 + (torque_Nm - r1.torque_Nm) * (f1 - f0) / (r1.torque_Nm - r0.torque_Nm)
            f2 = min(max(f2, 0.0), fl)
            r0, r1 = r1, eng.run_point(speed_rpm, f2, ca_step_deg=self.ca_step_deg, state=r1.state)
            f0, f1 = f1, f2
            if abs(r1.torque_Nm - torque_Nm) < 1e-3 * max(abs(torque_Nm), 1.0) or f2 in (0.0, fl):
                break
        return r1.state, f1

    def phase_corrected_speed(
        self,
        e0,
        x0,
        u0,
        omega_mean: float,
        rack0: float,
        profiles: list[Profile],
        pump: bool = True,
        held: dict[str, float] | None = None,
        external_circuit: bool = False,
    ) -> float:
        """Initial instantaneous speed [rad/s] whose engine-cycle mean is ``omega_mean``.

        The engine state of a converged point starts at a fixed crank phase, where the instantaneous speed of
        steady running differs from its cycle mean by the firing ripple. One engine cycle at constant rack
        (governor gains zero) from ``omega_mean`` measures that offset; starting from the corrected speed
        the run begins in steady running instead of with a ripple-sized speed step. ``held``: start outputs of
        external blocks (destination -> value), held constant during that cycle."""
        m = self.master(e0, x0, u0, pump=pump, external_circuit=external_circuit)
        gp = m.gov_p.copy()
        gp[0] = gp[1] = 0.0
        m.gov_p = gp
        n = max(2, int(round(FOUR_PI / omega_mean / self.h)))
        ext = [ConstantBlock(held, period_s=self.h, name="start_values")] if held else []
        res = m.run(
            n * self.h,
            omega_mean,
            profiles,
            rack0=rack0,
            omega_history_rad_s=omega_mean,
            external=ext,
            as_dataset=False,
        ).raise_on_event()
        # the speed as the Dataset would give it (r/min) and back: the same bits as before, without building one
        # (a Dataset cost about as much as the cycle itself; a study calls this once per task)
        w = (res.rec[:, CK.RC_OMEGA] / RPM_RAD_S) * RPM_RAD_S
        return float(omega_mean - (np.mean(w) - omega_mean))

    # ---- scenario runs ---------------------------------------------------------------------------------------
    def _profiles(self, sc: Scenario) -> tuple[list[Profile], float, float, float]:
        prof = []
        ts = sc.profile("target_speed_rpm")
        prof.append(Profile(ts[:, 0], ts[:, 1] * RPM_RAD_S, CK.DEST_TARGET_SPEED))
        te = sc.profile("external_torque_Nm")
        prof.append(Profile(te[:, 0], te[:, 1], CK.DEST_EXT_TORQUE))
        pl = sc.profile("load_pressure_bar")
        prof.append(Profile(pl[:, 0], pl[:, 1] * BAR_PA, CK.DEST_HYD_U0 + HK.U_P_LOAD))
        if sc.valve_opening_1 is not None:
            vo = sc.profile("valve_opening_1")
            area = vo[:, 1] * self.circuit.circuit.valve_area_max_m2
        else:
            vo = sc.profile("flow_demand_l_min") if sc.flow_demand_l_min is not None else np.array([[0.0, 0.0]])
            area = np.array([self.circuit.valve_area_for_flow(q * L_MIN_M3_S) for q in vo[:, 1]])
        prof.append(Profile(vo[:, 0], area, CK.DEST_HYD_U0 + HK.U_VALVE_AREA))
        for k in ANTI_STALL_KEYS:
            if getattr(sc, k) is not None:
                pa = sc.profile(k)
                prof.append(Profile(pa[:, 0], pa[:, 1], CK.DEST_HYD_U0 + HYD_INPUTS[k]))
        q0 = float(vo[0, 1]) if sc.valve_opening_1 is None else None
        return prof, float(ts[0, 1]), float(pl[0, 1]), (q0 if q0 is not None else float(area[0]))

    def simulate(
        self,
        sc: Scenario,
        progress=None,
        external: Sequence[ExternalBlock] = (),
        open_external: Callable[[Scenario], list[ExternalBlock]] | None = None,
    ) -> xr.Dataset:
        """Run a scenario from a steady start at its initial conditions; returns named signals with units.

        The start: the circuit at its algebraic steady state for the initial valve and load, the engine at the
        cyclic-converged point that carries the initial pump (+ external) torque, the governor integrator preset
        to that fuel (bumpless), the shaft at the initial speed.

        A stall or over-speed is a result: the Dataset then holds the record up to the event, ``completed`` = 0
        and ``event_kind`` ('stall' | 'over_speed'), ``event_time_s``, ``event_message`` in its attributes (the
        energy balance covers the recorded part).

        ``external``: blocks driven at their own period (:mod:`mobilecosim.cosim.external`), in addition to the
        FMUs the scenario declares (``sc.external``), which ``open_external`` opens (the FMI layer's
        :func:`mobilecosim.fmi.importer.blocks_from_scenario`; the core does not import it) before the run and
        which are closed after it. Blocks that write the load (circuit inputs, external torque) or the pump torque
        are started first and their start outputs define the steady start; a block writing ``pump_torque_Nm``
        replaces the native circuit.
        """
        own = self._scenario_blocks(sc, open_external)
        try:
            return self._simulate(sc, progress, [*external, *own])
        finally:
            for b in own:
                b.close()

    @staticmethod
    def _scenario_blocks(sc: Scenario, open_external) -> list[ExternalBlock]:
        if not sc.external:
            return []
        if open_external is None:
            names = ", ".join(e.name or e.fmu for e in sc.external)
            raise InputError(
                f"scenario '{sc.name}' declares FMUs (external: {names}) but no opener was given: pass "
                f"open_external=mobilecosim.fmi.importer.blocks_from_scenario (as `mobilecosim "
                f"simulate` does)"
            )
        return open_external(sc)

    def _simulate(self, sc: Scenario, progress, blocks: list[ExternalBlock]) -> xr.Dataset:
        st = self.scenario_start(sc, blocks)
        m = self.master(st.e0, st.x0, st.u0, pump=st.pump, external_circuit=st.external_circuit)
        res = m.run(
            sc.duration_s,
            st.omega_start,
            st.profiles,
            rack0=st.rack0,
            progress=progress,
            omega_history_rad_s=st.omega0,
            external=blocks,
            external_started=True,
        )
        ds = self._derive(res.data)
        ds.attrs.update(self.set_names())
        ds.attrs["scenario"] = sc.model_dump_json()
        ds.attrs["completed"] = int(res.completed)
        ds.attrs.update({k: v for k, v in self.delivery_pressure_figures(ds).items() if v is not None})
        if blocks:
            ds.attrs["external_blocks"] = ", ".join(f"{b.name} (every {b.period_s:g} s)" for b in blocks)
        ds.attrs.update(
            self.energy_balance(
                ds,
                st.e0,
                res.final_state["engine"],
                st.x0,
                res.final_state["circuit"],
                st.omega_start,
                res.final_state["shaft"][0],
                pump=st.pump,
            )
        )
        return ds

    def scenario_start(self, sc: Scenario, blocks: Sequence[ExternalBlock] = ()) -> "ScenarioStart":
        """The steady start of a scenario (see :meth:`simulate`); starts the external blocks."""
        sc.check_limits(scenario_limits(self))  # in the scenario's keys and units, before any SI conversion
        us_on = (
            sc.underspeed_cut_on_1 is not None
            and float(np.max(sc.profile("underspeed_cut_on_1")[:, 1])) > 0.5
            or any("underspeed_cut_on_1" in b.outputs for b in blocks)
        )
        # a block that sets the target with the under-speed function on is started with the load writers: its start
        # target is the circuit's at the steady start (the threshold follows it)
        early = [b for b in blocks if _writes_load(b) or (us_on and "target_speed_rad_s" in b.outputs)]
        prof, n0, pl0_bar, v0 = self._profiles(sc)
        n_init = sc.initial_speed_rpm or n0
        lo, hi = self.engine_speed_range_rpm
        if not (lo <= n_init <= hi):
            raise InputError(f"initial speed {n_init:g} r/min outside the engine's range [{lo:g}, {hi:g}] r/min")
        for t, v in sc.profile("target_speed_rpm"):
            if not (lo <= v <= hi):
                raise InputError(
                    f"scenario {sc.name}: target_speed_rpm={v:g} r/min at t={t:g} s is outside the "
                    f"engine's range [{lo:g}, {hi:g}] r/min (machine '{self.machine.name}')"
                )
        omega0 = n_init * RPM_RAD_S
        anti = {k: float(sc.profile(k)[0, 1]) for k in ANTI_STALL_KEYS if getattr(sc, k) is not None}
        anti[GOVERNOR_TARGET_INPUT] = float(sc.profile("target_speed_rpm")[0, 1]) * RPM_RAD_S
        if sc.valve_opening_1 is None:
            u0 = self.circuit.inputs(p_load_Pa=pl0_bar * BAR_PA, flow_demand_m3_s=v0 * L_MIN_M3_S, **anti)
        else:
            u0 = self.circuit.inputs(p_load_Pa=pl0_bar * BAR_PA, valve_area_m2=v0, **anti)
        ratio = self.pump_drive_ratio
        x0 = self.circuit.solve_steady(u0, ratio * omega0)
        pump = sc.pump and not any("pump_torque_Nm" in b.outputs for b in blocks)
        t_ext0 = float(sc.profile("external_torque_Nm")[0, 1])
        held: dict[str, float] = {}
        if blocks:
            x0, u0, t_ext0, held = self._start_blocks(early, sc, x0, u0, omega0, t_ext0)
        # pump torque on the engine shaft (ratio * the torque at the pump shaft)
        t_pump0 = ratio * (
            self.circuit.outputs(x0, ratio * omega0, u0)[HK.AUX_TORQUE] if pump else held.get("pump_torque_Nm", 0.0)
        )
        e0, fuel0 = self.engine_state_at(n_init, t_pump0 + t_ext0)
        rack0 = fuel0 / self.engine.full_load_fuel_mg(n_init)
        late = {k: v for k, v in held.items() if k not in ("rack_1", "target_speed_rad_s", "soi_rad_btdc")}
        omega_start = self.phase_corrected_speed(
            e0, x0, u0, omega0, rack0, prof, pump=pump, held=late, external_circuit=sc.pump and not pump
        )
        if blocks:
            sig = {
                "time_s": 0.0,
                "speed_rad_s": omega0,
                "rack_1": rack0,
                "fuel_kg_per_cyl_cycle": fuel0 * MG_KG,
                "engine_torque_Nm": t_pump0 + t_ext0,
                "pump_torque_Nm": t_pump0,
                **self._start_signals(sc, x0, u0, omega0, t_ext0),
            }
            for b in blocks:
                if b not in early:
                    b.start(0.0, {n: sig[n] for n in b.inputs if n in sig})
        return ScenarioStart(prof, e0, x0, u0, rack0, omega0, omega_start, pump, sc.pump and not pump)

    def _start_signals(self, sc: Scenario, x0, u0, omega0: float, t_ext0: float) -> dict[str, float]:
        """Signals at the start that do not depend on the engine (for external blocks' ``start``)."""
        sig = {
            "target_speed_rad_s": float(sc.profile("target_speed_rpm")[0, 1]) * RPM_RAD_S,
            "external_torque_Nm": t_ext0,
            **{n: float(u0[j]) for n, j in HYD_INPUTS.items()},
        }
        sig.update({f"circuit.{n}": float(x0[i]) for i, n in enumerate(self.circuit.state_names)})
        for alias, (target, factor) in self._circuit_block(x0, u0).input_alias.items():
            sig[alias] = sig[target] / factor
        return sig

    def _start_blocks(self, blocks, sc, x0, u0, omega0, t_ext0):
        """Start ``blocks`` (those that write the load or the pump torque, and a target writer when the under-speed
        function is on); the circuit's steady start follows their start outputs (a start target reaches the
        circuit's target input, as the master passes it on). Returns (x0, u0, external torque at the start, start
        outputs by destination)."""
        sig = {"time_s": 0.0, "speed_rad_s": omega0, **self._start_signals(sc, x0, u0, omega0, t_ext0)}
        held: dict[str, float] = {}
        for b in blocks:
            out = b.start(0.0, {n: sig[n] for n in b.inputs if n in sig})
            held.update({k: float(v) for k, v in out.items() if k in b.outputs})
        alias = self._circuit_block(x0, u0).input_alias
        u = np.array(u0, dtype=float)
        for name, v in held.items():
            if name == "target_speed_rad_s":
                u[HYD_INPUTS[GOVERNOR_TARGET_INPUT]] = v
            elif name in HYD_INPUTS:
                u[HYD_INPUTS[name]] = v
            elif name in alias:
                u[HK.U_VALVE_AREA] = v * alias[name][1]
        if not np.array_equal(u, u0):
            x0 = self.circuit.solve_steady(u, self.pump_drive_ratio * omega0)
        return x0, u, held.get("external_torque_Nm", t_ext0), held

    def _derive(self, ds: xr.Dataset) -> xr.Dataset:
        """Rates and derived signals from the cumulative accumulators."""
        h = self.h

        def rate(name):
            v = ds[name].values
            return np.diff(np.concatenate([[0.0], v])) / h

        new = {
            "fuel_rate_g_s": (
                "time_s",
                rate("engine_acc_fuel_injected_kg") * 1e3,
                {"units": "g/s", "long_name": "fuel mass flow injected"},
            )
        }
        if "hyd_acc_valve_volume_m3" in ds:
            new["flow_l_min"] = (
                "time_s",
                rate("hyd_acc_valve_volume_m3") / L_MIN_M3_S,
                {"units": "l/min", "long_name": "flow through the control valve to the load"},
            )
            new["pump_flow_l_min"] = (
                "time_s",
                rate("hyd_acc_pump_volume_m3") / L_MIN_M3_S,
                {"units": "l/min", "long_name": "pump outlet flow"},
            )
            new["swash_fraction_1"] = (
                "time_s",
                ds.swash_angle_rad.values / self.circuit.pump.alpha_max_rad,
                {"units": "1", "long_name": "swash angle / maximum"},
            )
            new["margin_bar"] = (
                "time_s",
                ds.p_delivery_bar.values - ds.p_load_bar.values,
                {"units": "bar", "long_name": "delivery minus load pressure"},
            )
        new["shaft_power_kW"] = (
            "time_s",
            ds.pump_torque_Nm.values * ds.speed_rpm.values * RPM_RAD_S / KW_W,
            {"units": "kW", "long_name": "pump shaft power"},
        )
        ds.update(new)  # in place, one merge (an assignment per variable merged the Dataset each time)
        return ds

    def delivery_pressure_figures(self, ds: xr.Dataset) -> dict:
        """Peak delivery pressure [bar] of a run's record (p_delivery_bar, sampled at the master ticks) and the time
        [s] it spent above the pressure compensator's setting (pc_setting_Pa of the circuit set); None without a
        native circuit in the record."""
        pc_bar = self.circuit.circuit.pc_setting_Pa / BAR_PA
        if "p_delivery_bar" not in ds or ds.sizes["time_s"] == 0:
            return {"p_delivery_peak_bar": None, "p_delivery_above_pc_time_s": None, "pc_setting_bar": pc_bar}
        p = ds["p_delivery_bar"].values
        return {
            "p_delivery_peak_bar": float(np.max(p)),
            "p_delivery_above_pc_time_s": float(np.count_nonzero(p > pc_bar) * self.h),
            "pc_setting_bar": pc_bar,
        }

    # ---- energy bookkeeping -------------------------------------------------------------------------------------
    def _engine_content_J(self, st: np.ndarray) -> float:
        n = self.engine.n_cylinders
        return float(sum(st[EK.vol_base(v) + EK.V_E] for v in range(2 + n)))

    def _oil_energy_J(self, p_Pa: float) -> float:
        """Elastic energy in the delivery volume at gauge pressure p: V_D * integral_0^p p'/beta(p') dp' [J]."""
        from mobilecosim.hydraulics.fluid import Fluid

        grid = np.linspace(0.0, max(p_Pa, 0.0), 2001)
        beta = Fluid(self.circuit.fluid).bulk_modulus_Pa(grid)
        return float(self.circuit.circuit.delivery_volume_m3 * np.trapezoid(grid / beta, grid))

    def energy_balance(self, ds: xr.Dataset, e0, e1, x0, x1, omega0, omega1, pump=True) -> dict:
        """Energy bookkeeping over a run [J] and its closure error (percent of the fuel energy).

        fuel energy released = wall heat + exhaust enthalpy + manifold heat + change of gas internal energy
                               + indicated work;
        indicated work = friction + brake;  brake = pump shaft + external + change of shaft kinetic energy;
        pump shaft = load + valve loss + pilot + pump losses + change of energy stored in the oil volumes.
        Each link is checked, and the chain from fuel to the sinks is closed in one figure.
        """
        last = {k: float(ds[k].values[-1]) for k in ds.data_vars if k.startswith(("engine_acc_", "hyd_acc_"))}
        q_fuel = last["engine_acc_fuel_energy_J"]
        w_ind = last["engine_acc_indicated_work_J"]
        w_fric = last["engine_acc_friction_work_J"]
        q_wall = last["engine_acc_wall_heat_J"]
        h_exh = last["engine_acc_exhaust_enthalpy_J"]
        q_man = last["engine_acc_manifold_heat_J"]
        w_brake = last["engine_acc_brake_work_J"]
        du_gas = self._engine_content_J(e1) - self._engine_content_J(e0)
        J = self.shaft.inertia_kg_m2
        dke = 0.5 * J * (omega1**2 - omega0**2)
        w_shaft_eng = ds.attrs["shaft_work_engine_J"]
        w_shaft_pump = ds.attrs["shaft_work_pump_J"]
        w_ext = ds.attrs["shaft_work_external_J"]
        out = {
            "energy_fuel_J": q_fuel,
            "energy_indicated_J": w_ind,
            "energy_friction_J": w_fric,
            "energy_wall_heat_J": q_wall,
            "energy_exhaust_J": h_exh,
            "energy_manifold_heat_J": q_man,
            "energy_gas_content_change_J": du_gas,
            "energy_brake_J": w_brake,
            "energy_pump_shaft_J": w_shaft_pump,
            "energy_external_J": w_ext,
            "energy_kinetic_change_J": dke,
        }
        sinks = q_wall + h_exh + q_man + du_gas + w_fric + w_ext + dke
        if not pump:
            sinks += w_shaft_pump  # the shaft work taken by an external (whole-circuit) block, zero without one
        if pump:
            w_load = last["hyd_acc_load_work_J"]
            w_valve = last["hyd_acc_valve_loss_J"]
            w_pilot = last["hyd_acc_pilot_work_J"]
            w_ploss = last["hyd_acc_pump_loss_J"]
            w_hyd = last["hyd_acc_hydraulic_work_J"]
            # energy stored by compressing the oil of the delivery volume, from its pressures at start and end
            de_oil = self._oil_energy_J(x1[HK.X_PD]) - self._oil_energy_J(x0[HK.X_PD])
            out.update(
                {
                    "energy_load_J": w_load,
                    "energy_valve_loss_J": w_valve,
                    "energy_pilot_J": w_pilot,
                    "energy_pump_loss_J": w_ploss,
                    "energy_hydraulic_J": w_hyd,
                    "energy_oil_storage_J": de_oil,
                }
            )
            # the netlist's own sinks (the relief valve's loss, ...): each accumulator an energy [J]; added last,
            # so that a run in which they stay 0 keeps the bits of the sums without them
            w_net = 0.0
            for name in HK.ACC_NET_NAMES:
                out[f"energy_{name}"] = last[f"hyd_acc_{name}"]
                w_net += last[f"hyd_acc_{name}"]
            sinks += w_load + w_valve + w_pilot + w_ploss + de_oil + w_net
            out["hydraulic_link_error_pct"] = (
                100.0 * abs(w_hyd - (w_load + w_valve + w_pilot + de_oil + w_net)) / max(abs(w_hyd), 1.0)
            )
            out["pump_shaft_link_error_pct"] = (
                100.0 * abs(w_shaft_pump - last["hyd_acc_shaft_work_J"]) / max(abs(w_shaft_pump), 1.0)
            )
        # links
        out["engine_link_error_pct"] = (
            100.0 * abs(q_fuel - (q_wall + h_exh + q_man + du_gas + w_ind)) / max(q_fuel, 1.0)
        )
        out["brake_link_error_pct"] = 100.0 * abs(w_brake - w_shaft_eng) / max(abs(w_brake), 1.0)
        out["shaft_link_error_pct"] = 100.0 * abs(w_brake - (w_shaft_pump + w_ext + dke)) / max(abs(w_brake), 1.0)
        out["energy_balance_error_pct"] = 100.0 * abs(q_fuel - sinks) / max(q_fuel, 1.0)
        return out
