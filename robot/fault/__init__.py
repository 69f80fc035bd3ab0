"""The arm with a locked joint: :class:`LockedArm` (exact locked IK, every γ root, closest poses),
the γ roots by sweep and exact refinement (:mod:`.gamma`) and, for arms with no closed form, the
virtual-joint 6R chain (:mod:`.virtual`).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .gamma import GammaRoot, GammaRoots
    from .locked import EXACT_TOL, LockedArm
    from .virtual import VirtualChain

__all__ = ['EXACT_TOL', 'GammaRoot', 'GammaRoots', 'LockedArm', 'VirtualChain']
__getattr__, __dir__ = lazy_face(__name__, {
    "LockedArm": ".locked",
    "EXACT_TOL": ".locked",
    "GammaRoot": ".gamma",
    "GammaRoots": ".gamma",
    "VirtualChain": ".virtual",
})
