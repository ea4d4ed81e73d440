"""Numerical convergence and conservation at full load: halving the crank-angle step changes torque and BSFC by
less than 0.5 %; a converged cycle's energy balance closes within 1 % of the fuel energy, mass within 0.1 %."""

import pytest

from mobilecosim.engine import Engine


@pytest.fixture(scope="module")
def eng():
    return Engine.from_set()


@pytest.mark.parametrize("speed", [1000.0, 2200.0])
def test_halving_ca_step(eng, speed):
    fuel = eng.full_load_fuel_mg(speed)
    a = eng.run_point(speed, fuel, ca_step_deg=1.0)
    b = eng.run_point(speed, fuel, ca_step_deg=0.5, state=a.state)
    assert abs(b.torque_Nm / a.torque_Nm - 1) < 5e-3
    assert abs(b.bsfc_g_kWh / a.bsfc_g_kWh - 1) < 5e-3


@pytest.mark.parametrize("speed", [1000.0, 1400.0, 2200.0])
def test_energy_and_mass_balance(eng, speed):
    r = eng.run_point(speed, eng.full_load_fuel_mg(speed))
    closure = r.fuel_energy_J - (r.indicated_work_J + r.wall_heat_J + r.manifold_heat_J + r.exhaust_enthalpy_net_J)
    assert abs(closure) < 0.01 * r.fuel_energy_J
    assert abs(r.energy_balance_error) < 0.01
    assert abs(r.mass_balance_error) < 1e-3
    # fuel energy per cycle = injected fuel x LHV (all cylinders)
    assert r.fuel_energy_J == pytest.approx(4 * r.fuel_mg_per_cycle * 1e-6 * eng.params.fuel_lhv_J_kg, rel=1e-3)
    assert r.brake_work_J == pytest.approx(r.indicated_work_J - r.friction_work_J, rel=1e-12)
    # every term of the balance is physical
    assert r.wall_heat_J > 0 and r.exhaust_enthalpy_net_J > 0 and r.friction_work_J > 0


def test_motored_engine_has_negative_brake_torque(eng):
    r = eng.run_point(1500.0, 0.0, None)
    assert r.torque_Nm < 0 and r.fuel_energy_J == 0.0
    assert abs(r.mass_balance_error) < 1e-3


def test_exhaust_composition_follows_from_the_mass_balance(eng):
    """Lean complete combustion: the burned-fuel mass fraction of the exhaust is fuel / (air + fuel) = 1/(1 + lambda
    AFR_st) (a closed form of the species balance); O2 left = (1 - 1/lambda) of the air's O2 share."""
    r = eng.run_point(1800.0, eng.full_load_fuel_mg(1800.0))
    d = eng.describe_state(r.state)
    y_em = d["exhaust_manifold"]["y_burned"]
    assert y_em == pytest.approx(1.0 / (1.0 + r.lambda_ * eng.afr_stoich), rel=0.02)
    x = r.exhaust_mole_fractions
    assert sum(x.values()) == pytest.approx(1.0)
    assert x["CO2"] > 0.05 and 0.0 < x["O2"] < 0.2095
    # the intake manifold holds (almost) fresh air; cylinder states are physical
    assert d["intake_manifold"]["y_burned"] < 1e-3
    assert 0.8e5 < d["intake_manifold"]["p_Pa"] < 1.02e5
    for k in range(4):
        assert d[f"cyl{k}"]["T_K"] > 250.0 and d[f"cyl{k}"]["p_Pa"] > 0.5e5
