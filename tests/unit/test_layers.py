"""The package's layers (docs/architecture.md, "Layers"): no module imports from a layer above its own, and no two
units import each other, directly or round a loop. The import graph is read from the source with ``ast``: imports
at module level and inside functions alike, and module names given as strings (the facade's lazy table) too."""

from __future__ import annotations

import ast
from pathlib import Path

import mobilecosim

PKG = "mobilecosim"
SRC = Path(mobilecosim.__file__).resolve().parent

# bottom to top; a unit is a sub-package or a module directly under mobilecosim ("mobilecosim": the facade)
LAYERS = (
    ("base", {"errors", "units", "jit", "provenance", "fileio", "resolve", "textio", "_version", "layouts"}),
    ("parameters", {"params"}),
    ("components", {"engine", "hydraulics", "control", "driveline"}),
    ("machine", {"machine"}),
    ("core", {"cosim"}),
    ("fmi and figures", {"fmi", "plots"}),
    ("studies", {"studies"}),
    ("cycles", {"cycles"}),
    ("realtime", {"realtime"}),
    ("interface", {"cli", "warmup", "__main__", PKG}),
)
LAYER_OF = {u: i for i, (_name, units) in enumerate(LAYERS) for u in units}


def _modules() -> dict[str, Path]:
    out = {}
    for f in sorted(SRC.rglob("*.py")):
        parts = [PKG, *f.relative_to(SRC).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else PKG


def import_edges() -> list[tuple[str, str, int]]:
    """(importing module, imported module, line) for every import of a mobilecosim module."""
    mods = _modules()
    edges = []
    for mod, f in mods.items():
        is_pkg = f.name == "__init__.py"
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                edges += [(mod, a.name, node.lineno) for a in node.names if a.name.split(".")[0] == PKG]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = base[: len(base) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.split(".")[0] != PKG:
                    continue
                for a in node.names:  # `from mobilecosim.x import y`: y may be a module itself
                    sub = f"{target}.{a.name}"
                    edges.append((mod, sub if sub in mods else target, node.lineno))
            elif (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and node.value in mods
                and node.value != PKG
            ):  # a module named as a string (import_module); "mobilecosim" is the
                edges.append((mod, node.value, node.lineno))  # distribution's name, not an import
    return edges


def _unit_graph() -> dict[str, set[str]]:
    g: dict[str, set[str]] = {}
    for a, b, _line in import_edges():
        ua, ub = _unit(a), _unit(b)
        if ua != ub:
            g.setdefault(ua, set()).add(ub)
    return g


def test_every_unit_has_a_layer():
    units = {_unit(m) for m in _modules()}
    assert units - set(LAYER_OF) == set(), "add the new module or package to LAYERS (and docs/architecture.md)"
    assert set(LAYER_OF) - units == set(), "LAYERS names a unit that no longer exists"


def test_no_import_from_a_layer_above():
    """(A unit missing from LAYERS fails test_every_unit_has_a_layer; its edges are not judged here.)"""

    def layer(module):
        return LAYER_OF.get(_unit(module))

    up = [
        f"{a}:{line} imports {b} ({LAYERS[layer(a)][0]} -> {LAYERS[layer(b)][0]})"
        for a, b, line in import_edges()
        if None not in (layer(a), layer(b)) and layer(b) > layer(a)
    ]
    assert up == []


def _cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected sets of more than one unit (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in g.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_between_units():
    assert _cycles(_unit_graph()) == []


def test_the_checks_see_the_edges_they_forbid():
    """The graph reader finds imports inside functions, relative imports and module names given as strings, and
    the cycle finder finds a loop: the checks above could fail."""
    edges = {(a, b) for a, b, _line in import_edges()}
    assert ("mobilecosim.cycles.study", "mobilecosim.plots.cycle") in edges  # inside a function
    assert ("mobilecosim", "mobilecosim.studies.steady_map") in edges  # the facade's lazy table
    assert ("mobilecosim.cosim.system", "mobilecosim.machine") in edges  # core above the machine
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
