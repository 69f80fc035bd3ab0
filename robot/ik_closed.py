"""Closed-form inverse kinematics of the paper's arm family, 6-DOF and with one joint locked.

The family is the paper's joint layout in standard DH (design.md §1) with any lengths and signs:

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
orientation fixes it, and the candidates here (θ1 := 0 or π) miss. :class:`robot.locked.LockedArm`
then finds the exact solution by least squares seeded from the candidates and confirmed by FK.

The kernels are numba-compiled scalar code: one implementation serves a single pose (µs) and a
batch (a parallel loop over poses), with no Python loop over poses.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .dh import PARALLEL_MIN, DHTable, _tool_row
from .spatial import _pose_error_row

PI = math.pi
TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI
#: Singular when the relevant discriminant is this small (relative to the arm's length scale).
SINGULAR_TOL = 1e-9
#: Below this |sin θ5| the split of θ4 + θ6 is pure rounding noise: θ4 := 0 (θ6 carries the rotation).
WRIST_ZERO = 1e-14
#: The wrist centre counts as on the shoulder axis (θ1 free for the position) within this (relative).
AXIS_TOL = 1e-10
#: A pose this far outside the reach (relative, in W or the shoulder discriminant) still counts as on it.
REACH_TOL = 1e-10
#: Slack (rad) when testing a joint angle against its limits.
LIMIT_TOL = 1e-12

# Layout of the parameter vector P passed to the kernels.
A1, A2, A3, D1, DOFF, D4, D6, L3SQ, SCALE = range(9)
#: Number of floats in a packed constant vector K (see :func:`pack_constants`).
K_SIZE = 9 + 16 + 16 + 6 + 6 + 6 + 24 + 16 + 16

#: Branch order of the 8 solutions: index = 4·i_s + 2·i_e + i_w, +1 before −1.
BRANCH_SIGNS = np.array([(s, e, w) for s in (1, -1) for e in (1, -1) for w in (1, -1)], dtype=np.int8)


def family_params(dh: DHTable, tol: float = 1e-12) -> np.ndarray | None:
    """Kernel parameter vector ``P (9,)`` of a standard table, or ``None`` if not of the family."""
    fam = np.array([-0.5 * PI, 0.0, 0.5 * PI, -0.5 * PI, 0.5 * PI])
    da = np.mod(dh.alpha[:5] - fam + PI, TWO_PI) - PI
    if np.any(np.abs(da) > tol) or abs(dh.a[3]) > tol or abs(dh.a[4]) > tol or abs(dh.d[4]) > tol:
        return None
    if abs(dh.a[1]) <= tol or math.hypot(dh.a[2], dh.d[3]) <= tol:
        return None
    a1, a2, a3, d1, doff, d4, d6 = dh.a[0], dh.a[1], dh.a[2], dh.d[0], dh.d[1] + dh.d[2], dh.d[3], dh.d[5]
    scale = abs(a1) + abs(a2) + abs(a3) + abs(d1) + abs(doff) + abs(d4) + abs(d6)
    P = np.array([a1, a2, a3, d1, doff, d4, d6, a3 * a3 + d4 * d4, scale], dtype=np.float64)
    P.setflags(write=False)
    return P


def pack_constants(P, base_inv, tool_inv, offset, q_min, q_max, dh_packed, base, tool) -> np.ndarray:
    """One read-only vector K (:data:`K_SIZE`) of everything the kernels need about an arm: the
    family parameters (``P``, zeros when ``None``), the frames the IK works in, the limits, and the
    DH table with base and tool for the independent FK check."""
    P = np.zeros(9) if P is None else P
    parts = [P, base_inv.ravel(), tool_inv.ravel(), offset, q_min, q_max, dh_packed.ravel(), base.ravel(), tool.ravel()]
    K = np.concatenate(parts).astype(np.float64)
    K.setflags(write=False)
    return K


@njit(cache=True)
def _unpack(K):
    return K[0:9], K[9:25].reshape((4, 4)), K[25:41].reshape((4, 4)), K[41:47], K[47:53], K[53:59]


@njit(cache=True)
def _unpack_fk(K):
    """The DH table ``(6, 4)``, base and tool ``(4, 4)`` for the FK check."""
    return K[59:83].reshape((6, 4)), K[83:99].reshape((4, 4)), K[99:115].reshape((4, 4))


@njit(cache=True)
def _confirm(K, q, T, tol, exact, scratch):
    """``exact[k]``: FK of ``q[k]`` (the DH chain product, not the IK algebra) is within ``tol``
    (m and rad) of ``T``. ``scratch (4, 4, 4)``."""
    Pdh, base, tool = _unpack_fk(K)
    dp = np.empty(1)
    dr = np.empty(1)
    for k in range(q.shape[0]):
        _tool_row(Pdh, base, tool, q[k], scratch[0], scratch[1], scratch[2])
        scratch[3] = T
        _pose_error_row(scratch[2:3], scratch[3:4], dp, dr, 0)
        exact[k] = dp[0] <= tol and dr[0] <= tol


# ------------------------------------------------------------------------------------ sub-steps
@njit(cache=True, inline="always")
def _hyp(x, y):
    """√(x² + y²) without hypot's overflow guard (our magnitudes are metres and unit vectors)."""
    return math.sqrt(x * x + y * y)


@njit(cache=True)
def _shoulder(P, wx, wy, s):
    """θ1 for shoulder sign s: (q1, c1, s1, r, ok, singular)."""
    doff = P[DOFF]
    sc2 = P[SCALE] * P[SCALE]
    disc = wx * wx + wy * wy - doff * doff
    r = s * math.sqrt(max(disc, 0.0))
    ns = r * wy - doff * wx
    nc = r * wx + doff * wy
    nrm = _hyp(ns, nc)
    if nrm > 0.0:
        c1, s1 = nc / nrm, ns / nrm
    else:
        c1, s1 = s, 0.0
    return math.atan2(s1, c1), c1, s1, r, disc >= -REACH_TOL * sc2, disc <= SINGULAR_TOL * sc2


@njit(cache=True)
def _theta3(P, X, Y, c2, s2):
    """θ3 (and its cos, sin) once θ2 is known (erratum E2, general a3 and d4 signs)."""
    x3 = X * c2 + Y * s2 - P[A2]
    y3 = Y * c2 - X * s2
    sn = P[D4] * x3 + P[A3] * y3
    cn = P[A3] * x3 - P[D4] * y3
    nrm = _hyp(sn, cn)
    if nrm > 0.0:
        return math.atan2(sn, cn), cn / nrm, sn / nrm
    return 0.0, 1.0, 0.0


@njit(cache=True)
def _elbow(P, X, Y, e):
    """θ2, θ3 for elbow sign e (paper eq. 16): (q2, c2, s2, q3, c3, s3, ok, singular)."""
    R2 = X * X + Y * Y
    R = math.sqrt(R2)
    if R > 0.0:
        W = (R2 + P[A2] * P[A2] - P[L3SQ]) / (2.0 * P[A2] * R)
        sb, cb = X / R, Y / R
    else:
        W, sb, cb = 2.0, 0.0, 1.0
    ok = abs(W) <= 1.0 + REACH_TOL
    W = min(max(W, -1.0), 1.0)
    disc = 1.0 - W * W
    cpsi = e * math.sqrt(max(disc, 0.0))
    c2 = cpsi * cb + W * sb
    s2 = W * cb - cpsi * sb
    q3, c3, s3 = _theta3(P, X, Y, c2, s2)
    return math.atan2(s2, c2), c2, s2, q3, c3, s3, ok, disc <= SINGULAR_TOL


@njit(cache=True)
def _elbow_label(X, Y, c2, s2):
    """The elbow sign the 6-DOF solver gives (θ2, wrist centre): the sign of cos(θ2 + atan2(X, Y))."""
    return 1 if c2 * Y - s2 * X >= 0.0 else -1


@njit(cache=True)
def _r36(c1, s1, c23, s23, Tk, R):
    """R36 = R03ᵀ · R_flange into ``R (3, 3)``; R03 = Rz(θ1)Rx(−90°)Rz(θ2+θ3)Rx(90°)."""
    for k in range(3):
        nx, ny, nz = Tk[0, k], Tk[1, k], Tk[2, k]
        u = c1 * nx + s1 * ny
        R[0, k] = c23 * u - s23 * nz
        R[1, k] = c1 * ny - s1 * nx
        R[2, k] = s23 * u + c23 * nz


@njit(cache=True)
def _q6_given(c4, s4, c5, s5, R):
    """θ6 that best completes Rz(θ4)Ry(θ5)Rz(θ6) = R (exact when R is reachable)."""
    return math.atan2(c4 * R[1, 0] - s4 * R[0, 0], c5 * (c4 * R[0, 0] + s4 * R[1, 0]) - s5 * R[2, 0])


@njit(cache=True)
def _wrist(R):
    """θ4, θ5, θ6 for wrist w = +1 (flip: θ4 + π, −θ5, θ6 + π): (q4, q5, q6, singular)."""
    mx, my, mz = R[0, 2], R[1, 2], R[2, 2]
    h = _hyp(mx, my)
    if h <= WRIST_ZERO:
        c4, s4 = 1.0, 0.0
    else:
        c4, s4 = mx / h, my / h
    return math.atan2(s4, c4), math.atan2(h, mz), _q6_given(c4, s4, mz, h, R), h <= SINGULAR_TOL


@njit(cache=True)
def _flange(Binv, T, Tinv, Tk):
    """Tk = Binv · T · Tinv for 4×4 rigid transforms."""
    tmp = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            tmp[i, j] = Binv[i, 0] * T[0, j] + Binv[i, 1] * T[1, j] + Binv[i, 2] * T[2, j] + Binv[i, 3] * T[3, j]
    for i in range(4):
        for j in range(4):
            Tk[i, j] = tmp[i, 0] * Tinv[0, j] + tmp[i, 1] * Tinv[1, j] + tmp[i, 2] * Tinv[2, j] + tmp[i, 3] * Tinv[3, j]


@njit(cache=True)
def _to_limits(q, offset, qmin, qmax, keep, keep_value, out, neq):
    """User angles from DH angles ``q (k, 6)``: subtract offsets, pick the representative inside the
    limits (the wrap to [−π, π) if inside, else the lowest equivalent inside), count equivalents.

    Joint ``keep`` (0-based, −1 for none) is set to ``keep_value`` exactly. ``neq (k, 6)`` is the
    number of equivalent angles inside the limits (0: the joint cannot be placed). Returns nothing.
    """
    for i in range(q.shape[0]):
        for j in range(6):
            if j == keep:
                out[i, j] = keep_value
                inside = qmin[j] - LIMIT_TOL <= keep_value <= qmax[j] + LIMIT_TOL
                neq[i, j] = 1 if inside else 0
                continue
            v = q[i, j] - offset[j]
            w = v - TWO_PI * math.floor((v + PI) * INV_TWO_PI)
            lo, hi = qmin[j] - LIMIT_TOL, qmax[j] + LIMIT_TOL
            if lo <= w <= hi and hi - lo < 2.0 * TWO_PI:  # the common case: count the neighbours
                out[i, j] = w
                neq[i, j] = 1 + (w + TWO_PI <= hi) + (w - TWO_PI >= lo)
                continue
            k0 = math.ceil((lo - w) * INV_TWO_PI)
            k1 = math.floor((hi - w) * INV_TWO_PI)
            n = k1 - k0 + 1
            neq[i, j] = max(n, 0)
            if lo <= w <= hi or n <= 0:
                out[i, j] = w
            else:
                out[i, j] = w + TWO_PI * k0


# ------------------------------------------------------------------------------------ 6-DOF
@njit(cache=True)
def _ik6_flange(P, Tk, q, ok, sing, R):
    """All 8 branches of one flange pose (DH frame) into ``q (8, 6)`` DH angles, ``ok``, ``sing``.

    ``R (3, 3)`` is scratch space.
    """
    ax, ay, az = Tk[0, 2], Tk[1, 2], Tk[2, 2]
    wx, wy, wz = Tk[0, 3] - P[D6] * ax, Tk[1, 3] - P[D6] * ay, Tk[2, 3] - P[D6] * az
    for i_s in range(2):
        s = 1.0 - 2.0 * i_s
        q1, c1, s1, r, ok1, sg1 = _shoulder(P, wx, wy, s)
        X, Y = r - P[A1], P[D1] - wz
        for i_e in range(2):
            e = 1.0 - 2.0 * i_e
            q2, c2, s2, q3, c3, s3, ok2, sg2 = _elbow(P, X, Y, e)
            _r36(c1, s1, c2 * c3 - s2 * s3, s2 * c3 + c2 * s3, Tk, R)
            q4, q5, q6, sgw = _wrist(R)
            k = 4 * i_s + 2 * i_e
            q[k, 0], q[k, 1], q[k, 2], q[k, 3], q[k, 4], q[k, 5] = q1, q2, q3, q4, q5, q6
            q[k + 1, 0], q[k + 1, 1], q[k + 1, 2] = q1, q2, q3
            q[k + 1, 3], q[k + 1, 4], q[k + 1, 5] = q4 + PI, -q5, q6 + PI
            ok[k] = ok[k + 1] = ok1 and ok2
            sing[k] = sing[k + 1] = sg1 or sg2 or sgw


@njit(cache=True)
def _all_inside(neq, k):
    for j in range(6):
        if neq[k, j] == 0:
            return False
    return True


@njit(cache=True)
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


@njit(cache=True)
def ik6_pose(K, T):
    """One tool pose -> its reachable branches: ``(q (k, 6) user angles, branch index (k,),
    singular (k,), neq (k, 6), simple)`` (see :func:`_compact`)."""
    P, Binv, Tinv, offset, qmin, qmax = _unpack(K)
    Tk = np.empty((4, 4))
    _flange(Binv, T, Tinv, Tk)
    q = np.empty((8, 6))
    ok = np.empty(8, np.bool_)
    sing = np.empty(8, np.bool_)
    _ik6_flange(P, Tk, q, ok, sing, np.empty((3, 3)))
    neq = np.empty((8, 6), np.int64)
    _to_limits(q, offset, qmin, qmax, -1, 0.0, q, neq)
    return _compact(q, ok, sing, neq)


_BLOCK = 512


@njit(cache=True)
def _ik6_block(K, T, q, ok, sing, inside, start, stop):
    P, Binv, Tinv, offset, qmin, qmax = _unpack(K)
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    neq = np.empty((8, 6), np.int64)
    for i in range(start, stop):
        _flange(Binv, T[i], Tinv, Tk)
        _ik6_flange(P, Tk, q[i], ok[i], sing[i], R)
        _to_limits(q[i], offset, qmin, qmax, -1, 0.0, q[i], neq)
        for k in range(8):
            inside[i, k] = _all_inside(neq, k)


@njit(cache=True)
def _ik6_serial(K, T, q, ok, sing, inside):
    _ik6_block(K, T, q, ok, sing, inside, 0, T.shape[0])


@njit(cache=True, parallel=True)
def _ik6_parallel(K, T, q, ok, sing, inside):
    N = T.shape[0]
    for b in prange((N + _BLOCK - 1) // _BLOCK):
        _ik6_block(K, T, q, ok, sing, inside, b * _BLOCK, min(N, (b + 1) * _BLOCK))


def ik6_many(K: np.ndarray, T: np.ndarray):
    """Poses ``T (N, 4, 4)`` -> ``q (N, 8, 6)``, ``reachable (N, 8)``, ``singular (N, 8)``, ``inside (N, 8)``.

    Runs on every core from :data:`robot.dh.PARALLEL_MIN` poses (a parallel region waits for its
    slowest thread, which on a busy machine costs milliseconds).
    """
    N = T.shape[0]
    q = np.empty((N, 8, 6))
    ok = np.empty((N, 8), np.bool_)
    sing = np.empty((N, 8), np.bool_)
    inside = np.empty((N, 8), np.bool_)
    (_ik6_parallel if N >= PARALLEL_MIN else _ik6_serial)(K, T, q, ok, sing, inside)
    return q, ok, sing, inside


# ------------------------------------------------------------------------------------ locked
@njit(cache=True)
def _locked_wrist(j, c, sn, c1, s1, c23, s23, Tk, R):
    """θ4, θ5, θ6 with wrist joint ``j`` (3, 4 or 5; 0-based) at the DH angle whose cos, sin are
    ``c, sn``, for the arm joints given by ``c1, s1, c23, s23``. Returns ``(q4, q5, q6, f, wrist
    label, singular)`` where f = 0 when the orientation is reachable. ``R`` is scratch space."""
    _r36(c1, s1, c23, s23, Tk, R)
    if j == 3:  # B = Rz(−θ4)·R36 = Ry(θ5)Rz(θ6)
        b02 = c * R[0, 2] + sn * R[1, 2]
        b12 = -sn * R[0, 2] + c * R[1, 2]
        b10 = -sn * R[0, 0] + c * R[1, 0]
        b11 = -sn * R[0, 1] + c * R[1, 1]
        q5 = math.atan2(b02, R[2, 2])
        return math.atan2(sn, c), q5, math.atan2(b10, b11), b12, (1 if b02 >= 0.0 else -1), abs(math.sin(q5)) <= SINGULAR_TOL
    if j == 4:  # θ5 fixed: θ4 from R36·z, θ6 completes
        sg = 1.0 if sn >= 0.0 else -1.0
        h = _hyp(R[0, 2], R[1, 2])
        if h > WRIST_ZERO and abs(sn) > WRIST_ZERO:
            c4, s4 = sg * R[0, 2] / h, sg * R[1, 2] / h
        else:
            c4, s4 = 1.0, 0.0
        return (math.atan2(s4, c4), math.atan2(sn, c), _q6_given(c4, s4, c, sn, R), R[2, 2] - c,
                (1 if sn >= 0.0 else -1), abs(sn) <= SINGULAR_TOL)
    # j == 5, B = R36·Rz(−θ6) = Rz(θ4)Ry(θ5)
    b01 = sn * R[0, 0] + c * R[0, 1]
    b11 = sn * R[1, 0] + c * R[1, 1]
    b20 = c * R[2, 0] - sn * R[2, 1]
    b21 = sn * R[2, 0] + c * R[2, 1]
    q5 = math.atan2(-b20, R[2, 2])
    return math.atan2(-b01, b11), q5, math.atan2(sn, c), b21, (1 if -b20 >= 0.0 else -1), abs(math.sin(q5)) <= SINGULAR_TOL


@njit(cache=True)
def _locked_flange(P, j, th, Tk, q, f, lab, sing, R):
    """Joint ``j`` (0-based) held at DH angle ``th``: the 4 candidate solutions of one flange pose.

    Writes DH angles ``q (4, 6)``, the reachability residual ``f (4,)`` (0 when the pose is exactly
    reachable on that candidate; metres for j = 0..2, sine-like for j = 3..5), branch labels
    ``lab (4, 3)`` as the 6-DOF solver would name the solution, and ``sing (4,)``. Each candidate is
    the exact solution when ``f = 0`` and the natural projection (the paper's formula) otherwise.
    ``R (3, 3)`` is scratch space.
    """
    c, sn = math.cos(th), math.sin(th)
    ax, ay, az = Tk[0, 2], Tk[1, 2], Tk[2, 2]
    wx, wy, wz = Tk[0, 3] - P[D6] * ax, Tk[1, 3] - P[D6] * ay, Tk[2, 3] - P[D6] * az
    for k in range(4):
        u = 1.0 - 2.0 * (k // 2)   # first free sign
        v = 1.0 - 2.0 * (k % 2)    # second free sign
        fk = 0.0
        sgk = False
        wsign = 0.0
        if j == 0:  # free: elbow u, wrist v
            q1, c1, s1 = th, c, sn
            fk = c1 * wy - s1 * wx - P[DOFF]
            r = c1 * wx + s1 * wy
            X, Y = r - P[A1], P[D1] - wz
            q2, c2, s2, q3, c3, s3, ok2, sgk = _elbow(P, X, Y, u)
            if not ok2:  # out of the elbow's reach: report the planar shortfall too
                fk = math.copysign(_hyp(fk, _reach_gap(P, X, Y)), fk if fk != 0.0 else 1.0)
            lab[k, 0], lab[k, 1] = (1 if r >= 0.0 else -1), int(u)
            wsign = v
        elif j == 1:  # free: shoulder u, wrist v
            q1, c1, s1, r, ok1, sgk = _shoulder(P, wx, wy, u)
            X, Y = r - P[A1], P[D1] - wz
            q2, c2, s2 = th, c, sn
            q3, c3, s3 = _theta3(P, X, Y, c2, s2)
            x3, y3 = X * c2 + Y * s2 - P[A2], Y * c2 - X * s2
            fk = _hyp(x3, y3) - math.sqrt(P[L3SQ])
            lab[k, 0], lab[k, 1] = int(u), _elbow_label(X, Y, c2, s2)
            wsign = v
        elif j == 2:  # free: shoulder u, wrist v
            q1, c1, s1, r, ok1, sgk = _shoulder(P, wx, wy, u)
            X, Y = r - P[A1], P[D1] - wz
            q3, c3, s3 = th, c, sn
            bx, by = P[A3] * c3 + P[D4] * s3 + P[A2], P[A3] * s3 - P[D4] * c3
            fk = _hyp(X, Y) - _hyp(bx, by)
            cn, sn2 = X * bx + Y * by, Y * bx - X * by
            nrm = _hyp(cn, sn2)
            if nrm > 0.0:
                c2, s2 = cn / nrm, sn2 / nrm
            else:
                c2, s2 = 1.0, 0.0
                sgk = True
            q2 = math.atan2(s2, c2)
            lab[k, 0], lab[k, 1] = int(u), _elbow_label(X, Y, c2, s2)
            wsign = v
        else:  # wrist joint locked; free: shoulder u, elbow v
            q1, c1, s1, r, ok1, sg1 = _shoulder(P, wx, wy, u)
            X, Y = r - P[A1], P[D1] - wz
            q2, c2, s2, q3, c3, s3, ok2, sg2 = _elbow(P, X, Y, v)
            sgk = sg1 or sg2
            lab[k, 0], lab[k, 1] = int(u), int(v)
            if not (ok1 and ok2):
                fk = 1.0 + abs(_reach_gap(P, X, Y))  # position unreachable: no wrist angle helps
        c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
        if j <= 2:
            _r36(c1, s1, c23, s23, Tk, R)
            q4, q5, q6, sgw = _wrist(R)
            if wsign < 0.0:
                q4, q5, q6 = q4 + PI, -q5, q6 + PI
            lab[k, 2] = int(wsign)
            sgk = sgk or sgw
        else:
            if wx * wx + wy * wy <= (AXIS_TOL * P[SCALE]) ** 2 and abs(P[DOFF]) <= AXIS_TOL * P[SCALE]:
                # Wrist centre on the shoulder axis: θ1 is free for the position but the locked wrist
                # joint fixes it. θ2, θ3 do not depend on θ1 there and the residual is exactly
                # A·c1 + B·s1 + C: sample it at θ1 = 0, π/2, π and take root u.
                f0 = _locked_wrist(j, c, sn, 1.0, 0.0, c23, s23, Tk, R)[3]
                f1 = _locked_wrist(j, c, sn, 0.0, 1.0, c23, s23, Tk, R)[3]
                f2 = _locked_wrist(j, c, sn, -1.0, 0.0, c23, s23, Tk, R)[3]
                C = 0.5 * (f0 + f2)
                A, B = 0.5 * (f0 - f2), f1 - 0.5 * (f0 + f2)
                amp = _hyp(A, B)
                if amp > 0.0:
                    q1 = math.atan2(B, A) + u * math.acos(min(max(-C / amp, -1.0), 1.0))
                    c1, s1 = math.cos(q1), math.sin(q1)
                sgk = True
            q4, q5, q6, fw, wl, sgw = _locked_wrist(j, c, sn, c1, s1, c23, s23, Tk, R)
            fk += fw
            lab[k, 2] = wl
            sgk = sgk or sgw
        q[k, 0], q[k, 1], q[k, 2], q[k, 3], q[k, 4], q[k, 5] = q1, q2, q3, q4, q5, q6
        q[k, j] = th
        f[k] = fk
        sing[k] = sgk


@njit(cache=True)
def _reach_gap(P, X, Y):
    """How far (m) the wrist centre lies outside the elbow's annulus (0 inside)."""
    R = _hyp(X, Y)
    L3 = math.sqrt(P[L3SQ])
    a2 = abs(P[A2])
    return max(R - (a2 + L3), abs(a2 - L3) - R, 0.0)


@njit(cache=True)
def locked_pose(K, j, th_dh, th_user, T, tol):
    """One tool pose with joint ``j`` (0-based) locked.

    Returns ``(q (4, 6) user angles, f (4,), labels (4, 3), singular (4,), neq (4, 6), exact (4,),
    distinct (4,))``: the four candidates, ``exact`` confirmed by FK within ``tol``, and
    ``distinct`` marking the exact rows that do not repeat an earlier exact row (singular poses
    make candidates coincide). ``q[:, j] == th_user`` exactly.
    """
    P, Binv, Tinv, offset, qmin, qmax = _unpack(K)
    Tk = np.empty((4, 4))
    _flange(Binv, T, Tinv, Tk)
    qd = np.empty((4, 6))
    f = np.empty(4)
    lab = np.empty((4, 3), np.int64)
    sing = np.empty(4, np.bool_)
    _locked_flange(P, j, th_dh, Tk, qd, f, lab, sing, np.empty((3, 3)))
    q = np.empty((4, 6))
    neq = np.empty((4, 6), np.int64)
    _to_limits(qd, offset, qmin, qmax, j, th_user, q, neq)
    exact = np.empty(4, np.bool_)
    _confirm(K, q, T, tol, exact, np.empty((4, 4, 4)))
    distinct = np.zeros(4, np.bool_)
    for k in range(4):
        if exact[k]:
            distinct[k] = True
            for i in range(k):
                if distinct[i]:
                    same = True
                    for jj in range(6):
                        d = q[k, jj] - q[i, jj]
                        if abs(d - TWO_PI * math.floor((d + PI) * INV_TWO_PI)) > 1e-9:
                            same = False
                    if same:
                        distinct[k] = False
    return q, f, lab, sing, neq, exact, distinct


@njit(cache=True)
def _locked_block(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact, start, stop):
    P, Binv, Tinv, offset, qmin, qmax = _unpack(K)
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    neq = np.empty((4, 6), np.int64)
    scratch = np.empty((4, 4, 4))
    for i in range(start, stop):
        _flange(Binv, T[i], Tinv, Tk)
        _locked_flange(P, j, th_dh, Tk, q[i], f[i], lab[i], sing[i], R)
        _to_limits(q[i], offset, qmin, qmax, j, th_user, q[i], neq)
        for k in range(4):
            inside[i, k] = _all_inside(neq, k)
        _confirm(K, q[i], T[i], tol, exact[i], scratch)


@njit(cache=True)
def _locked_serial(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact):
    _locked_block(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact, 0, T.shape[0])


@njit(cache=True, parallel=True)
def _locked_parallel(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact):
    N = T.shape[0]
    for b in prange((N + _BLOCK - 1) // _BLOCK):
        _locked_block(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact, b * _BLOCK, min(N, (b + 1) * _BLOCK))


def locked_many(K: np.ndarray, j: int, th_dh: float, th_user: float, T: np.ndarray, tol: float):
    """Poses ``T (N, 4, 4)`` with joint ``j`` locked -> ``q (N, 4, 6)``, ``f (N, 4)``,
    ``labels (N, 4, 3)``, ``singular (N, 4)``, ``inside (N, 4)``, ``exact (N, 4)`` (FK-confirmed)."""
    N = T.shape[0]
    q = np.empty((N, 4, 6))
    f = np.empty((N, 4))
    lab = np.empty((N, 4, 3), np.int64)
    sing = np.empty((N, 4), np.bool_)
    inside = np.empty((N, 4), np.bool_)
    exact = np.empty((N, 4), np.bool_)
    (_locked_parallel if N >= PARALLEL_MIN else _locked_serial)(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact)
    return q, f, lab, sing, inside, exact
