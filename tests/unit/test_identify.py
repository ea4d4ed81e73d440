"""`engine identify` pieces that need no identification run: the choice of the identifiable set from a Jacobian
(by its stated rules, on Jacobians built to trip each rule), the per-speed shape summary by its definition, and the
one-line refusals of the commands before any work is done."""

from __future__ import annotations

import numpy as np
import pytest
from cli_helpers import cli

from mobilecosim.studies import identify as ident

KEYS = ["a", "b", "c"]


def _orthogonal(m=12):
    rng = np.random.default_rng(1)
    q, _ = np.linalg.qr(rng.normal(size=(m, 3)))
    return q * 10.0  # sensitivity 10 sigma per scale, orthogonal columns


def test_orthogonal_sensitive_columns_are_all_chosen():
    idn = ident.choose_identifiable(_orthogonal(), KEYS)
    assert idn.chosen == KEYS and not idn.held
    np.testing.assert_allclose(idn.singular_values, 1.0, rtol=1e-12)


def test_an_insensitive_column_is_held():
    J = _orthogonal()
    J[:, 1] *= 0.5 * ident.MIN_SENSITIVITY / np.linalg.norm(J[:, 1])
    idn = ident.choose_identifiable(J, KEYS)
    assert idn.chosen == ["a", "c"] and "sensitivity" in idn.held["b"]


def test_of_two_correlated_columns_the_less_sensitive_is_held():
    J = _orthogonal()
    J[:, 2] = 0.5 * J[:, 0] + 1e-3 * J[:, 1]  # nearly parallel to a, half as sensitive
    idn = ident.choose_identifiable(J, KEYS)
    assert idn.chosen == ["a", "b"] and "correlation" in idn.held["c"] and "with a" in idn.held["c"]


def test_a_near_null_combination_of_three_is_broken():
    # c = a + b (plus a little): no pair correlates beyond MAX_CORRELATION, but the three are nearly dependent
    J = _orthogonal()
    J[:, 2] = (J[:, 0] + J[:, 1]) / np.sqrt(2) + 0.02 * _orthogonal(12)[:, 2]
    idn = ident.choose_identifiable(J, KEYS)
    assert len(idn.chosen) == 2 and len(idn.held) == 1
    assert min(idn.singular_values) < ident.MIN_SINGULAR_VALUE


def test_per_speed_summary_by_its_definition():
    d = ident.MapData(
        np.array([1000.0, 1000.0, 1000.0, 2000.0, 2000.0]),
        np.array([300.0, 100.0, 200.0, 100.0, 200.0]),
        np.array([230.0, 250.0, 220.0, 260.0, 240.0]),
    )
    s = ident.per_speed_summary(d, d.bsfc_g_kWh)
    assert s[0]["torque_at_min_Nm"] == 200.0 and s[0]["grid_index_at_min"] == 1
    assert s[0]["rise_to_top_pct"] == pytest.approx(100 * (230 / 220 - 1))
    assert s[1]["rise_to_top_pct"] == 0.0 and s[1]["torque_at_min_Nm"] == 200.0
    c = ident.compare_shape(d, d.bsfc_g_kWh * np.array([1.0, 1.0, 1.2, 1.0, 1.0]))  # moves the 1000 r/min minimum
    assert c["per_speed"][0]["min_grid_steps_apart"] == 1 and c["max_signed_pct"] == pytest.approx(20.0)


@pytest.mark.parametrize(
    "args, words",
    [
        (["--params", "cf_a_Pa"], "--params: unknown parameter 'cf_a_Pa'"),
        (["--table-step", "5"], "--table-step=5 r/min is out of range"),
        (["--map", "no_such_map"], "no such file and no shipped measured map"),
    ],
)
def test_identify_refuses_in_one_line(args, words, tmp_path):
    base = {"--map": "advisor_fc_ci37"}
    for k, v in zip(args[::2], args[1::2]):
        base[k] = v
    flat = [x for kv in base.items() for x in kv]
    r = cli("engine", "identify", "--machine", "advisor_ci37", "--out", tmp_path / "s.yaml", *flat)
    assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "s.yaml").exists()


def test_predict_map_refuses_an_unknown_set_in_one_line():
    r = cli("engine", "predict-map", "--machine", "advisor_ci37", "--map", "advisor_fc_ci37", "--from", "nope")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr


class _FakeEngine:
    """What set_friction_offset reads: the rated point's torque, the current A and the displacement."""

    def __init__(self, torque_Nm):
        from types import SimpleNamespace

        self._t = torque_Nm
        self.params = SimpleNamespace(cf_a_Pa=10_000.0)
        self.displacement_m3 = 2.0e-3

    def run_point(self, *a, **k):
        from types import SimpleNamespace

        return SimpleNamespace(torque_Nm=self._t)


def test_friction_offset_refuses_a_negative_constant_unless_clamped():
    from mobilecosim.engine.calibration import RatedTargets, set_friction_offset
    from mobilecosim.engine.kinematics import FOUR_PI
    from mobilecosim.errors import SimulationError

    rated = RatedTargets(2000.0, 40.0, 200.0, 12.0)
    low = _FakeEngine(190.0)  # 10 N m short even with A: A would be 10000 - 10 * 4 pi / 2e-3 < 0
    assert 10_000.0 - 10.0 * FOUR_PI / 2.0e-3 < 0
    with pytest.raises(SimulationError, match="even without constant friction"):
        set_friction_offset(low, rated, lambda *_: None)
    assert set_friction_offset(low, rated, lambda *_: None, clamp=True) == 0.0
    ok = _FakeEngine(201.0)  # 1 N m over: A grows by 1 N m x 4 pi / V_d, clamped or not
    for clamp in (False, True):
        a = set_friction_offset(ok, rated, lambda *_: None, clamp=clamp)
        assert a == pytest.approx(10_000.0 + FOUR_PI / 2.0e-3)
