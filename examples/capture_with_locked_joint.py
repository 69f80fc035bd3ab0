"""Capturing a satellite while a joint seizes: problems/capture_lock2.toml, planned and explained.

The paper's arm (link capsules for the upper arm, the forearm and the wrist) reaches for the grapple
rod of a client satellite: a bus with the rod in a recessed fixture on its face and two solar
panels. Joint 2 seizes at 41° during the nominal move; the others stop, and the locked arm must
still take the rod, turned about it by the fault-tolerance angle γ. The example prints the grasp
chosen (γ, branch), the path strategy that reached it and why the earlier attempts failed (the
paper's straight line slides the wrist sideways through the fixture's wall; the approach strategy
comes straight in along the approach axis), the clearance and where it is least, and how close the
arm comes to the solar panels. It writes what ``ftplan plan problems/capture_lock2.toml --html``
writes — plan.json, trajectory.csv, the three plots and view.html, the motion in 3-D — into the
folder it prints.

Run: python examples/capture_with_locked_joint.py [OUTPUT_DIR]   (default ftplan-out/examples/capture_with_locked_joint)
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from planner import load_problem, plan, save_plan
from planner.problem import arm_scene
from planner.verify import clearance_samples
from robot.collision import ArmScene
from robot.model import on_branch

PROBLEM = Path(__file__).resolve().parent.parent / "problems" / "capture_lock2.toml"
NAME = Path(__file__).stem


def closest(scene: ArmScene, q: np.ndarray) -> tuple[float, int, str]:
    """The least clearance [m] over the configurations ``q (N, 6)``, its row and its pair."""
    c = scene.clearance(q)
    k = int(np.argmin(c.distance))
    return float(c.distance[k]), k, c.labels[k]


def main(out: Path) -> int:
    problem = load_problem(PROBLEM)
    t0 = time.perf_counter()
    r = plan(problem)
    took = time.perf_counter() - t0
    print(f"{problem.name}: {problem.description}")
    if r.failure is not None and r.failure.success:
        print(f"  failure  : {r.failure.reason}")
    if not r.success:
        print(f"  INFEASIBLE at the {r.stage.value} stage: {r.reason}")
        return 1
    c, tr = r.candidate, r.trajectory
    feasible = [x for x in r.grasp.candidates if x.feasible]
    print(f"  grasp    : γ = {math.degrees(c.gamma):.4f}°{on_branch(c.branch)}, candidate "
          f"{next(i for i, x in enumerate(feasible) if x is c) + 1} of {len(feasible)} feasible; gripper clearance at the grasp "
          f"{c.clearance * 1e3:.1f} mm")
    print(f"  strategy : {r.path.strategy} — {r.path.reason}")
    if r.attempts:
        print("  before it:")
        for a in r.attempts:
            print(f"    - candidate {a.index + 1} (γ = {math.degrees(a.candidate.gamma):.4f}°) by {a.strategy}, failed at the "
                  f"{a.stage.value} stage: {a.reason}")
    else:
        print("  before it: nothing failed (the first candidate's first strategy was accepted)")
    print(f"  motion   : {tr.duration:.3f} s in all, phases " + ", ".join(f"{k} {a:.3f}–{b:.3f} s" for k, (a, b) in r.phases.items()))

    # Where the clearance is least: the certified minimum the acceptance found (at the samples and
    # between them), and the least measured at a sample, with its pair.
    scene = arm_scene(problem)
    idx = clearance_samples(tr)
    d, k, pair = closest(scene, tr.q[idx])
    fig = r.acceptance.figures
    print(f"  clearance: certified >= {fig['clearance_min'] * 1e3:.1f} mm over the path (near t = {fig['clearance_min_time']:.3f} s); "
          f"least at a sample {d * 1e3:.1f} mm, {pair}, at t = {tr.t[idx][k]:.3f} s ({tr.phase[idx][k]}); "
          f"required {problem.clearance.min_clearance * 1e3:.0f} mm")
    panels = [b for b in scene.world if b.name.startswith("obstacle:")]
    d, k, pair = closest(ArmScene(problem.arm, scene.bodies, panels), tr.q)
    print(f"  panels   : the arm comes within {d * 1e3:.0f} mm of the solar panels ({pair}, at t = {tr.t[k]:.3f} s)")

    t1 = time.perf_counter()
    names = [p.name for p in save_plan(r, out, plots=True, html=True)]
    print(f"  planned in {took:.1f} s, files written in {time.perf_counter() - t1:.1f} s")
    print(f"  wrote    : {out}/ — {', '.join(names)}")
    print(f"  view     : open {out / 'view.html'} (drag to turn; #t=<s> in the address picks a time)")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("ftplan-out") / "examples" / NAME))
