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
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from robot import Kinematics

from . import sample_checks as sc
from .trajectory import PHASES, JointTrajectory
from .verify_samples import FIGURES, Verification, VerifyTolerances, _figures, _merge, verify

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["FIGURES", "PlanRecord", "Verification", "VerifyTolerances", "clearance_samples", "verify", "verify_joined",
           "verify_plan"]


def verify_joined(
    arm: Kinematics, traj: JointTrajectory, *, joint: int, angle: float, t_fail: float, t_line: float,
    goal_pose: np.ndarray, tol: VerifyTolerances = VerifyTolerances(), period: float | None = None,
) -> Verification:
    """Check a failure-during-motion trajectory as a whole: the nominal motion (``t < t_fail``)
    from rest, the stop (``t_fail ≤ t ≤ t_line``) with ``joint`` (1..6) held at ``angle`` [rad] bit
    for bit, and the fault-tolerant line after ``t_line`` to ``goal_pose`` (along the segment from
    where the stop ends), each by :func:`verify`; then the junctions: the healthy joints' q, qd and
    qdd may change across a junction only as their v, a and j limits allow over the actual
    interval, and the failed joint is held from the seizure on. The failed joint's own seizure (its
    velocity dropping to 0) is the failure, not a planned motion, and is not held to its limits.
    The line's segment is re-derived: from where the stop ends to ``goal_pose``."""
    t = np.asarray(traj.t, float)
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        return Verification(False, ("time does not increase strictly (or too few samples)",), _figures({}))
    phase = np.where(t < t_fail - 1e-12, "nominal", np.where(t <= t_line + 1e-12, "stop", "line"))
    tr = replace(traj, phase=phase.astype("<U16"))
    fails, fig = _prefix(arm, tr, joint, angle, t_fail, tol, period)
    k0 = int(np.flatnonzero(phase != "line")[-1]) if np.any(phase != "line") else 0
    f, g = _path(arm, tr, k0, goal_pose, tol, joint, angle, False, period)
    fails += f
    _merge(fig, g)
    fig.update(duration=float(t[-1] - t[0]), samples=float(len(t)))
    return Verification(not fails, tuple(fails), _figures(fig))


def _sub(tr: JointTrajectory, idx: np.ndarray, joint: int | None, angle: float | None) -> JointTrajectory:
    return JointTrajectory(tr.t[idx], tr.q[idx], tr.qd[idx], tr.qdd[idx], tr.qddd[idx], locked_joint=joint, locked_angle=angle)


def _prefix(arm: Kinematics, tr: JointTrajectory, joint: int, angle: float, t_fail: float, tol: VerifyTolerances,
            period: float | None) -> tuple[list[str], dict[str, float]]:
    """The nominal motion and the stop, each by :func:`verify`; the seizure junction; the failed
    joint held from the seizure on."""
    fails: list[str] = []
    fig: dict[str, float] = {}
    t, ph = np.asarray(tr.t), np.asarray(tr.phase)
    for name in PHASES:
        idx = np.flatnonzero(ph == name)
        if len(idx) < 2:  # a failure at t = 0 has no nominal samples, a stop from rest one
            continue
        held = name == "stop"
        v = verify(arm, _sub(tr, idx, joint if held else None, angle if held else None), at_rest=False, tol=tol, period=period)
        if name == "nominal" and np.abs(tr.qd[idx[0]]).max() > tol.limit_rel * arm.v_max.min():
            fails.append("nominal: does not start at rest")
        fails.extend(f"{name}: {f}" for f in v.failures)
        _merge(fig, {k: x for k, x in v.figures.items() if x is not None and k not in ("duration", "samples")})
    after = t >= t_fail - 1e-12
    k = int(np.argmax(after))
    if after.any() and k > 0:
        f, g = sc.junction(arm, t, {"q": tr.q, "qd": tr.qd, "qdd": tr.qdd}, k, np.delete(np.arange(6), joint - 1),
                           tol.limit_rel, "seizure")
        fails += f
        _merge(fig, g)
    j = joint - 1
    if np.any(tr.q[after, j] != angle) or np.any(tr.qd[after, j] != 0) or np.any(tr.qdd[after, j] != 0):
        fails.append(f"the failed joint {joint} moves after the seizure")
    return fails, fig


def _path(arm: Kinematics, tr: JointTrajectory, k0: int, goal: np.ndarray, tol: VerifyTolerances, joint: int,
          angle: float, moving_start: bool, period: float | None) -> tuple[list[str], dict[str, float]]:
    """Every path phase after sample ``k0`` (where the path starts, at rest unless
    ``moving_start``), by what its label promises: ``line`` the tool on the straight segment from
    where the phase starts to the goal, ending there; ``reorient`` the tool standing still. Each
    phase starts where the previous one ended; the last must be a line to ``goal``."""
    fails: list[str] = []
    fig: dict[str, float] = {}
    ph = np.asarray(tr.phase)
    names = list(dict.fromkeys(str(x) for x in ph[k0:] if x not in PHASES))
    if not names:
        return ["the plan has no fault-tolerant path"], fig
    for n, name in enumerate(names):
        idx = np.flatnonzero(ph == name)
        start = int(idx[0]) - 1 if idx[0] > 0 else int(idx[0])
        sub = _sub(tr, np.arange(start, int(idx[-1]) + 1), joint, angle)
        P0 = arm.fk(sub.q[0])
        if name == "line":
            kw: dict[str, Any] = {"line": (P0[:3, 3], goal[:3, 3]), "goal_pose": goal}
        elif name == "reorient":
            kw = {"line": (P0[:3, 3], P0[:3, 3]), "goal_pose": P0}
        else:
            fails.append(f"{name}: an unknown path phase (expected line or reorient)")
            continue
        rest: bool | str = "end" if n == 0 and moving_start else True
        v = verify(arm, sub, at_rest=rest, tol=tol, period=period, **kw)
        fails.extend(f"{name}: {f}" for f in v.failures)
        _merge(fig, {k: x for k, x in v.figures.items() if x is not None and k not in ("duration", "samples")})
    if names[-1] != "line":
        fails.append(f"the path ends with {names[-1]}, not with the line to the goal")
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
    tr = rec.trajectory
    fig: dict[str, float] = {"duration": float(tr.t[-1] - tr.t[0]) if len(tr) else 0.0, "samples": float(len(tr))}
    bad = _shape(tr)
    if bad:
        return Verification(False, (bad,), _figures(fig))
    env, opts = problem.envelope, problem.planner
    fails: list[str] = []
    if not env.contains(rec.gamma, rec.slide, rec.tilt):
        fails.append("the recorded grasp lies outside the problem's envelope")
    goal = env.pose(problem.goal.pose, rec.gamma, rec.slide, rec.tilt)  # re-derived, not read from the plan
    tol = VerifyTolerances(path_deviation=opts.path_deviation, attitude=opts.max_attitude_deviation)
    if tr.t[0] != 0.0:
        fails.append(f"the trajectory starts at t = {tr.t[0]:.6g} s, not 0")
    f, g = sc.grid(np.asarray(tr.t, float), opts.period)
    fails += f
    fig.update(g)
    check = _during_motion if problem.failure.during_motion else _locked
    f, g = check(problem, rec, goal, tol)
    fails += f
    _merge(fig, g)
    fails += _lower_bound(problem, rec, fig)
    if problem.geometry is not None:
        fails += _clearance(problem, tr, fig, scene)
    return Verification(not fails, tuple(fails), _figures(fig))


def _shape(tr: JointTrajectory) -> str:
    K = len(tr.t)
    if K < 1 or any(np.shape(x) != (K, 6) for x in (tr.q, tr.qd, tr.qdd, tr.qddd)):
        return f"shapes: t {np.shape(tr.t)}, q {np.shape(tr.q)}, qd {np.shape(tr.qd)} (expected (K,) and (K, 6), K >= 1)"
    if len(tr.phase) != K:
        return "the samples have no phase labels (nominal, stop, line)"
    if not all(np.all(np.isfinite(x)) for x in (tr.t, tr.q, tr.qd, tr.qdd, tr.qddd)):
        return "samples contain NaN or inf"
    return ""


def _locked(problem: "Problem", rec: PlanRecord, goal: np.ndarray, tol: VerifyTolerances) -> tuple[list[str], dict[str, float]]:
    arm, f, tr = problem.arm, problem.failure, rec.trajectory
    angle = float(f.angle if f.angle is not None else problem.start_q[f.joint - 1])
    fails: list[str] = []
    if rec.t_fail is not None or np.isin(np.asarray(tr.phase), PHASES).any():
        fails.append("the plan is for a failure during motion, the problem for a joint already locked")
    if rec.locked_angle != angle:
        fails.append(f"the plan holds joint {f.joint} at {math.degrees(rec.locked_angle):.6f}°, the problem at "
                     f"{math.degrees(angle):.6f}°")
    qd0 = problem.start_qd
    moving = qd0 is not None and bool(np.any(qd0))
    if qd0 is not None and moving and np.abs(tr.qd[0] - qd0).max() > 1e-9 * max(1.0, float(np.abs(qd0).max())):
        fails.append("the trajectory does not start with the problem's start velocity")
    if np.abs(tr.q[0] - problem.start_q).max() > 1e-12:
        fails.append("the trajectory does not start at the problem's start configuration")
    f2, fig = _path(arm, tr, 0, goal, tol, f.joint, angle, moving, problem.planner.period)
    return fails + f2, fig


def _during_motion(problem: "Problem", rec: PlanRecord, goal: np.ndarray,
                   tol: VerifyTolerances) -> tuple[list[str], dict[str, float]]:
    from .failure import seizure_time

    arm, f, tr = problem.arm, problem.failure, rec.trajectory
    if rec.t_fail is None:
        return ["the plan is for a joint already locked, the problem for a failure during motion"], {}
    t_ref, nominal = seizure_time(arm, problem.start_q, problem.nominal_q, f.joint, at_time=f.time, at_angle=f.angle)
    angle = float(f.angle) if f.angle is not None else float(nominal.at_time(t_ref)[0][f.joint - 1])
    fails: list[str] = []
    if abs(rec.t_fail - t_ref) > 1e-9:
        fails.append(f"the joint seizes at t = {rec.t_fail:.6f} s in the plan, at {t_ref:.6f} s in the problem")
    if rec.locked_angle != angle:
        fails.append(f"joint {f.joint} is held at {math.degrees(rec.locked_angle):.6f}°, not the seizure angle "
                     f"{math.degrees(angle):.6f}°")
    t, ph = np.asarray(tr.t), np.asarray(tr.phase)
    if np.any((ph == "nominal") != (t < t_ref - 1e-12)):
        fails.append("the samples labelled nominal are not exactly those before the problem's seizure time")
    before = t < t_ref
    fig: dict[str, float] = {}
    if before.any():
        q_ref = np.array([nominal.at_time(float(x))[0] for x in t[before]])
        fig["nominal_deviation"] = miss = float(np.abs(q_ref - tr.q[before]).max())
        if miss > 1e-9:
            fails.append(f"the samples before the failure leave the problem's nominal motion by {miss:.3g} rad")
    f2, g = _prefix(arm, tr, f.joint, angle, t_ref, tol, problem.planner.period)
    _merge(fig, g)
    k0 = int(np.flatnonzero(np.isin(ph, PHASES))[-1]) if np.isin(ph, PHASES).any() else 0
    f3, g = _path(arm, tr, k0, goal, tol, f.joint, angle, False, problem.planner.period)
    _merge(fig, g)
    return fails + f2 + f3, fig


def _lower_bound(problem: "Problem", rec: PlanRecord, fig: dict[str, float]) -> list[str]:
    """The path cannot be faster than its slowest joint alone, moved rest to rest (from the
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
        except Exception:
            continue
    took = float(tr.t[k1] - tr.t[k0])
    fig["duration_lower_bound"] = bound
    if took < bound - 2 * problem.planner.period:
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
