"""One copy of each constant and of each shared helper (issue 20).

- the unit factors of :mod:`mobilecosim.units` and the four-stroke cycle angle FOUR_PI of
  :mod:`mobilecosim.engine.kinematics` are written out nowhere else in the package (a constant expression in any
  module that evaluates to one of them is a re-declaration);
- the shaft update run as Python (the shaft FMU) gives the bits of the compiled one (the master loop);
- the shipped-name-or-path rule and the atomic write behave as their callers rely on.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import mobilecosim
from mobilecosim import units
from mobilecosim.engine.kinematics import FOUR_PI

SRC = Path(mobilecosim.__file__).resolve().parent
HOMES = {SRC / "units.py", SRC / "engine" / "kinematics.py"}  # where the protected values are defined
PROTECTED = {
    "BAR_PA": units.BAR_PA,
    "L_MIN_M3_S": units.L_MIN_M3_S,
    "RPM_RAD_S": units.RPM_RAD_S,
    "1/RPM_RAD_S": 1.0 / units.RPM_RAD_S,
    "DEG_RAD": units.DEG_RAD,
    "1/DEG_RAD": 1.0 / units.DEG_RAD,
    "FOUR_PI": FOUR_PI,
}
_OPS = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
}


def _const_value(node):
    """Value of an expression made only of number literals, math.pi / np.pi and + - * /; None otherwise."""
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return float(node.value)
    if (
        isinstance(node, ast.Attribute)
        and node.attr == "pi"
        and isinstance(node.value, ast.Name)
        and node.value.id in ("math", "np", "numpy")
    ):
        return math.pi
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        v = _const_value(node.operand)
        return None if v is None else -v
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        a, b = _const_value(node.left), _const_value(node.right)
        if a is None or b is None or (isinstance(node.op, ast.Div) and b == 0.0):
            return None
        return _OPS[type(node.op)](a, b)
    return None


def redeclarations(path: Path, root: Path = SRC) -> list[str]:
    """'file:line: expr = NAME' for every constant expression in ``path`` whose value is a protected one. Plain
    literals count only as the value of a module-level name (1e5 as a bound or a factor inside a formula is not
    a unit constant; ``X_PA = 1e5`` at module level is)."""
    tree = ast.parse(path.read_text(), str(path))
    module_values = {id(n.value) for n in tree.body if isinstance(n, (ast.Assign, ast.AnnAssign)) and n.value}
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, (ast.BinOp, ast.UnaryOp, ast.Constant)):
            continue
        if isinstance(node, ast.Constant) and id(node) not in module_values:
            continue
        v = _const_value(node)
        if v is None:
            continue
        for name, ref in PROTECTED.items():
            if v == ref:
                out.append(f"{path.relative_to(root)}:{node.lineno}: {ast.unparse(node)} = {name}")
    return out


def test_unit_constants_and_four_pi_are_defined_once():
    found = [hit for p in sorted(SRC.rglob("*.py")) if p not in HOMES for hit in redeclarations(p)]
    assert not found, "import these from mobilecosim.units / mobilecosim.engine.kinematics:\n" + "\n".join(found)


def test_the_guard_finds_a_redeclaration(tmp_path):
    f = tmp_path / "probe.py"
    f.write_text(
        "import math\nDEG = math.pi / 180.0\nPA_PER_BAR = 1.0e5\nLIMIT_PA = 1e5 * 2\n"
        "def f(w):\n    return w / (4.0 * math.pi) + 1e5 + w * math.pi / 30.0\n"
    )
    assert [h.rsplit(" = ", 1)[1] for h in redeclarations(f, tmp_path)] == ["DEG_RAD", "BAR_PA", "FOUR_PI"]


def test_shaft_update_as_python_gives_the_compiled_bits():
    from mobilecosim.driveline.shaft import shaft_speed_after

    rng = np.random.default_rng(20)
    omega = rng.uniform(0.0, 300.0, 2000)
    work = rng.normal(0.0, 2000.0, 2000)
    inertia = rng.uniform(0.1, 2.0, 2000)
    for w, e, j in zip(omega, work, inertia):
        a = shaft_speed_after(float(w), float(e), float(j))
        b = shaft_speed_after.py_func(float(w), float(e), float(j))
        assert a == b or (a != a and b != b)
    assert shaft_speed_after(10.0, -1e6, 1.0) == 0.0  # more braking work than kinetic energy: stopped
    w1 = shaft_speed_after(100.0, 500.0, 0.5)
    assert 0.5 * 0.5 * (w1**2 - 100.0**2) == pytest.approx(500.0, rel=1e-12)  # energy-consistent


def test_shipped_name_or_path(tmp_path, monkeypatch):
    from mobilecosim.resolve import did_you_mean, is_file_name, resolve_name_or_path, shipped_names

    shipped = tmp_path / "shipped"
    shipped.mkdir()
    (shipped / "alpha.yaml").write_text("x: 1\n")
    (shipped / "beta.yaml").write_text("x: 2\n")
    monkeypatch.chdir(tmp_path)
    assert shipped_names(shipped) == ["alpha", "beta"]
    assert shipped_names(tmp_path / "none") == []
    assert resolve_name_or_path("alpha", shipped) == shipped / "alpha.yaml"
    assert resolve_name_or_path("gamma", shipped) is None
    assert resolve_name_or_path("mine.yaml", shipped) == Path("mine.yaml")  # a file name, even if missing
    assert is_file_name("shipped") and resolve_name_or_path("shipped", shipped) == Path("shipped")  # existing path
    assert did_you_mean("alpah", shipped_names(shipped)) == " Did you mean 'alpha'?"
    assert did_you_mean("zzz", shipped_names(shipped)) == ""


def test_atomic_output_leaves_the_target_on_error(tmp_path):
    from mobilecosim.fileio import atomic_output, atomic_write_text

    target = tmp_path / "out.txt"
    atomic_write_text(target, "old")
    with pytest.raises(RuntimeError):
        with atomic_output(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("writer failed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]  # no temporary file left
    with atomic_output(target, suffix=".txt") as tmp:
        assert tmp.parent == tmp_path and tmp.name.endswith(".txt")
        tmp.write_text("new")
    assert target.read_text() == "new"
