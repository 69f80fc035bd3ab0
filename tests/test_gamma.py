"""The fault-tolerance angle: the paper's numbers, and every root against a brute-force sweep."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import BRANCHES, PAPER_BRANCH, InputError
from robot.fault.gamma import AXES
from robot.fault.gamma_kernels import sweep_kernel
from robot.fault.sweep import sweep_gamma
from robot.model.spatial import distinct_rows, pose_error, rot_axis, rot_x

from .conftest import DEG, angdiff, repro


def test_fig5_fig6_compensation_ranges(arm, printed):
    p = printed["fault_tolerance_q3_35"]
    T = arm.fk(np.array(p["target_q_deg"]) * DEG)
    s = sweep_gamma(arm, T, joint=2, gamma_max=2 * DEG)
    lo, hi = np.rad2deg(s.compensation_range(PAPER_BRANCH))
    assert abs(lo - p["joint2_range_over_gamma_pm180_deg"][0]) <= 1.0  # read off a figure
    assert abs(hi - p["joint2_range_over_gamma_pm180_deg"][1]) <= 1.0
    lo2, hi2 = np.rad2deg(s.compensation_range(PAPER_BRANCH, within=True))
    assert [round(lo2, 1), round(hi2, 1)] == p["joint2_range_over_gamma_pm2_deg"]


def test_lock_59_4_exact_root_and_the_papers_sampled_vector(arm, printed):
    p = printed["fault_tolerance_q3_35"]
    T = arm.fk(np.array(p["target_q_deg"]) * DEG)
    roots = arm.lock(2, 59.4 * DEG).solve_gamma(T)
    on_paper = [r for r in roots.roots if r.branch == PAPER_BRANCH]  # sorted by |γ|
    r = on_paper[0]
    assert abs(math.degrees(r.gamma) - p["lock_59_4"]["gamma_deg"]) <= 0.05
    assert r.q[1] == 59.4 * DEG and r.residual <= 1e-12 and r.position_error <= 1e-9
    # the paper sampled γ at -1.45°: the IK there gives its printed (truncated) vector
    sampled = arm.ik(T @ rot_x(-1.45 * DEG)).of_branch(PAPER_BRANCH)[0]
    np.testing.assert_array_equal(np.trunc(np.rad2deg(sampled) * 100) / 100, p["lock_59_4"]["q_deg"])
    np.testing.assert_allclose(np.rad2deg(r.q), p["lock_59_4"]["q_deg"], atol=0.05)


def test_lock_52_0547_gives_minus_10_and_eq22(arm, printed):
    p = printed["fault_tolerance_q3_65"]
    T = arm.fk(np.array(p["target_q_deg"]) * DEG)
    roots = arm.lock(2, 52.0547 * DEG).solve_gamma(T)
    r = [x for x in roots.roots if x.branch == PAPER_BRANCH][0]
    assert round(math.degrees(r.gamma), 4) == p["lock_52_0547"]["gamma_deg"]
    # 52.0547° is itself rounded, so the exact root is -10.0000148°: eq. 22 (the IK at the paper's
    # γ = -10°) to all its 4 decimals, and the exact root's vector within 1e-4° of it
    at_minus_10 = arm.ik(T @ rot_x(-10 * DEG)).of_branch(PAPER_BRANCH)[0]
    np.testing.assert_array_equal(np.round(np.rad2deg(at_minus_10), 4), p["lock_52_0547"]["q_deg"])
    np.testing.assert_allclose(np.rad2deg(r.q), p["lock_52_0547"]["q_deg"], atol=1e-4)
    assert roots.smallest() is r or abs(roots.smallest().gamma) <= abs(r.gamma)


def _dense_sign_changes(arm, T, joint, theta, axis, step_deg=0.005):
    """Brute force: sign changes of wrap(q_j − θ) on a dense grid, per branch: [(γ, branch index)]."""
    g = np.arange(-180.0, 180.0, step_deg) * DEG
    A = np.ascontiguousarray(arm.kernel_base_inv @ T)
    qd, ok = sweep_kernel(arm.kernel_constants, A, AXES[axis], g)
    j = joint - 1
    d = np.mod(qd[:, :, j] - (theta + arm.dh.offset[j]) + np.pi, 2 * np.pi) - np.pi
    dn, okn = np.roll(d, -1, axis=0), np.roll(ok, -1, axis=0)
    ch = ok & okn & (d * dn < 0) & (np.abs(dn - d) < 0.5)
    i, b = np.nonzero(ch)
    return [(float(g[k] + 0.5 * step_deg * DEG), int(bb)) for k, bb in zip(i, b, strict=True)]


@pytest.mark.parametrize("joint", range(1, 7))
def test_no_root_missed_no_root_spurious_against_dense_sweep(arm, joint):
    rng = np.random.default_rng(500 + joint)
    for case in range(8):
        q0 = rng.uniform(-np.pi, np.pi, 6)
        T = arm.fk(q0)
        theta = float(angdiff(q0[joint - 1] + rng.uniform(-0.4, 0.4), 0.0))  # inside ±180°
        roots = arm.lock(joint, theta).solve_gamma(T)
        msg = repro(joint=joint, theta=theta, q0=q0)
        ours = [(r.gamma, BRANCHES.index(r.branch)) for r in roots.roots]
        for r in roots.roots:  # every root is exact: none spurious
            assert r.q[joint - 1] == theta and r.residual <= 1e-12, msg
            assert r.position_error <= 1e-9 and r.orientation_error <= 1e-9, msg
            dp, dr = pose_error(arm.fk(r.q), T @ rot_x(r.gamma))
            assert dp <= 1e-9 and dr <= 1e-9, msg
        for g, b in _dense_sign_changes(arm, T, joint, theta, "x"):  # none missed
            near = [og for og, ob in ours if ob == b and abs(np.mod(og - g + np.pi, 2 * np.pi) - np.pi) <= 0.006 * DEG]
            assert near, f"case {case}: dense sweep crosses at {math.degrees(g):.4f}° on branch {b}, no root; " + msg
        simple = [x for x in roots.roots if not x.double]
        dense = _dense_sign_changes(arm, T, joint, theta, "x")
        assert len(simple) >= len(dense), msg


@pytest.mark.parametrize("axis, joint", [("y", 3), ("z", 6), ("z", 3)])
def test_other_free_axes(arm, axis, joint):
    q0 = np.array([0.3, 0.7, 0.4, -0.5, 0.9, 0.2])
    T = arm.fk(q0)
    roots = arm.lock(joint, q0[joint - 1] + 0.2).solve_gamma(T, axis=axis)
    if (axis, joint) == ("z", 3):
        # turning about the approach axis leaves the wrist centre, so θ1..θ3, unchanged: no root
        assert len(roots) == 0
        return
    assert len(roots) > 0
    for r in roots.roots:
        dp, dr = pose_error(arm.fk(r.q), T @ rot_axis(axis, r.gamma))
        assert dp <= 1e-9 and dr <= 1e-9


def test_unlocked_angle_itself_is_a_root_at_zero(arm):
    q0 = np.array([0.3, 0.7, 0.4, -0.5, 0.9, 0.2])
    for joint in range(1, 7):
        roots = arm.lock(joint, q0[joint - 1]).solve_gamma(arm.fk(q0))
        assert abs(roots.smallest().gamma) <= 1e-12


def test_restricted_gamma_range_is_a_subset(arm):
    q0 = np.array([0.1, 1.0, 0.6, 0.3, -1.2, 0.5])
    T = arm.fk(q0)
    L = arm.lock(2, q0[1] + 0.15)
    full = L.solve_gamma(T)
    part = L.solve_gamma(T, gamma_range=(-60 * DEG, 60 * DEG))
    inside = [r for r in full.roots if abs(r.gamma) <= 60 * DEG]
    assert len(part) == len(inside)
    np.testing.assert_allclose(sorted(part.gamma), sorted(r.gamma for r in inside), atol=1e-12)


def test_infeasible_target_has_no_roots_and_a_range_that_says_why(arm):
    q0 = np.array([0.1, 1.0, 0.6, 0.3, -1.2, 0.5])
    T = arm.fk(q0)
    ranges = [c.joint_range for c in sweep_gamma(arm, T, joint=2).curves if c.joint_range]
    covered = lambda th: any(lo <= th + 2 * np.pi * k <= hi for lo, hi in ranges for k in (-1, 0, 1))
    theta = next(th for th in np.linspace(-np.pi, np.pi, 721) if not covered(th) and not covered(th - 0.01) and not covered(th + 0.01))
    s = sweep_gamma(arm, T, joint=2, theta=theta)
    assert len(s.roots) == 0


def test_sweep_curves_are_continuous(arm):
    q0 = np.array([0.3, 0.7, 0.4, -0.5, 0.9, 0.2])
    s = sweep_gamma(arm, arm.fk(q0), joint=5)
    for c in s.curves:
        dq = np.abs(np.diff(c.q, axis=0))
        dq = dq[np.isfinite(dq)]
        assert dq.max() < 1.5  # unwrapped: no false jumps of 2π (fast, real motion near s5 = 0 is fine)


@pytest.mark.parametrize("call, word", [
    (lambda a, T: a.lock(2, 0.1).solve_gamma(T, axis="w"), "axis"),
    (lambda a, T: a.lock(2, 0.1).solve_gamma(T, gamma_range=(1.0, -1.0)), "gamma_range"),
    (lambda a, T: sweep_gamma(a, T, joint=0), "joint"),
    (lambda a, T: sweep_gamma(a, T, joint=2, gamma_max=-1.0), "gamma_max"),
    (lambda a, T: sweep_gamma(a, np.eye(3), joint=2), "T"),
])
def test_bad_gamma_calls(arm, call, word):
    with pytest.raises(InputError, match=word):
        call(arm, arm.fk(np.zeros(6)))


def test_branch_end_next_to_the_wrap_is_not_a_root(arm):
    """Regression (gamma benchmark): joint 6 where q6 − θ passes ±π at the γ where the branch ends;
    that bracket is the wrap, not a zero, and must not come back as a root."""
    q0 = np.array([0.5884496878752339, 1.8641549795749155, 1.9287382677234612, -1.7204762878553053,
                   2.455541462288809, 2.4007117038105665])
    roots = arm.lock(6, 2.2335362089227937).solve_gamma(arm.fk(q0))
    assert len(roots) == 8
    assert all(r.residual <= 1e-12 and r.orientation_error <= 1e-9 for r in roots.roots)


def test_locked_arm_sweeps_and_follows_its_roots(arm):
    """LockedArm.sweep is sweep_gamma at the locked angle; continue_gamma and branch_at follow a root
    along poses and give joints that reach T·R_x(γ) with the locked joint where it is held."""
    rng = np.random.default_rng(4)
    q0 = rng.uniform(-0.8, 0.8, 6)
    locked = arm.lock(2, float(q0[1]))
    T = arm.fk(q0)
    sw, ref = locked.sweep(T), sweep_gamma(arm, T, joint=2, theta=float(q0[1]))
    np.testing.assert_array_equal(sw.gamma, ref.gamma)
    assert [r.gamma for r in sw.roots.roots] == [r.gamma for r in ref.roots.roots]
    assert locked.sweep(T, roots=False).roots is None
    root = sw.roots.smallest()
    b = BRANCHES.index(root.branch)
    W = T @ np.array([np.eye(4)] * 5)
    W[:, :3, 3] += np.linspace(0.0, 1e-4, 5)[:, None] * [1.0, 0.0, 0.0]  # 0.1 mm along x: γ turns ~0.25°
    g, ok = locked.continue_gamma(W, root.branch, root.gamma, step=1e-3, max_step=0.5, tol=1e-12)
    assert ok.all() and abs(g[0] - root.gamma) <= 1e-9
    for Wi, gi in zip(W, g, strict=True):
        qi, exists = locked.branch_at(Wi, b, float(gi))
        assert exists and abs(angdiff(qi[1], q0[1])) <= 1e-10
        dp, dr = pose_error(arm.fk(qi), Wi @ rot_x(gi))
        assert dp <= 1e-9 and dr <= 1e-9


def test_a_general_arms_sweep_follows_each_solution_once(tmp_path):
    """A calibrated UR5 (elbow axis tilted 1e-3 rad: the general solver) with ±2π limits: IK lists
    each solution up to 32 times a full turn apart; the sweep follows each as one curve (at most
    16), not every copy linked pair by pair (~200 curves, which took the CLI minutes)."""
    from robot import Arm
    from robot.fault.sweep_general import GeneralSweep

    from .conftest import UR5_URDF_REL, tilted_ur5, ur5_problem_copy

    ur5_problem_copy(tmp_path)
    tilted_ur5(tmp_path / UR5_URDF_REL, "elbow_joint", axis_tilt=1e-3)
    arm = Arm.from_urdf(tmp_path / UR5_URDF_REL, tip_link="tool0")
    q0 = np.array([1.66, -0.97, -0.45, -0.03, 0.74, -1.84])
    T = arm.fk(q0)
    sols = arm.ik(T).q
    distinct = sols[distinct_rows(sols, 1e-7)]
    assert len(sols) >= 16 * len(distinct)  # joints 1, 2, 4, 5, 6 within ±2π: up to 32 copies each
    s = sweep_gamma(arm, T, joint=2, n=25, n_within=5, gamma_max=10 * DEG)
    assert isinstance(s, GeneralSweep)
    assert len(s.curves) <= 16
    i0 = int(np.argmin(np.abs(s.gamma)))
    at0 = np.array([c.q[i0] for c in s.curves if c.exists[i0]])
    assert len(at0) == len(distinct) and np.abs(angdiff(at0, q0)).max(axis=1).min() < 1e-6  # each solution at γ = 0 once


@pytest.mark.parametrize("name", ["paper", "ur5", "puma560"])
def test_the_compiled_cell_gives_every_root_the_python_steps_give(arm, name):
    """solve_gamma runs the compiled cell (robot.fault.gamma_cell); the same steps in Python are the
    reference: the same roots (γ to 1e-12 rad, branch, joints, double, within limits) on random
    targets, every joint, a spread of lock angles, near the wrist singularity too."""
    from robot import Arm
    from robot.fault.gamma import GRID, grid_for, roots_on_grid
    from robot.fault.gamma_kernels import sweep_joint

    a = arm if name == "paper" else Arm.preset(name)
    rng = np.random.default_rng(len(name))
    q = rng.uniform(np.maximum(a.q_min, -math.pi), np.minimum(a.q_max, math.pi), (6, 6))
    q[:2, 4] = [1e-4, 0.0]  # the wrist (nearly) straight
    g, periodic = grid_for((-math.pi, math.pi), GRID)
    compared = 0
    for T in a.fk(q):
        A = np.ascontiguousarray(a.kernel_base_inv @ T)
        for joint in range(1, 7):
            qj, ok = sweep_joint(a.kernel_constants, A, AXES["x"], g, joint - 1)
            for theta in np.linspace(max(a.q_min[joint - 1], -3.0), min(a.q_max[joint - 1], 3.0), 5):
                args = (a, joint, float(theta), T, "x", g, qj, ok, periodic, (-math.pi, math.pi))
                fast, ref = roots_on_grid(*args), roots_on_grid(*args, compiled=False)
                where = f"{name}, joint {joint} at {theta:.6g} rad"
                assert len(fast) == len(ref), where
                for r, s in zip(fast.roots, ref.roots, strict=True):
                    assert abs(r.gamma - s.gamma) <= 1e-12 and r.branch == s.branch, where
                    assert (r.double, r.within_limits, r.interval) == (s.double, s.within_limits, s.interval), where
                    np.testing.assert_allclose(r.q, s.q, atol=1e-12, err_msg=where)
                    assert r.manipulability == pytest.approx(s.manipulability, rel=1e-9, abs=1e-12), where
                compared += len(ref)
    assert compared > 100  # roots enough for the comparison to mean something
