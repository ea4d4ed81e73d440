"""Shared fixtures of the whole suite (issue 20: each expensive object is built once per test process).

This folder is on ``sys.path`` for the tests (pytest's rootdir-relative import of this file), so test modules
import :mod:`cli_helpers` (the command line run in process) directly.
"""

# Files that start first, in this order (pytest-xdist, --dist loadfile --no-loadscope-reorder: addopts in
# pyproject.toml). The cold-compile determinism test compiles every kernel in its own subprocesses with their own
# empty cache, so it is the one that cannot use what the other worker compiles: started first, it runs while the
# other worker fills the shared numba cache, and the later tests of both workers load from it instead of compiling
# the same kernels at the same time. Then the files that take longest (measured, issue 20), so that no long file
# is left for the end while the other worker idles.
FIRST = (
    "integration/test_determinism.py",
    "integration/test_steady_study.py",
    "integration/test_study_provenance.py",
    "unit/test_hyd_kernel.py",
    "integration/test_sensitivity_study.py",
    "validation/test_engine_identify_synthetic.py",
    "validation/test_engine_map_crossval.py",
    "realtime/test_two_process.py",
)


def pytest_collection_modifyitems(session, config, items):
    """Move the files of :data:`FIRST` to the front in its order (a stable sort: the order within a file and of the
    other files is kept). Every xdist worker collects and sorts alike, as the scheduler requires."""

    def rank(item) -> int:
        path = item.nodeid.split("::", 1)[0]
        return next((i for i, f in enumerate(FIRST) if path.endswith(f)), len(FIRST))

    items.sort(key=rank)
