"""Where compiled kernels are cached (issue 12): a per-user folder keyed by version, source hash and CPU, never in
the package; a user's NUMBA_CACHE_DIR wins; old folders are pruned."""

import os
from pathlib import Path

import mobilecosim
from mobilecosim import jit


def test_cache_folder_is_outside_the_package_and_keyed_by_the_sources(monkeypatch, tmp_path):
    monkeypatch.setenv(jit.CACHE_ENV, str(tmp_path / "root"))
    d = jit.cache_dir()
    pkg = Path(mobilecosim.__file__).resolve().parent
    assert pkg not in d.parents and d.parent == tmp_path / "root"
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


def test_user_numba_cache_dir_wins(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert jit.configure_cache() is None
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")


def test_configure_sets_numba_cache_dir_when_unset(monkeypatch, tmp_path):
    from numba.core import config

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv(jit.CACHE_ENV, str(tmp_path / "root"))
    monkeypatch.setattr(config, "CACHE_DIR", config.CACHE_DIR)
    d = jit.configure_cache()
    assert d == jit.cache_dir() and os.environ["NUMBA_CACHE_DIR"] == str(d) and config.CACHE_DIR == str(d)


def test_prune_keeps_the_newest(monkeypatch, tmp_path):
    root = tmp_path / "root"
    monkeypatch.setenv(jit.CACHE_ENV, str(root))
    for i in range(5):
        d = root / f"v{i}"
        d.mkdir(parents=True)
        os.utime(d, (1000 + i, 1000 + i))
    gone = jit.prune_cache(keep=3)
    assert sorted(p.name for p in gone) == ["v0", "v1"]
    assert sorted(p.name for p in root.iterdir()) == ["v2", "v3", "v4"]
