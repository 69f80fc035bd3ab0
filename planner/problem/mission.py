"""Mission files (TOML) -> the typed :class:`~planner.problem.mission_spec.Mission`.

The format is documented key by key in ``docs/mission-format.md``. A mission file holds one
``[robot]`` (as a problem file's), ``[[tasks]]`` (each a problem file's ``[goal]``, ``[start]``,
``[envelope]``, ``[geometry]`` and ``[planner]`` under ``tasks.``), mission-wide ``[envelope]`` and
``[planner]`` defaults, the ``[failures]`` grid and the ``[atlas]`` settings. The rules are the
problem files' (:mod:`.loader`, on :mod:`.table`): units in the key names, every table rejects
unknown keys, and the first problem found raises :class:`~planner.problem.ProblemError` with one
line ``FILE: key.path: what is wrong (what was expected)``, e.g. ``mission.toml: tasks[3].goal.q_deg:
expected 6 numbers, got 5 entries``.

Each task is read as the problem file it makes (:func:`~planner.problem.problem_from_dict`), so a
task is valid exactly when that file is; its errors are named by the mission's keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from robot import Arm
from robot.core.checks import echo

from .errors import ProblemError
from .loader import _envelope, _planner, _robot, problem_from_dict, read_toml
from .mission_spec import DEFAULT_STEP, LEVELS, MAX_TASK_NAME, FailureGrid, Mission, MissionTask
from .table import _UNIT_SUFFIXES, Table, built

#: The tables of a task beyond its name and description: a problem file's, under ``tasks.``.
TASK_TABLES = ("goal", "start", "envelope", "geometry", "planner")
#: The tables whose mission-wide defaults a task's own table overrides key by key.
DEFAULT_TABLES = ("envelope", "planner")
_SUFFIXES = sorted(_UNIT_SUFFIXES, key=len, reverse=True)


def load_mission(path: str | Path) -> Mission:
    """Read and validate a TOML mission file -> :class:`Mission`. Raises :class:`ProblemError`."""
    return mission_from_dict(read_toml(path), source=str(path), base_dir=Path(path).parent)


def mission_from_dict(data: Mapping[str, Any], *, source: str = "<dict>", base_dir: str | Path | None = None) -> Mission:
    """A :class:`Mission` from the parsed contents of a mission file (see ``docs/mission-format.md``)."""
    base = None if base_dir is None else Path(base_dir)
    top = Table(data, "", source, base)
    name = top.string("name", Path(source).stem if source != "<dict>" else "mission", max_len=200) or "mission"
    if any(not c.isprintable() for c in name):
        raise top.err("name", f"{echo(name)} holds a control character (expected one printable line)")
    desc = top.string("description", "", max_len=2000) or ""
    robot = top.table("robot", required=True)
    assert robot is not None
    arm, _ = _robot(robot)
    defaults = _defaults(top)
    grid = _failures(top.table("failures"), arm)
    level = _atlas(top.table("atlas"))
    task_tables = top.tables("tasks")
    top.finish()
    if not task_tables:
        raise top.missing(["tasks"], "expected at least one [[tasks]] table")
    tasks: list[MissionTask] = []
    seen: dict[str, int] = {}
    for i, t in enumerate(task_tables):
        task = _task(t, arm, robot.data, defaults, level)
        if task.name in seen:
            raise t.err("name", f"{echo(task.name)} is also tasks[{seen[task.name]}]'s name (expected unique task names)")
        seen[task.name] = i
        tasks.append(task)
    return Mission(arm, tuple(tasks), grid, level, name, desc, source, data, base)


def _defaults(top: Table) -> dict[str, Mapping[str, Any]]:
    """The mission-wide [envelope] and [planner] tables, each validated alone (their own errors
    are named there; the rules between them and a task are checked with the task)."""
    out: dict[str, Mapping[str, Any]] = {}
    for k in DEFAULT_TABLES:
        t = top.table(k)
        if t is not None:
            if k == "envelope":
                _envelope(t)
            else:
                _planner(t)
            out[k] = t.data
    return out


def _atlas(t: Table | None) -> str:
    if t is None:
        return "feasibility"
    level = t.string("level", "feasibility", LEVELS)
    t.finish()
    return str(level)


def _failures(t: Table | None, arm: Arm) -> FailureGrid:
    """[failures]: the joints that may lock and the grid of their lock angles."""
    if t is None:
        return FailureGrid.regular(arm)
    joints = t.raw("joints", [1, 2, 3, 4, 5, 6])
    if (not isinstance(joints, list) or not joints
            or not all(isinstance(j, int) and not isinstance(j, bool) and 1 <= j <= 6 for j in joints)):
        raise t.err("joints", f"expected a list of joint numbers 1..6, e.g. [2, 3], got {echo(joints)}")
    if len(set(joints)) != len(joints):
        raise t.err("joints", f"a joint is named twice: {echo(joints)}")
    lo = t.quantity("angle_min", "angle", None)
    hi = t.quantity("angle_max", "angle", None)
    step = t.quantity("step", "angle", DEFAULT_STEP, positive=True)
    t.finish()
    return built(t, lambda: FailureGrid.regular(arm, joints, step=step, angle_min=lo, angle_max=hi))


def _task(t: Table, arm: Arm, robot: Any, defaults: Mapping[str, Mapping[str, Any]], level: str) -> MissionTask:
    """One [[tasks]] table, read as the problem file it makes; that file's errors named by the task's keys."""
    desc = t.string("description", "", max_len=2000) or ""
    own = {k: t.raw(k) for k in TASK_TABLES}
    name = t.string("name", None, required=True, max_len=MAX_TASK_NAME)
    t.finish()
    assert name is not None
    if not name or any(not c.isprintable() for c in name):
        raise t.err("name", f"{echo(name)} (expected one printable line, not empty)")
    for k, v in own.items():
        if v is not None:
            Table(v, t.key(k), t.src, t.base_dir)  # a table, or the error naming it
    if own["goal"] is None:
        raise t.missing(["goal"], "a required table: the task's goal pose or joints, as a problem's [goal]")
    start = own["start"]
    if start is None and level == "plan":
        raise t.err("start", f"missing: task {name!r} has no start, and level \"plan\" plans each task from its start "
                    "(expected [tasks.start] q_deg or q_rad)")
    qd = [k for k in start or {} if k.startswith("qd")]
    if qd:
        raise Table(start, t.key("start"), t.src, None).err(qd[0], "a task starts at rest: a locked joint cannot move "
                                                            "(expected only q_deg or q_rad)")
    if start is None:  # every joint at 0 (the grasp stage's default reference), clipped into its limits
        start = {"q_rad": np.clip(np.zeros(6), arm.q_min, arm.q_max).tolist()}
    d: dict[str, Any] = {"name": name, "description": desc, "robot": robot, "failure": {"joint": 1, "mode": "locked"},
                         "start": start, "goal": own["goal"]}
    for k in ("envelope", "planner"):
        table = _merged(defaults.get(k), own[k])
        if table is not None:
            d[k] = table
    if own["geometry"] is not None:
        d["geometry"] = own["geometry"]
    try:
        p = problem_from_dict(d, source=t.src, base_dir=t.base_dir)
    except ProblemError as exc:
        raise _task_error(exc, t, own, name) from None
    p = replace(p, arm=arm)  # one arm for the whole mission: its solvers and caches are shared
    return MissionTask(name, p, own["start"] is not None, desc)


def family(key: str) -> str:
    """A key without its unit (``gamma_deg`` → ``gamma``, ``free_time_limit_s`` → ``free_time_limit``)."""
    for u in _SUFFIXES:
        if key.endswith("_" + u) and len(key) > len(u) + 1:
            return key[: -len(u) - 1]
    return key


def _merged(default: Mapping[str, Any] | None, own: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """A mission-wide default table under a task's own: the task's keys replace the default's of
    the same quantity, whatever its unit (a sub-table, like ``[planner.weights]``, as a whole)."""
    if default is None and own is None:
        return None
    mine = {family(k) for k in own or {}}
    out = {k: v for k, v in (default or {}).items() if family(k) not in mine}
    out.update(own or {})
    return out


def _task_error(exc: ProblemError, t: Table, own: Mapping[str, Any], name: str) -> ProblemError:
    """The task's problem file's error as the mission's: ``goal.q_deg`` → ``tasks[3].goal.q_deg``;
    a key the task took from a mission-wide default is named there, with the task."""
    head, _, rest = exc.key.partition(".")
    if head in DEFAULT_TABLES:
        first = family(rest.split(".", 1)[0].split("[", 1)[0])
        mine = own[head] is not None and (not rest or first in {family(k) for k in own[head]})
        if not mine:
            return ProblemError(exc.source, exc.key, f"{exc.what} (in {t.path}, {name!r}, which takes it from the mission's [{head}])")
    if head == "robot":
        return ProblemError(exc.source, exc.key, f"{exc.what} (in {t.path}, {name!r})")
    if head in ("", "name", "description", "failure"):
        return ProblemError(exc.source, t.path if head in ("", "failure") else t.key(head), exc.what)
    return ProblemError(exc.source, f"{t.path}.{exc.key}", exc.what)

