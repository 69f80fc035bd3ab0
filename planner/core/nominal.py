"""The nominal motion a problem defines and when its joint seizes during it: Ruckig's time-optimal,
jerk-limited, phase-synchronized (else time-synchronized) move from rest to rest under the arm's
limits, and the seizure at a time or at the first time the joint reaches an angle (Ruckig's exact
first passage). The loader checks with it that a seizure can happen; the failure stage
(:mod:`planner.stages.failure`) builds the stop from it. (The acceptance re-derives both on its own,
:mod:`planner.verify.reference`.)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory

from robot import Arm
from robot.core.checks import check_joint_number, check_joints, check_scalar
from robot.core.errors import InputError

from .ruckig_calls import ruckig_calculate

#: The Ruckig results that are a motion.
OK = (Result.Working, Result.Finished)


def nominal_motion(arm: Arm, q0, qf) -> Trajectory:
    """Ruckig's rest-to-rest move from ``q0`` to ``qf`` (6,) [rad] under the arm's v/a/j limits."""
    q0 = check_joints(q0, "q0").reshape(6)
    qf = check_joints(qf, "qf").reshape(6)
    inp = InputParameter(6)
    inp.current_position, inp.target_position = q0.tolist(), qf.tolist()
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * 6
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = arm.v_max.tolist(), arm.a_max.tolist(), arm.j_max.tolist()
    inp.synchronization = Synchronization.Phase
    traj = Trajectory(6)
    res = ruckig_calculate(Ruckig(6), inp, traj)
    if res not in OK:
        inp.synchronization = Synchronization.Time  # phase synchronization is not always possible
        res = ruckig_calculate(Ruckig(6), inp, traj)
    if res not in OK:
        raise InputError(f"q0, qf: Ruckig found no point-to-point motion under the arm's limits ({res})")
    return traj


def seizure_time(arm: Arm, q0: Any, qf: Any, joint: int, *, at_time: float | None = None,
                 at_angle: float | None = None, nominal: Trajectory | None = None) -> tuple[float, Trajectory]:
    """When ``joint`` (1..6) seizes during the nominal motion ``q0 → qf``: ``at_time`` [s] (inside
    the motion) or the first time it reaches ``at_angle`` [rad]. Returns ``(t_fail [s], the nominal
    Ruckig trajectory)``; raises :class:`InputError` naming ``at_time`` / ``at_angle`` when the
    seizure cannot happen (the angle is never reached, the time is outside the motion)."""
    joint = check_joint_number(joint)
    if (at_time is None) == (at_angle is None):
        raise InputError("failure: give exactly one of at_time [s] or at_angle [rad]")
    traj = nominal_motion(arm, q0, qf) if nominal is None else nominal
    j = joint - 1
    if at_angle is not None:
        at_angle = check_scalar(at_angle, "at_angle")
        tf = traj.get_first_time_at_position(j, at_angle)
        if tf is None:
            a, b = float(np.asarray(q0, float).reshape(6)[j]), float(np.asarray(qf, float).reshape(6)[j])
            raise InputError(f"at_angle: joint {joint} never reaches {np.degrees(at_angle):.4f}° during the nominal motion "
                             f"(it moves from {np.degrees(a):.4f}° to {np.degrees(b):.4f}°)")
        return float(tf), traj
    t_fail = check_scalar(at_time, "at_time", nonneg=True)
    if not t_fail <= traj.duration:
        raise InputError(f"at_time: {t_fail:g} s is outside the nominal motion [0, {traj.duration:.3f}] s")
    return t_fail, traj
