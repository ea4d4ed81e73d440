"""Ziegler-Nichols search and load-step metrics, checked against exact answers."""

import numpy as np
import pytest
from numba import njit

from mobilecosim.control.governor import GP_KI, GP_KP, GP_SIZE, GP_TT, GP_UMAX, GP_UMIN, ziegler_nichols_pi
from mobilecosim.control.tuning import (
    K_START_1_PER_RAD_S,
    REL_TOL,
    find_ultimate_gain,
    load_step_metrics,
    oscillation_growth,
)
from mobilecosim.cosim import kernel as K
from mobilecosim.cosim.master import EngineBlock, Master, Profile
from mobilecosim.studies.governor_tests import ZN_K_START

DELAY_TICKS = 6
GAIN = 4.0e6  # N m per kg of fuel per cycle
FL = 60e-6


@njit(cache=True)
def delayed_engine(state, p, tables, omega, fuel, soi, dt, dtheta, acc):
    """Torque responds to the fuel command DELAY_TICKS ticks later (ring buffer in the state)."""
    n = state.size - 1
    i = int(state[n])
    out = state[i]
    state[i] = fuel
    state[n] = (i + 1) % n
    return GAIN * out


@njit(cache=True)
def const_fl(tables, omega):
    return FL


@njit(cache=True)
def zero_soi(tables, omega):
    return 0.0


def _exact_discrete_ultimate(h, J, c, d):
    """Ultimate gain of w[k+1] = a w[k] - b w[k-d], a = 1 - h c/J, b = h G FL Kp / J (roots on the unit circle)."""
    a = 1.0 - h * c / J

    def rho(kp):
        b = h * GAIN * FL * kp / J
        coeffs = np.zeros(d + 2)
        coeffs[0], coeffs[1], coeffs[-1] = 1.0, -a, b
        r = np.roots(coeffs)
        return r[np.argmax(np.abs(r))]

    lo, hi = 1e-6, 10.0
    for _ in range(200):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if abs(rho(mid)) < 1 else (lo, mid)
    z = rho(lo)
    return lo, 2 * np.pi * h / abs(np.angle(z))


def test_ultimate_gain_and_period_match_exact_discrete_loop_from_the_production_start():
    """find_ultimate_gain with its production defaults (start gain, tolerance), as `governor tune` calls it, on a
    loop whose ultimate gain and period are known exactly (roots of its characteristic polynomial on the unit
    circle); the start is not informed by the answer."""
    h, J, c_damp = 2e-3, 0.6, 0.0
    w_ref = 230.0
    rack0 = 0.5
    state0 = np.zeros(DELAY_TICKS + 1)
    state0[:DELAY_TICKS] = rack0 * FL
    calls = []

    def response(kp):
        calls.append(kp)
        gp = np.zeros(GP_SIZE)
        gp[GP_KP], gp[GP_KI], gp[GP_TT], gp[GP_UMIN], gp[GP_UMAX] = kp, 0.0, 1e9, -1e9, 1e9
        eng = EngineBlock(delayed_engine, np.zeros(1), np.zeros(1), state0.copy(), ["x"], const_fl, zero_soi)
        m = Master(eng, None, gp, J, (1.0, 1e5), h_s=h)
        text = GAIN * rack0 * FL
        # the equilibrium holds at w_ref; a 1 rad/s initial offset excites the loop
        res = m.run(
            3.0,
            w_ref + 1.0,
            [
                Profile(np.array([0.0]), np.array([w_ref]), K.DEST_TARGET_SPEED),
                Profile(np.array([0.0]), np.array([text]), K.DEST_EXT_TORQUE),
            ],
            rack0=rack0,
        )
        return res.data.time_s.values, res.data.speed_rpm.values

    ku_exact, tu_exact = _exact_discrete_ultimate(h, J, c_damp, DELAY_TICKS)
    ku, tu = find_ultimate_gain(response, t_from=0.1)
    assert calls[0] == K_START_1_PER_RAD_S == ZN_K_START  # the search began at the production start
    assert ku_exact / K_START_1_PER_RAD_S > 5.0  # ... 6x below the answer (three doublings to the bracket)
    # REL_TOL 1 %: the bracket [lo, hi] holds Ku and Ku is its geometric mean, so within 0.5 %; the oscillation
    # fit decides the side of each gain, one more half-width of margin
    assert ku == pytest.approx(ku_exact, rel=REL_TOL)
    assert tu == pytest.approx(tu_exact, rel=0.02)


def test_zn_pi_rule():
    kp, ki = ziegler_nichols_pi(2.0, 1.2)
    assert kp == pytest.approx(0.9) and ki == pytest.approx(0.9 / 1.0)


def test_oscillation_growth_on_damped_sine():
    t = np.linspace(0, 10, 20001)
    zeta_growth = 0.8
    period = 0.5
    y = 3.0 + np.exp(np.log(zeta_growth) * t / period) * np.sin(2 * np.pi * t / period)
    osc = oscillation_growth(t, y)
    assert osc.period_s == pytest.approx(period, rel=2e-3)
    assert osc.growth_per_period == pytest.approx(zeta_growth, rel=0.02)


def test_load_step_metrics_on_known_trace():
    t = np.linspace(0, 10, 10001)
    target = 2200.0
    # step at 1 s: speed rises to 2200*1.08 then decays exponentially with tau 0.5 s to 2200*1.02
    w = np.where(t < 1, target, target * (1.02 + 0.06 * np.exp(-(t - 1) / 0.5)))
    m = load_step_metrics(t, w, 1.0, target, rejection=True, band_pct=1.0)
    assert m.overshoot_pct == pytest.approx(8.0, rel=1e-3)
    assert m.steady_state_error_pct == pytest.approx(2.0, abs=1e-3)
    # inside +-1% of 2244 when 0.06*2200*exp(-x/0.5) <= 22.44 -> x = 0.5*ln(132/22.44)
    assert m.recovery_time_s == pytest.approx(0.5 * np.log(132 / 22.44), abs=2e-3)
