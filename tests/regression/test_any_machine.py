"""Regression (issue 19, "any machine, really"): limits follow the machine, not the paper's.

Before the fix: a scenario's target_speed_rpm was refused above 2600 r/min on every machine; `machine check` said
nothing of a pump driven beyond its speed range or of a 4-cylinder governor window on a 3-cylinder engine; a data
sheet with an NA BMEP of 19 bar failed with a long line about internal arrays; the shaft had no pump drive ratio.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml
from numba import njit
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.control.governor import GS_SIZE as CK_GS_SIZE
from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.driveline.shaft import load_shaft
from mobilecosim.engine.datasheet import load_datasheet, plausibility
from mobilecosim.machine import Machine

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "made_up_3cyl"


def _sheet(tmp_path, **changes):
    doc = yaml.safe_load((EXAMPLE / "datasheet.yaml").read_text())
    for k, v in changes.items():
        doc["parameters"][k]["value"] = v
    p = tmp_path / "datasheet.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def _machine(tmp_path, **top):
    doc = yaml.safe_load((EXAMPLE / "machine_uncalibrated.yaml").read_text())
    doc.update(top)
    p = tmp_path / "machine.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def test_scenario_speed_range_is_the_machines_not_the_papers():
    sc = Scenario.from_dict({"duration_s": 0.1, "target_speed_rpm": 3000.0})  # refused (> 2600) before
    assert sc.profile("target_speed_rpm")[0, 1] == 3000.0


def test_implausible_bmep_is_one_line_in_the_sheets_keys(tmp_path):
    _sheet(tmp_path, max_torque_Nm=242.0)  # 1.6 l NA: BMEP 19 bar
    r = CliRunner().invoke(app, ["machine", "check", str(_machine(tmp_path))])
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert "\n" not in line and len(line) < 300, line
    assert "max_torque_Nm = 242" in line and "BMEP 19.0 bar" in line and "Heywood" in line and "7-9 bar" in line


def test_plausible_sheets_pass():
    for name in ("yanmar_4tnv98", "perkins_ad3152"):
        errors, _ = plausibility(load_datasheet(name))
        assert errors == []
    errors, warns = plausibility(load_datasheet(str(EXAMPLE / "datasheet.yaml")))
    assert errors == [] and warns == []


def test_machine_check_warns_of_limits_that_do_not_fit(tmp_path):
    _sheet(tmp_path)
    gov = {"set": "perkins_ad3152", "overrides": {"speed_window_deg": 180.0}}  # a 4-cylinder value
    m = Machine.load(_machine(tmp_path, governor=gov))
    _, warns = m.consistency()
    text = "\n".join(warns)
    assert "speed_window_deg = 180" in text and "3-cylinder" in text and "240 deg CA" in text
    assert "over-speed limit speed_max_rpm = 2700" in text  # engine up to 3400 r/min, driveline 2700
    assert "pump 'a10vso45_class'" in text and "pump_drive_ratio_1 = 1" in text
    # the example machine's 0.8 drive keeps the rated speed in the pump's range; only the +200 r/min margin
    # above full-load (3400 r/min) is beyond it
    _, warns = Machine.load(EXAMPLE / "machine.yaml").consistency()
    assert len(warns) == 1 and "[640, 2720]" in warns[0]


def test_drive_ratio_default_is_one():
    assert load_shaft("default").pump_drive_ratio_1 == 1.0
    assert Machine.load(EXAMPLE / "machine.yaml").shaft().pump_drive_ratio_1 == 0.8


@njit
def _engine_const(state, p, tab, omega, fuel, soi, h, dth, acc):
    return 50.0


@njit
def _pump_linear(x, p, tab, omega, u, dt, n, acc):
    acc[0] = omega  # the speed the circuit was run at
    return 0.1 * omega  # its torque at the pump shaft [N m]


@njit
def _fl(tab, omega):
    return 0.0


@pytest.mark.parametrize("ratio", [1.0, 0.8])
def test_drive_ratio_runs_the_pump_at_ratio_times_speed_and_reflects_its_torque(ratio):
    omega = 300.0
    gov_p = np.array([0.0, 0.0, 1.0, 0.0, 1.0, 0.0])  # kp, ki, Tt, rack min, rack max, no speed window
    gov_s = np.zeros(CK_GS_SIZE)
    shaft_p = np.array([1.0, 1.0, 1e4, ratio])
    shaft_s = np.array([omega])
    rec = np.zeros((1, CK.RC_FIXED + 1))
    hyd_acc = np.zeros(1)
    pt, pv = np.zeros((1, 1)), np.zeros((1, 1))
    st, _ = CK.run_ticks(
        _engine_const,
        np.zeros(1),
        np.zeros(1),
        np.zeros(1),
        np.zeros(0),
        -1,
        _pump_linear,
        np.zeros(1),
        np.zeros(1),
        np.zeros(1),
        np.zeros(1),
        hyd_acc,
        -1,
        _fl,
        _fl,
        gov_s,
        gov_p,
        shaft_s,
        shaft_p,
        pt,
        pv,
        np.array([1]),
        np.array([CK.DEST_EXT_TORQUE]),
        0.0,
        0,
        1,
        2e-3,
        1,
        0.01,
        np.zeros(0, dtype=np.int64),
        rec,
        np.zeros(CK.MA_SIZE),
        np.zeros(CK.EXT_HYD_U0 + 1),
        np.zeros(CK.EXT_HYD_U0 + 1, dtype=np.int64),
    )
    assert st == CK.ST_OK
    assert hyd_acc[0] == ratio * omega  # pump speed
    assert rec[0, CK.RC_T_PUMP] == ratio * (0.1 * ratio * omega)  # torque on the engine shaft
    if ratio == 1.0:
        assert rec[0, CK.RC_T_PUMP] == 0.1 * omega  # exact at ratio 1


def test_full_load_curve_below_zero_is_one_line(tmp_path):
    # a maximum torque just below the rated speed: the two-point parabola falls below zero at 1000 r/min
    _sheet(tmp_path, max_torque_speed_rpm=2800.0, max_torque_Nm=95.0)
    r = CliRunner().invoke(app, ["machine", "check", str(_machine(tmp_path))])
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert "\n" not in line and len(line) < 400, line  # was 1227 characters of internal arrays
    assert "max_torque_speed_rpm = 2800" in line and "full_load_speed_min_rpm" in line


@pytest.mark.slow
def test_made_up_machine_runs_at_its_rated_speed():
    """The made-up 3-cylinder machine at 3000 r/min (refused before: target_speed_rpm <= 2600, and no drive ratio
    to keep the pump in its range) with a 120 bar, 60 l/min load: it completes, the governor holds the speed, and
    the energy chain closes with the pump's torque reflected through the 0.8 drive (a torque not reflected would
    leave 20 % of the pump shaft work unaccounted)."""
    sysm = CoupledSystem.from_machine(Machine.load(EXAMPLE / "machine.yaml"))
    sc = Scenario.from_yaml(EXAMPLE / "rated_speed.yaml")
    ds = sysm.simulate(sc)
    assert bool(ds.attrs["completed"])
    t = ds.time_s.values
    # PI governor: no steady error. The last 0.1 s holds 7.5 firing intervals (3 cylinders at 3000 r/min) of a
    # ripple of about +-19 r/min (2974-3012 r/min measured), so the part interval biases the mean by up to
    # 19/7.5 = 2.5 r/min; 0.2 % (6 r/min) leaves room for the end of the recovery (measured: 3000.26 r/min)
    assert ds.speed_rpm.values[t > 0.9].mean() == pytest.approx(3000.0, rel=2e-3)
    assert ds.attrs["energy_balance_error_pct"] < 0.1  # the tolerance of the other coupled runs
    w_pump = ds.attrs["shaft_work_pump_J"]  # sum of (0.8 T_pump) omega h on the engine shaft
    w_circuit = float(ds.hyd_acc_shaft_work_J.values[-1])  # the circuit's own T_pump (0.8 omega) dt
    assert w_pump == pytest.approx(w_circuit, rel=1e-6)
