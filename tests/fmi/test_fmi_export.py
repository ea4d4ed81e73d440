"""Exported FMUs: model description, FMPy's validation, single FMUs in FMPy's master against the native
components, step handling, FMU state, reset, several instances and repeated instantiation in one process."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from cli_helpers import cli
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from mobilecosim.fmi import crosscheck as X
from mobilecosim.fmi.export import KINDS


@pytest.mark.parametrize("kind", KINDS)
def test_fmpy_validation_reports_nothing(fmus, kind):
    assert validate_fmu(str(fmus[kind])) == []


@pytest.mark.parametrize("kind", KINDS)
def test_every_real_has_a_unit_and_the_step_is_stated(fmus, kind):
    md = read_model_description(str(fmus[kind]))
    units = {u.name for u in md.unitDefinitions}
    reals = [v for v in md.modelVariables if v.type == "Real"]
    assert reals and all(v.unit in units and v.description for v in reals)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    step = {"engine": 2e-3, "circuit": 2.5e-4, "governor": 2e-3, "shaft": 2e-3, "machine": 2e-3}[kind]
    assert float(md.defaultExperiment.stepSize) == pytest.approx(step, rel=1e-12)
    assert "Communication step" in md.description


@pytest.mark.parametrize("kind", ["engine", "circuit", "governor"])
def test_single_fmu_in_fmpy_reproduces_the_native_component(fmus, system, short_native, kind):
    """Driven by the native run's recorded inputs, each FMU runs the same kernels on the same state: its output
    equals the native component's to rounding (1e-9 of the output range), not merely within a tolerance."""
    r = X.fmpy_single(kind, fmus[kind], short_native, system)
    assert r["max_diff_pct_of_range"] < 1e-7, r


def _instance(path, name="i"):
    md = read_model_description(str(path))
    from fmpy import extract

    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr


def _init(fmu, vr, values):
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for k, v in values.items():
        fmu.setReal([vr[k]], [v])
    fmu.exitInitializationMode()


def _run(fmu, vr, t0, n, h, out="brake_torque_Nm"):
    ys = []
    for i in range(n):
        fmu.doStep(currentCommunicationPoint=t0 + i * h, communicationStepSize=h)
        ys.append(fmu.getReal([vr[out]])[0])
    return np.array(ys)


def test_engine_step_multiple_is_substepped_and_other_steps_refused(fmus):
    fmu, vr = _instance(fmus["engine"])
    _init(fmu, vr, {"rack_1": 0.5})
    st = fmu.getFMUstate()
    two = _run(fmu, vr, 0.0, 2, 2e-3)
    w_two = fmu.getReal([vr["brake_work_J"]])[0]
    fmu.setFMUstate(st)
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=4e-3)
    one = fmu.getReal([vr["brake_torque_Nm"], vr["brake_work_J"]])
    assert one[0] == pytest.approx(two.mean(), rel=1e-12)  # the mean torque over both outer steps
    assert one[1] == pytest.approx(w_two, rel=1e-12)
    with pytest.raises(Exception, match="fmi2Discard|fmi2Error|failed"):
        fmu.doStep(currentCommunicationPoint=4e-3, communicationStepSize=3e-3)
    fmu.freeFMUstate(st)
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_state_get_set_serialize_and_reset(fmus):
    fmu, vr = _instance(fmus["engine"])
    _init(fmu, vr, {"rack_1": 0.6})
    _run(fmu, vr, 0.0, 20, 2e-3)
    st = fmu.getFMUstate()
    ser = fmu.serializeFMUstate(st)
    a = _run(fmu, vr, 0.04, 30, 2e-3)
    fmu.setFMUstate(st)
    b = _run(fmu, vr, 0.04, 30, 2e-3)
    st2 = fmu.deSerializeFMUstate(ser)
    fmu.setFMUstate(st2)
    c = _run(fmu, vr, 0.04, 30, 2e-3)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    fmu.freeFMUstate(st)
    fmu.freeFMUstate(st2)
    # reset: a new start from the same parameters gives the first run again
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["rack_1"]], [0.6])
    fmu.exitInitializationMode()
    d = _run(fmu, vr, 0.0, 50, 2e-3)
    np.testing.assert_array_equal(d[20:], a)
    fmu.terminate()
    fmu.freeInstance()


def test_two_instances_in_one_process_keep_their_own_state(fmus):
    f1, vr = _instance(fmus["engine"], "e1")
    f2, _ = _instance(fmus["engine"], "e2")
    _init(f1, vr, {"rack_1": 0.3})
    _init(f2, vr, {"rack_1": 0.8})
    y1, y2 = [], []
    for i in range(40):  # interleaved
        y1.append(_run(f1, vr, i * 2e-3, 1, 2e-3)[0])
        y2.append(_run(f2, vr, i * 2e-3, 1, 2e-3)[0])
    f3, _ = _instance(fmus["engine"], "e3")
    _init(f3, vr, {"rack_1": 0.8})
    np.testing.assert_array_equal(np.array(y2), _run(f3, vr, 0.0, 40, 2e-3))
    assert np.mean(y2) > np.mean(y1) + 50.0  # more fuel, more torque: the instances did not share state
    for f in (f1, f2, f3):
        f.terminate()
        f.freeInstance()


def test_repeated_instantiate_simulate_free_in_one_process(fmus):
    """pythonfmu 0.7 releases a reference it does not own at each instantiation; the entry script balances it
    (mobilecosim.fmi.export). 30 cycles of the governor FMU in a fresh process exit cleanly with equal results
    (benchmarks/fmi_cycles.py runs 1000 of the engine FMU and reports the memory)."""
    code = (
        f"from fmpy import simulate_fmu\nres=set()\n"
        f"for i in range(30):\n"
        f"    r = simulate_fmu({str(fmus['governor'])!r}, stop_time=0.02, step_size=0.002, "
        f"start_values={{'omega_target_rad_s': 210.0, 'start_rack_1': 0.4}})\n"
        f"    res.add(float(r['rack_1'][-1]))\n"
        f"assert len(res) == 1, res\nprint('ok', res)\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and p.stdout.startswith("ok"), p.stderr[-2000:]


def test_machine_fmu_reproduces_the_native_coupled_run(fmus, system):
    """The whole-machine FMU runs the native master inside: at constant inputs from its steady start it matches
    a native run of the same scenario (same start, same loop) to rounding."""
    from mobilecosim.cosim.scenario import Scenario

    sc = Scenario.from_dict(
        {"name": "c", "duration_s": 0.4, "target_speed_rpm": 1800, "flow_demand_l_min": 90, "load_pressure_bar": 120}
    )
    nat = system.simulate(sc)
    res = simulate_fmu(
        str(fmus["machine"]),
        stop_time=0.4,
        step_size=0.01,
        output_interval=0.01,
        start_values={"target_speed_rad_s": 1800 * np.pi / 30, "flow_demand_m3_s": 90 / 6e4, "p_load_Pa": 120e5},
        output=["speed_rad_s", "fuel_injected_kg"],
    )
    w_nat = nat.speed_rpm.values[5::5] * np.pi / 30  # speed at the start of ticks 5, 10, ... = end of steps
    np.testing.assert_allclose(res["speed_rad_s"][1:-1], w_nat[: len(res) - 2], rtol=1e-12)
    assert res["fuel_injected_kg"][-1] == pytest.approx(nat.engine_acc_fuel_injected_kg.values[-1], rel=1e-12)


def test_cli_export_writes_a_valid_fmu_and_refuses_bad_input(tmp_path):
    out = tmp_path / "gov.fmu"
    r = cli("fmu", "export", "governor", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    assert '"validation_problems": []' in r.stdout and out.is_file()
    r = cli("fmu", "export", "pump", "--out", str(out))
    assert r.returncode == 2 and "kind 'pump' unknown" in r.stderr and "Traceback" not in r.stderr
    r = cli("fmu", "export", "engine", "--out", str(tmp_path / "e.zip"))
    assert r.returncode == 2 and "must end in .fmu" in r.stderr
    assert not (tmp_path / "e.zip").exists()


def test_cli_export_takes_the_machine(tmp_path):
    # the second machine's governor: its own set (gains tuned on that machine), named in the model description
    out = tmp_path / "gov2.fmu"
    r = cli("fmu", "export", "governor", "--machine", "perkins_ad3152_ls45", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    from fmpy import read_model_description

    assert "'perkins_ad3152'" in read_model_description(str(out)).description
    r = cli("fmu", "export", "governor", "--machine", "no_such_machine", "--out", str(out))
    assert r.returncode == 2 and "no_such_machine" in r.stderr and "Traceback" not in r.stderr
