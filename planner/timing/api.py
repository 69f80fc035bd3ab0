"""The entry point: :func:`time_parameterize` validates its arguments and runs the driver."""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np

from planner.core.trajectory import DEFAULT_PERIOD
from robot.core.checks import check_array, check_joint_number, check_scalar
from robot.core.errors import InputError

from .core import Setup
from .driver import TimingPlanner
from .options import TimingOptions, TimingResult, TimingStatus
from .path import JointPath
from .torque import (
    NO_LIMIT,
    TorqueLimits,
    friction_bound,
    friction_speed_caps,
    rest_torque_error,
    static_peak,
)


def time_parameterize(
    waypoints: Any, v_max: Any, a_max: Any, j_max: Any, *, period: float = DEFAULT_PERIOD,
    locked_joint: int | None = None, start_speed: float = 0.0, options: TimingOptions | None = None,
    torque: TorqueLimits | None = None,
) -> TimingResult:
    """Time the joint path through ``waypoints (N, 6)`` [rad] under per-joint ``v_max, a_max, j_max
    (6,)`` (rad/s, rad/s², rad/s³), sampled every ``period`` [s]; see :mod:`planner.timing` for the
    scheme and what it guarantees. ``locked_joint`` (1..6) must have a constant column and stays
    bit-exact. ``start_speed`` [rad/s] is ṡ at t = 0 along the chord-length parameter (the joint
    velocity is then ``p'(0)·start_speed``; the start acceleration along the path is 0).
    ``torque``: joint torque limits (:class:`TorqueLimits`, the locked joint's its brake's), kept
    at every sample beside the rate limits (:mod:`.torque`): the motion is timed without them first
    and kept when its torques, recomputed at every sample, hold (then its lower bounds are the
    kinematic ones); else timed again with TOPP-RA's torque constraint and the check's torques.
    Infeasible is a result (``success=False``); misuse raises :class:`InputError` naming the argument."""
    wall0 = time.perf_counter()
    W = check_array(waypoints, "waypoints", (6,))
    if W.ndim != 2:
        raise InputError(f"waypoints: expected shape (N, 6), got {W.shape}")
    if len(W) < 2:
        raise InputError(f"waypoints: expected at least 2 waypoints, got {len(W)}")
    lims = []
    for name, x in (("v_max", v_max), ("a_max", a_max), ("j_max", j_max)):
        arr = check_array(x, name, (6,), allow_batch=False)
        if np.any(arr <= 0):
            raise InputError(f"{name}: every limit must be > 0, got {arr.tolist()}")
        lims.append(arr)
    h = check_scalar(period, "period", positive=True)
    v0 = check_scalar(start_speed, "start_speed")
    if v0 < 0:
        raise InputError(f"start_speed: expected a path speed >= 0 rad/s, got {v0}")
    if locked_joint is not None:
        locked_joint = check_joint_number(locked_joint, "locked_joint")
        col = W[:, locked_joint - 1]
        if np.any(col != col[0]):
            k = int(np.argmax(col != col[0]))
            raise InputError(f"waypoints: column of locked_joint {locked_joint} must be constant, waypoint {k} has "
                             f"{col[k]!r} != {col[0]!r}")
    opts = TimingOptions() if options is None else options
    if not isinstance(opts, TimingOptions):
        raise InputError(f"options: expected a TimingOptions, got {type(opts).__name__}")
    path = JointPath(W, locked_joint)
    free = list(path.free)
    n_grid = opts.gridpoints or int(min(150, max(50, len(path.knots))))
    if torque is not None and not isinstance(torque, TorqueLimits):
        raise InputError(f"torque: expected a TorqueLimits, got {type(torque).__name__}", "torque")
    rows = None
    if torque is not None:     # TOPP-RA sees the limits less the most friction can take at the joints' top speeds
        v_top = np.where(np.arange(6) == (locked_joint or 0) - 1, 0.0, lims[0])
        moving = np.ptp(W, axis=0) > 0
        caps, stuck = friction_speed_caps(torque, v_top, moving, static_peak(torque, path))
        why = stuck or rest_torque_error(torque, path, v0)
        if why:
            return TimingResult(False, TimingStatus.INFEASIBLE_START, why, None, path=path,
                                wall_time=time.perf_counter() - wall0)
        lims[0] = np.where(np.arange(6) == (locked_joint or 0) - 1, lims[0], np.minimum(lims[0], caps))
        v_fric = np.where(moving, caps, 0.0)      # a joint that stays put feels no friction
        rows = np.where(np.isfinite(torque.limits), torque.limits - friction_bound(torque, v_fric), NO_LIMIT)
    st = Setup(path, lims[0][free], lims[1][free], lims[2][free], h, v0, opts, n_grid, torque, rows)
    if torque is None:
        return TimingPlanner(st, wall0).run()
    first = TimingPlanner(replace(st, torque=None, torque_rows=None), wall0).run()  # the usual case: they do not bind
    if first.success and first.trajectory is not None:
        tr = first.trajectory
        lim = np.where(np.isfinite(torque.limits), torque.limits, np.inf)
        util = float(np.max(np.abs(torque.torques(tr.q, tr.qd, tr.qdd)) / lim))
        if util <= 1.0 + opts.limit_tol:
            return replace(first, torque_utilization=util, wall_time=time.perf_counter() - wall0)
    return TimingPlanner(st, wall0).run()
