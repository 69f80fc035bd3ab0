"""Closed-form IK of the paper's family with one joint locked: the 4 candidate solutions of a pose
for each locked joint, and the scalar reachability residual that says whether the pose is exactly
reachable (see :func:`_locked_flange`; for joint 2 it is the paper's missing check, erratum E6).
Candidates are confirmed by the kernels' own FK (:func:`robot.ik.kernels.confirm`)."""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit, prange
from robot.model.family import A1, A2, A3, D1, D4, D6, DOFF, L3SQ, PI, SCALE

from .closed import (
    AXIS_TOL,
    BLOCK,
    SINGULAR_TOL,
    WRIST_ZERO,
    all_inside,
    elbow,
    elbow_label,
    hyp,
    q6_given,
    r36,
    shoulder,
    theta3,
    wrist,
)
from .kernels import INV_TWO_PI, PARALLEL_MIN, TWO_PI, confirm, fit_limits, flange, pose_fast, take_row, unpack


@njit
def _locked_wrist(j, c, sn, c1, s1, c23, s23, Tk, R):
    """θ4, θ5, θ6 with wrist joint ``j`` (3, 4 or 5; 0-based) at the DH angle whose cos, sin are
    ``c, sn``, for the arm joints given by ``c1, s1, c23, s23``. Returns ``(q4, q5, q6, f, wrist
    label, singular)`` where f = 0 when the orientation is reachable. ``R`` is scratch space."""
    r36(c1, s1, c23, s23, Tk, R)
    if j == 3:  # B = Rz(−θ4)·R36 = Ry(θ5)Rz(θ6)
        b02 = c * R[0, 2] + sn * R[1, 2]
        b12 = -sn * R[0, 2] + c * R[1, 2]
        b10 = -sn * R[0, 0] + c * R[1, 0]
        b11 = -sn * R[0, 1] + c * R[1, 1]
        q5 = math.atan2(b02, R[2, 2])
        return math.atan2(sn, c), q5, math.atan2(b10, b11), b12, (1 if b02 >= 0.0 else -1), abs(math.sin(q5)) <= SINGULAR_TOL
    if j == 4:  # θ5 fixed: θ4 from R36·z, θ6 completes
        sg = 1.0 if sn >= 0.0 else -1.0
        h = hyp(R[0, 2], R[1, 2])
        if h > WRIST_ZERO and abs(sn) > WRIST_ZERO:
            c4, s4 = sg * R[0, 2] / h, sg * R[1, 2] / h
        else:
            c4, s4 = 1.0, 0.0
        return (math.atan2(s4, c4), math.atan2(sn, c), q6_given(c4, s4, c, sn, R), R[2, 2] - c,
                (1 if sn >= 0.0 else -1), abs(sn) <= SINGULAR_TOL)
    # j == 5, B = R36·Rz(−θ6) = Rz(θ4)Ry(θ5)
    b01 = sn * R[0, 0] + c * R[0, 1]
    b11 = sn * R[1, 0] + c * R[1, 1]
    b20 = c * R[2, 0] - sn * R[2, 1]
    b21 = sn * R[2, 0] + c * R[2, 1]
    q5 = math.atan2(-b20, R[2, 2])
    return math.atan2(-b01, b11), q5, math.atan2(sn, c), b21, (1 if -b20 >= 0.0 else -1), abs(math.sin(q5)) <= SINGULAR_TOL


@njit
def _arm_locked(P, j, th, c, sn, wx, wy, wz, u):
    """An arm joint ``j`` (0, 1 or 2) held at DH angle ``th`` (cos, sin ``c, sn``), free sign ``u``:
    θ1..θ3 with their cos/sin, the reachability residual [m], singular, and the shoulder and elbow
    labels as the 6-DOF solver names them."""
    if j == 0:  # free: elbow u
        q1, c1, s1 = th, c, sn
        fk = c1 * wy - s1 * wx - P[DOFF]
        r = c1 * wx + s1 * wy
        X, Y = r - P[A1], P[D1] - wz
        q2, c2, s2, q3, c3, s3, ok2, sgk = elbow(P, X, Y, u)
        if not ok2:  # out of the elbow's reach: report the planar shortfall too
            fk = math.copysign(hyp(fk, _reach_gap(P, X, Y)), fk if fk != 0.0 else 1.0)
        return q1, c1, s1, q2, c2, s2, q3, c3, s3, fk, sgk, (1 if r >= 0.0 else -1), int(u)
    q1, c1, s1, r, ok1, sgk = shoulder(P, wx, wy, u)  # joints 2, 3: free shoulder u
    X, Y = r - P[A1], P[D1] - wz
    if j == 1:
        q2, c2, s2 = th, c, sn
        q3, c3, s3 = theta3(P, X, Y, c2, s2)
        x3, y3 = X * c2 + Y * s2 - P[A2], Y * c2 - X * s2
        fk = hyp(x3, y3) - math.sqrt(P[L3SQ])
        return q1, c1, s1, q2, c2, s2, q3, c3, s3, fk, sgk, int(u), elbow_label(X, Y, c2, s2)
    q3, c3, s3 = th, c, sn
    bx, by = P[A3] * c3 + P[D4] * s3 + P[A2], P[A3] * s3 - P[D4] * c3
    fk = hyp(X, Y) - hyp(bx, by)
    cn, sn2 = X * bx + Y * by, Y * bx - X * by
    nrm = hyp(cn, sn2)
    if nrm > 0.0:
        c2, s2 = cn / nrm, sn2 / nrm
    else:
        c2, s2 = 1.0, 0.0
        sgk = True
    return q1, c1, s1, math.atan2(s2, c2), c2, s2, q3, c3, s3, fk, sgk, int(u), elbow_label(X, Y, c2, s2)


@njit
def _q1_on_axis(P, j, c, sn, c23, s23, Tk, R, u):
    """Wrist centre on the shoulder axis with wrist joint ``j`` locked: θ1 is free for the position
    but the locked joint fixes it. θ2, θ3 do not depend on θ1 there and the residual is exactly
    A·c1 + B·s1 + C: sampled at θ1 = 0, π/2, π, root ``u``. Returns (θ1, cos, sin, found)."""
    f0 = _locked_wrist(j, c, sn, 1.0, 0.0, c23, s23, Tk, R)[3]
    f1 = _locked_wrist(j, c, sn, 0.0, 1.0, c23, s23, Tk, R)[3]
    f2 = _locked_wrist(j, c, sn, -1.0, 0.0, c23, s23, Tk, R)[3]
    C = 0.5 * (f0 + f2)
    A, B = 0.5 * (f0 - f2), f1 - 0.5 * (f0 + f2)
    amp = hyp(A, B)
    if amp > 0.0:
        q1 = math.atan2(B, A) + u * math.acos(min(max(-C / amp, -1.0), 1.0))
        return q1, math.cos(q1), math.sin(q1), True
    return 0.0, 1.0, 0.0, False


@njit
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
        if j <= 2:  # an arm joint locked; free: (elbow or shoulder) u, wrist v
            q1, c1, s1, q2, c2, s2, q3, c3, s3, fk, sgk, l0, l1 = _arm_locked(P, j, th, c, sn, wx, wy, wz, u)
            r36(c1, s1, c2 * c3 - s2 * s3, s2 * c3 + c2 * s3, Tk, R)
            q4, q5, q6, sgw = wrist(R)
            if v < 0.0:
                q4, q5, q6 = q4 + PI, -q5, q6 + PI
            lab[k, 0], lab[k, 1], lab[k, 2] = l0, l1, int(v)
            sing[k] = sgk or sgw
        else:  # a wrist joint locked; free: shoulder u, elbow v
            q1, c1, s1, r, ok1, sg1 = shoulder(P, wx, wy, u)
            X, Y = r - P[A1], P[D1] - wz
            q2, c2, s2, q3, c3, s3, ok2, sg2 = elbow(P, X, Y, v)
            fk = 0.0 if ok1 and ok2 else 1.0 + abs(_reach_gap(P, X, Y))  # position unreachable: no wrist angle helps
            c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
            on_axis = wx * wx + wy * wy <= (AXIS_TOL * P[SCALE]) ** 2 and abs(P[DOFF]) <= AXIS_TOL * P[SCALE]
            if on_axis:
                a1, ac1, as1, found = _q1_on_axis(P, j, c, sn, c23, s23, Tk, R, u)
                if found:
                    q1, c1, s1 = a1, ac1, as1
            q4, q5, q6, fw, wl, sgw = _locked_wrist(j, c, sn, c1, s1, c23, s23, Tk, R)
            fk += fw
            lab[k, 0], lab[k, 1], lab[k, 2] = int(u), int(v), wl
            sing[k] = sg1 or sg2 or on_axis or sgw
        q[k, 0], q[k, 1], q[k, 2], q[k, 3], q[k, 4], q[k, 5] = q1, q2, q3, q4, q5, q6
        q[k, j] = th
        f[k] = fk


@njit
def _reach_gap(P, X, Y):
    """How far (m) the wrist centre lies outside the elbow's annulus (0 inside)."""
    R = hyp(X, Y)
    L3 = math.sqrt(P[L3SQ])
    a2 = abs(P[A2])
    return max(R - (a2 + L3), abs(a2 - L3) - R, 0.0)


@njit
def locked_pose(K, j, th_dh, th_user, T, tol):
    """One tool pose with joint ``j`` (0-based) locked.

    Returns ``(q (4, 6) user angles, f (4,), labels (4, 3), singular (4,), neq (4, 6), exact (4,),
    distinct (4,))``: the four candidates, ``exact`` confirmed by FK within ``tol``, and
    ``distinct`` marking the exact rows that do not repeat an earlier exact row (singular poses
    make candidates coincide). ``q[:, j] == th_user`` exactly.
    """
    P, Binv, Tinv, offset, qmin, qmax, sign = unpack(K)
    Tk = np.empty((4, 4))
    flange(Binv, T, Tinv, Tk)
    qd = np.empty((4, 6))
    f = np.empty(4)
    lab = np.empty((4, 3), np.int64)
    sing = np.empty(4, np.bool_)
    _locked_flange(P, j, th_dh, Tk, qd, f, lab, sing, np.empty((3, 3)))
    q = np.empty((4, 6))
    neq = np.empty((4, 6), np.int64)
    fit_limits(qd, offset, sign, qmin, qmax, j, th_user, q, neq)
    exact = np.empty(4, np.bool_)
    confirm(K, q, T, tol, exact, np.empty((4, 4, 4)))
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


@njit
def locked_fast(K, j, th_dh, th_user, T, tol, reach, q, sing):
    """:func:`locked_pose` in one compiled call for the common case, with the pose's boundary checks
    (:func:`robot.ik.kernels.pose_fast`): the distinct FK-confirmed candidates (:func:`confirm`, the
    arm's own DH chain product, not the algebra that solved) go to the first k rows of ``q (4, 6)``
    and ``sing (4,)``. Returns ``k + 8·Σ bᵢ·8ⁱ`` with bᵢ the index in :data:`robot.branch.BRANCHES` of
    row i's labels; −1 when the pose needs the full checks or the full path (no exact candidate, or
    a joint with other than one representative inside the limits)."""
    if not pose_fast(K, T, reach):
        return -1
    qa, f, lab, sg, neq, exact, distinct = locked_pose(K, j, th_dh, th_user, T, tol)
    k = 0
    code = 0
    for i in range(4):
        if distinct[i]:
            if not take_row(q, k, qa, i, neq):
                return -1
            sing[k] = sg[i]
            b = 4 * (lab[i, 0] < 0) + 2 * (lab[i, 1] < 0) + (lab[i, 2] < 0)
            code += b << (3 + 3 * k)
            k += 1
    return -1 if k == 0 else code + k


@njit
def _locked_block(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact, start, stop):
    P, Binv, Tinv, offset, qmin, qmax, sign = unpack(K)
    Tk = np.empty((4, 4))
    R = np.empty((3, 3))
    neq = np.empty((4, 6), np.int64)
    scratch = np.empty((4, 4, 4))
    for i in range(start, stop):
        flange(Binv, T[i], Tinv, Tk)
        _locked_flange(P, j, th_dh, Tk, q[i], f[i], lab[i], sing[i], R)
        fit_limits(q[i], offset, sign, qmin, qmax, j, th_user, q[i], neq)
        for k in range(4):
            inside[i, k] = all_inside(neq, k)
        confirm(K, q[i], T[i], tol, exact[i], scratch)


@njit
def _locked_serial(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact):
    _locked_block(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact, 0, T.shape[0])


@njit(parallel=True)
def _locked_parallel(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact):
    N = T.shape[0]
    for b in prange((N + BLOCK - 1) // BLOCK):
        _locked_block(K, j, th_dh, th_user, T, tol, q, f, lab, sing, inside, exact, b * BLOCK, min(N, (b + 1) * BLOCK))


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
