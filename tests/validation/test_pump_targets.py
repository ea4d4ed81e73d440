"""Pump and circuit against the figures of paper_targets.yaml (skipped if the shared reference is absent)."""

from pathlib import Path

import pytest
import yaml

from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.units import BAR_PA

TARGETS = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "paper_targets.yaml"


@pytest.fixture(scope="module")
def targets():
    if not TARGETS.exists():
        pytest.skip("shared/reference/paper_targets.yaml not present")
    return yaml.safe_load(TARGETS.read_text())


def test_pump_set_matches_targets(targets):
    c = Circuit.from_sets()
    pump = targets["pump"]
    assert c.pump.displacement_max_m3_rev == pytest.approx(pump["displacement_cm3_per_rev"] * 1e-6)
    assert [c.pump.speed_min_rpm, c.pump.speed_max_rpm] == pump["speed_range_rpm"]
    assert c.circuit.margin_setting_Pa == pytest.approx(targets["system"]["margin_pressure_bar"] * BAR_PA)


def test_study_corner_flows_reachable(targets):
    # the study asks for up to 180 l/min; at 2200 r/min the pump delivers it unsaturated at low load pressure
    # (high pressure with 180 l/min lies beyond the engine power: the empty top right of paper Fig. 14)
    c = Circuit.from_sets()
    q_max = targets["study"]["pump_outlet_flow_l_min"][1]
    n_max = targets["study"]["engine_target_speed_rpm"][1]
    rated_kW = targets["engine"]["rated_power_kW"]
    for p in (targets["study"]["load_sensing_pressure_bar"][0], 50.0):
        assert p * BAR_PA * q_max / 6e4 / 1e3 < rated_kW
        pt = c.steady_state(p, q_max, n_max)
        assert not pt.saturated and abs(pt.margin_bar - 15) < 0.5 and abs(pt.flow_l_min - q_max) < 0.01 * q_max
    # example point of paper Fig. 15
    ex = targets["study"]["example_point"]
    pt = c.steady_state(ex["p_ls_bar"], ex["flow_l_min"], 1500)
    assert pt.valve_loss_kW == pytest.approx(15 * BAR_PA * ex["flow_l_min"] / 6e4 / 1e3, rel=0.02)
