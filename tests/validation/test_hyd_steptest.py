"""Fixed-step solvers against the variable-step stiff reference (scipy Radau, exact Jacobian) on the same circuit
equations: the step test of issue 3 (+80 bar load, valve halved, -120 bar load) and the observed order of accuracy
of each fixed-step method on a smooth scenario."""

import numpy as np
import pytest

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import observed_order, run_reference, smooth_scenario, step_scenario, step_test


@pytest.fixture(scope="module")
def circ():
    return Circuit.from_sets()


def test_default_solver_default_step_within_1bar_1pct(circ):
    r = step_test(circ)
    assert r["method"] == "extrapolated" and r["dt_s"] == circ.dt_default_s
    assert r["max_pressure_error_bar"] < 1.0
    assert r["max_flow_error_pct"] < 1.0
    # the scenario really has the transients (the test would be empty otherwise)
    Xr = r["_Xr"]
    assert np.ptp(Xr[:, K.X_PL]) > 100e5 and np.ptp(r["_Ar"][:, K.AUX_Q_VALVE]) > 40 / 6e4


# issue 12: the default method with its re-steps (docs/theory/hydraulics.md) meets the step test of issue 3 up to
# 5e-4 s, the step of the real-time factor 1000 in benchmarks/hopsan_compare.py (measured 0.354 bar, 0.80 %)
LARGE_STEP_S = 5.0e-4


def test_default_solver_large_step_within_1bar_1pct(circ):
    r = step_test(circ, dt_s=LARGE_STEP_S)
    assert r["method"] == "extrapolated" and r["dt_s"] == LARGE_STEP_S
    assert r["max_pressure_error_bar"] < 1.0
    assert r["max_flow_error_pct"] < 1.0


@pytest.fixture(scope="module")
def smooth_reference(circ):
    return smooth_scenario(circ)


@pytest.mark.parametrize("method", ["rosenbrock_euler", "extrapolated", "ros2", "euler"])
def test_observed_order_of_accuracy(circ, smooth_reference, method):
    # slope of log(error) vs log(step), fitted over four halvings of the step, against the Radau reference
    # (rtol 1e-11, atol 1e-4 Pa) on the smooth scenario (every contact persists): the classical order of each
    # method (measured: LIE 0.996, extrapolated LIE 1.976, ROS2 1.942, explicit Euler 1.000; the local slopes
    # between neighbouring steps are within 0.11 of the classical order, hence the band 0.15)
    r = observed_order(circ, method, reference=smooth_reference)
    assert abs(r["observed_order"] - r["classical_order"]) < 0.15, r
    e = r["max_pressure_error_bar"]
    assert all(a > b for a, b in zip(e, e[1:])), r  # monotone in the step over the fitted range
    # the smallest error is far above the reference's own (about 3e-9 bar: rtol 1e-11 of 150 bar + 1e-4 Pa)
    assert e[-1] > 1e-7, r


def test_smooth_scenario_has_a_transient(smooth_reference):
    _, t, Xr, _ = smooth_reference
    assert np.ptp(Xr[:, K.X_PD]) > 1e5  # the delivery pressure moves by more than 1 bar


def test_paper_explicit_euler_80ns_matches_reference_short(circ):
    # the paper's method: explicit Euler at 80 ns, over the first load step only (it is slow)
    r = step_test(circ, solver="euler", t_end_s=0.07)
    assert r["dt_s"] == pytest.approx(8e-8)
    assert r["max_pressure_error_bar"] < 0.05 and r["max_flow_error_pct"] < 0.05


def test_reference_is_converged(circ):
    # the reference itself: tightening rtol by 100x changes it by far less than the tolerances we test
    sc = step_scenario(circ, t_end_s=0.1)
    t = np.arange(0, 0.1 + 1e-12, 1e-3)
    X1, _ = run_reference(circ, sc, t, rtol=1e-7)
    X2, _ = run_reference(circ, sc, t, rtol=1e-9)
    assert np.max(np.abs(X1[:, :4] - X2[:, :4])) < 0.02e5
