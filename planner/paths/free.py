"""The ``free`` strategy: a collision-free joint path from the start to a grasp configuration
(:func:`planner.paths.joint.joint_move`: straight in joint space when that is collision-free, else
OMPL). What it promises: :data:`planner.core.strategy.FREE`.

The grasped feature does not count (the gripper closes on it at the end, from any side): where the
way in matters, ``approach`` is the strategy.
"""

from __future__ import annotations

from planner.core.status import Status
from planner.core.strategy import FREE, StrategySpec
from planner.problem.spec import PlannerOptions

from .contract import PathRequest, PathResult, PathSegment
from .joint import JointMoveOptions, goal_configurations, in_collision, joint_move, reasons_per_goal, valid_fn

__all__ = ["FreeStrategy"]


class FreeStrategy:
    """A collision-free joint path from the start to a grasp configuration (OMPL); its options are
    the joint move's (:class:`planner.paths.joint.JointMoveOptions`)."""

    spec: StrategySpec = FREE
    name = FREE.name

    def options_from(self, options: PlannerOptions) -> JointMoveOptions:
        """This strategy's options, taken from the problem's planner options."""
        return JointMoveOptions.from_planner(options)

    def plan(self, request: PathRequest) -> PathResult:
        r, o = request, self.options_from(request.options)
        why: list[tuple[int, str]] = []
        for k, qg in enumerate(goal_configurations(r), 1):
            if not valid_fn(r, (r.q_start, qg))(qg):
                why.append((k, in_collision(r, qg)))
                continue
            W, how, miss = joint_move(r, r.q_start, qg, o)
            if W is not None:
                return PathResult(True, Status.OK, f"{how} to goal configuration {k}", self.name, (PathSegment("transfer", W),))
            why.append((k, miss))
        return PathResult(False, Status.INFEASIBLE, reasons_per_goal(why) or "no exact locked-arm configuration at the grasp",
                          self.name)
