"""Ruckig (community edition, never ``intermediate_positions``): the failure-proof call, the 1-DOF
scheme with constant path limits, and the point-to-point lower bound.

The 1-DOF scheme moves ``s`` from ``(0, v0, 0)`` to ``(L, 0, 0)`` with constant path limits
``V, A, J`` from the exact sups ``Q1, Q2, Q3`` of ``|p'|, |p''|, |p'''|``: ``Q1·V ≤ v``,
``Q1·A + Q2·V² ≤ a``, ``Q1·J + 3·Q2·V·A + Q3·V³ ≤ j`` per joint, so every limit holds at every
instant by construction; it is optimal on straight joint lines."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Trajectory

from planner.core.ruckig_calls import ruckig_calculate

from .core import Candidate, SchemeFailure, Setup, check_profile
from .options import TimingStatus
from .profiles import RuckigProfile

_OK = (Result.Working, Result.Finished)

#: Fractions of the fastest path speed, and of the largest path acceleration there, that the
#: 1-DOF scheme tries (the best of them wins).
_SPEED_FRACTIONS = (1.0, 0.85, 0.7, 0.5, 0.3)
_ACCELERATION_FRACTIONS = (1.0, 0.7, 0.4)


def _min_over_joints(num: np.ndarray, Q1: np.ndarray) -> float:
    """``min_i num_i / Q1_i`` over the joints that move along the path (``Q1 > 0``); inf if none."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.min(np.where(Q1 > 0, num / Q1, np.inf)))


def ruckig_scheme(st: Setup, stretch: float = 1.0) -> Candidate:
    """The 1-DOF candidate: the shortest Ruckig profile over a few constant path limits, none of
    which leaves ``[0, L]`` or brakes first; ``stretch`` k lowers every path acceleration and jerk
    tried by k², k³ (ramps k times longer, for the resolution with a start speed). Raises
    :class:`SchemeFailure` when none is found."""
    Q1, Q2, Q3 = st.path.sup_abs()
    m = 1.0 - st.opts.margin
    v, a, j = st.v * m, st.a * m, st.j * m
    Vtop = _min_over_joints(v, Q1)
    L = st.path.length
    otg, inp, traj = Ruckig(1), InputParameter(1), Trajectory(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [st.v0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [L], [0.0], [0.0]
    best: tuple[float, Any] | None = None
    for fv in _SPEED_FRACTIONS:
        V = Vtop * fv
        if V < st.v0:
            break
        Amax = _min_over_joints(a - Q2 * V * V, Q1)
        if not Amax > 0:
            continue
        for fa in _ACCELERATION_FRACTIONS:
            A = Amax * fa
            J = _min_over_joints(j - 3 * Q2 * V * A - Q3 * V ** 3, Q1)
            if not (J > 0 and math.isfinite(J) and math.isfinite(A)):
                continue
            inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A / stretch ** 2], [J / stretch ** 3]
            if ruckig_calculate(otg, inp, traj) not in _OK:
                continue
            lo, hi = traj.position_extrema[0].min, traj.position_extrema[0].max
            if lo < -1e-12 or hi > L * (1 + 1e-12) + 1e-12 or traj.profiles[0][0].brake.duration > 0:
                continue               # would leave the path interval or brake first
            if best is None or traj.duration < best[0]:
                best = (traj.duration, traj.profiles[0][0])
    if best is None:
        raise SchemeFailure(TimingStatus.NOT_CONVERGED, "no constant path limits admit the start speed")
    prof = RuckigProfile(best[1], L)
    return Candidate("ruckig", prof, check_profile(st, prof))


def p2p_duration(st: Setup) -> tuple[float, str]:
    """Ruckig's synchronized point-to-point duration [s] from our start state to the last waypoint
    at rest, same per-joint limits, free to leave the path: a lower bound. ``(nan, why)`` if Ruckig
    fails."""
    path = st.path
    free = list(path.free)
    n = len(free)
    otg, inp, traj = Ruckig(n), InputParameter(n), Trajectory(n)
    inp.current_position = path.first[free]
    _, p1, p2, _ = path.free_derivatives(np.array([0.0]))
    inp.current_velocity = p1[0] * st.v0                      # our start state exactly:
    inp.current_acceleration = p2[0] * st.v0 ** 2             # s̈(0) = 0, so q̈(0) = p''(0)·ṡ²
    inp.target_position = path.last[free]
    inp.target_velocity = np.zeros(n)
    inp.target_acceleration = np.zeros(n)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = st.v, st.a, st.j
    res = ruckig_calculate(otg, inp, traj)
    if res not in _OK:
        return math.nan, f"Ruckig point-to-point failed: {res}"
    return float(traj.duration), ""
