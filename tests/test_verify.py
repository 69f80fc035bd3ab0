"""The independent verifier catches what a generator could get wrong."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner.trajectory import JointTrajectory
from planner.verify import verify


def _quintic(arm, q0, q1, T, dt=0.004, locked=None):
    """Rest-to-rest quintic in joint space: exact derivatives."""
    t = np.arange(0.0, T + 1e-12, dt)
    s = t / T
    p = 10 * s**3 - 15 * s**4 + 6 * s**5
    dp = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
    ddp = (60 * s - 180 * s**2 + 120 * s**3) / T**2
    dddp = (60 - 360 * s + 360 * s**2) / T**3
    d = q1 - q0
    tr = JointTrajectory(t, q0 + p[:, None] * d, dp[:, None] * d, ddp[:, None] * d, dddp[:, None] * d,
                         locked_joint=locked, locked_angle=None if locked is None else float(q0[locked - 1]))
    return tr


def test_a_good_trajectory_passes(arm):
    q0, q1 = np.array([0.1, 1.0, 0.5, 0.2, -1.0, 0.3]), np.array([0.3, 1.0, 0.8, 0.1, -1.3, 0.6])
    tr = _quintic(arm, q0, q1, 6.0, locked=2)
    v = verify(arm, tr, start_pose=arm.fk(q0), goal_pose=arm.fk(q1))
    assert v.ok, v.failures
    assert 0 < v.figures["velocity_utilization"] < 1 and v.figures["locked_joint_motion"] == 0.0


@pytest.mark.parametrize("break_it, word", [
    (lambda tr: dataclasses.replace(tr, qd=tr.qd * 50), "velocity"),
    (lambda tr: dataclasses.replace(tr, qddd=tr.qddd * 0.0 + 100.0), "jerk"),
    (lambda tr: dataclasses.replace(tr, qd=tr.qd * 0.5), "disagrees"),
    (lambda tr: dataclasses.replace(tr, q=tr.q + np.r_[0, 1e-12, 0, 0, 0, 0]), "locked joint"),
    (lambda tr: dataclasses.replace(tr, t=tr.t + np.r_[np.zeros(10), 1e-4, np.zeros(len(tr.t) - 11)]), "uniform"),
    (lambda tr: dataclasses.replace(tr, q=tr.q.copy() * np.nan), "NaN"),
])
def test_broken_trajectories_fail(arm, break_it, word):
    q0, q1 = np.array([0.1, 1.0, 0.5, 0.2, -1.0, 0.3]), np.array([0.3, 1.0, 0.8, 0.1, -1.3, 0.6])
    v = verify(arm, break_it(_quintic(arm, q0, q1, 6.0, locked=2)))
    assert not v.ok and any(word in f for f in v.failures), v.failures


def test_too_fast_fails_by_finite_differences_too(arm):
    q0, q1 = np.zeros(6), np.full(6, 1.0)
    v = verify(arm, _quintic(arm, q0, q1, 0.5))
    assert not v.ok and any("finite differences" in f for f in v.failures)


def test_line_deviation_and_goal_are_checked(arm):
    q0, q1 = np.array([0.1, 1.0, 0.5, 0.2, -1.0, 0.3]), np.array([0.3, 1.0, 0.8, 0.1, -1.3, 0.6])
    tr = _quintic(arm, q0, q1, 6.0)
    a, c = arm.fk(q0)[:3, 3], arm.fk(q1)[:3, 3]
    v = verify(arm, tr, line=(a, c), goal_pose=arm.fk(q0))  # a joint-space move is no straight line
    assert not v.ok
    assert any("straight line" in f for f in v.failures) and any("goal pose" in f for f in v.failures)
