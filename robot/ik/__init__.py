"""Inverse kinematics of the healthy arm: the OPW and UR closed forms (numba kernels, one dispatch,
:mod:`.closed`, :mod:`.ur`), the general 6R solver by elimination (:mod:`.general`), the OPW
locked-joint kernels (:mod:`.locked`), damped least squares for closest poses (:mod:`.numeric`)
and the result types (:mod:`.solutions`). Importing this package compiles nothing.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .general import GeneralSolver, general_ik
    from .numeric import LMOptions, least_squares, numeric_ik
    from .solutions import IKBatch, IKSolutions

__all__ = ['GeneralSolver', 'IKBatch', 'IKSolutions', 'LMOptions', 'general_ik', 'least_squares', 'numeric_ik']
__getattr__, __dir__ = lazy_face(__name__, {
    "IKBatch": ".solutions",
    "IKSolutions": ".solutions",
    "GeneralSolver": ".general",
    "general_ik": ".general",
    "LMOptions": ".numeric",
    "least_squares": ".numeric",
    "numeric_ik": ".numeric",
})
