"""The ``line`` strategy: the paper's Cartesian straight line (eqs 19–20) on the arm's own IK
branch (:func:`planner.paths.line.cartesian_line`), optionally refined by the trajectory
optimization (:func:`planner.paths.trajopt.optimize_line`). What it promises:
:data:`planner.core.strategy.LINE`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from planner.core.status import Status
from planner.core.strategy import LINE, StrategySpec
from planner.problem.spec import PlannerOptions

from .contract import PathRequest, PathResult, PathSegment
from .line import cartesian_line

__all__ = ["LineOptions", "LineStrategy"]


@dataclass(frozen=True)
class LineOptions:
    """The line's options (from the problem's :class:`planner.problem.spec.PlannerOptions`):
    ``waypoints`` interior points, or None when ``max_step`` [m] spaces them; ``mode``
    ``"continuation"`` or ``"optimization"`` (then with the free axis' ``tilt`` tolerance [rad]
    and the optimization's ``weights``, name → value)."""

    waypoints: int | None = 100
    max_step: float | None = None
    mode: str = "continuation"
    tilt: float = 0.0
    weights: Mapping[str, float] = field(default_factory=dict)


class LineStrategy:
    """The paper's Cartesian line from the rest configuration to the candidate pose, each waypoint
    turned by the exact γ its branch allows; in ``"optimization"`` mode refined by the casadi
    trajectory optimization (never worse than the continuation)."""

    spec: StrategySpec = LINE
    name = LINE.name

    def options_from(self, options: PlannerOptions) -> LineOptions:
        """This strategy's options, taken from the problem's planner options."""
        o = options
        return LineOptions(None if o.max_step is not None else o.waypoints, o.max_step, o.mode, o.line_tilt, dict(o.trajopt))

    def plan(self, request: PathRequest) -> PathResult:
        r, o = request, self.options_from(request.options)
        line = cartesian_line(r.arm, r.joint, r.q_start, r.goal, axis=r.axis, n=o.waypoints, max_step=o.max_step)
        if not line.success:
            return PathResult(False, Status.INFEASIBLE, line.reason, self.name, line=line)
        other = _other_configuration(line.q[-1], r.goal_q)
        if other is not None:
            return PathResult(False, Status.INFEASIBLE, other, self.name, line=line)
        opt = None
        if o.mode == "optimization":
            from .trajopt import TrajOptWeights, optimize_line  # casadi: only when asked for

            opt = optimize_line(r.arm, r.joint, line, axis=r.axis, tilt=o.tilt,
                                weights=TrajOptWeights(**dict(o.weights)), solvers=r.solvers)
            line = opt.path
        reason = line.reason + ("" if opt is None else f"; optimization: {opt.reason}")
        segs = (() if line.reorient is None else (PathSegment("reorient", line.reorient),)) + (PathSegment("line", line.q),)
        if line.reorient is not None:
            reason = f"from the wrist singularity, θ4 and θ6 turn together first ({len(line.reorient)} waypoints); " + reason
        return PathResult(True, Status.OK, reason, self.name, segs, line, opt)


#: The line must end in the grasp's own configuration to within this [rad] per joint.
END_TOL = 1e-6


def _other_configuration(q_end: np.ndarray, goal_q: np.ndarray | None) -> str | None:
    """Why the line does not end in the grasp candidate's configuration ``goal_q (6,)`` [rad], if it
    does not: an arm with no IK branches follows the nearest root, which may reach the grasp pose
    on another of its solutions — whose clearance and manipulability the grasp never judged."""
    if goal_q is None or not np.all(np.isfinite(goal_q)):
        return None
    d = np.abs(np.asarray(q_end, float) - np.asarray(goal_q, float))
    if d.max() <= END_TOL:
        return None
    j = int(np.argmax(d))
    return (f"the line reaches the grasp pose in another configuration than the grasp's (joint {j + 1} ends "
            f"{math.degrees(d[j]):.4g}° from it): that configuration's clearance and manipulability were not judged")
