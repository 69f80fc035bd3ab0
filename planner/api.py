"""The mission planner's entry points: :func:`plan` a :class:`~planner.problem.Problem` end to end,
:func:`sweep_problem` its fault-tolerance angle and :func:`workspace_problem` its workspaces.

``plan`` runs, in order: the failure (a joint already locked, or seizing during the nominal motion
and the others stopping: :mod:`planner.failure`), the grasp choice in the envelope
(:func:`planner.grasp.choose_grasp`, with FCL clearance when the problem has geometry), the
straight line for the locked arm and its jerk-limited timing (:func:`planner.motion.plan_line`),
then the independent checks: :func:`planner.verify.verify` (or :func:`~planner.verify.verify_joined`
for a failure during motion) and, with geometry, the clearance at every line waypoint. Infeasible
is a result (``success=False`` with the reason); bad input raises :class:`~planner.problem.ProblemError`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from robot import Branch
from robot.errors import InputError

from .grasp import GraspResult, choose_grasp, grasp_geometry
from .motion import MotionResult, line_to_grasp, plan_after_failure
from .problem import Problem, ProblemError
from .trajectory import JointTrajectory
from .verify import Verification, VerifyTolerances

Progress = Callable[[str], None]


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Everything :func:`plan` decided and measured. ``status``: ``"ok"`` or ``"infeasible"``;
    ``stage`` where it stopped (``"failure"``, ``"grasp"``, ``"line"``, ``"timing"``, ``"verify"``,
    ``"clearance"`` or ``"done"``). ``trajectory`` (None unless ``success``) is the whole motion
    (nominal, stop and line for a failure during motion); ``segments`` their [t0, t1] [s].
    ``gamma`` [rad], ``branch`` and ``goal_q (6,)`` [rad] describe the chosen grasp ``goal_pose``.
    ``timings`` [s] per stage."""

    success: bool
    status: str
    stage: str
    reason: str
    problem: Problem
    trajectory: JointTrajectory | None = None
    gamma: float | None = None
    branch: Branch | None = None
    goal_q: np.ndarray | None = None
    goal_pose: np.ndarray | None = None
    locked_angle: float | None = None
    grasp: GraspResult | None = None
    motion: MotionResult | None = None
    stop: Any = None
    verification: Verification | None = None
    clearance: dict[str, float] | None = None
    segments: dict[str, tuple[float, float]] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def report(self) -> dict[str, Any]:
        """The verification figures, the timing's lower bounds, the line's attitude deviation."""
        out: dict[str, Any] = {}
        if self.verification is not None:
            out.update(self.verification.figures)
        m = self.motion
        if m is not None and m.timing is not None and m.timing.success:
            tm = m.timing
            out.update(line_duration=tm.duration, toppra_duration=tm.toppra_duration, ruckig_p2p_duration=tm.ruckig_p2p_duration,
                       lower_bound=tm.lower_bound, ratio=tm.ratio, scheme=tm.scheme)
        if m is not None:
            out.update(attitude_deviation_deg=math.degrees(m.line.attitude_deviation), waypoints=len(m.line.q))
        if self.clearance is not None:
            out.update({f"clearance_{k}": v for k, v in self.clearance.items()})
        return out

    def summary(self) -> str:
        """A few lines for a person: what failed, what was chosen and why, duration, margins."""
        p = self.problem
        f = p.failure
        lines = [f"{p.name}: joint {f.joint} " + (
            f"locked at {math.degrees(f.angle):.4f}°" if f.mode == "locked" and f.angle is not None else
            f"seizes at {math.degrees(f.angle):.4f}° during the nominal motion" if f.mode == "at_angle" and f.angle is not None else
            f"seizes {f.time:.3f} s into the nominal motion")]
        if self.stop is not None and getattr(self.stop, "success", False):
            lines.append(f"  failure : {self.stop.reason}")
        if not self.success:
            lines.append(f"  INFEASIBLE at the {self.stage} stage: {self.reason}")
            return "\n".join(lines)
        g = self.grasp
        assert g is not None and g.winner is not None and self.trajectory is not None
        lines.append(f"  grasp   : {g.reason}")
        r = self.report
        m = self.motion
        lines.append(f"  motion  : {self.trajectory.duration:.3f} s in all; the line {r['line_duration']:.3f} s = "
                     f"{r['ratio']:.3f} x the lower bound {r['lower_bound']:.3f} s ({r['waypoints']} waypoints, "
                     f"attitude within {r['attitude_deviation_deg']:.3f}° of the slerp)")
        if m is not None and m.trajopt is not None:
            lines.append(f"  optimize: {m.trajopt.reason}")
        v = self.verification
        assert v is not None
        fig = v.figures
        dev = fig.get("path_deviation", fig.get("line_path_deviation", math.nan))
        err = fig.get("goal_position_error", fig.get("line_goal_position_error", math.nan))
        util = max(fig.get(k, 0.0) for k in fig if k.endswith("_utilization"))
        lines.append(f"  verified: locked joint exact, limits hold (peak {util * 100:.1f}% of a limit), tool within "
                     f"{dev * 1e6:.2g} µm of the line, goal reached to {err:.1e} m")
        if self.clearance is not None:
            lines.append(f"  clearance: min {self.clearance['min'] * 1e3:.1f} mm along the line "
                         f"(required {p.envelope.min_clearance * 1e3:.1f} mm)")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (strict JSON: non-finite numbers become null): the problem echo, the choice
        and its candidates, verification, timings."""
        g = self.grasp
        out: dict[str, Any] = {
            "success": self.success, "status": self.status, "stage": self.stage, "reason": self.reason,
            "problem": self.problem.to_dict(),
            "locked_joint": self.problem.joint,
            "locked_angle_rad": self.locked_angle,
            "gamma_rad": self.gamma, "gamma_deg": None if self.gamma is None else math.degrees(self.gamma),
            "branch": None if self.branch is None else str(self.branch),
            "goal_q_rad": None if self.goal_q is None else self.goal_q.tolist(),
            "goal_pose": None if self.goal_pose is None else self.goal_pose.tolist(),
            "choice": None if g is None or g.winner is None else {
                "gamma_rad": g.winner.gamma, "slide_m": g.winner.slide, "tilt_rad": list(g.winner.tilt)},
            "segments": {k: list(v) for k, v in self.segments.items()},
            "timings_s": dict(self.timings),
            "report": _plain(self.report),
            "verification": None if self.verification is None else self.verification.to_dict(),
            "clearance_m": self.clearance,
        }
        if g is not None:
            out["grasp"] = {"reason": g.reason, "status": g.status, "diagnostics": _plain(g.diagnostics),
                            "candidates": [_candidate(c) for c in g.candidates]}
        m = self.motion
        if m is not None:
            out["line"] = {"reason": m.line.reason, "waypoints": len(m.line.q), "branch": str(m.line.branch),
                           "start_point_m": m.line.line[0, :3, 3].tolist(), "end_point_m": m.line.line[-1, :3, 3].tolist(),
                           "attitude_deviation_rad": m.line.attitude_deviation, "gamma_rad": m.line.gamma.tolist()}
            if m.timing is not None:
                out["timing"] = _plain(m.timing.to_dict())
            if m.trajopt is not None:
                out["optimization"] = _plain(m.trajopt.to_dict())
        if self.stop is not None and getattr(self.stop, "success", False):
            s = self.stop
            out["failure"] = {"reason": s.reason, "t_fail_s": s.t_fail, "q_fail_rad": s.q_fail.tolist(),
                              "qd_fail_rad_s": s.qd_fail.tolist(), "q_stopped_rad": s.q_stopped.tolist()}
        return _plain(out)  # JSON-safe throughout: a NaN or inf figure (e.g. no bound measured) becomes null


def _candidate(c: Any) -> dict[str, Any]:
    return {"gamma_deg": math.degrees(c.gamma), "slide_m": c.slide, "tilt_rad": list(c.tilt), "branch": str(c.branch),
            "q_rad": c.q.tolist(), "objective": c.objective, "terms": dict(c.terms), "manipulability": c.manipulability,
            "clearance_m": c.clearance, "feasible": c.feasible, "rejected": c.rejected, "active": list(c.active),
            "nlp_status": c.nlp_status}


def _plain(x: Any) -> Any:
    """numpy scalars/arrays and non-finite floats -> JSON-safe values."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (str, int, bool)) or x is None:
        return x
    return str(x)


def _note(progress: Progress | None, msg: str) -> None:
    if progress is not None:
        progress(msg)


def plan(problem: Problem, *, progress: Progress | None = None) -> PlanResult:
    """Plan ``problem`` end to end (see the module docstring). ``progress(msg)`` hears each stage."""
    if not isinstance(problem, Problem):
        raise InputError(f"problem: expected a planner.Problem (load_problem(path)), got {type(problem).__name__}")
    p, arm, f = problem, problem.arm, problem.failure
    opts = p.planner
    clock: dict[str, float] = {}
    t_all = time.perf_counter()
    geometry = scene = None
    if p.geometry is not None:
        _note(progress, "building the collision geometry")
        t0 = time.perf_counter()
        try:
            scene = p.geometry.scene()
            geometry = grasp_geometry(scene)
        except InputError as exc:
            raise ProblemError(p.source, "geometry", str(exc)) from None
        clock["geometry"] = time.perf_counter() - t0
    line_opts: dict[str, Any] = dict(max_step=opts.max_step, tolerances=VerifyTolerances(path_deviation=opts.path_deviation),
                                     mode=opts.mode, line_tilt=opts.line_tilt, trajopt_weights=_trajopt_weights(opts.trajopt))
    n = None if opts.max_step is not None else opts.waypoints
    if scene is not None:  # a line whose sweep comes too close to the geometry passes to the next candidate
        measured: dict[int, tuple[dict[str, float], str | None]] = {}  # per line, so the winner is not measured twice

        def accept(m: MotionResult) -> str | None:
            measured[id(m.line)] = _line_clearance(arm, scene, m, p.envelope.min_clearance)
            return measured[id(m.line)][1]

        line_opts["accept"] = accept
    common = dict(problem=p, timings=clock)
    if f.during_motion:
        _note(progress, f"executing the nominal motion until joint {f.joint} seizes; choosing the grasp; planning the line")
        t0 = time.perf_counter()
        try:
            fr = plan_after_failure(arm, p.start_q, p.nominal_q, f.joint, at_time=f.time if f.mode == "at_time" else None,
                                    at_angle=f.angle if f.mode == "at_angle" else None, envelope=p.envelope,
                                    weights=opts.weights, geometry=geometry, n=n, period=opts.period, T_goal=p.goal.pose,
                                    **line_opts)
        except InputError as exc:
            raise ProblemError(p.source, _failure_key(p, str(exc)), str(exc)) from None
        clock["plan"] = time.perf_counter() - t0
        stop, grasp, motion, traj, ver = fr.stop, fr.grasp, fr.motion, fr.trajectory, fr.verification
        angle = stop.angle
        if not fr.success:
            stage = {"stop": "failure"}.get(fr.stage, fr.stage)
            return PlanResult(False, "infeasible", stage, fr.reason, stop=stop, grasp=grasp, motion=motion,
                              verification=ver, locked_angle=angle, **common)  # type: ignore[arg-type]
        assert traj is not None and motion is not None and motion.trajectory is not None
        t_line = float(stop.stop.t[-1])
        segments = {"nominal": (0.0, float(stop.t_fail)), "stop": (float(stop.t_fail), t_line),
                    "line": (t_line, float(traj.t[-1]))}
    else:
        stop = None
        angle = float(f.angle)  # type: ignore[arg-type]
        _note(progress, "choosing the grasp")
        t0 = time.perf_counter()
        grasp = choose_grasp(arm, p.goal.pose, f.joint, angle, envelope=p.envelope, weights=opts.weights,
                             geometry=geometry, q_ref=p.start_q)
        clock["grasp"] = time.perf_counter() - t0
        if not grasp.success or grasp.winner is None:
            return PlanResult(False, "infeasible", "grasp", grasp.reason, grasp=grasp, locked_angle=angle, **common)  # type: ignore[arg-type]
        _note(progress, "planning the line and its timing")
        t0 = time.perf_counter()
        motion, grasp = line_to_grasp(arm, f.joint, p.start_q, grasp, axis=p.envelope.axis, n=n, period=opts.period,
                                      start_qd=p.start_qd, **line_opts)
        clock["motion"] = time.perf_counter() - t0
        if not motion.success or motion.trajectory is None:
            return PlanResult(False, "infeasible", motion.stage, motion.reason, grasp=grasp, motion=motion,
                              verification=motion.verification, locked_angle=angle, **common)  # type: ignore[arg-type]
        traj, ver = motion.trajectory, motion.verification
        segments = {"line": (0.0, float(traj.t[-1]))}
    win = grasp.winner
    assert win is not None
    clearance = None
    if scene is not None:
        _note(progress, "checking clearance along the line")
        t0 = time.perf_counter()
        clearance, bad = measured.get(id(motion.line)) or _line_clearance(arm, scene, motion, p.envelope.min_clearance)
        clock["clearance"] = time.perf_counter() - t0
        if bad:
            return PlanResult(False, "infeasible", "clearance", bad, grasp=grasp, motion=motion, stop=stop, verification=ver,
                              clearance=clearance, locked_angle=angle, **common)  # type: ignore[arg-type]
    clock["total"] = time.perf_counter() - t_all
    branch = motion.line.branch  # the line keeps the start's branch; a wrist-flip twin of the grasp has the same pose
    reason = f"γ = {math.degrees(win.gamma):.4f}° on {branch}; {traj.duration:.3f} s, verified"
    return PlanResult(True, "ok", "done", reason, trajectory=traj, gamma=win.gamma, branch=branch, goal_q=traj.q[-1].copy(),
                      goal_pose=win.pose, grasp=grasp, motion=motion, stop=stop, verification=ver, clearance=clearance,
                      segments=segments, locked_angle=angle, **common)  # type: ignore[arg-type]


def _failure_key(p: Problem, msg: str) -> str:
    if msg.startswith("at_angle"):
        return "failure.angle_deg" if "angle_deg" in p.data.get("failure", {}) else "failure.angle_rad"
    if msg.startswith("at_time"):
        return "failure.time_s"
    return "failure"


def _trajopt_weights(d: Any) -> Any:
    if not d:
        return None
    from .trajopt import TrajOptWeights

    return TrajOptWeights(**dict(d))


def _line_clearance(arm: Any, scene: Any, motion: MotionResult, min_clearance: float) -> tuple[dict[str, float], str | None]:
    """FCL clearance of the gripper at every line waypoint and at the goal; the target's grasped
    features excluded. Returns figures [m] and a failure reason (or None)."""
    q = motion.line.q
    d = np.array([float(scene.clearance(arm.fk(qi)).distance) for qi in q])
    k = int(np.argmin(d))
    figs = {"min": float(d[k]), "at_goal": float(d[-1]), "min_waypoint": float(k)}
    if d[k] < min_clearance:
        return figs, (f"the gripper passes within {d[k] * 1e3:.2f} mm of the geometry at waypoint {k} of {len(q) - 1} "
                      f"(min_clearance {min_clearance * 1e3:.2f} mm)")
    return figs, None


def sweep_problem(problem: Problem, *, T: Any = None, theta: float | None = None, **kw: Any) -> Any:
    """The γ sweep (:func:`planner.sweep_gamma`) of the problem's goal pose (or ``T``, e.g. the
    chosen grasp before its γ turn) with its joint locked at its angle (``theta``, default: the
    problem's; for a failure during motion the seizure angle; ``at_time`` runs the nominal motion)."""
    from .sweep import sweep_gamma

    return sweep_gamma(problem.arm, problem.goal.pose if T is None else T, problem.joint, problem.envelope.axis,
                       theta=locked_angle(problem) if theta is None else theta, **kw)


def locked_angle(problem: Problem) -> float:
    """The angle [rad] the failed joint is held at (``at_time``: where the nominal motion has it then)."""
    f = problem.failure
    if f.angle is not None:
        return f.angle
    from .failure import nominal_motion

    traj = nominal_motion(problem.arm, problem.start_q, problem.nominal_q)
    if not 0.0 <= float(f.time) <= traj.duration:  # type: ignore[arg-type]
        raise ProblemError(problem.source, "failure.time_s", f"{f.time} s is outside the nominal motion [0, {traj.duration:.3f}] s")
    return float(traj.at_time(float(f.time))[0][f.joint - 1])  # type: ignore[arg-type]


@dataclass(frozen=True, eq=False)
class WorkspaceReport:
    """Healthy and failed workspaces (:class:`robot.workspace.Workspace`) and their volume ratio."""

    healthy: Any
    failed: Any
    ratio: float

    def to_dict(self) -> dict[str, Any]:
        return {"healthy_volume_m3": self.healthy.volume, "failed_volume_m3": self.failed.volume, "ratio": self.ratio,
                "samples": len(self.healthy.points), "voxel_m": self.healthy.voxel,
                "locked_joint": self.failed.locked_joint, "locked_angle_rad": self.failed.locked_angle}


def workspace_problem(problem: Problem, *, n: int = 200_000, voxel: float = 0.1, seed: int = 0) -> WorkspaceReport:
    """Monte-Carlo workspaces of the healthy arm and of the arm with the problem's joint locked."""
    from robot.workspace import sample_workspace

    h = sample_workspace(problem.arm, n, voxel=voxel, seed=seed)
    f = sample_workspace(problem.arm, n, locked_joint=problem.joint, locked_angle=locked_angle(problem), voxel=voxel, seed=seed)
    return WorkspaceReport(h, f, f.ratio_to(h))
