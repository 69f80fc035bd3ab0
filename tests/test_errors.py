"""Bad input raises the library's error, naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

from robot import Arm, FtplanError, InputError
from robot.spatial import rot_z

GOOD_T = Arm.paper().fk(np.array([0.1, 0.5, 0.3, 0.2, -0.8, 0.4]))


def _bad_rotation():
    T = GOOD_T.copy()
    T[:3, :3] *= 1.01
    return T


def _reflection():
    T = GOOD_T.copy()
    T[:3, 0] *= -1
    return T


def _nan_T():
    T = GOOD_T.copy()
    T[1, 3] = np.nan
    return T


def _bad_last_row():
    T = GOOD_T.copy()
    T[3, 0] = 0.5
    return T


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda a: a.fk(np.zeros(5)), ["q", "shape"]),
        (lambda a: a.fk([0, 0, 0, np.nan, 0, 0]), ["q", "non-finite"]),
        (lambda a: a.fk("abc"), ["q"]),
        (lambda a: a.jacobian(np.zeros((3, 7))), ["q", "shape"]),
        (lambda a: a.ik(np.eye(3)), ["T", "shape"]),
        (lambda a: a.ik(np.zeros((2, 4, 4)) + np.eye(4)), ["T", "one pose"]),
        (lambda a: a.ik(_nan_T()), ["T", "non-finite"]),
        (lambda a: a.ik(_bad_rotation()), ["T", "orthonormal"]),
        (lambda a: a.ik(_reflection()), ["T", "proper rotation"]),
        (lambda a: a.ik(_bad_last_row()), ["T", "last row"]),
        (lambda a: a.ik_batch(np.stack([GOOD_T, _bad_rotation()])), ["T", "index (1,)"]),
        (lambda a: a.ik_batch(np.broadcast_to(GOOD_T, (2, 2, 4, 4))), ["T", "shape"]),
        (lambda a: a.lock(7, 0.0), ["joint", "1..6"]),
        (lambda a: a.lock(0, 0.0), ["joint", "1..6"]),
        (lambda a: a.lock(2.0, 0.0), ["joint", "integer"]),
        (lambda a: a.lock(True, 0.0), ["joint"]),
        (lambda a: a.lock("2", 0.0), ["joint"]),
        (lambda a: a.lock(2, float("nan")), ["angle", "finite"]),
        (lambda a: a.lock(2, "x"), ["angle"]),
        (lambda a: a.manipulability(np.zeros(6), locked_joint=9), ["locked_joint", "1..6"]),
        (lambda a: a.lock(2, 0.1).ik(_nan_T()), ["T", "non-finite"]),
    ],
)
def test_bad_calls(arm, call, words):
    with pytest.raises(InputError) as e:
        call(arm)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(rows=[]), ["dh", "empty"]),
        (dict(rows=[(0, 0, 0)] * 5), ["dh", "6 rows", "5"]),
        (dict(rows=[(0, 0)] * 6), ["dh", "(a, alpha, d"]),
        (dict(rows=[(0, 0, "x", 0)] * 6), ["dh"]),
        (dict(rows=[(0, 0, np.inf, 0)] * 6), ["dh", "non-finite"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, convention="craig"), ["convention"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, v_max=0.0), ["v_max", "> 0"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, a_max=[1, 1, 1, -1, 1, 1]), ["a_max", "joint 4"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, j_max=[1, 1]), ["j_max", "shape"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, q_min=1.0, q_max=0.5), ["q_max", "q_min"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, base=np.eye(3)), ["base"]),
        (dict(rows=[(0.1, 0, 0, 0)] * 6, tool=2 * rot_z(0.3)), ["tool"]),
    ],
)
def test_bad_arms(kwargs, words):
    rows = kwargs.pop("rows")
    with pytest.raises(InputError) as e:
        Arm.from_dh(rows, **kwargs)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_error_family():
    assert issubclass(InputError, FtplanError) and issubclass(FtplanError, ValueError)
