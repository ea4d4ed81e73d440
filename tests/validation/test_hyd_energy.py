"""Hydraulic energies of the circuit kernel against the recorded pressures and flows.

The kernel accumulates energies with the trapezoidal rule over the steps of a call (docs/theory/hydraulics.md).
Recomputing the same sums from the states and outputs recorded at every step of a transient must give the
accumulators to rounding: the same per-step products summed in another order, 400 terms of one sign, n eps = 400 x
1.1e-16 = 4.4e-14 relative at most (measured 1.3e-16 to 1.3e-15): asserted at 1e-12 (issue 20; it was 1e-9). The
balances exact by construction hold to rounding too."""

import numpy as np
import pytest

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import step_scenario

T_S = 0.1  # transient: the step test's +80 bar load step applied at t = 0, inputs constant after
RESUM_REL = 1e-12  # the same sums in another order (module docstring)


@pytest.fixture(scope="module")
def record():
    c = Circuit.from_sets()
    sc = step_scenario(c, t_end_s=0.06)
    u = sc.u_rows[1]  # back pressure +80 bar from the start
    dt = c.dt_default_s
    n = int(round(T_S / dt))
    t, X, A, acc = c.run_schedule(sc.x0, sc.omega_rad_s, u[None, :], np.array([n]), dt, 1)
    return c, sc.omega_rad_s, dt, X, A, acc


def test_accumulated_energies_are_the_integrals_of_the_record(record):
    c, w, dt, X, A, acc = record
    p_in = c.pump.p_inlet_Pa
    assert np.ptp(X[:, K.X_PL]) > 50e5 and np.ptp(X[:, K.X_PD]) > 50e5  # a transient, not a resting state

    def trap(y):  # run_schedule at stride 1: one call (one trapezoid) a step
        return dt * float(np.sum(0.5 * (y[1:] + y[:-1])))

    pd, pl = X[:, K.X_PD], X[:, K.X_PL]
    W_hyd = trap((pd - p_in) * A[:, K.AUX_Q_PUMP])
    W_load = trap(pl * A[:, K.AUX_Q_VALVE])
    W_valve = trap((pd - pl) * A[:, K.AUX_Q_VALVE])
    W_pilot = trap((pd - p_in) * A[:, K.AUX_Q_PILOT])
    W_shaft = trap(A[:, K.AUX_TORQUE]) * w
    assert acc[K.ACC_W_HYD] == pytest.approx(W_hyd, rel=RESUM_REL)
    assert acc[K.ACC_W_LOAD] == pytest.approx(W_load, rel=RESUM_REL)
    assert acc[K.ACC_W_VALVE] == pytest.approx(W_valve, rel=RESUM_REL)
    assert acc[K.ACC_W_PILOT] == pytest.approx(W_pilot, rel=RESUM_REL)
    assert acc[K.ACC_W_SHAFT] == pytest.approx(W_shaft, rel=RESUM_REL)
    assert acc[K.ACC_V_PUMP] == pytest.approx(trap(A[:, K.AUX_Q_PUMP]), rel=RESUM_REL)
    assert acc[K.ACC_V_VALVE] == pytest.approx(trap(A[:, K.AUX_Q_VALVE]), rel=RESUM_REL)
    # exact by construction: pump loss is shaft minus hydraulic work
    assert acc[K.ACC_W_PUMP_LOSS] == pytest.approx(acc[K.ACC_W_SHAFT] - acc[K.ACC_W_HYD], rel=1e-12)
