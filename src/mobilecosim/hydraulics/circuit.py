"""The load-sensing circuit component: validated parameters -> kernel arrays, initial and steady states,
inputs, fixed-step runs with error reporting. Physics lives in :mod:`mobilecosim.hydraulics.kernel`."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from mobilecosim.errors import InputError, SimulationError, check_range
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.barrel import pack_table, pact_eval
from mobilecosim.hydraulics.fluid import orifice
from mobilecosim.hydraulics.limits import P_LS_MAX_BAR, PUMP_TORQUE_LIMIT_MAX_NM
from mobilecosim.hydraulics.netlist import load_netlist, pack_netlist_params
from mobilecosim.hydraulics.params import CircuitParams, FluidParams, PumpParams
from mobilecosim.hydraulics.pump import pack_loss, pump_flow, pump_torque
from mobilecosim.hydraulics.solver import (  # noqa: F401  (EULER_PAPER_DT_S: importable from here too)
    DEFAULT_METHOD,
    DEFAULT_SOLVER,
    EULER_PAPER_DT_S,
    STEADY_RUN_CHUNK_S,
    STEADY_RUN_MAX_S,
    STEADY_RUN_TOL_ALPHA,
    STEADY_RUN_TOL_PA,
    SolverSettings,
    load_solver,
)
from mobilecosim.hydraulics.spool import N_SPOOL, SpoolParams
from mobilecosim.params.schema import load_set
from mobilecosim.units import BAR_PA, KW_W, L_MIN_M3_S, RPM_RAD_S

METHODS = {
    "rosenbrock_euler": K.METHOD_ROSENBROCK_EULER,
    "ros2": K.METHOD_ROS2,
    "euler": K.METHOD_EULER,
    "extrapolated": K.METHOD_EXTRAPOLATED,
}


@dataclass(frozen=True)
class SteadyPoint:
    """A steady operating point of the pump and circuit (engineering units in the names)."""

    p_ls_bar: float
    demand_l_min: float
    speed_rpm: float
    p_delivery_bar: float
    margin_bar: float
    swash_fraction: float
    flow_l_min: float
    pump_flow_l_min: float
    pilot_flow_l_min: float
    torque_Nm: float
    eta_v: float
    eta_hm: float
    shaft_power_kW: float
    hydraulic_power_load_kW: float
    valve_loss_kW: float
    max_flow_l_min: float
    saturated: bool
    method: str

    def __post_init__(self):
        for k, v in asdict(self).items():
            if isinstance(v, (float, np.floating)) and not isinstance(v, bool):
                object.__setattr__(self, k, float(v))

    def to_dict(self) -> dict:
        """Plain dict (for JSON)."""
        return asdict(self)


class Circuit:
    """Load-sensing pump + circuit of paper Fig. 13 with a fixed-step compiled solver.

    Construct with :meth:`from_sets`; :meth:`kernel_args` gives ``(p, tables)`` for
    :func:`mobilecosim.hydraulics.kernel.circuit_advance`. The physics comes from the pump, circuit and fluid sets,
    the numerical settings (step, re-steps, divergence guard) from the solver set ``solver``
    (:class:`~mobilecosim.hydraulics.solver.SolverSettings`; default the shipped ``default``)."""

    state_names = K.STATE_NAMES

    def __init__(
        self,
        pump: PumpParams,
        circuit: CircuitParams,
        fluid: FluidParams,
        method: str = DEFAULT_METHOD,
        solver: SolverSettings | None = None,
    ):
        if method not in METHODS:
            raise InputError(f"solver method '{method}' unknown; allowed: {', '.join(METHODS)}")
        if not (pump.speed_min_rpm < pump.speed_max_rpm):
            raise InputError(
                f"pump speed_min_rpm={pump.speed_min_rpm} must be below speed_max_rpm={pump.speed_max_rpm}"
            )
        d = pump.pact_fit_degrees_1
        ncoef = (d[0] + 1) * (d[1] + 1) * (d[2] + 1) if len(d) == 3 else -1
        if ncoef != len(pump.pact_fit_coeffs_Pa):
            raise InputError(
                f"pump set '{pump.name}': pact_fit_coeffs_Pa has {len(pump.pact_fit_coeffs_Pa)} "
                f"entries, degrees {list(d)} need {ncoef}"
            )
        self.pump, self.circuit, self.fluid, self.method = pump, circuit, fluid, method
        self.solver = load_solver(DEFAULT_SOLVER) if solver is None else solver
        self._p = self._pack(METHODS[method])
        self._tab = pack_table(
            tuple(d), pump.pact_fit_p_ref_Pa, pump.pact_fit_n_ref_rpm, pump.alpha_max_rad, pump.pact_fit_coeffs_Pa
        )

    @classmethod
    def from_sets(
        cls,
        pump: str = "casappa_lvp84",
        circuit: str = "ls_default",
        fluid: str = "iso_vg46_50C",
        method: str = DEFAULT_METHOD,
        solver: str = DEFAULT_SOLVER,
    ) -> "Circuit":
        """Build from shipped parameter-set names (or YAML paths)."""
        return cls(
            load_set(PumpParams, pump),
            load_set(CircuitParams, circuit),
            load_set(FluidParams, fluid),
            method=method,
            solver=load_solver(solver),
        )

    def with_method(self, method: str) -> "Circuit":
        """The same circuit with another fixed-step method ('extrapolated', 'rosenbrock_euler', 'ros2', 'euler')."""
        return Circuit(self.pump, self.circuit, self.fluid, method=method, solver=self.solver)

    def with_solver(self, solver: SolverSettings) -> "Circuit":
        """The same circuit with other solver settings (same method)."""
        return Circuit(self.pump, self.circuit, self.fluid, method=self.method, solver=solver)

    # ---- packing ------------------------------------------------------------------------------------------
    def _pack(self, method_code: float) -> np.ndarray:
        pu, c, fl, sv = self.pump, self.circuit, self.fluid, self.solver
        p = np.zeros(K.N_P)
        p[: len(pack_loss(pu, fl))] = pack_loss(pu, fl)
        p[K.P_ALPHA_MAX] = pu.alpha_max_rad
        p[K.P_TAN_AMAX] = math.tan(pu.alpha_max_rad)
        p[K.P_J_SW] = pu.swash_inertia_kg_m2
        p[K.P_C_SW] = pu.swash_damping_Nms_rad
        p[K.P_K_STOP_SW] = pu.swash_stop_stiffness_Nm_rad
        p[K.P_C_STOP_SW] = pu.swash_stop_damping_Nms_rad
        p[K.P_AD_ACT] = pu.actuator_area_m2 * pu.actuator_arm_m
        p[K.P_V_ACT0] = pu.actuator_dead_volume_m3
        p[K.P_K_OR] = c.discharge_coefficient_1 * math.sqrt(2.0 / fl.density_kg_m3)
        p[K.P_DP_TR] = c.dp_laminar_Pa
        p[K.P_FC0 : K.P_FC0 + N_SPOOL] = self.spool_params("fc").pack()
        p[K.P_PC0 : K.P_PC0 + N_SPOOL] = self.spool_params("pc").pack()
        p[K.P_V_D] = c.delivery_volume_m3
        p[K.P_V_L] = c.load_volume_m3
        p[K.P_V_LS] = c.ls_volume_m3
        p[K.P_V_M] = c.fc_pc_passage_volume_m3
        p[K.P_A_LS] = c.ls_orifice_area_m2
        p[K.P_DP_CHK] = c.check_crack_dp_Pa
        p[K.P_P_TANK] = c.p_tank_Pa
        p[K.P_P_GUARD] = sv.p_guard_max_Pa
        p[K.P_METHOD] = method_code
        p[K.P_US_OMEGA] = c.underspeed_threshold_rpm * RPM_RAD_S
        p[K.P_US_GAIN] = c.underspeed_gain_1
        p[K.P_US_RATE] = c.underspeed_rate_1_s
        p[K.P_US_CUT_MAX] = c.underspeed_cut_max_1
        p[K.P_SWITCH_SUBSTEPS] = round(sv.switch_substeps_1)
        p[K.P_RESTEP_TOL] = sv.restep_tolerance_Pa
        p[K.P_US_MARGIN] = c.underspeed_margin_rpm * RPM_RAD_S
        p[K.P_US_TAU] = c.underspeed_filter_s
        # the netlist's own components (relief valve, ...): their parameters from the netlist, range-checked
        p[K.P_NET0 : K.N_P] = pack_netlist_params(load_netlist(K.NETLIST), p[K.P_K_OR], p[K.P_DP_TR])
        return p

    def spool_params(self, which: str) -> SpoolParams:
        """Parameters of a compensator spool block from the circuit set: 'fc' (flow compensator: spring-centred,
        symmetric stops, set to the LS margin) or 'pc' (pressure compensator: rest on its lower stop, meters at
        pc_centre_m when the delivery pressure reaches pc_setting_Pa; its return edge connects the actuator to
        the FC output while it is at rest)."""
        c = self.circuit
        common = {"stop_stiffness_N_m": c.spool_stop_stiffness_N_m, "stop_damping_Ns_m": c.spool_stop_damping_Ns_m}
        if which == "fc":
            v = {
                "area_m2": c.fc_area_m2,
                "mass_kg": c.fc_mass_kg,
                "spring_N_m": c.fc_spring_N_m,
                "damping_Ns_m": c.fc_damping_Ns_m,
                "setting_Pa": c.margin_setting_Pa,
                "centre_m": 0.0,
                "underlap_m": c.fc_underlap_m,
                "width_PA_m": c.fc_width_m,
                "width_AT_m": c.fc_width_m,
                "stop_low_m": -c.fc_stroke_m,
                "stop_high_m": c.fc_stroke_m,
            }
        elif which == "pc":
            v = {
                "area_m2": c.pc_area_m2,
                "mass_kg": c.pc_mass_kg,
                "spring_N_m": c.pc_spring_N_m,
                "damping_Ns_m": c.pc_damping_Ns_m,
                "setting_Pa": c.pc_setting_Pa,
                "centre_m": c.pc_centre_m,
                "underlap_m": c.pc_underlap_m,
                "width_PA_m": c.pc_width_m,
                "width_AT_m": c.pc_return_width_m,
                "stop_low_m": 0.0,
                "stop_high_m": c.pc_stroke_m,
            }
        else:
            raise InputError(f"spool '{which}' unknown; allowed: fc, pc")
        return SpoolParams.from_values({**v, **common}, name=f"{c.name}.{which}", origin=c.origin)

    def kernel_args(self) -> tuple[np.ndarray, np.ndarray]:
        """(p, tables) float64 arrays for ``circuit_advance`` (copies; the caller may keep them)."""
        return self._p.copy(), self._tab.copy()

    @property
    def dt_default_s(self) -> float:
        """Default fixed step [s] of the circuit (its solver set)."""
        return self.solver.dt_default_s

    # ---- inputs -------------------------------------------------------------------------------------------
    def _orifice_qa(self, dp_Pa: float) -> float:
        return orifice(self._p[K.P_K_OR], 1.0, dp_Pa, self._p[K.P_DP_TR])[0]

    def valve_area_for_flow(self, flow_m3_s: float) -> float:
        """Valve area [m^2] passing ``flow_m3_s`` [m^3/s] at the nominal margin (FC setting)."""
        A = flow_m3_s / self._orifice_qa(self.circuit.margin_setting_Pa)
        if A > self.circuit.valve_area_max_m2:
            raise InputError(
                f"flow demand {flow_m3_s / L_MIN_M3_S:g} l/min needs a valve area "
                f"{A:.4g} m2 above valve_area_max_m2={self.circuit.valve_area_max_m2:g} m2"
            )
        return A

    def load_dp_Pa(self, flow_m3_s: float, area_m2: float | None = None) -> float:
        """Pressure drop [Pa] across the load restriction at flow [m^3/s] (volume mode, steady)."""
        A = self.circuit.load_restriction_area_m2 if area_m2 is None else area_m2
        if flow_m3_s <= 0:
            return 0.0
        # invert Q = K A dp / (dp^2 + tr^2)^(1/4) by Newton (monotone, starts from the turbulent law)
        Kor, tr = self._p[K.P_K_OR], self._p[K.P_DP_TR]
        dp = (flow_m3_s / (Kor * A)) ** 2
        for _ in range(50):
            q, dq, _ = orifice(Kor, A, dp, tr)
            step = (q - flow_m3_s) / dq
            dp -= step
            if abs(step) < 1e-9 * max(dp, 1.0):
                break
        return dp

    def inputs(
        self,
        *,
        p_load_Pa: float,
        valve_area_m2: float | None = None,
        flow_demand_m3_s: float | None = None,
        load_mode: str = "boundary",
        load_area_m2: float | None = None,
        pump_torque_limit_Nm: float = 0.0,
        underspeed_cut_on_1: float = 0.0,
        governor_target_rad_s: float = 0.0,
    ) -> np.ndarray:
        """Input vector u for the kernel.

        p_load_Pa: the LS boundary pressure (load_mode='boundary') or the back pressure behind the load
        restriction (load_mode='volume'); give either the valve area [m^2] or the flow demand [m^3/s] at the
        nominal margin; load_area_m2: load restriction area (default from the circuit set).
        Anti-stall (docs/theory/pump.md): pump_torque_limit_Nm, the torque (power) limiter setting [N m] (<= 0:
        off; a power limit P [W] is P/omega); underspeed_cut_on_1: 1 = the under-speed function on, 0 = off;
        governor_target_rad_s: the governor's target speed [rad/s] the under-speed threshold follows (target minus
        underspeed_margin_rpm; 0, the default: no target, the absolute underspeed_threshold_rpm applies)."""
        check_range("p_load_Pa", p_load_Pa, 0.0, P_LS_MAX_BAR * BAR_PA, unit="Pa")
        if (valve_area_m2 is None) == (flow_demand_m3_s is None):
            raise InputError("give exactly one of valve_area_m2 or flow_demand_m3_s")
        if valve_area_m2 is None:
            check_range("flow_demand_m3_s", flow_demand_m3_s, 0.0, None, unit="m3/s")
            valve_area_m2 = self.valve_area_for_flow(flow_demand_m3_s)
        check_range("valve_area_m2", valve_area_m2, 0.0, self.circuit.valve_area_max_m2, unit="m2")
        if load_mode not in ("boundary", "volume"):
            raise InputError(f"load_mode='{load_mode}' unknown; allowed: boundary, volume")
        u = np.zeros(K.N_U)
        u[K.U_VALVE_AREA] = valve_area_m2
        u[K.U_P_LOAD] = p_load_Pa
        u[K.U_LOAD_MODE] = K.LOAD_VOLUME if load_mode == "volume" else K.LOAD_BOUNDARY
        u[K.U_A_LOAD] = self.circuit.load_restriction_area_m2 if load_area_m2 is None else load_area_m2
        if u[K.U_A_LOAD] <= 0:
            raise InputError(f"load_area_m2={u[K.U_A_LOAD]:g} must be > 0")
        check_range("pump_torque_limit_Nm", pump_torque_limit_Nm, None, PUMP_TORQUE_LIMIT_MAX_NM, unit="N m")
        check_range("underspeed_cut_on_1", underspeed_cut_on_1, 0.0, 1.0)
        u[K.U_TORQUE_LIMIT] = pump_torque_limit_Nm
        u[K.U_UNDERSPEED_ON] = underspeed_cut_on_1
        check_range("governor_target_rad_s", governor_target_rad_s, 0.0, None, unit="rad/s")
        u[K.U_TARGET_SPEED] = governor_target_rad_s
        return u

    # ---- pump limits and validation ----------------------------------------------------------------------
    def max_flow_m3_s(self, speed_rpm: float, p_ls_Pa: float) -> float:
        """Pump outlet flow [m^3/s] at full stroke and delivery pressure p_LS + margin, at ``speed_rpm``."""
        return pump_flow(self._p, 1.0, p_ls_Pa + self.circuit.margin_setting_Pa, speed_rpm * RPM_RAD_S)[0]

    def max_flow_l_min(self, speed_rpm: float, p_ls_bar: float = 5.0) -> float:
        """Maximum pump flow [l/min] at ``speed_rpm`` and load pressure ``p_ls_bar`` (full displacement)."""
        return self.max_flow_m3_s(speed_rpm, p_ls_bar * BAR_PA) / L_MIN_M3_S

    def validate_point(self, p_ls_bar: float, flow_l_min: float, speed_rpm: float) -> None:
        """Check a steady operating point: 0 <= p_LS <= 350 bar, speed within the barrel-map range of the pump
        set, 0 < flow <= the pump's maximum at its highest speed (else no speed could deliver it)."""
        check_range("p_ls_bar", p_ls_bar, 0.0, P_LS_MAX_BAR, unit="bar")
        check_range("speed_rpm", speed_rpm, self.pump.speed_min_rpm, self.pump.speed_max_rpm, unit="r/min")
        q_any = self.max_flow_l_min(self.pump.speed_max_rpm, p_ls_bar)
        check_range("flow_l_min", flow_l_min, 0.0, q_any, lo_open=True, unit="l/min")

    def study_point_limits(self) -> dict[str, tuple[float, float]]:
        """Ranges of a steady-study point on this circuit, from its own parameters (engineering units): p_LS from
        0 to the highest load pressure at which the pump still holds its margin (pressure compensator setting
        minus the LS margin setting), flow up to the pump's full-displacement flow at its highest speed (at that
        p_LS bound's low end, 0 bar), speed over the pump set's barrel-map range."""
        c, pu = self.circuit, self.pump
        return {
            "p_ls_bar": (0.0, (c.pc_setting_Pa - c.margin_setting_Pa) / BAR_PA),
            "flow_l_min": (0.0, self.max_flow_l_min(pu.speed_max_rpm, 0.0)),
            "speed_rpm": (pu.speed_min_rpm, pu.speed_max_rpm),
        }

    def validate_study_point(self, p_ls_bar: float, flow_l_min: float, speed_rpm: float) -> None:
        """Check a steady-study point against this circuit's own limits (:meth:`study_point_limits`): one line
        naming the value and the allowed range (the paper's grid, 5-250 bar, 15-180 l/min, 1200-2200 r/min, lies
        inside the default machine's limits)."""
        lim = self.study_point_limits()
        check_range("p_ls_bar", p_ls_bar, *lim["p_ls_bar"], unit="bar")
        check_range("flow_l_min", flow_l_min, *lim["flow_l_min"], lo_open=True, unit="l/min")
        check_range("speed_rpm", speed_rpm, *lim["speed_rpm"], unit="r/min")

    # ---- states --------------------------------------------------------------------------------------------
    def guess_state(self, p_L_Pa: float, flow_m3_s: float, omega_rad_s: float) -> np.ndarray:
        """Idealised steady state: p_D = p_L + margin, displacement from the flow, p_act from the fitted
        surface, spools centred / at rest, velocities zero (a start for Newton or a run)."""
        pu, c = self.pump, self.circuit
        x = np.zeros(K.N_X)
        p_D = min(p_L_Pa + c.margin_setting_Pa, c.pc_setting_Pa)
        q, dq_dp, dq_dx, _ = pump_flow(self._p, 0.0, p_D, omega_rad_s)
        xd = (flow_m3_s - q) / dq_dx if dq_dx > 0 else 1.0
        x[K.X_PL] = p_L_Pa
        x[K.X_PLS] = p_L_Pa
        if xd >= 1.0:
            # saturated: swash on its max stop, FC draining the actuator, margin set by the full-stroke flow
            q_full = pump_flow(self._p, 1.0, p_D, omega_rad_s)[0]
            p_D = min(p_L_Pa + c.margin_setting_Pa * (q_full / flow_m3_s) ** 2, c.pc_setting_Pa)
            T_b = pact_eval(self._tab, p_D, pu.alpha_max_rad, omega_rad_s)[0] * pu.actuator_area_m2 * pu.actuator_arm_m
            x[K.X_ALPHA] = pu.alpha_max_rad + max(T_b, 0.0) / pu.swash_stop_stiffness_Nm_rad
            x[K.X_PD] = p_D
            x[K.X_PACT] = 0.0
            # FC: net force on its drain stop; pressed into it (penetration) or, when the margin is only just short
            # of the setting, off it where its spring balances the margin
            f_fc = (p_D - p_L_Pa) * c.fc_area_m2 - c.margin_setting_Pa * c.fc_area_m2 + c.fc_spring_N_m * c.fc_stroke_m
            x[K.X_XFC] = -c.fc_stroke_m + (
                f_fc / c.spool_stop_stiffness_N_m if f_fc < 0 else min(f_fc / c.fc_spring_N_m, 2.0 * c.fc_stroke_m)
            )
        else:
            xd = max(xd, 0.02)
            al = math.atan(xd * math.tan(pu.alpha_max_rad))
            x[K.X_PD] = p_D
            x[K.X_ALPHA] = al
            x[K.X_PACT] = min(max(pact_eval(self._tab, p_D, al, omega_rad_s)[0], 0.0), p_D)
            x[K.X_XFC] = 0.0
        x[K.X_PM] = x[K.X_PACT]  # PC at rest: the FC output is connected to the actuator
        # PC: net force on its rest stop; on the stop (penetration) or off it (spring), Newton refines
        f_pc = (p_D - c.pc_setting_Pa) * c.pc_area_m2 + c.pc_spring_N_m * c.pc_centre_m
        x[K.X_XPC] = f_pc / c.spool_stop_stiffness_N_m if f_pc < 0 else min(f_pc / c.pc_spring_N_m, c.pc_stroke_m)
        return x

    def initial_state(
        self,
        p_ls_Pa: float,
        flow_m3_s: float,
        omega_rad_s: float,
        *,
        load_mode: str = "boundary",
        load_area_m2: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Steady state (algebraic solve) and inputs for load pressure ``p_ls_Pa`` [Pa] (boundary p_LS, or in
        volume mode the back pressure behind the load restriction), flow demand [m^3/s] at the nominal margin
        and shaft speed [rad/s]. Returns (x, u); runs started from it stay put."""
        u = self.inputs(p_load_Pa=p_ls_Pa, flow_demand_m3_s=flow_m3_s, load_mode=load_mode, load_area_m2=load_area_m2)
        return self.solve_steady(u, omega_rad_s), u

    def solve_steady(self, u: np.ndarray, omega_rad_s: float, x0: np.ndarray | None = None) -> np.ndarray:
        """Algebraic steady state f(x) = 0 for inputs u at speed omega [rad/s] (Newton, exact Jacobian)."""
        q_guess = self._orifice_qa(self.circuit.margin_setting_Pa) * u[K.U_VALVE_AREA]
        if x0 is None:
            p_L = u[K.U_P_LOAD]
            if u[K.U_LOAD_MODE] > 0.5:
                p_L += self.load_dp_Pa(q_guess, u[K.U_A_LOAD])
            x0 = self.guess_state(p_L, q_guess, omega_rad_s)
        x = np.array(x0, dtype=float)
        it = K.steady_newton(
            x, self._p, self._tab, float(omega_rad_s), u, K.NEWTON_STEP_LIMITS, K.NEWTON_TOLERANCES, K.NEWTON_MAX_ITER
        )
        if it < 0:
            raise SimulationError(
                f"steady-state Newton of the hydraulic circuit failed (code {it}) at "
                f"p_load={u[K.U_P_LOAD] / BAR_PA:g} bar, valve area={u[K.U_VALVE_AREA]:.4g} m2, "
                f"speed={omega_rad_s / RPM_RAD_S:g} r/min; last state: {self.describe(x)}"
            )
        return x

    def describe(self, x: np.ndarray) -> str:
        """Human-readable state (bar for pressures)."""
        parts = []
        for i, n in enumerate(self.state_names):
            v = x[i]
            parts.append(f"{n[:-3]}_bar={v / BAR_PA:.6g}" if n.endswith("_Pa") else f"{n}={v:.6g}")
        return ", ".join(parts)

    # ---- running -----------------------------------------------------------------------------------------
    def new_acc(self) -> np.ndarray:
        """A zeroed accumulator array for the kernel."""
        return np.zeros(K.N_ACC)

    def check_status(self, x: np.ndarray, acc: np.ndarray, t0_s: float, dt_s: float) -> None:
        """Raise SimulationError naming time, component and state if the kernel reported a failure."""
        st = acc[K.ACC_STATUS]
        if st == K.STATUS_OK:
            return
        k = int(acc[K.ACC_FAIL_STEP])
        i = int(acc[K.ACC_FAIL_INDEX])
        what = "non-finite state" if st == K.STATUS_NONFINITE else "state out of its physical range"
        name = self.state_names[i] if 0 <= i < K.N_X else "Jacobian (singular)"
        raise SimulationError(
            f"hydraulic circuit diverged at t={t0_s + (k + 1) * dt_s:.6g} s ({what}: {name} = "
            f"{x[i] if 0 <= i < K.N_X else float('nan'):.6g}); method {self.method}, "
            f"dt={dt_s:g} s; state: {self.describe(x)}"
        )

    def advance(
        self,
        x: np.ndarray,
        omega_rad_s: float,
        u: np.ndarray,
        dt_s: float,
        n_steps: int,
        acc: np.ndarray | None = None,
        t0_s: float = 0.0,
    ) -> float:
        """Advance x in place (n_steps of dt_s at speed omega [rad/s]); mean shaft torque [N m].
        Raises SimulationError on divergence."""
        acc = self.new_acc() if acc is None else acc
        T = K.circuit_advance(x, self._p, self._tab, float(omega_rad_s), u, float(dt_s), int(n_steps), acc)
        self.check_status(x, acc, t0_s, dt_s)
        return T

    def outputs(self, x: np.ndarray, omega_rad_s: float, u: np.ndarray) -> np.ndarray:
        """Auxiliary outputs (kernel.AUX_*) at state x."""
        aux = np.empty(K.N_AUX)
        K.outputs(np.array(x, float), self._p, self._tab, float(omega_rad_s), u, aux)
        return aux

    def run_schedule(
        self,
        x0: np.ndarray,
        omega_rad_s: float,
        u_rows: np.ndarray,
        seg_end_steps: np.ndarray,
        dt_s: float,
        rec_stride: int,
    ):
        """Run input segments (u_rows[i] until step seg_end_steps[i]) in one compiled call, recording the
        state and outputs every rec_stride steps. Returns (t [s], X (states), AUX (kernel.AUX_* outputs), acc);
        raises SimulationError on divergence."""
        n_total = int(seg_end_steps[-1])
        n_rec = n_total // rec_stride + 1
        X = np.empty((n_rec, K.N_X))
        A = np.empty((n_rec, K.N_AUX))
        acc = self.new_acc()
        x = np.array(x0, float)
        K.run_schedule(
            x,
            self._p,
            self._tab,
            float(omega_rad_s),
            np.ascontiguousarray(u_rows, dtype=float),
            np.asarray(seg_end_steps, dtype=np.int64),
            float(dt_s),
            int(rec_stride),
            X,
            A,
            acc,
        )
        if acc[K.ACC_STATUS] != K.STATUS_OK:
            self.check_status(x, acc, float(acc[K.ACC_STEPS]) * dt_s - (acc[K.ACC_FAIL_STEP] + 1) * dt_s, dt_s)
        t = np.arange(n_rec) * rec_stride * dt_s
        return t, X, A, acc

    # ---- steady operating points ----------------------------------------------------------------------------
    def steady_state(
        self,
        p_ls_bar: float,
        flow_l_min: float,
        speed_rpm: float,
        *,
        method: str = "algebraic",
        dt_s: float | None = None,
    ) -> SteadyPoint:
        """Steady point with a pressure-boundary load p_LS [bar], flow demand [l/min] at the nominal margin and
        speed [r/min]; ``method`` 'algebraic' (Newton on f(x) = 0) or 'run' (fixed-step run from the idealised
        state until pressures and swash angle settle)."""
        self.validate_point(p_ls_bar, flow_l_min, speed_rpm)
        omega = speed_rpm * RPM_RAD_S
        u = self.inputs(p_load_Pa=p_ls_bar * BAR_PA, flow_demand_m3_s=flow_l_min * L_MIN_M3_S)
        if method == "algebraic":
            x = self.solve_steady(u, omega)
        elif method == "run":
            dt = self.dt_default_s if dt_s is None else dt_s
            x = self.guess_state(p_ls_bar * BAR_PA, flow_l_min * L_MIN_M3_S, omega)
            n_chunk = max(1, int(round(STEADY_RUN_CHUNK_S / dt)))
            t = 0.0
            while True:
                x_prev = x.copy()
                self.advance(x, omega, u, dt, n_chunk, t0_s=t)
                t += n_chunk * dt
                dp = np.max(np.abs(x[:4] - x_prev[:4]))
                if dp < STEADY_RUN_TOL_PA and abs(x[K.X_ALPHA] - x_prev[K.X_ALPHA]) < STEADY_RUN_TOL_ALPHA:
                    break
                if t > STEADY_RUN_MAX_S:
                    raise SimulationError(
                        f"circuit did not settle within {STEADY_RUN_MAX_S} s at p_LS={p_ls_bar} bar,"
                        f" {flow_l_min} l/min, {speed_rpm} r/min (last change {dp:.3g} Pa)"
                    )
        else:
            raise InputError(f"steady method '{method}' unknown; allowed: algebraic, run")
        return self.point_from_state(x, u, omega, flow_l_min, method, speed_rpm=speed_rpm)

    def point_from_state(self, x, u, omega_rad_s, demand_l_min, method, speed_rpm=None) -> SteadyPoint:
        """SteadyPoint report of a state x (boundary load) at inputs u and speed omega [rad/s]."""
        aux = self.outputs(x, omega_rad_s, u)
        T = aux[K.AUX_TORQUE]
        q_v = aux[K.AUX_Q_VALVE]
        p_D, p_L = x[K.X_PD], x[K.X_PL]
        xd = aux[K.AUX_XD]
        eta_v = aux[K.AUX_Q_PUMP] / aux[K.AUX_Q_TH] if aux[K.AUX_Q_TH] > 0 else 0.0
        eta_hm = aux[K.AUX_TORQUE_TH] / T if T > 0 else 0.0
        speed_rpm = omega_rad_s / RPM_RAD_S if speed_rpm is None else float(speed_rpm)
        return SteadyPoint(
            p_ls_bar=p_L / BAR_PA,
            demand_l_min=float(demand_l_min),
            speed_rpm=speed_rpm,
            p_delivery_bar=p_D / BAR_PA,
            margin_bar=(p_D - p_L) / BAR_PA,
            swash_fraction=float(xd),
            flow_l_min=q_v / L_MIN_M3_S,
            pump_flow_l_min=aux[K.AUX_Q_PUMP] / L_MIN_M3_S,
            pilot_flow_l_min=aux[K.AUX_Q_PILOT] / L_MIN_M3_S,
            torque_Nm=T,
            eta_v=float(eta_v),
            eta_hm=float(eta_hm),
            shaft_power_kW=T * omega_rad_s / KW_W,
            hydraulic_power_load_kW=p_L * q_v / KW_W,
            valve_loss_kW=(p_D - p_L) * q_v / KW_W,
            max_flow_l_min=self.max_flow_m3_s(speed_rpm, p_L) / L_MIN_M3_S,
            saturated=bool(x[K.X_ALPHA] > self.pump.alpha_max_rad),
            method=method,
        )


def study_grid_check(
    circuit: Circuit,
    p_ls_bar=(5.0, 25.0, 50.0, 100.0, 150.0, 200.0, 250.0),
    flow_l_min=(15.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0),
    speed_rpm=(1200.0, 1450.0, 1700.0, 1950.0, 2200.0),
    method: str = "algebraic",
) -> dict:
    """Steady points over a grid of the paper's study range; for the unsaturated ones the largest deviations of
    the margin from 15 bar [bar], of the delivered flow from the demand [%] and of the circuit's shaft torque from
    the Eq. 5 torque of the loss model (pump.pump_torque: theoretical torque plus the loss terms) at the same
    displacement, pressure and speed [%]."""
    dm = dq = de = 0.0
    n = n_sat = 0
    lp = pack_loss(circuit.pump, circuit.fluid)
    margin_bar = circuit.circuit.margin_setting_Pa / BAR_PA
    for p in p_ls_bar:
        for q in flow_l_min:
            for s in speed_rpm:
                pt = circuit.steady_state(p, q, s, method=method)
                if pt.saturated:
                    n_sat += 1
                    continue
                n += 1
                dm = max(dm, abs(pt.margin_bar - margin_bar))
                dq = max(dq, abs(pt.flow_l_min - q) / q * 100.0)
                t5 = pump_torque(lp, pt.swash_fraction, pt.p_delivery_bar * BAR_PA, s * RPM_RAD_S)[0]
                de = max(de, abs(pt.torque_Nm - t5) / t5 * 100.0)
    return {
        "method": method,
        "points_unsaturated": n,
        "points_saturated": n_sat,
        "max_margin_deviation_bar": dm,
        "max_flow_deviation_pct": dq,
        "max_eq5_torque_deviation_pct": de,
    }


def pc_cap_check(circuit: Circuit, speed_rpm: float, p_back_bar: float = 320.0, settle_s: float = 1.0) -> dict:
    """Pressure-compensator check: load volume behind its restriction with a back pressure above the setting,
    run for ``settle_s`` [s], then 0.1 s more; returns the final delivery pressure and its range [bar]."""
    w = speed_rpm * RPM_RAD_S
    x, u = circuit.initial_state(200e5, 60 * L_MIN_M3_S, w, load_mode="volume")
    u[K.U_P_LOAD] = p_back_bar * BAR_PA
    dt = circuit.dt_default_s
    circuit.advance(x, w, u, dt, int(round(settle_s / dt)))
    hist = []
    for _ in range(20):
        circuit.advance(x, w, u, dt, int(round(0.005 / dt)))
        hist.append(x[K.X_PD] / BAR_PA)
    return {
        "speed_rpm": speed_rpm,
        "p_back_bar": p_back_bar,
        "setting_bar": circuit.circuit.pc_setting_Pa / BAR_PA,
        "p_delivery_bar": hist[-1],
        "p_delivery_range_bar": max(hist) - min(hist),
        "swash_fraction": float(circuit.outputs(x, w, u)[K.AUX_XD]),
    }
