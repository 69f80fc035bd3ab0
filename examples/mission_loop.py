"""A mission planner's loop: for each joint that could fail, is the task still feasible, at what
fault-tolerance angle γ, by which path, and how long does the fault-tolerant motion take?

The task: the paper's goal FK(qf), qf = [5, 60, 65, 10, -120, 90]°, grasp envelope |γ| <= 45° about
the tool x-axis, every path strategy (``paths = ["line", "approach", "free"]``).

1. Each joint in turn seizes 1 s into the nominal motion q0 → qf (q0 = [0, 30, 30, 10, -80, 30]°);
   the others stop, and ftplan plans the verified, jerk-limited path to the best reachable grasp.
2. The issue's 30-task trial: the start q0 with joint j (1..6) shifted by -20, -10, 0, 10, 20° and
   locked there. One row per task — planned, or the stage that failed; the strategy; γ; the
   motion's duration; the planning time; the reason, shortened — and the count: every task with an
   exact fault-tolerance root in the envelope (a grasp) is planned.

Run: python examples/mission_loop.py
"""

from __future__ import annotations

import math
import time

import numpy as np

from planner import Envelope, Failure, Goal, PlannerOptions, Problem, SolverCache, plan, problem_from_dict
from robot import Arm

Q0 = [0, 30, 30, 10, -80, 30]
QF = [5, 60, 65, 10, -120, 90]
PATHS = ["line", "approach", "free"]
SHIFTS = (-20, -10, 0, 10, 20)


NO_ROOT = "no exact fault-tolerance root inside the envelope; "


def short(text: str, n: int = 90) -> str:
    """A reason on one table row: the grasp stage's standard opening shortened, the rest cut at n."""
    text = text.replace(NO_ROOT, "no root in the envelope: ")
    return text if len(text) <= n else text[: n - 1] + "…"


def seizing_joints(solvers: SolverCache) -> None:
    arm = Arm.paper()
    q0, qf = np.deg2rad(Q0), np.deg2rad(QF)
    envelope = Envelope(gamma_range=(math.radians(-45), math.radians(45)))
    options = PlannerOptions(paths=tuple(PATHS))
    print("1. each joint seizes 1 s into the nominal motion q0 -> qf")
    print(f"{'joint':>5}  {'seizes at':>10}  {'feasible':>8}  {'γ [deg]':>9}  {'strategy':>8}  {'path [s]':>8}  {'total [s]':>9}  why")
    for joint in range(1, 7):
        problem = Problem(arm, Failure(joint, mode="at_time", time=1.0), q0, Goal(arm.fk(qf), qf), envelope, options,
                          name=f"joint {joint} seizes at t = 1 s")
        r = plan(problem, solvers=solvers)
        if r.success:
            print(f"{joint:>5}  {math.degrees(r.locked_angle):>9.3f}°  {'yes':>8}  {math.degrees(r.gamma):>9.4f}  "
                  f"{r.path.strategy:>8}  {r.timing.duration:>8.3f}  {r.trajectory.duration:>9.3f}  "
                  f"candidate {r.grasp.candidates.index(r.candidate) + 1} of {len(r.grasp.candidates)}")
        else:
            print(f"{joint:>5}  {math.degrees(r.locked_angle or math.nan):>9.3f}°  {'no':>8}  {'—':>9}  {'—':>8}  {'—':>8}  "
                  f"{'—':>9}  {r.stage}: {short(r.reason)}")


def trial(solvers: SolverCache) -> None:
    print("\n2. the 30-task trial: joint j locked where the start has it, q0 with joint j shifted")
    print(f"{'task':>4}  {'joint':>5}  {'shift':>5}  {'result':>10}  {'strategy':>8}  {'γ [deg]':>9}  {'motion [s]':>10}  "
          f"{'planning [s]':>12}  reason")
    planned = with_grasp = 0
    for k, (joint, shift) in enumerate(((j, s) for j in range(1, 7) for s in SHIFTS), start=1):
        q = list(Q0)
        q[joint - 1] += shift
        problem = problem_from_dict({"name": f"task {k}", "robot": {"preset": "paper"}, "failure": {"joint": joint, "mode": "locked"},
                                     "start": {"q_deg": q}, "goal": {"q_deg": QF},
                                     "envelope": {"axis": "x", "gamma_deg": [-45, 45]}, "planner": {"paths": PATHS}})
        t0 = time.perf_counter()
        r = plan(problem, solvers=solvers)
        took = time.perf_counter() - t0
        planned += r.success
        with_grasp += r.grasp is not None and r.grasp.success
        if r.success:
            row = ("planned", r.path.strategy, f"{math.degrees(r.gamma):.4f}", f"{r.trajectory.duration:.3f}", r.path.reason)
        else:
            row = (r.stage.value, "—", "—", "—", r.reason)
        result, strategy, gamma, duration, why = row
        print(f"{k:>4}  {joint:>5}  {shift:>+5d}  {result:>10}  {strategy:>8}  {gamma:>9}  {duration:>10}  {took:>12.2f}  {short(why)}")
    every = "every task with a grasp" if planned == with_grasp else f"{planned} of the {with_grasp} tasks with a grasp"
    print(f"{planned} of 30 planned ({every}); {30 - with_grasp} without a grasp")


def main() -> None:
    solvers = SolverCache()  # reuse the built NLPs across the loop
    seizing_joints(solvers)
    trial(solvers)


if __name__ == "__main__":
    main()
