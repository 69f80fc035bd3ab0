"""ftplan's task level: problems, the planning pipeline (failure → grasp → path → timing →
acceptance), the fault-tolerance angle γ (sweep, roots, grasp choice), verification, files, the CLI
and plots. A run's result is data (:class:`PlanResult`); :func:`summary` and :func:`plan_dict`
read it for people and for plan.json, :func:`save_plan` writes what ``ftplan plan`` writes. It
builds on :mod:`robot`, which knows arms and nothing of tasks (``docs/design.md``).

Names are imported when first used, so ``import planner`` is cheap (the CLI's ``--help`` and
``check`` pay for no solver); plotting lives in :mod:`planner.plots` and imports matplotlib only
when a plot is drawn.
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # what the lazy names below are, for type checkers
    from planner.analysis.sweep import BranchCurve, GammaSweep, sweep_gamma, sweep_problem
    from planner.analysis.workspace import WorkspaceReport, workspace_problem
    from planner.core.results import GraspCandidate, GraspResult, PlanResult
    from planner.core.solvers import SolverCache
    from planner.core.status import Stage, Status
    from planner.mission_atlas.api import Atlas, atlas
    from planner.output.summary import plan_dict, summary
    from planner.output.writers import save_plan
    from planner.problem.envelope import Envelope, GraspWeights
    from planner.problem.errors import ProblemError
    from planner.problem.loader import load_problem, problem_from_dict
    from planner.problem.mission import load_mission
    from planner.problem.mission_spec import Mission
    from planner.problem.simulation import SimulationSpec
    from planner.problem.spec import ClearanceOptions, Failure, Geometry, Goal, PlannerOptions, Problem, ShapeSpec
    from planner.simulation import SimulationResult
    from planner.stages.dynamics import simulate_plan
    from planner.stages.grasp import GraspGeometry, choose_grasp, grasp_geometry
    from planner.stages.pipeline import ProgressEvent, plan, plan_line
    from planner.verify.acceptance import PlanRecord, Verification, verify_plan

_WHERE = {
    "atlas": "mission_atlas.api", "Atlas": "mission_atlas.api",
    "load_problem": "problem.loader", "problem_from_dict": "problem.loader",
    "load_mission": "problem.mission", "Mission": "problem.mission_spec",
    "Problem": "problem.spec", "ProblemError": "problem.errors", "ClearanceOptions": "problem.spec",
    "Failure": "problem.spec", "Goal": "problem.spec",
    "Geometry": "problem.spec",
    "ShapeSpec": "problem.spec", "PlannerOptions": "problem.spec",
    "Envelope": "problem.envelope", "GraspWeights": "problem.envelope",
    "plan": "stages.pipeline", "plan_line": "stages.pipeline", "ProgressEvent": "stages.pipeline",
    "PlanResult": "core.results", "Stage": "core.status", "Status": "core.status",
    "verify_plan": "verify.acceptance", "Verification": "verify.acceptance", "PlanRecord": "verify.acceptance",
    "SolverCache": "core.solvers", "save_plan": "output.writers",
    "summary": "output.summary", "plan_dict": "output.summary",
    "sweep_gamma": "analysis.sweep", "sweep_problem": "analysis.sweep", "GammaSweep": "analysis.sweep", "BranchCurve": "analysis.sweep",
    "workspace_problem": "analysis.workspace", "WorkspaceReport": "analysis.workspace",
    "choose_grasp": "stages.grasp", "GraspCandidate": "core.results", "GraspResult": "core.results", "GraspGeometry": "stages.grasp",
    "grasp_geometry": "stages.grasp",
    "simulate_plan": "stages.dynamics", "SimulationSpec": "problem.simulation", "SimulationResult": "simulation",
}
__all__ = [
    "Atlas", "BranchCurve", "ClearanceOptions", "Envelope", "Failure", "GammaSweep", "Geometry", "Goal", "GraspCandidate",
    "GraspGeometry", "GraspResult", "GraspWeights", "Mission", "PlanRecord", "PlanResult", "PlannerOptions", "Problem",
    "ProblemError", "ProgressEvent", "ShapeSpec", "SimulationResult", "SimulationSpec", "SolverCache", "Stage", "Status",
    "Verification",
    "WorkspaceReport", "atlas", "choose_grasp", "grasp_geometry", "load_mission", "load_problem", "plan", "plan_line",
    "plan_dict", "problem_from_dict", "save_plan", "simulate_plan", "summary", "sweep_gamma", "sweep_problem", "verify_plan",
    "workspace_problem",
]


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    if name == "__version__":
        from planner.core.version import ftplan_version

        return ftplan_version()
    raise AttributeError(f"module 'planner' has no attribute {name!r}")
