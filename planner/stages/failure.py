"""A joint that locks while the arm moves: the state at that moment, a jerk-limited stop of the
healthy joints (Ruckig, state to state), and where the arm comes to rest.

The nominal motion is Ruckig's time-optimal, jerk-limited, phase-synchronized point-to-point move
from rest to rest (what the arm was executing; defined once, in :mod:`planner.core.nominal`). The
failure happens at a time or when the failing joint first reaches a given angle (Ruckig's exact
first passage). From then on the failed joint is held at that angle (its velocity drops to zero,
as a seized joint's does), and the other five are brought from their (q, qd, qdd) to rest by
Ruckig's velocity interface with their own limits: within limits by construction, and each joint's
stop is jerk-limited. Never uses ``intermediate_positions`` (it calls a remote server).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ruckig import ControlInterface, InputParameter, Ruckig, Synchronization, Trajectory

from planner.core.nominal import OK as _OK
from planner.core.nominal import seizure_time
from planner.core.ruckig_calls import ruckig_calculate
from planner.core.trajectory import DEFAULT_PERIOD, MAX_SAMPLES, JointTrajectory
from robot import Arm
from robot.core.checks import check_joint_number, check_scalar

__all__ = ["FailureStop", "failure_stop"]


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


def _grid(t0: float, t1: float, h: float) -> np.ndarray:
    """Grid times k·h with t0 ≤ k·h ≤ t1 (a grid time within 1e-9 h of t0 counts as t0's)."""
    k0 = math.ceil(t0 / h - 1e-9)
    k1 = math.floor(t1 / h + 1e-9)
    return np.arange(k0, k1 + 1) * h


def failure_stop(
    arm: Arm, q0, qf, joint: int, *, at_time: float | None = None, at_angle: float | None = None,
    period: float = DEFAULT_PERIOD,
) -> FailureStop:
    """The arm executes ``q0 → qf``; ``joint`` (1..6) locks ``at_time`` [s] or when it first reaches
    ``at_angle`` [rad]. Returns the samples before, the stop, and the rest configuration.

    Every sample lies on the grid t_k = k·``period``: the nominal samples strictly before the
    seizure, the stop's from the first grid time at or after it to the first grid time at or
    after the healthy joints come to rest (so the fault-tolerant path starts on the grid too)."""
    joint = check_joint_number(joint)
    j = joint - 1
    h = check_scalar(period, "period", positive=True)
    t_fail, traj = seizure_time(arm, q0, qf, joint, at_time=at_time, at_angle=at_angle)
    if max(t_fail, traj.duration) / h > MAX_SAMPLES:
        q_ = np.asarray(q0, float).reshape(6)
        why = (f"the nominal motion lasts {traj.duration:.4g} s: more than {MAX_SAMPLES:,} samples at the period {h:g} s "
               "(are the limits that small?)")
        return _failed(joint, float(q_[j]), t_fail, q_, np.zeros(6), np.zeros(6), _empty(), why)
    qf_, qdf, qddf = (np.array(x) for x in traj.at_time(t_fail))
    angle = float(at_angle) if at_angle is not None else float(qf_[j])
    qf_[j] = angle
    tn = np.arange(math.ceil(t_fail / h - 1e-9)) * h  # the grid strictly before the seizure
    if len(tn):
        q, qd, qdd = _sample(traj, tn)
        nominal = JointTrajectory(tn, q, qd, qdd, _jerk(qdd, h), phase=np.full(len(tn), "nominal"))
    else:  # it fails at once (t = 0, or the joint starts at the angle): nothing before
        nominal = _empty()
    free = [k for k in range(6) if k != j]
    stop_traj = Trajectory(5)
    res = ruckig_calculate(Ruckig(5), _stop_input(arm, free, qf_, qdf, qddf), stop_traj)
    if res not in _OK:
        return _failed(joint, angle, t_fail, qf_, qdf, qddf, nominal, f"Ruckig found no stop (result {res})")
    if stop_traj.duration / h > MAX_SAMPLES:
        return _failed(joint, angle, t_fail, qf_, qdf, qddf, nominal, f"the stop lasts {stop_traj.duration:.4g} s: more "
                       f"than {MAX_SAMPLES:,} samples at the period {h:g} s")
    t_rest = t_fail + stop_traj.duration
    ts = _grid(t_fail, t_rest, h)
    if len(ts) == 0 or ts[-1] < t_rest - 1e-9 * h:
        ts = np.append(ts, (round(ts[-1] / h) + 1) * h if len(ts) else math.ceil(t_fail / h - 1e-9) * h)
    s5 = _sample(stop_traj, np.maximum(ts, t_fail), t_fail)
    qs, qds, qdds = (np.zeros((len(ts), 6)) for _ in range(3))
    for full, part in zip((qs, qds, qdds), s5, strict=True):
        full[:, free] = part
    qs[:, j] = angle
    stop = JointTrajectory(ts, qs, qds, qdds, _jerk(qdds, h), locked_joint=joint, locked_angle=angle,
                           phase=np.full(len(ts), "stop"))
    q_stopped = qs[-1].copy()
    lim_ok = bool(np.all(arm.within_limits(qs)))
    reason = (f"joint {joint} locks at {np.degrees(angle):.4f}° at t = {t_fail:.3f} s; the others stop in "
              f"{stop_traj.duration:.3f} s" + ("" if lim_ok else " but leave their position limits while stopping"))
    return FailureStop(lim_ok, reason, joint, angle, t_fail, qf_, qdf, qddf, q_stopped, nominal, stop)


def _stop_input(arm: Arm, free: list[int], q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> InputParameter:
    """Ruckig's velocity interface: the five healthy joints from their state to rest, own limits."""
    inp = InputParameter(5)
    inp.control_interface = ControlInterface.Velocity
    inp.synchronization = Synchronization.No
    inp.current_position = q[free].tolist()
    inp.current_velocity = qd[free].tolist()
    inp.current_acceleration = qdd[free].tolist()
    inp.target_velocity = inp.target_acceleration = [0.0] * 5
    inp.max_velocity, inp.max_acceleration = arm.v_max[free].tolist(), arm.a_max[free].tolist()
    inp.max_jerk = arm.j_max[free].tolist()
    return inp


def _empty() -> JointTrajectory:
    return JointTrajectory(np.empty(0), np.empty((0, 6)), np.empty((0, 6)), np.empty((0, 6)), np.empty((0, 6)))


def _failed(joint, angle, t_fail, q, qd, qdd, nominal, reason) -> FailureStop:
    return FailureStop(False, reason, joint, angle, t_fail, q, qd, qdd, q, nominal, _empty())
