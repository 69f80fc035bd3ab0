"""The timing benchmark's direct re-check of a planned line's trajectory from its arrays (numpy
only, independent of ``planner.verify``): limits on q, qd, qdd, qddd at every sample and on
difference quotients, the locked joint bit-exact with zero derivatives, numpy FK of the samples
against the straight segment and the goal pose, the trapezoid rule of the samples, rest at the ends
the jerk switches per second and the jerk's chatter (``bench/timing_bench.py``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from planner.timing import TimingOptions, jerk_switch_rate
from robot import Arm

#: Acceptance: relative slack on every limit; tool deviation from the line [m]; final pose error [m, rad].
LIMIT_REL, DEV_TOL, POSE_TOL = 1e-6, 1e-4, 1e-9
#: The chatter is measured over this middle fraction of the motion (its start and end ramps left out).
CHATTER_MIDDLE = 0.8


def chatter(t: np.ndarray, qddd: np.ndarray, j_max: np.ndarray) -> np.ndarray:
    """Per joint ``(6,)``: the median over consecutive samples inside the middle ``CHATTER_MIDDLE``
    of the duration of ``|q⃛[k+1] - q⃛[k]| / j_max`` (a smooth jerk changes by little between most
    samples; one that zig-zags or pulses reads as its typical jump). Zeros without such samples."""
    lo = t[0] + 0.5 * (1 - CHATTER_MIDDLE) * (t[-1] - t[0])
    hi = t[-1] - 0.5 * (1 - CHATTER_MIDDLE) * (t[-1] - t[0])
    inside = (t[:-1] >= lo) & (t[1:] <= hi)
    if not inside.any():
        return np.zeros(qddd.shape[1])
    return np.median(np.abs(np.diff(qddd, axis=0))[inside] / j_max, axis=0)


def rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Angle of ``Raᵀ Rb`` [rad], by atan2 (accurate at tiny angles, unlike arccos)."""
    R = Ra.T @ Rb
    s = 0.5 * math.sqrt((R[2, 1] - R[1, 2]) ** 2 + (R[0, 2] - R[2, 0]) ** 2 + (R[1, 0] - R[0, 1]) ** 2)
    return math.atan2(s, 0.5 * (np.trace(R) - 1.0))


def segment_distance(p: np.ndarray, a: np.ndarray, c: np.ndarray) -> np.ndarray:
    d = c - a
    L2 = float(d @ d)
    u = np.clip((p - a) @ d / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(p))
    return np.linalg.norm(p - (a + u[:, None] * d), axis=1)


def recheck(arm: Arm, case: Any) -> None:
    """Re-check the sampled trajectory directly from its arrays (numpy, independent of ``verify``)."""
    r = case.result
    tr = r.trajectory if r.trajectory is not None else (r.timing.trajectory if r.timing is not None else None)
    if tr is None:
        case.check_failures.append("no trajectory to re-check")
        return
    t, q, qd, qdd, qddd = (np.asarray(x, float) for x in (tr.t, tr.q, tr.qd, tr.qdd, tr.qddd))
    c, fails = case.check, case.check_failures
    slack = 1.0 + LIMIT_REL
    span = arm.q_max - arm.q_min
    room = np.minimum(q - arm.q_min, arm.q_max - q).min(axis=0) / span
    c["position_room_rel"] = float(room.min())
    if room.min() < -LIMIT_REL:
        fails.append(f"joint {int(np.argmin(room)) + 1} leaves its position limits")
    h = np.diff(t)[:, None]
    for name, x, lower, lim in (("velocity", qd, q, arm.v_max), ("acceleration", qdd, qd, arm.a_max), ("jerk", qddd, qdd, arm.j_max)):
        u = float((np.abs(x).max(axis=0) / lim).max())
        ufd = float((np.abs(np.diff(lower, axis=0) / h).max(axis=0) / lim).max())
        c[f"{name}_utilization"], c[f"{name}_utilization_fd"] = u, ufd
        if u > slack:
            fails.append(f"{name} reaches {u:.9f} x its limit at a sample")
        if ufd > slack:
            fails.append(f"{name} by difference quotients reaches {ufd:.9f} x its limit")
    j = case.joint - 1
    theta = float(case.q0[j])
    moved = bool(np.any(q[:, j] != theta) or np.any(qd[:, j] != 0) or np.any(qdd[:, j] != 0) or np.any(qddd[:, j] != 0))
    c["locked_joint_motion"] = float(np.abs(q[:, j] - theta).max())
    c["locked_joint_moves"] = float(moved)
    if moved:
        fails.append(f"locked joint {case.joint} is not bit-exact at {theta!r} with zero derivatives")
    P = arm.fk(q)
    line = r.path.line.line
    dev = segment_distance(P[:, :3, 3], line[0, :3, 3], line[-1, :3, 3])
    c["path_deviation"] = float(dev.max())
    if dev.max() > DEV_TOL:
        fails.append(f"the tool leaves the line by {dev.max() * 1e3:.4g} mm")
    dp = float(np.linalg.norm(P[-1, :3, 3] - case.T_goal[:3, 3]))
    dr = rotation_angle(P[-1, :3, :3], case.T_goal[:3, :3])
    c["goal_position_error"], c["goal_orientation_error"] = dp, dr
    if dp > POSE_TOL or dr > POSE_TOL:
        fails.append(f"goal missed by {dp:.3g} m and {dr:.3g} rad")
    opts = TimingOptions()
    for name, x, dx, lim in (("velocity", q, qd, opts.max_velocity_inconsistency),
                             ("acceleration", qd, qdd, opts.max_acceleration_inconsistency)):
        miss = float(np.abs(np.diff(x, axis=0) / h - 0.5 * (dx[1:] + dx[:-1])).max() / np.abs(dx).max())
        c[f"{name}_inconsistency"] = miss
        if miss > lim:
            fails.append(f"sampled {name} misses the trapezoid rule by {100 * miss:.3g} % of its peak (> {100 * lim:g} %)")
    c["samples"] = float(len(t))
    c["jerk_switch_rate"] = float(jerk_switch_rate(t, qddd, arm.j_max).max())
    c["jerk_chatter"] = float(chatter(t, qddd, arm.j_max).max())
    rest = max(float(np.abs(qd[[0, -1]]).max()), float(np.abs(qdd[[0, -1]]).max()))
    c["rest_at_ends"] = rest
    if rest > LIMIT_REL * min(arm.v_max.min(), arm.a_max.min()):
        fails.append(f"not at rest at the ends ({rest:.3g})")
