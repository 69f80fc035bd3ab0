"""Tampered copies of written plans for bench/adversarial.py: plan.json's figures and choices, the
CSV's values and the ROS file's types and values, with and without the recorded SHA-256 and size
updated (planner/output/files.py records ``files: {name: {bytes, sha256}}`` in plan.json). Each
tamper says whether it changes the plan's meaning (then ``ftplan verify`` must exit non-zero) and
which issue-18 item makes verify see it (``item3``: plan.json's claims, ``item5``: the ROS types;
None: verify should see it today)."""

from __future__ import annotations

import hashlib
import json
import math
import random
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

Tamper = tuple[str, bool, str | None]  # (what, changes the meaning, the item that makes verify see it)


def _load(d: Path) -> dict[str, Any]:
    return json.loads((d / "plan.json").read_text())


def _save(d: Path, plan: Any, indent: int = 1) -> None:
    (d / "plan.json").write_text(json.dumps(plan, indent=indent, ensure_ascii=False))


def rehash(d: Path) -> None:
    """plan.json's manifest updated to the files as they now are."""
    plan = _load(d)
    for name, rec in plan.get("files", {}).items():
        if (d / name).is_file():
            rec["sha256"] = hashlib.sha256((d / name).read_bytes()).hexdigest()
            rec["bytes"] = (d / name).stat().st_size
    _save(d, plan)


# ------------------------------------------------------------------------------------ plan.json
def _fig(p: dict[str, Any]) -> dict[str, Any]:
    return p["acceptance"]["figures"]


def _chosen(p: dict[str, Any]) -> dict[str, Any]:
    return p["grasp"]["chosen"]


def _set_attempts(p: dict[str, Any]) -> None:
    p["attempts"] = [] if p.get("attempts") else [{"strategy": "line", "candidate": 0, "reason": "made up"}]


def _swap_strategy(p: dict[str, Any]) -> None:
    p["path"]["strategy"] = "free" if p["path"]["strategy"] != "free" else "line"


def _plus(path: tuple[Any, ...], dv: float) -> Callable[[dict[str, Any]], None]:
    def f(p: dict[str, Any]) -> None:
        x: Any = p
        for k in path[:-1]:
            x = x[k]
        x[path[-1]] = (x[path[-1]] or 0.0) + dv
    return f


def _assign(path: tuple[Any, ...], v: Any) -> Callable[[dict[str, Any]], None]:
    def f(p: dict[str, Any]) -> None:
        x: Any = p
        for k in path[:-1]:
            x = x[k]
        x[path[-1]] = v
    return f


PLAN_TAMPERS: list[tuple[str, Callable[[dict[str, Any]], None], str | None]] = [
    ("acceptance.figures.clearance_min = 5.0", _assign(("acceptance", "figures", "clearance_min"), 5.0), "item3"),
    ("acceptance.clearance_pair = 'nothing ↔ nowhere'", _assign(("acceptance", "clearance_pair"), "nothing ↔ nowhere"), "item3"),
    ("grasp.chosen.branch = 'XYZ'", _assign(("grasp", "chosen", "branch"), "XYZ"), "item3"),
    ("attempts emptied / invented", _set_attempts, "item3"),
    ("grasp.chosen.q_rad[0] += 0.1", _plus(("grasp", "chosen", "q_rad", 0), 0.1), "item3"),
    ("acceptance.figures.velocity_utilization = 0.5", _assign(("acceptance", "figures", "velocity_utilization"), 0.5), "item3"),
    ("acceptance.figures.jerk_utilization = 0.1", _assign(("acceptance", "figures", "jerk_utilization"), 0.1), "item3"),
    ("acceptance.figures.path_deviation = 1e-15", _assign(("acceptance", "figures", "path_deviation"), 1e-15), "item3"),
    ("timing.duration += 1", _plus(("timing", "duration"), 1.0), "item3"),
    ("grasp.chosen.manipulability = 9", _assign(("grasp", "chosen", "manipulability"), 9.0), "item3"),
    ("path.strategy swapped", _swap_strategy, "item3"),
    ("grasp.chosen.gamma_rad += 0.05", _plus(("grasp", "chosen", "gamma_rad"), 0.05), None),
    ("grasp.chosen.slide_m += 0.01", _plus(("grasp", "chosen", "slide_m"), 0.01), None),
    ("grasp.chosen.tilt_rad[0] += 0.01", _plus(("grasp", "chosen", "tilt_rad", 0), 0.01), None),
    ("acceptance.figures.duration += 0.1", _plus(("acceptance", "figures", "duration"), 0.1), None),
    ("acceptance.figures.samples += 1", _plus(("acceptance", "figures", "samples"), 1), None),
    ("trajectory.goal_q_rad[2] += 1e-6", _plus(("trajectory", "goal_q_rad", 2), 1e-6), None),
    ("trajectory.phases[0].name = 'free'", _assign(("trajectory", "phases", 0, "name"), "free"), None),
    ("trajectory.phases[-1].t1_s -= 0.1", _plus(("trajectory", "phases", -1, "t1_s"), -0.1), None),
    ("failure.angle_rad += 0.01", _plus(("failure", "angle_rad"), 0.01), None),
    ("problem.si.planner.period_s doubled", _assign(("problem", "si", "planner", "period_s"), 0.008), None),
    ("success = false", _assign(("success",), False), None),
    ("format_version = 2", _assign(("format_version",), 2), None),
    ("a recorded sha256 = 0…", lambda p: next(iter(p["files"].values())).update(sha256="0" * 64), None),
]


def tamper_plan(rng: random.Random, d: Path) -> Tamper:
    p = _load(d)
    if rng.random() < 0.06:
        _save(d, p, indent=4)
        return "plan.json re-indented (same content)", False, None
    if rng.random() < 0.06:
        text = (d / "plan.json").read_text()
        (d / "plan.json").write_text(rng.choice([text[: rng.randrange(len(text))], "[]", "null", '{"format_version": 1}']))
        return "plan.json truncated / replaced", True, None
    name, fn, item = rng.choice(PLAN_TAMPERS)
    try:
        fn(p)
    except (KeyError, IndexError, TypeError) as exc:
        return f"{name}: not applicable ({type(exc).__name__})", False, "n/a"
    _save(d, p)
    return name, True, item


# ------------------------------------------------------------------------------------ trajectory.csv
def _csv_rows(d: Path) -> tuple[list[str], list[list[str]]]:
    lines = (d / "trajectory.csv").read_text().splitlines()
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


def _csv_write(d: Path, header: list[str], rows: list[list[str]]) -> None:
    (d / "trajectory.csv").write_text("\n".join(",".join(r) for r in [header, *rows]) + "\n")


def tamper_csv(rng: random.Random, d: Path, joint: int) -> tuple[str, bool]:
    """One edit of trajectory.csv (joint: the locked joint, 1..6); (what, changes the meaning)."""
    header, rows = _csv_rows(d)
    k = rng.randrange(1, max(2, len(rows) - 1))
    healthy = rng.choice([j for j in range(1, 7) if j != joint])
    qcol = lambda j: 1 + j  # joint j's position column (header: t_s, phase, then q of joints 1..6)
    ops = ["q_healthy", "q_locked", "qd_scale", "t_scale", "drop_last", "drop_mid", "phase", "neg_zero", "nan", "inf",
           "header", "extra_col", "jerk_scale", "two_pi", "benign"]
    op = rng.choice(ops)
    if op == "q_healthy":
        rows[k][qcol(healthy)] = repr(float(rows[k][qcol(healthy)]) + 1e-3)
    elif op == "q_locked":  # held bit for bit once locked; before (the nominal motion) held to 1e-9 rad
        step = 1e-12 if rows[k][1] != "nominal" else 1e-6
        rows[k][qcol(joint)] = repr(float(rows[k][qcol(joint)]) + step)
    elif op in ("qd_scale", "jerk_scale"):
        first = 8 if op == "qd_scale" else 20
        for r in rows:
            for c in range(first, first + 6):
                r[c] = repr(float(r[c]) * (1.37 if op == "qd_scale" else 2.0))
    elif op == "t_scale":
        for r in rows:
            r[0] = repr(float(r[0]) * 0.9)
    elif op == "drop_last":
        rows.pop()
    elif op == "drop_mid":
        rows.pop(k)
    elif op == "phase":
        rows[k][1] = "line" if rows[k][1] != "line" else "stop"
    elif op == "neg_zero":
        zero = [(i, c) for i, r in enumerate(rows) for c in range(2, len(r)) if r[c] == "0.0"]
        if not zero:
            return "no 0.0 to make -0.0", False
        i, c = rng.choice(zero)
        rows[i][c] = "-0.0"
    elif op in ("nan", "inf"):
        rows[k][qcol(healthy)] = op
    elif op == "header":
        header[2] = "jointA_q_rad"
    elif op == "extra_col":
        header.append("extra")
        for r in rows:
            r.append("1.0")
    elif op == "two_pi":
        rows[k][qcol(healthy)] = repr(float(rows[k][qcol(healthy)]) + 2 * math.pi)
    else:
        rows[k][0] = rows[k][0] + "0" if "." in rows[k][0] and "e" not in rows[k][0] else rows[k][0]
        _csv_write(d, header, rows)
        return "a time written with a trailing 0 (same number)", False
    _csv_write(d, header, rows)
    return f"csv {op} (row {k + 2}, joint {healthy if op != 'q_locked' else joint})", True


# ------------------------------------------------------------------------------------ trajectory.ros.json
def _ros_compress(d: Path, msg: dict[str, Any], f: float) -> None:
    """The ROS motion f× faster on the same grid (positions interpolated, velocities × f,
    accelerations × f²), plan.json's duration, samples, phases and goal made to agree."""
    import numpy as np

    pts = msg["points"]
    t = np.array([p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in pts])
    h = t[1] - t[0]
    n = int(math.floor(t[-1] / f / h)) + 1
    tn = np.arange(n) * h
    new = []
    for tk in tn:
        src = min(tk * f, t[-1])
        i = min(int(src / h), len(pts) - 2)
        s = (src - t[i]) / h
        lerp = lambda key, sc, i=i, s=s: [sc * ((1 - s) * a + s * b) for a, b in zip(pts[i][key], pts[i + 1][key])]
        sec = int(math.floor(tk + 1e-12))
        new.append({"positions": lerp("positions", 1.0), "velocities": lerp("velocities", f), "accelerations": lerp("accelerations", f * f),
                    "effort": [], "time_from_start": {"sec": sec, "nanosec": int(round((tk - sec) * 1e9))}})
    new[-1]["positions"] = pts[-1]["positions"]
    msg["points"] = new
    plan = _load(d)
    plan["acceptance"]["figures"]["samples"], plan["acceptance"]["figures"]["duration"] = n, float(tn[-1])
    for ph in plan["trajectory"]["phases"]:
        ph["t0_s"], ph["t1_s"] = ph["t0_s"] / f, min(ph["t1_s"] / f, float(tn[-1]))
    _save(d, plan)


def tamper_ros(rng: random.Random, d: Path) -> tuple[str, bool, str | None]:
    msg = json.loads((d / "trajectory.ros.json").read_text())
    pts = msg["points"]
    k = rng.randrange(len(pts))
    p = pts[k]
    op = rng.choice(["string", "false", "float_sec", "nanosec", "extra_point_key", "extra_top_key", "nested", "effort_strings",
                     "vel_scale", "compress", "drop_point", "names", "benign"])
    item: str | None = "item5"
    if op == "string":
        p["positions"][rng.randrange(6)] = str(p["positions"][0])
    elif op == "false":
        p["velocities"][rng.randrange(6)] = False
    elif op == "float_sec":
        p["time_from_start"]["sec"] = float(p["time_from_start"]["sec"])
    elif op == "nanosec":
        p["time_from_start"]["nanosec"] += 1
    elif op == "extra_point_key":
        p["jerk"] = [0.0] * 6
    elif op == "extra_top_key":
        msg["note"] = "hello"
    elif op == "nested":
        p["accelerations"] = [[x] for x in p["accelerations"]]
    elif op == "effort_strings":
        p["effort"] = ["0"] * 6
    else:
        item = None
        if op == "vel_scale":
            for q in pts:
                q["velocities"] = [1.37 * v for v in q["velocities"]]
        elif op == "compress":
            _ros_compress(d, msg, 1.37)
        elif op == "drop_point":
            pts.pop(k)
        elif op == "names":
            msg["joint_names"] = msg["joint_names"][::-1]
        else:
            (d / "trajectory.ros.json").write_text(json.dumps(msg, indent=2))
            return "ROS file re-indented (same content)", False, None
    (d / "trajectory.ros.json").write_text(json.dumps(msg, indent=1))
    return f"ros {op} (point {k})", True, item


def make_tamper(rng: random.Random, case: Path, bases: list[tuple[Path, Path]]) -> tuple[str, bool, str | None, Path, Path]:
    """A copy of a written plan (``bases``: (plan dir, problem file)) tampered once:
    (what, changes the meaning, item, the tampered directory, its problem)."""
    base, problem = rng.choice(bases)
    d = case / "plan"
    shutil.copytree(base, d, ignore=shutil.ignore_patterns(".ftplan*", "*.png", "*.html"))
    files = _load(d).get("files", {})
    kinds = ["plan"] + (["csv"] * 2 if "trajectory.csv" in files else []) + (["ros"] * 2 if "trajectory.ros.json" in files else [])
    kinds += ["remove"] if len(files) > 1 else ["unlisted"]
    kind = rng.choice(kinds)
    if kind == "plan":
        what, meaning, item = tamper_plan(rng, d)
        return what, meaning, item, d, problem
    if kind in ("remove", "unlisted"):
        if kind == "remove":
            (d / rng.choice(sorted(files))).unlink()
            return "a listed trajectory file removed", True, None, d, problem
        other = "trajectory.csv" if "trajectory.csv" not in files else "trajectory.ros.json"
        (d / other).write_text("t_s,phase\n")
        return f"an unlisted {other} beside the plan", True, None, d, problem
    if kind == "csv":
        what, meaning = tamper_csv(rng, d, int(_load(d)["failure"]["joint"]))
        item = None
    else:
        what, meaning, item = tamper_ros(rng, d)
    if rng.random() < 0.6:
        rehash(d)
        return what + ", hashes updated", meaning, item, d, problem
    return what + ", hashes not updated", True, None, d, problem
