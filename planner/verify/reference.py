"""The acceptance's own re-derivation, from the problem alone, of what a plan must contain before its
path and where its path must end — written apart from the planner's code (:mod:`planner.failure`,
:mod:`planner.envelope`), so a bug there is not repeated here.

The problem format defines the nominal motion as Ruckig's phase-synchronized (else
time-synchronized), jerk-limited, rest-to-rest move from the start to the nominal end under the
arm's limits, the seizure as the given time or the first time the joint reaches the given angle,
and the stop as Ruckig's velocity-interface move of the five healthy joints from their state at
the seizure to rest, each under its own limits. The grasp is T0 · Trans(s·e_axis) · R_u(t1) ·
R_v(t2) · R_axis(γ) around the nominal goal T0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from ruckig import ControlInterface, InputParameter, Result, Ruckig, Synchronization, Trajectory

from robot.model.spatial import AXES, rot_axis, translation

if TYPE_CHECKING:
    from planner.problem.spec import Problem

_OK = (Result.Working, Result.Finished)


def grasp_pose(problem: "Problem", gamma: float, slide: float, tilt: tuple[float, float]) -> np.ndarray:
    """The grasp pose ``(4, 4)`` the envelope's parameters name, around the problem's nominal goal."""
    k = AXES[problem.envelope.axis]
    e = np.zeros(3)
    e[k] = slide
    u, v = "xyz"[(k + 1) % 3], "xyz"[(k + 2) % 3]
    return problem.goal.pose @ translation(e) @ rot_axis(u, tilt[0]) @ rot_axis(v, tilt[1]) @ rot_axis(problem.envelope.axis, gamma)


@dataclass(frozen=True, eq=False)
class Prefix:
    """The motion before the path: the seizure time ``t_fail`` [s] and the angle the joint is held
    at [rad]; ``state(t)`` the reference (q, qd, qdd) ``(6,)`` each at any time up to the rest;
    ``t_rest`` [s] when the healthy joints come to rest, ``t_path`` [s] the first grid time at or
    after it (where the path starts). ``error`` says why there is no such motion (else "")."""

    t_fail: float
    angle: float
    t_rest: float
    t_path: float
    nominal: Any
    stop: Any
    joint: int
    q_fail: np.ndarray
    error: str = ""

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if t < self.t_fail:
            return tuple(np.array(x) for x in self.nominal.at_time(t))  # type: ignore[return-value]
        q, qd, qdd = np.zeros(6), np.zeros(6), np.zeros(6)
        free = [i for i in range(6) if i != self.joint - 1]
        sq, sqd, sqdd = (np.array(x) for x in self.stop.at_time(min(t, self.t_rest) - self.t_fail))
        q[free], qd[free], qdd[free] = sq, sqd, sqdd
        q[self.joint - 1] = self.angle
        return q, qd, qdd


def _nominal(problem: "Problem") -> tuple[Any, str]:
    arm = problem.arm
    inp = InputParameter(6)
    inp.current_position, inp.target_position = problem.start_q.tolist(), np.asarray(problem.nominal_q).tolist()
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * 6
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = arm.v_max.tolist(), arm.a_max.tolist(), arm.j_max.tolist()
    for sync in (Synchronization.Phase, Synchronization.Time):
        inp.synchronization = sync
        out = Trajectory(6)
        try:
            if Ruckig(6).calculate(inp, out) in _OK:
                return out, ""
        except Exception as exc:
            why = str(exc)
        else:
            why = "no phase- or time-synchronized motion"
    return None, f"the problem's nominal motion cannot be derived ({why})"


def prefix(problem: "Problem") -> Prefix:
    """The problem's motion before the path (a failure during motion only)."""
    f, arm = problem.failure, problem.arm
    j = f.joint - 1
    nominal, why = _nominal(problem)
    none = Prefix(math.nan, math.nan, math.nan, math.nan, None, None, f.joint, np.zeros(6), why)
    if nominal is None:
        return none
    if f.mode == "at_angle":
        t_fail = nominal.get_first_time_at_position(j, float(f.angle))  # type: ignore[arg-type]
        if t_fail is None:
            return Prefix(math.nan, math.nan, math.nan, math.nan, None, None, f.joint, np.zeros(6),
                          "the problem's joint never reaches its seizure angle")
        t_fail = float(t_fail)
    else:
        t_fail = float(f.time)  # type: ignore[arg-type]
    q, qd, qdd = (np.array(x) for x in nominal.at_time(t_fail))
    angle = float(f.angle) if f.angle is not None and f.mode == "at_angle" else float(q[j])
    free = [i for i in range(6) if i != j]
    inp = InputParameter(5)
    inp.control_interface, inp.synchronization = ControlInterface.Velocity, Synchronization.No
    inp.current_position, inp.current_velocity, inp.current_acceleration = q[free].tolist(), qd[free].tolist(), qdd[free].tolist()
    inp.target_velocity = inp.target_acceleration = [0.0] * 5
    inp.max_velocity, inp.max_acceleration = arm.v_max[free].tolist(), arm.a_max[free].tolist()
    inp.max_jerk = arm.j_max[free].tolist()
    stop = Trajectory(5)
    try:
        ok = Ruckig(5).calculate(inp, stop) in _OK
    except Exception:
        ok = False
    if not ok:
        return Prefix(t_fail, angle, math.nan, math.nan, nominal, None, f.joint, q, "the problem's stop cannot be derived")
    h = problem.planner.period
    t_rest = t_fail + float(stop.duration)
    k = math.ceil(t_rest / h - 1e-9)
    return Prefix(t_fail, angle, t_rest, k * h, nominal, stop, f.joint, q)
