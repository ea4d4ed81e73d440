"""Anti-stall of the pump control (issue 9, docs/theory/pump.md "Anti-stall"): the torque (power) limiter and the
engine-speed-sensing under-speed function, against closed forms, and the coupled acceptance check (a load step
that stalls the engine without anti-stall does not stall it with either function on)."""

import math

import numpy as np
import pytest

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.errors import InputError, ParameterError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.barrel import pact_eval
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.pump import efficiencies, pump_torque
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

SPEED_RPM = 1500.0
T_SET_NM = 200.0  # limiter setting: about 60 % of the full-stroke torque at 250 bar
DEMAND_L_MIN = 150.0  # more than the pump gives at 1500 r/min: the pump runs on its (limit) stop


@pytest.fixture(scope="module")
def circuit():
    return Circuit.from_sets()


def _limited(c, p_ls_bar, t_set=T_SET_NM):
    w = SPEED_RPM * RPM_RAD_S
    u = c.inputs(p_load_Pa=p_ls_bar * BAR_PA, flow_demand_m3_s=DEMAND_L_MIN * L_MIN_M3_S, pump_torque_limit_Nm=t_set)
    x = c.solve_steady(u, w)
    return x, u, c.outputs(x, w, u)


def _stop_deviation(c, x):
    """Upper bound of the theoretical-torque excess over the setting: the swash presses into its (limit) stop by
    delta = A_d (p_act_fit - p_act) / k_stop (moment balance on the stop at rest), and the displacement fraction
    grows by tan(alpha_stop + delta) - tan(alpha_stop) over tan(alpha_max) (the stop at alpha_stop)."""
    pu = c.pump
    ad = pu.actuator_area_m2 * pu.actuator_arm_m
    pb = pact_eval(c.kernel_args()[1], x[K.X_PD], x[K.X_ALPHA], SPEED_RPM * RPM_RAD_S)[0]
    delta = ad * (pb - x[K.X_PACT]) / pu.swash_stop_stiffness_Nm_rad
    p = c.kernel_args()[0]
    D, dp = p[K.L_D], x[K.X_PD] - p[K.L_PIN]
    x_t = T_SET_NM / (D * dp)
    a_stop = math.atan(x_t * math.tan(pu.alpha_max_rad))
    return D * dp * (math.tan(a_stop + delta) - math.tan(a_stop)) / math.tan(pu.alpha_max_rad)


@pytest.mark.parametrize("p_ls_bar", [200.0, 250.0])
def test_limiter_holds_the_torque_setting(circuit, p_ls_bar):
    """Steady at high pressure with the limiter on: the limiter senses p_D and the swash angle, so it holds the
    theoretical torque x D (p_D - p_in) at the setting; the swash presses into the limit stop by the stop
    compliance (the 'control deviation' of this limiter, bounded by _stop_deviation), and the shaft torque
    exceeds the theoretical torque by the loss torques of the loss model (viscous, hydrodynamic, Coulomb,
    constant: pump.pump_torque at the same point)."""
    x, u, a = _limited(circuit, p_ls_bar)
    t_th, t_shaft = a[K.AUX_TORQUE_TH], a[K.AUX_TORQUE]
    dev = _stop_deviation(circuit, x)
    assert 0.0 <= t_th - T_SET_NM <= dev * (1.0 + 1e-6)
    T_loss = pump_torque(circuit.kernel_args()[0], a[K.AUX_XD], x[K.X_PD], SPEED_RPM * RPM_RAD_S)
    assert T_loss[0] - T_loss[1] == pytest.approx(t_shaft - t_th, rel=1e-12)
    # the shaft torque then sits above the setting by losses + deviation only: a few per cent here
    assert 0.0 < t_shaft - T_SET_NM <= (T_loss[0] - T_loss[1]) + dev * (1.0 + 1e-6)
    assert x[K.X_ALPHA] < 0.95 * circuit.pump.alpha_max_rad  # the limit really acts (off: full stroke)


def test_limiter_hyperbolic_characteristic(circuit):
    """At two pressures above the knee, Q = eta_v x D omega with x D dp = T_th, so Q1/Q2 = (dp2/dp1) (eta_v1/eta_v2)
    (T_th1/T_th2); T_th_i lies in [T_set, T_set + deviation_i], which bounds the ratio; it is p2/p1 within the
    volumetric-efficiency ratio and that deviation (a few per cent)."""
    (x1, _, a1), (x2, _, a2) = _limited(circuit, 200.0), _limited(circuit, 250.0)
    lp = circuit.kernel_args()[0]
    q1, q2 = a1[K.AUX_Q_PUMP], a2[K.AUX_Q_PUMP]
    dp1, dp2 = x1[K.X_PD] - lp[K.L_PIN], x2[K.X_PD] - lp[K.L_PIN]
    ev1 = efficiencies(lp, a1[K.AUX_XD], x1[K.X_PD], SPEED_RPM)[0]
    ev2 = efficiencies(lp, a2[K.AUX_XD], x2[K.X_PD], SPEED_RPM)[0]
    d1, d2 = _stop_deviation(circuit, x1), _stop_deviation(circuit, x2)
    base = (dp2 / dp1) * (ev1 / ev2)
    lo, hi = base * T_SET_NM / (T_SET_NM + d2), base * (T_SET_NM + d1) / T_SET_NM
    assert lo * (1 - 1e-9) <= q1 / q2 <= hi * (1 + 1e-9)
    assert q1 / q2 == pytest.approx(x2[K.X_PD] / x1[K.X_PD], rel=0.03)


def test_limiter_off_or_above_peak_changes_nothing(circuit):
    """A setting <= 0 is off, and a setting above the pump's peak torque never binds: both give bit for bit the
    steady state without the input."""
    w = SPEED_RPM * RPM_RAD_S
    kw = dict(p_load_Pa=250.0 * BAR_PA, flow_demand_m3_s=DEMAND_L_MIN * L_MIN_M3_S)
    x0 = circuit.solve_steady(circuit.inputs(**kw), w)
    for t in (0.0, -5.0, 1000.0):
        x = circuit.solve_steady(circuit.inputs(**kw, pump_torque_limit_Nm=t), w)
        assert np.array_equal(x, x0), t


def test_underspeed_update_closed_form(circuit):
    """The kernel function against its closed form: c* = clip(g (n_thr - n)/n_thr, 0, c_max), moved by at most
    rate * dt per update; nothing at or above the threshold; when off the cut is released at the rate."""
    p = circuit.kernel_args()[0]
    cp = circuit.circuit
    thr = cp.underspeed_threshold_rpm
    g, r, cmax = cp.underspeed_gain_1, cp.underspeed_rate_1_s, cp.underspeed_cut_max_1
    n = 0.95 * thr
    target = g * (thr - n) / thr
    assert 0.0 < target < cmax
    dt_long = 10.0 * target / r
    assert K.underspeed_update(0.0, n * RPM_RAD_S, p, True, dt_long) == pytest.approx(target, rel=1e-12)
    dt = 1e-3
    assert K.underspeed_update(0.0, n * RPM_RAD_S, p, True, dt) == pytest.approx(r * dt, rel=1e-12)
    assert K.underspeed_update(0.0, 0.3 * thr * RPM_RAD_S, p, True, 10.0) == cmax  # saturates
    assert K.underspeed_update(0.0, thr * RPM_RAD_S, p, True, 1.0) == 0.0
    assert K.underspeed_update(0.0, 1.2 * thr * RPM_RAD_S, p, True, 1.0) == 0.0
    assert K.underspeed_update(0.3, 1.2 * thr * RPM_RAD_S, p, True, dt) == pytest.approx(0.3 - r * dt, rel=1e-12)
    assert K.underspeed_update(0.3, n * RPM_RAD_S, p, False, dt) == pytest.approx(0.3 - r * dt, rel=1e-12)


def _saturated_run(c, speed_rpm, on, n_calls=100, n_sub=20, dt=1e-4):
    """Circuit alone at a constant speed, flow demand beyond the pump (full stroke), 150 bar; n_calls calls of
    circuit_advance (master ticks of n_sub steps). Returns (state, outputs, acc)."""
    w = speed_rpm * RPM_RAD_S
    x, u = c.initial_state(150.0 * BAR_PA, 200.0 * L_MIN_M3_S, w)
    u[K.U_UNDERSPEED_ON] = 1.0 if on else 0.0
    acc = c.new_acc()
    for _ in range(n_calls):
        c.advance(x, w, u, dt, n_sub, acc)
    return x, c.outputs(x, w, u), acc


def test_underspeed_cut_reduces_displacement_below_threshold(circuit):
    """Below the threshold with the function on, the displacement settles at 1 - c* (plus the stop compliance);
    above it the run is bit for bit the run with the function off."""
    cp = circuit.circuit
    n = 0.95 * cp.underspeed_threshold_rpm
    c_star = cp.underspeed_gain_1 * 0.05
    x, a, acc = _saturated_run(circuit, n, True)  # 0.2 s: the rate limit reaches c* in c*/rate = 0.05 s
    assert acc[K.ACC_US_CUT] == pytest.approx(c_star, rel=1e-12)
    x_off, a_off, _ = _saturated_run(circuit, n, False)
    assert a_off[K.AUX_XD] > 1.0  # off: full stroke (pressed into the stop)
    # on: the stop is at x = 1 - c*; the swash presses into it by about as much as into the full-stroke stop
    assert a[K.AUX_XD] == pytest.approx(1.0 - c_star, abs=2.0 * (a_off[K.AUX_XD] - 1.0))
    above = 1.05 * cp.underspeed_threshold_rpm
    x1, _, acc1 = _saturated_run(circuit, above, True)
    x2, _, acc2 = _saturated_run(circuit, above, False)
    # the accumulators alike but the function's sensed speed (issue 19: kept while it is on)
    assert np.array_equal(x1, x2) and np.array_equal(
        np.delete(acc1, K.ACC_US_OMEGA_F), np.delete(acc2, K.ACC_US_OMEGA_F)
    )
    assert acc1[K.ACC_US_CUT] == 0.0 and acc1[K.ACC_US_OMEGA_F] != acc2[K.ACC_US_OMEGA_F]


def test_bad_anti_stall_values_are_one_line_errors(circuit):
    kw = dict(p_load_Pa=1e7, flow_demand_m3_s=1e-3)
    with pytest.raises(InputError, match=r"underspeed_cut_on_1=2 is out of range: allowed \[0, 1\]"):
        circuit.inputs(**kw, underspeed_cut_on_1=2.0)
    with pytest.raises(InputError, match="pump_torque_limit_Nm=nan must be a finite number"):
        circuit.inputs(**kw, pump_torque_limit_Nm=float("nan"))
    with pytest.raises(ParameterError, match="underspeed_threshold_rpm"):
        circuit.circuit.replace(underspeed_threshold_rpm=-100.0)
    with pytest.raises(InputError, match="pump_torque_limit_Nm=-5 N m is out of range"):
        Scenario.from_dict({"duration_s": 1, "target_speed_rpm": 1200, "pump_torque_limit_Nm": -5})


# ---- acceptance: a load step that stalls the engine without anti-stall ------------------------------------------
@pytest.fixture(scope="module")
def step_runs():
    """The shipped scenario (under-speed on) and its variants: both off, the limiter alone at 200 N m."""
    from pathlib import Path

    system = CoupledSystem.default()
    base = Scenario.from_yaml(Path(__file__).parents[2] / "scenarios" / "anti_stall_step.yaml").model_dump()
    runs = {
        "underspeed": base,
        "off": {**base, "underspeed_cut_on_1": 0},
        "limiter": {**base, "underspeed_cut_on_1": 0, "pump_torque_limit_Nm": 200.0},
    }
    return system, {k: system.simulate(Scenario.from_dict(v)) for k, v in runs.items()}


def test_load_step_stalls_without_anti_stall(step_runs):
    system, ds = step_runs
    a = ds["off"].attrs
    assert a["completed"] == 0 and a["event_kind"] == "stall" and a["event_time_s"] > 1.0
    assert float(ds["off"].hyd_acc_underspeed_cut_1.max()) == 0.0


@pytest.mark.parametrize("which", ["underspeed", "limiter"])
def test_anti_stall_prevents_the_stall(step_runs, which):
    """Same step with the under-speed function or the limiter: the run completes, the speed stays above the
    stall limit (and, with the limiter at 200 N m, below the engine's torque at 1200 r/min, close to the
    target); the energy account still closes."""
    system, ds = step_runs
    d = ds[which]
    assert d.attrs["completed"] == 1
    n_min = float(d.speed_rpm.min())
    assert n_min > system.shaft.speed_min_rpm + 200.0
    # the energy account closes to its hydraulic link's residual, the one link not exact by construction
    # (tests/integration/test_cosim_system.py; it was held to 0.1 % of the fuel energy)
    a = d.attrs
    resid_hyd_J = a["hydraulic_link_error_pct"] / 100.0 * a["energy_hydraulic_J"]
    assert a["energy_balance_error_pct"] / 100.0 * a["energy_fuel_J"] <= resid_hyd_J * (1 + 1e-6) + 1e-6
    if which == "underspeed":
        assert float(d.hyd_acc_underspeed_cut_1.max()) > 0.0
        assert n_min < system.circuit.circuit.underspeed_threshold_rpm  # it acted below the threshold
    else:
        assert float(d.pump_torque_Nm.values[-100:].mean()) < 200.0 * 1.05  # setting + losses
        assert n_min > 1000.0
