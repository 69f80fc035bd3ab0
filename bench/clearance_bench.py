"""Clearance benchmark: the whole-arm clearance against FCL alone, and each path strategy's planning time.

What it measures, in one run:

1. Whole-arm clearance (:class:`robot.arm_collision.ArmScene`) of the paper arm — link capsules of
   radii 0/60/0/50/0/40 mm (``ArmBodies.capsules``) and a gripper box — against 12 obstacles
   (boxes, cylinders, spheres, a convex mesh hull and a convex hull of points; some within reach,
   some beyond it), on N configurations drawn uniformly within the joint limits (seeded):

   - ``ArmScene.clearance(Q)`` on all N at once: µs per configuration (median of 3 calls);
   - the same one configuration a call: µs, median exact pair queries per configuration, and the
     fraction of (configuration, pair) bounds the bounding spheres culled (never measured);
   - ``ArmScene.valid(q, margin)`` one configuration a call (margin 10 mm): µs, fraction valid;
   - the baseline: every counted pair of every configuration through python-fcl's ``fcl.distance``
     (signed distance on, nearest points off, persistent objects of its own, link poses batched;
     no culling, no certification): µs per configuration and its ratio to the batched call;
   - agreement: FCL's minimum minus ours per configuration. Ours is a certified lower bound on the
     signed distance; FCL alone over-estimates curved shapes by up to ~1e-3 m (and libccd's GJK some
     box pairs by far more, FCL issue #508), so the differences should be ≥ −1e-9 and small: the
     largest both ways, their 99th percentile and the count beyond 1e-3 m are printed.

2. Path strategies on the issue's 30-task trial through the API: the paper arm, goal FK(qf),
   qf = [5, 60, 65, 10, -120, 90]°, start q0 = [0, 30, 30, 10, -80, 30]° with joint j shifted by
   (-20, -10, 0, 10, 20)° and locked there, envelope axis x, γ ±45°. For paths ["line"],
   ["approach"], ["free"] and all three: tasks planned, and over the tasks with a grasp the median
   and worst time of ``planner.plan(problem)`` (the whole pipeline, a fresh solver cache a call as
   the trial has it; the problem is built outside the timing) and of its path stage
   (``stage_times["path"]``, every candidate and strategy tried), and the grasp and acceptance
   stages' medians (where the rest goes). Then again with a scene
   (``[robot.geometry] link_radius_mm``, a gripper, the grasped rod excluded, a panel beside the
   base, a post, a ball and a floor out of the tasks' way), so the free strategy's OMPL validity
   checks (``ArmScene.valid``) cost something.

One warm-up of every call before timing (numba kernels compile or load on first use). The
machine is shared: figures are wall time and noisy; medians are the ones to compare. Nothing is
asserted.

Run from the repository root::

    python bench/clearance_bench.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

import fcl
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planner import plan
from planner.problem.loader import problem_from_dict
from robot import Arm
from robot.collision.bodies import ArmBodies
from robot.collision.clearance import ArmScene
from robot.collision.shapes import Body, Shape

ROOT = Path(__file__).resolve().parents[1]
RADII = [0.0, 0.06, 0.0, 0.05, 0.0, 0.04]
MARGIN = 0.01
Q0 = [0, 30, 30, 10, -80, 30]
QF = [5, 60, 65, 10, -120, 90]
STRATEGIES = (["line"], ["approach"], ["free"], ["line", "approach", "free"])


def _at(x: float, y: float, z: float, rx: float = 0.0) -> np.ndarray:
    """A pose at (x, y, z) [m], turned by rx [rad] about x."""
    T = np.eye(4)
    c, s = math.cos(rx), math.sin(rx)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    T[:3, 3] = x, y, z
    return T


def world() -> list[Body]:
    """12 obstacles around the paper arm (reach ~2.1 m, mostly below its base): 8 within reach, 4 beyond."""
    rock = np.random.default_rng(5).normal(size=(30, 3)) * 0.08
    shapes = [
        Shape.box([1.4, 0.02, 1.4], _at(0.3, -0.55, -0.5), "panel"),
        Shape.box([3.0, 3.0, 0.05], _at(0.0, 0.0, -1.6), "floor"),
        Shape.box([0.6, 0.4, 0.04], _at(0.9, 0.6, -0.9), "table"),
        Shape.cylinder(0.05, 1.5, _at(-0.6, 0.45, -0.5), "post"),
        Shape.cylinder(0.04, 1.0, _at(0.5, 0.8, 0.3, math.pi / 2), "pipe"),
        Shape.sphere(0.1, _at(1.0, -0.3, 0.4), "ball"),
        Shape.sphere(0.15, _at(-0.8, -0.8, -0.9), "globe"),
        Shape.mesh(ROOT / "problems/meshes/clamp.stl", _at(0.9, 0.0, -1.3), "clamp", scale=10.0),
        Shape.box([0.5, 0.5, 0.5], _at(2.8, 0.0, 0.0), "crate"),
        Shape.cylinder(0.2, 2.0, _at(0.0, 3.0, -1.0), "column"),
        Shape.sphere(0.3, _at(-2.5, 1.5, 1.0), "dome"),
        Shape.convex(rock, _at(0.0, -2.8, 1.5), "rock"),
    ]
    return [Body(f"obstacle:{s.name}", (s,)) for s in shapes]


def _fcl(s: Shape) -> fcl.CollisionObject:
    if s.kind == "box":
        g = fcl.Box(*s.extents)
    elif s.kind in ("sphere", "cylinder", "capsule"):
        g = fcl.Sphere(s.radius) if s.kind == "sphere" else getattr(fcl, s.kind.title())(s.radius, s.length)
    else:
        F = np.asarray(s.faces)
        g = fcl.Convex(np.ascontiguousarray(s.vertices, dtype=np.float64), len(F), np.hstack([np.full((len(F), 1), 3), F]).ravel())
    return fcl.CollisionObject(g, fcl.Transform(s.pose[:3, :3], s.pose[:3, 3]))


class Naive:
    """Every counted pair through ``fcl.distance``: the same shapes and pairs as the ArmScene."""

    def __init__(self, arm: Arm, bodies: ArmBodies, obstacles: list[Body]) -> None:
        self.arm, self.bodies = arm, bodies
        self.parts = [(i, s, _fcl(s)) for i, b in enumerate(bodies.bodies) for s in b.shapes]
        objs = [(b.name, s.name, _fcl(s)) for b in obstacles for s in b.shapes]
        ok = lambda a, b: not any(frozenset((x, y)) in bodies.allowed for x in a for y in b)
        names = [(bodies.bodies[i].name, s.name) for i, s, _ in self.parts]
        self.pairs = [(o, w) for k, (_, _, o) in enumerate(self.parts) for bn, sn, w in objs if ok(names[k], (bn, sn))]
        self.pairs += [(a[2], b[2]) for k, a in enumerate(self.parts) for m, b in enumerate(self.parts)
                       if m > k and a[0] != b[0] and ok(names[k], names[m])]
        self.req = fcl.DistanceRequest(enable_nearest_points=False, enable_signed_distance=True)

    def clearance(self, Q: np.ndarray) -> np.ndarray:
        B = self.bodies.poses(self.arm, Q)
        out = np.empty(len(Q))
        for n in range(len(Q)):
            for i, s, o in self.parts:
                T = B[n, i] @ s.pose
                o.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
            out[n] = min(fcl.distance(a, b, self.req, fcl.DistanceResult()) for a, b in self.pairs)
        return out


def _us(t0: float, n: int) -> float:
    return (time.perf_counter() - t0) / n * 1e6


def clearance_bench(n: int) -> None:
    arm = Arm.paper()
    gripper = Body("gripper", (Shape.box([0.04, 0.08, 0.06], _at(0, 0, 0.03), "palm"),))
    bodies = ArmBodies.capsules(arm, RADII).with_gripper(gripper)
    obstacles = world()
    scene, naive = ArmScene(arm, bodies, obstacles), Naive(arm, bodies, obstacles)
    P = len(scene.pairs)
    if len(naive.pairs) != P:
        raise SystemExit(f"the baseline counts {len(naive.pairs)} pairs, the ArmScene {P}")
    Q = np.random.default_rng(2).uniform(arm.q_min, arm.q_max, (n, 6))
    scene.clearance(Q[:20]), scene.valid(Q[0], MARGIN), naive.clearance(Q[:20])  # warm-up
    batch = []
    for _ in range(3):
        t0 = time.perf_counter()
        c = scene.clearance(Q)
        batch.append(_us(t0, n))
    ours = c.distance
    single, measured = 0.0, []
    for q in Q:
        t0 = time.perf_counter()
        m = scene.clearance(q[None]).measured
        single += time.perf_counter() - t0
        measured.append(m)
    t0 = time.perf_counter()
    valid = [scene.valid(q, MARGIN) for q in Q]
    valid_us = _us(t0, n)
    t0 = time.perf_counter()
    ref = naive.clearance(Q)
    naive_us = _us(t0, n)
    d = ref - ours
    shapes = sum(len(b.shapes) for b in obstacles)
    loose = sum(p is not None and not p.certified for p in c.closest)
    print(f"scene: {len(bodies.bodies)} arm bodies ({sum(len(b.shapes) for b in bodies.bodies)} shapes) against "
          f"{len(obstacles)} obstacles ({shapes} shapes): {P} counted pairs; {n} configurations uniform within the limits, "
          f"{np.mean(ours <= 0):.1%} in collision; closest pair not certified tight on {loose} (a lower bound still)")
    b, s1 = statistics.median(batch), single / n * 1e6
    print(f"ArmScene.clearance, N = {n} at once:   {b:8.1f} µs / configuration  (median of 3 calls)")
    print(f"ArmScene.clearance, one a call:      {s1:8.1f} µs / configuration; exact pair queries: median "
          f"{statistics.median(measured):.0f} of {P} (mean {np.mean(measured):.2f}, {s1 / np.mean(measured):.1f} µs each), "
          f"culled {1 - sum(measured) / (n * P):.1%}")
    print(f"ArmScene.valid(q, {MARGIN * 1e3:.0f} mm), one a call: {valid_us:8.1f} µs / configuration  ({np.mean(valid):.1%} valid)")
    print(f"naive fcl.distance, all {P} pairs:    {naive_us:8.1f} µs / configuration  ({naive_us / P:.1f} µs a pair); "
          f"batched / naive = {b / naive_us:.2f} (issue 21 target <= 1: {'PASS' if b <= naive_us else 'MISS'})")
    print(f"FCL minimum − ours: max {d.max():+.3g} m, min {d.min():+.3g} m, |99th percentile| {np.percentile(np.abs(d), 99):.3g} m; "
          f"{int(np.sum(np.abs(d) > 1e-3))} configurations beyond 1e-3 m, {int(np.sum(d < -1e-9))} where FCL is below ours")


def task(j: int, dq: int, paths: list[str], scene: bool) -> dict:
    qs = list(Q0)
    qs[j - 1] += dq
    d: dict = {"robot": {"preset": "paper"}, "failure": {"joint": j, "mode": "locked"}, "start": {"q_deg": qs},
               "goal": {"q_deg": QF}, "envelope": {"axis": "x", "gamma_deg": [-45, 45]}, "planner": {"paths": paths}}
    if scene:
        d["robot"]["geometry"] = {"link_radius_mm": [r * 1e3 for r in RADII]}
        d["geometry"] = {
            "gripper": [{"kind": "box", "name": "palm", "size_mm": [40, 80, 60], "position_mm": [0, 0, 30]}],
            "target": [{"kind": "cylinder", "name": "rod", "frame": "goal", "radius_mm": 10, "length_mm": 300,
                        "euler_zyx_deg": [0, 90, 0]}],
            "exclude": ["rod"],
            "obstacles": [
                {"kind": "box", "name": "panel", "size_mm": [1400, 20, 1400], "position_mm": [300, -550, -500]},
                {"kind": "cylinder", "name": "post", "radius_mm": 50, "length_mm": 1500, "position_mm": [-600, 450, -500]},
                {"kind": "sphere", "name": "ball", "radius_mm": 100, "position_mm": [1000, -300, 400]},
                {"kind": "box", "name": "floor", "size_mm": [3000, 3000, 50], "position_mm": [0, 0, -1600]},
            ],
        }
    return d


def trial(tasks: list[tuple[int, int]], scene: bool) -> None:
    for paths in STRATEGIES:
        plan(problem_from_dict(task(1, 10, paths, scene)))  # warm-up
        total, path, grasp, accept, planned, grasped = [], [], [], [], 0, 0
        for j, dq in tasks:
            p = problem_from_dict(task(j, dq, paths, scene))
            t0 = time.perf_counter()
            r = plan(p)
            dt = time.perf_counter() - t0
            planned += r.success
            if r.stage.value != "grasp":
                grasped += 1
                total.append(dt * 1e3)
                path.append(r.stage_times.get("path", math.nan) * 1e3)
                grasp.append(r.stage_times.get("grasp", math.nan) * 1e3)
                accept.append(r.stage_times.get("acceptance", 0.0) * 1e3)
        med = statistics.median
        print(f"{'+'.join(paths):20} {planned:3d} of {grasped:2d} {med(total):9.1f} {max(total):9.1f} {med(path):9.1f} "
              f"{max(path):9.1f} {med(grasp):9.1f} {med(accept):9.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="200 configurations, the tasks shifted by +10° and +20° only")
    args = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} (shared: wall times are noisy)\n")
    clearance_bench(200 if args.quick else 1000)
    shifts = (10, 20) if args.quick else (-20, -10, 0, 10, 20)
    tasks = [(j, dq) for j in range(1, 7) for dq in shifts]
    for scene in (False, True):
        print(f"\n{len(tasks)}-task trial {'with the scene (link capsules, gripper, 4 obstacles)' if scene else 'without geometry'}:")
        print(f"{'paths':20} {'planned':>10} {'plan ms':>9} {'worst':>9} {'path ms':>9} {'worst':>9} {'grasp ms':>9} "
              f"{'accept ms':>9}   (medians and worst over the tasks with a grasp)")
        trial(tasks, scene)


if __name__ == "__main__":
    main()
