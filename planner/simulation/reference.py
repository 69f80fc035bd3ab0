"""The reference the controller tracks, at its own ticks: the plan's samples carry q, q̇, q̈ and
q⃛, and between two samples the reference is the Taylor expansion from the earlier one with its
jerk (the plan's motion is piecewise-constant jerk between samples: the next sample is met to
~1e-7 rad, except across the seizure, where the locked joint stops at once). In the ``whole``
scenario the locked joint's reference is held at the seizure angle from ``t_fail`` on (and never
beyond it before), so the interval holding the seizure does not carry it past the angle."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.core.trajectory import JointTrajectory


@dataclass(frozen=True, eq=False)
class Ticks:
    """The reference at the controller's ticks ``t (N+1,)`` [s]: ``q, qd, qdd (N+1, 6)``."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def first_locked(traj: JointTrajectory, t_fail: float | None) -> int:
    """The first sample at or after ``t_fail`` [s] (0 when None): where the locked motion begins."""
    if t_fail is None:
        return 0
    k = int(np.searchsorted(traj.t, t_fail - 1e-9 * max(traj.period, 1e-12), side="left"))
    return min(k, len(traj.t) - 1)


def tick_count(duration: float, period: float) -> int:
    """Controller periods in ``duration`` [s] (rounded up; a duration within 1e-9 of a whole number
    of periods is that number)."""
    x = duration / period
    return max(0, int(np.ceil(x - 1e-9)))


def reference_at(traj: JointTrajectory, t0: float, n: int, period: float) -> Ticks:
    """The reference at ``t0 + i·period``, i = 0..n: each tick's Taylor expansion from the latest
    sample at or before it (to third order, with its jerk); past the last sample, the last sample."""
    T = traj.t
    t = t0 + np.arange(n + 1) * period
    h = traj.period if len(T) > 1 else 1.0
    k = np.clip(np.searchsorted(T, t + 1e-9 * h, side="right") - 1, 0, len(T) - 1)
    tau = (t - T[k])[:, None]
    tau[k == len(T) - 1] = 0.0
    j3, a2 = traj.qddd[k], traj.qdd[k]
    q = traj.q[k] + tau * (traj.qd[k] + tau * (a2 / 2 + tau * j3 / 6))
    qd = traj.qd[k] + tau * (a2 + tau * j3 / 2)
    qdd = a2 + tau * j3
    return Ticks(t, q, qd, qdd)


def hold_locked(ref: Ticks, joint: int, angle: float, t_fail: float, side: float) -> Ticks:
    """``ref`` with joint ``joint`` (1..6) at ``angle`` [rad] (still) from ``t_fail`` [s] on, and never
    past it (on ``side`` ±1 of it) before."""
    c = joint - 1
    q, qd, qdd = ref.q.copy(), ref.qd.copy(), ref.qdd.copy()
    after = ref.t >= t_fail - 1e-12
    past = side * (q[:, c] - angle) < 0
    m = after | past
    q[m, c], qd[m, c], qdd[m, c] = angle, 0.0, 0.0
    return Ticks(ref.t, q, qd, qdd)
