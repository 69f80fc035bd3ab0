"""Verification of sampled joint motion against an arm and a task, from the samples and the
arm's forward kinematics alone (:func:`verify`); :mod:`planner.verify` builds the plan-level
acceptance on it. Figures have fixed names (:data:`FIGURES`); one that does not apply is None."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planner.core.status import Stage, Status
from planner.core.trajectory import JointTrajectory
from planner.verify import checks as sc
from robot import Kinematics
from robot.model.spatial import pose_error, rotation_angle

#: Every figure a :class:`Verification` reports (None where it does not apply).
FIGURES = (
    "duration", "samples", "period", "position_margin_min",
    "velocity_utilization", "acceleration_utilization", "jerk_utilization",
    "velocity_utilization_fd", "acceleration_utilization_fd", "jerk_utilization_fd",
    "velocity_consistency", "acceleration_consistency", "jerk_consistency", "locked_joint_motion", "rest_at_end",
    "path_deviation", "attitude_deviation", "start_position_error", "start_orientation_error",
    "goal_position_error", "goal_orientation_error", "position_jump", "velocity_jump", "acceleration_jump",
    "nominal_deviation", "duration_lower_bound", "clearance_min", "clearance_min_time", "clearance_samples",
    "clearance_swept_refined", "clearance_sample_min", "clearance_measured_min", "clearance_measured_time",
    "torque_utilization", "brake_utilization", "brake_torque_peak", "brake_holding_torque",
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
    limit); ``warnings`` what the plan does that it could not avoid and a user should know (such as
    clearance lost during the motion before the path); ``clearance_pair`` the pair of bodies where
    the certified clearance is least ("link4 ↔ obstacle:panel"; None without geometry), ``measured_pair``
    the pair of the least distance measured (at a sample or on the motion interpolated between samples);
    ``torques`` the verifier's own :class:`planner.verify.torques.TorqueReport` (None without dynamics).
    As a stage result: ``success`` = ``ok``, ``stage`` acceptance, ``reason``."""

    ok: bool
    failures: tuple[str, ...]
    figures: dict[str, float | None] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    clearance_pair: str | None = None
    measured_pair: str | None = None
    torques: Any = None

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
        return {"ok": self.ok, "failures": list(self.failures), "warnings": list(self.warnings), "figures": dict(self.figures),
                "clearance_pair": self.clearance_pair, "clearance_measured_pair": self.measured_pair,
                "dynamics": None if self.torques is None else self.torques.to_dict()}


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
    period: float | None = None, sampled_jerk: bool = True,
) -> Verification:
    """Check ``traj`` against ``arm``'s limits and a task. ``line`` = (start point, end point) [m]
    of the straight line the tool must follow (within ``tol.path_deviation``; with
    ``tol.attitude`` its attitude must stay that close to the slerp from the first sample's to
    ``goal_pose``'s); ``start_pose`` / ``goal_pose`` (4, 4) must be reached at the first / last
    sample. ``at_rest``: True (both ends), ``"end"`` (the last sample only) or False. ``period``
    [s]: the grid the samples must lie on (default: their own step). ``sampled_jerk`` False: the
    samples carry no jerk (a ROS message), ``traj.qddd`` is not the motion's and is not judged; the
    jerk is held to its limit by the differences of q̈ alone (:func:`planner.verify.checks.limits`),
    its figures ``jerk_utilization`` and ``jerk_consistency`` are None."""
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
    checks = [sc.grid(t, period), sc.limits(arm, q, d, dt, tol.limit_rel, sampled_jerk),
              sc.consistency(arm, q, d, dt, consist, sampled_jerk)]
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
    fails += _forward(P, t, a, c, tol)
    if goal_pose is not None:
        R0, R1 = P[0, :3, :3], np.asarray(goal_pose, float)[:3, :3]
        if float(np.linalg.norm(c - a)) > 1e-9:  # the position says how far along the line each sample is
            att = rotation_angle(P[:, :3, :3], sc.slerp(R0, R1, u))
        elif float(rotation_angle(R0, R1)) < 1e-12:  # standing still
            att = rotation_angle(P[:, :3, :3], R0[None])
        else:  # a turn in place: the angle to the nearest attitude on the slerp's geodesic
            ref = sc.slerp(R0, R1, np.linspace(0.0, 1.0, 2001))
            att = np.array([float(rotation_angle(Ri[None], ref).min()) for Ri in P[:, :3, :3]])
        fig["attitude_deviation"] = float(att.max())
        if tol.attitude is not None and att.max() > tol.attitude:
            k = int(np.argmax(att))
            fails.append(f"the tool turns {math.degrees(att[k]):.3f}° off the slerped attitude at t = {t[k]:.3f} s "
                         f"(allowed {math.degrees(tol.attitude):.3g}°)")
    return fails, fig


def _forward(P: np.ndarray, t: np.ndarray, a: np.ndarray, c: np.ndarray, tol: VerifyTolerances) -> list[str]:
    """The tool only moves forward: along the line from ``a`` to ``c`` it never goes back by more
    than twice the allowed deviation; on a turn in place it never turns back by more than the
    allowed attitude deviation (a plan that goes there, back and there again is not the line)."""
    L = float(np.linalg.norm(c - a))
    if L > 1e-9:
        prog, allowed, unit = (P[:, :3, 3] - a) @ (c - a) / L, 2.0 * tol.path_deviation, ("mm", 1e3)
    else:
        prog = rotation_angle(P[:1, :3, :3], P[:, :3, :3])
        allowed, unit = (tol.attitude if tol.attitude is not None else tol.pose), ("°", 180.0 / math.pi)
    back = np.maximum.accumulate(prog) - prog
    if back.max() <= allowed + 1e-12:
        return []
    k = int(np.argmax(back))
    return [f"the tool goes back along its path by {back[k] * unit[1]:.4g} {unit[0]} at t = {t[k]:.3f} s (it must only move "
            "forward)"]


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


