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
from numba import njit, prange

from .checks import check_array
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

    @property
    def packed(self) -> np.ndarray:
        """``(6, 4)`` rows (a, alpha, d, offset), C-contiguous, for the compiled kernels."""
        return np.ascontiguousarray(np.stack([self.a, self.alpha, self.d, self.offset], axis=1))

    def rows(self) -> list[tuple[float, float, float, float]]:
        """``[(a, alpha, d, offset), ...]`` one tuple per joint."""
        return [(float(a), float(al), float(d), float(o)) for a, al, d, o in zip(self.a, self.alpha, self.d, self.offset, strict=True)]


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


@njit(cache=True, inline="always")
def _mul_link(F, a, ca, sa, d, th, out):
    """out = F · A(θ) for the standard-DH link (a, α, d): F, out (4, 4) (may not alias)."""
    ct, st = np.cos(th), np.sin(th)
    for i in range(4):
        f0, f1, f2, f3 = F[i, 0], F[i, 1], F[i, 2], F[i, 3]
        out[i, 0] = f0 * ct + f1 * st
        out[i, 1] = -f0 * st * ca + f1 * ct * ca + f2 * sa
        out[i, 2] = f0 * st * sa - f1 * ct * sa + f2 * ca
        out[i, 3] = f0 * a * ct + f1 * a * st + f2 * d + f3


@njit(cache=True)
def _frames_row(P, base, q, F):
    """Frames 0..6 of one joint vector into ``F (7, 4, 4)``."""
    F[0] = base
    for i in range(6):
        _mul_link(F[i], P[i, 0], np.cos(P[i, 1]), np.sin(P[i, 1]), P[i, 2], q[i] + P[i, 3], F[i + 1])


@njit(cache=True)
def _tool_row(P, base, tool, q, X, Y, out):
    """``base · A1 ⋯ A6 · tool`` of one joint vector into ``out (4, 4)``; X, Y are (4, 4) scratch."""
    X[:] = base
    for i in range(6):
        _mul_link(X, P[i, 0], np.cos(P[i, 1]), np.sin(P[i, 1]), P[i, 2], q[i] + P[i, 3], Y)
        X[:] = Y
    for r in range(4):
        for c in range(4):
            out[r, c] = X[r, 0] * tool[0, c] + X[r, 1] * tool[1, c] + X[r, 2] * tool[2, c] + X[r, 3] * tool[3, c]


@njit(cache=True)
def _frames_serial(P, base, Q, F):
    for m in range(Q.shape[0]):
        _frames_row(P, base, Q[m], F[m])


@njit(cache=True, parallel=True)
def _frames_parallel(P, base, Q, F):
    for m in prange(Q.shape[0]):
        _frames_row(P, base, Q[m], F[m])


@njit(cache=True)
def _tool_serial(P, base, tool, Q, T):
    X, Y = np.empty((4, 4)), np.empty((4, 4))
    for m in range(Q.shape[0]):
        _tool_row(P, base, tool, Q[m], X, Y, T[m])


@njit(cache=True, parallel=True)
def _tool_parallel(P, base, tool, Q, T):
    for b in prange((Q.shape[0] + 255) // 256):
        X, Y = np.empty((4, 4)), np.empty((4, 4))
        for m in range(b * 256, min(Q.shape[0], (b + 1) * 256)):
            _tool_row(P, base, tool, Q[m], X, Y, T[m])


@njit(cache=True)
def _jacobian_row(P, base, tool, q, F, J):
    """Geometric Jacobian (world frame, rows [v; ω]) of one joint vector into ``J (6, 6)``; F (7, 4, 4) scratch."""
    _frames_row(P, base, q, F)
    p = np.empty(3)
    for r in range(3):
        p[r] = F[6, r, 0] * tool[0, 3] + F[6, r, 1] * tool[1, 3] + F[6, r, 2] * tool[2, 3] + F[6, r, 3]
    for i in range(6):
        zx, zy, zz = F[i, 0, 2], F[i, 1, 2], F[i, 2, 2]
        dx, dy, dz = p[0] - F[i, 0, 3], p[1] - F[i, 1, 3], p[2] - F[i, 2, 3]
        J[0, i] = zy * dz - zz * dy
        J[1, i] = zz * dx - zx * dz
        J[2, i] = zx * dy - zy * dx
        J[3, i], J[4, i], J[5, i] = zx, zy, zz


@njit(cache=True)
def _jacobian_serial(P, base, tool, Q, J):
    F = np.empty((7, 4, 4))
    for m in range(Q.shape[0]):
        _jacobian_row(P, base, tool, Q[m], F, J[m])


@njit(cache=True, parallel=True)
def _jacobian_parallel(P, base, tool, Q, J):
    for b in prange((Q.shape[0] + 255) // 256):
        F = np.empty((7, 4, 4))
        for m in range(b * 256, min(Q.shape[0], (b + 1) * 256)):
            _jacobian_row(P, base, tool, Q[m], F, J[m])


#: Batches at least this large run on every core (below it, thread start-up costs more than it saves).
PARALLEL_MIN = 4096


def chain_frames(P: np.ndarray, base: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """World frames 0..6 for joint vectors ``Q (M, 6)``; ``P (6, 4)`` rows (a, α, d, offset) -> ``(M, 7, 4, 4)``."""
    F = np.empty((Q.shape[0], 7, 4, 4))
    (_frames_parallel if Q.shape[0] >= PARALLEL_MIN else _frames_serial)(P, base, Q, F)
    return F


def chain_jacobian(P: np.ndarray, base: np.ndarray, tool: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Geometric Jacobians of the tool point, world frame, rows ``[v; ω]``: ``Q (M, 6) -> (M, 6, 6)``."""
    J = np.empty((Q.shape[0], 6, 6))
    (_jacobian_parallel if Q.shape[0] >= PARALLEL_MIN else _jacobian_serial)(P, base, tool, Q, J)
    return J


def chain_tool(P: np.ndarray, base: np.ndarray, tool: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Tool poses ``base · A1 ⋯ A6 · tool`` for ``Q (M, 6)`` -> ``(M, 4, 4)``."""
    T = np.empty((Q.shape[0], 4, 4))
    (_tool_parallel if Q.shape[0] >= PARALLEL_MIN else _tool_serial)(P, base, tool, Q, T)
    return T
