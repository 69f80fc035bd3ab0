"""Collision shapes and bodies (trimesh for meshes): boxes, cylinders, spheres, capsules and convex
polytopes (the convex hull of a mesh, or a list of convex pieces), each with a pose in its body's
frame, and :class:`Body`, a named rigid set of them. :mod:`robot.collision` measures clearance
between bodies.

Meshes: a non-convex mesh is replaced by its convex hull, which contains it — an over-approximation
of the solid, so clearance can only be under-estimated (conservative). Pass convex pieces
(:meth:`Shape.mesh_pieces`) for a tighter fit. Convex hulls need scipy (trimesh uses it).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.checks import check_array, check_scalar, check_transform, special_file
from robot.core.errors import InputError

if TYPE_CHECKING:
    import trimesh

__all__ = ["SHAPE_KINDS", "SPEC_KINDS", "MESH_SUFFIXES", "Shape", "Body", "load_mesh", "sample_points"]

#: Shape kinds. Cylinders and capsules have their axis along the shape's local z and are centred.
SHAPE_KINDS = ("box", "cylinder", "sphere", "capsule", "convex")
#: The kinds a shape *spec* (a problem file's shape table, :meth:`Shape.from_spec`) may name; a
#: ``mesh`` becomes a ``convex`` shape (its hull).
SPEC_KINDS = ("box", "cylinder", "sphere", "capsule", "mesh")
#: Mesh files ftplan reads.
MESH_SUFFIXES = (".stl", ".obj", ".ply")


# --------------------------------------------------------------------------------------------
# Shapes and bodies
# --------------------------------------------------------------------------------------------

def check_pose(pose: Any, name: str) -> np.ndarray:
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
        set_ = lambda k, v: object.__setattr__(self, k, v)
        set_("pose", check_pose(self.pose, f"{name}.pose"))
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
        import trimesh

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
        import trimesh

        if self.kind == "box":
            m = trimesh.creation.box(self.extents)
        elif self.kind == "cylinder":  # built at unit radius, then scaled: trimesh merges vertices closer than 1e-8
            m = trimesh.creation.cylinder(1.0, self.length / self.radius, sections=sections)
            m.apply_scale(self.radius)
        elif self.kind == "sphere":
            m = trimesh.creation.icosphere(4, 1.0)
            m.apply_scale(self.radius)
        elif self.kind == "capsule":
            m = trimesh.creation.capsule(self.length / self.radius, 1.0, count=[sections, sections])
            m.apply_scale(self.radius)
        else:
            m = trimesh.Trimesh(self.vertices, self.faces, process=False)
        m.apply_transform(self.pose)
        return m


def load_mesh(source: "str | os.PathLike[str] | trimesh.Trimesh", name: str = "source", *,
              scale: float = 1.0) -> trimesh.Trimesh:
    """A triangle mesh from an STL/OBJ/PLY file or a ``trimesh.Trimesh`` (copied), scaled by ``scale``
    (m per file unit). The scaled mesh must span between 1 µm and 10 km."""
    import trimesh

    scale = check_scalar(scale, name.rsplit(".", 1)[0] + ".scale", positive=True)
    m: Any
    if isinstance(source, trimesh.Trimesh):
        m = source.copy()
    elif isinstance(source, (str, os.PathLike)):
        m = _read_mesh(Path(source), name)
    else:
        raise InputError(f"{name}: expected a mesh path or a trimesh.Trimesh, got {type(source).__name__}")
    if not isinstance(m, trimesh.Trimesh) or len(m.vertices) < 4 or len(m.faces) == 0:
        raise InputError(f"{name}: expected a triangle mesh with at least 4 vertices, got an empty or non-mesh geometry")
    if not np.all(np.isfinite(m.vertices)):
        raise InputError(f"{name}: the mesh has non-finite vertex coordinates")
    span = float(np.ptp(np.asarray(m.vertices, dtype=np.float64), axis=0).max()) * scale
    if not 1e-6 <= span <= 1e4:
        raise InputError(f"{name.rsplit('.', 1)[0]}.scale: the mesh would span {span:.3g} m with scale {scale:g} "
                         "(expected 1 µm to 10 km: the file's units × scale = metres)", argument="scale")
    if scale != 1.0:
        m.apply_scale(scale)
    return m


def _read_mesh(path: Path, name: str) -> Any:
    import trimesh

    if path.suffix.lower() not in MESH_SUFFIXES:
        raise InputError(f"{name}: expected a mesh file ({', '.join(MESH_SUFFIXES)}), got {str(path)!r}")
    kind = special_file(path)  # never opened: a FIFO would block the reader
    if kind:
        raise InputError(f"{name}: {str(path)!r} is {kind}, not a regular file (expected an STL/OBJ/PLY file)")
    if not path.is_file():
        raise InputError(f"{name}: mesh file not found: {str(path)!r}")
    if path.suffix.lower() == ".stl":
        _check_stl(path, name)
    try:
        return trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many types on malformed files
        raise InputError(f"{name}: could not read mesh file {str(path)!r} ({type(exc).__name__}: {exc})") from None


def _check_stl(path: Path, name: str) -> None:
    """A binary STL's size must match its triangle count (84 + 50·n bytes): a truncated file is
    named as such rather than handed to trimesh's text reader."""
    with open(path, "rb") as fh:
        head = fh.read(84)
    size = path.stat().st_size
    if head[:5].lower() == b"solid" and b"facet" in open(path, "rb").read(4096):
        return  # ASCII STL
    if len(head) < 84:
        raise InputError(f"{name}: {path.name} is not an STL file ({size} bytes, shorter than a binary STL header)")
    n = int.from_bytes(head[80:84], "little")
    if size != 84 + 50 * n:
        raise InputError(f"{name}: {path.name} is a truncated or malformed binary STL ({size:,} bytes, but its header "
                         f"announces {n:,} triangles = {84 + 50 * n:,} bytes)")


def _hull(points: np.ndarray, name: str) -> trimesh.Trimesh:
    import trimesh

    P = np.asarray(points, dtype=np.float64)
    extent = float(np.ptp(P, axis=0).max())
    sv = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    if not extent > 0 or len(sv) < 3 or sv[2] <= 1e-9 * max(sv[0], 1e-300):
        raise InputError(f"{name}: the points are flat (all in one plane or on one line): a solid shape is needed")
    try:
        with np.errstate(invalid="ignore", divide="ignore"):  # trimesh divides by a flat hull's zero volume
            hull = trimesh.convex.convex_hull(P)
            volume = float(hull.volume) if len(hull.faces) >= 4 else 0.0
    except Exception as exc:  # scipy's QhullError for degenerate points
        raise InputError(f"{name}: cannot build a convex hull ({type(exc).__name__}: {exc})") from None
    if not volume > 1e-12 * extent**3:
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
        T = check_pose(T, "T")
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
    import trimesh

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


