"""The compiled kernels of the γ search (numba): a branch's joints at T·R_axis(γ), every branch over a γ
grid, and the one-dimensional searches on wrap(q_j(γ) − θ) — bisection for a branch's end, regula
falsi for a root, golden section for an extremum — and the continuation of a root along a line of poses.

Every kernel takes the arm's packed constants ``K`` (:attr:`robot.model.kinematics.Kinematics.kernel_constants`)
and the target in the kernels' base frame, ``A = base⁻¹ · T`` (:attr:`~robot.model.kinematics.Kinematics.kernel_base_inv`);
angles are the IK model's DH angles [rad], ``b`` indexes :data:`robot.model.branch.BRANCHES` and ``axis``
is the tool axis as an index (0, 1, 2). :mod:`.gamma` drives them.
"""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit, prange
from robot.ik.closed import (
    UR_ROW,
    elbow,
    elbow_from_reach,
    elbow_reach,
    ik6_any,
    r36,
    shoulder,
    shoulder_cs,
    theta3_cs,
    wrist,
    wrist_one,
)
from robot.ik.kernels import INV_TWO_PI, PARALLEL_MIN, unpack
from robot.ik.ur import ur_branch
from robot.model.family import A1, D1, D6, KIND, PI, TWO_PI, UR

__all__ = ["sweep_kernel", "sweep_joint", "unwrap_branches", "branch_at", "continue_gamma", "wrap_pi", "branch_end", "refine_root",
           "extremum", "joint_at"]

@njit
def _pose_at(A, Tinv, axis, g, Tk):
    """Tk = A · R_axis(g) · Tinv (A = base⁻¹·T, Tinv = tool⁻¹ of the kernel frame); rows 0–2 are
    computed (the IK reads no more), row 3 is (0, 0, 0, 1)."""
    c, s = math.cos(g), math.sin(g)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    for r in range(3):
        # row r of A·R_axis(g): columns i and j of A rotate, the rest stay; then ·Tinv
        x0, x1, x2, x3 = A[r, 0], A[r, 1], A[r, 2], A[r, 3]
        ri, rj = A[r, i] * c + A[r, j] * s, -A[r, i] * s + A[r, j] * c
        if i == 0:
            x0 = ri
        elif i == 1:
            x1 = ri
        else:
            x2 = ri
        if j == 0:
            x0 = rj
        elif j == 1:
            x1 = rj
        else:
            x2 = rj
        for k in range(4):
            Tk[r, k] = x0 * Tinv[0, k] + x1 * Tinv[1, k] + x2 * Tinv[2, k] + x3 * Tinv[3, k]
    Tk[3, 0], Tk[3, 1], Tk[3, 2], Tk[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit
def _branch_q(P, Tk, b, R, q):
    """DH angles of branch ``b`` (index into BRANCHES) of flange pose Tk into ``q (6,)``; returns ok."""
    if P[KIND] == UR:
        return ur_branch(P, Tk, UR_ROW[b], q)
    s = 1.0 - 2.0 * (b // 4)
    e = 1.0 - 2.0 * ((b // 2) % 2)
    flip = b % 2 == 1
    ax, ay, az = Tk[0, 2], Tk[1, 2], Tk[2, 2]
    wx, wy, wz = Tk[0, 3] - P[D6] * ax, Tk[1, 3] - P[D6] * ay, Tk[2, 3] - P[D6] * az
    q1, c1, s1, r, ok1, sg1 = shoulder(P, wx, wy, s)
    q2, c2, s2, q3, c3, s3, ok2, sg2 = elbow(P, r - P[A1], P[D1] - wz, e)
    r36(c1, s1, c2 * c3 - s2 * s3, s2 * c3 + c2 * s3, Tk, R)
    q4, q5, q6, sgw = wrist(R)
    if flip:
        q4, q5, q6 = q4 + PI, -q5, q6 + PI
    q[0], q[1], q[2], q[3], q[4], q[5] = q1, q2, q3, q4, q5, q6
    return ok1 and ok2


@njit
def wrap_pi(x):
    """``x`` [rad] wrapped to [−π, π)."""
    return x - TWO_PI * math.floor((x + PI) * INV_TWO_PI)


@njit
def _qj(P, A, Tinv, axis, g, b, j, Tk, R, q):
    """q_j (DH angle) of branch b at γ and whether the branch exists: the arithmetic of
    :func:`_branch_q`'s ``q[j]`` (bit for bit), computing only what joint j needs (``Tk``, ``R``,
    ``q`` scratch)."""
    _pose_at(A, Tinv, axis, g, Tk)
    if P[KIND] == UR:
        ok = _branch_q(P, Tk, b, R, q)
        return q[j], ok
    wx, wy, wz = Tk[0, 3] - P[D6] * Tk[0, 2], Tk[1, 3] - P[D6] * Tk[1, 2], Tk[2, 3] - P[D6] * Tk[2, 2]
    v, ok = _qj_flange(P, Tk, wx, wy, wz, 1.0 - 2.0 * (b // 4), 1.0 - 2.0 * ((b // 2) % 2), j, R)
    return _flipped(v, j) if b % 2 == 1 else v, ok


@njit
def _flipped(v, j):
    """Joint j (0-based) on the wrist-flipped branch from its value on the unflipped one."""
    if j == 4:
        return -v
    return v + PI if j >= 3 else v


@njit
def _qj_flange(P, Tk, wx, wy, wz, s, e, j, R):
    """Joint j of the wrist-unflipped branch (shoulder s, elbow e) of flange pose Tk (wrist centre
    w), and whether it exists; for joints 4–6 a flipped branch's is θ4 + π, −θ5, θ6 + π."""
    c1, s1, r, ok1, sg1 = shoulder_cs(P, wx, wy, s)
    X, Y = r - P[A1], P[D1] - wz
    W, sb, cb, reach = elbow_reach(P, X, Y)
    return _qj_elbow(P, Tk, c1, s1, ok1, X, Y, W, sb, cb, reach, e, j, R)


@njit
def _qj_elbow(P, Tk, c1, s1, ok1, X, Y, W, sb, cb, reach, e, j, R):
    """:func:`_qj_flange` from the shoulder's values and :func:`elbow_reach`'s (shared by the two
    elbow signs)."""
    if j == 0:
        return math.atan2(s1, c1), ok1 and reach
    c2, s2, ok2, sg2 = elbow_from_reach(W, sb, cb, reach, e)
    if j == 1:
        return math.atan2(s2, c2), ok1 and ok2
    sn, cn, c3, s3 = theta3_cs(P, X, Y, c2, s2)
    if j == 2:
        return math.atan2(sn, cn), ok1 and ok2
    r36(c1, s1, c2 * c3 - s2 * s3, s2 * c3 + c2 * s3, Tk, R)
    return wrist_one(R, j - 3), ok1 and ok2


@njit
def _exists(P, A, Tinv, axis, g, b, Tk, R, q):
    """Whether branch b exists at γ (:func:`_branch_q`'s answer; the reach tests alone where they decide it)."""
    _pose_at(A, Tinv, axis, g, Tk)
    if P[KIND] == UR:
        return _branch_q(P, Tk, b, R, q)
    s = 1.0 - 2.0 * (b // 4)
    wx, wy, wz = Tk[0, 3] - P[D6] * Tk[0, 2], Tk[1, 3] - P[D6] * Tk[1, 2], Tk[2, 3] - P[D6] * Tk[2, 2]
    c1, s1, r, ok1, sg1 = shoulder_cs(P, wx, wy, s)
    return ok1 and elbow_reach(P, r - P[A1], P[D1] - wz)[3]


@njit
def _resid(P, A, Tinv, axis, g, b, j, th_dh, Tk, R, q):
    """wrap(q_j(g) − θ) on branch b, and whether the branch exists at g."""
    v, ok = _qj(P, A, Tinv, axis, g, b, j, Tk, R, q)
    return wrap_pi(v - th_dh), ok


@njit
def sweep_joint(K, A, axis, gammas, j):
    """Joint j's DH angle on every branch at every γ, ``(G, 8)``, and existence ``(G, 8)``: the
    values :func:`sweep_kernel` gives for that joint (bit for bit), solving only what joint j needs,
    once per wrist-flip pair (which shares the shoulder and elbow)."""
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    G = gammas.shape[0]
    qj = np.empty((G, 8))
    ok = np.empty((G, 8), np.bool_)
    if P[KIND] == UR:
        qf = np.empty((G, 8, 6))
        _sweep_block(K, A, axis, gammas, qf, ok, 0, G)
        qj[:, :] = qf[:, :, j]
        return qj, ok
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    for i in range(G):
        _pose_at(A, Tinv, axis, gammas[i], Tk)
        wx, wy, wz = Tk[0, 3] - P[D6] * Tk[0, 2], Tk[1, 3] - P[D6] * Tk[1, 2], Tk[2, 3] - P[D6] * Tk[2, 2]
        for i_s in range(2):
            c1, s1, r, ok1, sg1 = shoulder_cs(P, wx, wy, 1.0 - 2.0 * i_s)
            X, Y = r - P[A1], P[D1] - wz
            W, sb, cb, reach = elbow_reach(P, X, Y)  # shared by the two elbows
            for i_e in range(2):
                b = 4 * i_s + 2 * i_e
                v, okb = _qj_elbow(P, Tk, c1, s1, ok1, X, Y, W, sb, cb, reach, 1.0 - 2.0 * i_e, j, R)
                qj[i, b], qj[i, b + 1] = v, _flipped(v, j)
                ok[i, b], ok[i, b + 1] = okb, okb
    return qj, ok


@njit
def _sweep_block(K, A, axis, gammas, q, ok, start, stop):
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    sing = np.empty(8, np.bool_)
    for i in range(start, stop):
        _pose_at(A, Tinv, axis, gammas[i], Tk)
        ik6_any(P, Tk, q[i], ok[i], sing, R)


@njit
def _sweep_serial(K, A, axis, gammas, q, ok):
    _sweep_block(K, A, axis, gammas, q, ok, 0, gammas.shape[0])


@njit(parallel=True)
def _sweep_parallel(K, A, axis, gammas, q, ok):
    G = gammas.shape[0]
    for blk in prange((G + 255) // 256):
        _sweep_block(K, A, axis, gammas, q, ok, blk * 256, min(G, (blk + 1) * 256))


def sweep_kernel(K: np.ndarray, A: np.ndarray, axis: int, gammas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every branch at every γ: DH angles ``(G, 8, 6)`` and existence ``(G, 8)``."""
    G = gammas.shape[0]
    q = np.empty((G, 8, 6))
    ok = np.empty((G, 8), np.bool_)
    (_sweep_parallel if G >= PARALLEL_MIN else _sweep_serial)(K, A, axis, np.ascontiguousarray(gammas, dtype=np.float64), q, ok)
    return q, ok


@njit
def unwrap_branches(qd, ok, offset, sign):
    """User angles ``(G, 8, 6)`` from the model's DH angles (``(θ − offset) · sign``), unwrapped along γ through the samples where each
    branch exists (gaps bridged by the last value, so no false 2π jump), NaN where it does not;
    the first sample of each branch lies in [−π, π)."""
    G = qd.shape[0]
    out = np.empty_like(qd)
    for b in range(qd.shape[1]):
        for jj in range(6):
            prev = np.nan
            for i in range(G):
                if not ok[i, b]:
                    out[i, b, jj] = np.nan
                    continue
                v = (qd[i, b, jj] - offset[jj]) * sign[jj]
                if prev != prev:  # first sample of the branch
                    v = wrap_pi(v)
                else:
                    v = prev + wrap_pi(v - prev)
                out[i, b, jj] = v
                prev = v
    return out


@njit
def branch_end(K, A, axis, b, g_in, g_out, iters):
    """Bisect for the γ where branch b stops existing, between g_in (exists) and g_out (does not)."""
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    q = np.empty(6)
    for _ in range(iters):
        m = 0.5 * (g_in + g_out)
        if _exists(P, A, Tinv, axis, m, b, Tk, R, q):
            g_in = m
        else:
            g_out = m
    return g_in


@njit
def refine_root(K, A, axis, b, j, th_dh, ga, gb, fa, fb, tol):
    """Illinois regula falsi on a bracket [ga, gb] with fa·fb ≤ 0. Returns (γ, residual)."""
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    q = np.empty(6)
    if fa == 0.0:
        return ga, 0.0
    if fb == 0.0:
        return gb, 0.0
    side = 0
    g, f = ga, fa
    for _ in range(200):
        g = (ga * fb - gb * fa) / (fb - fa)
        if not (min(ga, gb) < g < max(ga, gb)):
            g = 0.5 * (ga + gb)
        f, ok = _resid(P, A, Tinv, axis, g, b, j, th_dh, Tk, R, q)
        if abs(f) <= tol or abs(gb - ga) <= 1e-15 * max(1.0, abs(g)):
            return g, f
        if (f > 0.0) == (fb > 0.0):
            gb, fb = g, f
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            ga, fa = g, f
            if side == 1:
                fb *= 0.5
            side = 1
    return g, f


@njit
def extremum(K, A, axis, b, j, ref, ga, gb, sign):
    """Golden-section search on [ga, gb] for the extremum of q_j on branch b: the minimum of
    sign·wrap(q_j − ref), ``ref`` [rad, DH] a value of q_j near the interval (a node's, so the wrap
    stays clear of it). It does not depend on any lock angle: one search serves every θ.
    Returns (γ, q_j(γ) [rad, DH])."""
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    q = np.empty(6)
    invphi = (math.sqrt(5.0) - 1.0) / 2.0
    c = gb - invphi * (gb - ga)
    d = ga + invphi * (gb - ga)
    fc = sign * _resid(P, A, Tinv, axis, c, b, j, ref, Tk, R, q)[0]
    fd = sign * _resid(P, A, Tinv, axis, d, b, j, ref, Tk, R, q)[0]
    for _ in range(80):
        if abs(gb - ga) <= 1e-13:
            break
        if fc < fd:
            gb, d, fd = d, c, fc
            c = gb - invphi * (gb - ga)
            fc = sign * _resid(P, A, Tinv, axis, c, b, j, ref, Tk, R, q)[0]
        else:
            ga, c, fc = c, d, fd
            d = ga + invphi * (gb - ga)
            fd = sign * _resid(P, A, Tinv, axis, d, b, j, ref, Tk, R, q)[0]
    g = 0.5 * (ga + gb)
    return g, _qj(P, A, Tinv, axis, g, b, j, Tk, R, q)[0]


@njit
def joint_at(K, A, axis, b, j, g):
    """Joint j's DH angle on branch b at γ and whether the branch exists (:func:`branch_at`'s ``[j]``)."""
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    return _qj(P, A, Tinv, axis, g, b, j, np.empty((4, 4)), np.empty((3, 3)), np.empty(6))


@njit
def branch_at(K, A, axis, b, g):
    """DH angles ``(6,)`` of branch b at γ and whether it exists."""
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    Tk = np.empty((4, 4))
    _pose_at(A, Tinv, axis, g, Tk)
    q = np.empty(6)
    ok = _branch_q(P, Tk, b, np.empty((3, 3)), q)
    return q, ok




@njit
def continue_gamma(K, A, axis, b, j, th_dh, g0, step, max_step, tol):
    """Continuation of one branch's root along poses ``A (M, 4, 4)`` (each base⁻¹·W_i).

    From ``g0`` (a root of the pose before ``A[0]``), for each pose find the root of
    wrap(q_j(γ) − θ) = 0 on branch ``b`` nearest the previous one: bracket on [γ − h, γ] and
    [γ, γ + h] for h = ``step``, 2·step, … up to ``max_step`` [rad], refine (Illinois) to ``tol``.
    Of two roots found (one a side, or a close pair), the one whose joints lie nearest the previous
    waypoint's is taken (near a fold the root nearest in γ can be the other one of the pair).
    Returns ``gamma (M,)`` and ``ok (M,)``; after the first failure the rest stay NaN / False.
    """
    P = unpack(K)[0]
    Tinv = unpack(K)[2]
    M = A.shape[0]
    out = np.full(M, np.nan)
    okm = np.zeros(M, np.bool_)
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    q = np.empty(6)
    qp = np.empty(6)
    g = g0
    _resid(P, A[0], Tinv, axis, g, b, j, th_dh, Tk, R, qp)  # the joints to continue from (near enough)
    for i in range(M):
        f0, ok0 = _resid(P, A[i], Tinv, axis, g, b, j, th_dh, Tk, R, q)
        if not ok0:
            return out, okm
        g_new = g
        d_new = np.inf
        found = abs(f0) <= tol
        h = step
        while not found and h <= max_step:
            for sgn in (1.0, -1.0):
                gb = g + sgn * h
                fb, okb = _resid(P, A[i], Tinv, axis, gb, b, j, th_dh, Tk, R, q)
                if okb and f0 * fb <= 0.0 and abs(fb - f0) < PI:
                    lo, hi, flo, fhi = (g, gb, f0, fb) if sgn > 0 else (gb, g, fb, f0)
                    gr, fr = refine_root(K, A[i], axis, b, j, th_dh, lo, hi, flo, fhi, tol)
                    dr = _joint_gap(P, A[i], Tinv, axis, gr, b, Tk, R, q, qp)
                    if not found or dr < d_new:
                        g_new, d_new = gr, dr
                    found = True
                elif okb and abs(fb - f0) < PI:  # no sign change: a close pair may dip through θ in between
                    s0 = 1.0 if f0 > 0.0 else -1.0
                    lo, hi, flo, fhi = (g, gb, f0, fb) if sgn > 0 else (gb, g, fb, f0)
                    gm, qm = extremum(K, A[i], axis, b, j, th_dh, lo, hi, s0)
                    fm = wrap_pi(qm - th_dh)
                    if s0 * fm < 0.0:  # both roots of the pair
                        for a, c, fa, fc in ((lo, gm, flo, fm), (gm, hi, fm, fhi)):
                            gr = refine_root(K, A[i], axis, b, j, th_dh, a, c, fa, fc, tol)[0]
                            dr = _joint_gap(P, A[i], Tinv, axis, gr, b, Tk, R, q, qp)
                            if not found or dr < d_new:
                                g_new, d_new = gr, dr
                            found = True
            h *= 2.0
        if not found:
            return out, okm
        g = g_new
        _resid(P, A[i], Tinv, axis, g, b, j, th_dh, Tk, R, qp)
        out[i] = g
        okm[i] = True
    return out, okm


@njit
def _joint_gap(P, A, Tinv, axis, g, b, Tk, R, q, qp):
    """The largest joint change [rad] from ``qp`` to branch b's joints at γ = g (q: scratch)."""
    _resid(P, A, Tinv, axis, g, b, 0, 0.0, Tk, R, q)
    d = 0.0
    for k in range(6):
        d = max(d, abs(wrap_pi(q[k] - qp[k])))
    return d
