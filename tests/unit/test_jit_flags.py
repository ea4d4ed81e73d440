"""The determinism rule of mobilecosim.jit, checked on the source: every numba decorator of the package takes its
fast-math setting from mobilecosim.jit.FASTMATH, and that setting keeps strict IEEE arithmetic (results then do
not depend on where a function is compiled or inlined; tests/integration/test_determinism.py checks the bits)."""

import ast
import importlib
from pathlib import Path

import mobilecosim
import mobilecosim.jit as jit

SRC = Path(mobilecosim.__file__).parent
JIT_NAMES = {"njit", "jit", "vectorize", "guvectorize", "cfunc"}


def _jit_calls(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None
            if name in JIT_NAMES:
                yield node


def test_fastmath_is_strict_ieee():
    # False, or a set without any value-changing flag; the package ships False
    assert jit.FASTMATH is False


def test_every_numba_decorator_takes_fastmath_from_mobilecosim_jit():
    offenders, n_calls = [], 0
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text())
        for call in _jit_calls(tree):
            n_calls += 1
            for kw in call.keywords:
                if kw.arg == "fastmath" and not (isinstance(kw.value, ast.Name) and kw.value.id == "FASTMATH"):
                    offenders.append(f"{path.relative_to(SRC)}:{call.lineno}")
                if kw.arg is None:  # **options could carry fastmath
                    offenders.append(f"{path.relative_to(SRC)}:{call.lineno} (**kwargs)")
        # a module that passes FASTMATH must take it from mobilecosim.jit, not define its own
        if any(isinstance(n, ast.Name) and n.id == "FASTMATH" for n in ast.walk(tree)) and path.name != "jit.py":
            mod = importlib.import_module("mobilecosim." + ".".join(path.relative_to(SRC).with_suffix("").parts))
            if getattr(mod, "FASTMATH", jit.FASTMATH) is not jit.FASTMATH:
                offenders.append(f"{path.relative_to(SRC)}: own FASTMATH")
    assert n_calls > 20  # the scan did see the package's kernels
    assert not offenders, offenders
