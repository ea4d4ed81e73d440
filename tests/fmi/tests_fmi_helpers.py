"""Helpers of the FMI tests."""

from __future__ import annotations

import os
import shutil

import pytest


def compiler_or_skip() -> str:
    """The system C compiler; without one the test is skipped locally and fails in CI (.ci/run installs gcc)."""
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        if os.environ.get("CI"):
            pytest.fail("no C compiler on the CI machine (.ci/run installs gcc)")
        pytest.skip("no C compiler (cc/gcc) on this machine")
    return cc


# tests/fmi/c_block/test_block.c: value reference, name, causality, type, default start (docstring of the C file)
_BLOCK_VARS = [
    (0, "u", "input", "Real", "0.0"),
    (1, "y", "output", "Real", None),
    (2, "rate", "parameter", "Real", "0.0"),
    (3, "y0", "parameter", "Real", "0.0"),
    (4, "stop_time_s", "parameter", "Real", "0.0"),
    (5, "counter", "output", "Integer", None),
]


# SI base units of the units the tests declare (FMI 2.0 <BaseUnit> attributes)
_BASE_UNITS = {
    "1": "",
    "m": 'm="1"',
    "m/s": 'm="1" s="-1"',
    "Pa": 'kg="1" m="-1" s="-2"',
    "bar": 'kg="1" m="-1" s="-2" factor="100000"',
    "rad/s": 'rad="1" s="-1"',
    "N.m": 'kg="1" m="2" s="-2"',
}


def block_model_description(
    units: dict[str, str] | None = None, step_size_s: float | None = None, typed: dict[str, str] | None = None
) -> str:
    """modelDescription.xml of the C test block with the given ``unit`` attributes ({variable: unit}), units given
    through a declared type (``typed``: {variable: unit of its SimpleType}) and, when given, a DefaultExperiment
    stepSize."""
    units, typed = units or {}, typed or {}
    rows = []
    for vr, name, caus, typ, start in _BLOCK_VARS:
        attrs = (f' start="{start}"' if start is not None else "") + (f' unit="{units[name]}"' if name in units else "")
        attrs += f' declaredType="T_{name}"' if name in typed else ""
        extra = (
            ' variability="fixed" initial="exact"'
            if caus == "parameter"
            else (
                ' variability="discrete" initial="calculated"'
                if typ == "Integer"
                else ' variability="continuous"' + (' initial="calculated"' if caus == "output" else "")
            )
        )
        rows.append(
            f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="{caus}"{extra}>'
            f"<{typ}{attrs}/></ScalarVariable>"
        )
    used = sorted({*units.values(), *typed.values()})
    defs = "".join(f'    <Unit name="{u}"><BaseUnit {_BASE_UNITS[u]}/></Unit>\n' for u in used)
    defs = f"  <UnitDefinitions>\n{defs}  </UnitDefinitions>\n" if defs else ""
    types = "".join(f'    <SimpleType name="T_{n}"><Real unit="{u}"/></SimpleType>\n' for n, u in typed.items())
    defs += f"  <TypeDefinitions>\n{types}  </TypeDefinitions>\n" if types else ""
    exp = f'  <DefaultExperiment stepSize="{step_size_s!r}"/>\n' if step_size_s is not None else ""
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<fmiModelDescription fmiVersion="2.0" modelName="TestBlock" guid="{mobilecosim-test-block}" '
        'generationTool="hand-written (mobilecosim tests)" numberOfEventIndicators="0">\n'
        '  <CoSimulation modelIdentifier="TestBlock" canHandleVariableCommunicationStepSize="true"/>\n'
        f"{defs}{exp}  <ModelVariables>\n" + "\n".join(rows) + "\n  </ModelVariables>\n"
        '  <ModelStructure>\n    <Outputs><Unknown index="2"/><Unknown index="6"/></Outputs>\n'
        '    <InitialUnknowns><Unknown index="2"/><Unknown index="6"/></InitialUnknowns>\n'
        "  </ModelStructure>\n</fmiModelDescription>\n"
    )


def write_block_fmu(
    so, path, units: dict[str, str] | None = None, step_size_s: float | None = None, typed: dict[str, str] | None = None
):
    """The C test block (compiled library ``so``) zipped as an FMU at ``path`` with the given model description
    (:func:`block_model_description`)."""
    import zipfile
    from pathlib import Path

    path = Path(path)
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", block_model_description(units, step_size_s, typed))
        z.write(so, "binaries/linux64/TestBlock.so")
    return path
