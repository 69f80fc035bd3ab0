"""Problem files (TOML) -> the typed :class:`~planner.problem.Problem`.

The format is documented key by key in ``docs/problem-format.md``. Units are part of each key's
name: angles ``*_deg`` / ``*_rad``, lengths ``*_mm`` / ``*_m``, times ``*_s`` / ``*_ms``, rates
``*_deg_s`` / ``*_rad_s`` (and ``_s2``, ``_s3``); inside, everything is SI (m, rad, s).

Loading validates everything, every table rejects unknown keys, and the first problem found raises
:class:`~planner.problem.ProblemError` with one line ``FILE: key.path: what is wrong (what was
expected)``. The loader reads what the file says (types, units, shapes, unknown keys); the rules on
the values and their defaults are the dataclasses' (:mod:`.spec`), whose :class:`FieldError` names
a field that the loader maps to the file's key and unit. It also checks what only running the task
would otherwise reveal: that a joint set to seize at an angle reaches it during the nominal motion
(:mod:`planner.core.nominal`), that allowed pairs name bodies, that meshes are usable, and that the
arm's dynamic model builds from ``[robot.dynamics]`` (:mod:`.dynamics_spec`, which also reads
``[simulation]``). The file is bounded before it is parsed (size, key depth: :mod:`.toml_file`), so
no input makes the reader hang.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from planner.core.nominal import seizure_time
from planner.core.strategy import DEFAULT_PATHS, strategy_names
from robot import Arm
from robot.collision.shapes import MESH_SUFFIXES, SPEC_KINDS
from robot.core.checks import echo, special_file
from robot.core.errors import InputError
from robot.model.kinematics import LIMIT_RANGE, MAX_JOINT_RANGE
from robot.model.presets import PRESETS as ARM_PRESETS
from robot.model.spatial import AXES, matrix_from_euler_zyx

from .dynamics_spec import read_dynamics
from .envelope import MAX_LENGTH, Envelope, GraspWeights
from .errors import FieldError, ProblemError
from .spec import (
    BODY_SOURCES,
    FAILURE_MODES,
    NOMINAL_CLEARANCE,
    PLANNER_MODES,
    ROTATION_TOL,
    TRAJOPT_WEIGHTS,
    ClearanceOptions,
    Failure,
    Geometry,
    Goal,
    PlannerOptions,
    Problem,
    RobotGeometry,
    ShapeSpec,
)
from .table import Table, array, built, file_key
from .toml_file import read_toml

PRESETS = tuple(ARM_PRESETS)
ROTATION_KEYS = ("rotation", "quaternion", "euler_zyx_deg", "euler_zyx_rad")


# ------------------------------------------------------------------------------------ values
def _range(t: Table, family: str, kind: str) -> tuple[float, float] | None:
    v = t.quantity(family, kind, None, shape=(2,))
    return None if v is None else (float(v[0]), float(v[1]))


def _pose(t: Table, *, require_position: bool = True) -> np.ndarray:
    """``position_mm|m`` plus at most one of ``rotation`` (3x3, rows), ``quaternion`` [w, x, y, z]
    (unit), ``euler_zyx_deg|rad`` (R = Rz(e1)·Ry(e2)·Rx(e3)) -> (4, 4)."""

    T = np.eye(4)
    p = t.quantity("position", "length", None, shape=(3,), required=require_position)
    if p is not None:
        if np.abs(p).max() > MAX_LENGTH:
            raise t.err(t.given("position", "length"), f"{np.abs(p).max():.4g} m from the origin (expected a position "
                        f"within {MAX_LENGTH:g} m)")
        T[:3, 3] = p
    given = [k for k in ("rotation", "quaternion") if k in t.data]
    e = t.quantity("euler_zyx", "angle", None, shape=(3,))
    t.known.update(("rotation", "quaternion"))
    if e is not None:
        given.append(t.given("euler_zyx", "angle"))
        if np.abs(e).max() > 2 * math.pi + 1e-9:
            raise t.err(given[-1], f"{math.degrees(np.abs(e).max()):.6g}° (expected Euler angles within one turn, ±360°)")
    if len(given) > 1:
        raise t.err(given[1], f"given together with {given[0]} (expected one way to state the rotation)")
    if "rotation" in t.data:
        T[:3, :3] = _rotation(t)
    elif "quaternion" in t.data:
        qv = array(t.data["quaternion"], t, "quaternion", (4,))
        n = float(np.linalg.norm(qv))
        if abs(n - 1.0) > 1e-6:
            raise t.err("quaternion", f"norm {n:.6g} (expected a unit quaternion [w, x, y, z])")
        from scipy.spatial.transform import Rotation

        T[:3, :3] = Rotation.from_quat(qv[[1, 2, 3, 0]] / n).as_matrix()  # scipy orders them [x, y, z, w]
    elif e is not None:
        T[:3, :3] = matrix_from_euler_zyx(np.asarray(e))
    return T


def _rotation(t: Table) -> np.ndarray:
    R = array(t.data["rotation"], t, "rotation", (3, 3))
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    if err > ROTATION_TOL:
        raise t.err("rotation", f"not orthonormal (max |RᵀR − I| = {err:.3g}; expected a rotation matrix, rows "
                    f"as printed, orthonormal to {ROTATION_TOL:g})")
    if np.linalg.det(R) < 0:
        raise t.err("rotation", "a reflection (det = −1; expected a proper rotation, det = +1)")
    U, _, Vt = np.linalg.svd(R)  # the nearest rotation: printed matrices are rounded
    return U @ Vt


def _joints(t: Table, family: str, required: bool = False) -> np.ndarray | None:
    return t.quantity(family, "angle", None, shape=(6,), required=required)


# ------------------------------------------------------------------------------------ [robot]
def _limits(lim: Table) -> dict[str, np.ndarray]:
    kw: dict[str, np.ndarray] = {}
    for fam, kind in (("q_min", "angle"), ("q_max", "angle"), ("v_max", "velocity"), ("a_max", "acceleration"),
                      ("j_max", "jerk")):
        v = lim.quantity(fam, kind, None, shape=(6,), broadcast=6, positive=fam[0] in "vaj")
        if v is None:
            continue
        if fam in LIMIT_RANGE and (np.any(v < LIMIT_RANGE[fam][0]) or np.any(v > LIMIT_RANGE[fam][1])):
            lo_, hi_ = LIMIT_RANGE[fam]
            raise lim.err(lim.given(fam, kind), f"{float(v.min() if np.any(v < lo_) else v.max()):.4g} in SI units is "
                          f"outside any arm's (expected {lo_:g} to {hi_:g} in SI units: rad/s, rad/s², rad/s³)")
        if fam in ("q_min", "q_max") and np.abs(v).max() > 100 * math.pi:
            raise lim.err(lim.given(fam, kind), "beyond 50 turns (expected position limits of a revolute joint)")
        kw[fam] = v
    lim.finish()
    lo, hi = kw.get("q_min", np.full(6, -math.pi)), kw.get("q_max", np.full(6, math.pi))
    if np.any(lo >= hi):
        k = int(np.argmax(lo >= hi))
        raise lim.err(lim.given("q_max", "angle"), f"joint {k + 1}: q_max {math.degrees(hi[k]):.6g}° <= q_min "
                      f"{math.degrees(lo[k]):.6g}° (expected q_min < q_max)")
    if np.any(hi - lo > MAX_JOINT_RANGE):
        k = int(np.argmax(hi - lo > MAX_JOINT_RANGE))
        raise lim.err(lim.given("q_max", "angle"), f"joint {k + 1}'s range is {math.degrees(hi[k] - lo[k]):.6g}° "
                      "(expected at most three turns, 1080°: each turn multiplies the IK solutions)")
    return kw


def _robot_geometry(t: Table | None, arm: Arm) -> RobotGeometry | None:
    """[robot.geometry]: link capsules' radii, or the URDF's collision meshes; allowed pairs."""
    if t is None:
        return None
    r = t.quantity("link_radius", "length", None, shape=(6,), nonneg=True, broadcast=6)
    source = t.string("source", "urdf" if arm.urdf is not None and r is None else "capsules", BODY_SOURCES)
    allowed = t.raw("allowed", [])
    if not isinstance(allowed, list) or not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p)
                                                for p in allowed):
        raise t.err("allowed", f"expected a list of pairs of body or shape names, e.g. [[\"link2\", \"link6\"]], got {echo(allowed)}")
    t.finish()
    if source == "capsules" and r is None:
        raise t.missing(["link_radius_mm"], "expected six link radii (link_radius_mm = [...], 0 for a link without a body), "
                        "or source = \"urdf\" for a URDF arm's collision meshes")
    if source == "urdf" and r is not None:
        raise t.err(t.given("link_radius", "length"), "link radii make capsules (expected no radii with source = \"urdf\")")
    if source == "urdf" and arm.urdf is None:
        raise t.err("source", "\"urdf\" needs an arm read from robot.urdf (expected source = \"capsules\" with link radii)")
    if r is not None and np.max(r) > 10.0:
        raise t.err(t.given("link_radius", "length"), f"{echo(np.asarray(r).tolist())} m (expected link radii up to 10 m)")
    if r is not None and not np.any(r > 0):
        raise t.err(t.given("link_radius", "length"), "every radius is 0 (expected at least one link with a body)")
    return RobotGeometry(str(source), None if r is None else np.asarray(r, dtype=float), tuple((p[0], p[1]) for p in allowed))


def _robot(t: Table) -> tuple[Arm, RobotGeometry | None]:
    geometry = t.table("geometry")
    arm = _robot_arm(t)
    return arm, _robot_geometry(geometry, arm)


def _robot_arm(t: Table) -> Arm:
    name = t.string("name", None)
    dh = t.table("dh")
    kw: dict[str, Any] = {}
    lim = t.table("limits")
    if lim is not None:
        kw.update(_limits(lim))
    for frame in ("base", "tool"):
        tb = t.table(frame)
        if tb is not None:
            kw[frame] = _pose(tb, require_position=False)
            tb.finish()
    preset = t.string("preset", None, PRESETS)
    urdf = t.string("urdf", None)
    links = {k: t.string(k, None) for k in ("base_link", "tip_link")}
    t.finish()
    given = [k for k, v in (("preset", preset), ("dh", dh), ("urdf", urdf)) if v is not None]
    if len(given) != 1:
        what = f"robot.preset = {' | '.join(map(repr, PRESETS))}, a [robot.dh] table or robot.urdf = \"path/to/arm.urdf\""
        if given:
            raise t.err(given[0], f"give exactly one of {what} ({' and '.join(given)} given)")
        raise t.missing(["preset", "dh", "urdf"], f"give {what}")
    for k, v in links.items():
        if v is not None and urdf is None:
            raise t.err(k, "robot.base_link and robot.tip_link name links of robot.urdf (expected them with robot.urdf)")
    if urdf is not None:
        return _urdf_arm(t, urdf, links, name, kw)
    if dh is not None:
        return _dh_arm(t, dh, name or "custom", kw)
    if name is not None:
        raise t.err("name", "a preset arm has its own name (expected no robot.name with robot.preset)")
    try:
        return Arm.preset(str(preset), **kw)
    except InputError as exc:
        raise ProblemError(t.src, t.path, str(exc)) from None


def _urdf_arm(t: Table, urdf: str, links: dict[str, str | None], name: str | None, kw: dict[str, Any]) -> Arm:
    """An arm from ``robot.urdf`` (a path relative to the problem file); acceleration and jerk limits
    from [robot.limits], which the URDF format has no place for."""
    missing = [k for k in ("a_max", "j_max") if k not in kw]
    if missing:
        kind = {"a_max": "acceleration", "j_max": "jerk"}[missing[0]]
        unit = {"a_max": "deg_s2", "j_max": "deg_s3"}[missing[0]]
        key = f"{missing[0]}_{unit}"
        raise ProblemError(t.src, f"{t.key('limits')}.{key}",
                           f"missing (a URDF has no {kind} limits: give {key} or {missing[0]}_rad_{unit[4:]} in [robot.limits])")
    path = Path(urdf) if Path(urdf).is_absolute() or t.base_dir is None else t.base_dir / urdf
    try:
        return Arm.from_urdf(path, base_link=links["base_link"], tip_link=links["tip_link"], name=name, **kw)
    except InputError as exc:  # a velocity the file lacks is one [robot.limits] gives
        key = f"{t.key('limits')}.v_max_deg_s" if exc.argument == "v_max" else t.key("urdf")
        raise ProblemError(t.src, key, str(exc)) from None


def _directions(dh: Table) -> list[int] | None:
    """``[robot.dh] direction``: 6 of +1 / −1 (a joint counting against its DH z axis), or None."""
    v = dh.raw("direction")
    if v is None:
        return None
    if not isinstance(v, list) or len(v) != 6 or any(isinstance(x, bool) or x not in (1, -1) for x in v):
        raise dh.err("direction", f"expected 6 numbers each 1 or -1 (-1: the joint turns about -z of its DH frame), got {echo(v)}")
    return [int(x) for x in v]


def _dh_arm(t: Table, dh: Table, name: str, kw: dict[str, Any]) -> Arm:
    conv = dh.string("convention", "standard", ("standard", "modified"))
    off = dh.quantity("offset", "angle", np.zeros(6), shape=(6,))
    a = dh.quantity("a", "length", None, shape=(6,), required=True)
    d = dh.quantity("d", "length", None, shape=(6,), required=True)
    alpha = dh.quantity("alpha", "angle", None, shape=(6,), required=True)
    direction = _directions(dh)
    dh.finish()
    for fam, v in (("a", a), ("d", d)):
        if np.abs(v).max() > MAX_LENGTH:
            raise dh.err(dh.given(fam, "length"), f"{np.abs(v).max():.4g} m (expected link lengths within {MAX_LENGTH:g} m)")
    try:
        arm = Arm.from_dh(np.c_[a, alpha, d, off].tolist(), convention=conv or "standard", name=name, direction=direction, **kw)
    except InputError as exc:
        raise ProblemError(t.src, t.key("dh"), str(exc)) from None
    return arm


# ------------------------------------------------------------------------------------ [failure], [start], [goal]
def _failure(t: Table) -> Failure:
    mode = t.string("mode", None, FAILURE_MODES)
    angle = t.quantity("angle", "angle", None)
    time_ = t.quantity("time", "time", None, nonneg=True)
    nominal = t.table("nominal")
    joint = t.integer("joint", lo=1, hi=6, required=True)
    assert joint is not None
    if mode is None:  # a file's default: a seizure time says when
        mode = "at_time" if time_ is not None else "locked"
    nq = None
    if nominal is not None:
        nq = _joints(nominal, "q", required=True)
        nominal.finish()
    t.finish()
    return built(t, lambda: Failure(joint, mode, angle, time_, nq), {"nominal_q": "nominal.q"})


def _start(t: Table) -> tuple[np.ndarray, np.ndarray | None]:
    qd0 = t.quantity("qd", "velocity", None, shape=(6,))
    q0 = _joints(t, "q", required=True)
    t.finish()
    assert q0 is not None
    return q0, qd0


def _goal(t: Table, arm: Arm) -> Goal:
    pose_keys = [k for k in t.data if k.startswith("position") or k in ROTATION_KEYS]
    q = _joints(t, "q")
    if q is not None and pose_keys:
        raise t.err(pose_keys[0], "given together with the goal joints (expected a joint vector or a pose, not both)")
    if q is None and not pose_keys:
        t.known.update(("position_mm", "position_m", *ROTATION_KEYS))
        raise t.missing(["q_deg", "q_rad"], "expected goal.q_deg / q_rad, or goal.position_mm / position_m with a rotation")
    if q is not None:
        t.finish(("position_mm", "position_m", *ROTATION_KEYS))
        if not np.all(arm.within_limits(q)):
            k = int(np.argmax((q < arm.q_min) | (q > arm.q_max)))
            raise t.err(t.given("q", "angle"), f"joint {k + 1} at {math.degrees(q[k]):.6g}° is outside its limits "
                        f"[{math.degrees(arm.q_min[k]):.6g}°, {math.degrees(arm.q_max[k]):.6g}°]")
        return Goal(arm.fk(q), q)
    T = _pose(t)
    if not any(k in t.data for k in ROTATION_KEYS):
        raise t.missing(["rotation"], "a goal pose needs its rotation: rotation, quaternion or euler_zyx_deg")
    t.finish(("q_deg", "q_rad"))
    return Goal(T, None)


# ------------------------------------------------------------------------------------ [envelope], [planner]
def _envelope(t: Table | None) -> tuple[Envelope, ClearanceOptions]:
    """[envelope]: the grasp envelope, and the clearance the whole motion keeps (``min_clearance``)."""
    if t is None:
        return Envelope(), ClearanceOptions()
    kw: dict[str, Any] = {"axis": t.string("axis", None, tuple(AXES)), "gamma_range": _range(t, "gamma", "angle"),
                          "slide_range": _range(t, "slide", "length"), "tilt": t.quantity("tilt", "angle", None, nonneg=True)}
    g = kw["gamma_range"]
    if g is not None and g[0] == g[1]:  # a file asks for a range of γ; code may pin it (plan_line)
        raise t.err(t.given("gamma", "angle"), "an empty range (expected [low, high] with low < high)")
    clr = t.quantity("min_clearance", "length", None, nonneg=True)
    t.finish()
    env = built(t, lambda: Envelope(**{k: v for k, v in kw.items() if v is not None}), {"gamma_range": "gamma", "slide_range": "slide"})
    return env, built(t, lambda: ClearanceOptions() if clr is None else ClearanceOptions(clr))


def _weights(t: Table | None) -> GraspWeights:
    if t is None:
        return GraspWeights()
    kw: dict[str, Any] = {k: t.number(k, None, nonneg=True) for k in ("gamma", "slide", "tilt", "manipulability", "clearance", "motion")}
    kw["clearance_cap"] = t.quantity("clearance_cap", "length", None, positive=True)
    t.finish()
    return built(t, lambda: GraspWeights(**{k: v for k, v in kw.items() if v is not None}))


def _planner(t: Table | None) -> PlannerOptions:
    if t is None:
        return PlannerOptions()
    n = t.integer("waypoints", None)
    step = t.quantity("max_step", "length", None, positive=True)
    if n is not None and step is not None:
        raise t.err(t.given("max_step", "length"), "given together with waypoints (expected one way to space the line)")
    kw: dict[str, Any] = {
        "waypoints": n, "max_step": step, "mode": t.string("mode", None, PLANNER_MODES),
        "period": t.quantity("period", "time", None, positive=True), "weights": _weights(t.table("weights")),
        "trajopt": _trajopt(t.table("optimization")),
        "path_deviation": t.quantity("path_deviation", "length", None, positive=True),
        "max_attitude_deviation": t.quantity("max_attitude_deviation", "angle", None, positive=True),
        "line_tilt": t.quantity("line_tilt", "angle", None, nonneg=True),
    }
    kw["paths"] = _paths(t)
    kw.update(approach=t.quantity("approach", "length", None, positive=True),
              free_time=t.quantity("free_time_limit", "time", None, positive=True),
              free_resolution=t.quantity("free_resolution", "angle", None, positive=True), free_checks=t.integer("free_checks", None),
              nominal_clearance=t.string("nominal_clearance", None, NOMINAL_CLEARANCE))
    t.finish()
    return built(t, lambda: PlannerOptions(**{k: v for k, v in kw.items() if v is not None}),
                  {"free_time": "free_time_limit", "trajopt": "optimization"})


def _trajopt(to: Table | None) -> dict[str, float]:
    out: dict[str, float] = {}
    if to is not None:
        for k in TRAJOPT_WEIGHTS:
            v = to.number(k, None, nonneg=True)
            if v is not None:
                out[k] = v
        to.finish()
    return out


def _paths(t: Table) -> tuple[str, ...]:
    known = strategy_names()  # the registered strategies (planner.core.strategy)
    v = t.raw("paths", list(DEFAULT_PATHS))
    if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
        raise t.err("paths", f"expected a non-empty list of strategy names, got {echo(v)} (expected a list from "
                    f"{', '.join(map(repr, known))})")
    for x in v:
        if x not in known:
            hint = difflib.get_close_matches(x, known, n=1)
            raise t.err("paths", f"unknown path strategy {echo(x)}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                        + f" (expected names from {', '.join(map(repr, known))})")
    if len(set(v)) != len(v):
        raise t.err("paths", f"a strategy is named twice: {echo(v)}")
    return tuple(v)


# ------------------------------------------------------------------------------------ [geometry]
def _shape(t: Table, default_frame: str, goal: np.ndarray) -> ShapeSpec:
    name = t.string("name", None)
    frame = t.string("frame", default_frame, ("world", "goal") if default_frame != "tool" else ("tool",))
    pose = _pose(t, require_position=False)
    kind = t.string("kind", None, SPEC_KINDS, required=True)
    name = name or str(kind)
    if frame == "goal":
        pose = goal @ pose
    spec: dict[str, Any] = {}
    if kind == "box":
        spec["extents"] = tuple(float(x) for x in _size(t, "size", (3,)))
    elif kind == "sphere":
        spec["radius"] = float(_size(t, "radius", ()))
    elif kind in ("cylinder", "capsule"):
        spec["radius"] = float(_size(t, "radius", ()))
        spec["length"] = float(_size(t, "length", ()))
    else:
        spec.update(_mesh(t))
    t.finish()
    shape = ShapeSpec(str(kind), name, pose, **spec)
    try:
        shape.build()  # build it now: `ftplan check` catches a shape that cannot be used (a flat mesh, a bad scale)
    except InputError as exc:
        what = str(exc).split(": ", 1)[-1]  # the message without the robot-level argument name
        raise t.err(exc.argument or ("file" if kind == "mesh" else "kind"), what) from None
    return shape


def _size(t: Table, family: str, shape: tuple[int, ...]) -> Any:
    v = t.quantity(family, "length", None, shape=shape, required=True, positive=True)
    if np.max(v) > MAX_LENGTH or np.min(v) < 1e-6:
        raise t.err(t.given(family, "length"), f"{echo(np.asarray(v).tolist())} m (expected sizes from 1 µm to {MAX_LENGTH:g} m)")
    return v


def _mesh(t: Table) -> dict[str, Any]:
    scale = t.number("scale", 1.0, positive=True)
    p = t.string("file", None, required=True)
    assert p is not None and scale is not None
    full = Path(p) if Path(p).is_absolute() or t.base_dir is None else t.base_dir / p
    kind = special_file(full)  # never opened: a FIFO would block the reader
    if kind:
        raise t.err("file", f"{full} is {kind}, not a regular file (expected an STL/OBJ/PLY file)")
    if full.suffix.lower() not in MESH_SUFFIXES:
        raise t.err("file", f"unsupported mesh format {full.suffix!r} (expected {', '.join(MESH_SUFFIXES)})")
    if not full.is_file():
        raise t.err("file", f"mesh file not found: {full} (expected an STL/OBJ/PLY path relative to the problem file)")
    if not 1e-9 <= scale <= 1e6:
        raise t.err("scale", f"{scale:g} (expected metres per file unit between 1e-9 and 1e6: 1e-3 for a file in mm)")
    return {"path": str(full), "scale": float(scale)}


def _geometry(t: Table | None, goal: np.ndarray) -> Geometry | None:
    if t is None:
        return None
    gripper = tuple(_shape(s, "tool", goal) for s in t.tables("gripper"))
    target = tuple(_shape(s, "world", goal) for s in t.tables("target"))
    obstacles = tuple(_shape(s, "world", goal) for s in t.tables("obstacles"))
    ex = t.raw("exclude", [])
    if not isinstance(ex, list) or not all(isinstance(x, str) for x in ex):
        raise t.err("exclude", f"expected a list of target shape names, got {echo(ex)}")
    if len(set(ex)) != len(ex):
        raise t.err("exclude", f"a shape is named twice: {echo(ex)} (expected each excluded shape once)")
    t.finish()
    if not gripper:
        raise t.missing(["gripper"], "expected at least one [[geometry.gripper]] shape")
    if not target:
        raise t.missing(["target"], "expected at least one [[geometry.target]] shape: the body being grasped")
    names = {s.name for s in target}
    for x in ex:
        if x not in names:
            hint = difflib.get_close_matches(x, sorted(names), n=1)
            raise t.err("exclude", f"no target shape named {echo(x)}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                        + f" (expected one of {sorted(names)})")
    for what, specs in (("gripper", gripper), ("target", target), ("obstacles", obstacles)):
        seen = [s.name for s in specs]
        dup = sorted({n for n in seen if seen.count(n) > 1})
        if dup:
            raise t.err(what, f"shape names must be unique, repeated: {dup}")
    if not obstacles and set(ex) >= names:
        raise t.err("exclude", "excludes every target shape and there are no obstacles: nothing to keep clear of "
                    "(expected the grasped feature only)")
    return Geometry(gripper, target, obstacles, tuple(ex))


# ------------------------------------------------------------------------------------ entry points
def problem_from_dict(data: Mapping[str, Any], *, source: str = "<dict>", base_dir: str | Path | None = None) -> Problem:
    """A :class:`Problem` from the parsed contents of a problem file (see ``docs/problem-format.md``)."""
    top = Table(data, "", source, None if base_dir is None else Path(base_dir))
    name = top.string("name", Path(source).stem if source != "<dict>" else "problem", max_len=200) or "problem"
    if any(not c.isprintable() for c in name):
        raise top.err("name", f"{echo(name)} holds a control character (expected one printable line)")
    desc = top.string("description", "", max_len=2000) or ""
    robot = top.table("robot", required=True)
    dynamics = robot.table("dynamics")  # type: ignore[union-attr]  # read here: a mission's [robot] has none
    arm, robot_geometry = _robot(robot)  # type: ignore[arg-type]
    failure = _failure(top.table("failure", required=True))  # type: ignore[arg-type]
    q0, qd0 = _start(top.table("start", required=True))  # type: ignore[arg-type]
    goal = _goal(top.table("goal", required=True), arm)  # type: ignore[arg-type]
    envelope, clearance = _envelope(top.table("envelope"))
    planner = _planner(top.table("planner"))
    geometry = _geometry(top.table("geometry"), goal.pose)
    dyn, simulation = read_dynamics(dynamics, top.table("simulation"), arm)
    top.finish()
    if failure.nominal_q is not None and not np.all(arm.within_limits(failure.nominal_q)):
        raise ProblemError(source, "failure.nominal." + Table(data.get("failure", {}).get("nominal", {}), "", source,
                                                              None).given("q", "angle"), "outside the joint limits")
    try:
        p = Problem(arm, failure, q0, goal, envelope, planner, geometry, qd0, name, desc, source, data, robot_geometry, clearance,
                    dyn, simulation)
    except ProblemError as exc:  # a rule between the parts: named by the field, here by the file's key
        raise ProblemError(source, file_key(data, exc.key), exc.what) from None
    except InputError as exc:
        raise ProblemError(source, "", str(exc)) from None
    _check_models(p)
    return p


def _check_models(p: Problem) -> None:
    """What only the planner's models tell, said at load time with the key: that a joint set to
    seize reaches its angle during the nominal motion (or its time falls inside it), and that
    [robot.geometry]'s allowed pairs name bodies or shapes (the whole-arm scene is built for it)."""
    f = p.failure
    if f.during_motion:
        try:
            seizure_time(p.arm, p.start_q, p.nominal_q, f.joint, at_time=f.time, at_angle=f.angle)
        except InputError as exc:
            what = str(exc).split(": ", 1)[-1]
            raise ProblemError(p.source, file_key(p.data, "failure.angle" if f.mode == "at_angle" else "failure.time"),
                               what) from None
    if p.robot_geometry is None:
        return
    from .scenes import arm_scene, check_allowed  # FCL: only for a problem with the arm's own bodies

    try:
        scene = arm_scene(p)
    except InputError as exc:
        raise ProblemError(p.source, "robot.geometry", str(exc)) from None
    try:
        check_allowed(p, scene)
    except FieldError as exc:
        raise ProblemError(p.source, exc.field, exc.what) from None


def load_problem(path: str | Path) -> Problem:
    """Read and validate a TOML problem file -> :class:`Problem`. Raises :class:`ProblemError`."""
    data = read_toml(path)
    return problem_from_dict(data, source=str(path), base_dir=Path(path).parent)
