"""The path strategies that move in joint space: ``approach`` (MoveIt's pick pattern) and ``free``.

- :class:`ApproachStrategy`: the grasp pose backed off along the tool's approach axis (z) by the
  problem's ``approach`` distance is the pre-grasp. The fault-tolerant Cartesian line from the
  grasp configuration back to the pre-grasp (each waypoint turned by the exact γ its branch
  allows; any γ at the pre-grasp) gives the pre-grasp configuration and, reversed, the approach
  line. The five free joints move there from the start — straight in joint space when that is
  collision-free, else along an OMPL path (:func:`planner.free_path.plan_free`), the grasped
  feature counted as an obstacle too — then the approach line runs to the grasp.
- :class:`FreeStrategy`: a collision-free joint path from the start to the grasp configuration:
  straight in joint space when that is collision-free, else by OMPL's RRTConnect and
  simplification, the whole-arm clearance (with a margin) as its validity checker, checked at
  ``free_resolution`` [rad]. The grasped feature does not count (the gripper closes on it at the
  end, from any side): where the way in matters, ``approach`` is the strategy.

Every exact locked-arm IK solution of the grasp pose is a goal configuration; they are tried in
order: the grasp candidate's own first, then by joint distance from the start, at most
:data:`MAX_GOALS` of them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from planner.core.status import Status
from planner.core.units import closeness, self_hint
from robot.model.spatial import translation

from .line import cartesian_line
from .registry import PathRequest, PathResult, PathSegment
from .sampling import FreePathOptions, plan_free

#: Added to the problem's minimum clearance when a joint move's configurations are checked [m]:
#: the joint motion between checked configurations (``free_resolution`` rad) moves a link point by
#: up to its lever arm times half that, the timing's spline leaves the polyline a little, and the
#: acceptance certifies the timed motion between samples.
CHECK_MARGIN = 0.01
#: The approach line's waypoint spacing [m].
APPROACH_STEP = 0.005


#: At most this many goal configurations of one grasp are tried by a joint-space strategy.
MAX_GOALS = 4


def goal_configurations(r: PathRequest) -> list[np.ndarray]:
    """The exact locked-arm solutions ``(6,)`` of the grasp pose inside the limits, the
    candidate's own first, then nearest the start first (max joint difference); at most
    :data:`MAX_GOALS` (a UR arm with ±360° limits has 16 or more)."""
    locked = r.arm.lock(r.joint, r.angle)
    sols = list(locked.ik(r.goal).q)
    if r.goal_q is not None and np.all(np.isfinite(r.goal_q)):
        sols = [np.asarray(r.goal_q, float)] + [q for q in sols if np.abs(q - r.goal_q).max() > 1e-9]
        return (sols[:1] + sorted(sols[1:], key=lambda q: float(np.abs(q - r.q_start).max())))[:MAX_GOALS]
    return sorted(sols, key=lambda q: float(np.abs(q - r.q_start).max()))[:MAX_GOALS]


def _why(why: list[tuple[int, str]]) -> str:
    """The reasons per goal configuration, those alike said once ("goal configurations 1, 2: …")."""
    groups: dict[str, list[int]] = {}
    for k, text in why:
        groups.setdefault(text, []).append(k)
    return "; ".join(f"goal configuration{'s' if len(ks) > 1 else ''} {', '.join(map(str, ks))}: {text}"
                     for text, ks in groups.items())


#: Within this joint distance [rad, max norm] of a move's ends the margin tapers to zero (a grasp
#: may sit at exactly the minimum clearance, a start anywhere the failure left the arm).
TAPER = 0.1


def valid_fn(r: PathRequest, ends: tuple[np.ndarray, ...] = (), margin: float = CHECK_MARGIN, grasped: bool = False) -> Any:
    """``is_valid(q (6,)) -> bool``: the whole-arm clearance at least the problem's minimum plus
    ``margin``, tapered to nothing near the configurations ``ends`` (always True without a scene);
    ``grasped``: the grasped feature counts too."""
    scene = r.scene_grasped if grasped and r.scene_grasped is not None else r.scene
    if scene is None:
        return lambda q: True
    E = np.array(ends, dtype=float).reshape(-1, 6)

    def valid(q: np.ndarray) -> bool:
        near = float(np.abs(E - q).max(axis=1).min()) / TAPER if len(E) else 1.0
        return bool(scene.valid(q, r.clearance + margin * min(1.0, near)))

    return valid


def in_collision(r: PathRequest, q: np.ndarray, grasped: bool = False) -> str:
    """Why ``q (6,)`` is refused: the closest pair and its distance (for messages)."""
    scene = r.scene_grasped if grasped and r.scene_grasped is not None else r.scene
    c = scene.clearance(np.asarray(q, float)[None])
    label = c.labels[0]
    return f"{label} {closeness(float(c.distance[0]), r.clearance)} (min_clearance {r.clearance * 1e3:.2f} mm){self_hint(label)}"


def straight(q0: np.ndarray, q1: np.ndarray, step: float) -> np.ndarray:
    """Joint-space straight line ``(M, 6)`` from q0 to q1, no joint moving more than ``step`` [rad]
    between rows (both ends exact)."""
    n = max(1, math.ceil(float(np.abs(q1 - q0).max()) / step))
    W = q0 + np.linspace(0.0, 1.0, n + 1)[:, None] * (q1 - q0)
    W[-1] = q1
    return W


def joint_move(r: PathRequest, q0: np.ndarray, q1: np.ndarray, grasped: bool = False) -> tuple[np.ndarray | None, str, str]:
    """From q0 to q1 with the free joints: (waypoints or None, how, why not). Straight in joint
    space when every configuration along it (``free_resolution`` apart) is valid, else OMPL.
    ``grasped``: the grasped feature counts (a move that ends away from it)."""
    o = r.options
    if grasped and not valid_fn(r, (q0,), grasped=True)(q0) and valid_fn(r, (q0,))(q0):
        grasped = False  # the arm starts on the grasped feature (a seizure on the way in): it cannot keep clear of it
    valid = valid_fn(r, (q0, q1), grasped=grasped)
    for q, what in ((q0, "the start"), (q1, "the end")):
        if not valid(q):
            return None, "", f"{what} of the move is in collision: {in_collision(r, q, grasped=grasped)}"
    W = straight(q0, q1, o.free_resolution)
    if all(valid(q) for q in W):
        return W, "a straight joint move", ""
    fp = plan_free(q0, q1, r.joint, r.arm.q_min, r.arm.q_max, valid,
                   FreePathOptions(time_limit=o.free_time, resolution=o.free_resolution, max_step=0.05, max_checks=o.free_checks))
    if not fp.success:
        return None, "", fp.reason
    return fp.waypoints, f"OMPL ({fp.reason})", ""


class ApproachStrategy:
    """The pick pattern: a joint move to the pre-grasp, then the fault-tolerant approach line."""

    name = "approach"

    def plan(self, request: PathRequest) -> PathResult:
        r, o = request, request.options
        on_line = valid_fn(r, margin=0.0)  # the approach line is checked every APPROACH_STEP
        pre = r.goal @ translation([0.0, 0.0, -o.approach])  # backed off along the approach axis
        n = max(2, math.ceil(o.approach / APPROACH_STEP) - 1)
        why: list[tuple[int, str]] = []
        for k, qg in enumerate(goal_configurations(r), 1):
            back = cartesian_line(r.arm, r.joint, qg, pre, axis=r.axis, n=n, free_end=True)
            if not back.success:
                why.append((k, f"the approach line: {back.reason}"))
                continue
            A = back.q[::-1].copy()
            bad = next((i for i, q in enumerate(A) if not on_line(q)), None)
            if bad is not None:
                why.append((k, f"on the approach line at waypoint {bad} of {len(A) - 1}, {in_collision(r, A[bad])}"))
                continue
            T, how, miss = joint_move(r, r.q_start, A[0], grasped=True)  # the grasped feature counts until the approach
            if T is None:
                why.append((k, f"no joint move to the pre-grasp: {miss}"))
                continue
            g = math.degrees(float(back.gamma[-1]))
            reason = (f"{how} to the pre-grasp {o.approach * 1e3:.0f} mm back along the approach axis (its attitude "
                      f"{g:.3f}° about the free axis from the grasp's), then the approach line ({len(A)} waypoints)")
            return PathResult(True, Status.OK, reason, self.name, (PathSegment("transfer", T), PathSegment("approach", A)), back)
        return PathResult(False, Status.INFEASIBLE, _why(why) or "no exact locked-arm configuration at the grasp", self.name)


class FreeStrategy:
    """A collision-free joint path from the start to a grasp configuration (OMPL)."""

    name = "free"

    def plan(self, request: PathRequest) -> PathResult:
        r = request
        why: list[tuple[int, str]] = []
        for k, qg in enumerate(goal_configurations(r), 1):
            if not valid_fn(r, (r.q_start, qg))(qg):
                why.append((k, in_collision(r, qg)))
                continue
            W, how, miss = joint_move(r, r.q_start, qg)
            if W is not None:
                return PathResult(True, Status.OK, f"{how} to goal configuration {k}", self.name, (PathSegment("transfer", W),))
            why.append((k, miss))
        return PathResult(False, Status.INFEASIBLE, _why(why) or "no exact locked-arm configuration at the grasp", self.name)
