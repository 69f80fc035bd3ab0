"""Monte-Carlo workspace of the healthy and the failed arm (paper Figs 2-3)."""

from __future__ import annotations

import numpy as np
import pytest

from robot import InputError
from robot.model.workspace import sample_workspace

from .conftest import DEG


def test_failed_workspace_is_a_subset_and_smaller(arm):
    healthy = sample_workspace(arm, 60_000, seed=1)
    failed = sample_workspace(arm, 60_000, locked_joint=2, locked_angle=60 * DEG, seed=1)
    assert healthy.points.shape == (60_000, 3)
    reach = 0.985 + 0.765 + 0.382
    assert np.linalg.norm(healthy.points, axis=1).max() <= reach + 1e-9
    assert 0.0 < failed.ratio_to(healthy) < 1.0
    # the failed arm's cells are the healthy arm's (coarse cells, so the 6-D sampling covers them)
    cell = 0.25
    cells_h = {tuple(c) for c in np.floor(sample_workspace(arm, 200_000, seed=2).points / cell).astype(int)}
    cells_f = {tuple(c) for c in np.floor(failed.points / cell).astype(int)}
    assert len(cells_f - cells_h) / len(cells_f) < 0.01


def test_locked_samples_really_hold_the_joint(arm):
    # joint 1 locked at θ (no shoulder offset): the wrist centre stays in the vertical plane at
    # azimuth θ, so every tool point lies within d6 = 0.382 m of that plane, and some reach it
    theta = 0.7
    w = sample_workspace(arm, 20_000, locked_joint=1, locked_angle=theta, seed=3)
    assert w.locked_joint == 1 and w.locked_angle == theta
    off = np.abs(-np.sin(theta) * w.points[:, 0] + np.cos(theta) * w.points[:, 1])
    assert off.max() <= 0.382 + 1e-9 and off.max() > 0.3
    free = sample_workspace(arm, 20_000, seed=3)
    assert np.abs(-np.sin(theta) * free.points[:, 0] + np.cos(theta) * free.points[:, 1]).max() > 1.0


def test_volume_estimate_grows_toward_its_limit(arm):
    v = [sample_workspace(arm, n, seed=4).volume for n in (5_000, 20_000, 80_000)]
    assert v[0] < v[1] < v[2]
    sphere = 4 / 3 * np.pi * (0.985 + 0.765 + 0.382) ** 3
    assert v[2] < 1.2 * sphere


@pytest.mark.parametrize("kw, word", [(dict(n=0), "n"), (dict(voxel=-1.0), "voxel"),
                                      (dict(locked_joint=7, locked_angle=0.0), "locked_joint"),
                                      (dict(locked_joint=2, locked_angle=None), "locked_angle")])
def test_bad_workspace_arguments(arm, kw, word):
    with pytest.raises(InputError, match=word):
        sample_workspace(arm, **({"n": 10} | kw))
