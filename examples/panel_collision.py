"""A solar panel in the forearm's way: problems/panel_collision.toml planned with the panel and without.

Joint 6 is locked at 30°; the arm (link capsules for the upper arm, the forearm and the wrist) must
take a rod at the paper's goal. Without the panel the best grasp — the smallest fault-tolerance
angle, γ = -18.6062° — is reached by the paper's straight line. The panel stands where the FOREARM
passes halfway along that line (the gripper never comes near it): the line fails the acceptance,
which names the pair (link4 ↔ obstacle:panel), the depth and the time, and the planner goes round
the panel with the approach strategy to the same grasp.

The example prints both choices side by side — the grasp (γ, branch), the strategy, the motion's
duration, the clearance and its closest pair, and the attempt that failed — and writes each plan's
files (plan.json, trajectory.csv, the plots and view.html, the motion in 3-D) into a folder of the
directory it prints.

Run: python examples/panel_collision.py [OUTPUT_DIR]   (default ftplan-out/examples/panel_collision)
"""

from __future__ import annotations

import copy
import math
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from planner import plan, problem_from_dict, save_plan
from planner.problem import arm_scene
from planner.verify import clearance_samples
from robot.collision import ArmScene
from robot.model import on_branch

PROBLEM = Path(__file__).resolve().parent.parent / "problems" / "panel_collision.toml"
NAME = Path(__file__).stem


def short(text: str, n: int = 64) -> list[str]:
    """``text`` cut into lines of at most n characters (at spaces)."""
    lines, line = [], ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > n:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return lines + ([line] if line else [])


def near_panel(panel_scene: ArmScene, r: Any, present: bool) -> list[str]:
    """How close the arm comes to the panel along ``r``'s path (or how deep it would go into it, were
    it there)."""
    tr = r.trajectory
    c = panel_scene.clearance(tr.q)
    k = int(np.argmin(c.distance))
    d, (body, _) = c.distance[k], c.labels[k].split(" ↔ ")
    if d >= 0:
        return [f"{body} within {d * 1e3:.1f} mm" + ("" if present else " (were it there)"), f"at t = {tr.t[k]:.3f} s"]
    return [f"{body} {'sinks' if present else 'would sink'} {-d * 1e3:.1f} mm into it", f"at t = {tr.t[k]:.3f} s"]


def column(r: Any, took: float, panel_scene: ArmScene, present: bool) -> dict[str, list[str]]:
    """One plan's facts, each as lines of text."""
    if not r.success:
        return {"result": [f"infeasible at the {r.stage.value} stage"], "why": short(r.reason)}
    c, tr = r.candidate, r.trajectory
    idx = clearance_samples(tr)
    cl = arm_scene(r.problem).clearance(tr.q[idx])
    k = int(np.argmin(cl.distance))
    failed = [f"{a.strategy} to γ = {math.degrees(a.candidate.gamma):.4f}°: {a.reason}" for a in r.attempts]
    return {
        "grasp": [f"γ = {math.degrees(c.gamma):.4f}°{on_branch(c.branch)}"],
        "strategy": [r.path.strategy],
        "motion": [f"{tr.duration:.3f} s"],
        "clearance": [f"{r.acceptance.figures['clearance_min'] * 1e3:.1f} mm certified;",
                      f"{cl.distance[k] * 1e3:.1f} mm at a sample,", cl.labels[k], f"at t = {tr.t[idx][k]:.3f} s"],
        "the panel": near_panel(panel_scene, r, present),
        "failed first": [line for f in failed for line in short(f)] or ["nothing"],
        "planning": [f"{took:.1f} s"],
    }


def main(out: Path) -> int:
    data = tomllib.loads(PROBLEM.read_text(encoding="utf-8"))
    without = copy.deepcopy(data)
    without["name"] = data["name"] + "_without_panel"
    without["geometry"]["obstacles"] = [s for s in data["geometry"]["obstacles"] if s["name"] != "panel"]
    runs = {}
    for label, d, sub in (("with the panel", data, "with_panel"), ("without it", without, "without_panel")):
        p = problem_from_dict(d, source=str(PROBLEM), base_dir=PROBLEM.parent)
        t0 = time.perf_counter()
        r = plan(p)
        runs[label] = (r, time.perf_counter() - t0, out / sub)
    # the arm's bodies against the panel alone (the scene of the problem with the panel)
    scene = arm_scene(runs["with the panel"][0].problem)
    panel_scene = ArmScene(scene.arm, scene.bodies, [b for b in scene.world if b.name == "obstacle:panel"])

    print(f"{data['name']}: {data['description']}")
    cols = {label: column(r, took, panel_scene, label == "with the panel") for label, (r, took, _) in runs.items()}
    rows = list(dict.fromkeys(k for c in cols.values() for k in c))
    w = max(len(line) for c in cols.values() for v in c.values() for line in v) + 2
    print((f"  {'':<13}" + "".join(f"{label:<{w}}" for label in cols)).rstrip())
    for row in rows:
        cells = [c.get(row, [""]) for c in cols.values()]
        for i in range(max(len(x) for x in cells)):
            print((f"  {row if i == 0 else '':<13}" + "".join(f"{(x[i] if i < len(x) else ''):<{w}}" for x in cells)).rstrip())

    for label, (r, _, d) in runs.items():
        names = [p.name for p in save_plan(r, d, plots=True, html=True)]
        print(f"  wrote ({label}): {d}/ — {', '.join(names)}")
    return 0 if all(r.success for r, _, _ in runs.values()) else 1


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("ftplan-out") / "examples" / NAME))
