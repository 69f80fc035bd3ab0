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
from .verify import Verification, VerifyTolerances, verify, verify_joined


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
    trajopt: Any = None  # planner.trajopt.TrajOptResult in optimization mode


def _path_speed(waypoints: np.ndarray, joint: int, qd0: np.ndarray) -> tuple[float, float]:
    """The path speed ṡ ≥ 0 [1/s] of the timing's chord-length parameter that best matches the
    joint velocity ``qd0 (6,)``, and the miss ‖qd0 − p'(0)·ṡ‖ [rad/s]."""
    from .timing import JointPath

    tangent = JointPath(waypoints, locked_joint=joint)(np.zeros(1), 1)[0]
    speed = max(0.0, float(qd0 @ tangent) / float(tangent @ tangent))
    return speed, float(np.linalg.norm(qd0 - speed * tangent))


def plan_line(
    arm: Arm, joint: int, q_start: Any, T_goal: Any, *, axis: str = "x", n: int | None = None,
    max_step: float | None = None, period: float = DEFAULT_PERIOD, tolerances: VerifyTolerances = VerifyTolerances(),
    start_qd: Any = None, mode: str = "continuation", line_tilt: float = 0.0, trajopt_weights: Any = None,
) -> MotionResult:
    """The locked arm (``joint`` 1..6 held at ``q_start[joint-1]``) moves in a straight line from
    ``q_start (6,)`` to the tool pose ``T_goal (4, 4)`` at rest.

    ``start_qd (6,)`` [rad/s]: the arm's joint velocity at the start (default at rest); it must
    point along the path (the line's initial joint direction), else the plan fails saying by how
    much it does not. ``mode="optimization"`` replaces the continuation's waypoints by the casadi
    optimization over all of them (:func:`planner.trajopt.optimize_line`, with the free axis allowed
    to tilt by ``line_tilt`` [rad]); the result keeps whichever has the better objective and
    ``trajopt`` reports both."""
    from robot.checks import check_joints, check_scalar
    from robot.errors import InputError

    if mode not in ("continuation", "optimization"):
        raise InputError(f"mode: expected 'continuation' or 'optimization', got {mode!r}")
    line_tilt = check_scalar(line_tilt, "line_tilt")
    clock: dict[str, float] = {}
    t0 = time.perf_counter()
    line = cartesian_line(arm, joint, q_start, T_goal, axis=axis, n=n, max_step=max_step)
    clock["line"] = time.perf_counter() - t0
    if not line.success:
        return MotionResult(False, "line", line.reason, None, line, None, None, clock)
    opt = None
    if mode == "optimization":
        from .trajopt import TrajOptWeights, optimize_line

        t0 = time.perf_counter()
        opt = optimize_line(arm, joint, line, axis=axis, tilt=line_tilt, weights=trajopt_weights or TrajOptWeights())
        clock["optimization"] = time.perf_counter() - t0
        line = opt.path
    speed = 0.0
    if start_qd is not None:
        qd0 = check_joints(start_qd, "start_qd").reshape(6)
        speed, miss = _path_speed(line.q, joint, qd0)
        if miss > 1e-6 * max(1.0, float(np.linalg.norm(qd0))):
            return MotionResult(False, "timing", f"the start velocity is not along the path: it misses the line's initial "
                                f"joint direction by {miss:.3g} rad/s (expected a multiple of it)", None, line, None, None,
                                clock, opt)
    t0 = time.perf_counter()
    timing = time_parameterize(line.q, arm.v_max, arm.a_max, arm.j_max, period=period, locked_joint=joint, start_speed=speed)
    clock["timing"] = time.perf_counter() - t0
    if not timing.success or timing.trajectory is None:
        return MotionResult(False, "timing", f"time parameterization failed: {timing.reason}", None, line, timing, None,
                            clock, opt)
    t0 = time.perf_counter()
    traj = replace(timing.trajectory, pose=arm.fk(timing.trajectory.q))
    ver = verify(arm, traj, start_pose=arm.fk(line.q[0]), goal_pose=np.asarray(T_goal, float),
                 line=(line.line[0, :3, 3], line.line[-1, :3, 3]), at_rest=True if speed == 0.0 else "end", tol=tolerances)
    clock["verify"] = time.perf_counter() - t0
    if not ver.ok:
        return MotionResult(False, "verify", "the trajectory failed verification: " + "; ".join(ver.failures),
                            None, line, timing, ver, clock, opt)
    reason = (f"{traj.duration:.3f} s ({timing.ratio:.3f} x the lower bound {timing.lower_bound:.3f} s), "
              f"{len(line.q)} waypoints on branch {line.branch}, tool within {ver.figures.get('path_deviation', 0.0) * 1e3:.4f} mm "
              f"of the line, attitude within {math.degrees(line.attitude_deviation):.3f}° of the slerp")
    if opt is not None:
        reason += f"; optimization: {opt.reason}"
    return MotionResult(True, "done", reason, traj, line, timing, ver, clock, opt)


def line_to_grasp(arm: Arm, joint: int, q_start: Any, grasp: Any, *, accept: Any = None,
                  **line_options: Any) -> tuple[MotionResult, Any]:
    """The line to the best grasp the locked arm can actually follow from ``q_start``.

    The grasp ranks its candidates without knowing the start: the best may sit on another IK branch
    (a line cannot change branch) or the line may fail on the way. The feasible candidates are
    tried in rank order; the first that plans wins. Returns the motion and the grasp result with
    ``winner`` set to the candidate used and ``diagnostics["skipped"]`` saying why better ones
    were passed over. ``accept(motion)`` (optional) returns None or a reason to pass a planned
    line over (e.g. its clearance). If none plans, the best candidate's failure is returned, with
    the others' reasons appended."""
    from dataclasses import replace as _replace

    skipped: list[str] = []
    first: MotionResult | None = None
    tried: list[np.ndarray] = []
    for c in (c for c in grasp.candidates if c.feasible):
        if any(np.abs(c.pose - T).max() <= 1e-12 for T in tried):
            continue  # a wrist-flip twin: the same pose, so the same line (on the start's branch)
        tried.append(c.pose)
        m = plan_line(arm, joint, q_start, c.pose, **line_options)
        veto = accept(m) if m.success and accept is not None else None
        if veto is not None:
            m = _replace(m, success=False, stage="clearance", reason=veto, trajectory=None)
        if m.success:
            twin = next((o for o in grasp.candidates if o.feasible and o.branch == m.line.branch
                         and np.abs(o.pose - c.pose).max() <= 1e-12), None)
            used = c if twin is None else twin  # the line reaches the pose on the start's branch
            if not skipped and used is grasp.winner:
                return m, grasp
            reason = grasp.reason
            if skipped:
                reason += (f"; the line takes candidate {len(skipped) + 1} (γ = {math.degrees(used.gamma):.4f}° on "
                           f"{used.branch}): " + "; ".join(skipped))
            if used.branch != m.line.branch:
                reason += f"; the line reaches that pose on the arm's own branch {m.line.branch} (its wrist-flip twin)"
            diag = dict(grasp.diagnostics, skipped=skipped)
            return m, _replace(grasp, winner=used, reason=reason, diagnostics=diag)
        first = first or m
        skipped.append(f"γ = {math.degrees(c.gamma):.4f}° on {c.branch} fails: {m.reason}")
    assert first is not None, "a successful grasp has a feasible candidate"
    if len(skipped) > 1:
        first = _replace(first, reason="no grasp candidate can be reached by the line: " + " | ".join(skipped))
    return first, grasp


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
    verification: Verification | None = None  # of the joined trajectory (planner.verify.verify_joined)


def plan_after_failure(
    arm: Arm, q0: Any, qf: Any, joint: int, *, at_time: float | None = None, at_angle: float | None = None,
    envelope: Any = None, weights: Any = None, geometry: Any = None, n: int | None = None,
    period: float = DEFAULT_PERIOD, T_goal: Any = None, accept: Any = None, **line_options: Any,
) -> FailureMotionResult:
    """The arm executes ``q0 → qf``; ``joint`` locks (at a time or an angle); the others stop; the
    grasp of the goal (``T_goal``, default FK(qf)) is chosen in ``envelope`` for the locked arm; the
    line takes it there (``line_options`` go to :func:`plan_line`). Each piece is verified on its own
    (the stop within limits, the line by :func:`plan_line`), then the joined trajectory as a whole
    (:func:`planner.verify.verify_joined`)."""
    from .failure import failure_stop
    from .grasp import Envelope, GraspWeights, choose_grasp

    stop = failure_stop(arm, q0, qf, joint, at_time=at_time, at_angle=at_angle, period=period)
    if not stop.success:
        return FailureMotionResult(False, "stop", stop.reason, None, stop, None, None)
    ver = verify(arm, stop.stop, at_rest=False) if len(stop.stop) > 1 else None  # from rest: one sample, nothing to stop
    if ver is not None and not ver.ok:
        return FailureMotionResult(False, "stop", "the stop failed verification: " + "; ".join(ver.failures), None,
                                   stop, None, None)
    envelope = envelope or Envelope()
    T0 = arm.fk(np.asarray(qf, float)) if T_goal is None else T_goal
    grasp = choose_grasp(arm, T0, joint, stop.angle, envelope=envelope,
                         weights=weights or GraspWeights(), geometry=geometry, q_ref=stop.q_stopped)
    if not grasp.success or grasp.winner is None:
        return FailureMotionResult(False, "grasp", grasp.reason, None, stop, grasp, None)
    motion, grasp = line_to_grasp(arm, joint, stop.q_stopped, grasp, axis=envelope.axis, n=n, period=period, accept=accept,
                                  **line_options)
    if not motion.success or motion.trajectory is None:
        return FailureMotionResult(False, motion.stage, motion.reason, None, stop, grasp, motion)
    traj = join(stop.nominal, stop.stop, motion.trajectory)
    traj = replace(traj, pose=arm.fk(traj.q))
    whole = verify_joined(arm, traj, joint=joint, angle=stop.angle, t_fail=stop.t_fail, t_line=float(stop.stop.t[-1]),
                          goal_pose=grasp.winner.pose, line=(motion.line.line[0, :3, 3], motion.line.line[-1, :3, 3]))
    if not whole.ok:
        return FailureMotionResult(False, "verify", "the joined trajectory failed verification: " + "; ".join(whole.failures),
                                   None, stop, grasp, motion, whole)
    reason = (f"{stop.reason}; grasp {grasp.reason}; line {motion.reason}; "
              f"total {traj.t[-1]:.3f} s")
    return FailureMotionResult(True, "done", reason, traj, stop, grasp, motion, whole)
