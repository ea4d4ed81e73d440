"""An exported FMU in a non-Python host (a small C program), with libpython preloaded and the environment named as
docs/fmi.md says: the FMU's output equals the one FMPy gets from the same FMU.

Known and documented (docs/fmi.md): after the last FMI call (fmi2FreeInstance returned) the process aborts in the
exit handlers, in the destructor of numpy's bundled libgfortran after pythonfmu finalized the embedded interpreter;
a pythonfmu slave that only imports numpy does the same. The test asserts everything up to the end of main and
accepts that one exit-time signal, nothing else."""

from __future__ import annotations

import os
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu

HERE = Path(__file__).parent


def test_governor_fmu_runs_in_a_c_host(tmp_path, fmus):
    import fmpy
    from tests_fmi_helpers import compiler_or_skip

    cc = compiler_or_skip()
    host = tmp_path / "host"
    subprocess.run(
        [
            cc,
            "-O1",
            f"-I{Path(fmpy.__file__).parent / 'c-code'}",
            str(HERE / "c_host" / "host.c"),
            "-o",
            str(host),
            "-ldl",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    libpy = Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    if not libpy.is_file() or not str(libpy).endswith(".so") and ".so." not in str(libpy):
        pytest.skip(f"this Python has no shared libpython ({libpy}): a non-Python host cannot embed it")
    fmu = fmus["governor"]
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = Path(extract(str(fmu), unzipdir=str(tmp_path / "u")))
    env = dict(os.environ)
    env["LD_PRELOAD"] = str(libpy)
    env["PYTHONHOME"] = sys.base_prefix
    env["PYTHONPATH"] = os.pathsep.join(
        [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p] + site.getsitepackages()
    )
    start = {"omega_target_rad_s": 215.0, "omega_rad_s": 209.0, "start_rack_1": 0.4, "start_omega_rad_s": 209.0}
    r = subprocess.run(
        [
            str(host),
            str(d / "binaries" / "linux64" / "MobilecosimGovernor.so"),
            str(d / "resources"),
            md.guid,
            "0.002",
            "50",
            str(vr["rack_1"]),
            *[f"{vr[k]}={v!r}" for k, v in start.items()],
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    lines = r.stdout.split()
    assert lines and lines[-1] == "freed", (r.returncode, r.stderr[-2000:])
    # 0, or the exit-time abort/segfault in the exit handlers described above (after "freed")
    assert r.returncode in (0, -6, -11), (r.returncode, r.stderr[-2000:])
    got = np.array([float(x) for x in lines[:-1]])
    ref = simulate_fmu(
        str(fmu), stop_time=0.1, step_size=0.002, output_interval=0.002, start_values=start, output=["rack_1"]
    )["rack_1"][1:]
    assert got.size == 50
    np.testing.assert_array_equal(got, ref[:50])
    assert got[-1] > 0.4  # the speed error drove the integrator: the FMU computed, not merely answered
