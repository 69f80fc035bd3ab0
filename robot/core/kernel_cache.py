"""numba's on-disk cache of ftplan's kernels, dropped whenever ftplan's sources change.

numba keys a cached kernel by its own source file's time stamp and size alone: a kernel that calls
a kernel of another file keeps the code it was compiled with when only the callee changes (after
an upgrade, or an edit of an editable install), and would run it — a silently wrong result. So
:func:`refresh` stamps the cache with every source file of the package (path, modification time,
size); on a different stamp it deletes the package's cached kernels (``*.nbi``, ``*.nbc``) before
any is loaded, and numba compiles them afresh. It looks where numba puts them: ``__pycache__``
beside the sources, and numba's cache folder (``NUMBA_CACHE_DIR``, or the user's) in the
sub-folders numba names after each source folder. A folder it cannot write is left alone.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

__all__ = ["STAMP", "refresh", "source_stamp"]

#: The stamp's file name, in the package's ``__pycache__``.
STAMP = "ftplan-kernels.stamp"


def source_stamp(package: Path) -> str:
    """A digest of every ``.py`` file under ``package``: relative path, mtime [ns] and size."""
    h = hashlib.sha256()
    for p in sorted(package.rglob("*.py")):
        st = p.stat()
        h.update(f"{p.relative_to(package)}\0{st.st_mtime_ns}\0{st.st_size}\n".encode())
    return h.hexdigest()


def _numba_folders(package: Path, roots: Iterable[Path]) -> list[Path]:
    """Where numba caches the kernels of each source folder of ``package``: its ``__pycache__``,
    and under each cache root the folder numba names ``<name>_<sha1 of the folder's path>``."""
    out = []
    for d in [package, *(p for p in package.rglob("*") if p.is_dir() and p.name != "__pycache__")]:
        out.append(d / "__pycache__")
        full = os.path.abspath(d)
        out.extend(r / f"{os.path.basename(full)}_{hashlib.sha1(full.encode()).hexdigest()}" for r in roots)
    return out


def refresh(package: Path, roots: Iterable[Path] = ()) -> int:
    """Delete ``package``'s cached kernels if its sources changed since the stamp was written (or
    there is none), then write the stamp; returns how many cache files were deleted."""
    stamp_file = package / "__pycache__" / STAMP
    stamp = source_stamp(package)
    try:
        if stamp_file.read_text() == stamp:
            return 0
    except OSError:
        pass
    gone = 0
    for folder in _numba_folders(package, list(roots)):
        for f in (*folder.glob("*.nbi"), *folder.glob("*.nbc")) if folder.is_dir() else ():
            try:
                f.unlink()
                gone += 1
            except OSError:
                pass
    try:
        stamp_file.parent.mkdir(exist_ok=True)
        tmp = stamp_file.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(stamp)
        os.replace(tmp, stamp_file)
    except OSError:
        pass
    return gone
