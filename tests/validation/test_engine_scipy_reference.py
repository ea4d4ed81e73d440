"""The compiled kernel's discretisation (Heun per 1 deg CA, exact volume increments, rotated sin/cos and lift phases,
extrapolated Newton starts) against an independent integration of the same continuous equations with scipy's
LSODA at rtol 1e-9: a motored single-cylinder engine with both manifolds, air filter and exhaust restriction, two
cycles at 1500 r/min from the same initial state. The reference RHS is written here in plain Python from the
continuous model (docs/theory/engine.md) and calls only the algebraic blocks (gas properties, orifice, lift,
Woschni)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mobilecosim.engine import Engine, gas
from mobilecosim.engine import kernel as K
from mobilecosim.engine.heat_transfer import woschni_h, woschni_velocity
from mobilecosim.engine.kinematics import cylinder_volume
from mobilecosim.engine.valves import valve_effective_area, valve_lift

N_RPM = 1500.0


def _gas_exchange(p, q, amb, P, psi):
    """Mass, enthalpy and burned-fraction rates of the three volumes (intake manifold 0, exhaust manifold 1,
    cylinder 2) through the air filter, exhaust restriction and both valves, plus the exhaust-manifold heat loss;
    d[10] is the air-filter mass flow. Returns (d, intake valve area, exhaust valve area)."""
    d = np.zeros(12)

    def flow(area, a, b, ia, ib):
        md, H, Fd = K._exchange(area, *a, *b, p[K.P_DP_LAM])
        for idx, sgn in ((ia, -1.0), (ib, 1.0)):
            if idx is not None:
                d[3 * idx] += sgn * md
                d[3 * idx + 1] += sgn * H
                d[3 * idx + 2] += sgn * Fd
        return md

    d[10] = flow(p[K.P_A_AF], amb, P[0], None, 0)
    flow(p[K.P_A_EX], P[1], amb, 1, None)
    d[4] -= p[K.P_UA_EM] * (P[1][1] - q.T_ambient_K)
    ai = valve_effective_area(
        valve_lift((psi - p[K.P_IVO]) % (4 * math.pi), p[K.P_IV_DUR], p[K.P_L_IV]), p[K.P_D_IV], p[K.P_CD0], p[K.P_CD25]
    )
    ae = valve_effective_area(
        valve_lift((psi - p[K.P_EVO]) % (4 * math.pi), p[K.P_EV_DUR], p[K.P_L_EV]), p[K.P_D_EV], p[K.P_CD0], p[K.P_CD25]
    )
    if ai > 0:
        flow(ai, P[0], P[2], 0, 2)
    if ae > 0:
        flow(ae, P[2], P[1], 2, 1)
    return d, ai, ae


def _reference(eng, st0, omega, t_end):
    p, _ = eng.kernel_args()
    q = eng.params
    geo = (q.bore_m, q.stroke_m, q.conrod_m, q.compression_ratio_1)
    r_a = gas.gas_constant(p, K.P_TH, 0.0)
    h_a, cp_a = gas.h_cp(p, K.P_TH, 0.0, q.T_ambient_K)
    amb = (q.p_ambient_Pa, q.T_ambient_K, r_a, cp_a / (cp_a - r_a), 0.0, h_a)
    t_guess = [300.0, 300.0, 300.0]
    a_p = math.pi / 4 * q.bore_m**2
    sp = q.stroke_m * omega / math.pi

    def props(i, m, E, F, V):
        y, u = F / m, E / m
        T, cv, R = gas.temperature_from_u(p, K.P_TH, y, u, t_guess[i])
        t_guess[i] = T
        return (m * R * T / V, T, R, (cv + R) / cv, y, u + R * T)

    def rhs(t, x):
        psi = (st0[K.S_THETA] + omega * t) % (4 * math.pi)
        V = cylinder_volume(psi, *geo)
        eps = 1e-6
        dVdt = (cylinder_volume(psi + eps, *geo) - cylinder_volume(psi - eps, *geo)) / (2 * eps) * omega
        vols = (q.intake_manifold_volume_m3, q.exhaust_manifold_volume_m3, V)
        P = [props(i, x[3 * i], x[3 * i + 1], x[3 * i + 2], vols[i]) for i in range(3)]
        d, ai, ae = _gas_exchange(p, q, amb, P, psi)
        c1 = p[K.P_WC1_GX] if (ai > 0 or ae > 0) else p[K.P_WC1_CP]
        w = woschni_velocity(c1, 0.0, sp, p[K.P_VD_CYL], P[2][0], 1.0, 1.0, 1.0, V, 1.0)  # motored: C2 term off
        hc = q.woschni_scale_1 * woschni_h(q.bore_m, P[2][0], P[2][1], w)
        T = P[2][1]
        Q = hc * (
            a_p * (T - q.T_wall_head_K)
            + a_p * q.piston_area_factor_1 * (T - q.T_wall_piston_K)
            + 4 * V / q.bore_m * (T - q.T_wall_liner_K)
        )
        d[7] -= Q + P[2][0] * dVdt
        d[9] = P[2][0] * dVdt
        d[11] = Q
        return d

    x0 = []
    for v in range(3):
        b = K.vol_base(v)
        x0 += [st0[b + K.V_M], st0[b + K.V_E], st0[b + K.V_F]]
    x0 += [0.0, 0.0, 0.0]
    atol = [1e-12, 1e-6, 1e-14] * 3 + [1e-6, 1e-12, 1e-6]
    return solve_ivp(
        rhs, (0.0, t_end), x0, method="LSODA", rtol=1e-9, atol=atol, max_step=t_end / 2880, dense_output=True
    )


def test_motored_cycle_matches_stiff_reference():
    eng = Engine(Engine.from_set().params.replace(n_cylinders_1=1))
    p, tables = eng.kernel_args()
    omega = N_RPM * math.pi / 30
    period = 4 * math.pi / omega
    st0 = eng.initial_state()
    st = st0.copy()
    acc = np.zeros(K.N_ACC)
    for _ in range(2):  # keep the second cycle's accumulators
        acc[:] = 0.0
        K.engine_advance(st, p, tables, omega, 0.0, 0.2, period, math.radians(1.0), acc)
    sol = _reference(eng, st0, omega, 2 * period)
    assert sol.status == 0
    x1, x2 = sol.sol(period), sol.sol(2 * period)
    # measured: work 1.2e-4, air 4e-5, wall heat 7.8e-4 relative (Heun at 1 deg vs LSODA at rtol 1e-9)
    assert acc[K.A_IND_WORK] == pytest.approx(x2[9] - x1[9], rel=2e-3)
    assert acc[K.A_AIR_IN] == pytest.approx(x2[10] - x1[10], rel=5e-4)
    assert acc[K.A_WALL_HEAT] == pytest.approx(x2[11] - x1[11], rel=1e-2)
    for v in range(3):  # end states of all three volumes
        b = K.vol_base(v)
        assert st[b + K.V_M] == pytest.approx(x2[3 * v], rel=5e-4)
        assert st[b + K.V_E] == pytest.approx(x2[3 * v + 1], rel=5e-4)


def test_fired_cycle_matches_stiff_reference():
    """Fired single cylinder (1500 r/min, 40 mg, static SOI 10 deg BTDC): one cycle from BDC after expansion, starting
    from the kernel's periodic state, is integrated again with LSODA. The combustion constants and the Woschni
    reference state latched by the kernel in
    that cycle are reused; the burned fuel enters through shifted states (m - m_f x_b, E - LHV m_f x_b,
    F - m_f x_b), so the reference needs no derivative of the Watson law."""
    from mobilecosim.engine.combustion import watson_fraction_raw

    eng = Engine(Engine.from_set().params.replace(n_cylinders_1=1))
    p, tables = eng.kernel_args()
    q = eng.params
    omega = N_RPM * math.pi / 30
    period = 4 * math.pi / omega
    fuel = 40e-6
    soi = math.radians(10.0)
    res = eng.run_point(N_RPM, fuel * 1e6, 10.0)
    st0 = res.state.copy()  # periodic state at firing TDC
    acc = np.zeros(K.N_ACC)
    # move the window start to BDC after expansion, so that one whole combustion lies inside the window
    K.engine_advance(st0, p, tables, omega, fuel, soi, math.pi / omega, math.radians(1.0), acc)
    st = st0.copy()
    acc[:] = 0.0
    K.engine_advance(st, p, tables, omega, fuel, soi, period, math.radians(1.0), acc)
    cb = K.cyl_base(1, 0)
    lat = st[cb : cb + K.NC]  # values latched during this cycle (IVC and SOI)
    # fuel enters the injection delay after the static timing; the combustion duration is the kernel's latched
    # Woschni-Anisits value, checked here against the closed form from the trapped equivalence ratio
    soi_dyn = soi - omega * q.injection_delay_ms * 1e-3
    soi_loc = (4 * math.pi - soi_dyn) % (4 * math.pi)
    theta0 = st0[K.S_THETA]
    geo = (q.bore_m, q.stroke_m, q.conrod_m, q.compression_ratio_1)
    phi = fuel * eng.afr_stoich / acc[K.A_AIR_TRAPPED]
    wdur = (
        math.radians(q.watson_duration_deg)
        * phi**q.watson_duration_phi_exp_1
        * (N_RPM / q.watson_duration_ref_speed_rpm) ** q.watson_duration_speed_exp_1
    )
    assert lat[K.C_DUR] == pytest.approx(wdur, rel=1e-12)

    def xb(t):
        """Normalised burned fraction of this cycle's injection at time t."""
        age = theta0 + omega * t - soi_loc
        if age < 0.0:
            return 0.0
        tp = (age - lat[K.C_TAU]) / wdur
        return min(
            1.0,
            watson_fraction_raw(tp, lat[K.C_BETA], lat[K.C_K1], q.watson_k2_1, lat[K.C_K3], lat[K.C_K4])
            / lat[K.C_XNORM],
        )

    assert theta0 == pytest.approx(math.pi)
    assert st0[cb + K.C_COMB] == 0.0  # the previous injection has burned out at the window start
    r_a = gas.gas_constant(p, K.P_TH, 0.0)
    h_a, cp_a = gas.h_cp(p, K.P_TH, 0.0, q.T_ambient_K)
    amb = (q.p_ambient_Pa, q.T_ambient_K, r_a, cp_a / (cp_a - r_a), 0.0, h_a)
    t_guess = [300.0, 300.0, 1000.0]
    a_p = math.pi / 4 * q.bore_m**2
    sp = q.stroke_m * omega / math.pi
    lhv = q.fuel_lhv_J_kg

    def props(i, m, E, F, V):
        y, u = F / m, E / m
        T, cv, R = gas.temperature_from_u(p, K.P_TH, y, u, t_guess[i])
        t_guess[i] = T
        return (m * R * T / V, T, R, (cv + R) / cv, y, u + R * T)

    def rhs(t, x):
        psi = (theta0 + omega * t) % (4 * math.pi)
        V = cylinder_volume(psi, *geo)
        eps = 1e-6
        dVdt = (cylinder_volume(psi + eps, *geo) - cylinder_volume(psi - eps, *geo)) / (2 * eps) * omega
        mb = fuel * xb(t)
        xs = x.copy()
        xs[6] += mb
        xs[7] += lhv * mb
        xs[8] += mb
        vols = (q.intake_manifold_volume_m3, q.exhaust_manifold_volume_m3, V)
        P = [props(i, xs[3 * i], xs[3 * i + 1], xs[3 * i + 2], vols[i]) for i in range(3)]
        d, ai, ae = _gas_exchange(p, q, amb, P, psi)
        combustion_phase = (psi >= soi_loc) or (psi < p[K.P_EVO])  # from SOI to EVO (SOI lies before 4 pi)
        if ai > 0 or ae > 0:
            c1, c2 = p[K.P_WC1_GX], 0.0
        else:
            c1, c2 = p[K.P_WC1_CP], (p[K.P_WC2] if combustion_phase else 0.0)
        w = woschni_velocity(
            c1,
            c2,
            sp,
            p[K.P_VD_CYL],
            P[2][0],
            lat[K.C_P_REF],
            lat[K.C_T_REF],
            lat[K.C_V_REF],
            V,
            q.motored_polytropic_exponent_1,
        )
        hc = q.woschni_scale_1 * woschni_h(q.bore_m, P[2][0], P[2][1], w)
        T = P[2][1]
        Q = hc * (
            a_p * (T - q.T_wall_head_K)
            + a_p * q.piston_area_factor_1 * (T - q.T_wall_piston_K)
            + 4 * V / q.bore_m * (T - q.T_wall_liner_K)
        )
        d[7] -= Q + P[2][0] * dVdt
        d[9] = P[2][0] * dVdt
        d[11] = Q
        return d

    x0 = []
    for v in range(3):
        b = K.vol_base(v)
        x0 += [st0[b + K.V_M], st0[b + K.V_E], st0[b + K.V_F]]
    x0 += [0.0, 0.0, 0.0]
    atol = [1e-12, 1e-6, 1e-14] * 3 + [1e-6, 1e-12, 1e-6]
    sol = solve_ivp(rhs, (0.0, period), x0, method="LSODA", rtol=1e-9, atol=atol, max_step=period / 2880)
    assert sol.status == 0
    xe = sol.y[:, -1]
    # measured: indicated work 1.3e-4, air 5.3e-5, wall heat 2.2e-4 relative
    assert acc[K.A_IND_WORK] == pytest.approx(xe[9], rel=1e-3)
    assert acc[K.A_AIR_IN] == pytest.approx(xe[10], rel=5e-4)
    assert acc[K.A_WALL_HEAT] == pytest.approx(xe[11], rel=2e-3)
