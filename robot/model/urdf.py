"""URDF import of a 6-revolute-joint serial chain: joints, constant transforms and link geometry.

The file is read with `yourdfpy <https://github.com/clemense/yourdfpy>`_: maintained, small (pure
Python over lxml), tolerant of the URDFs found in the wild, its meshes are trimesh objects (which
ftplan already uses), and it serves as the URDF reader of other planning tools. ftplan takes only the
parsed model from it (joints, origins, geometry) and computes the kinematics itself.

Conventions (URDF semantics). A joint's ``origin`` maps its parent link's frame to the joint frame
at q = 0; the joint turns its child link by ``Rot(axis, q)`` in that frame, so the child link frame
is ``origin · Rot(axis, q)``. Along the chain base_link → tip_link with movable joints 1..6,

    fk(q) = fixed[0] · Rot(a1, q1) · fixed[1] · Rot(a2, q2) ⋯ fixed[5] · Rot(a6, q6) · fixed[6],

where **fixed[k]** (k = 0..5) maps *frame k* to joint k+1's frame at q = 0: the product of the
origins of the fixed joints between them and then joint k+1's own origin; fixed[6] maps frame 6 to
tip_link (the fixed joints after joint 6). *Frame 0* is base_link, *frame k* (k = 1..6) is the
child link of joint k (which moves with joints 1..k). Lengths in metres, angles in radians.

Mesh filenames ``package://NAME/rest`` resolve to ``DIR/rest`` for the first folder DIR named NAME
found upwards from the URDF's folder (an ancestor named NAME or an ancestor's child named NAME),
then under the ``share`` folders of installed cmeel packages (``<site-packages>/cmeel.prefix/share``,
where example-robot-data puts its robots), ``$AMENT_PREFIX_PATH/*/share`` and ``$ROS_PACKAGE_PATH``.
That first folder is the package: a file missing from it is an error, never taken from another copy.
"""

from __future__ import annotations

import importlib.metadata
import io
import math
import os
import sys
import urllib.parse
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from robot.core.checks import check_joints, special_file
from robot.core.errors import InputError

__all__ = ["LinkGeometry", "UrdfChain", "UrdfJoint", "cmeel_share_dirs", "example_robot_data_dir", "load_urdf",
           "mesh_filename_handler"]

#: Joint types ftplan accepts as one of the 6 joints (URDF ``continuous`` = revolute without limits).
REVOLUTE = ("revolute", "continuous")


def _frozen(a: Any, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.array(a, dtype=np.float64).reshape(shape)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class UrdfJoint:
    """One of the chain's 6 revolute joints as the URDF gives it.

    ``origin (4, 4)`` parent link -> joint frame at q = 0; ``axis (3,)`` unit axis in the joint frame;
    ``lower``/``upper`` [rad] the URDF limits (``-inf``/``inf`` for continuous joints); ``velocity``
    [rad/s] the URDF velocity limit (``nan`` if the file gives none).
    """

    name: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    parent: str
    child: str


@dataclass(frozen=True, eq=False)
class LinkGeometry:
    """One ``<collision>`` or ``<visual>`` element of a link.

    ``kind`` is "mesh", "box", "cylinder", "sphere" or "capsule"; ``origin (4, 4)`` places it in the
    frame of ``link``; ``size`` [m] is box (x, y, z), cylinder/capsule (radius, length), sphere
    (radius,), or a mesh's scale (sx, sy, sz) (dimensionless); ``filename`` the mesh file's absolute
    path (None for primitives); ``role`` "collision" or "visual".
    """

    link: str
    kind: str
    origin: np.ndarray
    size: tuple[float, ...]
    filename: str | None
    role: str


@dataclass(frozen=True, eq=False)
class UrdfChain:
    """The 6R chain base_link -> tip_link of a URDF file (see the module docstring for ``fixed``).

    ``joints`` the 6 movable joints in order; ``fixed`` 7 constant ``(4, 4)`` transforms; ``geometry``
    the collision and visual elements of every link rigidly attached to the chain (the links on it,
    base and tip included, and the links hanging off them through fixed joints only; links behind
    other movable joints, e.g. gripper fingers, are left out). ``link_frames`` maps each of those
    links to ``(k, T)``: the link moves with frame k (0 = base_link, k = child of joint k) and
    ``T (4, 4)`` is its pose in frame k, so its pose in base_link is ``frames(q)[..., k, :, :] · T``.
    """

    path: str
    robot_name: str
    base_link: str
    tip_link: str
    joints: tuple[UrdfJoint, ...]
    fixed: tuple[np.ndarray, ...]
    geometry: tuple[LinkGeometry, ...]
    link_frames: Mapping[str, tuple[int, np.ndarray]] = field(default_factory=lambda: MappingProxyType({}))

    def frames(self, q: Any) -> np.ndarray:
        """Frames 0..6 in base_link (frame 0 = identity, frame k = child link of joint k):
        ``q (..., 6)`` [rad] -> ``(..., 7, 4, 4)``."""
        q = check_joints(q)
        R = _axis_rotations(np.stack([j.axis for j in self.joints]), q)
        F = np.empty(q.shape[:-1] + (7, 4, 4))
        F[..., 0, :, :] = np.eye(4)
        for k in range(6):
            F[..., k + 1, :, :] = F[..., k, :, :] @ self.fixed[k] @ R[..., k, :, :]
        return F

    def fk(self, q: Any) -> np.ndarray:
        """tip_link's pose in base_link, ``q (..., 6)`` [rad] -> ``(..., 4, 4)`` [m]."""
        q = check_joints(q)
        R = _axis_rotations(np.stack([j.axis for j in self.joints]), q)
        T = self.fixed[0] @ R[..., 0, :, :]
        for k in range(1, 6):
            T = T @ self.fixed[k] @ R[..., k, :, :]
        return T @ self.fixed[6]

    def joint_lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """At q = 0, in base_link: a point on each joint axis (the joint frame origins) ``(6, 3)`` [m],
        the unit axis directions ``(6, 3)``, and the tip pose ``(4, 4)``."""
        F = self.frames(np.zeros(6))
        points = F[1:, :3, 3].copy()
        dirs = np.einsum("kij,kj->ki", F[1:, :3, :3], np.stack([j.axis for j in self.joints]))
        return points, dirs, F[6] @ self.fixed[6]


def _axis_rotations(axes: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Homogeneous rotations by ``q (..., 6)`` [rad] about unit ``axes (6, 3)`` (Rodrigues) -> ``(..., 6, 4, 4)``."""
    c, s = np.cos(q)[..., None, None], np.sin(q)[..., None, None]
    x, y, z = axes[:, 0], axes[:, 1], axes[:, 2]
    K = np.zeros((6, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -z, y, -x
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = z, -y, x
    outer = axes[:, :, None] * axes[:, None, :]
    R = np.zeros(q.shape + (4, 4))
    R[..., :3, :3] = c * np.eye(3) + s * K + (1.0 - c) * outer
    R[..., 3, 3] = 1.0
    return R


# ------------------------------------------------------------------------------------- mesh files
def cmeel_share_dirs() -> list[Path]:
    """The ``share`` folders of installed cmeel packages (``<entry of sys.path>/cmeel.prefix/share``)."""
    out: list[Path] = []
    for entry in sys.path:
        d = Path(entry or ".") / "cmeel.prefix" / "share"
        if d.is_dir() and d.resolve() not in out:
            out.append(d.resolve())
    return out


def example_robot_data_dir() -> Path | None:
    """The installed example-robot-data folder (its ``robots/`` holds the URDFs), or None.

    Found from the ``example-robot-data`` distribution's file list (its ``package.xml`` under
    ``cmeel.prefix/share/example-robot-data``); nothing is downloaded."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or ():
        if f.as_posix().endswith("share/example-robot-data/package.xml"):
            d = Path(str(dist.locate_file(f))).parent
            if (d / "robots").is_dir():
                return d.resolve()
    return None


def _package_roots(name: str, start: Path, shares: list[Path]) -> Iterator[Path]:
    """Folders that may be ROS package ``name``: upwards from ``start``, then the share folders."""
    for a in (start, *start.parents):
        if a.name == name:
            yield a
        yield a / name
    for share in shares:
        yield share / name
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        yield Path(prefix) / "share" / name
    for entry in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        yield Path(entry) if Path(entry).name == name else Path(entry) / name


def mesh_filename_handler(urdf_path: str | os.PathLike[str]) -> Callable[[str], str]:
    """A yourdfpy ``filename_handler``: a URDF mesh filename -> the file's absolute path.

    ``package://NAME/rest`` is searched as the module docstring says; ``file://`` URIs and absolute
    paths are taken as they are, relative paths from the URDF's folder. A file not found raises
    :class:`InputError` naming the URDF, the filename and the path looked for."""
    urdf = Path(urdf_path).resolve()
    shares = cmeel_share_dirs()

    def handler(fname: str) -> str:
        if fname.startswith("package://"):
            name, _, rest = fname[len("package://"):].partition("/")
            root = next((r for r in _package_roots(name, urdf.parent, shares) if r.is_dir()), None)
            if root is None:
                raise InputError(f"{urdf}: mesh {fname!r} not found (no folder named {name!r} upwards from {urdf.parent} "
                                 "nor in the share folders)", "filename")
            if not (root / rest).exists():  # the package is the first folder found: never another installed copy
                raise InputError(f"{urdf}: mesh {fname!r} not found: no file {root / rest} (package {name!r} is the "
                                 f"folder {root}; expected the mesh there)", "filename")
            return _mesh_file(urdf, fname, root / rest)
        p = Path(urllib.parse.unquote(fname[len("file://"):])) if fname.startswith("file://") else Path(fname)
        p = p if p.is_absolute() else urdf.parent / p
        if not p.exists():
            raise InputError(f"{urdf}: mesh {fname!r} not found (looked for {p})", "filename")
        return _mesh_file(urdf, fname, p)

    return handler


def _mesh_file(urdf: Path, fname: str, p: Path) -> str:
    """The absolute path of a mesh file found, refused (never opened) when it is not a regular file."""
    kind = special_file(p)
    if kind:
        raise InputError(f"{urdf}: mesh {fname!r} is {kind}, not a regular file ({p}; expected a mesh file)", "filename")
    return str(p.resolve())


# ------------------------------------------------------------------------------------ reading
def _read_xml(path: Path) -> Any:
    """The file's XML root, strictly parsed (yourdfpy alone would silently 'recover' broken XML)."""
    from lxml import etree

    kind = special_file(path)  # never opened: a FIFO would block the reader
    if kind:
        raise InputError(f"{path}: is {kind}, not a regular file (expected a URDF file)", "path")
    if not path.is_file():
        raise InputError(f"{path}: no such URDF file", "path")
    try:
        root = etree.parse(str(path), etree.XMLParser(remove_blank_text=True, resolve_entities=False)).getroot()
    except etree.XMLSyntaxError as exc:
        raise InputError(f"{path}: not well-formed XML ({exc}); expected a URDF <robot> document", "path") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the URDF file ({exc})", "path") from None
    if not isinstance(root.tag, str) or etree.QName(root).localname != "robot":
        raise InputError(f"{path}: expected a URDF document whose root element is <robot>, got <{root.tag}>", "path")
    return root


def _capsules_to_cylinders(root: Any) -> set[tuple[str, str, int]]:
    """Rename ``<capsule>`` (which yourdfpy does not know) to ``<cylinder>`` in place; returns the
    (link, role, index) of each, index counting that link's elements of that role."""
    marks: set[tuple[str, str, int]] = set()
    for link in root.findall("link"):
        for role in ("collision", "visual"):
            for i, el in enumerate(link.findall(role)):
                cap = el.find("geometry/capsule")
                if cap is not None:
                    cap.tag = "cylinder"
                    marks.add((str(link.get("name")), role, i))
    return marks


#: Each URDF shape and the attributes it needs.
SHAPES = {"mesh": ("filename",), "box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",),
          "capsule": ("radius", "length")}


def _check_geometry_elements(root: Any, path: Path) -> None:
    """Every ``<collision>``/``<visual>`` holds one ``<geometry>`` of one shape with its attributes
    (yourdfpy would trip over an empty one with an IndexError, or take the first of several)."""
    for link in root.findall("link"):
        for role in ("collision", "visual"):
            for i, el in enumerate(link.findall(role)):
                what = f"link {link.get('name')!r} {role} {i + 1}"
                geoms = el.findall("geometry")
                shapes = [c for c in geoms[0] if isinstance(c.tag, str)] if len(geoms) == 1 else []
                if len(geoms) != 1 or len(shapes) != 1 or shapes[0].tag not in SHAPES:
                    got = (f"{len(geoms)} <geometry> elements" if len(geoms) != 1 else
                           f"<geometry> with {', '.join(f'<{c.tag}>' for c in shapes) or 'nothing'} in it")
                    raise InputError(f"{path}: {what}: expected one <geometry> holding one of "
                                     f"{', '.join(f'<{k}>' for k in SHAPES)}, got {got}", "path")
                tag = shapes[0].tag
                lacking = [a for a in SHAPES[tag] if shapes[0].get(a) is None]
                if lacking:
                    raise InputError(f"{path}: {what}: <{tag}> has no {' and no '.join(lacking)} (expected <{tag} "
                                     f"{' '.join(f'{a}=...' for a in SHAPES[tag])}/>)", "path")


def _parse(path: Path) -> tuple[Any, set[tuple[str, str, int]]]:
    """The yourdfpy model (no scene graph, no meshes loaded) and the capsule marks."""
    import yourdfpy
    from lxml import etree

    root = _read_xml(path)
    _check_geometry_elements(root, path)
    marks = _capsules_to_cylinders(root)
    try:
        model = yourdfpy.URDF.load(io.BytesIO(etree.tostring(root)), build_scene_graph=False, load_meshes=False,
                                   filename_handler=mesh_filename_handler(path))
    except Exception as exc:  # whatever yourdfpy trips on becomes one clear message
        raise InputError(f"{path}: not a readable URDF ({type(exc).__name__}: {exc})", "path") from None
    return model, marks


class _Tree:
    """The kinematic tree: each link's parent joint and child joints, checked to be a tree."""

    def __init__(self, model: Any, file: Path) -> None:
        self.file = file
        self.links = [str(lk.name) for lk in model.robot.links]
        if len(set(self.links)) != len(self.links):
            dup = sorted({n for n in self.links if self.links.count(n) > 1})
            raise InputError(f"{file}: link names must be unique, repeated: {dup}", "path")
        self.parent: dict[str, Any] = {}
        self.children: dict[str, list[Any]] = {n: [] for n in self.links}
        for j in model.robot.joints:
            for end in (j.parent, j.child):
                if end not in self.children:
                    raise InputError(f"{file}: joint {j.name!r} names link {end!r}, which the file does not define", "path")
            if j.child in self.parent:
                raise InputError(f"{file}: link {j.child!r} is the child of two joints ({self.parent[j.child].name!r}, "
                                 f"{j.name!r}); a URDF must be a tree", "path")
            self.parent[j.child] = j
            self.children[j.parent].append(j)
        reached = {link for top in self.links if top not in self.parent for link, _ in self.descendants(top)}
        if len(reached) != len(self.links):
            loop = [n for n in self.links if n not in reached][:10]
            raise InputError(f"{file}: the joints form a loop through links {loop}; a URDF must be a tree", "path")

    def root(self) -> str:
        roots = [n for n in self.links if n not in self.parent]
        if len(roots) != 1:
            raise InputError(f"{self.file}: expected one root link, found {len(roots)}: {roots[:10]} (a URDF must be one tree)",
                             "base_link")
        return roots[0]

    def check_link(self, name: str, argument: str) -> str:
        if not isinstance(name, str) or name not in self.children:
            some = ", ".join(self.links[:12]) + (", ..." if len(self.links) > 12 else "")
            raise InputError(f"{self.file}: {argument}: no link named {name!r} (links: {some})", argument)
        return name

    def path(self, base: str, tip: str) -> list[Any]:
        """The joints from base down to tip, in order."""
        out: list[Any] = []
        link = tip
        while link != base:
            j = self.parent.get(link)
            if j is None or len(out) > len(self.links):
                raise InputError(f"{self.file}: tip_link {tip!r} does not lie below base_link {base!r} in the tree", "tip_link")
            out.append(j)
            link = j.parent
        return out[::-1]

    def descendants(self, base: str) -> Iterator[tuple[str, list[Any]]]:
        """Every link below ``base`` (base included) with the joints leading to it from base."""
        stack: list[tuple[str, list[Any]]] = [(base, [])]
        while stack:
            link, joints = stack.pop()
            yield link, joints
            stack.extend((j.child, [*joints, j]) for j in reversed(self.children[link]))


# -------------------------------------------------------------------------------- the 6R chain
def _movable(joints: list[Any]) -> list[Any]:
    return [j for j in joints if j.type != "fixed"]


def _is_6r(joints: list[Any]) -> bool:
    m = _movable(joints)
    return len(m) == 6 and all(j.type in REVOLUTE and j.mimic is None for j in m)


def _describe(joints: list[Any]) -> str:
    m = _movable(joints)
    kinds = sorted({str(j.type) for j in m})
    return f"{len(m)} movable joint{'s' * (len(m) != 1)}" + (f" ({', '.join(kinds)})" if m else "")


def _tip_candidates(tree: _Tree, base: str) -> list[str]:
    """Links behind exactly 6 revolute joints from base (any of them can be the tip)."""
    return [link for link, joints in tree.descendants(base) if _is_6r(joints)]


def _hint(tree: _Tree, base: str) -> str:
    cands = _tip_candidates(tree, base)
    return f" (to take part of the tree as the arm, pass tip_link= one of the links behind exactly 6 revolute joints: {', '.join(cands)})" \
        if cands else ""


def _default_tip(tree: _Tree, base: str) -> str:
    """The unique leaf below base, or the unique leaf behind exactly 6 revolute joints."""
    leaves = [(link, joints) for link, joints in tree.descendants(base) if not tree.children[link]]
    if len(leaves) == 1:
        return leaves[0][0]
    good = [link for link, joints in leaves if _is_6r(joints)]
    if len(good) == 1:
        return good[0]
    if good:
        raise InputError(f"{tree.file}: the tree branches after the 6th joint; several leaf links could be the tip: "
                         f"{', '.join(good)}; pass tip_link= one of them (or another of {', '.join(_tip_candidates(tree, base))})",
                         "tip_link")
    listed = "; ".join(f"{link!r} behind {_describe(joints)}" for link, joints in leaves[:8])
    hint = _hint(tree, base)
    raise InputError(f"{tree.file}: no leaf link below {base!r} lies behind exactly 6 revolute joints (ftplan plans for 6R arms): "
                     f"{listed}{hint}", "tip_link")


def _check_path(tree: _Tree, base: str, tip: str, joints: list[Any]) -> None:
    """Exactly 6 independent revolute/continuous joints and only fixed ones besides."""
    where = f"on the path {base!r} -> {tip!r}"
    for j in _movable(joints):
        if j.type not in REVOLUTE:
            raise InputError(f"{tree.file}: joint {j.name!r} {where} is {j.type!r}; ftplan plans for 6R arms "
                             "(revolute or continuous joints, fixed ones between them)", "tip_link")
        if j.mimic is not None:
            raise InputError(f"{tree.file}: joint {j.name!r} {where} mimics joint {j.mimic.joint!r}; ftplan plans for 6R arms "
                             "with 6 independent joints", "tip_link")
    m = _movable(joints)
    if len(m) != 6:
        hint = _hint(tree, base)
        raise InputError(f"{tree.file}: {len(m)} revolute joints {where} ({', '.join(j.name for j in m) or 'none'}); "
                         f"ftplan plans for 6R arms{hint}", "tip_link")


def _origin(j: Any) -> np.ndarray:
    return np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=np.float64)


def _limits(j: Any, file: Path) -> tuple[float, float, float]:
    """(lower, upper, velocity) of a revolute/continuous joint [rad, rad, rad/s]."""
    lim = j.limit
    vel = math.nan if lim is None or lim.velocity is None else float(lim.velocity)
    if not (math.isnan(vel) or (math.isfinite(vel) and vel >= 0)):
        raise InputError(f"{file}: joint {j.name!r}: limit velocity must be a finite number >= 0 rad/s, got {vel}", "path")
    if j.type == "continuous":
        return -math.inf, math.inf, vel
    if lim is None or lim.lower is None or lim.upper is None:
        raise InputError(f"{file}: revolute joint {j.name!r} has no <limit lower= upper=> (URDF requires them; a joint "
                         "without limits is type=\"continuous\")", "path")
    lo, hi = float(lim.lower), float(lim.upper)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise InputError(f"{file}: joint {j.name!r}: expected finite limits lower <= upper, got [{lo}, {hi}] rad", "path")
    return lo, hi, vel


def _joint(j: Any, file: Path) -> UrdfJoint:
    axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=np.float64).ravel()
    n = float(np.linalg.norm(axis)) if axis.shape == (3,) and np.all(np.isfinite(axis)) else math.nan
    if not n > 1e-12:
        raise InputError(f"{file}: joint {j.name!r}: expected a nonzero finite axis xyz of 3 numbers, got {axis.tolist()}", "path")
    T = _origin(j)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InputError(f"{file}: joint {j.name!r}: the origin is not a finite transform", "path")
    lo, hi, vel = _limits(j, file)
    return UrdfJoint(str(j.name), _frozen(T, (4, 4)), _frozen(axis / n, (3,)), lo, hi, vel, str(j.parent), str(j.child))


def _chain_frames(path: list[Any]) -> tuple[list[np.ndarray], dict[str, tuple[int, np.ndarray]]]:
    """``fixed`` (7 transforms) and each chain link's (frame k, pose in frame k), see the module docstring."""
    fixed: list[np.ndarray] = []
    T = np.eye(4)
    frames: dict[str, tuple[int, np.ndarray]] = {path[0].parent: (0, np.eye(4))}
    for j in path:
        T = T @ _origin(j)
        if j.type != "fixed":
            fixed.append(T)
            T = np.eye(4)
        frames[j.child] = (len(fixed), T)
    fixed.append(T)
    return fixed, frames


def _attached(tree: _Tree, frames: dict[str, tuple[int, np.ndarray]]) -> dict[str, tuple[int, np.ndarray]]:
    """``frames`` plus every link hanging off a chain link through fixed joints only."""
    out = dict(frames)
    stack = list(frames)
    while stack:
        link = stack.pop()
        k, T = out[link]
        for j in tree.children[link]:
            if j.type == "fixed" and j.child not in out:
                out[j.child] = (k, T @ _origin(j))
                stack.append(j.child)
    return out


def _size(kind: str, g: Any, what: str, file: Path) -> tuple[float, ...]:
    if kind == "mesh":
        s = g.mesh.scale
        vals = [1.0, 1.0, 1.0] if s is None else ([float(s)] * 3 if np.ndim(s) == 0 else np.asarray(s, dtype=float).tolist())
    elif kind == "box":
        vals = np.asarray(g.box.size, dtype=float).ravel().tolist()
    elif kind == "sphere":
        vals = [float(g.sphere.radius)]
    else:
        vals = [float(g.cylinder.radius), float(g.cylinder.length)]
    want = {"mesh": 3, "box": 3, "sphere": 1}.get(kind, 2)
    ok = len(vals) == want and all(math.isfinite(v) for v in vals) and all((v != 0) if kind == "mesh" else (v > 0) for v in vals)
    if not ok:
        rule = "3 finite nonzero scale factors" if kind == "mesh" else f"{want} positive finite size{'s' * (want > 1)} [m]"
        raise InputError(f"{file}: {what}: expected {rule}, got {vals}", "path")
    return tuple(vals)


def _one_geometry(link: str, role: str, el: Any, capsule: bool, resolve: Callable[[str], str], file: Path) -> LinkGeometry:
    g = el.geometry
    what = f"link {link!r} {role}"
    kinds = [k for k in ("mesh", "box", "cylinder", "sphere") if g is not None and getattr(g, k) is not None]
    if len(kinds) != 1:
        raise InputError(f"{file}: {what}: expected one <geometry> of mesh, box, cylinder, sphere or capsule", "path")
    kind = "capsule" if capsule else kinds[0]
    origin = np.eye(4) if el.origin is None else np.asarray(el.origin, dtype=np.float64)
    fname = resolve(str(g.mesh.filename)) if kind == "mesh" else None
    return LinkGeometry(link, kind, _frozen(origin, (4, 4)), _size(kind, g, what, file), fname, role)


def _geometry(model: Any, links: list[str], marks: set[tuple[str, str, int]], file: Path) -> tuple[LinkGeometry, ...]:
    resolve = mesh_filename_handler(file)
    out: list[LinkGeometry] = []
    for name in links:
        lk = model.link_map[name]
        for role, elements in (("collision", lk.collisions), ("visual", lk.visuals)):
            out.extend(_one_geometry(name, role, el, (name, role, i) in marks, resolve, file) for i, el in enumerate(elements))
    return tuple(out)


def load_urdf(path: str | os.PathLike[str], *, base_link: str | None = None, tip_link: str | None = None) -> UrdfChain:
    """The 6R chain ``base_link -> tip_link`` of the URDF file at ``path``.

    ``base_link`` defaults to the root link; ``tip_link`` to the tree's only leaf, or else the only
    leaf behind exactly 6 revolute joints. Everything wrong (no file, broken XML, not a tree, an
    unknown link, a tip that is ambiguous, a prismatic/floating/planar/mimic joint on the path, more
    or fewer than 6 revolute joints, a zero axis, a mesh file not found) raises
    :class:`~robot.errors.InputError` naming the file. Meshes are located, not loaded.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"path: expected the path of a URDF file, got {type(path).__name__}", "path")
    file = Path(path).expanduser().resolve()
    model, marks = _parse(file)
    tree = _Tree(model, file)
    base = tree.root() if base_link is None else tree.check_link(base_link, "base_link")
    tip = _default_tip(tree, base) if tip_link is None else tree.check_link(tip_link, "tip_link")
    joints = tree.path(base, tip)
    _check_path(tree, base, tip, joints)
    fixed, frames = _chain_frames(joints)
    rigid = _attached(tree, frames)
    link_frames = MappingProxyType({k: (n, _frozen(T, (4, 4))) for k, (n, T) in rigid.items()})
    return UrdfChain(path=str(file), robot_name=str(model.robot.name), base_link=base, tip_link=tip,
                     joints=tuple(_joint(j, file) for j in _movable(joints)), fixed=tuple(_frozen(T, (4, 4)) for T in fixed),
                     geometry=_geometry(model, list(rigid), marks, file), link_frames=link_frames)
