"""From the locked arm's configuration to a verified, jerk-limited straight-line motion.

``plan_line`` joins the stages: the Cartesian line on one branch (:mod:`planner.line`), its time
parameterization (TOPP-RA, then a jerk-limited path parameter: :mod:`planner.timing`) and the
independent verification (:mod:`planner.verify`). A trajectory that fails verification is never
returned as a success.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from robot import Arm

from .line import CartesianPath, cartesian_line
from .timing import TimingResult, time_parameterize
from .trajectory import DEFAULT_PERIOD, JointTrajectory
from .verify import Verification, VerifyTolerances, verify


@dataclass(frozen=True, eq=False)
class MotionResult:
    """``success`` only when the line, the timing and the verification all succeeded. ``stage``
    says where it stopped (``"line"``, ``"timing"``, ``"verify"`` or ``"done"``); ``timings`` [s]
    per stage."""

    success: bool
    stage: str
    reason: str
    trajectory: JointTrajectory | None
    line: CartesianPath
    timing: TimingResult | None
    verification: Verification | None
    timings: dict[str, float] = field(default_factory=dict)


def plan_line(
    arm: Arm, joint: int, q_start: Any, T_goal: Any, *, axis: str = "x", n: int | None = None,
    max_step: float | None = None, period: float = DEFAULT_PERIOD, tolerances: VerifyTolerances = VerifyTolerances(),
) -> MotionResult:
    """The locked arm (``joint`` 1..6 held at ``q_start[joint-1]``) moves in a straight line from
    ``q_start (6,)`` at rest to the tool pose ``T_goal (4, 4)`` at rest."""
    clock: dict[str, float] = {}
    t0 = time.perf_counter()
    line = cartesian_line(arm, joint, q_start, T_goal, axis=axis, n=n, max_step=max_step)
    clock["line"] = time.perf_counter() - t0
    if not line.success:
        return MotionResult(False, "line", line.reason, None, line, None, None, clock)
    t0 = time.perf_counter()
    timing = time_parameterize(line.q, arm.v_max, arm.a_max, arm.j_max, period=period, locked_joint=joint)
    clock["timing"] = time.perf_counter() - t0
    if not timing.success or timing.trajectory is None:
        return MotionResult(False, "timing", f"time parameterization failed: {timing.reason}", None, line, timing, None, clock)
    t0 = time.perf_counter()
    traj = replace(timing.trajectory, pose=arm.fk(timing.trajectory.q))
    ver = verify(arm, traj, start_pose=arm.fk(line.q[0]), goal_pose=np.asarray(T_goal, float),
                 line=(line.line[0, :3, 3], line.line[-1, :3, 3]), tol=tolerances)
    clock["verify"] = time.perf_counter() - t0
    if not ver.ok:
        return MotionResult(False, "verify", "the trajectory failed verification: " + "; ".join(ver.failures),
                            None, line, timing, ver, clock)
    reason = (f"{traj.duration:.3f} s ({timing.ratio:.3f} x the lower bound {timing.lower_bound:.3f} s), "
              f"{len(line.q)} waypoints on branch {line.branch}, tool within {ver.figures.get('path_deviation', 0.0) * 1e3:.4f} mm "
              f"of the line, attitude within {math.degrees(line.attitude_deviation):.3f}° of the slerp")
    return MotionResult(True, "done", reason, traj, line, timing, ver, clock)
