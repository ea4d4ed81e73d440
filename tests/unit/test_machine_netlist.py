"""A machine file names its circuit's netlist (issue 22): the one the shipped kernel is generated from is accepted
by name or by a path to the same content; any other is refused in one line naming it and what is allowed."""

import copy

import pytest
import yaml
from cli_helpers import cli

from mobilecosim.errors import InputError, ParameterError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.netlist import GENERATED, SHIPPED, generated_netlist, load_netlist
from mobilecosim.machine import Machine

DOC = {
    "kind": "machine",
    "name": "mine",
    "engine": {"set": "yanmar_4tnv98", "datasheet": "yanmar_4tnv98"},
    "pump": "casappa_lvp84",
    "circuit": "ls_default",
}


def test_registry_names_the_kernel_the_shipped_netlist_is_generated_into():
    assert GENERATED[SHIPPED] == K.__name__ and K.NETLIST == SHIPPED
    assert generated_netlist(SHIPPED) == SHIPPED


def test_machine_names_its_netlist_by_name_or_path(tmp_path):
    plain = Machine.from_dict(DOC)
    assert plain.netlist == SHIPPED and plain.attrs()["circuit_netlist"] == SHIPPED
    by_name = Machine.from_dict({**DOC, "circuit": {"netlist": SHIPPED}})  # set: the one of the netlist's name
    assert by_name.params("circuit").name == "ls_default" and by_name.content_hash() == plain.content_hash()
    (tmp_path / "mine_net.yaml").write_text(yaml.safe_dump(load_netlist(SHIPPED)))
    by_path = Machine.from_dict(
        {**DOC, "circuit": {"netlist": "mine_net.yaml", "set": "ls_default"}}, base_dir=tmp_path
    )
    assert by_path.netlist == SHIPPED
    rebuilt = Machine.from_resolved(by_path.resolved())
    assert rebuilt.netlist == SHIPPED and rebuilt.content_hash() == plain.content_hash()


def test_a_netlist_without_generated_kernel_is_refused_in_one_line(tmp_path):
    net = copy.deepcopy(load_netlist(SHIPPED))
    net["instances"] = [i for i in net["instances"] if i["name"] != "relief"]  # another circuit
    (tmp_path / "no_relief.yaml").write_text(yaml.safe_dump(net))
    with pytest.raises(InputError, match=r"netlist '.*no_relief.yaml' \(name 'ls_default'\) has no generated kernel"):
        generated_netlist(tmp_path / "no_relief.yaml")
    with pytest.raises(ParameterError) as e:
        Machine.from_dict({**DOC, "circuit": {"netlist": "no_relief.yaml"}}, origin="m.yaml", base_dir=tmp_path)
    assert str(e.value).startswith("machine file m.yaml: circuit.netlist: ") and "allowed: ls_default" in str(e.value)
    with pytest.raises(
        ParameterError, match=r"netlist 'excavator' has a standalone circuit module only .*allowed: ls_default"
    ):
        Machine.from_dict({**DOC, "circuit": {"netlist": "excavator"}})
    f = tmp_path / "machine.yaml"
    f.write_text(yaml.safe_dump({**DOC, "circuit": {"netlist": "no_relief.yaml", "set": "ls_default"}}))
    r = cli("machine", "check", str(f))
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "has no generated kernel; allowed: ls_default" in r.stderr
    (tmp_path / "bad.yaml").write_text("name: [unclosed\n")
    with pytest.raises(InputError, match="netlist '.*bad.yaml': not valid YAML"):
        generated_netlist(tmp_path / "bad.yaml")
