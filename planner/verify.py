"""Independent verification of a sampled trajectory: nothing here trusts the code that made it.

It re-derives what it needs from the samples and the arm's forward kinematics (the DH chain
product, not the IK algebra or the timing splines): joint limits on q, qd, qdd, qddd at every
sample; the same limits on finite differences of the samples (so the reported derivatives must be
the real ones); consistency of each derivative with the integral of the next; the locked joint
bit-exact with zero derivatives; the tool's deviation from the straight line; the start and goal
poses; rest at the ends; a uniform, increasing time base.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot import Arm
from robot.checks import check_joint_number
from robot.spatial import pose_error

from .trajectory import JointTrajectory


@dataclass(frozen=True)
class VerifyTolerances:
    """``limit_rel``: relative slack on every limit; ``path_deviation`` [m] from the straight line;
    ``pose`` [m, rad] at the start and the goal; ``consistency_rel``: how far (relative to the limit
    times the period) a derivative may disagree with the finite difference of the order below."""

    limit_rel: float = 1e-6
    path_deviation: float = 1e-4
    pose: float = 1e-9
    consistency_rel: float = 0.05


@dataclass(frozen=True, eq=False)
class Verification:
    """``ok`` when every check passed; ``failures`` says which did not and by how much; ``figures``
    holds the measured margins (utilizations are max |value| / limit)."""

    ok: bool
    failures: tuple[str, ...]
    figures: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"ok": self.ok, "failures": list(self.failures), "figures": dict(self.figures)}


def _segment_distance(p: np.ndarray, a: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance of points ``p (K, 3)`` to the segment from ``a`` to ``c`` [m]."""
    d = c - a
    L2 = float(d @ d)
    u = np.clip((p - a) @ d / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(p))
    return np.linalg.norm(p - (a + u[:, None] * d), axis=1)


def verify(
    arm: Arm, traj: JointTrajectory, *, start_pose: np.ndarray | None = None, goal_pose: np.ndarray | None = None,
    line: tuple[np.ndarray, np.ndarray] | None = None, at_rest: bool | str = True, tol: VerifyTolerances = VerifyTolerances(),
) -> Verification:
    """Check ``traj`` against ``arm``'s limits and the task. ``line`` = (start point, end point) [m]
    of the straight line the tool must follow (within ``tol.path_deviation``); ``start_pose`` /
    ``goal_pose`` (4, 4) must be reached at the first / last sample. ``at_rest``: True (both ends),
    ``"end"`` (the last sample only: a start in motion) or False."""
    fails: list[str] = []
    fig: dict[str, float] = {}
    t, q, qd, qdd, qddd = (np.asarray(x, dtype=np.float64) for x in (traj.t, traj.q, traj.qd, traj.qdd, traj.qddd))
    K = len(t)
    if K < 2 or any(x.shape != (K, 6) for x in (q, qd, qdd, qddd)):
        return Verification(False, (f"shapes: t {t.shape}, q {q.shape}, qd {qd.shape}, qdd {qdd.shape}, qddd {qddd.shape}",))
    if not all(np.all(np.isfinite(x)) for x in (t, q, qd, qdd, qddd)):
        return Verification(False, ("samples contain NaN or inf",))
    dt = np.diff(t)
    if np.any(dt <= 0):
        fails.append("time does not increase strictly")
    h = float(np.median(dt))
    if np.abs(dt - h).max() > 1e-9 * max(1.0, t[-1]):
        fails.append(f"time base not uniform (period varies by {np.abs(dt - h).max():.3g} s)")
    fig["duration"] = float(t[-1] - t[0])
    slack = 1.0 + tol.limit_rel
    # positions
    lo = np.min(q - arm.q_min, axis=0)
    hi = np.min(arm.q_max - q, axis=0)
    room = np.minimum(lo, hi)
    fig["position_margin_min"] = float(room.min())
    rng = arm.q_max - arm.q_min
    if np.any(room < -tol.limit_rel * rng):
        j = int(np.argmin(room / rng))
        fails.append(f"joint {j + 1} leaves its position limits by {-room[j]:.3g} rad")
    # derivatives at the samples and by finite differences
    names = ("velocity", "acceleration", "jerk")
    for name, x, lim in zip(names, (qd, qdd, qddd), (arm.v_max, arm.a_max, arm.j_max), strict=True):
        u = np.abs(x).max(axis=0) / lim
        fig[f"{name}_utilization"] = float(u.max())
        if u.max() > slack:
            j = int(np.argmax(u))
            fails.append(f"joint {j + 1} {name} reaches {u[j]:.6f} x its limit at a sample")
    for name, lower, x, lim in zip(names, (q, qd, qdd), (qd, qdd, qddd), (arm.v_max, arm.a_max, arm.j_max), strict=True):
        fd = np.diff(lower, axis=0) / dt[:, None]
        u = np.abs(fd).max(axis=0) / lim
        fig[f"{name}_utilization_fd"] = float(u.max())
        if u.max() > slack:
            j = int(np.argmax(u))
            fails.append(f"joint {j + 1} {name} by finite differences reaches {u[j]:.6f} x its limit")
        # the sampled derivative must be the derivative: the difference quotient of the order below
        # equals the trapezoid of it up to O(h²·next derivative) (jerk may jump, so it is not tested)
        if name != "jerk":
            err = np.abs(fd - 0.5 * (x[1:] + x[:-1])).max(axis=0) / lim
            fig[f"{name}_consistency"] = float(err.max())
            if err.max() > tol.consistency_rel:
                j = int(np.argmax(err))
                fails.append(f"joint {j + 1}: sampled {name} disagrees with the finite difference of the samples "
                             f"({err[j]:.3g} x the limit)")
    # the locked joint
    if traj.locked_joint is not None:
        j = traj.locked_joint - 1
        moved = float(np.abs(q[:, j] - traj.locked_angle).max()) if traj.locked_angle is not None else float(np.ptp(q[:, j]))
        fig["locked_joint_motion"] = moved
        if moved != 0.0 or np.any(qd[:, j] != 0) or np.any(qdd[:, j] != 0) or np.any(qddd[:, j] != 0):
            fails.append(f"locked joint {traj.locked_joint} moves (by {moved:.3g} rad) or has nonzero derivatives")
    # rest at the ends
    if at_rest:
        ends = [-1] if at_rest == "end" else [0, -1]
        end = max(float(np.abs(qd[ends]).max() / arm.v_max.min()), float(np.abs(qdd[ends]).max() / arm.a_max.min()))
        fig["rest_at_ends"] = end
        if end > tol.limit_rel:
            fails.append(f"not at rest at the ends (velocity/acceleration {end:.3g} of the limit)")
    # the tool
    P = arm.fk(q)
    if line is not None:
        dev = _segment_distance(P[:, :3, 3], np.asarray(line[0], float), np.asarray(line[1], float))
        fig["path_deviation"] = float(dev.max())
        if dev.max() > tol.path_deviation:
            k = int(np.argmax(dev))
            fails.append(f"the tool leaves the straight line by {dev[k] * 1e3:.4g} mm at t = {t[k]:.3f} s")
    for label, pose, k in (("start", start_pose, 0), ("goal", goal_pose, -1)):
        if pose is not None:
            dp, dr = pose_error(P[k], np.asarray(pose, float))
            fig[f"{label}_position_error"], fig[f"{label}_orientation_error"] = float(dp), float(dr)
            if dp > tol.pose or dr > tol.pose:
                fails.append(f"{label} pose missed by {float(dp) * 1e3:.3g} mm and {math.degrees(float(dr)):.3g}°")
    return Verification(not fails, tuple(fails), fig)


def verify_joined(
    arm: Arm, traj: JointTrajectory, *, joint: int, angle: float, t_fail: float, t_line: float,
    goal_pose: np.ndarray, line: tuple[np.ndarray, np.ndarray], tol: VerifyTolerances = VerifyTolerances(),
) -> Verification:
    """Check a failure-during-motion trajectory as a whole: the nominal motion (``t < t_fail``) from
    rest, the stop (``t_fail ≤ t ≤ t_line``) with ``joint`` (1..6) held at ``angle`` [rad] bit for
    bit, and the fault-tolerant line (``t ≥ t_line``) to ``goal_pose`` along ``line``, each by
    :func:`verify`; then the junctions: the healthy joints' q, qd and qdd may change across a junction
    only as their v, a and j limits allow over the actual interval, the failed joint is held from the
    seizure on, and time increases strictly. The failed joint's own seizure (its velocity dropping
    to 0) is the failure, not a planned motion, and is not held to its limits."""
    t = np.asarray(traj.t, float)
    j = check_joint_number(joint) - 1
    fails: list[str] = []
    fig: dict[str, float] = {"duration": float(t[-1] - t[0]) if len(t) else 0.0}
    if len(t) < 3 or np.any(np.diff(t) <= 0):
        return Verification(False, ("time does not increase strictly (or too few samples)",), fig)
    pieces = {"nominal": t < t_fail, "stop": (t >= t_fail) & (t <= t_line + 1e-12), "line": t >= t_line - 1e-12}
    for name, m in pieces.items():
        idx = np.flatnonzero(m)
        if len(idx) < 2:  # a failure at t = 0 has no nominal samples, a stop from rest one sample
            if name == "line":
                fails.append("line: fewer than 2 samples")
            continue
        sub = JointTrajectory(t[idx], traj.q[idx], traj.qd[idx], traj.qdd[idx], traj.qddd[idx],
                              locked_joint=None if name == "nominal" else joint, locked_angle=None if name == "nominal" else angle)
        kw: dict[str, Any] = {"at_rest": name == "line", "tol": tol}
        if name == "line":
            kw.update(goal_pose=goal_pose, line=line)
        v = verify(arm, sub, **kw)
        if name == "nominal":  # from rest; its end is the failure, in motion
            if np.abs(traj.qd[idx[0]]).max() > tol.limit_rel * arm.v_max.min():
                fails.append("nominal: does not start at rest")
        fails.extend(f"{name}: {f}" for f in v.failures)
        fig.update({f"{name}_{k}": x for k, x in v.figures.items()})
    free = np.delete(np.arange(6), j)
    for name, k in (("seizure", int(np.argmax(t >= t_fail))), ("line start", int(np.argmax(t >= t_line - 1e-12)))):
        if k == 0:
            continue
        dt = t[k] - t[k - 1]
        for what, x, lim in (("position", traj.q, arm.v_max), ("velocity", traj.qd, arm.a_max), ("acceleration", traj.qdd, arm.j_max)):
            u = float((np.abs(x[k, free] - x[k - 1, free]) / (lim[free] * dt)).max())
            fig[f"{name}_{what}_jump"] = u
            if u > 1.0 + tol.limit_rel:
                fails.append(f"{name}: a healthy joint's {what} jumps by {u:.4g} x what its limit allows in {dt:.4g} s")
    after = t >= t_fail
    if np.any(traj.q[after, j] != angle) or np.any(traj.qd[after, j] != 0) or np.any(traj.qdd[after, j] != 0):
        fails.append(f"the failed joint {joint} moves after the seizure")
    return Verification(not fails, tuple(fails), fig)
