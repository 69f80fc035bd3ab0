"""Closed-form IK of the UR family (robot.ik_ur): exactness, completeness against an independent
many-start damped least squares, branch labels, singular poses, batch = single, and timing.

FK here is a plain numpy DH product written for these tests (independent of the kernels)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot.ik.kernels import PARALLEL_MIN
from robot.ik.ur import A2, A3, D1, D4, D5, D6, REACH_TOL, UR_P_SIZE, ur_ik, ur_ik_many, ur_params

ALPHA = np.array([0.5 * math.pi, 0.0, 0.0, 0.5 * math.pi, -0.5 * math.pi, 0.0])
#: (d1, a2, a3, d4, d5, d6) [m], the makers' published DH tables.
ARMS = {
    "UR3": (0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
    "UR5": (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
    "UR10": (0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
    "UR5e": (0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
    "UR10e": (0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
}
#: Non-UR sign and length variants of the canonical form.
VARIANTS = {
    "d6=0": (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0),
    "d5<0": (0.089159, -0.425, -0.39225, 0.10915, -0.09465, 0.0823),
    "d4<0,d1<0": (-0.089159, -0.425, -0.39225, -0.10915, 0.09465, -0.0823),
    "a2,a3>0": (0.089159, 0.425, 0.39225, 0.10915, 0.09465, 0.0823),
    "d4=0": (0.089159, -0.425, -0.39225, 0.0, 0.09465, 0.0823),
    "|a2|=|a3|": (0.1, -0.4, 0.4, 0.1, 0.09, 0.08),
}
PAPER_Q = np.array([-0.16631, 1.17222, -2.38090, 1.54411, -2.21885, 2.88017])


def params(dh) -> np.ndarray:
    d1, a2, a3, d4, d5, d6 = dh
    P = ur_params([0.0, a2, a3, 0.0, 0.0, 0.0], ALPHA, [d1, 0.0, 0.0, d4, d5, d6])
    assert P is not None
    return P


def frames(P: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Frames 0..6 of joint vectors ``q (..., 6)`` -> ``(..., 7, 4, 4)``, standard DH, numpy."""
    q = np.asarray(q, dtype=np.float64)
    a = [0.0, P[A2], P[A3], 0.0, 0.0, 0.0]
    d = [P[D1], 0.0, 0.0, P[D4], P[D5], P[D6]]
    F = np.zeros(q.shape[:-1] + (7, 4, 4))
    F[..., 0, :, :] = np.eye(4)
    for i in range(6):
        ct, st, ca, sa = np.cos(q[..., i]), np.sin(q[..., i]), math.cos(ALPHA[i]), math.sin(ALPHA[i])
        A = np.zeros(q.shape[:-1] + (4, 4))
        A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a[i] * ct
        A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a[i] * st
        A[..., 2, 1], A[..., 2, 2], A[..., 2, 3], A[..., 3, 3] = sa, ca, d[i], 1.0
        F[..., i + 1, :, :] = F[..., i, :, :] @ A
    return F


def fk(P: np.ndarray, q: np.ndarray) -> np.ndarray:
    return frames(P, q)[..., 6, :, :]


def pose_err(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and rotation-angle [rad] errors of transforms ``(..., 4, 4)``."""
    dp = np.linalg.norm(A[..., :3, 3] - B[..., :3, 3], axis=-1)
    R = np.swapaxes(A[..., :3, :3], -1, -2) @ B[..., :3, :3]
    v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    return dp, np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0))


def wrapped(x: np.ndarray) -> np.ndarray:
    return (x + math.pi) % (2.0 * math.pi) - math.pi


def random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-math.pi, math.pi, (n, 6))


def labels(P: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Branch index of joint vectors ``q (n, 6)`` from the documented geometric signs."""
    F = frames(P, q)
    r = np.einsum("ni,ni->n", F[:, 5, :3, 3], F[:, 1, :3, 0])  # frame 5's origin · x1
    return 4 * (r < 0) + 2 * (np.sin(q[:, 4]) < 0) + (np.sin(q[:, 2]) < 0)


def assert_exact(P: np.ndarray, T: np.ndarray, q: np.ndarray, ok: np.ndarray, tol: float = 1e-10) -> float:
    """Every ok row of ``q (N, 8, 6)`` reaches ``T (N, 4, 4)``; returns the worst error."""
    dp, dr = pose_err(fk(P, q), np.broadcast_to(T[:, None], q.shape[:2] + (4, 4)))
    worst = max(float(dp[ok].max(initial=0.0)), float(dr[ok].max(initial=0.0)))
    assert worst <= tol, worst
    return worst


def found(q: np.ndarray, ok: np.ndarray, q0: np.ndarray, tol: float = 1e-8) -> np.ndarray:
    """Per pose, the index of the ok branch equal to ``q0 (N, 6)`` mod 2π, or −1."""
    d = np.abs(wrapped(q - q0[:, None])).max(axis=-1)
    d = np.where(ok, d, np.inf)
    i = d.argmin(axis=1)
    return np.where(d[np.arange(len(i)), i] <= tol, i, -1)


# ------------------------------------------------------------------------------------ parameters
def test_params_decide_the_form():
    P = params(ARMS["UR5"])
    assert P.shape == (UR_P_SIZE,) and P.dtype == np.float64 and not P.flags.writeable
    assert tuple(P) == ARMS["UR5"]
    a, d = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0], [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823]
    assert ur_params(a, ALPHA + 2.0 * math.pi, d) is not None
    assert ur_params(a, -ALPHA, d) is None
    for k in (0, 3, 4, 5):
        bad = list(a)
        bad[k] = 0.01
        assert ur_params(bad, ALPHA, d) is None, k
    for k in (1, 2):
        bad = list(a)
        bad[k] = 0.0
        assert ur_params(bad, ALPHA, d) is None, k
    Pf = ur_params(a, ALPHA, [0.089159, 0.02, -0.05, 0.13915, 0.09465, 0.0823])  # d2 + d3 fold into d4
    assert Pf is not None and Pf[D4] == pytest.approx(0.10915, abs=1e-15)


# ------------------------------------------------------------------------------------ random poses
@pytest.mark.parametrize("name", [*ARMS, *VARIANTS])
def test_random_poses(name):
    P = params({**ARMS, **VARIANTS}[name])
    rng = np.random.default_rng(sum(map(ord, name)))
    n = 1000 if name in ARMS else 300
    Q = random_q(rng, n)
    T = fk(P, Q)
    q, ok, sing = ur_ik_many(P, T)
    assert np.all((q >= -math.pi) & (q < math.pi))
    worst = assert_exact(P, T, q, ok)
    idx = found(q, ok, Q)
    assert np.all(idx >= 0), f"planted q missed on {np.sum(idx < 0)} poses"
    assert np.array_equal(idx, labels(P, Q)), "the planted q sits in the branch its geometric signs name"
    counts = ok.sum(axis=1)
    assert np.all(counts % 2 == 0) and np.all(counts >= 2)
    dmin = np.inf
    for i in range(n):
        rows = q[i, ok[i]]
        d = np.abs(wrapped(rows[:, None] - rows[None])).max(axis=-1) + np.eye(len(rows)) * 10
        dmin = min(dmin, float(d.min()))
    assert dmin > 1e-6, dmin
    hist = np.bincount(counts, minlength=9)[::2]
    print(f"\n{name}: worst FK error {worst:.1e}, solutions per pose 0/2/4/6/8: {hist.tolist()}, "
          f"closest two branches {dmin:.2e} rad, singular ok rows {int((ok & sing).sum())}")
    if name in ARMS:  # not all 8 exist everywhere (near the reach), but on most random poses
        assert hist[4] > 0.6 * n


def dls_solutions(P: np.ndarray, T: np.ndarray, starts: int, rng: np.random.Generator, iters: int = 150) -> list[np.ndarray]:
    """Distinct exact IK solutions of each pose ``T (M, 4, 4)`` found by damped least squares
    (Levenberg–Marquardt, numpy) from ``starts`` random starts each."""
    M = T.shape[0]
    q = random_q(rng, M * starts)
    Tt = np.repeat(T, starts, axis=0)
    lam = np.full(len(q), 1e-2)

    def residual(q):
        F = frames(P, q)
        R = Tt[:, :3, :3] @ np.swapaxes(F[:, 6, :3, :3], -1, -2)
        v = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=-1)
        s = np.linalg.norm(v, axis=-1)
        ang = np.arctan2(s, 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0))
        w = v * np.where(s > 1e-300, ang / np.maximum(s, 1e-300), 1.0)[:, None]
        return np.concatenate([Tt[:, :3, 3] - F[:, 6, :3, 3], w], axis=-1), F

    e, F = residual(q)
    cost = np.einsum("ki,ki->k", e, e)
    for _ in range(iters):
        z = F[:, :6, :3, 2]
        J = np.concatenate([np.cross(z, F[:, 6, None, :3, 3] - F[:, :6, :3, 3]), z], axis=-1).swapaxes(1, 2)
        JtJ = np.swapaxes(J, 1, 2) @ J + lam[:, None, None] * np.eye(6)
        qn = q + np.linalg.solve(JtJ, np.einsum("kij,ki->kj", J, e)[..., None])[..., 0]
        en, Fn = residual(qn)
        cn = np.einsum("ki,ki->k", en, en)
        better = cn < cost
        q[better], e[better], F[better], cost[better] = qn[better], en[better], Fn[better], cn[better]
        lam = np.clip(np.where(better, lam * 0.3, lam * 5.0), 1e-12, 1e6)
    dp, dr = pose_err(F[:, 6], Tt)
    good = (dp <= 1e-10) & (dr <= 1e-10)
    out = []
    for m in range(M):
        rows = wrapped(q[m * starts:(m + 1) * starts][good[m * starts:(m + 1) * starts]])
        keep: list[np.ndarray] = []
        for r in rows:
            if all(np.abs(wrapped(r - k)).max() > 1e-6 for k in keep):
                keep.append(r)
        out.append(np.array(keep).reshape(-1, 6))
    return out


@pytest.mark.parametrize("name", ["UR5", "UR10e", "d6=0"])
def test_count_agrees_with_damped_least_squares(name):
    P = params({**ARMS, **VARIANTS}[name])
    rng = np.random.default_rng(7)
    Q = random_q(rng, 400)
    T = fk(P, Q)
    q, ok, _ = ur_ik_many(P, T)
    n = ok.sum(axis=1)
    pick = np.concatenate([np.flatnonzero(n == 8)[:10], np.flatnonzero(n < 8)[:10]])  # both kinds of pose
    sols = dls_solutions(P, T[pick], 500, rng)
    for i, s in zip(pick, sols):
        rows = q[i, ok[i]]
        assert len(s) == len(rows), (i, len(s), len(rows))
        for r in s:
            assert np.abs(wrapped(rows - r)).max(axis=-1).min() <= 1e-6
    print(f"\n{name}: DLS (500 starts) counts {[len(s) for s in sols]} = the closed form's")


def test_the_given_ur5_pose_has_all_eight():
    P = params(ARMS["UR5"])
    T = fk(P, PAPER_Q[None])
    q, ok, sing = ur_ik(P, T[0])
    assert ok.all() and not sing.any()
    assert_exact(P, T, q[None], ok[None], 1e-12)
    assert found(q[None], ok[None], PAPER_Q[None])[0] == labels(P, PAPER_Q[None])[0]


def test_far_poses_are_unreachable():
    P = params(ARMS["UR5"])
    T = np.eye(4)
    T[:3, 3] = (1.5, 0.2, 0.3)
    q, ok, _ = ur_ik(P, T)
    assert not ok.any() and np.isfinite(q).all()
    T[:3, 3] = (0.0, 0.05, 0.3)  # frame 5's origin inside the cylinder ρ < d4
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    assert not ur_ik(P, T)[1].any()


# ------------------------------------------------------------------------------------ singular poses
def singular_case(P: np.ndarray, Q: np.ndarray, found_tol: float | None = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IK of FK(Q): every ok row exact and each pose with an ok row flagged singular. With
    ``found_tol`` the planted q is found (a singular pose fixes some joints only to ~√ε, hence 1e-6)
    in a row flagged singular; without it (a continuum of solutions) it need not be."""
    T = fk(P, Q)
    q, ok, sing = ur_ik_many(P, T)
    assert_exact(P, T, q, ok)
    assert (ok & sing).any(axis=1).all()
    if found_tol is not None:
        idx = found(q, ok, Q, found_tol)
        assert np.all(idx >= 0)
        assert sing[np.arange(len(Q)), idx].all()
    return q, ok, sing


@pytest.mark.parametrize("name", ["UR5", "d6=0", "d5<0"])
def test_wrist_singular(name):
    """s5 = 0: axis 6 parallel to axes 2–4; θ6 is free and chosen where the elbow reaches."""
    P = params({**ARMS, **VARIANTS}[name])
    Q = random_q(np.random.default_rng(3), 200)
    Q[:100, 4] = 0.0
    Q[100:, 4] = math.pi
    q, ok, sing = singular_case(P, Q, None)  # θ6 and θ234 trade off: the planted q is one of many
    s5 = np.abs(np.sin(q[..., 4]))
    assert np.all(sing[ok & (s5 < 1e-12)])
    mine = labels(P, Q) // 4  # the planted q's shoulder: all four of its rows solve
    assert ok.reshape(-1, 2, 4)[np.arange(len(Q)), mine].all()
    rows = q.reshape(-1, 2, 4, 6)[np.arange(len(Q)), mine]
    d = np.abs(wrapped(rows[:, :, None] - rows[:, None])).max(axis=-1) + 10 * np.eye(4)
    assert d.min() > 1e-6, "four distinct solutions"
    Q[:, 4] = 1e-7  # close to it, not on it: still exact, and the planted q found, θ4 and θ6 to ~δθ1/|s5| (~1e-6)
    T = fk(P, Q)
    q, ok, sing = ur_ik_many(P, T)
    assert_exact(P, T, q, ok)
    assert np.all(found(q, ok, Q, 1e-5) >= 0)


def on_shoulder_plane(P: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Joint vectors with frame 5's origin in the plane of axes 1 and 2 (p5·x1 = 0: a2·c2 + a3·c23 = 0
    and s234 = 0), not stretched: on the base axis when d4 = 0."""
    Q = random_q(rng, 4 * n)
    c23 = -P[A2] * np.cos(Q[:, 1]) / P[A3]
    Q = Q[np.abs(c23) < 0.95][:n]
    t23 = np.where(rng.random(n) < 0.5, 1.0, -1.0) * np.arccos(c23[np.abs(c23) < 0.95][:n])
    Q[:, 2] = wrapped(t23 - Q[:, 1])
    Q[:, 3] = wrapped(-t23 + np.where(rng.random(n) < 0.5, 0.0, math.pi))
    return Q


def test_shoulder_singular_ur5():
    """Frame 5's origin in the plane of axes 1 and 2 (ρ = |d4|): the two shoulder branches meet."""
    P = params(ARMS["UR5"])
    Q = on_shoulder_plane(P, 50, np.random.default_rng(4))
    q, ok, sing = singular_case(P, Q)
    assert sing[ok].all()
    assert np.array_equal(ok[:, :4], ok[:, 4:]) and np.abs(wrapped(q[:, :4] - q[:, 4:])).max() < 1e-6


def test_wrist_centre_on_the_base_axis():
    """d4 = 0 and frame 5's origin on the base axis: θ1 is free (θ1 := 0 or π), flagged singular."""
    P = params(VARIANTS["d4=0"])
    Q = on_shoulder_plane(P, 50, np.random.default_rng(5))
    F = frames(P, Q)
    assert np.abs(F[:, 5, :2, 3]).max() < 1e-15
    q, ok, sing = singular_case(P, Q, None)
    assert sing[ok].all()
    assert np.all(q[:, :4, 0] == 0.0) and np.all(q[:, 4:, 0] == -math.pi)
    print(f"\nd4 = 0, wrist centre on the base axis: solutions per pose {np.bincount(ok.sum(1), minlength=9)[::2].tolist()} (0/2/4/6/8)")


@pytest.mark.parametrize("name", ["UR5", "|a2|=|a3|"])
def test_elbow_stretched_and_folded(name):
    P = params({**ARMS, **VARIANTS}[name])
    Q = random_q(np.random.default_rng(6), 100)
    Q[:50, 2] = 0.0
    Q[50:, 2] = -math.pi
    singular_case(P, Q, 1e-6 if name == "UR5" else None)


@pytest.mark.parametrize("name", ["UR5", "UR10e", "d6=0", "|a2|=|a3|"])
def test_near_singular_sets_stay_exact(name):
    """Rounding near the singular sets (s5, θ3 − {0, π} and p5·x1 within 1e-17..1e-5, alone and together):
    every ok row exact to 2e-12 and the planted q's shoulder branch found (some joints fixed by the
    pose only to ~√ε or ~ε/|s5| there, so found by FK rather than by angle)."""
    P = params({**ARMS, **VARIANTS}[name])
    rng = np.random.default_rng(11)
    worst = 0.0
    for kind in range(4):
        Q = random_q(rng, 1500)
        tiny = 10 ** rng.uniform(-17, -5, len(Q)) * rng.choice([-1, 1], len(Q))
        flip = rng.choice([0.0, math.pi], len(Q))
        if kind == 0:
            Q[:, 4] = tiny + flip
        elif kind == 1:
            Q[:, 2] = tiny + flip
        elif kind == 2:
            Q = on_shoulder_plane(P, 500, rng)
            Q[:, 1] += tiny[:len(Q)]
        else:
            Q[:, 4] = tiny + flip
            Q[:, 2] = tiny[::-1]
        T = fk(P, Q)
        q, ok, sing = ur_ik_many(P, T)
        worst = max(worst, assert_exact(P, T, q, ok, 2e-12))
        mine = labels(P, Q) // 4
        assert ok.reshape(-1, 2, 4)[np.arange(len(Q)), mine].any(axis=1).all() or name == "|a2|=|a3|"
        assert ok.any(axis=1).all()
    print(f"\n{name}: near the singular sets, worst FK error {worst:.1e}")


def test_ur_zero_and_upright_poses():
    """The UR's own zero pose (arm stretched horizontally, s5 = 0) and the upright one: a triple singularity."""
    P = params(ARMS["UR5"])
    Q = np.array([[0.0] * 6, [0.0, -0.5 * math.pi, 0.0, -0.5 * math.pi, 0.0, 0.0], [1.0, -0.5 * math.pi, 0.0, 0.0, 0.0, 2.0]])
    q, ok, sing = singular_case(P, Q, None)
    assert ok.sum(axis=1).min() >= 6


def test_reach_boundary_is_clipped_within_the_tolerance():
    P = params(ARMS["UR5"])
    scale = float(np.abs(P).sum())
    Q = random_q(np.random.default_rng(8), 30)
    Q[:, 2] = 0.0
    F = frames(P, Q)
    u = F[:, 4, :3, 3] - F[:, 1, :3, 3]
    u -= np.einsum("ni,ni->n", u, F[:, 1, :3, 2])[:, None] * F[:, 1, :3, 2]
    u /= np.linalg.norm(u, axis=-1)[:, None]  # outward in the arm's plane
    b = labels(P, Q) & ~1
    rows = np.arange(len(Q))
    for delta, inside in ((0.1 * REACH_TOL * scale, True), (1e-9, False)):
        T = F[:, 6].copy()
        T[:, :3, 3] += delta * u
        q, ok, sing = ur_ik_many(P, T)
        assert np.all(ok[rows, b] == inside) and np.all(ok[rows, b + 1] == inside)
        if inside:
            assert sing[rows, b].all()
            assert_exact(P, T, q, ok, 1e-12)
    # the shoulder's boundary ρ = |d4|: step towards the base axis
    Q[:, 1], Q[:, 2], Q[:, 3] = 0.5 * math.pi, 0.0, -0.5 * math.pi
    F = frames(P, Q)
    for delta, inside in ((0.1 * REACH_TOL * scale, True), (1e-9, False)):
        T = F[:, 6].copy()
        T[:, :3, 3] -= delta * F[:, 1, :3, 2]
        q, ok, sing = ur_ik_many(P, T)
        assert np.all(ok.any(axis=1) == inside)
        assert_exact(P, T, q, ok, 1e-12)


# ------------------------------------------------------------------------------------ batch, timing
def test_batch_equals_single_bit_for_bit():
    P = params(ARMS["UR10"])
    rng = np.random.default_rng(9)
    Q = random_q(rng, PARALLEL_MIN + 100)
    Q[:20, 4] = 0.0
    Q[20:40, 2] = 0.0
    Q[40:60, 1:4] = (0.5 * math.pi, 0.0, -0.5 * math.pi)
    T = np.ascontiguousarray(fk(P, Q))
    for batch in (T[:300], T):  # the serial and the parallel kernel
        qb, okb, sb = ur_ik_many(P, batch)
        for i in list(range(60)) + list(rng.integers(60, len(batch), 100)):
            q, ok, s = ur_ik(P, batch[i])
            assert np.array_equal(q, qb[i]) and np.array_equal(ok, okb[i]) and np.array_equal(s, sb[i]), i
