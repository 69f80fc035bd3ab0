"""numba's ``njit`` with an on-disk cache where one can be written, and a plain compile where not.

numba caches compiled kernels beside the sources, else in the user's cache folder. When neither
is writable it refuses to decorate a function with ``cache=True`` ("no locator available"); the
kernels are then compiled in memory on first use instead (10–30 s per process), with one warning.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

from numba import njit as _njit
from numba import prange

__all__ = ["njit", "prange"]

_warned = [False]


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
