"""Cycle integrals of the engine kernel checked against what they are made of.

* Energy and mass of one cycle from a converged state: the volumes' sensible energy and mass change by exactly the
  accumulated fuel energy, indicated work, wall and manifold heat and boundary enthalpy (mass: air in, fuel burned,
  exhaust out). The discrete scheme updates the states and the accumulators with the same flux values, so this is
  exact by construction and asserted at round-off (1e-10 of the fuel energy; measured 1e-15).
* Indicated work against an independent quadrature of the recorded crank-angle trace: the trapezoid rule in V over
  the node pressures of cylinder 0 (the states at the step boundaries, not the Heun stage pressures the kernel uses),
  times the number of cylinders. The two quadratures differ by O(dtheta^2): measured 3.7e-5 at 1 deg, 9e-6 at
  0.5 deg; asserted below 2e-4 and 5e-5 (the margin of 5 covers the other speeds and loads).
* The pumping work accumulator (gas-exchange strokes, BDC-TDC-BDC) against the same quadrature over 180..540 deg.
"""

import math

import numpy as np
import pytest

from mobilecosim.engine import Engine
from mobilecosim.engine import kernel as K

ROUNDOFF_TOL = 1e-10
QUAD_TOL = {1.0: 2e-4, 0.5: 5e-5}


def _one_cycle(eng, speed, fuel_mg, ca_step_deg, trace=False):
    r = eng.run_point(speed, fuel_mg, ca_step_deg=ca_step_deg, rel_tol=1e-9)
    p, tab = eng.kernel_args()
    st = r.state.copy()
    omega = speed * math.pi / 30.0
    acc = np.zeros(K.N_ACC)
    n = int(round(720.0 / ca_step_deg))
    tr = np.zeros((n if trace else 0, K.N_TR))
    K._advance(
        st,
        p,
        tab,
        omega,
        fuel_mg * 1e-6,
        math.radians(r.soi_deg_btdc),
        4 * math.pi / omega,
        math.radians(ca_step_deg),
        acc,
        tr,
    )
    return r.state, st, acc, tr


def _stored(eng, st):
    e = m = 0.0
    for v in range(2 + eng.n_cylinders):
        b = K.vol_base(v)
        e += st[b + K.V_E]
        m += st[b + K.V_M]
    return e, m


@pytest.mark.parametrize("speed, load", [(1000.0, 1.0), (1400.0, 1.0), (2200.0, 1.0), (2200.0, 0.3), (1500.0, 0.0)])
def test_energy_and_mass_of_a_cycle_close_at_round_off(speed, load):
    eng = Engine.from_set()
    st0, st1, acc, _ = _one_cycle(eng, speed, load * eng.full_load_fuel_mg(speed), 1.0)
    (e0, m0), (e1, m1) = _stored(eng, st0), _stored(eng, st1)
    rhs = acc[K.A_FUEL_ENERGY] - acc[K.A_IND_WORK] - acc[K.A_WALL_HEAT] - acc[K.A_MAN_HEAT] - acc[K.A_EXH_ENTH]
    scale = max(acc[K.A_FUEL_ENERGY], abs(acc[K.A_WALL_HEAT]), abs(acc[K.A_IND_WORK]))
    assert abs((e1 - e0) - rhs) < ROUNDOFF_TOL * scale
    m_rhs = acc[K.A_AIR_IN] + acc[K.A_FUEL_BURNED] - acc[K.A_EXH_OUT]
    assert abs((m1 - m0) - m_rhs) < ROUNDOFF_TOL * acc[K.A_AIR_IN]
    assert acc[K.A_FRIC_WORK] > 0 and acc[K.A_PUMP_WORK] < 0
    if load > 0:
        # fuel energy = injected fuel x LHV (all of it burns within the cycle at steady state, to convergence)
        assert acc[K.A_FUEL_ENERGY] == pytest.approx(eng.params.fuel_lhv_J_kg * acc[K.A_FUEL_INJ], rel=1e-6)
        assert acc[K.A_WALL_HEAT] > 0 and acc[K.A_EXH_ENTH] > 0
    else:
        # motored: the walls (420-550 K) are hotter than the gas for most of the cycle, heat flows into the gas
        assert acc[K.A_WALL_HEAT] < 0 and acc[K.A_IND_WORK] < 0


@pytest.mark.parametrize("ca_step", [1.0, 0.5])
@pytest.mark.parametrize("speed, load", [(1200.0, 1.0), (2200.0, 1.0), (2200.0, 0.4)])
def test_indicated_and_pumping_work_against_the_pv_trace(speed, load, ca_step):
    eng = Engine.from_set()
    _, _, acc, tr = _one_cycle(eng, speed, load * eng.full_load_fuel_mg(speed), ca_step, trace=True)
    p0 = tr[:, K.TR_P0]  # pressure at the start of each step (node value)
    p1 = np.roll(p0, -1)  # ... at its end (start of the next step; periodic cycle)
    v1 = tr[:, K.TR_V]
    v0 = np.roll(v1, 1)
    dw = 0.5 * (p0 + p1) * (v1 - v0)
    n_cyl = eng.n_cylinders
    assert n_cyl * dw.sum() == pytest.approx(acc[K.A_IND_WORK], rel=QUAD_TOL[ca_step])
    start = np.degrees(tr[:, K.TR_ANGLE]) - ca_step  # step-start angle of cylinder 0
    gx = (start % 720.0 >= 180.0 - 1e-6) & (start % 720.0 < 540.0 - 1e-6)
    w_gx = n_cyl * dw[gx].sum()
    # the pumping loop is small (a few % of the work): compare on the scale of the indicated work
    assert abs(w_gx - acc[K.A_PUMP_WORK]) < QUAD_TOL[ca_step] * abs(acc[K.A_IND_WORK])
    assert acc[K.A_PUMP_WORK] < 0.0
