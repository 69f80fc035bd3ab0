"""The pipeline, one stage a function with a typed result: the failure (nominal motion, seizure,
stop; :mod:`.failure`), the grasp choice (:mod:`.grasp`, casadi), the path (strategies of
:mod:`planner.paths`), the timing (:mod:`planner.timing`) and the acceptance
(:mod:`planner.verify`), composed by :func:`plan` (:mod:`.pipeline`).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from planner.core.results import GraspCandidate, GraspResult, PlanResult

    from .failure import failure_stop
    from .grasp import GraspGeometry, choose_grasp, grasp_geometry
    from .pipeline import ProgressEvent, plan, plan_line

__all__ = [
    'GraspCandidate', 'GraspGeometry', 'GraspResult', 'PlanResult', 'ProgressEvent', 'choose_grasp',
    'failure_stop', 'grasp_geometry', 'plan', 'plan_line',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "failure_stop": ".failure",
    "plan": ".pipeline",
    "plan_line": ".pipeline",
    "ProgressEvent": ".pipeline",
    "PlanResult": "planner.core.results",  # the result types live in planner.core.results
    "choose_grasp": ".grasp",
    "grasp_geometry": ".grasp",
    "GraspCandidate": "planner.core.results",
    "GraspGeometry": ".grasp",
    "GraspResult": "planner.core.results",
})
