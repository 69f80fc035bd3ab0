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
most at the sum ``S`` of its two bodies' speeds, so over the interval it stays at least
``(d_k + d_k+1 − S h)/2``. Where that bound falls below the required clearance, the interval is
halved: the configuration in its middle is the Taylor polynomial from sample k (q, q̇, q̈) within
``J τ³/6`` per joint (so its distance is measured less the lever arm times that), and each half
gets the same test, down to 1/4096 of a sample step. So a collision cannot hide between samples,
however thin the obstacle: to pass through a plate between two samples a body must move farther
than its distances at both samples add up to, and the bound is then below zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.arm_collision import lever_arms

from .trajectory import JointTrajectory

if TYPE_CHECKING:
    from .problem import Problem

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


def _speed_bounds(tr: JointTrajectory, k: int, j_max: np.ndarray) -> np.ndarray:
    """Per joint, a bound [rad/s] on |q̇| over the interval after sample k (jerk-limited motion)."""
    h = float(tr.t[k + 1] - tr.t[k])
    acc = np.maximum(np.abs(tr.qdd[k]), np.abs(tr.qdd[k + 1])) + 0.5 * j_max * h
    return np.maximum(np.abs(tr.qd[k]), np.abs(tr.qd[k + 1])) + 0.5 * acc * h


class _Sweep:
    """The scene, its pairs' lever arms and the distance of a configuration, for one trajectory."""

    def __init__(self, problem: "Problem", scene: Any) -> None:
        self.scene, self.j_max = scene, problem.arm.j_max
        L = lever_arms(problem.arm, scene.bodies)  # (6, n_bodies)
        names = list(scene.bodies.names)
        pairs = [(names.index(a), names.index(b) if b in names else -1) for a, b in scene.pairs]
        self.pairs = pairs
        self.lever = L
        # per joint: the largest relative lever arm over the counted pairs
        self.pair_lever = np.max([L[:, a] + (L[:, b] if b >= 0 else 0.0) for a, b in pairs], axis=0) if pairs else np.zeros(6)

    def speed(self, V: np.ndarray) -> float:
        """A bound [m/s] on how fast any counted pair's distance changes, joint speeds ``V (6,)``."""
        return float(V @ self.pair_lever)

    def distance(self, q: np.ndarray) -> tuple[float, str]:
        c = self.scene.clearance(q[None])
        return float(c.distance[0]), c.labels[0]


def swept_clearance(problem: "Problem", tr: JointTrajectory, idx: np.ndarray, need: float, scene: Any) -> SweptReport:
    """The clearance of samples ``idx`` (consecutive indices: the planned path) of ``tr`` and of
    the motion between them, certified down to ``need`` [m] (see the module docstring)."""
    sw = _Sweep(problem, scene)
    c = scene.clearance(tr.q)
    d, labels = c.distance, c.labels
    k = int(idx[np.argmin(d[idx])])
    s_min, s_time, s_pair = float(d[k]), float(tr.t[k]), labels[k]
    w_min, w_time, w_pair, refined = math.inf, math.nan, "", 0
    for a in idx[:-1]:
        a = int(a)
        if a + 1 not in idx or not (math.isfinite(d[a]) and math.isfinite(d[a + 1])):
            continue
        S = sw.speed(_speed_bounds(tr, a, sw.j_max))
        h = float(tr.t[a + 1] - tr.t[a])
        low = 0.5 * (d[a] + d[a + 1] - S * h)
        if low < need:
            refined += 1
            low, at, pair = _refine(sw, tr, a, S, (0.0, float(d[a]), labels[a]), (h, float(d[a + 1]), labels[a + 1]), need, 0)
        else:
            at, pair = 0.5 * h, labels[a] if d[a] <= d[a + 1] else labels[a + 1]
        if low < w_min:
            w_min, w_time, w_pair = float(low), float(tr.t[a] + at), pair
    return SweptReport(s_min, s_time, s_pair, w_min, w_time, w_pair, refined, d, labels, c.certified)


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
    q = tr.q[k] + tr.qd[k] * tm + 0.5 * tr.qdd[k] * tm**2  # Taylor from sample k, within J τ³/6 per joint
    dm, pm = sw.distance(q)
    dm -= float((sw.j_max * tm**3 / 6.0) @ sw.pair_lever)
    a = _refine(sw, tr, k, S, left, (tm, dm, pm), need, depth + 1)
    b = _refine(sw, tr, k, S, (tm, dm, pm), right, need, depth + 1)
    return a if a[0] <= b[0] else b
