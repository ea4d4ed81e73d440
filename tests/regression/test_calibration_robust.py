"""Regression (issue 19): the calibration's searches do not abort on a failed probe or on an MBT just outside the
first bracket, and a data sheet that cannot be met is named in its own keys with the BMEP it implies.

Before the fix `mbt` raised "MBT search at N r/min hit the SOI bracket (-5.0, 30.0) deg" for any optimum later
than 4.5 deg ATDC although the engine set allows injection down to soi_min_deg_btdc (-10), and any failed cycle
aborted the search. The made-up 3-cylinder engine of examples/made_up_3cyl (full-load range from 1000 r/min) failed
at 1000 r/min that way; it now calibrates (slow test below)."""

import json
from pathlib import Path
from types import SimpleNamespace

import pytest
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.engine import calibration as C
from mobilecosim.engine.datasheet import load_datasheet
from mobilecosim.errors import SimulationError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "made_up_3cyl"


class FakeEngine:
    """Torque = 100 - (soi - best)^2 N m; a cycle at soi < fail_below raises SimulationError."""

    def __init__(self, best, fail_below=-1e9, soi_range=(-10.0, 30.0)):
        self.best, self.fail_below, self.soi_range_deg_btdc = best, fail_below, soi_range
        self.probes = []

    def run_point(self, speed, fuel, soi, ca_step, state=None, rel_tol=None):
        self.probes.append(soi)
        if soi < self.fail_below:
            raise SimulationError(f"combustion not complete at exhaust valve opening (soi {soi:.2f})")
        return SimpleNamespace(torque_Nm=100.0 - (soi - self.best) ** 2, state=None)


def test_mbt_inside_the_first_bracket_is_unchanged():
    soi, tq, _ = C.mbt(FakeEngine(12.0), 2000.0, 20.0)
    assert soi == pytest.approx(12.0, abs=C.SOI_XTOL_DEG)


def test_mbt_beyond_the_first_bracket_within_the_sets_range():
    soi, _, _ = C.mbt(FakeEngine(-7.0), 1000.0, 20.0)  # "hit the SOI bracket (-5.0, 30.0)" before
    assert soi == pytest.approx(-7.0, abs=C.SOI_XTOL_DEG)


def test_a_failed_probe_narrows_the_bracket():
    eng = FakeEngine(20.0, fail_below=10.0)  # the first golden-section probe (8.4 deg) fails
    soi, _, _ = C.mbt(eng, 1500.0, 20.0)
    assert soi == pytest.approx(20.0, abs=C.SOI_XTOL_DEG)
    assert min(eng.probes) < 10.0  # a probe failed and the search went on


def test_mbt_beyond_the_allowed_range_is_named():
    with pytest.raises(C.MbtOutOfRange) as ei:
        C.mbt(FakeEngine(-14.0), 1000.0, 20.0)
    assert ei.value.side == "late" and ei.value.limit_deg == -10.0


def test_unmet_point_message_names_the_sheet_keys():
    ds = load_datasheet(str(EXAMPLE / "datasheet.yaml"))
    eng = SimpleNamespace(displacement_m3=ds.displacement_m3)
    exc = C.MbtOutOfRange("x", speed_rpm=1000.0, fuel_mg=20.0, side="late", limit_deg=-10.0, torque_Nm=80.0)
    msg = C._unmet_point_message(eng, ds, 1000.0, 78.9, exc)
    assert "\n" not in msg
    assert "full_load_speed_min_rpm" in msg and "max_torque_Nm = 98" in msg and "BMEP 6.2 bar" in msg
    assert "soi_min_deg_btdc = -10" in msg and "soi_rated_deg_btdc = 14" in msg


@pytest.mark.slow
def test_made_up_engine_calibrates_from_1000_rpm(tmp_path):
    out = tmp_path / "cal.yaml"
    r = CliRunner().invoke(
        app,
        [
            "engine",
            "calibrate",
            "--quiet",
            "--json",
            "--machine",
            str(EXAMPLE / "machine_uncalibrated.yaml"),
            "--out",
            str(out),
        ],
    )
    assert r.exit_code == 0, r.output
    chk = json.loads(r.stdout)
    # the calibration's own tolerances (tests/regression/test_calibration_command.py)
    assert abs(chk["rated_power_dev_pct"]) <= 2.0 and abs(chk["max_torque_dev_pct"]) <= 2.0
    assert abs(chk["bsfc_rated_dev_pct"]) <= 3.0


class _Params:
    def __init__(self, dur=150.0):
        self.watson_duration_deg = dur

    def replace(self, watson_duration_deg):
        return _Params(watson_duration_deg)


def _fake_duration_search(monkeypatch, soi_of_duration):
    """tune_burn_duration over a fake engine whose MBT [deg BTDC] is soi_of_duration(duration) (may raise)."""
    monkeypatch.setattr(C, "Engine", lambda params: SimpleNamespace(params=params, displacement_m3=1.6e-3))

    def fake_mbt(engine, speed, fuel, state=None):
        return soi_of_duration(engine.params.watson_duration_deg), 80.0, None

    monkeypatch.setattr(C, "mbt", fake_mbt)
    rated = C.RatedTargets(3000.0, 23.4, 78.9, 14.0)
    return C.tune_burn_duration(SimpleNamespace(params=_Params(), displacement_m3=1.6e-3), rated, lambda *_: None)


def test_duration_search_survives_an_mbt_beyond_the_soi_range_at_240_deg(monkeypatch):
    def soi(dur):  # MBT earlier than the set's 30 deg limit for long burns
        if dur > 200.0:
            raise C.MbtOutOfRange("x", speed_rpm=3000.0, fuel_mg=23.4, side="early", limit_deg=30.0, torque_Nm=80.0)
        return dur / 10.0 - 1.0

    dur, _ = _fake_duration_search(monkeypatch, soi)
    assert dur == pytest.approx(150.0, abs=C.DURATION_XTOL_DEG)


def test_duration_search_survives_a_failed_240_deg_probe(monkeypatch):
    def soi(dur):  # no converged cycle at all at the 240 deg end
        if dur > 200.0:
            raise SimulationError("no converged cycle")
        return dur / 10.0

    dur, _ = _fake_duration_search(monkeypatch, soi)
    assert dur == pytest.approx(140.0, abs=C.DURATION_XTOL_DEG)


def test_duration_search_without_a_root_names_the_sheets_timing(monkeypatch):
    with pytest.raises(C.InputError, match="soi_rated_deg_btdc = 14 deg BTDC cannot be the MBT timing"):
        _fake_duration_search(monkeypatch, lambda dur: 2.0)


def test_an_optimum_beyond_a_failed_probe_is_named_not_looped():
    eng = FakeEngine(5.0, fail_below=8.0)  # the optimum lies where the cycle fails
    with pytest.raises(SimulationError, match="where the cycle fails") as ei:
        C.mbt(eng, 1500.0, 20.0)
    assert not isinstance(ei.value, C.MbtOutOfRange)
    assert len(eng.probes) < 80


# A 1.47 l 4-cylinder NA DI Diesel rated at 5000 r/min: the full-load curve of ADVISOR's fc_ci37 map (NREL ADVISOR
# 2003, non-proprietary; "data interpreted from Heywood 1988, p. 859", fig. 15-22), torque by speed as in that file.
# Its BSFC at rated is the map's 295 g/kWh; the injection timing is not in the map: 20 deg BTDC assumed.
CI37 = "ADVISOR fc_ci37 (Heywood 1988 fig. 15-22)"
CI37_SHEET = {
    k: {"value": v, "source": CI37}
    for k, v in {
        "n_cylinders_1": 4,
        "bore_mm": 76.5,
        "stroke_mm": 80.0,
        "compression_ratio_1": 18.5,
        "rated_power_kW": 36.75,
        "rated_speed_rpm": 5000.0,
        "max_torque_Nm": 84.81,
        "max_torque_speed_rpm": 3000.0,
        "bsfc_rated_g_kWh": 295.0,
        "soi_rated_deg_btdc": 20.0,
        "full_load_speed_min_rpm": 1500.0,
        "full_load_speed_max_rpm": 5000.0,
        "full_load_points_rpm_Nm": [
            [1500.0, 70.77],
            [2000.0, 78.96],
            [2500.0, 84.22],
            [3500.0, 84.22],
            [4000.0, 81.89],
            [4500.0, 76.04],
        ],
    }.items()
}


@pytest.mark.slow
def test_engine_rated_at_5000_rpm_calibrates_past_a_failed_240_deg_probe():
    """Before: the duration search's 240 deg end put MBT beyond the SOI bracket and the error aborted the search,
    although the root lies inside (60, 240) deg."""
    from mobilecosim.engine.datasheet import DataSheet
    from mobilecosim.engine.engine import Engine
    from mobilecosim.engine.scaling import engine_params_from_datasheet

    ds = DataSheet.from_values(
        {k: e["value"] for k, e in CI37_SHEET.items()},
        sources={k: e["source"] for k, e in CI37_SHEET.items()},
        name="ci37",
    )
    lines = []
    eng, res = C.calibrate(Engine(engine_params_from_datasheet(ds)), ds, log=lines.append)
    assert any("240.000 deg -> MBT earlier than the SOI limit" in s for s in lines)
    assert 60.0 < res.watson_duration_deg < 240.0
    for n, t_model, t_target in zip(res.speeds_rpm, res.torque_Nm, res.target_torque_Nm):
        assert t_model == pytest.approx(t_target, rel=C.TORQUE_RTOL), n  # the fuel search's own tolerance


def test_an_incomplete_combustion_probe_narrows_the_bracket_too():
    """run_point reports incomplete combustion at exhaust opening (an early SOI) as InputError: a failed probe."""
    from mobilecosim.errors import InputError

    class Early(FakeEngine):
        def run_point(self, speed, fuel, soi, ca_step, state=None, rel_tol=None):
            if soi > 15.0:  # the second golden-section probe (16.6 deg) fails
                self.probes.append(soi)
                raise InputError("less than 99% of the fuel burned before exhaust valve opening")
            return super().run_point(speed, fuel, soi, ca_step, state, rel_tol)

    eng = Early(12.0)
    soi, _, _ = C.mbt(eng, 4000.0, 20.0)
    assert soi == pytest.approx(12.0, abs=C.SOI_XTOL_DEG)
    assert max(eng.probes) > 15.0


# A 6.54 l V8 air-cooled NA DI Diesel: the full-load curve of ADVISOR's fc_ci119 map (Heywood 1988 fig. 15-21, as
# CI37 above); BSFC at the rated 3200 r/min interpolated in the map (236 g/kWh at 3000, 249 at 3500 r/min); the
# injection timing is not in the map: 16 deg BTDC assumed.
CI119 = "ADVISOR fc_ci119 (Heywood 1988 fig. 15-21)"
CI119_SHEET = {
    "n_cylinders_1": 8,
    "bore_mm": 102.0,
    "stroke_mm": 100.0,
    "compression_ratio_1": 18.0,
    "rated_power_kW": 119.0,
    "rated_speed_rpm": 3200.0,
    "max_torque_Nm": 400.0,
    "max_torque_speed_rpm": 2000.0,
    "bsfc_rated_g_kWh": 241.0,
    "soi_rated_deg_btdc": 16.0,
    "full_load_speed_min_rpm": 1000.0,
    "full_load_speed_max_rpm": 3500.0,
    "full_load_points_rpm_Nm": [[1000.0, 310.0], [1500.0, 380.0], [2500.0, 392.0], [3000.0, 368.0], [3500.0, 330.0]],
}


@pytest.mark.slow
def test_engine_of_6p5_l_calibrates_at_1000_rpm():
    """Before: "MBT search at 1000 r/min hit the SOI bracket (-5.0, 30.0) deg" (its MBT there is -5.6 deg)."""
    from mobilecosim.engine.datasheet import DataSheet
    from mobilecosim.engine.engine import Engine
    from mobilecosim.engine.scaling import engine_params_from_datasheet

    ds = DataSheet.from_values(CI119_SHEET, sources={k: CI119 for k in CI119_SHEET}, name="ci119")
    eng, res = C.calibrate(Engine(engine_params_from_datasheet(ds)), ds, log=None)
    assert res.speeds_rpm[0] == 1000.0
    assert eng.params.soi_min_deg_btdc < res.soi_deg[0] < C.SOI_SEARCH_DEG[0]  # beyond the old bracket
    for n, t_model, t_target in zip(res.speeds_rpm, res.torque_Nm, res.target_torque_Nm):
        assert t_model == pytest.approx(t_target, rel=C.TORQUE_RTOL), n
