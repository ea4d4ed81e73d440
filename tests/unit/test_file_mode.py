"""Output files get the normal file mode (0666 minus the user's umask), not 0600 from a temporary file
(regression of issue 8: every atomic write went through mkstemp and kept its 0600)."""

import os
import stat

import numpy as np
import pytest
import xarray as xr

from mobilecosim.cosim.recorder import write_csv, write_netcdf
from mobilecosim.fileio import atomic_write_text


@pytest.fixture(params=[0o022, 0o027])
def umask(request):
    old = os.umask(request.param)
    yield request.param
    os.umask(old)


def _mode(p):
    return stat.S_IMODE(os.stat(p).st_mode)


def test_every_writer_honours_the_umask(tmp_path, umask):
    expected = 0o666 & ~umask
    atomic_write_text(tmp_path / "a.txt", "x")
    ds = xr.Dataset({"v": ("time_s", np.arange(3.0), {"units": "1"})}, coords={"time_s": np.arange(3.0)})
    write_netcdf(ds, tmp_path / "r.nc")
    write_csv(ds, tmp_path / "r.csv")
    from matplotlib.figure import Figure

    from mobilecosim.plots.engine import _save

    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    _save(fig, tmp_path / "f.png")
    for f in ("a.txt", "r.nc", "r.csv", "f.png"):
        assert _mode(tmp_path / f) == expected, f
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary file left behind


def test_parameter_set_written_by_a_command_has_the_normal_mode(tmp_path, umask):
    from mobilecosim.control.governor import GovernorParams
    from mobilecosim.fileio import default_file_mode
    from mobilecosim.params.schema import load_set

    assert default_file_mode() == 0o666 & ~umask
    s = load_set(GovernorParams, "default")
    s.to_yaml(tmp_path / "g.yaml")
    assert _mode(tmp_path / "g.yaml") == 0o666 & ~umask
