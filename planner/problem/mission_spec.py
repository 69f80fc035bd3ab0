"""A mission as plain data (SI inside: m, rad): one arm, a dozen tasks and a grid of failures.

A :class:`Mission` asks, for each joint of its :class:`FailureGrid` locked at each angle of its
grid, which of its :class:`MissionTask` s stay feasible, at the depth its ``level`` says
(``"feasibility"``, ``"grasp"`` or ``"plan"``). A cell (task, joint, angle) is exactly a problem
file: :meth:`MissionTask.problem_for` gives it as a :class:`~planner.problem.Problem`, the task's
own problem with the joint locked at the angle. Read a mission from a file with
:func:`planner.problem.mission.load_mission` (``docs/mission-format.md``); these classes validate
what code builds and compute nothing heavy.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from robot import Arm
from robot.core.checks import check_joint_number, check_scalar, echo

from .envelope import Envelope
from .errors import FieldError, ProblemError
from .spec import ClearanceOptions, Failure, Geometry, PlannerOptions, Problem

#: What a mission computes per cell: the fast γ engine, the full grasp stage, the whole pipeline.
LEVELS = ("feasibility", "grasp", "plan")
#: The lock angles' default spacing [rad].
DEFAULT_STEP = math.radians(5.0)
#: A grid point within this of a range's upper end [rad] is on the grid (the end is included).
GRID_TOL = 1e-9
#: The most lock angles one joint's grid may hold.
MAX_ANGLES = 1_000_000
#: A task's name: one printable line of at most this many characters.
MAX_TASK_NAME = 100
_TURN = 2.0 * math.pi
_DEG = math.pi / 180.0  # the problem files' factor, so 30° on a grid is the angle "angle_deg = 30" reads


def grid(lo: float, hi: float, step: float) -> np.ndarray:
    """The lock angles [rad] of the range [``lo``, ``hi``]: lo, lo + step, … up to hi, hi included
    when it lies within :data:`GRID_TOL` of a grid point. A range of a full turn or more is one
    turn, half-open: [−π, π) when the range holds it, else [lo, lo + 2π) (a lock at θ + 2π is the
    lock at θ). The points are computed in degrees (lo° + k·step°, then × π/180, lo° and step°
    rounded to 9 decimals when they are that within round-off), so a grid point of 30° is exactly
    the angle a problem file's ``angle_deg = 30`` gives."""
    half_open = hi - lo >= _TURN - GRID_TOL
    if half_open:
        lo = -math.pi if lo <= -math.pi + GRID_TOL and hi >= math.pi - GRID_TOL else lo
        hi = lo + _TURN
    n = int(math.floor((hi - lo + GRID_TOL) / step)) + 1
    if n > MAX_ANGLES:
        raise FieldError("failures.step", f"{math.degrees(step):.6g}° gives {n:,} lock angles over "
                         f"{math.degrees(hi - lo):.6g}° (expected at most {MAX_ANGLES:,} per joint)")
    lo_d, step_d = _snapped(lo / _DEG), _snapped(step / _DEG)
    q = (lo_d + step_d * np.arange(n)) * _DEG
    q = q[q < hi - GRID_TOL] if half_open else np.minimum(q, hi)
    q[0] = max(q[0], lo)
    return q


def _snapped(deg: float) -> float:
    """``deg`` [°] rounded to 9 decimals when it is that within round-off (30° read in radians and
    back is 29.999999999999996°: 30 again); any other value unchanged."""
    r = round(deg, 9)
    return r if abs(deg - r) <= 1e-12 * max(1.0, abs(deg)) else deg


@dataclass(frozen=True, eq=False)
class FailureGrid:
    """The failures a mission is asked about: each joint of ``joints`` (numbered 1–6, in order)
    locked at each angle of ``angles[joint]`` (a read-only (K,) array [rad], within the arm's
    limits). Build the regular grid of a range and step with :meth:`regular`."""

    joints: tuple[int, ...]
    angles: Mapping[int, np.ndarray]

    def __post_init__(self) -> None:
        try:
            joints = tuple(check_joint_number(j, "failures.joints") for j in self.joints)
        except TypeError:
            raise FieldError("failures.joints", f"expected joint numbers 1..6, got {echo(self.joints)}") from None
        if not joints or len(set(joints)) != len(joints):
            raise FieldError("failures.joints", f"expected distinct joint numbers 1..6, at least one, got {echo(list(joints))}")
        if not isinstance(self.angles, Mapping) or set(self.angles) != set(joints):
            raise FieldError("failures.angles", f"expected lock angles for exactly the joints {list(joints)}")
        angles: dict[int, np.ndarray] = {}
        for j in joints:
            a = np.array(self.angles[j], dtype=float).reshape(-1)
            if not a.size or not np.all(np.isfinite(a)):
                raise FieldError("failures.angles", f"joint {j}: expected at least one finite lock angle")
            a.setflags(write=False)
            angles[j] = a
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "angles", angles)

    @classmethod
    def regular(cls, arm: Arm, joints: Iterable[int] = (1, 2, 3, 4, 5, 6), *, step: float = DEFAULT_STEP,
                angle_min: float | None = None, angle_max: float | None = None) -> FailureGrid:
        """Each joint's :func:`grid` with spacing ``step`` [rad] over [``angle_min``, ``angle_max``]
        [rad] clipped to its limits (None: the limit itself). A joint whose limits hold no angle
        of the range is an error naming it."""
        step = check_scalar(step, "failures.step", positive=True)
        lo = None if angle_min is None else check_scalar(angle_min, "failures.angle_min")
        hi = None if angle_max is None else check_scalar(angle_max, "failures.angle_max")
        if lo is not None and hi is not None and lo > hi:
            raise FieldError("failures.angle_max", f"{math.degrees(hi):.6g}° < angle_min {math.degrees(lo):.6g}° "
                             "(expected angle_min <= angle_max)")
        joints = tuple(joints)
        out: dict[int, np.ndarray] = {}
        for j in joints:
            k = check_joint_number(j, "failures.joints") - 1
            q_lo, q_hi = float(arm.q_min[k]), float(arm.q_max[k])
            a, b = q_lo if lo is None else max(lo, q_lo), q_hi if hi is None else min(hi, q_hi)
            if a > b:
                fld = "failures.angle_min" if lo is not None and lo > q_hi else "failures.angle_max"
                raise FieldError(fld, f"joint {j}'s limits [{math.degrees(q_lo):.6g}°, {math.degrees(q_hi):.6g}°] hold no "
                                 f"angle of [{_deg(lo, '-')}, {_deg(hi, '+')}] (expected a range that meets each joint's limits)")
            out[j] = grid(a, b, step)
        return cls(joints, out)

    @property
    def count(self) -> int:
        """The number of (joint, angle) failures."""
        return sum(len(a) for a in self.angles.values())

    def __iter__(self) -> Iterator[tuple[int, float]]:
        """Every failure (joint, angle [rad]), joint by joint, angles ascending as the grid lists them."""
        for j in self.joints:
            for a in self.angles[j]:
                yield j, float(a)


def _deg(v: float | None, side: str) -> str:
    return f"{side}∞" if v is None else f"{math.degrees(v):.6g}°"


@dataclass(frozen=True, eq=False)
class MissionTask:
    """One task of a mission: ``name`` (unique within it, one printable line), ``description``,
    and ``problem``, the task as a problem file states it — the mission's arm, the task's goal,
    start, envelope, geometry and planner — with a placeholder failure (joint 1 locked where the
    start has it). ``has_start``: the task gave a start (a task without one starts at every free
    joint's 0, clipped into its limits, as the grasp stage's default; level "plan" needs one)."""

    name: str
    problem: Problem
    has_start: bool = True
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.problem, Problem):
            raise ProblemError("<code>", "tasks", f"expected a planner.Problem, got {type(self.problem).__name__}")
        _check_name(self.name, self.problem.source, "tasks.name")
        if not isinstance(self.description, str):
            raise ProblemError(self.problem.source, "tasks.description", f"expected a string, got {echo(self.description)}")

    @property
    def T(self) -> np.ndarray:
        """The goal pose (4, 4) [m]: the tool in the world, as the problem's goal resolves it."""
        return self.problem.goal.pose

    @property
    def goal_q(self) -> np.ndarray | None:
        """The goal's joints (6,) [rad] when it was given as joints (its pose is their FK)."""
        return self.problem.goal.q

    @property
    def envelope(self) -> Envelope:
        """The grasp envelope: the free ``axis``, ``gamma_range`` [rad], slide and tilt."""
        return self.problem.envelope

    @property
    def clearance(self) -> ClearanceOptions:
        return self.problem.clearance

    @property
    def geometry(self) -> Geometry | None:
        return self.problem.geometry

    @property
    def planner(self) -> PlannerOptions:
        return self.problem.planner

    @property
    def start_q(self) -> np.ndarray | None:
        """The task's start (6,) [rad], None when it gave none."""
        return self.problem.start_q if self.has_start else None

    def problem_for(self, joint: int, angle: float) -> Problem:
        """The cell's problem: this task with joint ``joint`` (1–6) locked at ``angle`` [rad] —
        the problem file of the task's tables, the mission's ``[robot]`` and ``[failure] joint,
        angle_rad, mode = "locked"``, its start the task's with the locked joint at ``angle``
        (``data`` holds that file). The arm and the geometry are the task's, not rebuilt.
        An angle outside the joint's limits raises :class:`ProblemError` (``failure.angle``)."""
        j = check_joint_number(joint, "joint")
        a = check_scalar(angle, "angle")
        p = self.problem
        lo, hi = float(p.arm.q_min[j - 1]), float(p.arm.q_max[j - 1])
        if not lo - 1e-12 <= a <= hi + 1e-12:
            raise ProblemError(p.source, "failure.angle", f"{math.degrees(a):.6g}° is outside joint {j}'s limits "
                               f"[{math.degrees(lo):.6g}°, {math.degrees(hi):.6g}°]")
        q = p.start_q.copy()
        q[j - 1] = a
        name = f"{self.name} (joint {j} locked at {math.degrees(a):.6g}°)"
        data = {**p.data, "name": name, "failure": {"joint": j, "mode": "locked", "angle_rad": a},
                "start": {"q_rad": q.tolist()}}
        return replace(p, failure=Failure(j, "locked", a), start_q=q, name=name, data=data)


def _check_name(name: Any, source: str, key: str) -> None:
    if not isinstance(name, str) or not name or len(name) > MAX_TASK_NAME or not name.isprintable():
        raise ProblemError(source, key, f"{echo(name)} (expected one printable line of 1 to {MAX_TASK_NAME} characters)")


@dataclass(frozen=True, eq=False)
class Mission:
    """One arm (``arm``), its ``tasks`` and the ``failures`` to ask about, and what to compute per
    cell (``level``, one of :data:`LEVELS`). ``data`` keeps the file's contents (a worker may
    rebuild the mission from them with :func:`planner.problem.mission.mission_from_dict`),
    ``base_dir`` the folder its relative paths (URDF, meshes) start from."""

    arm: Arm
    tasks: tuple[MissionTask, ...]
    failures: FailureGrid
    level: str = "feasibility"
    name: str = "mission"
    description: str = ""
    source: str = "<code>"
    data: Mapping[str, Any] = field(default_factory=dict)
    base_dir: Path | None = None

    def __post_init__(self) -> None:
        src = self.source
        if not isinstance(self.arm, Arm):
            raise ProblemError(src, "robot", f"expected a robot.Arm, got {type(self.arm).__name__}")
        tasks = tuple(self.tasks) if isinstance(self.tasks, (list, tuple)) else None
        if not tasks or not all(isinstance(t, MissionTask) for t in tasks):
            raise ProblemError(src, "tasks", "expected at least one planner.problem.MissionTask")
        object.__setattr__(self, "tasks", tasks)
        if not isinstance(self.failures, FailureGrid):
            raise ProblemError(src, "failures", f"expected a planner.problem.FailureGrid, got {type(self.failures).__name__}")
        if self.level not in LEVELS:
            raise ProblemError(src, "atlas.level", f"expected one of {', '.join(map(repr, LEVELS))}, got {echo(self.level)}")
        seen: dict[str, int] = {}
        for i, t in enumerate(tasks):
            if t.name in seen:
                raise ProblemError(src, f"tasks[{i}].name", f"{echo(t.name)} is also tasks[{seen[t.name]}]'s name "
                                   "(expected unique task names)")
            seen[t.name] = i
            if self.level == "plan" and not t.has_start:
                raise ProblemError(src, f"tasks[{i}].start", f"missing: task {t.name!r} has no start, and level \"plan\" "
                                   "plans each task from its start (expected [tasks.start] q_deg or q_rad)")
        for j in self.failures.joints:
            a, k = self.failures.angles[j], j - 1
            if np.any(a < self.arm.q_min[k] - 1e-12) or np.any(a > self.arm.q_max[k] + 1e-12):
                raise ProblemError(src, "failures", f"joint {j}: a lock angle outside its limits [{math.degrees(self.arm.q_min[k]):.6g}°, "
                                   f"{math.degrees(self.arm.q_max[k]):.6g}°]")

    @property
    def cells(self) -> int:
        """The number of (task, joint, angle) cells."""
        return len(self.tasks) * self.failures.count

    def task(self, name: str) -> MissionTask:
        """The task named ``name``."""
        for t in self.tasks:
            if t.name == name:
                return t
        raise KeyError(f"no task named {name!r} (the mission's: {', '.join(t.name for t in self.tasks)})")
