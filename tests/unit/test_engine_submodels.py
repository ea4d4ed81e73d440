"""Engine sub-models against closed forms and the figures quoted in correlations.md / Heywood (1988)."""

import math

import numpy as np
import pytest

from mobilecosim.engine.combustion import (
    combustion_efficiency,
    ignition_delay_deg,
    watson_constants,
    watson_fraction_raw,
)
from mobilecosim.engine.heat_transfer import woschni_h, woschni_velocity
from mobilecosim.engine.kernel import _exchange
from mobilecosim.engine.kinematics import cylinder_volume
from mobilecosim.engine.valves import orifice_mass_flow, valve_effective_area, valve_lift

B, S, L, RC = 0.098, 0.110, 0.1925, 18.5


def test_slider_crank_volume_end_points_and_displacement():
    vd = math.pi / 4 * B**2 * S
    vc = vd / (RC - 1)
    assert cylinder_volume(0.0, B, S, L, RC) == pytest.approx(vc, rel=1e-12)
    assert cylinder_volume(math.pi, B, S, L, RC) == pytest.approx(vc + vd, rel=1e-12)
    assert cylinder_volume(4 * math.pi, B, S, L, RC) == pytest.approx(vc, rel=1e-12)
    # Table 1: 3319 cm3 for 4 cylinders
    assert 4 * vd * 1e6 == pytest.approx(3319, rel=1e-3)
    # long-rod expansion: x = a (1 - cos theta) + a^2 sin^2(theta) / (2 l) + O(a^4 / l^3)
    th, rod, a = 1.0, 10.0, S / 2
    x = a * (1 - math.cos(th)) + a**2 * math.sin(th) ** 2 / (2 * rod)
    assert cylinder_volume(th, B, S, rod, RC) == pytest.approx(vc + math.pi / 4 * B**2 * x, rel=1e-7)  # next: 2e-8


def test_orifice_choked_and_incompressible_limits():
    g, R, T, p0, A = 1.4, 287.0, 300.0, 2.0e5, 1e-4
    crit = (2 / (g + 1)) ** (g / (g - 1))
    choked = A * p0 / math.sqrt(R * T) * math.sqrt(g) * (2 / (g + 1)) ** ((g + 1) / (2 * (g - 1)))
    assert orifice_mass_flow(A, p0, T, R, g, 0.3 * p0, 100.0) == pytest.approx(choked, rel=1e-12)
    assert orifice_mass_flow(A, p0, T, R, g, 0.999 * crit * p0, 100.0) == pytest.approx(choked, rel=1e-3)
    # small pressure drop (above dp_lam): incompressible Bernoulli with a small expansion correction
    dp = 1000.0
    rho = p0 / (R * T)
    md = orifice_mass_flow(A, p0, T, R, g, p0 - dp, 100.0)
    assert md == pytest.approx(A * math.sqrt(2 * rho * dp), rel=5e-3)
    # laminar regularisation: linear below dp_lam and continuous at it
    lam = 500.0
    at = orifice_mass_flow(A, p0, T, R, g, p0 - lam, lam)
    assert orifice_mass_flow(A, p0, T, R, g, p0 - lam * (1 + 1e-9), lam) == pytest.approx(at, rel=1e-6)
    assert orifice_mass_flow(A, p0, T, R, g, p0 - lam / 4, lam) == pytest.approx(at / 4, rel=1e-12)
    assert orifice_mass_flow(A, p0, T, R, g, p0, lam) == 0.0


def test_exchange_reverses_with_pressure_and_carries_upstream_state():
    a = (1.2e5, 300.0, 287.0, 1.4, 0.0, 1.0e3)
    b = (1.0e5, 800.0, 290.0, 1.33, 0.05, 6.0e5)
    md, H, F = _exchange(1e-4, *a, *b, 100.0)
    assert md > 0 and H == pytest.approx(md * a[5]) and F == 0.0
    md2, H2, F2 = _exchange(1e-4, *b, *a, 100.0)
    assert md2 == pytest.approx(-md) and H2 == pytest.approx(-md * a[5])


def test_valve_lift_and_area():
    dur = math.radians(235.0)
    assert valve_lift(0.0, dur, 0.01) == 0.0
    assert valve_lift(dur / 2, dur, 0.01) == pytest.approx(0.01)
    assert valve_lift(dur * 1.01, dur, 0.01) == 0.0
    D = 0.04
    assert valve_effective_area(0.25 * D, D, 0.68, 0.50) == pytest.approx(0.50 * math.pi * D * 0.25 * D)


def test_hardenberg_hase_product_form():
    # correlations.md: 40 bar, 850 K, 2200 r/min -> about 4 deg CA with the product of the factors
    sp = 2 * S * 2200 / 60
    tau = ignition_delay_deg(40e5, 850.0, sp, 48.0)
    assert 3.5 < tau < 4.5
    # hotter and denser charge ignites faster
    assert ignition_delay_deg(60e5, 950.0, sp, 48.0) < tau
    assert ignition_delay_deg(40e5, 850.0, sp, 55.0) < tau


def test_watson_fraction_shape():
    beta, k1, k3, k4 = watson_constants(0.4, 0.7, 2200.0, 0.926, 0.37, 0.26, 1.25e-8, 2.4, 14.2, 0.644, 0.79, 0.25)
    assert 0.0 <= beta <= 1.0
    assert k3 == pytest.approx(14.2 / 0.7**0.644)
    assert k4 == pytest.approx(0.79 * k3**0.25)
    tp = np.linspace(0, 1, 201)
    xb = np.array([watson_fraction_raw(t, beta, k1, 5000.0, k3, k4) for t in tp])
    assert xb[0] == 0.0 and np.all(np.diff(xb) >= 0)
    assert xb[-1] == pytest.approx(1.0, abs=1e-6)
    # beta clamps to [0, 1]
    assert watson_constants(0.05, 1.0, 2200.0, 0.926, 0.37, 0.26, 1.25e-8, 2.4, 14.2, 0.644, 0.79, 0.25)[0] == 0.0
    # long delay at low load -> large premixed fraction: 1 - 0.926 * 0.3^0.37 / 2^0.26
    b2 = watson_constants(2.0, 0.3, 1000.0, 0.926, 0.37, 0.26, 1.25e-8, 2.4, 14.2, 0.644, 0.79, 0.25)[0]
    assert b2 == pytest.approx(1 - 0.926 * 0.3**0.37 / 2.0**0.26)


def test_woschni_closed_form():
    # h = 3.26 B^-0.2 p_kPa^0.8 T^-0.55 w^0.8
    h = woschni_h(0.1, 50e5, 1200.0, 20.0)
    assert h == pytest.approx(3.26 * 0.1**-0.2 * 5000**0.8 * 1200**-0.55 * 20**0.8, rel=1e-12)
    # motored: w = C1 Sp exactly when p = p_mot
    w = woschni_velocity(2.28, 3.24e-3, 8.0, 8e-4, 1e5 * 2**1.33, 1e5, 330.0, 8e-4, 4e-4, 1.33)
    assert w == pytest.approx(2.28 * 8.0, rel=1e-9)


def test_woschni_anisits_burn_duration():
    """dtheta = dtheta_ref phi^0.6 (n/n_ref)^0.5 (Woschni & Anisits 1974): the reference at phi = 1, n = n_ref; a
    richer or faster cycle burns longer in crank degrees."""
    from mobilecosim.engine.combustion import burn_duration

    assert burn_duration(2.5, 1.0, 1.0, 0.6, 0.5) == pytest.approx(2.5, rel=1e-15)
    assert burn_duration(2.5, 0.7, 1200.0 / 2200.0, 0.6, 0.5) == pytest.approx(
        2.5 * 0.7**0.6 * (1200.0 / 2200.0) ** 0.5, rel=1e-14
    )
    assert burn_duration(2.5, 0.8, 1.0, 0.6, 0.5) / burn_duration(2.5, 0.6, 1.0, 0.6, 0.5) == pytest.approx(
        (0.8 / 0.6) ** 0.6, rel=1e-14
    )


def test_woschni_swirl_term_in_the_packed_c1():
    """Woschni 1967: C1 = 6.18 + 0.417 c_u/c_m (gas exchange), 2.28 + 0.308 c_u/c_m (closed), c_u = pi B n_D with
    the paddle-wheel speed n_D = R_s n and c_m = 2 S n."""
    from mobilecosim.engine import Engine
    from mobilecosim.engine import kernel as K

    eng = Engine.from_set()
    q = eng.params
    cu_cm = math.pi * q.bore_m * q.swirl_ratio_1 * 1.0 / (2.0 * q.stroke_m * 1.0)  # n = 1 rev/s, any n cancels
    p, _ = eng.kernel_args()
    assert p[K.P_WC1_GX] == pytest.approx(6.18 + 0.417 * cu_cm, rel=1e-12)
    assert p[K.P_WC1_CP] == pytest.approx(2.28 + 0.308 * cu_cm, rel=1e-12)
    p0, _ = Engine(q.replace(swirl_ratio_1=0.0)).kernel_args()
    assert (p0[K.P_WC1_GX], p0[K.P_WC1_CP]) == (6.18, 2.28)


def test_smoke_limit_combustion_efficiency_blair_values_and_scale():
    """Blair's (1996) stated CI values: eta_lambda = 1 at lambda >= 2 and 0.83 at lambda 1.25 (the cubic reproduces
    them to its printed digits, 0.005); the scale s multiplies the loss; s = 0 is exactly complete combustion; the
    sensitivity range's upper end s = 0.216 is Heywood's typical Diesel 98 % at lambda 1.4 (to the 3 digits of s)."""
    for lam in (2.0, 2.5, 4.0, 10.0):
        assert combustion_efficiency(1.0 / lam, 1.0) == pytest.approx(1.0, abs=1e-12)
    assert combustion_efficiency(1.0 / 1.25, 1.0) == pytest.approx(0.83, abs=0.005)
    for phi in (0.1, 0.5, 0.75, 1.0):
        assert combustion_efficiency(phi, 0.0) == 1.0
    loss_full = 1.0 - combustion_efficiency(1.0 / 1.4, 1.0)
    for scale in (0.1, 0.216, 0.5):
        assert 1.0 - combustion_efficiency(1.0 / 1.4, scale) == pytest.approx(scale * loss_full, rel=1e-12)
    assert combustion_efficiency(1.0 / 1.4, 0.216) == pytest.approx(0.98, abs=5e-4)
    # monotone: richer (smaller lambda) never burns more completely, down to stoichiometric
    etas = [combustion_efficiency(1.0 / lam, 0.216) for lam in np.linspace(1.0, 2.2, 61)]
    assert all(b >= a for a, b in zip(etas, etas[1:]))
