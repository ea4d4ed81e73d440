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
    soi, _, _ = C.mbt(FakeEngine(-7.0), 1000.0, 20.0)           # "hit the SOI bracket (-5.0, 30.0)" before
    assert soi == pytest.approx(-7.0, abs=C.SOI_XTOL_DEG)


def test_a_failed_probe_narrows_the_bracket():
    eng = FakeEngine(20.0, fail_below=10.0)   # the first golden-section probe (8.4 deg) fails
    soi, _, _ = C.mbt(eng, 1500.0, 20.0)
    assert soi == pytest.approx(20.0, abs=C.SOI_XTOL_DEG)
    assert min(eng.probes) < 10.0                               # a probe failed and the search went on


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
    r = CliRunner().invoke(app, ["engine", "calibrate", "--quiet", "--json", "--machine",
                                 str(EXAMPLE / "machine_uncalibrated.yaml"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    chk = json.loads(r.stdout)
    # the calibration's own tolerances (tests/regression/test_calibration_command.py)
    assert abs(chk["rated_power_dev_pct"]) <= 2.0 and abs(chk["max_torque_dev_pct"]) <= 2.0
    assert abs(chk["bsfc_rated_dev_pct"]) <= 3.0
