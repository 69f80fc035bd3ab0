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

Meshes: a non-convex mesh is replaced by its convex hull, which contains it — an over-approximation
of the solid, so clearance can only be under-estimated (conservative). Pass convex pieces
(:meth:`Shape.mesh_pieces`) for a tighter fit. Overlapping BVH meshes report distance 0 in FCL
instead of a depth, so no BVH model is used. Convex hulls need scipy (trimesh uses it).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import trimesh
from numba import njit

from .checks import check_array, check_scalar, check_transform
from .errors import InputError

__all__ = [
    "SHAPE_KINDS", "Shape", "Body", "ClearanceOptions", "PairDistance", "Clearance", "ClearanceScene",
    "load_mesh", "sample_points",
]

log = logging.getLogger("ftplan.collision")

#: Shape kinds. Cylinders and capsules have their axis along the shape's local z and are centred.
SHAPE_KINDS = ("box", "cylinder", "sphere", "capsule", "convex")

_MESH_SUFFIXES = (".stl", ".obj", ".ply")


# --------------------------------------------------------------------------------------------
# Shapes and bodies
# --------------------------------------------------------------------------------------------

def _check_pose(pose: Any, name: str) -> np.ndarray:
    if pose is None:
        return np.eye(4)
    T = check_transform(pose, name)
    if T.shape != (4, 4):
        raise InputError(f"{name}: expected one (4, 4) homogeneous transform, got shape {T.shape}")
    return T.copy()


def _check_name(name: Any, what: str) -> str:
    if not isinstance(name, str) or not name:
        raise InputError(f"{what}: expected a non-empty string, got {name!r}")
    return name


@dataclass(frozen=True, eq=False)
class Shape:
    """One convex shape with a fixed pose ``pose (4, 4)`` [m] in its parent (body) frame.

    Build shapes with the class methods. Sizes are in metres: ``extents (3,)`` full box edge lengths;
    ``radius``; ``length`` the full length of a cylinder, or of a capsule's cylindrical part (the
    distance between its cap centres; overall length ``length + 2 radius``). A ``convex`` shape keeps
    its hull ``vertices (V, 3)`` and outward ``faces (F, 3)`` in the shape frame. ``group`` names the
    mesh that convex pieces came from (excluding the group excludes every piece).
    """

    kind: str
    name: str
    pose: np.ndarray
    extents: np.ndarray | None = None
    radius: float = 0.0
    length: float = 0.0
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    group: str = ""

    def __post_init__(self) -> None:
        name = _check_name(self.name, "shape name")
        if self.kind not in SHAPE_KINDS:
            raise InputError(f"{name}.kind: expected one of {', '.join(SHAPE_KINDS)}, got {self.kind!r}")
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("pose", _check_pose(self.pose, f"{name}.pose"))
        if self.kind == "box":
            e = check_array(self.extents, f"{name}.extents", (3,), allow_batch=False)
            if np.any(e <= 0):
                raise InputError(f"{name}.extents: expected three positive edge lengths [m], got {e.tolist()}")
            set_("extents", e.copy())
        if self.kind in ("cylinder", "sphere", "capsule"):
            set_("radius", check_scalar(self.radius, f"{name}.radius", positive=True))
        if self.kind in ("cylinder", "capsule"):
            set_("length", check_scalar(self.length, f"{name}.length", positive=True))
        if self.kind == "convex":
            if self.vertices is None or self.faces is None:
                raise InputError(f"{name}: a convex shape needs vertices and faces (use Shape.convex or Shape.mesh)")
            V = check_array(self.vertices, f"{name}.vertices", (3,))
            F = np.asarray(self.faces)
            if V.ndim != 2 or len(V) < 4 or F.ndim != 2 or F.shape[1] != 3 or len(F) < 4:
                raise InputError(f"{name}.vertices/faces: expected a closed hull (≥ 4 vertices (V, 3), ≥ 4 faces (F, 3)), "
                                 f"got {V.shape} and {F.shape}")
            set_("vertices", V.copy())
            set_("faces", F.astype(np.int64))

    # -- constructors ------------------------------------------------------------------------
    @classmethod
    def box(cls, extents: Any, pose: Any = None, name: str = "box") -> "Shape":
        """Box with full edge lengths ``extents (3,)`` [m], centred on its frame."""
        return cls("box", name, pose, extents=extents)

    @classmethod
    def cylinder(cls, radius: float, length: float, pose: Any = None, name: str = "cylinder") -> "Shape":
        """Cylinder of ``radius`` and full ``length`` [m] along local z, centred."""
        return cls("cylinder", name, pose, radius=radius, length=length)

    @classmethod
    def sphere(cls, radius: float, pose: Any = None, name: str = "sphere") -> "Shape":
        """Sphere of ``radius`` [m] centred on its frame."""
        return cls("sphere", name, pose, radius=radius)

    @classmethod
    def capsule(cls, radius: float, length: float, pose: Any = None, name: str = "capsule") -> "Shape":
        """Capsule: the points within ``radius`` of a segment of ``length`` [m] along local z, centred."""
        return cls("capsule", name, pose, radius=radius, length=length)

    @classmethod
    def convex(cls, points: Any, pose: Any = None, name: str = "convex", *, group: str = "") -> "Shape":
        """The convex hull of ``points (n, 3)`` [m, shape frame]."""
        P = check_array(points, f"{name}.points", (3,))
        if P.ndim != 2 or len(P) < 4:
            raise InputError(f"{name}.points: expected at least 4 points of shape (n, 3), got {P.shape}")
        hull = _hull(P, f"{name}.points")
        return cls("convex", name, pose, vertices=hull.vertices, faces=hull.faces, group=group)

    @classmethod
    def mesh(cls, source: "str | os.PathLike[str] | trimesh.Trimesh", pose: Any = None, name: str = "mesh", *,
             scale: float = 1.0) -> "Shape":
        """The convex hull of a mesh (an STL/OBJ/PLY path or a ``trimesh.Trimesh``), ``scale`` m per
        file unit (1e-3 for a file in mm). The hull contains the mesh: clearance is conservative."""
        m = load_mesh(source, f"{name}.source", scale=scale)
        return cls.convex(m.vertices, pose, name)

    @classmethod
    def mesh_pieces(cls, pieces: Sequence[Any], pose: Any = None, name: str = "mesh", *,
                    scale: float = 1.0) -> list["Shape"]:
        """Shapes ``name#0, name#1, …`` (group ``name``) from convex pieces: meshes, paths or point
        arrays ``(n, 3)``. Each piece is replaced by its convex hull (exact for a convex piece)."""
        if isinstance(pieces, (str, os.PathLike, trimesh.Trimesh)) or len(pieces) == 0:
            raise InputError(f"{name}.pieces: expected a non-empty list of convex pieces, got {type(pieces).__name__}")
        out = []
        for i, piece in enumerate(pieces):
            where = f"{name}.pieces[{i}]"
            if isinstance(piece, (str, os.PathLike, trimesh.Trimesh)):
                pts = np.asarray(load_mesh(piece, where, scale=scale).vertices, dtype=np.float64)
            else:
                pts = check_array(piece, where, (3,)) * check_scalar(scale, f"{name}.scale", positive=True)
            out.append(cls.convex(pts, pose, f"{name}#{i}", group=name))
        return out

    @classmethod
    def from_spec(cls, spec: Mapping[str, Any]) -> "Shape | list[Shape]":
        """A shape from a mapping (e.g. a problem-file table): ``kind`` (box, cylinder, sphere,
        capsule, mesh), ``name``, optional ``pose`` (4×4 nested list), and the kind's sizes
        (``extents``; ``radius``; ``radius`` + ``length``; ``path`` [+ ``scale``])."""
        if not isinstance(spec, Mapping):
            raise InputError(f"shape spec: expected a mapping with a 'kind', got {type(spec).__name__}")
        params = {"box": ("extents",), "cylinder": ("radius", "length"), "sphere": ("radius",),
                  "capsule": ("radius", "length"), "mesh": ("path",)}
        kind = spec.get("kind")
        name = spec.get("name", str(kind))
        if kind not in params:
            raise InputError(f"{name}.kind: expected one of {', '.join(params)}, got {kind!r}")
        optional = {"kind", "name", "pose"} | ({"scale"} if kind == "mesh" else set())
        unknown = set(spec) - optional - set(params[kind])
        if unknown:
            raise InputError(f"{name}: unknown field(s) {sorted(unknown)} for a {kind} (expected {list(params[kind])})")
        missing = [k for k in params[kind] if k not in spec]
        if missing:
            raise InputError(f"{name}: a {kind} needs {missing}")
        pose = spec.get("pose")
        if kind == "mesh":
            return cls.mesh(spec["path"], pose, name, scale=spec.get("scale", 1.0))
        return getattr(cls, kind)(*(spec[k] for k in params[kind]), pose=pose, name=name)

    def to_trimesh(self, sections: int = 64) -> trimesh.Trimesh:
        """A triangle mesh of the shape in its parent frame (curved shapes faceted, inscribed)."""
        if self.kind == "box":
            m = trimesh.creation.box(self.extents)
        elif self.kind == "cylinder":
            m = trimesh.creation.cylinder(self.radius, self.length, sections=sections)
        elif self.kind == "sphere":
            m = trimesh.creation.icosphere(4, self.radius)
        elif self.kind == "capsule":
            m = trimesh.creation.capsule(self.length, self.radius, count=[sections, sections])
        else:
            m = trimesh.Trimesh(self.vertices, self.faces, process=False)
        m.apply_transform(self.pose)
        return m


def load_mesh(source: "str | os.PathLike[str] | trimesh.Trimesh", name: str = "source", *,
              scale: float = 1.0) -> trimesh.Trimesh:
    """A triangle mesh from an STL/OBJ/PLY file or a ``trimesh.Trimesh`` (copied), scaled by ``scale``."""
    scale = check_scalar(scale, name.rsplit(".", 1)[0] + ".scale", positive=True)
    m: Any
    if isinstance(source, trimesh.Trimesh):
        m = source.copy()
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if path.suffix.lower() not in _MESH_SUFFIXES:
            raise InputError(f"{name}: expected a mesh file ({', '.join(_MESH_SUFFIXES)}), got {str(path)!r}")
        if not path.is_file():
            raise InputError(f"{name}: mesh file not found: {str(path)!r}")
        try:
            m = trimesh.load(path, force="mesh")
        except Exception as exc:  # trimesh raises many types on malformed files
            raise InputError(f"{name}: could not read mesh file {str(path)!r} ({exc})") from None
    else:
        raise InputError(f"{name}: expected a mesh path or a trimesh.Trimesh, got {type(source).__name__}")
    if not isinstance(m, trimesh.Trimesh) or len(m.vertices) < 4 or len(m.faces) == 0:
        raise InputError(f"{name}: expected a triangle mesh with at least 4 vertices, got an empty or non-mesh geometry")
    if not np.all(np.isfinite(m.vertices)):
        raise InputError(f"{name}: the mesh has non-finite vertex coordinates")
    if scale != 1.0:
        m.apply_scale(scale)
    return m


def _hull(points: np.ndarray, name: str) -> trimesh.Trimesh:
    try:
        with np.errstate(invalid="ignore", divide="ignore"):  # trimesh divides by a flat hull's zero volume
            hull = trimesh.convex.convex_hull(points)
            volume = float(hull.volume) if len(hull.faces) >= 4 else 0.0
    except Exception as exc:  # scipy's QhullError for flat or repeated points
        raise InputError(f"{name}: cannot build a convex hull (are the points flat or repeated?) ({exc})") from None
    scale = float(np.ptp(points, axis=0).max())
    if not volume > 1e-12 * scale**3:
        raise InputError(f"{name}: the convex hull is flat (zero volume); a solid shape is needed")
    return hull


def _flatten(shapes: Iterable[Any]) -> list[Shape]:
    out: list[Shape] = []
    for s in shapes:
        if isinstance(s, Shape):
            out.append(s)
        elif isinstance(s, Iterable) and not isinstance(s, (str, bytes)):
            out.extend(_flatten(s))
        else:
            raise InputError(f"shapes: expected Shape objects (or lists of them), got {type(s).__name__}")
    return out


@dataclass(frozen=True, eq=False)
class Body:
    """A named rigid set of shapes. Shape poses are in the body's frame: the tool frame for a gripper,
    the world frame for a target or an obstacle. ``shapes`` may nest lists (e.g. mesh pieces)."""

    name: str
    shapes: tuple[Shape, ...]

    def __post_init__(self) -> None:
        _check_name(self.name, "body name")
        shapes = tuple(_flatten([self.shapes] if isinstance(self.shapes, Shape) else self.shapes))
        if not shapes:
            raise InputError(f"{self.name}.shapes: expected at least one shape")
        names = [s.name for s in shapes]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InputError(f"{self.name}.shapes: shape names must be unique in a body, repeated: {dup}")
        object.__setattr__(self, "shapes", shapes)

    def shape(self, name: str) -> Shape:
        """The shape called ``name``."""
        for s in self.shapes:
            if s.name == name:
                return s
        raise InputError(f"{self.name}: no shape named {name!r} (has {[s.name for s in self.shapes]})")

    def transformed(self, T: Any, name: str | None = None) -> "Body":
        """This body moved by ``T (4, 4)``: every shape pose becomes ``T @ pose``."""
        T = _check_pose(T, "T")
        return Body(name or self.name, tuple(_replace_pose(s, T @ s.pose) for s in self.shapes))


def _replace_pose(s: Shape, pose: np.ndarray) -> Shape:
    return Shape(s.kind, s.name, pose, extents=s.extents, radius=s.radius, length=s.length,
                 vertices=s.vertices, faces=s.faces, group=s.group)


# --------------------------------------------------------------------------------------------
# Surface samples (for the optimizer's own smooth surrogate)
# --------------------------------------------------------------------------------------------

def sample_points(body: "Body | Shape", spacing: float, *, seed: int = 0) -> np.ndarray:
    """Surface points ``(M, 3)`` [m] of a body (or a shape) in the body's frame, about one per
    ``spacing²`` of area (at least one per shape), seeded. Curved surfaces are sampled on a facet
    mesh and projected back onto the exact sphere, cylinder side or capsule."""
    spacing = check_scalar(spacing, "spacing", positive=True)
    shapes = (body,) if isinstance(body, Shape) else body.shapes
    rng = np.random.default_rng(seed)
    out = []
    for s in shapes:
        local = _replace_pose(s, np.eye(4)).to_trimesh()
        n = max(1, math.ceil(local.area / spacing**2))
        P, _ = trimesh.sample.sample_surface(local, n, seed=rng)
        P = np.asarray(P, dtype=np.float64)
        if s.kind == "sphere":
            P *= s.radius / np.linalg.norm(P, axis=1, keepdims=True)
        elif s.kind == "cylinder":
            side = np.abs(P[:, 2]) < 0.5 * s.length * (1 - 1e-9)
            rho = np.hypot(P[side, 0], P[side, 1])
            P[side, :2] *= (s.radius / rho)[:, None]
        elif s.kind == "capsule":
            axis = np.zeros_like(P)
            axis[:, 2] = np.clip(P[:, 2], -0.5 * s.length, 0.5 * s.length)
            r = P - axis
            P = axis + r * (s.radius / np.linalg.norm(r, axis=1, keepdims=True))
        out.append(P @ s.pose[:3, :3].T + s.pose[:3, 3])
    return np.concatenate(out)


# --------------------------------------------------------------------------------------------
# Results and options
# --------------------------------------------------------------------------------------------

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


class _Solid:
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
        self.geom = geom
        self.obj = fcl.CollisionObject(geom, fcl.Transform())
        self.R = np.eye(3)
        self.t = np.zeros(3)
        self.place(shape.pose)

    def place(self, T_world_shape: np.ndarray) -> None:
        self.R = np.ascontiguousarray(T_world_shape[:3, :3], dtype=np.float64)
        self.t = np.ascontiguousarray(T_world_shape[:3, 3], dtype=np.float64)
        self.obj.setTransform(fcl.Transform(self.R, self.t))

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


def _sep(A: _Solid, B: _Solid, N: np.ndarray) -> np.ndarray:
    """Separation of B from A along each unit row of N (pointing from A to B): −h_A(n) − h_B(−n)."""
    return -A.h(N) - B.h(-N)


# Kinds of cores for the compiled kernels.
_K_BOX, _K_POINT, _K_CYL, _K_SEG, _K_HULL = 0, 1, 2, 3, 4


@njit(cache=True)
def _support_nb(kind, R, t, p, V, d):
    """Support point of a core in the world frame: argmax over the core of d·x. ``p`` = box half
    extents, or (radius, half length, 0) for a cylinder, (0, half length, 0) for a segment."""
    dl = R.T @ d
    x = np.zeros(3)
    if kind == _K_BOX:
        for i in range(3):
            x[i] = p[i] if dl[i] >= 0.0 else -p[i]
    elif kind == _K_SEG:
        x[2] = p[1] if dl[2] >= 0.0 else -p[1]
    elif kind == _K_CYL:
        rho = math.sqrt(dl[0] * dl[0] + dl[1] * dl[1])
        if rho > 1e-300:
            x[0] = p[0] * dl[0] / rho
            x[1] = p[0] * dl[1] / rho
        x[2] = p[1] if dl[2] >= 0.0 else -p[1]
    elif kind == _K_HULL:
        best, j = -np.inf, 0
        for i in range(V.shape[0]):
            v = V[i, 0] * dl[0] + V[i, 1] * dl[1] + V[i, 2] * dl[2]
            if v > best:
                best, j = v, i
        x[:] = V[j]
    return t + R @ x


@njit(cache=True)
def _affine_min(W, idx, m):
    """Minimum-norm point of the affine hull of rows ``W[idx[:m]]`` and its barycentric weights;
    ok = False when the points are affinely dependent (that face is covered by a smaller one)."""
    lam = np.zeros(m)
    P0 = W[idx[0]]
    if m == 1:
        lam[0] = 1.0
        return True, P0.copy(), lam
    Q = np.zeros((m - 1, 3))
    Rt = np.zeros((m - 1, m - 1))  # d_i = sum_j Rt[i, j] q_j, j <= i
    for i in range(m - 1):
        d = W[idx[i + 1]] - P0
        nd = math.sqrt(d @ d)
        r = d.copy()
        for j in range(i):
            c = r @ Q[j]
            Rt[i, j] = c
            r = r - c * Q[j]
        nr = math.sqrt(r @ r)
        if nr <= 1e-10 * nd or nd == 0.0:
            return False, P0.copy(), lam
        Q[i] = r / nr
        Rt[i, i] = nr
    c = np.zeros(m - 1)
    x = P0.copy()
    for j in range(m - 1):
        c[j] = -(P0 @ Q[j])
        x = x + c[j] * Q[j]
    mu = np.zeros(m - 1)
    for j in range(m - 2, -1, -1):  # sum_{i >= j} mu_i Rt[i, j] = c_j
        acc = c[j]
        for i in range(j + 1, m - 1):
            acc -= mu[i] * Rt[i, j]
        mu[j] = acc / Rt[j, j]
    lam[0] = 1.0 - mu.sum()
    lam[1:] = mu
    return True, x, lam


@njit(cache=True)
def _min_norm_nb(W, k):
    """Point of minimum norm in the convex hull of rows ``W[:k]`` (k ≤ 4): every face is tried, a
    face's affine minimiser counts when its weights are ≥ 0, the smallest one wins (the optimum lies
    inside some face). Returns (x, keep mask, weights over W[:k])."""
    best_x = W[0].copy()
    best_n2 = best_x @ best_x
    best_mask = 1
    best_lam = np.zeros(k)
    best_lam[0] = 1.0
    idx = np.zeros(4, dtype=np.int64)
    for m in range(1, k + 1):
        for mask in range(1, 1 << k):
            cnt = 0
            for i in range(k):
                if mask >> i & 1:
                    idx[cnt] = i
                    cnt += 1
            if cnt != m:
                continue
            ok, x, lam = _affine_min(W, idx, m)
            if not ok or lam.min() < -1e-12:
                continue
            n2 = x @ x
            if n2 < best_n2 * (1.0 - 1e-12):
                best_x, best_n2, best_mask = x, n2, mask
                best_lam = np.zeros(k)
                s = 0.0
                for i in range(m):
                    s += max(lam[i], 0.0)
                for i in range(m):
                    best_lam[idx[i]] = max(lam[i], 0.0) / s
    return best_x, best_mask, best_lam


@njit(cache=True)
def _gjk_nb(ka, Ra, ta, pa_, Va, kb, Rb, tb, pb_, Vb, n0, tol, max_iter):
    """GJK distance between two cores, warm-started along ``n0`` (from A to B).

    Returns (separated, lower, upper, n, pa, pb): ``lower`` a certified lower bound on the core
    distance (the separation along the unit ``n``, from A to B), ``upper = |pa − pb|`` a realised
    distance between core points ``pa``, ``pb``; separated = False when the cores touch or overlap."""
    W = np.zeros((4, 3))
    WA = np.zeros((4, 3))
    WB = np.zeros((4, 3))
    WA[0] = _support_nb(ka, Ra, ta, pa_, Va, n0)
    WB[0] = _support_nb(kb, Rb, tb, pb_, Vb, -n0)
    W[0] = WA[0] - WB[0]
    k = 1
    lam = np.zeros(4)
    lam[0] = 1.0
    v = W[0].copy()
    best_lb = -np.inf
    best_n = n0.copy()
    eps = 1e-12
    for _ in range(max_iter):
        vn = math.sqrt(v @ v)
        if vn <= eps:
            break
        a = _support_nb(ka, Ra, ta, pa_, Va, -v)
        b = _support_nb(kb, Rb, tb, pb_, Vb, v)
        w = a - b
        lb = (w @ v) / vn
        if lb > best_lb:
            best_lb = lb
            best_n = -v / vn
        if vn - best_lb <= tol:
            break
        dup = False
        for i in range(k):
            if np.all(np.abs(W[i] - w) <= 1e-15 * (1.0 + np.abs(w))):
                dup = True
        if dup or k == 4:
            break
        W[k], WA[k], WB[k] = w, a, b
        k += 1
        v, mask, lw = _min_norm_nb(W, k)
        j = 0
        for i in range(k):
            if mask >> i & 1:
                W[j], WA[j], WB[j], lam[j] = W[i], WA[i], WB[i], lw[i]
                j += 1
        k = j
        if k == 4:  # the origin is inside a tetrahedron of A − B
            v = np.zeros(3)
    pa = np.zeros(3)
    pb = np.zeros(3)
    for i in range(k):
        pa += lam[i] * WA[i]
        pb += lam[i] * WB[i]
    vn = math.sqrt(v @ v)
    separated = vn > eps and best_lb > 0.0
    return separated, max(best_lb, 0.0) if separated else 0.0, vn, best_n, pa, pb


@dataclass
class _Gjk:
    separated: bool
    lower: float   # certified lower bound on the core distance (when separated)
    upper: float   # a realised core distance
    n: np.ndarray  # unit direction from A to B achieving ``lower``
    pa: np.ndarray  # core points
    pb: np.ndarray


def _gjk(A: "_Solid", B: "_Solid", n0: np.ndarray, tol: float, max_iter: int) -> _Gjk:
    out = _gjk_nb(A.code, A.R, A.t, A.p, A.Vc, B.code, B.R, B.t, B.p, B.Vc,
                  np.ascontiguousarray(n0, dtype=np.float64), float(tol), int(max_iter))
    return _Gjk(*out)


def _perp(D: np.ndarray) -> np.ndarray:
    """A unit vector orthogonal to every row of D (rows of rank ≤ 2)."""
    if len(D) == 0:
        return np.array([1.0, 0.0, 0.0])
    _, _, vt = np.linalg.svd(np.vstack([D, np.zeros((3 - min(len(D), 2), 3))]))
    return vt[-1]


def _pair_distance(A: _Solid, B: _Solid, opt: ClearanceOptions) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, bool]:
    """Signed distance of B from A: (distance, point on A, point on B, unit normal A→B, certified)."""
    tol = opt.tol
    rr = A.radius + B.radius
    if A.kind == "sphere" and B.kind == "sphere":  # closed form (FCL's EPA hangs on deep overlaps)
        c = B.t - A.t
        d = float(np.linalg.norm(c))
        n = c / d if d > 0 else np.array([1.0, 0.0, 0.0])
        return d - rr, A.t + A.radius * n, B.t - B.radius * n, n, True

    req = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
    res = fcl.DistanceResult()  # fresh: a reused result keeps its old minimum
    dd = float(fcl.distance(A.obj, B.obj, req, res))
    p1, p2 = (np.asarray(p, dtype=np.float64) for p in res.nearest_points)
    N0 = _unit_rows(np.array([p2 - p1, B.centre() - A.centre(), [1.0, 0.0, 0.0]]))[:2]
    N = np.vstack([N0, -N0])
    s = _sep(A, B, N)
    i = int(np.argmax(s))
    best, best_n = float(s[i]), N[i]
    upper = max(dd, math.sqrt(float((p2 - p1) @ (p2 - p1))))
    if dd >= 0.0 and upper - best <= tol:  # FCL's answer, certified by the support functions
        return best, p1, p2, best_n, True
    log.debug("fcl %s/%s vs %s/%s: fcl %.12g, certified lower bound %.12g; refining", A.body, A.name, B.body, B.name, dd, best)

    g = _gjk(A, B, best_n, tol, opt.max_iter)
    if g.separated:  # the cores are apart: GJK's nearest points, the best certified lower bound
        if g.lower - rr >= best:
            best, best_n = g.lower - rr, g.n
        pa, pb = g.pa + A.radius * g.n, g.pb - B.radius * g.n
        return best, pa, pb, best_n, (g.upper - rr) - best <= tol

    # The cores touch or overlap.
    if A.kind in ("sphere", "capsule") and B.kind in ("sphere", "capsule"):
        # point/segment cores: their Minkowski difference is flat, so the core distance is 0 exactly
        n = _perp(np.vstack([A.edges(), B.edges()]))
        if float(_sep(A, B, -n[None])[0]) > float(_sep(A, B, n[None])[0]):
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
    s = _sep(A, B, N)
    i = int(np.argmax(s))
    if s[i] >= best:
        best, best_n = float(s[i]), N[i]
    pa = A.support(best_n) + A.radius * best_n
    pb = B.support(-best_n) - B.radius * best_n
    # a point inside a cylinder is deepest along the axis or radially: those two are complete
    point_cyl = {A.kind, B.kind} == {"sphere", "cylinder"}
    return best, pa, pb, best_n, bool(A.polytope and B.polytope and crosses or point_cyl)


def _radial(A: _Solid, B: _Solid) -> np.ndarray:
    """For a cylinder A: the direction from its axis towards B's centre, else nothing (0, 3)."""
    if A.kind != "cylinder":
        return _EMPTY
    c = B.centre() - A.t
    z = A.R[:, 2]
    return (c - (c @ z) * z)[None]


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
        self._gripper = [_Solid(s, self.gripper.name) for s in self.gripper.shapes]
        self._T_tool_shape = [s.pose for s in self.gripper.shapes]
        self._world = [(b.name, [_Solid(s, b.name) for s in b.shapes]) for b in (self.target, *self.obstacles)]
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
        T = _check_pose(T_world_tool, "T_world_tool")
        return self._query(T, self._check_exclude(exclude))

    def clearances(self, T_world_tool: Any, *, exclude: Iterable[str] | None = None) -> np.ndarray:
        """Overall signed minimum distance ``(N,)`` [m] for tool poses ``(N, 4, 4)``."""
        T = check_transform(T_world_tool, "T_world_tool")
        if T.ndim != 3:
            raise InputError(f"T_world_tool: expected shape (N, 4, 4), got {T.shape}")
        ex = self._check_exclude(exclude)
        return np.array([self._query(Ti, ex).distance for Ti in T], dtype=np.float64)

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
                    d, pg, po, n, ok = _pair_distance(g, other, self.options)
                    pairs.append(PairDistance(g.name, body, other.name, d, pg, po, n, ok))
                    by_body[body] = min(by_body[body], d)
        closest = min(pairs, key=lambda p: p.distance) if pairs else None
        dist = closest.distance if closest is not None else math.inf
        return Clearance(dist, by_body, closest, tuple(pairs), bool(dist <= 0.0), all(p.certified for p in pairs))
