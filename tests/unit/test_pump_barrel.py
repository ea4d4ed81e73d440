"""Piston-level barrel model and the black-box p_act surface (Eq. 3)."""

import math

import numpy as np
import pytest

from mobilecosim.errors import InputError
from mobilecosim.hydraulics.barrel import (
    _geo_fluid,
    barrel_torque,
    fit_pact_surface,
    pack_table,
    pact_eval,
    piston_model_pact,
)
from mobilecosim.hydraulics.params import FluidParams, PumpParams
from mobilecosim.params.schema import load_set


@pytest.fixture(scope="module", params=["casappa_lvp84", "a10vso45_class"])
def sets(request):
    """Both shipped pump sets: the paper's 84 cm3/rev and the second machine's 45 cm3/rev."""
    return load_set(PumpParams, request.param), load_set(FluidParams, "iso_vg46_50C")


def test_pressure_moment_matches_closed_form_for_instant_ports(sets):
    # With (almost) instant pressure switching at the indexed kidney edges, the mean moment is
    # N A_p R p / (2 pi cos^2 a) * integral_{-d}^{pi-d} cos(phi) dphi = N A_p R p 2 sin(d) / (2 pi cos^2 a).
    pump, fluid = sets
    pump = pump.replace(
        valve_plate_dead_angle_rad=1e-3,
        relief_groove_area_m2=pump.port_area_m2,
        piston_mass_kg=2e-3,
        bias_spring_torque_Nm=0.0,
        bias_spring_rate_Nm_rad=0.0,
    )
    geo, fl = _geo_fluid(pump, fluid, 1e4, 0.7)
    a = pump.alpha_max_rad
    p_D = 2e7
    _, T_p, _, _ = barrel_torque(p_D, 0.0, a, 100.0, geo, fl)
    A_p = math.pi * pump.piston_diameter_m**2 / 4
    d = pump.valve_plate_index_rad
    closed = pump.pistons_1 * A_p * pump.pitch_radius_m * p_D * 2 * math.sin(d) / (2 * math.pi * math.cos(a) ** 2)
    assert T_p == pytest.approx(closed, rel=0.03)


def test_piston_model_geometry_gives_the_displacement(sets):
    pump, _ = sets
    A_p = math.pi * pump.piston_diameter_m**2 / 4
    V = pump.pistons_1 * A_p * 2 * pump.pitch_radius_m * math.tan(pump.alpha_max_rad)
    assert V == pytest.approx(pump.displacement_max_m3_rev, rel=2e-3)


def test_actuator_pressure_within_control_range(sets):
    # the FC can only hold the swash if 0 < p_act < p_D over the map (p_D >= 20 bar, 850-2300 r/min)
    pump, fluid = sets
    G = np.meshgrid([20e5, 100e5, 300e5], [0.1, 0.5, 1.0], [850, 1500, 2300], indexing="ij")
    pa = piston_model_pact(pump, fluid, *G)
    assert np.all(pa > 0) and np.all(pa < 0.8 * G[0])


def test_fit_recovers_exact_polynomial_and_kernel_eval_matches():
    rng = np.random.default_rng(1)
    c = rng.normal(0, 1e6, 27)
    pD, af, n = (rng.uniform(lo, hi, 200) for lo, hi in ((2e6, 3e7), (0.1, 1.0), (850, 2300)))
    fit0 = fit_pact_surface(pD, af, n, np.zeros(200))
    y = fit_pact_surface.__globals__["_design"](pD / 1e7, af, n / 2000.0, (2, 2, 2)) @ c
    fit = fit_pact_surface(pD, af, n, y)
    np.testing.assert_allclose(fit.coeffs_Pa, c, rtol=1e-6, atol=1e-3)
    assert fit0.rms_residual_Pa == 0.0
    tab = pack_table((2, 2, 2), 1e7, 2000.0, 0.3, c)
    for i in range(5):
        w = n[i] * 2 * math.pi / 60
        v, dp, da = pact_eval(tab, pD[i], af[i] * 0.3, w)
        assert v == pytest.approx(y[i], rel=1e-9, abs=1e-3)
        fdp = (pact_eval(tab, pD[i] + 1.0, af[i] * 0.3, w)[0] - pact_eval(tab, pD[i] - 1.0, af[i] * 0.3, w)[0]) / 2
        fda = (pact_eval(tab, pD[i], af[i] * 0.3 + 1e-7, w)[0] - pact_eval(tab, pD[i], af[i] * 0.3 - 1e-7, w)[0]) / 2e-7
        assert dp == pytest.approx(fdp, rel=1e-5, abs=1e-9) and da == pytest.approx(fda, rel=1e-5, abs=1e-3)


def test_fit_needs_enough_points():
    with pytest.raises(InputError, match="at least 27 points"):
        fit_pact_surface([1e7] * 5, [0.5] * 5, [1500] * 5, [1e6] * 5)


def test_pact_csv_bad_entry_named(tmp_path):
    from mobilecosim.hydraulics.barrel import read_pact_csv

    f = tmp_path / "p.csv"
    f.write_text("p_D_bar,alpha_frac,speed_rpm,p_act_bar\n100,0.5,1500,x\n")
    with pytest.raises(InputError, match="line 2: column p_act_bar='x'"):
        read_pact_csv(f)
