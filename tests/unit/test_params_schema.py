"""The parameter-set loader: all-or-nothing validation with errors that name key, value and range."""

import pytest

from mobilecosim.errors import ParameterError
from mobilecosim.params.schema import P, ParameterSet, resolve_set_path


class Demo(ParameterSet):
    kind = "demo"
    bore_m: float = P(unit="m", doc="cylinder bore", gt=0.01, le=0.5)
    cylinders_1: int = P(unit="1", doc="number of cylinders", ge=1, le=16)


def _write(tmp_path, body: str):
    f = tmp_path / "set.yaml"
    f.write_text(body)
    return f


def test_valid_file_loads_with_sources(tmp_path):
    f = _write(
        tmp_path,
        "kind: demo\nname: x\nparameters:\n"
        "  bore_m: {value: 0.098, source: paper Table 1}\n"
        "  cylinders_1: {value: 4, source: paper Table 1}\n",
    )
    s = Demo.from_yaml(f)
    assert s.bore_m == 0.098 and s.cylinders_1 == 4
    assert s.sources["bore_m"] == "paper Table 1"
    # round trip keeps values and sources
    g = tmp_path / "out.yaml"
    s.to_yaml(g)
    t = Demo.from_yaml(g)
    assert t.model_dump() == s.model_dump() and t.sources == s.sources


def test_out_of_range_names_key_value_and_range(tmp_path):
    f = _write(
        tmp_path, "kind: demo\nparameters:\n  bore_m: {value: -1, source: s}\n  cylinders_1: {value: 4, source: s}\n"
    )
    with pytest.raises(ParameterError) as ei:
        Demo.from_yaml(f)
    msg = str(ei.value)
    assert "bore_m" in msg and "-1" in msg and "0.01" in msg and "0.5" in msg


def test_unknown_key_suggests_closest(tmp_path):
    f = _write(
        tmp_path, "kind: demo\nparameters:\n  bore_mm: {value: 1, source: s}\n  cylinders_1: {value: 4, source: s}\n"
    )
    with pytest.raises(ParameterError, match="did you mean 'bore_m'"):
        Demo.from_yaml(f)


def test_missing_source_and_missing_key_rejected(tmp_path):
    f = _write(tmp_path, "kind: demo\nparameters:\n  bore_m: {value: 0.1}\n  cylinders_1: {value: 4, source: s}\n")
    with pytest.raises(ParameterError, match="no source"):
        Demo.from_yaml(f)
    f = _write(tmp_path, "kind: demo\nparameters:\n  bore_m: {value: 0.1, source: s}\n")
    with pytest.raises(ParameterError, match="cylinders_1' is missing"):
        Demo.from_yaml(f)


def test_wrong_kind_and_bad_yaml(tmp_path):
    with pytest.raises(ParameterError, match="kind"):
        Demo.from_yaml(_write(tmp_path, "kind: pump\nparameters: {}\n"))
    with pytest.raises(ParameterError, match="not valid YAML"):
        Demo.from_yaml(_write(tmp_path, "kind: demo\nparameters: [\n"))


def test_replace_revalidates():
    s = Demo.from_values({"bore_m": 0.1, "cylinders_1": 4})
    assert s.replace(bore_m=0.2).bore_m == 0.2
    with pytest.raises(ParameterError, match="bore_m"):
        s.replace(bore_m=5.0)


def test_unknown_set_name_lists_valid():
    with pytest.raises(ParameterError, match="no demo parameter set named"):
        resolve_set_path("demo", "nonexistent_set")
