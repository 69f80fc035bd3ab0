"""The arm's parts placed at one configuration, compiled: what :meth:`ArmScene._placed` computes
for a batch, for a single ``q (6,)`` without numpy's per-call overhead (OMPL asks one
configuration at a time). The same operations in the same order (4 × 4 products through BLAS as
numpy's ``matmul``), so the same numbers bit for bit."""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit

from .segments import _closest_st

__all__ = ["placed_one"]


@njit
def _link_into(A, P, i, q):
    """Link i's DH transform at the configuration ``q (6,)`` [rad] written into ``A (4, 4)``."""
    th = (q[i] * P[i, 4] if P.shape[1] > 4 else q[i]) + P[i, 3]
    ct, st = math.cos(th), math.sin(th)
    ca, sa = math.cos(P[i, 1]), math.sin(P[i, 1])
    a, d = P[i, 0], P[i, 2]
    A[0, 0], A[0, 1], A[0, 2], A[0, 3] = ct, -st * ca, st * sa, a * ct
    A[1, 0], A[1, 1], A[1, 2], A[1, 3] = st, ct * ca, -ct * sa, a * st
    A[2, 0], A[2, 1], A[2, 2], A[2, 3] = 0.0, sa, ca, d
    A[3, 0], A[3, 1], A[3, 2], A[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit
def _frames(P, base, tool, q):
    """Frames 0..6 and the tool frame of one configuration -> ``(8, 4, 4)`` (:func:`robot.model.dh.chain_frames`)."""
    F = np.empty((8, 4, 4))
    F[0] = base
    A = np.empty((4, 4))
    for i in range(6):
        _link_into(A, P, i, q)
        F[i + 1] = F[i] @ A
    F[7] = F[6] @ tool
    return F


def placed_one(P: np.ndarray, base: np.ndarray, tool: np.ndarray, q: np.ndarray, frame: np.ndarray, T_local: np.ndarray,
               ends_local: np.ndarray, ends_world: np.ndarray, pi: np.ndarray, pj: np.ndarray,
               radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Part poses ``(1, n_parts, 4, 4)`` and pair bounds ``(1, P)`` of one configuration ``q (6,)``."""
    return _placed_kernel(P, base, tool, q, frame, T_local, ends_local, ends_world, pi, pj, radii)


@njit
def _placed_kernel(P, base, tool, q, frame, T_local, ends_local, ends_world, pi, pj, radii):
    F = _frames(P, base, tool, q)
    n = frame.shape[0]
    T = np.empty((1, n, 4, 4))
    ends = np.empty((n + ends_world.shape[0], 2, 3))
    for k in range(n):
        B = F[frame[k]].copy()
        T[0, k] = B @ T_local[k]
        for e in range(2):
            for i in range(3):
                ends[k, e, i] = (B[i, 0] * ends_local[k, e, 0] + B[i, 1] * ends_local[k, e, 1]
                                 + B[i, 2] * ends_local[k, e, 2]) + B[i, 3]
    ends[n:] = ends_world
    lb = np.empty((1, pi.shape[0]))
    for p in range(pi.shape[0]):
        a, b = ends[pi[p]], ends[pj[p]]
        lb[0, p] = math.sqrt(_closest_st(a[0], a[1], b[0], b[1])[0]) - radii[p]
    return T, lb
