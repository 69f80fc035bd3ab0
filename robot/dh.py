"""Denavit–Hartenberg tables and the link transforms they define.

Internally every arm is held in **standard (distal) DH** form,

    A_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),   θ_i = q_i + offset_i,

with a constant base transform in front and a constant tool transform behind. A **modified
(Craig)** table, A_i = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i), converts exactly: since
Rx(α)·Tx(a) = Tx(a)·Rx(α), the product regroups into standard links with row i taking a_i, α_i from
the modified row i+1, the first row's Rx(α_0)·Tx(a_0) moving into the base transform and the last
standard row having a = α = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import check_array
from .errors import InputError
from .spatial import rot_x, translation


@dataclass(frozen=True, eq=False)
class DHTable:
    """Standard-DH parameters of a 6R arm, each ``(6,)``: a [m], alpha [rad], d [m], offset [rad]."""

    a: np.ndarray
    alpha: np.ndarray
    d: np.ndarray
    offset: np.ndarray

    def __post_init__(self) -> None:
        for name in ("a", "alpha", "d", "offset"):
            v = getattr(self, name)
            v = check_array(v, f"dh.{name}", (6,), allow_batch=False).copy()
            v.setflags(write=False)
            object.__setattr__(self, name, v)

    def rows(self) -> list[tuple[float, float, float, float]]:
        """``[(a, alpha, d, offset), ...]`` one tuple per joint."""
        return [tuple(float(x) for x in r) for r in np.stack([self.a, self.alpha, self.d, self.offset], axis=1)]


def table_from_rows(rows, convention: str = "standard") -> tuple[DHTable, np.ndarray]:
    """Build a standard :class:`DHTable` from rows ``(a, alpha, d, offset)`` (lengths m, angles rad).

    For ``convention="modified"`` each row is ``(a_{i-1}, alpha_{i-1}, d_i, offset_i)`` as in Craig's
    table. Returns ``(table, base)`` where ``base`` (4, 4) is the constant transform the conversion
    moves in front of the first joint (identity for standard tables).
    """
    if convention not in ("standard", "modified"):
        raise InputError(f"convention: expected 'standard' or 'modified', got {convention!r}")
    try:
        arr = np.asarray(rows, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"dh: expected 6 rows of (a, alpha, d, offset) numbers ({exc})") from None
    if arr.size == 0:
        raise InputError("dh: the DH table is empty (expected 6 rows of (a, alpha, d, offset))")
    if arr.ndim != 2 or arr.shape[1] not in (3, 4):
        raise InputError(f"dh: expected rows of (a, alpha, d[, offset]), got an array of shape {arr.shape}")
    if arr.shape[0] != 6:
        raise InputError(f"dh: ftplan plans for 6R arms; expected 6 rows, got {arr.shape[0]}")
    if arr.shape[1] == 3:
        arr = np.concatenate([arr, np.zeros((6, 1))], axis=1)
    arr = check_array(arr, "dh", (6, 4), allow_batch=False)
    a, alpha, d, off = arr.T
    if convention == "standard":
        return DHTable(a, alpha, d, off), np.eye(4)
    base = rot_x(alpha[0]) @ translation([a[0], 0.0, 0.0])
    a_std = np.append(a[1:], 0.0)
    alpha_std = np.append(alpha[1:], 0.0)
    return DHTable(a_std, alpha_std, d, off), base


def link_transforms(dh: DHTable, q: np.ndarray) -> np.ndarray:
    """Standard-DH link transforms ``A_1..A_6`` for joint angles ``q (..., 6)`` -> ``(..., 6, 4, 4)``."""
    th = q + dh.offset
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(dh.alpha), np.sin(dh.alpha)
    A = np.zeros(q.shape[:-1] + (6, 4, 4))
    A[..., 0, 0] = ct
    A[..., 0, 1] = -st * ca
    A[..., 0, 2] = st * sa
    A[..., 0, 3] = dh.a * ct
    A[..., 1, 0] = st
    A[..., 1, 1] = ct * ca
    A[..., 1, 2] = -ct * sa
    A[..., 1, 3] = dh.a * st
    A[..., 2, 1] = sa
    A[..., 2, 2] = ca
    A[..., 2, 3] = dh.d
    A[..., 3, 3] = 1.0
    return A
