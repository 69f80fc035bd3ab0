"""Time parameterization (planner.timing): every limit at every sample and between samples (finite
differences), the arm on the spline path, the locked joint bit-exact, rest-to-rest or from a start
speed, durations against the lower bounds, clear failures, and misuse. No timed assertions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from planner.timing import JointPath, TimingOptions, time_parameterize
from robot.core.errors import InputError

from .conftest import DEG, repro

Q0 = np.array([0, 60, 30, 10, -80, 30]) * DEG       # the paper's case 1, joint 2 at 60°
QF = np.array([5, 60, 65, 10, -120, 90]) * DEG
REL = 1e-6                                            # the acceptance's relative tolerance on limits


def joint_line(n: int = 100, q0: np.ndarray = Q0, qf: np.ndarray = QF) -> np.ndarray:
    lam = np.linspace(0.0, 1.0, n)[:, None]
    return q0 + (qf - q0) * lam


def sine_path(n: int = 100, amp: float = 1.0) -> np.ndarray:
    """A curved joint path: the line plus sines on joints 1 and 4 (joint 2 stays at 60°)."""
    W = joint_line(n)
    lam = np.linspace(0.0, 1.0, n)
    W[:, 0] += 0.2 * amp * np.sin(np.pi * lam)
    W[:, 3] += 0.3 * amp * np.sin(2 * np.pi * lam)
    return W


def cartesian_line(arm, n: int = 40) -> np.ndarray:
    """The paper's case 1 as a real Cartesian line: positions linear, orientations slerped, each pose
    turned by the exact fault-tolerance angle γ_i that the arm with joint 2 locked at 60° reaches,
    on the root nearest the previous waypoint."""
    T0, T1 = arm.fk(Q0), arm.fk(QF)
    locked = arm.lock(2, Q0[1])
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([T0[:3, :3], T1[:3, :3]])))
    qs = [Q0]
    for u in np.linspace(0.0, 1.0, n)[1:]:
        T = np.eye(4)
        T[:3, :3] = slerp(u).as_matrix()
        T[:3, 3] = (1 - u) * T0[:3, 3] + u * T1[:3, 3]
        roots = locked.solve_gamma(T, gamma_range=(-0.5, 0.5)).roots
        qs.append(min(roots, key=lambda r: np.linalg.norm(r.q - qs[-1])).q)
    W = np.array(qs)
    assert np.all(W[:, 1] == Q0[1]) and np.abs(np.diff(W, axis=0)).max() < 0.1
    return W


def smooth_random_path(rng: np.random.Generator, n: int, locked: int | None) -> np.ndarray:
    """A smooth random joint path (a line plus two low harmonics per joint), ``locked`` held."""
    lam = np.linspace(0.0, 1.0, n)[:, None]
    q0 = rng.uniform(-2.0, 2.0, 6)
    W = q0 + rng.uniform(-0.8, 0.8, 6) * lam
    for k in (1, 2):
        W += rng.uniform(-0.15, 0.15, 6) / k * np.sin(k * np.pi * lam)
    if locked is not None:
        W[:, locked - 1] = q0[locked - 1]
    return W


def assert_ok(arm, r, W, locked: int | None, start_speed: float = 0.0, period: float = 0.004) -> None:
    """Everything the result promises, checked from the samples."""
    assert r.success and r.status == "ok", r.reason
    tr = r.trajectory
    t, q, qd, qdd, qddd = tr.t, tr.q, tr.qd, tr.qdd, tr.qddd
    K = len(t)
    assert K >= 2 and all(x.shape == (K, 6) for x in (q, qd, qdd, qddd))
    assert all(np.all(np.isfinite(x)) for x in (t, q, qd, qdd, qddd))
    # a uniform time base from 0, the duration is its end
    assert t[0] == 0.0
    assert np.allclose(np.diff(t), period, rtol=0, atol=1e-12)
    assert r.duration == pytest.approx(t[-1])
    # every limit at every sample ...
    lims = (arm.v_max, arm.a_max, arm.j_max)
    for x, lim in zip((qd, qdd, qddd), lims, strict=True):
        assert np.all(np.abs(x) <= lim * (1 + REL)), np.max(np.abs(x) / lim)
    # ... and between samples: difference quotients are interval averages of the next derivative
    for x, lim in zip((q, qd, qdd), lims, strict=True):
        fd = np.diff(x, axis=0) / period
        assert np.all(np.abs(fd) <= lim * (1 + REL)), np.max(np.abs(fd) / lim)
    # the reported derivatives are the derivatives of the samples: the trapezoid rule holds to
    # h²·|q⃛|/12 for the velocity and, as the jerk may jump (by 2 j at most), to h·j/4 for the
    # acceleration
    for x, dx, bound in ((q, qd, period ** 2 * arm.j_max / 12), (qd, qdd, period * arm.j_max / 4)):
        err = np.abs(np.diff(x, axis=0) / period - 0.5 * (dx[1:] + dx[:-1]))
        assert np.all(err <= bound * (1 + 1e-6) + 1e-12), np.max(err / bound)
    for name, u in (("velocity", r.velocity_utilization), ("acceleration", r.acceleration_utilization),
                    ("jerk", r.jerk_utilization)):
        assert 0.0 < u <= 1 + REL, name
    # the locked joint: bit for bit, derivatives exactly zero
    if locked is not None:
        j = locked - 1
        assert tr.locked_joint == locked and tr.locked_angle == W[0, j]
        assert np.all(q[:, j] == W[0, j])
        assert np.all(qd[:, j] == 0.0) and np.all(qdd[:, j] == 0.0) and np.all(qddd[:, j] == 0.0)
    # on the path: q = p(s), s non-decreasing over [0, L]
    s = tr.s
    assert s[0] == 0.0 and s[-1] == r.path.length
    assert np.all(np.diff(s) >= 0)
    assert np.abs(q - r.path(s)).max() < 1e-12
    assert r.max_path_deviation < 1e-12
    # boundary states: the first waypoint with the start speed, the last waypoint at rest
    assert np.array_equal(q[0], W[0]) and np.array_equal(q[-1], W[-1])
    assert np.abs(qd[0] - r.path(0.0, 1) * start_speed).max() < 1e-12
    assert np.abs(qdd[0] - r.path(0.0, 2) * start_speed ** 2).max() < 1e-12
    assert np.all(qd[-1] == 0.0) and np.all(qdd[-1] == 0.0)
    # the lower bounds
    assert r.lower_bound == pytest.approx(max(r.toppra_duration, r.ruckig_p2p_duration))
    assert r.ratio == pytest.approx(r.duration / r.lower_bound)
    assert r.duration >= r.lower_bound * (1 - 1e-9)


# ----------------------------------------------------------------------------------------- paths


def test_straight_joint_line_is_near_optimal(arm):
    W = joint_line()
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert_ok(arm, r, W, 2)
    # a straight joint line is Ruckig's own problem: within the margin, the period and nothing else
    assert r.ratio <= 1.02, r.reason


def test_two_waypoints(arm):
    W = np.stack([Q0, QF])
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert_ok(arm, r, W, 2)
    assert r.ratio <= 1.02


@pytest.mark.parametrize("amp", [0.3, 1.0])
def test_curved_sine_path(arm, amp):
    W = sine_path(amp=amp)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert_ok(arm, r, W, 2)
    assert r.ratio <= 1.25, r.reason


def test_cartesian_line_with_joint_2_locked(arm):
    W = cartesian_line(arm)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert_ok(arm, r, W, 2)
    assert r.ratio <= 1.25, r.reason
    # the tool ends exactly where the last waypoint puts it
    assert np.abs(arm.fk(r.trajectory.q[-1]) - arm.fk(QF)).max() < 1e-9


@pytest.mark.parametrize("locked", [1, 2, 3, 4, 5, 6, None])
def test_every_locked_joint(arm, locked):
    rng = np.random.default_rng(10 + (locked or 0))
    W = smooth_random_path(rng, 60, locked)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=locked)
    assert_ok(arm, r, W, locked)


@pytest.mark.parametrize("seed", range(6))
def test_random_smooth_paths(arm, seed):
    rng = np.random.default_rng(seed)
    locked = int(rng.integers(1, 7))
    W = smooth_random_path(rng, int(rng.integers(20, 120)), locked)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=locked)
    try:
        assert_ok(arm, r, W, locked)
        assert r.ratio <= 2.0         # sharp random turns: jerk, which the bounds ignore, dominates
    except AssertionError:
        print(repro(W=W, locked=locked))
        raise


@pytest.mark.parametrize(("seed", "before", "now"), [(1, 1.5516, 1.30), (3, 1.1964, 1.14)])
def test_the_lp_keeps_the_sign_of_the_jerk_coupling(arm, seed, before, now):
    """The LP's jerk rows bound ``p'Δu/τ + ṡ(3p''ũ + p'''x)`` with its sign, at TOPP-RA's speed and at
    rest (it is linear in ṡ), not ``|p'||Δu|/τ + |ṡ(3p''ũ + p'''x)|``: where the coupling pulls
    against the ramp the triangle rows forbade ramps the arm can take. Ratios with the triangle rows
    alone in the comment (``before``)."""
    rng = np.random.default_rng(seed)
    locked = int(rng.integers(1, 7))
    W = smooth_random_path(rng, int(rng.integers(20, 120)), locked)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=locked)
    assert_ok(arm, r, W, locked)
    assert r.ratio <= now < before, r.reason


def test_a_profile_ending_just_past_a_sample_ends_at_the_one_before(arm):
    """The samples run to the first at or after the motion's end: the LP's 2.4327 s would last
    2.436 s; compressed by 0.03 % (every limit and resolution rule still checked) it lasts 2.432 s."""
    rng = np.random.default_rng(0)
    locked = int(rng.integers(1, 7))
    W = smooth_random_path(rng, int(rng.integers(20, 120)), locked)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=locked)
    assert_ok(arm, r, W, locked)
    assert r.time_scale < 1 and r.duration < r.candidates[r.scheme], r.reason


def test_the_candidate_that_ends_at_the_earliest_sample_once_snapped_wins(arm):
    """paper case 2's line (bench/timing_bench.py's): the LP's plain profile lasts 0.93745 s and
    cannot end a sample sooner than 0.940 s; Ruckig's lasts 0.93913 s and snaps to 0.936 s. The
    shortest before snapping won (0.940 s); every candidate that could end sooner is snapped now."""
    data = json.loads((Path(__file__).parent / "data" / "paper_case2_line.json").read_text())
    W = np.array(data["waypoints_rad"])
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, options=TimingOptions(lp_uniform_knots=False))
    assert_ok(arm, r, W, 2)
    assert r.candidates["lp"] < r.candidates["ruckig"] and r.scheme == "ruckig", r.reason
    assert r.duration == pytest.approx(0.936, abs=1e-12), r.reason


def test_a_sharp_transfer_keeps_the_triangle_rows_when_they_are_shorter(arm):
    """Far from the bound (a long, sharply curved transfer: p''' jumps by much at the knots, and the
    signed rows take its whole range on each ramp) the LP with the triangle rows, repaired by
    scaling, is compared too: capture_lock2's transfer keeps main's 7.048 s (7.616 s signed alone)."""
    import json

    seg = next(g for g in json.loads((Path(__file__).parent / "data" / "shipped_timing.json").read_text())["segments"]
               if g["problem"] == "capture_lock2" and g["phase"] == "transfer")
    W = np.array(seg["waypoints_rad"])
    r = time_parameterize(W, seg["v_max"], seg["a_max"], seg["j_max"], period=seg["period_s"], locked_joint=seg["locked_joint"])
    assert r.success and r.duration <= 7.048 + 1e-9, r.reason


def test_other_limits_and_period(arm):
    W = sine_path(amp=0.5)
    v, a, j = arm.v_max * 2.0, arm.a_max * 0.5, arm.j_max * 3.0
    r = time_parameterize(W, v, a, j, locked_joint=2, period=0.01)

    class Limits:                                         # assert_ok reads the limits off an arm
        v_max, a_max, j_max = v, a, j

    assert_ok(Limits, r, W, 2, period=0.01)


@pytest.mark.parametrize("scheme", ["lp", "ruckig", "filtered"])
def test_each_scheme_alone_is_valid(arm, scheme):
    W = sine_path(amp=0.3)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2,
                          options=TimingOptions(schemes=(scheme,)))
    assert_ok(arm, r, W, 2)
    assert r.scheme.split("+")[0] == scheme


def test_lp_beats_the_simple_schemes_on_a_curved_path(arm):
    W = cartesian_line(arm)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2,
                          options=TimingOptions(schemes=("lp", "ruckig")))
    assert r.scheme.startswith("lp")
    assert r.candidates["lp" if "lp" in r.candidates else r.scheme] < r.candidates["ruckig"]


# ----------------------------------------------------------------------------------- start speed


@pytest.mark.parametrize("v0", [0.1, 0.4])
def test_start_speed_on_a_line(arm, v0):
    W = joint_line()
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, start_speed=v0)
    assert_ok(arm, r, W, 2, start_speed=v0)
    assert np.linalg.norm(r.trajectory.qd[0]) > 0
    rest = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert r.duration < rest.duration                  # a running start is faster


@pytest.mark.parametrize("v0", [0.1, 0.3])
def test_start_speed_on_a_curved_path(arm, v0):
    W = cartesian_line(arm)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, start_speed=v0)
    assert_ok(arm, r, W, 2, start_speed=v0)
    assert r.time_scale == 1.0                         # scaling would change the start speed
    assert r.ratio <= 1.25, r.reason


def test_start_speed_above_a_velocity_limit(arm):
    W = joint_line()
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, start_speed=5.0)
    assert not r.success and r.status == "infeasible_start" and r.trajectory is None
    assert "start_speed" in r.reason and "velocity limit" in r.reason


# -------------------------------------------------------------------------------------- failures


def test_toppra_failure_has_a_clear_reason(arm):
    # within every velocity limit at the start, but the path (0.05 rad) is too short to stop in
    W = joint_line(20, Q0, Q0 + np.array([0.02, 0, 0.03, 0, -0.03, 0.02]))
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, start_speed=0.5)
    assert not r.success
    assert r.status == "toppra_failed" and r.trajectory is None
    assert "TOPP-RA" in r.reason and "start speed" in r.reason and "rad/s" in r.reason
    assert r.reason.count("None") == 0


def test_zero_length_path(arm):
    W = np.stack([Q0, Q0, Q0])
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert r.success and r.status == "zero_length" and r.duration == 0.0
    assert np.array_equal(r.trajectory.q[0], Q0) and np.all(r.trajectory.qd == 0)
    r = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2, start_speed=0.1)
    assert not r.success and r.status == "zero_length"


def test_repeated_waypoints_are_merged(arm):
    W = joint_line(50)
    W2 = np.concatenate([W[:20], W[19:20], W[20:]])
    r = time_parameterize(W2, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert_ok(arm, r, W2, 2)


# ------------------------------------------------------------------------------------ the spline


def test_joint_path_interpolates_by_chord_length(arm):
    W = cartesian_line(arm)
    p = JointPath(W, locked_joint=2)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(W, axis=0), axis=1))])
    assert np.allclose(p.knots, chord, rtol=0, atol=1e-12)
    assert np.abs(p(p.knots) - W).max() < 1e-12
    assert np.all(p(p.knots)[:, 1] == W[0, 1]) and np.all(p(p.knots, 1)[:, 1] == 0.0)
    # exact sups of |p'|, |p''| on windows bound a dense sampling
    rng = np.random.default_rng(3)
    lo = np.sort(rng.uniform(0, p.length, 50))
    hi = np.minimum(lo + rng.uniform(0, 0.2, 50), p.length)
    Q1, Q2, _ = p.sup_abs_on(lo, hi)
    for k in range(50):
        _, d1, d2, _ = p.free_derivatives(np.linspace(lo[k], hi[k], 501))
        assert np.all(np.abs(d1).max(axis=0) <= Q1[k] + 1e-12)
        assert np.all(np.abs(d2).max(axis=0) <= Q2[k] + 1e-12)


# -------------------------------------------------------------------------------------- misuse


def _call(arm, **kw):
    args = {"waypoints": joint_line(10), "v_max": arm.v_max, "a_max": arm.a_max, "j_max": arm.j_max}
    args.update(kw)
    return time_parameterize(args.pop("waypoints"), args.pop("v_max"), args.pop("a_max"), args.pop("j_max"), **args)


@pytest.mark.parametrize("kw, name", [
    ({"waypoints": np.full((10, 6), np.nan)}, "waypoints"),
    ({"waypoints": np.zeros((10, 5))}, "waypoints"),
    ({"waypoints": np.zeros((2, 10, 6))}, "waypoints"),
    ({"waypoints": np.zeros((1, 6))}, "waypoints"),
    ({"waypoints": "abc"}, "waypoints"),
    ({"v_max": np.zeros(6)}, "v_max"),
    ({"a_max": -np.ones(6)}, "a_max"),
    ({"j_max": np.ones(5)}, "j_max"),
    ({"j_max": np.full(6, np.inf)}, "j_max"),
    ({"period": 0.0}, "period"),
    ({"period": float("nan")}, "period"),
    ({"start_speed": -0.1}, "start_speed"),
    ({"locked_joint": 7}, "locked_joint"),
    ({"locked_joint": 1}, "locked_joint"),          # joint 1 moves along the line
    ({"options": "fast"}, "options"),
])
def test_bad_input_names_the_argument(arm, kw, name):
    with pytest.raises(InputError, match=name):
        _call(arm, **kw)


def test_non_constant_locked_column(arm):
    W = joint_line(10)
    W[5, 1] += 1e-15
    with pytest.raises(InputError, match="waypoints.*locked_joint 2"):
        time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)


@pytest.mark.parametrize("kw, name", [
    ({"schemes": ("magic",)}, "options.schemes"),
    ({"schemes": ()}, "options.schemes"),
    ({"gridpoints": 1}, "options.gridpoints"),
    ({"margin": 0.7}, "options.margin"),
    ({"lp_spacing": 0.0}, "options.lp_spacing"),
    ({"max_refinements": 0}, "options.max_refinements"),
])
def test_bad_options(kw, name):
    with pytest.raises(InputError, match=name):
        TimingOptions(**kw)


def test_a_joint_polyline_with_sharp_corners_is_timed_stopping_at_them():
    """OMPL's simplified paths turn sharply at their vertices; when the spline through them cannot be
    timed, or only at more than ``CORNER_RATIO`` times its lower bound (this one: 14.6 s, 2.26x, since
    the LP's signed jerk rows; no profile before), the timing stage also times each straight piece
    from rest to rest (stopping at the corners, 7.9 s here) and keeps the shorter."""
    import json

    from planner.stages.steps import CORNER_RATIO, _at_corners
    from planner.timing import time_parameterize
    from robot import Arm

    d = json.loads((Path(__file__).parent / "data" / "sharp_transfer.json").read_text())
    W, j, arm = np.array(d["waypoints_rad"]), d["locked_joint"], Arm.paper()
    spline = time_parameterize(W, arm.v_max, arm.a_max, arm.j_max, period=0.004, locked_joint=j)
    assert not spline.success or spline.ratio > CORNER_RATIO
    pieces = _at_corners(W, arm, 0.004, j)
    assert pieces is not None and len(pieces) >= 2
    assert not spline.success or sum(p.duration for p in pieces) < spline.duration
    ends = [p.trajectory for p in pieces]
    assert np.array_equal(ends[0].q[0], W[0]) and np.abs(ends[-1].q[-1] - W[-1]).max() <= 1e-12
    for a, b in zip(ends[:-1], ends[1:]):
        assert np.abs(a.q[-1] - b.q[0]).max() <= 1e-12 and not a.qd[-1].any() and not b.qd[0].any()


def test_the_timing_stage_labels_every_piece_of_a_transfer_split_at_its_corners():
    """plan.json pairs each timed piece with its phase: a transfer timed in pieces keeps its label on
    every piece, and the approach after it its own (the durations add up to the whole)."""
    import dataclasses
    import json

    from planner.core.results import PathResult, PathSegment
    from planner.core.status import Status
    from planner.output.summary import timing_dict
    from planner.problem.loader import load_problem
    from planner.stages.steps import failure_stage, timing_stage

    root = Path(__file__).parent
    W = np.array(json.loads((root / "data" / "sharp_transfer.json").read_text())["waypoints_rad"])
    p = load_problem(root.parent / "problems" / "panel_collision.toml")
    fr = dataclasses.replace(failure_stage(p), q_start=W[0])
    A = W[-1] + np.linspace(0, 1, 5)[:, None] * np.array([0.05, 0, 0, 0, 0, 0.0])
    tm = timing_stage(p, fr, PathResult(True, Status.OK, "", "approach", (PathSegment("transfer", W), PathSegment("approach", A))))
    segs = timing_dict(tm)["segments"]
    assert tm.success and len(segs) > 2 and [s["phase"] for s in segs] == ["transfer"] * (len(segs) - 1) + ["approach"]
    assert sum(s["duration"] for s in segs) == pytest.approx(tm.duration) == pytest.approx(tm.trajectory.duration, abs=0.05)
    assert "over 2 segment(s)" in tm.reason
