"""Acceptance: independent verification of a plan. Nothing here trusts the code that made it.

:func:`verify_plan` is the public check of a plan against its problem — the one that
:func:`planner.pipeline.plan` runs before it calls a plan a success and that ``ftplan verify``
runs on written files. It re-derives from the problem everything the plan claims: the goal pose
(from the nominal goal, the envelope and the plan's γ, slide and tilt, which must lie in the
envelope), the nominal motion and the seizure (Ruckig, from the problem's start and nominal end),
the locked angle, the sample period; then it checks the samples with :func:`verify` (numpy and
the arm's forward kinematics only: the DH chain product, not the IK algebra or the timing
splines): limits on q, qd, qdd, qddd at every sample and by finite differences, each derivative
consistent with the samples below it (so the samples must resolve the motion), the locked joint
bit-exact with zero derivatives, the tool on the straight line and within the attitude tolerance,
the start and goal poses, rest at the end, the healthy joints continuous across the seizure, and
the clearance to the problem's geometry at the samples :func:`clearance_samples` picks.

Figures have fixed names (:data:`FIGURES`), whatever the failure mode; a figure that does not
apply is None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from robot import Kinematics
from robot.checks import check_joint_number
from robot.spatial import pose_error, rotation_angle

from . import sample_checks as sc
from .status import Stage, Status
from .trajectory import PHASES, JointTrajectory

if TYPE_CHECKING:
    from .problem import Problem

#: Every figure a :class:`Verification` reports (None where it does not apply).
FIGURES = (
    "duration", "samples", "period", "position_margin_min",
    "velocity_utilization", "acceleration_utilization", "jerk_utilization",
    "velocity_utilization_fd", "acceleration_utilization_fd", "jerk_utilization_fd",
    "velocity_consistency", "acceleration_consistency", "locked_joint_motion", "rest_at_end",
    "path_deviation", "attitude_deviation", "start_position_error", "start_orientation_error",
    "goal_position_error", "goal_orientation_error", "position_jump", "velocity_jump", "acceleration_jump",
    "nominal_deviation", "duration_lower_bound", "clearance_min", "clearance_min_time", "clearance_samples",
)
_MAX = ("utilization", "consistency", "locked_joint_motion", "rest_at", "deviation", "error", "jump")


@dataclass(frozen=True)
class VerifyTolerances:
    """``limit_rel``: relative slack on every limit; ``path_deviation`` [m] from the straight line;
    ``pose`` [m, rad] at the start and the goal; ``velocity_consistency`` and
    ``acceleration_consistency``: how far the difference quotient of the order below may disagree
    with the trapezoid of the sampled derivative, relative to that derivative's peak on the joint
    (a smooth jerk-limited motion resolved at the period stays far below; a motion too fast for
    the period does not); ``attitude`` [rad]: the largest turn of the tool off the slerped attitude
    along the line (None: not checked)."""

    limit_rel: float = 1e-6
    path_deviation: float = 1e-4
    pose: float = 1e-9
    velocity_consistency: float = 0.02
    acceleration_consistency: float = 0.15
    attitude: float | None = None


@dataclass(frozen=True, eq=False)
class Verification:
    """``ok`` when every check passed; ``failures`` says which did not and by how much; ``figures``
    holds the measured margins under the names of :data:`FIGURES` (utilizations are max |value| /
    limit). As a stage result: ``success`` = ``ok``, ``stage`` acceptance, ``reason``."""

    ok: bool
    failures: tuple[str, ...]
    figures: dict[str, float | None] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.ok

    @property
    def status(self) -> Status:
        return Status.OK if self.ok else Status.INFEASIBLE

    @property
    def stage(self) -> Stage:
        return Stage.ACCEPTANCE

    @property
    def reason(self) -> str:
        return "verified" if self.ok else "failed verification: " + "; ".join(self.failures)

    def to_dict(self) -> dict[str, Any]:
        return {"ok": self.ok, "failures": list(self.failures), "figures": dict(self.figures)}


def _figures(found: dict[str, float]) -> dict[str, float | None]:
    return {k: (None if k not in found or found[k] is None or not math.isfinite(found[k]) else float(found[k]))
            for k in FIGURES}


def _merge(into: dict[str, float], new: dict[str, float]) -> None:
    """Fold one piece's figures into the whole's: the worst of each (max, or min for margins)."""
    for k, v in new.items():
        if k not in into or v is None:
            into[k] = v
        elif k == "position_margin_min":
            into[k] = min(into[k], v)
        elif any(m in k for m in _MAX):
            into[k] = max(into[k], v)


# ------------------------------------------------------------------------------------ trajectory level
def verify(
    arm: Kinematics, traj: JointTrajectory, *, start_pose: np.ndarray | None = None, goal_pose: np.ndarray | None = None,
    line: tuple[np.ndarray, np.ndarray] | None = None, at_rest: bool | str = True, tol: VerifyTolerances = VerifyTolerances(),
    period: float | None = None,
) -> Verification:
    """Check ``traj`` against ``arm``'s limits and a task. ``line`` = (start point, end point) [m]
    of the straight line the tool must follow (within ``tol.path_deviation``; with
    ``tol.attitude`` its attitude must stay that close to the slerp from the first sample's to
    ``goal_pose``'s); ``start_pose`` / ``goal_pose`` (4, 4) must be reached at the first / last
    sample. ``at_rest``: True (both ends), ``"end"`` (the last sample only) or False. ``period``
    [s]: the grid the samples must lie on (default: their own step)."""
    t, q, qd, qdd, qddd = (np.asarray(x, dtype=np.float64) for x in (traj.t, traj.q, traj.qd, traj.qdd, traj.qddd))
    K = len(t)
    if K < 1 or t.ndim != 1 or any(x.shape != (K, 6) for x in (q, qd, qdd, qddd)):
        return Verification(False, (f"shapes: t {t.shape}, q {q.shape}, qd {qd.shape}, qdd {qdd.shape}, qddd {qddd.shape}",),
                            _figures({}))
    if not all(np.all(np.isfinite(x)) for x in (t, q, qd, qdd, qddd)):
        return Verification(False, ("samples contain NaN or inf",), _figures({}))
    d = {"qd": qd, "qdd": qdd, "qddd": qddd}
    dt = np.diff(t)
    fails: list[str] = []
    fig: dict[str, float] = {"duration": float(t[-1] - t[0]), "samples": float(K)}
    consist = {"velocity": tol.velocity_consistency, "acceleration": tol.acceleration_consistency}
    checks = [sc.grid(t, period), sc.limits(arm, q, d, dt, tol.limit_rel), sc.consistency(arm, q, d, dt, consist)]
    if traj.locked_joint is not None:
        angle = traj.locked_angle if traj.locked_angle is not None else float(q[0, traj.locked_joint - 1])
        checks.append(sc.locked(q, d, traj.locked_joint, angle))
    if at_rest:
        checks.append(sc.at_rest(arm, d, -1, tol.limit_rel, "end"))
        if at_rest is True:
            checks.append(sc.at_rest(arm, d, 0, tol.limit_rel, "start"))
    P = arm.fk(q)
    if line is not None:
        checks.append(_line(P, t, line, goal_pose, tol))
    checks.append(_ends(P, start_pose, goal_pose, tol.pose))
    for f, g in checks:
        fails += f
        fig.update(g)
    fig["rest_at_end"] = max(fig.get("rest_at_end", 0.0), fig.pop("rest_at_start", 0.0)) if at_rest else math.nan
    return Verification(not fails, tuple(fails), _figures(fig))


def _line(P: np.ndarray, t: np.ndarray, line: tuple[np.ndarray, np.ndarray], goal_pose: np.ndarray | None,
          tol: VerifyTolerances) -> sc.Found:
    """The tool on the straight segment, and (with a goal and ``tol.attitude``) near the slerp."""
    fails: list[str] = []
    a, c = np.asarray(line[0], float), np.asarray(line[1], float)
    dev, u = sc.segment_distance(P[:, :3, 3], a, c)
    fig = {"path_deviation": float(dev.max())}
    if dev.max() > tol.path_deviation:
        k = int(np.argmax(dev))
        fails.append(f"the tool leaves the straight line by {dev[k] * 1e3:.4g} mm at t = {t[k]:.3f} s")
    if goal_pose is not None and float(np.linalg.norm(c - a)) > 1e-9:
        ref = sc.slerp(P[0, :3, :3], np.asarray(goal_pose, float)[:3, :3], u)
        att = rotation_angle(P[:, :3, :3], ref)
        fig["attitude_deviation"] = float(att.max())
        if tol.attitude is not None and att.max() > tol.attitude:
            k = int(np.argmax(att))
            fails.append(f"the tool turns {math.degrees(att[k]):.3f}° off the slerped attitude at t = {t[k]:.3f} s "
                         f"(max_attitude_deviation {math.degrees(tol.attitude):.3g}°)")
    return fails, fig


def _ends(P: np.ndarray, start_pose: np.ndarray | None, goal_pose: np.ndarray | None, tol: float) -> sc.Found:
    fails: list[str] = []
    fig: dict[str, float] = {}
    for label, pose, k in (("start", start_pose, 0), ("goal", goal_pose, -1)):
        if pose is not None:
            dp, dr = pose_error(P[k], np.asarray(pose, float))
            fig[f"{label}_position_error"], fig[f"{label}_orientation_error"] = float(dp), float(dr)
            if dp > tol or dr > tol:
                fails.append(f"{label} pose missed by {float(dp) * 1e3:.3g} mm and {math.degrees(float(dr)):.3g}°")
    return fails, fig


def verify_joined(
    arm: Kinematics, traj: JointTrajectory, *, joint: int, angle: float, t_fail: float, t_line: float,
    goal_pose: np.ndarray, line: tuple[np.ndarray, np.ndarray], tol: VerifyTolerances = VerifyTolerances(),
    period: float | None = None,
) -> Verification:
    """Check a failure-during-motion trajectory as a whole: the nominal motion (``t < t_fail``)
    from rest, the stop (``t_fail ≤ t ≤ t_line``) with ``joint`` (1..6) held at ``angle`` [rad] bit
    for bit, and the fault-tolerant line (``t ≥ t_line``) to ``goal_pose`` along ``line``, each by
    :func:`verify`; then the junctions: the healthy joints' q, qd and qdd may change across a
    junction only as their v, a and j limits allow over the actual interval, and the failed joint
    is held from the seizure on. The failed joint's own seizure (its velocity dropping to 0) is the
    failure, not a planned motion, and is not held to its limits."""
    t = np.asarray(traj.t, float)
    j = check_joint_number(joint) - 1
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        return Verification(False, ("time does not increase strictly (or too few samples)",), _figures({}))
    fails, fig = _pieces(arm, traj, joint, angle, t_fail, t_line, goal_pose, line, tol, period)
    x = {"q": traj.q, "qd": traj.qd, "qdd": traj.qdd}
    free = np.delete(np.arange(6), j)
    # across each junction: the last sample before it and the first after it
    for name, after_j in (("seizure", t >= t_fail - 1e-12), ("line start", t > t_line + 1e-12)):
        k = int(np.argmax(after_j))
        if after_j.any() and k > 0:
            f, g = sc.junction(arm, t, x, k, free, tol.limit_rel, name)
            fails += f
            _merge(fig, g)
    after = t >= t_fail - 1e-12
    if np.any(traj.q[after, j] != angle) or np.any(traj.qd[after, j] != 0) or np.any(traj.qdd[after, j] != 0):
        fails.append(f"the failed joint {joint} moves after the seizure")
    if len(t) >= 2:
        f, g = sc.grid(t, period)
        fails += f
        fig.update(g)
    fig.update(duration=float(t[-1] - t[0]), samples=float(len(t)))
    return Verification(not fails, tuple(fails), _figures(fig))


def _pieces(arm: Kinematics, traj: JointTrajectory, joint: int, angle: float, t_fail: float, t_line: float,
            goal_pose: np.ndarray, line: tuple[np.ndarray, np.ndarray], tol: VerifyTolerances,
            period: float | None) -> tuple[list[str], dict[str, float]]:
    t = np.asarray(traj.t, float)
    fails: list[str] = []
    fig: dict[str, float] = {}
    pieces = {"nominal": t < t_fail - 1e-12, "stop": (t >= t_fail - 1e-12) & (t <= t_line + 1e-12), "line": t >= t_line - 1e-12}
    for name, m in pieces.items():
        idx = np.flatnonzero(m)
        if len(idx) < 2 and name != "line":  # a failure at t = 0 has no nominal samples, a stop from rest one
            continue
        held = name != "nominal"
        sub = JointTrajectory(t[idx], traj.q[idx], traj.qd[idx], traj.qdd[idx], traj.qddd[idx],
                              locked_joint=joint if held else None, locked_angle=angle if held else None)
        kw: dict[str, Any] = {"at_rest": "end" if name == "line" else False, "tol": tol, "period": period}
        if name == "line":
            kw.update(goal_pose=goal_pose, line=line)
        v = verify(arm, sub, **kw)
        if name == "nominal" and np.abs(traj.qd[idx[0]]).max() > tol.limit_rel * arm.v_max.min():
            fails.append("nominal: does not start at rest")
        fails.extend(f"{name}: {f}" for f in v.failures)
        _merge(fig, {k: x for k, x in v.figures.items() if x is not None and k not in ("duration", "samples")})
    return fails, fig


# ------------------------------------------------------------------------------------ problem level
@dataclass(frozen=True, eq=False)
class PlanRecord:
    """What a plan claims, the input of :func:`verify_plan`: the ``trajectory`` with its phase
    labels, the grasp it chose (``gamma`` [rad], ``slide`` [m], ``tilt`` (t1, t2) [rad]), the path
    ``strategy``, the seizure time ``t_fail`` [s] (None for a joint already locked) and the
    ``locked_angle`` [rad] it held the failed joint at."""

    trajectory: JointTrajectory
    gamma: float
    slide: float
    tilt: tuple[float, float]
    strategy: str
    t_fail: float | None
    locked_angle: float


class _HasRecord(Protocol):
    @property
    def record(self) -> PlanRecord | None: ...


def clearance_samples(traj: JointTrajectory) -> np.ndarray:
    """The one sampling rule for clearance, shared by planning and verification: every sample of
    the fault-tolerant path (every sample not labelled nominal or stop), as indices ``(n,)``."""
    ph = np.asarray(traj.phase)
    if len(ph) != len(traj.t):
        return np.arange(len(traj.t))
    return np.flatnonzero(~np.isin(ph, PHASES))


def verify_plan(problem: "Problem", plan: "PlanRecord | _HasRecord", *, scene: Any = None) -> Verification:
    """Verify a plan (a :class:`PlanRecord`, or anything with a ``record``, such as a
    :class:`planner.result.PlanResult`) against ``problem``; see the module docstring. ``scene``:
    the problem's :class:`robot.collision.ClearanceScene` if already built (else built here)."""
    rec = plan if isinstance(plan, PlanRecord) else plan.record
    if rec is None:
        return Verification(False, ("the plan has no trajectory to verify",), _figures({}))
    fails: list[str] = []
    fig: dict[str, float] = {}
    env = problem.envelope
    if not env.contains(rec.gamma, rec.slide, rec.tilt):
        fails.append("the recorded grasp lies outside the problem's envelope")
    goal = env.pose(problem.goal.pose, rec.gamma, rec.slide, rec.tilt)  # re-derived, not read from the plan
    tr = rec.trajectory
    opts = problem.planner
    tol = VerifyTolerances(path_deviation=opts.path_deviation, attitude=opts.max_attitude_deviation)
    if len(tr) and tr.t[0] != 0.0:
        fails.append(f"the trajectory starts at t = {tr.t[0]:.6g} s, not 0")
    if problem.failure.during_motion:
        v = _verify_during_motion(problem, rec, goal, tol, fails)
    else:
        v = _verify_locked(problem, rec, goal, tol, fails)
    fails += list(v.failures)
    fig.update({k: x for k, x in v.figures.items() if x is not None})
    if len(tr):
        fails += _lower_bound(problem, rec, fig)
        if problem.geometry is not None:
            fails += _clearance(problem, tr, fig, scene)
    return Verification(not fails, tuple(fails), _figures(fig))


def _verify_locked(problem: "Problem", rec: PlanRecord, goal: np.ndarray, tol: VerifyTolerances,
                   fails: list[str]) -> Verification:
    arm, f = problem.arm, problem.failure
    if rec.t_fail is not None:
        fails.append("the plan is for a failure during motion, the problem for a joint already locked")
    if rec.locked_angle != f.angle:
        fails.append(f"the plan holds joint {f.joint} at {math.degrees(rec.locked_angle):.6f}°, the problem at "
                     f"{math.degrees(float(f.angle)):.6f}°")
    tr = replace(rec.trajectory, locked_joint=f.joint, locked_angle=f.angle)
    moving = problem.start_qd is not None and bool(np.any(problem.start_qd))
    if len(tr) and moving and np.abs(tr.qd[0] - problem.start_qd).max() > 1e-9 * max(1.0, float(np.abs(problem.start_qd).max())):
        fails.append("the trajectory does not start with the problem's start velocity")
    line = None
    if len(tr):
        line = (arm.fk(tr.q[0])[:3, 3], goal[:3, 3])
        if np.abs(tr.q[0] - problem.start_q).max() > 1e-12:
            fails.append("the trajectory does not start at the problem's start configuration")
    return verify(arm, tr, start_pose=arm.fk(problem.start_q), goal_pose=goal, line=line, tol=tol,
                  at_rest="end" if moving else True, period=problem.planner.period)


def _verify_during_motion(problem: "Problem", rec: PlanRecord, goal: np.ndarray, tol: VerifyTolerances,
                          fails: list[str]) -> Verification:
    from .failure import seizure_time

    arm, f = problem.arm, problem.failure
    tr = rec.trajectory
    if rec.t_fail is None:
        fails.append("the plan is for a joint already locked, the problem for a failure during motion")
        return Verification(False, (), _figures({}))
    t_ref, nominal = seizure_time(arm, problem.start_q, problem.nominal_q, f.joint, at_time=f.time, at_angle=f.angle)
    angle = float(f.angle) if f.angle is not None else float(nominal.at_time(t_ref)[0][f.joint - 1])
    if abs(rec.t_fail - t_ref) > 1e-9:
        fails.append(f"the joint seizes at t = {rec.t_fail:.6f} s in the plan, at {t_ref:.6f} s in the problem")
    if rec.locked_angle != angle:
        fails.append(f"joint {f.joint} is held at {math.degrees(rec.locked_angle):.6f}°, not the seizure angle "
                     f"{math.degrees(angle):.6f}°")
    before = np.asarray(tr.t) < t_ref
    if before.any():
        q_ref = np.array([nominal.at_time(float(t))[0] for t in tr.t[before]])
        miss = float(np.abs(q_ref - tr.q[before]).max())
        if miss > 1e-9:
            fails.append(f"the samples before the failure leave the problem's nominal motion by {miss:.3g} rad")
    path = np.flatnonzero(~np.isin(np.asarray(tr.phase), PHASES)) if len(tr.phase) == len(tr) else np.arange(0)
    if not len(path):
        fails.append("the plan has no fault-tolerant path after the stop")
        return Verification(False, (), _figures({}))
    k = int(path[0]) - 1 if path[0] > 0 else 0  # the stop's last sample is the line's start
    line = (arm.fk(tr.q[k])[:3, 3], goal[:3, 3])
    return verify_joined(arm, tr, joint=f.joint, angle=angle, t_fail=t_ref, t_line=float(tr.t[k]), goal_pose=goal,
                         line=line, tol=tol, period=problem.planner.period)


def _lower_bound(problem: "Problem", rec: PlanRecord, fig: dict[str, float]) -> list[str]:
    """The path phase cannot be faster than its slowest joint alone, moved rest to rest (from the
    start velocity, if any) by a time-optimal jerk-limited profile (Ruckig, one joint at a time)."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    tr, arm = rec.trajectory, problem.arm
    path = clearance_samples(tr)
    if len(path) < 2:
        return []
    k0, k1 = int(path[0]) - (1 if path[0] > 0 else 0), int(path[-1])
    q0, q1, v0 = tr.q[k0], tr.q[k1], tr.qd[k0]
    bound = 0.0
    for j in range(6):
        inp, out = InputParameter(1), Trajectory(1)
        inp.current_position, inp.current_velocity, inp.current_acceleration = [q0[j]], [v0[j]], [0.0]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [q1[j]], [0.0], [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [arm.v_max[j]], [arm.a_max[j]], [arm.j_max[j]]
        try:
            if Ruckig(1).calculate(inp, out) in (Result.Working, Result.Finished):
                bound = max(bound, float(out.duration))
        except Exception:  # noqa: BLE001 - a bound Ruckig cannot compute is simply not used
            continue
    took = float(tr.t[k1] - tr.t[k0])
    fig["duration_lower_bound"] = bound
    h = problem.planner.period
    if took < bound - 2 * h:
        return [f"the path takes {took:.4f} s, less than its slowest joint needs alone ({bound:.4f} s)"]
    return []


def _clearance(problem: "Problem", tr: JointTrajectory, fig: dict[str, float], scene: Any) -> list[str]:
    """Clearance [m] of the gripper to the problem's geometry at :func:`clearance_samples`."""
    assert problem.geometry is not None
    scene = problem.geometry.scene() if scene is None else scene
    idx = clearance_samples(tr)
    if not len(idx):
        return []
    T = problem.arm.fk(tr.q[idx])
    d = np.array([float(scene.clearance(Ti).distance) for Ti in T])
    k = int(np.argmin(d))
    fig.update(clearance_min=float(d[k]), clearance_min_time=float(tr.t[idx[k]]), clearance_samples=float(len(idx)))
    need = problem.envelope.min_clearance
    if not d[k] >= need:
        return [f"the gripper passes within {d[k] * 1e3:.2f} mm of the geometry at t = {tr.t[idx[k]]:.3f} s "
                f"(min_clearance {need * 1e3:.2f} mm)"]
    return []
