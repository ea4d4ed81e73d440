"""Pump and circuit against the figures of the seed paper (Casoli et al., Energy Procedia 2014, copied
here, each with where the paper states it). That the pump set holds
the paper's displacement, speed range and margin is a regression test of the set
(tests/regression/test_regression_pump_set_targets.py)."""

import pytest

from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.units import BAR_PA

# paper_targets.yaml (Casoli et al., Energy Procedia 2014)
MARGIN_BAR = 15  # system.margin_pressure_bar: paper section 3
STUDY_P_LS_BAR = [5, 250]  # study.load_sensing_pressure_bar: paper sections 3-4
STUDY_FLOW_L_MIN = [15, 180]  # study.pump_outlet_flow_l_min
STUDY_SPEED_RPM = [1200, 2200]  # study.engine_target_speed_rpm
EXAMPLE_POINT = {"flow_l_min": 90, "p_ls_bar": 50}  # study.example_point: paper Fig. 15
RATED_POWER_KW = 46.3  # engine.rated_power_kW: paper Table 1


def test_study_corner_flows_reachable():
    # the study asks for up to 180 l/min; at 2200 r/min the pump delivers it unsaturated at low load pressure
    # (high pressure with 180 l/min lies beyond the engine power: the empty top right of paper Fig. 14)
    c = Circuit.from_sets()
    q_max = STUDY_FLOW_L_MIN[1]
    n_max = STUDY_SPEED_RPM[1]
    for p in (STUDY_P_LS_BAR[0], 50.0):
        assert p * BAR_PA * q_max / 6e4 / 1e3 < RATED_POWER_KW
        pt = c.steady_state(p, q_max, n_max)
        assert not pt.saturated and abs(pt.margin_bar - MARGIN_BAR) < 0.5 and abs(pt.flow_l_min - q_max) < 0.01 * q_max
    # example point of paper Fig. 15: the valve loss is the margin times the flow
    pt = c.steady_state(EXAMPLE_POINT["p_ls_bar"], EXAMPLE_POINT["flow_l_min"], 1500)
    assert pt.valve_loss_kW == pytest.approx(MARGIN_BAR * BAR_PA * EXAMPLE_POINT["flow_l_min"] / 6e4 / 1e3, rel=0.02)
