"""The collision scenes of one plan, built once (:func:`build_scenes`, after the failure stage) and
shared by the start check, the grasp, path and acceptance stages: the problem is plain data, its
scenes are built here (:mod:`planner.problem.scenes` says how).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from planner.problem.errors import FieldError, ProblemError
from planner.problem.scenes import arm_scene, check_allowed, world_scene
from planner.problem.spec import Problem

if TYPE_CHECKING:  # python-fcl loads only when a problem has geometry
    from robot.collision.clearance import ArmScene
    from robot.collision.distance import ClearanceScene


@dataclass(frozen=True, eq=False)
class Scenes:
    """``world``: the gripper against the target and obstacles, for the grasp's NLP (None without
    [geometry]); ``arm``: the whole arm (links, gripper) against the world and itself, for the
    start check, the joint-space paths and the acceptance (None with neither [geometry] nor
    [robot.geometry]); ``arm_grasped``: the same with the grasped feature counted too, for a move
    that ends away from it (None with ``arm``)."""

    world: ClearanceScene | None = None
    arm: ArmScene | None = None
    arm_grasped: ArmScene | None = None


def build_scenes(problem: Problem) -> Scenes:
    """The problem's scenes (FCL objects; meshes are read here). Raises :class:`ProblemError` when
    [robot.geometry]'s allowed pairs name no body (checked here for a problem built in code; the
    loader says it for a file)."""
    built: dict = {}  # each shape (a mesh read, its hull) built once for the three scenes
    arm = arm_scene(problem, built=built)
    try:
        check_allowed(problem, arm)
    except FieldError as exc:
        raise ProblemError(problem.source, exc.field, exc.what) from None
    world = None if problem.geometry is None else world_scene(problem.geometry, built)
    return Scenes(world, arm, None if arm is None else arm_scene(problem, grasped=True, built=built))
