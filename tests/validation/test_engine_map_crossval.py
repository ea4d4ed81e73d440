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

# goals the model misses now, with the measured number and what limits it (docs/theory/engine.md)
MISSED = {
    ("predicted_rms", "advisor_ci37", "advisor_ci119"): "RMS 5.12 %: CI119's data sheet asks for more indicated "
    "efficiency than CI37's smoke-limit loss leaves (Chen-Flynn A at 0, rated BSFC +0.41 %), its own friction C "
    "dominates the low loads at 3000-3500 r/min (+13.6 / +18.6 %)",
    ("identified_rms", "advisor_ci119"): "RMS 2.09 %: the fit stopped at its evaluation limit (MAX_NFEV) with "
    "Chen-Flynn A at 84 Pa, next to its bound 0, and s correlated -0.96 with the duration's phi exponent",
    ("identified_shape", "advisor_ci119"): "rise at 2500 r/min 2.89 % against 1.11 % (1.78 points); every other "
    "speed within 1.5 points",
    ("predicted_rms", "advisor_ci119", "advisor_ci37"): "RMS 5.21 %: the predicted CI37 map lies 2-9 % low (minimum "
    "228 against 250 g/kWh at 1500 r/min) with CI37's own source Woschni scale and friction C",
    ("predicted_shape", "advisor_ci119", "advisor_ci37"): "predicted rise 0 at every speed (measured 0-7.3 %): "
    "missed by 2.8/4.9/4.0/2.8/7.3 points at 1500/2500/3000/3500/4000 r/min; on CI37 the rise came with its own "
    "Woschni scale 1.53, which is not carried",
    ("identified_shape", "advisor_ci37"): "rise missed at 1500/2500/3000/3500/4000 r/min by 1.5/3.9/3.4/1.9/5.0 "
    "points: the smooth smoke-limit loss cannot follow cell-to-cell rises of a digitised map (4.9 % at 2500 next "
    "to 0.6 % at 2000 r/min); one cell's 1-2 % is 2-3 points of rise",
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
