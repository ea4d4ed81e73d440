"""Gas properties of the engine mixture vs an independent reference: Cantera with the NASA thermodynamic data base
(``nasa_gas.yaml``, fits of the NASA Glenn data 200-6000 K; our coefficients are the GRI-Mech 3.0 ones). Acceptance:
cp and sensible enthalpy within 0.5 % over 300-3000 K, for air, half-stoichiometric and stoichiometric products."""

import cantera as ct  # noqa: E402  (a test dependency: pyproject [test]; never skipped)
import numpy as np
import pytest

from mobilecosim.engine import gas  # noqa: E402

HC = 1.8
ORDER = ["N2", "O2", "Ar", "CO2", "H2O"]


@pytest.fixture(scope="module")
def nasa_gas():
    sp = [s for s in ct.Species.list_from_file("nasa_gas.yaml") if s.name in ORDER]
    return ct.Solution(thermo="ideal-gas", species=sp)


@pytest.mark.parametrize("phi_burned", [0.0, 0.5, 1.0])
def test_cp_and_enthalpy_match_nasa_data(nasa_gas, phi_burned):
    th = gas.pack_thermo(HC)
    y = phi_burned / (1.0 + gas.stoichiometric_afr(HC))
    Y = dict(zip(ORDER, gas.mass_fractions(y, HC)))
    nasa_gas.TPY = gas.T_REF_K, 1e5, Y
    h_ref = nasa_gas.enthalpy_mass
    for T in np.linspace(300.0, 3000.0, 55):
        nasa_gas.TPY = T, 1e5, Y
        h, cp = gas.h_cp(th, 0, y, T)
        assert cp == pytest.approx(nasa_gas.cp_mass, rel=5e-3)
        if T >= 320.0:  # sensible enthalpy -> 0 at 298.15 K, compare relative away from it
            assert h == pytest.approx(nasa_gas.enthalpy_mass - h_ref, rel=5e-3)
        R = gas.gas_constant(th, 0, y)
        assert R == pytest.approx(ct.gas_constant / nasa_gas.mean_molecular_weight, rel=1e-6)


def test_temperature_inversion_round_trip():
    th = gas.pack_thermo(HC)
    for y in (0.0, 0.03, 0.064):
        for T in (250.0, 600.0, 999.9, 1000.1, 2500.0):
            h, _ = gas.h_cp(th, 0, y, T)
            u = h - gas.gas_constant(th, 0, y) * T
            T2, cv, R = gas.temperature_from_u(th, 0, y, u, 900.0)
            assert T2 == pytest.approx(T, abs=1e-6)


def test_complete_oxidation_conserves_mass_and_elements():
    nu = gas.fuel_product_vector(HC)
    assert nu.sum() == pytest.approx(1.0, abs=1e-12)  # burned fuel mass joins the gas
    M = gas.MOLAR_MASS_KG_KMOL
    mol = nu / M  # kmol per kg fuel
    c_atoms = mol[3]
    h_atoms = 2 * mol[4]
    o_atoms = 2 * mol[1] + 2 * mol[3] + mol[4]
    assert h_atoms / c_atoms == pytest.approx(HC)
    assert o_atoms == pytest.approx(0.0, abs=1e-12)  # oxygen only moves between O2, CO2 and H2O
    # stoichiometric AFR of CH1.8 in dry air (Heywood 1988 table 3-1 lists 14.5 for typical Diesel fuel)
    assert gas.stoichiometric_afr(HC) == pytest.approx(14.5, abs=0.1)
