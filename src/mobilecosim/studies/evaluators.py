"""Evaluators of one (working point, speed) of the steady study.

- :class:`SimulatedEvaluator`: the coupled co-simulation (crank-angle engine, governor holding the target speed,
  LS circuit with a pressure-boundary load) run to a verified steady state (criterion in
  :class:`~mobilecosim.studies.config.SteadyCriterion`).
- :class:`FastEvaluator`: the algebraic steady state of pump, compensators and valve, and the engine map
  (:mod:`mobilecosim.studies.engine_map`) inverted for the fuel that gives the pump torque at that speed.

Both return the same fields (``RESULT_FIELDS`` of :mod:`mobilecosim.studies.tasks`) and a status. Both run on the
system they are given (:func:`study_system`: a machine's system with the study's LS margin).
"""

from __future__ import annotations

import numpy as np

from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim.master import Profile
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.errors import InputError, MobilecosimError, SimulationError
from mobilecosim.hydraulics import kernel as HK
from mobilecosim.studies.config import StudyConfig
from mobilecosim.studies.engine_map import EngineMap, build_engine_map
from mobilecosim.studies.tasks import (
    STATUS_FAILED,
    STATUS_INFEASIBLE_FLOW,
    STATUS_INFEASIBLE_POWER,
    STATUS_NOT_SETTLED,
    STATUS_OK,
    STATUS_OUTSIDE_MAP,
)
from mobilecosim.units import BAR_PA, KW_W, L_MIN_M3_S, RPM_RAD_S

REFERENCE_FUEL_FRACTION = 0.5  # warm-start state of each speed: converged at half of the full-load fuel
RACK_SATURATED = 0.999  # a run whose mean rack exceeds this while below the target speed is power-limited


def study_machine(machine, cfg: StudyConfig):
    """The machine a study runs on: ``machine`` with the study's LS margin (``cfg.margin_bar``) as its
    flow-compensator setting, when the config sets one."""
    if cfg.margin_bar is None:
        return machine
    margin_Pa = cfg.margin_bar * BAR_PA
    if margin_Pa == machine.params("circuit").margin_setting_Pa:
        return machine
    return machine.with_params("circuit", margin_setting_Pa=margin_Pa)


def study_system(system: CoupledSystem, cfg: StudyConfig) -> CoupledSystem:
    """``system`` with the study's LS margin applied to its circuit (see :func:`study_machine`)."""
    m = study_machine(system.machine, cfg)
    if m is system.machine:
        return system
    from mobilecosim.hydraulics.circuit import Circuit

    c = system.circuit
    out = system.with_circuit(Circuit(c.pump, m.params("circuit"), c.fluid, method=c.method))
    out._machine = m
    return out


def _flow_infeasible(system: CoupledSystem, p_ls_bar: float, flow_l_min: float, speed_rpm: float) -> dict | None:
    qmax = system.circuit.max_flow_l_min(system.pump_drive_ratio * speed_rpm, p_ls_bar)  # pump speed
    if flow_l_min > qmax:
        return {
            "status": STATUS_INFEASIBLE_FLOW,
            "reason": f"{flow_l_min:g} l/min > {qmax:.1f} l/min at full displacement at {speed_rpm:g} r/min",
        }
    return None


class FastEvaluator:
    """Algebraic steady state: pump/valve Newton solve + engine map inversion."""

    def __init__(self, cfg: StudyConfig, system: CoupledSystem | None = None, engine_map: EngineMap | None = None):
        self.cfg = cfg
        self.system = study_system(system or CoupledSystem.default(), cfg)
        self.map = engine_map or build_engine_map(self.system.engine, ca_step_deg=self.system.ca_step_deg)

    def pump_point(self, p_ls_bar, flow_l_min, speed_rpm):
        """Circuit steady state at engine speed ``speed_rpm`` (the pump runs at the drive ratio times it); the
        torque AUX_TORQUE of the returned outputs is the one on the engine shaft (ratio x the pump's)."""
        c = self.system.circuit
        ratio = self.system.pump_drive_ratio
        omega = ratio * (speed_rpm * RPM_RAD_S)
        x, u = c.initial_state(p_ls_bar * BAR_PA, flow_l_min * L_MIN_M3_S, omega)
        aux = c.outputs(x, omega, u)
        aux[HK.AUX_TORQUE] = ratio * aux[HK.AUX_TORQUE]
        return x, u, aux

    def __call__(self, p_ls_bar: float, flow_l_min: float, speed_rpm: float) -> dict:
        if not self.map.covers_speed(speed_rpm):
            return {
                "status": STATUS_OUTSIDE_MAP,
                "reason": f"{speed_rpm:g} r/min outside the engine map's speed range "
                f"{self.map.speeds_rpm[0]:g}-{self.map.speeds_rpm[-1]:g} r/min (the engine's "
                f"calibrated full-load range); the fast path does not extrapolate in speed",
            }
        bad = _flow_infeasible(self.system, p_ls_bar, flow_l_min, speed_rpm)
        if bad:
            return bad
        try:
            x, u, aux = self.pump_point(p_ls_bar, flow_l_min, speed_rpm)
        except MobilecosimError as exc:
            return {"status": STATUS_FAILED, "reason": str(exc)}
        tp = float(aux[HK.AUX_TORQUE])
        frac = self.map.fraction_for_torque(speed_rpm, tp)
        if frac is None:
            return {
                "status": STATUS_INFEASIBLE_POWER,
                "reason": f"pump torque {tp:.1f} N m > full-load torque "
                f"{self.map.full_load_torque(speed_rpm):.1f} N m at {speed_rpm:g} r/min",
            }
        omega = speed_rpm * RPM_RAD_S
        return {
            "status": STATUS_OK,
            "fuel_rate_g_s": self.map.fuel_rate_g_s(speed_rpm, frac),
            "engine_torque_Nm": tp,
            "pump_torque_Nm": tp,
            "rack_1": frac,
            "speed_mean_rpm": speed_rpm,
            "p_delivery_bar": x[HK.X_PD] / BAR_PA,
            "margin_bar": (x[HK.X_PD] - x[HK.X_PL]) / BAR_PA,
            "delivered_flow_l_min": aux[HK.AUX_Q_VALVE] / L_MIN_M3_S,
            "valve_loss_kW": (x[HK.X_PD] - x[HK.X_PL]) * aux[HK.AUX_Q_VALVE] / KW_W,
            "shaft_power_kW": tp * omega / KW_W,
            "settle_time_s": 0.0,
            "sim_time_s": 0.0,
            "map_extrapolated_1": float(self.map.below_lowest_node(speed_rpm, tp)),
        }


class SimulatedEvaluator:
    """The coupled model run to a verified steady state at one (point, speed).

    Start: circuit at its algebraic steady state; engine at the cyclic-converged point whose fuel (from the
    engine map) carries the pump torque; governor integrator preset to that rack; shaft speed phase-corrected so
    that the cycle-mean speed starts at the target. Then the coupled run proceeds in windows of
    ``window_cycles`` engine cycles until two consecutive windows agree within the tolerances.
    """

    def __init__(self, cfg: StudyConfig, system: CoupledSystem | None = None):
        self.cfg = cfg
        self.system = study_system(system or CoupledSystem.default(), cfg)
        self.fast = FastEvaluator(cfg, self.system)
        self._warm: dict[float, np.ndarray] = {}

    def _reference_state(self, speed_rpm: float) -> np.ndarray:
        """A converged engine state at half load at this speed, computed once from the cold start: the warm start
        of every task at this speed, the same whatever tasks this worker ran before (results do not depend on the
        order of the tasks, so that a resumed study equals an uninterrupted one bit for bit)."""
        st = self._warm.get(speed_rpm)
        if st is None:
            eng = self.system.engine
            st = eng.run_point(
                speed_rpm,
                REFERENCE_FUEL_FRACTION * eng.full_load_fuel_mg(speed_rpm),
                ca_step_deg=self.system.ca_step_deg,
            ).state
            self._warm[speed_rpm] = st
        return st

    def _fuel_rate_kg_s(self, rows: np.ndarray, cols: dict) -> float:
        """Mean fuel mass flow over ``rows`` [kg/s]: the commanded fuel per cylinder and cycle times the injection
        rate n_cyl * omega / (4 pi). (Counting injected fuel over a window that is not a whole number of engine
        cycles would miss or add an injection, a few percent; each injection latches the command of its tick.)"""
        n_cyl = self.system.engine.n_cylinders
        return float(np.mean(rows[:, cols["fuel_kg"]] * rows[:, cols["omega"]]) * n_cyl / FOUR_PI)

    def __call__(self, p_ls_bar: float, flow_l_min: float, speed_rpm: float) -> dict:
        sysm, crit = self.system, self.cfg.steady
        bad = _flow_infeasible(sysm, p_ls_bar, flow_l_min, speed_rpm)
        if bad:
            return bad
        omega = speed_rpm * RPM_RAD_S
        try:
            x0, u0, aux = self.fast.pump_point(p_ls_bar, flow_l_min, speed_rpm)
        except MobilecosimError as exc:
            return {"status": STATUS_FAILED, "reason": str(exc)}
        tp = float(aux[HK.AUX_TORQUE])
        frac = self.fast.map.fraction_for_torque(speed_rpm, tp)
        # start at most at full load; a point beyond it is simulated too and found power-limited by the run
        frac = 1.0 if frac is None else min(max(frac, 0.0), 1.0)
        eng = sysm.engine
        fl = eng.full_load_fuel_mg(speed_rpm)
        try:
            r = eng.run_point(
                speed_rpm, frac * fl, ca_step_deg=sysm.ca_step_deg, state=self._reference_state(speed_rpm)
            )
        except MobilecosimError as exc:
            return {"status": STATUS_FAILED, "reason": f"engine start point: {exc}"}
        e0 = r.state
        prof = [
            Profile(np.array([0.0]), np.array([omega]), CK.DEST_TARGET_SPEED),
            Profile(np.array([0.0]), np.array([0.0]), CK.DEST_EXT_TORQUE),
            Profile(np.array([0.0]), np.array([u0[HK.U_P_LOAD]]), CK.DEST_HYD_U0 + HK.U_P_LOAD),
            Profile(np.array([0.0]), np.array([u0[HK.U_VALVE_AREA]]), CK.DEST_HYD_U0 + HK.U_VALVE_AREA),
        ]
        h = sysm.h
        win = max(2, int(round(crit.window_cycles * FOUR_PI / (omega * h))))
        state = {"settle_row": None}

        def stop(rec, cols):
            n = rec.shape[0]
            if n < 2 * win:
                return False
            a, b = rec[n - 2 * win : n - win], rec[n - win :]
            fa, fb = self._fuel_rate_kg_s(a, cols), self._fuel_rate_kg_s(b, cols)
            wa, wb = a[:, cols["omega"]].mean(), b[:, cols["omega"]].mean()
            pa, pb = a[:, cols["p_delivery_Pa"]].mean(), b[:, cols["p_delivery_Pa"]].mean()
            ok = (
                abs(wb - wa) <= crit.speed_tol_rel * wb
                and abs(fb - fa) <= crit.fuel_tol_rel * max(fb, 1e-12)
                and abs(pb - pa) <= crit.pressure_tol_rel * max(pb, 1.0)
            )
            if ok:
                state["settle_row"] = n
            return ok

        try:
            w_start = sysm.phase_corrected_speed(e0, x0, u0, omega, frac, prof)
            m = sysm.master(e0, x0, u0)
            res = m.run(
                crit.max_time_s,
                w_start,
                prof,
                rack0=frac,
                chunk_ticks=win,
                stop=stop,
                omega_history_rad_s=omega,
                as_dataset=False,
            )
        except SimulationError as exc:
            return {"status": STATUS_FAILED, "reason": str(exc)}
        if res.event is not None:
            if res.event.kind != "stall":
                # an over-speed (e.g. at t = 0: the target lies above the driveline's limit) is no property of the
                # working point: the task failed, and the study counts and names it
                return {"status": STATUS_FAILED, "reason": res.event.message, "sim_time_s": res.event.time_s}
            # the shaft stalls: the engine lacks the power at this speed
            return {"status": STATUS_INFEASIBLE_POWER, "reason": res.event.message, "sim_time_s": res.event.time_s}
        rec, cols = res.rec, res.columns
        n = rec.shape[0]
        last = rec[n - win :]
        rack = float(last[:, cols["rack"]].mean())
        w_mean = float(last[:, cols["omega"]].mean())
        sim_t = n * h
        if rack >= RACK_SATURATED and w_mean < omega * (1.0 - crit.speed_tol_rel * 10):
            return {
                "status": STATUS_INFEASIBLE_POWER,
                "reason": f"rack at full load, speed {w_mean / RPM_RAD_S:.0f} r/min below target",
                "sim_time_s": sim_t,
            }
        if state["settle_row"] is None:
            return {
                "status": STATUS_NOT_SETTLED,
                "reason": f"not steady within {crit.max_time_s:g} s",
                "sim_time_s": sim_t,
            }
        fuel = self._fuel_rate_kg_s(last, cols)
        tpm = float(last[:, cols["torque_pump"]].mean())
        # mean engine torque from the shaft balance over the window (the tick torques pulse with firing, and a
        # window that is not a whole number of firing intervals would bias their plain mean)
        j_shaft = sysm.shaft.inertia_kg_m2
        te = tpm + j_shaft * (rec[n - 1, cols["omega"]] - rec[n - win, cols["omega"]]) / ((win - 1) * h)
        v_valve = rec[n - 1, cols["hyd_acc_valve_volume_m3"]] - rec[n - win - 1, cols["hyd_acc_valve_volume_m3"]]
        w_loss = rec[n - 1, cols["hyd_acc_valve_loss_J"]] - rec[n - win - 1, cols["hyd_acc_valve_loss_J"]]
        p_d = float(last[:, cols["p_delivery_Pa"]].mean())
        p_l = float(last[:, cols["p_load_Pa"]].mean())
        return {
            "status": STATUS_OK,
            "fuel_rate_g_s": fuel * 1e3,
            "engine_torque_Nm": te,
            "pump_torque_Nm": tpm,
            "rack_1": rack,
            "speed_mean_rpm": w_mean / RPM_RAD_S,
            "p_delivery_bar": p_d / BAR_PA,
            "margin_bar": (p_d - p_l) / BAR_PA,
            "delivered_flow_l_min": v_valve / (win * h) / L_MIN_M3_S,
            "valve_loss_kW": w_loss / (win * h) / KW_W,
            "shaft_power_kW": tpm * w_mean / KW_W,
            "settle_time_s": state["settle_row"] * h,
            "sim_time_s": sim_t,
            "map_extrapolated_1": 0.0,
        }


def make_evaluator(method: str, cfg: StudyConfig, system: CoupledSystem | None = None):
    """'simulated' or 'fast' evaluator on ``system`` (default: the paper's machine), with the study's margin."""
    if method not in ("simulated", "fast"):
        raise InputError(f"study method '{method}' unknown; allowed: simulated, fast")
    return SimulatedEvaluator(cfg, system) if method == "simulated" else FastEvaluator(cfg, system)
