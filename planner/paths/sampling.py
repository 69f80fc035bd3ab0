"""Collision-free joint-space paths for the five free joints of a locked 6R arm (OMPL's RRTConnect).

:func:`plan_free` plans in the 5-D box of the free joints' limits with a caller's validity
function ``is_valid(q (6,)) -> bool`` (the locked joint inserted), simplifies the path with OMPL's
``PathSimplifier.simplify`` (vertex reduction, shortcutting, B-spline smoothing) in the time left,
then checks it once more with ``is_valid`` itself and returns waypoints at most ``max_step`` apart.

Resolution: OMPL checks a motion a → b of joint-space (Euclidean) length d at a + (b − a)·j/n,
j = 1..n, n = ceil(d / L), L = fraction · (the space's maximum extent, the diagonal of the free
joints' box). :func:`plan_free` sets fraction = r / extent, r = min(``resolution``, ``max_step``),
so L = r rad: every motion is checked at configurations no further apart than r rad in Euclidean
norm, hence in any joint. The final re-check calls ``is_valid`` again on these configurations of
every edge of the final path (n recomputed from r too, the larger count kept); the waypoints are
some of them. So every configuration on the returned path lies within r / 2 rad (Euclidean) of one
that ``is_valid`` accepted: a path may cut an obstacle's corner (or cross a sliver) by up to that
much. For a strict guarantee, grow the obstacles by r / 2 in ``is_valid``.

OMPL's state is global: its RNG seed (set from ``seed`` at each call, so the same inputs give the
same path) and its log level (set to errors only for the call, restored after). Not thread-safe.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from robot.core.checks import check_array, check_joint_number, check_scalar, echo
from robot.core.errors import InputError

#: How messages name the options (:func:`plan_free`'s ``names`` replaces any of them, e.g. with a problem file's keys).
OPTION_NAMES = {"resolution": "options.resolution", "max_checks": "options.max_checks", "time_limit": "options.time_limit"}

#: The largest seed OMPL's RNG takes here (its seed is a uint_fast32_t; 0 means "no seed").
SEED_MAX = 2**32 - 1


@dataclass(frozen=True)
class FreePathOptions:
    """``time_limit`` [s]: budget of RRTConnect and the simplification together; ``resolution`` [rad]:
    every motion is checked at configurations no further apart than this (and than ``max_step``),
    Euclidean over the free joints, so in any joint (see the module docstring); ``simplify``: run OMPL's PathSimplifier in the time left;
    ``seed`` (1..2³²−1): OMPL's RNG seed; ``max_step`` [rad]: consecutive returned waypoints differ
    by at most this in every joint; ``max_checks``: RRTConnect makes at most this many validity
    checks (a hard cap: the checker refuses any beyond it, as OMPL polls its stop only between
    motions), and the simplification stops after about as many more (polled between its steps;
    a refused check there would read as an invalid path) — the budget that makes a run reproducible
    (the same inputs and seed give the same path, whatever the machine's load); ``time_limit`` is
    only a cap on top (a machine too slow to spend the checks in time gives a load-dependent result)."""

    time_limit: float = 5.0
    resolution: float = 0.01
    simplify: bool = True
    seed: int = 1
    max_step: float = 0.05
    max_checks: int = 20_000

    def __post_init__(self) -> None:
        for name in ("time_limit", "resolution", "max_step"):
            object.__setattr__(self, name, check_scalar(getattr(self, name), f"options.{name}", positive=True))
        m = self.max_checks
        if isinstance(m, (bool, np.bool_)) or not isinstance(m, (int, np.integer)) or not 1 <= int(m) <= 10**8:
            raise InputError(f"options.max_checks: expected an integer 1..1e8, got {echo(m)}")
        if not isinstance(self.simplify, (bool, np.bool_)):
            raise InputError(f"options.simplify: expected True or False, got {echo(self.simplify)}")
        s = self.seed
        if isinstance(s, (bool, np.bool_)) or not isinstance(s, (int, np.integer)) or not 1 <= int(s) <= SEED_MAX:
            raise InputError(f"options.seed: expected an integer 1..{SEED_MAX}, got {echo(s)}")


@dataclass(frozen=True, eq=False)
class FreePath:
    """Outcome of :func:`plan_free`. ``waypoints (M, 6)`` [rad]: first row ``q_start``, last row
    ``q_goal`` exactly, the locked joint's column constant (bit-exact), consecutive rows at most
    ``max_step`` apart in every joint; ``(0, 6)`` on failure (one row when start = goal).
    ``length`` [rad]: Euclidean length over the free joints; ``planning_time`` [s]: the whole call;
    ``checks``: calls of ``is_valid`` (on the start and goal, RRTConnect's, the simplification's and
    the final re-check's)."""

    success: bool
    reason: str
    waypoints: np.ndarray
    length: float
    planning_time: float
    checks: int


class _Checker:
    """``is_valid`` on a 5-vector of free joints: counts calls and keeps the first exception (OMPL
    is then told to stop and the exception is raised after it returns, never thrown through C++)."""

    def __init__(self, is_valid: Callable[[np.ndarray], bool], q_fixed: np.ndarray, free: np.ndarray) -> None:
        self.is_valid, self.q_fixed, self.free = is_valid, q_fixed, free
        self.calls = 0
        self.limit: int | None = None  # calls refused (False, is_valid not called) once this many were made
        self.error: BaseException | None = None

    def __call__(self, x: Any) -> bool:
        if self.error is not None or (self.limit is not None and self.calls >= self.limit):
            return False
        q = self.q_fixed.copy()
        q[self.free] = x
        self.calls += 1
        try:
            r = self.is_valid(q)
            if not isinstance(r, (bool, np.bool_)):
                raise InputError(f"is_valid: expected it to return a bool, got {type(r).__name__} {echo(r)}")
            return bool(r)
        except Exception as exc:  # raised again by plan_free once OMPL has returned
            self.error = exc
            return False

    def state(self, s: Any) -> bool:
        return self(s[0:5])

    def reraise(self) -> None:
        """Raise the kept exception (called where no OMPL object is a local, so none outlives the call)."""
        err, self.error = self.error, None
        if err is not None:
            raise err


def edge_points(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """The ``n`` configurations ``(n, len(a))`` OMPL checks on the motion a → b: a + (b − a)·j/n,
    j = 1..n, the last one b exactly."""
    p = a + (b - a) * (np.arange(1, n + 1) / n)[:, None]
    p[-1] = b
    return p


def _recheck(chk: _Checker, v: np.ndarray, counts: list[int], step: float, max_step: float) -> tuple[np.ndarray, str]:
    """Check every edge of the path ``v (K, 5)`` at the configurations OMPL checked (``counts[i]``
    segments on edge i, at least ceil(length / step)): the waypoints ``(M, 5)``, some of those, at most
    ``max_step`` apart in every joint, and "" — or a reason."""
    out = [v[:1]]
    for i, (a, b) in enumerate(zip(v[:-1], v[1:])):
        big = float(np.abs(b - a).max())
        if big == 0.0:
            continue
        n = max(int(counts[i]), int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        pts = edge_points(a, b, n)
        for p in pts:
            ok = chk(p)
            if not ok:
                return v[:0], (f"the final re-check found an invalid configuration on edge {i + 1} of {len(v) - 1}: "
                               f"free joints {np.array2string(p, precision=4)} rad")
        stride = max(1, int(max_step * n / big))
        out.append(pts[np.r_[np.arange(stride, n, stride), n] - 1])
    return np.vstack(out), ""


def _check_inputs(q_start: Any, q_goal: Any, locked_joint: Any, q_min: Any, q_max: Any, is_valid: Any,
                  options: Any) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, np.ndarray]:
    q0, qf = (check_array(q, name, (6,), allow_batch=False) for q, name in ((q_start, "q_start"), (q_goal, "q_goal")))
    lo, hi = (check_array(q, name, (6,), allow_batch=False) for q, name in ((q_min, "q_min"), (q_max, "q_max")))
    j = check_joint_number(locked_joint, "locked_joint") - 1
    if not callable(is_valid):
        raise InputError(f"is_valid: expected a callable q (6,) -> bool, got {type(is_valid).__name__}")
    if not isinstance(options, FreePathOptions):
        raise InputError(f"options: expected a FreePathOptions, got {type(options).__name__}")
    if np.any(lo >= hi):
        i = int(np.argmax(lo >= hi))
        raise InputError(f"q_max: joint {i + 1} has q_max {hi[i]:.6g} <= q_min {lo[i]:.6g} rad (expected q_max > q_min)")
    for q, name in ((q0, "q_start"), (qf, "q_goal")):
        out = (q < lo) | (q > hi)
        if out.any():
            i = int(np.argmax(out))
            raise InputError(f"{name}: joint {i + 1} is {q[i]:.6g} rad, outside its limits [{lo[i]:.6g}, {hi[i]:.6g}] rad")
    if q0[j] != qf[j]:
        raise InputError(f"q_goal: the locked joint {j + 1} is {float(qf[j])!r} rad, q_start has {float(q0[j])!r} (expected equal values)")
    return q0, qf, j, lo, hi


def _no_path(o: FreePathOptions, names: Mapping[str, str], made: int, ends: int, spent: bool, edge: tuple[float, int],
             gap: str) -> str:
    """Why RRTConnect found no path: the budget (``made`` checks of it, all when ``spent``, after
    ``ends`` on the start and goal) or the time limit, and a hint; the resolution's when one edge of
    RRTConnect's range (``edge``: its length [rad], the checks it needs) needs more than the budget."""
    n = {**OPTION_NAMES, **names}
    deg = n["resolution"].endswith("_deg")
    res = f"{n['resolution']} = " + (f"{math.degrees(o.resolution):.4g}°" if deg else f"{o.resolution:.4g} rad")
    after = f", after {ends} on the start and goal" if ends else ""
    if spent:
        head = f"RRTConnect found no path within its budget of {o.max_checks} validity checks (all {made} spent{after}{gap})"
    else:
        head = (f"RRTConnect found no path within {n['time_limit']} = {o.time_limit:g} s ({made} of its {o.max_checks} "
                f"validity checks spent{after}{gap})")
    if spent and edge[1] > o.max_checks:
        return (f"{head}: the resolution stopped it: one RRTConnect edge ({edge[0]:.3g} rad long) needs {edge[1]} checks at "
                f"{res}, more than {n['max_checks']} = {o.max_checks} allows (coarsen {n['resolution']} or raise {n['max_checks']})")
    more = f"more than {n['max_checks']} = {o.max_checks} checks" if spent else f"more than {n['time_limit']} = {o.time_limit:g} s"
    return f"{head}: the goal may be unreachable from the start, or need {more}"


def _plan(chk: _Checker, x0: np.ndarray, xf: np.ndarray, lo: np.ndarray, hi: np.ndarray, o: FreePathOptions,
          deadline: float, names: Mapping[str, str]) -> tuple[np.ndarray | None, list[int], str]:
    """RRTConnect (+ simplification) in OMPL: the path's vertices ``(K, 5)`` or None, the number of
    segments OMPL checks on each edge, and what happened."""
    space = ob.RealVectorStateSpace(5)
    bounds = ob.RealVectorBounds(5)
    bounds.low, bounds.high = lo.tolist(), hi.tolist()
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(chk.state)
    # OMPL's resolution is a fraction of the maximum extent; any fraction <= r / extent honours r (the
    # factor keeps rounding from making the segment an ulp longer than r; OMPL wants a fraction < 1).
    r = min(o.resolution, o.max_step)
    si.setStateValidityCheckingResolution(min(r / space.getMaximumExtent() * (1 - 1e-12), 0.5))
    si.setup()
    start, goal = si.allocState(), si.allocState()
    start[0:5], goal[0:5] = x0.tolist(), xf.tolist()
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal)
    planner = og.RRTConnect(si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    before = chk.calls
    budget = chk.limit = before + o.max_checks  # a hard cap: OMPL polls ``stop`` only between its motions
    stop = ob.PlannerTerminationCondition(lambda: chk.error is not None or chk.calls >= budget or time.perf_counter() >= deadline)
    planner.solve(stop)
    chk.limit = None
    if chk.error is not None:
        return None, [], "is_valid raised"
    if not pdef.hasExactSolution():
        edge = math.ceil(planner.getRange() / space.getLongestValidSegmentLength())
        gap = f"; its nearest approach to the goal was {pdef.getSolutionDifference():.3g} rad" if pdef.hasApproximateSolution() else ""
        return None, [], _no_path(o, names, chk.calls - before, before, chk.calls >= budget, (planner.getRange(), edge), gap)
    path = pdef.getSolutionPath()
    found = path.getStateCount()
    note = f"RRTConnect found a path of {found} states"
    if o.simplify and time.perf_counter() >= deadline:  # the cap, not the budget: say so
        note += " (no time left to simplify it)"
    elif o.simplify:
        more = chk.calls + o.max_checks
        stop = ob.PlannerTerminationCondition(lambda: chk.error is not None or chk.calls >= more or time.perf_counter() >= deadline)
        ok = og.PathSimplifier(si).simplify(path, stop, False)
        if chk.error is not None:
            return None, [], "is_valid raised"
        note += f", simplified to {path.getStateCount()}" + ("" if ok else " (OMPL doubts the simplified path's validity)")
    states = path.getStates()
    counts = [space.validSegmentCount(a, b) for a, b in zip(states[:-1], states[1:])]
    return np.array([s[0:5] for s in states]), counts, note


def plan_free(q_start: Any, q_goal: Any, locked_joint: int, q_min: Any, q_max: Any, is_valid: Callable[[np.ndarray], bool],
              options: FreePathOptions = FreePathOptions(), names: Mapping[str, str] | None = None) -> FreePath:
    """A collision-free joint-space path from ``q_start (6,)`` to ``q_goal (6,)`` [rad] moving the five
    free joints within ``q_min (6,)``..``q_max (6,)`` [rad], joint ``locked_joint`` (1..6) held at its
    value in both. ``is_valid(q (6,))`` says whether a configuration is allowed (collision-free).

    The planner (RRTConnect, see the module docstring for the resolution) and the simplification get
    ``options.time_limit`` together; the path is then re-checked with ``is_valid`` and returned as
    waypoints ``options.max_step`` apart. Infeasible cases (invalid start or goal, no path in time, a
    failed re-check) give ``success = False`` with a reason; misuse raises
    :class:`~robot.errors.InputError`; an exception from ``is_valid`` is raised as it is. ``names``:
    how messages call the options (:data:`OPTION_NAMES`' keys), e.g. a problem file's keys."""
    t0 = time.perf_counter()
    q0, qf, j, lo, hi = _check_inputs(q_start, q_goal, locked_joint, q_min, q_max, is_valid, options)
    free = np.delete(np.arange(6), j)
    q_fixed = q0.copy()
    chk = _Checker(is_valid, q_fixed, free)

    def fail(reason: str) -> FreePath:
        return FreePath(False, reason, np.zeros((0, 6)), 0.0, time.perf_counter() - t0, chk.calls)

    for x, what in ((q0, "start"), (qf, "goal")):
        ok = chk(x[free])
        chk.reraise()
        if not ok:
            return fail(f"the {what} configuration is invalid (is_valid(q_{what}) returned False: in collision or otherwise refused)")
    if np.array_equal(q0[free], qf[free]):
        return FreePath(True, "the start is the goal: a one-waypoint path", q0[None].copy(), 0.0, time.perf_counter() - t0, chk.calls)
    level = ou.getLogLevel()
    try:
        ou.setLogLevel(ou.LOG_NONE)  # reseeding after the first RNG was made logs an error, harmlessly
        ou.RNG.setSeed(int(options.seed))
        ou.setLogLevel(ou.LOG_ERROR)
        vertices, counts, note = _plan(chk, q0[free], qf[free], lo[free], hi[free], options, t0 + options.time_limit, names or {})
    finally:
        ou.setLogLevel(level)
    chk.reraise()
    if vertices is None:
        return fail(note)
    vertices[0], vertices[-1] = q0[free], qf[free]  # OMPL copies them; make sure of it
    n_planner = chk.calls
    x, why = _recheck(chk, vertices, counts, min(options.resolution, options.max_step), options.max_step)
    chk.reraise()
    if why:
        return fail(f"{note}, but {why}")
    waypoints = np.empty((len(x), 6))
    waypoints[:, free] = x  # x[0] and x[-1] are q_start's and q_goal's free joints exactly
    waypoints[:, j] = q0[j]
    length = float(np.linalg.norm(np.diff(x, axis=0), axis=1).sum())
    dt = time.perf_counter() - t0
    return FreePath(True, f"{note}: {len(x)} waypoints, {length:.4g} rad, {dt:.3g} s, {n_planner} planner checks + "
                    f"{chk.calls - n_planner} re-checks", waypoints, length, dt, chk.calls)
