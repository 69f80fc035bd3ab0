"""Closed-form 6-DOF IK: every branch FK-correct, the original among the solutions, labels,
limits and equivalents, singular poses, arms of the whole family."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import BRANCHES, PAPER_BRANCH, Arm, Branch
from robot.model.spatial import pose_error

from .conftest import DEG, angdiff, random_family_arm, repro

FK_TOL = 1e-9


def _check_batch(arm: Arm, Q: np.ndarray, label: str) -> None:
    T = arm.fk(Q)
    B = arm.ik_batch(T)
    assert B.q.shape == (len(Q), 8, 6)
    assert np.all(np.isfinite(B.q))
    dp, dr = pose_error(arm.fk(B.q), T[:, None])
    bad = B.reachable & ((dp > FK_TOL) | (dr > FK_TOL))
    if bad.any():
        i, k = np.argwhere(bad)[0]
        pytest.fail(f"{label}: branch {BRANCHES[k]} misses by {dp[i, k]:.3g} m, {dr[i, k]:.3g} rad; " + repro(q=Q[i]))
    found = (np.abs(angdiff(B.q, Q[:, None])).max(-1) < 1e-6) & B.reachable
    missing = ~found.any(axis=1)
    if missing.any():
        i = int(np.flatnonzero(missing)[0])
        pytest.fail(f"{label}: original q not among {B.reachable[i].sum()} solutions; " + repro(q=Q[i]))


def test_paper_arm_10k_random(arm):
    Q = np.random.default_rng(2026).uniform(-np.pi, np.pi, (10_000, 6))
    _check_batch(arm, Q, "paper arm")


def test_random_family_arms():
    rng = np.random.default_rng(7)
    for n in range(40):
        a, spec = random_family_arm(rng)
        assert a.family is not None, repro(**spec)
        Q = rng.uniform(-np.pi, np.pi, (250, 6))
        _check_batch(a, Q, f"family arm #{n} {spec['rows']}")


def test_single_pose_matches_batch(arm):
    rng = np.random.default_rng(8)
    Q = rng.uniform(-np.pi, np.pi, (200, 6))
    T = arm.fk(Q)
    B = arm.ik_batch(T)
    for i in range(len(Q)):
        s = arm.ik(T[i])
        assert s.method == "opw"
        want = B.q[i][B.valid[i]]
        assert len(s.q) == len(want), repro(q=Q[i])
        np.testing.assert_array_equal(s.q, want)
        assert list(s.branch) == [BRANCHES[k] for k in np.flatnonzero(B.valid[i])]


def test_paper_terminal_state_on_paper_branch(arm):
    q = np.array([5, 60, 65, 10, -120, 90]) * DEG
    s = arm.ik(arm.fk(q))
    assert len(s) == 8 and s.success
    np.testing.assert_allclose(s.of_branch(PAPER_BRANCH)[0], q, atol=1e-12)


def test_branch_labels_are_as_documented(arm):
    # wrist label = sign of sin(q5); wrist flip pairs share q1..q3
    q = np.random.default_rng(9).uniform(-np.pi, np.pi, (500, 6))
    B = arm.ik_batch(arm.fk(q))
    w = np.array([b.wrist for b in BRANCHES])
    s5 = np.sin(B.q[..., 4])
    ok = B.reachable & (np.abs(s5) > 1e-9)
    assert np.all(np.sign(s5[ok]) == np.broadcast_to(w, s5.shape)[ok])
    np.testing.assert_allclose(B.q[:, 0::2, :3], B.q[:, 1::2, :3])
    assert str(Branch(-1, 1, -1)) == "S-E+W-"


def test_unreachable_pose_has_no_solution(arm):
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]  # reach is a2 + |d4| + d6 = 2.132 m
    s = arm.ik(T)
    assert not s.success and "outside the workspace" in s.reason
    assert not arm.ik_batch(T).reachable.any()


def test_joint_limits_and_equivalents():
    wide = Arm.paper(q_min=[-np.pi, -np.pi, -np.pi, -1.5 * np.pi, -np.pi, -1.5 * np.pi],
                     q_max=[np.pi, np.pi, np.pi, 1.5 * np.pi, np.pi, 1.5 * np.pi])
    q = np.array([0.1, 0.9, 0.3, 2.0, -1.0, -2.5])
    T = wide.fk(q)
    s = wide.ik(T)
    # joints 4 and 6 span 540°: an angle has one or two equivalents inside, each a separate row
    assert len(s) > 8
    assert np.all(wide.within_limits(s.q))
    dp, dr = pose_error(wide.fk(s.q), T)
    assert dp.max() < FK_TOL and dr.max() < FK_TOL
    assert (np.abs(s.q - q).max(axis=1) < 1e-9).sum() == 1  # the original itself, not only mod 2π
    narrow = Arm.paper(q_min=np.full(6, -0.5), q_max=np.full(6, 0.5))
    s2 = narrow.ik(narrow.fk(np.array([0.1, 0.2, 0.3, 0.1, -0.2, 0.3])))
    assert len(s2) >= 1 and len(s2.out_of_limits) >= 1
    assert np.all(narrow.within_limits(s2.q)) and not np.any(narrow.within_limits(s2.out_of_limits))
    B = narrow.ik_batch(narrow.fk(np.array([0.1, 0.2, 0.3, 0.1, -0.2, 0.3])))
    assert B.valid.sum() == len(s2) and B.reachable.sum() == len(s2) + len(s2.out_of_limits)


def test_offsets_are_respected():
    rows = [(r[0], r[1], r[2], o) for r, o in zip(Arm.paper().dh.rows(), [0.5, -1.0, math.pi / 2, 0.2, 0.0, -0.3])]
    a = Arm.from_dh(rows)
    q = np.array([0.2, 0.4, -0.6, 0.8, 1.0, -1.2])
    s = a.ik(a.fk(q))
    assert np.any(np.abs(angdiff(s.q, q)).max(axis=1) < 1e-9)


SINGULAR = {
    "s5 = 0": [0.3, 0.5, 0.2, 0.7, 0.0, 0.4],
    "s5 = 0, theta5 = pi": [0.3, 0.5, 0.2, 0.7, math.pi, 0.4],
    "elbow fully stretched": [0.2, 0.4, math.pi / 2, 0.3, 0.5, 0.1],
    "elbow fully folded": [0.2, 0.4, -math.pi / 2, 0.3, 0.5, 0.1],
    "wrist centre on the base axis": [0.3, math.atan2(0.985, 0.765), 0.0, 0.2, 0.6, 0.1],
    "all at once": [0.0, math.atan2(0.985, 0.765), 0.0, 0.0, 0.0, 0.0],
}


@pytest.mark.parametrize("name", SINGULAR)
def test_singular_poses_are_finite_fk_correct_and_flagged(arm, name):
    q = np.array(SINGULAR[name])
    T = arm.fk(q)
    s = arm.ik(T)
    assert s.success
    assert np.all(np.isfinite(s.q))
    dp, dr = pose_error(arm.fk(s.q), T)
    assert dp.max() < FK_TOL and dr.max() < FK_TOL, (name, dp.max(), dr.max())
    assert s.singular.any(), name
    B = arm.ik_batch(T)
    assert np.all(np.isfinite(B.q)) and B.singular[B.reachable].any()


def test_generic_poses_are_not_flagged_singular(arm):
    q = np.array([5, 60, 65, 10, -120, 90]) * DEG
    assert not arm.ik(arm.fk(q)).singular.any()


def _same_solutions(a, b) -> bool:
    return (a.q.shape == b.q.shape and np.array_equal(a.q, b.q) and a.branch == b.branch and a.method == b.method
            and np.array_equal(a.singular, b.singular) and a.singular.dtype == b.singular.dtype
            and np.array_equal(a.out_of_limits, b.out_of_limits) and a.out_of_limits_branch == b.out_of_limits_branch)


@pytest.mark.parametrize("kind", ["paper", "ur5"])
def test_single_pose_fast_path_answers_as_the_full_path(kind):
    """arm.ik of a float64 (4, 4) array takes one compiled call (ik6_fast: the boundary checks and the
    closed form); a list goes the full path (check_one_pose, beyond_reach, ik6_pose): the same answers
    bit for bit, on generic, wrist-singular and out-of-reach poses, and on a pose the checks refuse."""
    from robot.core.errors import InputError
    from robot.ik.closed import ik6_fast

    arm = Arm.paper() if kind == "paper" else Arm.from_dh(
        [(0, 90 * DEG, 0.089159), (-0.425, 0, 0), (-0.39225, 0, 0), (0, 90 * DEG, 0.10915), (0, -90 * DEG, 0.09465), (0, 0, 0.0823)])
    rng = np.random.default_rng(21)
    Q = rng.uniform(-math.pi, math.pi, (300, 6))
    Q[:50, 4] = 0.0
    T = arm.fk(Q)
    T[250:, :3, 3] *= 20.0  # beyond the reach
    for t in T:
        assert _same_solutions(arm.ik(t), arm.ik(t.tolist()))
    q, s = np.empty((8, 6)), np.empty(8, bool)
    assert ik6_fast(arm.kernel_constants, T[60], arm.reach, q, s) >= 0
    assert ik6_fast(arm.kernel_constants, T[260], arm.reach, q, s) == -1  # beyond the reach: the full path says why
    skew = T[60].copy()
    skew[3, 3] += 7e-7  # inside the check's tolerance (1e-6) but not by a clear margin: the full checks decide
    assert ik6_fast(arm.kernel_constants, skew, arm.reach, q, s) == -1
    assert _same_solutions(arm.ik(skew), arm.ik(skew.tolist()))
    skew[3, 3] += 1e-6
    with pytest.raises(InputError, match="last row"):
        arm.ik(skew)


def test_batch_boundary_check_decides_as_check_pose_batch(arm):
    """ik_batch checks a float64 C-contiguous batch in one compiled loop (transforms_fast) and passes it on
    as it is; a pose inside the tolerance but not by a clear margin goes to check_pose_batch, which decides:
    the same batch answers, and the same message for a pose it refuses."""
    from robot.core.errors import InputError
    from robot.ik.kernels import transforms_fast
    from robot.ik.solutions import pose_batch

    T = arm.fk(np.random.default_rng(2).uniform(-math.pi, math.pi, (50, 6)))
    assert transforms_fast(T) and pose_batch(T) is T
    near = T.copy()
    near[7, 3, 3] += 7e-7  # within check_pose_batch's 1e-6, not by the compiled check's margin
    assert not transforms_fast(near)
    a, b = arm.ik_batch(near), arm.ik_batch(near.tolist())
    assert np.array_equal(a.q, b.q) and np.array_equal(a.reachable, b.reachable) and np.array_equal(a.within_limits, b.within_limits)
    near[7, 3, 3] += 1e-6
    with pytest.raises(InputError, match=r"at index \(7,\)"):
        arm.ik_batch(near)
