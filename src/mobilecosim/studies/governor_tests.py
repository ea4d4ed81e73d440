"""Governor procedures on the coupled model: Ziegler–Nichols tuning and the load-step check against the specs.

Test rig (the data-sheet test of an engine governor): the engine on the shaft with the pump at stand-by (control
valve closed, no load pressure) and an external load torque, at the rated speed of the machine's data sheet
(2200 r/min for the paper's engine).
100 % load = the engine's full-load torque at the target speed minus the pump's stand-by torque, so that the
engine carries exactly its full-load torque.

Why this ships with the package: ``mobilecosim governor tune`` (:func:`tune_governor`, :func:`tuned_params`) and
``mobilecosim governor check`` (:func:`check_governor`) run these procedures on a user's machine; the tests use the
same functions.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import asdict, dataclass

import numpy as np

from mobilecosim.control.governor import (
    GP_KI,
    GP_KP,
    GP_TT,
    GP_UMAX,
    GP_UMIN,
    GovernorParams,
    ziegler_nichols_pi,
)
from mobilecosim.control.tuning import K_START_1_PER_RAD_S, REL_TOL, find_ultimate_gain, load_step_metrics, segment_mean
from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim.master import Profile
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.errors import SimulationError
from mobilecosim.hydraulics import kernel as HK
from mobilecosim.units import RPM_RAD_S

# paper_targets.yaml governor.specs (paper section 2.1.1, Yanmar governor data)
SPEC_MAX_OVERSHOOT_PCT = 12.0
SPEC_MAX_STEADY_STATE_ERROR_PCT = 6.8
SPEC_MAX_RECOVERY_TIME_S = 6.0
RECOVERY_BAND_PCT = 1.0  # recovery: back inside +-1 % of the final speed (docs/theory/governor.md)

# The ZN test runs where the loop is most critical over the working range: no load (pump at stand-by) and the
# lowest speed of the study (paper: 1200 r/min of 2200 rated). The loop's delays (firing interval, speed window)
# scale with 1/speed, so its ultimate gain falls with speed (measured: 0.175 at 1200, 0.214 at 1600, 0.290 at
# 2200 r/min); one PI tuned there is stable over the whole range. Other machines: the same share of rated speed.
ZN_SPEED_SHARE_OF_RATED = 1200.0 / 2200.0
ZN_SPEED_ROUND_RPM = 10.0
ZN_LOAD_FRACTION = 0.0
ZN_EXCITATION_RPM = 2.0  # initial speed offset that excites the P-only loop, at most ...
ZN_EXCITATION_RACK_SHARE = 0.5  # ... half the distance of the rack from its nearer bound (no saturation)
ZN_DURATION_S = 1.0
ZN_FIT_WINDOW_S = (0.02, 0.8)
ZN_FMAX_SHARE = 0.5  # loop oscillations are sought below half the firing frequency
ZN_K_START = K_START_1_PER_RAD_S  # [1/(rad/s)] first gain tried; the search doubles/halves from there


@dataclass
class Rig:
    system: CoupledSystem
    speed_rpm: float
    x0: np.ndarray
    u0: np.ndarray
    pump_standby_Nm: float
    full_load_Nm: float

    @property
    def omega(self) -> float:
        return self.speed_rpm * RPM_RAD_S

    def profiles(self, t_ext: np.ndarray, v_ext: np.ndarray) -> list[Profile]:
        return [
            Profile(np.array([0.0]), np.array([self.omega]), CK.DEST_TARGET_SPEED),
            Profile(np.asarray(t_ext, float), np.asarray(v_ext, float), CK.DEST_EXT_TORQUE),
            Profile(np.array([0.0]), np.array([0.0]), CK.DEST_HYD_U0 + HK.U_P_LOAD),
            Profile(np.array([0.0]), np.array([self.u0[HK.U_VALVE_AREA]]), CK.DEST_HYD_U0 + HK.U_VALVE_AREA),
        ]

    def run(self, gov_p: np.ndarray, load_Nm: float, t_ext, v_ext, duration_s: float, omega0: float):
        sysm = self.system
        e0, fuel0 = sysm.engine_state_at(self.speed_rpm, self.pump_standby_Nm + load_Nm)
        rack0 = fuel0 / sysm.engine.full_load_fuel_mg(self.speed_rpm)
        prof = self.profiles(t_ext, v_ext)
        omega_start = sysm.phase_corrected_speed(e0, self.x0, self.u0, omega0, rack0, self.profiles([0.0], [load_Nm]))
        m = sysm.master(e0, self.x0, self.u0)
        m.gov_p = gov_p
        # a stall or over-speed of the test rig counts as a failed (growing) response
        return m.run(duration_s, omega_start, prof, rack0=rack0, omega_history_rad_s=omega0).raise_on_event()


def zn_speed_rpm(system: CoupledSystem) -> float:
    """Speed of the Ziegler-Nichols test: the lowest working speed, ZN_SPEED_SHARE_OF_RATED of rated."""
    return round(ZN_SPEED_SHARE_OF_RATED * system.rated_speed_rpm / ZN_SPEED_ROUND_RPM) * ZN_SPEED_ROUND_RPM


def make_rig(system: CoupledSystem, speed_rpm: float | None = None) -> Rig:
    """The governor test rig at ``speed_rpm`` (default: the machine's rated speed)."""
    speed_rpm = system.rated_speed_rpm if speed_rpm is None else float(speed_rpm)
    r = system.pump_drive_ratio  # pump speed / engine speed; the torque on the engine is r T_pump
    omega = r * (speed_rpm * RPM_RAD_S)
    x0, u0 = system.circuit.initial_state(0.0, 0.0, omega)
    t_sb = r * float(system.circuit.outputs(x0, omega, u0)[HK.AUX_TORQUE])
    t_fl = float(
        system.engine.run_point(
            speed_rpm, system.engine.full_load_fuel_mg(speed_rpm), ca_step_deg=system.ca_step_deg
        ).torque_Nm
    )
    return Rig(system, speed_rpm, x0, u0, t_sb, t_fl)


@dataclass
class TuneResult:
    ultimate_gain_1_per_rad_s: float
    ultimate_period_s: float
    kp_1_per_rad_s: float
    ki_1_per_rad: float
    tracking_time_s: float


def tune_governor(system: CoupledSystem, speed_rpm: float | None = None) -> TuneResult:
    """Ziegler–Nichols closed-loop tuning on the coupled model (docs/theory/governor.md).

    P-only loop at ``speed_rpm`` (default :func:`zn_speed_rpm`) and no load (pump at stand-by), excited by a small
    initial speed offset; a run
    whose rack reaches a bound (it started at most half-way to it) counts as growing.
    """
    speed_rpm = zn_speed_rpm(system) if speed_rpm is None else float(speed_rpm)
    rig = make_rig(system, speed_rpm)
    load = ZN_LOAD_FRACTION * (rig.full_load_Nm - rig.pump_standby_Nm)
    window = (
        np.radians(system.governor.params.speed_window_deg) if system.governor.params.speed_window_deg > 0 else np.pi
    )
    t_seg = window / rig.omega

    e0, fuel0 = system.engine_state_at(speed_rpm, rig.pump_standby_Nm + load)
    rack0 = fuel0 / system.engine.full_load_fuel_mg(speed_rpm)
    gp0 = system.governor.kernel_args()
    margin = min(rack0 - gp0[GP_UMIN], gp0[GP_UMAX] - rack0)

    def response(k):
        gp = gp0.copy()
        gp[GP_KP], gp[GP_KI], gp[GP_TT] = k, 0.0, 1e9
        d_omega = min(ZN_EXCITATION_RPM * RPM_RAD_S, ZN_EXCITATION_RACK_SHARE * margin / k)
        res = rig.run(gp, load, [0.0], [load], ZN_DURATION_S, rig.omega + d_omega)
        t = res.data.time_s.values
        r = res.data.rack_1.values
        if np.any((r <= gp[GP_UMIN]) | (r >= gp[GP_UMAX])):
            # started at most half-way to its bounds, the rack reached one: the oscillation grew
            raise SimulationError(f"P-only loop at K={k:g}: rack saturated")
        return t, segment_mean(t, res.data.speed_rpm.values, t_seg)

    f_firing = rig.omega / window  # firing frequency [Hz] for a window of one firing interval
    ku, tu = find_ultimate_gain(
        response,
        ZN_K_START,
        t_from=ZN_FIT_WINDOW_S[0],
        t_to=ZN_FIT_WINDOW_S[1],
        f_max_hz=ZN_FMAX_SHARE * f_firing,
        rel_tol=REL_TOL,
    )
    kp, ki = ziegler_nichols_pi(ku, tu)
    return TuneResult(ku, tu, kp, ki, kp / ki)


def tuned_params(base: GovernorParams, tr: TuneResult) -> GovernorParams:
    """The governor set with the tuned gains, their source naming the procedure and the date."""
    today = _dt.date.today().isoformat()
    src = f"Ziegler-Nichols closed-loop test on the coupled model (mobilecosim governor tune, {today})"
    return base.replace(
        source=src,
        kp_1_per_rad_s=tr.kp_1_per_rad_s,
        ki_1_per_rad=tr.ki_1_per_rad,
        tracking_time_s=tr.tracking_time_s,
        ultimate_gain_1_per_rad_s=tr.ultimate_gain_1_per_rad_s,
        ultimate_period_s=tr.ultimate_period_s,
    )


@dataclass
class StepCheck:
    kind: str
    overshoot_pct: float
    steady_state_error_pct: float
    recovery_time_s: float
    final_speed_rpm: float
    extreme_speed_rpm: float
    load_before_Nm: float
    load_after_Nm: float


def check_governor(
    system: CoupledSystem,
    *,
    t_step_s: float = 1.0,
    after_s: float = 9.0,
    speed_rpm: float | None = None,
    keep_traces: bool = False,
) -> dict:
    """Load rejection (100 % -> 0 %) and acceptance (0 % -> 100 %) at ``speed_rpm`` (default: rated); metrics and
    pass/fail.

    Speeds are the segment-time speed the governor measures (mean over one firing interval), so the firing
    pulsation does not count as overshoot.
    """
    rig = make_rig(system, speed_rpm)
    speed_rpm = rig.speed_rpm
    full = rig.full_load_Nm - rig.pump_standby_Nm
    gp = system.governor.kernel_args()
    win = np.radians(system.governor.params.speed_window_deg) or np.pi
    out = {
        "speed_rpm": speed_rpm,
        "load_100pct_Nm": full,
        "pump_standby_Nm": rig.pump_standby_Nm,
        "specs": {
            "max_overshoot_pct": SPEC_MAX_OVERSHOOT_PCT,
            "max_steady_state_error_pct": SPEC_MAX_STEADY_STATE_ERROR_PCT,
            "max_recovery_time_s": SPEC_MAX_RECOVERY_TIME_S,
            "recovery_band_pct": RECOVERY_BAND_PCT,
        },
    }
    traces = {}
    for kind, before, after in (("rejection", full, 0.0), ("acceptance", 0.0, full)):
        res = rig.run(gp, before, [0.0, t_step_s, t_step_s], [before, before, after], t_step_s + after_s, rig.omega)
        t = res.data.time_s.values
        w = segment_mean(t, res.data.speed_rpm.values, win / rig.omega)
        m = load_step_metrics(t, w, t_step_s, speed_rpm, rejection=(kind == "rejection"), band_pct=RECOVERY_BAND_PCT)
        chk = StepCheck(
            kind,
            m.overshoot_pct,
            m.steady_state_error_pct,
            m.recovery_time_s,
            m.final_speed_rpm,
            m.extreme_speed_rpm,
            before,
            after,
        )
        d = asdict(chk)
        if kind == "rejection":
            d["pass"] = bool(
                m.overshoot_pct <= SPEC_MAX_OVERSHOOT_PCT
                and m.steady_state_error_pct < SPEC_MAX_STEADY_STATE_ERROR_PCT
                and m.recovery_time_s <= SPEC_MAX_RECOVERY_TIME_S
            )
        else:
            d["pass"] = bool(
                m.steady_state_error_pct < SPEC_MAX_STEADY_STATE_ERROR_PCT
                and m.recovery_time_s <= SPEC_MAX_RECOVERY_TIME_S
            )
        out[kind] = d
        if keep_traces:
            traces[kind] = res.data.assign(speed_measured_rpm=("time_s", w, {"units": "r/min"})).assign_attrs(
                system.set_names()
            )  # the figure's title names the sets
    out["pass"] = bool(out["rejection"]["pass"])
    if keep_traces:
        out["_traces"] = traces
    return out
