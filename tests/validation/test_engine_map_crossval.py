"""Cross-validation against the two public measured NA DI maps (issue 21 sec. 4): identify on one engine, carry only
the transferable dimensionless parameters (studies.identify.TRANSFERABLE) to the other, calibrate that one to its own
data sheet and predict its map; both ways.

The identified sets are the shipped ``advisor_ci37_identified`` and ``advisor_ci119_identified`` (written by
`mobilecosim engine identify --machine advisor_ciNN --map advisor_fc_ciNN --out SET.yaml`; the identification itself
is tested on a synthetic map in test_engine_identify_synthetic.py). Goals (issue 21, not loosened):

- BSFC RMS error <= 2 % on the identified map, <= 4 % on the predicted one;
- at every measured speed the rise from the minimum to the highest data cell within 1.5 percentage points of the
  measured rise, and the minimum's load within one grid step of the measured one.

A goal the model misses is marked xfail(strict=True, raises=AssertionError) with the measured number and what limits it
(docs/theory/engine.md, "Identification from a measured map"; docs/measured_maps.md, "Why the identification goals
are missed"): it fails the suite as soon as the model meets it, so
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

# goals the model misses now, with the measured number and what limits it (docs/theory/engine.md)
MISSED = {
    ("predicted_rms", "advisor_ci37", "advisor_ci119"): "RMS 5.12 %: CI119's data sheet asks for more indicated "
    "efficiency than CI37's smoke-limit loss leaves (Chen-Flynn A at 0, rated BSFC +0.41 %), and its source friction "
    "C makes the low loads at 2000-3500 r/min too high (+4 to +18.6 %, 84 % of the squared error below half load): "
    "the friction's speed slope is on no data sheet and not dimensionless (the two maps' Willans loss MEP differ by "
    "2.5x); no carried set meets 4 % both ways (docs/measured_maps.md)",
    ("identified_rms", "advisor_ci119"): "RMS 2.09 % (2.05 % when the fit is run on to convergence): 77 % of the "
    "squared error at 3000-3500 r/min, where the map's marginal efficiency falls to 0.400/0.345 and the model's "
    "stays 0.44; at the optimum three directions of the identified set are undetermined (singular values < 0.05)",
    ("identified_shape", "advisor_ci119"): "rise at 2500 r/min 2.89 % against 1.11 % (1.78 points, the map's own "
    "uncertainty of a rise 0.6 points): one loss scale for every speed; every other speed within 1.5 points",
    ("predicted_rms", "advisor_ci119", "advisor_ci37"): "RMS 5.21 %: the predicted CI37 map lies 6-11 % low at "
    "1500-2000 r/min (minimum 228 against 250 g/kWh at 1500 r/min) with CI37's source Woschni scale and friction C; "
    "carrying CI119's Woschni scale too breaks CI37's data sheet (A at 0, rated BSFC +7.3 %)",
    ("predicted_shape", "advisor_ci119", "advisor_ci37"): "predicted rise 0 at every speed (measured 0-7.3 %): "
    "missed by 2.8/4.9/4.0/2.8/7.3 points at 1500/2500/3000/3500/4000 r/min; on CI37 the rise came with its own "
    "Woschni scale 1.53, which is not carried",
    ("identified_shape", "advisor_ci37"): "rise missed at 1500/2500/3000/3500/4000 r/min by 1.5/3.9/3.4/1.9/5.0 "
    "points (the map's own uncertainty of a rise 1.3 points): 4.9 and 7.3 % need the indicated efficiency to fall "
    "6.6 and 9.1 % from the minimum's cell, Blair's loss falls 1.4-3.7 % there, and no law of lambda gives the "
    "pattern (rise 7.3 % at lambda 1.31 and 0 at 1.29, 4000 / 5000 r/min)",
}


def _case(*key):
    why = MISSED.get(key)
    return (
        pytest.param(*key[1:], marks=pytest.mark.xfail(strict=True, raises=AssertionError, reason=why))
        if why
        else pytest.param(*key[1:])
    )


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


@pytest.mark.parametrize("eng", [_case("identified_rms", e) for e in ENGINES])
def test_identified_rms(identified, eng):
    assert identified[eng]["rms_pct"] <= RMS_IDENTIFIED_PCT, identified[eng]["rms_pct"]


@pytest.mark.parametrize("a, b", [_case("predicted_rms", a, b) for a, b in DIRECTIONS])
def test_predicted_rms(predicted, a, b):
    assert predicted[(a, b)]["rms_pct"] <= RMS_PREDICTED_PCT, predicted[(a, b)]["rms_pct"]


@pytest.mark.parametrize("a, b", DIRECTIONS)
def test_transfer_beats_the_data_sheet_alone(predicted, a, b):
    p = predicted[(a, b)]
    assert np.isfinite(p["rms_pct"]) and p["rms_pct"] < p["rms_data_sheet_only_pct"], p


@pytest.mark.parametrize("a, b", [_case("predicted_shape", a, b) for a, b in DIRECTIONS])
def test_predicted_rise_and_minimum(predicted, a, b):
    rows = predicted[(a, b)]["per_speed"]
    bad = [r for r in rows if abs(r["rise_diff_points"]) > RISE_POINTS or r["min_grid_steps_apart"] > MIN_GRID_STEPS]
    assert not bad, bad


@pytest.mark.parametrize("eng", [_case("identified_shape", e) for e in ENGINES])
def test_identified_rise_and_minimum(identified, eng):
    rows = identified[eng]["per_speed"]
    bad = [r for r in rows if abs(r["rise_diff_points"]) > RISE_POINTS or r["min_grid_steps_apart"] > MIN_GRID_STEPS]
    assert not bad, bad
