"""A mission planner's loop: for each joint that could fail, is the task still feasible, at what
fault-tolerance angle γ, and how long does the fault-tolerant motion take?

The task: the paper's goal FK([5, 60, 65, 10, -120, 90]°) from q0 = [0, 30, 30, 10, -80, 30]°, grasp
envelope |γ| <= 45° about the tool x-axis. Each joint in turn seizes halfway through the nominal
motion; the others stop, and ftplan plans the verified, jerk-limited line to the best reachable
grasp. Run: python examples/mission_loop.py
"""

from __future__ import annotations

import math

import numpy as np

from planner import Envelope, Failure, Goal, Problem, plan
from robot import Arm

arm = Arm.paper()
q0 = np.deg2rad([0, 30, 30, 10, -80, 30])
qf = np.deg2rad([5, 60, 65, 10, -120, 90])
envelope = Envelope(gamma_range=(math.radians(-45), math.radians(45)))

print(f"{'joint':>5}  {'seizes at':>10}  {'feasible':>8}  {'γ [deg]':>9}  {'line [s]':>8}  {'total [s]':>9}  why")
for joint in range(1, 7):
    problem = Problem(arm, Failure(joint, mode="at_time", time=1.0), q0, Goal(arm.fk(qf), qf), envelope,
                      name=f"joint {joint} seizes at t = 1 s")
    r = plan(problem)
    if r.success:
        line = r.timing.duration  # the fault-tolerant line alone
        print(f"{joint:>5}  {math.degrees(r.locked_angle):>9.3f}°  {'yes':>8}  {math.degrees(r.gamma):>9.4f}  "
              f"{line:>8.3f}  {r.trajectory.duration:>9.3f}  "
              f"candidate {r.grasp.candidates.index(r.candidate) + 1} of {len(r.grasp.candidates)}")
    else:
        print(f"{joint:>5}  {math.degrees(r.locked_angle or math.nan):>9.3f}°  {'no':>8}  {'—':>9}  {'—':>8}  {'—':>9}  "
              f"{r.stage}: {r.reason[:110]}")
