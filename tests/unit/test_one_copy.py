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


def test_one_relief_law_for_the_netlist_and_the_component_library():
    """The netlist's static relief valve and the component library's relief valve share one law
    (components/relief.py): the generated kernel calls relief_static_flow, the netlist declaration writes no
    orifice of its own, the netlist packer's area gain is relief_rated_area_m2 / override to the bit, and the
    dynamic valve's flow at its steady opening y = s(dp) (no lift limit reached, no leakage, no make-up) is the
    static valve's flow (A_r s against (A_r/dp_ov)(dp - p_cr): the same product rounded in another order)."""
    import inspect

    from mobilecosim.hydraulics import kernel as K
    from mobilecosim.hydraulics.components import relief as R
    from mobilecosim.hydraulics.netlist import SHIPPED, components, load_netlist, pack_netlist_params

    decl = inspect.getsource(components.relief_valve)
    assert "relief_static_flow(" in decl and "orifice(" not in decl
    assert "relief_Q, relief_dQ = relief_static_flow(" in inspect.getsource(K.rhs_jac_flat.py_func)
    Kor, tr = 0.0297, 2e5  # orifice constant Cd sqrt(2/rho) [m^1.5/kg^0.5] and laminar width [Pa] of the order used
    net = load_netlist(SHIPPED)
    (line,) = [i for i in net["instances"] if i["type"] == "relief_valve"]
    crack, ov, q_r = line["p_crack_bar"] * units.BAR_PA, line["override_bar"] * units.BAR_PA, line["q_rated_l_min"]
    gain = pack_netlist_params(net, Kor, tr)[K.NET_PARAM_NAMES.index("relief.area_gain")]
    a_r = R.relief_rated_area_m2(Kor, tr, crack, ov, q_r * units.L_MIN_M3_S)
    assert gain == a_r / ov
    w = np.zeros(R.N_RV)
    w[R.RV_P_CRACK], w[R.RV_INV_DP_OV], w[R.RV_A_RATED], w[R.RV_Y_MAX] = crack, 1.0 / ov, a_r, 20.0
    for dp in np.linspace(crack - 5e5, crack + 3.0 * ov, 41):
        q_s, dq_s = R.relief_static_flow(Kor, gain, crack, dp, tr)
        y = max(R.relief_opening(dp, crack, 1.0 / ov), 0.0)
        q_d = R.relief_q(w, 0, dp, 0.0, y, Kor, tr)[0]
        assert q_d == pytest.approx(q_s, rel=1e-14, abs=0.0)
        assert (q_s == 0.0 and dq_s == 0.0) == (dp <= crack)
    # at the rated point the valve passes the rated flow
    assert R.relief_static_flow(Kor, gain, crack, crack + ov, tr)[0] == pytest.approx(q_r * units.L_MIN_M3_S, rel=1e-14)
