"""Machine files: resolution, provenance, rebuild from the resolved content, and errors in the user's unit and key."""

import json

import pytest
import yaml
from cli_helpers import cli

from mobilecosim.errors import MobilecosimError, ParameterError
from mobilecosim.machine import DEFAULT_MACHINE, Machine, available_machines

PAPER = {
    "kind": "machine",
    "name": "mine",
    "description": "test machine",
    "engine": {"set": "yanmar_4tnv98", "datasheet": "yanmar_4tnv98"},
    "pump": "casappa_lvp84",
    "circuit": "ls_default",
}


def test_shipped_machines_and_default():
    names = available_machines()
    assert DEFAULT_MACHINE == "paper_yanmar_casappa" and {"paper_yanmar_casappa", "perkins_ad3152_ls45"} <= set(names)
    m = Machine.load()
    assert m.name == DEFAULT_MACHINE and m.calibrated
    assert m.engine().params.name == "yanmar_4tnv98" and m.circuit().pump.name == "casappa_lvp84"
    assert m.governor().params.name == "default" and m.shaft().name == "default"
    assert m.datasheet.rated_power_kW == 46.3


def test_resolved_lists_every_parameter_and_rebuilds_the_same_machine():
    m = Machine.load("perkins_ad3152_ls45")
    r = json.loads(json.dumps(m.resolved()))  # JSON-serialisable
    assert set(r["components"]) == {
        "datasheet",
        "engine",
        "pump",
        "circuit",
        "fluid",
        "governor",
        "driveline",
        "solver",
    }
    e = r["components"]["pump"]["parameters"]["displacement_max_m3_rev"]
    assert e["value"] == 4.5e-5 and "RE 92711" in e["source"] and e["set"] == "a10vso45_class"
    for comp in r["components"].values():
        assert all(p["source"].strip() for p in comp["parameters"].values())
    m2 = Machine.from_resolved(r)
    assert m2.content_hash() == m.content_hash() == r["content_hash"]
    for c in ("engine", "pump", "circuit", "fluid", "governor", "driveline", "solver", "datasheet"):
        assert m2.params(c).model_dump() == m.params(c).model_dump(), c
    assert m.content_hash() != Machine.load().content_hash()


def test_hash_is_of_the_content_not_of_names_or_paths(tmp_path):
    f = tmp_path / "same.yaml"
    f.write_text(yaml.safe_dump({**PAPER, "name": "another_name", "description": "other words"}))
    assert Machine.load(f).content_hash() == Machine.load().content_hash()
    changed = Machine.from_dict(
        {**PAPER, "pump": {"set": "casappa_lvp84", "overrides": {"displacement_max_cm3_rev": 85}}}
    )
    assert changed.content_hash() != Machine.load().content_hash()


def test_overrides_and_inline_sets_in_user_units(tmp_path):
    m = Machine.from_dict(
        {
            **PAPER,
            "pump": {
                "set": "casappa_lvp84",
                "overrides": {
                    "displacement_max_cm3_rev": 63,
                    "swash_damping_Nms_rad": {"value": 6.0, "source": "my bench test"},
                },
            },
            "circuit": {"set": "ls_default", "overrides": {"margin_setting_bar": 20, "pc_setting_bar": 250}},
        }
    )
    pu, c = m.params("pump"), m.params("circuit")
    assert pu.displacement_max_m3_rev == pytest.approx(63e-6) and pu.sources["swash_damping_Nms_rad"] == "my bench test"
    assert "override in machine file" in pu.sources["displacement_max_m3_rev"]
    assert c.margin_setting_Pa == pytest.approx(20e5) and c.pc_setting_Pa == pytest.approx(250e5)
    assert m.resolved()["components"]["circuit"]["parameters"]["margin_setting_Pa"]["set"] == "override"
    assert m.resolved()["components"]["circuit"]["parameters"]["dp_laminar_Pa"]["set"] == "ls_default"


@pytest.mark.parametrize(
    "component, key, value, message",
    [
        (
            "pump",
            "displacement_max_cm3_rev",
            2000,
            "pump.displacement_max_cm3_rev=2000 cm3/rev is out of range: allowed (1, 1000) cm3/rev",
        ),
        ("circuit", "pc_setting_bar", 600, "circuit.pc_setting_bar=600 bar is out of range: allowed (20, 500) bar"),
        (
            "fluid",
            "temperature_degC",
            200,
            "fluid.temperature_degC=200 degC is out of range: allowed (-23.15, 146.85) degC",
        ),
        (
            "pump",
            "displacement_max_m3_rev",
            2e-3,
            "pump.displacement_max_m3_rev=0.002 m^3/rev is out of range: allowed (1e-06, 0.001) m^3/rev",
        ),
    ],
)
def test_errors_name_the_key_value_and_range_in_the_users_unit(component, key, value, message):
    base = {"pump": "casappa_lvp84", "circuit": "ls_default", "fluid": "iso_vg46_50C"}[component]
    doc = {**PAPER, component: {"set": base, "overrides": {key: value}}}
    with pytest.raises(ParameterError) as ei:
        Machine.from_dict(doc, origin="m.yaml")
    assert message in str(ei.value) and "m.yaml" in str(ei.value)


@pytest.mark.parametrize(
    "doc, message",
    [
        ({**PAPER, "pumps": "casappa_lvp84"}, "unknown key 'pumps'; did you mean 'pump'?"),
        ({k: v for k, v in PAPER.items() if k != "circuit"}, "circuit: Field required"),
        ({**PAPER, "pump": "no_such_pump"}, "no pump parameter set named 'no_such_pump'"),
        ({**PAPER, "engine": {"set": "yanmar_4tnv98", "datasheet": "perkins_ad3152"}}, "disagree on n_cylinders_1"),
        (
            {**PAPER, "pump": {"set": "casappa_lvp84", "overrides": {"displacement_max_cm3": 84}}},
            "unknown key 'pump.displacement_max_cm3'; did you mean 'displacement_max_m3_rev'?",
        ),
    ],
)
def test_bad_machine_files_are_one_clear_error(doc, message):
    with pytest.raises(MobilecosimError) as ei:
        Machine.from_dict(doc)
    assert message in str(ei.value)


def test_unknown_machine_lists_the_shipped_ones():
    with pytest.raises(
        ParameterError, match="shipped machines: .*paper_yanmar_casappa.*Did you mean 'paper_yanmar_casappa'"
    ):
        Machine.load("paper_yanmar_casapa")


def test_engine_from_a_data_sheet_alone_must_be_calibrated_first():
    m = Machine.from_dict({**PAPER, "engine": {"datasheet": "perkins_ad3152"}})
    assert not m.calibrated
    with pytest.raises(ParameterError, match="engine calibrate --machine"):
        m.engine()
    assert m.engine(calibrated=False).params.bore_m == pytest.approx(0.09144)


def test_machine_check_cli_reports_in_the_users_unit(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(
        yaml.safe_dump({**PAPER, "pump": {"set": "casappa_lvp84", "overrides": {"displacement_max_cm3_rev": 0.5}}})
    )
    r = cli("machine", "check", str(f))
    assert r.returncode == 2
    assert "pump.displacement_max_cm3_rev=0.5 cm3/rev is out of range: allowed (1, 1000) cm3/rev" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(PAPER))
    r = cli("machine", "check", str(good))
    assert r.returncode == 0 and "valid" in r.stdout


def test_machine_list_and_show_json():
    r = cli("machine", "list", "--json")
    assert r.returncode == 0 and {row["name"] for row in json.loads(r.stdout)} >= {"paper_yanmar_casappa"}
    r = cli("machine", "show", "perkins_ad3152_ls45", "--json")
    assert r.returncode == 0
    assert json.loads(r.stdout)["components"]["datasheet"]["parameters"]["rated_speed_rpm"]["value"] == 2000.0


def test_a_system_assembled_in_code_has_its_machine():
    """CoupledSystem built from components (no machine file): its machine is made of those components, with the
    shipped data sheet of the engine set's name when there is one, and none otherwise."""
    from mobilecosim.control.governor import Governor
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.driveline.shaft import load_shaft
    from mobilecosim.engine import Engine
    from mobilecosim.hydraulics.circuit import Circuit

    parts = (Circuit.from_sets(), Governor.from_set(), load_shaft())
    same = CoupledSystem(Engine.from_set(), *parts)
    assert same.machine.content_hash() == Machine.load().content_hash()
    params = Engine.from_set().params.replace(cf_a_Pa=50e3)
    custom = params.from_values(params.model_dump(), sources=params.sources, name="my_engine")
    sysm = CoupledSystem(Engine(custom), *parts)
    assert sysm.machine.datasheet is None and "datasheet" not in sysm.machine.resolved()["components"]
    assert Machine.from_resolved(sysm.machine.resolved()).content_hash() == sysm.machine.content_hash()
