"""Closed, adiabatic compression in the compiled kernel vs Cantera's isentropic state (independent of our
integrator): cylinder 0 is compressed from just after intake-valve closing to firing TDC with wall heat off and no
fuel. Its end temperature and pressure must match s = const of an ideal gas of the same composition (GRI-Mech 3.0
data in Cantera), and the compression work must equal the internal-energy change (first law)."""

import math

import cantera as ct  # noqa: E402  (a test dependency: pyproject [test]; never skipped)
import numpy as np
import pytest

from mobilecosim.engine import Engine, gas  # noqa: E402
from mobilecosim.engine import kernel as K  # noqa: E402
from mobilecosim.engine.kinematics import cylinder_volume  # noqa: E402


def test_adiabatic_compression_is_isentropic():
    eng = Engine.from_set()
    eng = Engine(eng.params.replace(woschni_scale_1=0.0))
    p_arr, tables = eng.kernel_args()
    q = eng.params
    st = eng.initial_state()
    psi0 = p_arr[K.P_IVC] + math.radians(1.0)
    st[K.S_THETA] = psi0
    geo = (q.bore_m, q.stroke_m, q.conrod_m, q.compression_ratio_1)
    V0 = cylinder_volume(psi0, *geo)
    T0, p0 = 330.0, 0.95e5
    R = gas.gas_constant(p_arr, K.P_TH, 0.0)
    m0 = p0 * V0 / (R * T0)
    h0, _ = gas.h_cp(p_arr, K.P_TH, 0.0, T0)
    b = K.vol_base(2)
    st[b + K.V_M], st[b + K.V_E], st[b + K.V_F], st[b + K.V_T] = m0, m0 * (h0 - R * T0), 0.0, T0
    omega = 2200 * math.pi / 30
    angle = 4 * math.pi - psi0
    acc = np.zeros(K.N_ACC)
    tr = np.zeros((800, K.N_TR))
    K._advance(st, p_arr, tables, omega, 0.0, math.radians(13.0), angle / omega, math.radians(1.0), acc, tr)
    m1 = st[b + K.V_M]
    assert m1 == m0  # valves closed: no mass crosses
    V1 = cylinder_volume(0.0, *geo)
    T1 = st[b + K.V_T]
    p1 = m1 * R * T1 / V1
    g = ct.Solution("gri30.yaml")
    Y = dict(zip(["N2", "O2", "AR", "CO2", "H2O"], gas.air_mass_fractions()))
    g.TPY = T0, p0, Y
    s0, u0 = g.entropy_mass, g.int_energy_mass
    g.SV = s0, V1 / m0
    assert T1 == pytest.approx(g.T, rel=1e-3)
    assert p1 == pytest.approx(g.P, rel=1e-3)
    # first law: the internal-energy rise equals Cantera's isentropic u2 - u1
    dE = st[b + K.V_E] - m0 * (h0 - R * T0)
    assert dE == pytest.approx(m0 * (g.int_energy_mass - u0), rel=2e-3)
