"""The arm's own collision geometry: one rigid body per link, plus the gripper.

A :class:`LinkBody` moves with one frame of the arm: frame ``k`` = 0 (the base), ``k`` = 1..6 (after
joint k, the DH frames of :meth:`robot.model.kinematics.Kinematics.link_frames`) or :data:`TOOL_FRAME`
(the tool frame, for the gripper). Its shapes' poses are in that frame. :class:`ArmBodies` holds
the bodies and the pairs of them that never count as a collision (adjacent links).

Two sources:

- :meth:`ArmBodies.capsules` — from the DH table: link i is the segment along joint i's axis
  (``d_i``) and the common normal to the next axis (``a_i``), each a capsule of the link's radius;
  link 6 also carries the segment to the tool frame's origin. Zero-length segments are left out,
  so a link may have no body (the paper arm has links 2, 4 and 6).
- :meth:`ArmBodies.from_urdf` — the URDF's collision elements of each link (meshes as their convex
  hulls, which contain them: clearance can only be under-estimated), attached to the DH frame the
  link moves with (checked against the URDF chain's own frames at random joint angles).

Adjacent bodies touch by construction and are allowed to: bodies moving with the same or
neighbouring frames, and then for capsules, bodies whose frames are joined by links of zero length
only (the paper arm's links 2 and 4 meet where the zero-length link 3 is; the gripper, on the tool
frame, is adjacent to frame 6's bodies, and to frame 5's when link 6 has no length), for URDF
meshes (and bodies built without the arm's link lengths), consecutive bodies along the chain.
Every other pair of arm bodies is checked for self-collision — for capsules also across a link
that has a length but no body (a radius of 0): the bodies on either side of it do not touch.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.checks import check_array
from robot.core.errors import InputError

from .shapes import Body, Shape, load_mesh

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

__all__ = ["TOOL_FRAME", "LinkBody", "ArmBodies", "segment_capsule"]

#: The frame index of bodies that move with the tool frame (the gripper).
TOOL_FRAME = 7


@dataclass(frozen=True, eq=False)
class LinkBody:
    """A rigid body of the arm: ``name``, the ``frame`` it moves with (0..6, or :data:`TOOL_FRAME`)
    and its ``shapes`` (poses in that frame)."""

    name: str
    frame: int
    shapes: tuple[Shape, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.frame, int) or not 0 <= self.frame <= TOOL_FRAME:
            raise InputError(f"{self.name}.frame: expected 0..{TOOL_FRAME}, got {self.frame!r}")
        object.__setattr__(self, "shapes", Body(self.name, tuple(self.shapes)).shapes)


def segment_capsule(p0: Any, p1: Any, radius: float, name: str) -> Shape:
    """The capsule of ``radius`` [m] around the segment ``p0 → p1 (3,)`` [m] (its parent frame)."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    v = p1 - p0
    length = float(np.linalg.norm(v))
    z = v / length
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = 0.5 * (p0 + p1)
    return Shape.capsule(radius, length, T, name)


@dataclass(frozen=True, eq=False)
class ArmBodies:
    """The arm's bodies (``bodies``, in chain order, the gripper last if any), the pairs of body
    names that never count (``allowed``: adjacent ones, and any the caller adds), where they came
    from (``source``: "capsules" or "urdf") and, for capsules, the arm's link lengths ``lengths``
    (6,) [m] (√(a² + d²) of each DH row), which decide adjacency; None (URDF meshes, which meet at
    the joints whatever the DH model's lengths, and bodies built by hand): consecutive bodies are
    adjacent."""

    bodies: tuple[LinkBody, ...]
    allowed: frozenset[frozenset[str]]
    source: str
    lengths: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        names = [b.name for b in self.bodies]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InputError(f"arm bodies: names must be unique, repeated: {dup}")
        if not self.bodies:
            raise InputError("arm bodies: expected at least one body")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.bodies)

    def with_gripper(self, gripper: Body) -> "ArmBodies":
        """These bodies and ``gripper`` (shape poses in the tool frame), adjacent to the last link."""
        if not isinstance(gripper, Body):
            raise InputError(f"gripper: expected a robot.collision.shapes.Body, got {type(gripper).__name__}")
        bodies = tuple(b for b in self.bodies if b.frame != TOOL_FRAME) + (LinkBody(gripper.name, TOOL_FRAME, gripper.shapes),)
        return ArmBodies(bodies, _adjacent(bodies, self.lengths) | self.allowed, self.source, self.lengths)

    def allowing(self, pairs: Iterable[Sequence[str]]) -> "ArmBodies":
        """These bodies with ``pairs`` of body names added to the allowed collisions."""
        extra = frozenset(frozenset(p) for p in pairs)
        return ArmBodies(self.bodies, self.allowed | extra, self.source, self.lengths)

    def poses(self, arm: "Kinematics", q: Any) -> np.ndarray:
        """World poses of each body's frame, ``q (N, 6)`` [rad] -> ``(N, n_bodies, 4, 4)``."""
        Q = np.asarray(q, dtype=float).reshape(-1, 6)
        F = arm.link_frames(Q)
        frames = np.concatenate([F, (F[:, 6] @ arm.tool)[:, None]], axis=1)
        return frames[:, [b.frame for b in self.bodies]]

    # ------------------------------------------------------------------------------ sources
    @classmethod
    def capsules(cls, arm: "Kinematics", radii: Any) -> "ArmBodies":
        """Capsules along the DH table's segments, ``radii (6,)`` [m] per link (0: no body)."""
        r = check_array(radii, "radii", (6,), allow_batch=False)
        if np.any(r < 0) or np.any(r > 10.0):
            raise InputError(f"radii: expected six link radii from 0 to 10 m, got {r.tolist()}")
        dh, bodies = arm.dh, []
        legs = float(np.linalg.norm(np.diff(arm.near_points[0], axis=0), axis=1).sum())
        if float(np.hypot(dh.a, dh.d).sum()) > 10.0 * legs + 1e-9:  # as robot.collision.clearance.lever_arms
            raise InputError(f"radii: capsules follow the DH table's segments, which for this arm run up to "
                             f"{float(np.abs(dh.d).max()):.4g} m out along its nearly parallel axes (a calibrated arm's common "
                             "normals lie far away): expected the URDF's collision meshes (source = \"urdf\") instead")
        for i in range(6):
            a, d, al = float(dh.a[i]), float(dh.d[i]), float(dh.alpha[i])
            o_prev = np.array([-a, -d * math.sin(al), -d * math.cos(al)])  # frame i-1's origin, in frame i
            mid = np.array([-a, 0.0, 0.0])  # after the d step along joint i's axis
            segs = [(o_prev, mid, "d"), (mid, np.zeros(3), "a")]
            if i == 5:
                segs.append((np.zeros(3), arm.tool[:3, 3], "tool"))
            name = f"link{i + 1}"
            shapes = [segment_capsule(p, q, r[i], f"{name}.{k}") for p, q, k in segs
                      if r[i] > 0 and np.linalg.norm(q - p) > 1e-9]
            if shapes:
                bodies.append(LinkBody(name, i + 1, tuple(shapes)))
        if not bodies:
            raise InputError("radii: every link is of zero length or radius: no body to check")
        lengths = _lengths(arm)
        return cls(tuple(bodies), _adjacent(bodies, lengths), "capsules", lengths)

    @classmethod
    def from_urdf(cls, arm: "Kinematics") -> "ArmBodies":
        """The URDF's collision elements of every link of the chain, on the DH frames they move with."""
        chain = arm.urdf
        if chain is None:
            raise InputError(f"{arm.name}: the arm was not read from a URDF (expected Arm.from_urdf, or link radii)")
        elements = [g for g in chain.geometry if g.role == "collision"]
        if not elements:
            raise InputError(f"{chain.path}: no <collision> element on the chain's links (expected link radii instead)")
        offsets = arm.urdf_offsets
        by_link: dict[str, list[Shape]] = {}
        for g in elements:
            k, T_k_link = chain.link_frames[g.link]
            pose = offsets[k] @ T_k_link @ g.origin
            by_link.setdefault(g.link, []).append(_urdf_shape(g, pose, f"{g.link}.{len(by_link.get(g.link, []))}"))
        bodies = sorted((LinkBody(n, chain.link_frames[n][0], tuple(s)) for n, s in by_link.items()), key=lambda b: b.frame)
        return cls(tuple(bodies), _adjacent(bodies, None), "urdf")  # meshes meet at the joints, whatever the DH lengths


#: A link shorter than this [m] joins the bodies on either side of it.
ZERO_LENGTH = 1e-9


def _lengths(arm: "Kinematics") -> tuple[float, ...]:
    return tuple(float(x) for x in np.hypot(arm.dh.a, arm.dh.d))


def _adjacent(bodies: Sequence[LinkBody], lengths: Sequence[float] | None) -> frozenset[frozenset[str]]:
    """Pairs that touch by construction: on frames ≤ 1 apart, or joined by zero-length links only
    (links fa+1 .. fb−1 between frames fa < fb; the tool frame's bodies are mounted on frame 6);
    without ``lengths``, consecutive bodies along the chain."""
    pairs = {frozenset((a.name, b.name)) for a in bodies for b in bodies if a is not b and abs(a.frame - b.frame) <= 1}
    if lengths is None:
        pairs |= {frozenset((a.name, b.name)) for a, b in zip(bodies[:-1], bodies[1:])}
        return frozenset(pairs)
    for a in bodies:
        for b in bodies:
            lo, hi = sorted((a.frame, b.frame))
            if a is not b and all(lengths[i - 1] < ZERO_LENGTH for i in range(lo + 1, hi)):
                pairs.add(frozenset((a.name, b.name)))
    return frozenset(pairs)


def _urdf_shape(g: Any, pose: np.ndarray, name: str) -> Shape:
    """One URDF collision element as a convex shape (a mesh's hull, scaled per axis)."""
    if g.kind == "box":
        return Shape.box(g.size, pose, name)
    if g.kind == "sphere":
        return Shape.sphere(g.size[0], pose, name)
    if g.kind in ("cylinder", "capsule"):
        return getattr(Shape, g.kind)(g.size[0], g.size[1], pose, name)

    m = load_mesh(g.filename, name)
    return Shape.convex(np.asarray(m.vertices, dtype=float) * np.asarray(g.size, dtype=float), pose, name)
