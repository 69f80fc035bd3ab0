"""A planning problem as typed data: the dataclasses (:mod:`.spec`), the grasp envelope and weights
(:mod:`.envelope`), and the TOML loader (:mod:`.loader`, on :mod:`.table`) whose messages name the
file, the key and what was expected.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .envelope import Envelope, GraspWeights
    from .loader import load_problem, problem_from_dict
    from .spec import Failure, Geometry, Goal, PlannerOptions, Problem, ProblemError, ShapeSpec

__all__ = [
    'Envelope', 'Failure', 'Geometry', 'Goal', 'GraspWeights', 'PlannerOptions', 'Problem', 'ProblemError',
    'ShapeSpec', 'load_problem', 'problem_from_dict',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "Problem": ".spec",
    "ProblemError": ".spec",
    "Failure": ".spec",
    "Goal": ".spec",
    "Geometry": ".spec",
    "PlannerOptions": ".spec",
    "ShapeSpec": ".spec",
    "Envelope": ".envelope",
    "GraspWeights": ".envelope",
    "load_problem": ".loader",
    "problem_from_dict": ".loader",
})
