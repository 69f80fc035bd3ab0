"""The stages of the planning pipeline, each a function with a typed input and a typed result
(``success``, ``status``, ``stage``, ``reason``); :func:`planner.pipeline.plan` composes them.

1. :func:`failure_stage` — where the locked arm starts, and the motion before (nominal, stop).
2. :func:`grasp_stage` — the ranked grasp candidates (:func:`planner.grasp.choose_grasp`).
3. :func:`path_stage` — one path strategy's path to one candidate (:mod:`planner.paths`).
4. :func:`timing_stage` — each path segment timed from rest to rest (:mod:`planner.timing`).
5. :func:`acceptance_stage` — :func:`planner.verify.verify_plan`.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from planner.core.results import FailureResult, GraspCandidate, GraspResult, PathResult, TimedPath
from planner.core.solvers import SolverCache
from planner.core.status import Status
from planner.core.trajectory import JointTrajectory, join
from planner.core.units import closeness
from planner.paths.contract import PathRequest
from planner.paths.registry import PathStrategy
from planner.problem.errors import ProblemError
from planner.problem.spec import Problem
from planner.timing import JointPath, time_parameterize
from planner.verify.acceptance import PlanRecord, Verification, verify_plan
from robot.core.errors import InputError

from .dynamics import torque_limits
from .failure import failure_stop
from .grasp import choose_grasp, grasp_geometry, winner_reason
from .scenes import Scenes


def failure_stage(problem: Problem) -> FailureResult:
    """The joint already locked (the arm starts where the problem says), or seizing during the
    nominal motion: the nominal samples before it, the healthy joints' jerk-limited stop. A seizure
    that cannot happen (the angle never reached, the time outside the motion) raises
    :class:`ProblemError` naming the field (the loader says it for a file, at load time)."""
    p, f = problem, problem.failure
    if not f.during_motion:
        angle = float(f.angle if f.angle is not None else p.start_q[f.joint - 1])
        return FailureResult(True, Status.OK, f"joint {f.joint} locked at {math.degrees(angle):.4f}°", f.joint, angle,
                             p.start_q.copy(), p.start_qd)
    try:
        stop = failure_stop(p.arm, p.start_q, p.nominal_q, f.joint, at_time=f.time if f.mode == "at_time" else None,
                            at_angle=f.angle if f.mode == "at_angle" else None, period=p.planner.period)
    except InputError as exc:  # the seizure, of a problem built in code
        raise ProblemError(p.source, "failure.angle" if f.mode == "at_angle" else "failure.time",
                           str(exc).split(": ", 1)[-1]) from None
    if not stop.success:
        return FailureResult(False, Status.INFEASIBLE, stop.reason, f.joint, stop.angle, stop.q_stopped, None, stop)
    prefix = join([stop.nominal, stop.stop], p.planner.period)
    return FailureResult(True, Status.OK, stop.reason, f.joint, stop.angle, stop.q_stopped.copy(), None, stop, prefix)


def grasp_stage(problem: Problem, failure: FailureResult, scenes: Scenes, *,
                solvers: SolverCache | None = None) -> GraspResult:
    """The ranked grasp candidates for the locked arm around the problem's goal (clearance by FCL
    in ``scenes.world``, the problem's geometry, when it has one; then the whole arm's)."""
    p = problem
    geometry = None if scenes.world is None else grasp_geometry(scenes.world, solvers=solvers)
    gr = choose_grasp(p.arm, p.goal.pose, failure.joint, failure.angle, envelope=p.envelope, weights=p.planner.weights,
                      geometry=geometry, min_clearance=p.clearance.min_clearance, q_ref=failure.q_start, solvers=solvers)
    if not gr.success or p.robot_geometry is None or scenes.arm is None:
        return gr
    return _whole_arm(p, failure, gr, scenes.arm)


def _whole_arm(p: Problem, failure: FailureResult, gr: GraspResult, scene: Any) -> GraspResult:
    """Candidates where every exact arm configuration at the grasp has a link (or the gripper) in
    collision — with the world or with another link — in ``scene`` (the whole arm's) cannot be
    reached by any path: rejected, naming the pair. (The grasp's NLP sees the gripper only.)"""
    need = p.clearance.min_clearance
    locked = p.arm.lock(failure.joint, failure.angle)
    out: list[GraspCandidate] = []
    for c in gr.candidates:
        if c.feasible:
            Q = np.vstack([c.q[None], locked.ik(c.pose).q]) if np.all(np.isfinite(c.q)) else locked.ik(c.pose).q
            cl = scene.clearance(Q) if len(Q) else None
            if cl is not None and not np.any(cl.distance >= need):
                k = int(np.argmax(cl.distance))
                c = replace(c, feasible=False, rejected=f"every arm configuration at this grasp collides (at best {cl.labels[k]} "
                            f"{closeness(float(cl.distance[k]), need)}; min_clearance {need * 1e3:.2f} mm)")
        out.append(c)
    ranked = tuple([c for c in out if c.feasible] + [c for c in out if not c.feasible])
    winner = ranked[0] if ranked and ranked[0].feasible else None
    if winner is None:
        why = "every fault-tolerant grasp collides: " + "; ".join(
            f"γ = {math.degrees(c.gamma):.4f}°: {c.rejected}" for c in out if c.rejected and "every arm configuration" in c.rejected)
        return replace(gr, success=False, status=Status.INFEASIBLE, reason=why, winner=None, candidates=ranked)
    gone = sum(c.feasible for c in gr.candidates) - sum(c.feasible for c in ranked)
    why = winner_reason(list(ranked), p.envelope) + (f" ({gone} more rejected: every arm configuration there collides)" if gone else "")
    return replace(gr, reason=why, winner=winner, candidates=ranked)


def candidates(grasp: GraspResult) -> list[GraspCandidate]:
    """The feasible candidates in rank order, each pose once (a wrist-flip twin has the same pose,
    so the same path from the arm's own branch)."""
    out: list[GraspCandidate] = []
    for c in grasp.candidates:
        if c.feasible and not any(np.abs(c.pose - o.pose).max() <= 1e-12 for o in out):
            out.append(c)
    return out


def path_stage(problem: Problem, failure: FailureResult, goal: np.ndarray, strategy: PathStrategy,
               solvers: SolverCache, scenes: Scenes, goal_q: np.ndarray | None = None) -> PathResult:
    """One strategy's path for the locked arm from where it starts to the tool pose ``goal (4, 4)``
    (the candidate's configuration ``goal_q (6,)`` if known). The joint-space strategies check
    their moves against the whole-arm scene (``scenes.arm``); the acceptance checks and certifies
    the timed motion of every strategy (and names the time and the pair when it collides)."""
    req = PathRequest(problem.arm, failure.joint, failure.angle, failure.q_start, goal, problem.envelope.axis,
                      problem.planner, solvers, goal_q, scenes.arm, problem.clearance.min_clearance, scenes.arm_grasped)
    return strategy.plan(req)


def timing_stage(problem: Problem, failure: FailureResult, path: PathResult) -> TimedPath:
    """Each path segment timed under the arm's limits at the problem's period, from rest to rest
    (the first from the start velocity, which must point along the path), joined. With dynamics
    and torque limits, the motors' and the brake's torques are kept too (:mod:`.dynamics`)."""

    arm, h = problem.arm, problem.planner.period
    torque = torque_limits(problem, failure.joint)
    done: list[Any] = []  # one timing result per piece, labelled by ``labels``
    labels: list[str] = []
    pieces: list[JointTrajectory] = []
    for k, seg in enumerate(path.segments):
        speed, miss = _start_speed(failure, seg.waypoints) if k == 0 else (0.0, "")
        if miss:
            return TimedPath(False, Status.INFEASIBLE, miss, tuple(done), tuple(labels))
        tm = time_parameterize(seg.waypoints, arm.v_max, arm.a_max, arm.j_max, period=h, locked_joint=failure.joint,
                               start_speed=speed, torque=torque)
        tms = [tm]
        slow = tm.success and tm.ratio > CORNER_RATIO
        if (not tm.success or tm.trajectory is None or slow) and seg.phase == "transfer" and speed == 0.0:
            corners = _at_corners(seg.waypoints, arm, h, failure.joint, torque)  # a joint polyline: stop at its corners instead
            if corners and (not slow or sum(t.duration for t in corners) < tm.duration):
                tms = corners
        if not all(t.success and t.trajectory is not None for t in tms):
            why = f"time parameterization failed{'' if len(path.segments) == 1 else f' ({seg.phase})'}: {tm.reason}"
            return TimedPath(False, Status.INFEASIBLE, why, tuple(done + [tm]), tuple(labels + [seg.phase]))
        done += tms
        labels += [seg.phase] * len(tms)
        pieces += [t.trajectory.labelled(seg.phase) for t in tms if t.trajectory is not None]
    whole = join(pieces, h)
    whole = replace(whole, locked_joint=failure.joint, locked_angle=failure.angle)
    total = sum(t.duration for t in done)
    split = "" if len(done) == len(path.segments) else f" ({len(done)} pieces: a joint move stops at its corners)"
    return TimedPath(True, Status.OK, f"{total:.3f} s over {len(path.segments)} segment(s){split}", tuple(done), tuple(labels), whole)


#: A joint polyline turning by more than this [rad] between steps has a corner there.
CORNER = math.radians(1.0)
#: A transfer's spline timed at more than this times its lower bound is also timed stopping at its
#: corners, and the shorter kept (tests/data/sharp_transfer.json: 14.6 s through the spline, 7.9 s
#: stopping at its five corners).
CORNER_RATIO = 2.0


def _at_corners(W: np.ndarray, arm: Any, h: float, joint: int, torque: Any = None) -> list[Any] | None:
    """A joint-space polyline ``W (M, 6)`` whose spline cannot be timed under the limits (sharp
    corners): each straight piece between corners timed from rest to rest, or None."""

    d = np.diff(W, axis=0)
    n = np.linalg.norm(d, axis=1)
    keep = np.flatnonzero(n > 0)
    u = d[keep] / n[keep, None]
    turn = np.arccos(np.clip(np.sum(u[1:] * u[:-1], axis=1), -1.0, 1.0))
    cuts = [0, *(keep[1:][turn > CORNER]).tolist(), len(W) - 1]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        tm = time_parameterize(W[a:b + 1], arm.v_max, arm.a_max, arm.j_max, period=h, locked_joint=joint, torque=torque)
        if not tm.success or tm.trajectory is None:
            return None
        out.append(tm)
    return out


def _start_speed(failure: FailureResult, W: np.ndarray) -> tuple[float, str]:
    """The path speed ṡ [1/s] of the timing's chord-length parameter that the start velocity is,
    or a reason when the start velocity does not point along the path."""

    qd0 = failure.qd_start
    if qd0 is None or not np.any(qd0):
        return 0.0, ""
    tangent = JointPath(W, locked_joint=failure.joint)(np.zeros(1), 1)[0]
    speed = max(0.0, float(qd0 @ tangent) / float(tangent @ tangent)) if np.any(tangent) else 0.0
    miss = float(np.linalg.norm(qd0 - speed * tangent))
    if miss > 1e-6 * max(1.0, float(np.linalg.norm(qd0))):
        return 0.0, (f"the start velocity is not along the path: it misses the path's initial joint direction by "
                     f"{miss:.3g} rad/s (expected a multiple of it)")
    return speed, ""


def assemble(problem: Problem, failure: FailureResult, timed: TimedPath) -> JointTrajectory:
    """The whole motion on one uniform grid: the prefix (nominal motion and stop) and the timed
    path, each sample labelled with its phase, tool poses filled."""
    assert timed.trajectory is not None
    h = problem.planner.period
    if failure.prefix is None:
        whole = timed.trajectory
    else:
        whole = replace(join([failure.prefix, timed.trajectory], h), locked_joint=None, locked_angle=None)
    return replace(whole, pose=problem.arm.fk(whole.q))


def acceptance_stage(problem: Problem, record: PlanRecord, scenes: Scenes) -> Verification:
    """:func:`planner.verify.verify_plan` of the plan against its problem, in the plan's scenes."""
    return verify_plan(problem, record, scene=scenes.arm, grasped_scene=scenes.arm_grasped)
