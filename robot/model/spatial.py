"""Rigid-body helpers, batched over leading dimensions (numpy). Angles in radians, lengths in metres.

Names follow ``<to>_from_<from>``; transforms are ``(..., 4, 4)`` homogeneous matrices.
"""

from __future__ import annotations

import numpy as np
import numpy.typing

#: The tool axes by name, as array indices.
AXES = {"x": 0, "y": 1, "z": 2}


def rot_x(angle: np.ndarray | float) -> np.ndarray:
    """Homogeneous rotation about x, ``(...) -> (..., 4, 4)`` (erratum E3's form of eq. 18)."""
    return _rot(angle, 0)


def rot_y(angle: np.ndarray | float) -> np.ndarray:
    """Homogeneous rotation about y, ``(...) -> (..., 4, 4)``."""
    return _rot(angle, 1)


def rot_z(angle: np.ndarray | float) -> np.ndarray:
    """Homogeneous rotation about z, ``(...) -> (..., 4, 4)``."""
    return _rot(angle, 2)


def rot_axis(axis: str, angle: np.ndarray | float) -> np.ndarray:
    """Homogeneous rotation about ``axis`` in {"x", "y", "z"}."""
    return _rot(angle, "xyz".index(axis))


def _rot(angle: np.ndarray | float, k: int) -> np.ndarray:
    a = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    T = np.zeros(a.shape + (4, 4))
    i, j = [(1, 2), (2, 0), (0, 1)][k]
    T[..., k, k] = 1.0
    T[..., 3, 3] = 1.0
    T[..., i, i] = c
    T[..., j, j] = c
    T[..., i, j] = -s
    T[..., j, i] = s
    return T


def translation(xyz: "np.typing.ArrayLike") -> np.ndarray:
    """Homogeneous translation, ``(..., 3) -> (..., 4, 4)``."""
    xyz = np.asarray(xyz, dtype=np.float64)
    T = np.zeros(xyz.shape[:-1] + (4, 4))
    T[..., :3, :3] = np.eye(3)
    T[..., :3, 3] = xyz
    T[..., 3, 3] = 1.0
    return T


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms ``(..., 4, 4)`` (uses Rᵀ, not a general inverse)."""
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def matrix_from_euler_zyx(e: np.ndarray) -> np.ndarray:
    """Rotation ``R = Rz(e0) Ry(e1) Rx(e2)`` as the paper prints attitudes; ``(..., 3) -> (..., 3, 3)``."""
    e = np.asarray(e, dtype=np.float64)
    return (rot_z(e[..., 0]) @ rot_y(e[..., 1]) @ rot_x(e[..., 2]))[..., :3, :3]


def euler_zyx_from_matrix(R: np.ndarray) -> np.ndarray:
    """ZYX Euler angles ``[yaw, pitch, roll]`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)``; ``(..., 3, 3) -> (..., 3)``.

    At pitch = ±90° (gimbal lock) roll is set to 0 and yaw carries the whole rotation about z.
    """
    R = np.asarray(R, dtype=np.float64)[..., :3, :3]
    pitch = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 0, 0], R[..., 1, 0]))
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    lock = np.hypot(R[..., 0, 0], R[..., 1, 0]) < 1e-12
    yaw = np.where(lock, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), yaw)
    roll = np.where(lock, 0.0, roll)
    return np.stack([yaw, pitch, roll], axis=-1)


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> np.ndarray:
    """Angle (rad) of the relative rotation ``R_aᵀ R_b``; accurate near 0 (uses atan2, not acos)."""
    Rr = np.swapaxes(R_a[..., :3, :3], -1, -2) @ R_b[..., :3, :3]
    v = np.stack([Rr[..., 2, 1] - Rr[..., 1, 2], Rr[..., 0, 2] - Rr[..., 2, 0], Rr[..., 1, 0] - Rr[..., 0, 1]], axis=-1)
    return np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(Rr, axis1=-2, axis2=-1) - 1.0))


def pose_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(position error [m], orientation error [rad])`` between transforms, broadcast over leading dims.

    With R = R_aᵀ R_b, sin θ is half the norm of R's skew part and cos θ = (tr R − 1)/2: atan2 of
    the two keeps small angles exact (acos of the trace alone loses half the digits).
    """
    A = np.asarray(T_a, dtype=np.float64)
    B = np.asarray(T_b, dtype=np.float64)
    dp = np.linalg.norm(A[..., :3, 3] - B[..., :3, 3], axis=-1)
    return dp, rotation_angle(A, B)


def wrap_angle(q: np.ndarray | float) -> np.ndarray:
    """Wrap to (−π, π]."""
    q = np.asarray(q, dtype=np.float64)
    w = np.mod(q + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a − b`` wrapped to (−π, π]."""
    return wrap_angle(np.asarray(a) - np.asarray(b))


def distinct_rows(q: np.ndarray, tol: float = 1e-9) -> list[int]:
    """Indices of the rows of ``q (k, 6)`` [rad] that differ from every earlier kept row by more
    than ``tol`` in some joint, modulo 2π."""
    out: list[int] = []
    for i in range(len(q)):
        if all(np.abs(angle_diff(q[i], q[k])).max() > tol for k in out):
            out.append(i)
    return out
