"""Bad input raises the library's error, naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

from robot import Arm, FtplanError, InputError
from robot.model.spatial import rot_z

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


# --- issue 10, item 14: every misuse raises InputError naming the argument, or returns a result --
def test_an_absurd_target_is_an_unreachable_result_not_an_error():
    arm = Arm.paper()
    T = GOOD_T.copy()
    T[0, 3] = 1e300
    r = arm.lock(2, 0.5).ik(T)
    assert not r.success and "beyond the arm's reach" in r.reason
    assert not arm.ik(T).success


@pytest.mark.parametrize("call, name", [
    (lambda a: a.lock(2, 0.5).ik(GOOD_T, tol=-1), "tol"),
    (lambda a: a.lock(2, 0.5).ik(GOOD_T, tol=float("nan")), "tol"),
    (lambda a: a.lock(2, 0.5).solve_gamma(GOOD_T, gamma_range=(1.0,)), "gamma_range"),
    (lambda a: a.lock(2, 0.5).solve_gamma(GOOD_T, grid=3), "grid"),
    (lambda a: a.lock(2, 100.0), "angle"),
    (lambda a: a.lock(2, "1"), "angle"),
    (lambda a: a.ik(GOOD_T.astype(complex)), "T"),
    (lambda a: a.fk(np.zeros(6, complex)), "q"),
])
def test_robot_misuse_names_the_argument(call, name):
    with pytest.raises(InputError, match=rf"^{name}:"):
        call(Arm.paper())


@pytest.mark.parametrize("make, name", [
    (lambda: __import__("planner").Failure(2.5), "failure.joint"),
    (lambda: __import__("planner").Failure("2"), "failure.joint"),
    (lambda: __import__("planner").Failure(True), "failure.joint"),
    (lambda: __import__("planner").Failure(2, "sometimes"), "failure.mode"),
    (lambda: __import__("planner").Goal(GOOD_T, np.zeros(5)), "goal.q"),
    (lambda: __import__("planner").Goal(np.eye(3)), "goal.pose"),
    (lambda: __import__("planner").ClearanceOptions(min_clearance=-1), "clearance.min_clearance"),
    (lambda: __import__("planner").Envelope(gamma_range=(1.0,)), "envelope.gamma_range"),
    (lambda: __import__("planner").Envelope(axis="w"), "envelope.axis"),
    (lambda: __import__("planner").GraspWeights(gamma=-1), "weights.gamma"),
    (lambda: __import__("planner").PlannerOptions(period=1.0), "planner.period"),
    (lambda: __import__("planner").PlannerOptions(paths=("teleport",)), "planner.paths"),
    (lambda: __import__("planner").PlannerOptions(line_tilt=0.1), "planner.line_tilt"),
    (lambda: __import__("planner").PlannerOptions(paths=None), "planner.paths"),
    (lambda: __import__("planner").plan(_problem(), solvers=1), "solvers"),
    (lambda: __import__("planner").plan(_problem(), progress=1), "progress"),
    (lambda: __import__("planner").PlannerOptions(max_attitude_deviation=4.0), "planner.max_attitude_deviation"),
    (lambda: __import__("planner").PlannerOptions(trajopt={"gamma": 1.0}), "planner.optimization"),
    (lambda: __import__("planner").PlannerOptions(mode="optimization", trajopt={"gama": 1.0}), "planner.optimization"),
    (lambda: __import__("planner").PlannerOptions(mode="optimization", trajopt={"gamma": -1.0}), "planner.optimization.gamma"),
    (lambda: __import__("planner").PlannerOptions(mode="optimization", trajopt=[1.0]), "planner.optimization"),
    (lambda: __import__("planner").Failure(2, "at_angle", 0.5, nominal_q=np.zeros(12)), "failure.nominal_q"),
    (lambda: __import__("planner").Envelope(gamma_range=(0.0, 4.0)), "envelope.gamma_range"),
    (lambda: __import__("planner").Envelope(slide_range=(0.0, 1e5)), "envelope.slide_range"),
    (lambda: __import__("planner").ClearanceOptions(min_clearance=1e5), "clearance.min_clearance"),
])
def test_planner_misuse_names_the_argument(make, name):
    with pytest.raises(InputError, match=rf"^{name}"):
        make()


def test_numba_without_a_cache_location_compiles_in_memory_with_one_warning(monkeypatch):
    """Issue 10, item 15: when neither the source tree nor the home folder is writable numba refuses
    ``cache=True`` ("no locator available"); the kernels then compile uncached, with a warning."""
    import warnings

    import robot.core.jit as jit

    calls = []

    def fake_njit(**kw):
        calls.append(kw)
        if kw.get("cache"):
            raise RuntimeError("cannot cache function 'f': no locator available for file '/ro/f.py'")
        return lambda f: f

    monkeypatch.setattr(jit, "_njit", fake_njit)
    monkeypatch.setattr(jit, "_warned", [False])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        f = jit.njit(lambda x: x + 1)
        g = jit.njit(parallel=True)(lambda x: x * 2)
    assert f(1) == 2 and g(2) == 4
    assert [c.get("cache") for c in calls] == [True, False, True, False]
    assert len(w) == 1 and "NUMBA_CACHE_DIR" in str(w[0].message)


def test_first_run_says_once_that_numba_compiles_the_kernels(tmp_path):
    """Issue 18, item 19: a first run (an empty numba cache) says on stderr, once, that it compiles
    the IK kernels (otherwise up to a minute of silence); a run that loads them from the cache says nothing."""
    import os
    import subprocess
    import sys

    from .conftest import ROOT

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "planner.cli", "plan", str(ROOT / "problems" / "lock_joint3.toml"), "-o",
           str(tmp_path / "out"), "--no-plots"]
    notice = "ftplan: compiling the IK kernels (first run only, up to a minute)…"
    first = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0 and first.stderr.count(notice) == 1, first.stderr
    assert "collision kernels" not in first.stderr  # no geometry: the collision layer never loads
    second = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert second.returncode == 0 and "compiling" not in second.stderr, second.stderr


def _problem(**kw):
    from planner import Failure, Goal, Problem

    arm = Arm.paper()
    q0 = np.deg2rad([0, 60, 30, 10, -80, 30])
    qf = np.deg2rad([5, 60, 65, 10, -120, 90])
    args = dict(arm=arm, failure=Failure(2), start_q=q0, goal=Goal(arm.fk(qf), qf))
    args.update(kw)
    return Problem(**args)


@pytest.mark.parametrize("kw, words", [
    (dict(goal=lambda: __import__("planner").Goal(GOOD_T, np.deg2rad([5, 60, 65, 10, -120, 90]))), ["goal", "FK(goal.q)"]),
    (dict(name=3), ["name", "string"]),
    (dict(data=[1]), ["data", "mapping"]),
    (dict(planner=lambda: __import__("planner").PlannerOptions(max_step=1e-9)), ["max_step", "waypoints"]),
])
def test_a_problem_built_in_code_is_held_to_the_files_rules(kw, words):
    """What the loader refuses in a file, a Problem built in code refuses too, naming the attribute."""
    kw = {k: v() if callable(v) else v for k, v in kw.items()}
    with pytest.raises(InputError) as e:
        _problem(**kw)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


@pytest.mark.parametrize("failure, words", [
    (lambda: __import__("planner").Failure(2, "at_angle", 1.9), ["failure.angle", "never reaches"]),
    (lambda: __import__("planner").Failure(2, "at_time", time=1e3), ["failure.time", "outside the nominal motion"]),
])
def test_a_seizure_that_cannot_happen_is_refused_when_planned(failure, words):
    """A problem is plain data: whether its seizure can happen is the failure model's to say (the
    loader says it for a file); a problem built in code hears it from the failure stage, before any
    planning, as the same error."""
    from planner import ProblemError, plan

    p = _problem(failure=failure())
    with pytest.raises(ProblemError) as e:
        plan(p)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


@pytest.mark.parametrize("call, name", [
    (lambda arm, q0, T: __import__("planner").plan_line(arm, 7, q0, T), "joint"),
    (lambda arm, q0, T: __import__("planner").plan_line(arm, 2.0, q0, T), "joint"),
    (lambda arm, q0, T: __import__("planner").plan_line(arm, 2, q0, T, n=10.5), "planner.waypoints"),
    (lambda arm, q0, T: __import__("planner").plan_line(arm, 2, q0, T, trajopt_weights={"gamma": 1.0}), "planner.optimization"),
])
def test_plan_line_misuse_names_the_argument(call, name):
    arm = Arm.paper()
    q0 = np.deg2rad([0, 60, 30, 10, -80, 30])
    with pytest.raises(InputError, match=rf"^{name}"):
        call(arm, q0, arm.fk(np.deg2rad([5, 60, 65, 10, -120, 90])))


def test_plan_line_takes_trajopt_weights_as_a_dataclass_or_a_dict():
    from planner import plan_line
    from planner.paths.trajopt import TrajOptWeights

    arm = Arm.paper()
    q0 = np.deg2rad([0, 60, 30, 10, -80, 30])
    T = arm.fk(np.deg2rad([5, 60, 65, 10, -120, 90]))
    a = plan_line(arm, 2, q0, T, n=40, mode="optimization", trajopt_weights=TrajOptWeights(smooth=2.0))
    b = plan_line(arm, 2, q0, T, n=40, mode="optimization", trajopt_weights={"smooth": 2.0})
    assert a.success and b.success
    np.testing.assert_array_equal(a.trajectory.q, b.trajectory.q)
