"""Boundary validation: ``check_*`` helpers return float64 arrays (or plain numbers) or raise
:class:`~robot.errors.InputError` naming the argument and what was wrong with it.

Pure numpy: importing this module (and the kinematics above it) costs no compilation.
"""

from __future__ import annotations

import math
import numbers
import os
import stat
from typing import Any

import numpy as np

from .errors import InputError

#: How far a rotation block may be from orthonormal (max |RᵀR − I|, |det R − 1|) and still count.
ORTHONORMAL_TOL = 1e-6
#: An echoed value longer than this (characters) is cut in a message, saying how long it was.
ECHO_MAX = 80


def echo(x: Any, limit: int = ECHO_MAX) -> str:
    """``repr(x)`` for a message, cut to ``limit`` characters (with its full length said)."""
    r = x.isoformat() if hasattr(x, "isoformat") and not isinstance(x, (str, bytes)) else repr(x)  # a TOML date as written
    return r if len(r) <= limit else f"{r[:limit]}… ({len(r)} characters)"


def _as_float_array(x: Any, name: str, want: str) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise InputError(f"{name}: expected {want}, got a string {echo(x)}")
    if np.iscomplexobj(x):
        raise InputError(f"{name}: expected real numbers, got complex values")
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected {want}, got {type(x).__name__} ({echo(str(exc))})") from None


def check_array(x: Any, name: str, shape_tail: tuple[int, ...] = (), *, allow_batch: bool = True) -> np.ndarray:
    """``x`` as a finite float64 array whose trailing dimensions are ``shape_tail``."""
    arr = _as_float_array(x, name, f"numbers of shape (...,{', '.join(map(str, shape_tail))})")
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


def check_joint_number(joint: Any, name: str = "joint") -> int:
    """A joint named as a person names it: an integer 1..6. Returns it unchanged (1-based)."""
    if isinstance(joint, bool) or not isinstance(joint, (int, np.integer)):
        raise InputError(f"{name}: expected a joint number 1..6 (an integer), got {echo(joint)}")
    if not 1 <= int(joint) <= 6:
        raise InputError(f"{name}: joints are numbered 1..6, got {int(joint)}")
    return int(joint)


def check_scalar(x: Any, name: str, *, positive: bool = False, nonneg: bool = False) -> float:
    """A finite real number (optionally > 0 or ≥ 0). Strings, booleans and complex numbers are refused."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (numbers.Real, np.floating, np.integer)):
        if not (isinstance(x, np.ndarray) and x.shape == () and np.issubdtype(x.dtype, np.number)
                and not np.iscomplexobj(x)):
            raise InputError(f"{name}: expected a number, got {type(x).__name__} {echo(x)}")
    try:
        v = float(x)
    except OverflowError:  # a Python int beyond any float
        raise InputError(f"{name}: expected a finite number, got an integer of {len(str(abs(int(x))))} digits") from None
    if not math.isfinite(v):
        raise InputError(f"{name}: expected a finite number, got {v}")
    if positive and v <= 0:
        raise InputError(f"{name}: expected a positive number, got {v}")
    if nonneg and v < 0:
        raise InputError(f"{name}: expected a number >= 0, got {v}")
    return v


# ------------------------------------------------------------------------------------ transforms
_LAST = np.array([0.0, 0.0, 0.0, 1.0])


def _defect_one(a: np.ndarray, tol: float) -> tuple[int, float]:
    """The first defect of one transform ``(4, 4)`` as ``(code, value)`` (see :func:`_defects`).
    Straight-line code on plain Python floats: a single pose is checked in about 2 µs."""
    (r00, r01, r02, t0), (r10, r11, r12, t1), (r20, r21, r22, t2), (l0, l1, l2, l3) = a.tolist()
    if not math.isfinite(r00 + r01 + r02 + t0 + r10 + r11 + r12 + t1 + r20 + r21 + r22 + t2 + l0 + l1 + l2 + l3):
        for x in a.ravel().tolist():  # the sum overflows or is NaN: find the entry (if any)
            if not math.isfinite(x):
                return 1, x
    for x, want in ((l0, 0.0), (l1, 0.0), (l2, 0.0), (l3, 1.0)):
        if abs(x - want) > tol:
            return 2, x
    worst = max(abs(r00 * r00 + r10 * r10 + r20 * r20 - 1.0), abs(r01 * r01 + r11 * r11 + r21 * r21 - 1.0),
                abs(r02 * r02 + r12 * r12 + r22 * r22 - 1.0), abs(r00 * r01 + r10 * r11 + r20 * r21),
                abs(r00 * r02 + r10 * r12 + r20 * r22), abs(r01 * r02 + r11 * r12 + r21 * r22))
    if not worst <= tol:
        return 3, worst
    det = r00 * (r11 * r22 - r12 * r21) - r01 * (r10 * r22 - r12 * r20) + r02 * (r10 * r21 - r11 * r20)
    if abs(det - 1.0) > tol:
        return 4, det
    return 0, 0.0


def _defects(flat: np.ndarray, tol: float) -> tuple[int, int, float]:
    """First defect among transforms ``flat (M, 4, 4)``: ``(index, code, value)``; code 0 = none,
    1 = non-finite entry, 2 = last row not [0, 0, 0, 1], 3 = rotation not orthonormal (value =
    max |RᵀR − I|), 4 = det R ≠ 1 (value = det)."""
    if flat.shape[0] == 1:
        code, val = _defect_one(flat[0], tol)
        return (0 if code else -1), code, val
    finite = np.isfinite(flat).all(axis=(1, 2))
    with np.errstate(invalid="ignore"):
        last = np.abs(flat[:, 3, :] - _LAST).max(axis=1) > tol
        R = flat[:, :3, :3]
        orth = np.abs(np.matmul(np.swapaxes(R, 1, 2), R) - np.eye(3)).max(axis=(1, 2))
        det = np.linalg.det(np.where(finite[:, None, None], R, 0.0))
    codes = np.select([~finite, last, orth > tol, np.abs(det - 1.0) > tol], [1, 2, 3, 4], 0)
    bad = np.flatnonzero(codes)
    if not len(bad):
        return -1, 0, 0.0
    m = int(bad[0])
    code, val = _defect_one(flat[m], tol)
    return m, code, val


def check_transform(T: Any, name: str = "T", *, tol: float = ORTHONORMAL_TOL) -> np.ndarray:
    """Homogeneous transform(s) ``(..., 4, 4)`` with a proper orthonormal rotation block."""
    arr = _as_float_array(T, name, "a (4, 4) homogeneous transform")
    if arr.ndim < 2 or arr.shape[-2:] != (4, 4):
        raise InputError(f"{name}: expected shape (..., 4, 4), got {arr.shape}")
    if arr.size == 0:
        return arr
    m, code, val = _defects(arr.reshape(-1, 4, 4), tol)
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


def check_tolerance(tol: Any, name: str = "tol") -> float:
    """A positive finite tolerance."""
    return check_scalar(tol, name, positive=True)


_FILE_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISCHR, "a character device"),
               (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` is when it is not a regular file ("a directory", "a named
    pipe (FIFO)", a device, a socket), or "" for a regular file."""
    if stat.S_ISREG(mode):
        return ""
    return next((what for test, what in _FILE_KINDS if test(mode)), "a special file")


def special_file(path: str | os.PathLike[str]) -> str:
    """:func:`file_kind` of what ``path`` names (links followed), without opening it: "" for a
    regular file and for a path that does not exist or cannot be looked at (opening it says why)."""
    try:
        return file_kind(os.stat(path).st_mode)
    except (OSError, ValueError):
        return ""
