"""Trajectory optimization of the locked arm's line: exact, never worse, better with a tilt tolerance."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from planner.paths.line import cartesian_line
from planner.paths.trajopt import TrajOptWeights, objective, optimize_line
from planner.timing import time_parameterize
from planner.verify.acceptance import verify
from robot import InputError
from robot.fault.gamma import AXES
from robot.model.spatial import pose_error, rot_axis

from .conftest import DEG

Q0_CASE1 = np.array([0, 60, 30, 10, -80, 30]) * DEG
QF = np.array([5, 60, 65, 10, -120, 90]) * DEG
TILT = 2 * DEG


@pytest.fixture(scope="module")
def case1(arm):
    line = cartesian_line(arm, 2, Q0_CASE1, arm.fk(QF), n=100)
    assert line.success, line.reason
    return line


@pytest.fixture(scope="module")
def case2(arm):
    """Paper case 2: joint 2 seizes at 52.0547° on the way to QF; the line to the chosen grasp."""
    from planner.stages.failure import failure_stop
    from planner.stages.grasp import Envelope, choose_grasp

    fs = failure_stop(arm, np.array([0, 30, 30, 10, -80, 30]) * DEG, QF, 2, at_angle=52.0547 * DEG)
    env = Envelope(gamma_range=(-10.0001 * DEG, 10.0001 * DEG))
    g = choose_grasp(arm, arm.fk(QF), 2, 52.0547 * DEG, envelope=env, q_ref=fs.q_stopped)
    line = cartesian_line(arm, 2, fs.q_stopped, g.winner.pose, n=100)
    assert line.success, line.reason
    return line


def _axis_tilt(line, targets, axis):
    """Angle [rad] between the free axes of ``targets`` and ``line`` (M,), computed from scratch."""
    k = AXES[axis]
    a, b = line[:, :3, k], targets[:, :3, k]
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))


def _assert_exact_line(arm, joint, line, res, tilt, axis="x"):
    """Independent checks of an optimized line: on the straight line, locked joint bit-exact, ends
    fixed, tilt within tolerance, exact γ (FK on the reconstructed targets), joint limits."""
    p = res.path
    q = p.q
    T = arm.fk(q)
    assert np.linalg.norm(T[:, :3, 3] - line.line[:, :3, 3], axis=1).max() <= 1e-9
    assert np.all(q[:, joint - 1] == line.q[0, joint - 1])
    assert np.array_equal(q[0], line.q[0]) and np.array_equal(q[-1], line.q[-1])
    dp, dr = pose_error(T[-1], line.targets[-1])
    assert dp <= 1e-9 and dr <= 1e-9
    assert np.all(_axis_tilt(line.line, p.targets, axis) <= tilt * (1 + 1e-9) + 1e-12)
    assert np.all(res.tilt <= tilt * (1 + 1e-9))
    k = AXES[axis]
    u, v = "xyz"[(k + 1) % 3], "xyz"[(k + 2) % 3]
    t1, t2 = res.tilt_angles[:, 0], res.tilt_angles[:, 1]
    rebuilt = line.line @ rot_axis(u, t1) @ rot_axis(v, t2) @ rot_axis(axis, p.gamma)
    np.testing.assert_allclose(rebuilt, p.targets, atol=1e-12)
    dp, dr = pose_error(T, rebuilt)
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9
    assert p.position_error <= 1e-9 and p.orientation_error <= 1e-9
    assert np.all(arm.within_limits(q))
    assert p.max_joint_step < 0.2


# ------------------------------------------------------------------------------------ tilt 0
@pytest.mark.parametrize("weights", [TrajOptWeights(), TrajOptWeights(manipulability=1.0)])
def test_tilt_zero_reproduces_the_continuation(arm, case1, weights):
    res = optimize_line(arm, 2, case1, tilt=0.0, weights=weights)
    assert res.success and not res.improved and res.status == "not_improved", res.reason
    assert "did not improve on continuation" in res.reason
    assert res.nlp_status == "Solve_Succeeded"
    assert abs(res.objective_optimized - res.objective_continuation) <= 1e-9
    assert res.candidate is not None
    np.testing.assert_allclose(res.candidate.q, case1.q, atol=1e-8)
    np.testing.assert_allclose(res.candidate.gamma, case1.gamma, atol=1e-8)
    assert np.all(res.candidate.q[:, 1] == Q0_CASE1[1])
    assert res.path is case1 and np.all(res.tilt == 0.0)


# ------------------------------------------------------------------------------------ tilt 2°
def test_tilt_tolerance_improves_case1_exactly(arm, case1):
    res = optimize_line(arm, 2, case1, tilt=TILT)
    assert res.success and res.improved and res.status == "optimized", res.reason
    assert res.objective_optimized < 0.5 * res.objective_continuation  # ≈ 0.98 vs 6.69: much smoother joints
    _assert_exact_line(arm, 2, case1, res, TILT)
    assert res.tilt.max() == pytest.approx(TILT, rel=1e-6)  # the tolerance is used, and not exceeded
    # the reported objective is the numpy one of the returned joints; terms add up
    J, terms = objective(arm, 2, res.path.q, case1.line, weights=TrajOptWeights())
    assert J == pytest.approx(res.objective_optimized, rel=1e-12) and terms == res.terms_optimized
    assert math.isclose(sum(res.terms_continuation.values()), res.objective_continuation)
    assert res.path.attitude_deviation < case1.attitude_deviation
    assert res.path.branch == case1.branch and res.path.success
    json.dumps(res.to_dict())


def test_tilt_tolerance_never_worse_on_case2(arm, case2):
    res = optimize_line(arm, 2, case2, tilt=TILT)
    assert res.success and res.objective <= res.objective_continuation
    assert res.improved, res.reason
    _assert_exact_line(arm, 2, case2, res, TILT)


@pytest.mark.parametrize("joint, axis, q0, qg", [
    (3, "y", [1.9772, 1.861, -2.4074, 1.0375, -2.494, 0.0168], [1.9266, 1.6236, -2.4074, 1.2825, -2.6408, -0.2639]),
    (6, "z", [-1.7548, 0.9926, -0.2573, 1.4947, -1.3224, -0.9011], [-1.5149, 0.9982, -0.2522, 1.2837, -1.7108, -0.9011]),
])
def test_other_joints_and_axes(arm, joint, axis, q0, qg):
    line = cartesian_line(arm, joint, np.array(q0), arm.fk(np.array(qg)), n=40, axis=axis)
    assert line.success, line.reason
    r0 = optimize_line(arm, joint, line, axis=axis)
    assert r0.candidate is not None and np.abs(r0.candidate.q - line.q).max() <= 1e-8
    res = optimize_line(arm, joint, line, axis=axis, tilt=TILT)
    assert res.improved and res.objective_optimized < res.objective_continuation, res.reason
    _assert_exact_line(arm, joint, line, res, TILT, axis)


# ------------------------------------------------------------------------------------ downstream
def test_optimized_joints_time_and_verify(arm, case1):
    res = optimize_line(arm, 2, case1, tilt=TILT)
    assert res.improved
    p = res.path
    timing = time_parameterize(p.q, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert timing.success and timing.trajectory is not None, timing.reason
    traj = replace(timing.trajectory, pose=arm.fk(timing.trajectory.q))
    ver = verify(arm, traj, start_pose=arm.fk(p.q[0]), goal_pose=arm.fk(QF), line=(p.line[0, :3, 3], p.line[-1, :3, 3]))
    assert ver.ok, ver.failures


# ------------------------------------------------------------------------------------ weights, fallback
def test_manipulability_weight_raises_mean_manipulability(arm, case1):
    # with the positions fixed and only 2° of tilt the lever is small (0.18150 -> 0.18151), but it is there
    lo = optimize_line(arm, 2, case1, tilt=TILT, weights=TrajOptWeights(manipulability=0.0))
    hi = optimize_line(arm, 2, case1, tilt=TILT, weights=TrajOptWeights(manipulability=1000.0))
    assert lo.improved and hi.improved
    m_lo = arm.manipulability(lo.path.q, locked_joint=2).mean()
    m_hi = arm.manipulability(hi.path.q, locked_joint=2).mean()
    assert m_hi > m_lo + 5e-6
    assert hi.terms_optimized["manipulability"] == pytest.approx(-1000.0 * m_hi, rel=1e-12)
    _assert_exact_line(arm, 2, case1, hi, TILT)


def test_failed_nlp_returns_the_continuation(arm, case1):
    res = optimize_line(arm, 2, case1, tilt=TILT, max_iter=1)
    assert res.success and not res.improved and res.status == "nlp_failed"
    assert "did not improve on continuation (nlp status" in res.reason
    assert res.path is case1 and math.isnan(res.objective_optimized) and res.candidate is None
    assert res.objective == res.objective_continuation


def test_objective_is_scale_free_in_the_waypoint_count(arm):
    J = []
    for n in (50, 100):
        line = cartesian_line(arm, 2, Q0_CASE1, arm.fk(QF), n=n)
        J.append(objective(arm, 2, line.q, line.line, weights=TrajOptWeights(gamma=1.0, smooth=1.0))[1])
    for key in ("gamma", "smooth"):
        assert J[0][key] == pytest.approx(J[1][key], rel=0.1)


@pytest.mark.parametrize("tilted, manip", [(False, False), (True, True)])
def test_hand_assembled_derivatives_match_casadi_ad(arm, case1, tilted, manip):
    import casadi as ca

    from planner.paths.trajopt import _solver

    M, N = 7, 5
    nlp = _solver(arm, 2, "x", M, tilted, manip)
    f, g = nlp.get_function("nlp_f"), nlp.get_function("nlp_g")
    x, p = ca.MX.sym("x", 5 * N), ca.MX.sym("p", 16 * N + 15)
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", g.size1_out(0))
    L = lf * f(x, p) + ca.dot(lg, g(x, p))
    ad = ca.Function("ad", [x, p, lf, lg], [ca.gradient(f(x, p), x), ca.jacobian(g(x, p), x), ca.triu(ca.hessian(L, x)[0])])
    rng = np.random.default_rng(3)
    idx = np.linspace(0, len(case1.q) - 1, M).astype(int)
    line = case1.line[idx]
    xv = case1.q[idx[1:-1]][:, [0, 2, 3, 4, 5]].reshape(-1) + rng.normal(0, 0.05, 5 * N)
    pv = np.concatenate([np.transpose(line[1:-1], (0, 2, 1)).reshape(-1), case1.q[0, [0, 2, 3, 4, 5]],
                         case1.q[-1, [0, 2, 3, 4, 5]], [case1.q[0, 1]], [1.0, 0.5, 2.0, 3.0]])
    lgv = rng.normal(size=g.size1_out(0))
    grad, jac, hess = (np.array(ca.densify(v)) for v in ad(xv, pv, 0.7, lgv))
    np.testing.assert_allclose(np.array(nlp.get_function("nlp_grad_f")(xv, pv)[1]).ravel(), grad.ravel(), atol=1e-9)
    np.testing.assert_allclose(np.array(ca.densify(nlp.get_function("nlp_jac_g")(xv, pv)[1])), jac, atol=1e-12)
    np.testing.assert_allclose(np.array(ca.densify(nlp.get_function("nlp_hess_l")(xv, pv, 0.7, lgv))), hess, atol=1e-8)


def test_solver_is_kept_by_the_callers_cache(arm, case1):
    from planner.core.solvers import SolverCache

    cache = SolverCache()
    assert optimize_line(arm, 2, case1, tilt=TILT, solvers=cache).build_time > 0.0
    assert optimize_line(arm, 2, case1, tilt=TILT, solvers=cache).build_time == 0.0 and cache.hits == 1
    assert optimize_line(arm, 2, case1, tilt=TILT).build_time > 0.0  # no cache given: nothing kept between calls


# ------------------------------------------------------------------------------------ misuse
@pytest.mark.parametrize("kw, word", [
    (dict(tilt=-0.01), "tilt"), (dict(tilt=float("nan")), "tilt"), (dict(tilt=2.0), "tilt"),
    (dict(axis="q"), "axis"), (dict(axis="y"), "axis"), (dict(max_iter=0), "max_iter"),
    (dict(jump_threshold=0.0), "jump_threshold"), (dict(weights="heavy"), "weights"),
])
def test_bad_arguments(arm, case1, kw, word):
    with pytest.raises(InputError, match=word):
        optimize_line(arm, 2, case1, **kw)


def test_bad_paths_and_weights(arm, case1):
    with pytest.raises(InputError, match="path"):
        optimize_line(arm, 2, replace(case1, success=False, reason="waypoint 7: no exact γ"))
    with pytest.raises(InputError, match="path"):
        optimize_line(arm, 2, "line")
    with pytest.raises(InputError, match="joint"):
        optimize_line(arm, 3, case1)
    with pytest.raises(InputError, match="joint"):
        optimize_line(arm, 7, case1)
    with pytest.raises(InputError, match="weights.gamma"):
        TrajOptWeights(gamma=-1.0)
    with pytest.raises(InputError, match="weights.smooth"):
        TrajOptWeights(smooth=float("nan"))
