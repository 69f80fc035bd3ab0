"""The locked arm's Cartesian line (paper eqs 19-20) on one branch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import summary
from planner.paths.line import cartesian_line, line_poses, slerp
from robot import InputError
from robot.model.spatial import pose_error, rot_x, rotation_angle

from .conftest import DEG

Q0_CASE1 = np.array([0, 60, 30, 10, -80, 30]) * DEG
QF = np.array([5, 60, 65, 10, -120, 90]) * DEG


def test_paper_case1_line_reaches_the_goal_exactly_on_one_branch(arm):
    r = cartesian_line(arm, 2, Q0_CASE1, arm.fk(QF), n=100)
    assert r.success, r.reason
    assert len(r.q) == 102 and np.all(r.q[:, 1] == Q0_CASE1[1])
    assert r.position_error <= 1e-9 and r.orientation_error <= 1e-9
    dp, dr = pose_error(arm.fk(r.q[-1]), arm.fk(QF))
    assert dp <= 1e-9 and dr <= 1e-9
    # one branch throughout, small steps, positions exactly on the straight line
    assert r.max_joint_step < 0.05
    p = arm.fk(r.q)[:, :3, 3]
    a, c = p[0], p[-1]
    off = np.linalg.norm(np.cross(p - a, (c - a) / np.linalg.norm(c - a)), axis=1)
    assert off.max() <= 1e-9
    # attitude: the slerped line turned by γ about the tool x axis only
    np.testing.assert_allclose(rotation_angle(r.line, r.targets), np.abs(r.gamma), atol=1e-9)
    assert r.attitude_deviation == pytest.approx(np.abs(r.gamma).max())


def test_waypoint_count_from_max_step(arm):
    r = cartesian_line(arm, 2, Q0_CASE1, arm.fk(QF), max_step=0.01)
    L = np.linalg.norm(arm.fk(QF)[:3, 3] - arm.fk(Q0_CASE1)[:3, 3])
    assert r.success and np.linalg.norm(np.diff(r.line[:, :3, 3], axis=0), axis=1).max() <= 0.01 + 1e-12
    assert len(r.q) == math.ceil(L / 0.01) + 1


def test_goal_on_another_branch_is_reported(arm):
    # the goal's joint vector on the wrist-flipped branch is the same pose: reachable, but the line
    # from a start on S-E+W- can only end on S-E+W-; a goal pose only reachable elsewhere must fail
    q_goal = np.array([-175, 60, 115, 10, 120, -90]) * DEG  # shoulder + branch with joint 2 at 60°
    r = cartesian_line(arm, 2, Q0_CASE1, arm.fk(q_goal), n=50)
    assert not r.success and r.failed_waypoint is not None and "waypoint" in r.reason


def test_infeasible_midway_names_the_waypoint(arm):
    # a line the branch cannot follow with joint 2 at 60° (found by a seeded search): it fails midway
    goal = arm.fk(np.array([141.0, 60.0, -10.3, 98.4, -169.1, 74.5]) * DEG)
    r = cartesian_line(arm, 2, Q0_CASE1, goal, n=60)
    assert not r.success
    assert r.failed_waypoint is not None and 0 < r.failed_waypoint < 61
    assert f"waypoint {r.failed_waypoint} of 61" in r.reason and "at best" in r.reason
    assert r.min_orientation_error is not None and r.min_orientation_error > 0
    assert np.all(np.isfinite(r.q[: r.failed_waypoint])) and np.all(np.isnan(r.q[r.failed_waypoint:]))


def test_slerp_ends_and_midpoint(arm):
    A, B = arm.fk(Q0_CASE1)[:3, :3], arm.fk(QF)[:3, :3]
    R = slerp(A, B, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(R[0], A, atol=1e-15)
    np.testing.assert_allclose(R[2], B, atol=1e-12)
    full = rotation_angle(A, B)
    assert rotation_angle(A, R[1]) == pytest.approx(full / 2) and rotation_angle(R[1], B) == pytest.approx(full / 2)
    W = line_poses(arm.fk(Q0_CASE1), arm.fk(QF), 3)
    assert W.shape == (5, 4, 4)


@pytest.mark.parametrize("kw, word", [(dict(n=0), "n"), (dict(max_step=-1.0), "max_step"), (dict(axis="q"), "axis")])
def test_bad_line_arguments(arm, kw, word):
    with pytest.raises(InputError, match=word):
        cartesian_line(arm, 2, Q0_CASE1, arm.fk(QF) @ rot_x(0.0), **kw)


def test_a_joint_leaving_its_limits_fails_at_the_line_stage(arm):
    """Regression (timing benchmark): joint 4 runs continuously below -180° midway."""
    q0 = np.array([1.9458547314043715, 0.7123800860354081, -2.484878674525013, -2.7213714748894087,
                   2.514985189772223, -0.9788827919302243])
    goal = arm.fk(np.array([2.361196487089425, 0.9405586802004917, -2.484878674525013, -3.0194886093520603,
                            2.103633922872455, -0.7159890964363854]))
    r = cartesian_line(arm, 3, q0, goal, n=100)
    assert not r.success and "joint 4" in r.reason and "outside its limits" in r.reason
    assert r.failed_waypoint is not None and 0 < r.failed_waypoint < 101
    # plan_line is the line alone, whatever the problem's default strategies: no joint move instead
    from planner.stages.pipeline import plan_line

    p = plan_line(arm, 3, q0, goal, n=100)
    assert not p.success and p.stage.value == "path" and "outside its limits" in p.reason
    assert p.problem.planner.paths == ("line",) and [a.strategy for a in p.attempts] == ["line"]
    assert p.selection.tried == ((0, "line", "path"),) and p.selection.winner is None


def test_a_start_at_the_wrist_singularity_plans(arm):
    """Issue 10, item 10: q5 = 0 used to fail with "the start configuration is not among its own IK
    solutions". There θ4 and θ6 turn about one axis: the path first turns them together, the tool
    standing still (a "reorient" phase), then runs the line; the whole is verified."""
    from planner.stages.pipeline import plan_line

    q0 = np.array([0.42581, -0.14345, 1.36639, -2.34827, 0.0, -0.62878])
    d = np.array([0.0, 0.25888, -0.17569, 0.07805, -0.1211, 0.14505])  # joint 1 locked
    line = cartesian_line(arm, 1, q0, arm.fk(q0 + d), n=60)
    assert line.success, line.reason
    assert line.reorient is not None and np.array_equal(line.reorient[0], q0)
    P = arm.fk(line.reorient)
    assert np.abs(P - arm.fk(q0)).max() < 1e-12  # the tool stands still while θ4, θ6 turn
    r = plan_line(arm, 1, q0, arm.fk(q0 + d), n=60)
    assert r.success, r.reason
    assert list(r.phases) == ["reorient", "line"] and r.acceptance.ok
    assert "the path (reorient, then line)" in summary(r)  # the reorient is not counted as the line


def test_a_singular_start_with_a_wrist_joint_locked_leaves_on_the_other_wrist_branch(arm):
    """Start at s5 = 0 with joint 4 locked: θ4 cannot turn to the split its own branch leaves with,
    but the other wrist branch, whose joints are continuous with the start there, can take the line
    (a branch switch through the singular set; this used to be refused)."""
    q0 = np.array([0.42581, -0.14345, 1.36639, -2.34827, 0.0, -0.62878])
    d = np.array([0.1, 0.25888, -0.17569, 0.0, -0.1211, 0.14505])
    line = cartesian_line(arm, 4, q0, arm.fk(q0 + d), n=60)
    assert line.success, line.reason
    assert np.all(line.q[:, 3] == q0[3]) and line.max_joint_step <= 0.2
    dp, dr = pose_error(arm.fk(line.q), line.targets)
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9
    assert np.abs(line.q[0] - q0).max() <= 0.2  # it starts where the arm is


def test_the_near_singular_line_plans():
    """Issue 12's case (tests/data/line_near_singular.json): the paper arm, joint 5 locked, a line that
    exists (the witness: exact roots at every 1%, |γ| ≤ 2.66°) and passes near a singular
    configuration, where the branch's two roots fold (a close pair) and the line crosses from one IK
    branch to another with the joints continuous. It used to fail at waypoint 23."""
    import json
    from pathlib import Path

    from robot import Arm

    case = json.loads((Path(__file__).parent / "data" / "line_near_singular.json").read_text())
    arm = Arm.paper()
    q0 = np.array(case["q_start_rad"])
    line = cartesian_line(arm, 5, q0, np.array(case["T_goal"]))
    assert line.success, line.reason
    assert math.degrees(line.attitude_deviation) <= case["witness_max_abs_gamma_deg"] + 1e-3
    assert line.max_joint_step <= 0.05 and np.all(line.q[:, 4] == q0[4])
    dp, dr = pose_error(arm.fk(line.q), line.targets)
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9
    np.testing.assert_allclose(line.q[-1], case["witness"]["q_rad"][-1], atol=1e-9)


def test_adaptive_steps_follow_the_root_where_coarse_steps_lose_it(monkeypatch):
    """The near-singular line with 10 waypoints: steps that long jump to another root family (the
    joints wrap through a limit); cut finer where that happens, the line plans, every waypoint exact."""
    import json
    from pathlib import Path

    from planner.paths import line as line_mod
    from robot import Arm

    case = json.loads((Path(__file__).parent / "data" / "line_near_singular.json").read_text())
    arm, q0, T = Arm.paper(), np.array(case["q_start_rad"]), np.array(case["T_goal"])
    monkeypatch.setattr(line_mod, "REFINEMENTS", 0)
    assert not cartesian_line(arm, 5, q0, T, n=10).success
    monkeypatch.undo()
    line = cartesian_line(arm, 5, q0, T, n=10)
    assert line.success, line.reason
    assert len(line.q) > 12 and line.max_joint_step <= 0.2
    dp, dr = pose_error(arm.fk(line.q), line.targets)
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9
    d = np.linalg.norm(np.cross(line.line[:, :3, 3] - line.line[0, :3, 3], line.line[-1, :3, 3] - line.line[0, :3, 3]), axis=1)
    assert d.max() <= 1e-12  # the inserted poses lie on the line
    np.testing.assert_allclose(line.q[-1], case["witness"]["q_rad"][-1], atol=1e-9)


#: bench/timing_bench.py's random line "j1 #1" (seed 2016): joint 1 locked, a goal near the
#: stretched elbow. At n = 100 the continuation of the start's branch (S-E+W+) lost its root at the
#: last waypoint, and the line switched to the other elbow's root (0.18 rad away) although the start
#: branch's root still exists there: the tool left the line by 4.828 mm between the two IK
#: solutions and went back along it, and verification refused the plan.
J1_Q0 = np.array([-1.254559533654116, -1.888085515277028, -1.274326365418964, 2.1271237269891223,
                  1.5746114137868217, -1.7898790173083052])
J1_QG = np.array([-1.254559533654116, -2.17165709350202, -1.6245336580964087, 1.6510713062253353,
                  1.1662663502811816, -1.4157639859600006])


def test_a_lost_root_resumes_on_its_own_branch_not_the_other_elbow(arm):
    r = cartesian_line(arm, 1, J1_Q0, arm.fk(J1_QG), n=100)
    assert r.success, r.reason
    assert str(r.branch) == "S-E+W+"                     # the start's branch to the end, as with n = 1000
    steps = np.linalg.norm(np.diff(r.q, axis=0), axis=1)
    assert steps.max() < 0.05 and steps[-1] < 1.5 * steps[-2]  # no jump at the end (it was 0.18 rad)
    finer = cartesian_line(arm, 1, J1_Q0, arm.fk(J1_QG), n=1000)
    np.testing.assert_allclose(r.q[-1], finer.q[-1], atol=1e-9)


def test_the_bench_line_j1_1_is_planned_and_verified(arm):
    from planner.stages.pipeline import plan_line

    r = plan_line(arm, 1, J1_Q0, arm.fk(J1_QG), n=100)
    assert r.success and r.acceptance.ok, r.reason
    assert r.acceptance.figures["path_deviation"] <= 1e-4


def test_a_line_that_ends_in_another_configuration_than_the_grasps_is_refused(tmp_path):
    """An arm with no closed form follows the nearest root along the line and may reach the grasp
    pose on another of its IK solutions than the grasp candidate's (adversarial seed 2026, run 2048:
    joint 6 95.8° away). The plan recorded the candidate's q while the trajectory ended elsewhere
    (verify refused its claims); the line is now refused and the next strategy plans it, verified."""
    from pathlib import Path

    from planner import load_problem, plan
    from planner.output import save_plan
    from planner.output.written import verify_written

    src = Path(__file__).parent / "data" / "puma560_tilted_alpha1.toml"
    p = load_problem(src)
    assert not p.arm.closed_form
    r = plan(p)
    assert r.success and r.path.strategy != "line", r.path.strategy
    line_try = [a for a in r.attempts if a.strategy == "line"]
    assert line_try and "another configuration than the grasp's" in line_try[0].reason
    np.testing.assert_allclose(r.trajectory.q[-1], r.grasp.winner.q, atol=1e-9)
    save_plan(r, tmp_path)
    w = verify_written(tmp_path, p)
    assert w.ok, w.failures
