"""Property tests (hypothesis): joint vectors mixing random angles with the special values that
make poses singular (0, ±90°, ±180°). Every reported solution must be FK-correct and finite."""

from __future__ import annotations

import math
import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robot import Arm
from robot.model.spatial import pose_error

from .conftest import angdiff, repro

ARM = Arm.paper()
SPECIAL = [0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, math.atan2(0.985, 0.765)]
angle = st.one_of(st.sampled_from(SPECIAL), st.floats(-math.pi, math.pi, allow_nan=False))
joints = st.lists(angle, min_size=6, max_size=6).map(np.array)
# FTPLAN_DEEP=1 runs many more examples (a search for edge cases, not for CI).
SETTINGS = settings(max_examples=20_000 if os.environ.get("FTPLAN_DEEP") else 400, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(q=joints)
def test_ik_solutions_fk_correct_and_original_found_unless_singular(q):
    T = ARM.fk(q)
    s = ARM.ik(T)
    assert s.success, repro(q=q)
    assert np.all(np.isfinite(s.q))
    dp, dr = pose_error(ARM.fk(s.q), T)
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9, repro(q=q)
    if not s.singular.any():
        assert np.any(np.abs(angdiff(s.q, q)).max(axis=1) < 1e-6), repro(q=q)


@SETTINGS
@given(q=joints, joint=st.integers(1, 6))
def test_locked_ik_succeeds_on_reachable_poses_even_singular(q, joint):
    theta = float(q[joint - 1])
    T = ARM.fk(q)
    r = ARM.lock(joint, theta).ik(T)
    assert r.success, r.reason + "; " + repro(q=q, joint=joint)
    assert np.all(r.q[:, joint - 1] == theta)
    dp, dr = pose_error(ARM.fk(r.q), T)
    assert dp.max() <= 1e-9 and dr.max() <= 1e-9, repro(q=q, joint=joint)
