"""The package's YAML reader (:func:`mobilecosim.textio.load_yaml`): libyaml's parser (PyYAML's ``CSafeLoader``,
about ten times faster than the pure-Python one: a machine's files are a tenth of a short ``simulate``'s start-up),
giving the objects ``yaml.safe_load`` gives, and PyYAML's own errors for a text that is not valid YAML."""

from pathlib import Path

import pytest
import yaml

import mobilecosim
from mobilecosim.textio import load_yaml

PACKAGE = Path(mobilecosim.__file__).resolve().parent
SHIPPED = sorted(PACKAGE.rglob("*.yaml"))


def test_the_package_ships_yaml_files():
    assert len(SHIPPED) >= 10, SHIPPED


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_every_shipped_file_reads_as_safe_load_reads_it(path):
    text = path.read_text()
    ours, ref = load_yaml(text), yaml.safe_load(text)
    assert ours == ref
    assert repr(ours) == repr(ref)  # same types too (1 vs 1.0 vs True compare equal)


@pytest.mark.skipif(not getattr(yaml, "__with_libyaml__", False), reason="PyYAML built without libyaml")
def test_valid_text_is_parsed_by_libyaml(monkeypatch):
    # the pure-Python scanner must not run for a valid text
    def refuse(*args, **kwargs):
        raise AssertionError("pure-Python YAML scanner used")

    monkeypatch.setattr(yaml.scanner.Scanner, "check_token", refuse)
    assert load_yaml("a: 1\nb: [2.5, x, true]\n") == {"a": 1, "b": [2.5, "x", True]}


@pytest.mark.parametrize("text", ["kind: machine\nname: t\n  circuit: ls_default\n", "n_p_ls: [1, 2\n", "a: 'open\n"])
def test_invalid_text_raises_pyyaml_s_own_error(text):
    with pytest.raises(yaml.YAMLError) as ref:
        yaml.safe_load(text)
    with pytest.raises(yaml.YAMLError) as ours:
        load_yaml(text)
    assert type(ours.value) is type(ref.value)
    assert str(ours.value) == str(ref.value)
