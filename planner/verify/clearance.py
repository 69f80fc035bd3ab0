"""Acceptance: whole-arm clearance along the whole trajectory, samples and the motion between them.

At every sample the signed distance of every counted pair of the problem's
:class:`robot.arm_collision.ArmScene` (links, gripper, target, obstacles; self-collision) is
measured by FCL, certified by the exact support functions (a lower bound on the true distance).

Between samples the check is a **certified swept check by conservative advancement**: nothing is
assumed about the motion between two samples except what the trajectory promises, that every joint
keeps within its jerk limit ``J``. Then on an interval of length ``h`` between samples k and k+1,
``|q̈_j| ≤ A_j = max(|q̈_j,k|, |q̈_j,k+1|) + J_j h/2`` and ``|q̇_j| ≤ V_j = max(|q̇_j,k|, |q̇_j,k+1|)
+ A_j h/2``, and a point of a body moves at most at ``Σ_j V_j L_jb`` (``L_jb``: a bound on its
distance from joint j's axis, :func:`robot.arm_collision.lever_arms`). A pair's distance changes at
most at ``Σ_j V_j W_j``: for an arm body against the world ``W = L_b``; for two arm bodies on
frames ka ≤ kb, the lever arms of the one on kb about joints ka+1 .. kb only (joints 1 .. ka turn
both as one rigid body, which leaves their distance as it is). With ``S`` the largest of these over
the counted pairs, the minimum over the interval is at least ``(d_k + d_k+1 − S h)/2``. Where that
bound falls below the required clearance, the interval is halved: the configuration in its middle
is the Taylor polynomial (q, q̇, q̈) from the nearer of samples k and k+1, within ``J s³/6`` per
joint (s ≤ h/2 its time from that sample; so its distance is measured less the pairs' lever arms
times that), and each half gets the same test, down to 1/4096 of a sample step, where the bound
itself is the answer. So a collision cannot hide between samples, however thin the obstacle: to
pass through a plate between two samples a body must move farther than its distances at both
samples add up to, and the bound is then below zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.core.trajectory import JointTrajectory
from robot.collision.clearance import lever_arms

if TYPE_CHECKING:
    from planner.problem.spec import Problem

#: Interval halvings before the swept check gives up on certifying an interval (1/4096 of a step).
MAX_DEPTH = 12


@dataclass(frozen=True)
class SweptReport:
    """The whole-arm clearance of a trajectory: the minimum at the samples (``sample_min`` [m], at
    ``sample_time`` [s], between ``sample_pair``), the certified minimum over the motion between
    samples (``swept_min`` [m] at ``swept_time``, ``swept_pair``), how many intervals needed
    halving (``refined``) and the per-sample distances and pair labels (for plots and the view)."""

    sample_min: float
    sample_time: float
    sample_pair: str
    swept_min: float
    swept_time: float
    swept_pair: str
    refined: int
    distance: np.ndarray
    labels: tuple[str, ...]
    certified: bool


def _speed_bounds(tr: JointTrajectory, k: Any, j_max: np.ndarray) -> np.ndarray:
    """Per joint, a bound [rad/s] on |q̇| over the interval after sample k (jerk-limited motion);
    ``k`` an index or an array of them -> ``(6,)`` or ``(n, 6)``."""
    k = np.asarray(k)
    h = np.asarray(tr.t[k + 1] - tr.t[k], dtype=float)[..., None]
    acc = np.maximum(np.abs(tr.qdd[k]), np.abs(tr.qdd[k + 1])) + 0.5 * j_max * h
    return np.maximum(np.abs(tr.qd[k]), np.abs(tr.qd[k + 1])) + 0.5 * acc * h


def _predict(tr: JointTrajectory, k: int, tau: float, j_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The configuration τ [s] after sample k, as the Taylor polynomial (q, q̇, q̈) from the nearer
    of samples k and k+1, and the bound ``J |s|³/6`` per joint on its error (s: τ from that sample)."""
    h = float(tr.t[k + 1] - tr.t[k])
    b, s = (k, tau) if tau <= 0.5 * h else (k + 1, tau - h)
    q = tr.q[b] + tr.qd[b] * s + 0.5 * tr.qdd[b] * s**2
    return q, j_max * abs(s) ** 3 / 6.0


class _Sweep:
    """The scene, the lever arms of its pairs and the distance of a configuration, for one trajectory.

    Each counted pair's distance changes at most at ``W_p · |q̇|``: for an arm body against the
    world, its lever arms; for two arm bodies on frames ka ≤ kb, the lever arms of the one on kb
    about joints ka+1 .. kb only — joints 1 .. ka move both bodies as one, which leaves their
    distance as it is. The scene's minimum changes at most at the largest of these."""

    def __init__(self, problem: "Problem", scene: Any) -> None:
        self.scene, self.j_max = scene, problem.arm.j_max  # the jerk limit: the trajectory's promise
        L = lever_arms(getattr(scene, "arm", problem.arm), scene.bodies)  # (6, n_bodies), the kinematics placing them
        names = list(scene.bodies.names)
        frames = [b.frame for b in scene.bodies.bodies]
        rows = set()
        for a, b in scene.pairs:
            ia = names.index(a)
            if b not in names:  # the world does not move
                rows.add(tuple(L[:, ia]))
                continue
            ia, ib = sorted((ia, names.index(b)), key=lambda i: frames[i])
            w = L[:, ib].copy()
            w[:min(frames[ia], 6)] = 0.0
            rows.add(tuple(w))
        self.W = np.array(sorted(rows)) if rows else np.zeros((1, 6))  # (pairs' distinct rows, 6)
        self.certified = True

    def speeds(self, V: np.ndarray) -> np.ndarray:
        """Bounds [m/s] on how fast the scene's minimum distance changes, joint speeds ``V (..., 6)``."""
        return np.max(np.asarray(V) @ self.W.T, axis=-1)

    def speed(self, V: np.ndarray) -> float:
        return float(self.speeds(V))

    def distance(self, q: np.ndarray) -> tuple[float, str]:
        c = self.scene.clearance(q[None])
        self.certified &= c.certified
        return float(c.distance[0]), c.labels[0]


def swept_clearance(problem: "Problem", tr: JointTrajectory, idx: np.ndarray, need: float, scene: Any) -> SweptReport:
    """The clearance of samples ``idx`` (consecutive indices: the planned path) of ``tr`` and of
    the motion between them, certified down to ``need`` [m] (see the module docstring)."""
    sw = _Sweep(problem, scene)
    c = scene.clearance(tr.q)
    d, labels = c.distance, c.labels
    idx = np.asarray(idx, dtype=np.int64)
    k = int(idx[np.argmin(d[idx])])
    s_min, s_time, s_pair = float(d[k]), float(tr.t[k]), labels[k]
    w_min, w_time, w_pair, refined = math.inf, math.nan, "", 0
    a = idx[:-1][np.diff(idx) == 1]  # intervals between consecutive path samples
    a = a[np.isfinite(d[a]) & np.isfinite(d[a + 1])]
    if len(a):
        h = np.asarray(tr.t[a + 1] - tr.t[a], dtype=float)
        S = sw.speeds(_speed_bounds(tr, a, sw.j_max))
        low = 0.5 * (d[a] + d[a + 1] - S * h)
        for m in np.flatnonzero(low < need):
            refined += 1
            i, H = int(a[m]), float(h[m])
            low[m], at, pair = _refine(sw, tr, i, float(S[m]), (0.0, float(d[i]), labels[i]), (H, float(d[i + 1]), labels[i + 1]),
                                       need, 0)
            if low[m] < w_min:
                w_min, w_time, w_pair = float(low[m]), float(tr.t[i] + at), pair
        n = int(np.argmin(low))
        if low[n] < w_min:  # the least bound is an interval that needed no halving
            i = int(a[n])
            w_min, w_time, w_pair = float(low[n]), float(tr.t[i] + 0.5 * h[n]), labels[i] if d[i] <= d[i + 1] else labels[i + 1]
    return SweptReport(s_min, s_time, s_pair, w_min, w_time, w_pair, refined, d, labels, c.certified and sw.certified)


def _refine(sw: _Sweep, tr: JointTrajectory, k: int, S: float, left: tuple[float, float, str], right: tuple[float, float, str],
            need: float, depth: int) -> tuple[float, float, str]:
    """The certified lower bound on [left τ, right τ] after sample k (τ [s] from it), halving while
    the bound is below ``need``: (bound [m], τ where it is least, the pair there)."""
    (t0, d0, p0), (t1, d1, p1) = left, right
    low = 0.5 * (d0 + d1 - S * (t1 - t0))
    if low >= need or depth >= MAX_DEPTH or min(d0, d1) < need:
        if min(d0, d1) < need:  # a (sub)sample itself is too close: that is the answer
            return (d0, t0, p0) if d0 <= d1 else (d1, t1, p1)
        return low, 0.5 * (t0 + t1), p0 if d0 <= d1 else p1
    tm = 0.5 * (t0 + t1)
    q, err = _predict(tr, k, tm, sw.j_max)
    dm, pm = sw.distance(q)
    dm -= float(sw.speeds(err))  # the configuration is within err of q: its distance within this of dm
    a = _refine(sw, tr, k, S, left, (tm, dm, pm), need, depth + 1)
    b = _refine(sw, tr, k, S, (tm, dm, pm), right, need, depth + 1)
    return a if a[0] <= b[0] else b
