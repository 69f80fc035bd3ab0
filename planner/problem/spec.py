"""The typed :class:`Problem` a planning run solves, and its parts (SI inside: m, rad, s).

A problem says which arm, which joint fails and how, where the arm starts, where the tool must go,
the grasp envelope around that goal, the geometry to keep clear of, and how to plan. Build it from
a TOML file (:func:`planner.loader.load_problem`), from the parsed contents
(:func:`planner.loader.problem_from_dict`) or directly from these classes. Every part validates
itself, and is the one home of each rule and default: misuse raises :class:`FieldError` naming the
field (the loader names the file's key instead); :class:`Problem` raises :class:`ProblemError`. A
problem is plain data: what the planner builds from it (the failure model, the collision scenes) the
stages build (:mod:`planner.stages`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planner.core.strategy import DEFAULT_PATHS, strategy_names
from planner.core.trajectory import DEFAULT_PERIOD
from robot import Arm
from robot.core.checks import check_joint_number, check_joints, check_scalar, check_transform, echo
from robot.core.errors import InputError
from robot.dynamics.params import DynamicsParams

from .envelope import MAX_LENGTH, MAX_WEIGHT, Envelope, GraspWeights, too_large
from .errors import FieldError, ProblemError
from .simulation import SimulationSpec
from .table import file_key

FAILURE_MODES = ("locked", "at_angle", "at_time")
PLANNER_MODES = ("continuation", "optimization")
#: A printed rotation matrix may be this far from orthonormal (max |RᵀR − I|): the paper prints 4
#: decimals (1e-4). The nearest rotation (SVD) is used.
ROTATION_TOL = 1e-3
#: The range of a controller's sample period [s].
PERIOD_RANGE = (1e-4, 0.1)


@dataclass(frozen=True, eq=False)
class Failure:
    """Which joint fails and how. ``joint`` 1..6. ``mode``: ``"locked"`` (already locked at
    ``angle`` [rad]; the start configuration must hold it there; None: where the start has it),
    ``"at_angle"`` (seizes when it first reaches ``angle`` while the arm executes the nominal motion
    start → ``nominal_q``) or ``"at_time"`` (seizes ``time`` [s] into the nominal motion)."""

    joint: int
    mode: str = "locked"
    angle: float | None = None
    time: float | None = None
    nominal_q: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "joint", check_joint_number(self.joint, "failure.joint"))
        if not isinstance(self.mode, str) or self.mode not in FAILURE_MODES:
            raise FieldError("failure.mode", f"expected one of {', '.join(FAILURE_MODES)}, got {echo(self.mode)}")
        if self.angle is not None:
            object.__setattr__(self, "angle", check_scalar(self.angle, "failure.angle"))
        if self.time is not None:
            object.__setattr__(self, "time", check_scalar(self.time, "failure.time", nonneg=True))
        if self.nominal_q is not None:
            nq = check_joints(self.nominal_q, "failure.nominal_q")
            if nq.shape != (6,):
                raise FieldError("failure.nominal_q", f"expected 6 joint angles, got shape {nq.shape}")
            object.__setattr__(self, "nominal_q", nq.copy())
        if self.mode != "at_time" and self.time is not None:
            raise FieldError("failure.time", f"a seizure time belongs to mode 'at_time', not {self.mode!r}")
        if self.mode == "at_time" and self.angle is not None:
            raise FieldError("failure.angle", "mode 'at_time' takes the time, not an angle (the angle is where the joint is then)")
        if self.mode == "at_angle" and self.angle is None:
            raise FieldError("failure.angle", "mode 'at_angle' needs the angle at which the joint seizes", missing=True)
        if self.mode == "at_time" and self.time is None:
            raise FieldError("failure.time", "mode 'at_time' needs the time at which the joint seizes", missing=True)
        if self.mode == "locked" and self.nominal_q is not None:
            raise FieldError("failure.nominal_q", "a nominal motion belongs to a failure during motion (mode 'at_angle' or "
                             "'at_time')")

    @property
    def during_motion(self) -> bool:
        return self.mode != "locked"


@dataclass(frozen=True, eq=False)
class Goal:
    """The nominal tool pose ``pose (4, 4)`` [m]; ``q (6,)`` [rad] when it was given as FK(q)."""

    pose: np.ndarray
    q: np.ndarray | None = None

    def __post_init__(self) -> None:
        T = check_transform(self.pose, "goal.pose", tol=ROTATION_TOL)
        if T.shape != (4, 4):
            raise FieldError("goal.pose", f"expected one (4, 4) pose, got shape {T.shape}")
        T = T.copy()
        T.setflags(write=False)
        object.__setattr__(self, "pose", T)
        if self.q is not None:
            q = check_joints(self.q, "goal.q")
            if q.shape != (6,):
                raise FieldError("goal.q", f"expected 6 joint angles, got shape {q.shape}")
            q = q.copy()
            q.setflags(write=False)
            object.__setattr__(self, "q", q)


#: What a clearance lost in the problem's own nominal motion is: a warning, or a reason to refuse.
NOMINAL_CLEARANCE = ("warn", "reject")


@dataclass(frozen=True)
class PlannerOptions:
    """How to plan. ``waypoints`` interior line points (or ``max_step`` [m] between them),
    ``mode`` (``"continuation"`` or ``"optimization"``), sample ``period`` [s], grasp ``weights``,
    trajectory-optimization weights ``trajopt`` (name → value), the free axis' tilt tolerance
    along the line ``line_tilt`` [rad] (optimization mode), the allowed tool ``path_deviation``
    [m] from the straight line, the largest allowed turn of the tool off the slerped attitude along
    the line ``max_attitude_deviation`` [rad], the path strategies ``paths`` to try in order of
    preference (each on every grasp candidate before the next; default line, approach, free), the
    ``approach`` strategy's distance [m] from the pre-grasp to the grasp along the tool's approach
    axis (z), and the joint moves' OMPL budget per goal configuration, ``free_checks`` validity
    checks (reproducible) capped at ``free_time`` [s], checked every ``free_resolution`` [rad];
    ``nominal_clearance``: what a clearance short of ``min_clearance`` in the problem's own nominal
    motion (before the seizure) is, ``"warn"`` (the plan says so) or ``"reject"`` (infeasible)."""

    waypoints: int = 100
    max_step: float | None = None
    mode: str = "continuation"
    period: float = DEFAULT_PERIOD
    weights: GraspWeights = field(default_factory=GraspWeights)
    trajopt: Mapping[str, float] = field(default_factory=dict)
    path_deviation: float = 1e-4
    line_tilt: float = 0.0
    max_attitude_deviation: float = math.radians(10.0)
    paths: tuple[str, ...] = DEFAULT_PATHS
    approach: float = 0.1
    free_time: float = 10.0
    free_resolution: float = 0.005
    free_checks: int = 20_000
    nominal_clearance: str = "warn"

    def __post_init__(self) -> None:
        n = self.waypoints
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise FieldError("planner.waypoints", f"expected an integer 1..{MAX_WAYPOINTS}, got {echo(self.waypoints)}")
        if not 1 <= n <= MAX_WAYPOINTS:
            raise FieldError("planner.waypoints", f"{echo(n)} is out of range (expected 1..{MAX_WAYPOINTS})")
        if self.max_step is not None:
            object.__setattr__(self, "max_step", check_scalar(self.max_step, "planner.max_step", positive=True))
        if self.mode not in PLANNER_MODES:
            raise FieldError("planner.mode", f"expected one of {', '.join(PLANNER_MODES)}, got {echo(self.mode)}")
        h = check_scalar(self.period, "planner.period", positive=True)
        if not PERIOD_RANGE[0] <= h <= PERIOD_RANGE[1]:
            raise FieldError("planner.period", f"{h:g} s (expected a controller cycle between 0.1 ms and 0.1 s)")
        if not isinstance(self.weights, GraspWeights):
            raise FieldError("planner.weights", f"expected a GraspWeights, got {type(self.weights).__name__}")
        for name in ("path_deviation", "max_attitude_deviation"):
            object.__setattr__(self, name, check_scalar(getattr(self, name), f"planner.{name}", positive=True))
        if self.max_attitude_deviation > math.pi:
            raise FieldError("planner.max_attitude_deviation", "more than 180° (expected a tolerance up to 180°)")
        object.__setattr__(self, "line_tilt", check_scalar(self.line_tilt, "planner.line_tilt", nonneg=True))
        if self.line_tilt >= 0.5 * math.pi:
            raise FieldError("planner.line_tilt", f"{math.degrees(self.line_tilt):.6g}° (expected a tilt tolerance below 90°)")
        if self.line_tilt > 0 and self.mode != "optimization":
            raise FieldError("planner.line_tilt", "a tilt tolerance along the line needs mode = 'optimization' "
                             "(continuation keeps the axis)")
        object.__setattr__(self, "trajopt", _trajopt_weights(self.trajopt, self.mode))
        known = strategy_names()  # the registered strategies (planner.core.strategy)
        if not isinstance(self.paths, (str, tuple, list)):
            raise InputError(f"planner.paths: expected strategy names from {', '.join(known)}, got {echo(self.paths)}")
        paths = (self.paths,) if isinstance(self.paths, str) else tuple(self.paths)
        bad = [p for p in paths if p not in known]
        if not paths or bad or len(set(paths)) != len(paths):
            raise InputError(f"planner.paths: expected distinct names from {', '.join(known)}, got {echo(self.paths)}")
        object.__setattr__(self, "paths", paths)
        for name, lo, hi, unit in (("approach", 0.0, 10.0, "m"), ("free_time", 0.0, 600.0, "s"), ("free_resolution", 1e-4, 0.1, "rad")):
            v = check_scalar(getattr(self, name), f"planner.{name}", positive=True)
            if not lo <= v <= hi:
                raise FieldError(f"planner.{name}", f"expected {lo:g} to {hi:g} {unit}")
            object.__setattr__(self, name, v)
        if self.nominal_clearance not in NOMINAL_CLEARANCE:
            raise FieldError("planner.nominal_clearance", f"expected {' or '.join(map(repr, NOMINAL_CLEARANCE))}, got "
                             f"{echo(self.nominal_clearance)}")
        c = self.free_checks
        if isinstance(c, bool) or not isinstance(c, (int, np.integer)):
            raise FieldError("planner.free_checks", f"expected an integer 100..1e7, got {echo(c)}")
        if not 100 <= c <= 10**7:
            raise FieldError("planner.free_checks", f"{echo(c)} is out of range (expected 100..{10**7})")


#: The trajectory optimization's weights (:class:`planner.trajopt.TrajOptWeights`'s fields).
TRAJOPT_WEIGHTS = ("gamma", "smooth", "tilt", "manipulability")


def _trajopt_weights(w: Any, mode: str) -> dict[str, float]:
    """``trajopt`` as a plain dict of known weights in [0, :data:`MAX_WEIGHT`] (a mapping or a
    TrajOptWeights); only in optimization mode, where they have an effect."""
    if hasattr(w, "as_array") and not isinstance(w, Mapping):  # a TrajOptWeights
        w = {k: getattr(w, k) for k in TRAJOPT_WEIGHTS}
    if not isinstance(w, Mapping):
        raise FieldError("planner.optimization", f"expected weights by name ({', '.join(TRAJOPT_WEIGHTS)}), got {echo(w)}")
    bad = [k for k in w if k not in TRAJOPT_WEIGHTS]
    if bad:
        raise FieldError("planner.optimization", f"unknown weight {echo(bad[0])} (expected {', '.join(TRAJOPT_WEIGHTS)})")
    out = {k: check_scalar(v, f"planner.optimization.{k}", nonneg=True) for k, v in w.items()}
    big = [k for k, v in out.items() if v > MAX_WEIGHT]
    if big:
        raise FieldError(f"planner.optimization.{big[0]}", too_large(out[big[0]]))
    if w and mode != "optimization":
        raise FieldError("planner.optimization", "weights of the trajectory optimization need mode 'optimization' "
                         "(continuation does not optimize)")
    return out


#: The most interior line points a problem may ask for (directly or through ``max_step``).
MAX_WAYPOINTS = 100_000


@dataclass(frozen=True)
class ShapeSpec:
    """One primitive or mesh as a problem states it: ``kind`` (one of
    :data:`robot.shapes.SPEC_KINDS`), ``name``, sizes [m] (``extents``; ``radius``; ``radius`` +
    ``length``) or a mesh ``path`` (+ ``scale``, m per file unit), and its ``pose (4, 4)`` in its
    frame. :meth:`build` makes the :class:`robot.shapes.Shape` through
    :meth:`robot.shapes.Shape.from_spec`, the one shape builder."""

    kind: str
    name: str
    pose: np.ndarray
    extents: tuple[float, float, float] | None = None
    radius: float | None = None
    length: float | None = None
    path: str | None = None
    scale: float = 1.0

    def spec(self) -> dict[str, Any]:
        """The mapping :meth:`robot.shapes.Shape.from_spec` reads."""
        keys = {"box": ("extents",), "sphere": ("radius",), "cylinder": ("radius", "length"),
                "capsule": ("radius", "length"), "mesh": ("path", "scale")}.get(self.kind, ())
        return {"kind": self.kind, "name": self.name, "pose": self.pose, **{k: getattr(self, k) for k in keys}}

    def build(self) -> Any:
        from robot.collision.shapes import Shape

        return Shape.from_spec(self.spec())


@dataclass(frozen=True, eq=False)
class Geometry:
    """The gripper (shape poses in the tool frame), the target and the obstacles (world frame;
    ``frame = "goal"`` in a file places a shape relative to the nominal goal pose), and the names
    of the target's grasped features (``exclude``) that never count as a collision. The scenes
    made of it are built by :mod:`planner.problem.scenes`."""

    gripper: tuple[ShapeSpec, ...]
    target: tuple[ShapeSpec, ...]
    obstacles: tuple[ShapeSpec, ...] = ()
    exclude: tuple[str, ...] = ()


#: Where a problem's arm links' collision shapes come from ([robot.geometry] source).
BODY_SOURCES = ("capsules", "urdf")


@dataclass(frozen=True, eq=False)
class RobotGeometry:
    """The arm's own collision geometry ([robot.geometry]): ``source`` "capsules" (along the DH
    table, ``link_radius (6,)`` [m] per link, 0 for none) or "urdf" (the URDF's collision meshes),
    and ``allowed`` pairs of names that never count as a collision, beyond adjacent links: arm
    bodies ("link1".."link6" or URDF link names, "gripper"), world bodies ("target",
    "obstacle:<name>") or their shapes' names."""

    source: str = "capsules"
    link_radius: np.ndarray | None = None
    allowed: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class ClearanceOptions:
    """The clearance the whole motion keeps: ``min_clearance`` [m] ≥ 0 between every body of the
    arm (its links, the gripper) and the world (the target, the obstacles) and between its bodies;
    the grasp is chosen and every path is planned and verified against it. (A file states it as
    ``[envelope] min_clearance_mm``.)"""

    min_clearance: float = 0.0

    def __post_init__(self) -> None:
        v = check_scalar(self.min_clearance, "clearance.min_clearance", nonneg=True)
        if v > MAX_LENGTH:
            raise FieldError("clearance.min_clearance", f"beyond {MAX_LENGTH:g} m")
        object.__setattr__(self, "min_clearance", v)


@dataclass(frozen=True, eq=False)
class Problem:
    """A whole task, SI inside, plain data validated once, here. Build from a file with
    :func:`planner.loader.load_problem`, from a dict with :func:`planner.loader.problem_from_dict`,
    or directly. ``data`` keeps the file's own contents (for the plan's echo). Rules that need the
    planner's models — that a seizure can happen, that allowed pairs name bodies — are checked by
    the loader and, for a problem built in code, by the stage that builds the model. ``dynamics``:
    the arm's inertias, gravity, friction and torque limits (``[robot.dynamics]``), or None;
    ``simulation``: how to simulate the plan's tracking (``[simulation]``, which needs ``dynamics``)."""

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
    robot_geometry: RobotGeometry | None = None
    clearance: ClearanceOptions = field(default_factory=ClearanceOptions)
    dynamics: DynamicsParams | None = None
    simulation: SimulationSpec | None = None

    def __post_init__(self) -> None:
        src = self.source
        for name, cls in (("arm", Arm), ("failure", Failure), ("goal", Goal), ("envelope", Envelope),
                          ("planner", PlannerOptions), ("clearance", ClearanceOptions)):
            if not isinstance(getattr(self, name), cls):
                key = {"arm": "robot"}.get(name, name)
                raise ProblemError(src, key, f"expected a planner.{cls.__name__}" if cls is not Arm else
                                   f"expected a robot.Arm, got {type(self.arm).__name__}")
        if self.geometry is not None and not isinstance(self.geometry, Geometry):
            raise ProblemError(src, "geometry", f"expected a planner.Geometry, got {type(self.geometry).__name__}")
        if self.robot_geometry is not None and not isinstance(self.robot_geometry, RobotGeometry):
            raise ProblemError(src, "robot.geometry", f"expected a planner.problem.spec.RobotGeometry, got "
                               f"{type(self.robot_geometry).__name__}")
        for key, v, kind in (("robot.dynamics", self.dynamics, DynamicsParams), ("simulation", self.simulation, SimulationSpec)):
            if v is not None and not isinstance(v, kind):
                raise ProblemError(src, key, f"expected a {kind.__module__}.{kind.__name__}, got {type(v).__name__}")
        if not isinstance(self.data, Mapping):
            raise ProblemError(src, "data", f"expected the problem's contents as a mapping, got {type(self.data).__name__}")
        for name in ("name", "description", "source"):
            if not isinstance(getattr(self, name), str):
                raise ProblemError(src, name, f"expected a string, got {echo(getattr(self, name))}")
        try:
            object.__setattr__(self, "start_q", _joints6(self.start_q, "start_q"))
            if self.start_qd is not None:
                object.__setattr__(self, "start_qd", _joints6(self.start_qd, "start_qd"))
        except InputError as exc:
            raise ProblemError(src, "", str(exc)) from None
        try:
            self._check()
        except FieldError as exc:
            raise ProblemError(src, exc.field, exc.what) from None

    def _check(self) -> None:
        """The rules between the parts; each raises :class:`FieldError` naming the field."""
        if self.planner.mode == "optimization" and not self.arm.closed_form:
            raise FieldError("planner.mode", "the trajectory optimization polishes on the closed forms' IK branches; this "
                             "arm has no closed form (general IK): expected mode 'continuation'")
        self._check_failure()
        self._check_limits()
        self._check_goal()
        self._check_spacing()
        self._check_clearance()
        if self.simulation is not None and self.dynamics is None:
            raise FieldError("simulation", "a simulation needs the arm's dynamics (expected Problem.dynamics: [robot.dynamics] "
                             "in a problem file)")

    def _check_failure(self) -> None:
        f = self.failure
        j = f.joint - 1
        if f.mode == "locked":
            if f.angle is None or 0 < abs(float(self.start_q[j]) - f.angle) <= 1e-12:
                # the start's angle (none given, or the same one printed twice): a new Failure, the
                # caller's object is never written into
                object.__setattr__(self, "failure", Failure(f.joint, "locked", float(self.start_q[j])))
            elif abs(float(self.start_q[j]) - f.angle) > 1e-12:
                raise FieldError("failure.angle", f"joint {f.joint} is locked at {math.degrees(f.angle):.6g}° but the start "
                                 f"configuration has it at {math.degrees(self.start_q[j]):.6g}° (expected them equal)")
            if self.start_qd is not None and self.start_qd[j] != 0.0:
                raise FieldError("start.qd", f"the locked joint {f.joint} cannot move (expected its velocity 0)")
        else:
            if self.start_qd is not None and np.any(self.start_qd != 0.0):
                raise FieldError("start.qd", "the nominal motion starts at rest (expected no start velocity with a failure "
                                 "during motion)")
            if self.nominal_q is None:
                raise FieldError("failure.nominal", "a failure during motion needs the nominal motion's end: "
                                 "[failure.nominal] q_deg, or a goal given as joints")

    def _check_limits(self) -> None:
        arm = self.arm
        for key, q in (("start.q", self.start_q), ("failure.nominal", self.nominal_q)):
            if q is None or bool(np.all(arm.within_limits(q))):
                continue
            k = int(np.argmax((q < arm.q_min - 1e-12) | (q > arm.q_max + 1e-12)))
            raise FieldError(key, f"joint {k + 1} at {math.degrees(q[k]):.6g}° is outside its limits "
                             f"[{math.degrees(arm.q_min[k]):.6g}°, {math.degrees(arm.q_max[k]):.6g}°]")
        if self.start_qd is not None and np.any(np.abs(self.start_qd) > arm.v_max):
            k = int(np.argmax(np.abs(self.start_qd) / arm.v_max))
            raise FieldError("start.qd", f"joint {k + 1} moves at {math.degrees(self.start_qd[k]):.6g}°/s, beyond its speed "
                             f"limit {math.degrees(arm.v_max[k]):.6g}°/s")
        a = self.failure.angle
        k = self.failure.joint - 1
        if a is not None and not arm.q_min[k] - 1e-12 <= a <= arm.q_max[k] + 1e-12:
            raise FieldError("failure.angle", f"{math.degrees(a):.6g}° is outside joint {k + 1}'s limits "
                             f"[{math.degrees(arm.q_min[k]):.6g}°, {math.degrees(arm.q_max[k]):.6g}°]")

    def _check_goal(self) -> None:
        g = self.goal
        if g.q is not None:
            err = float(np.abs(self.arm.fk(g.q) - g.pose).max())
            if err > 1e-9:
                raise FieldError("goal", f"goal.pose is not FK(goal.q) of this arm (they differ by {err:.3g}; expected the "
                                 "pose the joints reach)")

    def _check_spacing(self) -> None:
        """``max_step`` may not ask for more waypoints than :data:`MAX_WAYPOINTS` on this arm."""
        opts = self.planner
        if opts.max_step is not None and opts.max_step < 2 * self.arm.reach / MAX_WAYPOINTS:
            raise FieldError("planner.max_step", f"{opts.max_step * 1e3:.4g} mm could need more than {MAX_WAYPOINTS:,} "
                             f"waypoints on this arm (expected at least {2e3 * self.arm.reach / MAX_WAYPOINTS:.3g} mm: its "
                             f"longest line / {MAX_WAYPOINTS:,})")

    def _check_clearance(self) -> None:
        """A clearance asked for (a minimum, or a weight rewarding it) needs shapes to measure it."""
        if self.geometry is not None:
            return
        if self.clearance.min_clearance > 0:
            raise FieldError("clearance.min_clearance", "a clearance with no [geometry] to keep clear of (expected "
                             "[geometry] gripper and target shapes, or no min_clearance)")
        if self.planner.weights.clearance > 0:
            raise FieldError("planner.weights.clearance", "a clearance weight with no [geometry] to measure it (expected "
                             "[geometry] gripper and target shapes, or no clearance weight)")

    def key(self, section: str, family: str) -> str:
        """The key as the file wrote it (``failure.angle_deg``), or ``section.family`` from code."""
        return file_key(self.data, f"{section}.{family}")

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
        f, e, p = self.failure, self.envelope, self.planner
        return {
            "name": self.name, "source": self.source, "input": dict(self.data),
            "si": {
                "robot": self.arm.name, "joint": f.joint, "failure_mode": f.mode, "locked_angle_rad": f.angle,
                "failure_time_s": f.time, "start_q_rad": self.start_q.tolist(), "goal_pose": self.goal.pose.tolist(),
                "goal_q_rad": None if self.goal.q is None else self.goal.q.tolist(),
                "envelope": {"axis": e.axis, "gamma_range_rad": list(e.gamma_range), "slide_range_m": list(e.slide_range),
                             "tilt_rad": e.tilt, "min_clearance_m": self.clearance.min_clearance},
                "planner": {"waypoints": p.waypoints, "max_step_m": p.max_step, "mode": p.mode, "period_s": p.period,
                            "paths": list(p.paths), "path_deviation_m": p.path_deviation,
                            "max_attitude_deviation_rad": p.max_attitude_deviation},
            },
        }


def unreachable(p: Problem) -> str:
    """Why no grasp of the envelope can be reached, told by the arm's reach alone (no IK): every
    grasp position (the goal's, slid along the free axis within the slide range; γ and the tilt turn
    the tool about it) lies beyond :attr:`~robot.model.kinematics.Kinematics.reach` from the arm's
    base. "" when some may be reached (or the goal was given as joints)."""
    if p.goal.q is not None:
        return ""
    T, arm = p.goal.pose, p.arm
    c = T[:3, 3] - arm.base[:3, 3]
    e = T[:3, "xyz".index(p.envelope.axis)]
    lo, hi = p.envelope.slide_range
    d = float(np.linalg.norm(c + min(max(-float(c @ e), lo), hi) * e))
    if d <= arm.reach * (1.0 + 1e-9) + 1e-12:
        return ""
    what = "the goal" if lo == hi == 0.0 else "the nearest grasp of the slide range"
    return (f"{p.key('goal', 'position')}: unreachable: {what} lies {d:.4g} m from the arm's base, beyond the arm's "
            f"reach of at most {arm.reach:.4g} m (expected a goal within reach)")


def _joints6(q: Any, name: str) -> np.ndarray:
    v = check_joints(q, name)
    if v.shape != (6,):
        raise InputError(f"{name}: expected 6 joint angles, got shape {v.shape}")
    return v.copy()
