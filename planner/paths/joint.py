"""Joint moves, shared by the strategies that move in joint space (:mod:`.approach`, :mod:`.free`).

A move from one configuration to another with the five free joints: straight in joint space when
that is collision-free, else by OMPL's RRTConnect and simplification
(:func:`planner.paths.sampling.plan_free`), the whole-arm clearance (with a margin) as its
validity checker, checked every ``resolution`` [rad] (:class:`JointMoveOptions`).

Every exact locked-arm IK solution of the grasp pose is a goal configuration; they are tried in
order: the grasp candidate's own first, then by joint distance from the start, at most
:data:`MAX_GOALS` of them.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.core.units import closeness, self_hint
from planner.problem.spec import PlannerOptions

from .contract import PathRequest
from .sampling import FreePathOptions, plan_free

#: Added to the problem's minimum clearance when a joint move's configurations are checked [m]:
#: the joint motion between checked configurations (``free_resolution`` rad) moves a link point by
#: up to its lever arm times half that, the timing's spline leaves the polyline a little, and the
#: acceptance certifies the timed motion between samples.
CHECK_MARGIN = 0.01
#: How OMPL's messages name its options: the problem file's keys (:class:`JointMoveOptions.from_planner`).
OPTION_KEYS = {"resolution": "planner.free_resolution_deg", "max_checks": "planner.free_checks",
               "time_limit": "planner.free_time_limit_s"}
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


@dataclass(frozen=True)
class JointMoveOptions:
    """A joint move's OMPL budget: at most ``checks`` validity checks (reproducible), capped at
    ``time`` [s], configurations checked every ``resolution`` [rad]."""

    time: float = 10.0
    resolution: float = 0.005
    checks: int = 20_000

    @classmethod
    def from_planner(cls, options: PlannerOptions) -> "JointMoveOptions":
        """The problem's ``free_time``, ``free_resolution`` and ``free_checks``."""
        return cls(options.free_time, options.free_resolution, options.free_checks)


def reasons_per_goal(why: list[tuple[int, str]]) -> str:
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
    E = [e.tolist() for e in np.array(ends, dtype=float).reshape(-1, 6)]  # floats: numpy costs ~2 µs more a check (OMPL makes thousands)

    def valid(q: np.ndarray) -> bool:
        x = np.asarray(q, dtype=float).tolist()
        near = min([max(map(abs, map(operator.sub, e, x))) for e in E]) / TAPER if E else 1.0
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


def joint_move(r: PathRequest, q0: np.ndarray, q1: np.ndarray, o: JointMoveOptions,
               grasped: bool = False) -> tuple[np.ndarray | None, str, str]:
    """From q0 to q1 with the free joints: (waypoints or None, how, why not). Straight in joint
    space when every configuration along it (``o.resolution`` apart) is valid, else OMPL.
    ``grasped``: the grasped feature counts (a move that ends away from it)."""
    if grasped and not valid_fn(r, (q0,), grasped=True)(q0) and valid_fn(r, (q0,))(q0):
        grasped = False  # the arm starts on the grasped feature (a seizure on the way in): it cannot keep clear of it
    valid = valid_fn(r, (q0, q1), grasped=grasped)
    for q, what in ((q0, "the start"), (q1, "the end")):
        if not valid(q):
            return None, "", f"{what} of the move is in collision: {in_collision(r, q, grasped=grasped)}"
    W = straight(q0, q1, o.resolution)
    if all(valid(q) for q in W):
        return W, "a straight joint move", ""
    fp = plan_free(q0, q1, r.joint, r.arm.q_min, r.arm.q_max, valid,
                   FreePathOptions(time_limit=o.time, resolution=o.resolution, max_step=0.05, max_checks=o.checks), OPTION_KEYS)
    if not fp.success:
        return None, "", fp.reason
    return fp.waypoints, f"OMPL ({fp.reason})", ""
