"""Time parameterization of a joint path: TOPP-RA under velocity and acceleration limits, then a
jerk-limited profile of the path parameter, so the arm stays exactly on the path.

The path
    A cubic spline ``p(s)`` (scipy ``CubicSpline``, not-a-knot) through the free joints'
    waypoints, knots at the cumulative joint-space chord length (design.md §4: uniform knots make
    the cubic overshoot); ``s ∈ [0, L]`` [rad]. The locked joint is not a degree of freedom: its
    output column is the waypoints' value, bit for bit, with derivatives exactly 0.

The scheme: one scalar problem, every output sample is ``q = p(s(t))``
    With ``ṡ, s̈, s⃛`` the derivatives of ``s(t)``: ``q̇ = p'ṡ``, ``q̈ = p's̈ + p''ṡ²`` and
    ``q⃛ = p's⃛ + 3p''ṡs̈ + p'''ṡ³``, so per-joint limits become state-dependent bounds on
    ``ṡ, s̈, s⃛``. TOPP-RA (``toppra``: ``JointVelocityConstraint``, ``JointAccelerationConstraint``,
    ``TOPPRA``, ``ParametrizeConstAccel``) gives the time-optimal profile under v and a; it is the
    upper bound on ṡ for everything below. Candidates, in order (``options.schemes``):

    ``"lp"`` (the usual winner on curved paths)
        One LP (HiGHS) in the squared speeds ``x_i = ṡ²`` at gridpoints ``s_i`` that a jerk-limited
        guess passes every τ = ``options.lp_spacing`` (20 ms; ~100 points for a 2 s motion).
        ``s(t)`` is the moving average over τ of a reference with constant ``s̈ = u_i`` between
        gridpoints, each interval lasting ≥ τ, so every jump of ``u`` becomes exactly one ramp with
        ``s⃛ = Δu/τ``; the average is C², non-decreasing and ends exactly at ``(L, 0, 0)``.
        Rows: ṡ under the velocity limits and under TOPP-RA's profile; the acceleration limits at
        both ends of every interval; the jerk of every ramp, ``|p'|·|Δu|/τ`` (exact sup of |p'|
        over the ramp) plus the coupling ``ṡ(3p''s̈ + p'''ṡ²)`` with ṡ replaced by its TOPP-RA
        bound; every interval ≥ τ (tangents of √x, conservative). Objective: max Σ x_i·Δs_i. All
        limits are shrunk by ``options.margin`` (0.2 %).
    ``"ruckig"`` (optimal on straight joint lines)
        Ruckig (community edition, 1 DOF: ``s`` from ``(0, start_speed, 0)`` to ``(L, 0, 0)``,
        never ``intermediate_positions``) with constant path limits ``V, A, J`` from the exact sups
        of ``|p'|, |p''|, |p'''|``: ``|p'|V ≤ v``, ``|p'|A + |p''|V² ≤ a``,
        ``|p'|J + 3|p''|VA + |p'''|V³ ≤ j`` everywhere on the path.
    ``"filtered"`` (fallback, only when nothing before it passed)
        The TOPP-RA profile itself, moving-averaged with the smallest window that meets the jerk
        limits (for a trapezoid this is exactly the jerk-limited S-curve).

    A candidate that misses a limit by a little is repaired: from rest by uniform time scaling
    ``s(t/k)`` (velocity, acceleration and jerk divided by k, k², k³ exactly); with a start speed
    (which scaling would change) the LP is re-solved with a wider margin. The shortest candidate
    that passes the check is returned.

What is guaranteed (checked on exact analytic values of ``s(t)`` before ``success`` is returned)
    * On the path exactly: every sample is ``q = p(s)`` (``trajectory.s`` holds s);
      ``max_path_deviation`` re-evaluates the spline independently (expect ~1e-16 rad).
    * Every velocity, acceleration and jerk limit, to relative ``options.limit_tol`` (1e-9): at
      every output sample; on both sides of every instant where ``s⃛`` switches; and for every
      difference quotient of consecutive samples (``Δq/h ≤ v``, ``Δq̇/h ≤ a``, ``Δq̈/h ≤ j``).
      Between checked instants ``s⃛`` is constant and the state moves smoothly, so velocity and
      acceleration can pass the checked values only by O(h²); the jerk also steps where ``s``
      crosses a spline knot (``p'''`` is piecewise constant), seen only at the neighbouring
      samples. The LP keeps ``options.margin`` (0.2 %) from every limit besides. For ``"ruckig"``
      the limits hold at every instant by construction (exact sups of the path derivatives).
    * The locked joint is constant bit for bit with zero derivatives.
    * Boundary states: the first sample is the first waypoint with ``q̇ = p'(0)·start_speed``,
      ``q̈ = p''(0)·start_speed²`` (``s̈(0) = 0``); from the end of the motion on, samples are the
      last waypoint exactly, at rest. Samples are uniform, ``t_k = k·period``; the trajectory ends
      at the first sample at or after the end of the motion.
    Not guaranteed: time optimality under jerk limits; ``ratio`` measures it against the bounds.

Lower bounds beside the duration: ``toppra_duration`` (TOPP-RA alone, v and a only: jerk can only
slow it, up to TOPP-RA's discretization) and ``ruckig_p2p_duration`` (Ruckig from the same start
state to the last waypoint at rest, synchronized, same per-joint v/a/j, free to leave the path).

Infeasible is a result (``success = False``, ``status`` and ``reason``), never an exception;
``toppra``'s ``None`` never leaks. Misuse raises :class:`robot.errors.InputError` naming the
argument.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
from scipy.interpolate import CubicSpline

from robot.checks import check_array, check_joint_number, check_scalar
from robot.errors import InputError

from .trajectory import DEFAULT_PERIOD, JointTrajectory

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())

__all__ = ["JointPath", "TimingOptions", "TimingResult", "time_parameterize"]

#: Consecutive waypoints closer than this (joint-space distance, rad) are one waypoint.
SAME_WAYPOINT = 1e-12


# --------------------------------------------------------------------------------------------- API


#: The most samples a trajectory may have (10⁷: 11 hours at 4 ms); a longer motion is a failure.
MAX_SAMPLES = 10_000_000


@dataclass(frozen=True)
class TimingOptions:
    """Knobs of :func:`time_parameterize`.

    ``gridpoints``: TOPP-RA stages (uniform in s; 0 = automatic: one per waypoint, 50..150).
    ``schemes``: candidates in order, any of ``"lp"``, ``"ruckig"``, ``"filtered"`` (the last runs
    only when nothing before it passed). ``limit_tol``: relative slack accepted at the check.
    ``margin``: relative margin the LP keeps from every limit. ``lp_spacing`` [s]: the LP's time
    step, also its averaging window (the duration grows by about one). ``lp_max_intervals``: cap
    on the LP's size. ``lp_coupling_fold``: where the jerk coupling term is below this fraction of
    the limit, it is folded conservatively into one row. ``max_refinements``: TOPP-RA or LP
    re-solves allowed per scheme. ``time_scaling``: allow the uniform time-scaling fix (never with a
    start speed, which it would change)."""

    gridpoints: int = 0
    schemes: tuple[str, ...] = ("lp", "ruckig", "filtered")
    limit_tol: float = 1e-9
    margin: float = 2e-3
    lp_spacing: float = 0.02
    lp_max_intervals: int = 150
    lp_coupling_fold: float = 0.2
    max_refinements: int = 3
    time_scaling: bool = True
    solver_wrapper: str = "seidel"

    def __post_init__(self) -> None:
        for name, low in (("gridpoints", 0), ("lp_max_intervals", 8), ("max_refinements", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low or (name == "gridpoints" and v == 1):
                raise InputError(f"options.{name}: expected an integer >= {max(low, 2) if name == 'gridpoints' else low}"
                                 f"{' (or 0: automatic)' if name == 'gridpoints' else ''}, got {v!r}")
        known = ("lp", "ruckig", "filtered")
        if not self.schemes or isinstance(self.schemes, str) or any(s not in known for s in self.schemes):
            raise InputError(f"options.schemes: expected a non-empty tuple drawn from {known}, got {self.schemes!r}")
        for name in ("limit_tol", "margin", "lp_coupling_fold"):
            v = check_scalar(getattr(self, name), f"options.{name}")
            if not 0 <= v < 0.5:
                raise InputError(f"options.{name}: expected a number in [0, 0.5), got {v}")
        check_scalar(self.lp_spacing, "options.lp_spacing", positive=True)


@dataclass(frozen=True, eq=False)
class TimingResult:
    """Outcome of :func:`time_parameterize`.

    ``status``: ``"ok"``, ``"zero_length"``, ``"toppra_failed"``, ``"infeasible_start"``,
    ``"too_long"`` (more than :data:`MAX_SAMPLES` samples) or ``"not_converged"``; ``reason`` says
    it in words. ``trajectory`` (None on failure) is sampled at the period. Durations in s: ``duration`` (ours, = ``trajectory.t[-1]``), the lower bounds
    ``toppra_duration`` and ``ruckig_p2p_duration``, ``lower_bound`` = their max, ``ratio`` =
    duration / lower_bound. ``max_path_deviation`` [rad]: max joint-space distance of the samples
    from the spline. ``*_utilization``: max |value| / limit over samples and free joints.
    ``scheme``: the candidate returned; ``window`` [s]: its averaging window τ (0 for ``"ruckig"``);
    ``time_scale``: the fallback's k (1 when unused); ``candidates``: duration of every candidate
    that passed; ``toppra_runs``; ``wall_time`` [s] of the call; ``path`` the spline."""

    success: bool
    status: str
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

    def to_dict(self) -> dict[str, Any]:
        keys = ("success", "status", "reason", "duration", "toppra_duration", "ruckig_p2p_duration", "lower_bound",
                "ratio", "max_path_deviation", "velocity_utilization", "acceleration_utilization",
                "jerk_utilization", "scheme", "window", "time_scale", "toppra_runs", "wall_time")
        out = {k: getattr(self, k) for k in keys}
        out["candidates"] = dict(self.candidates)
        return out


class JointPath:
    """The geometric path: a not-a-knot cubic spline of the free joints in the chord-length
    parameter ``s ∈ [0, length]`` [rad], the locked joint held. ``path(s, order)`` gives the full
    ``(..., 6)`` joint vector (order 0) or its s-derivative (orders 1..3; the locked column 0)."""

    def __init__(self, waypoints: np.ndarray, locked_joint: int | None = None) -> None:
        W = np.asarray(waypoints, dtype=np.float64)
        self.locked_joint = locked_joint
        self.free = tuple(i for i in range(6) if locked_joint is None or i != locked_joint - 1)
        self.locked_angle = None if locked_joint is None else float(W[0, locked_joint - 1])
        Wf = W[:, list(self.free)]
        keep = np.concatenate([[True], np.linalg.norm(np.diff(Wf, axis=0), axis=1) > SAME_WAYPOINT])
        self.first = W[0].copy()
        self.last = W[-1].copy()
        self.waypoints = W[keep]
        self.knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(Wf[keep], axis=0), axis=1))])
        self.length = float(self.knots[-1])
        self._spline: CubicSpline | None = None
        if len(self.knots) >= 2:
            self._spline = CubicSpline(self.knots, Wf[keep], bc_type="not-a-knot")
            self._c = np.ascontiguousarray(self._spline.c)      # (4, pieces, nf), highest power first

    @property
    def dof(self) -> int:
        return len(self.free)

    def free_derivatives(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """``(p, p', p'', p''')`` of the free joints at ``s (K,)``, each ``(K, nf)`` (right-continuous)."""
        s = np.asarray(s, dtype=np.float64)
        i = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.knots) - 2)
        d = (s - self.knots[i])[:, None]
        c3, c2, c1, c0 = self._c[0, i], self._c[1, i], self._c[2, i], self._c[3, i]
        p = ((c3 * d + c2) * d + c1) * d + c0
        p1 = (3.0 * c3 * d + 2.0 * c2) * d + c1
        p2 = 6.0 * c3 * d + 2.0 * c2
        p3 = 6.0 * c3
        return p, p1, p2, p3

    def __call__(self, s: Any, order: int = 0) -> np.ndarray:
        s_arr = np.asarray(s, dtype=np.float64)
        flat = s_arr.reshape(-1)
        out = np.zeros((flat.size, 6))
        if order == 0:
            out[:] = self.first
        if self._spline is not None:
            out[:, list(self.free)] = self.free_derivatives(flat)[order]
        return out.reshape(s_arr.shape + (6,))

    def sup_abs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact ``max_s |p'|, |p''|, |p'''|`` per free joint over the whole spline."""
        c3, c2, c1 = self._c[0], self._c[1], self._c[2]
        h = np.diff(self.knots)[:, None]
        d1 = lambda x: (3 * c3 * x + 2 * c2) * x + c1
        cand = [np.abs(c1), np.abs(d1(h))]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(c3 != 0, -c2 / (3 * c3), 0.0)      # vertex of the quadratic p'
        inside = (x > 0) & (x < h)
        cand.append(np.where(inside, np.abs(d1(np.clip(x, 0, h))), 0.0))
        Q1 = np.max(np.maximum.reduce(cand), axis=0)
        Q2 = np.max(np.maximum(np.abs(2 * c2), np.abs(6 * c3 * h + 2 * c2)), axis=0)
        Q3 = np.max(np.abs(6 * c3), axis=0)
        return Q1, Q2, Q3

    def sup_abs_on(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact ``max |p'|, |p''|, |p'''|`` per free joint on each window ``[lo_k, hi_k]``, ``(M, nf)`` each."""
        lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
        x = self.knots
        last = len(x) - 2
        k0 = np.clip(np.searchsorted(x, lo, side="right") - 1, 0, last)
        k1 = np.clip(np.searchsorted(x, hi, side="left") - 1, k0, last)
        nf = self._c.shape[2]
        Q1, Q2, Q3 = (np.zeros((len(lo), nf)) for _ in range(3))
        for m in range(int(np.max(k1 - k0)) + 1 if len(lo) else 0):
            k = np.minimum(k0 + m, k1)
            a = (np.maximum(lo, x[k]) - x[k])[:, None]
            b = np.maximum(a, (np.minimum(hi, x[k + 1]) - x[k])[:, None])
            c3, c2, c1 = self._c[0, k], self._c[1, k], self._c[2, k]
            with np.errstate(divide="ignore", invalid="ignore"):
                y = np.clip(np.where(c3 != 0, -c2 / (3 * c3), a), a, b)      # vertex of the quadratic p'
            for z in (a, b, y):
                Q1 = np.maximum(Q1, np.abs((3 * c3 * z + 2 * c2) * z + c1))
            Q2 = np.maximum(Q2, np.maximum(np.abs(6 * c3 * a + 2 * c2), np.abs(6 * c3 * b + 2 * c2)))
            Q3 = np.maximum(Q3, np.abs(6 * c3))
        return Q1, Q2, Q3


def time_parameterize(
    waypoints: Any, v_max: Any, a_max: Any, j_max: Any, *, period: float = DEFAULT_PERIOD,
    locked_joint: int | None = None, start_speed: float = 0.0, options: TimingOptions | None = None,
) -> TimingResult:
    """Time the joint path through ``waypoints (N, 6)`` [rad] under per-joint ``v_max, a_max, j_max
    (6,)`` (rad/s, rad/s², rad/s³), sampled every ``period`` [s]; see the module docstring for the
    scheme and what it guarantees. ``locked_joint`` (1..6) must have a constant column and stays
    bit-exact. ``start_speed`` [rad/s] is ṡ at t = 0 along the chord-length parameter (the joint
    velocity is then ``p'(0)·start_speed``; the start acceleration along the path is 0)."""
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
    return _Planner(path, lims, h, v0, opts, wall0).run()


# ------------------------------------------------------------------------------------ the profiles


class _Profile(Protocol):
    end: float

    def eval(self, t: np.ndarray, side: Literal["left", "right"] = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...

    def events(self) -> np.ndarray: ...


@dataclass
class _Reference:
    """A reference ``s_r(t)`` (TOPP-RA's or the LP's): knots ``t, s, v`` and the constant ``u = s̈``
    on each interval."""

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    u: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1])


class _Filtered:
    """Moving average (window τ) of the reference, with a constant-speed prefix before t = 0
    (``s_r = s_0 + v0·t``, ``s_0 = v0·τ/2``) and rest at L after its end."""

    def __init__(self, ref: _Reference, tau: float, v0: float, length: float) -> None:
        self.tau, self.length = tau, length
        self.T0 = np.concatenate([[-tau], ref.t])
        self.S0 = np.concatenate([[ref.s[0] - v0 * tau], ref.s])
        self.V0 = np.concatenate([[v0], ref.v])
        self.U = np.concatenate([[0.0], ref.u, [0.0]])
        dt = np.diff(self.T0)
        S, V, U = self.S0[:-1], self.V0[:-1], self.U[:-1]
        self.P0 = np.concatenate([[0.0], np.cumsum(S * dt + V * dt ** 2 / 2 + U * dt ** 3 / 6)])
        self.end = float(ref.t[-1] + tau)

    def _ref(self, x: np.ndarray, side: Literal["left", "right"]) -> tuple[np.ndarray, ...]:
        i = np.clip(np.searchsorted(self.T0, x, side=side) - 1, 0, len(self.T0) - 1)
        d = x - self.T0[i]
        S, V, U = self.S0[i], self.V0[i], self.U[i]
        return self.P0[i] + (S + (V / 2 + U / 6 * d) * d) * d, S + (V + U / 2 * d) * d, V + U * d, U

    def eval(self, t: np.ndarray, side: Literal["left", "right"] = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=np.float64)
        a, b = self._ref(t, side), self._ref(t - self.tau, side)
        k = 1.0 / self.tau
        s = np.clip((a[0] - b[0]) * k, 0.0, self.length)
        sd = np.maximum((a[1] - b[1]) * k, 0.0)
        sdd, sddd = (a[2] - b[2]) * k, (a[3] - b[3]) * k
        done = t >= self.end
        s[done], sd[done], sdd[done], sddd[done] = self.length, 0.0, 0.0, 0.0
        return s, sd, sdd, sddd

    def events(self) -> np.ndarray:
        e = np.concatenate([self.T0, self.T0 + self.tau])
        return e[(e >= 0) & (e <= self.end)]


class _RuckigProfile:
    """One Ruckig 1-DOF profile of s (seven constant-jerk phases)."""

    def __init__(self, profile: Any, length: float) -> None:
        self.length = length
        self.Tk = np.concatenate([[0.0], np.cumsum(profile.t)])
        self.J = np.asarray(profile.j, dtype=np.float64)
        self.A, self.V, self.P = (np.asarray(x, dtype=np.float64) for x in (profile.a, profile.v, profile.p))
        self.end = float(self.Tk[-1])

    def eval(self, t: np.ndarray, side: Literal["left", "right"] = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=np.float64)
        i = np.clip(np.searchsorted(self.Tk, t, side=side) - 1, 0, 6)
        d = np.clip(t - self.Tk[i], 0.0, None)
        J, A, V, P = self.J[i], self.A[i], self.V[i], self.P[i]
        s = np.clip(P + (V + (A / 2 + J / 6 * d) * d) * d, 0.0, self.length)
        sd, sdd, sddd = np.maximum(V + (A + J / 2 * d) * d, 0.0), A + J * d, J.copy()
        done = t >= self.end
        s[done], sd[done], sdd[done], sddd[done] = self.length, 0.0, 0.0, 0.0
        return s, sd, sdd, sddd

    def events(self) -> np.ndarray:
        return self.Tk.copy()


class _Scaled:
    """``s(t/k)``: velocity, acceleration and jerk divided by k, k², k³."""

    def __init__(self, base: _Profile, k: float) -> None:
        self.base, self.k = base, k
        self.end = base.end * k

    def eval(self, t: np.ndarray, side: Literal["left", "right"] = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd, sddd = self.base.eval(np.asarray(t) / self.k, side)
        k = self.k
        return s, sd / k, sdd / k ** 2, sddd / k ** 3

    def events(self) -> np.ndarray:
        return self.base.events() * self.k


# ------------------------------------------------------------------------------------- the planner


@dataclass
class _Check:
    """Max |value|/limit per order over samples, difference quotients and switch instants; for the
    window fit, ``need_tau`` (the window that would make every sampled jerk hold) and whether the
    jerk fails regardless of the window (``jerk_blocked``)."""

    rv: float
    ra: float
    rj: float
    need_tau: float = 0.0
    jerk_blocked: float = 0.0

    def ok(self, tol: float) -> bool:
        return max(self.rv, self.ra, self.rj) <= 1.0 + tol


@dataclass
class _Candidate:
    name: str
    profile: _Profile
    check: _Check
    window: float = 0.0
    scale: float = 1.0

    @property
    def duration(self) -> float:
        return self.profile.end


class _Failure(Exception):
    def __init__(self, status: str, reason: str) -> None:
        super().__init__(reason)
        self.status, self.reason = status, reason


class _Planner:
    def __init__(self, path: JointPath, lims: list[np.ndarray], h: float, v0: float, opts: TimingOptions,
                 wall0: float) -> None:
        self.path, self.h, self.v0, self.opts, self.wall0 = path, h, v0, opts, wall0
        free = list(path.free)
        self.v, self.a, self.j = (x[free] for x in lims)
        self.toppra_runs = 0
        n = len(path.knots)
        self.n_grid = opts.gridpoints or int(min(150, max(50, n)))

    # ---------------------------------------------------------------------------------- top level
    def run(self) -> TimingResult:
        path, tol = self.path, self.opts.limit_tol
        if path.length == 0.0:
            return self._zero_length()
        if self.v0 > 0:
            _, p1, p2, _ = path.free_derivatives(np.array([0.0]))
            for what, val, lim in (("velocity", np.abs(p1[0]) * self.v0, self.v),
                                   ("acceleration", np.abs(p2[0]) * self.v0 ** 2, self.a)):
                if np.any(val > lim * (1 + tol)):
                    k = int(np.argmax(val / lim))
                    return self._fail("infeasible_start", f"start_speed {self.v0:g} rad/s puts joint {path.free[k] + 1} at "
                                      f"{val[k]:.6g}, above its {what} limit {lim[k]:.6g}")
        try:
            self.lb_ref = self._topp(0.0, 1.0, 1.0)
        except _Failure as f:
            return self._fail(f.status, f.reason)
        t_topp = self.lb_ref.duration
        if not t_topp / self.h <= MAX_SAMPLES:
            return self._fail("too_long", f"the motion takes at least {t_topp:.4g} s (TOPP-RA), more than {MAX_SAMPLES:.0e} "
                              f"samples at the period {self.h:g} s: are the velocity and acceleration limits that small?",
                              t_topp)
        t_p2p, p2p_note = self._p2p()
        if t_p2p / self.h > MAX_SAMPLES:  # jerk-limited, it cannot be faster than this either
            return self._fail("too_long", f"the motion takes at least {t_p2p:.4g} s (Ruckig point to point), more than "
                              f"{MAX_SAMPLES:.0e} samples at the period {self.h:g} s: are the jerk limits that small?",
                              t_topp, t_p2p)
        passed: list[_Candidate] = []
        notes: list[str] = []
        for name in self.opts.schemes:
            if name == "filtered" and passed:
                continue                          # the fallback
            try:
                c = self._scheme(name)
            except _Failure as f:
                notes.append(f"{name}: {f.reason}")
                continue
            if c is None:
                notes.append(f"{name}: no profile")
            elif c.check.ok(tol):
                passed.append(c)
            else:
                notes.append(f"{name}: exceeds a limit (velocity x{c.check.rv:.4g}, acceleration x{c.check.ra:.4g}, "
                             f"jerk x{c.check.rj:.4g})")
        if not passed:
            why = "; ".join(notes) or "no scheme ran"
            status = "infeasible_start" if self.v0 > 0 else "not_converged"
            return self._fail(status, f"no jerk-limited profile met every limit ({why})", t_topp, t_p2p)
        best = min(passed, key=lambda c: c.duration)
        return self._result(best, t_topp, t_p2p, p2p_note, {c.name: c.duration for c in passed})

    def _scheme(self, name: str) -> _Candidate | None:
        """One candidate, repaired if it breaks a limit: by time scaling when it starts at rest, by
        re-solving with a wider margin when it has a start speed (which scaling would change)."""
        tol = self.opts.limit_tol
        if name == "ruckig":
            return self._ruckig()
        if name == "filtered":
            c = self._filtered()
        else:
            c = self._lp()
            margin = self.opts.margin
            for _ in range(self.opts.max_refinements):
                if c is None or c.check.ok(tol) or (self.v0 == 0 and self.opts.time_scaling):
                    break
                margin = min(0.45, margin + 1.5 * (max(c.check.rv, c.check.ra, c.check.rj) - 1.0) + 1e-3)
                c = self._lp(margin)
        if c is not None and not c.check.ok(tol) and self.v0 == 0 and self.opts.time_scaling:
            c = self._time_scale(c)
        return c

    # ------------------------------------------------------------------------------------- TOPP-RA
    def _topp(self, s_start: float, av: float, aa: float) -> _Reference:
        """TOPP-RA from ``s_start`` (speed v0) to L (rest) with limits ``av·v``, ``aa·a``."""
        toppra = _import_toppra()
        import toppra.algorithm as talgo
        import toppra.constraint as tcon
        L = self.path.length
        if not s_start < L:
            raise _Failure("infeasible_start", f"the start speed {self.v0:g} rad/s needs a run-up of {s_start:.4g} rad "
                           f"but the path is {L:.4g} rad long")
        toppath = _ToppraPath(self.path, s_start)
        grid = np.linspace(s_start, L, self.n_grid + 1)
        grid[0], grid[-1] = toppath.path_interval          # exactly on the path interval (toppra demands it)
        self.toppra_runs += 1
        try:
            algo = talgo.TOPPRA(_constraints(tcon, self.v * av, self.a * aa),
                                toppath, gridpoints=grid, solver_wrapper=self.opts.solver_wrapper,
                                parametrizer="ParametrizeConstAccel")
            traj = algo.compute_trajectory(self.v0, 0.0)
        except (ValueError, AssertionError, toppra.exceptions.ToppraError) as exc:   # pragma: no cover - defensive
            raise _Failure("toppra_failed", f"TOPP-RA raised {type(exc).__name__}: {exc}") from None
        data = algo.problem_data
        if traj is None:
            code = getattr(data, "return_code", None)
            msg = f"TOPP-RA found no parameterization ({getattr(code, 'value', code)})"
            K = getattr(data, "K", None)
            if K is not None and np.all(np.isfinite(K[0])) and self.v0 > 0:
                msg += (f": the start speed {self.v0:g} rad/s exceeds the fastest from which the path can still "
                        f"be followed and stopped, {math.sqrt(max(K[0, 1], 0.0)):.6g} rad/s")
            elif K is not None and not np.all(np.isfinite(K)):
                bad = int(np.max(np.nonzero(~np.all(np.isfinite(K), axis=1))[0]))
                msg += f": no controllable speed at s = {grid[bad]:.6g} rad (stage {bad} of {self.n_grid})"
            raise _Failure("toppra_failed", msg)
        sd = np.asarray(data.sd_vec, dtype=np.float64)
        if not np.all(np.isfinite(sd)) or sd[-1] != 0.0:
            raise _Failure("toppra_failed", "TOPP-RA returned a non-finite or non-resting velocity profile")
        if abs(sd[0] - self.v0) > 1e-9 * max(1.0, self.v0):
            raise _Failure("toppra_failed", f"TOPP-RA could only start at {sd[0]:.9g} rad/s, not the requested start "
                           f"speed {self.v0:.9g} rad/s (it lowers an infeasible start speed silently)")
        ds = np.diff(grid)
        vs = sd[:-1] + sd[1:]
        if np.any(vs <= 0):
            k = int(np.argmax(vs <= 0))
            raise _Failure("toppra_failed", f"TOPP-RA's profile stops inside the path (s = {grid[k]:.6g} rad)")
        dt = 2 * ds / vs
        u = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)
        t = np.concatenate([[0.0], np.cumsum(dt)])
        return _Reference(t=t, s=grid, v=sd, u=u)

    # --------------------------------------------------------------------------------- the checks
    def _check(self, prof: _Profile, want_tau: bool = False) -> _Check:
        h = self.h
        K = math.ceil(prof.end / h - 1e-9)
        ts = np.arange(K + 1) * h
        ev = prof.events()
        x = np.concatenate([ts, ev])
        s, sd, sdd, sddd = prof.eval(x, "right")
        sl, sdl, sddl, sdddl = prof.eval(ev, "left")
        s, sd, sdd, sddd = (np.concatenate([a, b]) for a, b in zip((s, sd, sdd, sddd), (sl, sdl, sddl, sdddl)))
        _, p1, p2, p3 = self.path.free_derivatives(s)
        qd = p1 * sd[:, None]
        qdd = p1 * sdd[:, None] + p2 * (sd * sd)[:, None]
        rest = 3 * p2 * (sd * sdd)[:, None] + p3 * (sd ** 3)[:, None]
        qddd = p1 * sddd[:, None] + rest
        rv = float(np.max(np.abs(qd) / self.v))
        ra = float(np.max(np.abs(qdd) / self.a))
        rj = float(np.max(np.abs(qddd) / self.j))
        n = len(ts)
        if n > 1:   # difference quotients of the samples: what an independent check of the samples sees
            q = self.path.free_derivatives(s[:n])[0]
            rv = max(rv, float(np.max(np.abs(np.diff(q, axis=0)) / h / self.v)))
            ra = max(ra, float(np.max(np.abs(np.diff(qd[:n], axis=0)) / h / self.a)))
            rj = max(rj, float(np.max(np.abs(np.diff(qdd[:n], axis=0)) / h / self.j)))
        out = _Check(rv, ra, rj)
        if want_tau:
            jl = self.j * (1.0 - self.opts.margin)
            room = jl - np.abs(rest)
            out.jerk_blocked = float(np.max(np.abs(rest) / jl))
            if np.all(room > 0):
                tau = getattr(prof, "tau", 1.0)
                out.need_tau = float(np.max(np.abs(p1 * (sddd * tau)[:, None]) / room))
        return out

    # ------------------------------------------------------------------------- the filtered scheme
    def _filtered(self) -> _Candidate | None:
        """TOPP-RA's own profile averaged over the smallest window that meets the jerk limits;
        where averaging breaks a velocity or acceleration limit (not repairable by scaling, i.e.
        with a start speed) TOPP-RA is re-run with proportionally lower limits."""
        tol, margin = self.opts.limit_tol, self.opts.margin
        av, aa = 1.0, 1.0
        tau = float(np.max(self.a / self.j)) * 0.5
        if self.v0 > 0:     # the run-up s_0 = v0·τ/2 needs τ first: estimate it on a profile without run-up
            _, _, tau = self._fit_window(self.lb_ref, tau, free=True)
            tau *= 1.05
        ref: _Reference | None = None
        key: tuple[float, float, float] | None = None
        last: _Candidate | None = None
        for _ in range(self.opts.max_refinements):
            s_start = self.v0 * tau / 2
            if key != (av, aa, s_start):
                ref = self.lb_ref if (s_start, av, aa) == (0.0, 1.0, 1.0) else self._topp(s_start, av, aa)
                key = (av, aa, s_start)
            assert ref is not None
            fil, chk, tau_fit = self._fit_window(ref, tau, free=self.v0 == 0)
            if fil is None:                       # jerk fails whatever the window: slow down
                av *= min(0.95, chk.jerk_blocked ** (-1.0 / 3.0) * 0.98)
                continue
            if self.v0 > 0 and tau_fit > tau * (1 + 1e-12):
                tau = tau_fit * 1.02              # the run-up depends on the window: re-run TOPP-RA
                continue
            last = _Candidate("filtered", fil, chk, window=fil.tau)
            if chk.ok(tol):
                return last
            if self.v0 == 0 and self.opts.time_scaling:
                return last                       # the caller stretches it
            if chk.rv > 1 + tol:
                av /= chk.rv * (1 + 2 * margin)
            if chk.ra > 1 + tol:
                aa /= chk.ra * (1 + 2 * margin)
        return last

    def _fit_window(self, ref: _Reference, tau: float, free: bool = True) -> tuple[_Filtered | None, _Check, float]:
        """The smallest window (fixed point, from below) at which every jerk sample holds. When not
        ``free`` (a start speed: the run-up was planned for ``tau``) returns the window it needs."""
        tol = self.opts.limit_tol
        L = self.path.length
        fil = _Filtered(ref, tau, self.v0, L)
        chk = self._check(fil, want_tau=True)
        for _ in range(12):
            if chk.need_tau == 0.0 and chk.jerk_blocked >= 1.0:
                return None, chk, tau
            if chk.rj <= 1 + tol:
                return fil, chk, tau
            if not free:
                return fil, chk, max(chk.need_tau, tau)
            if chk.need_tau <= tau * (1 + 1e-9):
                return fil, chk, tau              # not the window's fault: the caller repairs it
            tau = chk.need_tau
            fil = _Filtered(ref, tau, self.v0, L)
            chk = self._check(fil, want_tau=True)
        return fil, chk, tau

    # ------------------------------------------------------------------------------- the LP scheme
    def _lp(self, margin: float | None = None) -> _Candidate | None:
        """Jerk-limited profile by one LP in the squared path speeds ``x_i`` on a grid that a
        jerk-limited guess crosses every τ seconds; the reference it gives (piecewise constant s̈,
        every interval ≥ τ long) is averaged over τ, so each jump of s̈ becomes one ramp of jerk
        ``Δu/τ``. Rows: velocity (bounds), acceleration at both ends of every interval, jerk of every
        ramp including the coupling ``ṡ(3p''s̈ + p'''ṡ²)`` (with ``ṡ ≤ ṡ_TOPP``, so conservative),
        and every interval at least τ long (by tangents of √x, conservative). |p'| in the jerk rows
        and in the velocity bounds is the exact sup over the two intervals a ramp can touch."""
        import scipy.sparse as sp
        from scipy.optimize import linprog
        path, v0, opts = self.path, self.v0, self.opts
        L = path.length
        m = opts.margin if margin is None else margin
        v, a, j = self.v * (1 - m), self.a * (1 - m), self.j * (1 - m)
        tg = float(np.max(self.a / self.j))
        guess = _Filtered(self.lb_ref, tg, v0, L)
        n = int(np.clip(round(guess.end / opts.lp_spacing), 8, opts.lp_max_intervals))
        tau = guess.end / n
        s_start = v0 * tau / 2
        gs, gsd, _, _ = guess.eval((np.arange(1, n - 1) + 0.5) * tau)   # the reference leads its average by τ/2
        ok = (gs > s_start + v0 * tau) & (gs < L)
        s = np.concatenate([[s_start], gs[ok], [L]])
        shat = np.concatenate([[v0], gsd[ok], [0.0]])
        gap = 1e-9 * max(1.0, L)
        good = np.ones(len(s), dtype=bool)
        good[1:-1] = (np.diff(s[:-1]) > gap) & (L - s[1:-1] > gap)
        s, shat = s[good], shat[good]
        if len(s) < 3 or not s_start < L:
            return None
        n = len(s) - 1
        N = n + 1
        D = np.diff(s)
        _, p1, p2, p3 = path.free_derivatives(s)
        lo = np.concatenate([[s[0]], s[:-1]])
        hi = np.concatenate([s[1:], [s[-1]]])
        P1, P2, P3 = path.sup_abs_on(lo, hi)
        tiny = 1e-300
        xbar = np.interp(s, self.lb_ref.s, self.lb_ref.v ** 2)
        xbar[0] = v0 * v0
        with np.errstate(over="ignore"):
            xvel = np.min((v / np.maximum(P1, tiny)) ** 2, axis=1)
        if v0 * v0 > xvel[0] * (1 + 1e-12):
            raise _Failure("infeasible_start", f"the start speed {v0:g} rad/s makes a joint exceed its velocity limit")
        xub = np.minimum(xbar, xvel)
        sbar = np.sqrt(np.maximum(xbar, 0.0))
        rows: list[np.ndarray] = []
        cols: list[np.ndarray] = []
        vals: list[np.ndarray] = []
        rhs: list[np.ndarray] = []
        count = [0]

        def add(terms: list[tuple[np.ndarray, np.ndarray]], b: np.ndarray) -> None:
            r = np.arange(count[0], count[0] + len(b))
            for c, val in terms:
                rows.append(r)
                cols.append(c)
                vals.append(val)
            rhs.append(b)
            count[0] += len(b)

        ar = np.arange(n)
        inv2D = 0.5 / D
        A1 = np.abs(p1)
        with np.errstate(divide="ignore", invalid="ignore"):
            Ug = np.min((self.a + np.abs(p2) * xub[:, None]) / np.maximum(A1, tiny), axis=1)   # a bound on |s̈|
        # acceleration at both ends of every interval (rows that cannot bind are left out)
        Ui = np.minimum(Ug[ar], Ug[ar + 1])
        for k in (0, 1):
            pk = ar + k
            need = A1[pk] * Ui[:, None] + np.abs(p2[pk]) * xub[pk, None] > a        # (n, nf)
            ii, jj = np.nonzero(need)
            if not len(ii):
                continue
            pp = ii + k
            c0 = -p1[pp, jj] * inv2D[ii] + p2[pp, jj] * (k == 0)
            c1 = p1[pp, jj] * inv2D[ii] + p2[pp, jj] * (k == 1)
            for sg in (1.0, -1.0):
                add([(ii, sg * c0), (ii + 1, sg * c1)], a[jj])
        # jerk of the ramp at every gridpoint: u_{-1} = 0 before the start, u_n = 0 after the end
        G = np.arange(N)
        cu, cum = np.zeros((N, 3)), np.zeros((N, 3))        # u_i and u_{i-1} on (x_{i-1}, x_i, x_{i+1})
        cu[:n, 1], cu[:n, 2] = -inv2D, inv2D
        cum[1:, 0], cum[1:, 1] = -inv2D, inv2D
        dcu = cu - cum
        idx = np.stack([G - 1, G, G + 1], axis=1)
        Um = np.maximum(Ug, np.concatenate([[0.0], Ug[:-1]]))
        coup = sbar[:, None] * (3 * P2 * Um[:, None] + P3 * xub[:, None])    # bound on the coupling term
        small = coup <= opts.lp_coupling_fold * j
        with np.errstate(divide="ignore", invalid="ignore"):
            lim = np.where(small, (j - coup) / np.maximum(P1, tiny), np.inf)
        dlim = np.min(lim, axis=1) * tau                    # where the coupling is small: one pair of rows
        g = G[np.isfinite(dlim)]
        for sg in (1.0, -1.0):
            add([(idx[g, m], sg * dcu[g, m]) for m in range(3)], dlim[g])
        g, jj = np.nonzero(~small)                          # elsewhere |p'||Δu|/τ ± ṡ(3p''ũ + p'''x), ũ = u_{i-1}, u_i
        if len(g):
            jump = P1[g, jj, None] * dcu[g] / tau
            for ut in (cum[g], cu[g]):
                w = sbar[g, None] * 3 * p2[g, jj, None] * ut
                w[:, 1] += sbar[g] * p3[g, jj]
                for c in (jump + w, jump - w, -jump + w, -jump - w):
                    add([(idx[g, m], c[:, m]) for m in range(3)], j[jj])
        # every interval lasts at least τ: √x_i + √x_{i+1} <= 2 D_i / τ, with √x <= x/(2c) + c/2
        cpt = np.maximum(np.minimum(shat, sbar), 1e-9)
        cpt[1:-1] = np.minimum(cpt[1:-1], np.minimum(D[:-1], D[1:]) / tau)
        ci, cn = 0.5 / cpt[ar], 0.5 / cpt[ar + 1]
        bt = 2 * D / tau - cpt[ar] / 2 - cpt[ar + 1] / 2
        ci[0], bt[0] = 0.0, bt[0] + cpt[0] / 2 - v0          # x_0 and x_n are fixed: exact roots
        cn[-1], bt[-1] = 0.0, bt[-1] + cpt[-1] / 2
        add([(ar, ci), (ar + 1, cn)], bt)
        R, C, V, b = (np.concatenate(z) for z in (rows, cols, vals, rhs))
        inside = (C >= 1) & (C <= n - 1)
        first = C == 0
        b = b - np.bincount(R[first], weights=V[first] * v0 * v0, minlength=count[0])
        A = sp.csc_matrix((V[inside], (R[inside], C[inside] - 1)), shape=(count[0], n - 1))
        wgt = 0.5 * (D[:-1] + D[1:])
        res = linprog(-wgt / wgt.max(), A_ub=A, b_ub=b, bounds=np.stack([np.zeros(n - 1), xub[1:-1]], axis=1),
                      method="highs-ds", options={"presolve": False})
        if res.status != 0 or res.x is None:
            raise _Failure("not_converged", f"the LP found no profile ({res.message})")
        x = np.concatenate([[v0 * v0], np.clip(res.x, 0.0, None), [0.0]])
        sd = np.sqrt(x)
        vs = sd[:-1] + sd[1:]
        if np.any(vs <= 0):
            return None
        dt = 2 * D / vs
        ref = _Reference(t=np.concatenate([[0.0], np.cumsum(dt)]), s=s, v=sd, u=(x[1:] - x[:-1]) / (2 * D))
        fil = _Filtered(ref, tau, v0, L)
        return _Candidate("lp", fil, self._check(fil), window=tau)

    # --------------------------------------------------------------------------- the Ruckig scheme
    def _ruckig(self) -> _Candidate | None:
        from ruckig import InputParameter, Result, Ruckig, Trajectory

        from .failure import ruckig_calculate
        Q1, Q2, Q3 = self.path.sup_abs()
        m = 1.0 - self.opts.margin
        v, a, j = self.v * m, self.a * m, self.j * m
        with np.errstate(divide="ignore"):
            Vtop = float(np.min(np.where(Q1 > 0, v / Q1, np.inf)))
        L = self.path.length
        otg, inp, traj = Ruckig(1), InputParameter(1), Trajectory(1)
        inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [self.v0], [0.0]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [L], [0.0], [0.0]
        best: tuple[float, Any] | None = None
        for fv in (1.0, 0.85, 0.7, 0.5, 0.3):
            V = Vtop * fv
            if V < self.v0:
                break
            with np.errstate(divide="ignore"):
                Amax = float(np.min(np.where(Q1 > 0, (a - Q2 * V * V) / Q1, np.inf)))
            if not Amax > 0:
                continue
            for fa in (1.0, 0.7, 0.4):
                A = Amax * fa
                with np.errstate(divide="ignore"):
                    J = float(np.min(np.where(Q1 > 0, (j - 3 * Q2 * V * A - Q3 * V ** 3) / Q1, np.inf)))
                if not (J > 0 and math.isfinite(J) and math.isfinite(A)):
                    continue
                inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
                res = ruckig_calculate(otg, inp, traj)
                if res not in (Result.Working, Result.Finished):
                    continue
                lo, hi = traj.position_extrema[0].min, traj.position_extrema[0].max
                if lo < -1e-12 or hi > L * (1 + 1e-12) + 1e-12 or traj.profiles[0][0].brake.duration > 0:
                    continue               # would leave the path interval or brake first
                if best is None or traj.duration < best[0]:
                    best = (traj.duration, traj.profiles[0][0])
        if best is None:
            raise _Failure("not_converged", "no constant path limits admit the start speed")
        prof = _RuckigProfile(best[1], L)
        return _Candidate("ruckig", prof, self._check(prof))

    # ------------------------------------------------------------------------------ the fallbacks
    @staticmethod
    def _scale_guess(chk: _Check) -> float:
        return max(1.0, chk.rv, math.sqrt(max(chk.ra, 0.0)), max(chk.rj, 0.0) ** (1 / 3))

    def _time_scale(self, c: _Candidate) -> _Candidate:
        tol = self.opts.limit_tol
        k = self._scale_guess(c.check) * (1 + 1e-9)
        prof = c.profile.base if isinstance(c.profile, _Scaled) else c.profile
        for _ in range(50):
            sp = _Scaled(prof, k)
            chk = self._check(sp)
            if chk.ok(tol):
                return _Candidate(c.name + "+scaled", sp, chk, window=c.window, scale=k)
            k *= self._scale_guess(chk) * (1 + 1e-6)
        raise _Failure("not_converged", "time scaling did not converge")   # pragma: no cover - defensive

    # -------------------------------------------------------------------------- the lower bounds
    def _p2p(self) -> tuple[float, str]:
        from ruckig import InputParameter, Result, Ruckig, Trajectory

        from .failure import ruckig_calculate
        free = list(self.path.free)
        n = len(free)
        otg, inp, traj = Ruckig(n), InputParameter(n), Trajectory(n)
        inp.current_position = self.path.first[free]
        _, p1, p2, _ = self.path.free_derivatives(np.array([0.0]))
        inp.current_velocity = p1[0] * self.v0                      # our start state exactly:
        inp.current_acceleration = p2[0] * self.v0 ** 2             # s̈(0) = 0, so q̈(0) = p''(0)·ṡ²
        inp.target_position = self.path.last[free]
        inp.target_velocity = np.zeros(n)
        inp.target_acceleration = np.zeros(n)
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = self.v, self.a, self.j
        res = ruckig_calculate(otg, inp, traj)
        if res not in (Result.Working, Result.Finished):
            return math.nan, f"Ruckig point-to-point failed: {res}"
        return float(traj.duration), ""

    # ------------------------------------------------------------------------------- the results
    def _fail(self, status: str, reason: str, t_topp: float = math.nan, t_p2p: float = math.nan) -> TimingResult:
        lb = max(t_topp, t_p2p) if math.isfinite(t_topp) and math.isfinite(t_p2p) else math.nan
        return TimingResult(False, status, reason, None, toppra_duration=t_topp, ruckig_p2p_duration=t_p2p,
                            lower_bound=lb, toppra_runs=self.toppra_runs,
                            wall_time=time.perf_counter() - self.wall0, path=self.path)

    def _zero_length(self) -> TimingResult:
        if self.v0 > 0:
            return self._fail("zero_length", f"the path has zero length: it cannot start at {self.v0:g} rad/s")
        z = np.zeros((1, 6))
        q = self.path.first[None].copy()
        traj = JointTrajectory(np.zeros(1), q, z.copy(), z.copy(), z.copy(), self.path.locked_joint,
                               self.path.locked_angle, s=np.zeros(1))
        return TimingResult(True, "zero_length", "the waypoints are one point: nothing to move", traj, 0.0, 0.0, 0.0,
                            0.0, 1.0, 0.0, 0.0, 0.0, 0.0, "none", path=self.path,
                            wall_time=time.perf_counter() - self.wall0)

    def _result(self, c: _Candidate, t_topp: float, t_p2p: float, note: str, cands: dict[str, float]) -> TimingResult:
        path, h = self.path, self.h
        K = math.ceil(c.profile.end / h - 1e-9)
        t = np.arange(K + 1) * h
        s, sd, sdd, sddd = c.profile.eval(t)
        s[0] = 0.0                                 # every profile starts there (up to rounding)
        p, p1, p2, p3 = path.free_derivatives(s)
        free = list(path.free)
        q = np.empty((K + 1, 6))
        q[:] = path.first                          # the locked column: the waypoints' value, bit for bit
        qd, qdd, qddd = np.zeros((K + 1, 6)), np.zeros((K + 1, 6)), np.zeros((K + 1, 6))
        q[:, free] = p
        q[0] = path.first
        q[s >= path.length] = path.last            # the goal waypoint exactly (the spline ends there to ~1e-16)
        qd[:, free] = p1 * sd[:, None]
        qdd[:, free] = p1 * sdd[:, None] + p2 * (sd * sd)[:, None]
        qddd[:, free] = p1 * sddd[:, None] + 3 * p2 * (sd * sdd)[:, None] + p3 * (sd ** 3)[:, None]
        assert path._spline is not None
        dev = float(np.max(np.linalg.norm(path._spline(s) - q[:, free], axis=1)))   # scipy's own evaluation
        traj = JointTrajectory(t, q, qd, qdd, qddd, path.locked_joint, path.locked_angle, s=s)
        util = [float(np.max(np.abs(x[:, free]) / lim)) for x, lim in zip((qd, qdd, qddd), (self.v, self.a, self.j))]
        duration = float(t[-1])
        lb = max(t_topp, t_p2p) if math.isfinite(t_p2p) else t_topp
        reason = (f"{c.name}: {duration:.4f} s = {duration / lb:.4f} x the lower bound {lb:.4f} s "
                  f"(TOPP-RA {t_topp:.4f} s, Ruckig point-to-point {t_p2p:.4f} s)")
        if note:
            reason += f"; {note}"
        return TimingResult(
            True, "ok", reason, traj, duration, t_topp, t_p2p, lb, duration / lb, dev, util[0], util[1], util[2],
            scheme=c.name, window=c.window, time_scale=c.scale, candidates=cands, toppra_runs=self.toppra_runs,
            wall_time=time.perf_counter() - self.wall0, path=path)


def _import_toppra() -> Any:
    """``import toppra`` without paying for ``matplotlib.pyplot``: toppra imports pyplot at module
    level for its debug plots (about half a second of start-up). During the import
    ``matplotlib.pyplot`` is a stand-in module that imports the real pyplot on first attribute
    access, so toppra keeps working in full; afterwards the stand-in is removed from
    ``sys.modules`` (a later ``import matplotlib.pyplot`` gets the real one)."""
    import sys
    import types

    if "toppra" in sys.modules:
        return sys.modules["toppra"]

    class _LazyPyplot(types.ModuleType):
        def __getattr__(self, name: str) -> Any:
            if sys.modules.get("matplotlib.pyplot") is self:
                del sys.modules["matplotlib.pyplot"]
            import importlib

            return getattr(importlib.import_module("matplotlib.pyplot"), name)

    stub = None
    if "matplotlib.pyplot" not in sys.modules:
        stub = sys.modules["matplotlib.pyplot"] = _LazyPyplot("matplotlib.pyplot")
    try:
        import toppra
        import toppra.algorithm
    finally:
        if stub is not None and sys.modules.get("matplotlib.pyplot") is stub:
            del sys.modules["matplotlib.pyplot"]
    return toppra


def _toppra_path_class() -> type:
    _import_toppra()
    from toppra.interpolator import AbstractGeometricPath

    class ToppraPath(AbstractGeometricPath):  # type: ignore[misc]
        """The free joints of a :class:`JointPath` on ``[s_start, L]``, as toppra wants a path."""

        def __init__(self, path: JointPath, s_start: float) -> None:
            self._path = path
            self._interval = np.array([float(s_start), path.length])

        def __call__(self, path_positions: Any, order: int = 0) -> np.ndarray:
            x = np.asarray(path_positions, dtype=np.float64)
            out = self._path.free_derivatives(np.atleast_1d(x).reshape(-1))[order]
            return out[0] if x.ndim == 0 else out

        @property
        def dof(self) -> int:
            return self._path.dof

        @property
        def path_interval(self) -> np.ndarray:
            return self._interval

        @property
        def waypoints(self) -> tuple[np.ndarray, np.ndarray]:
            return self._path.knots, self._path.waypoints[:, list(self._path.free)]

    return ToppraPath


_TOPPRA_PATH: type | None = None
_CONSTRAINTS: dict[bytes, list[Any]] = {}


def _constraints(tcon: Any, v: np.ndarray, a: np.ndarray) -> list[Any]:
    """``[JointVelocityConstraint(v), JointAccelerationConstraint(a)]``, kept for reuse: they hold
    nothing but the limits, and building one formats its limits with numpy (about 1 ms each)."""
    key = v.tobytes() + a.tobytes()
    found = _CONSTRAINTS.get(key)
    if found is None:
        if len(_CONSTRAINTS) > 32:
            _CONSTRAINTS.clear()
        found = _CONSTRAINTS[key] = [tcon.JointVelocityConstraint(v), tcon.JointAccelerationConstraint(a)]
    return found


def _ToppraPath(path: JointPath, s_start: float) -> Any:
    global _TOPPRA_PATH
    if _TOPPRA_PATH is None:
        _TOPPRA_PATH = _toppra_path_class()
    return _TOPPRA_PATH(path, s_start)
