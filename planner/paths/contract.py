"""What a path strategy is handed and what it hands back: :class:`PathRequest`, :class:`PathResult`
and its :class:`PathSegment` phases (the data of the contract; the :class:`PathStrategy` protocol
and the registry are in :mod:`.registry`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.core.results import PathResult, PathSegment  # the result types' one home
from planner.core.solvers import SolverCache
from planner.problem.spec import PlannerOptions
from robot import Arm

__all__ = ["PathRequest", "PathResult", "PathSegment"]


@dataclass(frozen=True, eq=False)
class PathRequest:
    """A path to plan: ``arm`` with ``joint`` (1..6) locked at ``angle`` [rad], from ``q_start (6,)``
    [rad] (at rest, or moving with the problem's start velocity) to the tool pose ``goal (4, 4)``
    (the grasp candidate), ``axis`` the tool's free axis, the problem's planner ``options`` (each
    strategy takes its own from them, ``options_from``), and the ``solvers`` cache for any NLP;
    ``goal_q (6,)`` the candidate's own configuration (None: any), ``scene`` the problem's
    :class:`robot.collision.clearance.ArmScene` (None: nothing to hit) and ``clearance`` [m] the
    minimum it asks for; ``scene_grasped`` the same with the grasped feature counted (for moves
    that end away from it)."""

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
