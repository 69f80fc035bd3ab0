"""The sample cap (issue 10, item 8): a cheap rigorous lower bound on the duration, checked before any
solver runs, fails a hopeless call at once; a bound just under the cap still plans. Nothing here is
timed: that no solver ran is asserted through ``toppra_runs``."""

from __future__ import annotations

import numpy as np
import pytest

from planner.timing import MAX_SAMPLES, JointPath, TimingOptions, time_parameterize
from planner.timing.bounds import duration_lower_bound
from robot.core.errors import InputError

from .test_timing import joint_line, smooth_random_path


def test_the_cap_is_a_million_samples():
    assert MAX_SAMPLES == 1_000_000
    assert TimingOptions().max_samples == MAX_SAMPLES
    with pytest.raises(InputError, match="options.max_samples"):
        TimingOptions(max_samples=MAX_SAMPLES + 1)
    with pytest.raises(InputError, match="options.max_samples"):
        TimingOptions(max_samples=1)


def test_slow_limits_at_a_fine_period_fail_before_any_solver():
    """v = a = 1e-3, j = 1e-2 (the slowest accepted), 1 rad, period 0.1 ms: at least 1000 s, 10⁷
    samples. This used to run past 120 s."""
    W = np.zeros((20, 6))
    W[:, 0] = np.linspace(0.0, 1.0, 20)
    r = time_parameterize(W, np.full(6, 1e-3), np.full(6, 1e-3), np.full(6, 1e-2), period=1e-4, locked_joint=2)
    assert not r.success and r.status == "too_long" and r.trajectory is None
    assert r.toppra_runs == 0                                # decided before TOPP-RA (or anything else) ran
    assert "at least 1000 s" in r.reason and "joint 1" in r.reason and "0.001 rad/s" in r.reason
    assert f"more than {MAX_SAMPLES} samples" in r.reason and "0.0001 s" in r.reason


def _sweep() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Joint 1 sweeps 1 rad, nothing else moves; the acceleration bound 2√(1/1000) = 63.2 ms is
    nearly what the jerk-limited motion takes (v and j do not bind)."""
    W = np.zeros((10, 6))
    W[:, 0] = np.linspace(0.0, 1.0, 10)
    v, a, j = np.full(6, 100.0), np.full(6, 1e3), np.full(6, 1e7)
    p = JointPath(W, 2)
    free = list(p.free)
    bound, why = duration_lower_bound(p, v[free], a[free], j[free], 0.0)
    assert bound == pytest.approx(2 * np.sqrt(1 / 1e3), rel=1e-5) and "acceleration" in why
    return W, v, a, j, bound


def test_a_bound_just_under_the_cap_still_plans():
    W, v, a, j, bound = _sweep()
    cap = 5000
    h = bound / (0.99 * (cap - 1))                            # the bound needs 99 % of the cap
    r = time_parameterize(W, v, a, j, period=h, locked_joint=2, options=TimingOptions(max_samples=cap))
    assert r.success, r.reason
    assert bound / h + 1 >= 0.98 * cap and len(r.trajectory.t) <= cap
    assert r.duration >= bound


def test_a_bound_just_over_the_cap_fails_before_any_solver():
    W, v, a, j, bound = _sweep()
    cap = 5000
    h = bound / (1.01 * (cap - 1))
    r = time_parameterize(W, v, a, j, period=h, locked_joint=2, options=TimingOptions(max_samples=cap))
    assert not r.success and r.status == "too_long" and r.toppra_runs == 0
    assert "from rest to rest" in r.reason and "1000 rad/s²" in r.reason


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("start_speed", [0.0, 0.05])
def test_the_bound_is_below_every_duration(arm, seed, start_speed):
    rng = np.random.default_rng(100 + seed)
    locked = int(rng.integers(1, 7))
    W = smooth_random_path(rng, 40, locked)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=locked, start_speed=start_speed)
    assert r.success, r.reason
    free = list(r.path.free)
    bound, _ = duration_lower_bound(r.path, arm.v_max[free], arm.a_max[free], arm.j_max[free], start_speed)
    assert 0 < bound <= r.duration


def test_the_bound_on_the_paper_line(arm):
    W = joint_line()
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    free = list(r.path.free)
    bound, why = duration_lower_bound(r.path, arm.v_max[free], arm.a_max[free], arm.j_max[free], 0.0)
    assert 0.5 * r.lower_bound < bound <= r.lower_bound, why     # a straight line: the p2p problem


def test_toppra_overestimating_does_not_refuse_a_motion_that_fits():
    """TOPP-RA's discretization overestimates a straight line whose speed limit is reached within its
    first stage (3.5 % here: 103.5 s for 99.5 s of cruise); the motion itself fits the cap."""
    W = np.zeros((20, 6))
    W[:, 0] = np.linspace(0.0, 0.0995, 20)
    cap = 10_000
    r = time_parameterize(W, np.full(6, 1e-3), np.full(6, 1.0), np.full(6, 0.1), period=1e-2, locked_joint=2,
                          options=TimingOptions(max_samples=cap))
    assert r.success, r.reason
    assert r.toppra_duration / 1e-2 > cap >= len(r.trajectory.t)
