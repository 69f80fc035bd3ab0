"""The γ sweep of a problem (the paper's Figs 5–8): the problem's goal swept with its joint locked at
its angle. The sweep itself is the robot's (:mod:`robot.fault.sweep`, :meth:`robot.fault.locked.LockedArm.sweep`);
its names are handed on here."""

from __future__ import annotations

from typing import Any

from planner.core.nominal import seizure_time
from planner.problem.errors import ProblemError
from robot.core.errors import InputError
from robot.fault.sweep import BranchCurve, GammaSweep, sweep_gamma, sweep_report
from robot.fault.sweep_general import GeneralSweep, SolutionCurve

__all__ = ["BranchCurve", "GammaSweep", "GeneralSweep", "SolutionCurve", "locked_angle", "sweep_gamma", "sweep_problem",
           "sweep_report"]


def locked_angle(problem: Any) -> float:
    """The angle [rad] a problem's failed joint is held at (``at_time``: where the nominal motion has it then)."""
    f = problem.failure
    if f.angle is not None:
        return float(f.angle)
    try:
        t, traj = seizure_time(problem.arm, problem.start_q, problem.nominal_q, f.joint, at_time=f.time)
    except InputError as exc:
        raise ProblemError(problem.source, problem.key("failure", "time"), str(exc).split(": ", 1)[-1]) from None
    return float(traj.at_time(t)[0][f.joint - 1])


def sweep_problem(problem: Any, *, T: Any = None, theta: float | None = None, **kw: Any) -> "GammaSweep | GeneralSweep":
    """The γ sweep (:func:`sweep_gamma`) of a :class:`planner.problem.Problem`'s goal pose (or ``T``,
    e.g. the chosen grasp before its γ turn) with its joint locked at its angle (``theta``, default:
    the problem's, :func:`locked_angle`)."""
    return sweep_gamma(problem.arm, problem.goal.pose if T is None else T, problem.joint, problem.envelope.axis,
                       theta=locked_angle(problem) if theta is None else theta, **kw)
