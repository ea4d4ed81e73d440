"""Messages about bad input (issue 19): machine overrides that are not numbers, quoted numbers, the user's own key
form in suggestions, one-line YAML errors, StudyConfig built in code, and a missing FMU reported before any
model module is needed."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.errors import InputError, MobilecosimError
from mobilecosim.machine import Machine
from mobilecosim.studies.config import StudyConfig


def _machine(overrides: dict) -> dict:
    return {
        "name": "t",
        "engine": {"set": "yanmar_4tnv98", "datasheet": "yanmar_4tnv98"},
        "pump": {"set": "casappa_lvp84", "overrides": overrides},
        "circuit": "ls_default",
    }


def _error(overrides: dict) -> str:
    with pytest.raises(MobilecosimError) as ei:
        Machine.from_dict(_machine(overrides))
    return str(ei.value)


@pytest.mark.parametrize("value,shown", [("abc", "'abc'"), (None, "null")])
def test_an_override_that_is_not_a_number_says_so(value, shown):
    """Before: "pump.displacement_max_cm3_rev='abc' is out of range" (the wrong reason)."""
    msg = _error({"displacement_max_cm3_rev": value})
    assert f"pump.displacement_max_cm3_rev={shown} is not a number (allowed (1, 1000) cm3/rev)" in msg, msg
    assert "out of range" not in msg


def test_an_override_out_of_range_keeps_its_reason():
    msg = _error({"displacement_max_cm3_rev": 5000})
    assert "pump.displacement_max_cm3_rev=5000 cm3/rev is out of range: allowed (1, 1000) cm3/rev" in msg, msg


def test_a_quoted_number_in_an_override_is_the_number():
    """Data sheets and scenarios accept "63" for 63 (pydantic's lax mode); overrides in another unit did not."""
    quoted = Machine.from_dict(_machine({"displacement_max_cm3_rev": "63"}))
    plain = Machine.from_dict(_machine({"displacement_max_cm3_rev": 63}))
    assert quoted.params("pump").displacement_max_m3_rev == plain.params("pump").displacement_max_m3_rev == 63e-6
    assert quoted.content_hash() == plain.content_hash()


def test_an_unknown_override_key_is_answered_in_the_users_unit():
    """Before: "did you mean 'displacement_max_m3_rev'?" for a misspelt cm3/rev key."""
    msg = _error({"displacment_max_cm3_rev": 63})
    assert "unknown key 'pump.displacment_max_cm3_rev'; did you mean 'displacement_max_cm3_rev'?" in msg, msg


def test_a_yaml_syntax_error_is_one_line_with_line_and_column(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("kind: machine\nname: t\n  circuit: ls_default\n")
    with pytest.raises(MobilecosimError) as ei:
        Machine.load(f)
    msg = str(ei.value)
    assert "\n" not in msg
    assert msg.startswith(f"machine file {f}:3:10 is not valid YAML: mapping values are not allowed here"), msg
    r = CliRunner().invoke(app, ["machine", "check", str(f)])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1, r.output


def test_a_yaml_error_in_a_study_config_is_one_line(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("n_p_ls: [1, 2\n")
    with pytest.raises(InputError) as ei:
        StudyConfig.from_yaml(f)
    assert "\n" not in str(ei.value) and f"{f}:2:1 is not valid YAML" in str(ei.value), str(ei.value)


@pytest.mark.parametrize(
    "kw,message",
    [
        ({"n_p_ls": 0}, "n_p_ls=0 is out of range: allowed [1, 200]"),
        ({"steady": {"window_cycles": 0}}, "steady.window_cycles=0 engine cycles is out of range: allowed [1, 100]"),
        ({"n_p_lss": 3}, "unknown key 'n_p_lss'; did you mean 'n_p_ls'?"),
    ],
)
def test_study_config_in_code_raises_one_line_input_error(kw, message):
    """Before: pydantic's raw ValidationError (four lines and a link)."""
    with pytest.raises(InputError) as ei:
        StudyConfig(**kw)
    assert str(ei.value).startswith(message) and "\n" not in str(ei.value), str(ei.value)


def test_study_config_file_messages_are_unchanged():
    with pytest.raises(InputError) as ei:
        StudyConfig.from_dict({"n_p_ls": 0}, "c.yaml")
    assert str(ei.value) == "study config c.yaml: n_p_ls=0 is out of range: allowed [1, 200]"


def test_a_missing_fmu_is_reported_before_the_scenario_is_built(tmp_path, monkeypatch):
    """The FMU path is checked from the YAML alone, before the model's modules and the machine are needed."""

    def boom(*a, **k):
        raise AssertionError("the scenario was built (model modules imported) before the file check")

    monkeypatch.setattr("mobilecosim.cosim.scenario.Scenario.from_yaml", boom)
    monkeypatch.setattr("mobilecosim.cli.cosim.load_system", boom)
    sc = tmp_path / "sc.yaml"
    sc.write_text(
        "name: s\nduration_s: 0.5\ntarget_speed_rpm: 1500\nexternal:\n  - fmu: gone.fmu\n"
        "    period_s: 0.01\n    outputs: {y: p_load_Pa}\n"
    )
    r = CliRunner().invoke(app, ["simulate", str(sc), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert r.output.strip() == (
        f"error: scenario {sc}: external[0].fmu=gone.fmu: FMU file {tmp_path / 'gone.fmu'} does not exist"
    ), r.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("value,shown", [(None, "null"), ("fast", "'fast'")])
def test_a_non_number_under_an_si_key_says_so_too(value, shown):
    """An override in the set's own key and unit: the same reason, with the allowed range."""
    msg = _error({"speed_max_rpm": value})
    assert f"pump.speed_max_rpm={shown} is not a number (allowed (0, 6000) r/min)" in msg, msg


def test_a_quoted_number_under_an_si_key_is_the_number():
    m = Machine.from_dict(_machine({"speed_max_rpm": "2500"}))
    assert m.params("pump").speed_max_rpm == 2500.0
