"""A plan as the 3-D page of :mod:`planner.view3d`: the arm moving along the planned trajectory,
the target and obstacles, the tool's path, the straight line it must follow and the clearance over
time.

- :func:`view_from_plan` — a problem and a trajectory -> :class:`~planner.view3d.ViewData`;
- :func:`view_of_result` — a :class:`~planner.result.PlanResult`; an infeasible one too: where
  the locked arm starts (or the motion before the path), the colliding pair, the stage's reason;
- :func:`view_of_dir` — a directory ``ftplan plan`` wrote, verified first as ``ftplan verify``
  verifies it (:func:`planner.output.written.verify_written`): a plan that fails is drawn
  "NOT verified: <why>", a verified one with the figures verification measured and its warnings.

The moving bodies are the problem's own collision bodies when it has link bodies
(``[robot.geometry]``; with a base plate drawn in frame 0 when none of them is there), else
stand-in capsules along the DH frames (:func:`~planner.view3d.arm_meshes`) plus the gripper of
``[geometry]`` if any. The clearance is the whole-arm clearance
(:meth:`robot.arm_collision.ArmScene.clearance`) measured on the samples the page keeps, and always
at the sample of least clearance. SI inside (m, rad, s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.core.strategy import find_spec
from planner.problem.scenes import arm_scene
from planner.verify.reference import grasp_pose, prefix
from robot.collision.bodies import TOOL_FRAME
from robot.collision.shapes import Body

from .view3d import ARM_COLORS, BASE_COLOR, OBSTACLE_COLOR, TARGET_COLOR, Mesh, ViewData, arm_meshes, frame_indices
from .written import Written, check_problem, plan_dir, verify_written

if TYPE_CHECKING:
    from planner.core.results import PlanResult
    from planner.core.trajectory import JointTrajectory
    from planner.problem.spec import Problem
    from robot.model.kinematics import Kinematics

__all__ = ["VIEW_NAME", "view_from_plan", "view_of_result", "view_of_dir", "view_of_written", "not_verified", "plan_dir",
           "straight_line", "headline", "check_problem", "GRIPPER_COLOR", "GRASPED_COLOR"]

#: The page's file name in a plan's output directory.
VIEW_NAME = "view.html"
#: The gripper (distinct from the links' orange) and the grasped feature of the target (the
#: target's excluded shapes: a darker green than the rest of the target).
GRIPPER_COLOR = "#6741d9"
GRASPED_COLOR = "#237a3b"
#: Clearance is measured on every sample up to this many; beyond, on every k-th and around the least.
FULL_CLEARANCE = 3000


# --------------------------------------------------------------------------------------------
# Bodies
# --------------------------------------------------------------------------------------------

def _arm(problem: "Problem", q: np.ndarray) -> tuple[tuple[Mesh, ...], np.ndarray]:
    """The moving meshes (each in its body frame) and their poses ``(N, M, 4, 4)`` over ``q (N, 6)``."""
    scene = arm_scene(problem)
    if scene is not None and problem.robot_geometry is not None:
        bodies = scene.bodies.bodies
        meshes, k = [], 0
        for b in bodies:
            if b.frame == TOOL_FRAME:
                color = GRIPPER_COLOR
            elif b.frame == 0:
                color = BASE_COLOR
            else:
                color, k = ARM_COLORS[k % len(ARM_COLORS)], k + 1
            meshes.append(Mesh.from_body(Body(b.name, b.shapes), color))
        poses = scene.bodies.poses(problem.arm, q)
        if any(b.frame == 0 for b in bodies):
            return tuple(meshes), poses
        return _with_base(problem, q, tuple(meshes), poses)
    meshes_, poses = arm_meshes(problem.arm, q)
    if scene is None:
        return meshes_, poses
    grip = [b for b in scene.bodies.bodies if b.frame == TOOL_FRAME]  # without link bodies: the gripper only
    P = scene.bodies.poses(problem.arm, q)[:, [i for i, b in enumerate(scene.bodies.bodies) if b.frame == TOOL_FRAME]]
    extra = tuple(Mesh.from_body(Body(b.name, b.shapes), GRIPPER_COLOR) for b in grip)
    return meshes_ + extra, np.concatenate([poses, P], axis=1)


def _with_base(problem: "Problem", q: np.ndarray, meshes: tuple[Mesh, ...], poses: np.ndarray) -> tuple[tuple[Mesh, ...], np.ndarray]:
    """``meshes`` and ``poses (N, M, 4, 4)`` with :func:`~planner.view3d.arm_meshes`'s base plate
    (in frame 0, drawn only: no collision body) first, sized by the largest link radius [m]."""
    radii = problem.robot_geometry.link_radius if problem.robot_geometry is not None else None
    r = float(np.max(radii)) if radii is not None and np.max(radii) > 0 else 0.05
    stand_in, P = arm_meshes(problem.arm, q, radius=r)
    return (stand_in[0], *meshes), np.concatenate([P[:, :1], poses], axis=1)


def _world(problem: "Problem") -> tuple[Mesh, ...]:
    """The static meshes (world frame): one per target shape ("target/<shape>", the grasped
    feature darker) and one per obstacle body."""
    scene = arm_scene(problem)
    if scene is None:
        return ()
    out = []
    for body in scene.world:
        if body.name == "target":
            for s in body.shapes:
                grasped = s.name in scene.exclude or (s.group != "" and s.group in scene.exclude)
                out.append(Mesh.from_body(Body(f"target/{s.name}", (s,)), GRASPED_COLOR if grasped else TARGET_COLOR))
        else:
            out.append(Mesh.from_body(body, OBSTACLE_COLOR))
    return tuple(out)


# --------------------------------------------------------------------------------------------
# Clearance, the line
# --------------------------------------------------------------------------------------------

def _clearance(scene: Any, q: np.ndarray, max_frames: int) -> tuple[np.ndarray, list[str]] | None:
    """The signed clearance ``(N,)`` [m] (NaN where not measured) and closest-pair labels of
    ``q (N, 6)``, measured on every sample the page keeps (:func:`frame_indices` around the least
    clearance) and, to find that least one, on every sample (N ≤ :data:`FULL_CLEARANCE`) or on
    every k-th and the samples around the least of those. None when no pair counts."""
    n = len(q)
    dist, labels, done = np.full(n, np.nan), [""] * n, np.zeros(n, dtype=bool)

    def measure(idx: Sequence[int] | np.ndarray) -> None:
        todo = np.asarray([i for i in np.unique(np.asarray(idx, dtype=np.int64)) if 0 <= i < n and not done[i]], dtype=np.int64)
        if not len(todo):
            return
        c = scene.clearance(q[todo])
        d = np.where(np.isfinite(c.distance), c.distance, np.nan)  # +inf: no pair counts there
        dist[todo], done[todo] = d, True
        for i, s in zip(todo.tolist(), c.labels, strict=True):
            labels[i] = s

    if n <= FULL_CLEARANCE:
        measure(np.arange(n))
    else:
        k = math.ceil(n / (FULL_CLEARANCE // 2))
        measure(np.append(np.arange(0, n, k), n - 1))
        if np.any(np.isfinite(dist)):
            i0 = int(np.nanargmin(dist))
            measure(np.arange(i0 - k, i0 + k + 1))
    while np.any(np.isfinite(dist)):  # the page keeps frame_indices(n, max_frames, (least,)): measure those
        imin = int(np.nanargmin(dist))
        measure(frame_indices(n, max_frames, (imin,)))
        if int(np.nanargmin(dist)) == imin:
            return dist, labels
    return None


def straight_line(arm: "Kinematics", trajectory: "JointTrajectory", goal: np.ndarray, phase: str | None) -> np.ndarray | None:
    """The straight segment ``(2, 3)`` [m] the tool must follow: from where the ``phase`` on the
    line starts (its strategy's :attr:`planner.core.strategy.StrategySpec.line_phase`; the tool at
    the sample before its first, as :mod:`planner.verify` measures it) to the position of
    ``goal (4, 4)``; None for a plan without such a phase (or ``phase`` None)."""
    ph = np.asarray(trajectory.phase).astype(str)
    if phase is None or len(ph) != len(trajectory):
        return None
    hits = np.flatnonzero(ph == phase)
    if not len(hits):
        return None
    k = max(int(hits[0]) - 1, 0)
    p0 = np.asarray(arm.fk(trajectory.q[k]), dtype=np.float64)[:3, 3]
    return np.stack([p0, np.asarray(goal, dtype=np.float64)[:3, 3]])


# --------------------------------------------------------------------------------------------
# Views
# --------------------------------------------------------------------------------------------

def view_from_plan(problem: "Problem", trajectory: "JointTrajectory", *, title: str, subtitle: str,
                   line: np.ndarray | None = None, max_frames: int = 400, simulation: Any = None) -> ViewData:
    """The page's data for ``trajectory`` (N samples) of ``problem``: the arm's bodies moving, the
    target and obstacles, the tool path (FK), ``line (K, 3)`` [m] if given, the clearance (when the
    problem has geometry) on the ``max_frames`` samples the page keeps, the phase labels and, with
    ``simulation`` (a :class:`planner.simulation.SimulationResult`), the tool's simulated attitude
    error at the plan's samples (linear between the simulation's; NaN outside it)."""

    q = np.asarray(trajectory.q, dtype=np.float64).reshape(-1, 6)
    moving, poses = _arm(problem, q)
    tool = np.asarray(problem.arm.fk(q), dtype=np.float64)[:, :3, 3]
    phases = tuple(str(x) for x in trajectory.phase) if len(trajectory.phase) == len(q) else None
    scene = arm_scene(problem)
    c = None if scene is None else _clearance(scene, q, max_frames)
    t = np.asarray(trajectory.t, dtype=np.float64)
    track, note = _tracking(simulation, t)
    return ViewData(title, subtitle, _world(problem), moving, poses, t, tool,
                    line=line, clearance=None if c is None else c[0], closest=None if c is None else tuple(c[1]), phases=phases,
                    tracking=track, tracking_note=note)


def _tracking(sim: Any, t: np.ndarray) -> tuple[np.ndarray | None, str | None]:
    """The simulation's tool attitude error [rad] at the times ``t`` and what was simulated."""
    if sim is None or len(sim.t) == 0:
        return None, None
    e = np.interp(t, sim.t, sim.attitude_error)
    e[(t < sim.t[0] - 1e-9) | (t > sim.t[-1] + 1e-9)] = np.nan
    s = sim.spec
    note = f"simulated: {s.scenario}, {'PD + feed-forward' if s.feedforward else 'PD only'}" + (", assumed inertias" if sim.assumed else "")
    return e, note


def headline(problem: "Problem") -> str:
    """What failed, in one line (as the plan's summary says it)."""
    f = problem.failure
    deg = "—" if f.angle is None else f"{math.degrees(f.angle):.4f}°"
    if f.mode == "locked":
        return f"{problem.name}: joint {f.joint} locked at {deg}"
    if f.mode == "at_angle":
        return f"{problem.name}: joint {f.joint} seizes at {deg} during the nominal motion"
    return f"{problem.name}: joint {f.joint} seizes {f.time:.3f} s into the nominal motion"


def _subtitle(problem: "Problem", reason: str, slide: float, certified: float | None = None,
              warnings: Sequence[str] = ()) -> str:
    """The plan's reason, the grasp's slide [m] along the free axis, the clearance required and the
    acceptance's certified minimum [m] (the chart shows the samples' clearance; between samples the
    certified bound can be lower), then each of the acceptance's ``warnings`` (e.g. a collision in
    the user's nominal motion); links drawn but not checked are said to be."""
    need = problem.clearance.min_clearance if problem.geometry is not None else 0.0
    parts = [reason] + ([f"slide {slide * 1e3:.1f} mm"] if slide else []) + ([f"clearance required ≥ {need * 1e3:.1f} mm"] if need else [])
    if certified is not None and math.isfinite(certified):
        parts.append(f"certified ≥ {certified * 1e3:.1f} mm between samples")
    parts += [f"warning: {w}" for w in warnings]
    if problem.robot_geometry is None:
        parts.append("links drawn, not checked (no [robot.geometry])")
    return " · ".join(p for p in parts if p)


#: How much of a failure or a reason a page's subtitle quotes [characters].
SAID = 300


def _said(text: str) -> str:
    return text if len(text) <= SAID else text[: SAID - 1] + "…"


def not_verified(failures: Sequence[str]) -> str:
    """The page's verdict on a plan that fails verification: "NOT verified: <the first failure>"
    (and how many more)."""
    more = f" (and {len(failures) - 1} more)" if len(failures) > 1 else ""
    return f"NOT verified: {_said(failures[0])}{more}" if failures else "NOT verified"


def _start(problem: "Problem", q_start: np.ndarray | None, before: "JointTrajectory | None") -> "JointTrajectory":
    """What an infeasible plan can show: the motion before the path (``before``, the nominal motion
    and the stop) when there is one, else the arm standing where it starts (one sample)."""
    from planner.core.trajectory import JointTrajectory

    if before is not None and len(before):
        return before
    q = problem.start_q if q_start is None else np.asarray(q_start, dtype=np.float64).reshape(6)
    q = (q if np.all(np.isfinite(q)) else problem.start_q).reshape(1, 6)
    z = np.zeros_like(q)
    return JointTrajectory(np.zeros(1), q, z, z, z, phase=np.array(["start"]))


def _prefix_of(problem: "Problem") -> "JointTrajectory | None":
    """The problem's own motion before the path (a failure during motion), re-derived
    (:func:`planner.verify.reference.prefix`) on the period's grid; None when there is none."""
    from planner.core.trajectory import JointTrajectory

    if not problem.failure.during_motion:
        return None
    ref = prefix(problem)
    if ref.error:
        return None
    h = problem.planner.period
    t = np.arange(round(ref.t_path / h) + 1) * h
    q = np.array([ref.state(float(x))[0] for x in t])
    z = np.zeros_like(q)
    return JointTrajectory(t, q, z, z, z, phase=np.where(t < ref.t_fail, "nominal", "stop").astype("<U16"))


def _infeasible(problem: "Problem", stage: str, reason: str, sweep: str, traj: "JointTrajectory") -> ViewData:
    """The page of an infeasible plan: ``traj`` (:func:`_start`), the straight line from where the
    tool is then to the nominal goal, the clearance there (the pair when the arm starts in
    collision); the stage and reason, the sweep's answer and the envelope in the subtitle."""
    lo, hi = (math.degrees(x) for x in problem.envelope.gamma_range)
    at = np.asarray(problem.arm.fk(traj.q[-1]), dtype=np.float64)[:3, 3]
    line = np.stack([at, np.asarray(problem.goal.pose, dtype=np.float64)[:3, 3]])
    parts = [f"INFEASIBLE at the {stage} stage: {_said(reason)}", sweep, f"envelope γ ∈ [{lo:.4f}°, {hi:.4f}°]",
             "drawn: " + ("the motion before the path" if len(traj) > 1 else "where the locked arm starts")
             + "; the line to the nominal goal"]
    return view_from_plan(problem, traj, title=f"{headline(problem)} — INFEASIBLE", subtitle=" · ".join(p for p in parts if p),
                          line=line)


def _sweep_said(diagnostics: Any, reason: str) -> str:
    """The grasp sweep's answer as plan.json records it (the locked angle, the nearest exact γ
    outside the envelope), unless the reason says it already."""
    if not isinstance(diagnostics, dict):
        return ""
    g = diagnostics.get("nearest_gamma_outside_deg")
    if isinstance(g, (int, float)) and not isinstance(g, bool) and "nearest exact γ" not in reason:
        return f"sweep: nearest exact γ outside the envelope {g:.4f}°"
    return ""


def view_of_result(r: "PlanResult", *, max_frames: int = 400, simulation: Any = None) -> ViewData:
    """The page's data of a planning result; for an infeasible plan, where the locked arm starts
    (or the motion before the path), with why (:func:`_infeasible`)."""
    tr, c = r.trajectory, r.candidate
    if not r.success or tr is None or not len(tr):
        f = r.failure
        traj = _start(r.problem, None if f is None else f.q_start, None if f is None else f.prefix)
        diag = None if r.grasp is None else r.grasp.diagnostics
        return _infeasible(r.problem, r.stage.value, r.reason, _sweep_said(diag, r.reason), traj)
    spec = None if r.path is None else find_spec(r.path.strategy)
    line = None if c is None or spec is None else straight_line(r.problem.arm, tr, c.pose, spec.line_phase)
    acc = r.acceptance
    cmin = None if acc is None else acc.figures.get("clearance_min")
    return view_from_plan(r.problem, tr, title=headline(r.problem), line=line, max_frames=max_frames, simulation=simulation,
                          subtitle=_subtitle(r.problem, r.reason, 0.0 if c is None else c.slide, cmin,
                                             () if acc is None else acc.warnings))


# --------------------------------------------------------------------------------------------
# A written plan
# --------------------------------------------------------------------------------------------

def view_of_written(w: Written, problem: "Problem", *, max_frames: int = 400, simulation: Any = None) -> ViewData:
    """The page of a written plan as :func:`planner.output.written.verify_written` found it: a plan
    that fails is drawn with "NOT verified: <why>" leading its subtitle (and in its title), one
    verified with the figures verification measured (not those plan.json claims) and its warnings;
    an infeasible one as :func:`view_of_result` draws it; ``simulation`` (of a verified plan) adds
    its tracking chart."""
    plan, rec, v = w.plan, w.record, w.verification
    if rec is None:
        reason = _text(plan.get("reason"))
        g = plan.get("grasp")
        traj = _start(problem, None, _prefix_of(problem))
        if w.infeasible:
            stage = _text(plan.get("stage")) or "planning"
            return _infeasible(problem, stage, reason, _sweep_said(g.get("diagnostics") if isinstance(g, dict) else None, reason), traj)
        return view_from_plan(problem, traj, title=f"{headline(problem)} — NOT verified", line=None, max_frames=max_frames,
                              subtitle=f"{not_verified(w.failures)} · drawn: "
                                       + ("the motion before the path" if len(traj) > 1 else "where the locked arm starts")
                                       + " (the trajectory cannot be read)")
    goal = grasp_pose(problem, rec.gamma, rec.slide, rec.tilt)
    spec = find_spec(rec.strategy)
    line = None if spec is None else straight_line(problem.arm, rec.trajectory, goal, spec.line_phase)
    cmin = None if v is None else v.figures.get("clearance_min")
    warnings = () if v is None else v.warnings
    if w.ok:
        title, reason = headline(problem), _text(plan.get("reason"))
    else:
        title, reason = f"{headline(problem)} — NOT verified", not_verified(w.failures)
    return view_from_plan(problem, rec.trajectory, title=title, subtitle=_subtitle(problem, reason, rec.slide, cmin, warnings),
                          line=line, max_frames=max_frames, simulation=simulation if w.ok else None)


def _text(x: Any) -> str:
    return x if isinstance(x, str) else ""


def view_of_dir(d: str | Path, problem: "Problem", *, max_frames: int = 400) -> ViewData:
    """The page's data of the plan ``ftplan plan`` wrote into ``d``, verified first as ``ftplan
    verify`` verifies it (:func:`planner.output.written.verify_written`; :func:`view_of_written`).
    Raises :class:`InputError` naming the file for a directory that is not a plan or a plan of
    another problem."""
    return view_of_written(verify_written(d, problem), problem, max_frames=max_frames)
