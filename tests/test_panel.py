"""problems/panel_collision.toml: a solar panel stands where the FOREARM (link4) passes on the
straight line to the best grasp. The plan must go round it, and an independent dense check — the
trajectory resampled at 1 ms, measured with python-fcl objects built here from the problem file and
the arm's link frames, not with robot/arm_collision.py — must find every link and the gripper at
least min_clearance from every obstacle. problems/panel_everything_collides.toml: the forearm is
inside a wall at the start; every strategy collides and ``ftplan plan`` says which pair, how deep
and when.

The dense resampling: between the written samples (period h) the configuration at time t is the
second-order Taylor polynomial from the nearest sample (q, q̇, q̈ there), |t − t_k| <= h/2. The
motion is jerk-limited (each joint's |q⃛| <= J_j; checked here on the samples themselves: the
Taylor step from each sample predicts the next within J h³/6), so each joint is within
J_j (h/2)³ / 6 of the true motion (about 1e-8 rad at h = 4 ms), and a body point within that times
its distance from the joint's axis, summed over the joints: below 2e-7 m here (computed by
:func:`interpolation_bound`), inside the 1e-6 m tolerance of the comparison.
"""

from __future__ import annotations

import copy
import json
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import pytest

from planner import plan
from planner.problem.loader import load_problem, problem_from_dict
from planner.problem.scenes import arm_scene

from .conftest import ROOT

PROBLEMS = ROOT / "problems"
PANEL = PROBLEMS / "panel_collision.toml"
EVERYTHING = PROBLEMS / "panel_everything_collides.toml"
STEP = 1e-3  # s: the dense check's resampling step
TOL = 1e-6  # m


# ------------------------------------------------------------------------------------------------
# The problem files, parsed here
# ------------------------------------------------------------------------------------------------

def read(path: Path) -> dict[str, Any]:
    return tomllib.loads(path.read_text(encoding="utf-8"))


def build(data: dict[str, Any], path: Path) -> Any:
    return problem_from_dict(data, source=str(path), base_dir=path.parent)


def panel_moved_far(data: dict[str, Any]) -> dict[str, Any]:
    """The same problem with the panel 5 m off to the side (nothing else changed)."""
    d = copy.deepcopy(data)
    (panel,) = [s for s in d["geometry"]["obstacles"] if s["name"] == "panel"]
    panel["position_mm"] = [5000.0, 5000.0, 5000.0]
    return d


@pytest.fixture(scope="module")
def data() -> dict[str, Any]:
    return read(PANEL)


@pytest.fixture(scope="module")
def with_panel(data):
    p = build(data, PANEL)
    return p, plan(p)


@pytest.fixture(scope="module")
def panel_far(data):
    p = build(panel_moved_far(data), PANEL)
    return p, plan(p)


# ------------------------------------------------------------------------------------------------
# The independent dense check
# ------------------------------------------------------------------------------------------------

SHAPE_KEYS = {"kind", "name", "frame", "position_mm", "euler_zyx_deg", "size_mm", "radius_mm", "length_mm"}


def rot_zyx(e_deg: Any) -> np.ndarray:
    """R = Rz(e1)·Ry(e2)·Rx(e3), the problem format's euler_zyx."""
    a, b, c = np.radians(e_deg)
    Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    Ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    Rx = np.array([[1, 0, 0], [0, math.cos(c), -math.sin(c)], [0, math.sin(c), math.cos(c)]])
    return Rz @ Ry @ Rx


def shape(spec: dict[str, Any]) -> tuple[Any, np.ndarray]:
    """A shape of the file as (fcl geometry, pose in its frame); only the keys these files use."""
    assert set(spec) <= SHAPE_KEYS, f"{spec['name']}: keys this check does not read: {set(spec) - SHAPE_KEYS}"
    T = np.eye(4)
    T[:3, :3] = rot_zyx(spec.get("euler_zyx_deg", [0, 0, 0]))
    T[:3, 3] = np.asarray(spec.get("position_mm", [0, 0, 0]), float) / 1e3
    kind = spec["kind"]
    if kind == "box":
        return fcl.Box(*(np.asarray(spec["size_mm"], float) / 1e3)), T
    if kind == "cylinder":
        return fcl.Cylinder(spec["radius_mm"] / 1e3, spec["length_mm"] / 1e3), T
    raise AssertionError(f"{spec['name']}: kind {kind!r} not handled by this check")


def transform(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def segment_pose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A pose whose z axis runs from a to b, at their midpoint (an fcl capsule's frame)."""
    z = (b - a) / np.linalg.norm(b - a)
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = 0.5 * (a + b)
    return T


class DenseCheck:
    """Every arm body of the file (capsules around the DH segments of the links with a radius, from
    the arm's link frames; the gripper's shapes on the tool frame) against every world shape (the
    target's shapes but the excluded ones, the obstacles), as python-fcl objects built here."""

    def __init__(self, data: dict[str, Any], arm: Any) -> None:
        self.arm, g = arm, data["geometry"]
        self.radius = np.asarray(data["robot"]["geometry"]["link_radius_mm"], float) / 1e3
        goal = arm.fk(np.radians(data["goal"]["q_deg"]))
        self.world = []
        for group, prefix in (("target", "target/"), ("obstacles", "obstacle:")):
            for s in g.get(group, []):
                if s["name"] in g.get("exclude", []):
                    continue
                geom, T = shape(s)
                T = goal @ T if s.get("frame", "world") == "goal" else T
                self.world.append((prefix + s["name"], fcl.CollisionObject(geom, transform(T))))
        self.gripper = [shape(s) for s in g["gripper"]]
        self.grip_objs = [fcl.CollisionObject(geom) for geom, _ in self.gripper]
        self.caps: dict[tuple[int, int], Any] = {}
        self.request = fcl.DistanceRequest(enable_signed_distance=True)

    def segments(self, F: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray, float]]:
        """Link i's segments: along joint i's axis (d_i) from frame i-1's origin, then to frame i's
        origin (a_i); link 6 also to the tool frame's origin. Zero-length ones are left out."""
        out = []
        d, tool = self.arm.dh.d, self.arm.tool
        for i in range(6):
            if self.radius[i] <= 0:
                continue
            o0, z0, o1 = F[i, :3, 3], F[i, :3, 2], F[i + 1, :3, 3]
            pts = [o0, o0 + d[i] * z0, o1] + ([(F[6] @ tool)[:3, 3]] if i == 5 else [])
            out += [(f"link{i + 1}", a, b, self.radius[i]) for a, b in zip(pts[:-1], pts[1:]) if np.linalg.norm(b - a) > 1e-9]
        return out

    def minima(self, Q: np.ndarray) -> dict[tuple[str, str], tuple[float, int]]:
        """The least signed distance [m] of each (arm body, world body) pair over ``Q (N, 6)``, with the row."""
        best: dict[tuple[str, str], tuple[float, int]] = {}
        frames, tools = self.arm.link_frames(Q), self.arm.fk(Q)
        for n in range(len(Q)):
            parts = []
            for k, (name, a, b, r) in enumerate(self.segments(frames[n])):
                key = (k, int(round(np.linalg.norm(b - a) * 1e9)))
                if key not in self.caps:
                    self.caps[key] = fcl.CollisionObject(fcl.Capsule(r, float(np.linalg.norm(b - a))))
                obj = self.caps[key]
                obj.setTransform(transform(segment_pose(a, b)))
                parts.append((name, obj))
            for obj, (_, T) in zip(self.grip_objs, self.gripper):
                obj.setTransform(transform(tools[n] @ T))
                parts.append(("gripper", obj))
            for body, obj in parts:
                for wname, wobj in self.world:
                    d = fcl.distance(obj, wobj, self.request, fcl.DistanceResult())
                    if (body, wname) not in best or d < best[(body, wname)][0]:
                        best[(body, wname)] = (float(d), n)
        return best


def resample(tr: Any, step: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """Times every ``step`` [s] over the trajectory and the configurations there: the Taylor
    polynomial (q, q̇, q̈) from the nearest written sample (see the module docstring)."""
    h = float(tr.t[1] - tr.t[0])
    np.testing.assert_allclose(np.diff(tr.t), h, rtol=0, atol=1e-9)
    t = np.arange(0.0, float(tr.t[-1]) + 0.5 * step, step)
    k = np.clip(np.rint((t - tr.t[0]) / h).astype(int), 0, len(tr.t) - 1)
    tau = (t - tr.t[k])[:, None]
    assert np.abs(tau).max() <= 0.5 * h + 1e-12
    return t, tr.q[k] + tr.qd[k] * tau + 0.5 * tr.qdd[k] * tau**2


def assert_jerk_limited(tr: Any, j_max: np.ndarray) -> None:
    """The premise of the interpolation bound: the Taylor step from each sample lands on the next
    within J h³/6 (a jerk-limited motion), forwards and backwards."""
    h = np.diff(tr.t)[:, None]
    fwd = tr.q[:-1] + tr.qd[:-1] * h + 0.5 * tr.qdd[:-1] * h**2
    bwd = tr.q[1:] - tr.qd[1:] * h + 0.5 * tr.qdd[1:] * h**2
    bound = j_max * h**3 / 6 + 1e-12
    assert np.all(np.abs(tr.q[1:] - fwd) <= bound) and np.all(np.abs(tr.q[:-1] - bwd) <= bound)


def interpolation_bound(arm: Any, h: float, gripper_extent: float) -> float:
    """[m] a bound on how far a body point of the resampled motion can be from the true one: per
    joint J (h/2)³/6 rad, times the farthest a body point can be from any joint's axis (the chain's
    |a| + |d|, the tool, the gripper's extent, the largest link radius)."""
    reach = float(np.sum(np.abs(arm.dh.a)) + np.sum(np.abs(arm.dh.d)) + np.linalg.norm(arm.tool[:3, 3])) + gripper_extent
    return float(np.sum(arm.j_max * (0.5 * h) ** 3 / 6)) * reach


def gripper_extent(data: dict[str, Any]) -> float:
    """The farthest point of the gripper's boxes from the tool origin, plus the largest link radius."""
    ext = 0.0
    for s in data["geometry"]["gripper"]:
        c, half = np.asarray(s["position_mm"], float) / 1e3, np.asarray(s["size_mm"], float) / 2e3
        ext = max(ext, float(np.linalg.norm(np.abs(c) + half)))
    return ext + float(max(data["robot"]["geometry"]["link_radius_mm"])) / 1e3


def need_of(data: dict[str, Any]) -> float:
    return data["envelope"]["min_clearance_mm"] / 1e3


def smallest_root(r: Any) -> Any:
    return min((c for c in r.grasp.candidates if c.feasible), key=lambda c: abs(c.gamma))


# ------------------------------------------------------------------------------------------------
# (a) the plan succeeds and keeps clear of the panel, by the independent dense check
# ------------------------------------------------------------------------------------------------

def test_the_plan_keeps_min_clearance_at_every_millisecond(data, with_panel):
    p, r = with_panel
    assert r.success, r.reason
    tr, need = r.trajectory, need_of(data)
    assert_jerk_limited(tr, p.arm.j_max)
    bound = interpolation_bound(p.arm, float(tr.t[1] - tr.t[0]), gripper_extent(data))
    assert bound < 0.2 * TOL, bound
    t, Q = resample(tr)
    assert len(t) > 3 * len(tr.t) and t[-1] == pytest.approx(tr.t[-1], abs=STEP)
    mins = DenseCheck(data, p.arm).minima(Q)
    bodies = {b for b, _ in mins}
    assert bodies == {"link2", "link4", "link6", "gripper"}, bodies
    assert {w for _, w in mins} >= {"obstacle:panel", "target/bracket"}
    (body, world), (d, n) = min(mins.items(), key=lambda kv: kv[1][0])
    print(f"\ndense check over {len(t)} instants ({STEP * 1e3:.0f} ms apart; interpolation within {bound:.1e} m): "
          f"least clearance {d * 1e3:.2f} mm, {body} ↔ {world} at t = {t[n]:.3f} s; the planner reports "
          f"{r.acceptance.figures['clearance_min'] * 1e3:.2f} mm")
    assert d >= need - TOL, f"{body} ↔ {world}: {d * 1e3:.3f} mm at t = {t[n]:.3f} s (min_clearance {need * 1e3:.1f} mm)"
    # the forearm passes the panel on the way round it, not far off: the check is not vacuous
    assert mins[("link4", "obstacle:panel")][0] < 0.2
    # the planner's own certified minimum is a lower bound of what is measured at the instants
    assert r.acceptance.figures["clearance_min"] <= d + TOL


# ------------------------------------------------------------------------------------------------
# (b) the smallest-|γ| root's line fails on the panel, by the forearm; the plan goes round
# ------------------------------------------------------------------------------------------------

def test_the_forearm_not_the_gripper_blocks_the_line_to_the_smallest_root(data, with_panel, panel_far):
    p, r = with_panel
    best = smallest_root(r)
    assert r.success
    print(f"\nwith the panel: γ = {math.degrees(r.gamma):.4f}° on {r.branch} by {r.path.strategy}; the smallest-|γ| root is "
          f"γ = {math.degrees(best.gamma):.4f}° on {best.branch}")
    for a in r.attempts:
        print(f"  tried: {a.describe()}")
    later = abs(r.candidate.gamma - best.gamma) > 1e-9
    assert later or r.path.strategy in ("approach", "free"), (r.path.strategy, r.gamma)
    tried = [a for a in r.attempts if abs(a.candidate.gamma - best.gamma) <= 1e-12]
    assert tried, "the smallest-|γ| root was never tried"
    line = [a for a in tried if a.strategy == "line"]
    assert len(line) == 1, tried
    m = re.search(r"link4 ↔ obstacle:panel penetrate by (\d+\.\d+) mm at t = (\d+\.\d+) s", line[0].reason)
    assert m, line[0].reason
    assert "gripper" not in line[0].reason

    # the line itself (the plan without the panel), measured against the panel: the forearm goes
    # through it, the gripper keeps clear — by the check of this file ...
    q_far, r_far = panel_far
    assert r_far.path.strategy == "line" and abs(r_far.gamma - best.gamma) <= 1e-12
    t, Q = resample(r_far.trajectory)
    mins = DenseCheck(data, p.arm).minima(Q)
    d4, n4 = mins[("link4", "obstacle:panel")]
    assert d4 < 0, d4
    assert mins[("gripper", "obstacle:panel")][0] >= need_of(data)
    assert all(d >= 0 for (b, w), (d, _) in mins.items() if w == "obstacle:panel" and b != "link4"), mins
    assert float(m.group(1)) == pytest.approx(-d4 * 1e3, abs=1.0)  # the depth the acceptance names
    # ... and by the planner's whole-arm scene: link4 ↔ the panel is the closest pair, penetrating
    c = arm_scene(p).clearance(r_far.trajectory.q)
    k = int(np.argmin(c.distance))
    assert c.labels[k] == "link4 ↔ obstacle:panel" and c.distance[k] < 0
    assert float(m.group(2)) == pytest.approx(r_far.trajectory.t[k], abs=0.01)


# ------------------------------------------------------------------------------------------------
# (c) with the panel far away, the smallest-|γ| root again, by the line
# ------------------------------------------------------------------------------------------------

def test_without_the_panel_in_the_way_the_smallest_root_by_the_line(with_panel, panel_far):
    _, r = panel_far
    assert r.success, r.reason
    best = smallest_root(r)
    assert r.candidate.gamma == pytest.approx(best.gamma, abs=1e-12)
    assert r.path.strategy == "line" and not r.attempts
    # the same grasp candidates as with the panel (only the path changes)
    _, rp = with_panel
    assert [c.gamma for c in rp.grasp.candidates] == pytest.approx([c.gamma for c in r.grasp.candidates], abs=1e-12)


# ------------------------------------------------------------------------------------------------
# (d) every strategy collides: ftplan plan exits 1 and names the pair, the depth and the time
# ------------------------------------------------------------------------------------------------

def test_the_start_is_in_the_wall_by_the_forearm_only():
    d = read(EVERYTHING)
    p = build(d, EVERYTHING)
    mins = DenseCheck(d, p.arm).minima(np.radians([d["start"]["q_deg"]]))
    assert mins[("link4", "obstacle:wall")][0] == pytest.approx(-0.012, abs=1e-4)
    assert all(v >= need_of(d) for (b, _), (v, _) in mins.items() if b != "link4"), mins


def test_everything_collides_exits_1_naming_the_pair_and_the_time(tmp_path):
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(EVERYTHING), "-o", str(out), "--no-plots"],
                       capture_output=True, text=True, encoding="utf-8", timeout=300, cwd=ROOT,
                       env={**__import__("os").environ, "PYTHONIOENCODING": "utf-8"})
    print(p.stdout)
    assert p.returncode == 1, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    assert "INFEASIBLE at the path stage: the locked arm starts in collision" in p.stdout
    assert re.search(r"link4 ↔ obstacle:wall penetrate by 12\.\d\d mm at t = 0\.000 s \(min_clearance 10\.00 mm\)", p.stdout), p.stdout
    plan_json = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert plan_json["success"] is False and plan_json["stage"] == "path"
    assert not (out / "trajectory.csv").exists()


def test_with_the_early_check_off_every_strategy_fails_naming_the_pair_and_the_time(monkeypatch):
    """Without the start check, each strategy meets the wall itself: the line's acceptance names
    the pair, the depth and the time; approach and free refuse the start configuration."""
    from planner.stages import pipeline

    monkeypatch.setattr(pipeline, "start_clash", lambda p, fr, scene=None: "")
    r = pipeline.plan(load_problem(EVERYTHING))
    assert not r.success and r.stage.value == "acceptance"
    assert re.search(r"link4 ↔ obstacle:wall penetrate by 12\.\d\d mm at t = 0\.000 s", r.reason), r.reason
    assert {a.strategy for a in r.attempts} == {"line", "approach", "free"}
    assert all("link4 ↔ obstacle:wall" in a.reason for a in r.attempts)


def test_a_grasp_where_every_arm_configuration_collides_is_rejected_naming_the_pair(with_panel):
    """The grasp's NLP sees the gripper only; the grasp stage then rejects the candidates at which
    every exact arm configuration has a link in collision (here link 6 folded onto link 2), so no
    strategy is tried on them."""
    _, r = with_panel
    bad = [c for c in r.grasp.candidates if c.rejected and "every arm configuration at this grasp collides" in c.rejected]
    assert bad and all("link2 ↔ link6 penetrate" in c.rejected and not c.feasible for c in bad)
    tried = {a.candidate.gamma for a in r.attempts}
    assert not tried & {c.gamma for c in bad}
