"""Numerical IK: batched Levenberg–Marquardt (damped least squares) from many starts.

Used for arms outside the closed-form family, and to find the *closest* pose a locked arm can
reach when the target is not reachable. The residual is ``[Δp; ℓ·Δφ]`` with Δp the position error
[m], Δφ the rotation vector of ``R_target · R(q)ᵀ`` [rad] and ℓ = ``orientation_scale`` [m/rad]
(1 m per rad by default: 1° weighs as much as 17.5 mm).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robot.model.spatial import distinct_rows, pose_error, pose_residual, wrap_angle

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics


@dataclass(frozen=True)
class LMOptions:
    """Options of :func:`least_squares`."""

    max_iter: int = 200
    tol: float = 1e-13
    orientation_scale: float = 1.0
    lam0: float = 1e-3


DEFAULT_LM = LMOptions()


def damped_step(J: np.ndarray, r: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """The damped least-squares (Levenberg–Marquardt) step ``(JᵀJ + λI)⁻¹ Jᵀ r`` of each row: Jacobians
    ``J (K, 6, n)``, residuals ``r (K, 6)``, damping λ ``(K,)`` -> ``(K, n)``. A system singular even with
    its damping gets the pseudo-inverse's step. Every damped least-squares loop in robot/ steps with this."""
    H = np.swapaxes(J, -1, -2) @ J + damping[:, None, None] * np.eye(J.shape[-1])
    g = np.einsum("kij,ki->kj", J, r)[..., None]
    try:
        return np.linalg.solve(H, g)[..., 0]
    except np.linalg.LinAlgError:
        return (np.linalg.pinv(H) @ g)[..., 0]


def _residual(arm: "Kinematics", q: np.ndarray, T: np.ndarray, ell: float) -> np.ndarray:
    """``(K, 6)`` residuals ``[Δp; ℓ·Δφ]`` of joint vectors ``q (K, 6)`` against one pose ``T``."""
    return pose_residual(T, arm.fk(q), ell)


def least_squares(
    arm: "Kinematics", T: np.ndarray, q0: np.ndarray, free: np.ndarray | None = None, options: LMOptions = DEFAULT_LM
) -> tuple[np.ndarray, np.ndarray]:
    """Minimize the pose residual from each start ``q0 (K, 6)`` over the ``free (6,)`` joints.

    Returns ``(q (K, 6), cost (K,))`` with cost = ½‖residual‖². Joints not free stay bit for bit.
    """
    q = np.array(q0, dtype=np.float64, copy=True).reshape(-1, 6)
    free = np.ones(6, bool) if free is None else np.asarray(free, bool)
    idx = np.flatnonzero(free)
    ell = options.orientation_scale
    w = np.array([1.0, 1.0, 1.0, ell, ell, ell])
    r = _residual(arm, q, T, ell)
    cost = 0.5 * np.einsum("ki,ki->k", r, r)
    lam = np.full(len(q), options.lam0)
    active = np.ones(len(q), bool)
    for _ in range(options.max_iter):
        if not active.any():
            break
        a = np.flatnonzero(active)
        cost_before = cost.copy()
        J = arm.jacobian(q[a])[:, :, idx] * w[None, :, None]
        dq = damped_step(J, r[a], lam[a])
        qn = q[a].copy()
        qn[:, idx] += dq
        rn = _residual(arm, qn, T, ell)
        cn = 0.5 * np.einsum("ki,ki->k", rn, rn)
        better = cn < cost[a]
        ga = a[better]
        q[ga], r[ga], cost[ga] = qn[better], rn[better], cn[better]
        lam[a] = np.where(better, lam[a] * 0.3, lam[a] * 5.0)
        step = np.abs(dq).max(axis=-1)
        # converged, stalled (an unreachable target: the cost stops falling), or damped to a halt
        stalled = better & (cost_before[a] - cn <= 1e-14 * cost_before[a])
        done = (cost[a] < options.tol**2) | (step < 1e-15) | stalled | (lam[a] > 1e12)
        active[a[done]] = False
    return q, cost


def numeric_ik(arm: "Kinematics", T: np.ndarray, *, seed: int = 0, n_starts: int = 48, tol: float = 1e-10) -> np.ndarray:
    """Distinct exact solutions ``(k, 6)`` (DH-offset-free joint angles, wrapped to [−π, π)) found
    by LM from ``n_starts`` seeded random starts inside the joint limits."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(arm.q_min, -np.pi)
    hi = np.minimum(arm.q_max, np.pi)
    q0 = rng.uniform(lo, hi, size=(n_starts, 6))
    q, _ = least_squares(arm, T, q0)
    dp, dr = pose_error(arm.fk(q), T)
    good = q[(dp <= tol) & (dr <= tol)]
    return dedupe(wrap_angle(good))


def dedupe(q: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Rows of ``q (k, 6)`` that differ (modulo 2π per joint) by more than ``tol``."""
    return q[distinct_rows(q, tol)].reshape(-1, 6)
