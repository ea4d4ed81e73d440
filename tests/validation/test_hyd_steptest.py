"""Fixed-step solvers against the variable-step stiff reference (scipy Radau, rtol 1e-9, exact Jacobian) on the
same circuit equations: the step test of issue 3 (+80 bar load, valve halved, -120 bar load)."""

import numpy as np
import pytest

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import run_reference, step_scenario, step_test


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


def test_error_falls_with_the_step(circ):
    cache = {}
    e1 = step_test(circ, solver="rosenbrock_euler", dt_s=1e-4, reference_cache=cache)["max_pressure_error_bar"]
    e2 = step_test(circ, solver="rosenbrock_euler", dt_s=2.5e-5, reference_cache=cache)["max_pressure_error_bar"]
    assert e2 < 0.5 * e1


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
