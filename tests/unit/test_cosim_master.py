"""The compiled master loop, checked on mock components with closed-form or independent (scipy) answers."""

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

from mobilecosim.control.governor import GP_KI, GP_KP, GP_SIZE, GP_TT, GP_UMAX, GP_UMIN
from mobilecosim.cosim import kernel as K
from mobilecosim.cosim.master import CircuitBlock, EngineBlock, Master, Profile
from mobilecosim.errors import SimulationError

TORQUE_PER_KG = 4.0e6  # mock engine: T = 4e6 N m per kg of fuel per cycle (60 mg -> 240 N m)
FL_FUEL_KG = 60e-6  # mock full-load fuel
DAMP = 0.4  # mock pump: T = DAMP * omega [N m s/rad]


@njit(cache=True)
def mock_engine(state, p, tables, omega, fuel, soi, dt, dtheta, acc):
    acc[0] += fuel * omega * dt / (4.0 * np.pi)  # fuel mass per cylinder over the step (2 revs per cycle)
    state[0] += omega * dt  # crank angle
    return TORQUE_PER_KG * fuel


@njit(cache=True)
def mock_flfuel(tables, omega):
    return FL_FUEL_KG


@njit(cache=True)
def mock_soi(tables, omega):
    return 0.2


@njit(cache=True)
def mock_pump(x, p, tables, omega, u, dt, n, acc):
    for _ in range(n):
        x[0] += u[0] * dt  # integrates input 0 (to check routing and sub-stepping)
        acc[0] += DAMP * omega * omega * dt
    return DAMP * omega + u[1]


def _blocks(pump=True):
    eng = EngineBlock(mock_engine, np.zeros(1), np.zeros(1), np.zeros(1), ["fuel_kg"], mock_flfuel, mock_soi)
    cir = (
        CircuitBlock(
            mock_pump,
            np.zeros(1),
            np.zeros(1),
            np.zeros(1),
            np.zeros(2),
            {"a": 0, "b": 1},
            record=[("x0", 0, "x0", 1.0, "1")],
            acc_names=["shaft_work_J"],
            n_sub=10,
        )
        if pump
        else None
    )
    return eng, cir


def _gov(kp, ki, tt=1.0, umax=1.0):
    gp = np.zeros(GP_SIZE)
    gp[GP_KP], gp[GP_KI], gp[GP_TT], gp[GP_UMIN], gp[GP_UMAX] = kp, ki, tt, 0.0, umax
    return gp


def test_profile_interpolation_matches_numpy_and_steps():
    pt = np.array([0.0, 1.0, 1.0, 3.0])
    pv = np.array([2.0, 4.0, 10.0, 0.0])
    for t in [0.0, 0.25, 0.999, 1.0, 2.0, 3.0, 5.0]:
        got = K.interp_profile(pt, pv, 4, t)
        if t < 1.0:
            exp = np.interp(t, [0, 1], [2, 4])
        else:
            exp = np.interp(t, [1, 3], [10, 0])
        assert got == pytest.approx(exp, abs=1e-12)


def test_open_loop_shaft_ramp_closed_form():
    """Constant rack, no pump, constant external torque: omega(t) = omega0 + (T_e - T_ext)/J * t.

    The shaft update is energy-consistent (J/2 dw^2 = dT w h), first order in h: per tick it differs from the
    linear update by dw^2/(2w), here 0.25^2/400 = 1.6e-4 rad/s, 0.08 rad/s (2.4e-4 relative) over the run."""
    eng, _ = _blocks(pump=False)
    J, rack, text = 0.8, 0.5, 20.0
    m = Master(eng, None, _gov(0.0, 0.0), J, (100.0, 5000.0))
    w0 = 200.0
    res = m.run(1.0, w0, [Profile(np.array([0.0]), np.array([text]), K.DEST_EXT_TORQUE)], rack0=rack)
    ds = res.data
    te = TORQUE_PER_KG * rack * FL_FUEL_KG
    t_end = ds.time_s.values[-1] + m.h
    w_end = res.final_state["shaft"][0]
    assert w_end == pytest.approx(w0 + (te - text) / J * t_end, rel=1e-3)
    # ticks are t0 + k h on integers, not accumulated
    assert np.array_equal(ds.time_s.values, np.arange(500) * m.h)
    # the kinetic energy changes by exactly the work exchanged at the held speed
    dke = 0.5 * J * (w_end**2 - w0**2)
    work = ds.attrs["shaft_work_engine_J"] - ds.attrs["shaft_work_external_J"]
    assert dke == pytest.approx(work, rel=1e-10)
    # the momentum residual is second order: sum over ticks of -J dw^2/(2 w_k), dw = (T_e - T_ext) h / J
    dw = (te - text) * m.h / J
    w_k = ds.speed_rpm.values * np.pi / 30
    expected = -J * dw**2 / 2 * np.sum(1.0 / w_k)
    assert ds.attrs["shaft_momentum_residual_N_m_s"] == pytest.approx(expected, rel=0.01)


def test_pi_closed_loop_matches_continuous_reference():
    """Linear PI loop J w' = Kt*Fl*u - c*w - T_ext(t) against scipy on the continuous equations.

    The master uses explicit Euler at h = 2 ms with the speed held over a tick; the continuous loop's fastest time
    constant here is ~0.1 s, so the discretisation error is O(h/tau) ~ 2% of the response amplitude at most.
    """
    eng, cir = _blocks()
    J, kp, ki = 1.0, 0.02, 0.05
    w_ref = 230.0
    m = Master(eng, cir, _gov(kp, ki, umax=10.0), J, (10.0, 5000.0))
    g = TORQUE_PER_KG * FL_FUEL_KG
    u0 = DAMP * w_ref / g
    step_t, step_T = 0.5, 60.0
    prof = [
        Profile(np.array([0.0]), np.array([w_ref]), K.DEST_TARGET_SPEED),
        Profile(np.array([0.0, step_t, step_t]), np.array([0.0, 0.0, step_T]), K.DEST_HYD_U0 + 1),
    ]
    res = m.run(4.0, w_ref, prof, rack0=u0)
    ds = res.data

    def rhs(t, y):
        w, integ = y
        e = w_ref - w
        u = kp * e + integ
        return [(g * u - DAMP * w - (step_T if t >= step_t else 0.0)) / J, ki * e]

    sol = solve_ivp(
        rhs, (0, 4.0), [w_ref, u0], method="Radau", rtol=1e-10, atol=1e-12, t_eval=ds.time_s.values, max_step=1e-3
    )
    w_sim = ds.speed_rpm.values * np.pi / 30
    dip = w_ref - sol.y[0].min()
    assert dip > 5.0  # the test does exercise the loop
    assert np.max(np.abs(w_sim - sol.y[0])) < 0.02 * dip
    # PI: no steady-state error after the transient
    assert abs(w_sim[-1] - w_ref) < 0.01 * dip


def test_anti_windup_limits_overshoot_after_saturation():
    """With tracking anti-windup the integrator does not wind up while the rack is at its limit."""
    eng, _ = _blocks(pump=False)
    J = 1.0
    prof = [
        Profile(np.array([0.0, 0.2, 0.2]), np.array([150.0, 150.0, 230.0]), K.DEST_TARGET_SPEED),
        Profile(np.array([0.0]), np.array([100.0]), K.DEST_EXT_TORQUE),
    ]
    over = {}
    for tt in (0.05, 1e3):
        m = Master(eng, None, _gov(0.01, 0.05, tt=tt), J, (10.0, 5000.0))
        res = m.run(6.0, 150.0, prof, rack0=100.0 / (TORQUE_PER_KG * FL_FUEL_KG))
        w = res.data.speed_rpm.values * np.pi / 30
        assert res.data.rack_1.values.max() == pytest.approx(1.0)  # it did saturate
        over[tt] = w.max() - 230.0
    assert over[0.05] < 0.5 * over[1e3]


def test_routing_substeps_and_determinism():
    eng, cir = _blocks()
    m = Master(eng, cir, _gov(0.02, 0.05), 1.0, (10.0, 5000.0))
    prof = [
        Profile(np.array([0.0]), np.array([200.0]), K.DEST_TARGET_SPEED),
        Profile(np.array([0.0]), np.array([3.0]), K.DEST_HYD_U0 + 0),
    ]
    r1 = m.run(1.0, 200.0, prof, rack0=0.3)
    r2 = m.run(1.0, 200.0, prof, rack0=0.3)
    # x0 integrates u[0]=3 over the hydraulic sub-steps: 3 * 1 s
    assert r1.final_state["circuit"][0] == pytest.approx(3.0, rel=1e-12)
    for v in r1.data.data_vars:
        assert np.array_equal(r1.data[v].values, r2.data[v].values), v


def test_overspeed_is_a_recorded_event_not_a_crash():
    """240 N m unopposed on J = 1 kg m2 from 200 rad/s: the shaft passes 400 rad/s after (400 - 200) / 240 s. The run
    stops there and returns the record up to the event (regression: it used to raise SimulationError)."""
    eng, _ = _blocks(pump=False)
    m = Master(eng, None, _gov(0.0, 0.0), 1.0, (100.0 * 30 / np.pi, 400.0 * 30 / np.pi), h_s=1e-3)
    res = m.run(5.0, 200.0, [], rack0=1.0)
    ev = res.event
    assert not res.completed and ev.kind == "over_speed"
    assert ev.time_s == pytest.approx(200.0 / 240.0, abs=2e-3)  # speed ramp, one tick of 1 ms
    assert ev.speed_rpm > ev.limit_rpm == pytest.approx(400.0 * 30 / np.pi)
    assert "component 'shaft', state 'speed'" in ev.message and f"t={ev.time_s:.4f} s" in ev.message
    assert float(res.data.time_s.values[-1]) == ev.time_s  # record written up to the event
    assert res.data.attrs["event_kind"] == "over_speed"
    with pytest.raises(SimulationError, match="over-speed"):
        res.raise_on_event()


def test_stall_is_a_recorded_event():
    """No fuel, pump torque 0.4 omega on J = 1: omega = 200 exp(-0.4 t) falls below 100 rad/s at ln(2)/0.4 s."""
    eng, cir = _blocks()
    m = Master(eng, cir, _gov(0.0, 0.0), 1.0, (100.0 * 30 / np.pi, 5000.0), h_s=1e-3)
    res = m.run(5.0, 200.0, [], rack0=0.0)
    assert res.event.kind == "stall"
    assert res.event.time_s == pytest.approx(np.log(2.0) / DAMP, abs=5e-3)
    assert res.data.time_s.size == int(round(res.event.time_s / 1e-3)) + 1


@njit(cache=True)
def nan_engine(state, p, tables, omega, fuel, soi, dt, dtheta, acc):
    return np.nan


def test_numerical_failure_still_raises_with_time_component_and_state():
    eng = EngineBlock(nan_engine, np.zeros(1), np.zeros(1), np.zeros(1), ["fuel_kg"], mock_flfuel, mock_soi)
    m = Master(eng, None, _gov(0.0, 0.0), 1.0, (100.0, 4000.0))
    with pytest.raises(SimulationError, match=r"t=0\.0000 s: component 'engine' failed"):
        m.run(1.0, 200.0, [], rack0=0.5)


def test_the_target_profile_reaches_the_circuits_target_input_one_path():
    """Master.run sends each target-speed profile to the circuit's target input too (the copy right after it, so
    the packed profiles are those the scenario used to build by hand); a profile aimed at that input is refused."""
    from mobilecosim.cosim.master import with_target_mirror
    from mobilecosim.errors import InputError

    CK = K

    t, v = np.array([0.0, 1.0]), np.array([150.0, 200.0])
    dest = CK.DEST_HYD_U0 + 6
    torque = Profile(t, v * 0.0, CK.DEST_EXT_TORQUE)
    out = with_target_mirror([Profile(t, v, CK.DEST_TARGET_SPEED), torque], dest, "governor_target_rad_s")
    assert [p.dest for p in out] == [CK.DEST_TARGET_SPEED, dest, CK.DEST_EXT_TORQUE]
    assert out[1].t is t and out[1].v is v
    with pytest.raises(InputError, match="profile writes the circuit input governor_target_rad_s"):
        with_target_mirror([Profile(t, v, dest)], dest, "governor_target_rad_s")
