"""--machine on every command that builds a component or the coupled system; fitted sets never written into the
package; the second machine through the component commands."""

import json
from pathlib import Path

import pytest
from cli_helpers import cli as _cli

import mobilecosim
from mobilecosim.machine import load_machine

COMMANDS = [
    ("simulate",),
    ("study", "steady-map"),
    ("study", "sensitivity"),
    ("study", "cycle"),
    ("governor", "tune"),
    ("governor", "check"),
    ("engine", "full-load"),
    ("engine", "point"),
    ("engine", "part-load"),
    ("engine", "calibrate"),
    ("engine", "report"),
    ("pump", "steady"),
    ("pump", "maps"),
    ("pump", "check"),
    ("pump", "max-flow"),
    ("pump", "fit-pact"),
    ("pump", "fit-losses"),
    ("hydraulics", "step-test"),
]


@pytest.mark.parametrize("cmd", COMMANDS, ids=" ".join)
def test_every_command_takes_machine(cmd):
    r = _cli(*cmd, "--help")
    assert r.returncode == 0 and "--machine" in r.stdout, r.stdout


@pytest.mark.parametrize("cmd", [("engine", "calibrate"), ("governor", "tune"), ("pump", "fit-pact")], ids=" ".join)
def test_fitted_sets_are_never_written_into_the_package(cmd):
    target = Path(mobilecosim.__file__).parent / "params" / "sets" / "x.yaml"
    r = _cli(*cmd, "--out", target)
    assert r.returncode == 2 and "lies inside the installed package" in r.stderr
    assert not target.exists()


def test_second_machine_through_the_component_commands(tmp_path):
    r = _cli("engine", "point", "--machine", "perkins_ad3152_ls45", "--speed", "1300", "--fuel", "45", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    # the command runs the second machine's own engine: its torque is the API's for that machine, to the bit
    api = load_machine("perkins_ad3152_ls45").engine().run_point(1300.0, 45.0)
    assert d["torque_Nm"] == api.torque_Nm
    r = _cli("pump", "max-flow", "--machine", "perkins_ad3152_ls45", "--speed", "2000", "--json")
    assert r.returncode == 0, r.stderr
    assert 80.0 < json.loads(r.stdout)["max_flow_l_min"] < 90.0  # 45 cm3/rev x 2000 r/min = 90 l/min geometric
    r = _cli("hydraulics", "step-test", "--machine", "perkins_ad3152_ls45", "--t-end", "0.1", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["max_pressure_error_bar"] < 1.0  # the default solver's accuracy (issue 3)
    r = _cli("engine", "report", "--machine", "perkins_ad3152_ls45", "--out", tmp_path / "rep")
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "rep" / "machine.json").read_text())["name"] == "perkins_ad3152_ls45"
    assert (tmp_path / "rep" / "engine_power_torque.png").stat().st_size > 10_000
