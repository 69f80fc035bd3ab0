"""The grasp stage's NLP (casadi ``sqpmethod``) and the clearance surrogate inside it.

Decision x = [γ, s, t1, t2, q_free (5)]; parameters p = [T0 (16, column-major), θ, w (6), cap,
min_clearance, tilt², q_ref free (5)] (see :mod:`planner.stages.grasp` for the objective and the
constraints).

With a surrogate, the clearance's first and second derivatives are not left to casadi's automatic
differentiation (which differentiates the whole soft-min graph — planes × points exponentials — once
per direction: 9 directions for the Hessian, 0.9 M instructions for the capture scene): the
surrogate is a function of the tool pose ``[R | t]`` only, and linear in it before the soft maxima,
so its gradient and Hessian with respect to those 12 numbers are written in closed form
(:func:`_surrogate_derivatives`) and chained through the forward kinematics. Same mathematics, a
fifth of the instructions; the solver gets them as its ``jac_fg`` and ``hess_lag``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from planner.core.solvers import content_key
from planner.core.symbolic import fk_frames_sx, rot_sx
from robot import Arm
from robot.model.spatial import AXES

#: sqpmethod's options (quiet, exact Hessian, qrqp).
_OPTS: dict[str, Any] = {
    "qpsol": "qrqp", "qpsol_options": {"print_iter": False, "print_header": False, "error_on_fail": False},
    "print_header": False, "print_iteration": False, "print_status": False, "print_time": False,
    "error_on_fail": False, "max_iter": 60, "tol_pr": 1e-11, "tol_du": 1e-9}


@dataclass(frozen=True, eq=False)
class ClearanceSurrogate:
    """Smooth stand-in for the gripper–target clearance inside the NLP.

    ``points (n, 3)``: gripper surface samples in the tool frame [m]. ``planes (m, 4)``: the target's
    convex pieces as outward half-spaces ``n·x ≤ b`` in the world frame, rows ``(n, b)`` with unit n;
    ``piece (m,)`` says which piece each plane bounds. Signed distance of a point to a piece is
    approximated by the largest plane distance (exact inside, a lower bound outside); soft max over
    planes and soft min over points and pieces with sharpness ``beta`` [1/m]. ``mask (m, n)`` bool:
    the planes counted in each point's distance to their piece (None: all); a (piece, point) pair
    with none is left out of the soft min (:func:`planner.stages.grasp_prune.pruned` leaves out what
    cannot matter over an envelope).
    """

    points: np.ndarray
    planes: np.ndarray
    piece: np.ndarray
    beta: float = 300.0
    mask: np.ndarray | None = None

    def key(self) -> tuple[Any, ...]:
        """What the NLP built with this surrogate depends on (its numbers, bit for bit): two
        surrogates with the same key give the same solver, any difference a new one."""
        base = content_key(self.points, self.planes, self.piece, [self.beta])
        return base if self.mask is None else (*base, ("mask", *content_key(self.mask)))

    def counted(self) -> tuple[int, int]:
        """How many (piece, point) pairs the soft min counts, and (plane, point) terms its soft maxima."""
        n, pieces = len(self.points), np.unique(self.piece)
        if self.mask is None:
            return len(pieces) * n, len(self.planes) * n
        return sum(int(self.mask[self.piece == pc].any(axis=0).sum()) for pc in pieces), int(self.mask.sum())

    def expression(self, T_tool):
        """Soft clearance [m] as a casadi expression of a symbolic (4, 4) tool pose."""
        return self._parts(T_tool)[0]

    def blocks(self) -> list[tuple[np.ndarray, list[int] | None]]:
        """The soft maxima's blocks: (plane rows, point indices or None: all n) — per piece, the
        points whose counted planes are the same (one block of every point without a mask)."""
        out: list[tuple[np.ndarray, list[int] | None]] = []
        for pc in np.unique(self.piece):
            rows = np.flatnonzero(self.piece == pc)
            if self.mask is None or self.mask[rows].all():
                out.append((rows, None))
                continue
            cols = self.mask[rows]  # planes of the piece × n
            patterns: dict[bytes, list[int]] = {}
            for k in np.flatnonzero(cols.any(axis=0)):
                patterns.setdefault(cols[:, k].tobytes(), []).append(int(k))
            out.extend((rows[cols[:, idx[0]]], idx) for idx in patterns.values())
        return out

    def _parts(self, T_tool):
        """(clearance, per block (normals (m, 3), π (m × k), the block's k point indices or None:
        all n), soft-min weights σ (column, the blocks' pairs in turn)) of the soft clearance at a
        symbolic (4, 4) tool pose."""
        n = len(self.points)
        X = T_tool[:3, :3] @ ca.DM(self.points.T) + ca.repmat(T_tool[:3, 3], 1, n)  # 3 × n
        per_block, parts = [], []
        for rows, idx in self.blocks():
            Xk = X if idx is None else X[:, idx]
            P = self.planes[rows]
            D = ca.DM(P[:, :3]) @ Xk - ca.repmat(ca.DM(P[:, 3]), 1, Xk.shape[1])  # planes × k
            y, pi = _softmax_cols(D, self.beta)  # 1 × k, planes × k
            per_block.append(y)
            parts.append((P[:, :3], pi, idx))
        z, sigma = _softmax_cols(-ca.horzcat(*per_block).T, self.beta)
        return -z, parts, sigma


def _softmax_cols(D, beta):
    """Column-wise smooth maximum (log-sum-exp, shifted for stability) of a casadi matrix -> (1 × cols,
    the soft-max weights, same shape as ``D``: each column sums to 1)."""
    m = ca.mmax(D)
    E = ca.exp(beta * (D - m))
    S = ca.sum1(E)
    return m + ca.log(S) / beta, E / ca.repmat(S, D.shape[0], 1)


#: The 6 (a ≤ b) index pairs of a symmetric 3 × 3 and the 10 of a symmetric 4 × 4.
_SYM3 = [(a, b) for a in range(3) for b in range(a, 3)]
_SYM4 = [(c, d) for c in range(4) for d in range(c, 4)]


def _surrogate_derivatives(sur: ClearanceSurrogate, Tv):
    """(c, ∇c (12,), ∇²c (12, 12)) of the soft clearance with respect to ``Tv``, the tool pose's
    ``[R | t]`` (3 × 4) column-major, in closed form. With D_ki = n_i·(R p_k + t) − b_i (linear in
    Tv: ∂D_ki/∂[R|t] = n_i p̄_kᵀ, p̄ = [p; 1]), π the soft-max weights over each piece's planes, σ the
    soft-min weights over (point, piece) pairs and ω = σ·π:

        ∂c/∂D = ω,   ∂²c/∂D² = β (diag ω − 2 Σ_K σ_K π_K π_Kᵀ + ω ωᵀ)

    so ∂c/∂[R|t] = Σ ω n p̄ᵀ and ∂²c = β (Σ ω (n nᵀ)⊗(p̄ p̄ᵀ) − 2 Σ_K σ_K (μ_K μ_Kᵀ)⊗(p̄ p̄ᵀ) + vec∇ vec∇ᵀ),
    μ_K = Σ_i π_Ki n_i (the pair's weighted normal)."""
    T = ca.vertcat(ca.reshape(Tv, 3, 4), ca.DM([[0, 0, 0, 1]]))
    c, parts, sigma = sur._parts(T)
    n = len(sur.points)
    pbar = np.c_[sur.points, np.ones(n)]  # n × 4
    PP = ca.DM(np.stack([pbar[:, c_] * pbar[:, d] for c_, d in _SYM4], axis=1))  # n × 10
    W = ca.SX.zeros(3, n)  # Σ_i ω_ki n_i per point: the ω-weighted normals
    NNw = ca.SX.zeros(6, n)  # Σ_i ω_ki n_i n_iᵀ per point (the 6 entries of a symmetric 3 × 3)
    S2 = ca.SX.zeros(6, n)  # Σ over pieces of σ μ μᵀ per point
    at = 0
    for N, pi, idx in parts:
        k = pi.shape[1]
        sg = ca.reshape(sigma[at:at + k], 1, k)  # σ is a column: this block's pairs as a row
        at += k
        mu = ca.DM(N.T) @ pi  # 3 × k
        NN = ca.DM(np.stack([N[:, a] * N[:, b] for a, b in _SYM3], axis=0))  # 6 × m
        terms = (mu * ca.repmat(sg, 3, 1), (NN @ pi) * ca.repmat(sg, 6, 1),
                 ca.vertcat(*[mu[a, :] * mu[b, :] for a, b in _SYM3]) * ca.repmat(sg, 6, 1))
        if idx is None:  # every point
            W, NNw, S2 = W + terms[0], NNw + terms[1], S2 + terms[2]
        else:  # its points' columns
            W[:, idx], NNw[:, idx], S2[:, idx] = W[:, idx] + terms[0], NNw[:, idx] + terms[1], S2[:, idx] + terms[2]
    G = W @ ca.DM(pbar)  # 3 × 4
    Q = (NNw - 2 * S2) @ PP  # 6 × 10
    g = ca.reshape(G, 12, 1)
    H = ca.SX.zeros(12, 12)
    for u, (a, b) in enumerate(_SYM3):
        for v, (c_, d) in enumerate(_SYM4):
            e = sur.beta * Q[u, v]
            for i, j in {(a + 3 * c_, b + 3 * d), (b + 3 * c_, a + 3 * d), (a + 3 * d, b + 3 * c_), (b + 3 * d, a + 3 * c_)}:
                H[i, j] = e
    H += sur.beta * (g @ g.T)
    return c, g, H


def _det_spd(A):
    """det of a symmetric (n, n) casadi matrix by symmetric Gaussian elimination (no pivoting: J^T J
    is positive semi-definite; past a non-positive pivot the quotients are 0): n³/6 products where
    casadi's cofactor expansion takes n!·n, and its Hessian in the joints a third of the
    instructions (8 k instead of 21 k for n = 5)."""
    n = A.shape[0]
    L = [[A[i, k] for k in range(i + 1)] for i in range(n)]  # the lower triangle, eliminated in place
    det = 1
    for k in range(n):
        det = det * L[k][k]
        for i in range(k + 1, n):
            # a zero pivot (an exact singularity: det is 0 from here on) must not spread 0/0 into the
            # rest; the guard leaves every other value bit for bit as the plain quotient
            r = ca.if_else(L[k][k] > 0, L[i][k] / L[k][k], 0)
            for c in range(k + 1, i + 1):
                L[i][c] = L[i][c] - r * L[c][k]
    return det


def grasp_nlp(arm: Arm, joint: int, axis: str, surrogate: ClearanceSurrogate | None,
              manipulability: bool = True) -> Any:
    """The parametric grasp NLP solver for (arm, joint, axis, geometry) (kept in a
    :class:`planner.SolverCache` by :func:`planner.stages.grasp.choose_grasp`). ``manipulability``
    False: built without the manipulability term, for a weight w_m of 0 — the same numbers (the term
    is −0·m with m finite, so every value and derivative it adds is an exact zero) without the most
    expensive part of the Hessian (det(JᵀJ)'s, 8 k of the 9 k instructions with no surrogate)."""
    k = AXES[axis]
    j = joint - 1
    x = ca.SX.sym("x", 9)
    gam, s, t1, t2 = x[0], x[1], x[2], x[3]
    qf = x[4:]
    T0s = ca.SX.sym("T0", 16)
    T0 = ca.reshape(T0s, 4, 4)
    theta = ca.SX.sym("theta")
    w = ca.SX.sym("w", 6)
    cap, cmin, tilt2 = ca.SX.sym("cap"), ca.SX.sym("cmin"), ca.SX.sym("tilt2")
    qref = ca.SX.sym("qref", 5)
    q = ca.vertcat(*[theta if i == j else qf[i if i < j else i - 1] for i in range(6)])
    F = fk_frames_sx(arm, q)
    Ttool = F[6] @ ca.SX(arm.tool)
    Tr = ca.SX.eye(4)
    Tr[k, 3] = s
    u, v = (k + 1) % 3, (k + 2) % 3
    Tenv = T0 @ Tr @ rot_sx(u, t1) @ rot_sx(v, t2) @ rot_sx(k, gam)
    dp = Ttool[:3, 3] - Tenv[:3, 3]
    Rr = Tenv[:3, :3].T @ Ttool[:3, :3]
    dr = 0.5 * ca.vertcat(Rr[2, 1] - Rr[1, 2], Rr[0, 2] - Rr[2, 0], Rr[1, 0] - Rr[0, 1])
    cols = []  # geometric Jacobian of the tool point without the locked column -> manipulability
    for i in range(6):
        if i != j:
            z, o = F[i][:3, 2], F[i][:3, 3]
            cols.append(ca.vertcat(ca.cross(z, Ttool[:3, 3] - o), z))
    J = ca.horzcat(*cols)
    manip = ca.sqrt(ca.fmax(_det_spd(J.T @ J), 1e-30)) if manipulability else 0
    p = ca.vertcat(T0s, theta, w, cap, cmin, tilt2, qref)

    def fg(clear, reward):
        f = (w[0] * gam**2 + w[1] * s**2 + w[2] * (t1**2 + t2**2) - w[3] * manip - w[4] * reward
             + w[5] * ca.sumsqr(qf - qref))
        return f, ca.vertcat(dp, dr, t1**2 + t2**2 - tilt2, clear - cmin)

    if surrogate is None:
        f, g = fg(ca.SX(1.0), ca.SX(0.0))
        return ca.nlpsol("grasp", "sqpmethod", {"x": x, "p": p, "f": f, "g": g}, _OPTS)
    beta = surrogate.beta

    def reward_of(clear):
        return -ca.log(ca.exp(-beta * clear) + ca.exp(-beta * cap)) / beta

    clear = surrogate.expression(Ttool)
    f, g = fg(clear, reward_of(clear))
    derivatives = _derivatives(surrogate, x, p, Ttool, fg, reward_of)
    return ca.nlpsol("grasp", "sqpmethod", {"x": x, "p": p, "f": f, "g": g}, {**_OPTS, **derivatives})


def _derivatives(sur: ClearanceSurrogate, x, p, Ttool, fg, reward_of) -> dict[str, Any]:
    """``jac_fg`` and ``hess_lag`` for sqpmethod: the clearance c(x) = C(Tv(x)) chained by hand —
    the rest of the problem (its f and g with c a free symbol ``cs``) differentiated by casadi."""
    Tv = ca.reshape(Ttool[:3, :4], 12, 1)
    Ts = ca.SX.sym("Tv", 12)
    C = ca.Function("clearance", [Ts], list(_surrogate_derivatives(sur, Ts)))
    c, gT, HT = C(Tv)
    JT = ca.jacobian(Tv, x)  # 12 × 9, of the forward kinematics only
    gs = ca.SX.sym("gT", 12)
    H2 = ca.substitute(ca.hessian(ca.dot(gs, Tv), x)[0], gs, gT)
    dc = JT.T @ gT  # ∇c (9,)
    d2c = JT.T @ HT @ JT + H2  # ∇²c (9, 9)
    cs = ca.SX.sym("cs")
    fb, gb = fg(cs, reward_of(cs))
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", gb.shape[0])
    z = ca.vertcat(x, cs)
    Lb = lam_f * fb + ca.dot(lam_g, gb)
    Hz = ca.hessian(Lb, z)[0]
    dL_dc = ca.jacobian(Lb, cs)
    Hx = Hz[:9, :9] + Hz[:9, 9] @ dc.T + dc @ Hz[9, :9] + Hz[9, 9] * (dc @ dc.T) + dL_dc * d2c
    Hx = ca.substitute(Hx, cs, c)
    f = ca.substitute(fb, cs, c)
    gv = ca.substitute(gb, cs, c)
    grad_f = ca.substitute(ca.gradient(fb, x) + ca.jacobian(fb, cs) * dc, cs, c)
    jac_g = ca.substitute(ca.jacobian(gb, x) + ca.jacobian(gb, cs) @ dc.T, cs, c)
    jac_fg = ca.Function("nlp_jac_fg", [x, p], [f, grad_f, gv, jac_g],
                         ["x", "p"], ["f", "grad_f_x", "g", "jac_g_x"])
    hess = ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [Hx], ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    return {"jac_fg": jac_fg, "hess_lag": hess}
