"""Acceptance, apart from the code that makes plans: :func:`verify_plan` re-derives from the problem
everything a plan claims and checks its samples (limits, locked joint, path, whole-arm clearance
at and certified between the samples). It imports nothing that made the plan.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .acceptance import PlanRecord, Verification, clearance_samples, verify, verify_plan

__all__ = [
    'PlanRecord', 'Verification', 'clearance_samples', 'verify', 'verify_plan',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "clearance_samples": ".acceptance",
    "verify_plan": ".acceptance",
    "verify": ".acceptance",
    "Verification": ".acceptance",
    "PlanRecord": ".acceptance",
})
