"""Shared FMI fixtures: the exported FMUs (once per session) and the C governor FMU compiled from its source."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))  # tests_fmi_helpers


@pytest.fixture(scope="session")
def system():
    from mobilecosim.cosim.system import CoupledSystem

    return CoupledSystem.default()


@pytest.fixture(scope="session")
def fmus(tmp_path_factory, system):
    """engine, circuit, governor, shaft and machine FMUs of the built-in system."""
    from mobilecosim.fmi.export import KINDS, export_fmu

    d = tmp_path_factory.mktemp("fmus")
    return {k: export_fmu(k, d / f"{k}.fmu", system=system) for k in KINDS}


@pytest.fixture(scope="session")
def c_governor_fmu(tmp_path_factory) -> Path:
    """tests/fmi/c_governor compiled with the system C compiler against FMPy's FMI 2.0 headers, zipped as FMU.
    Without a compiler the test is skipped locally and fails in CI (.ci/run installs one)."""
    import fmpy
    from tests_fmi_helpers import compiler_or_skip

    cc = compiler_or_skip()
    headers = Path(fmpy.__file__).parent / "c-code"
    root = tmp_path_factory.mktemp("c_governor")
    so = root / "binaries" / "linux64" / "PIGovernor.so"
    so.parent.mkdir(parents=True)
    # -ffp-contract=off: no fused multiply-add, the same double arithmetic as the native governor
    subprocess.run(
        [
            cc,
            "-shared",
            "-fPIC",
            "-O2",
            "-ffp-contract=off",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{headers}",
            str(HERE / "c_governor" / "pi_governor.c"),
            "-o",
            str(so),
            "-lm",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    shutil.copy(HERE / "c_governor" / "modelDescription.xml", root / "modelDescription.xml")
    fmu = tmp_path_factory.mktemp("c_governor_fmu") / "PIGovernor.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(root / "modelDescription.xml", "modelDescription.xml")
        z.write(so, "binaries/linux64/PIGovernor.so")
    return fmu


@pytest.fixture(scope="session")
def c_block_so(tmp_path_factory) -> Path:
    """tests/fmi/c_block/test_block.c compiled with the system C compiler (the FMUs are written per test with
    tests_fmi_helpers.write_block_fmu)."""
    import fmpy
    from tests_fmi_helpers import compiler_or_skip

    cc = compiler_or_skip()
    so = tmp_path_factory.mktemp("c_block") / "TestBlock.so"
    subprocess.run(
        [
            cc,
            "-shared",
            "-fPIC",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{Path(fmpy.__file__).parent / 'c-code'}",
            str(HERE / "c_block" / "test_block.c"),
            "-o",
            str(so),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return so


SHORT = {
    "name": "short_step",
    "duration_s": 2.0,
    "target_speed_rpm": 2000,
    "flow_demand_l_min": [[0, 40], [1.0, 40], [1.0, 120]],
    "load_pressure_bar": [[0, 150], [1.5, 150], [1.5, 60]],
}


@pytest.fixture(scope="session")
def short_scenario():
    from mobilecosim.cosim.scenario import Scenario

    return Scenario.from_dict(SHORT)


@pytest.fixture(scope="session")
def short_native(system, short_scenario):
    """The native coupled run of a 2 s valve and load step (the reference of the FMU runs)."""
    return system.simulate(short_scenario)
