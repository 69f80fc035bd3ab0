"""From the locked arm's configuration to a verified, jerk-limited straight-line motion.

``plan_line`` joins the stages: the Cartesian line on one branch (:mod:`planner.line`), its time
parameterization (TOPP-RA, then a jerk-limited path parameter: :mod:`planner.timing`) and the
independent verification (:mod:`planner.verify`). A trajectory that fails verification is never
returned as a success.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from robot import Arm

from .line import CartesianPath, cartesian_line
from .timing import TimingResult, time_parameterize
from .trajectory import DEFAULT_PERIOD, JointTrajectory
from .verify import Verification, VerifyTolerances, verify


@dataclass(frozen=True, eq=False)
class MotionResult:
    """``success`` only when the line, the timing and the verification all succeeded. ``stage``
    says where it stopped (``"line"``, ``"timing"``, ``"verify"`` or ``"done"``); ``timings`` [s]
    per stage."""

    success: bool
    stage: str
    reason: str
    trajectory: JointTrajectory | None
    line: CartesianPath
    timing: TimingResult | None
    verification: Verification | None
    timings: dict[str, float] = field(default_factory=dict)


def plan_line(
    arm: Arm, joint: int, q_start: Any, T_goal: Any, *, axis: str = "x", n: int | None = None,
    max_step: float | None = None, period: float = DEFAULT_PERIOD, tolerances: VerifyTolerances = VerifyTolerances(),
) -> MotionResult:
    """The locked arm (``joint`` 1..6 held at ``q_start[joint-1]``) moves in a straight line from
    ``q_start (6,)`` at rest to the tool pose ``T_goal (4, 4)`` at rest."""
    clock: dict[str, float] = {}
    t0 = time.perf_counter()
    line = cartesian_line(arm, joint, q_start, T_goal, axis=axis, n=n, max_step=max_step)
    clock["line"] = time.perf_counter() - t0
    if not line.success:
        return MotionResult(False, "line", line.reason, None, line, None, None, clock)
    t0 = time.perf_counter()
    timing = time_parameterize(line.q, arm.v_max, arm.a_max, arm.j_max, period=period, locked_joint=joint)
    clock["timing"] = time.perf_counter() - t0
    if not timing.success or timing.trajectory is None:
        return MotionResult(False, "timing", f"time parameterization failed: {timing.reason}", None, line, timing, None, clock)
    t0 = time.perf_counter()
    traj = replace(timing.trajectory, pose=arm.fk(timing.trajectory.q))
    ver = verify(arm, traj, start_pose=arm.fk(line.q[0]), goal_pose=np.asarray(T_goal, float),
                 line=(line.line[0, :3, 3], line.line[-1, :3, 3]), tol=tolerances)
    clock["verify"] = time.perf_counter() - t0
    if not ver.ok:
        return MotionResult(False, "verify", "the trajectory failed verification: " + "; ".join(ver.failures),
                            None, line, timing, ver, clock)
    reason = (f"{traj.duration:.3f} s ({timing.ratio:.3f} x the lower bound {timing.lower_bound:.3f} s), "
              f"{len(line.q)} waypoints on branch {line.branch}, tool within {ver.figures.get('path_deviation', 0.0) * 1e3:.4f} mm "
              f"of the line, attitude within {math.degrees(line.attitude_deviation):.3f}° of the slerp")
    return MotionResult(True, "done", reason, traj, line, timing, ver, clock)


def join(*pieces: JointTrajectory) -> JointTrajectory:
    """One trajectory from pieces that follow each other in time (each piece's times are absolute,
    or start at 0 and are shifted to begin where the previous one ended). A piece whose first sample
    repeats the previous piece's last one (same q, at rest) drops it. The joined trajectory has no
    single locked joint (the nominal piece moves every joint)."""
    t: list[np.ndarray] = []
    arrays: dict[str, list[np.ndarray]] = {k: [] for k in ("q", "qd", "qdd", "qddd")}
    end = None
    for p in pieces:
        if len(p) == 0:
            continue
        tp = p.t.copy()
        first = 0
        if end is not None:
            if tp[0] < end[0] - 1e-12:  # relative times: start where the previous piece ended
                tp = tp - tp[0] + end[0]
            if abs(tp[0] - end[0]) <= 1e-12 and np.array_equal(p.q[0], end[1]):
                first = 1
        t.append(tp[first:])
        for k in arrays:
            arrays[k].append(getattr(p, k)[first:])
        end = (tp[-1], p.q[-1])
    q, qd, qdd, qddd = (np.concatenate(arrays[k]) for k in ("q", "qd", "qdd", "qddd"))
    return JointTrajectory(np.concatenate(t), q, qd, qdd, qddd)


@dataclass(frozen=True, eq=False)
class FailureMotionResult:
    """A failure during motion, handled: ``stop`` (:class:`planner.failure.FailureStop`), the grasp
    chosen for the goal (``grasp``), the fault-tolerant line (``motion``), and ``trajectory``: the
    nominal samples before the failure, the stop and the line, joined (None unless all succeeded)."""

    success: bool
    stage: str
    reason: str
    trajectory: JointTrajectory | None
    stop: Any
    grasp: Any
    motion: MotionResult | None


def plan_after_failure(
    arm: Arm, q0: Any, qf: Any, joint: int, *, at_time: float | None = None, at_angle: float | None = None,
    envelope: Any = None, weights: Any = None, geometry: Any = None, n: int | None = None,
    period: float = DEFAULT_PERIOD,
) -> FailureMotionResult:
    """The arm executes ``q0 → qf``; ``joint`` locks (at a time or an angle); the others stop; the
    grasp of the goal FK(qf) is chosen in ``envelope`` for the locked arm; the line takes it there.
    Each piece is verified on its own (the stop within limits, the line by :func:`plan_line`)."""
    from .failure import failure_stop
    from .grasp import Envelope, GraspWeights, choose_grasp

    stop = failure_stop(arm, q0, qf, joint, at_time=at_time, at_angle=at_angle, period=period)
    if not stop.success:
        return FailureMotionResult(False, "stop", stop.reason, None, stop, None, None)
    ver = verify(arm, stop.stop, at_rest=False)
    if not ver.ok:
        return FailureMotionResult(False, "stop", "the stop failed verification: " + "; ".join(ver.failures), None,
                                   stop, None, None)
    grasp = choose_grasp(arm, arm.fk(np.asarray(qf, float)), joint, stop.angle, envelope=envelope or Envelope(),
                         weights=weights or GraspWeights(), geometry=geometry, q_ref=stop.q_stopped)
    if not grasp.success or grasp.winner is None:
        return FailureMotionResult(False, "grasp", grasp.reason, None, stop, grasp, None)
    motion = plan_line(arm, joint, stop.q_stopped, grasp.winner.pose, n=n, period=period)
    if not motion.success or motion.trajectory is None:
        return FailureMotionResult(False, motion.stage, motion.reason, None, stop, grasp, motion)
    traj = join(stop.nominal, stop.stop, motion.trajectory)
    traj = replace(traj, pose=arm.fk(traj.q))
    reason = (f"{stop.reason}; grasp {grasp.reason}; line {motion.reason}; "
              f"total {traj.t[-1]:.3f} s")
    return FailureMotionResult(True, "done", reason, traj, stop, grasp, motion)
