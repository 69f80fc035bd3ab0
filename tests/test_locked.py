"""IK of the 5-DOF arm with each of the six joints locked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import PAPER_BRANCH, Arm, InputError
from robot.ik.locked import locked_pose
from robot.model.spatial import pose_error, rot_x

from .conftest import DEG, angdiff, random_family_arm, repro

FK_TOL = 1e-9


@pytest.mark.parametrize("joint", range(1, 7))
def test_reachable_poses_solved_exactly_1000_per_joint(arm, joint):
    rng = np.random.default_rng(100 + joint)
    for _ in range(1000):
        q = rng.uniform(-np.pi, np.pi, 6)
        theta = q[joint - 1]
        T = arm.fk(q)
        r = arm.lock(joint, theta).ik(T)
        msg = repro(joint=joint, theta=theta, q=q)
        assert r.success, r.reason + "; " + msg
        assert np.all(r.q[:, joint - 1] == theta), msg  # bit for bit
        dp, dr = pose_error(arm.fk(r.q), T)
        assert dp.max() <= FK_TOL and dr.max() <= FK_TOL, msg
        assert np.any(np.abs(angdiff(r.q, q)).max(axis=1) < 1e-6), "original not among solutions; " + msg


@pytest.mark.parametrize("joint", range(1, 7))
def test_batch_agrees_and_is_exact(arm, joint):
    rng = np.random.default_rng(200 + joint)
    theta = rng.uniform(-np.pi, np.pi)
    Q = rng.uniform(-np.pi, np.pi, (3000, 6))
    Q[:, joint - 1] = theta
    T = arm.fk(Q)
    B = arm.lock(joint, theta).ik_batch(T)
    assert np.all(B.q[..., joint - 1] == theta)
    assert B.exact.any(axis=1).all()
    found = B.exact & (np.abs(angdiff(B.q, Q[:, None])).max(-1) < 1e-6)
    assert found.any(axis=1).all()
    # an exact candidate's kernel residual is ~0, and a candidate with a clearly nonzero one is not exact
    assert np.abs(B.residual[B.exact]).max() < 1e-8
    assert not np.any(B.exact & (np.abs(B.residual) > 1e-6))


def test_random_family_arms_every_joint():
    rng = np.random.default_rng(300)
    for n in range(12):
        a, spec = random_family_arm(rng)
        for joint in range(1, 7):
            Q = rng.uniform(-np.pi, np.pi, (100, 6))
            theta = Q[0, joint - 1]
            Q[:, joint - 1] = theta
            B = a.lock(joint, theta).ik_batch(a.fk(Q))
            found = B.exact & (np.abs(angdiff(B.q, Q[:, None])).max(-1) < 1e-6)
            if not found.any(axis=1).all():
                i = int(np.flatnonzero(~found.any(axis=1))[0])
                pytest.fail(f"arm #{n}, joint {joint}: " + repro(q=Q[i], **spec))


@pytest.mark.parametrize("joint", range(1, 7))
def test_unreachable_returns_closest_with_residual(arm, joint):
    rng = np.random.default_rng(400 + joint)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        theta = float(angdiff(q[joint - 1] + rng.choice([-1, 1]) * rng.uniform(0.2, 0.6), 0.0))  # inside ±180°
        T = arm.fk(q)
        r = arm.lock(joint, theta).ik(T)
        msg = repro(joint=joint, theta=theta, q=q)
        assert not r.success, msg
        assert r.closest is not None and "not reachable" in r.reason
        c = r.closest
        assert c.q[joint - 1] == theta
        dp, dr = pose_error(arm.fk(c.q), T)
        assert math.isclose(dp, c.position_error, abs_tol=1e-12) and math.isclose(dr, c.orientation_error, abs_tol=1e-12)
        assert c.position_error + c.orientation_error > 1e-6, msg
        # no better than any closed-form candidate (least squares starts from them and only descends)
        qc, *_ = locked_pose(arm.kernel_constants, joint - 1, theta, theta, T, 1e-9)
        pc, rc = pose_error(arm.fk(qc), T)
        assert (c.position_error**2 + c.orientation_error**2) <= (pc**2 + rc**2).min() + 1e-12, msg


def test_erratum_e6_paper_formula_silently_misses(arm):
    """The paper's eqs 3-15 with joint 2 at 59.4° on the q3 = 35° target give a joint vector that
    misses by about 8 mm (docs/design.md, E6). Ours says the pose is unreachable."""
    T = arm.fk(np.array([5, 60, 35, 10, -120, 90]) * DEG)
    theta = 59.4 * DEG
    q, f, lab, sing, neq, exact, _ = locked_pose(arm.kernel_constants, 1, theta, theta, T, 1e-9)
    assert not exact.any()
    paper = [k for k in range(4) if tuple(lab[k]) == tuple(PAPER_BRANCH)][0]
    miss = pose_error(arm.fk(q[paper]), T)[0]
    assert 8.0e-3 < miss < 9.0e-3 and math.isclose(abs(f[paper]), miss, rel_tol=1e-9)
    r = arm.lock(2, theta).ik(T)
    assert not r.success and r.closest.position_error > 1e-3


def test_eq22_on_the_rotated_target(arm, printed):
    """Joint 2 at 52.0547°, target rotated −10° about tool x: within the printed digits of eq. 22.
    (52.0547° is itself rounded, so the −10° pose is reachable only to ~1e-7; exact roots are the
    γ-search's job.)"""
    T = arm.fk(np.array([5, 60, 65, 10, -120, 90]) * DEG) @ rot_x(-10 * DEG)
    r = arm.lock(2, 52.0547 * DEG).ik(T)
    assert not r.success and r.closest.position_error < 1e-6
    on_paper_branch = [c for c in r.nearest if c.branch == PAPER_BRANCH]
    np.testing.assert_array_equal(np.round(np.rad2deg(on_paper_branch[0].q), 4), printed["eq22_qq_deg"])


def test_locked_solutions_respect_limits():
    a = Arm.paper(q_min=np.full(6, -2.0), q_max=np.full(6, 2.0))
    q = np.array([0.3, 0.8, 0.5, -0.4, 1.1, 0.2])
    r = a.lock(3, q[2]).ik(a.fk(q))
    assert r.success and np.all(a.within_limits(r.q))
    # exact solutions that exist but violate another joint's limit
    wide = Arm.paper()
    q2 = np.array([0.3, 0.8, 0.5, -0.4, 1.1, 0.2])
    q2[3] = 2.5
    r2 = a.lock(2, q2[1]).ik(wide.fk(q2))
    assert not r2.success and "limit" in r2.reason and len(r2.solutions.out_of_limits) >= 1
    # a joint cannot be locked outside its own limits: that is misuse, named
    with pytest.raises(InputError, match="angle: 2.5 rad is outside joint 2's limits"):
        a.lock(2, 2.5)


def test_locked_fk_and_full(arm):
    L = arm.lock(4, 0.3)
    qf = np.array([0.1, 0.2, 0.3, 0.5, 0.6])
    np.testing.assert_array_equal(L.full(qf), [0.1, 0.2, 0.3, 0.3, 0.5, 0.6])
    np.testing.assert_allclose(L.fk(qf), arm.fk(L.full(qf)))


def test_fk_confirm_decides_bit_for_bit_as_fk_error(arm):
    """The compiled FK re-check of locked candidates (kernels.confirm: the arm's own DH chain product,
    separate code from the IK algebra) gives exactly fk_error's errors: a tolerance equal to the
    worse error accepts, the next float below refuses."""
    from robot.ik.kernels import confirm, fk_error

    K = arm.kernel_constants
    rng = np.random.default_rng(4)
    sc, ex = np.empty((4, 4, 4)), np.empty(1, bool)
    for _ in range(300):
        q = rng.uniform(-3, 3, (1, 6))
        T = arm.fk(q[0] + rng.normal(0, 1e-9, 6))
        tol = max(fk_error(K, q[0], T, sc))
        confirm(K, q, T, tol, ex, sc)
        assert ex[0]
        confirm(K, q, T, np.nextafter(tol, 0), ex, sc)
        assert not ex[0]


@pytest.mark.parametrize("joint", range(1, 7))
def test_locked_fast_path_answers_as_the_full_path(arm, joint):
    """LockedArm.ik of a float64 (4, 4) array takes one compiled call (locked_fast); a list goes the full
    path: the same result bit for bit on reachable, unreachable and singular poses."""
    rng = np.random.default_rng(joint)
    th = float(rng.uniform(-3, 3))
    L = arm.lock(joint, th)
    Q = rng.uniform(-math.pi, math.pi, (120, 6))
    Q[:, joint - 1] = th
    Q[100:, joint - 1] += 0.01  # not reachable with the joint at th
    if joint != 5:
        Q[:20, 4] = 0.0
    for t in arm.fk(Q):
        a, b = L.ik(t), L.ik(t.tolist())
        assert (a.success, a.reason, a.joint, a.angle, a.branch) == (b.success, b.reason, b.joint, b.angle, b.branch)
        assert np.array_equal(a.q, b.q) and a.q.shape == b.q.shape
        assert np.array_equal(a.solutions.singular, b.solutions.singular)
        assert a.solutions.out_of_limits.shape == b.solutions.out_of_limits.shape and len(a.nearest) == len(b.nearest)
