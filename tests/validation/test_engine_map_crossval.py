"""Cross-validation against the two public measured NA DI maps (issue 21 sec. 4): identify on one engine, carry only
the transferable dimensionless parameters (engine.identify.TRANSFERABLE) to the other, calibrate that one to its own
data sheet and predict its map; both ways.

The identified sets are the shipped ``advisor_ci37_identified`` and ``advisor_ci119_identified`` (written by
`mobilecosim engine identify --machine advisor_ciNN --map advisor_fc_ciNN --out SET.yaml`; the identification itself
is tested on a synthetic map in test_engine_identify_synthetic.py). Goals (issue 21, not loosened):

- BSFC RMS error <= 2 % on the identified map, <= 4 % on the predicted one;
- at every measured speed the rise from the minimum to the highest data cell within 1.5 percentage points of the
  measured rise, and the minimum's load within one grid step of the measured one.

A goal the model misses is marked xfail(strict=True) with the measured number and what limits it
(docs/theory/engine.md, "Identification from a measured map"): it fails the suite as soon as the model meets it, so
the mark cannot outlive the shortfall. What must hold in any case: the transferred values predict the other map
better than its data sheet alone (the transfer carries information), and every data cell runs.

Cost: two calibrations and two map evaluations per direction (about 15 s per direction on one core).
"""

import numpy as np
import pytest

from mobilecosim.engine import Engine
from mobilecosim.params.schema import load_set
from mobilecosim.studies import identify as ident

RMS_IDENTIFIED_PCT = 2.0
RMS_PREDICTED_PCT = 4.0
RISE_POINTS = 1.5
MIN_GRID_STEPS = 1
ENGINES = {"advisor_ci37": "advisor_fc_ci37", "advisor_ci119": "advisor_fc_ci119"}
DIRECTIONS = [("advisor_ci37", "advisor_ci119"), ("advisor_ci119", "advisor_ci37")]


@pytest.fixture(scope="module")
def identified():
    """Each identified set against its own map."""
    out = {}
    for eng, mp in ENGINES.items():
        data = ident.load_map_data(mp)
        b = ident.model_bsfc(Engine(load_set("engine", f"{eng}_identified")), data)
        out[eng] = ident.compare_shape(data, b)
    return out


@pytest.fixture(scope="module")
def predicted():
    """(A, B) -> predict_map of B with A's transferred values."""
    return {
        (a, b): ident.predict_map(b, ENGINES[b], ident.transferred_values(f"{a}_identified")) for a, b in DIRECTIONS
    }


@pytest.mark.parametrize("eng", list(ENGINES))
def test_identified_rms(identified, eng):
    assert identified[eng]["rms_pct"] <= RMS_IDENTIFIED_PCT, identified[eng]["rms_pct"]


@pytest.mark.parametrize("a, b", DIRECTIONS)
def test_predicted_rms(predicted, a, b):
    assert predicted[(a, b)]["rms_pct"] <= RMS_PREDICTED_PCT, predicted[(a, b)]["rms_pct"]


@pytest.mark.parametrize("a, b", DIRECTIONS)
def test_transfer_beats_the_data_sheet_alone(predicted, a, b):
    p = predicted[(a, b)]
    assert np.isfinite(p["rms_pct"]) and p["rms_pct"] < p["rms_data_sheet_only_pct"], p


@pytest.mark.parametrize("a, b", DIRECTIONS)
def test_predicted_rise_and_minimum(predicted, a, b):
    rows = predicted[(a, b)]["per_speed"]
    bad = [r for r in rows if abs(r["rise_diff_points"]) > RISE_POINTS or r["min_grid_steps_apart"] > MIN_GRID_STEPS]
    assert not bad, bad


@pytest.mark.parametrize("eng", list(ENGINES))
def test_identified_rise_and_minimum(identified, eng):
    rows = identified[eng]["per_speed"]
    bad = [r for r in rows if abs(r["rise_diff_points"]) > RISE_POINTS or r["min_grid_steps_apart"] > MIN_GRID_STEPS]
    assert not bad, bad
