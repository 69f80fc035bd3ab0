"""A planning problem as plain data, validated once: the dataclasses (:mod:`.spec`), the grasp
envelope and weights (:mod:`.envelope`), their errors (:mod:`.errors`), the TOML loader
(:mod:`.loader`, on :mod:`.table` and :mod:`.toml_file`; ``[robot.dynamics]`` and ``[simulation]``
in :mod:`.dynamics_spec`, into :mod:`.simulation`) whose messages name the file, the key and what was expected,
and the collision scenes the problem's geometry makes (:mod:`.scenes`). A mission — one arm, its
tasks and a grid of failures — is read the same way (:mod:`.mission`, into :mod:`.mission_spec`).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .envelope import Envelope, GraspWeights
    from .errors import FieldError, ProblemError
    from .loader import load_problem, problem_from_dict
    from .mission import load_mission, mission_from_dict
    from .mission_spec import FailureGrid, Mission, MissionTask
    from .scenes import arm_scene, world_scene
    from .spec import ClearanceOptions, Failure, Geometry, Goal, PlannerOptions, Problem, ShapeSpec

__all__ = [
    'ClearanceOptions', 'Envelope', 'Failure', 'FailureGrid', 'FieldError', 'Geometry', 'Goal', 'GraspWeights',
    'Mission', 'MissionTask', 'PlannerOptions', 'Problem', 'ProblemError', 'ShapeSpec', 'arm_scene', 'load_mission',
    'load_problem', 'mission_from_dict', 'problem_from_dict', 'world_scene',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "arm_scene": ".scenes",
    "world_scene": ".scenes",
    "Problem": ".spec",
    "ProblemError": ".errors",
    "FieldError": ".errors",
    "ClearanceOptions": ".spec",
    "Failure": ".spec",
    "Goal": ".spec",
    "Geometry": ".spec",
    "PlannerOptions": ".spec",
    "ShapeSpec": ".spec",
    "Envelope": ".envelope",
    "GraspWeights": ".envelope",
    "load_problem": ".loader",
    "problem_from_dict": ".loader",
    "load_mission": ".mission",
    "mission_from_dict": ".mission",
    "Mission": ".mission_spec",
    "MissionTask": ".mission_spec",
    "FailureGrid": ".mission_spec",
})
