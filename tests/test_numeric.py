"""Arms with no closed form: the general 6R solver behind the same calls (every solution)."""

from __future__ import annotations

import numpy as np

from robot import Arm
from robot.model.spatial import pose_error

from .conftest import angdiff

# a generic 6R arm (no spherical wrist, skewed axes)
ODD = [(0.1, 0.3, 0.2, 0.1), (0.5, -1.0, 0.1, 0.0), (0.2, 0.7, -0.3, 0.2),
       (0.1, 1.2, 0.4, 0.0), (0.05, -0.5, 0.1, 0.3), (0.05, 0.0, 0.2, 0.0)]


def test_generic_arm_uses_the_general_solver_and_finds_the_pose():
    arm = Arm.from_dh(ODD)
    assert arm.family is None and "general IK" in repr(arm) and arm.ik_method == "general"
    rng = np.random.default_rng(31)
    hits = 0
    for q in rng.uniform(-np.pi, np.pi, (10, 6)):
        T = arm.fk(q)
        s = arm.ik(T)
        assert s.method == "general" and s.success
        dp, dr = pose_error(arm.fk(s.q), T)
        assert dp.max() <= 1e-9 and dr.max() <= 1e-9
        hits += bool(np.any(np.abs(angdiff(s.q, q)).max(axis=1) < 1e-6))
    assert hits == 10  # every solution: the original among them


def test_generic_arm_locked_ik():
    arm = Arm.from_dh(ODD)
    q = np.array([0.3, -0.4, 0.5, 0.2, -0.6, 0.1])
    r = arm.lock(3, q[2]).ik(arm.fk(q))
    assert r.success and np.all(r.q[:, 2] == q[2])
    dp, dr = pose_error(arm.fk(r.q), arm.fk(q))
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9
    r2 = arm.lock(3, q[2] + 0.5).ik(arm.fk(q))
    assert not r2.success and r2.closest.position_error + r2.closest.orientation_error > 1e-6


def test_family_arm_perturbed_out_of_family_is_numerical():
    rows = [list(r) for r in Arm.paper().dh.rows()]
    rows[3][0] = 0.02  # a4 != 0 breaks the spherical wrist
    arm = Arm.from_dh(rows)
    assert arm.family is None
    q = np.array([0.2, 0.9, 0.4, 0.3, -1.0, 0.5])
    B = arm.ik_batch(arm.fk(q))
    assert B.reachable.any()
    dp, dr = pose_error(arm.fk(B.q[0][B.reachable[0]]), arm.fk(q))
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9
