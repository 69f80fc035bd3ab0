"""ftplan's task level: the fault-tolerance angle γ (sweep, roots, grasp choice), and — with the
trajectory and interface issues — the Cartesian line, time parameterization, the CLI and plots.

It builds on :mod:`robot` (which knows arms and nothing of tasks); see ``../shared/design.md`` §3.
Plotting lives in :mod:`planner.plots` and imports matplotlib only when called.
"""

from .api import PlanResult, WorkspaceReport, plan, sweep_problem, workspace_problem
from .grasp import Envelope, GraspCandidate, GraspGeometry, GraspResult, GraspWeights, choose_grasp, grasp_geometry
from .problem import Failure, Geometry, Goal, PlannerOptions, Problem, ProblemError, ShapeSpec, load_problem, problem_from_dict
from .sweep import BranchCurve, GammaSweep, sweep_gamma

__all__ = [
    "load_problem", "problem_from_dict", "plan", "Problem", "ProblemError", "Failure", "Goal", "Geometry", "ShapeSpec",
    "PlannerOptions", "PlanResult", "sweep_problem", "workspace_problem", "WorkspaceReport",
    "sweep_gamma", "GammaSweep", "BranchCurve",
    "choose_grasp", "Envelope", "GraspWeights", "GraspGeometry", "GraspCandidate", "GraspResult",
    "grasp_geometry",
]
