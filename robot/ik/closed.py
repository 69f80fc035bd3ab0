"""Closed-form inverse kinematics of the paper's arm family, 6-DOF and with one joint locked.

The family is the paper's joint layout in standard DH (docs/design.md §1) with any lengths and signs:

    alpha = (−90°, 0, +90°, −90°, +90°, any),  a4 = a5 = d5 = 0,  a2 ≠ 0,  a3² + d4² > 0,

with free a1, a2, a3, d1, d2 + d3 (shoulder offset ``doff``), d4 (negative for the paper's arm) and
d6; a6 and alpha6 form a constant flange-to-tool transform. The wrist is spherical and its rotation
is a ZYZ Euler triple, R36 = Rz(θ4) Ry(θ5) Rz(θ6), so the pose splits into the wrist centre
w = p − d6·a (joints 1–3) and R36 (joints 4–6). With X = c1·w_x + s1·w_y − a1 and Y = d1 − w_z
(the paper's U and V):

* shoulder s = ±1: r = s·√(ρ² − doff²), θ1 = atan2(r·w_y − doff·w_x, r·w_x + doff·w_y)
  (s = +1 is the paper's eq. 3, s = −1 its eq. 4);
* elbow e = ±1: θ2 = atan2(W, e·√(1 − W²)) − atan2(X, Y), W = (X² + Y² + a2² − L3²)/(2·a2·R)
  (eq. 16, L3² = a3² + d4², R² = X² + Y²);
* θ3 = atan2(d4·x3 + a3·y3, a3·x3 − d4·y3) (erratum E2 in general form);
* wrist w = ±1: θ5 = atan2(w·|m_xy|, m_z), θ4 = atan2(w·m_y, w·m_x) with m = R36·z, and θ6 from
  the whole R36 given θ4 and θ5, so a near-singular θ4 is always compensated exactly (θ4 := 0 only
  when |s5| is at the rounding floor, :data:`WRIST_ZERO`).

Every cosine and sine is formed algebraically from the same square roots, so each branch is
self-consistent to rounding; the output angles are the only atan2 calls. Singular poses (s5 = 0,
wrist centre on the shoulder axis, elbow stretched or folded) give finite solutions flagged
singular (θ4 := 0 when s5 = 0; θ1 := 0 or π on the axis).

With a *wrist* joint locked and the wrist centre on the shoulder axis, θ1 is no longer free: the
orientation fixes it, and the candidates here (θ1 := 0 or π) miss. :class:`robot.fault.locked.LockedArm`
then finds the exact solution by least squares seeded from the candidates and confirmed by FK.

The kernels are numba-compiled scalar code: one implementation serves a single pose (µs) and a
batch (a parallel loop over poses), with no Python loop over poses.
"""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit, prange
from robot.model.family import A1, A2, A3, D1, D4, D6, DOFF, KIND, L3SQ, PI, SCALE, UR

from .kernels import PARALLEL_MIN, fit_limits, flange, pose_fast, take_row, unpack
from .ur import ur_flange

#: Row of the UR kernel (:mod:`robot.ik.ur`: b = 4·shoulder + 2·wrist + elbow) for each branch in
#: :data:`robot.branch.BRANCHES` order (b = 4·shoulder + 2·elbow + wrist).
UR_ROW = np.array([0, 2, 1, 3, 4, 6, 5, 7])

#: Singular when the relevant discriminant is this small (relative to the arm's length scale).
SINGULAR_TOL = 1e-9
#: Below this |sin θ5| the split of θ4 + θ6 is pure rounding noise: θ4 := 0 (θ6 carries the rotation).
WRIST_ZERO = 1e-14
#: The wrist centre counts as on the shoulder axis (θ1 free for the position) within this (relative).
AXIS_TOL = 1e-10
#: A pose this far outside the reach (relative, in W or the shoulder discriminant) still counts as on it.
REACH_TOL = 1e-10

# ------------------------------------------------------------------------------------ sub-steps
@njit(inline="always")
def hyp(x, y):
    """√(x² + y²) without hypot's overflow guard (our magnitudes are metres and unit vectors)."""
    return math.sqrt(x * x + y * y)


@njit
def shoulder_cs(P, wx, wy, s):
    """cos θ1, sin θ1 for shoulder sign s: (c1, s1, r, ok, singular) — :func:`shoulder` without θ1."""
    doff = P[DOFF]
    sc2 = P[SCALE] * P[SCALE]
    disc = wx * wx + wy * wy - doff * doff
    r = s * math.sqrt(max(disc, 0.0))
    ns = r * wy - doff * wx
    nc = r * wx + doff * wy
    nrm = hyp(ns, nc)
    if nrm > 0.0:
        c1, s1 = nc / nrm, ns / nrm
    else:
        c1, s1 = s, 0.0
    return c1, s1, r, disc >= -REACH_TOL * sc2, disc <= SINGULAR_TOL * sc2


@njit
def shoulder(P, wx, wy, s):
    """θ1 for shoulder sign s: (q1, c1, s1, r, ok, singular)."""
    c1, s1, r, ok, sg = shoulder_cs(P, wx, wy, s)
    return math.atan2(s1, c1), c1, s1, r, ok, sg


@njit
def theta3_cs(P, X, Y, c2, s2):
    """θ3's atan2 arguments and its cos, sin once θ2 is known: (sn, cn, c3, s3), θ3 = atan2(sn, cn)."""
    x3 = X * c2 + Y * s2 - P[A2]
    y3 = Y * c2 - X * s2
    sn = P[D4] * x3 + P[A3] * y3
    cn = P[A3] * x3 - P[D4] * y3
    nrm = hyp(sn, cn)
    if nrm > 0.0:
        return sn, cn, cn / nrm, sn / nrm
    return 0.0, 1.0, 1.0, 0.0


@njit
def theta3(P, X, Y, c2, s2):
    """θ3 (and its cos, sin) once θ2 is known (erratum E2, general a3 and d4 signs)."""
    sn, cn, c3, s3 = theta3_cs(P, X, Y, c2, s2)
    return math.atan2(sn, cn), c3, s3


@njit
def elbow_reach(P, X, Y):
    """The elbow's law-of-cosines term for the wrist centre at (X, Y) in the shoulder plane:
    ``(W, sin β, cos β, reachable)``; the elbow exists where |W| ≤ 1 (within REACH_TOL)."""
    R2 = X * X + Y * Y
    R = math.sqrt(R2)
    if R > 0.0:
        W = (R2 + P[A2] * P[A2] - P[L3SQ]) / (2.0 * P[A2] * R)
        sb, cb = X / R, Y / R
    else:
        W, sb, cb = 2.0, 0.0, 1.0
    return W, sb, cb, abs(W) <= 1.0 + REACH_TOL


@njit
def elbow_from_reach(W, sb, cb, ok, e):
    """cos θ2, sin θ2 for elbow sign e from :func:`elbow_reach`'s values (shared by the two elbow
    signs), and (ok, singular)."""
    W = min(max(W, -1.0), 1.0)
    disc = 1.0 - W * W
    cpsi = e * math.sqrt(max(disc, 0.0))
    return cpsi * cb + W * sb, W * cb - cpsi * sb, ok, disc <= SINGULAR_TOL


@njit
def elbow(P, X, Y, e):
    """θ2, θ3 for elbow sign e (paper eq. 16): (q2, c2, s2, q3, c3, s3, ok, singular)."""
    c2, s2, ok, sg = elbow_from_reach(*elbow_reach(P, X, Y), e)
    q3, c3, s3 = theta3(P, X, Y, c2, s2)
    return math.atan2(s2, c2), c2, s2, q3, c3, s3, ok, sg


@njit
def elbow_label(X, Y, c2, s2):
    """The elbow sign the 6-DOF solver gives (θ2, wrist centre): the sign of cos(θ2 + atan2(X, Y))."""
    return 1 if c2 * Y - s2 * X >= 0.0 else -1


@njit
def r36(c1, s1, c23, s23, Tk, R):
    """R36 = R03ᵀ · R_flange into ``R (3, 3)``; R03 = Rz(θ1)Rx(−90°)Rz(θ2+θ3)Rx(90°)."""
    for k in range(3):
        nx, ny, nz = Tk[0, k], Tk[1, k], Tk[2, k]
        u = c1 * nx + s1 * ny
        R[0, k] = c23 * u - s23 * nz
        R[1, k] = c1 * ny - s1 * nx
        R[2, k] = s23 * u + c23 * nz


@njit
def q6_given(c4, s4, c5, s5, R):
    """θ6 that best completes Rz(θ4)Ry(θ5)Rz(θ6) = R (exact when R is reachable)."""
    return math.atan2(c4 * R[1, 0] - s4 * R[0, 0], c5 * (c4 * R[0, 0] + s4 * R[1, 0]) - s5 * R[2, 0])


@njit
def wrist(R):
    """θ4, θ5, θ6 for wrist w = +1 (flip: θ4 + π, −θ5, θ6 + π): (q4, q5, q6, singular)."""
    mx, my, mz = R[0, 2], R[1, 2], R[2, 2]
    h = hyp(mx, my)
    if h <= WRIST_ZERO:
        c4, s4 = 1.0, 0.0
    else:
        c4, s4 = mx / h, my / h
    return math.atan2(s4, c4), math.atan2(h, mz), q6_given(c4, s4, mz, h, R), h <= SINGULAR_TOL


@njit
def wrist_one(R, k):
    """:func:`wrist`'s θ4, θ5 or θ6 alone (``k`` 0, 1, 2), bit for bit."""
    mx, my, mz = R[0, 2], R[1, 2], R[2, 2]
    h = hyp(mx, my)
    if k == 1:
        return math.atan2(h, mz)
    if h <= WRIST_ZERO:
        c4, s4 = 1.0, 0.0
    else:
        c4, s4 = mx / h, my / h
    return math.atan2(s4, c4) if k == 0 else q6_given(c4, s4, mz, h, R)


# ------------------------------------------------------------------------------------ 6-DOF
@njit
def _ik6_flange(P, Tk, q, ok, sing, R):
    """All 8 branches of one flange pose (DH frame) into ``q (8, 6)`` DH angles, ``ok``, ``sing``.

    ``R (3, 3)`` is scratch space.
    """
    ax, ay, az = Tk[0, 2], Tk[1, 2], Tk[2, 2]
    wx, wy, wz = Tk[0, 3] - P[D6] * ax, Tk[1, 3] - P[D6] * ay, Tk[2, 3] - P[D6] * az
    for i_s in range(2):
        s = 1.0 - 2.0 * i_s
        q1, c1, s1, r, ok1, sg1 = shoulder(P, wx, wy, s)
        X, Y = r - P[A1], P[D1] - wz
        for i_e in range(2):
            e = 1.0 - 2.0 * i_e
            q2, c2, s2, q3, c3, s3, ok2, sg2 = elbow(P, X, Y, e)
            r36(c1, s1, c2 * c3 - s2 * s3, s2 * c3 + c2 * s3, Tk, R)
            q4, q5, q6, sgw = wrist(R)
            k = 4 * i_s + 2 * i_e
            q[k, 0], q[k, 1], q[k, 2], q[k, 3], q[k, 4], q[k, 5] = q1, q2, q3, q4, q5, q6
            q[k + 1, 0], q[k + 1, 1], q[k + 1, 2] = q1, q2, q3
            q[k + 1, 3], q[k + 1, 4], q[k + 1, 5] = q4 + PI, -q5, q6 + PI
            ok[k] = ok[k + 1] = ok1 and ok2
            sing[k] = sing[k + 1] = sg1 or sg2 or sgw


@njit
def ik6_any(P, Tk, q, ok, sing, R):
    """All 8 branches of the flange pose Tk with the arm's closed form (``P[KIND]``), rows in
    :data:`robot.branch.BRANCHES` order."""
    if P[KIND] == UR:
        ur_flange(P, Tk, q, ok, sing)
        for a in (1, 5):  # the UR kernel's rows into BRANCHES order (UR_ROW: rows 1, 2 and 5, 6 swap)
            for j in range(6):
                q[a, j], q[a + 1, j] = q[a + 1, j], q[a, j]
            ok[a], ok[a + 1] = ok[a + 1], ok[a]
            sing[a], sing[a + 1] = sing[a + 1], sing[a]
        return
    _ik6_flange(P, Tk, q, ok, sing, R)


@njit
def all_inside(neq, k):
    for j in range(6):
        if neq[k, j] == 0:
            return False
    return True


@njit
def _compact(q, ok, sing, neq):
    """Keep the reachable rows: ``(q (k, 6), index (k,), singular (k,), neq (k, 6), simple)`` where
    ``simple`` says every kept row has exactly one representative per joint inside the limits."""
    k = 0
    for i in range(ok.shape[0]):
        if ok[i]:
            k += 1
    qo = np.empty((k, 6))
    idx = np.empty(k, np.int64)
    so = np.empty(k, np.bool_)
    no = np.empty((k, 6), np.int64)
    simple = True
    m = 0
    for i in range(ok.shape[0]):
        if ok[i]:
            qo[m] = q[i]
            no[m] = neq[i]
            idx[m] = i
            so[m] = sing[i]
            for j in range(6):
                if neq[i, j] != 1:
                    simple = False
            m += 1
    return qo, idx, so, no, simple


@njit
def _all_branches(K, T):
    """One tool pose's 8 branches: ``(q (8, 6) user angles fitted to the limits, reachable (8,),
    singular (8,), neq (8, 6) the representatives inside the limits per joint)``."""
    P, Binv, Tinv, offset, qmin, qmax, sign = unpack(K)
    Tk = np.empty((4, 4))
    flange(Binv, T, Tinv, Tk)
    q = np.empty((8, 6))
    ok = np.empty(8, np.bool_)
    sing = np.empty(8, np.bool_)
    ik6_any(P, Tk, q, ok, sing, np.empty((3, 3)))
    neq = np.empty((8, 6), np.int64)
    fit_limits(q, offset, sign, qmin, qmax, -1, 0.0, q, neq)
    return q, ok, sing, neq


@njit
def ik6_pose(K, T):
    """One tool pose -> its reachable branches: ``(q (k, 6) user angles, branch index (k,),
    singular (k,), neq (k, 6), simple)`` (see :func:`_compact`)."""
    q, ok, sing, neq = _all_branches(K, T)
    return _compact(q, ok, sing, neq)


@njit
def ik6_fast(K, T, reach, q, sing):
    """:func:`ik6_pose` in one compiled call for the common case, with the pose's boundary checks
    (:func:`robot.ik.kernels.pose_fast`): writes the reachable branches' user angles into the first k
    rows of ``q (8, 6)`` and their singular flags into ``sing (8,)``, and returns the bit mask of the
    reachable branches (bit i = :data:`robot.branch.BRANCHES` [i]); −1 when the pose needs the full
    checks or a row has other than one representative inside the limits (the caller's slow path)."""
    if not pose_fast(K, T, reach):
        return -1
    qa, ok, sg, neq = _all_branches(K, T)
    mask = 0
    k = 0
    for i in range(8):
        if ok[i]:
            if not take_row(q, k, qa, i, neq):
                return -1
            sing[k] = sg[i]
            mask |= 1 << i
            k += 1
    return mask


BLOCK = 512


@njit
def _ik6_block(K, T, q, ok, sing, inside, start, stop):
    P, Binv, Tinv, offset, qmin, qmax, sign = unpack(K)
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    neq = np.empty((8, 6), np.int64)
    for i in range(start, stop):
        flange(Binv, T[i], Tinv, Tk)
        ik6_any(P, Tk, q[i], ok[i], sing[i], R)
        fit_limits(q[i], offset, sign, qmin, qmax, -1, 0.0, q[i], neq)
        for k in range(8):
            inside[i, k] = all_inside(neq, k)


@njit
def _ik6_serial(K, T, q, ok, sing, inside):
    _ik6_block(K, T, q, ok, sing, inside, 0, T.shape[0])


@njit(parallel=True)
def _ik6_parallel(K, T, q, ok, sing, inside):
    N = T.shape[0]
    for b in prange((N + BLOCK - 1) // BLOCK):
        _ik6_block(K, T, q, ok, sing, inside, b * BLOCK, min(N, (b + 1) * BLOCK))


def ik6_many(K: np.ndarray, T: np.ndarray):
    """Poses ``T (N, 4, 4)`` -> ``q (N, 8, 6)``, ``reachable (N, 8)``, ``singular (N, 8)``, ``inside (N, 8)``.

    Runs on every core from :data:`robot.ik.kernels.PARALLEL_MIN` poses (a parallel region waits for its
    slowest thread, which on a busy machine costs milliseconds).
    """
    N = T.shape[0]
    q = np.empty((N, 8, 6))
    ok = np.empty((N, 8), np.bool_)
    sing = np.empty((N, 8), np.bool_)
    inside = np.empty((N, 8), np.bool_)
    (_ik6_parallel if N >= PARALLEL_MIN else _ik6_serial)(K, T, q, ok, sing, inside)
    return q, ok, sing, inside
