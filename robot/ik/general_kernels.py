"""Compiled (numba) Newton polish of the general 6R solver's candidates (:meth:`robot.ik.general.GeneralSolver._polish`):
row by row the same Levenberg–Marquardt steps (damping ‖e‖² + 1e-13) on the pose error of the normalized
chain, with the same stopping rules, as the vectorized numpy loop it replaces. Scalar code, one row at a time."""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit


@njit(inline="always")
def _wrap(x):
    """An angle [rad] wrapped to [−π, π) (also when the modulo rounds up to 2π)."""
    w = np.mod(x + np.pi, 2.0 * np.pi) - np.pi
    return w - 2.0 * np.pi if w >= np.pi else w


@njit
def _error(D, Tn, th, e, J, F):
    """Pose error ``e (6,)`` [Δp; rotation vector of R_T·Rᵀ] of ``th (6,)`` against ``Tn`` and the geometric
    Jacobian ``J (6, 6)`` of the chain ``Rz(θ1)·D1 ⋯ Rz(θ6)·D6``; ``F (7, 4, 4)`` scratch (the frames)."""
    F[0] = np.eye(4)
    for i in range(6):
        c, s = np.cos(th[i]), np.sin(th[i])
        for r in range(4):
            f0, f1, f2, f3 = F[i, r, 0], F[i, r, 1], F[i, r, 2], F[i, r, 3]
            for k in range(4):
                a0 = c * D[i, 0, k] - s * D[i, 1, k]
                a1 = s * D[i, 0, k] + c * D[i, 1, k]
                F[i + 1, r, k] = f0 * a0 + f1 * a1 + f2 * D[i, 2, k] + f3 * D[i, 3, k]
    for k in range(3):
        e[k] = Tn[k, 3] - F[6, k, 3]
    R = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            R[a, b] = Tn[a, 0] * F[6, b, 0] + Tn[a, 1] * F[6, b, 1] + Tn[a, 2] * F[6, b, 2]
    v0, v1, v2 = 0.5 * (R[2, 1] - R[1, 2]), 0.5 * (R[0, 2] - R[2, 0]), 0.5 * (R[1, 0] - R[0, 1])
    sn = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    ang = math.atan2(sn, 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0))
    scale = ang / max(sn, 1e-300) if sn > 1e-12 else 1.0
    e[3], e[4], e[5] = v0 * scale, v1 * scale, v2 * scale
    for i in range(6):
        zx, zy, zz = F[i, 0, 2], F[i, 1, 2], F[i, 2, 2]
        rx, ry, rz = F[6, 0, 3] - F[i, 0, 3], F[6, 1, 3] - F[i, 1, 3], F[6, 2, 3] - F[i, 2, 3]
        J[0, i], J[1, i], J[2, i] = zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx
        J[3, i], J[4, i], J[5, i] = zx, zy, zz


@njit
def polish(D, Tn, theta, steps, converged):
    """Newton (LM) polish of each row of ``theta (n, 6)`` on the chain ``D (6, 4, 4)`` towards ``Tn (4, 4)``.

    Returns ``(θ (n, 6) wrapped, residual (n,) = max(|Δp|, |Δφ|), moved (n,) [rad], J (n, 6, 6))``. At most
    ``steps`` steps a row; a row stops once ‖e‖ ≤ ``converged``, or when still ‖e‖² ≥ 1e-6 after 3 steps."""
    n = theta.shape[0]
    out = np.empty((n, 6))
    res = np.full(n, np.inf)
    moved = np.zeros(n)
    jac = np.zeros((n, 6, 6))
    e = np.empty(6)
    J = np.empty((6, 6))
    F = np.empty((7, 4, 4))
    th = np.empty(6)
    start = np.empty(6)
    for k in range(n):
        for i in range(6):
            x = theta[k, i]
            th[i] = _wrap(x if np.isfinite(x) else 0.0)
            start[i] = th[i]
        for it in range(steps + 1):
            _error(D, Tn, th, e, J, F)
            res[k] = max(math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]))
            jac[k] = J
            ee = 0.0
            for i in range(6):
                ee += e[i] * e[i]
            if not (ee > converged * converged and (it < 3 or ee < 1e-6)) or it == steps:
                break
            H = J.T @ J
            for i in range(6):
                H[i, i] += ee + 1e-13
            g = J.T @ e
            try:
                step = np.linalg.solve(H, g)
            except Exception:  # singular even with its damping: the pseudo-inverse's step
                step = np.linalg.pinv(H) @ g
            for i in range(6):
                s = step[i] if np.isfinite(step[i]) else 0.0
                th[i] += min(max(s, -1.0), 1.0)
        mv = 0.0
        for i in range(6):
            mv = max(mv, abs(_wrap(th[i] - start[i])))
            out[k, i] = _wrap(th[i])
        moved[k] = mv
    return out, res, moved, jac


@njit
def last_angle(phi, W, C):
    """φ6 [rad] of each row of role angles ``phi (n, 6)`` (its first five used): Rz(φ6)·e1 =
    (C5ᵀ·Rz(−φ5) ⋯ C1ᵀ·Rz(−φ1))·W·e1 for the chain ``C (5, 4, 4)``, ``W (4, 4)`` -> ``(n,)``."""
    n = phi.shape[0]
    out = np.empty(n)
    for k in range(n):
        w0, w1, w2 = W[0, 0], W[1, 0], W[2, 0]
        for r in range(5):
            c, s = np.cos(phi[k, r]), np.sin(phi[k, r])
            x, y = c * w0 + s * w1, c * w1 - s * w0
            w0, w1, w2 = (x * C[r, 0, 0] + y * C[r, 1, 0] + w2 * C[r, 2, 0], x * C[r, 0, 1] + y * C[r, 1, 1] + w2 * C[r, 2, 1],
                          x * C[r, 0, 2] + y * C[r, 1, 2] + w2 * C[r, 2, 2])
        out[k] = math.atan2(w1, w0)
    return out
