"""Validated parameter sets shipped as YAML data files (see :mod:`mobilecosim.params.schema`)."""

from mobilecosim.params.schema import P, ParameterSet, available_sets, load_set, sets_dir

__all__ = ["ParameterSet", "P", "available_sets", "load_set", "sets_dir"]
