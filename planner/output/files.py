"""Every file ftplan writes or reads back: ``trajectory.csv``, the ROS-style joint trajectory
(``trajectory.ros.json``), ``plan.json`` and the written plan as a :class:`~planner.verify.PlanRecord`;
the one JSON sanitizer (:func:`plain`); and :class:`OutputDir`, which owns an output directory for
one run: locked against other runs, written into a temporary folder, then moved in, with every
stale file of the same kind removed.

``trajectory.csv``: one row per sample on the uniform grid t_k = k·period; columns ``t_s``,
``phase`` (``nominal`` / ``stop`` / the path's strategy, e.g. ``line``), then per joint (named as
the arm names them) ``<name>_q_rad``, ``…_qd_rad_s``, ``…_qdd_rad_s2``, ``…_qddd_rad_s3``; with dynamics also
``<name>_tau_nm`` (the torques the verifier recomputed; from the seizure on the locked joint's is
its brake's load; ``ftplan verify`` recomputes them and does not read them back). Numbers
are printed in the shortest form that reads back bit for bit (so the locked joint stays exact),
never as ``-0``.

``trajectory.ros.json``: the fields of a ROS ``trajectory_msgs/JointTrajectory`` (``header``,
``joint_names``, ``points[]`` with ``positions``, ``velocities``, ``accelerations``, ``effort``
(the torques with dynamics, else empty) and ``time_from_start`` {``sec``, ``nanosec``}), the layout MoveIt and ros2_control consume. It is
read back held to the message's types (:func:`ros_violations`) and, with the period, to the grid.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from planner.core.trajectory import JointTrajectory
from planner.verify.acceptance import PlanRecord
from robot.core.checks import echo
from robot.core.errors import InputError

#: The layout version of plan.json this code reads and writes.
FORMAT_VERSION = 1

CSV_NAME, ROS_NAME, JSON_NAME = "trajectory.csv", "trajectory.ros.json", "plan.json"
#: The largest JSON file [bytes] :func:`read_json` reads (256 MB); ``ftplan plan`` writes none larger.
MAX_JSON_BYTES = 256 << 20
_T = TypeVar("_T")
ORDERS = (("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2"), ("qddd", "rad_s3"))
LOCK_NAME = ".ftplan.lock"


# ------------------------------------------------------------------------------------ JSON
def plain(x: Any) -> Any:
    """numpy scalars and arrays, tuples, enums and non-finite floats -> strict-JSON values (NaN and
    inf become null); mapping keys become strings."""
    if isinstance(x, dict):
        return {str(k.value if isinstance(k, enum.Enum) else k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, enum.Enum):
        return plain(x.value)
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (str, int)) or x is None:
        return x
    if hasattr(x, "isoformat"):  # TOML dates and times
        return x.isoformat()
    return str(x)


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def dumps(d: Any) -> str:
    """Strict JSON (no NaN), indented."""
    return json.dumps(plain(d), indent=1, allow_nan=False, ensure_ascii=False)


def read_json(path: Path, what: str) -> Any:
    """A JSON file written by ftplan, or one :class:`InputError` naming it."""
    try:
        if Path(path).stat().st_size > MAX_JSON_BYTES:
            raise InputError(f"{path}: larger than {MAX_JSON_BYTES >> 20} MB (expected {what})")
        return json.loads(Path(path).read_text(encoding="utf-8"), parse_constant=_no_constant)
    except RecursionError:
        raise InputError(f"{path}: nested too deeply to read (expected {what})") from None
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{path}: not strict JSON ({echo(str(exc))})") from None
    except FileNotFoundError:
        raise InputError(f"{path}: no such file (expected {what})") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory (expected {what})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not JSON ({exc})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None


# ------------------------------------------------------------------------------------ CSV
def csv_columns(joint_names: Iterable[str], torques: bool = False) -> list[str]:
    """The CSV's header: time, phase, q/q̇/q̈/q⃛ per joint and, with ``torques``, ``<name>_tau_nm``."""
    names = list(joint_names)
    return ["t_s", "phase"] + [f"{n}_{o}_{u}" for o, u in ORDERS for n in names] + [f"{n}_tau_nm" for n in names if torques]


def _num(v: float) -> str:
    return repr(v + 0.0)  # + 0.0 turns -0.0 into 0.0; repr is the shortest exact form


def write_csv(path: Path, traj: JointTrajectory, joint_names: Iterable[str], tau: np.ndarray | None = None) -> None:
    """t, phase and q, qd, qdd, qddd per joint, one row per sample (see the module docstring); with
    ``tau (K, 6)`` [N·m] the joint torques too (the locked joint's from the seizure on: its brake's)."""
    phase = traj.phase if len(traj.phase) == len(traj) else np.full(len(traj), "")
    data = np.column_stack([traj.q, traj.qd, traj.qdd, traj.qddd] + ([] if tau is None else [tau])).tolist()
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(csv_columns(joint_names, tau is not None)) + "\n")
        for t, ph, row in zip(traj.t.tolist(), phase.tolist(), data, strict=True):
            fh.write(f"{_num(t)},{ph},{','.join(map(_num, row))}\n")


def read_csv(path: Path) -> tuple[JointTrajectory, list[str]]:
    """A trajectory (with its phase labels) and the joint names from :func:`write_csv`'s file."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: is a directory (expected the plan's {CSV_NAME})")
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().rstrip("\n").split(",")
            rows = [line.rstrip("\n").split(",") for line in fh if line.strip()]
    except FileNotFoundError:
        raise InputError(f"{path}: no such file (expected the plan's {CSV_NAME})") from None
    except (UnicodeDecodeError, OSError) as exc:
        raise InputError(f"{path}: cannot read as text ({exc})") from None
    names = [c[: -len("_q_rad")] for c in header[2:8] if c.endswith("_q_rad")]
    if len(names) != 6 or header not in (csv_columns(names), csv_columns(names, True)):
        raise InputError(f"{path}: header: not an ftplan trajectory (expected the columns t_s,phase,<joint>_q_rad,…)")
    if not rows or any(len(r) != len(header) for r in rows):
        bad = next((i for i, r in enumerate(rows) if len(r) != len(header)), 0)
        raise InputError(f"{path}: row {bad + 2}: expected {len(header)} columns (at least one row of samples)")
    try:
        num = np.array([[float(x) for x in [r[0], *r[2:]]] for r in rows])
    except ValueError as exc:
        raise InputError(f"{path}: malformed numbers ({exc})") from None
    phase = np.array([r[1] for r in rows], dtype="<U16")
    q, qd, qdd, qddd = (num[:, 1 + 6 * k: 7 + 6 * k] for k in range(4))   # torques, if written, are recomputed by verify
    return JointTrajectory(num[:, 0], q, qd, qdd, qddd, phase=phase), names


# ------------------------------------------------------------------------------------ ROS
#: The message's keys at each level (no other is written, none other is read).
_MSG_KEYS, _HEADER_KEYS = ("header", "joint_names", "points"), ("stamp", "frame_id")
_POINT_KEYS, _TIME_KEYS = ("positions", "velocities", "accelerations", "effort", "time_from_start"), ("sec", "nanosec")
#: How many of a ROS file's violations verify lists (the rest are counted).
ROS_SAID = 5


def _ros_time(t: float) -> tuple[int, int]:
    """``t`` (s) as ``time_from_start`` {sec, nanosec}: whole nanoseconds, nanosec in [0, 1e9)."""
    sec = int(math.floor(t))
    ns = int(round((t - sec) * 1e9))
    return (sec + 1, ns - 1_000_000_000) if ns >= 1_000_000_000 else (sec, ns)


def ros_message(traj: JointTrajectory, joint_names: Iterable[str], frame_id: str = "base",
                tau: np.ndarray | None = None) -> dict[str, Any]:
    """The trajectory as the fields of a ROS ``trajectory_msgs/JointTrajectory``; ``effort`` the
    joint torques ``tau (K, 6)`` [N·m] when given, else empty."""
    points = []
    efforts = [[] for _ in traj.t] if tau is None else np.asarray(tau, float).tolist()
    for t, q, qd, qdd, e in zip(traj.t.tolist(), traj.q.tolist(), traj.qd.tolist(), traj.qdd.tolist(), efforts, strict=True):
        sec, ns = _ros_time(t)
        points.append({"positions": q, "velocities": qd, "accelerations": qdd, "effort": e,
                       "time_from_start": {"sec": sec, "nanosec": ns}})
    return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame_id}, "joint_names": list(joint_names),
            "points": points}


def _is_int(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_real(x: Any) -> bool:
    """A JSON number that is a finite float64 (not a boolean, a string or an integer beyond floats)."""
    if not isinstance(x, (int, float)) or isinstance(x, bool):
        return False
    try:
        return math.isfinite(float(x))
    except OverflowError:
        return False


def _keys(o: Any, keys: tuple[str, ...], where: str, out: list[str]) -> bool:
    """``o`` is an object of exactly ``keys`` (what is not is said into ``out``); False when it is not an object or lacks one."""
    if not isinstance(o, dict):
        out.append(f"{where}: expected an object {{{', '.join(keys)}}}, got {type(o).__name__} {echo(o, 60)}")
        return False
    out += [f"{where}: unknown key {echo(k, 60)} (expected only {', '.join(keys)})" for k in o if k not in keys]
    missing = [k for k in keys if k not in o]
    out += [f"{where}: missing {k}" for k in missing]
    return not missing


def _stamp(o: Any, where: str, out: list[str]) -> int | None:
    """A ``builtin_interfaces/Time`` {sec: int32, nanosec: uint32 below 1e9} in nanoseconds, or None (said into ``out``)."""
    if not _keys(o, _TIME_KEYS, where, out):
        return None
    sec, ns = o["sec"], o["nanosec"]
    good = True
    if not (_is_int(sec) and -(2**31) <= sec < 2**31):
        out.append(f"{where}.sec: expected an int32 (a whole number of seconds), got {echo(sec, 60)}")
        good = False
    if not (_is_int(ns) and 0 <= ns < 1_000_000_000):
        out.append(f"{where}.nanosec: expected a uint32 below 1000000000 (whole nanoseconds), got {echo(ns, 60)}")
        good = False
    return sec * 1_000_000_000 + ns if good else None


def _reals(a: Any, sizes: tuple[int, ...], where: str, out: list[str]) -> None:
    """``a`` is an array of real numbers of one of ``sizes`` (what is not is said into ``out``)."""
    if not isinstance(a, list):
        out.append(f"{where}: expected an array of real numbers, got {type(a).__name__} {echo(a, 60)}")
        return
    bad = next((i for i, x in enumerate(a) if not _is_real(x)), None)
    if bad is not None:
        out.append(f"{where}[{bad}]: expected a real number, got {type(a[bad]).__name__} {echo(a[bad], 60)}")
    elif len(a) not in sizes:
        out.append(f"{where}: expected {' or '.join(map(str, sizes))} numbers (one per joint), got {len(a)}")


def ros_violations(msg: Any, name: str) -> tuple[list[str], list[int]]:
    """Where ``msg`` (a read ``trajectory.ros.json``, its file called ``name``) is not the message
    :func:`ros_message` writes: keys other than the message's or missing at any level, positions,
    velocities and accelerations not 6 real numbers (effort: none or 6), times not an int32 sec and
    a uint32 nanosec below 1e9. One line per violation, each naming the file, the point and the
    field; and the points' times (ns) when there is none."""
    out: list[str] = []
    if not _keys(msg, _MSG_KEYS, name, out):
        return out, []
    if _keys(msg["header"], _HEADER_KEYS, f"{name}: header", out):
        _stamp(msg["header"]["stamp"], f"{name}: header.stamp", out)
        if not isinstance(msg["header"]["frame_id"], str):
            out.append(f"{name}: header.frame_id: expected a string, got {echo(msg['header']['frame_id'], 60)}")
    names = msg["joint_names"]
    if not (isinstance(names, list) and len(names) == 6):
        out.append(f"{name}: joint_names: expected the 6 joints' names, got {echo(names, 60)}")
    else:
        out += [f"{name}: joint_names[{i}]: expected a string, got {echo(n, 60)}" for i, n in enumerate(names) if not isinstance(n, str)]
    pts = msg["points"]
    if not (isinstance(pts, list) and pts):
        return out + [f"{name}: points: expected an array of at least one point, got {echo(pts, 60)}"], []
    times: list[int] = []
    for k, p in enumerate(pts):
        where = f"{name}: points[{k}]"
        if not isinstance(p, dict):
            out.append(f"{where}: expected an object {{{', '.join(_POINT_KEYS)}}}, got {type(p).__name__} {echo(p, 60)}")
            continue
        _keys(p, _POINT_KEYS, where, out)
        for key in _POINT_KEYS[:4]:
            if key in p:
                _reals(p[key], (0, 6) if key == "effort" else (6,), f"{where}.{key}", out)
        ns = _stamp(p["time_from_start"], f"{where}.time_from_start", out) if "time_from_start" in p else None
        times.append(-1 if ns is None else ns)
    return out, ([] if out else times)


def ros_off_grid(times: list[int], name: str, period: float) -> list[str]:
    """The points whose ``time_from_start`` (``times``, ns) is not their sample's k·``period`` as
    :func:`ros_message` writes it (to the nanosecond; k counted on from the first point's)."""
    k0 = round(times[0] * 1e-9 / period) if times else 0
    out = []
    for k, ns in enumerate(times):
        sec, nsec = _ros_time((k0 + k) * period)
        if ns != sec * 1_000_000_000 + nsec:
            out.append(f"{name}: points[{k}].time_from_start: sec {ns // 1_000_000_000}, nanosec {ns % 1_000_000_000} is not "
                       f"sample {k0 + k}'s time {k0 + k}·{period:g} s (expected sec {sec}, nanosec {nsec}: the grid to the nanosecond)")
    return out


def _load_ros(path: Path, name: str, period: float | None) -> tuple[JointTrajectory | None, list[str], list[str]]:
    """The trajectory of a ROS file (None when it is not the message), its joint names and where
    it is not the message or (with ``period``) off the grid, each line starting with ``name``."""
    msg = read_json(path, f"the plan's {ROS_NAME}")
    bad, times = ros_violations(msg, name)
    if bad:
        return None, [], bad
    pts = msg["points"]
    t = np.array([p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in pts], dtype=float)
    q, qd, qdd = (np.array([p[k] for p in pts], dtype=float).reshape(-1, 6) for k in ("positions", "velocities", "accelerations"))
    off = [] if period is None else ros_off_grid(times, name, period)  # read all the same, for verify to refuse
    return JointTrajectory(t, q, qd, qdd, np.zeros_like(q)), list(msg["joint_names"]), off


def read_ros(path: Path, period: float | None = None) -> tuple[JointTrajectory, list[str]]:
    """A trajectory from :func:`ros_message`'s file (jerk is not part of the message: zeros);
    :class:`InputError` naming the file, the point and the field where it is not the message
    (or, with ``period``, where a time is off the grid k·period)."""
    traj, names, bad = _load_ros(path, str(path), period)
    if bad or traj is None:
        raise InputError(bad[0] + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""))
    return traj, names


# ------------------------------------------------------------------------------------ the written plan
def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_plan(d: Path) -> tuple[dict[str, Any], PlanRecord | None, list[str]]:
    """``plan.json`` of the directory ``d``, the plan it records (None when infeasible, or when its
    only trajectory file is not the message it should be: then the problems say where) and what is
    wrong between plan.json and the files beside it: a trajectory file the manifest does not list
    or whose SHA-256 differs, joint names that are not the plan's, a ROS file that is not the
    message :func:`ros_message` writes (:func:`ros_violations`, times off the grid) or whose samples
    are not the CSV's, a ``-0`` in the CSV. Bad JSON or a field of the wrong type raises :class:`InputError`."""
    where = Path(d) / JSON_NAME
    plan = read_json(where, "a directory written by 'ftplan plan'")
    if not isinstance(plan, dict) or plan.get("format_version") != FORMAT_VERSION:
        raise InputError(f"{where}: not a plan of this ftplan (expected format_version {FORMAT_VERSION}, "
                         f"got {plan.get('format_version') if isinstance(plan, dict) else type(plan).__name__!r})")
    if not isinstance(plan.get("success"), bool):
        raise InputError(f"{where}: success: expected true or false")
    if not plan["success"]:
        return plan, None, []
    files = plan.get("files")
    if not isinstance(files, dict) or not all(isinstance(v, dict) and isinstance(v.get("sha256"), str) for v in files.values()):
        raise InputError(f"{where}: files: expected the run's files with their sha256")
    present = [n for n in (CSV_NAME, ROS_NAME) if n in files]
    if not present:
        raise InputError(f"{where}: files: lists no trajectory file ({CSV_NAME} or {ROS_NAME})")
    problems = [f"{n} is not the file this plan.json was written with (its SHA-256 differs)" for n in present
                if (Path(d) / n).is_file() and sha256(Path(d) / n) != files[n]["sha256"]]  # not a file: its reader says so
    problems += [f"{n} is here but plan.json does not list it (a file of another run?)" for n in (CSV_NAME, ROS_NAME)
                 if n not in files and (Path(d) / n).exists()]
    traj, names = _read_trajectory(Path(d), plan, present, problems)
    if traj is None:
        return plan, None, problems
    nan = _non_finite(traj, CSV_NAME if CSV_NAME in present else ROS_NAME)
    if nan is not None:
        return plan, None, problems + [nan]
    if names != _field(plan, ("trajectory", "joint_names"), list, where):
        problems.append(f"the trajectory's joint names {names} are not the plan's")
    problems += _claims(plan, traj, where)
    return plan, _record(plan, traj, names, where, sampled_jerk=CSV_NAME in present), problems


def _claims(plan: dict[str, Any], traj: JointTrajectory, where: Path) -> list[str]:
    """What plan.json says about the trajectory, held to the trajectory read."""
    num = (int, float)
    out = []
    n = _field(plan, ("acceptance", "figures", "samples"), num, where)
    if n != len(traj):
        out.append(f"plan.json claims {n:g} samples, the trajectory has {len(traj)}")
    dur = _field(plan, ("acceptance", "figures", "duration"), num, where)
    if abs(dur - traj.duration) > 1e-9:
        out.append(f"plan.json claims a duration of {dur:.6g} s, the trajectory lasts {traj.duration:.6g} s")
    goal = _field(plan, ("trajectory", "goal_q_rad"), list, where)
    if len(goal) != 6 or not all(isinstance(x, num) and not isinstance(x, bool) for x in goal) \
            or np.abs(np.asarray(goal, float) - traj.q[-1]).max() > 1e-12:
        out.append("plan.json's trajectory.goal_q_rad is not where the trajectory ends")
    return out


def _field(plan: dict[str, Any], path: tuple[str, ...], kind: type | tuple[type, ...], where: Path) -> Any:
    x: Any = plan
    for k in path:
        if not isinstance(x, dict) or k not in x:
            raise InputError(f"{where}: {'.'.join(path)}: missing")
        x = x[k]
    if isinstance(x, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)) or not isinstance(x, kind):
        raise InputError(f"{where}: {'.'.join(path)}: expected {getattr(kind, '__name__', kind)}, got {type(x).__name__}")
    return x


def _read_trajectory(d: Path, plan: dict[str, Any], present: list[str],
                     problems: list[str]) -> tuple[JointTrajectory | None, list[str]]:
    """The CSV, its phase labels those of plan.json's phases (else the ROS file, its phases from
    plan.json and its jerk from its accelerations, for the plots: verify does not judge it, see
    :class:`planner.verify.PlanRecord`; None when it is not the message); the ROS file
    held to the message's types and the grid; with both, they must hold the same samples."""
    h = _field(plan, ("problem", "si", "planner", "period_s"), (int, float), d / JSON_NAME)
    if not h > 0:
        raise InputError(f"{d / JSON_NAME}: problem.si.planner.period_s: expected a positive period, got {h!r}")
    none: tuple[JointTrajectory | None, list[str], list[str]] = (None, [], [])
    ros, ros_names, bad = _readable(lambda: _load_ros(d / ROS_NAME, ROS_NAME, h), problems, none) if ROS_NAME in present else none
    problems += bad[:ROS_SAID] + ([f"{ROS_NAME}: … and {len(bad) - ROS_SAID} more such"] if len(bad) > ROS_SAID else [])
    csv = _readable(lambda: read_csv(d / CSV_NAME), problems, None) if CSV_NAME in present else None
    if csv is not None:
        traj, names = csv
        if any(np.any((a == 0) & np.signbit(a)) for a in (traj.t, traj.q, traj.qd, traj.qdd, traj.qddd)):
            problems.append(f"{CSV_NAME} contains -0 (the writer never writes it)")  # read from the numbers, not the text again
        if not np.array_equal(_labels(plan, traj.t, d / JSON_NAME), traj.phase):
            problems.append(f"the phases of {CSV_NAME} are not the plan's trajectory.phases")
        if ros is not None:
            same = (len(ros) == len(traj) and ros_names == names and np.abs(ros.t - traj.t).max() <= 1e-9
                    and all(np.array_equal(getattr(ros, k), getattr(traj, k)) for k in ("q", "qd", "qdd")))
            if not same:
                problems.append(f"{ROS_NAME} does not hold the samples of {CSV_NAME}")
        return traj, names
    if ros is None:
        return None, ros_names
    k = np.round(ros.t / h)  # the nanoseconds as written (held to the grid above) put back on the float grid k·h
    t = np.where(np.abs(ros.t - k * h) <= 1e-9, k * h, ros.t)  # a time off it is left as written, for verify to refuse too
    phase = _labels(plan, t, d / JSON_NAME)
    qddd = np.zeros_like(ros.qdd)
    if len(t) > 1:
        dt = np.diff(t)
        with np.errstate(all="ignore"):  # the message has no jerk: its accelerations' own differences
            qddd[:-1] = np.where(dt[:, None] > 0, np.diff(ros.qdd, axis=0) / dt[:, None], 0.0)
    return JointTrajectory(t, ros.q, ros.qd, ros.qdd, qddd, phase=phase), ros_names


def _readable(read: Callable[[], _T], problems: list[str], unreadable: _T) -> _T:
    """``read()``, or ``unreadable`` with why in ``problems`` when the file cannot be read as what it
    should be (missing, not JSON, not the CSV's header): the plan then fails verification, and its
    page says so, rather than the command stopping at the file."""
    try:
        return read()
    except InputError as exc:
        problems.append(str(exc))
        return unreadable


def _non_finite(traj: JointTrajectory, name: str) -> str | None:
    """Where ``traj`` holds a NaN or an infinity (a sample, a joint, a column), if it does."""
    if not np.all(np.isfinite(traj.t)):
        return f"{name}: the time of sample {int(np.argmin(np.isfinite(traj.t)))} is not a finite number"
    for col in ("q", "qd", "qdd", "qddd"):
        bad = ~np.isfinite(getattr(traj, col))
        if bad.any():
            i, j = (int(x) for x in np.argwhere(bad)[0])
            return f"{name}: {col} of joint {j + 1} at sample {i} (t = {traj.t[i]:.6g} s) is not a finite number"
    return None


def _labels(plan: dict[str, Any], t: np.ndarray, where: Path) -> np.ndarray:
    """The phase label of each time ``t`` (s, shape (K,)) by plan.json's ``trajectory.phases``."""
    phase = np.full(len(t), "", dtype="<U16")
    for ph in _field(plan, ("trajectory", "phases"), list, where):
        if not (isinstance(ph, dict) and isinstance(ph.get("name"), str)
                and all(isinstance(ph.get(k), (int, float)) and not isinstance(ph.get(k), bool) for k in ("t0_s", "t1_s"))):
            raise InputError(f"{where}: trajectory.phases: expected {{name, t0_s, t1_s}} entries, got {echo(ph)}")
        phase[(t >= ph["t0_s"] - 1e-9) & (t <= ph["t1_s"] + 1e-9)] = ph["name"]
    return phase


def _record(plan: dict[str, Any], traj: JointTrajectory, names: list[str], where: Path, *,
            sampled_jerk: bool) -> PlanRecord:
    """The plan plan.json records, on ``traj``; ``sampled_jerk`` False when ``traj``'s jerk was
    rebuilt from the ROS message's accelerations (it carries none), for verify to judge it so."""
    num = (int, float)
    try:
        _field(plan, ("grasp", "chosen"), dict, where)
        tilt = _field(plan, ("grasp", "chosen", "tilt_rad"), list, where)
        if len(tilt) != 2:
            raise InputError(f"{where}: grasp.chosen.tilt_rad: expected 2 angles, got {len(tilt)}")
        t_fail = plan.get("failure", {}).get("t_fail_s") if isinstance(plan.get("failure"), dict) else None
        if t_fail is not None and (isinstance(t_fail, bool) or not isinstance(t_fail, num)):
            raise InputError(f"{where}: failure.t_fail_s: expected a number or null")
        return PlanRecord(traj, _field(plan, ("grasp", "chosen", "gamma_rad"), num, where), _field(plan, ("grasp", "chosen", "slide_m"),
                          num, where), (tilt[0], tilt[1]), _field(plan, ("path", "strategy"), str, where), t_fail,
                          _field(plan, ("failure", "angle_rad"), num, where), tuple(names), sampled_jerk)
    except InputError as exc:
        if str(exc).startswith(str(where)):
            raise
        if str(exc).startswith("trajectory"):
            raise InputError(f"{where.parent}: the trajectory: {exc}") from None
        raise InputError(f"{where}: grasp.chosen / failure / path: {exc}") from None


# ------------------------------------------------------------------------------------ the directory
def _sync(path: Path) -> None:
    """fsync a file or a directory (where the platform allows it)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


class OutputDir:
    """One run's hold on an output directory. On entering: the directory is created, checked
    writable and locked (a second run into it is refused, so no mix of two runs is ever written);
    files are written into a temporary folder inside it (:meth:`file`). :meth:`commit` then removes
    every file of ``owned`` the run did not write (nothing stale stays beside a newer result) and
    moves the new ones in, ``plan.json`` (or the summary JSON) last. Leaving without a commit keeps
    the previous files untouched."""

    def __init__(self, path: Path, owned: Iterable[str]) -> None:
        self.path, self.owned = Path(path), tuple(owned)
        self._lock: Any = None
        self._tmp: Path | None = None

    def __enter__(self) -> "OutputDir":
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot create the output directory ({exc.strerror})") from None
        if not os.access(self.path, os.W_OK | os.X_OK):
            raise InputError(f"{self.path}: the output directory is not writable (expected a directory you can write into)")
        taken = [n for n in self.owned if (self.path / n).is_dir()]
        if taken:
            raise InputError(f"{self.path / taken[0]}: a directory where this run writes its {taken[0]} (expected a file, or nothing)")
        self._acquire()
        for old in self.path.glob(".ftplan-tmp-*"):  # left by a run that was killed: we hold the lock, it is no one's
            shutil.rmtree(old, ignore_errors=True)
        try:
            self._tmp = Path(tempfile.mkdtemp(prefix=".ftplan-tmp-", dir=self.path))
        except OSError as exc:
            self._release()
            raise InputError(f"{self.path}: cannot write into the output directory ({exc.strerror})") from None
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None
        self._release()

    def _acquire(self) -> None:
        lock = self.path / LOCK_NAME
        try:
            fh = open(lock, "a+")
        except OSError as exc:
            raise InputError(f"{self.path}: cannot write into the output directory ({exc.strerror})") from None
        try:
            import fcntl

            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # pragma: no cover - not POSIX: no advisory locks, the temporary folder still keeps runs apart
            pass
        except OSError:
            fh.close()
            raise InputError(f"{self.path}: another ftplan run is writing into this directory (wait for it, or "
                             "choose another with -o)") from None
        self._lock = fh

    def _release(self) -> None:
        if self._lock is not None:
            self._lock.close()  # closing the file releases the lock
            self._lock = None

    def file(self, name: str) -> Path:
        """Where to write ``name`` now (inside the temporary folder)."""
        assert self._tmp is not None, "use OutputDir as a context manager"
        return self._tmp / name

    def commit(self, last: str | None = None) -> list[str]:
        """Move the written files in, ``last`` (the file that describes the others) at the end and
        its previous version removed first: a commit cut short leaves no ``last`` describing a mix
        of old and new files. Stale owned files are removed; returns the names moved in."""
        assert self._tmp is not None
        new = sorted(p.name for p in self._tmp.iterdir())
        for name in new:
            _sync(self._tmp / name)  # on disk before its name is
        if last is not None and (self.path / last).exists():
            (self.path / last).unlink()
        for name in self.owned:
            if name not in new and (self.path / name).exists():
                (self.path / name).unlink()
        order = [n for n in new if n != last] + ([last] if last in new else [])
        for name in order:
            os.replace(self._tmp / name, self.path / name)
        _sync(self.path)
        return order

    def manifest(self, names: Iterable[str]) -> dict[str, dict[str, Any]]:
        """``{name: {bytes, sha256}}`` of files already written into the temporary folder."""
        return {n: {"bytes": self.file(n).stat().st_size, "sha256": sha256(self.file(n))} for n in names}
