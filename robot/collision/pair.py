"""The certified signed distance of one pair of convex shapes placed in the world (see :mod:`.distance`
for why and how): python-fcl's answer checked against the exact support functions, GJK on those
support functions (compiled) when the check fails, and a penetration depth as the best of a
candidate set of directions; spheres and capsules in closed form (:mod:`.segments`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import fcl
import numpy as np

from robot.core.checks import check_scalar
from robot.core.errors import InputError
from robot.core.jit import njit

from .segments import closest_points
from .shapes import Shape

__all__ = ["ClearanceOptions", "Solid", "Gjk", "gjk", "separation", "pair_distance"]

log = logging.getLogger("ftplan.collision")


@dataclass(frozen=True)
class ClearanceOptions:
    """``tol`` [m]: a distance is *certified* when proven within ``tol`` of the exact value (FCL's
    answer is refined by GJK when it is not). ``max_iter``: GJK iteration cap. ``max_axes``: cap on
    edge–edge cross products tried for a penetration depth (larger hull pairs are not certified)."""

    tol: float = 1e-9
    max_iter: int = 200
    max_axes: int = 20_000

    def __post_init__(self) -> None:
        check_scalar(self.tol, "options.tol", positive=True)
        if not isinstance(self.max_iter, int) or self.max_iter < 1:
            raise InputError(f"options.max_iter: expected a positive integer, got {self.max_iter!r}")
        if not isinstance(self.max_axes, int) or self.max_axes < 0:
            raise InputError(f"options.max_axes: expected a non-negative integer, got {self.max_axes!r}")


# --------------------------------------------------------------------------------------------
# Support functions and GJK on the exact shapes
# --------------------------------------------------------------------------------------------

_I3 = np.eye(3)
_Z = np.array([[0.0, 0.0, 1.0]])
_EMPTY = np.zeros((0, 3))


def _unit_rows(D: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    n = np.linalg.norm(D, axis=1)
    keep = n > eps
    return D[keep] / n[keep, None]


def _unique_dirs(D: np.ndarray) -> np.ndarray:
    """Unit directions up to sign, deduplicated (any non-zero length counts: tiny facets matter)."""
    D = _unit_rows(D, eps=1e-300)
    if len(D) == 0:
        return D
    k = np.argmax(np.abs(D), axis=1)
    D = D * np.sign(D[np.arange(len(D)), k])[:, None]
    _, idx = np.unique(np.round(D, 9), axis=0, return_index=True)
    return D[np.sort(idx)]


class Solid:
    """A shape placed in the world: persistent FCL object, core support function, feature axes.

    Every shape is a *core* (point, segment, box, cylinder or polytope) grown by ``radius``
    (sphere = point + r, capsule = segment + r, the others r = 0), so h(n) = h_core(n) + r |n|."""

    def __init__(self, shape: Shape, body: str):
        self.shape, self.body, self.name = shape, body, shape.name
        k = shape.kind
        self.kind = k
        self.radius = shape.radius if k in ("sphere", "capsule") else 0.0
        self.half = 0.5 * shape.length if k in ("cylinder", "capsule") else 0.0
        self.e = 0.5 * np.asarray(shape.extents) if k == "box" else np.zeros(3)
        self.V = np.asarray(shape.vertices) if k == "convex" else np.zeros((0, 3))
        self.polytope = k != "cylinder"  # core is a point, segment, box or polytope
        if k == "box":
            geom = fcl.Box(*(2.0 * self.e))
            self.faces_l, self.edges_l = _I3, _I3
        elif k == "sphere":
            geom = fcl.Sphere(shape.radius)
            self.faces_l, self.edges_l = _EMPTY, _EMPTY
        elif k == "cylinder":
            geom = fcl.Cylinder(shape.radius, shape.length)
            self.faces_l, self.edges_l = _Z, _Z
        elif k == "capsule":
            geom = fcl.Capsule(shape.radius, shape.length)
            self.faces_l, self.edges_l = _EMPTY, _Z
        else:
            F = np.asarray(shape.faces)
            flat = np.hstack([np.full((len(F), 1), 3, dtype=np.int64), F]).ravel()
            geom = fcl.Convex(np.ascontiguousarray(self.V, dtype=np.float64), len(F), flat)
            tri = self.V[F]
            self.faces_l = _unique_dirs(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]))
            edges = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
            self.edges_l = _unique_dirs(self.V[edges[:, 1]] - self.V[edges[:, 0]])
        self.code = {"box": _K_BOX, "sphere": _K_POINT, "cylinder": _K_CYL, "capsule": _K_SEG, "convex": _K_HULL}[k]
        self.p = (self.e if k == "box" else np.array([shape.radius if k == "cylinder" else 0.0, self.half, 0.0]))
        self.Vc = np.ascontiguousarray(self.V, dtype=np.float64) if k == "convex" else np.zeros((0, 3))
        # the farthest any point of the shape lies from centre() [m]: shapes farther apart than their reaches are apart
        far = (float(np.linalg.norm(self.e)) if k == "box" else math.hypot(shape.radius, self.half) if k == "cylinder"
               else float(np.linalg.norm(self.V - self.V.mean(axis=0), axis=1).max()) if k == "convex" else self.half)
        self.reach = far + self.radius
        self.geom = geom
        self.obj = fcl.CollisionObject(geom, fcl.Transform())
        self.R = np.eye(3)
        self.t = np.zeros(3)
        self.place(shape.pose)

    def place(self, T_world_shape: np.ndarray) -> None:
        """Move the shape to ``T_world_shape (4, 4)``; its FCL object follows when next asked for
        (:meth:`fcl_object`: most queries end in GJK on the support functions and never need it)."""
        self.R = np.ascontiguousarray(T_world_shape[:3, :3], dtype=np.float64)
        self.t = np.ascontiguousarray(T_world_shape[:3, 3], dtype=np.float64)
        self._moved = True

    def fcl_object(self) -> fcl.CollisionObject:
        """The persistent FCL object, at the shape's current placement."""
        if self._moved:
            self.obj.setTransform(fcl.Transform(self.R, self.t))
            self._moved = False
        return self.obj

    # support of the core, world frame: argmax_{x in core} d·x
    def support(self, d: np.ndarray) -> np.ndarray:
        return _support_nb(self.code, self.R, self.t, self.p, self.Vc, np.asarray(d, dtype=np.float64))

    # support value of the whole shape for unit world directions N (k, 3)
    def h(self, N: np.ndarray) -> np.ndarray:
        L = N @ self.R  # rows: R^T n
        k = self.kind
        if k == "sphere":
            hc = np.zeros(len(N))
        elif k == "capsule":
            hc = self.half * np.abs(L[:, 2])
        elif k == "box":
            hc = np.abs(L) @ self.e
        elif k == "cylinder":
            hc = self.half * np.abs(L[:, 2]) + self.shape.radius * np.hypot(L[:, 0], L[:, 1])
        else:
            hc = np.max(L @ self.V.T, axis=1)
        return N @ self.t + hc + self.radius

    def faces(self) -> np.ndarray:
        return self.faces_l @ self.R.T

    def edges(self) -> np.ndarray:
        return self.edges_l @ self.R.T

    def centre(self) -> np.ndarray:
        return self.t if self.kind != "convex" else self.t + self.R @ self.V.mean(axis=0)


def separation(A: Solid, B: Solid, N: np.ndarray) -> np.ndarray:
    """Separation of B from A along each unit row of N (pointing from A to B): −h_A(n) − h_B(−n)."""
    return -A.h(N) - B.h(-N)


# Kinds of cores for the compiled kernels.
_K_BOX, _K_POINT, _K_CYL, _K_SEG, _K_HULL = 0, 1, 2, 3, 4


@njit
def _dot3(a, b):
    """a·b of two 3-vectors, summed in order (no BLAS call: GJK makes many)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit
def _support_into(kind, R, t, p, V, d0, d1, d2, out):
    """Support point of a core in the world frame, argmax over the core of d·x for the direction
    ``(d0, d1, d2)``, written into ``out (3,)``. ``p`` = box half extents, or (radius, half length,
    0) for a cylinder, (0, half length, 0) for a segment."""
    l0 = R[0, 0] * d0 + R[1, 0] * d1 + R[2, 0] * d2
    l1 = R[0, 1] * d0 + R[1, 1] * d1 + R[2, 1] * d2
    l2 = R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2
    x0 = x1 = x2 = 0.0
    if kind == _K_BOX:
        x0 = p[0] if l0 >= 0.0 else -p[0]
        x1 = p[1] if l1 >= 0.0 else -p[1]
        x2 = p[2] if l2 >= 0.0 else -p[2]
    elif kind == _K_SEG:
        x2 = p[1] if l2 >= 0.0 else -p[1]
    elif kind == _K_CYL:
        rho = math.sqrt(l0 * l0 + l1 * l1)
        if rho > 1e-300:
            x0 = p[0] * l0 / rho
            x1 = p[0] * l1 / rho
        x2 = p[1] if l2 >= 0.0 else -p[1]
    elif kind == _K_HULL:
        best, j = -np.inf, 0
        for i in range(V.shape[0]):
            v = V[i, 0] * l0 + V[i, 1] * l1 + V[i, 2] * l2
            if v > best:
                best, j = v, i
        x0, x1, x2 = V[j, 0], V[j, 1], V[j, 2]
    out[0] = t[0] + (R[0, 0] * x0 + R[0, 1] * x1 + R[0, 2] * x2)
    out[1] = t[1] + (R[1, 0] * x0 + R[1, 1] * x1 + R[1, 2] * x2)
    out[2] = t[2] + (R[2, 0] * x0 + R[2, 1] * x1 + R[2, 2] * x2)


@njit
def _support_nb(kind, R, t, p, V, d):
    """:func:`_support_into` along ``d (3,)`` -> a new ``(3,)``."""
    out = np.empty(3)
    _support_into(kind, R, t, p, V, d[0], d[1], d[2], out)
    return out


@njit(inline="always")  # a call costs more than its work (it is called ~15 times a GJK iteration)
def _affine_min(W, idx, m, Q, Rt, c, mu, x, lam):
    """Minimum-norm point ``x (3,)`` of the affine hull of rows ``W[idx[:m]]`` and its barycentric
    weights ``lam[:m]``, written into the scratch arrays given (``Q (3, 3)``, ``Rt (3, 3)``, ``c``,
    ``mu`` (3,)); False when the points are affinely dependent (that face is covered by a smaller one)."""
    for i in range(m):
        lam[i] = 0.0
    i0 = idx[0]
    p0, p1, p2 = W[i0, 0], W[i0, 1], W[i0, 2]  # scalars, not row views (GJK calls this ~15 times an iteration)
    x[0], x[1], x[2] = p0, p1, p2
    if m == 1:
        lam[0] = 1.0
        return True
    for i in range(m - 1):  # d_i = sum_j Rt[i, j] q_j, j <= i
        k = idx[i + 1]
        r0, r1, r2 = W[k, 0] - p0, W[k, 1] - p1, W[k, 2] - p2
        nd = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        for j in range(i):
            cj = r0 * Q[j, 0] + r1 * Q[j, 1] + r2 * Q[j, 2]
            Rt[i, j] = cj
            r0, r1, r2 = r0 - cj * Q[j, 0], r1 - cj * Q[j, 1], r2 - cj * Q[j, 2]
        nr = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        if nr <= 1e-10 * nd or nd == 0.0:
            for k in range(m):
                lam[k] = 0.0
            return False
        Q[i, 0], Q[i, 1], Q[i, 2] = r0 / nr, r1 / nr, r2 / nr
        Rt[i, i] = nr
    for j in range(m - 1):
        c[j] = -(p0 * Q[j, 0] + p1 * Q[j, 1] + p2 * Q[j, 2])
        x[0], x[1], x[2] = x[0] + c[j] * Q[j, 0], x[1] + c[j] * Q[j, 1], x[2] + c[j] * Q[j, 2]
    for j in range(m - 2, -1, -1):  # sum_{i >= j} mu_i Rt[i, j] = c_j
        acc = c[j]
        for i in range(j + 1, m - 1):
            acc -= mu[i] * Rt[i, j]
        mu[j] = acc / Rt[j, j]
    t = 0.0
    for j in range(m - 1):
        t += mu[j]
    lam[0] = 1.0 - t
    for j in range(m - 1):
        lam[j + 1] = mu[j]
    return True


@njit
def _min_norm_nb(W, k, s):
    """Point of minimum norm in the convex hull of rows ``W[:k]`` (k ≤ 4): every face is tried, a
    face's affine minimiser counts when its weights are ≥ 0, the smallest one wins (the optimum lies
    inside some face). The point into ``s.x`` and its weights over W[:k] into ``s.lam`` (a
    :class:`_Scratch`, no allocation per call: GJK calls this every iteration); returns the keep mask."""
    best_x, best_lam, x, lam = s.best_x, s.best_lam, s.x, s.lam
    best_x[0], best_x[1], best_x[2] = W[0, 0], W[0, 1], W[0, 2]
    best_n2 = _dot3(best_x, best_x)
    best_mask = 1
    for i in range(k):
        best_lam[i] = 0.0
    best_lam[0] = 1.0
    idx = s.idx
    for m in range(1, k + 1):
        for mask in range(1, 1 << k):
            cnt = 0
            for i in range(k):
                if mask >> i & 1:
                    idx[cnt] = i
                    cnt += 1
            if cnt != m:
                continue
            if not _affine_min(W, idx, m, s.Q, s.Rt, s.c, s.mu, x, lam):
                continue
            low = lam[0]
            for i in range(1, m):
                low = min(low, lam[i])
            if low < -1e-12:
                continue
            n2 = _dot3(x, x)
            if n2 < best_n2 * (1.0 - 1e-12):
                best_x[0], best_x[1], best_x[2] = x[0], x[1], x[2]
                best_n2, best_mask = n2, mask
                for i in range(k):
                    best_lam[i] = 0.0
                t = 0.0
                for i in range(m):
                    t += max(lam[i], 0.0)
                for i in range(m):
                    best_lam[idx[i]] = max(lam[i], 0.0) / t
    return best_mask


class _Scratch(NamedTuple):
    """The arrays :func:`_min_norm_nb` works in (one set per GJK call)."""

    idx: np.ndarray
    Q: np.ndarray
    Rt: np.ndarray
    c: np.ndarray
    mu: np.ndarray
    x: np.ndarray
    lam: np.ndarray
    best_x: np.ndarray
    best_lam: np.ndarray


@njit
def _scratch():
    return _Scratch(np.zeros(4, dtype=np.int64), np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.zeros(3),
                    np.zeros(4), np.zeros(3), np.zeros(4))


@njit
def _gjk_nb(ka, Ra, ta, pa_, Va, kb, Rb, tb, pb_, Vb, n0, tol, max_iter):
    """GJK distance between two cores, warm-started along ``n0`` (from A to B).

    Returns (separated, lower, upper, n, pa, pb): ``lower`` a certified lower bound on the core
    distance (the separation along the unit ``n``, from A to B), ``upper = |pa − pb|`` a realised
    distance between core points ``pa``, ``pb``; separated = False when the cores touch or overlap."""
    W = np.zeros((4, 3))
    WA = np.zeros((4, 3))
    WB = np.zeros((4, 3))
    _support_into(ka, Ra, ta, pa_, Va, n0[0], n0[1], n0[2], WA[0])
    _support_into(kb, Rb, tb, pb_, Vb, -n0[0], -n0[1], -n0[2], WB[0])
    for e in range(3):
        W[0, e] = WA[0, e] - WB[0, e]
    a, b, w = np.empty(3), np.empty(3), np.empty(3)
    k = 1
    lam = np.zeros(4)
    lam[0] = 1.0
    v = W[0].copy()
    best_lb = -np.inf
    best_n = n0.copy()
    eps = 1e-12
    s = _scratch()
    for _ in range(max_iter):
        vn = math.sqrt(_dot3(v, v))
        if vn <= eps:
            break
        _support_into(ka, Ra, ta, pa_, Va, -v[0], -v[1], -v[2], a)
        _support_into(kb, Rb, tb, pb_, Vb, v[0], v[1], v[2], b)
        for e in range(3):
            w[e] = a[e] - b[e]
        lb = _dot3(w, v) / vn
        if lb > best_lb:
            best_lb = lb
            for e in range(3):
                best_n[e] = -v[e] / vn
        if vn - best_lb <= tol:
            break
        dup = False
        for i in range(k):
            same = True
            for e in range(3):
                if not abs(W[i, e] - w[e]) <= 1e-15 * (1.0 + abs(w[e])):
                    same = False
            if same:
                dup = True
        if dup or k == 4:
            break
        W[k], WA[k], WB[k] = w, a, b
        k += 1
        mask = _min_norm_nb(W, k, s)
        v[0], v[1], v[2] = s.best_x[0], s.best_x[1], s.best_x[2]
        lw = s.best_lam
        j = 0
        for i in range(k):
            if mask >> i & 1:
                W[j], WA[j], WB[j], lam[j] = W[i], WA[i], WB[i], lw[i]
                j += 1
        k = j
        if k == 4:  # the origin is inside a tetrahedron of A − B
            v[0], v[1], v[2] = 0.0, 0.0, 0.0
    pa = np.zeros(3)
    pb = np.zeros(3)
    for i in range(k):
        pa += lam[i] * WA[i]
        pb += lam[i] * WB[i]
    vn = math.sqrt(_dot3(v, v))
    separated = vn > eps and best_lb > 0.0
    return separated, max(best_lb, 0.0) if separated else 0.0, vn, best_n, pa, pb


@dataclass
class Gjk:
    separated: bool
    lower: float   # certified lower bound on the core distance (when separated)
    upper: float   # a realised core distance
    n: np.ndarray  # unit direction from A to B achieving ``lower``
    pa: np.ndarray  # core points
    pb: np.ndarray


def gjk(A: "Solid", B: "Solid", n0: np.ndarray, tol: float, max_iter: int) -> Gjk:
    out = _gjk_nb(A.code, A.R, A.t, A.p, A.Vc, B.code, B.R, B.t, B.p, B.Vc,
                  np.ascontiguousarray(n0, dtype=np.float64), float(tol), int(max_iter))
    return Gjk(*out)


def _perp(D: np.ndarray) -> np.ndarray:
    """A unit vector orthogonal to every row of D (rows of rank ≤ 2)."""
    if len(D) == 0:
        return np.array([1.0, 0.0, 0.0])
    _, _, vt = np.linalg.svd(np.vstack([D, np.zeros((3 - min(len(D), 2), 3))]))
    return vt[-1]


#: An overlap of cores shallower than this [m] is measured without FCL: its signed distance (libccd's
#: EPA) throws an uncaught C++ ``std::logic_error`` on some, aborting the whole process (no Python
#: exception): two boxes face to face overlapping by 1e-9 m. The answer is within this of the truth.
SHALLOW = 1e-6


def pair_distance(A: Solid, B: Solid, opt: ClearanceOptions) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, bool]:
    """Signed distance of B from A: (distance, point on A, point on B, unit normal A→B, certified)."""
    tol = opt.tol
    rr = A.radius + B.radius
    if A.kind in _ROUND and B.kind in _ROUND:  # closed form (FCL's EPA hangs on nearly concentric ones)
        return _round_distance(A, B)
    c = B.centre() - A.centre()
    near = math.sqrt(float(c @ c)) <= (1.0 + 1e-6) * (A.reach + B.reach) + SHALLOW  # else far apart: no GJK needed
    g0 = _gjk_nb(A.code, A.R, A.t, A.p, A.Vc, B.code, B.R, B.t, B.p, B.Vc, c + 1e-300, float(tol), int(opt.max_iter)) if near else None
    if g0 is not None and not g0[0]:  # the cores touch or overlap: a shallow overlap never reaches FCL (SHALLOW)
        N0 = _unit_rows(np.array([c, [1.0, 0.0, 0.0]]))[:2]
        N = np.vstack([N0, -N0])
        s = separation(A, B, N)
        i = int(np.argmax(s))
        out = _depth(A, B, opt, N0, float(s[i]), N[i], Gjk(*g0))
        if out[0] > -SHALLOW:
            return out

    req = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
    res = fcl.DistanceResult()  # fresh: a reused result keeps its old minimum
    dd = float(fcl.distance(A.fcl_object(), B.fcl_object(), req, res))
    p1, p2 = (np.asarray(p, dtype=np.float64) for p in res.nearest_points)
    N0 = _unit_rows(np.array([p2 - p1, B.centre() - A.centre(), [1.0, 0.0, 0.0]]))[:2]
    N = np.vstack([N0, -N0])
    s = separation(A, B, N)
    i = int(np.argmax(s))
    best, best_n = float(s[i]), N[i]
    upper = max(dd, math.sqrt(float((p2 - p1) @ (p2 - p1))))
    if dd >= 0.0 and upper - best <= tol:  # FCL's answer, certified by the support functions
        return best, p1, p2, best_n, True
    log.debug("fcl %s/%s vs %s/%s: fcl %.12g, certified lower bound %.12g; refining", A.body, A.name, B.body, B.name, dd, best)

    g = gjk(A, B, best_n, tol, opt.max_iter)
    if g.separated:  # the cores are apart: GJK's nearest points, the best certified lower bound
        if g.lower - rr >= best:
            best, best_n = g.lower - rr, g.n
        pa, pb = g.pa + A.radius * g.n, g.pb - B.radius * g.n
        return best, pa, pb, best_n, (g.upper - rr) - best <= tol
    return _depth(A, B, opt, N0, best, best_n, g)


def _depth(A: Solid, B: Solid, opt: ClearanceOptions, N0: np.ndarray, best: float, best_n: np.ndarray,
           g: Gjk) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, bool]:
    """:func:`pair_distance` of cores that touch or overlap, given the directions tried so far (``N0``,
    the best ``best`` [m] along ``best_n``) and GJK's answer ``g``."""
    rr = A.radius + B.radius
    if A.kind in ("sphere", "capsule") and B.kind in ("sphere", "capsule"):
        # point/segment cores: their Minkowski difference is flat, so the core distance is 0 exactly
        n = _perp(np.vstack([A.edges(), B.edges()]))
        if float(separation(A, B, -n[None])[0]) > float(separation(A, B, n[None])[0]):
            n = -n
        return -rr, g.pa + A.radius * n, g.pb - B.radius * n, n, True
    # Depth = min over directions of the overlap; for polytope cores the optimum is a face normal
    # of A − B: a face normal of A or B or a cross product of an edge of A and an edge of B.
    ea, eb = A.edges(), B.edges()
    crosses = len(ea) * len(eb) <= opt.max_axes
    parts = [A.faces(), B.faces(), _I3, A.R.T, B.R.T, N0, g.n[None], _radial(A, B), -_radial(B, A)]
    if crosses and len(ea) and len(eb):
        ca, cb = ea[:, None, :], eb[None, :, :]
        parts.append((ca[..., [1, 2, 0]] * cb[..., [2, 0, 1]] - ca[..., [2, 0, 1]] * cb[..., [1, 2, 0]]).reshape(-1, 3))
    N = _unit_rows(np.vstack(parts))
    N = np.vstack([N, -N])
    s = separation(A, B, N)
    i = int(np.argmax(s))
    if s[i] >= best:
        best, best_n = float(s[i]), N[i]
    pa = A.support(best_n) + A.radius * best_n
    pb = B.support(-best_n) - B.radius * best_n
    # a point inside a cylinder is deepest along the axis or radially: those two are complete
    point_cyl = {A.kind, B.kind} == {"sphere", "cylinder"}
    return best, pa, pb, best_n, bool(A.polytope and B.polytope and crosses or point_cyl)


_ROUND = ("sphere", "capsule")


def _round_distance(A: Solid, B: Solid) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, bool]:
    """Spheres and capsules: their cores' (points', segments') distance less the radii, exactly."""
    ends = lambda S: (S.t - S.half * S.R[:, 2], S.t + S.half * S.R[:, 2])
    d, ca, cb = closest_points(*ends(A), *ends(B))
    if d > 0.0:
        n = (cb - ca) / d
    else:  # the cores meet: any direction orthogonal to both cores is a deepest one
        n = _perp(np.vstack([A.edges(), B.edges()]))
    return d - A.radius - B.radius, ca + A.radius * n, cb - B.radius * n, n, True


def _radial(A: Solid, B: Solid) -> np.ndarray:
    """For a cylinder A: the direction from its axis towards B's centre, else nothing (0, 3)."""
    if A.kind != "cylinder":
        return _EMPTY
    c = B.centre() - A.t
    z = A.R[:, 2]
    return (c - (c @ z) * z)[None]
