"""Circuit netlists: component instances and the nodes they connect (issue 22; docs/theory/hydraulics.md,
"Netlist").

A netlist (YAML, beside this file for the shipped circuit) names pressure nodes, boundaries, switches, component
instances (a type of :mod:`.components` and, per port, a node or a boundary) and the auxiliary outputs. The
generator (:mod:`.generate`) writes the circuit kernel's right-hand side, Jacobian, layouts and name lists from it.
Instance names give a component's own parameters a namespace (``relief.p_crack_bar``): they are packed, range-
checked, into the netlist parameter block of the kernel's parameter vector by :func:`pack_netlist_params`.
"""

from __future__ import annotations

import copy
import functools
import math
from pathlib import Path

import numpy as np
import yaml

from mobilecosim.errors import InputError
from mobilecosim.textio import load_yaml

HERE = Path(__file__).resolve().parent
SHIPPED = "ls_default"
"""The netlist the shipped kernel is generated from."""
GENERATED = {SHIPPED: "mobilecosim.hydraulics.kernel"}
"""Netlists a compiled kernel is generated from: netlist name -> the module generated from it."""


def load_netlist(name_or_path: str | Path) -> dict:
    """A netlist by shipped name (a YAML file beside this module) or YAML path, as a dict (a fresh copy)."""
    return copy.deepcopy(_load(str(name_or_path)))


@functools.lru_cache(maxsize=16)
def _load(name_or_path: str) -> dict:
    p = Path(name_or_path)
    if not p.suffix:
        p = HERE / f"{name_or_path}.yaml"
    if not p.is_file():
        shipped = sorted(f.stem for f in HERE.glob("*.yaml"))
        raise InputError(f"netlist '{name_or_path}' not found; shipped: {', '.join(shipped)}")
    return load_yaml(p.read_text())


def pack_netlist_params(net: dict, K: float, dp_tr_Pa: float) -> np.ndarray:
    """The netlist parameter block (kernel P_NET0.., names kernel.NET_PARAM_NAMES) from the instances' values in
    their user units, SI inside; each value is range-checked (InputError naming ``instance.key``, its value and the
    allowed range). K = Cd sqrt(2/rho) and dp_tr_Pa are the circuit's orifice constants (derived slots)."""
    from mobilecosim.hydraulics.netlist.components import TYPES

    out = []
    for inst in net["instances"]:
        comp = TYPES[inst["type"]]
        vals = {}
        for prm in getattr(comp, "params", ()):
            key = f"{inst['name']}.{prm.key}"
            if prm.key not in inst:
                raise InputError(f"netlist {net['name']}: {key} missing ({prm.doc}, {prm.lo:g}..{prm.hi:g} {prm.unit})")
            v = inst[prm.key]
            if not isinstance(v, (int, float)) or not math.isfinite(v) or not prm.lo <= v <= prm.hi:
                raise InputError(
                    f"netlist {net['name']}: {key} = {v!r} {prm.unit}; allowed {prm.lo:g}..{prm.hi:g} {prm.unit}"
                )
            vals[prm.key] = float(v) * prm.si
            out.append(vals[prm.key])
        if inst["type"] == "relief_valve":
            # area gain A_r / dp_override, A_r the area at the rated point (the component library's one law)
            from mobilecosim.hydraulics.components.relief import relief_rated_area_m2

            a_r = relief_rated_area_m2(K, dp_tr_Pa, vals["p_crack_bar"], vals["override_bar"], vals["q_rated_l_min"])
            out.append(a_r / vals["override_bar"])
    return np.array(out, dtype=float)


def generated_netlist(name_or_path: str | Path) -> str:
    """The name of a netlist (shipped name or YAML path) that a generated kernel exists for (:data:`GENERATED`).
    A path counts when its content equals that netlist's. Any other netlist raises InputError in one line naming
    it and the netlists allowed (a kernel for it must be generated first: :mod:`.generate`)."""
    allowed = ", ".join(sorted(GENERATED))
    try:
        net = _load(str(name_or_path))
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" (line {where.line + 1})" if where is not None else ""
        raise InputError(f"netlist '{name_or_path}': not valid YAML{at}") from None
    name = net.get("name") if isinstance(net, dict) else None
    if name in GENERATED and net == _load(name):
        return name
    what = f"'{name_or_path}'" if name in (None, name_or_path) else f"'{name_or_path}' (name '{name}')"
    if (Path(__file__).with_name(f"gen_{name}.py")).is_file() and net == _load(name):
        # a generated circuit module (generate_module) runs standalone (mc.run_netlist), not yet in a machine
        raise InputError(
            f"netlist {what} has a standalone circuit module only (mc.run_netlist), not a kernel a machine can "
            f"drive yet; allowed: {allowed}"
        )
    raise InputError(f"netlist {what} has no generated kernel; allowed: {allowed}")
