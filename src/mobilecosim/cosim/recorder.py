"""Writing run results: NetCDF (h5netcdf engine) and CSV, always through a temporary file and an atomic rename
so that an interrupted write never leaves a half-written result behind; files get the normal mode (the user's
umask)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.fileio import atomic_output


def _clean_attrs(attrs: dict) -> dict:
    out = {}
    for k, v in attrs.items():
        if isinstance(v, (bool, np.bool_)):
            out[k] = int(v)
        elif isinstance(v, (int, float, str, np.integer, np.floating)):
            out[k] = v
        elif isinstance(v, (list, tuple, np.ndarray)) and all(isinstance(x, (int, float, np.number)) for x in v):
            out[k] = np.asarray(v)
        elif v is None:
            out[k] = "none"
        else:
            out[k] = json.dumps(v, default=str)
    return out


def sanitize(ds: xr.Dataset) -> xr.Dataset:
    """A copy whose attributes are all NetCDF-serialisable (dicts become JSON text, bools ints)."""
    ds = ds.copy()
    ds.attrs = _clean_attrs(ds.attrs)
    for v in ds.variables:
        ds[v].attrs = _clean_attrs(ds[v].attrs)
    return ds


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to NetCDF-4 at ``path`` atomically."""
    path = Path(path)
    with atomic_output(path) as tmp:
        sanitize(ds).to_netcdf(tmp, engine="h5netcdf")
    return path


def write_csv(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write the time series of ``ds`` to CSV (one column per variable, units in the header) atomically."""
    path = Path(path)
    df = ds.to_dataframe()
    df.columns = [f"{c} [{ds[c].attrs.get('units', '')}]" for c in df.columns]
    df.index.name = f"{df.index.name} [s]" if df.index.name else None
    with atomic_output(path) as tmp:
        df.to_csv(tmp)
    return path
