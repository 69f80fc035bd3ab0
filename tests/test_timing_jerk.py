"""The jerk profile is smooth (issue 18, item 13): the LP's profile is averaged twice, so its jerk is
continuous and does not chatter between 0 and the limit; a switch is defined in
planner.timing.smoothness (a jump of the jerk between consecutive samples by more than half the
limit). The shipped problems' timing inputs (tests/data/shipped_timing.json) switch at most a few
times per second per joint, and take no longer than they did with one average. Nor does the jerk
chatter (bench/timing_recheck.py's ``chatter``, the benchmark's metric: the median jump between samples): the LP's
reference is moved onto uniform knots before it is averaged, where its intervals' lengths vary
(issue 21, item 6)."""

from __future__ import annotations

import bisect
import json
import sys
import tomllib
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from planner import plan
from planner.problem.loader import problem_from_dict
from planner.timing import TimingOptions, jerk_switch_rate, jerk_switches, time_parameterize
from planner.timing.profiles import FilteredProfile, ReferenceProfile, uniform_reference
from robot import Arm
from robot.core.errors import InputError

from .test_timing import assert_ok

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from timing_recheck import chatter as jerk_chatter  # the benchmark's metric: one definition, also run on older revisions

ROOT = Path(__file__).resolve().parents[1]
SEGMENTS = json.loads((Path(__file__).parent / "data" / "shipped_timing.json").read_text())["segments"]
#: The most switches per second per joint on the shipped problems (the stop of a failure, Ruckig's
#: jerk-limited S-curve, has 3 in its 0.7 s; the single average had up to 48 per second).
MAX_SWITCH_RATE = 5.0
#: The most chatter (the worst joint's median jump of the jerk between samples over the middle of
#: the motion, a fraction of its limit) on the shipped segments: the plain average reached 0.078 on
#: the UR5 line, where the LP's intervals last up to ~1.25 times its window.
MAX_CHATTER = 0.02


class Limits:
    """What assert_ok reads off an arm, set per segment."""

    v_max = a_max = j_max = np.zeros(6)


def reference(rng: np.random.Generator, n: int, v0: float) -> ReferenceProfile:
    """A reference from speed ``v0`` to rest with random constant accelerations on intervals of
    random length (0.02..0.03 s), its speeds kept positive."""
    dt = rng.uniform(0.02, 0.03, n)
    v = np.empty(n + 1)
    v[0] = v0
    v[1:] = np.abs(np.sin(np.linspace(0.3, np.pi, n))) + rng.uniform(0.0, 0.05, n)
    v[-1] = 0.0
    u = np.diff(v) / dt
    s = np.concatenate([[0.0], np.cumsum((v[:-1] + v[1:]) / 2 * dt)])
    return ReferenceProfile(t=np.concatenate([[0.0], np.cumsum(dt)]), s=s, v=v, u=u)


@pytest.mark.parametrize("v0", [0.0, 0.7])
def test_the_second_average_is_the_average_of_the_first(v0):
    ref = reference(np.random.default_rng(3), 40, v0)
    tau, tau2 = 0.02, 0.01
    run_up = v0 * (tau + tau2) / 2
    ref = ReferenceProfile(ref.t, ref.s + run_up, ref.v, ref.u)
    L = float(ref.s[-1])
    one = FilteredProfile(ref, tau, v0, L)
    two = FilteredProfile(ref, tau, v0, L, tau2)
    assert two.end == pytest.approx(one.end + tau2)
    # s₂(t) = (1/τ₂)∫ s₁ over [t − τ₂, t], by quadrature (s₁ before 0 continues at v0, as the prefix does)
    t = np.linspace(0.0, two.end, 301)
    x = (np.arange(400) + 0.5) / 400
    inner = np.array([np.mean(_unclipped(one, ti - tau2 * x)) for ti in t])
    s2 = two.eval(t)[0]
    np.testing.assert_allclose(s2[t < two.end - 1e-9], np.clip(inner, 0, L)[t < two.end - 1e-9], atol=1e-7)
    # the boundary states: from (0, v0, 0) to (L, 0, 0), exactly
    s, sd, sdd, _ = two.eval(np.array([0.0, two.end]))
    assert abs(s[0]) < 1e-12 and sd[0] == pytest.approx(v0, abs=1e-12) and abs(sdd[0]) < 1e-9
    assert s[1] == L and sd[1] == 0.0 and sdd[1] == 0.0
    # never above the first average's peaks, and the jerk continuous (Lipschitz 2·max|s⃛₁|/τ₂)
    dense = np.linspace(0.0, two.end, 20001)
    _, sd1, sdd1, j1 = one.eval(dense)
    _, sd2, sdd2, j2 = two.eval(dense)
    assert np.max(np.abs(j2)) <= np.max(np.abs(j1)) * (1 + 1e-9)
    assert np.max(np.abs(sdd2)) <= np.max(np.abs(sdd1)) * (1 + 1e-9)
    step = np.abs(np.diff(j2)) / np.diff(dense)
    assert step.max() <= 2 * np.max(np.abs(j1)) / tau2 * (1 + 1e-6)
    assert np.max(np.abs(np.diff(j1))) > 0.5 * np.max(np.abs(j1))       # the first one's jerk jumps
    assert np.all(np.diff(two.eval(dense)[0]) >= 0)


def _unclipped(p: FilteredProfile, t: np.ndarray) -> np.ndarray:
    """The first average's s at ``t`` without the clip to [0, L] (for t < 0: the prefix)."""
    a, b = p._ref(t, 0.0, "right"), p._ref(t, p.tau, "right")
    return ((a[2] - b[2]) + (a[3] - b[3])) / p.tau


def test_a_switch_is_a_jump_of_more_than_half_the_limit():
    J = np.full(6, 10.0)
    x = np.zeros((6, 6))
    x[:, 0] = [0, 10, 10, 0, -10, 0]        # an S-curve's jerk: 4 switches
    x[:, 1] = [0, 4, 8, 10, 6, 2]           # ramps of up to 4.99 per sample: none
    x[:, 2] = [0, 5.01, 0, 5.01, 0, 0]       # chatter just over half the limit: 4
    assert jerk_switches(x, J).tolist() == [4, 0, 4, 0, 0, 0]
    t = np.arange(6) * 0.004
    assert jerk_switch_rate(t, x, J).tolist() == [4.0, 0.0, 4.0, 0.0, 0.0, 0.0]     # per second, at least 1 s
    t2 = np.arange(6) * 0.5
    assert jerk_switch_rate(t2, x, J)[0] == pytest.approx(4 / 2.5)


@pytest.mark.parametrize("seg", SEGMENTS, ids=[f"{g['problem']}-{g['phase']}" for g in SEGMENTS])
def test_shipped_segments_have_a_smooth_jerk_and_no_longer_duration(seg):
    W = np.array(seg["waypoints_rad"])
    lims = [np.array(seg[k]) for k in ("v_max", "a_max", "j_max")]
    h = seg["period_s"]
    r = time_parameterize(W, *lims, period=h, locked_joint=seg["locked_joint"], start_speed=seg["start_speed"])
    Limits.v_max, Limits.a_max, Limits.j_max = lims
    assert_ok(Limits, r, W, seg["locked_joint"], period=h)
    tr = r.trajectory
    rate = jerk_switch_rate(tr.t, tr.qddd, lims[2])
    assert rate.max() <= MAX_SWITCH_RATE, (rate, r.reason)
    chatter = jerk_chatter(tr.t, tr.qddd, lims[2])
    assert chatter.max() <= MAX_CHATTER, (chatter, r.reason)
    # the duration ratio is no worse: at most one period over the single average's duration
    assert r.duration <= seg["duration_before_s"] + h + 1e-9, r.reason


def test_one_average_chatters_on_the_ur5_line():
    # the regression itself: the same LP with one average (lp_smoothing = 0) switches at ~every ramp
    seg = next(g for g in SEGMENTS if g["problem"] == "ur5_urdf_lock2")
    W, lims = np.array(seg["waypoints_rad"]), [np.array(seg[k]) for k in ("v_max", "a_max", "j_max")]
    runs = {f: time_parameterize(W, *lims, locked_joint=2, options=TimingOptions(lp_smoothing=f)) for f in (0.0, 0.5)}
    rates = {f: jerk_switch_rate(r.trajectory.t, r.trajectory.qddd, lims[2]).max() for f, r in runs.items()}
    assert rates[0.0] > 30 and rates[0.5] <= 3.0, rates     # 3 switches in 1.06 s since the signed jerk rows (1 before)
    assert runs[0.5].ratio <= runs[0.0].ratio * 1.01


def _line(name: str) -> tuple[np.ndarray, list[np.ndarray], int]:
    """The waypoints, limits and locked joint of a line: a shipped segment's, or paper case 2's."""
    if name == "paper_case2":
        data = json.loads((Path(__file__).parent / "data" / "paper_case2_line.json").read_text())
        arm = Arm.paper()
        return np.array(data["waypoints_rad"]), [arm.v_max, arm.a_max, arm.j_max], 2
    seg = next(g for g in SEGMENTS if g["problem"] == name)
    return np.array(seg["waypoints_rad"]), [np.array(seg[k]) for k in ("v_max", "a_max", "j_max")], seg["locked_joint"]


@pytest.mark.parametrize(("name", "before"), [("ur5_urdf_lock2", 0.05), ("paper_case2", 0.04)])
def test_uniform_knots_stop_the_jerk_pulsing(name, before):
    """The regression: with the plain average (``lp_uniform_knots=False``) the jerk pulses between the
    ramp's and 0 where the LP's intervals last longer than its window (the UR5 line: a median jump
    of 7.8 % of a limit between samples; paper case 2's line: 5.8 % on joint 1); on uniform knots
    below 1 %, every limit held, no longer (the LP alone: on paper case 2's line Ruckig's profile,
    smooth by construction, now ends as early)."""
    W, lims, locked = _line(name)
    runs = {u: time_parameterize(W, *lims, locked_joint=locked, options=TimingOptions(lp_uniform_knots=u, schemes=("lp",)))
            for u in (False, True)}
    chat = {u: jerk_chatter(r.trajectory.t, r.trajectory.qddd, lims[2]).max() for u, r in runs.items()}
    assert chat[False] > before and chat[True] < 0.01, chat
    Limits.v_max, Limits.a_max, Limits.j_max = lims
    assert_ok(Limits, runs[True], W, locked)
    assert runs[True].scheme == "lp" and runs[True].duration <= runs[False].duration + 1e-12, (runs[True].reason, runs[False].reason)


def test_chatter_is_the_typical_jump_of_the_jerk_in_the_middle():
    J = np.array([10.0, 20.0, 10.0, 10.0, 10.0, 10.0])
    t = np.arange(101) * 0.01
    x = np.zeros((101, 6))
    x[:, 0] = 5.0 * (np.arange(101) % 2)              # zig-zag by half the limit every sample
    x[:, 1] = np.linspace(-20.0, 20.0, 101)           # a ramp over the whole motion: 2 % of the limit a sample
    x[:5, 2], x[-5:, 2] = 10.0, -10.0                 # jumps at the ends only: left out
    got = jerk_chatter(t, x, J)
    assert got[0] == pytest.approx(0.5) and got[1] == pytest.approx(0.02) and got[2] == 0.0 and got[3] == 0.0
    assert jerk_chatter(t[:2], x[:2], J).tolist() == [0.0] * 6


@pytest.mark.parametrize("v0", [0.0, 0.6])
def test_the_uniform_reference_keeps_the_ends_and_meets_every_ramp(v0):
    """A reference whose intervals last 1..1.3 τ: on uniform knots (every τ' >= τ) it still starts
    at ``v0`` and ends at rest at the same position; its average over τ' (the rest of the two windows
    after it) has a jerk that follows the chord of the plain one's acceleration: no pulses, never
    above the plain one's largest."""
    rng = np.random.default_rng(5)
    tau, n = 0.01, 80
    dt = tau * rng.uniform(1.0, 1.3, n)
    v = v0 + np.sin(np.linspace(0.0, np.pi, n + 1)) * 0.8
    v[-1] = 0.0
    u = np.diff(v) / dt
    s = v0 * tau * 1.5 / 2 + np.concatenate([[0.0], np.cumsum((v[:-1] + v[1:]) / 2 * dt)])
    ref = ReferenceProfile(t=np.concatenate([[0.0], np.cumsum(dt)]), s=s, v=v, u=u)
    uni = uniform_reference(ref, tau, v0)
    assert uni is not None
    tp = float(uni.t[1])
    assert tau <= tp <= tau * (1 + 1 / int(ref.duration // tau)) + 1e-15 and np.allclose(np.diff(uni.t), tp, rtol=1e-12)
    assert uni.v[0] == v0 and uni.v[-1] == 0.0 and uni.s[0] == ref.s[0] and uni.s[-1] == ref.s[-1]
    assert uni.duration == pytest.approx(ref.duration, rel=1e-12)
    np.testing.assert_allclose(uni.s[1:], uni.s[0] + np.cumsum((uni.v[:-1] + uni.v[1:]) / 2 * tp), rtol=1e-12)
    L = float(ref.s[-1])
    plain = FilteredProfile(ref, tau, v0, L, 0.5 * tau)
    smooth = FilteredProfile(uni, tp, v0, L, 1.5 * tau - tp)
    assert smooth.end == pytest.approx(plain.end, rel=1e-12)
    t = np.arange(0.0, plain.end, 0.001)
    jp, js = plain.eval(t)[3], smooth.eval(t)[3]
    peak = np.abs(jp).max()
    mid = slice(len(t) // 10, -len(t) // 10)
    dp, ds = (np.median(np.abs(np.diff(x[mid]))) / peak for x in (jp, js))
    assert ds < 0.3 * dp, (dp, ds)
    assert np.abs(js).max() <= peak * 1.01
    assert smooth.eval(np.array([0.0]))[0][0] == pytest.approx(0.0, abs=1e-12) and smooth.eval(np.array([smooth.end]))[0][0] == L


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan")])
def test_lp_smoothing_is_a_fraction_of_the_window(bad):
    with pytest.raises(InputError, match="lp_smoothing"):
        TimingOptions(lp_smoothing=bad)


def _exact_average(p: FilteredProfile, t: float) -> float:
    """The twice-averaged s at ``t`` from its definition, in exact rational arithmetic on the same
    knots (the second difference of the reference's double integral over τ and τ₂)."""
    T, S, V, U = ([Fraction(float(x)) for x in a] for a in (p.T0, p.S0, p.V0, p.U))
    P, Q = [Fraction(0)], [Fraction(0)]
    for k in range(len(T) - 1):
        d = T[k + 1] - T[k]
        Q.append(Q[-1] + P[-1] * d + S[k] * d ** 2 / 2 + V[k] * d ** 3 / 6 + U[k] * d ** 4 / 24)
        P.append(P[-1] + S[k] * d + V[k] * d ** 2 / 2 + U[k] * d ** 3 / 6)

    def q(x: Fraction) -> Fraction:
        i = max(0, bisect.bisect_right(T, x) - 1)
        d = x - T[i]
        return Q[i] + P[i] * d + S[i] * d ** 2 / 2 + V[i] * d ** 3 / 6 + U[i] * d ** 4 / 24

    x, a, b = Fraction(t), Fraction(p.tau), Fraction(p.tau2)
    return float((q(x) - q(x - a) - q(x - b) + q(x - a - b)) / (a * b))


def test_a_long_average_carries_no_round_off_noise():
    """An 18 s profile (1,800 knots) evaluated at a 4 ms period: s within 1e-13·L of its exact value.
    Plain prefix sums, differenced at t and t - τ and divided by τ·τ₂, were off by 2.3e-12·L, which
    came back as ±2 % jitter in the third differences of the positions at a jerk limit of 0.01 rad/s³
    (adversarial run, seed 2027 case 188)."""
    rng = np.random.default_rng(1)
    dt = 0.01 + rng.uniform(0.0, 1e-3, 1800)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    v = np.abs(np.concatenate([[0.0], np.cumsum(rng.uniform(-0.05, 0.05, 1800) * dt)])) + 0.01
    u = np.diff(v) / dt
    s = np.concatenate([[0.0], np.cumsum(v[:-1] * dt + u * dt ** 2 / 2)])
    p = FilteredProfile(ReferenceProfile(t=t, s=s, v=v, u=u), 0.098, 0.0, float(s[-1]), 0.049)
    times = np.arange(250, 4400, 97) * 0.004
    got = p.eval(times)[0]
    err = max(abs(_exact_average(p, float(x)) - g) for x, g in zip(times, got, strict=True))
    assert err < 1e-13 * s[-1]


def test_positions_keep_a_tiny_jerk_limit_by_their_third_differences():
    """paper_sweep with j_max = 0.01 rad/s³ (a = 1e5, v = 0.5): the positions' third differences over
    h³ stay within the limit (64 ulp of noise allowed), as an independent check reads them; they
    reached 1.0029× before (adversarial run, seed 2027 case 188)."""
    data = tomllib.loads((ROOT / "problems" / "paper_sweep.toml").read_text())
    data["robot"]["limits"] = {"v_max_rad_s": 0.5, "a_max_rad_s2": 1e5, "j_max_rad_s3": 0.01}
    r = plan(problem_from_dict(data, source="paper_sweep_j001.toml", base_dir=ROOT / "problems"))
    assert r.success, r.reason
    q, h = r.trajectory.q, float(np.diff(r.trajectory.t).mean())
    noise = 64 * 8 * np.finfo(float).eps * np.abs(q).max() / h ** 3
    assert (np.abs(np.diff(q, 3, axis=0)) / h ** 3).max() <= 0.01 * (1 + 1e-6) + noise
