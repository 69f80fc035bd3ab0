"""numba's ``njit`` with an on-disk cache where one can be written, and a plain compile where not.

numba caches compiled kernels beside the sources, else in the user's cache folder. When neither
is writable it refuses to decorate a function with ``cache=True`` ("no locator available"); the
kernels are then compiled in memory on first use instead (up to a minute per process), with one warning.

When numba really compiles one of ftplan's kernels (a cache miss, not a load from the cache), the
``ftplan`` logger says so once per group of kernels at WARNING (the CLI shows it on stderr): a first
run is otherwise silent for up to a minute (the IK and γ kernels; the collision kernels ~10–30 s).

numba would reuse a cached kernel that calls one whose source changed since; the cache is dropped
whenever ftplan's sources change (:mod:`.kernel_cache`).
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from numba import njit as _njit
from numba import prange
from numba.core import event

from .kernel_cache import refresh

__all__ = ["njit", "prange", "KERNEL_GROUPS"]

log = logging.getLogger("ftplan")
_warned = [False]
#: What the compile notice calls a kernel, by the start of its module's name (the first match counts).
KERNEL_GROUPS = (("robot.collision.", "collision"), ("robot.", "IK"))
#: About how long each group takes to compile on a 2-core machine.
COMPILE_TIME = {"collision": "10–30 s", "IK": "up to a minute"}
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
        log.warning("compiling the %s kernels (%s, %s)…", group, when, COMPILE_TIME[group])

    def on_end(self, ev: Any) -> None:
        pass


event.register("numba:compile", _CompileNotice())


def _cache_roots() -> list[Path]:
    """numba's cache folders outside the source tree: ``NUMBA_CACHE_DIR`` and the user's."""
    from numba import config
    from numba.misc.appdirs import AppDirs

    user_dir = getattr(config, "CACHE_DIR", "")  # NUMBA_CACHE_DIR, "" if unset
    roots = [Path(user_dir)] if user_dir else []
    return [*roots, Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)]


refresh(Path(__file__).resolve().parents[1], _cache_roots())  # before any kernel is loaded (module doc)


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
