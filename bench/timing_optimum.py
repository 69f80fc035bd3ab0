"""An estimate of the jerk-limited time-optimal motion along a joint path, for the timing benchmark
(``bench/timing_bench.py --optimum``): a time-domain NLP (casadi, ipopt) over ``N`` steps of equal
length T/N with constant path jerk s⃛ on each, rest to rest, the joint velocity, acceleration and
jerk limits imposed at every step's ends (the jerk at both ends of each step). The path is casadi's
quintic B-spline through dense samples of the planner's spline (with a cubic one, whose fourth
derivative ipopt's Hessian of the jerk rows needs, casadi aborted; the first three derivatives
follow the planner's closely, the third, piecewise constant on the waypoints, smoothed between),
and the solution is re-checked on the planner's own spline at the steps (``util``).

It is an *estimate* of the optimum, not a bound either way: a local solution from one start (our
own profile), with the limits held at the steps only (between them they may be exceeded a little:
``util`` on a finer look would be above 1), on a smoothed third derivative. It gives no lower
bound: the jerk constraint along the path, ``|√x (p' x''/2 + 3p'' x'/2 + p''' x)| <= j`` in
``x = ṡ²``, is not convex, and no convex relaxation of all of it is at hand here.

A valid lower bound that does account for part of the jerk (:func:`jerk_reach_bound`): from rest (zero
acceleration), a joint's speed after t seconds is at most ``V(t) = min(v, j t²/2)`` for t <= a/j
and ``min(v, a t - a²/(2j))`` after (the 1-DOF reach under a and j), and as much before the end.
So along the path ``ṡ <= min_i V_i(t) / |p'_i(s)|``: the fastest ``s(t)`` under that bound alone
(its acceleration and the path's coupling dropped: a relaxation) reaches each s no later than any
motion that keeps the limits, and ``T >= max_s [t_from_rest(s) + t_to_rest(s)]``. Computed on a grid
of s with ``|p'_i|`` bounded below on each step by its ends and the exact sup of ``|p''_i|``, and each
step's time from below (the bound at the step's end time): rigorous up to round-off. It raises
max(TOPP-RA, Ruckig point to point) where the ramps at the ends cost more than TOPP-RA's
acceleration phases, not in the middle (where only the velocity limit is kept)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: Steps of the NLP (the previous estimate used 250).
STEPS = 250
#: Samples of the planner's spline per waypoint interval for casadi's B-spline.
DENSITY = 8


@dataclass(frozen=True)
class Optimum:
    """The NLP's result: ``duration`` [s] (nan when ipopt failed); ``util`` ``(3,)``: max
    |value|/limit of velocity, acceleration and jerk at the steps on the planner's own spline (the
    B-spline's smoothed third derivative lets the jerk there exceed by a few %); ``held`` [s]: the
    duration stretched ``s(t/k)`` until those hold, ``k = max(u_v, √u_a, ∛u_j, 1)`` (the estimate
    compared with: a motion that keeps the limits at the steps on the planner's path); ipopt's
    ``status`` and the wall time ``seconds``."""

    duration: float
    util: tuple[float, float, float]
    status: str
    seconds: float

    @property
    def held(self) -> float:
        """The duration stretched until the limits hold on the planner's spline at the steps [s]."""
        uv, ua, uj = self.util
        return self.duration * max(1.0, uv, math.sqrt(ua), uj ** (1.0 / 3.0))


def _path_function(path: Any) -> Any:
    """casadi Function ``s -> (p', p'', p''')`` (each ``(nf,)``) of a B-spline through dense samples
    of ``path`` (a :class:`planner.timing.path.JointPath`)."""
    import casadi as ca

    grid = np.unique(np.concatenate([np.linspace(path.knots[i], path.knots[i + 1], DENSITY, endpoint=False)
                                     for i in range(len(path.knots) - 1)] + [[path.length]]))
    p = path.free_derivatives(grid)[0]
    f = ca.interpolant("p", "bspline", [grid.tolist()], p.ravel(order="C").tolist(), {"degree": [5]})  # point-major
    s = ca.MX.sym("s")
    y = f(s)
    d1 = ca.jacobian(y, s)
    d2 = ca.jacobian(d1, s)
    d3 = ca.jacobian(d2, s)
    return ca.Function("dp", [s], [d1, d2, d3])


def _start(tr: Any, steps: int) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """The initial guess from a planned trajectory ``tr`` (``t``, ``s`` and the free joints' rates):
    its duration and s, ṡ, s̈ at the steps (by differences of s on its own samples)."""
    t = np.asarray(tr.t, float)
    s = np.asarray(tr.s, float)
    T = float(t[-1])
    tk = np.linspace(0.0, T, steps + 1)
    sd = np.gradient(s, t)
    sdd = np.gradient(sd, t)
    return T, np.interp(tk, t, s), np.maximum(np.interp(tk, t, sd), 0.0), np.interp(tk, t, sdd)


def nlp_optimum(path: Any, v: np.ndarray, a: np.ndarray, j: np.ndarray, guess: Any, steps: int = STEPS) -> Optimum:
    """The NLP's estimate along ``path`` under the free joints' limits ``v, a, j (nf,)``, started from
    the trajectory ``guess`` (a :class:`planner.core.trajectory.JointTrajectory` with ``s``)."""
    import time

    import casadi as ca

    t0 = time.perf_counter()
    L = path.length
    dp = _path_function(path).map(steps + 1)
    opti = ca.Opti()
    T = opti.variable()
    S, V, A = (opti.variable(steps + 1) for _ in range(3))
    J = opti.variable(steps)
    h = T / steps
    opti.subject_to(S[1:] == S[:-1] + V[:-1] * h + A[:-1] * h ** 2 / 2 + J * h ** 3 / 6)
    opti.subject_to(V[1:] == V[:-1] + A[:-1] * h + J * h ** 2 / 2)
    opti.subject_to(A[1:] == A[:-1] + J * h)
    opti.subject_to([S[0] == 0, V[0] == 0, A[0] == 0, S[-1] == L, V[-1] == 0, A[-1] == 0])
    opti.subject_to(opti.bounded(0, S, L))
    opti.subject_to(V >= 0)
    opti.subject_to(opti.bounded(1e-3, T, 100.0))
    P1, P2, P3 = dp(S.T)                                    # (nf, steps + 1) each
    Vr, Ar = ca.repmat(V.T, len(v), 1), ca.repmat(A.T, len(v), 1)
    vcol, acol, jcol = (ca.repmat(ca.DM(x), 1, steps + 1) for x in (v, a, j))
    opti.subject_to(opti.bounded(-vcol, P1 * Vr, vcol))
    opti.subject_to(opti.bounded(-acol, P1 * Ar + P2 * Vr ** 2, acol))
    coupling = 3 * P2 * Vr * Ar + P3 * Vr ** 3
    Jr = ca.repmat(J.T, len(v), 1)
    for lo in (0, 1):                                       # the step's jerk at both of its ends
        cols = slice(lo, steps + lo)
        opti.subject_to(opti.bounded(-jcol[:, :steps], P1[:, cols] * Jr + coupling[:, cols], jcol[:, :steps]))
    T0, s0, sd0, sdd0 = _start(guess, steps)
    opti.set_initial(T, T0)
    opti.set_initial(S, s0)
    opti.set_initial(V, sd0)
    opti.set_initial(A, sdd0)
    opti.set_initial(J, np.diff(sdd0) / (T0 / steps))
    opti.minimize(T)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "max_iter": 1000, "tol": 1e-8,
                                                 "acceptable_tol": 1e-6, "sb": "yes"})
    try:
        sol = opti.solve()
    except RuntimeError:
        nan = math.nan
        return Optimum(nan, (nan, nan, nan), str(opti.stats().get("return_status", "failed")), time.perf_counter() - t0)
    Ts = float(sol.value(T))
    Sv, Vv, Av, Jv = (np.asarray(sol.value(x), float).ravel() for x in (S, V, A, J))
    _, p1, p2, p3 = path.free_derivatives(np.clip(Sv, 0.0, L))
    uv = float(np.max(np.abs(p1 * Vv[:, None]) / v))
    ua = float(np.max(np.abs(p1 * Av[:, None] + p2 * (Vv ** 2)[:, None]) / a))
    cp = 3 * p2 * (Vv * Av)[:, None] + p3 * (Vv ** 3)[:, None]
    uj = max(float(np.max(np.abs(p1[k] * Jv[:, None] + cp[k]) / j)) for k in (slice(0, steps), slice(1, steps + 1)))
    return Optimum(Ts, (uv, ua, uj), str(opti.stats().get("return_status", "")), time.perf_counter() - t0)


def _reach(t: float, v: np.ndarray, a: np.ndarray, j: np.ndarray) -> np.ndarray:
    """The most speed ``(nf,)`` [rad/s] a joint reaches ``t`` [s] after rest under v, a, j."""
    return np.minimum(v, np.where(t <= a / j, j * t * t / 2, a * t - a * a / (2 * j)))


def _from_rest(p1lo: np.ndarray, ds: np.ndarray, v: np.ndarray, a: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Lower bounds ``(K + 1,)`` [s] on when a motion from rest reaches each gridpoint, steps ``ds
    (K,)`` [rad] with ``|p'_i| >= p1lo (K, nf)`` on each: each step's time is the root of
    ``dt = ds / U(t_k + dt)`` (U, the speed bound at the step's end time, grows with t), taken from
    below by bisection."""
    t = np.zeros(len(ds) + 1)
    lo_p1 = np.maximum(p1lo, 1e-300)

    def short(k: int, dt: float) -> bool:          # dt is below the root
        u = float(np.min(_reach(t[k] + dt, v, a, j) / lo_p1[k]))
        return u <= 0 or dt * u < ds[k]

    guess = 1e-3
    for k in range(len(ds)):
        lo, hi = 0.5 * guess, 2.0 * guess             # near the step before's
        while not short(k, lo) and lo > 1e-300:
            lo, hi = 0.5 * lo, lo
        while short(k, hi):
            lo, hi = hi, 2 * hi
        while hi - lo > 1e-9 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if short(k, mid) else (lo, mid)
        t[k + 1] = t[k] + lo
        guess = lo
    return t


def jerk_reach_bound(path: Any, v: np.ndarray, a: np.ndarray, j: np.ndarray, steps: int = 1000) -> float:
    """A valid lower bound [s] on any rest-to-rest motion along ``path`` under the free joints' limits
    ``v, a, j (nf,)``: ``max_s [t_from_rest(s) + t_to_rest(s)]`` under ``ṡ <= min_i V_i(t)/|p'_i(s)|``
    (see the module's docstring), on ``steps`` steps of s."""
    s = np.linspace(0.0, path.length, steps + 1)
    ends = np.abs(path.free_derivatives(s)[1])
    p2 = path.sup_abs_on(s[:-1], s[1:])[1]
    ds = np.diff(s)
    p1lo = np.maximum(0.0, (ends[:-1] + ends[1:] - p2 * ds[:, None]) / 2)   # |p'| >= its ends less p'' across
    tf = _from_rest(p1lo, ds, v, a, j)
    tb = _from_rest(p1lo[::-1], ds[::-1], v, a, j)[::-1]
    return float(np.max(tf + tb))


# ------------------------------------------------------------------------------- for timing_bench
#: What the optimum is, for the notes.
OPTIMUM_NOTE = (f"the optimum: timing_optimum.nlp_optimum (ipopt, {STEPS} steps, limits at the steps, started from ours; "
                "stretched until they hold on the planner's spline): an estimate, not a bound")


def estimate_optimum(arm: Any, case: Any) -> None:
    """The NLP's estimate along a benchmark case's path (its timing's one segment), into ``case.check``:
    ``optimum`` (held), ``optimum_raw``, ``optimum_util`` (the worst of the three), ``jerk_bound``
    (:func:`jerk_reach_bound`)."""
    timed = case.result.timing if case.result is not None else None
    if timed is None or not timed.success or len(timed.segments) != 1:
        return
    tm = timed.segments[0]                      # the line's one segment: a planner.timing.TimingResult
    if tm.path is None or tm.trajectory is None:
        return
    free = list(tm.path.free)
    lims = arm.v_max[free], arm.a_max[free], arm.j_max[free]
    o = nlp_optimum(tm.path, *lims, tm.trajectory)
    case.check["optimum"], case.check["optimum_raw"], case.check["optimum_util"] = o.held, o.duration, max(o.util)
    case.check["jerk_bound"] = jerk_reach_bound(tm.path, *lims)


def _stats(vals: list[float]) -> tuple[float, float, float, float, int]:
    v = np.asarray([x for x in vals if np.isfinite(x)], float)
    if not v.size:
        return math.nan, math.nan, math.nan, math.nan, 0
    return float(np.median(v)), float(np.percentile(v, 90)), float(v.min()), float(v.max()), int(v.size)


def optimum_rows(good: Any) -> list[tuple[Any, ...]]:
    """The benchmark's rows (name, value, unit, target, met, note) of the ratio to the estimate over
    the lines ``good`` (their figures), and of the estimate over the issue's bound; none without it."""
    med, p90, lo, mx, n = _stats([f["duration"] / f["optimum"] for f in good])
    if not n:
        return []
    amed, ap90, amin, amax, _ = _stats([f["optimum"] / f["lb"] for f in good])
    lb2 = [max(f["lb"], f["jerk_bound"]) for f in good]
    bmed, bp90, _, bmax, _ = _stats([f["duration"] / b for f, b in zip(good, lb2, strict=True)])
    raised = [b / f["lb"] for f, b in zip(good, lb2, strict=True) if b > f["lb"]]
    omed, op90, _, _, _ = _stats([f["optimum"] / b for f, b in zip(good, lb2, strict=True)])
    return [
        ("ratio ours / max(LB, jerk-reach bound) median", bmed, "", "", None,
         f"p90 {bp90:.4g}, max {bmax:.4g}; the jerk-reach bound (timing_optimum.jerk_reach_bound, valid: each joint's "
         f"speed from and to rest under a and j) raises LB on {len(raised)} of {len(good)} lines, median x"
         f"{float(np.median(raised)) if raised else 1.0:.4g}, max x{max(raised, default=1.0):.4g}; the NLP optimum over it: "
         f"median {omed:.4g}, p90 {op90:.4g}"),
        ("ratio ours / NLP optimum median", med, "", "", None, f"p90 {p90:.4g}, range {lo:.4g}-{mx:.4g}, over {n} lines; {OPTIMUM_NOTE}"),
        ("NLP optimum / LB median", amed, "", "", None,
         f"p90 {ap90:.4g}, range {amin:.4g}-{amax:.4g}: how far the jerk puts the optimum above the issue's bound "
         "(ours / LB <= 1.05 is out of reach on a line where this exceeds 1.05)"),
    ]
