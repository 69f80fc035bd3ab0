"""ftplan's task level: problems, the planning pipeline (failure → grasp → path → timing →
acceptance), the fault-tolerance angle γ (sweep, roots, grasp choice), verification, files, the CLI
and plots. It builds on :mod:`robot`, which knows arms and nothing of tasks (``docs/design.md``).

Names are imported when first used, so ``import planner`` is cheap (the CLI's ``--help`` and
``check`` pay for no solver); plotting lives in :mod:`planner.plots` and imports matplotlib only
when a plot is drawn.
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # what the lazy names below are, for type checkers
    from .envelope import Envelope, GraspWeights
    from .grasp import GraspCandidate, GraspGeometry, GraspResult, choose_grasp, grasp_geometry
    from .loader import load_problem, problem_from_dict
    from .pipeline import ProgressEvent, plan, plan_line
    from .problem import Failure, Geometry, Goal, PlannerOptions, Problem, ProblemError, ShapeSpec
    from .result import PlanResult
    from .solvers import SolverCache
    from .status import Stage, Status
    from .sweep import BranchCurve, GammaSweep, sweep_gamma, sweep_problem
    from .verify import PlanRecord, Verification, verify_plan
    from .workspace import WorkspaceReport, workspace_problem

_WHERE = {
    "load_problem": "loader", "problem_from_dict": "loader",
    "Problem": "problem", "ProblemError": "problem", "Failure": "problem", "Goal": "problem", "Geometry": "problem",
    "ShapeSpec": "problem", "PlannerOptions": "problem",
    "Envelope": "envelope", "GraspWeights": "envelope",
    "plan": "pipeline", "plan_line": "pipeline", "ProgressEvent": "pipeline",
    "PlanResult": "result", "Stage": "status", "Status": "status",
    "verify_plan": "verify", "Verification": "verify", "PlanRecord": "verify",
    "SolverCache": "solvers",
    "sweep_gamma": "sweep", "sweep_problem": "sweep", "GammaSweep": "sweep", "BranchCurve": "sweep",
    "workspace_problem": "workspace", "WorkspaceReport": "workspace",
    "choose_grasp": "grasp", "GraspCandidate": "grasp", "GraspResult": "grasp", "GraspGeometry": "grasp",
    "grasp_geometry": "grasp",
}
__all__ = [
    "BranchCurve", "Envelope", "Failure", "GammaSweep", "Geometry", "Goal", "GraspCandidate",
    "GraspGeometry", "GraspResult", "GraspWeights", "PlanRecord", "PlanResult", "PlannerOptions", "Problem",
    "ProblemError", "ProgressEvent", "ShapeSpec", "SolverCache", "Stage", "Status", "Verification",
    "WorkspaceReport", "choose_grasp", "grasp_geometry", "load_problem", "plan", "plan_line",
    "problem_from_dict", "sweep_gamma", "sweep_problem", "verify_plan", "workspace_problem",
]


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    if name == "__version__":
        from importlib.metadata import version

        return version("ftplan")
    raise AttributeError(f"module 'planner' has no attribute {name!r}")
