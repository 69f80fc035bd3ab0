"""Analyses beside planning: the γ sweep of a problem's locked joint (Figs 5–8; :mod:`.sweep`, the
sweep itself :mod:`robot.fault.sweep`) and the workspace a failure leaves (:mod:`.workspace`).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .sweep import BranchCurve, GammaSweep, GeneralSweep, sweep_gamma, sweep_problem
    from .workspace import WorkspaceReport, workspace_problem

__all__ = ['BranchCurve', 'GammaSweep', 'GeneralSweep', 'WorkspaceReport', 'sweep_gamma', 'sweep_problem', 'workspace_problem']
__getattr__, __dir__ = lazy_face(__name__, {
    "sweep_gamma": ".sweep",
    "sweep_problem": ".sweep",
    "GammaSweep": ".sweep",
    "BranchCurve": ".sweep",
    "GeneralSweep": ".sweep",
    "workspace_problem": ".workspace",
    "WorkspaceReport": ".workspace",
})
