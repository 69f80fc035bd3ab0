"""numba's ``njit`` with an on-disk cache where one can be written, and a plain compile where not.

numba caches compiled kernels beside the sources, else in the user's cache folder. When neither
is writable it refuses to decorate a function with ``cache=True`` ("no locator available"); the
kernels are then compiled in memory on first use instead (10–30 s per process), with one warning.

When numba really compiles one of ftplan's kernels (a cache miss, not a load from the cache), the
``ftplan`` logger says so once per group of kernels at WARNING (the CLI shows it on stderr): a first
run is otherwise silent for 10–30 s.
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Callable
from typing import Any

from numba import njit as _njit
from numba import prange
from numba.core import event

__all__ = ["njit", "prange", "KERNEL_GROUPS"]

log = logging.getLogger("ftplan")
_warned = [False]
#: What the compile notice calls a kernel, by the start of its module's name (the first match counts).
KERNEL_GROUPS = (("robot.collision.", "collision"), ("robot.", "IK"))
_noticed: set[str] = set()


class _CompileNotice(event.Listener):
    """numba's ``numba:compile`` event fires only when it compiles (never on a cache hit): the
    first of each group of ftplan's kernels logs one notice."""

    def on_start(self, ev: Any) -> None:
        fn = getattr(ev.data.get("dispatcher"), "py_func", None)
        module = str(getattr(fn, "__module__", "") or "")
        group = next((g for prefix, g in KERNEL_GROUPS if module.startswith(prefix)), None)
        if group is None or group in _noticed:
            return
        _noticed.add(group)
        when = "every run here: numba cannot cache them" if _warned[0] else "first run only"
        log.warning("compiling the %s kernels (%s, 10–30 s)…", group, when)

    def on_end(self, ev: Any) -> None:
        pass


event.register("numba:compile", _CompileNotice())


def njit(fn: Callable[..., Any] | None = None, **options: Any) -> Any:
    """``numba.njit(cache=True, **options)``, falling back to ``cache=False`` when numba finds no
    writable cache location. Use as ``@njit`` or ``@njit(parallel=True)``."""

    def wrap(f: Callable[..., Any]) -> Any:
        try:
            return _njit(cache=True, **options)(f)
        except RuntimeError as exc:
            if "no locator" not in str(exc):
                raise
            if not _warned[0]:
                _warned[0] = True
                warnings.warn(f"ftplan: numba cannot cache its compiled kernels here ({exc}); compiling them in "
                              "memory for this process instead (slower start-up). Set NUMBA_CACHE_DIR to a "
                              "writable folder to cache them.", RuntimeWarning, stacklevel=3)
            return _njit(cache=False, **options)(f)

    return wrap(fn) if fn is not None else wrap
