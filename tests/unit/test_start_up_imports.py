"""What a short command's process imports: a scenario is checked without the kernels (numba), and a run written
to NetCDF imports no dask at all (xarray asks dask about every array and for its scheduler; no answer changes
what is written). Each check runs in a fresh interpreter, as the command does."""

import subprocess
import sys


def _modules_after(code: str) -> set[str]:
    r = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys\nprint(' '.join(sorted(sys.modules)))"],
        capture_output=True,
        text=True,
        check=True,
    )
    return set(r.stdout.split())


def test_reading_a_scenario_does_not_import_the_kernels():
    mods = _modules_after("from mobilecosim.cosim.scenario import Scenario, scenario_limits")
    assert "numba" not in mods and "xarray" not in mods


def test_writing_a_run_imports_no_dask_at_all(tmp_path):
    # a Dataset built by the master's module and written as the CLI writes it; the file reads back equal. dask is
    # installed (the studies use it) and xarray asks it about every array: not even dask.base is imported (with
    # dask.delayed and jinja2 it cost a few tenths of a second of a short simulate)
    code = f"""
import numpy as np, xarray as xr
import mobilecosim.cosim.master
from mobilecosim.cosim.recorder import write_netcdf
ds = xr.Dataset({{"speed_rpm": ("time_s", np.linspace(1000.0, 2000.0, 7))}}, coords={{"time_s": np.arange(7.0)}})
ds.attrs["completed"] = 1
p = write_netcdf(ds, {str(tmp_path / "run.nc")!r})
back = xr.load_dataset(p, engine="h5netcdf")
xr.testing.assert_identical(back, ds)
"""
    mods = _modules_after(code)
    assert "dask" in _modules_after("import dask") and "dask.base" in _modules_after("import dask.base")
    assert not {m for m in mods if m == "dask" or m.startswith("dask.") or m == "distributed"}, mods


def test_dask_arrays_are_still_dask_arrays_once_dask_array_is_imported(tmp_path):
    # the deferred record answers for dask.array as soon as it is imported: a chunked variable stays chunked
    # (lazy) and is written through xarray's own scheduler probe
    code = f"""
import mobilecosim.cosim.master
import dask.array as da, numpy as np, xarray as xr
from mobilecosim.cosim.recorder import write_netcdf
ds = xr.Dataset({{"x": ("t", da.arange(6.0, chunks=3))}})
assert ds.x.chunks == ((3, 3),), ds.x.chunks
back = xr.load_dataset(write_netcdf(ds, {str(tmp_path / "c.nc")!r}), engine="h5netcdf")
assert np.array_equal(back.x.values, np.arange(6.0))
"""
    assert "dask.array" in _modules_after(code)


def _run(code: str) -> str:
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_startup_heap_holds_the_collector_off_then_freezes_what_lives_and_restores_it():
    code = """
import gc
from mobilecosim.cli._common import startup_heap
assert gc.isenabled()
n0 = gc.get_freeze_count()
with startup_heap():
    assert not gc.isenabled()
    keep = [[i] for i in range(1000)]  # 1001 container objects made during the start-up
assert gc.isenabled()
assert gc.get_freeze_count() >= n0 + 1001, (n0, gc.get_freeze_count())
try:
    with startup_heap():
        raise KeyError("start-up failed")
except KeyError:
    pass
assert gc.isenabled()  # on again after a failed start-up
gc.disable()
with startup_heap():
    pass
assert not gc.isenabled()  # a caller's own choice is kept
print("ok")
"""
    assert _run(code).strip() == "ok"


def test_the_cli_leaves_the_collector_on_after_its_imports():
    # every command runs with the collector on (objects made after the start-up are collected as usual)
    code = "import gc, mobilecosim.cli\nprint(gc.isenabled(), gc.get_freeze_count() > 0)"
    assert _run(code).split() == ["True", "True"]


def test_main_freezes_what_lives_when_the_command_has_ended():
    # the interpreter's last collection at exit then skips the objects of the whole command
    code = """
import gc, sys
from mobilecosim.cli import app, main
@app.command("probe-only")
def _probe():
    global n_during
    n_during = gc.get_freeze_count()
    keep.extend([i] for i in range(500))
keep = []
sys.argv = ["mobilecosim", "probe-only"]
try:
    main()
except SystemExit as e:
    assert not e.code, e.code
assert gc.get_freeze_count() >= n_during + 500, (n_during, gc.get_freeze_count())
print("ok")
"""
    assert _run(code).strip() == "ok"


def test_repeated_start_ups_in_one_process_do_not_freeze_garbage():
    # a test runner calls the CLI command after command in one process: from the third start-up on, garbage left
    # by earlier commands is collected before the freeze (a cycle that is garbage is not kept alive for ever)
    code = """
import gc, weakref
from mobilecosim.cli._common import startup_heap
class Node:
    pass
def cycle():
    a, b = Node(), Node()
    a.b, b.a = b, a
    return weakref.ref(a)
for _ in range(3):  # the CLI's own start-up has run at import; two commands after it
    with startup_heap():
        pass
gc.disable()  # no automatic collection from here on: only the start-up may collect the cycle
r = cycle()  # garbage once made (no reference left), not yet collected
assert r() is not None
with startup_heap():
    pass
assert r() is None, "garbage cycle was frozen"
print("ok")
"""
    assert _run(code).strip() == "ok"
