"""One planning pipeline: failure → grasp candidates → path → timing → acceptance.

Each stage is a function with a typed input and a typed result (``success``, ``status``,
``stage``, ``reason``), and :func:`plan` is their composition:

1. :func:`failure_stage` — the joint already locked, or seizing during the nominal motion and the
   others stopping (:mod:`planner.failure`): where the locked arm starts, and the motion before.
2. :func:`grasp_stage` — the grasp candidates in the envelope, ranked (:func:`planner.grasp.choose_grasp`,
   with FCL clearance when the problem has geometry).
3. :func:`path_stage` — for each candidate in rank order, each path strategy the problem names
   (:mod:`planner.paths`) in order.
4. :func:`timing_stage` — TOPP-RA and a jerk-limited profile along the path (:mod:`planner.timing`).
5. :func:`acceptance_stage` — :func:`planner.verify.verify_plan`, the same independent check
   ``ftplan verify`` runs on written files.

The first (candidate, strategy) whose path is timed and accepted wins; every other attempt is
recorded with the reason it failed. Infeasible is a result (``success=False``, the stage and the
reason), never an exception; bad input raises :class:`robot.errors.InputError`.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from robot import Arm
from robot.checks import check_joints, check_one_pose
from robot.errors import InputError

from .envelope import Envelope
from .failure import FailureStop, failure_stop
from .grasp import GraspCandidate, GraspResult, choose_grasp, grasp_geometry
from .paths import PathRequest, PathResult, PathStrategy, strategies
from .problem import Failure, Goal, PlannerOptions, Problem
from .result import Attempt, PlanResult
from .solvers import SolverCache
from .status import Stage, Status
from .trajectory import JointTrajectory, join
from .verify import PlanRecord, Verification, verify_plan

log = logging.getLogger("ftplan.pipeline")


@dataclass(frozen=True)
class ProgressEvent:
    """What :func:`plan` tells its ``progress`` callback once per stage, when the stage starts:
    the ``stage``, a line for a person (``message``), seconds since the run began (``elapsed``),
    and structured ``data`` (e.g. the number of candidates)."""

    stage: Stage
    message: str
    elapsed: float
    data: dict[str, Any] = field(default_factory=dict)


Progress = Callable[[ProgressEvent], None]


@dataclass(frozen=True, eq=False)
class FailureResult:
    """The failure stage's result: the locked ``joint`` (1..6) and ``angle`` [rad], where the
    locked arm starts (``q_start (6,)`` [rad], at rest or with ``qd_start``), and for a failure
    during motion the ``stop`` (:class:`planner.failure.FailureStop`) and the samples before the
    path (``prefix``: nominal motion and stop, on the period's grid)."""

    success: bool
    status: Status
    reason: str
    joint: int
    angle: float
    q_start: np.ndarray
    qd_start: np.ndarray | None = None
    stop: FailureStop | None = None
    prefix: JointTrajectory | None = None
    stage: Stage = Stage.FAILURE

    @property
    def t_fail(self) -> float | None:
        return None if self.stop is None else self.stop.t_fail


# ------------------------------------------------------------------------------------ the stages
def failure_stage(problem: Problem) -> FailureResult:
    """The joint already locked (the arm starts where the problem says), or seizing during the
    nominal motion: the nominal samples before it, the healthy joints' jerk-limited stop."""
    p, f = problem, problem.failure
    if not f.during_motion:
        angle = float(f.angle)  # type: ignore[arg-type]  # a locked Problem always has it
        why = f"joint {f.joint} locked at {math.degrees(angle):.4f}°"
        return FailureResult(True, Status.OK, why, f.joint, angle, p.start_q.copy(), p.start_qd)
    stop = failure_stop(p.arm, p.start_q, p.nominal_q, f.joint, at_time=f.time if f.mode == "at_time" else None,
                        at_angle=f.angle if f.mode == "at_angle" else None, period=p.planner.period)
    if not stop.success:
        return FailureResult(False, Status.INFEASIBLE, stop.reason, f.joint, stop.angle, stop.q_stopped, None, stop)
    prefix = join([stop.nominal, stop.stop], p.planner.period)
    return FailureResult(True, Status.OK, stop.reason, f.joint, stop.angle, stop.q_stopped.copy(), None, stop, prefix)


def grasp_stage(problem: Problem, failure: FailureResult, *, scene: Any = None,
                solvers: SolverCache | None = None) -> GraspResult:
    """The ranked grasp candidates for the locked arm around the problem's goal (clearance by FCL
    against ``scene``, the problem's geometry, when it has one)."""
    p = problem
    geometry = None if scene is None else grasp_geometry(scene)
    return choose_grasp(p.arm, p.goal.pose, failure.joint, failure.angle, envelope=p.envelope, weights=p.planner.weights,
                        geometry=geometry, q_ref=failure.q_start, solvers=solvers)


def candidates(grasp: GraspResult) -> list[GraspCandidate]:
    """The feasible candidates in rank order, each pose once (a wrist-flip twin has the same pose,
    so the same path from the arm's own branch)."""
    out: list[GraspCandidate] = []
    for c in grasp.candidates:
        if c.feasible and not any(np.abs(c.pose - o.pose).max() <= 1e-12 for o in out):
            out.append(c)
    return out


def path_stage(problem: Problem, failure: FailureResult, goal: np.ndarray, strategy: PathStrategy,
               solvers: SolverCache) -> PathResult:
    """One strategy's path for the locked arm from where it starts to the tool pose ``goal (4, 4)``."""
    req = PathRequest(problem.arm, failure.joint, failure.angle, failure.q_start, goal, problem.envelope.axis,
                      problem.planner, solvers)
    return strategy.plan(req)


def timing_stage(problem: Problem, failure: FailureResult, path: PathResult) -> Any:
    """The path timed under the arm's limits at the problem's period (a
    :class:`planner.timing.TimingResult`); a start velocity must point along the path."""
    from .timing import JointPath, TimingResult, time_parameterize

    arm, W = problem.arm, path.waypoints
    assert W is not None
    speed = 0.0
    if failure.qd_start is not None and np.any(failure.qd_start):
        qd0 = failure.qd_start
        tangent = JointPath(W, locked_joint=failure.joint)(np.zeros(1), 1)[0]
        speed = max(0.0, float(qd0 @ tangent) / float(tangent @ tangent)) if np.any(tangent) else 0.0
        miss = float(np.linalg.norm(qd0 - speed * tangent))
        if miss > 1e-6 * max(1.0, float(np.linalg.norm(qd0))):
            return TimingResult(False, "infeasible_start", f"the start velocity is not along the path: it misses the "
                                f"path's initial joint direction by {miss:.3g} rad/s (expected a multiple of it)", None)
    return time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, period=problem.planner.period,
                             locked_joint=failure.joint, start_speed=speed)


def assemble(problem: Problem, failure: FailureResult, path: PathResult, timed: JointTrajectory) -> JointTrajectory:
    """The whole motion on one uniform grid: the prefix (nominal motion and stop) and the timed
    path, each sample labelled with its phase, tool poses filled."""
    h = problem.planner.period
    piece = timed.labelled(path.phase)
    whole = piece if failure.prefix is None else join([failure.prefix, piece], h)
    if failure.prefix is None:
        whole = replace(whole, t=np.arange(len(whole)) * h)
    else:
        whole = replace(whole, locked_joint=None, locked_angle=None)
    return replace(whole, pose=problem.arm.fk(whole.q))


def acceptance_stage(problem: Problem, record: PlanRecord, *, scene: Any = None) -> Verification:
    """:func:`planner.verify.verify_plan` of the plan against its problem."""
    return verify_plan(problem, record, scene=scene)


# ------------------------------------------------------------------------------------ the composition
class _Run:
    """One :func:`plan` call's bookkeeping: stage times, progress events (once per stage), logging."""

    def __init__(self, progress: Progress | None) -> None:
        self.progress, self.t0, self.times = progress, time.perf_counter(), {}
        self.started: set[Stage] = set()
        self._mark: dict[str, float] = {}

    def start(self, stage: Stage, message: str, **data: Any) -> None:
        self._mark[stage.value] = time.perf_counter()
        if stage in self.started:
            return
        self.started.add(stage)
        log.info("%s: %s", stage.value, message)
        if self.progress is not None:
            self.progress(ProgressEvent(stage, message, time.perf_counter() - self.t0, dict(data)))

    def done(self, stage: Stage, result: Any) -> None:
        t = time.perf_counter() - self._mark.get(stage.value, time.perf_counter())
        self.times[stage.value] = self.times.get(stage.value, 0.0) + t
        lvl = logging.INFO if result.success else logging.DEBUG
        log.log(lvl, "%s %s (%.3f s): %s", stage.value, getattr(result.status, "value", result.status), t, result.reason)


def plan(problem: Problem, *, progress: Progress | None = None, solvers: SolverCache | None = None) -> PlanResult:
    """Plan ``problem`` end to end (see the module docstring). ``progress(event)`` hears each stage
    once, when it starts (:class:`ProgressEvent`). ``solvers``: a :class:`planner.solvers.SolverCache`
    to reuse built NLPs across calls (default: one for this call)."""
    if not isinstance(problem, Problem):
        raise InputError(f"problem: expected a planner.Problem (load_problem(path)), got {type(problem).__name__}")
    p, run = problem, _Run(progress)
    solvers = SolverCache() if solvers is None else solvers
    run.start(Stage.FAILURE, "the failure: " + ("the joint is locked" if not p.failure.during_motion else
                                                f"the nominal motion until joint {p.joint} seizes, then the stop"))
    fr = failure_stage(p)
    run.done(Stage.FAILURE, fr)
    if not fr.success:
        return _finish(p, run, Stage.FAILURE, fr.reason, failure=fr)
    scene = p.geometry.scene() if p.geometry is not None else None
    run.start(Stage.GRASP, "choosing the grasp")
    gr = grasp_stage(p, fr, scene=scene, solvers=solvers)
    run.done(Stage.GRASP, gr)
    if not gr.success:
        return _finish(p, run, Stage.GRASP, gr.reason, failure=fr, grasp=gr)
    return _paths(p, run, fr, gr, scene, solvers)


def _paths(p: Problem, run: _Run, fr: FailureResult, gr: GraspResult, scene: Any, solvers: SolverCache) -> PlanResult:
    """Each candidate in rank order, each strategy in order: path, timing, acceptance."""
    attempts: list[Attempt] = []
    cands = candidates(gr)
    for i, cand in enumerate(cands):
        for strat in strategies(p.planner.paths):
            run.start(Stage.PATH, f"planning the path ({', '.join(p.planner.paths)}) to the best of {len(cands)} grasp "
                      "candidate(s)", candidates=len(cands))
            pr = path_stage(p, fr, cand.pose, strat, solvers)
            run.done(Stage.PATH, pr)
            if not pr.success:
                attempts.append(Attempt(i, cand, strat.name, Stage.PATH, pr.reason))
                continue
            run.start(Stage.TIMING, "timing the path")
            tm = timing_stage(p, fr, pr)
            run.done(Stage.TIMING, tm)
            if not tm.success or tm.trajectory is None:
                attempts.append(Attempt(i, cand, strat.name, Stage.TIMING, f"time parameterization failed: {tm.reason}"))
                continue
            traj = assemble(p, fr, pr, tm.trajectory)
            rec = PlanRecord(traj, cand.gamma, cand.slide, cand.tilt, strat.name, fr.t_fail, fr.angle)
            run.start(Stage.ACCEPTANCE, "verifying the plan independently")
            acc = acceptance_stage(p, rec, scene=scene)
            run.done(Stage.ACCEPTANCE, acc)
            if not acc.ok:
                attempts.append(Attempt(i, cand, strat.name, Stage.ACCEPTANCE, acc.reason))
                continue
            used = _own_branch(gr, cand, pr)
            return _finish(p, run, Stage.DONE, _reason(used, pr, traj), failure=fr, grasp=gr, candidate=used, path=pr,
                           timing=tm, acceptance=acc, trajectory=traj, attempts=tuple(attempts))
    stage, why = _why_not(attempts)
    return _finish(p, run, stage, why, failure=fr, grasp=gr, attempts=tuple(attempts))


def _own_branch(gr: GraspResult, cand: GraspCandidate, pr: PathResult) -> GraspCandidate:
    """The candidate on the branch the path reached it on (a wrist-flip twin has the same pose)."""
    branch = None if pr.line is None else pr.line.branch
    twin = next((o for o in gr.candidates if o.feasible and o.branch == branch and np.abs(o.pose - cand.pose).max() <= 1e-12),
                None)
    return cand if twin is None else twin


def _reason(c: GraspCandidate, pr: PathResult, traj: JointTrajectory) -> str:
    return f"γ = {math.degrees(c.gamma):.4f}° on {c.branch}, {pr.strategy}; {traj.duration:.3f} s, verified"


def _why_not(attempts: list[Attempt]) -> tuple[Stage, str]:
    """The stage and reason of an infeasible run: the best candidate's failure, the others appended."""
    if not attempts:  # pragma: no cover - a successful grasp has a feasible candidate
        return Stage.PATH, "no grasp candidate to plan a path to"
    first = attempts[0]
    if len(attempts) == 1:
        return first.stage, first.reason
    rest = " | ".join(a.describe() for a in attempts)
    return first.stage, f"no grasp candidate can be reached: {rest}"


def _finish(p: Problem, run: _Run, stage: Stage, reason: str, **parts: Any) -> PlanResult:
    run.times["total"] = time.perf_counter() - run.t0
    ok = stage is Stage.DONE
    log.info("plan %s: %s (%.3f s)", "ok" if ok else f"infeasible at the {stage.value} stage", reason, run.times["total"])
    return PlanResult(ok, Status.OK if ok else Status.INFEASIBLE, stage, reason, p, stage_times=dict(run.times), **parts)


# ------------------------------------------------------------------------------------ conveniences
def plan_line(
    arm: Arm, joint: int, q_start: Any, T_goal: Any, *, axis: str = "x", n: int | None = None, max_step: float | None = None,
    period: float = 0.004, path_deviation: float = 1e-4, max_attitude_deviation: float = math.pi,
    start_qd: Any = None, mode: str = "continuation", line_tilt: float = 0.0, trajopt_weights: Any = None,
) -> PlanResult:
    """The locked arm (``joint`` 1..6 held at ``q_start[joint-1]``) moves in a straight line from
    ``q_start (6,)`` [rad] to exactly the tool pose ``T_goal (4, 4)``, timed and verified: the path,
    timing and acceptance stages of :func:`plan` for a problem whose goal is that one pose (γ = 0).
    ``start_qd (6,)`` [rad/s] must point along the path; ``mode="optimization"`` refines the line
    by :func:`planner.trajopt.optimize_line` (free axis tilt up to ``line_tilt`` [rad])."""
    q0 = check_joints(q_start, "q_start").reshape(6).copy()
    weights = {} if trajopt_weights is None else {k: float(v) for k, v in vars(trajopt_weights).items()}
    opts = PlannerOptions(waypoints=100 if n is None else int(n), max_step=max_step, mode=mode, period=period,
                          trajopt=weights, path_deviation=path_deviation, line_tilt=line_tilt,
                          max_attitude_deviation=max_attitude_deviation)
    prob = Problem(arm, Failure(joint, "locked", float(q0[joint - 1])), q0, Goal(check_one_pose(T_goal, "T_goal")),
                   Envelope(axis=axis, gamma_range=(0.0, 0.0)), opts, start_qd=start_qd, name="line")
    fr = failure_stage(prob)
    c = _single_candidate(prob)
    run = _Run(None)
    gr = GraspResult(True, Status.OK, "the goal pose as given", c, (c,))
    return _paths(prob, run, fr, gr, None, SolverCache())


def _single_candidate(p: Problem) -> GraspCandidate:
    """The goal pose itself as the one grasp candidate (γ = slide = tilt = 0)."""
    return GraspCandidate(0.0, 0.0, (0.0, 0.0), np.full(6, np.nan), None, p.goal.pose, 0.0, {}, math.nan,  # type: ignore[arg-type]
                          None, (), True, None, 0.0, 0.0, "given", 1.0)
