"""Path strategies: how the locked arm gets from where it rests to a grasp candidate.

The path stage of :func:`planner.pipeline.plan` tries the strategies a problem names
(``[planner] paths``), in that order, for each grasp candidate in rank order; the first whose path
is timed and accepted wins. A strategy turns a :class:`PathRequest` into a :class:`PathResult`: a
joint path (waypoints with the locked joint constant, which the timing stage parameterizes) and
what the acceptance must check it against (for the line: the straight segment). A new strategy is
a class with a ``name`` and a ``plan`` method, listed in :func:`strategies`.

``"line"``: the paper's Cartesian straight line (eqs 19–20) on the arm's own IK branch
(:func:`planner.line.cartesian_line`), optionally refined by the trajectory optimization
(:func:`planner.trajopt.optimize_line`); ``"approach"`` and ``"free"``: joint-space moves
(:mod:`planner.paths_joint`), which check their moves against the whole-arm scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from planner.core.results import PathResult, PathSegment  # their home; named here too, as before
from planner.core.solvers import SolverCache
from planner.core.status import Status
from planner.problem.spec import PlannerOptions
from robot import Arm


@dataclass(frozen=True, eq=False)
class PathRequest:
    """A path to plan: ``arm`` with ``joint`` (1..6) locked at ``angle`` [rad], from ``q_start (6,)``
    [rad] (at rest, or moving with the problem's start velocity) to the tool pose ``goal (4, 4)``
    (the grasp candidate), ``axis`` the tool's free axis, the problem's planner ``options``, and
    the ``solvers`` cache for any NLP; ``goal_q (6,)`` the candidate's own configuration (None:
    any), ``scene`` the problem's :class:`robot.arm_collision.ArmScene` (None: nothing to hit) and
    ``clearance`` [m] the minimum it asks for; ``scene_grasped`` the same with the grasped feature
    counted (for moves that end away from it)."""

    arm: Arm
    joint: int
    angle: float
    q_start: np.ndarray
    goal: np.ndarray
    axis: str
    options: PlannerOptions
    solvers: SolverCache
    goal_q: np.ndarray | None = None
    scene: Any = None
    clearance: float = 0.0
    scene_grasped: Any = None


#: What a path phase promises, by its label (the acceptance checks it): ``"line"`` and
#: ``"approach"`` the tool on the straight segment from where the phase starts to the goal;
#: ``"reorient"`` the tool standing still (joints turning in the null space, e.g. θ4 and θ6
#: together at the wrist singularity); ``"transfer"`` a joint-space move (on the goal if last).
PHASE_KINDS = ("line", "approach", "reorient", "transfer")


class PathStrategy(Protocol):
    """What the path stage calls: a ``name`` and ``plan(request) -> PathResult``."""

    name: str

    def plan(self, request: PathRequest) -> PathResult: ...


class LineStrategy:
    """The paper's Cartesian line from the rest configuration to the candidate pose, each waypoint
    turned by the exact γ its branch allows; in ``"optimization"`` mode refined by the casadi
    trajectory optimization (never worse than the continuation)."""

    name = "line"

    def plan(self, request: PathRequest) -> PathResult:
        from .line import cartesian_line

        r, o = request, request.options
        n = None if o.max_step is not None else o.waypoints
        line = cartesian_line(r.arm, r.joint, r.q_start, r.goal, axis=r.axis, n=n, max_step=o.max_step)
        if not line.success:
            return PathResult(False, Status.INFEASIBLE, line.reason, self.name, line=line)
        opt = None
        if o.mode == "optimization":
            from .trajopt import TrajOptWeights, optimize_line

            opt = optimize_line(r.arm, r.joint, line, axis=r.axis, tilt=o.line_tilt,
                                weights=TrajOptWeights(**dict(o.trajopt)), solvers=r.solvers)
            line = opt.path
        reason = line.reason + ("" if opt is None else f"; optimization: {opt.reason}")
        segs = (() if line.reorient is None else (PathSegment("reorient", line.reorient),)) + (PathSegment("line", line.q),)
        if line.reorient is not None:
            reason = f"from the wrist singularity, θ4 and θ6 turn together first ({len(line.reorient)} waypoints); " + reason
        return PathResult(True, Status.OK, reason, self.name, segs, line, opt)


def strategies(names: tuple[str, ...]) -> list[PathStrategy]:
    """The strategies ``names`` (as a problem's ``planner.paths`` lists them), in that order:
    ``line`` (:class:`LineStrategy`), ``approach`` and ``free`` (:mod:`planner.paths_joint`)."""
    from .joint import ApproachStrategy, FreeStrategy

    known: dict[str, PathStrategy] = {"line": LineStrategy(), "approach": ApproachStrategy(), "free": FreeStrategy()}
    return [known[n] for n in names]
