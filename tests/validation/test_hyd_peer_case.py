"""Our side of the Hopsan peer case (docs/peer_hopsan.md, benchmarks/peer_hopsan.py): the peer sets load, carry the
values of Hopsan's example where the doc's table says so, and the step test on them meets < 1 bar against the
stiff reference at the step the doc reports. Hopsan itself is never run here (the product does not need it)."""

import pytest

from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import step_test

# docs/peer_hopsan.md: the step ours needs in the peer case for < 1 bar against the Radau reference
PEER_STEP_S = 5.0e-4


@pytest.fixture(scope="module")
def peer():
    return Circuit.from_sets(circuit="hopsan_ls_peer", fluid="hopsan_peer_oil")


def test_peer_sets_differ_from_default_only_where_the_table_says(peer):
    d = Circuit.from_sets()
    changed = {k for k in type(d.circuit).model_fields if getattr(d.circuit, k) != getattr(peer.circuit, k)}
    assert changed == {"margin_setting_Pa", "discharge_coefficient_1", "delivery_volume_m3"}
    changed = {k for k in type(d.fluid).model_fields if getattr(d.fluid, k) != getattr(peer.fluid, k)}
    assert changed == {"density_kg_m3", "bulk_modulus_liquid_Pa", "air_fraction_1"}
    # Hopsan example 'Load Sensing System': p_dif 50 bar, C_q 0.67, pump-outlet volume 10 L, oil 890 kg/m3, 1 GPa
    assert peer.circuit.margin_setting_Pa == 5.0e6 and peer.circuit.discharge_coefficient_1 == 0.67
    assert peer.circuit.delivery_volume_m3 == 1.0e-2
    assert peer.fluid.density_kg_m3 == 890.0 and peer.fluid.bulk_modulus_liquid_Pa == 1.0e9
    assert peer.fluid.air_fraction_1 == 0.0


def test_peer_case_step_test_within_1bar(peer):
    r = step_test(peer, dt_s=PEER_STEP_S)
    assert r["max_pressure_error_bar"] < 1.0, r["pressure_error_by_node_bar"]
