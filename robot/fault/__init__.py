"""The arm with a locked joint: :class:`LockedArm` (exact locked IK, every γ root, closest poses, the
γ sweep), the γ roots by sweep and exact refinement (:mod:`.gamma`; its compiled kernels: the sweep
and 1-D searches in :mod:`.gamma_kernels`, one lock angle's brackets in :mod:`.gamma_brackets`,
their refinement and checks in :mod:`.gamma_cell`), the γ table of many lock angles from one sweep
(:mod:`.gamma_table`; its kernels in :mod:`.gamma_table_kernels`, the index of what each lock angle
can need in :mod:`.gamma_table_index`, what the curves share across lock angles in
:mod:`.gamma_table_pieces`), the γ sweep of the paper's Figs 5–8 (:mod:`.sweep`; :mod:`.sweep_general`
for arms with no closed form) and, for those arms, the virtual-joint 6R chain (:mod:`.virtual`).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .gamma import GammaRoot, GammaRoots, pick_smallest
    from .gamma_table import GammaTable, gamma_table
    from .locked import EXACT_TOL, LockedArm
    from .sweep import BranchCurve, GammaSweep, sweep_gamma
    from .sweep_general import GeneralSweep, SolutionCurve
    from .virtual import VirtualChain

__all__ = ['BranchCurve', 'EXACT_TOL', 'GammaRoot', 'GammaRoots', 'GammaSweep', 'GammaTable', 'GeneralSweep', 'LockedArm',
           'SolutionCurve', 'VirtualChain', 'gamma_table', 'pick_smallest', 'sweep_gamma']
__getattr__, __dir__ = lazy_face(__name__, {
    "LockedArm": ".locked",
    "EXACT_TOL": ".locked",
    "GammaRoot": ".gamma",
    "GammaRoots": ".gamma",
    "pick_smallest": ".gamma",
    "GammaTable": ".gamma_table",
    "gamma_table": ".gamma_table",
    "VirtualChain": ".virtual",
    "GammaSweep": ".sweep",
    "BranchCurve": ".sweep",
    "sweep_gamma": ".sweep",
    "GeneralSweep": ".sweep_general",
    "SolutionCurve": ".sweep_general",
})
