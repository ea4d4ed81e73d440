"""The LS line filling from tank pressure (the start of a cycle run: stand-by, then the levers at once against
250 bar) at the large step 5e-4 s, against the variable-step stiff reference (scipy Radau, exact Jacobian) on the
same equations. At low pressure the aerated oil stiffens with pressure, so the filling node has a positive
eigenvalue of up to about 7000 1/s; a redone step of 4 sub-steps (1.25e-4 s) put h lambda past 3 - sqrt(5), where
the extrapolated step moves against the rate, and p_LS stayed at 1-2.5 bar (docs/theory/hydraulics.md, "LS line
filling from tank")."""

import numpy as np
import pytest

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import Scenario, run_fixed, run_reference
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

SPEED_RPM = 1200.0  # the anti-stall load step of cycles.checks.load_step_cycle
P_LOAD_BAR = 250.0
FLOW_L_MIN = 30.0
LARGE_STEP_S = 5.0e-4  # the step of the real-time factor 1000 (test_hyd_steptest)
T_END_S = 0.01  # p_LS reaches the load pressure in about 6 ms (reference)
STEP_TEST_BAR = 1.0  # the step test's accuracy bound (issue 3)


def _fill(dt_s):
    c = Circuit.from_sets()
    omega = SPEED_RPM * RPM_RAD_S
    x0 = c.solve_steady(c.inputs(p_load_Pa=0.0, valve_area_m2=0.0), omega)
    u = c.inputs(p_load_Pa=P_LOAD_BAR * BAR_PA, flow_demand_m3_s=FLOW_L_MIN * L_MIN_M3_S)
    sc = Scenario(x0, omega, np.array([0.0]), np.array([T_END_S]), np.array([u]))
    t, X, _, _ = run_fixed(c, sc, dt_s, record_dt_s=dt_s)
    Xr, _ = run_reference(c, sc, t)
    return t, X, Xr


@pytest.fixture(scope="module")
def fill():
    return _fill(LARGE_STEP_S)


def _crossing_s(t, p, level):
    """First time p crosses level (linear interpolation between samples) [s]."""
    i = int(np.argmax(p >= level))
    assert p[i] >= level, "never reached"
    return t[i - 1] + (level - p[i - 1]) / (p[i] - p[i - 1]) * (t[i] - t[i - 1])


def test_ls_line_fills_from_tank_at_the_large_step(fill):
    t, X, Xr = fill
    p, pr = X[:, K.X_PLS] / BAR_PA, Xr[:, K.X_PLS] / BAR_PA
    assert pr[0] < 1.0 and pr[-1] > P_LOAD_BAR - STEP_TEST_BAR  # the reference really fills from tank
    # at the end the LS line holds the load pressure as the reference does (the step test's 1 bar)
    assert abs(p[-1] - pr[-1]) < STEP_TEST_BAR
    # half the load pressure is passed within one step of the reference (a fixed step resolves a time to a step)
    half = 0.5 * P_LOAD_BAR
    t_half_ref = _crossing_s(t, pr, half)
    assert abs(_crossing_s(t, p, half) - t_half_ref) < LARGE_STEP_S
    # and the pump takes up the signal: the swash plate moves off its stand-by angle as in the reference, within a
    # lag of one step of the signal over the time the plate moves after it (T_END_S - t_half_ref)
    da, dar = X[-1, K.X_ALPHA] - X[0, K.X_ALPHA], Xr[-1, K.X_ALPHA] - Xr[0, K.X_ALPHA]
    assert dar > 0.0 and da == pytest.approx(dar, rel=LARGE_STEP_S / (T_END_S - t_half_ref))


# steps above the large one (users can choose them; 2e-3 s is the master's macro step): sizing the sub-steps from
# the step's start alone diverged at 1e-3 s (the filling node stiffens from 2576 to 7000 1/s inside the step)
@pytest.mark.parametrize("dt_s", [1.0e-3, 2.0e-3])
def test_ls_line_fills_from_tank_at_larger_steps(dt_s):
    t, X, Xr = _fill(dt_s)
    p, pr = X[:, K.X_PLS] / BAR_PA, Xr[:, K.X_PLS] / BAR_PA
    assert abs(p[-1] - pr[-1]) < STEP_TEST_BAR
    half = 0.5 * P_LOAD_BAR
    assert abs(_crossing_s(t, p, half) - _crossing_s(t, pr, half)) < dt_s
