"""The values identified on the two measured maps are what the shipped ``*_transferred`` engine sets carry (issue 21
sec. 5): the combination rule by its definition, and the shipped files against the shipped identified sets (fails
when an identification changes and `studies/transfer_identified.py` was not re-run)."""

from __future__ import annotations

import pytest

from mobilecosim.engine.params import EngineParams
from mobilecosim.params.schema import load_set
from mobilecosim.studies import identify as ident

IDENTIFIED = ("advisor_ci37_identified", "advisor_ci119_identified")
TRANSFERRED = ("yanmar_4tnv98_transferred", "perkins_ad3152_transferred")


def _with_source(p: EngineParams, key: str, value: float, src: str) -> EngineParams:
    srcs = p.sources
    srcs[key] = src
    vals = p.model_dump()
    vals[key] = value
    return EngineParams.from_values(vals, sources=srcs, name=p.name, origin="<test>")


def _identified(value, lo, hi, map_name):
    # the wording identified_params writes (studies/identify.py)
    return (
        f"identified by `mobilecosim engine identify` on 2026-01-01 from measured map '{map_name}' (BSFC RMS 8 -> "
        f"2 %); 95 % interval {lo:.4g}..{hi:.4g} (Jacobian), 0..1 (bootstrap over the map points)"
    )


def test_the_rule_is_the_mean_and_the_interval_covering_both():
    base = load_set("engine", "yanmar_4tnv98")
    a = _with_source(base, "cf_b_1", 0.004, _identified(0.004, 0.001, 0.01764, "map_a"))
    b = _with_source(base, "cf_b_1", 0.008, _identified(0.008, 0.0035, 0.02, "map_b"))
    c = ident.combine_identified([a, b], keys=("cf_b_1", "smoke_loss_scale_1"))
    assert list(c) == ["cf_b_1"]  # s is not identified in either set: not carried
    t = c["cf_b_1"]
    assert t.value == pytest.approx(0.006, rel=1e-15)
    assert (t.low, t.high) == (0.001, 0.02)
    assert [r[0] for r in t.per_map] == ["map_a", "map_b"]
    assert t.per_map[0][2:] == (0.001, 0.01764)  # the 4-digit text of the interval read back exactly


def test_a_key_one_set_did_not_identify_is_not_carried():
    base = load_set("engine", "yanmar_4tnv98")
    a = _with_source(base, "cf_b_1", 0.004, _identified(0.004, 0.001, 0.01, "map_a"))
    b = _with_source(base, "cf_b_1", 0.005, "Chen & Flynn 1965 (held at this value by `engine identify`: ...)")
    assert ident.combine_identified([a, b], keys=("cf_b_1",)) == {}


def test_shipped_identified_sets_give_every_transferable_value():
    c = ident.combine_identified(IDENTIFIED)
    assert set(c) == set(ident.TRANSFERABLE)
    for t in c.values():
        assert t.low <= min(v for _, v, _, _ in t.per_map) and t.high >= max(v for _, v, _, _ in t.per_map)


@pytest.mark.parametrize("engine", TRANSFERRED)
def test_transferred_sets_carry_the_combination(engine):
    p = load_set("engine", engine)
    for k, t in ident.combine_identified(IDENTIFIED).items():
        assert getattr(p, k) == t.value, f"{engine}.{k}: re-run studies/transfer_identified.py"
        assert p.sources[k] == ident.transferred_source(t)
        assert p.sources[k].startswith(ident.TRANSFER_MARK) and "ADVISOR" in p.sources[k]
