"""Where compiled kernels are cached (issues 12, 19): the package's own kernels in a per-user folder keyed by version,
source hash and CPU, never in the package; other numba code in the same process where numba puts it by default;
nothing set in the environment; a user's NUMBA_CACHE_DIR wins; pruning by last use, so that checkouts sharing a
machine keep each other's caches."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import mobilecosim
from mobilecosim import jit

PKG = Path(mobilecosim.__file__).resolve().parent
DAY_S = 86400.0


def test_cache_folder_is_outside_the_package_and_keyed_by_the_sources(monkeypatch, tmp_path):
    monkeypatch.setenv(jit.CACHE_ENV, str(tmp_path / "root"))
    d = jit.cache_dir()
    assert PKG not in d.parents and d.parent == tmp_path / "root"
    assert mobilecosim.__version__ in d.name and jit.source_hash() in d.name
    assert len(jit.source_hash()) == 16 and jit.source_hash() == jit.source_hash()


def test_source_hash_changes_with_any_module(monkeypatch, tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "jit.py").write_text(Path(jit.__file__).read_text())
    (pkg / "a.py").write_text("x = 1\n")
    monkeypatch.setattr(jit, "__file__", str(pkg / "jit.py"))
    h1 = jit.source_hash()
    (pkg / "a.py").write_text("x = 2\n")
    assert jit.source_hash() != h1


# ---- which locator a function gets, in a clean process ------------------------------------------------------
PROBE = r"""
import json, os, sys
from pathlib import Path

out = {"env_before": os.environ.get("NUMBA_CACHE_DIR")}
import mobilecosim
out["env_after_import"] = os.environ.get("NUMBA_CACHE_DIR")
import importlib
from numba.core.dispatcher import Dispatcher

pkg = Path(mobilecosim.__file__).resolve().parent
paths = {}
for f in sorted(pkg.rglob("*.py")):
    if "cache=True" not in f.read_text():
        continue
    mod = importlib.import_module("mobilecosim." + ".".join(f.relative_to(pkg).with_suffix("").parts))
    for name, obj in vars(mod).items():
        cached = obj._cache.__class__.__name__ != "NullCache" if isinstance(obj, Dispatcher) else False
        if cached and obj.__module__ == mod.__name__:
            paths[f"{mod.__name__}.{name}"] = obj._cache._cache_path
out["kernel_cache_paths"] = paths
out["env_after_kernels"] = os.environ.get("NUMBA_CACHE_DIR")
from mobilecosim import jit
out["cache_dir"] = str(jit.cache_dir())

sys.path.insert(0, sys.argv[2])
import ext_numba_mod                        # someone else's numba code in the same process
out["ext_value"] = ext_numba_mod.twice(1.5)
out["ext_cache_path"] = ext_numba_mod.twice._cache._cache_path
from mobilecosim.engine.friction import chen_flynn_fmep
out["kernel_value"] = chen_flynn_fmep(1e7, 10.0, 1e5, 5e-3, 400.0, 0.0)
json.dump(out, open(sys.argv[1], "w"))
"""

EXT = """from numba import njit


@njit(cache=True)
def twice(x):
    return 2.0 * x
"""


def _probe(tmp_path, name, env_extra, drop=("NUMBA_CACHE_DIR",)):
    ext = tmp_path / "ext"
    ext.mkdir(exist_ok=True)
    (ext / "ext_numba_mod.py").write_text(EXT)
    (tmp_path / "probe.py").write_text(PROBE)
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["PYTHONPATH"] = os.pathsep.join([str(PKG.parent)] + [p for p in [os.environ.get("PYTHONPATH")] if p])
    env.update(env_extra)
    res = tmp_path / f"{name}.json"
    r = subprocess.run(
        [sys.executable, str(tmp_path / "probe.py"), str(res), str(ext)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(res.read_text())


def test_only_the_package_kernels_cache_in_the_package_folder_and_nothing_is_set_in_the_environment(tmp_path):
    root = tmp_path / "root"
    out = _probe(tmp_path, "default", {jit.CACHE_ENV: str(root)})
    # nothing in the environment (other numba users of the process, and child processes, see what they saw)
    assert out["env_before"] is None and out["env_after_import"] is None and out["env_after_kernels"] is None
    d = Path(out["cache_dir"])
    assert d.parent == root
    paths = out["kernel_cache_paths"]
    assert len(paths) > 40  # the scan saw the package's cached kernels
    outside = {k: p for k, p in paths.items() if d not in Path(p).parents}
    assert not outside, outside
    # a package kernel compiled in that process was written there, and nothing into the package
    assert out["kernel_value"] == 1e5 + 5e-3 * 1e7 + 400.0 * 10.0
    assert any(d.rglob("friction.chen_flynn_fmep-*.nbi"))
    assert not any(PKG.rglob("friction.chen_flynn_fmep-*.nbi"))
    # the other library's function cached where numba puts it by default (beside its source), not in our folder
    assert out["ext_value"] == 3.0
    assert Path(out["ext_cache_path"]) == tmp_path / "ext" / "__pycache__"
    assert any((tmp_path / "ext" / "__pycache__").glob("ext_numba_mod.twice-*.nbi"))
    assert not any(root.rglob("ext_numba_mod*"))
    assert (d / jit.USED_STAMP).exists()  # the folder is marked as used (what pruning reads)


def test_user_numba_cache_dir_wins(tmp_path):
    mine = tmp_path / "mine"
    out = _probe(tmp_path, "user", {jit.CACHE_ENV: str(tmp_path / "root"), "NUMBA_CACHE_DIR": str(mine)})
    assert out["env_after_kernels"] == str(mine)
    paths = out["kernel_cache_paths"]
    assert paths and all(mine in Path(p).parents for p in paths.values())
    assert Path(out["ext_cache_path"]).parent == mine  # numba's own rule for every function
    assert not (tmp_path / "root").exists()


# ---- pruning -------------------------------------------------------------------------------------------------
def _pkg(tag: str) -> str:
    """A folder name of the package's own pattern (jit.cache_dir: version-<16 hex>-cpu), ``tag`` as the version."""
    return f"{tag}-{'ab' * 8}-x86_64-host"


def _folder(root: Path, name: str, used_s: float, stamp: bool = True) -> Path:
    d = root / name
    d.mkdir(parents=True)
    if stamp:
        (d / jit.USED_STAMP).touch()
        os.utime(d / jit.USED_STAMP, (used_s, used_s))
    os.utime(d, (used_s, used_s))
    return d


def test_prune_keeps_every_recently_used_folder(monkeypatch, tmp_path):
    # five checkouts or versions used today (keeping "the three newest" deleted two of them)
    root = tmp_path / "root"
    monkeypatch.setenv(jit.CACHE_ENV, str(root))
    now = time.time()
    for i in range(5):
        _folder(root, _pkg(f"v{i}"), now - i * 3600.0)
    assert jit.prune_cache() == []
    assert sorted(p.name for p in root.iterdir()) == [_pkg(f"v{i}") for i in range(5)]


def test_prune_removes_folders_unused_for_the_age_limit_never_the_current_one(monkeypatch, tmp_path):
    root = tmp_path / "root"
    monkeypatch.setenv(jit.CACHE_ENV, str(root))
    now = time.time()
    old = now - (jit.CACHE_MAX_AGE_DAYS + 1.0) * DAY_S
    _folder(root, _pkg("old_stamp"), old)
    _folder(root, _pkg("old_no_stamp"), old, stamp=False)  # a folder without a stamp: its own time
    fresh_stamp = _folder(root, _pkg("used_yesterday"), old)  # folder old, but a process used it yesterday
    os.utime(fresh_stamp / jit.USED_STAMP, (now - DAY_S, now - DAY_S))
    _folder(root, _pkg("recent"), now - DAY_S)
    current = jit.cache_dir()
    _folder(root, current.name, old)  # this process's own folder, however old
    gone = jit.prune_cache()
    assert sorted(p.name for p in gone) == [_pkg("old_no_stamp"), _pkg("old_stamp")]
    assert sorted(p.name for p in root.iterdir()) == sorted([_pkg("used_yesterday"), _pkg("recent"), current.name])
    assert jit.prune_cache(max_age_days=0.5) == [root / _pkg("recent"), root / _pkg("used_yesterday")]
    assert [p.name for p in root.iterdir()] == [current.name]


def test_prune_leaves_numbas_own_folders_when_both_caches_share_a_root(monkeypatch, tmp_path):
    # MOBILECOSIM_NUMBA_CACHE equal to NUMBA_CACHE_DIR (or anything else placed there): numba's own sub-folders
    # (<source folder>_<40 hex>) and foreign files are not the package's; only its own pattern is pruned
    root = tmp_path / "root"
    monkeypatch.setenv(jit.CACHE_ENV, str(root))
    old = time.time() - (jit.CACHE_MAX_AGE_DAYS + 1.0) * DAY_S
    numba_own = _folder(root, "cosim_" + "a1" * 20, old, stamp=False)
    other = _folder(root, "notes", old, stamp=False)
    ours = _folder(root, _pkg("0.0.9"), old)
    assert jit.prune_cache() == [ours]
    assert numba_own.is_dir() and other.is_dir() and not ours.exists()
