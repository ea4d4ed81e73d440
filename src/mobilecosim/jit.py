"""How numba compiles the package's kernels: the one place that decides the floating-point flags.

Rule: **no value-changing fast-math flags** (``FASTMATH = False``, strict IEEE 754 double arithmetic). Every
``@njit`` in the package either leaves ``fastmath`` out or passes ``fastmath=FASTMATH`` from here; a unit test
(tests/unit/test_jit_flags.py) refuses any other value, and an integration test (tests/integration/
test_determinism.py) compiles the kernels cold in a subprocess (empty ``NUMBA_CACHE_DIR``) and compares every
probed result bit for bit against a second, warm process.

Why (measured): with fast-math flags (``contract``, ``reassoc``, ``arcp``, ``afn``) LLVM may compile
the *same* function to different arithmetic in different compilation units, and numba runs two copies of a
kernel that another kernel calls: the callee's own library and a ``linkonce_odr`` copy linked into (and optimised
again with) the caller's module. Which copy a non-inlined call reaches is decided when the object code is loaded:
in a cold process the callee's own library was compiled and loaded first, so the call goes there; in a warm
process the caller comes from numba's cache with its embedded copy and the callee's library may never be loaded.
Example: ``hydraulics.kernel.rhs_jac`` calls ``rhs_jac_flat`` (not inlined); the two copies of ``rhs_jac_flat``
differ in their machine code, and the circuit's steady state (``steady_newton``) differed cold vs warm by up to
1e-15 relative, which the coupled run carried into 33 of 179 study results (up to 2e-13 relative). Reassociation
is not idempotent, FMA contraction depends on which multiplies and adds meet after inlining, and ``arcp``/``afn``
rewrite a division or a power only when its operand is a known constant: none of them gives the same bits in
every context. Without them, LLVM's optimisations preserve IEEE results exactly (x86-64 SSE2/AVX arithmetic has
no excess precision), so every copy of a function computes the same bits wherever it is compiled or inlined, and
numba's cache (keyed by CPU name and features, ``NUMBA_CPU_NAME``) stores nothing that changes a result.

The cost is speed: the fused multiply-adds and reassociated sums are gone (measured in docs/architecture.md,
"Determinism"). A faster kernel must get its speed from the algorithm or the memory layout, not from these flags.
``nnan``/``ninf`` are excluded anyway: the kernels' status checks rely on NaN and inf being detectable.

Where compiled kernels are cached (issues 12, 19): never in the installed package, and only the package's own
functions. Importing this module (every kernel module does, before its first ``@njit``) registers
:class:`PackageCacheLocator` with numba: a cache locator that answers for functions defined in this package's
files only and puts them in a per-user folder, ``$MOBILECOSIM_NUMBA_CACHE`` or ``~/.cache/mobilecosim/numba``, in a
sub-folder keyed by the package version, a hash of every ``.py`` file of the package and the CPU (numba's own cache
additionally keys on the CPU name and features). Numba's index checks only the source file of each cached function,
so a kernel that inlines or links another module's function (the coupled loop calls the engine and circuit
kernels) would otherwise keep a stale copy after that module changed; with the source hash in the folder name any
change of any module starts a new, empty cache. Nothing is set in the process environment: other numba code in the
same process caches where numba puts it by default, and Dask workers find the same folder because they import the
same modules. A ``NUMBA_CACHE_DIR`` set by the user wins (the locator then declines and numba's own answers; the
determinism test uses it for a cold cache); that folder is not keyed by the sources: clear it after changing
``FASTMATH`` or a kernel.
``mobilecosim compile`` (run by the README's set-up command) fills the cache ahead of the first real command and
removes cache folders no process has used for :data:`CACHE_MAX_AGE_DAYS` days (:func:`prune_cache`), so that
several checkouts or versions on one machine keep their own caches.
"""

from __future__ import annotations

import hashlib
import os
import platform
from pathlib import Path

from numba.core import caching as _caching
from numba.core import config as _numba_config
from numba.core.caching import _CacheLocator, _SourceFileBackedLocatorMixin

FASTMATH = False
"""The ``fastmath`` argument of every ``@njit`` in the package (strict IEEE 754; see the module docstring)."""


CACHE_ENV = "MOBILECOSIM_NUMBA_CACHE"
"""Environment variable naming the root folder of the package's numba cache (default ``~/.cache/mobilecosim/numba``)."""
CACHE_MAX_AGE_DAYS = 30.0
"""Cache folders not used for this many days are removed by :func:`prune_cache` (the one in use never is). Every
process that decorates a package kernel marks its folder as used (:data:`USED_STAMP`); a folder is a few MB."""
USED_STAMP = "last_used"
"""File in each cache folder whose modification time is the folder's last use."""


def source_hash() -> str:
    """SHA-256 (first 16 hex digits) over the relative paths and contents of every ``.py`` file of the package."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """Root folder of the package's numba caches (``$MOBILECOSIM_NUMBA_CACHE`` or ``~/.cache/mobilecosim/numba``)."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "mobilecosim" / "numba"


def cache_dir() -> Path:
    """The numba cache folder of this package version, source and CPU (see the module docstring)."""
    from mobilecosim._version import __version__

    cpu = f"{platform.machine()}-{os.environ.get('NUMBA_CPU_NAME', 'host')}"
    return cache_root() / f"{__version__}-{source_hash()}-{cpu}"


_PACKAGE_DIR = Path(__file__).resolve().parent
_process_cache_dir: Path | None = None


def process_cache_dir() -> Path:
    """:func:`cache_dir`, computed once per process (the sources are hashed once) and marked as used."""
    global _process_cache_dir
    if _process_cache_dir is None:
        d = cache_dir()
        try:
            d.mkdir(parents=True, exist_ok=True)
            (d / USED_STAMP).touch()
        except OSError:
            pass  # an unwritable folder: the locator below declines and numba decides
        _process_cache_dir = d
    return _process_cache_dir


class PackageCacheLocator(_SourceFileBackedLocatorMixin, _CacheLocator):
    """Numba cache locator for the functions defined in this package's own files: they are cached in
    :func:`process_cache_dir` (one sub-folder per source folder, as numba's ``NUMBA_CACHE_DIR`` locator does).
    Declines (numba's next locator decides) for any other file and when the user set ``NUMBA_CACHE_DIR``."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(process_cache_dir() / self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    @classmethod
    def from_function(cls, py_func, py_file):
        if _numba_config.CACHE_DIR:  # the user's NUMBA_CACHE_DIR wins
            return None
        try:
            Path(py_file).resolve().relative_to(_PACKAGE_DIR)
        except (OSError, ValueError):
            return None  # not one of this package's files
        return super().from_function(py_func, py_file)


def _register_locator() -> None:
    """Put :class:`PackageCacheLocator` first in numba's list of cache locators (once per process)."""
    impl = getattr(_caching, "CacheImpl", None) or _caching._CacheImpl  # the older name
    if PackageCacheLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, PackageCacheLocator)


_register_locator()


def prune_cache(max_age_days: float = CACHE_MAX_AGE_DAYS, *, now: float | None = None) -> list[Path]:
    """Remove the cache folders under :func:`cache_root` not used for ``max_age_days`` days (last use: the
    :data:`USED_STAMP` file's time, else the folder's), never this process's own :func:`cache_dir`; returns those
    removed. Other checkouts and versions in use on the machine keep their folders. Only folders named as
    :func:`cache_dir` names them (``<version>-<16 hex>-<cpu>``) are the package's: anything else under the root is
    left alone (numba's own ``<folder>_<40 hex>`` sub-folders when ``NUMBA_CACHE_DIR`` is the same folder)."""
    import re
    import shutil
    import time

    root = cache_root()
    if not root.is_dir():
        return []
    limit = (time.time() if now is None else now) - max_age_days * 86400.0
    current = cache_dir().resolve()
    gone = []
    for d in root.iterdir():
        if not d.is_dir() or d.resolve() == current or not re.fullmatch(r".+-[0-9a-f]{16}-.+", d.name):
            continue
        stamp = d / USED_STAMP
        try:
            used = (stamp if stamp.exists() else d).stat().st_mtime
        except OSError:
            continue
        if used < limit:
            shutil.rmtree(d, ignore_errors=True)
            gone.append(d)
    return sorted(gone)
