"""The γ table (issue 19, item 1): many lock angles of many targets from one sweep each, cell by cell
the answer of ``arm.lock(j, θ).solve_gamma(T, gamma_range=…).smallest()`` — feasible or not, γ to
1e-9 rad, the same branch and joints by the same tie rule — on the paper arm (OPW), a UR5 and an
arm with no closed form; continua; the tie rule; bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robot import BRANCHES, Arm, InputError
from robot.fault import pick_smallest

from .conftest import DEG

ROOT = Path(__file__).resolve().parents[1]


def _targets(arm: Arm, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(arm.q_min, -math.pi), np.minimum(arm.q_max, math.pi)
    return arm.fk(rng.uniform(lo, hi, (n, 6)))


def _grid(arm: Arm, joint: int, step_deg: float) -> np.ndarray:
    lo, hi = max(arm.q_min[joint - 1], -math.pi), min(arm.q_max[joint - 1], math.pi - 1e-9)
    return np.arange(math.ceil(lo / (step_deg * DEG)), math.floor(hi / (step_deg * DEG)) + 1) * step_deg * DEG


def _assert_cell(arm: Arm, tab, T: np.ndarray, n: int, k: int, gamma_range=(-math.pi, math.pi)) -> None:
    r = arm.lock(tab.joint, float(tab.thetas[k])).solve_gamma(T[n], tab.axis, gamma_range=gamma_range).smallest()
    where = f"target {n}, joint {tab.joint} at {math.degrees(tab.thetas[k]):.6g}°"
    assert tab.feasible[n, k] == (r is not None), where
    if r is None:
        assert np.isnan(tab.gamma[n, k]) and tab.branch[n, k] == -1 and np.all(np.isnan(tab.q[n, k])), where
        return
    assert abs(tab.gamma[n, k] - r.gamma) <= 1e-9, where
    assert tab.branch[n, k] == (-1 if r.branch is None else BRANCHES.index(r.branch)), where
    np.testing.assert_allclose(tab.q[n, k], r.q, atol=1e-9, err_msg=where)
    assert tab.q[n, k, tab.joint - 1] == tab.thetas[k], where  # the locked joint bit for bit
    assert tab.manipulability[n, k] == pytest.approx(r.manipulability, rel=1e-9, abs=1e-15), where
    assert tab.continuum[n, k] == (r.interval is not None), where


@pytest.mark.parametrize("joint", range(1, 7))
def test_every_cell_is_what_solve_gamma_answers_on_the_paper_arm(arm, joint):
    T = _targets(arm, 6, seed=joint)
    th = _grid(arm, joint, 15.0)
    tab = arm.gamma_table(T, joint, th)
    assert tab.feasible.shape == (6, len(th)) and tab.q.shape == (6, len(th), 6)
    assert 0 < tab.feasible.sum() < tab.feasible.size  # some of each: the comparison means something
    for n in range(len(T)):
        for k in range(len(th)):
            _assert_cell(arm, tab, T, n, k)


def test_a_branch_with_roots_at_plus_and_minus_gamma_keeps_both_for_the_tie_rule(arm):
    """A target with the elbow stretched and the wrist straight (q3 = −90°, q5 = 0): with joint 3
    locked, one branch reaches the target at +γ and at −γ, equally far; the tie rule then takes
    the larger manipulability, which is the +γ root on some cells and the −γ one on others. The
    table used to keep one root per branch and could drop the one solve_gamma picks."""
    q = np.array([2.1768309238691934, 0.4960859834907527, -1.5707963267948966, -0.38273966650228397, 0.0,
                  -1.9875598955193534])
    T = arm.fk(q)[None]
    th = np.array([-math.pi, -2.792526803190927, -1.4835298641951802])
    tab = arm.gamma_table(T, 3, th)
    for k in range(len(th)):
        inside = [r for r in arm.lock(3, float(th[k])).solve_gamma(T[0]).roots if r.within_limits]
        ties = [r for r in inside if abs(r.gamma) <= abs(inside[0].gamma) + 1e-9]
        assert len({round(r.gamma, 9) for r in ties}) == 2  # the case: roots at +γ and −γ
        _assert_cell(arm, tab, T, 0, k)


@pytest.mark.parametrize("q5", [7.601440640071028e-05, 0.0])
def test_at_the_wrist_singularity_the_tie_rule_does_not_hang_on_rounding(arm, q5):
    """With the wrist (nearly) straight, joint 4 locked at 0 or π, the wrist-flip branches reach the
    target at the same |γ| with manipulabilities that are equal but for rounding (5e-5, or ~0). The
    table and solve_gamma's Python steps (the reference, with numpy's manipulability) must pick the
    same root: the measure is |det R| of the 6×5 Jacobian's QR (det(JᵀJ) squared its condition and
    left 1e-6 relative noise at 5e-5), and manipulabilities within 1e-12 tie."""
    from robot.fault.gamma import GRID, grid_for, roots_on_grid
    from robot.fault.gamma_kernels import sweep_joint

    q = np.array([-0.694546683502212, -0.49390874970610055, -1.5707317478391445, 1.7680152495759973, q5,
                  -1.2453953782700975])
    T = arm.fk(q)[None]
    th = np.array([-math.pi, 0.0, math.pi - 1e-9])
    tab = arm.gamma_table(T, 4, th)
    g, periodic = grid_for((-math.pi, math.pi), GRID)
    A = np.ascontiguousarray(arm.kernel_base_inv @ T[0])
    qj, ok = sweep_joint(arm.kernel_constants, A, 0, g, 3)
    for k, theta in enumerate(th):
        ref = roots_on_grid(arm, 4, float(theta), T[0], "x", g, qj, ok, periodic, (-math.pi, math.pi), compiled=False).smallest()
        assert ref is not None and tab.feasible[0, k]
        assert abs(tab.gamma[0, k] - ref.gamma) <= 1e-9 and tab.branch[0, k] == BRANCHES.index(ref.branch), theta
        np.testing.assert_allclose(tab.q[0, k], ref.q, atol=1e-9)


def test_a_gamma_range_limits_the_roots_as_solve_gamma_does(arm):
    T = _targets(arm, 4, seed=11)
    th = _grid(arm, 5, 20.0)
    rng = (-30 * DEG, 45 * DEG)
    tab = arm.gamma_table(T, 5, th, gamma_range=rng)
    assert np.all(tab.gamma[tab.feasible] >= rng[0] - 1e-12) and np.all(tab.gamma[tab.feasible] <= rng[1] + 1e-12)
    full = arm.gamma_table(T, 5, th)
    assert tab.feasible.sum() < full.feasible.sum()  # the range takes roots away
    for n in range(len(T)):
        for k in range(len(th)):
            _assert_cell(arm, tab, T, n, k, rng)


def test_the_ur5_table_agrees_with_solve_gamma():
    ur = Arm.preset("ur5")
    T = _targets(ur, 4, seed=5)
    for joint in (1, 3, 5):
        th = _grid(ur, joint, 30.0)
        tab = ur.gamma_table(T, joint, th)
        assert 0 < tab.feasible.sum() < tab.feasible.size
        for n in range(len(T)):
            for k in range(len(th)):
                _assert_cell(ur, tab, T, n, k)


def test_an_arm_with_no_closed_form_is_answered_cell_by_cell():
    from planner import load_problem

    arm = load_problem(ROOT / "problems" / "offset_wrist_lock2.toml").arm
    assert not arm.closed_form
    T = _targets(arm, 2, seed=3)
    th = _grid(arm, 2, 45.0)
    tab = arm.gamma_table(T, 2, th)
    assert tab.feasible.any()
    for n in range(len(T)):
        for k in range(len(th)):
            _assert_cell(arm, tab, T, n, k)


def test_a_continuum_is_reported_as_such(arm):
    """Joint 1 locked and the turn about the tool z axis: the turn is joint 6's own, so joint 1 stays
    where it is for every γ — at its own angle a continuum (answered as solve_gamma answers it),
    0.3 rad away no root."""
    q = np.array([10, 50, 40, 20, -60, 30]) * DEG
    T = arm.fk(q)[None]
    tab = arm.gamma_table(T, 1, np.array([q[0], q[0] + 0.3]), axis="z")
    ref = arm.lock(1, float(q[0])).solve_gamma(T[0], "z")
    assert ref.intervals, "the setup should give a continuum"
    _assert_cell(arm, tab, T, 0, 0)
    _assert_cell(arm, tab, T, 0, 1)
    assert tab.continuum[0, 0] and not tab.feasible[0, 1]


def test_the_tie_rule():
    g = np.array([0.2, -0.2 + 5e-10, 0.2, 0.3])
    b = np.array([3, 1, 0, 2])
    m = np.array([0.5, 0.7, 0.7 * (1 + 1e-12), 0.9])
    assert pick_smallest(g, b, m) == 2        # |γ| ties (within 1e-9), manipulability ties, branch 0 first
    assert pick_smallest(g, b, np.array([0.5, 0.8, 0.7, 0.9])) == 1  # the larger manipulability
    assert pick_smallest(g[:1], b[:1], m[:1]) == 0
    assert pick_smallest(np.array([0.1, 0.1]), np.array([-1, 4]), np.full(2, np.nan)) == 1  # labelled first


def test_smallest_applies_the_tie_rule_to_solve_gammas_roots(arm):
    T = _targets(arm, 3, seed=2)
    for n in range(3):
        roots = arm.lock(2, 60 * DEG).solve_gamma(T[n])
        best = roots.smallest()
        if best is None:
            continue
        inside = [r for r in roots.roots if r.within_limits]
        assert abs(best.gamma) <= min(abs(r.gamma) for r in inside) + 1e-9
        assert all(np.isfinite(r.manipulability) for r in roots.roots)


@pytest.mark.parametrize("call, said", [
    (lambda a: a.gamma_table(np.eye(4)[None, :3], 2, [0.1]), "T: expected finite poses"),
    (lambda a: a.gamma_table(np.eye(4), 7, [0.1]), "joint"),
    (lambda a: a.gamma_table(np.eye(4), 2, [[0.1]]), "thetas: expected finite lock angles"),
    (lambda a: a.gamma_table(np.eye(4), 2, [np.nan]), "thetas: expected finite lock angles"),
    (lambda a: a.gamma_table(np.eye(4), 2, [10.0]), "leaves joint 2's limits"),
    (lambda a: a.gamma_table(np.eye(4), 2, [0.1], axis="w"), "axis: expected one of"),
    (lambda a: a.gamma_table(np.eye(4), 2, [0.1], gamma_range=(1, 0)), "gamma_range"),
])
def test_bad_input_is_one_message(arm, call, said):
    with pytest.raises(InputError, match=said):
        call(arm)
