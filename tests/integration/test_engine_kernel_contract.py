"""The compiled kernel as the co-simulation master uses it (docs/architecture.md): called from another @njit loop
with 2 ms outer steps, fuel and SOI from the compiled table helpers. Its mean torque must agree with the
cycle-resolved operating point of Engine.run_point, and its accumulators must close the energy and mass balance."""

import math

import numpy as np
import pytest
from numba import njit

from mobilecosim.engine import Engine
from mobilecosim.engine import kernel as K
from mobilecosim.engine.combustion import combustion_efficiency


@njit
def _master_loop(state, p, tables, omega, n_steps, dt, dth, acc):
    fuel = K.full_load_fuel_kg(tables, omega)
    soi = K.soi_rad(tables, omega)
    tsum = 0.0
    for _ in range(n_steps):
        tsum += K.engine_advance(state, p, tables, omega, fuel, soi, dt, dth, acc)
    return tsum / n_steps


def test_njit_master_loop_matches_run_point():
    eng = Engine.from_set()
    p, tables = eng.kernel_args()
    n_rpm = 2200.0
    omega = n_rpm * math.pi / 30.0
    ref = eng.run_point(n_rpm, eng.full_load_fuel_mg(n_rpm))
    st = eng.initial_state()
    acc = np.zeros(K.N_ACC)
    steps = 300  # 0.6 s = exactly 11 engine cycles at 2200 r/min
    _master_loop(st, p, tables, omega, steps, 2e-3, math.radians(1.0), acc)  # warm-up
    acc[:] = 0.0
    t_mean = _master_loop(st, p, tables, omega, steps, 2e-3, math.radians(1.0), acc)
    assert acc[K.A_STATUS] == 0.0
    assert acc[K.A_TIME] == pytest.approx(0.6)
    assert t_mean == pytest.approx(ref.torque_Nm, rel=2e-3)
    # accumulators: brake work = indicated - friction; mean torque = brake work / angle
    assert acc[K.A_BRAKE_WORK] == pytest.approx(acc[K.A_IND_WORK] - acc[K.A_FRIC_WORK], rel=1e-12)
    assert t_mean == pytest.approx(acc[K.A_BRAKE_WORK] / (omega * 0.6), rel=1e-9)
    # 11 cycles x 4 cylinders x the table fuel were injected
    assert acc[K.A_FUEL_INJ] == pytest.approx(44 * K.full_load_fuel_kg(tables, omega), rel=1e-12)
    e_in = acc[K.A_FUEL_ENERGY]
    e_out = acc[K.A_IND_WORK] + acc[K.A_WALL_HEAT] + acc[K.A_MAN_HEAT] + acc[K.A_EXH_ENTH]
    assert abs(e_in - e_out) < 0.01 * e_in
    m_in = acc[K.A_AIR_IN] + acc[K.A_FUEL_BURNED]
    assert abs(m_in - acc[K.A_EXH_OUT]) < 1e-3 * m_in


def test_table_helpers_interpolate_and_clamp():
    eng = Engine.from_set()
    _, tables = eng.kernel_args()
    q = eng.params
    rpm = math.pi / 30
    for n, f, s in zip(q.table_speed_rpm, q.full_load_fuel_mg_per_cycle, q.mbt_soi_deg_btdc):
        assert K.full_load_fuel_kg(tables, n * rpm) == pytest.approx(f * 1e-6, rel=1e-12)
        assert K.soi_rad(tables, n * rpm) == pytest.approx(math.radians(s), rel=1e-12)
    mid = 0.5 * (q.table_speed_rpm[0] + q.table_speed_rpm[1])
    assert K.full_load_fuel_kg(tables, mid * rpm) == pytest.approx(
        0.5e-6 * (q.full_load_fuel_mg_per_cycle[0] + q.full_load_fuel_mg_per_cycle[1]), rel=1e-12
    )
    assert K.full_load_fuel_kg(tables, 1.0) == pytest.approx(q.full_load_fuel_mg_per_cycle[0] * 1e-6)
    assert K.soi_rad(tables, 1e4) == pytest.approx(math.radians(q.mbt_soi_deg_btdc[-1]))


def test_zero_speed_is_a_no_op():
    eng = Engine.from_set()
    p, tables = eng.kernel_args()
    st = eng.initial_state()
    st0 = st.copy()
    acc = np.zeros(K.N_ACC)
    assert K.engine_advance(st, p, tables, 0.0, 4e-5, 0.2, 2e-3, 0.0175, acc) == 0.0
    assert np.array_equal(st, st0)


def test_unphysical_state_sets_status_and_never_returns_nan():
    eng = Engine.from_set()
    p, tables = eng.kernel_args()
    st = eng.initial_state()
    st[K.vol_base(2) + K.V_E] = -1.0e6  # internal energy of cylinder 0 far below any valid temperature
    acc = np.zeros(K.N_ACC)
    tq = K.engine_advance(st, p, tables, 230.0, 4e-5, 0.2, 2e-3, math.radians(1.0), acc)
    assert tq == 0.0 and int(acc[K.A_STATUS]) & K.STATUS_BAD_STATE
    assert np.all(np.isfinite(st))


@njit
def _ramp(state, p, tables, n_steps, dt, dth, acc, w0, w1):
    tq = np.empty(n_steps)
    for i in range(n_steps):
        omega = w0 + (w1 - w0) * i / (n_steps - 1)
        fuel = K.full_load_fuel_kg(tables, omega) * (0.3 + 0.7 * (i % 200) / 199.0)
        tq[i] = K.engine_advance(state, p, tables, omega, fuel, K.soi_rad(tables, omega), dt, dth, acc)
    return tq


def test_speed_and_fuel_changing_every_outer_step():
    """Transient use by the master: speed ramps 900 -> 2500 r/min in 2 s while the fuel saw-tooths between 30 and
    100 % of full load; the kernel stays valid and the energy balance over the run still closes."""
    eng = Engine.from_set()
    p, tables = eng.kernel_args()
    st = eng.initial_state()
    acc = np.zeros(K.N_ACC)
    rpm = math.pi / 30
    tq = _ramp(st, p, tables, 1000, 2e-3, math.radians(1.0), acc, 900 * rpm, 2500 * rpm)
    assert acc[K.A_STATUS] == 0.0
    assert np.all(np.isfinite(tq)) and np.all(np.isfinite(st))
    assert 0.0 < tq[200:].mean() < 260.0
    e_in = acc[K.A_FUEL_ENERGY]
    e_out = acc[K.A_IND_WORK] + acc[K.A_WALL_HEAT] + acc[K.A_MAN_HEAT] + acc[K.A_EXH_ENTH]
    # stored energy of the engine changes between start (ambient) and end (hot): bounded by a few cycles' worth
    u = [st[K.vol_base(v) + K.V_E] for v in range(6)]
    assert (
        abs(e_in - e_out - (sum(u) - sum(eng.initial_state()[K.vol_base(v) + K.V_E] for v in range(6)))) < 1e-6 * e_in
    )


def test_injection_delay_is_a_time_shift_of_the_static_timing():
    """With an injection delay d the kernel injects at the static timing minus omega d: a run with d = 0.4 ms and
    static SOI s equals a run with d = 0 and SOI s - omega d, at 1300 and 2300 r/min (the delay grows in degrees
    with speed)."""
    base = Engine.from_set()
    zero = Engine(base.params.replace(injection_delay_ms=0.0))
    d_s = base.params.injection_delay_ms * 1e-3
    for n in (1300.0, 2300.0):
        omega = n * math.pi / 30.0
        a = base.run_point(n, 35.0, 12.0)
        b = zero.run_point(n, 35.0, 12.0 - math.degrees(omega * d_s))
        assert a.torque_Nm == pytest.approx(b.torque_Nm, rel=1e-9)
        assert a.pmax_bar == pytest.approx(b.pmax_bar, rel=1e-9)
        assert a.soi_dynamic_deg_btdc == pytest.approx(12.0 - math.degrees(omega * d_s), rel=1e-12)


def test_smoke_limit_loss_releases_eta_c_of_the_fuel_and_the_balance_still_closes():
    """With a smoke-limit loss (scale 0.3) the heat released over 11 steady cycles at full load is eta_c(phi) of the
    chemical energy of the fuel burned, phi from the kernel's own trapped-air and fuel accumulators (every cylinder
    at the same steady phi; 1e-6: the cycle-to-cycle change of phi left by the warm-up), and the energy balance
    of the accumulators with the change of the stored energy closes at round-off (1e-6 of the fuel energy, as in
    the transient test above): the unreleased part is never counted as heat."""
    eng = Engine(Engine.from_set().params.replace(smoke_loss_scale_1=0.3))
    p, tables = eng.kernel_args()
    n_rpm = 2200.0
    omega = n_rpm * math.pi / 30.0
    st = eng.initial_state()
    acc = np.zeros(K.N_ACC)
    steps = 300  # 0.6 s = exactly 11 engine cycles at 2200 r/min
    _master_loop(st, p, tables, omega, 3 * steps, 2e-3, math.radians(1.0), acc)  # warm-up
    acc[:] = 0.0
    st0 = st.copy()
    _master_loop(st, p, tables, omega, steps, 2e-3, math.radians(1.0), acc)
    assert acc[K.A_STATUS] == 0.0
    phi = acc[K.A_FUEL_INJ] * -p[K.P_NU_O2] / (p[K.P_YO2_AIR] * acc[K.A_AIR_TRAPPED])
    eta = combustion_efficiency(phi, 0.3)
    assert 0.9 < eta < 0.99
    assert acc[K.A_FUEL_ENERGY] / (eng.params.fuel_lhv_J_kg * acc[K.A_FUEL_BURNED]) == pytest.approx(eta, rel=1e-6)
    e_in = acc[K.A_FUEL_ENERGY]
    e_out = acc[K.A_IND_WORK] + acc[K.A_WALL_HEAT] + acc[K.A_MAN_HEAT] + acc[K.A_EXH_ENTH]
    du = sum(st[K.vol_base(v) + K.V_E] - st0[K.vol_base(v) + K.V_E] for v in range(6))
    assert abs(e_in - e_out - du) < 1e-6 * e_in
