"""The Cartesian straight line of the paper (eqs 19–20) for the locked arm, on one IK branch.

Positions are spaced evenly from the start to the goal, N interior points (or as many as a
maximum step length needs); orientations are slerped. The locked arm generally cannot reach a
slerped orientation, so at every waypoint the target turns by γ_i about the free tool axis until it
is exactly reachable: W_i · R_axis(γ_i), found by continuation from γ_{i−1} on the branch the arm
starts on (:func:`robot.gamma.continue_gamma`), so the branch never flips. The line ends where the
goal pose is reached exactly (γ = 0 there, or the goal is not on the start's branch). A joint jump
between waypoints above ``jump_threshold`` is a failure, as is a waypoint with no exact γ nearby;
then the result names the waypoint and the smallest orientation error the arm can achieve there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robot import BRANCHES, Arm, Branch
from robot.checks import check_joints, check_scalar
from robot.errors import InputError
from robot.gamma import AXES, branch_at, continue_gamma
from robot.checks import check_one_pose
from robot.spatial import angle_diff, pose_error, rot_axis

#: Residual tolerance of every waypoint's γ [rad].
TOL = 1e-12


@dataclass(frozen=True, eq=False)
class CartesianPath:
    """The locked arm's straight line. ``q (M, 6)`` [rad] with the locked joint bit-exact, ``gamma (M,)``
    [rad] the turn about the free axis at each waypoint, ``targets (M, 4, 4)`` = W_i·R_axis(γ_i)
    (reached exactly: ``position_error`` / ``orientation_error`` are FK's max misses), ``line (M, 4, 4)``
    the slerped line itself. ``attitude_deviation`` [rad] = max |γ_i|: how far the tool turns off the
    slerped attitude (the paper reports < 2°). On failure ``failed_waypoint`` and ``reason`` say where
    and why, ``min_orientation_error`` [rad] how close the arm gets there."""

    success: bool
    reason: str
    branch: Branch | None
    q: np.ndarray
    gamma: np.ndarray
    targets: np.ndarray
    line: np.ndarray
    attitude_deviation: float
    max_joint_step: float
    position_error: float
    orientation_error: float
    failed_waypoint: int | None = None
    min_orientation_error: float | None = None


def slerp(R0: np.ndarray, R1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Rotations from ``R0`` to ``R1`` (3, 3) at fractions ``u (M,)`` -> ``(M, 3, 3)`` (geodesic)."""
    Rr = R0.T @ R1
    v = np.array([Rr[2, 1] - Rr[1, 2], Rr[0, 2] - Rr[2, 0], Rr[1, 0] - Rr[0, 1]])
    s = 0.5 * np.linalg.norm(v)
    c = 0.5 * (np.trace(Rr) - 1.0)
    ang = math.atan2(s, c)
    if ang < 1e-12:
        return np.broadcast_to(R0, (len(u), 3, 3)).copy()
    if math.pi - ang < 1e-6:  # 180°: the axis from the symmetric part
        w, V = np.linalg.eigh(0.5 * (Rr + Rr.T))
        axis = V[:, np.argmax(w)]
    else:
        axis = v / (2.0 * s)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    th = ang * np.asarray(u)[:, None, None]
    Rs = np.eye(3) + np.sin(th) * K + (1.0 - np.cos(th)) * (K @ K)
    return R0 @ Rs


def line_poses(T_start: np.ndarray, T_goal: np.ndarray, n: int) -> np.ndarray:
    """Eqs 19–20: ``n`` interior points plus both ends, positions evenly spaced, rotations slerped -> (n+2, 4, 4)."""
    u = np.arange(n + 2) / (n + 1)
    W = np.zeros((n + 2, 4, 4))
    W[:, :3, :3] = slerp(T_start[:3, :3], T_goal[:3, :3], u)
    W[:, :3, 3] = T_start[:3, 3] + u[:, None] * (T_goal[:3, 3] - T_start[:3, 3])
    W[:, 3, 3] = 1.0
    return W


def branch_of(arm: Arm, q: np.ndarray) -> Branch:
    """The 6-DOF IK branch of joint vector ``q (6,)``."""
    sols = arm.ik(arm.fk(q))
    if not sols.success:
        raise InputError("q: the start configuration's pose has no IK solution (outside the limits?)")
    d = np.abs(angle_diff(sols.q, q)).max(axis=1)
    k = int(np.argmin(d))
    if d[k] > 1e-6:
        raise InputError("q: the start configuration is not among its own IK solutions (within the joint limits)")
    b = sols.branch[k]
    assert b is not None
    return b


def cartesian_line(
    arm: Arm, joint: int, q_start: Any, T_goal: Any, *, axis: str = "x", n: int | None = None,
    max_step: float | None = None, jump_threshold: float = 0.2, gamma_step: float = math.radians(0.5),
    gamma_search: float = math.radians(30.0),
) -> CartesianPath:
    """The line from the locked arm's configuration ``q_start (6,)`` to the tool pose ``T_goal``.

    ``joint`` (1..6) is locked at ``q_start[joint-1]``. Waypoints: ``n`` interior points (paper
    eq. 19) or enough that no step exceeds ``max_step`` [m] (default: 100 points). ``jump_threshold``
    [rad] bounds any joint's change between waypoints; the γ continuation brackets from
    ``gamma_step`` out to ``gamma_search`` [rad].
    """
    if arm.family is None:
        raise InputError("arm: the locked-arm line needs the closed-form family")
    q_start = check_joints(q_start, "q_start").reshape(6).copy()
    T_goal = check_one_pose(T_goal, "T_goal")
    locked = arm.lock(joint, float(q_start[joint - 1]))
    if axis not in AXES:
        raise InputError(f"axis: expected 'x', 'y' or 'z', got {axis!r}")
    T_start = arm.fk(q_start)
    length = float(np.linalg.norm(T_goal[:3, 3] - T_start[:3, 3]))
    if n is None:
        n = 100 if max_step is None else max(1, math.ceil(length / check_scalar(max_step, "max_step", positive=True)) - 1)
    if int(n) < 1:
        raise InputError(f"n: expected at least 1 interior point, got {n}")
    W = line_poses(T_start, T_goal, int(n))
    branch = branch_of(arm, q_start)
    b = BRANCHES.index(branch)
    j = locked.index
    th_dh = locked.angle + float(arm.dh.offset[j])
    A = np.ascontiguousarray(arm._base_inv @ W[1:])
    g, ok = continue_gamma(arm._K, A, AXES[axis], b, j, th_dh, 0.0, gamma_step, gamma_search, TOL)
    gamma = np.r_[0.0, g]
    M = len(W)
    q = np.full((M, 6), np.nan)
    q[0] = q_start
    good = np.r_[True, ok]
    for i in np.flatnonzero(good)[1:]:
        qd, _ = branch_at(arm._K, A[i - 1], AXES[axis], b, gamma[i])
        qi = qd - arm.dh.offset
        q[i] = q[i - 1] + angle_diff(qi, q[i - 1])  # continuous, not wrapped
        q[i, j] = locked.angle
    targets = W @ np.stack([rot_axis(axis, x) if np.isfinite(x) else np.eye(4) for x in gamma])
    n_ok = int(np.argmin(good)) if not good.all() else M
    steps = np.abs(np.diff(q[:n_ok], axis=0)).max(axis=1) if n_ok > 1 else np.zeros(0)
    dp, dr = pose_error(arm.fk(q[:n_ok]), targets[:n_ok])
    common = dict(branch=branch, q=q, gamma=gamma, targets=targets, line=W,
                  attitude_deviation=float(np.nanmax(np.abs(gamma[:n_ok]))), max_joint_step=float(steps.max(initial=0.0)),
                  position_error=float(dp.max(initial=0.0)), orientation_error=float(dr.max(initial=0.0)))
    if n_ok < M:
        err, how = _best_orientation_error(locked, W[n_ok], axis)
        head = (f"waypoint {n_ok} of {M - 1}: no exact γ on branch {branch} within ±{math.degrees(gamma_search):.0f}° "
                f"of the previous one; ")
        tail = (f"the pose there is reachable ({how}), but a line cannot change branch" if err < 1e-9 else
                f"at best the locked arm gets within {math.degrees(err):.3g}° of the line's attitude there ({how})")
        return CartesianPath(False, head + tail, **common, failed_waypoint=n_ok, min_orientation_error=err)
    outside = ~arm.within_limits(q)
    if outside.any():  # joints move continuously: a joint may not wrap through a limit of ±180°
        k = int(np.argmax(outside))
        i = int(np.argmax((q[k] < arm.q_min - 1e-12) | (q[k] > arm.q_max + 1e-12)))
        return CartesianPath(False, f"waypoint {k}: joint {i + 1} reaches {math.degrees(q[k, i]):.3f}°, outside its limits "
                             f"[{math.degrees(arm.q_min[i]):.1f}°, {math.degrees(arm.q_max[i]):.1f}°], on branch {branch}",
                             **common, failed_waypoint=k)
    big = np.flatnonzero(steps > jump_threshold)
    if big.size:
        k = int(big[0]) + 1
        return CartesianPath(False, f"waypoint {k}: joints jump by {math.degrees(steps[k - 1]):.2f}° "
                             f"(> jump_threshold {math.degrees(jump_threshold):.2f}°) on branch {branch}", **common,
                             failed_waypoint=k)
    if abs(gamma[-1]) > 1e-9 or pose_error(arm.fk(q[-1]), T_goal)[0] > 1e-9:
        on_branch = any(r.branch == branch and abs(r.gamma) <= 1e-9 for r in locked.solve_gamma(T_goal, axis).roots)
        why = (f"the goal is on branch {branch} too, but the root continued from the start is not the goal's "
               "(the branch has several roots along the line)" if on_branch else f"the goal is not on the start's branch {branch}")
        return CartesianPath(False, f"the line ends at γ = {math.degrees(gamma[-1]):.4f}°, not on the goal pose: {why}",
                             **common, failed_waypoint=M - 1)
    return CartesianPath(True, f"{M} waypoints on branch {branch}, attitude within {math.degrees(common['attitude_deviation']):.3f}° "
                         f"of the slerped line", **common)


def _best_orientation_error(locked, W: np.ndarray, axis: str) -> tuple[float, str]:
    """The smallest orientation error [rad] the locked arm can have at the line point ``W`` with the
    position kept, and where: the smallest |γ| of any exact root there (any branch), else the
    orientation miss of the closest reachable pose."""
    roots = locked.solve_gamma(W, axis).roots
    if roots:
        best = min(roots, key=lambda r: abs(r.gamma))
        if abs(best.gamma) < 1e-9:
            return 0.0, f"as it is, on branch {best.branch}"
        return abs(best.gamma), f"by turning {math.degrees(best.gamma):.3g}° on branch {best.branch}"
    r = locked.ik(W)
    if r.success:
        return 0.0, "off the start's branch"
    return float(r.closest.orientation_error), "at the closest reachable pose"
