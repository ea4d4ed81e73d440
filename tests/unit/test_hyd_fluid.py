"""Fluid properties and the regularised orifice law, against closed forms and the reference figures."""

import math

import numpy as np
import pytest

from mobilecosim.hydraulics.fluid import Fluid, bulk_modulus, orifice

E_L, AIR, P_ATM, P_MIN = 1.5e9, 0.005, 101325.0, 2000.0


@pytest.mark.parametrize("p_bar, expected_GPa", [(5.0, 0.48), (20.0, 1.28), (100.0, 1.49)])
def test_bulk_modulus_matches_hydraulics_md_figures(p_bar, expected_GPa):
    # the mixture law's worked values (the project's note of typical parameters): E_l 1.5 GPa, 0.5 % air, n = 1
    # -> 0.48 / 1.28 / 1.49 GPa (2 digits given)
    E, _ = bulk_modulus(p_bar * 1e5, E_L, AIR, 1.0, P_ATM, P_MIN)
    assert E / 1e9 == pytest.approx(expected_GPa, abs=0.006)


def test_bulk_modulus_general_index_equals_isothermal_form_at_n1():
    # the n = 1 fast path and the general mixture law agree (n -> 1 limit)
    for p in (3e5, 2e6, 2e7):
        E1, d1 = bulk_modulus(p, E_L, AIR, 1.0, P_ATM, P_MIN)
        En, dn = bulk_modulus(p, E_L, AIR, 1.0 + 1e-9, P_ATM, P_MIN)
        assert En == pytest.approx(E1, rel=1e-7) and dn == pytest.approx(d1, rel=1e-5)


@pytest.mark.parametrize("n", [1.0, 1.4])
def test_bulk_modulus_derivative_vs_finite_difference(n):
    for p in (1e5, 1e6, 1e7, 3e7):
        h = p * 1e-6
        E, dE = bulk_modulus(p, E_L, AIR, n, P_ATM, P_MIN)
        fd = (bulk_modulus(p + h, E_L, AIR, n, P_ATM, P_MIN)[0] - bulk_modulus(p - h, E_L, AIR, n, P_ATM, P_MIN)[0]) / (
            2 * h
        )
        assert dE == pytest.approx(fd, rel=1e-5)


def test_bulk_modulus_tends_to_liquid_value_and_no_air():
    assert bulk_modulus(5e7, E_L, AIR, 1.0, P_ATM, P_MIN)[0] == pytest.approx(E_L, rel=2e-3)
    assert bulk_modulus(1e5, E_L, 0.0, 1.0, P_ATM, P_MIN) == (E_L, 0.0)


def test_orifice_turbulent_limit_and_laminar_slope():
    K, A, tr = 0.7 * math.sqrt(2 / 865.0), 1e-5, 2e4
    dp = 1.5e6
    q = orifice(K, A, dp, tr)[0]
    assert q == pytest.approx(K * A * math.sqrt(dp), rel=1e-4)  # sqrt law for dp >> dp_tr
    q_small = orifice(K, A, 1.0, tr)[0]
    assert q_small == pytest.approx(K * A * 1.0 / math.sqrt(tr), rel=1e-8)  # linear (laminar) near 0
    assert orifice(K, A, -dp, tr)[0] == pytest.approx(-q)  # odd in dp


def test_orifice_derivatives_vs_finite_difference():
    K, A, tr = 0.03, 2e-6, 2e4
    for dp in (-3e6, -1e4, 0.0, 5e3, 2e4, 1e6):
        q, dq, qa = orifice(K, A, dp, tr)
        h = 1.0
        fd = (orifice(K, A, dp + h, tr)[0] - orifice(K, A, dp - h, tr)[0]) / (2 * h)
        assert dq == pytest.approx(fd, rel=1e-6, abs=1e-18)
        assert qa * A == pytest.approx(q)


def test_fluid_set_loads_with_sources():
    f = Fluid.from_set()
    assert 860 <= f.density_kg_m3 <= 870
    assert f.dynamic_viscosity_Pa_s == pytest.approx(865 * 27e-6)
    assert all(v.strip() for v in f.params.sources.values())
    assert np.all(np.diff(f.bulk_modulus_Pa(np.array([1e5, 1e6, 1e7]))) > 0)


@pytest.mark.parametrize("n, rel", [(1.0, 1e-10), (1.4, 2e-6)])
def test_strain_potential_is_the_integral_of_the_inverse_modulus(n, rel):
    # Phi(p2) - Phi(p1) = integral dp/E(p) by scipy quad: exact (closed form) for n = 1; for n > 1 the documented
    # first-order expansion in a r, relative error below (a r)^2 ~ 2.5e-5 of a term that is < 1e-3 of Phi
    from scipy.integrate import quad

    from mobilecosim.hydraulics.fluid import strain_potential

    def inv_E(p):
        return 1.0 / bulk_modulus(p, E_L, AIR, n, P_ATM, P_MIN)[0]

    p_floor = P_MIN - P_ATM
    for p1, p2 in ((0.0, 20e5), (0.0, 280e5), (-0.95e5, 10e5), (50e5, 50.5e5), (-1.005e5, -0.999e5)):
        pts = [p_floor] if p1 < p_floor < p2 else None
        ref, _ = quad(inv_E, p1, p2, epsabs=0.0, epsrel=1e-13, limit=400, points=pts)
        got = strain_potential(p2, E_L, AIR, n, P_ATM, P_MIN) - strain_potential(p1, E_L, AIR, n, P_ATM, P_MIN)
        assert got == pytest.approx(ref, rel=rel), (p1, p2)


def test_secant_modulus_between_the_tangent_values():
    # K_s = dp / (1 - exp(-int dp/E)) from the inlet (atmosphere) lies between the tangent moduli at the two ends,
    # and with no air it is the liquid modulus (to first order in dp/E_l)
    from mobilecosim.hydraulics.fluid import strain_potential

    for p2 in (5e5, 20e5, 100e5, 280e5):
        eps = 1.0 - math.exp(
            -(strain_potential(p2, E_L, AIR, 1.0, P_ATM, P_MIN) - strain_potential(0.0, E_L, AIR, 1.0, P_ATM, P_MIN))
        )
        Ks = p2 / eps
        assert bulk_modulus(0.0, E_L, AIR, 1.0, P_ATM, P_MIN)[0] < Ks < bulk_modulus(p2, E_L, AIR, 1.0, P_ATM, P_MIN)[0]
        eps0 = 1.0 - math.exp(
            -(strain_potential(p2, E_L, 0.0, 1.0, P_ATM, P_MIN) - strain_potential(0.0, E_L, 0.0, 1.0, P_ATM, P_MIN))
        )
        assert p2 / eps0 == pytest.approx(E_L, rel=p2 / E_L)


@pytest.mark.parametrize("n", [1.0, 1.4])
def test_exp_neg_strain_potential_is_exp_of_minus_phi(n):
    # the one-logarithm form the kernel uses equals exp(-Phi) (also below the floor, and without air)
    from mobilecosim.hydraulics.fluid import exp_neg_strain_potential, strain_potential

    for air in (AIR, 0.0):
        for p in (-1.005e5, -0.99e5, 0.0, 20e5, 280e5):
            ref = math.exp(-strain_potential(p, E_L, air, n, P_ATM, P_MIN))
            assert exp_neg_strain_potential(p, E_L, air, n, P_ATM, P_MIN) == pytest.approx(ref, rel=1e-13)
