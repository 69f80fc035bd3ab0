"""The torques a plan asks of the motors and the brake, recomputed by the verifier itself: its own
pinocchio model (:func:`robot.dynamics.dynamics_of` of the problem's arm and dynamics), its own
RNEA of every written sample — nothing from the timing that made the plan.

Before the seizure every joint is a motor (its ``torque_max``); from the seizure on the locked
joint is held by its brake, whose load is that joint's torque (the full model with the joint
still) against ``brake_torque_max``. A limit not given is not checked; the torques are still
reported. Every figure says whether the inertias were ``assumed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.errors import InputError

if TYPE_CHECKING:
    from planner.problem.spec import Problem

#: Torques may exceed a limit by this much (relative) at a sample: the timing's check holds them to
#: 1e-9; the verifier's own RNEA agrees with it to rounding.
TORQUE_REL = 1e-6


@dataclass(frozen=True, eq=False)
class TorqueReport:
    """What the verifier found: ``tau (K, 6)`` [N·m] at every sample (the locked column from the
    seizure on is the brake's load), the limits before and after the seizure ``(6,)`` [N·m] (inf:
    none), ``k_fail`` the first sample on the brake (0: locked from the start), the peaks per joint
    ``(6,)`` [N·m] of the motors (the locked joint's before the seizure only), the brake's peak
    [N·m], ``holding`` [N·m] the brake's static load at the last sample (the arm at rest there),
    ``utilization`` (max |τ|/limit of the motors, NaN without limits), ``brake_utilization``,
    ``assumed`` and ``source`` of the inertias."""

    tau: np.ndarray
    limits_before: np.ndarray
    limits_after: np.ndarray
    k_fail: int
    joint: int
    peak: np.ndarray
    brake_peak: float
    holding: float
    utilization: float
    brake_utilization: float
    assumed: bool
    source: str

    def to_dict(self) -> dict[str, Any]:
        """The figures as plain values (no samples)."""
        def fin(x: Any) -> Any:
            return [None if not math.isfinite(v) else float(v) for v in np.asarray(x, float)]

        return {"assumed": self.assumed, "source": self.source, "locked_joint": self.joint,
                "peak_torque_nm": fin(self.peak), "torque_max_nm": fin(self.limits_before),
                "torque_utilization": None if not math.isfinite(self.utilization) else self.utilization,
                "brake_torque_peak_nm": self.brake_peak, "brake_holding_torque_nm": self.holding,
                "brake_torque_max_nm": fin([self.limits_after[self.joint - 1]])[0],
                "brake_utilization": None if not math.isfinite(self.brake_utilization) else self.brake_utilization}


def torque_report(problem: "Problem", traj: Any, t_fail: float | None) -> TorqueReport | None:
    """The torques of ``traj`` (a :class:`JointTrajectory`) for ``problem``'s arm, None when the
    problem has no dynamics. ``t_fail`` [s]: the seizure (None: locked from the start)."""
    params = problem.dynamics
    if params is None:
        return None
    from robot.dynamics import dynamics_of

    try:
        dyn = dynamics_of(problem.arm, params)
    except InputError as exc:  # the loader checked a file's; a problem built in code may still be wrong
        raise InputError(f"dynamics: {exc}", "dynamics") from None
    tau = dyn.rnea(traj.q, traj.qd, traj.qdd)
    joint = problem.failure.joint
    k_fail = 0 if t_fail is None else int(np.searchsorted(traj.t, t_fail - 1e-12))
    before = np.array(params.torque_max, dtype=float)
    after = params.limits(joint)
    motors = np.abs(tau)
    motors[k_fail:, joint - 1] = 0.0                 # from the seizure on that column is the brake's load
    peak = motors.max(axis=0) if len(tau) else np.zeros(6)
    finite = np.isfinite(before)
    util = float(np.max(peak[finite] / before[finite])) if np.any(finite) else math.nan
    brake = np.abs(tau[k_fail:, joint - 1])
    brake_peak = float(brake.max()) if len(brake) else 0.0
    lim_b = float(after[joint - 1])
    holding = float(dyn.gravity(traj.q[-1])[joint - 1])
    return TorqueReport(tau, before, after, k_fail, joint, peak, brake_peak, holding, util,
                        brake_peak / lim_b if math.isfinite(lim_b) else math.nan, params.assumed, params.source)


def torque_failures(rep: TorqueReport, t: np.ndarray) -> list[str]:
    """What the torques break: a motor's limit (before the seizure every joint's, after it the healthy
    joints') or the brake's, each named with the joint, the time and by how much."""
    out: list[str] = []
    j = rep.joint - 1
    masks = [(slice(0, rep.k_fail), list(range(6)), rep.limits_before, "motor"),
             (slice(rep.k_fail, len(t)), [k for k in range(6) if k != j], rep.limits_before, "motor"),
             (slice(rep.k_fail, len(t)), [j], rep.limits_after, "brake")]
    for rows, cols, lim, what in masks:
        x = np.abs(rep.tau[rows][:, cols])
        if x.size == 0:
            continue
        r = x / lim[cols]
        k, c = np.unravel_index(int(np.argmax(r)), r.shape)
        if r[k, c] > 1 + TORQUE_REL:
            n = cols[c] + 1
            tt = float(t[rows][k])
            out.append(f"joint {n}'s {what} torque reaches {x[k, c]:.6g} N·m at t = {tt:.3f} s, above its limit "
                       f"{lim[cols[c]]:.6g} N·m (x{r[k, c]:.4f}{', assumed inertias' if rep.assumed else ''})")
    return out
