"""Jacobian against finite differences; manipulability against its definition."""

from __future__ import annotations

import numpy as np
import pytest

from robot import Arm

from .conftest import random_family_arm


def _fd_jacobian(arm: Arm, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    J = np.zeros((6, 6))
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        Tp, Tm = arm.fk(q + dq), arm.fk(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ arm.fk(q)[:3, :3].T  # skew(ω)
        J[3:, i] = [W[2, 1], W[0, 2], W[1, 0]]
    return J


def test_jacobian_matches_finite_differences(arm):
    rng = np.random.default_rng(21)
    others = [random_family_arm(rng)[0] for _ in range(3)]
    odd = Arm.from_dh([(0.1, 0.3, 0.2, 0.1), (0.5, -1.0, 0.1, 0.0), (0.2, 0.7, -0.3, 0.2),
                       (0.1, 1.2, 0.4, 0.0), (0.0, -0.5, 0.1, 0.3), (0.05, 0.0, 0.2, 0.0)])
    for a in [arm, odd, *others]:
        for q in rng.uniform(-np.pi, np.pi, (30, 6)):
            np.testing.assert_allclose(a.jacobian(q), _fd_jacobian(a, q), atol=1e-6)


def test_jacobian_batched(arm):
    q = np.random.default_rng(22).uniform(-3, 3, (4, 5, 6))
    J = arm.jacobian(q)
    assert J.shape == (4, 5, 6, 6)
    np.testing.assert_allclose(J[2, 3], arm.jacobian(q[2, 3]))


def test_manipulability_definition(arm):
    q = np.random.default_rng(23).uniform(-np.pi, np.pi, (200, 6))
    J = arm.jacobian(q)
    np.testing.assert_allclose(arm.manipulability(q), np.sqrt(np.abs(np.linalg.det(J @ np.swapaxes(J, -1, -2)))), rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("joint", range(1, 7))
def test_locked_manipulability_is_product_of_singular_values(arm, joint):
    q = np.random.default_rng(24).uniform(-np.pi, np.pi, (100, 6))
    Jr = np.delete(arm.jacobian(q), joint - 1, axis=-1)
    want = np.prod(np.linalg.svd(Jr, compute_uv=False), axis=-1)
    np.testing.assert_allclose(arm.manipulability(q, locked_joint=joint), want, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(arm.lock(joint, 0.0).manipulability(q), want, rtol=1e-8, atol=1e-14)


def test_manipulability_vanishes_at_wrist_singularity(arm):
    assert arm.manipulability(np.array([0.3, 0.5, 0.2, 0.7, 0.0, 0.4])) < 1e-12
    assert arm.manipulability(np.array([0.3, 0.5, 0.2, 0.7, 1.0, 0.4])) > 1e-3
