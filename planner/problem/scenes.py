"""The collision scenes a problem's geometry makes (FCL objects; meshes are read here): the world
scene the grasp's NLP measures the gripper in, and the whole-arm scene every path and the acceptance
measure the arm in. Each call builds anew; the planner builds them once per plan
(:class:`planner.stages.scenes.Scenes`), the acceptance on its own when it is not given them.
``built``: the shapes already built for the same problem in this build (a mesh is read and its
hull made once for all of a plan's scenes, not once per scene); shapes are immutable, so the scenes
may share them.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from .errors import FieldError
from .spec import Geometry, Problem, ShapeSpec

if TYPE_CHECKING:  # python-fcl and the meshes load only when a problem has geometry to build
    from robot.collision.bodies import ArmBodies
    from robot.collision.clearance import ArmScene
    from robot.collision.distance import ClearanceScene
    from robot.collision.shapes import Body


#: The shapes built so far in one build of a problem's scenes: id(spec) -> (spec, shape).
Built = dict[int, tuple[ShapeSpec, Any]]


def _shape(spec: ShapeSpec, built: Built | None) -> Any:
    if built is None:
        return spec.build()
    got = built.get(id(spec))
    if got is None or got[0] is not spec:
        got = built[id(spec)] = (spec, spec.build())
    return got[1]


def _body(name: str, specs: Iterable[ShapeSpec], built: Built | None = None) -> Body:
    from robot.collision.shapes import Body

    return Body(name, tuple(_shape(s, built) for s in specs))


def world_scene(geometry: Geometry, built: Built | None = None) -> ClearanceScene:
    """The gripper against the target and the obstacles (:class:`robot.collision.ClearanceScene`)."""
    from robot.collision.distance import ClearanceScene

    obstacles = tuple(_body(f"obstacle:{s.name}", [s], built) for s in geometry.obstacles)
    return ClearanceScene(_body("gripper", geometry.gripper, built), _body("target", geometry.target, built), obstacles,
                          exclude=geometry.exclude)


def _world(geometry: Geometry | None, built: Built | None = None) -> tuple[Body, ...]:
    """The world bodies: "target" (its shapes) and one "obstacle:<name>" per obstacle shape."""
    if geometry is None:
        return ()
    return (_body("target", geometry.target, built), *(_body(f"obstacle:{s.name}", [s], built) for s in geometry.obstacles))


def arm_bodies(problem: Problem, built: Built | None = None) -> ArmBodies | None:
    """The arm's bodies: its links ([robot.geometry], capsules or the URDF's meshes) and the gripper
    ([geometry]), the allowed pairs added; None when the problem has neither."""
    g, rg = problem.geometry, problem.robot_geometry
    if g is None and rg is None:
        return None
    from robot.collision.bodies import TOOL_FRAME, ArmBodies, LinkBody

    gripper = None if g is None else _body("gripper", g.gripper, built)
    if rg is None:
        assert gripper is not None
        return ArmBodies((LinkBody("gripper", TOOL_FRAME, gripper.shapes),), frozenset(), "gripper")
    bodies = ArmBodies.from_urdf(problem.arm) if rg.source == "urdf" else ArmBodies.capsules(problem.arm, rg.link_radius)
    return (bodies if gripper is None else bodies.with_gripper(gripper)).allowing(rg.allowed)


def arm_scene(problem: Problem, *, grasped: bool = False, built: Built | None = None) -> ArmScene | None:
    """The whole-arm :class:`robot.collision.clearance.ArmScene`: the arm's bodies against the target
    and obstacles and each other; None when the problem has neither [geometry] nor [robot.geometry].
    ``grasped``: the grasped feature (``[geometry] exclude``) counts too — for a move that ends away
    from it (the approach's transfer to the pre-grasp)."""
    bodies = arm_bodies(problem, built)
    if bodies is None:
        return None
    from robot.collision.clearance import ArmScene

    g = problem.geometry
    return ArmScene(problem.arm, bodies, _world(g, built), exclude=() if g is None or grasped else g.exclude)


def check_allowed(problem: Problem, scene: ArmScene | None) -> None:
    """[robot.geometry]'s allowed pairs name bodies or shapes that exist in ``scene`` (the problem's
    :func:`arm_scene`): the arm's, the world's; raises :class:`FieldError` naming the pair."""
    rg = problem.robot_geometry
    if rg is None or scene is None:
        return
    known = set(scene.bodies.names) | {s.name for b in scene.bodies.bodies for s in b.shapes}
    known |= {b.name for b in scene.world} | {s.name for b in scene.world for s in b.shapes}
    for k, pair in enumerate(rg.allowed):
        if pair[0] == pair[1]:
            raise FieldError(f"robot.geometry.allowed[{k}]", f"{pair[0]!r} paired with itself (a body never collides with "
                             "itself; expected two different bodies or shapes)")
        bad = [x for x in pair if x not in known]
        if bad:
            raise FieldError(f"robot.geometry.allowed[{k}]", f"no body or shape named {bad[0]!r} (expected one of {sorted(known)})")
