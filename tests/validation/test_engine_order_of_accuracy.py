"""Observed order of accuracy of the engine kernel's inner step (Heun / explicit trapezoidal rule).

One engine cycle from the same converged state is integrated with inner steps of 2, 1, 0.5 and 0.25 deg CA and
compared with a reference at 1/64 deg; the slope of log(error) against log(step) is the observed order (expected
2). The piecewise-defined parts of the model (Woschni's C1 and C2 switch at valve events and at SOI, the
latching of the Woschni reference at IVC and of the combustion constants at SOI) are placed on the step grid
here: valve events are at whole degrees, and the static SOI is chosen so that the fuel enters at 8 deg BTDC. For
events between grid points a fixed-step scheme that does not locate them has an O(h) part: with the calibrated SOI
(off the grid) the wall heat converges at order 1.4 over these steps (1.2e-4 relative at 1 deg), everything else
at about 2 (docs/theory/engine.md)."""

import math

import numpy as np
import pytest

from mobilecosim.engine import Engine
from mobilecosim.engine import kernel as K

STEPS_DEG = (2.0, 1.0, 0.5, 0.25)
REF_STEP_DEG = 1.0 / 64.0
ORDER_RANGE = (1.75, 2.6)
SOI_DYNAMIC_DEG = 8.0  # a multiple of every step from the cycle start at 0 deg
EPS_AFTER_NODE_RAD = 1e-9  # the fuel enters just after the node, so the SOI event is unambiguous


@pytest.mark.parametrize("speed", [1200.0, 2200.0])
def test_observed_order_is_two(speed):
    eng = Engine.from_set()
    p, tab = eng.kernel_args()
    omega = speed * math.pi / 30.0
    period = 4.0 * math.pi / omega
    fuel_kg = eng.full_load_fuel_mg(speed) * 1e-6
    soi = math.radians(SOI_DYNAMIC_DEG) - EPS_AFTER_NODE_RAD + omega * eng.params.injection_delay_ms * 1e-3
    st0 = eng.run_point(speed, fuel_kg * 1e6, math.degrees(soi)).state
    assert st0[K.S_THETA] == pytest.approx(0.0, abs=1e-9)  # whole cycles from firing TDC of cylinder 0

    def cycle(step_deg):
        st = st0.copy()
        acc = np.zeros(K.N_ACC)
        K.engine_advance(st, p, tab, omega, fuel_kg, soi, period, math.radians(step_deg), acc)
        return st, acc

    st_r, acc_r = cycle(REF_STEP_DEG)
    errors = []
    for h in STEPS_DEG:
        st, acc = cycle(h)
        state = max(
            abs(st[K.vol_base(v) + j] / st_r[K.vol_base(v) + j] - 1.0)
            for v in range(2 + eng.n_cylinders)
            for j in (K.V_M, K.V_E)
        )
        errors.append([state] + [abs(acc[i] / acc_r[i] - 1.0) for i in (K.A_IND_WORK, K.A_WALL_HEAT, K.A_AIR_IN)])
    errors = np.array(errors)
    for j, name in enumerate(("state (m, E of every volume)", "indicated work", "wall heat", "air mass")):
        order = np.polyfit(np.log(STEPS_DEG), np.log(errors[:, j]), 1)[0]
        assert ORDER_RANGE[0] <= order <= ORDER_RANGE[1], (name, order, errors[:, j])
