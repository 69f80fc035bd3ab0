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


def test_a_cache_folder_it_cannot_use_is_left_alone_without_an_error(tmp_path):
    pkg, root, _, _ = _tree(tmp_path)
    (pkg / "__pycache__").write_text("not a folder")  # the stamp cannot be written there
    assert refresh(pkg, [root / "missing"]) == 0
    assert (pkg / "__pycache__").read_text() == "not a folder"
