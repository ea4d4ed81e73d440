"""How numba compiles the package's kernels: the one place that decides the floating-point flags.

Rule: **no value-changing fast-math flags** (``FASTMATH = False``, strict IEEE 754 double arithmetic). Every
``@njit`` in the package either leaves ``fastmath`` out or passes ``fastmath=FASTMATH`` from here; a unit test
(tests/unit/test_jit_flags.py) refuses any other value, and an integration test (tests/integration/
test_determinism.py) compiles the kernels cold in a subprocess (empty ``NUMBA_CACHE_DIR``) and compares every
probed result bit for bit against a second, warm process.

Why (issue 13, measured): with fast-math flags (``contract``, ``reassoc``, ``arcp``, ``afn``) LLVM may compile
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

Where compiled kernels are cached (issue 12): never in the installed package. ``configure_cache()`` (called when
``mobilecosim`` is imported, before any kernel is decorated) points numba's cache at a per-user folder,
``$MOBILECOSIM_NUMBA_CACHE`` or ``~/.cache/mobilecosim/numba``, in a sub-folder keyed by the package version, a
hash of every ``.py`` file of the package and the CPU (numba's own cache additionally keys on the CPU name and
features). Numba's index checks only the source file of each cached function, so a kernel that inlines or links
another module's function (the coupled loop calls the engine and circuit kernels) would otherwise keep a stale
copy after that module changed; with the source hash in the folder name any change of any module starts a new,
empty cache. A ``NUMBA_CACHE_DIR`` set by the user wins (the determinism test uses it for a cold cache); that folder is
not keyed by the sources: clear it after changing ``FASTMATH`` or a kernel.
``mobilecosim compile`` (run by the README's set-up command) fills the cache ahead of the first real command.
"""

from __future__ import annotations

import hashlib
import os
import platform
from pathlib import Path

FASTMATH = False
"""The ``fastmath`` argument of every ``@njit`` in the package (strict IEEE 754; see the module docstring)."""


CACHE_ENV = "MOBILECOSIM_NUMBA_CACHE"
"""Environment variable naming the root folder of the package's numba cache (default ``~/.cache/mobilecosim/numba``)."""
CACHE_KEEP = 3
"""Cache folders (source versions) kept under the root by :func:`prune_cache`; older ones are removed."""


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


def configure_cache() -> Path | None:
    """Point numba's cache at :func:`cache_dir` unless the user set ``NUMBA_CACHE_DIR``; returns the folder used (None
    when the user's folder is used). Must run before the package's kernels are defined. Numba is not imported here
    (``import mobilecosim`` stays fast): before numba's import the folder goes into ``NUMBA_CACHE_DIR``, which numba
    reads when it loads and which worker processes (the studies' Dask workers) inherit, so they use the same cache."""
    import sys

    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    d = cache_dir()
    os.environ["NUMBA_CACHE_DIR"] = str(d)
    if "numba" in sys.modules:   # numba already loaded: its config was read, set it there too
        from numba.core import config

        config.CACHE_DIR = str(d)
    return d


def prune_cache(keep: int = CACHE_KEEP) -> list[Path]:
    """Remove all but the ``keep`` most recently used cache folders under :func:`cache_root`; returns those removed."""
    import shutil

    root = cache_root()
    if not root.is_dir():
        return []
    dirs = sorted((d for d in root.iterdir() if d.is_dir()), key=lambda d: d.stat().st_mtime, reverse=True)
    gone = dirs[keep:]
    for d in gone:
        shutil.rmtree(d, ignore_errors=True)
    return gone
