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
the clearance to the problem's geometry at the samples :func:`clearance_samples` picks, and with
dynamics the torques of every sample against the motors' and the brake's limits, by the verifier's
own RNEA (:mod:`.torques`).

Figures have fixed names (:data:`FIGURES`), whatever the failure mode; a figure that does not
apply is None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from planner.core.strategy import ENDS_ON_GOAL, Promise, find_spec, phase_labels, phase_promise
from planner.core.trajectory import PHASES, JointTrajectory
from planner.core.units import closeness, self_hint
from planner.problem.spec import Problem
from planner.verify import checks as sc
from robot import Kinematics
from robot.core.checks import check_array, check_joints, check_scalar, echo
from robot.core.errors import InputError
from robot.model.spatial import pose_error

from .reference import Prefix, grasp_pose, prefix
from .samples import FIGURES, Verification, VerifyTolerances, _figures, _merge, verify
from .torques import torque_failures, torque_report

if TYPE_CHECKING:
    from planner.problem.spec import Problem

__all__ = ["FIGURES", "PlanRecord", "Verification", "VerifyTolerances", "clearance_samples", "prefix_clearance", "verify",
           "verify_joined", "verify_plan"]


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
            period: float | None, sampled_jerk: bool = True) -> tuple[list[str], dict[str, float]]:
    """The nominal motion and the stop, each by :func:`verify` (on its own samples: the seizure
    between them is judged at the junction, where the failed joint's instant stop is the failure,
    not a motion held to limits); the seizure junction; the failed joint held from the seizure on.
    ``sampled_jerk``: as :func:`verify`'s."""
    fails: list[str] = []
    fig: dict[str, float] = {}
    t, ph = np.asarray(tr.t), np.asarray(tr.phase)
    for name in PHASES:
        idx = np.flatnonzero(ph == name)
        if len(idx) < 2:  # a failure at t = 0 has no nominal samples, a stop from rest one
            continue
        held = name == "stop"
        v = verify(arm, _sub(tr, idx, joint if held else None, angle if held else None), at_rest=False, tol=tol, period=period,
                   sampled_jerk=sampled_jerk)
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
          angle: float, moving_start: bool, period: float | None, sampled_jerk: bool = True) -> tuple[list[str], dict[str, float]]:
    """Every path phase after sample ``k0`` (where the path starts, at rest unless
    ``moving_start``), by what its label promises (:class:`planner.core.strategy.Promise`, e.g.
    ``line`` and ``approach`` the tool on the straight segment from where the phase starts to the
    goal, ending there; ``reorient`` the tool standing still; ``transfer`` a joint-space move,
    limits only, on the goal if it is the last). Each phase starts where the previous one ended;
    the last must end on ``goal``. ``sampled_jerk``: as :func:`verify`'s."""
    fails: list[str] = []
    fig: dict[str, float] = {}
    ph = np.asarray(tr.phase)
    names = list(dict.fromkeys(str(x) for x in ph[k0:] if x not in PHASES))
    if not names:
        return _already_there(arm, tr, goal, tol)
    for n, name in enumerate(names):
        idx = np.flatnonzero(ph == name)
        if np.any(np.diff(idx) != 1):
            fails.append(f"{name}: its samples are split by other phases (expected one contiguous phase)")
            continue
        start = int(idx[0]) - 1 if idx[0] > 0 else int(idx[0])
        sub = _sub(tr, np.arange(start, int(idx[-1]) + 1), joint, angle)
        P0 = arm.fk(sub.q[0])
        promise = phase_promise(name)
        if promise is Promise.ON_LINE:
            kw: dict[str, Any] = {"line": (P0[:3, 3], goal[:3, 3]), "goal_pose": goal, "tol": tol}
        elif promise is Promise.JOINT_MOVE:  # the limits, and the goal when it is the last phase
            kw = {"goal_pose": goal if n == len(names) - 1 else None, "tol": tol}
        elif promise is Promise.STANDS_STILL:  # position and attitude to the pose tolerance
            kw = {"line": (P0[:3, 3], P0[:3, 3]), "goal_pose": P0,
                  "tol": replace(tol, path_deviation=tol.pose, attitude=tol.pose)}
        else:
            known = phase_labels()
            fails.append(f"{name}: an unknown path phase (expected {', '.join(known[:-1])} or {known[-1]})")
            continue
        v = verify(arm, sub, at_rest="end" if n == 0 and moving_start else True, period=period, sampled_jerk=sampled_jerk, **kw)
        fails.extend(f"{name}: {f}" for f in v.failures)
        _merge(fig, {k: x for k, x in v.figures.items() if x is not None and k not in ("duration", "samples")})
    if phase_promise(names[-1]) not in ENDS_ON_GOAL:
        fails.append(f"the path ends with {names[-1]}, not with a move to the goal")
    return fails, fig


def _already_there(arm: Kinematics, tr: JointTrajectory, goal: np.ndarray, tol: VerifyTolerances) -> tuple[list[str], dict[str, float]]:
    """No path samples: right only if the arm came to rest on the goal pose before any path (a
    seizure at the very end of the nominal motion, on its goal)."""
    dp, dr = (float(x) for x in pose_error(arm.fk(tr.q[-1]), goal))
    rest, fig = sc.at_rest(arm, {"qd": tr.qd, "qdd": tr.qdd}, len(tr) - 1, tol.limit_rel, "end")
    if dp > tol.pose or dr > tol.pose or rest:
        return ["the plan has no fault-tolerant path (and its last sample is not at rest on the goal)"], fig
    return [], {**fig, "goal_position_error": dp, "goal_orientation_error": dr, "path_deviation": 0.0, "attitude_deviation": 0.0}


# ------------------------------------------------------------------------------------ problem level
@dataclass(frozen=True, eq=False)
class PlanRecord:
    """What a plan claims, the input of :func:`verify_plan`: the ``trajectory`` with its phase
    labels, the grasp it chose (``gamma`` [rad], ``slide`` [m], ``tilt`` (t1, t2) [rad]), the path
    ``strategy``, the seizure time ``t_fail`` [s] (None for a joint already locked) and the
    ``locked_angle`` [rad] it held the failed joint at, and the ``joint_names`` its columns carry
    (when read from files: they must be the problem arm's); ``sampled_jerk`` False when the
    trajectory's jerk is not the plan's but rebuilt from its accelerations (a ROS message carries
    none): then the jerk is judged by the differences of q̈ alone (see :func:`verify`), exactly
    the check the plan's own acceptance made of them. Validated on construction."""

    trajectory: JointTrajectory
    gamma: float
    slide: float
    tilt: tuple[float, float]
    strategy: str
    t_fail: float | None
    locked_angle: float
    joint_names: tuple[str, ...] | None = None
    sampled_jerk: bool = True

    def __post_init__(self) -> None:
        tr = self.trajectory
        if not isinstance(tr, JointTrajectory):
            raise InputError(f"trajectory: expected a planner.trajectory.JointTrajectory, got {type(tr).__name__}")
        t = check_array(tr.t, "trajectory.t", ())
        if t.ndim != 1 or len(t) < 1:
            raise InputError(f"trajectory.t: expected shape (K,) with K >= 1, got {t.shape}")
        arrays = {k: check_joints(getattr(tr, k), f"trajectory.{k}") for k in ("q", "qd", "qdd", "qddd")}
        for k, a in arrays.items():
            if a.shape != (len(t), 6):
                raise InputError(f"trajectory.{k}: expected shape ({len(t)}, 6), got {a.shape}")
        ph = np.asarray(tr.phase)
        if ph.shape != t.shape or not all(isinstance(x, (str, np.str_)) for x in ph.tolist()):
            raise InputError(f"trajectory.phase: expected one label (a string) per sample, got {echo(tr.phase)}")
        object.__setattr__(self, "trajectory", replace(tr, t=t, phase=ph.astype(str), q=arrays["q"], qd=arrays["qd"],
                                                              qdd=arrays["qdd"], qddd=arrays["qddd"]))
        for name in ("gamma", "slide", "locked_angle"):
            object.__setattr__(self, name, check_scalar(getattr(self, name), name))
        tilt = check_array(self.tilt, "tilt", (2,), allow_batch=False)
        object.__setattr__(self, "tilt", (float(tilt[0]), float(tilt[1])))
        if self.t_fail is not None:
            object.__setattr__(self, "t_fail", check_scalar(self.t_fail, "t_fail", nonneg=True))
        if self.joint_names is not None and (not isinstance(self.joint_names, (tuple, list)) or len(self.joint_names) != 6
                                             or not all(isinstance(n, str) for n in self.joint_names)):
            raise InputError(f"joint_names: expected the 6 joint names the trajectory's columns carry, got {echo(self.joint_names)}")
        if self.joint_names is not None:
            object.__setattr__(self, "joint_names", tuple(self.joint_names))
        if not isinstance(self.strategy, str) or not self.strategy:
            raise InputError(f"strategy: expected the path strategy's name, got {echo(self.strategy)}")
        if not isinstance(self.sampled_jerk, bool):
            raise InputError(f"sampled_jerk: expected true or false, got {echo(self.sampled_jerk)}")


class _HasRecord(Protocol):
    @property
    def record(self) -> PlanRecord | None: ...


def clearance_samples(traj: JointTrajectory) -> np.ndarray:
    """The one sampling rule for clearance, shared by planning and verification: every sample of
    the motion ftplan plans — the stop and the fault-tolerant path, every sample not labelled
    nominal — as indices ``(n,)``. (The nominal motion is the problem's own: checked apart, a
    warning or, with ``[planner] nominal_clearance = "reject"``, a failure.)"""
    ph = np.asarray(traj.phase)
    if len(ph) != len(traj.t):
        return np.arange(len(traj.t))
    return np.flatnonzero(ph != "nominal")


def _path_samples(traj: JointTrajectory) -> np.ndarray:
    """The fault-tolerant path's samples (neither nominal nor stop), as indices ``(n,)``."""
    ph = np.asarray(traj.phase)
    if len(ph) != len(traj.t):
        return np.arange(len(traj.t))
    return np.flatnonzero(~np.isin(ph, PHASES))


def verify_plan(problem: "Problem", plan: "PlanRecord | _HasRecord", *, scene: Any = None,
                grasped_scene: Any = None) -> Verification:
    """Verify a plan (a :class:`PlanRecord`, or anything with a ``record``, such as a
    :class:`planner.result.PlanResult`) against ``problem``; see the module docstring. ``scene``:
    a :class:`robot.collision.clearance.ArmScene` to measure clearance in, ``grasped_scene`` the
    same with the grasped feature counted (default: built here from the problem,
    :func:`planner.problem.scenes.arm_scene`)."""

    if not isinstance(problem, Problem):
        raise InputError(f"problem: expected a planner.Problem, got {type(problem).__name__}")
    rec = plan if isinstance(plan, PlanRecord) else getattr(plan, "record", plan)
    if rec is None:
        return Verification(False, ("the plan has no trajectory to verify",), _figures({}))
    if not isinstance(rec, PlanRecord):
        raise InputError(f"plan: expected a planner.verify.PlanRecord or a PlanResult, got {type(plan).__name__}")
    with np.errstate(all="ignore"):  # a bad plan's NaN fails a check below; it must not print warnings
        return _verify_plan(problem, rec, scene, grasped_scene)


def _verify_plan(problem: "Problem", rec: PlanRecord, scene: Any, grasped_scene: Any) -> Verification:
    tr, env, opts = rec.trajectory, problem.envelope, problem.planner
    fig: dict[str, float] = {"duration": float(tr.t[-1] - tr.t[0]), "samples": float(len(tr))}
    if not all(np.all(np.isfinite(x)) for x in (tr.t, tr.q, tr.qd, tr.qdd, tr.qddd)):
        return Verification(False, ("samples contain NaN or inf",), _figures(fig))
    fails: list[str] = []
    if not env.contains(rec.gamma, rec.slide, rec.tilt):
        fails.append("the recorded grasp lies outside the problem's envelope")
    if rec.joint_names is not None and rec.joint_names != tuple(problem.arm.joint_names):
        fails.append(f"the trajectory's joints are named {list(rec.joint_names)}, the problem's arm's "
                     f"{list(problem.arm.joint_names)} (a controller maps them by name)")
    if rec.strategy not in opts.paths:
        fails.append(f"the plan's path strategy {rec.strategy!r} is not one the problem allows ({', '.join(opts.paths)})")
    fails += _phases_of(rec)
    goal = grasp_pose(problem, rec.gamma, rec.slide, rec.tilt)  # re-derived, not read from the plan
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
    warnings: list[str] = []
    pair = measured = None
    if problem.geometry is not None or problem.robot_geometry is not None:
        f, warnings, (pair, measured) = _clearance(problem, tr, fig, scene, grasped_scene)
        fails += f
    rep = torque_report(problem, tr, rec.t_fail)
    if rep is not None:
        fails += torque_failures(rep, np.asarray(tr.t, float))
        fig.update(torque_utilization=rep.utilization, brake_utilization=rep.brake_utilization,
                   brake_torque_peak=rep.brake_peak, brake_holding_torque=rep.holding)
    return Verification(not fails, tuple(fails), _figures(fig), tuple(warnings), pair, measured, rep)


def _phases_of(rec: PlanRecord) -> list[str]:
    """The path's phase sequence must be one its strategy produces, as its
    :class:`planner.core.strategy.StrategySpec` says (a relabelled line would escape the
    straight-line check)."""
    ph = [str(x) for x in np.asarray(rec.trajectory.phase) if x not in PHASES]
    seq = tuple(dict.fromkeys(ph))
    spec = find_spec(rec.strategy)
    allowed = () if spec is None else spec.sequences
    if not seq or seq in allowed:
        return []
    want = " or ".join("[" + ", ".join(a) + "]" for a in allowed) or "none (an unknown strategy)"
    return [f"the path's phases [{', '.join(seq)}] are not what the {rec.strategy} strategy makes ({want})"]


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
    if qd0 is not None and moving and np.abs(tr.qd[0] - qd0).max() > START_VELOCITY_TOL * max(1.0, float(np.linalg.norm(qd0))):
        fails.append("the trajectory does not start with the problem's start velocity")
    if np.abs(tr.q[0] - problem.start_q).max() > 1e-12:
        fails.append("the trajectory does not start at the problem's start configuration")
    f2, fig = _path(arm, tr, 0, goal, tol, f.joint, angle, moving, problem.planner.period, rec.sampled_jerk)
    return fails + f2, fig


#: The start velocity must be the problem's to this fraction of its norm (1 rad/s at least): the
#: timing projects it onto the path, accepting a miss up to this much.
START_VELOCITY_TOL = 1e-6


def _during_motion(problem: "Problem", rec: PlanRecord, goal: np.ndarray,
                   tol: VerifyTolerances) -> tuple[list[str], dict[str, float]]:
    """The samples before the path are the problem's nominal motion and stop, labelled as such,
    re-derived here (:mod:`planner.verify_reference`); then each piece and the path are checked."""
    arm, f, tr = problem.arm, problem.failure, rec.trajectory
    if rec.t_fail is None:
        return ["the plan is for a joint already locked, the problem for a failure during motion"], {}
    ref = prefix(problem)
    if ref.error:
        return [ref.error], {}
    fails: list[str] = []
    if abs(rec.t_fail - ref.t_fail) > 1e-9:
        fails.append(f"the joint seizes at t = {rec.t_fail:.6f} s in the plan, at {ref.t_fail:.6f} s in the problem")
    if rec.locked_angle != ref.angle:
        fails.append(f"joint {f.joint} is held at {math.degrees(rec.locked_angle):.6f}°, not the seizure angle "
                     f"{math.degrees(ref.angle):.6f}°")
    fails += _labels(tr, ref)
    fig: dict[str, float] = {}
    f1, dev = _against_reference(tr, ref)
    fails += f1
    fig["nominal_deviation"] = dev
    f2, g = _prefix(arm, tr, f.joint, ref.angle, ref.t_fail, tol, problem.planner.period, rec.sampled_jerk)
    _merge(fig, g)
    k0 = int(np.searchsorted(tr.t, ref.t_path - 1e-9 * problem.planner.period))
    f3, g = _path(arm, tr, min(k0, len(tr) - 1), goal, tol, f.joint, ref.angle, False, problem.planner.period,
                  rec.sampled_jerk)
    _merge(fig, g)
    return fails + f2 + f3, fig


def _labels(tr: JointTrajectory, ref: Prefix) -> list[str]:
    """Nominal strictly before the seizure, stop from it to the first grid time at rest, the path after."""
    t, ph = np.asarray(tr.t), np.asarray(tr.phase)
    eps = 1e-9 * max(1e-3, float(np.median(np.diff(t))) if len(t) > 1 else 1e-3)
    want = np.where(t < ref.t_fail - 1e-12, "nominal", np.where(t <= ref.t_path + eps, "stop", ""))
    bad = np.flatnonzero((want != "") & (ph != want) | (want == "") & np.isin(ph, PHASES))
    if len(bad):
        k = int(bad[0])
        expected = want[k] or "a path phase"
        return [f"sample {k} (t = {t[k]:.4f} s) is labelled '{ph[k]}', but the problem's motion there is {expected} "
                f"(seizure at {ref.t_fail:.4f} s, rest at {ref.t_rest:.4f} s)"]
    if t[-1] < ref.t_path - eps:
        return [f"the trajectory ends at {t[-1]:.4f} s, before the healthy joints come to rest ({ref.t_rest:.4f} s)"]
    return []


def _against_reference(tr: JointTrajectory, ref: Prefix) -> tuple[list[str], float]:
    """q, qd, qdd of every nominal and stop sample against the problem's own motion (to 1e-9)."""
    idx = np.flatnonzero(np.isin(np.asarray(tr.phase), PHASES))
    worst, where = 0.0, -1
    for k in idx:
        q, qd, qdd = ref.state(float(tr.t[k]))
        if tr.t[k] >= ref.t_fail - 1e-12 and tr.phase[k] == "stop":
            qd[ref.joint - 1] = qdd[ref.joint - 1] = 0.0
        miss = max(float(np.abs(q - tr.q[k]).max()), float(np.abs(qd - tr.qd[k]).max()), float(np.abs(qdd - tr.qdd[k]).max()))
        if miss > worst:
            worst, where = miss, int(k)
    if worst > 1e-9:
        return [f"sample {where} (t = {tr.t[where]:.4f} s, {tr.phase[where]}) leaves the problem's nominal motion and stop by "
                f"{worst:.3g} (rad, rad/s, rad/s²)"], worst
    return [], worst


def _lower_bound(problem: "Problem", rec: PlanRecord, fig: dict[str, float]) -> list[str]:
    """The path cannot be faster than its slowest joint alone, moved rest to rest (from the
    start velocity, if any) by a time-optimal jerk-limited profile (Ruckig, one joint at a time)."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    tr, arm = rec.trajectory, problem.arm
    path = _path_samples(tr)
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


def _clearance(problem: "Problem", tr: JointTrajectory, fig: dict[str, float],
               scene: Any, grasped_scene: Any = None) -> tuple[list[str], list[str], tuple[str | None, str | None]]:
    """Whole-arm clearance [m] (:mod:`planner.verify.clearance`): at every sample of the stop and
    the path and, certified, between them (the criterion); over the nominal motion before the
    seizure (the problem's own, not planned here) a warning, or a failure with ``[planner]
    nominal_clearance = "reject"``. Also the pairs where the certified clearance is least and where
    the measured one is."""
    from planner.problem.scenes import arm_scene  # python-fcl: only for a problem with geometry

    from .clearance import swept_clearance

    scene = arm_scene(problem) if scene is None else scene
    need = problem.clearance.min_clearance
    idx = clearance_samples(tr)
    fails: list[str] = []
    warnings = _nominal_clearance(problem, tr, need, scene)
    if warnings and problem.planner.nominal_clearance == "reject":
        fails, warnings = [w.replace(_NOT_PLANNED, _REJECTED) for w in warnings], []
    if not len(idx):
        return fails, warnings, (None, None)
    rep = swept_clearance(problem, tr, idx, need, scene)
    fig.update(clearance_samples=float(len(idx)), clearance_swept_refined=float(rep.refined),
               clearance_measured_min=rep.measured_min, clearance_measured_time=rep.measured_time)
    f, pair = _judge(rep, need, fig, tr=tr)
    fails += f
    f, feature_pair = _transfer_clear_of_the_feature(problem, tr, need, fig, grasped_scene)
    fails += f
    return fails, warnings, (feature_pair or pair, rep.measured_pair or None)


def prefix_clearance(problem: "Problem", prefix: JointTrajectory | None, scene: Any) -> str:
    """Why the motion before the path (``prefix``: the nominal motion and the stop, phase-labelled)
    fails what the acceptance would find, or "": the stop's clearance (samples and, certified, the
    motion between them), and the nominal motion's with ``[planner] nominal_clearance =
    "reject"``. The same for every grasp candidate, so planning checks it once, before any path."""
    if scene is None or prefix is None or not len(prefix) or len(prefix.phase) != len(prefix.t):
        return ""
    from .clearance import swept_clearance

    need = problem.clearance.min_clearance
    if problem.planner.nominal_clearance == "reject":
        bad = _nominal_clearance(problem, prefix, need, scene)
        if bad:
            return bad[0].replace(_NOT_PLANNED, _REJECTED)
    idx = np.flatnonzero(np.asarray(prefix.phase) == "stop")
    if not len(idx):
        return ""
    fails, _ = _judge(swept_clearance(problem, prefix, idx, need, scene), need, {}, tr=prefix)
    return fails[0] if fails else ""


_NOT_PLANNED = ": that motion is not planned here"
_REJECTED = ": the problem's own motion, refused by [planner] nominal_clearance = \"reject\""


def _nominal_clearance(problem: "Problem", tr: JointTrajectory, need: float, scene: Any) -> list[str]:
    """The nominal motion's clearance (its samples and, certified, the motion between them; the
    interval across the seizure by the speed bound alone): what it lacks, as a warning."""
    from .clearance import swept_clearance

    nom = np.flatnonzero(np.asarray(tr.phase) == "nominal")
    if not len(nom):
        return []
    last = int(nom[-1])
    idx = np.r_[nom, last + 1] if last + 1 < len(tr) else nom
    rep = swept_clearance(problem, tr, idx, need, scene, coarse=frozenset({last}))
    why = _verdict(rep, need)
    return [] if why is None else [f"before the path, during the nominal, {why[0]}{_NOT_PLANNED}{why[1]}"]


def _verdict(rep: Any, need: float) -> tuple[str, str] | None:
    """What a :class:`planner.verify.clearance.SweptReport` lacks against ``need`` [m], worst first:
    a sample too close, a distance measured between samples too close (on the interpolated motion),
    or an interval neither proved clear nor found short; None when it is clear. Only a measured
    distance at a time is said to penetrate or come within; a bound never is. (what, a hint)"""
    mm = f"(min_clearance {need * 1e3:.2f} mm)"
    if not rep.sample_min >= need:
        return f"{rep.sample_pair} {closeness(rep.sample_min, need)} at t = {rep.sample_time:.3f} s {mm}", self_hint(rep.sample_pair)
    if rep.shortfall is not None:
        d, t, pair = rep.shortfall
        return (f"{pair} {closeness(d, need)} between the samples, at t = {t:.3f} s on the motion interpolated between them "
                f"{mm}", self_hint(pair))
    if rep.unproved is not None:
        t1, t2, low, stray = rep.unproved
        more = f" (and {rep.n_unproved - 1} more intervals)" if rep.n_unproved > 1 else ""
        why = ("" if not math.isfinite(stray) else f": between samples a motion within the jerk limits may stray "
               f"{stray * 1e3:.3g} mm from the samples' interpolation there")
        return (f"the clearance is not proved between t = {t1:.4f} and {t2:.4f} s{more} {mm}: its certified bound there is "
                f"{low * 1e3:.1f} mm, the closest measured {rep.measured_min * 1e3:.1f} mm at t = {rep.measured_time:.3f} s "
                f"({rep.measured_pair}){why} (a shorter [planner] period or lower jerk limits decide it)", "")
    return None


def _judge(rep: Any, need: float, fig: dict[str, float], during: str = "",
           tr: JointTrajectory | None = None) -> tuple[list[str], str | None]:
    """Fold one :class:`planner.verify.clearance.SweptReport` into the clearance figures (keeping the
    least) and judge it against ``need`` [m]: (the failure, if any; the pair where the clearance is
    least, None when an earlier report's is less). With ``tr``, a failure in the stop says so."""
    if rep.sample_min < fig.get("clearance_sample_min", math.inf):
        fig["clearance_sample_min"] = rep.sample_min
    at_sample = rep.sample_min <= rep.swept_min
    pair = None
    if min(rep.sample_min, rep.swept_min) < fig.get("clearance_min", math.inf):
        fig.update(clearance_min=min(rep.sample_min, rep.swept_min), clearance_min_time=rep.sample_time if at_sample else rep.swept_time)
        pair = rep.sample_pair if at_sample else rep.swept_pair
    if rep.measured_min < fig.get("clearance_measured_min", math.inf):
        fig.update(clearance_measured_min=rep.measured_min, clearance_measured_time=rep.measured_time)
    why = _verdict(rep, need)
    if why is None:
        return [], pair
    if tr is not None and not during:
        t = rep.sample_time if not rep.sample_min >= need else rep.shortfall[1] if rep.shortfall else rep.unproved[0]
        k = min(int(np.searchsorted(tr.t, t - 1e-9)), len(tr) - 1)
        during = "during the stop, " if str(tr.phase[k]) == "stop" else ""
    return [during + why[0] + why[1]], pair


def _transfer_clear_of_the_feature(problem: "Problem", tr: JointTrajectory, need: float, fig: dict[str, float],
                                   full: Any = None) -> tuple[list[str], str | None]:
    """A joint move that is not the path's last phase (an approach plan's transfer) ends away from
    the grasped feature, at the pre-grasp: there the feature counts like any other body (only the
    last phase, e.g. the approach line, may close on it) — unless the arm starts on it (a seizure
    during the final approach), when the move cannot keep clear of it. Updates the clearance
    figures where it is the least; returns the failures and, when the least clearance is here, its
    pair. ``full``: the scene with the feature counted (default: built here)."""
    from planner.problem.scenes import arm_scene  # python-fcl: only for a problem with geometry

    from .clearance import swept_clearance

    ph = np.asarray(tr.phase)
    g = problem.geometry
    names = list(dict.fromkeys(str(x) for x in ph if x not in PHASES))
    away = [n for n in names[:-1] if phase_promise(n) is Promise.JOINT_MOVE]
    idx = np.flatnonzero(np.isin(ph, away))
    if g is None or not g.exclude or not len(idx):
        return [], None
    full = arm_scene(problem, grasped=True) if full is None else full
    first = max(int(idx[0]) - 1, 0)
    if not float(full.clearance(tr.q[first][None]).distance[0]) >= need:
        return [], None  # the arm starts on the feature
    return _judge(swept_clearance(problem, tr, idx, need, full), need, fig, f"during the {away[0]} to the pre-grasp, ")
