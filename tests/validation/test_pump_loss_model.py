"""The pump loss model against what it was not built from.

1. Eq. 4 flow and Eq. 5 torque of steady points of the whole circuit, against the loss model recomputed here
   from its published form (Wilson's losses with McCandlish & Dorey's compressibility term; the compression
   strain from the secant bulk modulus, i.e. the integral of dp/E of the entrained-air law of hydraulics.md
   evaluated by scipy quad). The torque is the sum of the loss terms and the theoretical torque, not a torque
   rebuilt from the reported efficiency (which would make the check an identity).
2. eta_v and eta_hm at the three McCandlish & Dorey figures for 84 cm3/rev quoted in hydraulics.md.
3. The stand-by shaft power at zero stroke in the range typical of LS pumps of this size.

Figures are copied here with their sources, so the test needs nothing outside the package and the tests.
"""

import math

import pytest
from scipy.integrate import quad

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.pump import efficiencies, pack_loss, pump_torque
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

# McCandlish & Dorey (1984) coefficients as the OpenHydraulics library uses them, worked out for 84 cm3 with D per
# radian (the project's note of typical parameters):
# (delivery pressure [bar], speed [r/min], displacement fraction, eta_v, eta_hm), two decimals given
MD_FIGURES = [(50.0, 1000.0, 1.0, 0.99, 0.95), (250.0, 2200.0, 1.0, 0.97, 0.97), (250.0, 2200.0, 0.2, 0.88, 0.88)]
MD_ROUNDING = 0.005
# the oil those figures were computed with: not stated next to them. They are reproduced (all six) by VG46 at
# 40 degC, 41 cSt (hydraulics.md), and air-free oil with the liquid modulus 1.5 GPa (hydraulics.md); at the 50 degC
# viscosity of the shipped set (27 cSt) eta_hm would be 0.965 / 0.980 / 0.909 instead
MD_NU_M2_S = 41e-6
# issue 10: stand-by shaft power of an LS pump of this size at zero stroke, 20 bar, 2000 r/min: typically
# 0.5-1.5 kW
STANDBY_RANGE_KW = (0.5, 1.5)


@pytest.fixture(scope="module")
def circ():
    return Circuit.from_sets()


def mixture_modulus(p_gauge, fl):
    """Effective bulk modulus of hydraulics.md (general polytropic index), written out independently."""
    p = max(p_gauge + fl.p_atm_Pa, fl.p_abs_min_Pa)
    a, n, El, pa = fl.air_fraction_1, fl.polytropic_index_1, fl.bulk_modulus_liquid_Pa, fl.p_atm_Pa
    return El * (1 + a * (pa / p) ** (1 / n)) / (1 + a * pa ** (1 / n) * El / (n * p ** ((n + 1) / n)))


def model_flow_torque(pu, fl, x, p_D, omega):
    """Q [m3/s] and T [N m] of the published loss model at displacement fraction x, gauge p_D, speed omega."""
    D = pu.displacement_max_m3_rev / (2 * math.pi)
    mu, rho = fl.density_kg_m3 * fl.kinematic_viscosity_m2_s, fl.density_kg_m3
    dp = p_D - pu.p_inlet_Pa
    I, _ = quad(lambda p: 1.0 / mixture_modulus(p, fl), pu.p_inlet_Pa, p_D, epsabs=0.0, epsrel=1e-12, limit=200)
    strain = 1.0 - math.exp(-I)  # = dp / K_secant
    Q = x * D * omega - pu.leak_laminar_Cs_1 * D * dp / mu - omega * D * (pu.compress_Vr_1 + (1 + x) / 2) * strain
    T = (
        x * D * dp
        + pu.torque_viscous_Cv_1 * mu * D * omega
        + pu.torque_coulomb_Cf_1 * D * abs(dp)
        + pu.torque_hydrodynamic_Ch_1 * rho * D ** (5 / 3) * omega**2
        + pu.torque_constant_Nm
    )
    return Q, T


@pytest.mark.parametrize(
    "p_ls, q, n",
    [(5.0, 15.0, 1200.0), (50.0, 90.0, 1500.0), (120.0, 60.0, 1700.0), (250.0, 120.0, 2200.0), (200.0, 180.0, 2200.0)],
)
def test_circuit_steady_points_follow_the_loss_model(circ, p_ls, q, n):
    pt = circ.steady_state(p_ls, q, n)
    w = n * RPM_RAD_S
    Q, T = model_flow_torque(circ.pump, circ.fluid, pt.swash_fraction, pt.p_delivery_bar * BAR_PA, w)
    # same formula, same state: agreement to rounding (quad rel 1e-12 on a loss that is a few % of the flow)
    assert pt.pump_flow_l_min == pytest.approx(Q / L_MIN_M3_S, rel=1e-9)
    assert pt.torque_Nm == pytest.approx(T, rel=1e-9)
    # the delivered flow is the pump flow less what the controls take (the pilot flow)
    assert pt.flow_l_min == pytest.approx(pt.pump_flow_l_min - pt.pilot_flow_l_min, rel=1e-9)


@pytest.mark.parametrize("p_bar, n, x, eta_v, eta_hm", MD_FIGURES)
def test_efficiencies_at_mccandlish_dorey_figures(circ, p_bar, n, x, eta_v, eta_hm):
    fl = circ.fluid.replace(kinematic_viscosity_m2_s=MD_NU_M2_S, air_fraction_1=0.0)
    ev, eh, _ = efficiencies(pack_loss(circ.pump, fl), x, p_bar * BAR_PA, n)
    assert float(ev) == pytest.approx(eta_v, abs=MD_ROUNDING)
    assert float(eh) == pytest.approx(eta_hm, abs=MD_ROUNDING)


def test_standby_power_in_typical_range(circ):
    w = 2000 * RPM_RAD_S
    T0, _ = pump_torque(pack_loss(circ.pump, circ.fluid), 0.0, 20e5, w)
    assert STANDBY_RANGE_KW[0] < T0 * w / 1e3 < STANDBY_RANGE_KW[1]
    # the circuit at stand-by (valve closed, LS line at tank): the pump holds the margin at nearly zero stroke
    x, u = circ.initial_state(0.0, 0.0, w)
    aux = circ.outputs(x, w, u)
    assert aux[K.AUX_XD] < 0.02 and x[K.X_PD] == pytest.approx(circ.circuit.margin_setting_Pa, rel=0.01)
    assert STANDBY_RANGE_KW[0] < aux[K.AUX_TORQUE] * w / 1e3 < STANDBY_RANGE_KW[1]


def test_speed_dependent_and_speed_neutral_terms():
    # LOSS_TERMS labels: at fixed pressure and displacement, speed-dependent terms grow with speed (viscous and
    # compressibility in proportion, hydrodynamic with its square), speed-neutral ones do not change
    from mobilecosim.hydraulics.params import FluidParams, PumpParams
    from mobilecosim.hydraulics.pump import LOSS_TERMS, loss_terms
    from mobilecosim.params.schema import load_set

    pu = load_set(PumpParams, "casappa_lvp84").replace(torque_hydrodynamic_Ch_1=5.0, torque_constant_Nm=2.0)
    lp = pack_loss(pu, load_set(FluidParams, "iso_vg46_50C"))
    a, b = loss_terms(lp, 0.7, 150e5, 1000 * RPM_RAD_S), loss_terms(lp, 0.7, 150e5, 2000 * RPM_RAD_S)
    growth = {"viscous": 2.0, "compressibility": 2.0, "hydrodynamic": 4.0}
    for name, (_, _, kind) in LOSS_TERMS.items():
        assert a[name] > 0
        if kind == "speed-dependent":
            assert b[name] / a[name] == pytest.approx(growth[name], rel=1e-12), name
        else:
            assert b[name] == pytest.approx(a[name], rel=1e-12), name
