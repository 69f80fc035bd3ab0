"""Closed-form inverse kinematics of the UR family (three parallel axes: UR3/UR5/UR10 and e-series).

Canonical form, standard DH with A_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i) and A1···A6 = T_flange:

    alpha = (+90°, 0, 0, +90°, −90°, 0),  a1 = a4 = a5 = a6 = 0,  d2 = d3 = 0,  a2 ≠ 0,  a3 ≠ 0,

with free d1, a2, a3, d4, d5, d6 of any signs (d6 = 0 allowed). UR5: d1 = 0.089159, a2 = −0.425,
a3 = −0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 [m]. Other UR-like arms are mapped into this
form by the caller (joint signs and offsets, base and tool transforms).

Geometry (frame 0 coordinates). Frame 1 has x1 = (c1, s1, 0), y1 = (0, 0, 1), z1 = (s1, −c1, 0) and
origin o1 = (0, 0, d1); joints 2, 3, 4 turn about axes parallel to z1, and with θ234 = θ2 + θ3 + θ4

    z4 = s234·x1 − c234·y1,   z6 = z5 = −s5·x4 + c5·z1,   p6 = p4 + d5·z4 + d6·z6,   (p4 − o1)·z1 = d4.

* θ1 (shoulder sign s): the origin of frame 5 (where axes 5 and 6 meet), p5 = p6 − d6·z6, satisfies
  p5·z1 = d4, so with r = p5·x1 = s·√(ρ² − d4²), ρ² = p5x² + p5y²: c1 ∝ r·p5x − d4·p5y, s1 ∝ d4·p5x + r·p5y.
* θ5 (wrist sign w): c5 = z6·z1 — the same quantity as ((p6x s1 − p6y c1) − d4)/d6 of the usual
  derivation, but read from the orientation, so it needs no division by d6 (d6 = 0 works unchanged) —
  and |s5| = √((x6·z1)² + (y6·z1)²), which keeps its digits near s5 = 0 (√(1 − c5²) does not).
* θ6: x6·z1 = s5·c6 and y6·z1 = −s5·s6.
* θ234 from z4 = −s6·x6 − c6·y6 given θ6, so a θ6 that is poorly determined near s5 = 0 is compensated
  exactly by θ234. Unlike a spherical wrist's, this θ6 also moves frame 4's origin p4 = p5 − d5·z4 on a
  circle of radius |d5|: at s5 = 0 itself (|s5| ≤ :data:`WRIST_ZERO`) θ6 is free, and θ6 := 0 could make
  a reachable pose look unreachable, so θ6 is chosen to put p4 in the middle of the arc the elbow
  reaches, mirrored by the wrist sign (:func:`_free_z4`; θ6 := 0 or π when d5 = 0). Near s5 = 0, with
  the elbow then just out of reach (a stretched arm: θ6's rounding noise ε/|s5| moves p4 by |d5|·ε/|s5|),
  θ6 is turned to the nearest reachable point when that costs at most REACH_TOL rad (:func:`_near_reach`).
* θ2, θ3 (elbow sign e): the planar 2R a2·(c2, s2) + a3·(c23, s23) = (X, Y) = ((p4 − o1)·x1, (p4 − o1)·y1),
  c3 = (X² + Y² − a2² − a3²)/(2·a2·a3) — as 1 ∓ c3 from the two boundary radii (:func:`_elbow_mp`) —
  s3 = e·√(1 − c3²); then θ4 = θ234 − θ2 − θ3.

Every cosine and sine is formed algebraically from the same square roots and normalised; the output
angles are the only atan2 calls, so each branch satisfies FK to rounding (~1e-15 m and rad), except
within |s5| ≤ WRIST_ZERO (free θ6: ≤ ~2·|s5|) or where θ6 was turned into reach (≤ ~2·REACH_TOL): ≤ 2e-12.

Branch index b = 4·i_s + 2·i_w + i_e (i = 0 for the + sign, 1 for −):

* shoulder + : frame 5's origin lies on the +x1 side of the plane through the base axis spanned by
  axes 1 and 2, i.e. r = p5·x1 ≥ 0 (for the UR's a2 < 0 the upper arm at θ2 = 0 points along −x1);
* wrist + : sin θ5 ≥ 0 (θ5 ∈ [0, π]); at s5 = 0, the side of the line o1–p5 that p4 takes (:func:`_free_z4`);
* elbow + : sin θ3 ≥ 0 (θ3 ∈ [0, π]).

Note the order differs from :data:`robot.branch.BRANCH_SIGNS` (shoulder, elbow, wrist) of the paper's family.

Singular flags (branches merge or a joint is free there): shoulder r² ≤ SINGULAR_TOL·scale² (frame
5's origin in the plane of axes 1 and 2; when d4 = 0 it may be on the base axis, θ1 free: θ1 := 0 for
s = +1 and π for s = −1, within AXIS_ZERO·scale, and the branches report what that θ1 reaches);
wrist |s5| ≤ SINGULAR_TOL (axis 6 parallel to axes 2–4); elbow 1 − c3² ≤ SINGULAR_TOL (stretched or
folded). Near these, some joints are fixed by the pose only to ~√ε or ~ε/|s5| (FK still holds).

Reach: a pose up to REACH_TOL·scale [m] outside a branch's reach (shoulder: ρ < |d4|; elbow: outside
the annulus ||a2| − |a3|| ≤ R ≤ |a2| + |a3|) is clipped onto it and counts as reachable (and singular),
missing by at most that distance; a branch further out has ``ok = False`` and its row holds the
clipped candidate (finite, not a solution; its ``sing`` then describes that candidate).
``scale`` = |d1| + |a2| + |a3| + |d4| + |d5| + |d6| [m].
"""

from __future__ import annotations

import math

import numpy as np

from robot.core.checks import check_array, check_one_pose, check_pose_batch
from robot.core.errors import InputError
from robot.core.jit import njit, prange

from .kernels import PARALLEL_MIN

__all__ = ["UR_P_SIZE", "ur_branch", "D1", "A2", "A3", "D4", "D5", "D6", "SINGULAR_TOL", "WRIST_ZERO", "AXIS_ZERO", "REACH_TOL",
           "ur_params", "ur_ik", "ur_ik_many"]

#: Layout of the packed parameter vector P [m].
D1, A2, A3, D4, D5, D6 = range(6)
UR_P_SIZE = 6
#: Singular when the relevant discriminant is this small (shoulder relative to scale²).
SINGULAR_TOL = 1e-9
#: Below this |sin θ5| θ6 is treated as free (rounding in θ1 alone moves |s5| by ~1e-14): chosen so the
#: elbow reaches (:func:`_free_z4`), at an FK error of at most ~2·|s5| rad.
WRIST_ZERO = 1e-13
#: Frame 5's origin counts as on the base axis (d4 = 0 only: θ1 free, := 0 or π) within this (relative).
AXIS_ZERO = 1e-14
#: A pose at most this far outside a branch's reach (relative to the arm's scale, in metres) still counts;
#: also the FK error (rad) θ6 may be bent by near s5 = 0 to bring the elbow into reach.
REACH_TOL = 1e-12

_PI = math.pi
_TWO_PI = 2.0 * math.pi
#: The canonical alpha (rad).
_ALPHA = np.array([0.5 * _PI, 0.0, 0.0, 0.5 * _PI, -0.5 * _PI, 0.0])


def ur_params(a, alpha, d, tol: float = 1e-12) -> np.ndarray | None:
    """Packed parameters ``P (UR_P_SIZE,)`` [m] (read-only float64, order D1, A2, A3, D4, D5, D6) of a
    standard DH table ``a, alpha, d`` (each ``(6,)``, m and rad) in the canonical form, else ``None``.

    Angles are compared modulo 2π and lengths to ``tol``. d2 and d3 (translations along the parallel
    axes) are folded into d4 exactly, the joint angles being unchanged.
    """
    a = check_array(a, "a", (6,), allow_batch=False)
    alpha = check_array(alpha, "alpha", (6,), allow_batch=False)
    d = check_array(d, "d", (6,), allow_batch=False)
    da = np.mod(alpha - _ALPHA + _PI, _TWO_PI) - _PI
    if np.any(np.abs(da) > tol) or np.any(np.abs(a[[0, 3, 4, 5]]) > tol):
        return None
    if abs(a[1]) <= tol or abs(a[2]) <= tol:
        return None
    P = np.array([d[0], a[1], a[2], d[1] + d[2] + d[3], d[4], d[5]], dtype=np.float64)
    P.setflags(write=False)
    return P


# ------------------------------------------------------------------------------------ sub-steps
@njit(inline="always")
def _hyp(x, y):
    """√(x² + y²) without hypot's overflow guard (our magnitudes are metres and unit vectors)."""
    return math.sqrt(x * x + y * y)


@njit(inline="always")
def _wrap(x):
    """An atan2 result (in [−π, π]) into [−π, π)."""
    return x - _TWO_PI if x >= _PI else x


@njit
def _scale(P):
    """The arm's length scale [m]: the sum of |d1|, |a2|, |a3|, |d4|, |d5|, |d6|."""
    s = 0.0
    for i in range(UR_P_SIZE):
        s += abs(P[i])
    return s


@njit
def _shoulder(P, px, py, s, scale):
    """θ1 for shoulder sign s from frame 5's origin (px, py) [m]: ``(c1, s1, ok, singular)``."""
    d4 = P[D4]
    rho2 = px * px + py * py
    disc = rho2 - d4 * d4
    r = s * math.sqrt(max(disc, 0.0))
    nc = r * px - d4 * py
    ns = d4 * px + r * py
    nrm = _hyp(nc, ns)  # = ρ²
    if nrm > (AXIS_ZERO * scale) ** 2:
        c1, s1 = nc / nrm, ns / nrm
    else:  # ρ = 0 with d4 = 0: θ1 is free
        c1, s1 = s, 0.0
    ok = disc >= 0.0 or abs(d4) - math.sqrt(rho2) <= REACH_TOL * scale
    return c1, s1, ok, disc <= SINGULAR_TOL * scale * scale


@njit
def _circle_z4(P, rx, ry, R, w):
    """z4 = s234·x1 − c234·y1 that puts frame 4's origin p4 = p5 − d5·z4 at distance R [m] from o1, on
    the side w of the line o1–p5 (w = +1: p4 − p5 has a positive component along the direction
    o1 → p5 turned +90°); p5 = (rx, ry) [m] in frame 1's x1–y1 plane. ``(c234, s234)``; the nearest
    point of the circle when none is at R."""
    d5 = P[D5]
    rho = _hyp(rx, ry)
    if rho > 0.0:
        ex, ey = rx / rho, ry / rho
        al = min(max(0.5 * (R * R - rho * rho - d5 * d5) / rho, -abs(d5)), abs(d5))
    else:
        ex, ey, al = 1.0, 0.0, 0.0
    be = w * math.sqrt(max(d5 * d5 - al * al, 0.0))
    zx, zy = -(al * ex - be * ey) / d5, -(al * ey + be * ex) / d5  # z4 = −(p4 − p5)/d5
    nrm = _hyp(zx, zy)
    return -zy / nrm, zx / nrm


@njit
def _free_z4(P, rx, ry, w):
    """z4 when θ6 is free (s5 = 0): ``(c234, s234)``. p4 then runs on a circle of radius |d5| about p5;
    take its point midway (in distance from o1) along the arc the elbow's annulus
    ||a2| − |a3|| ≤ R ≤ |a2| + |a3| allows, on the side w (:func:`_circle_z4`), so the two wrist signs
    give distinct solutions."""
    a2, a3, d5 = abs(P[A2]), abs(P[A3]), abs(P[D5])
    rho = _hyp(rx, ry)
    m1, m2 = abs(rho - d5), rho + d5
    L, U = max(m1, abs(a2 - a3)), min(m2, a2 + a3)
    if L > U:  # no point of the circle is reachable
        L, U = m1, m2
    return _circle_z4(P, rx, ry, 0.5 * (L + U), w)


@njit
def _z4_of(Tk, c6, s6, c1, s1):
    """θ234 from z4 = −s6·x6 − c6·y6 (s234 = z4·x1, c234 = −z4·y1): ``(c234, s234)``."""
    zx = -s6 * Tk[0, 0] - c6 * Tk[0, 1]
    zy = -s6 * Tk[1, 0] - c6 * Tk[1, 1]
    zz = -s6 * Tk[2, 0] - c6 * Tk[2, 1]
    sn = zx * c1 + zy * s1
    cn = -zz
    nrm = _hyp(sn, cn)
    if nrm > 0.0:
        return cn / nrm, sn / nrm
    return 1.0, 0.0  # not for a rotation matrix


@njit
def _six_of(Tk, c234, s234, c1, s1):
    """θ6 that goes with a chosen z4 (s6 = −z4·x6, c6 = −z4·y6): ``(c6, s6)``."""
    zx, zy, zz = s234 * c1, s234 * s1, -c234
    s6 = -(zx * Tk[0, 0] + zy * Tk[1, 0] + zz * Tk[2, 0])
    c6 = -(zx * Tk[0, 1] + zy * Tk[1, 1] + zz * Tk[2, 1])
    nrm = _hyp(c6, s6)
    if nrm > 0.0:
        return c6 / nrm, s6 / nrm
    return 1.0, 0.0


@njit
def _wrist(P, Tk, c1, s1, w, rx, ry):
    """θ5 for wrist sign w, θ6 and θ234: ``(q5, c6, s6, c234, s234, |s5|)``; (rx, ry) is frame 5's
    origin in frame 1's x1–y1 plane [m] (for the free θ6 of s5 = 0, see :func:`_free_z4`)."""
    u = Tk[0, 0] * s1 - Tk[1, 0] * c1  # x6·z1 = s5·c6
    v = Tk[0, 1] * s1 - Tk[1, 1] * c1  # y6·z1 = −s5·s6
    c5 = Tk[0, 2] * s1 - Tk[1, 2] * c1  # z6·z1
    h = _hyp(u, v)  # |s5|
    if h > WRIST_ZERO:
        c6, s6 = w * u / h, -w * v / h
        c234, s234 = _z4_of(Tk, c6, s6, c1, s1)
    elif P[D5] == 0.0:  # θ6 moves nothing: θ6 := 0 (w = +1) or π (w = −1)
        c6, s6 = w, 0.0
        c234, s234 = _z4_of(Tk, c6, s6, c1, s1)
    else:  # θ6 moves frame 4's origin: choose it where the elbow reaches
        c234, s234 = _free_z4(P, rx, ry, w)
        c6, s6 = _six_of(Tk, c234, s234, c1, s1)
    return math.atan2(w * h, c5), c6, s6, c234, s234, h


@njit
def _elbow_mp(P, R):
    """1 − c3 and 1 + c3 for frame 4's origin at distance R [m] from o1, each from its own boundary
    radius, (|a2 + a3|² − R²)/(2·a2·a3) and (R² − |a2 − a3|²)/(2·a2·a3), so that neither cancels
    (a folded |a2| = |a3| elbow keeps its digits). Negative: outside the annulus on that side."""
    a2, a3 = P[A2], P[A3]
    hi, lo, den = abs(a2 + a3), abs(a2 - a3), 2.0 * a2 * a3
    return (hi - R) * (hi + R) / den, (R - lo) * (R + lo) / den


@njit
def _near_reach(P, rx, ry, X, Y, c234, s234, h, scale):
    """Near s5 = 0 with the elbow just out of reach: turn z4 (trading θ6 against θ234, which costs
    ~|s5|·Δθ rad of FK error) to the nearest point of p4's circle the elbow reaches, if that costs at
    most REACH_TOL. ``(c234, s234)``, unchanged when it would cost more or the elbow reaches."""
    R = _hyp(X, Y)
    m, p = _elbow_mp(P, R)
    if P[D5] == 0.0 or (m >= 0.0 and p >= 0.0):
        return c234, s234
    Rb = abs(P[A2] + P[A3]) if m < 0.0 else abs(P[A2] - P[A3])
    miss = abs(R - Rb)
    if miss <= REACH_TOL * scale or h * miss > REACH_TOL * abs(P[D5]):  # reached; or p4 must turn > miss/|d5|
        return c234, s234
    best, bc, bs = _PI, c234, s234
    for w in (1.0, -1.0):
        cz, sz = _circle_z4(P, rx, ry, Rb, w)
        d = abs(math.atan2(c234 * sz - s234 * cz, c234 * cz + s234 * sz))
        if d < best:
            best, bc, bs = d, cz, sz
    if h * best <= REACH_TOL:
        return bc, bs
    return c234, s234


@njit
def _elbow(P, X, Y, e, scale):
    """θ2, θ3 for elbow sign e from frame 4's origin (X, Y) [m] in frame 1's x1–y1 plane:
    ``(q2, c2, s2, q3, c3, s3, ok, singular)``."""
    a2, a3 = P[A2], P[A3]
    R = _hyp(X, Y)
    m, p = _elbow_mp(P, R)
    ok = True
    if m < 0.0:  # beyond the radius |a2 + a3| of c3 = 1
        ok = abs(R - abs(a2 + a3)) <= REACH_TOL * scale
        m = 0.0
    elif p < 0.0:  # beyond the radius |a2 − a3| of c3 = −1
        ok = abs(R - abs(a2 - a3)) <= REACH_TOL * scale
        p = 0.0
    n = m + p  # = 2 up to rounding
    c3 = (p - m) / n
    s3 = e * 2.0 * math.sqrt(m * p) / n
    k1 = (a2 + a3) - a3 * (2.0 * m / n) if c3 >= 0.0 else (a2 - a3) + a3 * (2.0 * p / n)  # a2 + a3·c3
    k2 = a3 * s3
    nc = k1 * X + k2 * Y
    ns = k1 * Y - k2 * X
    nrm = _hyp(nc, ns)
    if nrm > 0.0:
        c2, s2 = nc / nrm, ns / nrm
    else:  # R = 0 (folded with |a2| = |a3|): θ2 is free
        c2, s2 = 1.0, 0.0
    return math.atan2(s2, c2), c2, s2, math.atan2(s3, c3), c3, s3, ok, s3 * s3 <= SINGULAR_TOL


# ------------------------------------------------------------------------------------ 6-DOF
@njit
def ur_flange(P, Tk, q, ok, sing):
    """All 8 branches of one flange pose ``Tk (4, 4)`` (frame 0, m) into ``q (8, 6)`` DH angles θ [rad]
    (each in [−π, π)), ``ok (8,)`` (the branch exists) and ``sing (8,)`` (singular).

    Branch b = 4·i_s + 2·i_w + i_e with 0 for + and 1 for − (see the module docstring).
    """
    scale = _scale(P)
    px = Tk[0, 3] - P[D6] * Tk[0, 2]
    py = Tk[1, 3] - P[D6] * Tk[1, 2]
    pz = Tk[2, 3] - P[D6] * Tk[2, 2]
    for i_s in range(2):
        c1, s1, ok1, sg1 = _shoulder(P, px, py, 1.0 - 2.0 * i_s, scale)
        q1 = _wrap(math.atan2(s1, c1))
        rx = px * c1 + py * s1  # (p5 − o1)·x1
        ry = pz - P[D1]  # (p5 − o1)·y1
        for i_w in range(2):
            q5, c6, s6, c234, s234, h = _wrist_of(P, Tk, c1, s1, 1.0 - 2.0 * i_w, rx, ry, scale)
            for i_e in range(2):
                b = 4 * i_s + 2 * i_w + i_e
                ok2, sge = _row(P, q1, q5, c6, s6, c234, s234, rx, ry, 1.0 - 2.0 * i_e, scale, q[b])
                ok[b] = ok1 and ok2
                sing[b] = sg1 or h <= SINGULAR_TOL or sge


@njit
def ur_branch(P, Tk, b, q):
    """Branch ``b`` alone of :func:`ur_flange` (its row, bit for bit) into ``q (6,)``; returns whether it exists."""
    scale = _scale(P)
    px = Tk[0, 3] - P[D6] * Tk[0, 2]
    py = Tk[1, 3] - P[D6] * Tk[1, 2]
    pz = Tk[2, 3] - P[D6] * Tk[2, 2]
    c1, s1, ok1, sg1 = _shoulder(P, px, py, 1.0 - 2.0 * (b // 4), scale)
    q1 = _wrap(math.atan2(s1, c1))
    rx = px * c1 + py * s1
    ry = pz - P[D1]
    q5, c6, s6, c234, s234, h = _wrist_of(P, Tk, c1, s1, 1.0 - 2.0 * ((b // 2) % 2), rx, ry, scale)
    ok2, sge = _row(P, q1, q5, c6, s6, c234, s234, rx, ry, 1.0 - 2.0 * (b % 2), scale, q)
    return ok1 and ok2


@njit
def _wrist_of(P, Tk, c1, s1, w, rx, ry, scale):
    """θ5, θ6 (cos, sin) and θ2+θ3+θ4 (cos, sin) for wrist sign w, the near-reach correction applied."""
    d5 = P[D5]
    q5, c6, s6, c234, s234, h = _wrist(P, Tk, c1, s1, w, rx, ry)
    c, s = _near_reach(P, rx, ry, rx - d5 * s234, ry + d5 * c234, c234, s234, h, scale)
    if c != c234 or s != s234:
        c234, s234 = c, s
        c6, s6 = _six_of(Tk, c234, s234, c1, s1)
    return q5, c6, s6, c234, s234, h


@njit
def _row(P, q1, q5, c6, s6, c234, s234, rx, ry, e, scale, out):
    """One branch's joints into ``out (6,)`` for elbow sign e; returns (elbow exists, elbow singular)."""
    d5 = P[D5]
    X = rx - d5 * s234  # frame 4's origin p4 = p5 − d5·z4
    Y = ry + d5 * c234
    q2, c2, s2, q3, c3, s3, ok2, sge = _elbow(P, X, Y, e, scale)
    c23 = c2 * c3 - s2 * s3
    s23 = s2 * c3 + c2 * s3
    q4 = math.atan2(s234 * c23 - c234 * s23, c234 * c23 + s234 * s23)
    out[0] = q1
    out[1] = _wrap(q2)
    out[2] = _wrap(q3)
    out[3] = _wrap(q4)
    out[4] = _wrap(q5)
    out[5] = _wrap(math.atan2(s6, c6))
    return ok2, sge


_BLOCK = 512


@njit
def _ur_block(P, T, q, ok, sing, start, stop):
    for i in range(start, stop):
        ur_flange(P, T[i], q[i], ok[i], sing[i])


@njit
def _ur_serial(P, T, q, ok, sing):
    _ur_block(P, T, q, ok, sing, 0, T.shape[0])


@njit(parallel=True)
def _ur_parallel(P, T, q, ok, sing):
    N = T.shape[0]
    for b in prange((N + _BLOCK - 1) // _BLOCK):
        _ur_block(P, T, q, ok, sing, b * _BLOCK, min(N, (b + 1) * _BLOCK))


def _check_params(P) -> np.ndarray:
    """``P`` as a C-contiguous float64 ``(UR_P_SIZE,)`` with finite entries and a2, a3 ≠ 0 (a packed
    vector from :func:`ur_params` passes in well under a microsecond)."""
    if not (type(P) is np.ndarray and P.dtype == np.float64 and P.shape == (UR_P_SIZE,) and P.flags.c_contiguous):
        P = np.ascontiguousarray(check_array(P, "P", (UR_P_SIZE,), allow_batch=False))
    v = P.tolist()
    if not math.isfinite(sum(v)):
        P = check_array(P, "P", (UR_P_SIZE,), allow_batch=False)  # raises, naming the entry
    if v[A2] == 0.0 or v[A3] == 0.0:
        raise InputError("P: a2 and a3 must be non-zero (see ur_params)", "P")
    return P


def ur_ik(P: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One flange pose ``T (4, 4)`` (frame 0, m) -> ``q (8, 6)`` DH angles [rad] in [−π, π),
    ``ok (8,)``, ``singular (8,)``; ``P`` from :func:`ur_params`. Row b is the branch
    4·i_s + 2·i_w + i_e (module docstring)."""
    P = _check_params(P)
    Tk = np.ascontiguousarray(check_one_pose(T, "T"))
    q = np.empty((8, 6))
    ok = np.empty(8, np.bool_)
    sing = np.empty(8, np.bool_)
    ur_flange(P, Tk, q, ok, sing)
    return q, ok, sing


def ur_ik_many(P: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flange poses ``T (N, 4, 4)`` -> ``q (N, 8, 6)`` [rad], ``ok (N, 8)``, ``singular (N, 8)``, each
    pose as :func:`ur_ik` gives it (bit for bit). Runs on every core from
    :data:`robot.ik.kernels.PARALLEL_MIN` poses."""
    P = _check_params(P)
    T = check_pose_batch(T, "T")
    N = T.shape[0]
    q = np.empty((N, 8, 6))
    ok = np.empty((N, 8), np.bool_)
    sing = np.empty((N, 8), np.bool_)
    (_ur_parallel if N >= PARALLEL_MIN else _ur_serial)(P, T, q, ok, sing)
    return q, ok, sing
