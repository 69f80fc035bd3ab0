"""The inputs of bench/adversarial.py: mutated copies of the shipped problems, URDF variants and
special files, each made from a seeded ``random.Random`` into a case directory. A maker returns
``(description, steps)``; a step is ``(name, argv)`` with ``argv`` the ftplan arguments (after
``python -m planner.cli``) and ``name`` one of ``check``, ``plan``, ``verify``, ``view``."""

from __future__ import annotations

import json
import math
import os
import random
import re
import shutil
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
URDF_PKG = PROBLEMS / "urdf" / "example-robot-data"
UR5 = "robots/ur_description/urdf/ur5_robot.urdf"
Steps = list[tuple[str, list[str]]]


# ------------------------------------------------------------------------------------ TOML out
def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    return json.dumps(str(v))


def _is_tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def toml_dumps(d: dict[str, Any], path: tuple[str, ...] = ()) -> str:
    """A TOML document of ``d`` (scalars, arrays, tables, arrays of tables)."""
    head = [f"{_key(k)} = {_value(v)}" for k, v in d.items() if not isinstance(v, dict) and not _is_tables(v)]
    out = ("\n".join(head) + "\n") if head else ""
    for k, v in d.items():
        p = (*path, k)
        if isinstance(v, dict):
            out += f"\n[{'.'.join(map(_key, p))}]\n" + toml_dumps(v, p)
        elif _is_tables(v):
            for x in v:
                out += f"\n[[{'.'.join(map(_key, p))}]]\n" + toml_dumps(x, p)
    return out


# ------------------------------------------------------------------------------------ the problem tree
def shipped() -> list[Path]:
    return sorted(f for f in PROBLEMS.glob("*.toml") if not f.name.startswith("mission"))  # mission_*: missions


def absolutize(doc: dict[str, Any], folder: Path) -> dict[str, Any]:
    """Paths of the file (robot.urdf, mesh files) made absolute, so a copy elsewhere reads the same."""
    r = doc.get("robot", {})
    if isinstance(r.get("urdf"), str):
        r["urdf"] = str((folder / r["urdf"]).resolve())
    for group in ("gripper", "target", "obstacles"):
        for s in doc.get("geometry", {}).get(group, []):
            if isinstance(s, dict) and isinstance(s.get("file"), str):
                s["file"] = str((folder / s["file"]).resolve())
    return doc


def _walk(x: Any, path: tuple[Any, ...] = ()) -> list[tuple[tuple[Any, ...], Any]]:
    out = [(path, x)]
    if isinstance(x, dict):
        for k, v in x.items():
            out += _walk(v, (*path, k))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out += _walk(v, (*path, i))
    return out


def _set(doc: Any, path: tuple[Any, ...], v: Any) -> None:
    for k in path[:-1]:
        doc = doc[k]
    doc[path[-1]] = v


def _del(doc: Any, path: tuple[Any, ...]) -> None:
    for k in path[:-1]:
        doc = doc[k]
    del doc[path[-1]]


def _name(path: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in path) or "<top>"


def _numbers(doc: dict[str, Any]) -> list[tuple[tuple[Any, ...], Any]]:
    return [(p, v) for p, v in _walk(doc) if isinstance(v, (int, float)) and not isinstance(v, bool) and p]


def m_perturb(rng: random.Random, doc: dict[str, Any]) -> str:
    path, v = rng.choice(_numbers(doc))
    new = v * (1 + rng.gauss(0, 0.05)) + rng.gauss(0, 0.05) if rng.random() < 0.7 else v + rng.choice([-1, 1]) * 10 ** rng.uniform(-9, 1)
    new = int(round(new)) if isinstance(v, int) and rng.random() < 0.5 else new
    _set(doc, path, new)
    return f"perturb {_name(path)}: {v!r} -> {new!r}"


OUT_OF_RANGE = [1e308, -1e308, 1e9, -1e9, 0, -1, 1e-300, -0.0, math.nan, math.inf, -math.inf, 2**63 - 1, -(2**63), 361, 1e-9]


def m_out_of_range(rng: random.Random, doc: dict[str, Any]) -> str:
    path, v = rng.choice(_numbers(doc))
    new = rng.choice(OUT_OF_RANGE)
    _set(doc, path, new)
    return f"out of range {_name(path)}: {v!r} -> {new!r}"


WRONG = ["abc", True, False, [], [1, 2], "60", [["x"]], {"a": 1}, 1.5, 7, [1, "a"], "", "\u00e9\u0000x"]


def m_wrong_type(rng: random.Random, doc: dict[str, Any]) -> str:
    leaves = [(p, v) for p, v in _walk(doc) if p and not isinstance(v, dict)]
    path, v = rng.choice(leaves)
    new = rng.choice(WRONG)
    _set(doc, path, new)
    return f"wrong type {_name(path)}: {v!r} -> {new!r}"


def m_unknown_key(rng: random.Random, doc: dict[str, Any]) -> str:
    tables = [p for p, v in _walk(doc) if isinstance(v, dict)]
    path = rng.choice(tables)
    key = rng.choice(["foo", "angle", "v_max", "joint_deg", "q", "name_mm", "Mode", "gamma_deg ", "position_mm", "x" * 300])
    t: Any = doc
    for k in path:
        t = t[k]
    if key in t:
        key += "_x"
    t[key] = rng.choice([1, "a", [1, 2, 3], True])
    return f"unknown key {_name((*path, key))}"


def m_missing(rng: random.Random, doc: dict[str, Any]) -> str:
    path, _ = rng.choice([(p, v) for p, v in _walk(doc) if p and not isinstance(p[-1], int)])
    _del(doc, path)
    return f"missing {_name(path)}"


def m_extreme_limits(rng: random.Random, doc: dict[str, Any]) -> str:
    lim = doc.setdefault("robot", {}).setdefault("limits", {})
    for k in [k for k in lim if k.startswith(("v_max", "a_max", "j_max"))]:
        del lim[k]
    v, a, j = rng.choice([(1e3, 1e5, 1e7), (1e3, 1e5, 1e3), (1e3, 1e5, 1e6), (1e-3, 1e-3, 1e-2), (1e3, 1e-3, 1e7), (0.5, 1e5, 1e-2)])
    lim.update({"v_max_rad_s": v, "a_max_rad_s2": a, "j_max_rad_s3": j})
    text = f"limits v={v:g} rad/s a={a:g} rad/s² j={j:g} rad/s³"
    if doc["robot"].get("preset") == "paper" and rng.random() < 0.5:
        doc["robot"]["geometry"] = {"link_radius_mm": [0, 60, 0, 50, 0, 40]}
        text += " with the paper arm's capsules"
    return text


def m_lock_at_limit(rng: random.Random, doc: dict[str, Any]) -> str:
    f = doc.setdefault("failure", {})
    j = int(f.get("joint", 2)) if isinstance(f.get("joint"), int) and 1 <= f.get("joint") <= 6 else 2
    lim = doc.setdefault("robot", {}).setdefault("limits", {})
    hi = rng.choice([180.0, 90.0, 170.0])
    for k in [k for k in lim if k.startswith(("q_min", "q_max"))]:
        del lim[k]
    lim["q_max_deg"], lim["q_min_deg"] = hi, -hi
    angle = hi + rng.choice([0.0, 1e-9, 1e-6, -1e-9, 1.0])
    for k in [k for k in f if k.startswith("angle")]:
        del f[k]
    f["angle_deg"] = angle
    if f.get("mode", "locked") == "locked" and "time_s" not in f:
        q = doc.get("start", {}).get("q_deg")
        if isinstance(q, list) and len(q) == 6:
            q[j - 1] = angle
    return f"joint {j} locked at {angle!r}° with limits ±{hi:g}°"


def m_geometry_scale(rng: random.Random, doc: dict[str, Any]) -> str:
    shapes = [s for g in ("gripper", "target", "obstacles") for s in doc.get("geometry", {}).get(g, []) if isinstance(s, dict)]
    if not shapes:
        doc["geometry"] = {"gripper": [{"kind": "sphere", "name": "tip", "radius_m": rng.choice([1e-6, 4.92e-3, 1.0])}],
                           "target": [{"kind": "capsule", "name": "thin", "frame": "goal", "radius_m": rng.choice([1e-6, 1e-3]),
                                       "length_m": 0.2, "position_mm": [0, rng.choice([0, 6, 50]), 0]}]}
        return "a sphere gripper against a thin capsule at the goal"
    s = rng.choice(shapes)
    f = rng.choice([1e-6, 1e-3, 1e3, 1e6, 0.0, -1.0, 1.0001])
    for k in [k for k in s if k.startswith(("size", "radius", "length", "position"))]:
        s[k] = [x * f for x in s[k]] if isinstance(s[k], list) else s[k] * f
    return f"shape {s.get('name')} scaled ×{f:g}"


def m_goal_far(rng: random.Random, doc: dict[str, Any]) -> str:
    d = rng.choice([2.0, 127.0, 1e4, 1e5, 0.0])
    doc["goal"] = {"position_m": [d, rng.choice([0.0, 0.5]), 0.3], "euler_zyx_deg": [rng.uniform(-180, 180), 0, 0]}
    return f"goal pose {d:g} m away"


def _replace_family(table: dict[str, Any], key: str, v: Any) -> None:
    """Set ``table[key] = v`` after removing every key of its family (same name before the unit)."""
    for k in [k for k in table if k.split("_")[0] == key.split("_")[0]]:
        del table[k]
    table[key] = v


def m_planner(rng: random.Random, doc: dict[str, Any]) -> str:
    p = doc.setdefault("planner", {})
    key, v = rng.choice([("period_s", 1e-4), ("period_s", 0.1), ("period_s", 1e-5), ("waypoints", 1), ("waypoints", 2),
                         ("waypoints", 100000), ("waypoints", 0), ("paths", ["free"]), ("paths", ["approach"]), ("paths", []),
                         ("paths", ["line", "line"]), ("paths", ["bogus"]), ("free_checks", 100), ("free_resolution_deg", 5.0),
                         ("mode", "optimization"), ("max_step_mm", 1e-3), ("path_deviation_mm", 1e-9), ("approach_mm", 1e4)])
    _replace_family(p, key, v)
    return f"planner.{key} = {v!r}"


def m_envelope(rng: random.Random, doc: dict[str, Any]) -> str:
    e = doc.setdefault("envelope", {})
    key, v = rng.choice([("gamma_deg", [-180, 180]), ("gamma_deg", [10, -10]), ("slide_mm", [-1e4, 1e4]), ("tilt_deg", 89.0),
                         ("tilt_deg", 90.0), ("min_clearance_mm", 1000.0), ("axis", "z"), ("axis", "w"), ("gamma_deg", [0, 1e-9])])
    _replace_family(e, key, v)
    return f"envelope.{key} = {v!r}"


def m_failure_mode(rng: random.Random, doc: dict[str, Any]) -> str:
    f = doc.setdefault("failure", {})
    mode = rng.choice(["locked", "at_angle", "at_time", "sideways"])
    f["mode"] = mode
    if mode == "at_time":
        f.pop("angle_deg", None)
        f["time_s"] = rng.choice([0.0, 0.5, 1.0, 1e3])
    return f"failure.mode = {mode!r}"


def m_valid(rng: random.Random, doc: dict[str, Any]) -> str:
    """A change that keeps the file valid (so plans get made and re-checked): joints moved a little,
    limits scaled, another period, waypoint count, γ range or clearance."""
    f = doc.get("failure", {})
    lock = f.get("joint") if isinstance(f.get("joint"), int) else 0
    op = rng.choice(["goal", "goal", "start", "limits", "period", "waypoints", "gamma", "clearance"])
    if op in ("goal", "start") and isinstance(doc.get(op, {}).get("q_deg"), list):
        q = doc[op]["q_deg"]
        for j in range(6):
            if j + 1 != lock:
                q[j] = round(q[j] + rng.gauss(0, 4.0), 3)
        return f"{op}.q_deg moved ~4° (joint {lock} kept)"
    if op == "limits":
        lim = doc.setdefault("robot", {}).setdefault("limits", {})
        base = {"v_max_deg_s": 30.0, "a_max_deg_s2": 60.0, "j_max_deg_s3": 300.0}
        for k, v in base.items():
            old = lim.get(k, v)
            for other in [x for x in lim if x.startswith(k[:5])]:
                del lim[other]
            lim[k] = round(float(old if isinstance(old, (int, float)) else v) * rng.uniform(0.3, 3.0), 4)
        return f"limits scaled: {lim}"
    if op == "period":
        doc.setdefault("planner", {}).pop("period_ms", None)
        doc["planner"]["period_s"] = rng.choice([0.001, 0.002, 0.008, 0.01, 0.02])
        return f"planner.period_s = {doc['planner']['period_s']}"
    if op == "waypoints":
        doc.setdefault("planner", {}).pop("max_step_mm", None)
        doc["planner"]["waypoints"] = rng.randint(10, 400)
        return f"planner.waypoints = {doc['planner']['waypoints']}"
    if op == "gamma":
        e = doc.setdefault("envelope", {})
        e.pop("gamma_rad", None)
        w = rng.uniform(1, 60)
        e["gamma_deg"] = [-round(w, 3), round(w * rng.uniform(0.2, 1.0), 3)]
        return f"envelope.gamma_deg = {e['gamma_deg']}"
    if "geometry" in doc:
        doc.setdefault("envelope", {})["min_clearance_mm"] = round(rng.uniform(0, 15), 2)
        return f"envelope.min_clearance_mm = {doc['envelope']['min_clearance_mm']}"
    return "unchanged"


MUTATORS = [(m_valid, 8), (m_perturb, 4), (m_out_of_range, 3), (m_wrong_type, 3), (m_unknown_key, 2), (m_missing, 2),
            (m_extreme_limits, 2), (m_lock_at_limit, 2), (m_geometry_scale, 2), (m_goal_far, 1), (m_planner, 2),
            (m_envelope, 1), (m_failure_mode, 1)]


def text_mutation(rng: random.Random, text: str) -> tuple[str | bytes, str]:
    raw = text.encode()
    op = rng.choice(["truncate", "garbage", "latin1", "bom", "duplicate", "nul", "long_name"])
    if op == "truncate":
        n = rng.randrange(len(raw))
        return raw[:n], f"truncated at byte {n}"
    if op == "garbage":
        n = rng.randrange(len(raw))
        return raw[:n] + bytes(rng.randrange(256) for _ in range(8)) + raw[n:], f"8 random bytes at {n}"
    if op == "latin1":
        return raw.replace(b"=", b"=\xe9", 1), "a latin-1 byte"
    if op == "bom":
        return b"\xef\xbb\xbf" + raw, "a UTF-8 BOM"
    if op == "duplicate":
        lines = text.splitlines()
        i = rng.choice([k for k, s in enumerate(lines) if "=" in s and not s.lstrip().startswith("#")])
        return "\n".join(lines[: i + 1] + [lines[i]] + lines[i + 1:]), f"line {i + 1} twice"
    if op == "nul":
        return raw.replace(b"\n", b"\n\x00", 1), "a NUL byte"
    return re.sub(r'(?m)^name = ".*"$', 'name = "' + "n" * 5000 + '"', text, count=1), "a 5000-character name"


def plan_steps(rng: random.Random, problem: Path, case: Path, view: float = 0.15) -> Steps:
    """check, then plan (into case/plan), then verify and sometimes view (the runner skips what a failure makes moot)."""
    fmt = rng.choice(["csv", "ros", "both", "both"])
    steps: Steps = [("check", ["check", str(problem)]),
                    ("plan", ["plan", str(problem), "-o", str(case / "plan"), "--no-plots", "--format", fmt]),
                    ("verify", ["verify", str(case / "plan"), "--problem", str(problem)])]
    if rng.random() < view:
        steps.append(("view", ["view", str(case / "plan"), "--problem", str(problem), "-o", str(case / "view.html")]))
    return steps


def make_problem(rng: random.Random, case: Path) -> tuple[str, Steps]:
    """A shipped problem with one or two mutations (dict-level, or now and then of its text)."""
    src = rng.choice(shipped())
    doc = absolutize(tomllib.loads(src.read_text()), src.parent)
    out = case / "problem.toml"
    if rng.random() < 0.1:  # the file as text (its paths made absolute first)
        data, what = text_mutation(rng, toml_dumps(doc))
        out.write_bytes(data if isinstance(data, bytes) else data.encode())
        return f"{src.name}: text: {what}", plan_steps(rng, out, case)
    fns, weights = zip(*MUTATORS)
    whats = [rng.choices(fns, weights)[0](rng, doc) for _ in range(1 if rng.random() < 0.8 else 2)]
    out.write_text(toml_dumps(doc))
    return f"{src.name}: " + "; ".join(whats), plan_steps(rng, out, case)


# ------------------------------------------------------------------------------------ URDF variants
def _urdf_edit(rng: random.Random, text: str, pkg: Path) -> tuple[str, str]:
    joints = re.findall(r'<joint name="([^"]+)" type="revolute"', text)
    j = rng.choice(joints) if joints else "none"
    block = re.search(rf'<joint name="{re.escape(j)}".*?</joint>', text, re.S)
    op = rng.choice(["skew", "skew", "zero_velocity", "no_velocity", "no_limit", "lower_gt_upper", "continuous", "prismatic",
                     "fixed", "no_mesh", "mesh_missing_name", "empty_geometry", "broken_xml", "not_xml", "axis_zero", "nan_origin",
                     "huge_origin", "unknown_parent", "box_zero"])
    if op == "skew" and block:
        d = rng.choice([1e-9, 1e-6, 1e-3, 0.05])
        m = re.search(r'<axis xyz="([^"]+)"', block.group(0))
        ax = [float(x) for x in m.group(1).split()] if m else [1.0, 0.0, 0.0]
        k = next(i for i in range(3) if abs(ax[i]) < 0.5)
        ax[k] += d
        new = block.group(0).replace(m.group(0), f'<axis xyz="{ax[0]!r} {ax[1]!r} {ax[2]!r}"') if m else block.group(0)
        return text.replace(block.group(0), new), f"{j}: axis skewed by {d:g}"
    if op in ("zero_velocity", "no_velocity", "no_limit", "lower_gt_upper") and block:
        b = block.group(0)
        if op == "zero_velocity":
            new = re.sub(r'velocity="[^"]*"', 'velocity="0"', b)
        elif op == "no_velocity":
            new = re.sub(r'\svelocity="[^"]*"', "", b)
        elif op == "no_limit":
            new = re.sub(r"<limit[^>]*/>", "", b)
        else:
            new = re.sub(r'lower="[^"]*"', 'lower="3.5"', b)
        return text.replace(b, new), f"{j}: {op}"
    if op in ("continuous", "prismatic", "fixed") and block:
        return text.replace(f'<joint name="{j}" type="revolute"', f'<joint name="{j}" type="{op}"'), f"{j}: type {op}"
    if op == "no_mesh":
        meshes = sorted(pkg.rglob("*.stl"))
        victim = rng.choice(meshes)
        victim.unlink()
        return text, f"mesh {victim.name} deleted"
    if op == "mesh_missing_name":
        return re.sub(r'(collision/)(\w+)\.stl', r"\1\2_gone.stl", text, count=1), "a mesh path to no file"
    if op == "empty_geometry":
        return re.sub(r"<geometry>.*?</geometry>", "<geometry/>", text, count=1, flags=re.S), "an empty <geometry/>"
    if op == "box_zero":
        return re.sub(r"<geometry>.*?</geometry>", '<geometry><box size="0 0 0"/></geometry>', text, count=1, flags=re.S), "a zero box"
    if op == "broken_xml":
        n = rng.randrange(len(text))
        return text[:n], f"XML truncated at {n}"
    if op == "not_xml":
        return "robot: ur5\n", "not XML"
    if op == "axis_zero" and block:
        return text.replace(block.group(0), re.sub(r'<axis xyz="[^"]+"', '<axis xyz="0 0 0"', block.group(0))), f"{j}: zero axis"
    if op == "nan_origin" and block:
        return text.replace(block.group(0), re.sub(r'xyz="[^"]+"', 'xyz="nan 0 0"', block.group(0), count=1)), f"{j}: NaN origin"
    if op == "huge_origin" and block:
        return text.replace(block.group(0), re.sub(r'xyz="[^"]+"', 'xyz="1e6 0 0"', block.group(0), count=1)), f"{j}: origin 1000 km"
    if op == "unknown_parent" and block:
        new = re.sub(r'<parent link="[^"]+"', '<parent link="nowhere"', block.group(0))
        return text.replace(block.group(0), new), f"{j}: parent nowhere"
    return text, "unchanged"


def make_urdf(rng: random.Random, case: Path) -> tuple[str, Steps]:
    """ur5_urdf_lock2 with a variant of its URDF (in a copy of its package tree)."""
    pkg = case / "urdf" / "example-robot-data"
    shutil.copytree(URDF_PKG, pkg)
    urdf = pkg / UR5
    text, what = _urdf_edit(rng, urdf.read_text(), pkg)
    urdf.write_text(text)
    doc = tomllib.loads((PROBLEMS / "ur5_urdf_lock2.toml").read_text())
    doc["robot"]["urdf"] = str(urdf)
    if rng.random() < 0.4:
        doc["robot"]["geometry"] = {"source": "urdf"}
        what += ", with its collision meshes"
    if rng.random() < 0.3:
        doc["robot"]["limits"]["v_max_deg_s"] = 90
        what += ", v_max_deg_s = 90"
    problem = case / "problem.toml"
    problem.write_text(toml_dumps(doc))
    return f"URDF {what}", plan_steps(rng, problem, case)


# ------------------------------------------------------------------------------------ special files
def _fifo(p: Path) -> Path:
    os.mkfifo(p)
    return p


def make_special(rng: random.Random, case: Path) -> tuple[str, Steps]:
    """A FIFO, a directory, a device or a missing file where ftplan reads or writes one."""
    good = str(PROBLEMS / "paper_case1.toml")
    op = rng.choice(["fifo", "dir", "devnull", "devzero", "link_fifo", "missing", "empty", "binary", "urdf_fifo", "urdf_devzero",
                     "mesh_fifo", "mesh_dir", "out_devnull", "out_file", "verify_problem_fifo", "view_out_devnull"])
    cmd = rng.choice(["check", "plan"])
    target: Path | str
    if op in ("fifo", "link_fifo"):
        target = _fifo(case / "p.toml")
        if op == "link_fifo":
            (case / "link.toml").symlink_to(target)
            target = case / "link.toml"
    elif op == "dir":
        target = case / "d.toml"
        target.mkdir()
    elif op in ("devnull", "devzero"):
        target = "/dev/null" if op == "devnull" else "/dev/zero"
    elif op == "missing":
        target = case / "nothing.toml"
    elif op in ("empty", "binary"):
        target = case / "p.toml"
        target.write_bytes(b"" if op == "empty" else bytes(rng.randrange(256) for _ in range(4096)))
    elif op.startswith(("urdf", "mesh")):
        target = _special_ref(op, case)
    elif op in ("out_devnull", "out_file"):
        out = "/dev/null" if op == "out_devnull" else str(case / "file")
        (case / "file").write_text("x")
        return f"plan -o {op}", [("plan", ["plan", good, "-o", out, "--no-plots"])]
    elif op == "verify_problem_fifo":
        return "verify --problem FIFO", [("verify", ["verify", str(case), "--problem", str(_fifo(case / "p.toml"))])]
    else:
        return "view -o /dev/null", [("view", ["view", str(case), "--problem", good, "-o", "/dev/null"])]
    argv = [cmd, str(target)] + (["-o", str(case / "plan"), "--no-plots"] if cmd == "plan" else [])
    return f"{cmd} on {op}", [(cmd, argv)]


def _special_ref(op: str, case: Path) -> Path:
    """A problem whose URDF or mesh file is a FIFO, /dev/zero or a directory."""
    if op.startswith("urdf"):
        doc = absolutize(tomllib.loads((PROBLEMS / "ur5_urdf_lock2.toml").read_text()), PROBLEMS)
        doc["robot"]["urdf"] = str(_fifo(case / "arm.urdf")) if op == "urdf_fifo" else "/dev/zero"
    else:
        doc = absolutize(tomllib.loads((PROBLEMS / "mesh_grasp.toml").read_text()), PROBLEMS)
        mesh = case / "m.stl"
        if op == "mesh_fifo":
            _fifo(mesh)
        else:
            mesh.mkdir()
        doc["geometry"]["target"][1]["file"] = str(mesh)
    p = case / "problem.toml"
    p.write_text(toml_dumps(doc))
    return p
