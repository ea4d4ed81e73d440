"""Shared fixtures of the whole suite (issue 20: each expensive object is built once per test process).

This folder is on ``sys.path`` for the tests (pytest's rootdir-relative import of this file), so test modules
import :mod:`cli_helpers` (the command line run in process) directly.
"""

# Files that start first (pytest-xdist, --dist loadfile, addopts in pyproject.toml): the cold-compile determinism
# test compiles every kernel in its own subprocesses with their own empty cache, so it is the one that cannot use
# what the other worker compiles; started first it runs while the other worker fills the shared numba cache, and
# the later tests of both workers load from it instead of compiling the same kernels at the same time.
FIRST = ("integration/test_determinism.py",)


def pytest_collection_modifyitems(session, config, items):
    """Move the files of :data:`FIRST` to the front (a stable sort: the order within and of the others is kept).
    Every xdist worker collects and sorts alike, as the scheduler requires."""
    def first(item) -> int:
        path = item.nodeid.split("::", 1)[0]
        return 0 if any(path.endswith(f) for f in FIRST) else 1

    items.sort(key=first)
