"""Compiled (numba) building blocks shared by the IK kernels: the DH chain product and the pose
error of one joint vector (the kernels' own FK check), the flange frame, the packed constants and
the placement of joint angles inside their limits. Scalar code, one pose at a time; the callers
loop over poses (serially, or in parallel from :data:`PARALLEL_MIN` poses)."""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit
from robot.model.family import PI, TWO_PI

INV_TWO_PI = 1.0 / TWO_PI
#: Slack (rad) when testing a joint angle against its limits.
LIMIT_TOL = 1e-12
#: Batches at least this large run on every core (below it, thread start-up costs more than it saves).
PARALLEL_MIN = 4096


@njit(inline="always")
def _mul_link(F, a, ca, sa, d, th, out):
    """out = F · A(θ) for the standard-DH link (a, α, d): F, out (4, 4) (may not alias)."""
    ct, st = np.cos(th), np.sin(th)
    for i in range(4):
        f0, f1, f2, f3 = F[i, 0], F[i, 1], F[i, 2], F[i, 3]
        out[i, 0] = f0 * ct + f1 * st
        out[i, 1] = -f0 * st * ca + f1 * ct * ca + f2 * sa
        out[i, 2] = f0 * st * sa - f1 * ct * sa + f2 * ca
        out[i, 3] = f0 * a * ct + f1 * a * st + f2 * d + f3


@njit
def _tool_row(P, base, tool, q, X, Y, out):
    """``base · A1 ⋯ A6 · tool`` of one joint vector into ``out (4, 4)``; X, Y are (4, 4) scratch."""
    X[:] = base
    for i in range(6):
        _mul_link(X, P[i, 0], np.cos(P[i, 1]), np.sin(P[i, 1]), P[i, 2], q[i] * P[i, 4] + P[i, 3], Y)
        X[:] = Y
    for r in range(4):
        for c in range(4):
            out[r, c] = X[r, 0] * tool[0, c] + X[r, 1] * tool[1, c] + X[r, 2] * tool[2, c] + X[r, 3] * tool[3, c]


@njit
def _pose_error_row(A, B, dp, dr, m):
    """Position [m] and rotation-angle [rad] errors of transforms ``A[m], B[m]`` into dp[m], dr[m].

    With R = A_Rᵀ B_R, sin θ is half the norm of R's skew part and cos θ = (tr R − 1)/2: atan2 of
    the two keeps small angles exact (acos of the trace alone loses half the digits).
    """
    dx, dy, dz = A[m, 0, 3] - B[m, 0, 3], A[m, 1, 3] - B[m, 1, 3], A[m, 2, 3] - B[m, 2, 3]
    dp[m] = np.sqrt(dx * dx + dy * dy + dz * dz)
    tr = 0.0
    for i in range(3):
        tr += A[m, 0, i] * B[m, 0, i] + A[m, 1, i] * B[m, 1, i] + A[m, 2, i] * B[m, 2, i]
    v = np.zeros(3)
    for k in range(3):
        i, j = (k + 1) % 3, (k + 2) % 3  # v_k = R[j, i] − R[i, j]
        v[k] = (A[m, 0, j] * B[m, 0, i] + A[m, 1, j] * B[m, 1, i] + A[m, 2, j] * B[m, 2, i]
                - A[m, 0, i] * B[m, 0, j] - A[m, 1, i] * B[m, 1, j] - A[m, 2, i] * B[m, 2, j])
    dr[m] = np.arctan2(0.5 * np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 0.5 * (tr - 1.0))


@njit
def unpack(K):
    """``(P, base⁻¹, tool⁻¹, offset, q_min, q_max, direction)`` of the kernel model (see
    :func:`robot.model.family.pack_constants`)."""
    return (K[0:10], K[10:26].reshape((4, 4)), K[26:42].reshape((4, 4)), K[42:48], K[48:54], K[54:60],
            K[122:128])


@njit
def _unpack_fk(K):
    """The arm's own DH table ``(6, 5)``, base and tool ``(4, 4)`` for the FK check."""
    return K[60:90].reshape((6, 5)), K[90:106].reshape((4, 4)), K[106:122].reshape((4, 4))


@njit
def confirm(K, q, T, tol, exact, scratch):
    """``exact[k]``: FK of ``q[k]`` (the arm's own DH chain product, not the IK algebra) is within ``tol``
    (m and rad) of ``T``. ``scratch (4, 4, 4)``. The same arithmetic as :func:`fk_error`, bit for bit,
    with the links' cos α, sin α formed once for all rows and no allocation per row."""
    Pdh, base, tool = _unpack_fk(K)
    ca = np.empty(6)
    sa = np.empty(6)
    for i in range(6):
        ca[i], sa[i] = np.cos(Pdh[i, 1]), np.sin(Pdh[i, 1])
    X, Y, F = scratch[0], scratch[1], scratch[2]
    for k in range(q.shape[0]):
        X[:] = base
        for i in range(6):
            _mul_link(X, Pdh[i, 0], ca[i], sa[i], Pdh[i, 2], q[k, i] * Pdh[i, 4] + Pdh[i, 3], Y)
            X[:] = Y
        for r in range(4):
            for c in range(4):
                F[r, c] = X[r, 0] * tool[0, c] + X[r, 1] * tool[1, c] + X[r, 2] * tool[2, c] + X[r, 3] * tool[3, c]
        dp, dr = _pose_error_one(F, T)
        exact[k] = dp <= tol and dr <= tol


@njit
def _pose_error_one(A, B):
    """:func:`_pose_error_row` of two transforms ``(4, 4)``, returned, bit for bit."""
    dx, dy, dz = A[0, 3] - B[0, 3], A[1, 3] - B[1, 3], A[2, 3] - B[2, 3]
    dp = np.sqrt(dx * dx + dy * dy + dz * dz)
    tr = 0.0
    for i in range(3):
        tr += A[0, i] * B[0, i] + A[1, i] * B[1, i] + A[2, i] * B[2, i]
    v0 = A[0, 2] * B[0, 1] + A[1, 2] * B[1, 1] + A[2, 2] * B[2, 1] - A[0, 1] * B[0, 2] - A[1, 1] * B[1, 2] - A[2, 1] * B[2, 2]
    v1 = A[0, 0] * B[0, 2] + A[1, 0] * B[1, 2] + A[2, 0] * B[2, 2] - A[0, 2] * B[0, 0] - A[1, 2] * B[1, 0] - A[2, 2] * B[2, 0]
    v2 = A[0, 1] * B[0, 0] + A[1, 1] * B[1, 0] + A[2, 1] * B[2, 0] - A[0, 0] * B[0, 1] - A[1, 0] * B[1, 1] - A[2, 0] * B[2, 1]
    return dp, np.arctan2(0.5 * np.sqrt(v0 * v0 + v1 * v1 + v2 * v2), 0.5 * (tr - 1.0))


@njit
def locked_manipulability(K, q, j):
    """The locked arm's manipulability at ``q (6,)`` with joint ``j`` (0-based) locked: sqrt(det(Jᵀ J))
    of the tool point's geometric Jacobian (world frame, rows [v; ω]) without column j, as |det R| of
    its QR factors — what :meth:`robot.model.kinematics.Kinematics.manipulability` computes, to rounding."""
    Pdh, base, tool = _unpack_fk(K)
    F = base.copy()
    Y = np.empty((4, 4))
    z = np.empty((6, 3))
    o = np.empty((6, 3))
    for i in range(6):
        for r in range(3):
            z[i, r] = F[r, 2] * Pdh[i, 4]
            o[i, r] = F[r, 3]
        _mul_link(F, Pdh[i, 0], np.cos(Pdh[i, 1]), np.sin(Pdh[i, 1]), Pdh[i, 2], q[i] * Pdh[i, 4] + Pdh[i, 3], Y)
        F[:] = Y
    p = np.empty(3)
    for r in range(3):
        p[r] = F[r, 0] * tool[0, 3] + F[r, 1] * tool[1, 3] + F[r, 2] * tool[2, 3] + F[r, 3]
    J = np.empty((6, 5))
    c = 0
    for i in range(6):
        if i == j:
            continue
        rx, ry, rz = p[0] - o[i, 0], p[1] - o[i, 1], p[2] - o[i, 2]
        J[0, c] = z[i, 1] * rz - z[i, 2] * ry
        J[1, c] = z[i, 2] * rx - z[i, 0] * rz
        J[2, c] = z[i, 0] * ry - z[i, 1] * rx
        J[3, c], J[4, c], J[5, c] = z[i, 0], z[i, 1], z[i, 2]
        c += 1
    R = np.linalg.qr(J)[1]  # |det R| = sqrt(det(Jᵀ J)), to rounding times J's condition
    m = 1.0
    for i in range(5):
        m *= abs(R[i, i])
    return m


@njit
def fk_error(K, q, T, scratch):
    """Position [m] and rotation-angle [rad] errors of the FK of one joint vector ``q (6,)`` (the DH
    chain product) against ``T (4, 4)``; ``scratch (4, 4, 4)``."""
    Pdh, base, tool = _unpack_fk(K)
    dp = np.empty(1)
    dr = np.empty(1)
    _tool_row(Pdh, base, tool, q, scratch[0], scratch[1], scratch[2])
    scratch[3] = T
    _pose_error_row(scratch[2:3], scratch[3:4], dp, dr, 0)
    return dp[0], dr[0]


@njit
def flange(Binv, T, Tinv, Tk):
    """Tk = Binv · T · Tinv for 4×4 rigid transforms (row by row: no allocation, each sum in the same order)."""
    for i in range(4):
        t0 = Binv[i, 0] * T[0, 0] + Binv[i, 1] * T[1, 0] + Binv[i, 2] * T[2, 0] + Binv[i, 3] * T[3, 0]
        t1 = Binv[i, 0] * T[0, 1] + Binv[i, 1] * T[1, 1] + Binv[i, 2] * T[2, 1] + Binv[i, 3] * T[3, 1]
        t2 = Binv[i, 0] * T[0, 2] + Binv[i, 1] * T[1, 2] + Binv[i, 2] * T[2, 2] + Binv[i, 3] * T[3, 2]
        t3 = Binv[i, 0] * T[0, 3] + Binv[i, 1] * T[1, 3] + Binv[i, 2] * T[2, 3] + Binv[i, 3] * T[3, 3]
        for j in range(4):
            Tk[i, j] = t0 * Tinv[0, j] + t1 * Tinv[1, j] + t2 * Tinv[2, j] + t3 * Tinv[3, j]


@njit
def fit_limits(q, offset, sign, qmin, qmax, keep, keep_value, out, neq):
    """User angles from DH angles ``q (k, 6)``: ``(θ − offset) · sign``, pick the representative inside the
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
            v = (q[i, j] - offset[j]) * sign[j]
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


@njit
def pose_fast(K, T, reach):
    """Whether the tool pose ``T (4, 4)`` passes :func:`robot.core.checks.check_one_pose` and lies within
    the arm's ``reach`` [m] (:meth:`robot.model.kinematics.Kinematics.beyond_reach`) by a clear margin:
    finite entries, last row [0, 0, 0, 1], rotation orthonormal with det 1 each within half of
    :data:`robot.core.checks.ORTHONORMAL_TOL`, the position 1e-9 inside the reach. False sends the
    caller to those checks themselves (which raise, or answer a pose beyond the reach): a single-pose
    IK's boundary checks in one compiled call, deciding exactly as they do."""
    if not transform_fast(T):
        return False
    x, y, z = T[0, 3] - K[93], T[1, 3] - K[97], T[2, 3] - K[101]  # the base's position (K[90:106] is the base)
    return math.sqrt(x * x + y * y + z * z) <= reach * (1.0 - 1e-9)


@njit
def take_row(q, k, qa, i, neq):
    """Copy row i of the solved angles ``qa`` into row k of ``q`` when each joint has exactly one
    representative inside the limits (``neq[i] == 1``); False (``q[k]`` partly written) sends a
    fast path to the full one."""
    for j in range(q.shape[1]):
        if neq[i, j] != 1:
            return False
        q[k, j] = qa[i, j]
    return True


@njit
def transform_fast(T):
    """Whether ``T (4, 4)`` passes :func:`robot.core.checks.check_transform` by a clear margin: finite, last
    row [0, 0, 0, 1] and the rotation orthonormal with det 1, each within half its tolerance (1e-6)."""
    half = 0.5e-6
    s = 0.0
    for i in range(4):
        for j in range(4):
            s += T[i, j]
    if not math.isfinite(s):
        return False
    if abs(T[3, 0]) > half or abs(T[3, 1]) > half or abs(T[3, 2]) > half or abs(T[3, 3] - 1.0) > half:
        return False
    for a in range(3):
        for b in range(a, 3):
            dot = T[0, a] * T[0, b] + T[1, a] * T[1, b] + T[2, a] * T[2, b]
            if abs(dot - (1.0 if a == b else 0.0)) > half:
                return False
    det = (T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1]) - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
           + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0]))
    return abs(det - 1.0) <= half


@njit
def transforms_fast(T):
    """:func:`transform_fast` of every pose of ``T (N, 4, 4)``: a batch's boundary check in one compiled loop
    (False sends the caller to :func:`robot.core.checks.check_pose_batch`, which decides and says why)."""
    for i in range(T.shape[0]):
        if not transform_fast(T[i]):
            return False
    return True
