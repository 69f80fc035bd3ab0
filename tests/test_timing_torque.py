"""Joint torque limits in the timing (planner.timing.torque): TOPP-RA's torque constraint from
pinocchio's RNEA, the check's recomputed torques at every sample, the repairs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.timing import TorqueLimits, time_parameterize
from robot import Arm
from robot.core.errors import InputError
from robot.dynamics import DynamicsParams, dynamics_of, paper_dynamics

ARM = Arm.paper()
Q0 = np.radians([0, 60, 30, 10, -80, 30])
Q1 = np.radians([60, 60, -20, 40, -20, 80])


def _path() -> np.ndarray:
    W = np.linspace(Q0, Q1, 20)
    W += 0.3 * np.sin(np.linspace(0, np.pi, 20))[:, None] * np.array([1, 0, 1, 0, 1, 0])
    W[:, 1] = Q0[1]
    return W


def _limits(dyn, lim) -> TorqueLimits:
    return TorqueLimits(lambda q, v, a: dyn.rnea(q, v, a, friction=False), dyn.friction, lim)


def _time(torque=None, W=None):
    W = _path() if W is None else W
    return time_parameterize(W, ARM.v_max, ARM.a_max, ARM.j_max, period=0.004, locked_joint=2, torque=torque)


@pytest.fixture(scope="module")
def free_run():
    dyn = dynamics_of(ARM, paper_dynamics(ARM, viscous=0.5, coulomb=0.2))
    r = _time()
    assert r.success
    tau = dyn.rnea(r.trajectory.q, r.trajectory.qd, r.trajectory.qdd)
    return dyn, r, np.abs(tau).max(axis=0)


def test_binding_torque_limits_slow_the_motion_and_hold_at_every_sample(free_run):
    dyn, r0, peak = free_run
    lim = np.where(np.arange(6) < 3, 0.5, 3.0) * peak     # the big joints bind, with friction in their torque
    r = _time(_limits(dyn, lim))
    assert r.success, r.reason
    assert r.duration > r0.duration * 1.05
    tr = r.trajectory
    tau = dyn.rnea(tr.q, tr.qd, tr.qdd)            # friction included, recomputed here
    assert np.all(np.abs(tau) <= lim * (1 + 1e-9))
    assert np.max(np.abs(tau) / lim) > 0.98         # it binds: not merely slowed a lot
    assert r.torque_utilization == pytest.approx(np.max(np.abs(tau) / lim), rel=1e-12)
    assert r.jerk_utilization <= 1 + 1e-9 and r.acceleration_utilization <= 1 + 1e-9
    assert np.all(tr.q[:, 1] == Q0[1]) and not np.any(tr.qd[:, 1])
    assert r.toppra_duration > r0.toppra_duration   # the lower bound knows the torques too


def test_limits_that_do_not_bind_change_nothing(free_run):
    dyn, r0, peak = free_run
    r = _time(_limits(dyn, 3.0 * peak))
    assert r.success
    assert r.duration == pytest.approx(r0.duration, abs=1e-9)
    assert r.torque_utilization < 0.5


def test_the_locked_joint_is_held_to_its_brakes_limit(free_run):
    dyn, r0, peak = free_run
    lim = np.full(6, np.inf)
    lim[1] = 0.4 * peak[1]                         # joint 2 is locked: its brake bears the load
    r = _time(_limits(dyn, lim))
    assert r.success, r.reason
    tau = dyn.rnea(r.trajectory.q, r.trajectory.qd, r.trajectory.qdd)
    assert np.abs(tau[:, 1]).max() <= lim[1] * (1 + 1e-9)
    assert r.duration > r0.duration


def test_a_limit_below_the_static_torque_is_infeasible_not_a_wrong_trajectory():
    dyn = dynamics_of(ARM, paper_dynamics(ARM, gravity=[0, 0, -9.81]))
    static = np.abs(dyn.gravity(_path())).max(axis=0)
    lim = np.where(np.arange(6) == 0, static[0] + 100, 0.5 * static)
    lim[0] = np.inf
    r = _time(_limits(dyn, np.where(np.isfinite(lim) & (lim > 0), lim, np.inf)))
    assert not r.success and r.trajectory is None
    assert "TOPP-RA" in r.reason or "torque" in r.reason


def test_coulomb_friction_that_takes_the_whole_limit_is_infeasible_not_an_error():
    dyn = dynamics_of(ARM, paper_dynamics(ARM, coulomb=50.0))
    r = _time(_limits(dyn, np.full(6, 40.0)))
    assert not r.success and r.trajectory is None and r.status == "infeasible_start"
    assert "Coulomb friction 50 N·m takes all of its torque limit 40 N·m" in r.reason


def test_viscous_friction_above_the_limit_at_top_speed_slows_the_joint_instead():
    """b·v_max above the limit: the joint can still move, slower (a speed cap, not a refusal)."""
    dyn = dynamics_of(ARM, paper_dynamics(ARM, viscous=200.0))
    lim = np.full(6, 60.0)
    r = _time(_limits(dyn, lim))
    assert r.success, r.reason
    tr = r.trajectory
    tau = dyn.rnea(tr.q, tr.qd, tr.qdd)
    assert np.all(np.abs(tau) <= lim * (1 + 1e-6))


def test_a_brake_below_the_static_holding_torque_says_so():
    """The brake cannot hold the arm at rest at the path's end: the reason names it, not TOPP-RA."""
    dyn = dynamics_of(ARM, paper_dynamics(ARM, gravity=[0, 0, -9.81]))
    hold = abs(float(dyn.gravity(_path()[-1])[1]))
    lim = np.full(6, np.inf)
    lim[1] = 0.5 * min(hold, abs(float(dyn.gravity(_path()[0])[1])))
    r = _time(_limits(dyn, lim))
    assert not r.success and r.status == "infeasible_start"
    assert "joint 2's brake must hold" in r.reason and "at rest" in r.reason


def test_the_start_speeds_torque_is_checked_at_the_start():
    dyn = dynamics_of(ARM, paper_dynamics(ARM))
    W = _path()
    r0 = time_parameterize(W, ARM.v_max, ARM.a_max, ARM.j_max, period=0.004, locked_joint=2, start_speed=0.05)
    assert r0.success, r0.reason
    lim = np.full(6, 1e-6)
    r = time_parameterize(W, ARM.v_max, ARM.a_max, ARM.j_max, period=0.004, locked_joint=2, start_speed=0.05,
                          torque=_limits(dyn, lim))
    assert not r.success and "at the path's start at 0.05 rad/s" in r.reason


def test_torque_limits_are_checked():
    dyn = dynamics_of(ARM, DynamicsParams(links=paper_dynamics(ARM).links))
    with pytest.raises(InputError, match="torque"):
        _limits(dyn, np.zeros(6))
    with pytest.raises(InputError, match="TorqueLimits"):
        time_parameterize(_path(), ARM.v_max, ARM.a_max, ARM.j_max, locked_joint=2, torque=object())  # type: ignore[arg-type]
    assert math.isnan(_time().torque_utilization)


def test_a_path_of_no_length_is_held_at_rest_within_the_limits_or_infeasible():
    dyn = dynamics_of(ARM, paper_dynamics(ARM, gravity=[0, 0, -9.81]))
    W = np.repeat(_path()[:1], 3, axis=0)
    ok = _time(_limits(dyn, np.full(6, 1e4)), W=W)
    assert ok.success and ok.status == "zero_length"
    hold = abs(float(dyn.gravity(W[0])[1]))
    lim = np.full(6, np.inf)
    lim[1] = 0.5 * hold
    r = _time(_limits(dyn, lim), W=W)
    assert not r.success and "joint 2's brake must hold" in r.reason


def test_viscous_friction_that_would_leave_less_than_the_static_load_caps_the_speed():
    """Limits 15 % above the static loads (90 % of the free motion's peaks where higher): viscous
    friction at top speed would lower joint 4's limit, as TOPP-RA sees it, below its static load,
    and TOPP-RA found the path "not controllable" (at 30 % it passed). The joint's speed is capped
    so friction takes half of what the static load leaves."""
    dyn = dynamics_of(ARM, paper_dynamics(ARM, gravity=[0, 0, -9.81], viscous=0.5))
    tr = _time().trajectory
    peak = np.abs(dyn.rnea(tr.q, tr.qd, tr.qdd)).max(axis=0)
    lim = np.maximum(0.9 * peak, 1.15 * np.abs(dyn.gravity(_path())).max(axis=0))
    lim[1] = np.inf
    r = _time(_limits(dyn, lim))
    assert r.success, r.reason
    t = r.trajectory
    assert np.all(np.abs(dyn.rnea(t.q, t.qd, t.qdd)) <= lim * (1 + 1e-6))
