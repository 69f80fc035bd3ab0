"""The ``approach`` strategy (MoveIt's pick pattern): a joint move to the pre-grasp, then the
fault-tolerant approach line. What it promises: :data:`planner.core.strategy.APPROACH`.

The grasp pose backed off along the tool's approach axis (z) by the problem's ``approach``
distance is the pre-grasp. The fault-tolerant Cartesian line from the grasp configuration back to
the pre-grasp (each waypoint turned by the exact γ its branch allows; any γ at the pre-grasp)
gives the pre-grasp configuration and, reversed, the approach line. The five free joints move
there from the start (:func:`planner.paths.joint.joint_move`), the grasped feature counted as an
obstacle too, then the approach line runs to the grasp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planner.core.status import Status
from planner.core.strategy import APPROACH, StrategySpec
from planner.problem.spec import PlannerOptions
from robot.model.spatial import translation

from .contract import PathRequest, PathResult, PathSegment
from .joint import JointMoveOptions, goal_configurations, in_collision, joint_move, reasons_per_goal, valid_fn
from .line import cartesian_line

__all__ = ["APPROACH_STEP", "ApproachOptions", "ApproachStrategy"]

#: The approach line's waypoint spacing [m].
APPROACH_STEP = 0.005


@dataclass(frozen=True)
class ApproachOptions:
    """The approach's options (from the problem's planner options): the ``distance`` [m] from the
    pre-grasp to the grasp along the tool's approach axis (z), and the transfer's budget ``move``."""

    distance: float = 0.1
    move: JointMoveOptions = field(default_factory=JointMoveOptions)


class ApproachStrategy:
    """The pick pattern: a joint move to the pre-grasp, then the fault-tolerant approach line."""

    spec: StrategySpec = APPROACH
    name = APPROACH.name

    def options_from(self, options: PlannerOptions) -> ApproachOptions:
        """This strategy's options, taken from the problem's planner options."""
        return ApproachOptions(options.approach, JointMoveOptions.from_planner(options))

    def plan(self, request: PathRequest) -> PathResult:
        r, o = request, self.options_from(request.options)
        on_line = valid_fn(r, margin=0.0)  # the approach line is checked every APPROACH_STEP
        pre = r.goal @ translation([0.0, 0.0, -o.distance])  # backed off along the approach axis
        n = max(2, math.ceil(o.distance / APPROACH_STEP) - 1)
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
            T, how, miss = joint_move(r, r.q_start, A[0], o.move, grasped=True)  # the grasped feature counts until the approach
            if T is None:
                why.append((k, f"no joint move to the pre-grasp: {miss}"))
                continue
            g = math.degrees(float(back.gamma[-1]))
            reason = (f"{how} to the pre-grasp {o.distance * 1e3:.0f} mm back along the approach axis (its attitude "
                      f"{g:.3f}° about the free axis from the grasp's), then the approach line ({len(A)} waypoints)")
            return PathResult(True, Status.OK, reason, self.name, (PathSegment("transfer", T), PathSegment("approach", A)), back)
        return PathResult(False, Status.INFEASIBLE, reasons_per_goal(why) or "no exact locked-arm configuration at the grasp",
                          self.name)
