"""Whole-arm clearance: every link and the gripper against the world and against each other.

:class:`ArmScene` holds the arm's bodies (:class:`robot.bodies.ArmBodies`) and the world's
(:class:`robot.shapes.Body`, shape poses in the world frame: the target and the obstacles) as
persistent FCL objects, and the pairs that count: every (arm body, world body) pair and every pair
of arm bodies (self-collision), less the allowed ones (adjacent links, pairs the caller names) and
the target's excluded shapes (the grasped feature).

:meth:`ArmScene.clearance` answers, for joint vectors ``q (N, 6)``, the signed minimum distance [m]
(negative = penetration depth) of each sample and the pair that has it. Samples are batched: the
link frames of all samples in one call, then bounding-sphere lower bounds of every pair of every
sample at once; per sample, pairs are measured in the order of their bounds and only while a bound
is below the best distance so far (the others cannot be closer). Each measured distance is FCL's,
certified by the exact support functions as in :mod:`robot.collision` (a lower bound on the true
signed distance). :meth:`ArmScene.valid` stops at the first pair closer than a margin.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .bodies import ArmBodies
from .collision import ClearanceOptions, _pair_distance, _Solid
from .errors import InputError
from .shapes import Body, Shape

if TYPE_CHECKING:
    from .kinematics import Kinematics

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
        return f"{self.body_a} ↔ {self.body_b}" if self.body_b != "target" else f"{self.body_a} ↔ target/{self.shape_b}"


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
    solid: _Solid
    body: str
    index: int  # the arm body index, or -1 for the world
    T: np.ndarray  # pose in its body's frame (arm) or the world (world)
    centre: np.ndarray  # bounding-sphere centre in the same frame
    radius: float


def _bounding(s: Shape) -> tuple[np.ndarray, float]:
    """A bounding sphere of a shape, in its parent frame: (centre (3,), radius)."""
    R, t = s.pose[:3, :3], s.pose[:3, 3]
    if s.kind == "convex":
        assert s.vertices is not None
        V = s.vertices @ R.T + t
        c = 0.5 * (V.min(axis=0) + V.max(axis=0))
        return c, float(np.linalg.norm(V - c, axis=1).max())
    if s.kind == "box":
        assert s.extents is not None
        return t.copy(), 0.5 * float(np.linalg.norm(s.extents))
    if s.kind == "sphere":
        return t.copy(), float(s.radius)
    return t.copy(), float(math.hypot(0.5 * s.length, s.radius) if s.kind == "cylinder" else 0.5 * s.length + s.radius)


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
        self._arm = [_Part(_Solid(s, b.name), b.name, i, s.pose, *_bounding(s))
                     for i, b in enumerate(self.bodies.bodies) for s in b.shapes]
        self._world = [_Part(_Solid(s, b.name), b.name, -1, s.pose, *_bounding(s))
                       for b in self.world for s in b.shapes if not (b.name == "target" and self._excluded(s))]
        self._pairs = self._count_pairs()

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
        """World poses of every arm part ``(N, n_parts, 4, 4)`` and the pair bounds ``(N, P)``."""
        Q = np.asarray(q, dtype=float).reshape(-1, 6)
        B = self.bodies.poses(self.arm, Q)
        idx = [p.index for p in self._arm]
        Bp = B[:, idx]
        T = Bp @ np.stack([p.T for p in self._arm])[None]
        c_arm = np.einsum("npij,pj->npi", Bp[..., :3, :3], np.stack([p.centre for p in self._arm])) + Bp[..., :3, 3]
        c_world = np.stack([p.centre for p in self._world]) if self._world else np.zeros((0, 3))
        C = np.concatenate([c_arm, np.broadcast_to(c_world, (len(Q),) + c_world.shape)], axis=1)
        r = np.array([p.radius for p in self._arm + self._world])
        i, j = self._pairs[:, 0], self._pairs[:, 1]
        lb = np.linalg.norm(C[:, i] - C[:, j], axis=2) - r[i] - r[j]
        return T, lb

    def _measure(self, T: np.ndarray, i: int, j: int) -> PairPoint:
        parts, n = self._arm + self._world, len(self._arm)
        for k in (i, j):
            if k < n:
                parts[k].solid.place(T[k])
        a, b = parts[i], parts[j]
        d, pa, pb, _, ok = _pair_distance(a.solid, b.solid, self.options)
        return PairPoint(a.body, a.solid.name, b.body, b.solid.name, float(d), pa, pb, bool(ok))

    def clearance(self, q: Any) -> ArmClearance:
        """The signed minimum distance of each sample ``q (N, 6)`` [rad] and its pair."""
        T, lb = self._placed(q)
        dist, closest, ok, measured = np.full(len(T), math.inf), [], True, 0
        for n in range(len(T)):
            best: PairPoint | None = None
            for p in np.argsort(lb[n], kind="stable"):
                if best is not None and lb[n, p] >= best.distance:
                    break
                hit = self._measure(T[n], *self._pairs[p])
                measured += 1
                ok &= hit.certified
                if best is None or hit.distance < best.distance:
                    best = hit
            closest.append(best)
            dist[n] = math.inf if best is None else best.distance
        return ArmClearance(dist, tuple(closest), ok, measured)

    def valid(self, q: Any, margin: float = 0.0) -> bool:
        """Whether every counted pair is at least ``margin`` [m] apart at ``q (6,)`` [rad]."""
        T, lb = self._placed(q)
        for p in np.flatnonzero(lb[0] < margin):
            if self._measure(T[0], *self._pairs[p]).distance < margin:
                return False
        return True


def lever_arms(arm: "Kinematics", bodies: ArmBodies) -> np.ndarray:
    """``(6, n_bodies)`` [m]: a bound, for every configuration, on the distance of any point of
    body b from joint j's axis (0 where joint j does not move body b). A point of a body on frame
    k is reached from frame j−1's origin (on joint j's axis) through the links j..k, each at most
    √(a² + d²) long, then at most the body's extent from its frame's origin."""
    dh = arm.dh
    link = np.hypot(dh.a, dh.d)
    tool = float(np.linalg.norm(arm.tool[:3, 3]))
    L = np.zeros((6, len(bodies.bodies)))
    for b, body in enumerate(bodies.bodies):
        k = min(body.frame, 6)
        for j in range(k):
            L[j, b] = float(link[j:k].sum()) + (tool if body.frame == 7 else 0.0) + body.extent
    return L
