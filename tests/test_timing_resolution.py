"""The samples resolve the motion (issue 10, item 4): with very large limits the time-optimal motion
is a few periods long; the timing stretches it until the motion spans enough samples and the
samples agree with their own derivatives (trapezoid rule) relative to the trajectory's own peak."""

from __future__ import annotations

import numpy as np
import pytest

from planner.timing import TimingOptions, time_parameterize
from robot.core.errors import InputError

from .test_timing import assert_ok, sine_path

H = 0.004
#: Inside the documented ranges (planner.problem.LIMIT_RANGE), the largest of each.
V, A, J = np.full(6, 1e3), np.full(6, 1e5), np.full(6, 1e7)
DEFAULTS = TimingOptions()


class Huge:
    """The limits as assert_ok reads them off an arm."""

    v_max, a_max, j_max = V, A, J


def one_radian_line(n: int = 50) -> np.ndarray:
    """A straight joint line from zeros to 1 rad on joints 1, 3, 4, 5, 6; joint 2 locked at 0."""
    W = np.zeros((n, 6))
    for j in (0, 2, 3, 4, 5):
        W[:, j] = np.linspace(0.0, 1.0, n)
    return W


def inconsistency(x: np.ndarray, dx: np.ndarray, h: float) -> float:
    """max |Δx/h − (ẋ_k + ẋ_{k+1})/2| over the peak |ẋ|, from the samples alone."""
    err = np.abs(np.diff(x, axis=0) / h - 0.5 * (dx[1:] + dx[:-1]))
    return float(err.max() / np.abs(dx).max())


def assert_resolved(r, h: float = H, opts: TimingOptions = DEFAULTS) -> None:
    tr = r.trajectory
    assert len(tr.t) >= opts.min_motion_periods + 1, len(tr.t)
    cv, ca = inconsistency(tr.q, tr.qd, h), inconsistency(tr.qd, tr.qdd, h)
    assert cv <= opts.max_velocity_inconsistency, cv
    assert ca <= opts.max_acceleration_inconsistency, ca
    assert r.velocity_consistency == pytest.approx(cv, rel=1e-6, abs=1e-12)
    assert r.acceleration_consistency == pytest.approx(ca, rel=1e-6, abs=1e-12)


def test_regression_huge_limits_one_radian_is_resolved():
    """Regression: this gave 6 samples (the 1 rad move in 16-20 ms) whose difference quotients
    missed the sampled velocity by 9-10 % of its peak, and the acceleration by 21-28 %."""
    W = one_radian_line()
    r = time_parameterize(W, V, A, J, locked_joint=2)
    assert_ok(Huge, r, W, 2)
    assert len(r.trajectory.t) >= 51                         # min_motion_periods = 50
    assert_resolved(r)
    assert r.velocity_consistency < 0.002 and r.acceleration_consistency < 0.03     # measured 0.05 %, 1.5 %
    assert r.scheme.endswith("+scaled") and r.time_scale > 5


@pytest.mark.parametrize("scheme", ["lp", "ruckig", "filtered"])
def test_every_scheme_resolves_huge_limits(scheme):
    W = one_radian_line()
    r = time_parameterize(W, V, A, J, locked_joint=2, options=TimingOptions(schemes=(scheme,)))
    assert_ok(Huge, r, W, 2)
    assert_resolved(r)


def test_without_the_rules_the_motion_is_not_resolved():
    """The rules, not luck, make the difference: switched off, the few-sample answer comes back."""
    off = TimingOptions(min_motion_periods=0, min_ramp_periods=0, max_velocity_inconsistency=0.5,
                        max_acceleration_inconsistency=0.5)
    r = time_parameterize(one_radian_line(), V, A, J, locked_joint=2, options=off)
    assert r.success and len(r.trajectory.t) < 10
    assert r.velocity_consistency > 0.05


@pytest.mark.parametrize("v0", [1.0, 10.0])
def test_huge_limits_with_a_start_speed_are_re_solved(v0):
    """A start speed forbids time scaling (it would change the speed): the schemes are re-solved
    with longer ramps instead."""
    W = one_radian_line()
    r = time_parameterize(W, V, A, J, locked_joint=2, start_speed=v0)
    assert_ok(Huge, r, W, 2, start_speed=v0)
    assert r.time_scale == 1.0
    assert_resolved(r)


def test_huge_limits_without_time_scaling_are_re_solved():
    W = one_radian_line()
    r = time_parameterize(W, V, A, J, locked_joint=2, options=TimingOptions(time_scaling=False))
    assert_ok(Huge, r, W, 2)
    assert r.time_scale == 1.0
    assert_resolved(r)


def test_a_coarse_period_is_resolved(arm):
    """At a 0.1 s period the paper arm's 3.4 s curved motion would have 35 samples and ramps shorter
    than a period: it is stretched to at least 50 periods."""
    W = sine_path(amp=1.0)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, period=0.1)
    assert_ok(arm, r, W, 2, period=0.1)
    assert_resolved(r, h=0.1)


def test_stricter_options_are_met(arm):
    opts = TimingOptions(min_motion_periods=100, min_ramp_periods=10, max_velocity_inconsistency=1e-3,
                         max_acceleration_inconsistency=0.01)
    W = one_radian_line()
    r = time_parameterize(W, V, A, J, locked_joint=2, options=opts)
    assert_ok(Huge, r, W, 2)
    assert_resolved(r, opts=opts)


def test_the_paper_arm_is_not_stretched_for_resolution(arm):
    """Normal motions already resolve: the rules change nothing on them."""
    W = sine_path(amp=0.3)
    off = TimingOptions(min_motion_periods=0, min_ramp_periods=0, max_velocity_inconsistency=0.5,
                        max_acceleration_inconsistency=0.5)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    r_off = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, options=off)
    assert r.duration == r_off.duration
    assert r.velocity_consistency < 1e-4 and r.acceleration_consistency < 0.01


@pytest.mark.parametrize("kw, name", [
    ({"min_motion_periods": -1}, "options.min_motion_periods"),
    ({"min_ramp_periods": float("nan")}, "options.min_ramp_periods"),
    ({"max_velocity_inconsistency": 0.0}, "options.max_velocity_inconsistency"),
    ({"max_acceleration_inconsistency": 0.9}, "options.max_acceleration_inconsistency"),
])
def test_bad_resolution_options(kw, name):
    with pytest.raises(InputError, match=name):
        TimingOptions(**kw)
