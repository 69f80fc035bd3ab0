"""The problem's dynamic model for the stages that need it: built once per problem (pinocchio,
:func:`robot.dynamics.dynamics_of`), the joint torque limits the timing keeps
(:class:`planner.timing.TorqueLimits`: the motors', the locked joint's brake's), and the tracking
simulation of a verified plan (:func:`simulate_plan`)."""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.problem.errors import ProblemError
from planner.timing import TorqueLimits
from robot.core.errors import InputError

if TYPE_CHECKING:
    from planner.problem.simulation import SimulationSpec
    from planner.problem.spec import Problem
    from planner.simulation import SimulationResult
    from robot.dynamics import ArmDynamics

_MODELS: "weakref.WeakKeyDictionary[Problem, ArmDynamics]" = weakref.WeakKeyDictionary()


def problem_dynamics(problem: "Problem") -> "ArmDynamics | None":
    """The problem's :class:`robot.dynamics.ArmDynamics` (None without ``dynamics``), built on first
    use and kept while the problem lives."""
    params = problem.dynamics
    if params is None:
        return None
    found = _MODELS.get(problem)
    if found is None:
        from robot.dynamics import dynamics_of

        try:
            found = dynamics_of(problem.arm, params)
        except InputError as exc:
            raise ProblemError(problem.source, "robot.dynamics", str(exc)) from None
        _MODELS[problem] = found
    return found


def torque_limits(problem: "Problem", locked_joint: int | None) -> TorqueLimits | None:
    """The torque limits the timing keeps on a motion with ``locked_joint`` (1..6, its brake's limit;
    None: every joint a motor), or None when the problem gives no torque limit that applies."""
    dyn = problem_dynamics(problem)
    if dyn is None:
        return None
    lim = dyn.params.limits(locked_joint) if locked_joint is not None else np.asarray(dyn.params.torque_max, float)
    if not np.any(np.isfinite(lim)):
        return None
    return TorqueLimits(lambda q, v, a: dyn.rnea(q, v, a, friction=False), dyn.friction, lim)


def simulate_plan(problem: "Problem", plan: Any, spec: "SimulationSpec | None" = None) -> "SimulationResult":
    """The tracking simulation (:func:`planner.simulation.simulate`) of a verified plan — its
    :class:`PlanRecord`, or anything with a ``record`` such as a :class:`PlanResult` — with
    ``spec`` (default: the problem's ``[simulation]``, else the defaults). Raises
    :class:`ProblemError` when the problem has no dynamics to simulate with."""
    from planner.problem.simulation import SimulationSpec
    from planner.simulation import simulate
    from planner.verify.acceptance import PlanRecord

    record = plan if isinstance(plan, PlanRecord) else getattr(plan, "record", None)
    if not isinstance(record, PlanRecord):
        raise InputError(f"plan: expected a PlanRecord or a successful PlanResult, got {type(plan).__name__}", "plan")
    dyn = problem_dynamics(problem)
    if dyn is None:
        raise ProblemError(problem.source, "robot.dynamics", "missing: a simulation needs the arm's dynamics (expected a "
                           "[robot.dynamics] table: preset = \"paper\", links, or an arm read from a URDF with inertials)")
    spec = spec or problem.simulation or SimulationSpec()
    try:
        return simulate(dyn, record.trajectory, spec, joint=problem.failure.joint, angle=record.locked_angle,
                        t_fail=record.t_fail, seize="at_time" if problem.failure.mode == "at_time" else "at_angle")
    except InputError as exc:
        if exc.argument != "spec":
            raise
        raise ProblemError(problem.source, "simulation", str(exc).removeprefix("spec: ")) from None
