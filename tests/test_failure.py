"""A joint locking during motion: the state then, and a jerk-limited stop of the others."""

from __future__ import annotations

import numpy as np
import pytest

from planner.core.nominal import nominal_motion
from planner.stages.failure import failure_stop
from planner.verify.acceptance import verify
from robot import InputError

from .conftest import DEG

Q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
QF = np.array([5, 60, 65, 10, -120, 90]) * DEG


def test_paper_case2_joint2_seizes_at_52_0547(arm):
    r = failure_stop(arm, Q0, QF, 2, at_angle=52.0547 * DEG)
    assert r.success, r.reason
    traj = nominal_motion(arm, Q0, QF)
    np.testing.assert_allclose(traj.at_time(r.t_fail)[0][1], 52.0547 * DEG, atol=1e-12)
    assert r.q_fail[1] == 52.0547 * DEG and r.q_stopped[1] == 52.0547 * DEG
    assert np.all(r.stop.q[:, 1] == 52.0547 * DEG) and np.all(r.stop.qd[:, 1] == 0.0)
    # the healthy joints go on from the nominal state (the stop's first sample is the first grid
    # time after the seizure: within what the acceleration limit allows over that time) and end at rest
    free = [0, 2, 3, 4, 5]
    h = 0.004
    assert 0.0 <= r.stop.t[0] - r.t_fail < h
    assert np.all(np.abs(r.stop.qd[0, free] - r.qd_fail[free]) <= arm.a_max[free] * (r.stop.t[0] - r.t_fail) + 1e-12)
    np.testing.assert_allclose(r.stop.t / h, np.round(r.stop.t / h), atol=1e-9)  # on the grid t_k = k·h
    np.testing.assert_allclose(r.nominal.t, np.arange(len(r.nominal)) * h, atol=0)
    assert np.abs(r.stop.qd[-1]).max() < 1e-9 and np.abs(r.stop.qdd[-1]).max() < 1e-9
    v = verify(arm, r.stop, at_rest=False)
    assert v.ok, v.failures
    assert r.nominal.t[-1] < r.t_fail <= r.stop.t[0] + 1e-15


def test_failure_at_a_time(arm):
    r = failure_stop(arm, Q0, QF, 5, at_time=0.8)
    assert r.success and r.t_fail == 0.8 and np.all(r.stop.q[:, 4] == r.angle)


@pytest.mark.parametrize("kw, word", [(dict(), "exactly one"), (dict(at_time=1.0, at_angle=0.9), "exactly one"),
                                      (dict(at_angle=100 * DEG), "never reaches"), (dict(at_time=-1.0), "at_time"),
                                      (dict(at_time=1.0, period=0.0), "period")])
def test_bad_failure_arguments(arm, kw, word):
    with pytest.raises(InputError, match=word):
        failure_stop(arm, Q0, QF, 2, **kw)
