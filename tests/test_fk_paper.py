"""FK against the paper's printed numbers (docs/design.md §1) and the DH conventions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import Arm
from robot.model.spatial import euler_zyx_from_matrix, matrix_from_euler_zyx

from .conftest import DEG, random_transform


def printed_digits(x: np.ndarray, decimals: int) -> np.ndarray:
    """How the paper prints: two decimals truncated toward zero, four decimals rounded."""
    if decimals == 2:
        return np.trunc(np.asarray(x) * 100.0) / 100.0
    return np.round(np.asarray(x), decimals)


@pytest.mark.parametrize("k", range(4))
def test_fk_examples_to_printed_digits(arm, printed, k):
    ex = printed["fk_examples"][k]
    T = arm.fk(np.array(ex["q_deg"]) * DEG)
    dec = ex["decimals"]
    np.testing.assert_array_equal(printed_digits(T[:3, 3] * 1e3, dec), ex["position_mm"], err_msg=ex["source"])
    np.testing.assert_array_equal(printed_digits(euler_zyx_from_matrix(T[:3, :3]), dec), ex["euler_zyx_rad"], err_msg=ex["source"])


def test_eq21_from_eq22(arm, printed):
    T = arm.fk(np.array(printed["eq22_qq_deg"]) * DEG)
    want = np.array(printed["eq21_T06_mm"], dtype=float)
    got = T.copy()
    got[:3, 3] *= 1e3
    np.testing.assert_array_equal(np.round(got, 4), want)
    np.testing.assert_array_equal(np.round(euler_zyx_from_matrix(T[:3, :3]), 4), printed["eq21_euler_zyx_rad"])


def test_paper_arm_is_closed_form(arm):
    assert arm.family is not None
    assert "opw IK" in repr(arm) and arm.ik_method == "opw"


def modified_paper_rows():
    """The paper's arm as a modified (Craig) table: (a_{i-1}, alpha_{i-1}, d_i, offset_i)."""
    return [
        (0.0, 0.0, 0.0, 0.0), (0.0, -90 * DEG, 0.0, 0.0), (0.985, 0.0, 0.0, 0.0),
        (0.0, 90 * DEG, -0.765, 0.0), (0.0, -90 * DEG, 0.0, 0.0), (0.0, 90 * DEG, 0.382, 0.0),
    ]


def test_modified_dh_equivalent_table_same_fk(arm):
    mod = Arm.from_dh(modified_paper_rows(), convention="modified")
    q = np.random.default_rng(11).uniform(-np.pi, np.pi, (2000, 6))
    np.testing.assert_allclose(mod.fk(q), arm.fk(q), rtol=0, atol=1e-12)
    assert mod.family is not None  # still solved in closed form


def _craig_fk(rows, q):
    """Independent modified-DH FK: Π Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)."""
    T = np.eye(4)
    for (a, al, d, off), qi in zip(rows, q):
        ca, sa, ct, st = math.cos(al), math.sin(al), math.cos(qi + off), math.sin(qi + off)
        A = np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])
        T = T @ A
    return T


def test_random_modified_tables_match_craig_product():
    rng = np.random.default_rng(5)
    for _ in range(50):
        rows = [tuple(rng.uniform(-1, 1, 4) * [1, np.pi, 1, np.pi]) for _ in range(6)]
        arm = Arm.from_dh(rows, convention="modified")
        for q in rng.uniform(-np.pi, np.pi, (5, 6)):
            np.testing.assert_allclose(arm.fk(q), _craig_fk(rows, q), atol=1e-12)


def test_link_frames_chain_to_tool(arm):
    q = np.random.default_rng(2).uniform(-3, 3, (7, 6))
    F = arm.link_frames(q)
    assert F.shape == (7, 7, 4, 4)
    np.testing.assert_allclose(F[:, 6] @ arm.tool, arm.fk(q), atol=1e-15)
    np.testing.assert_allclose(F[:, 0], np.broadcast_to(arm.base, (7, 4, 4)))


def test_fk_batches_over_any_leading_shape(arm):
    q = np.random.default_rng(3).uniform(-3, 3, (2, 3, 4, 6))
    T = arm.fk(q)
    assert T.shape == (2, 3, 4, 4, 4)
    np.testing.assert_allclose(T[1, 2, 3], arm.fk(q[1, 2, 3]))


def test_base_and_tool_transforms_compose():
    rng = np.random.default_rng(4)
    B, Tl = random_transform(rng), random_transform(rng)
    plain = Arm.paper()
    framed = Arm.from_dh([r for r in plain.dh.rows()], base=B, tool=Tl)
    q = rng.uniform(-3, 3, (10, 6))
    np.testing.assert_allclose(framed.fk(q), B @ plain.fk(q) @ Tl, atol=1e-14)


def test_euler_round_trip():
    e = np.random.default_rng(6).uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], (100, 3))
    np.testing.assert_allclose(euler_zyx_from_matrix(matrix_from_euler_zyx(e)), e, atol=1e-12)
