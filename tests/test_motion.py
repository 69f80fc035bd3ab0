"""The paper's two trajectory cases end to end: line, jerk-limited timing, independent verification."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Envelope, Failure, Goal, PlannerOptions, Problem, plan, summary
from planner.stages.failure import failure_stop
from planner.stages.grasp import choose_grasp
from planner.stages.pipeline import plan_line
from robot import PAPER_BRANCH
from robot.model.spatial import pose_error

from .conftest import DEG

QF = np.array([5, 60, 65, 10, -120, 90]) * DEG


def _check(arm, r, q_start, T_goal, max_ratio=1.25):
    assert r.success and r.stage == "done", r.reason
    tr = r.trajectory
    assert np.all(tr.q[:, 1] == q_start[1]) and np.all(tr.qd[:, 1] == 0.0)
    dp, dr = pose_error(arm.fk(tr.q[-1]), T_goal)
    assert dp <= 1e-9 and dr <= 1e-9
    for name, lim in (("qd", arm.v_max), ("qdd", arm.a_max), ("qddd", arm.j_max)):
        assert np.all(np.abs(getattr(tr, name)) <= lim * (1 + 1e-6))
    assert r.acceptance.ok and r.acceptance.figures["path_deviation"] <= 1e-4
    assert r.timing.ratio <= max_ratio


def test_paper_case1(arm):
    q0 = np.array([0, 60, 30, 10, -80, 30]) * DEG
    r = plan_line(arm, 2, q0, arm.fk(QF), n=100)
    _check(arm, r, q0, arm.fk(QF))
    assert r.path.line.branch == PAPER_BRANCH
    np.testing.assert_allclose(r.trajectory.q[-1], QF, atol=1e-9)


def test_paper_case2_seizure_during_motion_then_the_line(arm, printed):
    q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
    fs = failure_stop(arm, q0, QF, 2, at_angle=52.0547 * DEG)
    assert fs.success
    # |γ| ≤ 10° at the paper's printed precision: the exact root is -10.0000148° (52.0547° is rounded)
    env = Envelope(gamma_range=(-10.0001 * DEG, 10.0001 * DEG))
    g = choose_grasp(arm, arm.fk(QF), 2, 52.0547 * DEG, envelope=env, q_ref=fs.q_stopped)
    assert g.success and g.winner.branch == PAPER_BRANCH and round(math.degrees(g.winner.gamma), 4) == -10.0
    r = plan_line(arm, 2, fs.q_stopped, g.winner.pose, n=100)
    _check(arm, r, fs.q_stopped, g.winner.pose)
    np.testing.assert_allclose(np.rad2deg(r.trajectory.q[-1]), printed["eq22_qq_deg"], atol=1e-4)


def test_a_line_the_branch_cannot_follow_fails_at_the_line_stage(arm):
    q0 = np.array([0, 60, 30, 10, -80, 30]) * DEG
    goal = arm.fk(np.array([141.0, 60.0, -10.3, 98.4, -169.1, 74.5]) * DEG)
    r = plan_line(arm, 2, q0, goal, n=60)
    assert not r.success and r.stage == "path" and r.trajectory is None and "waypoint" in r.reason


def test_regression_line_the_timing_once_failed(arm):
    """Regression (timing benchmark): a curved joint-2-locked line an earlier timing scheme gave up on."""
    q0 = np.array([-0.8845230242432869, 0.4040683269999832, 0.02116556494621813, 0.9051675851044165,
                   2.6965344137840495, -2.5261009267243635])
    qg = np.array([-1.0475522182137793, 0.4040683269999832, -0.2652237454557964, 1.171535989065736,
                   3.0677340208257746, -2.226094552047])
    r = plan_line(arm, 2, q0, arm.fk(qg), n=100)
    _check(arm, r, q0, arm.fk(qg), max_ratio=1.5)  # a strongly curved joint path: 1.30 x here


def _after_failure(arm, q0, qf, joint, *, n=100, envelope=None, **how):
    """The old plan_after_failure: the arm runs q0 -> qf, the joint fails, the line to the goal FK(qf)."""
    mode = "at_time" if "at_time" in how else "at_angle"
    f = Failure(joint, mode, how.get("at_angle"), how.get("at_time"), nominal_q=qf)
    return plan(Problem(arm, f, q0, Goal(arm.fk(qf), qf), envelope or Envelope(), PlannerOptions(waypoints=n)))


def test_plan_after_failure_joins_nominal_stop_and_line(arm, printed):
    q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
    env = Envelope(gamma_range=(-10.0001 * DEG, 10.0001 * DEG))
    r = _after_failure(arm, q0, QF, 2, at_angle=52.0547 * DEG, envelope=env, n=100)
    assert r.success, r.reason
    tr = r.trajectory
    assert np.all(np.diff(tr.t) > 0)
    np.testing.assert_array_equal(tr.t, np.arange(len(tr)) * 0.004)  # one uniform grid, no short step at the seizure
    k_fail = int(np.searchsorted(tr.t, r.failure.stop.t_fail))
    assert np.all(tr.q[k_fail:, 1] == 52.0547 * DEG) and np.all(tr.qd[k_fail:, 1] == 0.0)  # held after the seizure
    assert np.all(tr.q[:k_fail, 1] < 52.0547 * DEG)  # moving towards it before
    np.testing.assert_allclose(tr.q[0], q0, atol=1e-12)
    np.testing.assert_allclose(np.rad2deg(tr.q[-1]), printed["eq22_qq_deg"], atol=1e-4)
    for name, lim in (("qd", arm.v_max), ("qdd", arm.a_max)):
        assert np.all(np.abs(getattr(tr, name)) <= lim * (1 + 1e-6))
    assert tr.t[-1] == pytest.approx(r.failure.stop.stop.t[-1] + r.timing.trajectory.t[-1])
    assert list(r.phases) == ["nominal", "stop", "line"]


def test_start_velocity_along_the_path_plans_and_across_it_is_refused(arm):
    from planner.timing import JointPath

    q0 = np.array([0, 60, 30, 10, -80, 30]) * DEG
    rest = plan_line(arm, 2, q0, arm.fk(QF), n=100)
    tangent = JointPath(rest.path.line.q, locked_joint=2)(np.zeros(1), 1)[0]
    qd0 = 0.02 * tangent  # moving along the line already
    r = plan_line(arm, 2, q0, arm.fk(QF), n=100, start_qd=qd0)
    assert r.success, r.reason
    np.testing.assert_allclose(r.trajectory.qd[0], qd0, atol=1e-9)
    assert r.timing.lower_bound < rest.timing.lower_bound and r.timing.ratio <= 1.25  # a running start: a lower bound
    assert np.all(r.trajectory.qd[-1] == 0) or np.abs(r.trajectory.qd[-1]).max() < 1e-9
    side = qd0.copy()
    side[3] += 0.01  # a joint-4 velocity the path does not have
    bad = plan_line(arm, 2, q0, arm.fk(QF), n=100, start_qd=side)
    assert not bad.success and "not along the path" in bad.reason and bad.stage == "timing"


def test_joined_verification_catches_a_jump_at_the_seizure(arm):
    from dataclasses import replace

    from planner.verify.acceptance import verify_joined

    q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
    env = Envelope(gamma_range=(-10.0001 * DEG, 10.0001 * DEG))
    r = _after_failure(arm, q0, QF, 2, at_angle=52.0547 * DEG, envelope=env, n=100)
    assert r.success and r.acceptance.ok, r.reason
    tr = r.trajectory
    stop = r.failure.stop
    kw = dict(joint=2, angle=stop.angle, t_fail=stop.t_fail, t_line=float(stop.stop.t[-1]), goal_pose=r.candidate.pose)
    assert verify_joined(arm, tr, **kw).ok
    k = int(np.searchsorted(tr.t, stop.t_fail))
    q = tr.q.copy()
    q[k:, 0] += 0.01  # joint 1 jumps by 0.57° at the seizure
    v = verify_joined(arm, replace(tr, q=q), **kw)
    assert not v.ok and any("seizure" in f and "position jumps" in f for f in v.failures)
    q = tr.q.copy()
    q[k + 5, 1] += 1e-9  # the seized joint creeps
    v = verify_joined(arm, replace(tr, q=q), **kw)
    assert not v.ok and any("moves" in f for f in v.failures)


@pytest.mark.parametrize("how", [dict(at_time=0.0), dict(at_angle=30 * DEG)])
def test_a_failure_at_the_very_start_plans_from_rest(arm, how):
    """The joint fails at t = 0 (or starts at its seizure angle): no nominal samples, a stop from
    rest of one sample; the joined trajectory is the line alone and verifies."""
    q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
    r = _after_failure(arm, q0, q0 + np.array([5, 0, 10, 5, -10, 20]) * DEG, 2, n=60, **how)
    stop = r.failure.stop
    assert stop.success and stop.t_fail == 0.0 and len(stop.nominal) == 0
    assert r.success, r.reason
    assert r.acceptance.ok and np.all(r.trajectory.q[:, 1] == 30 * DEG)


def test_ruckig_error_codes_the_enum_cannot_name_are_reasons(arm):
    """A velocity limit of 1e-9 rad/s: Ruckig returns -101, which its Python enum cannot name; the
    call reports it as a reason. (An arm with such a limit is refused: outside any arm's range.)"""
    from dataclasses import replace

    from ruckig import InputParameter, Ruckig, Trajectory

    from planner.core.ruckig_calls import ruckig_calculate
    from robot.core.errors import InputError

    inp = InputParameter(6)
    inp.current_position, inp.target_position = [0.0] * 6, [0.1] * 6
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1e-9] * 6, arm.a_max.tolist(), arm.j_max.tolist()
    res = ruckig_calculate(Ruckig(6), inp, Trajectory(6))
    assert isinstance(res, str) and "Ruckig error code" in res
    with pytest.raises(InputError, match="v_max: joint 1 has 1e-09, outside any arm's"):
        replace(arm, v_max=np.full(6, 1e-9))
    slow = replace(arm, v_max=np.full(6, 1e-3), a_max=np.full(6, 1e-3), j_max=np.full(6, 1e-2))
    q0 = np.array([0, 60, 30, 10, -80, 30]) * DEG
    r = plan_line(slow, 2, q0, slow.fk(QF), n=50, period=1e-4)  # hours at 0.1 ms: refused before any solver runs
    assert not r.success and r.stage == "timing" and "at least" in r.reason and "1000000 samples" in r.reason, r.reason


@pytest.mark.parametrize("dq_deg", [1e-5, 1e-6, 1e-7, 1e-8])
def test_a_goal_a_hair_away_is_planned(arm, dq_deg):
    """Review 2: a goal 1e-5° to 1e-8° away was infeasible (the spline through waypoints 1e-9 rad
    apart turned their round-off into curvature; TOPP-RA's absolute tolerances swallowed the path)."""
    q0 = QF.copy()
    qg = QF.copy()
    qg[0] += dq_deg * DEG
    r = plan_line(arm, 2, q0, arm.fk(qg), n=100)
    _check(arm, r, q0, arm.fk(qg), max_ratio=math.inf)
    assert len(r.trajectory) >= 50  # still resolved by the samples


@pytest.mark.parametrize("mode", ["at_angle", "at_time"])
def test_a_seizure_at_the_end_of_the_nominal_motion_needs_no_path(arm, mode):
    """Review 2: the joint seizes as the arm arrives at rest on the goal: nothing is left to do, and
    the plan (the nominal motion, a stop of one sample) is verified rather than called infeasible."""
    from planner.core.nominal import nominal_motion

    q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
    nominal = nominal_motion(arm, q0, QF)
    f = Failure(2, "at_angle", QF[1], nominal_q=QF) if mode == "at_angle" else Failure(2, "at_time", time=nominal.duration,
                                                                                        nominal_q=QF)
    p = Problem(arm, f, q0, Goal(arm.fk(QF), QF), Envelope(gamma_range=(-0.1, 0.1)))
    r = plan(p)
    assert r.success, r.reason
    assert "none after the stop" in summary(r)
    np.testing.assert_allclose(r.trajectory.q[-1], QF, atol=1e-12)
