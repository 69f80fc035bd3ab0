"""Mismatched limit sets (an acceleration limit far above what the jerk limit lets a joint build,
a velocity limit far above what it can reach): the schemes plan under the effective limits
(planner.timing.effective), so the duration stays near its lower bound; before, the moving-average
window a/j (100 s for a = 1e5, j = 1e3) made a 0.3 s move last ~1000 s."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from ruckig import InputParameter, Ruckig, Trajectory

from planner.timing import JointPath, time_parameterize
from planner.timing.effective import effective_limits, total_variation

from .test_timing import assert_ok

H = 0.004
SEGMENTS = json.loads((Path(__file__).parent / "data" / "shipped_timing.json").read_text())["segments"]
CASE1 = next(g for g in SEGMENTS if g["problem"] == "paper_case1")


class Limits:
    """What assert_ok reads off an arm."""

    def __init__(self, v: float, a: float, j: float) -> None:
        self.v_max, self.a_max, self.j_max = np.full(6, v), np.full(6, a), np.full(6, j)


def _floor(r) -> float:
    """The lower bound, or the shortest motion the resolution rule allows (50 periods)."""
    return max(r.lower_bound, 50 * H)


@pytest.mark.parametrize(("v", "a", "j"), [(1e3, 1e5, 1e3), (0.5, 1e5, 1e3), (1e3, 1e5, 1e7)])
def test_mismatched_limits_stay_near_the_lower_bound(v, a, j):
    W = np.array(CASE1["waypoints_rad"])
    r = time_parameterize(W, np.full(6, v), np.full(6, a), np.full(6, j), period=H, locked_joint=CASE1["locked_joint"])
    assert_ok(Limits(v, a, j), r, W, CASE1["locked_joint"])
    assert r.duration <= 1.5 * _floor(r), r.reason            # was 1e3 times for (1e3, 1e5, 1e3)


def test_the_grid_of_limits_is_never_far_from_its_floor():
    W = np.array(CASE1["waypoints_rad"])
    for v, a, j in itertools.product((0.5, 1e3), (1.0, 1e5), (1e3, 1e7)):
        r = time_parameterize(W, np.full(6, v), np.full(6, a), np.full(6, j), period=H, locked_joint=2)
        assert r.success and r.duration <= 1.3 * _floor(r), (v, a, j, r.reason)


def test_a_straight_line_with_mismatched_limits_is_ruckigs_s_curve():
    """One joint moving 1 rad: the optimum is the 1-DOF jerk-limited S-curve, 2·(4/j)^(1/3)."""
    W = np.zeros((5, 6))
    W[:, 0] = np.linspace(0.0, 1.0, 5)
    r = time_parameterize(W, np.full(6, 1e3), np.full(6, 1e5), np.full(6, 1e3), period=H)
    assert r.success and r.duration <= 1.05 * 2 * (4 / 1e3) ** (1 / 3) + 2 * H, r.reason


def _s_curve_peaks(D: float, v: float, a: float, j: float) -> tuple[float, float]:
    """Peak |q̇|, |q̈| of Ruckig's time-optimal rest-to-rest move over ``D`` [rad]."""
    otg, inp, tr = Ruckig(1), InputParameter(1), Trajectory(1)
    inp.current_position, inp.target_position = [0.0], [D]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
    otg.calculate(inp, tr)
    t = np.linspace(0.0, tr.duration, 2001)
    st = np.array([tr.at_time(x)[1:] for x in t])[:, :, 0]
    return float(np.max(np.abs(st[:, 0]))), float(np.max(np.abs(st[:, 1])))


@pytest.mark.parametrize(("D", "v", "a", "j"), [(1.0, 1e3, 1e5, 1e3), (0.01, 2.0, 1e4, 10.0), (3.0, 1e6, 1e2, 1e8),
                                                 (1.0, 0.5, 1.0, 5.0)])
def test_effective_limits_keep_the_optimal_motion(D, v, a, j):
    """The bounds are proven for any rest-to-rest motion: the time-optimal one stays inside them,
    and they never exceed the true limits."""
    W = np.zeros((3, 6))
    W[:, 0] = [0.0, D / 2, D]
    path = JointPath(W)
    assert total_variation(path)[0] == pytest.approx(D)
    lim = np.full(6, 1.0)
    ve, ae = effective_limits(path, lim * v, lim * a, lim * j)
    vp, ap = _s_curve_peaks(D, v, a, j)
    assert vp <= ve[0] * (1 + 1e-9) and ap <= ae[0] * (1 + 1e-9)
    assert np.all(ve <= v) and np.all(ae <= a)


def test_effective_limits_admit_the_start_speed():
    W = np.zeros((3, 6))
    W[:, 0] = [0.0, 0.5, 1.0]
    W[:, 1] = [0.0, 0.2, 0.1]
    path = JointPath(W)
    v0 = 2.0
    _, p1, p2, _ = path.free_derivatives(np.array([0.0]))
    ve, ae = effective_limits(path, np.full(6, 1e3), np.full(6, 1e5), np.full(6, 1.0), v0)
    assert np.all(ve >= np.abs(p1[0]) * v0) and np.all(ae >= np.abs(p2[0]) * v0 ** 2)


@pytest.mark.parametrize(("v", "a", "j"), [(1e3, 1.0, 1e3), (0.5, 1e5, 1e7)])
def test_short_ramps_are_lengthened_not_the_whole_motion(v, a, j):
    """A jerk limit far above the acceleration limit makes the LP's ramps shorter than the
    resolution rule's 4 periods: re-solving with longer ramps (and fewer, longer intervals) costs a
    few periods where stretching the whole motion cost 2.1 times on the UR5 line."""
    seg = next(g for g in SEGMENTS if g["problem"] == "ur5_urdf_lock2")
    W = np.array(seg["waypoints_rad"])
    r = time_parameterize(W, np.full(6, v), np.full(6, a), np.full(6, j), period=H, locked_joint=seg["locked_joint"])
    assert_ok(Limits(v, a, j), r, W, seg["locked_joint"])
    assert r.duration <= 1.15 * _floor(r), r.reason


def test_effective_limits_that_cannot_slow_toppra_by_the_gain_cost_no_toppra_run():
    """From rest, TOPP-RA under limits >= v/k, a/k² lasts at most k times as long (``s(t/k)`` fits
    them): when k <= 1.1 the effective limits' candidates would not run, so neither does their
    TOPP-RA (it ran, 2 runs, before)."""
    from robot import Arm

    from .test_timing import smooth_random_path

    arm = Arm.paper()
    rng = np.random.default_rng(2)
    locked = int(rng.integers(1, 7))
    W = smooth_random_path(rng, int(rng.integers(20, 120)), locked)
    path = JointPath(W, locked)
    free = list(path.free)
    v, a, j = arm.v_max[free], arm.a_max[free], arm.j_max[free]
    v_eff, a_eff = effective_limits(path, v, a, j)
    k = max(float(np.max(v / v_eff)), float(np.sqrt(np.max(a / a_eff))))
    assert 1.0 < k <= 1.1                                     # lower, but by less than the gain
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=locked)
    assert_ok(arm, r, W, locked)
    assert r.toppra_runs == 1, r.reason
