"""Messages in the user's units (issue 13): a value the user gave is named in the error with the key (or CLI
option) and the unit the user used, one test per validator family: scenario files, study configs, CLI options,
parameter sets. (Machine files: issue 8.)"""

import json
import re

import pytest
import yaml
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.cli._common import in_user_words
from mobilecosim.cosim.scenario import Scenario, scenario_limits
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.errors import InputError, ParameterError, check_range
from mobilecosim.params.schema import resolve_set_path
from mobilecosim.studies.config import StudyConfig

SI_UNITS = re.compile(r"\b(Pa|m3/s|rad/s)\b")  # what the user did not write


@pytest.fixture(scope="module")
def system():
    return CoupledSystem.default()


# ---- scenario files -----------------------------------------------------------------------------------------
def _scenario(tmp_path, **kw):
    d = {"name": "t", "duration_s": 1.0, "target_speed_rpm": 2000.0, "flow_demand_l_min": 60.0, **kw}
    f = tmp_path / "sc.yaml"
    f.write_text(yaml.safe_dump(d))
    return f


@pytest.mark.parametrize(
    "kw, needle",
    [
        # 360 bar passes the file's own range but not the circuit's: said in bar under the file's key, never in Pa
        ({"load_pressure_bar": 360.0}, "load_pressure_bar=360 bar is out of range: allowed [0, 350] bar"),
        (
            {"flow_demand_l_min": [[0, 60], [2, 60], [2, 299]]},
            "flow_demand_l_min=299 l/min at t=2 s is out of range: allowed [0, 250] l/min",
        ),
        ({"target_speed_rpm": 700.0}, "target_speed_rpm=700 r/min is out of range: allowed [800, 2600] r/min"),
        # the initial speed is held to the engine's range too, as the target speed
        ({"initial_speed_rpm": 3000.0}, "initial_speed_rpm=3000 r/min is out of range: allowed [800, 2600] r/min"),
        ({"duration_s": -1.0}, "duration_s=-1 s is out of range: allowed (0, 3600] s"),
    ],
)
def test_scenario_value_out_of_range_is_reported_in_the_files_key_and_unit(tmp_path, system, kw, needle):
    sc_file = _scenario(tmp_path, **kw)
    with pytest.raises(InputError) as ei:
        system.simulate(Scenario.from_yaml(sc_file))
    msg = str(ei.value)
    assert needle in msg and str(sc_file) in msg
    assert not SI_UNITS.search(msg), msg


def test_scenario_limits_come_from_the_system(system):
    lim = scenario_limits(system)
    assert lim["target_speed_rpm"][:2] == system.engine.speed_range_rpm
    # the flow limit is what the fully open valve passes at the nominal margin: the valve area for it is the
    # largest area (to the 0.1 l/min the limit is rounded down to)
    from mobilecosim.units import L_MIN_M3_S

    a = system.circuit.valve_area_for_flow(lim["flow_demand_l_min"][1] * L_MIN_M3_S)
    assert a == pytest.approx(system.circuit.circuit.valve_area_max_m2, rel=1e-3)
    assert a <= system.circuit.circuit.valve_area_max_m2


# ---- study configs ------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kw, needle",
    [
        ({"p_ls_max_bar": 380.0}, "p_ls_max_bar=380 bar is out of range: allowed (0, 350] bar"),
        ({"flow_min_l_min": -5.0}, "flow_min_l_min=-5 l/min is out of range: allowed (0, 400] l/min"),
        ({"speed_step_rpm": 0.0}, "speed_step_rpm=0 r/min is out of range: allowed (0, 500] r/min"),
        ({"steady": {"max_time_s": 0.05}}, "steady.max_time_s=0.05 s is out of range: allowed (0.1, 600] s"),
        ({"margin_bar": -3.0}, "margin_bar=-3 bar is out of range: allowed > 0 bar"),
        ({"p_ls_min_bar": 300.0}, "p_ls_min_bar=300 bar > p_ls_max_bar=250 bar"),
    ],
)
def test_study_config_value_out_of_range_is_reported_in_the_configs_key_and_unit(tmp_path, kw, needle):
    f = tmp_path / "cfg.yaml"
    f.write_text(yaml.safe_dump(kw))
    with pytest.raises(InputError) as ei:
        StudyConfig.from_yaml(f)
    assert needle in str(ei.value) and str(f) in str(ei.value)


@pytest.mark.parametrize(
    "kw, method, needle",
    [
        ({"speed_max_rpm": 2500.0}, "simulated", "speed_max_rpm=2500 r/min is outside the pump's speed range"),
        ({"baselines_rpm": [1500.0, 3000.0]}, "simulated", "baselines_rpm[1]=3000 r/min is outside the engine's range"),
        ({"speed_min_rpm": 900.0}, "fast", "speed_min_rpm=900 r/min is outside the speed range of the fast path's"),
    ],
)
def test_study_config_checked_against_the_system(tmp_path, system, kw, method, needle):
    f = tmp_path / "cfg.yaml"
    f.write_text(yaml.safe_dump(kw))
    cfg = StudyConfig.from_yaml(f)
    with pytest.raises(InputError) as ei:
        cfg.check_system(system, method)
    assert needle in str(ei.value) and str(f) in str(ei.value)


# ---- CLI options --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "args, needle",
    [
        (
            ["pump", "steady", "--p-ls", "400", "--flow", "60", "--speed", "1800"],
            "--p-ls=400 bar is out of range: allowed [0, 350] bar",
        ),
        (["pump", "steady", "--p-ls", "100", "--flow", "60", "--speed", "5000"], "--speed=5000 r/min is out of range"),
        (["pump", "max-flow", "--speed", "1800", "--p-ls", "360"], "--p-ls=360 bar is out of range"),
        (["engine", "point", "--speed", "3000", "--fuel", "40"], "--speed=3000 r/min is out of range"),
        (["engine", "full-load", "--ca-step", "10"], "--ca-step=10 deg CA is out of range: allowed [0.05, 5] deg CA"),
        (["engine", "map", "--out", "unused", "--speed-step", "5"], "--speed-step=5 r/min is out of range"),
        (["hydraulics", "step-test", "--dt", "1"], "--dt=1 s is out of range: allowed [1e-09, 0.01] s"),
        (["hydraulics", "step-test", "--t-end", "10"], "--t-end=10 s is out of range"),
    ],
)
def test_cli_option_out_of_range_is_reported_by_the_option_and_its_unit(args, needle):
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 2, r.output
    assert needle in r.output and "Traceback" not in r.output


def test_an_internal_quantity_keeps_its_own_name():
    """Only the value the user gave is relabelled: an error about another quantity under the same name (here a
    speed the API derived, not the --speed given) keeps the API's key."""

    def cmd(speed: float = __import__("typer").Option(..., "--speed")):
        pass

    err = check_range_error("speed_rpm", 2450.0, 800.0, 2400.0)
    assert str(in_user_words(err, cmd, {"speed": 2450.0})).startswith("--speed=2450 r/min")
    assert str(in_user_words(err, cmd, {"speed": 1200.0})).startswith("speed_rpm=2450 r/min")


def check_range_error(*args):
    try:
        check_range(*args, unit="r/min")
    except InputError as exc:
        return exc
    raise AssertionError("no error")


def test_cli_json_output_untouched_by_relabelling():
    r = CliRunner().invoke(app, ["pump", "max-flow", "--speed", "1800", "--json"])
    assert r.exit_code == 0 and json.loads(r.output)["speed_rpm"] == 1800.0


# ---- parameter sets -----------------------------------------------------------------------------------------
def test_parameter_set_value_out_of_range_is_reported_in_its_key_and_unit(tmp_path):
    d = yaml.safe_load(resolve_set_path("engine", "yanmar_4tnv98").read_text())
    d["parameters"]["bore_m"]["value"] = 0.9
    d["parameters"]["p_ambient_Pa"]["value"] = -5.0
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(d))
    from mobilecosim.engine import Engine

    with pytest.raises(ParameterError) as ei:
        Engine.from_set(f)
    msg = str(ei.value)
    assert "bore_m=0.9 m is out of range: allowed (0.03, 0.3] m" in msg
    assert "p_ambient_Pa=-5 Pa is out of range" in msg  # the set's keys are SI: Pa is the unit written
