"""The problem's dynamic model for the stages that need it: built once per problem (pinocchio,
:func:`robot.dynamics.dynamics_of`), and the joint torque limits the timing keeps
(:class:`planner.timing.TorqueLimits`: the motors', the locked joint's brake's)."""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

import numpy as np

from planner.problem.errors import ProblemError
from planner.timing import TorqueLimits
from robot.core.errors import InputError

if TYPE_CHECKING:
    from planner.problem.spec import Problem
    from robot.dynamics import ArmDynamics

_MODELS: "weakref.WeakKeyDictionary[Problem, ArmDynamics]" = weakref.WeakKeyDictionary()


def problem_dynamics(problem: "Problem") -> "ArmDynamics | None":
    """The problem's :class:`robot.dynamics.ArmDynamics` (None without ``dynamics``), built on first
    use and kept while the problem lives."""
    params = getattr(problem, "dynamics", None)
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
