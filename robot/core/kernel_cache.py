"""numba's on-disk cache of ftplan's kernels, dropped whenever ftplan's sources change.

numba keys a cached kernel by its own source file's time stamp and size alone: a kernel that calls
a kernel of another file keeps the code it was compiled with when only the callee changes (after
an upgrade, or an edit of an editable install), and would run it — a silently wrong result. So
:func:`refresh` stamps the cache with every source file of the package (path, modification time,
size); on a different stamp it deletes the package's cached kernels (``*.nbi``, ``*.nbc``) before
any is loaded, and numba compiles them afresh. It looks where numba puts them: ``__pycache__``
beside the sources, and numba's cache folder (``NUMBA_CACHE_DIR``, or the user's) in the
sub-folders numba names after each source folder. Each place has its own stamp (the package's
``__pycache__``, a file in each cache folder), so a cache folder used only now and then is checked
when it is used; a folder it cannot write is left alone.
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


def _source_folders(package: Path) -> list[Path]:
    return [package, *(p for p in package.rglob("*") if p.is_dir() and p.name != "__pycache__")]


def _places(package: Path, roots: list[Path]) -> list[tuple[Path, list[Path]]]:
    """Each place numba may cache the package's kernels, with the stamp that covers it: the
    ``__pycache__`` beside each source folder (stamped in the package's), and under each cache
    root the folders numba names ``<name>_<sha1 of the source folder's path>`` (stamped in the root)."""
    folders = [os.path.abspath(d) for d in _source_folders(package)]
    key = hashlib.sha1(folders[0].encode()).hexdigest()
    out = [(package / "__pycache__" / STAMP, [Path(d) / "__pycache__" for d in folders])]
    for r in roots:
        out.append((r / f"{key}-{STAMP}",
                    [r / f"{os.path.basename(d)}_{hashlib.sha1(d.encode()).hexdigest()}" for d in folders]))
    return out


def refresh(package: Path, roots: Iterable[Path] = ()) -> int:
    """For each place numba caches ``package``'s kernels: delete them if the sources changed since
    that place was stamped (or it never was), then stamp it; returns how many files were deleted."""
    stamp = source_stamp(package)
    gone = 0
    for stamp_file, folders in _places(package, list(roots)):
        try:
            if stamp_file.read_text() == stamp:
                continue
        except OSError:
            pass
        for folder in folders:
            for f in (*folder.glob("*.nbi"), *folder.glob("*.nbc")) if folder.is_dir() else ():
                try:
                    f.unlink()
                    gone += 1
                except OSError:
                    pass
        try:
            stamp_file.parent.mkdir(parents=True, exist_ok=True)
            tmp = stamp_file.with_name(f"{stamp_file.name}.{os.getpid()}.tmp")
            tmp.write_text(stamp)
            os.replace(tmp, stamp_file)
        except OSError:
            pass
    return gone
