"""Denavit–Hartenberg tables and the link transforms they define.

Internally every arm is held in **standard (distal) DH** form,

    A_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),   θ_i = direction_i · q_i + offset_i,

with a constant base transform in front and a constant tool transform behind. ``direction`` (±1 per
joint, default +1) says whether the joint turns about +z or −z of its DH frame. A **modified
(Craig)** table, A_i = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i), converts exactly: since
Rx(α)·Tx(a) = Tx(a)·Rx(α), the product regroups into standard links with row i taking a_i, α_i from
the modified row i+1, the first row's Rx(α_0)·Tx(a_0) moving into the base transform and the last
standard row having a = α = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robot.core.checks import check_array
from robot.core.errors import InputError

from .spatial import rot_x, translation


@dataclass(frozen=True, eq=False)
class DHTable:
    """Standard-DH parameters of a 6R arm, each ``(6,)``: a [m], alpha [rad], d [m], offset [rad],
    and the joint directions (±1): θ = direction · q + offset."""

    a: np.ndarray
    alpha: np.ndarray
    d: np.ndarray
    offset: np.ndarray
    direction: np.ndarray = field(default_factory=lambda: np.ones(6))

    def __post_init__(self) -> None:
        for name in ("a", "alpha", "d", "offset", "direction"):
            v = getattr(self, name)
            v = check_array(v, f"dh.{name}", (6,), allow_batch=False).copy()
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        bad = np.abs(self.direction) != 1.0
        if np.any(bad):
            i = int(np.argmax(bad))
            raise InputError(f"direction: joint {i + 1} has {self.direction[i]:g} (expected +1 or -1: the joint turns about +z or -z)")

    @property
    def packed(self) -> np.ndarray:
        """``(6, 5)`` rows (a, alpha, d, offset, direction), C-contiguous, for the compiled kernels."""
        return np.ascontiguousarray(np.stack([self.a, self.alpha, self.d, self.offset, self.direction], axis=1))

    def theta(self, q: np.ndarray) -> np.ndarray:
        """DH angles ``θ = direction · q + offset`` of joint vectors ``q (..., 6)`` [rad]."""
        return q * self.direction + self.offset

    def joints(self, theta: np.ndarray) -> np.ndarray:
        """Joint angles ``q = direction · (θ − offset)`` of DH angles ``(..., 6)`` [rad] (not wrapped)."""
        return (theta - self.offset) * self.direction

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


def link_transforms(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The standard-DH link transforms ``A_i(q_i)`` for joint vectors ``Q (M, 6)``; ``P (6, 4)`` rows
    (a, α, d, offset) or ``(6, 5)`` rows with the direction too -> ``(M, 6, 4, 4)``."""
    th = (Q * P[:, 4] if P.shape[1] > 4 else Q) + P[:, 3]
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(P[:, 1]), np.sin(P[:, 1])
    a, d = P[:, 0], P[:, 2]
    A = np.zeros(Q.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
    A[..., 3, 3] = 1.0
    return A


def chain_frames(P: np.ndarray, base: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """World frames 0..6 for joint vectors ``Q (M, 6)``; ``P`` as in :func:`link_transforms` -> ``(M, 7, 4, 4)``."""
    A = link_transforms(P, Q)
    F = np.empty((Q.shape[0], 7, 4, 4))
    F[:, 0] = base
    for i in range(6):
        np.matmul(F[:, i], A[:, i], out=F[:, i + 1])
    return F


def chain_tool(P: np.ndarray, base: np.ndarray, tool: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Tool poses ``base · A1 ⋯ A6 · tool`` for ``Q (M, 6)`` -> ``(M, 4, 4)``."""
    A = link_transforms(P, Q)
    X = base @ A[:, 0]
    for i in range(1, 6):
        X = X @ A[:, i]
    return X @ tool


def chain_jacobian(P: np.ndarray, base: np.ndarray, tool: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Geometric Jacobians of the tool point, world frame, rows ``[v; ω]``: ``Q (M, 6) -> (M, 6, 6)``."""
    F = chain_frames(P, base, Q)
    p = F[:, 6, :3, :3] @ tool[:3, 3] + F[:, 6, :3, 3]  # (M, 3) the tool point
    z = F[:, :6, :3, 2]  # (M, 6, 3) joint axes, each turned the way its joint turns
    if P.shape[1] > 4:
        z = z * P[:, 4][None, :, None]
    r = p[:, None, :] - F[:, :6, :3, 3]
    J = np.empty((Q.shape[0], 6, 6))
    J[:, :3, :] = np.swapaxes(np.cross(z, r), 1, 2)
    J[:, 3:, :] = np.swapaxes(z, 1, 2)
    return J
