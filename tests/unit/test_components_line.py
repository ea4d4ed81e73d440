"""Line volume and hose compliance (hydraulics/components/line.py): a node filled at constant flow against the
closed form through the strain potential of the oil, the node rate's partial derivatives against central
differences, the laminar line against Hagen-Poiseuille, and two volumes equalising through a line (exponential in
closed form for air-free oil) integrated by scipy's Radau and a fixed-step implicit Euler."""

import math

import numpy as np
import pytest
from component_rig import central_differences, implicit_euler, stiff_reference
from numba import njit

from mobilecosim.hydraulics.components.line import N_LN, LineParams, line_flow, node_pressure_rate
from mobilecosim.hydraulics.fluid import bulk_modulus, strain_potential
from mobilecosim.params.schema import load_set

MU = 865.0 * 2.7e-5  # iso_vg46_50C dynamic viscosity
FLUID = (1.5e9, 0.005, 1.0, 101325.0, 2000.0)  # iso_vg46_50C: E_l, air, n, p_atm, p_abs_min
BAR = 1e5


@njit
def _rate(q, V, c, p):
    E, dE = bulk_modulus(p, 1.5e9, 0.005, 1.0, 101325.0, 2000.0)
    return node_pressure_rate(q, V, c, E, dE)


def test_shipped_hose_and_hagen_poiseuille():
    ln = load_set(LineParams, "hose_12mm_2m")
    w = ln.pack(MU)
    assert w.shape == (N_LN,)
    d, L = 0.0127, 2.0
    assert w[0] == pytest.approx(math.pi * d * d / 4 * L, rel=1e-14)
    assert w[1] == pytest.approx(w[0] / ln.wall_modulus_Pa, rel=1e-14)
    q, g = line_flow(w, 0, 3e5, 1e5)
    assert q == pytest.approx(math.pi * d**4 * 2e5 / (128 * MU * L), rel=1e-14) and g == pytest.approx(q / 2e5)


@pytest.mark.parametrize("p", [-0.5 * BAR, 2 * BAR, 50 * BAR, 300 * BAR])
def test_node_rate_partials(p):
    args = (3e-4, 2e-3, 1e-12, p)
    r = np.array(_rate(*args))
    assert r[1] == pytest.approx(central_differences(_rate, args, 0, 1e-9)[0], rel=1e-8)
    assert r[2] == pytest.approx(central_differences(_rate, args, 3, 1.0)[0], rel=1e-5)
    assert r[3] == pytest.approx(central_differences(_rate, args, 1, 1e-9)[0], rel=1e-6)


def test_hose_filled_at_constant_flow_matches_the_strain_potential():
    """A hose (2.53e-4 m^3, wall modulus 2e9 Pa) filled at 5 l/min from 0 bar: integrating (V/E(p) + C_w) dp =
    q dt gives V (Phi(p) - Phi(0)) + C_w p = q t exactly (Phi: the oil's strain potential, exact for the
    isothermal air of the shipped fluid). Radau at rtol 1e-10 against it (tolerance 1e-7 relative), and implicit
    Euler converging at first order."""
    ln = load_set(LineParams, "hose_12mm_2m")
    w = ln.pack(MU)
    V, C = w[0], w[1]
    q = 5.0 / 60000.0

    def fj(x):
        r = _rate(q, V, C, x[0])
        return np.array([r[0]]), np.array([[r[2]]])

    t_end = 0.05
    t1, X1, _ = implicit_euler(fj, [0.0], t_end, 1e-4, [1e7])
    _, X2, _ = implicit_euler(fj, [0.0], t_end, 5e-5, [1e7])
    ref = stiff_reference(lambda x: fj(x)[0], [0.0], t_end, t1, atol=np.array([1e-3]))
    phi0 = strain_potential(0.0, *FLUID)
    closed = np.array([V * (strain_potential(p, *FLUID) - phi0) + C * p for p in ref[:, 0]])
    assert np.allclose(closed, q * t1, rtol=1e-7, atol=1e-16)
    e1 = np.max(np.abs(X1[:, 0] - ref[:, 0]))
    e2 = np.max(np.abs(X2[::2, 0] - ref[:, 0]))
    assert 0.4 < e2 / e1 < 0.6, (e1, e2)
    # the wall compliance halves the stiffness of air-free oil at 1.5e9 Pa: the hose is softer than the oil alone
    E_hi, _ = bulk_modulus(300 * BAR, *FLUID)
    print(
        f"hose at {ref[-1, 0] / BAR:.2f} bar after {t_end} s; effective bulk modulus at 300 bar "
        f"{1 / (1 / E_hi + 1 / ln.wall_modulus_Pa) / 1e9:.3f} GPa (oil alone {E_hi / 1e9:.3f} GPa)"
    )


def test_two_volumes_equalise_through_a_line():
    """Air-free oil (E constant): two hoses at 200 and 50 bar joined by a laminar line equalise exponentially,
    dp(t) = dp0 exp(-G (1/C_1 + 1/C_2) t), C_i = V_i/E + C_w,i, towards the capacity-weighted mean. Radau and
    implicit Euler at h, h/2 against the closed form (Radau 1e-8 relative; implicit Euler first order)."""
    E = 1.5e9
    h1 = LineParams.from_values(dict(inner_diameter_m=0.0127, length_m=2.0, wall_modulus_Pa=2e9)).pack(MU)
    h2 = LineParams.from_values(dict(inner_diameter_m=0.02, length_m=1.0, wall_modulus_Pa=1e11)).pack(MU)
    link = LineParams.from_values(dict(inner_diameter_m=0.004, length_m=1.0, wall_modulus_Pa=1e11)).pack(MU)
    C1 = h1[0] / E + h1[1]
    C2 = h2[0] / E + h2[1]

    def fj(x):
        q, g = line_flow(link, 0, x[0], x[1])
        r1 = node_pressure_rate(-q, h1[0], h1[1], E, 0.0)
        r2 = node_pressure_rate(q, h2[0], h2[1], E, 0.0)
        return np.array([r1[0], r2[0]]), np.array([[-r1[1] * g, r1[1] * g], [r2[1] * g, -r2[1] * g]])

    lam = link[2] * (1 / C1 + 1 / C2)
    t_end = 3.0 / lam
    x0 = [200 * BAR, 50 * BAR]
    h = t_end / 400
    t1, X1, _ = implicit_euler(fj, x0, t_end, h, [1e7, 1e7])
    _, X2, _ = implicit_euler(fj, x0, t_end, h / 2, [1e7, 1e7])
    ref = stiff_reference(lambda x: fj(x)[0], x0, t_end, t1, atol=np.array([1e-3, 1e-3]))
    dp = 150 * BAR * np.exp(-lam * t1)
    mean = (C1 * x0[0] + C2 * x0[1]) / (C1 + C2)
    assert np.allclose(ref[:, 0] - ref[:, 1], dp, rtol=1e-8, atol=1e-3)
    assert np.allclose(C1 * ref[:, 0] + C2 * ref[:, 1], (C1 + C2) * mean, rtol=1e-10)  # volume conserved
    e1 = np.max(np.abs((X1[:, 0] - X1[:, 1]) - dp))
    e2 = np.max(np.abs((X2[::2, 0] - X2[::2, 1]) - dp))
    assert 0.4 < e2 / e1 < 0.6, (e1, e2)
