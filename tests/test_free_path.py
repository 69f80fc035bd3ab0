"""planner.paths.sampling: OMPL's RRTConnect around toy joint-space obstacles, re-checked independently."""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from ompl import util as ou

import planner.paths.sampling as fp
from planner.paths.joint import OPTION_KEYS
from planner.paths.sampling import FreePathOptions, edge_points, plan_free
from robot import InputError

from .conftest import ROOT

LO, HI = np.full(6, -1.5), np.full(6, 1.5)
WALL = 0.1        # rad: the wall |q2| < WALL ...
GAP = (0.5, 0.8)  # ... is open where q1 lies in GAP
RES = FreePathOptions().resolution


def wall_many(q: np.ndarray, half: float = WALL, pad: float = 0.0) -> np.ndarray:
    """Valid rows of ``q (N, 6)``: joint 2 may not cross zero except through a gap in joint 1. ``pad``
    [rad] grows the wall in every joint (it narrows the gap)."""
    in_gap = (GAP[0] + pad < q[:, 0]) & (q[:, 0] < GAP[1] - pad)
    return ~((np.abs(q[:, 1]) < half + pad) & ~in_gap)


def wall_for(half: float = WALL, pad: float = 0.0):
    """``is_valid`` for one configuration (6,): the wall, grown by ``pad``."""
    return lambda q: bool(wall_many(q[None], half, pad)[0])


wall = wall_for()
#: What the planner sees: the wall grown by resolution / 2, so the path clears the true wall (see the module docstring).
padded = wall_for(pad=RES / 2)


def ends(locked: int, value: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Start and goal on either side of the wall (joint 2 from -0.8 to 0.8, joint 1 at 0, far from the
    gap), the locked joint at ``value``; the locked joint is never 1 or 2 here."""
    q0 = np.array([0.0, -0.8, 0.2, 0.2, -0.1, 0.4])
    qf = np.array([0.0, 0.8, -0.3, -0.2, 0.1, -0.4])
    q0[locked - 1] = qf[locked - 1] = value
    return q0, qf


def dense_polyline(w: np.ndarray, step: float) -> np.ndarray:
    """Points of the polyline ``w`` no further apart than ``step`` in any joint (independent of densify)."""
    pts = [w[:1]]
    for a, b in zip(w[:-1], w[1:]):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        pts.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * (b - a))
    return np.vstack(pts)


def assert_good_path(r, q0, qf, locked, is_valid_many, max_step):
    assert r.success, r.reason
    w = r.waypoints
    assert w.ndim == 2 and w.shape[1] == 6 and len(w) >= 3
    assert np.array_equal(w[0], q0) and np.array_equal(w[-1], qf)
    col = w[:, locked - 1]
    assert np.all(col.view(np.uint64) == np.float64(q0[locked - 1]).view(np.uint64)), "the locked joint moved"
    steps = np.abs(np.diff(w, axis=0)).max(axis=1)
    assert steps.max() <= max_step + 1e-12
    assert is_valid_many(w).all()
    dense = dense_polyline(w, 0.002)
    assert is_valid_many(dense).all(), f"invalid point on the path at {dense[~is_valid_many(dense)][0]}"
    assert np.all(dense >= LO) and np.all(dense <= HI)
    free = np.delete(np.arange(6), locked - 1)
    assert r.length == pytest.approx(np.linalg.norm(np.diff(w[:, free], axis=0), axis=1).sum(), rel=1e-12)
    assert r.length > np.linalg.norm(qf - q0)  # the straight segment is blocked: the path detours
    assert r.checks > 0 and 0 < r.planning_time < 5.0


def test_straight_segment_is_blocked():
    q0, qf = ends(3)
    assert wall(q0) and wall(qf)
    assert not wall_many(dense_polyline(np.array([q0, qf]), 0.002)).all()


@pytest.mark.parametrize("locked", [3, 4, 6])
def test_detour_through_the_gap(locked):
    q0, qf = ends(locked)
    seen = []

    def is_valid(q):
        seen.append(q)
        assert q.shape == (6,) and q[locked - 1] == q0[locked - 1]
        return padded(q)

    r = plan_free(q0, qf, locked, LO, HI, is_valid, FreePathOptions(max_step=0.05))
    assert_good_path(r, q0, qf, locked, wall_many, 0.05)
    assert r.checks == len(seen)
    checked = {q.tobytes() for q in seen}
    assert all(w.tobytes() in checked for w in r.waypoints), "every waypoint is a configuration is_valid accepted"
    crossing = r.waypoints[np.abs(r.waypoints[:, 1]) < WALL]
    assert len(crossing) and np.all((crossing[:, 0] > GAP[0]) & (crossing[:, 0] < GAP[1]))
    assert "RRTConnect" in r.reason and "simplified" in r.reason


def test_thin_wall_is_not_tunnelled():
    """A wall 1.5 × resolution thick (2.5 × grown by resolution / 2): OMPL checks its edges at
    resolution (rad), so it cannot jump it; were the resolution taken as OMPL's fraction of the extent
    (0.05 · 6.7 = 0.34 rad here) it would, and the final re-check would then fail the path."""
    opts = FreePathOptions(resolution=0.05, max_step=0.1, simplify=False)
    half = 0.75 * opts.resolution
    q0, qf = ends(5)
    for seed in (1, 2, 3, 4, 5):
        r = plan_free(q0, qf, 5, LO, HI, wall_for(half, opts.resolution / 2), replace(opts, seed=seed))
        assert_good_path(r, q0, qf, 5, lambda q: wall_many(q, half), 0.1)


@pytest.mark.parametrize("simplify", [True, False])
def test_many_seeds_all_succeed(simplify):
    """The final re-check replays OMPL's own checks, so a path OMPL found is not refused for a corner
    its checks (correctly, at resolution) did not see; the true wall is cleared with the margin."""
    q0, qf = ends(3)
    for seed in range(1, 31):
        r = plan_free(q0, qf, 3, LO, HI, padded, FreePathOptions(seed=seed, simplify=simplify))
        assert_good_path(r, q0, qf, 3, wall_many, 0.05)


@pytest.mark.parametrize("max_step, resolution", [(0.2, 0.01), (0.004, 0.01)])
def test_max_step_and_resolution(max_step, resolution):
    q0, qf = ends(3)
    r = plan_free(q0, qf, 3, LO, HI, wall_for(pad=min(max_step, resolution) / 2),
                  FreePathOptions(max_step=max_step, resolution=resolution))
    assert_good_path(r, q0, qf, 3, wall_many, max_step)
    steps = np.abs(np.diff(r.waypoints, axis=0)).max(axis=1)
    assert steps.max() > 0.5 * max_step  # not needlessly dense


def test_same_seed_same_path_other_seed_other_path():
    q0, qf = ends(4)
    a, b = (plan_free(q0, qf, 4, LO, HI, padded, FreePathOptions(seed=7)) for _ in range(2))
    c = plan_free(q0, qf, 4, LO, HI, padded, FreePathOptions(seed=8))
    assert a.success and b.success and c.success
    assert np.array_equal(a.waypoints, b.waypoints) and a.checks == b.checks
    assert not (a.waypoints.shape == c.waypoints.shape and np.array_equal(a.waypoints, c.waypoints))


def test_no_simplify_is_longer():
    q0, qf = ends(3)
    raw = plan_free(q0, qf, 3, LO, HI, padded, FreePathOptions(simplify=False))
    smooth = plan_free(q0, qf, 3, LO, HI, padded)
    assert_good_path(raw, q0, qf, 3, wall_many, 0.05)
    assert "simplified" not in raw.reason
    assert smooth.length < raw.length


def cage_around(qf: np.ndarray):
    """``is_valid`` that walls ``qf`` in: a shell 0.2..0.3 rad (max norm) around its free joints."""
    free = [0, 1, 3, 4, 5]
    return lambda q: not 0.2 <= np.abs(q[free] - qf[free]).max() <= 0.3


def spent(reason: str) -> tuple[int, int, int]:
    """The budget, the checks spent of it and those on the start and goal, as a budget message says them."""
    m = re.search(r"within its budget of (\d+) validity checks \(all (\d+) spent, after (\d+) on the start and goal", reason)
    assert m, reason
    return int(m[1]), int(m[2]), int(m[3])


def test_enclosed_goal_fails_within_the_time_limit():
    q0, qf = ends(3)
    r = plan_free(q0, qf, 3, LO, HI, cage_around(qf), FreePathOptions(time_limit=0.5, max_checks=10**8))
    assert not r.success
    m = re.search(r"no path within options.time_limit = 0.5 s \((\d+) of its 100000000 validity checks spent, after 2 on", r.reason)
    assert m and int(m[1]) == r.checks - 2, r.reason
    assert "or need more than options.time_limit = 0.5 s" in r.reason
    assert r.waypoints.shape == (0, 6) and r.length == 0.0
    assert 0.5 <= r.planning_time < 0.8
    assert r.checks > 1000


def test_enclosed_goal_fails_within_the_budget():
    """The budget is a hard cap (OMPL polls its stop only between motions, which once overshot it by
    hundreds): the message's budget, the checks spent and ``checks`` agree."""
    q0, qf = ends(3)
    b = plan_free(q0, qf, 3, LO, HI, cage_around(qf), FreePathOptions(time_limit=60, max_checks=3000))
    assert not b.success and spent(b.reason) == (3000, 3000, 2) and b.checks == 3002, b.reason
    assert "the goal may be unreachable from the start, or need more than options.max_checks = 3000 checks" in b.reason
    assert "resolution" not in b.reason and b.planning_time < 30


def test_budget_below_one_edge_names_the_resolution():
    """A budget smaller than one RRTConnect edge needs at the resolution: the hint says so, with the
    caller's names for the options, not "the goal may be unreachable"."""
    q0, qf = ends(3)
    o = FreePathOptions(time_limit=60, max_checks=100, resolution=0.005)
    names = {"resolution": "planner.free_resolution_deg", "max_checks": "planner.free_checks"}
    r = plan_free(q0, qf, 3, LO, HI, cage_around(qf), o, names)
    assert not r.success and spent(r.reason) == (100, 100, 2) and r.checks == 102, r.reason
    edge = int(np.ceil(0.2 * np.linalg.norm(HI[:5] - LO[:5]) / 0.005))  # RRTConnect's range: 0.2 × the box's diagonal
    assert f"one RRTConnect edge (1.34 rad long) needs {edge} checks at planner.free_resolution_deg = 0.2865°" in r.reason
    assert "more than planner.free_checks = 100 allows" in r.reason and "unreachable" not in r.reason
    assert set(OPTION_KEYS) == set(fp.OPTION_NAMES)  # the joint moves name every option by its problem-file key


@pytest.mark.parametrize("which", ["start", "goal"])
def test_invalid_start_or_goal(which):
    q0, qf = ends(3)
    bad = q0 if which == "start" else qf
    r = plan_free(q0, qf, 3, LO, HI, lambda q: not np.array_equal(q, bad))
    assert not r.success and r.waypoints.shape == (0, 6)
    assert f"the {which} configuration is invalid" in r.reason
    assert r.checks == (1 if which == "start" else 2)


def test_start_is_goal():
    q0, _ = ends(3)
    r = plan_free(q0, q0.copy(), 3, LO, HI, wall)
    assert r.success and r.waypoints.shape == (1, 6) and np.array_equal(r.waypoints[0], q0) and r.length == 0.0


def test_final_recheck_catches_a_bad_path(monkeypatch):
    """The independent re-check: a planner answer through the wall (as if smoothing had cut a corner) fails."""
    q0, qf = ends(3)
    free = [0, 1, 3, 4, 5]
    monkeypatch.setattr(fp, "_plan", lambda chk, x0, xf, *a: (np.array([x0, xf]), [1], "a fake path"))
    r = plan_free(q0, qf, 3, LO, HI, wall)
    assert not r.success and "final re-check found an invalid configuration" in r.reason
    mid = (q0[free] + qf[free]) / 2
    mid[:2] = 0.65, 0.0  # through the gap: the same check passes it
    monkeypatch.setattr(fp, "_plan", lambda chk, x0, xf, *a: (np.array([x0, mid, xf]), [1, 1], "a fake path"))
    assert plan_free(q0, qf, 3, LO, HI, wall).success


def test_exceptions_of_is_valid_propagate():
    q0, qf = ends(3)
    calls = [0]

    def flaky(q):
        calls[0] += 1
        if calls[0] > 100:
            raise RuntimeError("the collision checker broke")
        return wall(q)

    with pytest.raises(RuntimeError, match="collision checker broke"):
        plan_free(q0, qf, 3, LO, HI, flaky)
    assert calls[0] == 101  # OMPL was stopped at once
    with pytest.raises(InputError, match="is_valid: expected it to return a bool"):
        plan_free(q0, qf, 3, LO, HI, lambda q: 1)


def test_quiet_and_log_level_restored():
    level = ou.getLogLevel()
    q0, qf = ends(3)
    plan_free(q0, qf, 3, LO, HI, wall)
    assert ou.getLogLevel() == level
    code = ("import numpy as np\nfrom planner.paths.sampling import plan_free, FreePathOptions\n"
            "lo, hi = np.full(6, -1.5), np.full(6, 1.5)\n"
            "ok = lambda q: not (abs(q[1]) < 0.1 and not 0.5 < q[0] < 0.8)\n"
            "q0, qf = np.array([0, -0.8, 0.3, 0.2, -0.1, 0.4]), np.array([0, 0.8, 0.3, -0.2, 0.1, -0.4])\n"
            "r = plan_free(q0, qf, 3, lo, hi, ok)\nassert r.success\n"
            "r = plan_free(q0, qf, 3, lo, hi, lambda q: abs(q[0]) < 1, FreePathOptions(time_limit=0.05))\n"
            "r = plan_free(q0, qf, 3, lo, hi, lambda q: abs(q[1]) > 0.1, FreePathOptions(time_limit=0.05))\nassert not r.success\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout == "" and out.stderr == ""  # neither OMPL's log nor nanobind's leak report


def test_edge_points():
    a, b = np.array([0.0, 0.1]), np.array([1.0 / 3.0, -0.7])
    p = edge_points(a, b, 7)
    assert p.shape == (7, 2) and np.array_equal(p[-1], b)
    assert np.allclose(np.diff(np.vstack([a, p]), axis=0), (b - a) / 7, rtol=0, atol=1e-15)


Q0, QF = ends(3)
BAD = [
    (dict(q_start=Q0[:5]), r"q_start: expected shape \(6\), got \(5,\)"),
    (dict(q_goal=np.r_[QF[:5], np.nan]), "q_goal: contains a non-finite value"),
    (dict(locked_joint=0), "locked_joint: joints are numbered 1..6"),
    (dict(locked_joint=7), "locked_joint: joints are numbered 1..6"),
    (dict(locked_joint=3.0), "locked_joint: expected a joint number"),
    (dict(q_goal=np.r_[QF[:2], 0.31, QF[3:]]), "q_goal: the locked joint 3 is 0.31 rad, q_start has 0.3"),
    (dict(q_start=np.r_[2.0, Q0[1:]]), r"q_start: joint 1 is 2 rad, outside its limits \[-1.5, 1.5\]"),
    (dict(q_goal=np.r_[QF[:5], -1.6]), "q_goal: joint 6 is -1.6 rad, outside"),
    (dict(q_max=np.r_[HI[:4], -1.5, HI[5]]), "q_max: joint 5 has q_max -1.5 <= q_min -1.5"),
    (dict(q_min=np.zeros((2, 6))), r"q_min: expected shape \(6\)"),
    (dict(is_valid=3), "is_valid: expected a callable"),
    (dict(options={"time_limit": 1}), "options: expected a FreePathOptions"),
]


@pytest.mark.parametrize("change, message", BAD)
def test_input_errors(change, message):
    kw = dict(q_start=Q0, q_goal=QF, locked_joint=3, q_min=LO, q_max=HI, is_valid=wall) | change
    with pytest.raises(InputError, match=message):
        plan_free(**kw)


@pytest.mark.parametrize("change, message", [
    (dict(time_limit=0), "options.time_limit: expected a positive number"),
    (dict(resolution=-0.01), "options.resolution: expected a positive number"),
    (dict(max_step=float("nan")), "options.max_step: expected a finite number"),
    (dict(seed=0), "options.seed: expected an integer 1..4294967295"),
    (dict(seed=1.5), "options.seed"),
    (dict(seed=2**32), "options.seed"),
    (dict(simplify="yes"), "options.simplify: expected True or False"),
])
def test_option_errors(change, message):
    with pytest.raises(InputError, match=message):
        FreePathOptions(**change)
