"""The jerk profile is smooth (issue 18, item 13): the LP's profile is averaged twice, so its jerk is
continuous and does not chatter between 0 and the limit; a switch is defined in
planner.timing.smoothness (a jump of the jerk between consecutive samples by more than half the
limit). The shipped problems' timing inputs (tests/data/shipped_timing.json) switch at most a few
times per second per joint, and take no longer than they did with one average."""

from __future__ import annotations

import bisect
import json
import tomllib
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from planner import plan
from planner.problem.loader import problem_from_dict
from planner.timing import TimingOptions, jerk_switch_rate, jerk_switches, time_parameterize
from planner.timing.profiles import FilteredProfile, ReferenceProfile
from robot.core.errors import InputError

from .test_timing import assert_ok

ROOT = Path(__file__).resolve().parents[1]
SEGMENTS = json.loads((Path(__file__).parent / "data" / "shipped_timing.json").read_text())["segments"]
#: The most switches per second per joint on the shipped problems (the stop of a failure, Ruckig's
#: jerk-limited S-curve, has 3 in its 0.7 s; the single average had up to 48 per second).
MAX_SWITCH_RATE = 5.0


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
