"""The equations behind :mod:`robot.ik.general`: Raghavan & Roth's 14 equations of a 6R loop, their
elimination to Manocha & Canny's 12×12 quadratic matrix polynomial, and the loop's re-orderings.

A **formulation** writes the closed loop ``Rz(θ1)·D1 ⋯ Rz(θ6)·D6·T⁻¹ = I`` (``D_i = Tz(d_i)·Tx(a_i)·Rx(α_i)``)
as a 6R chain ``Rz(φ1)·C1·Rz(φ2)·C2 ⋯ C5·Rz(φ6) = W`` whose roles r = 1..6 are the joints in a cyclic
order, forwards (ψ_r = θ_j) or backwards (the loop inverted, ψ_r = −θ_j), with φ_r = ψ_r − o_r for fixed
offsets o_3, o_4, o_5 (they move the half-angle singularities φ = π away from special values). The six
orderings used keep T out of C3, C4, C5 (it sits in W, C1 or C2), so the left side ``A3·A4·A5`` and its
fit are per arm; each joint plays role 3 in exactly one of them. The C_r need not be in DH form.

With ``A_r = Rz(φ_r)·C_r``: ``A3·A4·A5 = A2⁻¹·A1⁻¹·W·Rz(−φ6)``, and columns 3 and 4 (l, p) do not involve
φ6. The 14 functions f = (p, l, p·p, p·l, p×l, (p·p)·l − 2(p·l)·p) of the left side lie in the span of
(s3, c3, 1) ⊗ (s4, c4, 1) ⊗ (s5, c5, 1), those of the right side in (s1, c1, 1) ⊗ (s2, c2, 1) (Raghavan &
Roth 1993). The coefficients are computed **exactly** (to rounding) by sampling on the grid
{0, 2π/3, 4π/3} per angle, whose 3×3 basis matrix is invertible, and checked at random points; a
misfit above :data:`FIT_TOL` raises ``RuntimeError`` (it would be a bug, not a hard arm).

Lengths are in units of the arm's scale (the caller normalizes), so every quantity is O(1).

Chains given as joint axis lines (a locked arm's healthy joints plus a turn about a tool axis) are
written in standard DH by :func:`robot.model.axes.dh_from_lines`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot.model.spatial import invert

#: The sample angles [rad] of the exact fits and the inverse of the basis matrix of rows (sin g, cos g, 1).
GRID = np.array([0.0, 2.0 * np.pi / 3.0, 4.0 * np.pi / 3.0])
BASIS_INV = np.linalg.inv(np.stack([np.sin(GRID), np.cos(GRID), np.ones(3)], axis=1))
#: (s, c, 1)·(1 + x²) in powers (1, x, x²) of the half-angle tangent x = tan(φ/2); rows s, c, 1.
HALF = np.array([[0.0, 2.0, 0.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0]])
#: The fixed offsets o_3, o_4, o_5 [rad] of roles 3..5 (arbitrary, irrational-looking).
OFFSETS = np.array([0.4132, -0.8317, 0.6273])
#: The orderings (direction, first joint 1..6) used: each joint plays role 3 once, T stays out of C3..C5.
ORDERINGS = ((1, 1), (-1, 1), (1, 6), (-1, 6), (1, 5), (-1, 2))
#: Relative singular value [-] below which Qy loses rank.
RANK_TOL = 1e-10
#: Largest relative misfit of the exact fits; above it the module raises.
FIT_TOL = 1e-10

_HALF3 = np.einsum("ak,bi,cj->abckij", HALF, HALF, HALF).reshape(27, 27)  # (s,c,1)³ -> (1,x,x²)³
_BASIS2 = np.kron(BASIS_INV, BASIS_INV)


def rz(t: np.ndarray | float) -> np.ndarray:
    """Homogeneous rotations about z, ``(...) -> (..., 4, 4)``."""
    t = np.asarray(t, dtype=np.float64)
    c, s = np.cos(t), np.sin(t)
    R = np.zeros(t.shape + (4, 4))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, -s, s, c
    R[..., 2, 2] = R[..., 3, 3] = 1.0
    return R


_RZ_NEG_GRID = rz(-GRID)


def dh_link(a: float, alpha: float, d: float) -> np.ndarray:
    """``Tz(d)·Tx(a)·Rx(α)`` ``(4, 4)``: a standard-DH link without its joint rotation."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0.0, 0.0, a], [0.0, ca, -sa, 0.0], [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])


def trig3(t3: np.ndarray, t4: np.ndarray, t5: np.ndarray) -> np.ndarray:
    """The basis (s3, c3, 1) ⊗ (s4, c4, 1) ⊗ (s5, c5, 1) at angles ``(n,)`` each -> ``(n, 27)``."""
    b = [np.stack([np.sin(t), np.cos(t), np.ones_like(t)], axis=-1) for t in (t3, t4, t5)]
    return (b[0][:, :, None, None] * b[1][:, None, :, None] * b[2][:, None, None, :]).reshape(-1, 27)


def features(u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Raghavan & Roth's 14 functions of a line direction l = ``u (..., 3)`` and point ``p (..., 3)`` -> ``(..., 14)``:
    p, l, p·p, p·l, p×l, (p·p)·l − 2(p·l)·p."""
    pp = np.sum(p * p, axis=-1)[..., None]
    pl = np.sum(p * u, axis=-1)[..., None]
    px, py, pz = p[..., 0], p[..., 1], p[..., 2]
    lx, ly, lz = u[..., 0], u[..., 1], u[..., 2]
    cross = np.stack([py * lz - pz * ly, pz * lx - px * lz, px * ly - py * lx], axis=-1)
    return np.concatenate([p, u, pp, pl, cross, pp * u - 2.0 * pl * p], axis=-1)


@dataclass(frozen=True, eq=False)
class Link:
    """A constant link of a formulation: ``pre · X · post`` with X = I, T or T⁻¹ (``mode`` 0, 1, −1)."""

    pre: np.ndarray
    mode: int
    post: np.ndarray

    def at(self, T: np.ndarray, T_inv: np.ndarray) -> np.ndarray:
        """The link ``(4, 4)`` for the pose ``T`` (and its inverse)."""
        if self.mode == 0:
            return self.pre @ self.post
        return self.pre @ (T if self.mode > 0 else T_inv) @ self.post

    def inverse(self) -> "Link":
        """``(pre·X·post)⁻¹ = post⁻¹ · X⁻¹ · pre⁻¹``."""
        return Link(invert(self.post), -self.mode, invert(self.pre))


@dataclass(frozen=True, eq=False)
class Pencil:
    """One formulation's equations for one pose.

    ``M (3, 12, 12)``: M(x) = M[0] + x·M[1] + x²·M[2] in x = tan(φ3/2), acting on the monomials
    x4^i·x5^j (index 3i + j, i ≤ 3, j ≤ 2), rows of unit norm; ``Qy_pinv (8, 14)``: pseudo-inverse of the
    right side's matrix in Y = (s1, c1, 1) ⊗ (s2, c2, 1) minus its constant; ``Pc (27, 14)``: the left side
    in :func:`trig3`'s basis minus the right side's constant; ``rank``: rank of Qy; ``C (5, 4, 4)``, ``W (4, 4)``: the chain.
    """

    M: np.ndarray
    Qy_pinv: np.ndarray
    Pc: np.ndarray
    rank: int
    C: np.ndarray
    W: np.ndarray


class Formulation:
    """One ordering of the loop of a (normalized) arm with links ``D (6, 4, 4)`` (``Tz·Tx·Rx``)."""

    def __init__(self, D: np.ndarray, direction: int, start: int) -> None:
        L = [Link(D[j], 0, np.eye(4)) for j in range(5)] + [Link(D[5], -1, np.eye(4))]
        if direction > 0:
            self.joints = np.array([(start - 1 + r) % 6 for r in range(6)])
            links = [L[j] for j in self.joints[:5]]
            self.W = L[self.joints[5]].inverse()
        else:
            self.joints = np.array([(start - 1 - r) % 6 for r in range(6)])
            links = [L[(j - 1) % 6].inverse() for j in self.joints[:5]]
            self.W = L[(self.joints[5] - 1) % 6]
        self.sign = float(direction)
        for r in (1, 2, 3):  # Rz(ψ_r) = Rz(o_r)·Rz(φ_r): Rz(o_r) joins the link before role r
            links[r] = Link(links[r].pre, links[r].mode, links[r].post @ rz(OFFSETS[r - 1]))
        if any(lk.mode for lk in links[2:]):
            raise AssertionError("a formulation's C3..C5 must not involve the pose")
        self.links = links
        self._fixed: list[np.ndarray | None] = [lk.at(np.eye(4), np.eye(4)) if lk.mode == 0 else None for lk in links]
        self._fixed_inv = [invert(c) if c is not None else None for c in self._fixed[:2]]
        C3, C4, C5 = (lk.pre @ lk.post for lk in links[2:])
        self.name = f"{'forward' if direction > 0 else 'reversed'} loop from joint {start} (joint {self.joints[2] + 1} as θ3)"
        self.P = _fit_left(C3, C4, C5)
        self.P_half = _HALF3.T @ self.P  # (27 [x3^k x4^i x5^j], 14)
        T = rz(0.3) @ dh_link(0.2, 1.1, -0.4) @ rz(-0.7) @ dh_link(-0.3, 0.5, 0.1)  # any pose
        if not right_misfit(self, T) <= FIT_TOL:
            raise RuntimeError(f"ik_general: the right side is not in Raghavan & Roth's monomial basis ({self.name})")

    def chain(self, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(C (5, 4, 4), W (4, 4))`` for the normalized pose ``T``."""
        Ti = invert(T)
        C = np.stack([c if c is not None else lk.at(T, Ti) for c, lk in zip(self._fixed, self.links)])
        return C, self.W.at(T, Ti)

    def to_theta(self, phi: np.ndarray) -> np.ndarray:
        """Role angles ``φ (k, 6)`` -> the arm's joint angles ``θ (k, 6)`` [rad] (not wrapped)."""
        psi = phi.copy()
        psi[:, 2:5] += OFFSETS
        theta = np.empty_like(psi)
        theta[:, self.joints] = self.sign * psi
        return theta

    def pencil(self, T: np.ndarray) -> Pencil:
        """The equations for the normalized pose ``T (4, 4)``."""
        C, W = self.chain(T)
        Ci = [ci if ci is not None else invert(c) for ci, c in zip(self._fixed_inv, C[:2])]
        Rc = _fit_right(Ci[0], Ci[1], W)  # (9, 14), the last row the constant
        U, s, Vt = np.linalg.svd(Rc[:8].T)
        rank = int(np.sum(s > RANK_TOL * s[0]))
        N = U[:, rank:].T
        E = self.P_half @ N.T  # (27, 6+): the constant (1·1·1 in (s,c,1)³) maps to (1, 0, 1)³ in powers
        E -= np.outer(_HALF3[26], N @ Rc[8])
        if E.shape[1] > 6:  # Qy rank-deficient: more than 6 equations; a fixed generic combination of them
            E = E @ np.linalg.qr(np.random.default_rng(7).standard_normal((E.shape[1], 6)))[0]
        Pc = self.P.copy()
        Pc[26] -= Rc[8]
        pinv = (Vt[:rank].T / s[:rank]) @ U[:, :rank].T
        return Pencil(_matrix_polynomial(E.reshape(3, 3, 3, 6)), pinv, Pc, rank, C, W)


def formulations(D: np.ndarray) -> list[Formulation]:
    """The six orderings (:data:`ORDERINGS`) of the normalized arm with links ``D (6, 4, 4)``."""
    return [Formulation(D, d, s) for d, s in ORDERINGS]


def _fit_left(C3: np.ndarray, C4: np.ndarray, C5: np.ndarray) -> np.ndarray:
    """Coefficients ``(27, 14)`` of the left side in :func:`trig3`'s basis, exact, checked at random points."""
    g = np.meshgrid(GRID, GRID, GRID, indexing="ij")
    K = rz(g[0]) @ C3 @ rz(g[1]) @ C4 @ rz(g[2]) @ C5
    F = features(K[..., :3, 2], K[..., :3, 3])
    P = np.einsum("ax,by,cz,xyzk->abck", BASIS_INV, BASIS_INV, BASIS_INV, F).reshape(27, 14)
    t = np.random.default_rng(1).uniform(-np.pi, np.pi, (3, 8))
    K = rz(t[0]) @ C3 @ rz(t[1]) @ C4 @ rz(t[2]) @ C5
    f = features(K[..., :3, 2], K[..., :3, 3])
    err = float(np.abs(f - trig3(*t) @ P).max())
    if not err <= FIT_TOL * (1.0 + float(np.abs(f).max())):
        raise RuntimeError(f"ik_general: the left side is not in Raghavan & Roth's monomial basis (misfit {err:.3g})")
    return P


def _fit_right(C1_inv: np.ndarray, C2_inv: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Coefficients ``(9, 14)`` [(a1, a2) row-major, (s, c, 1)²] of the right side ``A2⁻¹·A1⁻¹·W·(e3, e4)``."""
    V = C1_inv @ (_RZ_NEG_GRID @ W[:, 2:4])  # (3, 4, 2), per φ1
    R = (C2_inv @ _RZ_NEG_GRID)[None] @ V[:, None]  # (3, 3, 4, 2) [φ1, φ2]
    return _BASIS2 @ features(R[..., :3, 0], R[..., :3, 1]).reshape(9, 14)


def right_misfit(form: Formulation, T: np.ndarray) -> float:
    """Relative misfit of the right side's fit at random (φ1, φ2) for the pose ``T`` (rounding level expected;
    checked once per formulation at construction)."""
    C, W = form.chain(T)
    Rc = _fit_right(invert(C[0]), invert(C[1]), W)
    t = np.random.default_rng(2).uniform(-np.pi, np.pi, (2, 8))
    R = invert(C[1]) @ rz(-t[1]) @ invert(C[0]) @ rz(-t[0]) @ W
    f = features(R[..., :3, 2], R[..., :3, 3])
    b = trig3(t[0], t[1], np.zeros(8)).reshape(8, 9, 3)[:, :, 2]  # (s1, c1, 1) ⊗ (s2, c2, 1) · 1
    return float(np.abs(f - b @ Rc).max() / (1.0 + np.abs(f).max()))


def _matrix_polynomial(E: np.ndarray) -> np.ndarray:
    """6 equations ``E (3, 3, 3, 6)`` [x3 power, x4 power, x5 power, eq] -> ``M (3, 12, 12)`` on the monomials
    x4^i·x5^j: the equations and x4 times them, rows scaled to unit norm."""
    M = np.zeros((3, 12, 12))
    for i in range(3):
        blk = np.swapaxes(E[:, i], 1, 2)  # (3, 6 eq, 3 j)
        M[:, :6, 3 * i:3 * i + 3] = blk
        M[:, 6:, 3 * i + 3:3 * i + 6] = blk
    norm = np.sqrt(np.einsum("krc,krc->r", M, M))
    return M / np.where(norm > 0.0, norm, 1.0)[None, :, None]
