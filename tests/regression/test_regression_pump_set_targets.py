"""Regression: the shipped pump and circuit sets hold the values the paper gives (Casoli et al., Energy Procedia
2014, copied here from the figures the paper states). The
set was written from these figures, so this re-checks an input, not a model result (moved from
tests/validation/test_pump_targets.py)."""

import pytest

from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.units import BAR_PA

PUMP_DISPLACEMENT_CM3 = 84  # pump.displacement_cm3_per_rev: 180 l/min at 2200 r/min needs >= 82 cm3
PUMP_SPEED_RANGE_RPM = [850, 2300]  # pump.speed_range_rpm: paper 2.2, barrel-torque map identified over it
MARGIN_BAR = 15  # system.margin_pressure_bar: paper section 3


def test_regression_pump_set_holds_the_paper_values():
    c = Circuit.from_sets()
    assert c.pump.displacement_max_m3_rev == pytest.approx(PUMP_DISPLACEMENT_CM3 * 1e-6)
    assert [c.pump.speed_min_rpm, c.pump.speed_max_rpm] == PUMP_SPEED_RANGE_RPM
    assert c.circuit.margin_setting_Pa == pytest.approx(MARGIN_BAR * BAR_PA)
