"""Writing run results: NetCDF (h5netcdf engine) and CSV, always through a temporary file and an atomic rename
so that an interrupted write never leaves a half-written result behind; files get the normal mode (the user's
umask)."""

from __future__ import annotations

import json
import os
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.fileio import atomic_output


class _DeferredDaskArrayType:
    """Stands for xarray's record of the ``dask`` duck-array module (``xarray.namedarray.pycompat``): xarray asks it
    for ``dask.array.Array`` at the first variable it builds and so imports ``dask.array`` (with scipy's FFT, a
    few tenths of a second) in every process that makes a Dataset. No object is a dask array before ``dask.array``
    has been imported, so until then the type is the empty tuple (``isinstance(x, ())`` is False, as it would be);
    once anything has imported ``dask.array``, and for every other attribute, the real record answers."""

    def __init__(self, real_cls):
        self._cls, self._real = real_cls, None

    def _get(self):
        if self._real is None:
            self._real = self._cls("dask")
        return self._real

    @property
    def type(self):
        if self._real is None and "dask.array" not in sys.modules:
            return ()
        return self._get().type

    @property
    def module(self):
        return self._get().module

    @property
    def version(self):
        return self._get().version

    @property
    def available(self):
        return self._get().available


def _without_dask_import(is_dask_collection):
    """xarray's ``is_dask_collection`` (``xarray.namedarray.utils``) with dask's own first test done before dask is
    imported: xarray calls it on every array it wraps and it imports ``dask.base`` (with ``dask.delayed`` and jinja2,
    a few tenths of a second) whenever dask is installed. ``dask.base.is_dask_collection`` answers False at once for
    a class and for an object without a callable ``__dask_graph__`` (a NumPy array, a Python number), so that answer
    is given here without the import; any other object goes to the original function, which imports dask."""
    if getattr(is_dask_collection, "_mobilecosim_precheck", False):
        return is_dask_collection

    def precheck(x):
        if isinstance(x, type) or not callable(getattr(x, "__dask_graph__", None)):
            return False
        return is_dask_collection(x)

    precheck._mobilecosim_precheck = True
    precheck.__doc__ = is_dask_collection.__doc__
    return precheck


def defer_dask_imports() -> None:
    """Keep xarray from importing dask for a Dataset of NumPy arrays: install :class:`_DeferredDaskArrayType` as
    xarray's ``dask`` record unless xarray has one already, and :func:`_without_dask_import` in front of its
    ``is_dask_collection`` (an xarray without either keeps its own; then nothing changes). What xarray computes is
    unchanged: both only answer, without the import, questions whose answer cannot depend on dask."""
    try:
        from xarray.namedarray import pycompat
        from xarray.namedarray import utils as na_utils
    except ImportError:
        return
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    real_cls = getattr(pycompat, "DuckArrayModule", None)
    if isinstance(cache, dict) and real_cls is not None and "dask" not in cache:
        cache["dask"] = _DeferredDaskArrayType(real_cls)
    if callable(getattr(na_utils, "is_dask_collection", None)):
        na_utils.is_dask_collection = _without_dask_import(na_utils.is_dask_collection)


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


@contextmanager
def _no_scheduler_probe(ds: xr.Dataset):
    """xarray's ``to_netcdf`` asks dask which scheduler runs (``xarray.backends.locks.get_dask_scheduler``, which
    imports ``distributed``: about a second of a short command's start) to choose the file lock and whether to close
    the file after each chunk; neither changes what is written. Without ``distributed`` imported no distributed
    client can exist, and for a Dataset without chunked (dask) variables the probe's answer is then "threaded" (its
    answer with no client): it is given that answer while ``ds`` is written. Anything else, or an xarray without
    that probe, is left as it is."""
    import xarray.backends.locks as locks
    import xarray.backends.writers as writers

    mods = [m for m in (locks, writers) if hasattr(m, "get_dask_scheduler")]
    if (
        "distributed" in sys.modules
        or not mods
        or any(getattr(v, "chunks", None) is not None for v in ds.variables.values())
    ):
        yield
        return
    saved = [(m, m.get_dask_scheduler) for m in mods]
    for m in mods:
        m.get_dask_scheduler = lambda *args, **kwargs: "threaded"
    try:
        yield
    finally:
        for m, probe in saved:
            m.get_dask_scheduler = probe


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to NetCDF-4 at ``path`` atomically."""
    path = Path(path)
    clean = sanitize(ds)
    with atomic_output(path) as tmp, _no_scheduler_probe(clean):
        clean.to_netcdf(tmp, engine="h5netcdf")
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
