"""The LP scheme: one linear program (HiGHS) in the squared path speeds ``x_i = ṡ²`` [rad²/s²] at
gridpoints ``s_i`` that a jerk-limited guess passes every τ seconds.

The LP's reference has constant ``s̈ = u_i = (x_{i+1} − x_i) / (2 D_i)`` on every interval
``D_i = s_{i+1} − s_i`` and every interval lasts at least τ; its moving average over τ (a
:class:`FilteredProfile`) turns each jump of ``u`` into exactly one ramp of jerk ``Δu/τ``, and a
second average over ``options.lp_smoothing``·τ makes the jerk continuous. Where the intervals last
longer than τ (up to ~1.25 τ mid-motion: the guess is faster than the LP there) the first average's
jerk pulses between the ramp's and 0, which the second only damps (paper case 2's line: a median
jump of 6 % of joint 1's limit between samples); so the reference is first moved onto uniform
knots (:func:`~.profiles.uniform_reference`, ``options.lp_uniform_knots``), where every ramp meets
the next (median jump 0.2 %); the plain average is kept only when that one misses a limit and the
plain one does not, or both miss and the plain one needs less stretching. Rows: the
velocity limits and TOPP-RA's profile (as bounds on x), the acceleration limits at both ends of
every interval, the jerk of every ramp including the coupling ``ṡ(3p''s̈ + p'''ṡ²)``, every
interval at least τ long (tangents of √x, conservative). The jerk rows keep the coupling's sign
(:func:`_signed_rows`): the ramp's jerk is linear in the gridpoint's speed σ once x is fixed, so it
is held at σ = TOPP-RA's speed (above ṡ) and at σ = 0, with the terms' spread over the ramp (p'
by p'', ũ between its two values, p''' over its pieces' range) added; the triangle rows
``|p'||Δu|/τ + |coupling| <= j`` that came before (:func:`_triangle_rows`) forbade ramps the arm
can take wherever the coupling pulls against the ramp (the bench's random lines: 1.162 -> 1.127
times the lower bound, median). Objective: max Σ x_i·Δs_i. ``|p'|`` in the velocity bounds is the
exact sup over the two intervals a ramp can touch."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from .core import Candidate, ProfileCheck, SchemeFailure, Setup, check_profile
from .options import TimingStatus
from .profiles import FilteredProfile, ReferenceProfile, uniform_reference

_TINY = 1e-300


@dataclass
class _Grid:
    """The LP's gridpoints and what the rows need there. ``s, shat`` ``(N,)``: gridpoints [rad] and
    the guess's speed [rad/s] (tangent points of √x); ``D (n,)`` intervals [rad]; ``tau`` [s];
    ``p1, p2, p3`` ``(N, nf)``: path derivatives at the gridpoints; ``P1, P2, P3`` ``(N, nf)``:
    their exact sups on the two neighbouring intervals; ``p3lo, p3hi`` ``(N, nf)``: the range of
    p''' there; ``xub (N,)``: upper bounds on x; ``sbar (N,)``: TOPP-RA's speed; ``v, a, j``
    ``(nf,)``: the limits shrunk by the margin; ``span (N,)``: the longer interval beside each
    gridpoint."""

    s: np.ndarray
    shat: np.ndarray
    D: np.ndarray
    tau: float
    p1: np.ndarray
    p2: np.ndarray
    p3: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    P3: np.ndarray
    p3lo: np.ndarray
    p3hi: np.ndarray
    xub: np.ndarray
    sbar: np.ndarray
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    span: np.ndarray

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.D)


class _Rows:
    """The LP's inequality rows ``A x <= b`` as COO triplets over the gridpoints 0..n (x_0 = v0²
    and x_n = 0 are fixed and moved to the right-hand side by :meth:`matrix`)."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.rhs: list[np.ndarray] = []
        self.count = 0

    def add(self, terms: list[tuple[np.ndarray, np.ndarray]], b: np.ndarray) -> None:
        """Rows ``Σ_terms val·x[col] <= b``, one per entry of ``b``; each term is ``(cols, vals)``."""
        r = np.arange(self.count, self.count + len(b))
        for c, val in terms:
            self.rows.append(r)
            self.cols.append(np.asarray(c))
            self.vals.append(np.asarray(val, dtype=np.float64))
        self.rhs.append(np.asarray(b, dtype=np.float64))
        self.count += len(b)

    def matrix(self, n: int, v0: float) -> tuple[sp.csc_matrix, np.ndarray]:
        """``(A, b)`` over the free unknowns ``x_1 .. x_{n-1}``."""
        R, C, V, b = (np.concatenate(z) for z in (self.rows, self.cols, self.vals, self.rhs))
        inside = (C >= 1) & (C <= n - 1)
        first = C == 0
        b = b - np.bincount(R[first], weights=V[first] * v0 * v0, minlength=self.count)
        A = sp.csc_matrix((V[inside], (R[inside], C[inside] - 1)), shape=(self.count, n - 1))
        return A, b


def lp_scheme(st: Setup, lb_ref: ReferenceProfile, margin: float | None = None, tau_min: float = 0.0,
              signed: bool = True) -> Candidate | None:
    """The LP's candidate (None when the grid degenerates), with limits shrunk by ``margin``
    (default ``options.margin``) and ramps at least ``tau_min`` [s] long; ``signed``: the jerk rows
    of :func:`_signed_rows`, else those of :func:`_triangle_rows`."""
    g = _grid(st, lb_ref, st.opts.margin if margin is None else margin, tau_min)
    if g is None:
        return None
    rows = _Rows()
    ug = _acceleration_rows(rows, st, g)
    _jerk_rows(rows, st, g, ug, signed)
    _duration_rows(rows, st, g)
    x = _solve(rows, st, g)
    sd = np.sqrt(x)
    vs = sd[:-1] + sd[1:]
    if np.any(vs <= 0):
        return None
    dt = 2 * g.D / vs
    ref = ReferenceProfile(t=np.concatenate([[0.0], np.cumsum(dt)]), s=g.s, v=sd, u=(x[1:] - x[:-1]) / (2 * g.D))
    fil = FilteredProfile(ref, g.tau, st.v0, st.path.length, g.tau * st.opts.lp_smoothing)
    smooth = _smoothed(st, ref, g.tau) if st.opts.lp_uniform_knots else None
    c = None if smooth is None else Candidate("lp", smooth, check_profile(st, smooth), window=smooth.tau, plain=fil)
    if c is not None and c.check.ok(st.opts.limit_tol):
        return c
    out = Candidate("lp", fil, check_profile(st, fil), window=g.tau)
    if c is not None and not out.check.ok(st.opts.limit_tol) and c.check.resolved and out.check.resolved \
            and _stretch_needed(c.check) < _stretch_needed(out.check):
        return c                  # both miss a limit by a little: the one that needs less stretching
    return out


def _stretch_needed(chk: ProfileCheck) -> float:
    """The time scaling ``k`` that would bring every limit of a checked profile within bounds
    (velocity, acceleration, jerk and torque scale as 1/k, 1/k², 1/k³, about 1/k²)."""
    return max(chk.rv, math.sqrt(max(chk.ra, chk.rt, 0.0)), max(chk.rj, 0.0) ** (1.0 / 3.0))


def _smoothed(st: Setup, ref: ReferenceProfile, tau: float) -> FilteredProfile | None:
    """The LP's reference ``ref`` on uniform knots (:func:`uniform_reference`: its intervals last
    from τ to ~1.25 τ, so the plain average's jerk pulses), averaged over their spacing τ' and then
    over what remains of both windows ``τ(1 + lp_smoothing)`` (the run-up was planned for them, and
    the motion lasts as long); None when it cannot be built or τ' - τ exceeds the second window."""
    uni = uniform_reference(ref, tau, st.v0)
    if uni is None:
        return None
    tp = float(uni.t[1])
    w = tau * (1 + st.opts.lp_smoothing)
    if tp > w:
        return None
    return FilteredProfile(uni, tp, st.v0, st.path.length, w - tp)


def _gridpoints(st: Setup, lb_ref: ReferenceProfile, tau_min: float) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Where a jerk-limited guess (TOPP-RA's profile averaged over max a/j) is every τ: ``(s, shat,
    tau)``, or None when fewer than 3 points remain. The guess is stretched when ``tau_min`` [s]
    asks for longer ramps, or when its n intervals would last less than
    ``options.min_motion_periods`` periods."""
    L, v0, opts = st.path.length, st.v0, st.opts
    guess = FilteredProfile(lb_ref, float(np.max(st.a / st.j)), v0, L)
    n = int(np.clip(round(guess.end / max(opts.lp_spacing, tau_min)), 8, opts.lp_max_intervals))
    tau0 = guess.end / n
    tau = max(tau0, tau_min, opts.min_motion_periods * st.h / n)     # n intervals of at least τ
    k = tau / tau0                                   # the guess stretched by k: s(t/k)
    s_start = v0 * tau * (1 + opts.lp_smoothing) / 2
    gs, gsd, _, _ = guess.eval((np.arange(1, n - 1) + 0.5) * tau0)   # the reference leads its average by τ/2
    gsd = gsd / k
    ok = (gs > s_start + v0 * tau) & (gs < L)
    s = np.concatenate([[s_start], gs[ok], [L]])
    shat = np.concatenate([[v0], gsd[ok], [0.0]])
    gap = 1e-9 * max(1.0, L)
    good = np.ones(len(s), dtype=bool)
    good[1:-1] = (np.diff(s[:-1]) > gap) & (L - s[1:-1] > gap)
    if int(np.sum(good)) < 3 or not s_start < L:
        return None
    return s[good], shat[good], tau


def _grid(st: Setup, lb_ref: ReferenceProfile, margin: float, tau_min: float) -> _Grid | None:
    """The gridpoints with the path's derivatives, their sups, and the bounds on x."""
    found = _gridpoints(st, lb_ref, tau_min)
    if found is None:
        return None
    s, shat, tau = found
    v0 = st.v0
    v, a, j = st.v * (1 - margin), st.a * (1 - margin), st.j * (1 - margin)
    _, p1, p2, p3 = st.path.free_derivatives(s)
    lo = np.concatenate([[s[0]], s[:-1]])
    hi = np.concatenate([s[1:], [s[-1]]])
    P1, P2, P3 = st.path.sup_abs_on(lo, hi)
    p3lo, p3hi = st.path.third_range_on(lo, hi)
    xbar = np.interp(s, lb_ref.s, lb_ref.v ** 2)
    xbar[0] = v0 * v0
    with np.errstate(over="ignore"):
        xvel = np.min((v / np.maximum(P1, _TINY)) ** 2, axis=1)
    if v0 * v0 > xvel[0] * (1 + 1e-12):
        raise SchemeFailure(TimingStatus.INFEASIBLE_START, f"the start speed {v0:g} rad/s makes a joint exceed its velocity limit")
    D = np.diff(s)
    return _Grid(s=s, shat=shat, D=D, tau=tau, p1=p1, p2=p2, p3=p3, P1=P1, P2=P2, P3=P3, p3lo=p3lo, p3hi=p3hi,
                 xub=np.minimum(xbar, xvel), sbar=np.sqrt(np.maximum(xbar, 0.0)), v=v, a=a, j=j,
                 span=np.maximum(np.concatenate([[0.0], D]), np.concatenate([D, [0.0]])))


def _acceleration_rows(rows: _Rows, st: Setup, g: _Grid) -> np.ndarray:
    """The acceleration limits at both ends of every interval (rows that cannot bind are left
    out). Returns ``Ug (N,)``, a bound on |s̈| [rad/s²] at each gridpoint."""
    ar = np.arange(g.n)
    inv2D = 0.5 / g.D
    A1 = np.abs(g.p1)
    with np.errstate(divide="ignore", invalid="ignore"):
        Ug: np.ndarray = np.min((st.a + np.abs(g.p2) * g.xub[:, None]) / np.maximum(A1, _TINY), axis=1)
    Ui = np.minimum(Ug[ar], Ug[ar + 1])
    for k in (0, 1):
        pk = ar + k
        need = A1[pk] * Ui[:, None] + np.abs(g.p2[pk]) * g.xub[pk, None] > g.a        # (n, nf)
        ii, jj = np.nonzero(need)
        if not len(ii):
            continue
        pp = ii + k
        c0 = -g.p1[pp, jj] * inv2D[ii] + g.p2[pp, jj] * (k == 0)
        c1 = g.p1[pp, jj] * inv2D[ii] + g.p2[pp, jj] * (k == 1)
        for sg in (1.0, -1.0):
            rows.add([(ii, sg * c0), (ii + 1, sg * c1)], g.a[jj])
    return Ug


def _jerk_rows(rows: _Rows, st: Setup, g: _Grid, Ug: np.ndarray, signed: bool) -> None:
    """The jerk of the ramp at every gridpoint (``u_{-1} = 0`` before the start, ``u_n = 0`` after
    the end): where the coupling ``ṡ(3p''ũ + p'''x)`` is small, one pair of rows with its bound
    folded into ``|p'||Δu|/τ``; elsewhere :func:`_signed_rows` (``signed``) or
    :func:`_triangle_rows`."""
    n, tau, j = g.n, g.tau, g.j
    N = n + 1
    inv2D = 0.5 / g.D
    G = np.arange(N)
    cu, cum = np.zeros((N, 3)), np.zeros((N, 3))        # u_i and u_{i-1} on (x_{i-1}, x_i, x_{i+1})
    cu[:n, 1], cu[:n, 2] = -inv2D, inv2D
    cum[1:, 0], cum[1:, 1] = -inv2D, inv2D
    idx = np.stack([G - 1, G, G + 1], axis=1)
    Um = np.maximum(Ug, np.concatenate([[0.0], Ug[:-1]]))
    coup = g.sbar[:, None] * (3 * g.P2 * Um[:, None] + g.P3 * g.xub[:, None])    # bound on the coupling term
    small = coup <= st.opts.lp_coupling_fold * j
    with np.errstate(divide="ignore", invalid="ignore"):
        # elsewhere the signed rows' bound at speed 0, (|p'| + p''·span)|Δu|/τ <= j, joins the pair too
        at_rest = j / np.maximum(np.minimum(g.P1, np.abs(g.p1) + g.P2 * g.span[:, None]), _TINY) if signed else np.inf
        lim = np.where(small, (j - coup) / np.maximum(g.P1, _TINY), at_rest)
    dlim = np.min(lim, axis=1) * tau
    sel = G[np.isfinite(dlim)]
    for sg in (1.0, -1.0):
        rows.add([(idx[sel, m], sg * (cu - cum)[sel, m]) for m in range(3)], dlim[sel])
    gi, jj = np.nonzero(~small)
    if len(gi):
        (_signed_rows if signed else _triangle_rows)(rows, g, gi, jj, cu[gi], cum[gi], idx[gi])


def _signed_rows(rows: _Rows, g: _Grid, gi: np.ndarray, jj: np.ndarray, cu: np.ndarray, cum: np.ndarray,
                 idx: np.ndarray) -> None:
    """The jerk rows of the pairs (gridpoint ``gi``, joint ``jj``), signed: at the gridpoint's speed
    σ the ramp's jerk ``p'Δu/τ + σ(3p''ũ + p'''x)`` is linear in σ, so it is bounded by its values
    at σ = sbar (TOPP-RA's speed, above ṡ) and at σ = 0. At sbar: the signed terms at the gridpoint
    with ũ in the middle of the ramp, ± how far p' (by p'' over the ramp), ũ (half the jump) and
    p''' (the range of its pieces on the ramp) can move them; at 0, ``(|p'| + p''·span)|Δu|/τ``, is
    in :func:`_jerk_rows`' pair of rows per gridpoint."""
    tau, j, dcu = g.tau, g.j, cu - cum
    span = g.span[gi]
    sb, p2 = g.sbar[gi], g.p2[gi, jj]
    p3c, p3e = 0.5 * (g.p3hi + g.p3lo)[gi, jj], 0.5 * (g.p3hi - g.p3lo)[gi, jj]
    lin = (g.p1[gi, jj] / tau)[:, None] * dcu + (1.5 * sb * p2)[:, None] * (cu + cum)
    lin[:, 1] += sb * p3c
    spread = (g.P2[gi, jj] * span / tau + 1.5 * sb * np.abs(p2))[:, None] * dcu
    e3 = np.zeros_like(lin)
    e3[:, 1] = sb * p3e                                       # x >= 0
    for c in (lin + spread + e3, lin - spread + e3, -lin + spread + e3, -lin - spread + e3):
        rows.add([(idx[:, m], c[:, m]) for m in range(3)], j[jj])


def _triangle_rows(rows: _Rows, g: _Grid, gi: np.ndarray, jj: np.ndarray, cu: np.ndarray, cum: np.ndarray,
                   idx: np.ndarray) -> None:
    """The jerk rows of the pairs (gridpoint ``gi``, joint ``jj``) by the triangle inequality:
    ``|p'||Δu|/τ + |sbar(3p''ũ + p'''x)| <= j`` for ũ = u_{i-1} and u_i, with ``|p'|`` its sup over
    the ramp and p'', p''' at the gridpoint (the scheme before the signed rows)."""
    jump = g.P1[gi, jj, None] * (cu - cum) / g.tau
    for ut in (cum, cu):
        w = g.sbar[gi, None] * 3 * g.p2[gi, jj, None] * ut
        w[:, 1] += g.sbar[gi] * g.p3[gi, jj]
        for c in (jump + w, jump - w, -jump + w, -jump - w):
            rows.add([(idx[:, m], c[:, m]) for m in range(3)], g.j[jj])


def _duration_rows(rows: _Rows, st: Setup, g: _Grid) -> None:
    """Every interval lasts at least τ: ``√x_i + √x_{i+1} <= 2 D_i / τ``, with the tangent bound
    ``√x <= x/(2c) + c/2`` (x_0 and x_n are fixed: exact roots there)."""
    ar = np.arange(g.n)
    D, tau, v0 = g.D, g.tau, st.v0
    cpt = np.maximum(np.minimum(g.shat, g.sbar), 1e-9)
    cpt[1:-1] = np.minimum(cpt[1:-1], np.minimum(D[:-1], D[1:]) / tau)
    ci, cn = 0.5 / cpt[ar], 0.5 / cpt[ar + 1]
    bt = 2 * D / tau - cpt[ar] / 2 - cpt[ar + 1] / 2
    ci[0], bt[0] = 0.0, bt[0] + cpt[0] / 2 - v0
    cn[-1], bt[-1] = 0.0, bt[-1] + cpt[-1] / 2
    rows.add([(ar, ci), (ar + 1, cn)], bt)


def _solve(rows: _Rows, st: Setup, g: _Grid) -> np.ndarray:
    """The LP's solution: the squared speeds ``x (N,)`` including the fixed ends."""
    n, v0 = g.n, st.v0
    A, b = rows.matrix(n, v0)
    wgt = 0.5 * (g.D[:-1] + g.D[1:])
    res = linprog(-wgt / wgt.max(), A_ub=A, b_ub=b, bounds=np.stack([np.zeros(n - 1), g.xub[1:-1]], axis=1),
                  method="highs-ds", options={"presolve": False})
    if res.status != 0 or res.x is None:
        raise SchemeFailure(TimingStatus.NOT_CONVERGED, f"the LP found no profile ({res.message})")
    return np.concatenate([[v0 * v0], np.clip(res.x, 0.0, None), [0.0]])
