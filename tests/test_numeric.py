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


def test_rotation_vector_and_pose_residual_against_scipy():
    """The one log map (robot.model.spatial.rotation_vector) against scipy's, near 0 and far from it,
    and pose_residual's parts; damped_step with no damping is the Gauss–Newton step."""
    from scipy.spatial.transform import Rotation

    from robot.ik.numeric import damped_step
    from robot.model.spatial import pose_residual, rotation_vector

    rng = np.random.default_rng(2)
    w = rng.normal(size=(200, 3)) * np.r_[np.full(100, 1e-9), np.full(100, 1.0)][:, None]
    w *= np.minimum(1.0, 3.1 / np.linalg.norm(w, axis=1))[:, None]  # angles below π
    R = Rotation.from_rotvec(w).as_matrix()
    np.testing.assert_allclose(rotation_vector(R), w, rtol=1e-9, atol=1e-15)
    arm = Arm.from_dh(ODD)
    q = rng.uniform(-np.pi, np.pi, (5, 6))
    F, T = arm.fk(q), arm.fk(q[0])
    r = pose_residual(T, F, 2.0)
    np.testing.assert_array_equal(r[:, :3], T[:3, 3] - F[:, :3, 3])
    np.testing.assert_allclose(r[:, 3:], 2.0 * Rotation.from_matrix(T[:3, :3] @ np.swapaxes(F[:, :3, :3], 1, 2)).as_rotvec(),
                               atol=1e-12)
    J = rng.normal(size=(4, 6, 6))
    np.testing.assert_allclose(damped_step(J, r[:4], np.zeros(4)), np.linalg.solve(J, r[:4, :, None])[..., 0], rtol=1e-8)
