"""A collision-aware grasp built in code (no problem file): the arm must take a rod whose paper
grasp is blocked by a bracket. The envelope lets the gripper slide along the rod and turn about
it; FCL measures the clearance of every candidate and of every waypoint of the line.

Joint 2 is locked at 52.0547° (the paper's seizure angle) and the arm rests where it stopped;
the nominal grasp is FK([5, 60, 65, 10, -120, 90]°). Run: python examples/collision_aware_grasp.py
"""

from __future__ import annotations

import math

import numpy as np

from planner import ClearanceOptions, Envelope, Failure, Geometry, Goal, Problem, ShapeSpec, plan, summary
from planner.problem import world_scene
from planner.stages import failure_stop
from robot import Arm
from robot.model import rot_y, translation

DEG = math.pi / 180
arm = Arm.paper()
qf = np.array([5, 60, 65, 10, -120, 90]) * DEG
T0 = arm.fk(qf)
# where the arm came to rest after joint 2 seized on the way to qf (the paper's case 2)
q_rest = failure_stop(arm, np.array([0, 30, 30, 10, -80, 30]) * DEG, qf, 2, at_angle=52.0547 * DEG).q_stopped

geometry = Geometry(
    gripper=(ShapeSpec("box", "finger", translation([0, 0.085, 0]), extents=(0.01, 0.15, 0.01)),),
    target=(ShapeSpec("cylinder", "rod", T0 @ rot_y(math.pi / 2), radius=0.01, length=0.4),
            # a bracket on the rod, 100 mm out along the tool y-axis: 0.8 mm from the finger at the paper's grasp
            ShapeSpec("box", "bracket", T0 @ translation([0, 0.1, 0]), extents=(0.024, 0.02, 0.02))),
    exclude=("rod",),  # the grasped feature itself
)
problem = Problem(arm, Failure(2, "locked", q_rest[1]), q_rest, Goal(T0, qf),
                  Envelope(gamma_range=(-40 * DEG, 40 * DEG), slide_range=(-0.1, 0.1)),
                  geometry=geometry, name="rod behind a bracket", clearance=ClearanceOptions(min_clearance=0.005))

r = plan(problem)
print(summary(r))
print("\ngrasp candidates (best first):")
for c in r.grasp.candidates:
    clear = "—" if c.clearance is None else f"{c.clearance * 1e3:6.1f} mm"
    print(f"  γ = {math.degrees(c.gamma):8.3f}°  slide {c.slide * 1e3:6.1f} mm  on {c.branch}  clearance {clear}  "
          f"objective {c.objective:.4f}" + ("" if c.feasible else f"  REJECTED: {c.rejected}"))
for why in r.grasp.diagnostics.get("skipped", []):
    print(f"  passed over: {why}")

# why not the paper's grasp: its smallest root, measured in the same scene
root = arm.lock(2, q_rest[1]).solve_gamma(T0).smallest()
d = world_scene(geometry).clearance(arm.fk(root.q)).distance
print(f"\nthe paper's grasp (γ = {math.degrees(root.gamma):.4f}°, no slide) would leave {d * 1e3:.1f} mm to the bracket "
      f"({'a collision' if d < 0 else 'too close'}; 5 mm required)")
