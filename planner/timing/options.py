"""The knobs and the outcome of :func:`planner.timing.time_parameterize`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from planner.core.status import Stage
from planner.core.trajectory import MAX_SAMPLES, JointTrajectory  # the one sample cap, also on the nominal motion and the stop
from robot.core.checks import check_scalar
from robot.core.errors import InputError

from .path import JointPath

#: The candidate schemes, in their default order.
SCHEMES = ("lp", "ruckig", "filtered")


@dataclass(frozen=True)
class TimingOptions:
    """Knobs of :func:`time_parameterize`.

    ``gridpoints``: TOPP-RA stages (uniform in s; 0 = automatic: one per waypoint, 50..150).
    ``schemes``: candidates in order, any of ``"lp"``, ``"ruckig"``, ``"filtered"`` (the last runs
    only when nothing before it passed). ``limit_tol``: relative slack accepted at the check.
    ``margin``: relative margin the LP keeps from every limit. ``lp_spacing`` [s]: the LP's time
    step, also its averaging window τ (10 ms; the duration grows by about one). ``lp_smoothing``:
    the second averaging window of the LP's profile as a fraction of τ, in [0, 1] (0.5; 0: one
    average only, and the jerk jumps between 0 and the limit at every ramp where the LP's
    intervals last longer than τ). ``lp_uniform_knots``: move the LP's reference onto uniform knots
    before averaging (True: no jerk chatter where its intervals last longer than τ; False: the plain
    average). ``lp_max_intervals``: cap on the LP's size.
    ``lp_coupling_fold``: where the jerk coupling term is below this fraction of the limit, it is
    folded conservatively into one row. ``max_refinements``: TOPP-RA or LP
    re-solves allowed per scheme. ``time_scaling``: allow the uniform time-scaling fix (never with a
    start speed, which it would change). ``solver_wrapper``: TOPP-RA's LP solver. ``max_samples``:
the most samples a result may have, at most :data:`MAX_SAMPLES` (lower it to fail sooner).

    Resolution (the samples must show the motion; see :mod:`planner.timing` for why these numbers):
    ``min_motion_periods``: the motion lasts at least this many periods (50). ``min_ramp_periods``:
    ``max|s̈| / max|s⃛|``, the time a ramp at the peak jerk takes to build the peak acceleration,
    is at least this many periods (4). ``max_velocity_inconsistency``: the most the trapezoid rule
    may miss on the samples, ``|Δq/h − (q̇_k + q̇_{k+1})/2|``, relative to the trajectory's own
    peak |q̇| (1 %); ``max_acceleration_inconsistency``: the same for q̇ against q̈ (5 %). A candidate
    that misses any of them is stretched (from rest: ``s(t/k)``; with a start speed: re-solved
    with longer ramps)."""

    gridpoints: int = 0
    schemes: tuple[str, ...] = SCHEMES
    limit_tol: float = 1e-9
    margin: float = 2e-3
    lp_spacing: float = 0.01
    lp_max_intervals: int = 150
    lp_coupling_fold: float = 0.2
    lp_smoothing: float = 0.5
    lp_uniform_knots: bool = True
    max_refinements: int = 3
    time_scaling: bool = True
    solver_wrapper: str = "seidel"
    max_samples: int = MAX_SAMPLES
    min_motion_periods: int = 50
    min_ramp_periods: float = 4.0
    max_velocity_inconsistency: float = 0.01
    max_acceleration_inconsistency: float = 0.05

    def __post_init__(self) -> None:
        for name, low in (("gridpoints", 0), ("lp_max_intervals", 8), ("max_refinements", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low or (name == "gridpoints" and v == 1):
                raise InputError(f"options.{name}: expected an integer >= {max(low, 2) if name == 'gridpoints' else low}"
                                 f"{' (or 0: automatic)' if name == 'gridpoints' else ''}, got {v!r}")
        if not self.schemes or isinstance(self.schemes, str) or any(s not in SCHEMES for s in self.schemes):
            raise InputError(f"options.schemes: expected a non-empty tuple drawn from {SCHEMES}, got {self.schemes!r}")
        for name in ("limit_tol", "margin", "lp_coupling_fold"):
            v = check_scalar(getattr(self, name), f"options.{name}")
            if not 0 <= v < 0.5:
                raise InputError(f"options.{name}: expected a number in [0, 0.5), got {v}")
        check_scalar(self.lp_spacing, "options.lp_spacing", positive=True)
        if not 0 <= check_scalar(self.lp_smoothing, "options.lp_smoothing") <= 1:
            raise InputError(f"options.lp_smoothing: expected a fraction of the window in [0, 1], got {self.lp_smoothing}")
        for name in ("min_motion_periods", "min_ramp_periods"):
            v = check_scalar(getattr(self, name), f"options.{name}")
            if not 0 <= v <= 10_000 or isinstance(getattr(self, name), bool):
                raise InputError(f"options.{name}: expected a number of periods in [0, 10000], got {v}")
        for name in ("max_velocity_inconsistency", "max_acceleration_inconsistency"):
            v = check_scalar(getattr(self, name), f"options.{name}")
            if not 1e-6 <= v <= 0.5:
                raise InputError(f"options.{name}: expected a fraction in [1e-6, 0.5], got {v}")
        v = self.max_samples
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 2 <= v <= MAX_SAMPLES:
            raise InputError(f"options.max_samples: expected an integer in [2, {MAX_SAMPLES}], got {v!r}")


class TimingStatus(StrEnum):
    """How :func:`time_parameterize` ended (compares equal to its string value)."""

    OK = "ok"
    ZERO_LENGTH = "zero_length"
    TOPPRA_FAILED = "toppra_failed"
    INFEASIBLE_START = "infeasible_start"
    TOO_LONG = "too_long"
    NOT_CONVERGED = "not_converged"


@dataclass(frozen=True, eq=False)
class TimingResult:
    """Outcome of :func:`time_parameterize`.

    ``status``: ``"ok"``, ``"zero_length"``, ``"toppra_failed"``, ``"infeasible_start"``,
    ``"too_long"`` (more than ``options.max_samples`` samples, at most :data:`MAX_SAMPLES`) or ``"not_converged"``; ``reason`` says
    it in words. ``trajectory`` (None on failure) is sampled at the period. Durations in s:
    ``duration`` (ours, = ``trajectory.t[-1]``), the lower bounds ``toppra_duration`` and
    ``ruckig_p2p_duration``, ``lower_bound`` = their max, ``ratio`` = duration / lower_bound.
    ``max_path_deviation`` [rad]: max joint-space distance of the samples from the spline.
    ``*_utilization``: max |value| / limit over samples and free joints. ``velocity_consistency``:
    max ``|Δq/h − (q̇_k + q̇_{k+1})/2|`` over consecutive samples and joints, relative to the peak
    sampled |q̇|; ``acceleration_consistency``: the same for q̇ against q̈. ``scheme``: the candidate
    returned; ``window`` [s]: its averaging window τ (0 for ``"ruckig"``); ``time_scale``: the
    time scaling's k of ``s(t/k)`` (1 when unused; below 1 when compressed to end a sample
    earlier); ``candidates``: duration [s] of every candidate that passed, by scheme name;
    ``toppra_runs``; ``wall_time`` [s] of the call; ``path`` the spline;
    ``torque_utilization``: max |τ|/limit over the samples and all six joints (the locked one's
    against its brake), NaN without torque limits."""

    success: bool
    status: TimingStatus
    reason: str
    trajectory: JointTrajectory | None
    duration: float = math.nan
    toppra_duration: float = math.nan
    ruckig_p2p_duration: float = math.nan
    lower_bound: float = math.nan
    ratio: float = math.nan
    max_path_deviation: float = math.nan
    velocity_utilization: float = math.nan
    acceleration_utilization: float = math.nan
    jerk_utilization: float = math.nan
    scheme: str = ""
    window: float = 0.0
    time_scale: float = 1.0
    candidates: dict[str, float] = field(default_factory=dict)
    toppra_runs: int = 0
    wall_time: float = 0.0
    path: JointPath | None = None
    velocity_consistency: float = math.nan
    acceleration_consistency: float = math.nan
    torque_utilization: float = math.nan
    stage: Stage = Stage.TIMING

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", TimingStatus(self.status))

    def to_dict(self) -> dict[str, Any]:
        """The figures as plain values (no trajectory, no path); every key is one word."""
        keys = ("success", "status", "reason", "duration", "toppra_duration", "ruckig_p2p_duration", "lower_bound",
                "ratio", "max_path_deviation", "velocity_utilization", "acceleration_utilization",
                "jerk_utilization", "velocity_consistency", "acceleration_consistency", "torque_utilization", "scheme", "window",
                "time_scale", "toppra_runs", "wall_time")
        out = {k: getattr(self, k) for k in keys}
        out["candidates"] = dict(self.candidates)
        return out
