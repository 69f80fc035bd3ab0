"""Whole-arm clearance: every link and the gripper against the world and against each other.

:class:`ArmScene` holds the arm's bodies (:class:`robot.bodies.ArmBodies`) and the world's
(:class:`robot.collision.shapes.Body`, shape poses in the world frame: the target and the obstacles) as
persistent FCL objects, and the pairs that count: every (arm body, world body) pair and every pair
of arm bodies (self-collision), less the allowed ones (adjacent links, pairs the caller names) and
the target's excluded shapes (the grasped feature).

:meth:`ArmScene.clearance` answers, for joint vectors ``q (N, 6)``, the signed minimum distance [m]
(negative = penetration depth) of each sample and the pair that has it. Samples are batched: the
link frames of all samples in one call, then lower bounds of every pair of every sample at once:
the signed distance of the two shapes' bounding capsules (a segment and a radius each: a sphere's
or capsule's own, a box's along its longest edge, a hull's along its principal axis), which never
exceeds the shapes' own, in closed form (:mod:`robot.segments`); per sample, pairs are measured in
the order of their bounds and only while a bound is below the best distance so far (the others
cannot be closer). Each measured distance is a lower bound on the true signed distance, certified
within the options' tolerance: spheres and capsules in closed form; a pair with any other shape by
GJK on the exact support functions when the cores are apart (FCL's own answer for a curved shape is
off by up to 1e-3 m and would be refined anyway), else by FCL certified as in :mod:`robot.collision`
(:func:`robot.collision.pair.pair_distance`). :meth:`ArmScene.valid` measures the pairs whose bound is
below a margin, closest bound first, and stops at the first one closer than the margin.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.errors import InputError

from .bodies import TOOL_FRAME, ArmBodies
from .pair import ClearanceOptions, Solid, gjk, pair_distance
from .placing import placed_one
from .segments import pair_distances
from .shapes import Body, Shape
from .valid_kernel import UNSURE, clearance_many, pack, valid_one

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

__all__ = ["ArmScene", "ArmClearance", "PairPoint"]


@dataclass(frozen=True, eq=False)
class PairPoint:
    """The closest pair of one sample: body and shape names of each side, the signed ``distance``
    [m], the world points on each (``point_a``, ``point_b`` (3,)) and ``certified`` (within tol)."""

    body_a: str
    shape_a: str
    body_b: str
    shape_b: str
    distance: float
    point_a: np.ndarray
    point_b: np.ndarray
    certified: bool

    @property
    def label(self) -> str:
        return _label(self.body_a, self.body_b, self.shape_b)


def _label(body_a: str, body_b: str, shape_b: str) -> str:
    """A pair's label: "a ↔ b", or "a ↔ target/shape" against the target."""
    return f"{body_a} ↔ {body_b}" if body_b != "target" else f"{body_a} ↔ target/{shape_b}"


@dataclass(frozen=True, eq=False)
class ArmClearance:
    """Per sample: the signed minimum ``distance (N,)`` [m] (+inf when no pair counts) and the
    closest pair (``closest``, None where nothing counts); ``certified`` every measured pair within
    the options' tolerance; ``measured`` the number of exact pair queries made."""

    distance: np.ndarray
    closest: tuple[PairPoint | None, ...]
    certified: bool
    measured: int

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple("" if c is None else c.label for c in self.closest)


@dataclass
class _Part:
    solid: Solid
    body: str
    index: int  # the arm body index, or -1 for the world
    T: np.ndarray  # pose in its body's frame (arm) or the world (world)
    ends: np.ndarray  # (2, 3): a bounding capsule's segment in the same frame ...
    radius: float  # ... and its radius


def _bounding(s: Shape) -> tuple[np.ndarray, float]:
    """A bounding capsule of a shape, in its parent frame: (segment ends (2, 3), radius). Spheres
    and capsules are their own; a cylinder its axis and radius; a box the segment along its longest
    edge through its centre, with the half diagonal of the other two; a hull the segment along its
    principal axis spanning its vertices, with their largest distance from it."""
    R, t = s.pose[:3, :3], s.pose[:3, 3]
    if s.kind == "sphere":
        return np.array([t, t]), float(s.radius)
    if s.kind in ("capsule", "cylinder"):
        return t + np.outer([-0.5, 0.5], R[:, 2] * s.length), float(s.radius)
    if s.kind == "box":
        assert s.extents is not None
        e = 0.5 * s.extents
        i = int(np.argmax(e))
        return t + np.outer([-e[i], e[i]], R[:, i]), float(np.hypot(*np.delete(e, i)))
    assert s.vertices is not None
    V = s.vertices @ R.T + t
    c = V.mean(axis=0)
    u = np.linalg.svd(V - c, full_matrices=False)[2][0]
    x = (V - c) @ u
    r = float(np.linalg.norm((V - c) - np.outer(x, u), axis=1).max())
    return c + np.outer([x.min(), x.max()], u), r * (1.0 + 1e-12) + 1e-15


#: Shapes whose core is a point or a segment (their pairs are measured in closed form).
_ROUND = ("sphere", "capsule")


@dataclass(eq=False)
class ArmScene:
    """The arm's ``bodies`` against ``world`` bodies (shape poses in the world frame) and each other.

    ``exclude``: names of shapes (or mesh groups) of the world body called "target" that never
    count — the grasped feature. ``options``: the certification tolerance (:class:`ClearanceOptions`).
    """

    arm: "Kinematics"
    bodies: ArmBodies
    world: Sequence[Body] = ()
    exclude: Iterable[str] = ()
    options: ClearanceOptions = field(default_factory=ClearanceOptions)

    def __post_init__(self) -> None:
        self.world = (self.world,) if isinstance(self.world, Body) else tuple(self.world)
        names = list(self.bodies.names) + [b.name for b in self.world]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InputError(f"bodies: arm and world body names must be unique, repeated: {dup}")
        self.exclude = frozenset([self.exclude] if isinstance(self.exclude, str) else self.exclude)
        self._arm = [_Part(Solid(s, b.name), b.name, i, s.pose, *_bounding(s))
                     for i, b in enumerate(self.bodies.bodies) for s in b.shapes]
        self._world = [_Part(Solid(s, b.name), b.name, -1, s.pose, *_bounding(s))
                       for b in self.world for s in b.shapes if not (b.name == "target" and self._excluded(s))]
        self._pairs = self._count_pairs()
        self._parts = self._arm + self._world
        self._body_of = np.array([p.index for p in self._arm], dtype=np.int64)
        self._T_local = np.stack([p.T for p in self._arm]) if self._arm else np.zeros((0, 4, 4))
        self._ends_local = np.stack([p.ends for p in self._arm]) if self._arm else np.zeros((0, 2, 3))
        self._ends_world = np.stack([p.ends for p in self._world]) if self._world else np.zeros((0, 2, 3))
        radii = np.array([p.radius for p in self._parts])
        self._pair_radii = radii[self._pairs[:, 0]] + radii[self._pairs[:, 1]]
        frames = np.array([b.frame for b in self.bodies.bodies], dtype=np.int64)  # as ArmBodies.poses picks them
        self._one = (np.ascontiguousarray(self.arm.dh.packed, dtype=np.float64), np.ascontiguousarray(self.arm.base, dtype=np.float64),
                     np.ascontiguousarray(self.arm.tool, dtype=np.float64), frames[self._body_of] if len(frames) else self._body_of,
                     self._T_local, self._ends_local, self._ends_world, np.ascontiguousarray(self._pairs[:, 0]),
                     np.ascontiguousarray(self._pairs[:, 1]), self._pair_radii)
        self._packed = pack(self._one, [p.solid for p in self._parts], len(self._arm))  # the compiled path's (valid_kernel)
        self._labels = [_label(self._parts[i].body, self._parts[j].body, self._parts[j].solid.name) for i, j in self._pairs]

    def _excluded(self, s: Shape) -> bool:
        return s.name in self.exclude or (s.group != "" and s.group in self.exclude)

    def _allowed(self, a: _Part, b: _Part) -> bool:
        allowed = self.bodies.allowed
        return any(frozenset((x, y)) in allowed for x in (a.body, a.solid.name) for y in (b.body, b.solid.name))

    def _count_pairs(self) -> np.ndarray:
        """(P, 2) indices into arm parts + world parts (world part j is ``len(arm) + j``)."""
        n = len(self._arm)
        pairs = [(i, n + j) for i, a in enumerate(self._arm) for j, w in enumerate(self._world) if not self._allowed(a, w)]
        pairs += [(i, k) for i, a in enumerate(self._arm) for k in range(i + 1, n)
                  if a.index != self._arm[k].index and not self._allowed(a, self._arm[k])]
        return np.array(pairs, dtype=np.int64).reshape(-1, 2)

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The (body, body) names of every counted pair of shapes."""
        parts = self._arm + self._world
        return tuple((parts[i].body, parts[j].body) for i, j in self._pairs)

    # ------------------------------------------------------------------------------ queries
    def _placed(self, q: Any) -> tuple[np.ndarray, np.ndarray]:
        """World poses of every arm part ``(N, n_parts, 4, 4)`` and the pair bounds ``(N, P)``: the
        signed distances of the parts' bounding capsules, which never exceed the parts' own."""
        Q = np.asarray(q, dtype=float).reshape(-1, 6)
        if len(Q) == 1 and np.all(np.isfinite(Q)):  # one configuration (OMPL's checks): compiled, the same numbers
            c = self._one
            return placed_one(c[0], c[1], c[2], np.ascontiguousarray(Q[0]), *c[3:])
        Bp = self.bodies.poses(self.arm, Q)[:, self._body_of]
        T = Bp @ self._T_local[None]
        R, e = Bp[:, :, None, :3, :3], self._ends_local[None, :, :, None, :]  # summed as placing._placed_kernel sums them
        ends_arm = (R[..., 0] * e[..., 0] + R[..., 1] * e[..., 1] + R[..., 2] * e[..., 2]) + Bp[:, :, None, :3, 3]
        ends = np.concatenate([ends_arm, np.broadcast_to(self._ends_world, (len(Q),) + self._ends_world.shape)], axis=1)
        i, j = self._pairs[:, 0], self._pairs[:, 1]
        return T, pair_distances(ends, i, j) - self._pair_radii

    def _place(self, T: np.ndarray, i: int, j: int) -> tuple[_Part, _Part]:
        """Parts i and j, the arm's placed by ``T (n_parts, 4, 4)`` (the world's never move)."""
        parts, n = self._parts, len(self._arm)
        for k in (i, j):
            if k < n:
                parts[k].solid.place(T[k])
        return parts[i], parts[j]

    def _core_gjk(self, A: Solid, B: Solid) -> Any:
        """GJK on the exact support functions of two placed shapes' cores."""
        return gjk(A, B, B.centre() - A.centre() + 1e-300, self.options.tol, self.options.max_iter)

    def _measure(self, T: np.ndarray, i: int, j: int) -> PairPoint:
        a, b = self._place(T, i, j)
        A, B = a.solid, b.solid
        if A.kind not in _ROUND or B.kind not in _ROUND:
            # GJK on the exact support functions first: certified when its bounds meet (FCL's own
            # answer for a curved shape is off by up to 1e-3 m and always refined), else the full path
            g = self._core_gjk(A, B)
            if g.separated and g.upper - g.lower <= self.options.tol:
                rr = A.radius + B.radius
                return PairPoint(a.body, A.name, b.body, B.name, float(g.lower - rr), g.pa + A.radius * g.n,
                                 g.pb - B.radius * g.n, True)
        d, pa, pb, _, ok = pair_distance(A, B, self.options)
        return PairPoint(a.body, A.name, b.body, B.name, float(d), pa, pb, bool(ok))

    def clearance(self, q: Any) -> ArmClearance:
        """The signed minimum distance of each sample ``q (N, 6)`` [rad] and its pair: compiled
        (:mod:`.valid_kernel`, the same numbers), a sample it leaves undecided by the exact path."""
        Q = np.asarray(q, dtype=float).reshape(-1, 6)
        if not np.all(np.isfinite(Q)):
            T, lb = self._placed(Q)
            found = [self._closest_exact(T[n], lb[n]) for n in range(len(Q))]
            return ArmClearance(np.array([math.inf if h is None else h.distance for h, _, _ in found]),
                                tuple(h for h, _, _ in found), all(ok for _, _, ok in found), sum(m for _, m, _ in found))
        dist, best, pa, pb, exact, ok, measured = self._many(Q)
        closest: list[PairPoint | None] = []
        for n in range(len(Q)):
            if n in exact:
                closest.append(exact[n])
            elif best[n] < 0:
                closest.append(None)
            else:
                a, b = (self._parts[int(k)] for k in self._pairs[best[n]])
                closest.append(PairPoint(a.body, a.solid.name, b.body, b.solid.name, float(dist[n]), pa[n], pb[n], True))
        return ArmClearance(dist, tuple(closest), ok, measured)

    def minimum(self, q: Any) -> tuple[np.ndarray, list[str], bool]:
        """:meth:`clearance`'s ``distance (N,)`` [m], ``labels`` and ``certified`` for ``q (N, 6)``
        [rad], the same numbers, without a :class:`PairPoint` per sample (the swept check's many)."""
        Q = np.asarray(q, dtype=float).reshape(-1, 6)
        if not np.all(np.isfinite(Q)):
            c = self.clearance(Q)
            return c.distance, list(c.labels), c.certified
        dist, best, _, _, exact, ok, _ = self._many(Q)
        labels = [self._labels[p] if p >= 0 else "" for p in best.tolist()]
        for n, hit in exact.items():
            labels[n] = "" if hit is None else hit.label
        return dist, labels, ok

    def _many(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[int, PairPoint | None], bool, int]:
        """Finite ``Q (N, 6)`` compiled (:func:`.valid_kernel.clearance_many`): the distances, the
        closest pairs' indices (−1 none) and points, the samples it left to the exact path (their
        closest pair, their distance written in), whether all were certified and the pairs measured."""
        o = self.options
        dist, best, pa, pb, done, counted = clearance_many(self._packed, Q, o.tol, o.max_iter)
        exact: dict[int, PairPoint | None] = {}
        ok, measured = True, int(counted[done].sum())
        for n in np.flatnonzero(~done).tolist():
            T, lb = self._placed(Q[n])
            hit, m, certified = self._closest_exact(T[0], lb[0])
            dist[n], measured, ok = math.inf if hit is None else hit.distance, measured + m, ok and certified
            exact[n] = hit
        return dist, best, pa, pb, exact, ok, measured

    def _closest_exact(self, T: np.ndarray, lb: np.ndarray) -> tuple[PairPoint | None, int, bool]:
        """One sample's closest pair by the exact path (parts placed by ``T``, pair bounds ``lb (P,)``),
        the pairs measured and whether every one was certified."""
        best: PairPoint | None = None
        ok, measured = True, 0
        for p in np.argsort(lb, kind="stable"):
            if best is not None and lb[p] >= best.distance:
                break
            hit = self._measure(T, *self._pairs[p])
            measured += 1
            ok &= hit.certified
            if best is None or hit.distance < best.distance:
                best = hit
        return best, measured, ok

    def valid(self, q: Any, margin: float = 0.0) -> bool:
        """Whether every counted pair is at least ``margin`` [m] apart at ``q (6,)`` [rad]: compiled
        (:mod:`.valid_kernel`, the same answer), what it leaves undecided by the exact path."""
        x = np.ascontiguousarray(q, dtype=np.float64).reshape(-1)
        if len(x) == 6 and margin >= 0.0:
            r = valid_one(self._packed, x, float(margin), self.options.tol, self.options.max_iter)
            if r != UNSURE:
                return bool(r)
        return self._valid_exact(q, margin)

    def _valid_exact(self, q: Any, margin: float) -> bool:
        """:meth:`valid` by the exact path: each close pair's Solids placed, GJK, FCL when unsure."""
        T, lb = self._placed(q)
        close = np.flatnonzero(lb[0] < margin)
        for p in close[np.argsort(lb[0, close], kind="stable")]:
            i, j = self._pairs[p]
            if not self._apart(T[0], int(i), int(j), margin):
                return False
        return True

    def _apart(self, T: np.ndarray, i: int, j: int, margin: float) -> bool:
        """Whether pair (i, j) is at least ``margin`` ≥ 0 apart: no penetration depth is needed to say
        no (overlapping cores are closer than any margin), so polytopes skip the depth search."""
        a, b = self._place(T, i, j)
        A, B = a.solid, b.solid
        if A.kind in _ROUND and B.kind in _ROUND or margin < 0:
            return self._measure(T, i, j).distance >= margin
        g = self._core_gjk(A, B)
        if not g.separated:
            return False
        if g.lower - (A.radius + B.radius) >= margin:  # a certified lower bound
            return True
        if g.upper - g.lower <= self.options.tol:
            return False
        return float(pair_distance(A, B, self.options)[0]) >= margin


def _core_points(s: Shape, T: np.ndarray) -> tuple[np.ndarray, float]:
    """Points ``(m, 3)`` whose convex hull grown by a radius contains shape ``s`` placed by ``T``
    (its pose in the frame measured in), and that radius: the largest distance of the shape from a
    point or a line is then at most the points' largest plus the radius (distance is convex)."""
    P = T @ s.pose
    R, t = P[:3, :3], P[:3, 3]
    if s.kind == "convex":
        assert s.vertices is not None
        return s.vertices @ R.T + t, 0.0
    if s.kind == "box":
        assert s.extents is not None
        corners = 0.5 * np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s.extents
        return corners @ R.T + t, 0.0
    if s.kind == "sphere":
        return t[None], float(s.radius)
    return t + np.outer([-0.5, 0.5], R[:, 2] * s.length), float(s.radius)  # capsule, cylinder: its axis


def _reach(points: list[tuple[np.ndarray, float]], origin: np.ndarray, axis: np.ndarray | None = None) -> float:
    """The largest distance of the shapes from ``origin``, or from the line through it along ``axis``."""
    out = 0.0
    for P, r in points:
        D = P - origin
        if axis is not None:
            D = D - np.outer(D @ axis, axis)
        out = max(out, float(np.linalg.norm(D, axis=1).max()) + r)
    return out


def lever_arms(arm: "Kinematics", bodies: ArmBodies) -> np.ndarray:
    """``(6, n_bodies)`` [m]: a bound, for every configuration, on the distance of any point of
    body b from joint j's axis (0 where joint j does not move body b), so that its points move at
    most at ``Σ_j |q̇_j| L[j, b]``. A body on frame k (the tool frame's bodies: frame 6, through the
    tool transform) is rigid with frame k, in which joint k's axis is a fixed line (through frame
    k−1's origin o_{k−1}, along z_{k−1}): its distance from that line is measured exactly. For
    j < k, frame j's origin lies |a_j| from joint j's axis, and a point p of the body is at most
    |p − o_m| + Σ_{i=j+1..m} √(a_i² + d_i²) from o_j, for m = k−1 or k (|p − o_{k−1}| is fixed in
    frame k too): the lesser of the two, plus |a_j|. Or, through the axes' near points c_i
    (:attr:`~robot.model.kinematics.Kinematics.near_points`: c_j lies on joint j's axis, c_k is fixed
    in frame k, each |c_{i+1} − c_i| constant), |p − c_k| + Σ_{i=j..k−1} |c_{i+1} − c_i|, which stays
    the arm's size where a calibrated arm's nearly parallel axes put the DH origins far out (the
    lesser of the two bounds is taken for such an arm only, whose DH links are longer in all than
    ten times that path: other arms keep the DH bound, and their certified sampling, as they were)."""
    dh = arm.dh
    link = np.hypot(dh.a, dh.d)  # |o_i − o_{i−1}|, i = 1..6 (index i − 1)
    c, slide = arm.near_points
    legs = np.linalg.norm(np.diff(c, axis=0), axis=1)  # |c_{i+1} − c_i|, i = 1..5 (index i − 1)
    far = float(link.sum()) > 10.0 * float(legs.sum()) + 1e-9
    L = np.zeros((6, len(bodies.bodies)))
    for b, body in enumerate(bodies.bodies):
        if body.frame == 0:
            continue
        k = min(body.frame, 6)
        T = arm.tool if body.frame == TOOL_FRAME else np.eye(4)
        pts = [_core_points(s, T) for s in body.shapes]
        a, d, al = float(dh.a[k - 1]), float(dh.d[k - 1]), float(dh.alpha[k - 1])
        o_prev = np.array([-a, -d * math.sin(al), -d * math.cos(al)])  # o_{k−1} in frame k
        z_prev = np.array([0.0, math.sin(al), math.cos(al)])  # joint k's axis in frame k
        L[k - 1, b] = _reach(pts, o_prev, z_prev)
        e_prev, e_k = _reach(pts, o_prev), _reach(pts, np.zeros(3))
        e_c = _reach(pts, o_prev + float(slide[k - 1]) * z_prev) if far else math.inf  # from c_k, in frame k
        for j in range(1, k):  # joint j (1-based)
            L[j - 1, b] = min(abs(float(dh.a[j - 1])) + min(float(link[j:k - 1].sum()) + e_prev, float(link[j:k].sum()) + e_k),
                              e_c + float(legs[j - 1:k - 1].sum()))
    return L
