"""A joint that locks while the arm moves: the state at that moment, a jerk-limited stop of the
healthy joints (Ruckig, state to state), and where the arm comes to rest.

The nominal motion is Ruckig's time-optimal, jerk-limited, phase-synchronized point-to-point move
from rest to rest (what the arm was executing). The failure happens at a time or when the failing
joint first reaches a given angle (Ruckig's exact first passage). From then on the failed joint is
held at that angle (its velocity drops to zero, as a seized joint's does), and the other five are
brought from their (q, qd, qdd) to rest by Ruckig's velocity interface with their own limits:
within limits by construction, and each joint's stop is jerk-limited. Never uses
``intermediate_positions`` (it calls a remote server).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from ruckig import ControlInterface, InputParameter, Result, Ruckig, RuckigError, Synchronization, Trajectory

from robot import Arm
from robot.checks import check_joint_number, check_joints, check_scalar
from robot.errors import InputError

from .trajectory import DEFAULT_PERIOD, JointTrajectory

_OK = (Result.Working, Result.Finished)


@dataclass(frozen=True, eq=False)
class FailureStop:
    """``nominal`` (samples before the failure), ``stop`` (from the failure to rest, the failed joint
    held), ``t_fail`` [s], the state then (``q_fail``, ``qd_fail``, ``qdd_fail``), and ``q_stopped``:
    where the arm rests, the start of the fault-tolerant line."""

    success: bool
    reason: str
    joint: int
    angle: float
    t_fail: float
    q_fail: np.ndarray
    qd_fail: np.ndarray
    qdd_fail: np.ndarray
    q_stopped: np.ndarray
    nominal: JointTrajectory
    stop: JointTrajectory


def _sample(traj: Trajectory, t: np.ndarray, t0: float = 0.0) -> tuple[np.ndarray, ...]:
    """q, qd, qdd, and qddd (by the profile's own jerk, from differences of qdd) at times ``t``."""
    q, qd, qdd = (np.array(x) for x in zip(*(traj.at_time(float(x - t0)) for x in t), strict=True))
    return q, qd, qdd


def _jerk(qdd: np.ndarray, h: float) -> np.ndarray:
    """Jerk samples from acceleration samples: the one-sided difference (Ruckig's jerk is piecewise
    constant, so this is the jerk of the interval that starts at each sample)."""
    out = np.zeros_like(qdd)
    out[:-1] = np.diff(qdd, axis=0) / h
    return out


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
    if res not in _OK:
        inp.synchronization = Synchronization.Time  # phase synchronization is not always possible
        res = ruckig_calculate(Ruckig(6), inp, traj)
    if res not in _OK:
        raise InputError(f"q0, qf: Ruckig found no point-to-point motion under the arm's limits ({res})")
    return traj


def ruckig_calculate(otg: Any, inp: Any, traj: Any) -> Any:
    """``otg.calculate`` with every failure as a value: Ruckig raises ``RuckigError`` on bad input,
    and its Python ``Result`` enum cannot name some error codes (e.g. -101, a trajectory duration
    beyond its numerical range, as with a velocity limit of 1e-9), which surfaces as ``ValueError``."""
    try:
        return otg.calculate(inp, traj)
    except RuckigError as exc:
        return f"Ruckig rejected the input: {exc}"
    except ValueError as exc:
        return f"Ruckig error code {str(exc).split(' is not')[0]} (e.g. a duration beyond its numerical range)"


def failure_stop(
    arm: Arm, q0, qf, joint: int, *, at_time: float | None = None, at_angle: float | None = None,
    period: float = DEFAULT_PERIOD,
) -> FailureStop:
    """The arm executes ``q0 → qf``; ``joint`` (1..6) locks ``at_time`` [s] or when it first reaches
    ``at_angle`` [rad]. Returns the samples before, the stop, and the rest configuration."""
    joint = check_joint_number(joint)
    j = joint - 1
    period = check_scalar(period, "period", positive=True)
    if (at_time is None) == (at_angle is None):
        raise InputError("failure: give exactly one of at_time [s] or at_angle [rad]")
    traj = nominal_motion(arm, q0, qf)
    if at_angle is not None:
        at_angle = check_scalar(at_angle, "at_angle")
        tf = traj.get_first_time_at_position(j, at_angle)
        if tf is None:
            raise InputError(f"at_angle: joint {joint} never reaches {np.degrees(at_angle):.4f}° on the way from q0 to qf")
        t_fail = float(tf)
    else:
        t_fail = check_scalar(at_time, "at_time")
        if not 0.0 <= t_fail <= traj.duration:
            raise InputError(f"at_time: {t_fail} s is outside the nominal motion [0, {traj.duration:.3f}] s")
    qf_, qdf, qddf = (np.array(x) for x in traj.at_time(t_fail))
    angle = float(at_angle) if at_angle is not None else float(qf_[j])
    qf_[j] = angle
    # before: the nominal samples strictly before the failure
    tn = np.arange(0.0, t_fail, period)
    if len(tn):
        q, qd, qdd = _sample(traj, tn)
        nominal = JointTrajectory(tn, q, qd, qdd, _jerk(qdd, period))
    else:  # it fails at once (t = 0, or the joint starts at the angle): nothing before
        nominal = _empty()
    # the stop: five healthy joints from their state to rest, the failed one held
    free = [k for k in range(6) if k != j]
    inp = InputParameter(5)
    inp.control_interface = ControlInterface.Velocity
    inp.synchronization = Synchronization.No
    inp.current_position = qf_[free].tolist()
    inp.current_velocity = qdf[free].tolist()
    inp.current_acceleration = qddf[free].tolist()
    inp.target_velocity = inp.target_acceleration = [0.0] * 5
    inp.max_velocity, inp.max_acceleration = arm.v_max[free].tolist(), arm.a_max[free].tolist()
    inp.max_jerk = arm.j_max[free].tolist()
    stop_traj = Trajectory(5)
    res = ruckig_calculate(Ruckig(5), inp, stop_traj)
    if res not in _OK:
        return _failed(joint, angle, t_fail, qf_, qdf, qddf, nominal, f"Ruckig found no stop (result {res})")
    n = int(np.ceil(stop_traj.duration / period)) + 1
    ts = t_fail + period * np.arange(n)
    s5 = _sample(stop_traj, ts, t_fail)
    qs, qds, qdds = (np.zeros((n, 6)) for _ in range(3))
    for full, part in zip((qs, qds, qdds), s5, strict=True):
        full[:, free] = part
    qs[:, j] = angle
    stop = JointTrajectory(ts, qs, qds, qdds, _jerk(qdds, period), locked_joint=joint, locked_angle=angle)
    q_stopped = qs[-1].copy()
    lim_ok = bool(np.all(arm.within_limits(qs)))
    reason = (f"joint {joint} locks at {np.degrees(angle):.4f}° at t = {t_fail:.3f} s; the others stop in "
              f"{stop_traj.duration:.3f} s" + ("" if lim_ok else " but leave their position limits while stopping"))
    return FailureStop(lim_ok, reason, joint, angle, t_fail, qf_, qdf, qddf, q_stopped, nominal, stop)


def _empty() -> JointTrajectory:
    return JointTrajectory(np.empty(0), np.empty((0, 6)), np.empty((0, 6)), np.empty((0, 6)), np.empty((0, 6)))


def _failed(joint, angle, t_fail, q, qd, qdd, nominal, reason) -> FailureStop:
    return FailureStop(False, reason, joint, angle, t_fail, q, qd, qdd, q, nominal, _empty())
