"""Collision geometry and signed clearance between a gripper and its world (python-fcl, trimesh).

Shapes are convex: boxes, cylinders, spheres, capsules and convex polytopes (the convex hull of a
mesh, or a list of convex pieces). A :class:`Body` is a named rigid set of shapes; a
:class:`ClearanceScene` holds a gripper body (shape poses in the tool frame), a target body and
obstacle bodies (shape poses in the world frame) as persistent ``fcl.CollisionObject``\\ s, and
answers ``clearance(T_world_tool)``: the signed distance [m] (negative = penetration depth) from the
gripper to every other body.

Every reported distance is a *certified lower bound*: it is the separation of the two shapes along
a unit direction ``n``, ``−h_A(n) − h_B(−n)`` with ``h`` the exact support function, and for convex
shapes the signed distance is the maximum of that over all directions. So a reported value never
exceeds the true signed distance (it errs on the side of collision), and ``certified`` says when it
is also proven to be within ``ClearanceOptions.tol`` of it.

python-fcl 0.7 (bundling FCL 0.7.0) is used as the fast first answer, but it cannot be trusted
alone — all checked on this build (see ``tests/test_collision.py``):

- Its ``DistanceRequest`` passes ``gjk_solver_type`` into the C++ ``rel_err`` slot, so the solver
  is always libccd. libccd's GJK *over-estimates* some separated distances: two unit cubes with a
  3 m gap along y report 3.162 (FCL issue #508), a convex-mesh cube and a cube with a 2 m gap along
  x report 2.449, and distances involving curved shapes (sphere, cylinder, capsule) are off by up
  to ~1e-3 m.
- Signed distance (EPA) of penetrating pairs is consistent to ~1e-6 m (its tolerance) and exact
  for polytopes; two nearly concentric *spheres* (centres within ~1 mm) hang forever, so
  sphere–sphere pairs never go to FCL (they are closed form here).
- A C++ exception inside FCL's EPA (FCL issues #390, #493) is not translated by python-fcl and
  would abort the process; none was seen in our tests.

Hence each FCL answer is checked against the support functions; when the check fails, a GJK on the
exact support functions (below) gives the distance, and penetration depths are taken as the best of
a candidate set of directions (FCL's EPA direction, face normals and edge–edge cross products). For
pairs of polytopes, spheres and capsules that set is complete and the depth is certified; a
cylinder makes it incomplete (the value is still a lower bound, within ~1e-6 m in practice).

Shapes and bodies are :mod:`robot.collision.shapes`. Meshes enter as convex hulls or convex pieces:
overlapping BVH meshes report distance 0 in FCL instead of a depth, so no BVH model is used.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot.core.checks import check_transform
from robot.core.errors import InputError

from .pair import ClearanceOptions, Solid, pair_distance
from .shapes import SHAPE_KINDS, Body, Shape, check_pose, load_mesh, sample_points

#: Relative slack [m per m] on the bounding spheres' gap (centres and reaches are rounded) before
#: :meth:`ClearanceScene.distance` leaves a pair unmeasured.
SPHERE_SLACK = 1e-9

__all__ = [
    "SHAPE_KINDS", "Shape", "Body", "ClearanceOptions", "PairDistance", "Clearance", "ClearanceScene",
    "load_mesh", "sample_points",
]

log = logging.getLogger("ftplan.collision")


# --------------------------------------------------------------------------------------------
# Results (the options, and the distance of one pair of shapes: :mod:`.pair`)
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class PairDistance:
    """Signed distance [m] between a gripper shape and a shape of another body (world frame).

    ``distance`` never exceeds the exact signed distance; ``certified``: it is within ``tol`` of it.
    ``normal (3,)`` is the unit direction from the gripper to the other shape along which the
    separation ``distance`` was proven. When separated, the points are the nearest points found, on
    the shapes, ``|point_other − point_gripper| ≥ distance`` (within ``tol`` of it when certified;
    on curved surfaces that leaves the points themselves accurate to about √(2·distance·tol)).
    When penetrating, ``−distance`` is the penetration depth and the points are each shape's
    deepest point along ``normal``: ``normal · (point_other − point_gripper) = distance`` (within tol)."""

    gripper_shape: str
    body: str
    shape: str
    distance: float
    point_gripper: np.ndarray
    point_other: np.ndarray
    normal: np.ndarray
    certified: bool


@dataclass(frozen=True, eq=False)
class Clearance:
    """Clearance of the gripper at one tool pose.

    ``distance`` [m]: the overall signed minimum (+inf if nothing was checked); ``by_body``: the
    minimum per other body (target and each obstacle); ``closest``: the closest pair (names, world
    points, normal) or None; ``pairs``: every pair checked; ``in_collision``: ``distance <= 0``
    (touching counts); ``certified``: every pair's value is within ``tol`` of exact."""

    distance: float
    by_body: dict[str, float]
    closest: PairDistance | None
    pairs: tuple[PairDistance, ...]
    in_collision: bool
    certified: bool

    @property
    def closest_pair(self) -> tuple[str, str, str] | None:
        """``(gripper shape, other body, other shape)`` of the closest pair."""
        c = self.closest
        return None if c is None else (c.gripper_shape, c.body, c.shape)


# --------------------------------------------------------------------------------------------
# The scene
# --------------------------------------------------------------------------------------------

@dataclass(eq=False)
class ClearanceScene:
    """Signed clearance between a gripper and a target and obstacles.

    ``gripper`` shape poses are in the tool frame; ``target`` and ``obstacles`` shape poses in the
    world frame. ``exclude``: names of target shapes (or mesh-piece groups) that never count — the
    grasped feature itself. FCL objects are built once; each query moves the gripper's objects.
    """

    gripper: Body
    target: Body
    obstacles: Sequence[Body] = ()
    exclude: Iterable[str] = ()
    options: ClearanceOptions = field(default_factory=ClearanceOptions)

    def __post_init__(self) -> None:
        for what, b in (("gripper", self.gripper), ("target", self.target)):
            if not isinstance(b, Body):
                raise InputError(f"{what}: expected a Body, got {type(b).__name__}")
        if isinstance(self.obstacles, Body):
            self.obstacles = (self.obstacles,)
        self.obstacles = tuple(self.obstacles)
        for i, b in enumerate(self.obstacles):
            if not isinstance(b, Body):
                raise InputError(f"obstacles[{i}]: expected a Body, got {type(b).__name__}")
        names = [b.name for b in (self.gripper, self.target, *self.obstacles)]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InputError(f"bodies: names must be unique (gripper, target, obstacles), repeated: {dup}")
        if not isinstance(self.options, ClearanceOptions):
            raise InputError(f"options: expected ClearanceOptions, got {type(self.options).__name__}")
        self._gripper = [Solid(s, self.gripper.name) for s in self.gripper.shapes]
        self._T_tool_shape = [s.pose for s in self.gripper.shapes]
        self._world = [(b.name, [Solid(s, b.name) for s in b.shapes]) for b in (self.target, *self.obstacles)]
        self.exclude = self._check_exclude(self.exclude or ())

    def _check_exclude(self, exclude: Iterable[str] | None) -> frozenset[str]:
        if exclude is None:
            return frozenset(self.exclude)
        if isinstance(exclude, str):
            exclude = (exclude,)
        known = {s.name for s in self.target.shapes} | {s.group for s in self.target.shapes if s.group}
        out = frozenset(exclude)
        bad = sorted(x for x in out if x not in known)
        if bad:
            raise InputError(f"exclude: the target {self.target.name!r} has no shape or group named {bad} "
                             f"(has {sorted(known)})")
        return out

    def _excluded(self, body: str, s: Shape, exclude: frozenset[str]) -> bool:
        return body == self.target.name and (s.name in exclude or (s.group != "" and s.group in exclude))

    def counted_shapes(self, exclude: Iterable[str] | None = None) -> list[tuple[str, Shape]]:
        """``(body name, shape)`` of every world shape the clearance counts (target shapes not
        excluded, then every obstacle shape), shape poses in the world frame; ``exclude`` as in
        :meth:`clearance`."""
        ex = self._check_exclude(exclude)
        return [(b.name, s) for b in (self.target, *self.obstacles) for s in b.shapes if not self._excluded(b.name, s, ex)]

    def clearance(self, T_world_tool: Any, *, exclude: Iterable[str] | None = None) -> Clearance:
        """Signed clearance [m] of the gripper placed at ``T_world_tool (4, 4)``. ``exclude``
        overrides the scene's excluded target shapes for this query."""
        T = check_pose(T_world_tool, "T_world_tool")
        return self._query(T, self._check_exclude(exclude))

    def clearances(self, T_world_tool: Any, *, exclude: Iterable[str] | None = None) -> np.ndarray:
        """Overall signed minimum distance ``(N,)`` [m] for tool poses ``(N, 4, 4)``."""
        T = check_transform(T_world_tool, "T_world_tool")
        if T.ndim != 3:
            raise InputError(f"T_world_tool: expected shape (N, 4, 4), got {T.shape}")
        ex = self._check_exclude(exclude)
        return np.array([self._query(Ti, ex).distance for Ti in T], dtype=np.float64)

    def distance(self, T_world_tool: Any, *, exclude: Iterable[str] | None = None) -> float:
        """The signed clearance [m] alone: :meth:`clearance`'s ``distance`` (a certified lower bound
        of the true one), with the pairs whose bounding spheres lie farther apart than the least
        distance measured so far left unmeasured (nearest spheres first). A pair left out is
        farther than the answer, so the answer is the same pair's; it may only be higher than
        :meth:`clearance`'s where that pair's measure there was not certified (still a lower
        bound: the pair left out is truly farther)."""
        T = check_pose(T_world_tool, "T_world_tool")
        ex = self._check_exclude(exclude)
        for solid, T_ts in zip(self._gripper, self._T_tool_shape):
            solid.place(T @ T_ts)
        gaps: list[tuple[float, Solid, Solid]] = []
        for body, solids in self._world:
            for other in solids:
                if self._excluded(body, other.shape, ex):
                    continue
                for g in self._gripper:
                    c = other.centre() - g.centre()
                    gaps.append((math.sqrt(float(c @ c)) - g.reach - other.reach, g, other))
        gaps.sort(key=lambda x: x[0])
        best = math.inf
        for gap, g, other in gaps:
            if gap - SPHERE_SLACK * (1.0 + abs(gap)) > best:  # this pair and every later one are farther
                break
            best = min(best, pair_distance(g, other, self.options)[0])
        return best

    def _query(self, T: np.ndarray, exclude: frozenset[str]) -> Clearance:
        for solid, T_ts in zip(self._gripper, self._T_tool_shape):
            solid.place(T @ T_ts)
        pairs: list[PairDistance] = []
        by_body: dict[str, float] = {}
        for body, solids in self._world:
            by_body[body] = math.inf
            for other in solids:
                if self._excluded(body, other.shape, exclude):
                    continue
                for g in self._gripper:
                    d, pg, po, n, ok = pair_distance(g, other, self.options)
                    pairs.append(PairDistance(g.name, body, other.name, d, pg, po, n, ok))
                    by_body[body] = min(by_body[body], d)
        closest = min(pairs, key=lambda p: p.distance) if pairs else None
        dist = closest.distance if closest is not None else math.inf
        return Clearance(dist, by_body, closest, tuple(pairs), bool(dist <= 0.0), all(p.certified for p in pairs))
