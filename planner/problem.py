"""Problem files (TOML) and the typed :class:`Problem` they build.

A problem says which arm, which joint fails and how, where the arm starts, where the tool must go,
the grasp envelope around that goal, the geometry to keep clear of, and how to plan. The format is
documented key by key in ``docs/problem-format.md``. Units are part of each key's name: angles
``*_deg`` / ``*_rad``, lengths ``*_mm`` / ``*_m``, times ``*_s``, rates ``*_deg_s`` / ``*_rad_s``
(and ``_s2``, ``_s3``); inside, everything is SI (m, rad, s).

Loading validates everything. Every problem raises :class:`ProblemError` (an
:class:`robot.errors.InputError`) whose message reads ``FILE: key.path: what is wrong (what was
expected)``; an unknown key gets a "did you mean" suggestion. A problem can also be built in code
(:class:`Problem` and its parts, or :func:`problem_from_dict`).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from robot import Arm
from robot.arm import PAPER_DH
from robot.errors import InputError

from .grasp import Envelope, GraspWeights
from .trajectory import DEFAULT_PERIOD

#: Unit suffixes per quantity kind and their factor to SI.
UNITS: dict[str, dict[str, float]] = {
    "angle": {"deg": math.pi / 180.0, "rad": 1.0},
    "length": {"mm": 1e-3, "m": 1.0},
    "time": {"s": 1.0, "ms": 1e-3},
    "velocity": {"deg_s": math.pi / 180.0, "rad_s": 1.0},
    "acceleration": {"deg_s2": math.pi / 180.0, "rad_s2": 1.0},
    "jerk": {"deg_s3": math.pi / 180.0, "rad_s3": 1.0},
}
PRESETS = ("paper",)
#: Accepted rate limits (SI): far beyond any arm both ways, they keep the timing's work bounded.
LIMIT_RANGE = {"v_max": (1e-3, 1e3), "a_max": (1e-3, 1e5), "j_max": (1e-2, 1e7)}
FAILURE_MODES = ("locked", "at_angle", "at_time")
PLANNER_MODES = ("continuation", "optimization")
SHAPE_KINDS = ("box", "cylinder", "sphere", "capsule", "mesh")


class ProblemError(InputError):
    """A problem file or problem dict is malformed. ``source`` (the file or ``<dict>``), ``key``
    (dotted path) and ``what`` are kept apart for programs; ``str()`` is the one-line message."""

    def __init__(self, source: str, key: str, what: str) -> None:
        self.source, self.key, self.what = source, key, what
        super().__init__(f"{source}: {key}: {what}" if key else f"{source}: {what}")


# ------------------------------------------------------------------------------------ the typed problem
@dataclass(frozen=True, eq=False)
class Failure:
    """Which joint fails and how. ``joint`` 1..6. ``mode``: ``"locked"`` (already locked at
    ``angle`` [rad]; the start configuration must hold it there), ``"at_angle"`` (seizes when it
    first reaches ``angle`` while the arm executes the nominal motion start → ``nominal_q``) or
    ``"at_time"`` (seizes ``time`` [s] into the nominal motion)."""

    joint: int
    mode: str = "locked"
    angle: float | None = None
    time: float | None = None
    nominal_q: np.ndarray | None = None

    @property
    def during_motion(self) -> bool:
        return self.mode != "locked"


@dataclass(frozen=True, eq=False)
class Goal:
    """The nominal tool pose ``pose (4, 4)`` [m]; ``q (6,)`` [rad] when it was given as FK(q)."""

    pose: np.ndarray
    q: np.ndarray | None = None


@dataclass(frozen=True)
class PlannerOptions:
    """``waypoints`` interior line points (or ``max_step`` [m] between them), ``mode``
    (``"continuation"`` or ``"optimization"``), sample ``period`` [s], grasp ``weights``,
    trajectory-optimization weights ``trajopt`` (name → value) and the free axis' tilt tolerance
    along the line ``line_tilt`` [rad] (optimization mode), allowed ``path_deviation`` [m]."""

    waypoints: int = 100
    max_step: float | None = None
    mode: str = "continuation"
    period: float = DEFAULT_PERIOD
    weights: GraspWeights = field(default_factory=GraspWeights)
    trajopt: Mapping[str, float] = field(default_factory=dict)
    path_deviation: float = 1e-4
    line_tilt: float = 0.0


@dataclass(frozen=True)
class ShapeSpec:
    """One primitive or mesh: ``kind``, ``name``, sizes [m] (``extents``; ``radius``;
    ``radius`` + ``length``) or ``path`` (+ ``scale``), and its ``pose (4, 4)`` in its frame."""

    kind: str
    name: str
    pose: np.ndarray
    extents: tuple[float, float, float] | None = None
    radius: float | None = None
    length: float | None = None
    path: str | None = None
    scale: float = 1.0

    def build(self) -> Any:
        from robot.collision import Shape

        if self.kind == "box":
            return Shape.box(self.extents, self.pose, self.name)
        if self.kind == "sphere":
            assert self.radius is not None
            return Shape.sphere(self.radius, self.pose, self.name)
        if self.kind in ("cylinder", "capsule"):
            return getattr(Shape, self.kind)(self.radius, self.length, self.pose, self.name)
        assert self.path is not None
        return Shape.mesh(self.path, self.pose, self.name, scale=self.scale)


@dataclass(frozen=True, eq=False)
class Geometry:
    """The gripper (shape poses in the tool frame), the target and the obstacles (world frame;
    ``frame = "goal"`` in a file places a shape relative to the nominal goal pose), and the names
    of the target's grasped features (``exclude``) that never count as a collision."""

    gripper: tuple[ShapeSpec, ...]
    target: tuple[ShapeSpec, ...]
    obstacles: tuple[ShapeSpec, ...] = ()
    exclude: tuple[str, ...] = ()

    def scene(self) -> Any:
        """The :class:`robot.collision.ClearanceScene` (builds FCL objects; meshes are read here)."""
        from robot.collision import Body, ClearanceScene

        def body(name: str, specs: Iterable[ShapeSpec]) -> Body:
            return Body(name, tuple(s.build() for s in specs))

        obstacles = tuple(body(f"obstacle:{s.name}", [s]) for s in self.obstacles)
        return ClearanceScene(body("gripper", self.gripper), body("target", self.target), obstacles, exclude=self.exclude)


@dataclass(frozen=True, eq=False)
class Problem:
    """A whole task, SI inside. Build from a file with :func:`load_problem`, from a dict with
    :func:`problem_from_dict`, or directly."""

    arm: Arm
    failure: Failure
    start_q: np.ndarray
    goal: Goal
    envelope: Envelope = field(default_factory=Envelope)
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    geometry: Geometry | None = None
    start_qd: np.ndarray | None = None
    name: str = "problem"
    description: str = ""
    source: str = "<code>"
    data: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from robot.checks import check_joints, check_transform

        src = self.source
        if not isinstance(self.arm, Arm):
            raise ProblemError(src, "robot", f"expected a robot.Arm, got {type(self.arm).__name__}")
        if not isinstance(self.failure, Failure):
            raise ProblemError(src, "failure", f"expected a planner.Failure, got {type(self.failure).__name__}")
        if not isinstance(self.goal, Goal):
            raise ProblemError(src, "goal", f"expected a planner.Goal, got {type(self.goal).__name__}")
        try:
            object.__setattr__(self, "start_q", check_joints(self.start_q, "start_q").reshape(6).copy())
            if self.start_qd is not None:
                object.__setattr__(self, "start_qd", check_joints(self.start_qd, "start_qd").reshape(6).copy())
            object.__setattr__(self.goal, "pose", check_transform(self.goal.pose, "goal.pose", tol=ROTATION_TOL))
            for name in ("angle", "time"):
                v = getattr(self.failure, name)
                if v is not None and not math.isfinite(float(v)):
                    raise InputError(f"failure.{name}: expected a finite number, got {v}")
        except InputError as exc:
            if isinstance(exc, ProblemError):
                raise
            raise ProblemError(src, "", str(exc)) from None
        f = self.failure
        if not 1 <= f.joint <= 6:
            raise ProblemError(src, "failure.joint", f"joints are numbered 1..6, got {f.joint}")
        if f.mode not in FAILURE_MODES:
            raise ProblemError(src, "failure.mode", f"expected one of {', '.join(FAILURE_MODES)}, got {f.mode!r}")
        j = f.joint - 1
        if f.mode == "locked":
            if f.angle is None:
                object.__setattr__(self, "failure", Failure(f.joint, "locked", float(self.start_q[j])))
            elif abs(float(self.start_q[j]) - f.angle) > 1e-12:
                raise ProblemError(src, self._key("failure", "angle"), f"joint {f.joint} is locked at {math.degrees(f.angle):.6g}° but "
                                   f"the start configuration has it at {math.degrees(self.start_q[j]):.6g}° (expected them equal)")
            if self.start_qd is not None and self.start_qd[j] != 0.0:
                raise ProblemError(src, self._key("start", "qd"), f"the locked joint {f.joint} cannot move (expected its velocity 0)")
        else:
            if self.start_qd is not None and np.any(self.start_qd != 0.0):
                raise ProblemError(src, self._key("start", "qd"), "the nominal motion starts at rest (expected no start velocity "
                                   "with a failure during motion)")
            if f.mode == "at_angle" and f.angle is None:
                raise ProblemError(src, "failure.angle", "mode 'at_angle' needs the angle at which the joint seizes")
            if f.mode == "at_time" and f.time is None:
                raise ProblemError(src, "failure.time", "mode 'at_time' needs the time at which the joint seizes")
        if not np.all(self.arm.within_limits(self.start_q)):
            k = int(np.argmax((self.start_q < self.arm.q_min) | (self.start_q > self.arm.q_max)))
            raise ProblemError(src, self._key("start", "q"), f"joint {k + 1} at {math.degrees(self.start_q[k]):.6g}° is outside its limits "
                               f"[{math.degrees(self.arm.q_min[k]):.6g}°, {math.degrees(self.arm.q_max[k]):.6g}°]")

    def _key(self, section: str, family: str) -> str:
        """The key as the file wrote it (``failure.angle_deg``), or ``section.family`` from code."""
        sec = self.data.get(section) if isinstance(self.data, Mapping) else None
        given = [k for k in sec if k.startswith(family + "_")] if isinstance(sec, Mapping) else []
        return f"{section}.{given[0]}" if given else f"{section}.{family}"

    @property
    def joint(self) -> int:
        return self.failure.joint

    @property
    def nominal_q(self) -> np.ndarray | None:
        """The end of the nominal motion (failure during motion): ``failure.nominal_q``, else the goal's q."""
        if not self.failure.during_motion:
            return None
        return self.failure.nominal_q if self.failure.nominal_q is not None else self.goal.q

    def to_dict(self) -> dict[str, Any]:
        """The problem as read (the file's own keys, units as written) plus its SI summary."""
        f = self.failure
        return {
            "name": self.name, "source": self.source, "input": _jsonable(self.data),
            "si": {
                "robot": self.arm.name, "joint": f.joint, "failure_mode": f.mode, "locked_angle_rad": f.angle,
                "failure_time_s": f.time, "start_q_rad": self.start_q.tolist(), "goal_pose": self.goal.pose.tolist(),
                "goal_q_rad": None if self.goal.q is None else self.goal.q.tolist(),
                "envelope": {"axis": self.envelope.axis, "gamma_range_rad": list(self.envelope.gamma_range),
                             "slide_range_m": list(self.envelope.slide_range), "tilt_rad": self.envelope.tilt,
                             "min_clearance_m": self.envelope.min_clearance},
                "planner": {"waypoints": self.planner.waypoints, "max_step_m": self.planner.max_step,
                            "mode": self.planner.mode, "period_s": self.planner.period},
            },
        }


def _jsonable(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if hasattr(x, "isoformat"):
        return x.isoformat()
    return x


# ------------------------------------------------------------------------------------ reading
class _Table:
    """One TOML table being read: remembers which keys were used and knows the file and key path."""

    def __init__(self, data: Any, path: str, src: str, base_dir: Path | None) -> None:
        if not isinstance(data, Mapping):
            raise ProblemError(src, path or "(top level)", f"expected a table, got {_typename(data)}")
        self.data, self.path, self.src, self.base_dir = data, path, src, base_dir
        self.known: set[str] = set()

    def key(self, k: str) -> str:
        return f"{self.path}.{k}" if self.path else k

    def err(self, k: str, what: str) -> ProblemError:
        return ProblemError(self.src, self.key(k), what)

    def has(self, k: str) -> bool:
        return k in self.data

    # -- plain values
    def raw(self, k: str, default: Any = None) -> Any:
        self.known.add(k)
        return self.data.get(k, default)

    def string(self, k: str, default: str | None = None, choices: Iterable[str] | None = None, required: bool = False) -> str | None:
        self.known.add(k)
        if k not in self.data:
            if required:
                raise self.err(k, "missing" + (f" (expected one of {', '.join(map(repr, choices))})" if choices else " (expected a string)"))
            return default
        v = self.data[k]
        if not isinstance(v, str):
            raise self.err(k, f"expected a string, got {_typename(v)} {v!r}")
        if choices is not None:
            choices = tuple(choices)
            if v not in choices:
                hint = difflib.get_close_matches(v, choices, n=1)
                raise self.err(k, f"unknown value {v!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                               + f" (expected one of {', '.join(map(repr, choices))})")
        return v

    def integer(self, k: str, default: int | None = None, lo: int | None = None, hi: int | None = None, required: bool = False) -> int | None:
        self.known.add(k)
        if k not in self.data:
            if required:
                raise self.err(k, "missing (expected an integer" + (f" {lo}..{hi}" if lo is not None and hi is not None else "") + ")")
            return default
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.err(k, f"expected an integer, got {_typename(v)} {v!r}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            rng = f"{lo}..{hi}" if hi is not None else f">= {lo}"
            raise self.err(k, f"{v} is out of range (expected {rng})")
        return v

    def number(self, k: str, default: float | None = None, *, positive: bool = False, nonneg: bool = False) -> float | None:
        self.known.add(k)
        if k not in self.data:
            return default
        return _number(self.data[k], self, k, positive=positive, nonneg=nonneg)

    def table(self, k: str, required: bool = False) -> "_Table | None":
        self.known.add(k)
        if k not in self.data:
            if required:
                raise self.err(k, "missing table")
            return None
        return _Table(self.data[k], self.key(k), self.src, self.base_dir)

    def tables(self, k: str) -> list["_Table"]:
        """An array of tables (``[[k]]``), possibly absent."""
        self.known.add(k)
        v = self.data.get(k, [])
        if isinstance(v, Mapping):
            v = [v]
        if not isinstance(v, list):
            raise self.err(k, f"expected an array of tables ([[{self.key(k)}]]), got {_typename(v)}")
        return [_Table(x, f"{self.key(k)}[{i}]", self.src, self.base_dir) for i, x in enumerate(v)]

    # -- quantities with units in the key name
    def quantity(self, family: str, kind: str, default: Any = None, *, shape: tuple[int, ...] | None = (),
                 required: bool = False, positive: bool = False, nonneg: bool = False, broadcast: int | None = None) -> Any:
        """The value of ``family_<unit>`` in SI. ``shape`` () for a scalar, (n,) for a list (a scalar
        broadcasts to ``broadcast`` entries if given), (n, m) for a matrix."""
        units = UNITS[kind]
        names = [f"{family}_{u}" for u in units]
        self.known.update(names)
        given = [n for n in names if n in self.data]
        if len(given) > 1:
            raise self.err(given[1], f"given together with {given[0]} (expected one unit)")
        if not given:
            wrong = [k for k in self.data if k.startswith(family + "_") and k not in names]
            if wrong:
                raise self.err(wrong[0], f"unknown unit for {family} ({_article(kind)} {kind}: expected {' or '.join(names)})")
            if family in self.data:
                raise self.err(family, f"the key needs its unit ({_article(kind)} {kind}: expected {' or '.join(names)})")
            if required:
                raise self.err(names[0], f"missing (expected {' or '.join(names)})")
            return default
        k = given[0]
        factor = units[k[len(family) + 1:]]
        v = self.data[k]
        if broadcast is not None and not isinstance(v, list):
            return np.full(broadcast, _number(v, self, k, positive=positive, nonneg=nonneg) * factor)
        arr = _array(v, self, k, shape, positive=positive, nonneg=nonneg)
        return arr * factor if arr.ndim else float(arr) * factor

    def finish(self, extra_known: Iterable[str] = ()) -> None:
        """Unknown keys are errors, with the closest known key as a suggestion."""
        known = self.known | set(extra_known)
        for k in self.data:
            if k not in known:
                hint = difflib.get_close_matches(k, sorted(known), n=1, cutoff=0.6)
                raise self.err(k, "unknown key" + (f"; did you mean {hint[0]!r}?" if hint else "")
                               + f" (expected one of {', '.join(sorted(known))})")


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


def _typename(v: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "an array",
            dict: "a table"}.get(type(v), type(v).__name__)


def _number(v: Any, t: _Table, k: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise t.err(k, f"expected a number, got {_typename(v)} {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise t.err(k, f"expected a finite number, got {x}")
    if positive and x <= 0:
        raise t.err(k, f"expected a positive number, got {v}")
    if nonneg and x < 0:
        raise t.err(k, f"expected a number >= 0, got {v}")
    return x


def _array(v: Any, t: _Table, k: str, shape: tuple[int, ...] | None, *, positive: bool = False, nonneg: bool = False) -> np.ndarray:
    """A nested list of numbers of ``shape`` (None: any 1-D length) as float64."""
    if shape == ():
        return np.asarray(_number(v, t, k, positive=positive, nonneg=nonneg))

    def walk(x: Any, idx: str) -> Any:
        if isinstance(x, list):
            return [walk(y, f"{idx}[{i}]") for i, y in enumerate(x)]
        return _number(x, t, f"{k}{idx}", positive=positive, nonneg=nonneg)

    if not isinstance(v, list):
        want = "a list" if shape is None or len(shape) == 1 else "a nested list"
        raise t.err(k, f"expected {want} of {'' if shape is None else 'x'.join(map(str, shape)) + ' '}numbers, got {_typename(v)} {v!r}")
    vals = walk(v, "")
    try:
        arr = np.asarray(vals, dtype=np.float64)
    except ValueError:
        raise t.err(k, "rows have different lengths") from None
    if shape is not None and arr.shape != shape:
        raise t.err(k, f"expected {'x'.join(map(str, shape))} numbers, got shape {'x'.join(map(str, arr.shape)) or 'scalar'}")
    if shape is None and arr.ndim != 1:
        raise t.err(k, f"expected a flat list of numbers, got shape {arr.shape}")
    return arr


def _range(t: _Table, family: str, kind: str, default: tuple[float, float]) -> tuple[float, float]:
    v = t.quantity(family, kind, None, shape=(2,))
    if v is None:
        return default
    if v[0] > v[1]:
        raise t.err(next(f"{family}_{u}" for u in UNITS[kind] if f"{family}_{u}" in t.data), "expected [low, high] with low <= high")
    return float(v[0]), float(v[1])


ROTATION_KEYS = ("rotation", "quaternion", "euler_zyx_deg", "euler_zyx_rad")
#: A printed rotation matrix may be this far from orthonormal (max |RᵀR − I|): the paper prints 4
#: decimals (1e-4). The nearest rotation (SVD) is used.
ROTATION_TOL = 1e-3


def _pose(t: _Table, *, require_position: bool = True) -> np.ndarray:
    """``position_mm|m`` plus at most one of ``rotation`` (3x3, rows), ``quaternion`` [w, x, y, z]
    (unit), ``euler_zyx_deg|rad`` (R = Rz(e1)·Ry(e2)·Rx(e3)) -> (4, 4)."""
    from robot.spatial import matrix_from_euler_zyx

    T = np.eye(4)
    p = t.quantity("position", "length", None, shape=(3,), required=require_position)
    if p is not None:
        T[:3, 3] = p
    given = [k for k in ("rotation", "quaternion") if k in t.data]
    e = t.quantity("euler_zyx", "angle", None, shape=(3,))
    t.known.update(("rotation", "quaternion"))
    if e is not None:
        given.append(next(k for k in ("euler_zyx_deg", "euler_zyx_rad") if k in t.data))
    if len(given) > 1:
        raise t.err(given[1], f"given together with {given[0]} (expected one way to state the rotation)")
    if "rotation" in t.data:
        R = _array(t.data["rotation"], t, "rotation", (3, 3))
        err = float(np.abs(R.T @ R - np.eye(3)).max())
        if err > ROTATION_TOL:
            raise t.err("rotation", f"not orthonormal (max |RᵀR − I| = {err:.3g}; expected a rotation matrix, rows "
                        f"as printed, orthonormal to {ROTATION_TOL:g})")
        if np.linalg.det(R) < 0:
            raise t.err("rotation", "a reflection (det = −1; expected a proper rotation, det = +1)")
        U, _, Vt = np.linalg.svd(R)  # the nearest rotation: printed matrices are rounded
        T[:3, :3] = U @ Vt
    elif "quaternion" in t.data:
        qv = _array(t.data["quaternion"], t, "quaternion", (4,))
        n = float(np.linalg.norm(qv))
        if abs(n - 1.0) > 1e-6:
            raise t.err("quaternion", f"norm {n:.6g} (expected a unit quaternion [w, x, y, z])")
        from scipy.spatial.transform import Rotation

        T[:3, :3] = Rotation.from_quat(qv[[1, 2, 3, 0]] / n).as_matrix()  # scipy orders them [x, y, z, w]
    elif e is not None:
        T[:3, :3] = matrix_from_euler_zyx(np.asarray(e))
    return T


def _joints(t: _Table, family: str, required: bool = False) -> np.ndarray | None:
    return t.quantity(family, "angle", None, shape=(6,), required=required)


# ------------------------------------------------------------------------------------ sections
def _robot(t: _Table) -> Arm:
    preset = t.string("preset", None, PRESETS)
    dh = t.table("dh")
    if (preset is None) == (dh is None):
        raise t.err("preset", "give exactly one of robot.preset or a [robot.dh] table"
                    + (" (both given)" if preset else f" (expected preset = {PRESETS[0]!r} or [robot.dh])"))
    kw: dict[str, Any] = {}
    lim = t.table("limits")
    if lim is not None:
        for fam, kind in (("q_min", "angle"), ("q_max", "angle"), ("v_max", "velocity"), ("a_max", "acceleration"),
                          ("j_max", "jerk")):
            v = lim.quantity(fam, kind, None, shape=(6,), broadcast=6, positive=fam[0] in "vaj")
            if v is not None and fam in LIMIT_RANGE and (np.any(v < LIMIT_RANGE[fam][0]) or np.any(v > LIMIT_RANGE[fam][1])):
                key = next(f"{fam}_{u}" for u in UNITS[kind] if f"{fam}_{u}" in lim.data)
                lo_, hi_ = LIMIT_RANGE[fam]
                raise lim.err(key, f"{float(v.min() if np.any(v < lo_) else v.max()):.4g} in SI units is outside any arm's "
                              f"(expected {lo_:g} to {hi_:g} in SI units: rad/s, rad/s², rad/s³)")
            if v is not None:
                kw[fam] = v
        lim.finish()
        lo = kw.get("q_min", np.full(6, -math.pi))
        hi = kw.get("q_max", np.full(6, math.pi))
        if np.any(lo >= hi):
            k = int(np.argmax(lo >= hi))
            raise lim.err("q_max", f"joint {k + 1}: q_max {math.degrees(hi[k]):.6g}° <= q_min {math.degrees(lo[k]):.6g}° "
                          "(expected q_min < q_max)")
    base = t.table("base")
    tool = t.table("tool")
    for name, tb in (("base", base), ("tool", tool)):
        if tb is not None:
            kw[name] = _pose(tb, require_position=False)
            tb.finish()
    if dh is not None:
        conv = dh.string("convention", "standard", ("standard", "modified"))
        a = dh.quantity("a", "length", None, shape=(6,), required=True)
        d = dh.quantity("d", "length", None, shape=(6,), required=True)
        alpha = dh.quantity("alpha", "angle", None, shape=(6,), required=True)
        off = dh.quantity("offset", "angle", np.zeros(6), shape=(6,))
        dh.finish()
        rows = np.c_[a, alpha, d, off]
        name = t.string("name", "custom") or "custom"
        try:
            arm = Arm.from_dh(rows.tolist(), convention=conv or "standard", name=name, **kw)
        except InputError as exc:
            raise ProblemError(t.src, t.key("dh"), str(exc)) from None
        if arm.family is None:
            raise ProblemError(t.src, t.key("dh"), "this arm is outside the closed-form family the planner needs "
                               "(expected the paper's joint layout, in standard DH: alpha1..5 = -90°, 0°, 90°, -90°, 90° with "
                               "any alpha6; a4 = a5 = d5 = 0; a2 != 0; any a1, a3, d1, d2 + d3, d4, d6, a6 and offsets); "
                               "robot.Arm still gives this arm FK and numerical IK")
        return arm
    t.known.add("name")
    try:
        if "base" in kw or "tool" in kw:
            paper = Arm.paper()
            lims = {k: kw.get(k, getattr(paper, k)) for k in ("q_min", "q_max", "v_max", "a_max", "j_max")}
            return Arm.from_dh(PAPER_DH, name="paper", base=kw.get("base"), tool=kw.get("tool"), **lims)
        return Arm.paper(**kw)
    except InputError as exc:
        raise ProblemError(t.src, t.path, str(exc)) from None


def _failure(t: _Table) -> Failure:
    joint = t.integer("joint", lo=1, hi=6, required=True)
    assert joint is not None
    mode = t.string("mode", None, FAILURE_MODES)
    angle = t.quantity("angle", "angle", None)
    time_ = t.quantity("time", "time", None, nonneg=True)
    if mode is None:
        mode = "at_time" if time_ is not None else "locked"
    if time_ is not None and mode != "at_time":
        raise t.err("time_s", f"a seizure time belongs to mode 'at_time', not {mode!r}")
    if mode == "at_time" and angle is not None:
        raise t.err("angle_deg", "mode 'at_time' takes the time, not an angle (the angle is where the joint is then)")
    nominal = t.table("nominal")
    nq = None
    if nominal is not None:
        if mode == "locked":
            raise nominal.err("q_deg", "a nominal motion belongs to a failure during motion (mode 'at_angle' or 'at_time')")
        nq = _joints(nominal, "q", required=True)
        nominal.finish()
    t.finish()
    return Failure(joint, mode, angle, time_, nq)


def _goal(t: _Table, arm: Arm) -> Goal:
    q = _joints(t, "q")
    pose_keys = [k for k in t.data if k.startswith("position") or k in ROTATION_KEYS]
    if q is not None and pose_keys:
        raise t.err(pose_keys[0], "given together with the goal joints (expected a joint vector or a pose, not both)")
    if q is None and not pose_keys:
        raise t.err("q_deg", "missing (expected goal.q_deg / q_rad, or goal.position_mm / position_m with a rotation)")
    if q is not None:
        t.finish(("position_mm", "position_m", *ROTATION_KEYS))
        if not np.all(arm.within_limits(q)):
            k = int(np.argmax((q < arm.q_min) | (q > arm.q_max)))
            raise t.err(next(n for n in ("q_deg", "q_rad") if n in t.data),
                        f"joint {k + 1} at {math.degrees(q[k]):.6g}° is outside its limits "
                        f"[{math.degrees(arm.q_min[k]):.6g}°, {math.degrees(arm.q_max[k]):.6g}°]")
        return Goal(arm.fk(q), q)
    T = _pose(t)
    if not any(k in t.data for k in ROTATION_KEYS):
        raise t.err("rotation", "missing (a goal pose needs its rotation: rotation, quaternion or euler_zyx_deg)")
    t.finish(("q_deg", "q_rad"))
    return Goal(T, None)


def _envelope(t: _Table | None) -> Envelope:
    if t is None:
        return Envelope()
    axis = t.string("axis", "x", ("x", "y", "z")) or "x"
    g = _range(t, "gamma", "angle", (-math.pi, math.pi))
    gk = next((f"gamma_{u}" for u in UNITS["angle"] if f"gamma_{u}" in t.data), "gamma_deg")
    if not g[0] < g[1]:
        raise t.err(gk, "an empty range (expected [low, high] with low < high)")
    if g[0] < -math.pi - 1e-12 or g[1] > math.pi + 1e-12:
        raise t.err(gk, "outside [-180°, 180°] (expected a range of γ within one turn centred on 0, e.g. [-10, 10])")
    s = _range(t, "slide", "length", (0.0, 0.0))
    tilt = t.quantity("tilt", "angle", 0.0, nonneg=True)
    clr = t.quantity("min_clearance", "length", 0.0, nonneg=True)
    t.finish()
    return Envelope(axis, g, s, float(tilt), float(clr))


def _weights(t: _Table | None) -> GraspWeights:
    if t is None:
        return GraspWeights()
    d = GraspWeights()
    kw: dict[str, Any] = {k: _weight(t, k, getattr(d, k)) for k in ("gamma", "slide", "tilt", "manipulability", "clearance", "motion")}
    kw["clearance_cap"] = t.quantity("clearance_cap", "length", d.clearance_cap, positive=True)
    t.finish()
    return GraspWeights(**kw)


TRAJOPT_WEIGHTS = ("gamma", "smooth", "tilt", "manipulability")
#: The largest objective weight accepted: beyond it the NLPs overflow (a weight of 1e308 gives inf).
MAX_WEIGHT = 1e6


def _weight(t: _Table, k: str, default: float | None) -> float | None:
    v = t.number(k, default, nonneg=True)
    if v is not None and v > MAX_WEIGHT:
        raise t.err(k, f"{v:g} is too large (expected a weight in [0, {MAX_WEIGHT:g}]; only ratios between weights matter)")
    return v


def _planner(t: _Table | None) -> PlannerOptions:
    if t is None:
        return PlannerOptions()
    n = t.integer("waypoints", None, lo=1, hi=100_000)
    step = t.quantity("max_step", "length", None, positive=True)
    if n is not None and step is not None:
        raise t.err("max_step_mm", "given together with waypoints (expected one way to space the line)")
    mode = t.string("mode", "continuation", PLANNER_MODES) or "continuation"
    period = t.quantity("period", "time", DEFAULT_PERIOD, positive=True)
    if not 1e-4 <= period <= 0.1:
        raise t.err(next((f"period_{u}" for u in UNITS["time"] if f"period_{u}" in t.data), "period_s"),
                    f"{period:g} s (expected a controller cycle between 0.1 ms and 0.1 s)")
    w = _weights(t.table("weights"))
    to = t.table("optimization")
    trajopt: dict[str, float] = {}
    if to is not None:
        for k in TRAJOPT_WEIGHTS:
            v = _weight(to, k, None)
            if v is not None:
                trajopt[k] = v
        to.finish()
    dev = t.quantity("path_deviation", "length", 1e-4, positive=True)
    tilt = t.quantity("line_tilt", "angle", 0.0, nonneg=True)
    if tilt > 0 and mode != "optimization":
        raise t.err("line_tilt_deg", "a tilt tolerance along the line needs mode = 'optimization' (continuation keeps the axis)")
    t.finish()
    return PlannerOptions(100 if n is None else n, step, mode, float(period), w, trajopt, float(dev), float(tilt))


def _shape(t: _Table, default_frame: str, goal: np.ndarray) -> ShapeSpec:
    kind = t.string("kind", None, SHAPE_KINDS, required=True)
    name = t.string("name", kind) or str(kind)
    frame = t.string("frame", default_frame, ("world", "goal") if default_frame != "tool" else ("tool",))
    pose = _pose(t, require_position=False)
    if frame == "goal":
        pose = goal @ pose
    spec: dict[str, Any] = {}
    if kind == "box":
        ext = t.quantity("size", "length", None, shape=(3,), required=True, positive=True)
        spec["extents"] = tuple(float(x) for x in ext)
    elif kind == "sphere":
        spec["radius"] = t.quantity("radius", "length", None, required=True, positive=True)
    elif kind in ("cylinder", "capsule"):
        spec["radius"] = t.quantity("radius", "length", None, required=True, positive=True)
        spec["length"] = t.quantity("length", "length", None, required=True, positive=True)
    else:
        p = t.string("file", None, required=True)
        assert p is not None
        full = Path(p) if Path(p).is_absolute() or t.base_dir is None else t.base_dir / p
        if full.is_dir():
            raise t.err("file", f"{full} is a directory (expected an STL/OBJ/PLY file)")
        if not full.is_file():
            raise t.err("file", f"mesh file not found: {full} (expected an STL/OBJ/PLY path relative to the problem file)")
        if full.suffix.lower() not in (".stl", ".obj", ".ply", ".off", ".glb", ".gltf"):
            raise t.err("file", f"unsupported mesh format {full.suffix!r} (expected .stl, .obj or .ply)")
        spec["path"] = str(full)
        spec["scale"] = t.number("scale", 1.0, positive=True)
        try:  # read it now, so that `ftplan check` catches a file that is not a usable mesh
            from robot.collision import load_mesh

            load_mesh(str(full), t.key("file"), scale=spec["scale"])
        except InputError as exc:
            raise t.err("file", f"not a usable mesh: {str(exc).removeprefix(t.key('file') + ': ')}") from None
        except Exception as exc:  # trimesh raises many kinds on a malformed file
            raise t.err("file", f"cannot read {full.name} as a mesh ({type(exc).__name__}: {exc})") from None
    t.finish()
    return ShapeSpec(str(kind), name, pose, **spec)


def _geometry(t: _Table | None, goal: np.ndarray) -> Geometry | None:
    if t is None:
        return None
    gripper = tuple(_shape(s, "tool", goal) for s in t.tables("gripper"))
    target = tuple(_shape(s, "world", goal) for s in t.tables("target"))
    obstacles = tuple(_shape(s, "world", goal) for s in t.tables("obstacles"))
    ex = t.raw("exclude", [])
    if not isinstance(ex, list) or not all(isinstance(x, str) for x in ex):
        raise t.err("exclude", f"expected a list of target shape names, got {ex!r}")
    t.finish()
    if not gripper:
        raise t.err("gripper", "missing (expected at least one [[geometry.gripper]] shape)")
    if not target:
        raise t.err("target", "missing (expected at least one [[geometry.target]] shape: the body being grasped)")
    names = {s.name for s in target}
    for x in ex:
        if x not in names:
            hint = difflib.get_close_matches(x, sorted(names), n=1)
            raise t.err("exclude", f"no target shape named {x!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                        + f" (expected one of {sorted(names)})")
    for what, specs in (("gripper", gripper), ("target", target), ("obstacles", obstacles)):
        seen = [s.name for s in specs]
        dup = sorted({n for n in seen if seen.count(n) > 1})
        if dup:
            raise t.err(what, f"shape names must be unique, repeated: {dup}")
    if not obstacles and set(ex) >= {s.name for s in target}:
        raise t.err("exclude", "excludes every target shape and there are no obstacles: nothing to keep clear of "
                    "(expected the grasped feature only)")
    return Geometry(gripper, target, obstacles, tuple(ex))


def problem_from_dict(data: Mapping[str, Any], *, source: str = "<dict>", base_dir: str | Path | None = None) -> Problem:
    """A :class:`Problem` from the parsed contents of a problem file (see ``docs/problem-format.md``)."""
    top = _Table(data, "", source, None if base_dir is None else Path(base_dir))
    name = top.string("name", Path(source).stem if source != "<dict>" else "problem") or "problem"
    desc = top.string("description", "") or ""
    arm = _robot(top.table("robot", required=True))  # type: ignore[arg-type]
    failure = _failure(top.table("failure", required=True))  # type: ignore[arg-type]
    st = top.table("start", required=True)
    assert st is not None
    q0 = _joints(st, "q", required=True)
    assert q0 is not None
    qd0 = st.quantity("qd", "velocity", None, shape=(6,))
    st.finish()
    goal = _goal(top.table("goal", required=True), arm)  # type: ignore[arg-type]
    envelope = _envelope(top.table("envelope"))
    planner = _planner(top.table("planner"))
    geometry = _geometry(top.table("geometry"), goal.pose)
    top.finish()
    if failure.nominal_q is not None and not np.all(arm.within_limits(failure.nominal_q)):
        raise ProblemError(source, "failure.nominal.q", "outside the joint limits")
    if failure.during_motion and failure.nominal_q is None and goal.q is None:
        raise ProblemError(source, "failure.nominal", "a failure during motion needs the nominal motion's end: "
                           "[failure.nominal] q_deg, or a goal given as joints")
    return Problem(arm, failure, q0, goal, envelope, planner, geometry, qd0, name, desc, source, data)


def load_problem(path: str | Path) -> Problem:
    """Read and validate a TOML problem file -> :class:`Problem`. Raises :class:`ProblemError`."""
    p = Path(path)
    src = str(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProblemError(src, "", "no such file") from None
    except IsADirectoryError:
        raise ProblemError(src, "", "is a directory (expected a .toml problem file)") from None
    except UnicodeDecodeError as exc:
        raise ProblemError(src, "", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ProblemError(src, "", f"cannot read ({exc.strerror})") from None
    text = text.removeprefix("\ufeff")  # a UTF-8 byte-order mark, as some editors write
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(src, "", f"TOML syntax error: {exc}") from None
    except RecursionError:
        raise ProblemError(src, "", "TOML nested too deeply to read") from None
    return problem_from_dict(data, source=src, base_dir=p.parent)
