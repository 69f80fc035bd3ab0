"""Acceptance: whole-arm clearance along the whole trajectory, samples and the motion between them.

At every sample the signed distance of every counted pair of the problem's
:class:`robot.arm_collision.ArmScene` (links, gripper, target, obstacles; self-collision) is
measured by FCL, certified by the exact support functions (a lower bound on the true distance).

Between samples the check is a **certified swept check by conservative advancement**: nothing is
assumed about the motion between two samples except what the trajectory promises, that every joint
keeps within its jerk limit ``J``. Then on an interval of length ``h`` between samples k and k+1,
``|q̈_j| ≤ A_j = max(|q̈_j,k|, |q̈_j,k+1|) + J_j h/2`` and ``|q̇_j| ≤ V_j = max(|q̇_j,k|, |q̇_j,k+1|)
+ A_j h/2``, and a point of a body moves at most at ``Σ_j V_j L_jb`` (``L_jb``: a bound on its
distance from joint j's axis, :func:`robot.arm_collision.lever_arms`). A pair's distance changes at
most at ``Σ_j V_j W_j``: for an arm body against the world ``W = L_b``; for two arm bodies on
frames ka ≤ kb, the lever arms of the one on kb about joints ka+1 .. kb only (joints 1 .. ka turn
both as one rigid body, which leaves their distance as it is). With ``S`` the largest of these over
the counted pairs, the minimum over the interval is at least ``(d_k + d_k+1 − S h)/2``. Where that
bound falls below the required clearance, the interval is halved, measuring the motion between
the samples as the verifier interpolates it: each half of the interval on the Taylor polynomial
(q, q̇, q̈) of its own sample, within ``J s³/6`` per joint of any motion within the jerk limits (s
its time from that sample). On a piece between two such points a bound holds twice: from their
distances less the lever arms times that allowance and the speed bound ``S``; from their measured
distances and the polynomial's own speed, less the larger allowance. Each piece is halved until
its bound reaches the required clearance (proved clear), a distance measured on the polynomial is
short of it (a shortfall at a concrete time: the only thing reported as "penetrate by X at t"), or
nothing can decide it: the allowance at the piece's end farther from the sample already leaves
less than the required clearance (the jerk limits let the motion stray too far between samples),
:data:`MAX_DEPTH` halvings (1/4096 of a step) or :data:`MAX_EVALUATIONS` measurements are spent —
"not proved", never a collision. So a collision cannot hide between samples, however thin the
obstacle: to pass through a plate between two samples a body must move farther than its
distances at both samples add up to, and the bound is then below zero.

The halving runs breadth first over all the intervals at once, each level's middles measured in
one batch of the scene's clearance (the same numbers as one configuration at a time); what it
found is then folded depth first, interval after interval, and the budget spent in that order,
so the report is the one a depth-first halving measuring one configuration at a time gives,
field for field, whether or not the budget runs out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from planner.core.trajectory import JointTrajectory
from robot.collision.clearance import lever_arms

if TYPE_CHECKING:
    from planner.problem.spec import Problem

#: Interval halvings before the swept check gives up on certifying an interval (1/4096 of a step).
MAX_DEPTH = 12
#: Measurements between samples one trajectory's check may spend before what is left is "not proved".
MAX_EVALUATIONS = 20_000


@dataclass(frozen=True)
class SweptReport:
    """The whole-arm clearance of a trajectory: the minimum at the samples (``sample_min`` [m], at
    ``sample_time`` [s], between ``sample_pair``), the certified minimum over the motion between
    samples (``swept_min`` [m] at ``swept_time``, ``swept_pair``; where a distance measured between
    samples is short, that distance), how many intervals needed halving (``refined``), the
    per-sample distances and pair labels (for plots and the view), the least distance measured at a
    sample or on the interpolated motion (``measured_min`` [m] at ``measured_time``,
    ``measured_pair``), a measured shortfall below the required clearance between samples
    (``shortfall``: (d [m], t [s], pair) or None) and, of the ``n_unproved`` pieces decided neither
    way, the one with the least bound (``unproved``: (t1, t2 [s], bound, allowance [m]) or None)."""

    sample_min: float
    sample_time: float
    sample_pair: str
    swept_min: float
    swept_time: float
    swept_pair: str
    refined: int
    distance: np.ndarray
    labels: tuple[str, ...]
    certified: bool
    measured_min: float = math.inf
    measured_time: float = math.nan
    measured_pair: str = ""
    shortfall: tuple[float, float, str] | None = None
    unproved: tuple[float, float, float, float] | None = None
    n_unproved: int = 0


def _speed_bounds(tr: JointTrajectory, k: Any, j_max: np.ndarray) -> np.ndarray:
    """Per joint, a bound [rad/s] on |q̇| over the interval after sample k (jerk-limited motion);
    ``k`` an index or an array of them -> ``(6,)`` or ``(n, 6)``."""
    k = np.asarray(k)
    h = np.asarray(tr.t[k + 1] - tr.t[k], dtype=float)[..., None]
    acc = np.maximum(np.abs(tr.qdd[k]), np.abs(tr.qdd[k + 1])) + 0.5 * j_max * h
    return np.maximum(np.abs(tr.qd[k]), np.abs(tr.qd[k + 1])) + 0.5 * acc * h


def _predict(tr: JointTrajectory, k: int, tau: float, j_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The configuration τ [s] after sample k, as the Taylor polynomial (q, q̇, q̈) from the nearer
    of samples k and k+1, and the bound ``J |s|³/6`` per joint on its error (s: τ from that sample)."""
    h = float(tr.t[k + 1] - tr.t[k])
    b, s = (k, tau) if tau <= 0.5 * h else (k + 1, tau - h)
    return _taylor(tr, b, s, j_max)


class _Sweep:
    """The scene, the lever arms of its pairs and the distance of a configuration, for one trajectory.

    Each counted pair's distance changes at most at ``W_p · |q̇|``: for an arm body against the
    world, its lever arms; for two arm bodies on frames ka ≤ kb, the lever arms of the one on kb
    about joints ka+1 .. kb only — joints 1 .. ka move both bodies as one, which leaves their
    distance as it is. The scene's minimum changes at most at the largest of these."""

    def __init__(self, problem: "Problem", scene: Any) -> None:
        self.scene, self.j_max = scene, problem.arm.j_max  # the jerk limit: the trajectory's promise
        L = lever_arms(getattr(scene, "arm", problem.arm), scene.bodies)  # (6, n_bodies), the kinematics placing them
        names = list(scene.bodies.names)
        frames = [b.frame for b in scene.bodies.bodies]
        rows = set()
        for a, b in scene.pairs:
            ia = names.index(a)
            if b not in names:  # the world does not move
                rows.add(tuple(L[:, ia]))
                continue
            ia, ib = sorted((ia, names.index(b)), key=lambda i: frames[i])
            w = L[:, ib].copy()
            w[:min(frames[ia], 6)] = 0.0
            rows.add(tuple(w))
        self.W = np.array(sorted(rows)) if rows else np.zeros((1, 6))  # (pairs' distinct rows, 6)
        self.WT = self.W.T  # the view speeds multiplies by
        self._allowance: dict[float, float] = {}  # |s|³ -> the scene's allowance there (points)
        self.certified = True

    def speeds(self, V: np.ndarray) -> np.ndarray:
        """Bounds [m/s] on how fast the scene's minimum distance changes, joint speeds ``V (..., 6)``."""
        return np.max(np.asarray(V) @ self.W.T, axis=-1)

    def speed(self, V: np.ndarray) -> float:
        """:meth:`speeds` of one ``V (6,)``: the same product (one vector's, whose rounding a batch's
        need not share: BLAS sums a matrix product's rows in its own order), its largest taken in
        Python where every product is finite (their sum is), else numpy's (NaN as it gives it)."""
        r = V @ self.WT
        w = r.tolist()
        return max(w) if math.isfinite(sum(w)) else float(np.max(r))

    def points(self, tr: JointTrajectory, bs: list[int], ss: list[float]) -> list["_Point"]:
        """The distances on the Taylor polynomials of samples ``bs``, ``ss`` [s] from them, measured
        in one batch (the scene's clearance is per configuration, the same numbers as one at a time),
        each with its error bound (:func:`_taylor`'s operations, elementwise, in its order)."""
        b, s = np.asarray(bs, dtype=np.int64), np.asarray(ss, dtype=float)[:, None]
        s2 = np.array([x**2 for x in ss])[:, None]  # Python's power, as _taylor takes it
        s3 = np.array([abs(x) ** 3 for x in ss])[:, None]
        Q = tr.q[b] + tr.qd[b] * s + 0.5 * tr.qdd[b] * s2
        err = self.j_max * s3 / 6.0
        d, labels, ok = _least(self.scene, Q)
        if not ok and len(bs) > 1:  # which were not certified: one at a time (each point its own flag)
            return [p for i in range(len(bs)) for p in self.points(tr, bs[i:i + 1], ss[i:i + 1])]
        e = self._allowance  # by |s|³: the intervals of a uniform grid share their points' times
        for i, c in enumerate(s3[:, 0].tolist()):
            if c not in e:
                e[c] = self.speed(err[i])
        return [_Point(x, d_, pair, e[c], ok) for x, d_, pair, c in zip(ss, d.tolist(), labels, s3[:, 0].tolist())]


class _Point(NamedTuple):
    """A time ``s`` [s] from a base sample, the distance ``d`` [m] measured at the base's Taylor
    polynomial there (``pair``) and ``e`` [m]: how far below ``d`` the true motion's distance may
    be (the pairs' lever arms times the polynomial's error bound; 0 at the sample itself); ``ok``:
    the measurement certified."""

    s: float
    d: float
    pair: str
    e: float
    ok: bool = True


def _least(scene: Any, Q: np.ndarray) -> tuple[np.ndarray, list[str], bool]:
    """The scene's least distance [m] at each configuration ``Q (N, 6)``, its pair's label and
    whether all were certified (:meth:`robot.collision.clearance.ArmScene.minimum` where the scene
    has it: the same numbers as its clearance, without a pair object per sample)."""
    if hasattr(scene, "minimum"):
        return scene.minimum(Q)
    c = scene.clearance(Q)
    return c.distance, list(c.labels), c.certified


@dataclass
class _Found:
    """What the halving of intervals found: the least certified bound (``low`` [m] at ``t_low``
    [s], ``pair_low``), the least distance measured on the interpolated motion (``meas`` at
    ``t_meas``, ``pair_meas``), a measured shortfall below the required clearance (``short``: (d,
    t, pair) or None) and, of the ``n_open`` spans proved neither clear nor short, the one with the
    least bound (``open_``: (t1 [s], t2 [s], its bound [m], how far [m] the motion may stray from the
    interpolation there), or None)."""

    low: float = math.inf
    t_low: float = math.nan
    pair_low: str = ""
    meas: float = math.inf
    t_meas: float = math.nan
    pair_meas: str = ""
    short: tuple[float, float, str] | None = None
    open_: tuple[float, float, float, float] | None = None
    n_open: int = 0

    def fold(self, o: "_Found") -> None:
        if o.low < self.low:
            self.low, self.t_low, self.pair_low = o.low, o.t_low, o.pair_low
        if o.meas < self.meas:
            self.meas, self.t_meas, self.pair_meas = o.meas, o.t_meas, o.pair_meas
        if o.short is not None and (self.short is None or o.short[0] < self.short[0]):
            self.short = o.short
        if o.open_ is not None and (self.open_ is None or o.open_[2] < self.open_[2]):
            self.open_ = o.open_
        self.n_open += o.n_open


def swept_clearance(problem: "Problem", tr: JointTrajectory, idx: np.ndarray, need: float, scene: Any,
                    coarse: frozenset[int] = frozenset()) -> SweptReport:
    """The clearance of samples ``idx`` (indices; the intervals between consecutive ones are
    checked) of ``tr`` and of the motion between them, certified down to ``need`` [m] (see the
    module docstring). ``coarse``: intervals (by their first sample) whose motion is not the
    samples' Taylor polynomial (across a seizure): bounded by the speed bound alone, never halved."""
    sw = _Sweep(problem, scene)
    idx = np.asarray(idx, dtype=np.int64)
    dist, found, ok = _least(scene, tr.q[idx])  # only the samples checked here: the others are NaN, ""
    d, names = np.full(len(tr), math.nan), [""] * len(tr)
    d[idx] = dist
    for i, label in zip(idx.tolist(), found):
        names[i] = label
    labels = tuple(names)
    k = int(idx[np.argmin(d[idx])])
    s_min, s_time, s_pair = float(d[k]), float(tr.t[k]), labels[k]
    acc, refined = _Found(meas=s_min, t_meas=s_time, pair_meas=s_pair), 0
    a = idx[:-1][np.diff(idx) == 1]  # intervals between consecutive samples
    a = a[np.isfinite(d[a]) & np.isfinite(d[a + 1])]
    if len(a):
        h = np.asarray(tr.t[a + 1] - tr.t[a], dtype=float)
        S = sw.speeds(_speed_bounds(tr, a, sw.j_max))
        low = 0.5 * (d[a] + d[a + 1] - S * h)
        pairs = [labels[i] if d[i] <= d[i + 1] else labels[i + 1] for i in a]
        short = np.flatnonzero(low < need)
        roots = _roots(sw, tr, [int(a[m]) for m in short], S[short], d, labels, coarse, need)
        budget = [MAX_EVALUATIONS]
        for m in short:
            i = int(a[m])
            if i in roots:
                refined += 1
                budget[0] -= 2  # its two middles, measured whatever is left
                sw.certified &= roots[i][0].p1.ok and roots[i][1].p0.ok
                out = _Found()
                for pc in roots[i]:
                    out.fold(_replay(sw, tr, pc, need, budget))
                acc.fold(out)
                continue
            j = i if d[i] <= d[i + 1] else i + 1  # a sample too close, or across a seizure
            if d[j] < need:  # the sample's distance is the answer there
                acc.fold(_Found(float(d[j]), float(tr.t[j]), labels[j]))
            else:
                span = (float(tr.t[i]), float(tr.t[i + 1]), float(low[m]), math.nan)
                acc.fold(_Found(float(low[m]), float(tr.t[i] + 0.5 * h[m]), pairs[m], open_=span, n_open=1))
        ok_ = np.flatnonzero(low >= need)
        if len(ok_):  # the least bound of the intervals that needed no halving
            n = int(ok_[np.argmin(low[ok_])])
            acc.fold(_Found(float(low[n]), float(tr.t[a[n]] + 0.5 * h[n]), pairs[n]))
    return SweptReport(s_min, s_time, s_pair, acc.low, acc.t_low, acc.pair_low, refined, d, labels, ok and sw.certified,
                       acc.meas, acc.t_meas, acc.pair_meas, acc.short, acc.open_, acc.n_open)


def _taylor(tr: JointTrajectory, b: int, s: float, j_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Taylor polynomial (q, q̇, q̈) of sample b, ``s`` [s] from it, and the bound ``J |s|³/6``
    per joint on how far a motion within the jerk limit can be from it."""
    q = tr.q[b] + tr.qd[b] * s + 0.5 * tr.qdd[b] * s**2
    return q, j_max * abs(s) ** 3 / 6.0


@dataclass(eq=False)
class _Piece:
    """A piece of the motion between two measured points ``p0``, ``p1`` on sample ``b``'s Taylor
    polynomial, ``depth`` halvings deep, of an interval whose speed bound is ``S`` [m/s], as
    :func:`_judge` finds it: ``found`` (its bound and its least measured distance, or a
    shortfall), ``halve`` (neither proved clear nor short, nor undecidable: to be halved while the
    budget lasts, else the span ``span`` is left open) and, once halved, its two ``kids``."""

    b: int
    S: float
    p0: _Point
    p1: _Point
    depth: int
    found: _Found = field(default_factory=_Found)
    halve: bool = False
    span: tuple[float, float, float, float] | None = None
    kids: tuple["_Piece", "_Piece"] | None = None


def _roots(sw: _Sweep, tr: JointTrajectory, ks: list[int], S: np.ndarray, d: np.ndarray, labels: tuple[str, ...],
           coarse: frozenset[int], need: float) -> dict[int, tuple[_Piece, _Piece]]:
    """The intervals after samples ``ks`` (speed bounds ``S`` [m/s]) to halve — not across a
    seizure (``coarse``), both samples at least ``need`` [m] — each as its two halves, every half
    on the Taylor polynomial of its own sample, the two measured apart at the middle; halved in
    one breadth-first pass (:func:`_grow`, each level's middles measured in one batch)."""
    todo = [(k, float(s)) for k, s in zip(ks, S) if k not in coarse and min(d[k], d[k + 1]) >= need]
    hs = [float(tr.t[k + 1] - tr.t[k]) for k, _ in todo]
    bs = [b for k, _ in todo for b in (k, k + 1)]
    mids = sw.points(tr, bs, [x for h in hs for x in (0.5 * h, -0.5 * h)])
    out: dict[int, tuple[_Piece, _Piece]] = {}
    level: list[_Piece] = []
    for n, (k, s) in enumerate(todo):
        ends = (_Point(0.0, float(d[k]), labels[k], 0.0), _Point(0.0, float(d[k + 1]), labels[k + 1], 0.0))
        out[k] = (_Piece(k, s, ends[0], mids[2 * n], 1), _Piece(k + 1, s, mids[2 * n + 1], ends[1], 1))
        level += out[k]
    _grow(sw, tr, level, need, MAX_EVALUATIONS)
    return out


def _grow(sw: _Sweep, tr: JointTrajectory, level: list[_Piece], need: float, cap: int) -> None:
    """Judge ``level`` and halve, level by level, every piece that needs it, each level's middles
    in one batch, while no more than ``cap`` measurements in all (the budget of the check, spent
    depth first by :func:`_replay`, which halves what is left past the cap one piece at a time)."""
    while level:
        _judge(sw, tr, level, need)
        todo = [pc for pc in level if pc.halve]
        if not todo or len(todo) > cap:
            return
        cap -= len(todo)
        level = _split(sw, tr, todo)


def _split(sw: _Sweep, tr: JointTrajectory, todo: list[_Piece]) -> list[_Piece]:
    """Halve each piece of ``todo`` at its middle (measured, all in one batch): their kids."""
    mids = sw.points(tr, [pc.b for pc in todo], [0.5 * (pc.p0.s + pc.p1.s) for pc in todo])
    out: list[_Piece] = []
    for pc, pm in zip(todo, mids):
        pc.kids = (_Piece(pc.b, pc.S, pc.p0, pm, pc.depth + 1), _Piece(pc.b, pc.S, pm, pc.p1, pc.depth + 1))
        out += pc.kids
    return out


def _judge(sw: _Sweep, tr: JointTrajectory, pieces: list[_Piece], need: float) -> None:
    """The least clearance of each piece's motion, between ``p0`` and ``p1`` (times from sample b,
    on its Taylor polynomial): proved at least ``need`` [m], a distance measured on the polynomial
    short of it, nothing can decide (the bound at the end farther from the sample — its measured
    distance less the polynomial's error bound there — already short of ``need``, or
    :data:`MAX_DEPTH` halvings), else to be halved. The bound is the larger of two: from the ends'
    bounds and the motion's speed bound ``S`` [m/s]; from the ends' measured distances and the
    polynomial's own speed, less the larger error bound (the polynomial's |q̇| at both ends, of
    all pieces at once, elementwise: the numbers one piece at a time gives)."""
    b = np.array([pc.b for pc in pieces], dtype=np.int64)
    s0 = np.array([pc.p0.s for pc in pieces])[:, None]
    s1 = np.array([pc.p1.s for pc in pieces])[:, None]
    qd, qdd = tr.qd[b], tr.qdd[b]
    VT = np.maximum(np.abs(qd + qdd * s0), np.abs(qd + qdd * s1))
    for n, pc in enumerate(pieces):
        p0, p1 = pc.p0, pc.p1
        t0, dt = float(tr.t[pc.b]), abs(p1.s - p0.s)
        low = max(0.5 * (p0.d - p0.e + p1.d - p1.e - pc.S * dt), 0.5 * (p0.d + p1.d - sw.speed(VT[n]) * dt) - max(p0.e, p1.e))
        m = p0 if p0.d <= p1.d else p1
        out = pc.found = _Found(low, t0 + 0.5 * (p0.s + p1.s), m.pair, m.d, t0 + m.s, m.pair)
        if m.d < need:  # measured short: that distance at that time is the answer (no bound is)
            out.low, out.t_low, out.short = m.d, t0 + m.s, (m.d, t0 + m.s, m.pair)
            continue
        if low >= need:
            continue
        far = p0 if abs(p0.s) >= abs(p1.s) else p1
        pc.span = (t0 + min(p0.s, p1.s), t0 + max(p0.s, p1.s), low, far.e)
        if far.d - far.e < need or pc.depth >= MAX_DEPTH:
            out.open_, out.n_open = pc.span, 1
        else:
            pc.halve = True


def _replay(sw: _Sweep, tr: JointTrajectory, pc: _Piece, need: float, budget: list[int]) -> _Found:
    """What piece ``pc`` and its kids found, folded depth first (the first half before the second),
    the budget of :data:`MAX_EVALUATIONS` spent in that order: a piece to halve once it is spent is
    left open (so the answer does not depend on how far :func:`_grow` halved ahead)."""
    if not pc.halve:
        return pc.found
    if budget[0] <= 0:
        pc.found.open_, pc.found.n_open = pc.span, 1
        return pc.found
    budget[0] -= 1
    if pc.kids is None:  # past _grow's cap: this one now
        _judge(sw, tr, _split(sw, tr, [pc]), need)
    assert pc.kids is not None
    sw.certified &= pc.kids[0].p1.ok
    out = _replay(sw, tr, pc.kids[0], need, budget)
    out.fold(_replay(sw, tr, pc.kids[1], need, budget))
    return out
