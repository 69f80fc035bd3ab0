"""Boundary validation: ``check_*`` helpers return float64 arrays or raise :class:`InputError`
naming the argument and what was wrong with it."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from .errors import InputError

#: How far a rotation block may be from orthonormal (max |RᵀR − I|, |det R − 1|) and still count.
ORTHONORMAL_TOL = 1e-6


def check_array(x: Any, name: str, shape_tail: tuple[int, ...] = (), *, allow_batch: bool = True) -> np.ndarray:
    """``x`` as a finite float64 array whose trailing dimensions are ``shape_tail``."""
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected numbers of shape (...,{', '.join(map(str, shape_tail))}), got {type(x).__name__} ({exc})") from None
    k = len(shape_tail)
    if arr.ndim < k or arr.shape[arr.ndim - k:] != shape_tail or (not allow_batch and arr.ndim != k):
        want = ("(..., " if allow_batch else "(") + ", ".join(map(str, shape_tail)) + ")"
        raise InputError(f"{name}: expected shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name}: contains a non-finite value (NaN or inf) at index {tuple(int(i) for i in bad)}")
    return arr


def check_joints(q: Any, name: str = "q", n: int = 6) -> np.ndarray:
    """Joint vector(s) ``(..., n)`` in radians."""
    return check_array(q, name, (n,))


@njit(cache=True)
def _transform_defect(T, tol):
    """First defect among transforms ``T (M, 4, 4)``: ``(index, code, value)``; code 0 = none,
    1 = non-finite entry, 2 = last row not [0, 0, 0, 1], 3 = rotation not orthonormal (value =
    max |RᵀR − I|), 4 = det R ≠ 1 (value = det)."""
    for m in range(T.shape[0]):
        for i in range(4):
            for j in range(4):
                if not np.isfinite(T[m, i, j]):
                    return m, 1, T[m, i, j]
        for j in range(4):
            want = 1.0 if j == 3 else 0.0
            if abs(T[m, 3, j] - want) > tol:
                return m, 2, T[m, 3, j]
        worst = 0.0
        for i in range(3):
            for j in range(3):
                g = T[m, 0, i] * T[m, 0, j] + T[m, 1, i] * T[m, 1, j] + T[m, 2, i] * T[m, 2, j]
                worst = max(worst, abs(g - (1.0 if i == j else 0.0)))
        if worst > tol:
            return m, 3, worst
        det = (T[m, 0, 0] * (T[m, 1, 1] * T[m, 2, 2] - T[m, 1, 2] * T[m, 2, 1])
               - T[m, 0, 1] * (T[m, 1, 0] * T[m, 2, 2] - T[m, 1, 2] * T[m, 2, 0])
               + T[m, 0, 2] * (T[m, 1, 0] * T[m, 2, 1] - T[m, 1, 1] * T[m, 2, 0]))
        if abs(det - 1.0) > tol:
            return m, 4, det
    return -1, 0, 0.0


def check_transform(T: Any, name: str = "T", *, tol: float = ORTHONORMAL_TOL) -> np.ndarray:
    """Homogeneous transform(s) ``(..., 4, 4)`` with a proper orthonormal rotation block."""
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected a (4, 4) homogeneous transform, got {type(T).__name__} ({exc})") from None
    if arr.ndim < 2 or arr.shape[-2:] != (4, 4):
        raise InputError(f"{name}: expected shape (..., 4, 4), got {arr.shape}")
    flat = np.ascontiguousarray(arr.reshape(-1, 4, 4))
    m, code, val = _transform_defect(flat, tol)
    if code == 0:
        return arr
    where = f" at index {tuple(int(i) for i in np.unravel_index(m, arr.shape[:-2]))}" if arr.ndim > 2 else ""
    msg = {
        1: f"contains a non-finite value ({val}){where}",
        2: f"last row must be [0, 0, 0, 1]{where}, has an entry {val:.6g}",
        3: f"rotation block is not orthonormal{where} (max |RᵀR − I| = {val:.3g}, expected ≤ {tol:g})",
        4: f"rotation block is not a proper rotation{where} (det = {val:.6g}, expected 1)",
    }[code]
    raise InputError(f"{name}: {msg}")


def check_joint_number(joint: Any, name: str = "joint") -> int:
    """A joint named as a person names it: an integer 1..6. Returns it unchanged (1-based)."""
    if isinstance(joint, bool) or not isinstance(joint, (int, np.integer)):
        raise InputError(f"{name}: expected a joint number 1..6 (an integer), got {joint!r}")
    if not 1 <= int(joint) <= 6:
        raise InputError(f"{name}: joints are numbered 1..6, got {int(joint)}")
    return int(joint)


def check_scalar(x: Any, name: str, *, positive: bool = False) -> float:
    """A finite real number (optionally > 0)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {x!r}") from None
    if not np.isfinite(v):
        raise InputError(f"{name}: expected a finite number, got {v}")
    if positive and v <= 0:
        raise InputError(f"{name}: expected a positive number, got {v}")
    return v


def check_one_pose(T: Any, name: str = "T") -> np.ndarray:
    """One tool pose ``(4, 4)``, validated."""
    T = check_transform(T, name)
    if T.shape != (4, 4):
        raise InputError(f"{name}: expected one pose of shape (4, 4), got {T.shape} (use ik_batch for many)")
    return T


def check_pose_batch(T: Any, name: str = "T") -> np.ndarray:
    """Poses ``(N, 4, 4)`` (one (4, 4) counts as N = 1), validated, C-contiguous."""
    T = check_transform(T, name)
    if T.ndim == 2:
        T = T[None]
    if T.ndim != 3:
        raise InputError(f"{name}: expected shape (N, 4, 4), got {T.shape}")
    return np.ascontiguousarray(T)
