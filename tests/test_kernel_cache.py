"""numba keys a cached kernel by its own file alone, so a caller would keep a changed callee's old
code: ftplan's cache is dropped whenever any of its sources changes (robot.core.kernel_cache)."""

from __future__ import annotations

import hashlib
import os

from robot.core.kernel_cache import STAMP, refresh


def _tree(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub" / "__pycache__").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "callee.py").write_text("x = 1\n")
    (pkg / "sub" / "caller.py").write_text("y = 2\n")
    root = tmp_path / "numba-cache"  # a NUMBA_CACHE_DIR: numba names a source folder's cache <name>_<sha1>
    full = os.path.abspath(pkg / "sub")
    elsewhere = root / f"sub_{hashlib.sha1(full.encode()).hexdigest()}"
    elsewhere.mkdir(parents=True)
    other = root / "someone_else"
    other.mkdir()
    return pkg, root, elsewhere, other


def _cached(*folders):
    for d in folders:
        (d / "caller.f-1.py311.nbi").write_text("index")
        (d / "caller.f-1.py311.1.nbc").write_text("code")


def test_the_cache_stays_while_the_sources_do_and_goes_when_one_changes(tmp_path):
    pkg, root, elsewhere, other = _tree(tmp_path)
    refresh(pkg, [root])  # the first run: no stamp yet, nothing cached
    assert (pkg / "__pycache__" / STAMP).is_file()
    _cached(pkg / "sub" / "__pycache__", elsewhere, other)
    assert refresh(pkg, [root]) == 0  # nothing changed: every cached kernel stays
    assert len(list((pkg / "sub" / "__pycache__").glob("*.nb?"))) == 2 and len(list(elsewhere.iterdir())) == 2
    (pkg / "sub" / "callee.py").write_text("x = 10\n")  # a callee's source changes (not the caller's)
    assert refresh(pkg, [root]) == 4
    assert not list((pkg / "sub" / "__pycache__").glob("*.nb?")) and not list(elsewhere.iterdir())
    assert len(list(other.iterdir())) == 2  # another package's cache is not ours
    assert refresh(pkg, [root]) == 0  # stamped again


def test_each_cache_folder_is_checked_when_it_is_used(tmp_path):
    """A source change seen by a run without NUMBA_CACHE_DIR must not leave a NUMBA_CACHE_DIR's
    kernels stale for the next run that uses it."""
    pkg, root, elsewhere, _ = _tree(tmp_path)
    refresh(pkg, [root])
    _cached(elsewhere)
    (pkg / "sub" / "callee.py").write_text("x = 10\n")
    refresh(pkg, [])  # a run without the cache folder: the sources' own __pycache__ only
    assert len(list(elsewhere.iterdir())) == 2
    assert refresh(pkg, [root]) == 2 and not list(elsewhere.iterdir())  # the next run that uses it


def test_a_read_only_install_is_no_error(tmp_path):
    pkg, root, elsewhere, _ = _tree(tmp_path)
    (pkg / "__pycache__").write_text("not a folder")  # nothing can be written beside the sources
    refresh(pkg, [root])
    _cached(elsewhere)
    assert refresh(pkg, [root]) == 0 and len(list(elsewhere.iterdir())) == 2  # the cache folder's stamp holds
    (tmp_path / "file").write_text("")
    assert refresh(pkg, [tmp_path / "file" / "cache"]) == 0
