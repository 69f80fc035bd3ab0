"""The fault-tolerance angle γ: every rotation of the target about a tool axis that the locked arm
reaches exactly (paper §"Fault-tolerant planning based on the inverse solution of 6-DOF").

T'(γ) = T · R_axis(γ) (post-multiplied, erratum E3). On each of the 6-DOF IK's 8 branches the
locked joint's angle is a smooth function q_j(γ) wherever the branch exists; the roots are the γ with
q_j(γ) = θ (mod 2π). They are found by

1. evaluating every branch on a grid (a compiled parallel loop; no Python loop over grid points);
2. subdividing any interval where a branch moves fast (|Δq_j| > :data:`MAX_STEP`, near wrist
   singularities) and locating each branch's ends (where the elbow runs out of reach) by bisection,
   so every bracket lies on one continuous piece of curve;
3. bracketing sign changes of wrap(q_j − θ), and examining every local extremum of |q_j − θ| that
   a parabola through its neighbours says could touch zero (double roots and close pairs);
4. refining each bracket by safeguarded regula falsi (Illinois) to |q_j − θ| ≤ ``tol``, then setting
   q_j := θ bit for bit and confirming by FK that the pose T'(γ) is reached.

Wrist-flip pairs share q1..q3, so for joints 1–3 each root appears on both members of the pair
(two distinct joint vectors); for joints 4–6 every branch has its own curve. The compiled kernels
of these steps are in :mod:`.gamma_kernels`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from robot.ik.solutions import to_limits
from robot.model.branch import BRANCHES, Branch
from robot.model.family import KIND, PI, TWO_PI, UR
from robot.model.kinematics import EXACT_TOL
from robot.model.spatial import AXES, pose_error, rot_axis

from .gamma_cell import solve_cell
from .gamma_kernels import branch_at, branch_end, extremum, joint_at, refine_root, sweep_joint, wrap_pi
from .gamma_limits import FLAT_TOL, GRID, MAX_STEP, TIE_GAMMA, TIE_MANIPULABILITY, TIE_MANIPULABILITY_ABS

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

__all__ = ["AXES", "GammaRoot", "GammaRoots", "solve_gamma", "roots_on_grid", "grid_for", "pick_smallest", "with_manipulability"]


# ------------------------------------------------------------------------------------ results
@dataclass(frozen=True, eq=False)
class GammaRoot:
    """One exact fault-tolerance angle: ``gamma`` [rad], joints ``q (6,)`` [rad] with the locked
    joint bit-exact, the IK ``branch``, ``double`` for a tangency (q_j just touches θ), and the FK
    check against T'(γ): ``position_error`` [m], ``orientation_error`` [rad]."""

    gamma: float
    q: np.ndarray
    branch: Branch | None  # None for arms with no closed form (no branches)
    double: bool
    residual: float  # |q_j(γ) − θ| before q_j is set to θ [rad]
    position_error: float
    orientation_error: float
    within_limits: bool
    #: ``(lo, hi)`` [rad] when this root stands for a continuum: every γ in it works (see :class:`GammaRoots`).
    interval: tuple[float, float] | None = None
    #: The locked arm's manipulability at ``q`` (the 6×5 Jacobian's, :meth:`Kinematics.manipulability`).
    manipulability: float = math.nan


@dataclass(frozen=True, eq=False)
class GammaRoots:
    """Every root of one target on every branch, sorted by |γ|; ``gamma_range`` [rad] searched.

    Where turning the target about the axis does not move the locked joint at all (the axis passes
    through the wrist centre with a proximal joint locked, say), a branch whose locked joint already
    sits at θ works for *every* γ of an interval: such a continuum is reported once, as
    ``intervals`` ``(lo, hi, branch)`` [rad], and stands in ``roots`` by its γ of smallest |γ|
    (with ``interval`` set), not by grid samples.
    """

    roots: tuple[GammaRoot, ...]
    joint: int
    angle: float
    axis: str
    gamma_range: tuple[float, float]
    intervals: tuple[tuple[float, float, Branch | None], ...] = ()

    def __len__(self) -> int:
        return len(self.roots)

    @property
    def gamma(self) -> np.ndarray:
        return np.array([r.gamma for r in self.roots])

    @property
    def q(self) -> np.ndarray:
        return np.array([r.q for r in self.roots]).reshape(-1, 6)

    def smallest(self, within_limits: bool = True) -> GammaRoot | None:
        """The root with the smallest |γ| (inside the joint limits by default), ties broken by
        :func:`pick_smallest`; None if there is none."""
        rs = [r for r in self.roots if r.within_limits or not within_limits]
        if not rs:
            return None
        b = [-1 if r.branch is None else BRANCHES.index(r.branch) for r in rs]
        return rs[pick_smallest([r.gamma for r in rs], b, [r.manipulability for r in rs])]


def pick_smallest(gamma: Sequence[float], branch: Sequence[int], manipulability: Sequence[float]) -> int:
    """The index of the chosen root among candidates ``(M,)``: the smallest |γ|; of roots whose |γ|
    is within :data:`TIE_GAMMA` of it, the larger locked-arm manipulability (within a fraction
    :data:`TIE_MANIPULABILITY`, or :data:`TIE_MANIPULABILITY_ABS`: a tie); then the branch first in :data:`robot.BRANCHES` order
    (``branch`` its index, −1 for none: after every labelled one); then the first given."""
    a = [math.inf if math.isnan(x) else abs(x) for x in map(float, gamma)]  # the rule of pick_smallest_rows, for one row
    least = min(a)
    cand = [x <= least + TIE_GAMMA for x in a]
    m = [float(v) if c and not math.isnan(v) else -math.inf for c, v in zip(cand, map(float, manipulability), strict=True)]
    top = max(m)
    if math.isfinite(top):
        slack = max(TIE_MANIPULABILITY * abs(top), TIE_MANIPULABILITY_ABS)
        cand = [c and v >= top - slack for c, v in zip(cand, m, strict=True)]
    n = len(BRANCHES)
    key = [(n if b < 0 else b) if c else n + 1 for c, b in zip(cand, map(int, branch), strict=True)]
    return key.index(min(key))


def pick_smallest_rows(gamma: np.ndarray, branch: np.ndarray, manipulability: np.ndarray) -> np.ndarray:
    """:func:`pick_smallest` for each row of ``(R, M)`` arrays (NaN γ: no candidate): ``(R,)`` indices."""
    a = np.where(np.isnan(gamma), np.inf, np.abs(gamma))
    cand = a <= a.min(axis=1, keepdims=True) + TIE_GAMMA
    m = np.where(cand & ~np.isnan(manipulability), manipulability, -np.inf)
    top = m.max(axis=1, keepdims=True)
    by_m = cand & (m >= top - np.maximum(TIE_MANIPULABILITY * np.abs(top), TIE_MANIPULABILITY_ABS))
    cand = np.where(np.isfinite(top), by_m, cand)
    key = np.where(cand, np.where(branch < 0, len(BRANCHES), branch), len(BRANCHES) + 1)
    return np.argmin(key, axis=1)


# ------------------------------------------------------------------------------------ driver
def grid_for(gamma_range: tuple[float, float], n: int) -> tuple[np.ndarray, bool]:
    """The γ grid (rad) and whether it wraps around (the full turn)."""
    lo, hi = gamma_range
    periodic = hi - lo >= TWO_PI - 1e-12
    if periodic:
        return lo + TWO_PI * np.arange(n) / n, True
    return np.linspace(lo, hi, max(2, int(math.ceil(n * (hi - lo) / TWO_PI)) + 1)), False


def solve_gamma(arm: "Kinematics", joint: int, angle: float, T: np.ndarray, axis: str = "x", *,
                gamma_range: tuple[float, float] = (-PI, PI), grid: int = GRID, tol: float = 1e-12) -> GammaRoots:
    """Every γ in ``gamma_range`` at which ``arm`` with ``joint`` (1..6) locked at ``angle`` [rad]
    reaches ``T · R_axis(γ)`` exactly; see the module doc."""
    A = np.ascontiguousarray(arm.kernel_base_inv @ T)
    g, periodic = grid_for(gamma_range, grid)
    qj, ok = sweep_joint(arm.kernel_constants, A, AXES[axis], g, joint - 1)
    return roots_on_grid(arm, joint, angle, T, axis, g, qj, ok, periodic, gamma_range, tol)


def roots_on_grid(arm: "Kinematics", joint: int, angle: float, T: np.ndarray, axis: str, g: np.ndarray, qj: np.ndarray,
                  ok: np.ndarray, periodic: bool, gamma_range: tuple[float, float], tol: float = 1e-12, *,
                  compiled: bool = True) -> GammaRoots:
    """The roots from an existing grid evaluation (``g (G,)``, the locked joint's DH angles ``qj (G, 8)``
    and ``ok (G, 8)`` from :func:`sweep_joint`, or a column of :func:`sweep_kernel`'s); ``periodic``
    grids cover the full turn without repeating its end.

    A root is returned only if it is confirmed exact: |q_j(γ) − θ| ≤ 1e3·``tol`` and FK within 1e-9 m
    and rad of T'(γ) (:data:`robot.model.kinematics.EXACT_TOL`). The compiled cell
    (:mod:`.gamma_cell`) answers unless a branch stays at θ (a continuum); ``compiled=False`` runs
    the same steps in Python throughout (the reference the compiled cell is tested against).
    """
    K = arm.kernel_constants
    ax = AXES[axis]
    j = joint - 1
    th_dh = arm.kernel_angle(joint, angle)
    A = np.ascontiguousarray(arm.kernel_base_inv @ T)
    paired = _wrist_pairs_share(arm, j)
    fast = _compiled_roots(arm, joint, angle, th_dh, T, A, ax, g, qj, ok, periodic, paired, tol) if compiled else None
    if fast is not None:
        return GammaRoots(tuple(fast), joint, angle, axis, (float(gamma_range[0]), float(gamma_range[1])))
    branches = range(0, 8, 2) if paired else range(8)
    found: list[tuple[float, int, bool, float]] = []
    spans: list[tuple[float, float, int]] = []
    for b in branches:
        runs, flat = _flat_runs(K, A, ax, b, j, th_dh, g, qj[:, b], ok[:, b], periodic, tol)
        spans.extend(runs)
        if flat:  # the branch is one continuum: no isolated root is left to find
            continue
        found.extend(r for r in _branch_roots(K, A, ax, b, j, th_dh, g, qj[:, b], ok[:, b], periodic, tol, _in_runs(g, runs))
                     if not any(lo - 1e-9 <= r[0] + s <= hi + 1e-9 for lo, hi, _ in runs for s in (0.0, TWO_PI)))
    intervals, reps = _interval_roots_of(arm, j, angle, K, A, ax, spans, T, axis, paired)
    roots = list(reps)
    seen: list[tuple[int, float]] = []
    for gam, b, double, res in found:
        members = (b, b + 1) if paired else (b,)
        for bb in members:
            gw = float(wrap_pi(gam)) if periodic else gam
            if any(bb == sb and abs(wrap_pi(gw - sg)) < 1e-9 for sb, sg in seen):
                continue
            seen.append((bb, gw))
            r = _make_root(arm, j, angle, K, A, ax, bb, gw, double, res, T, axis)
            if r.residual <= 1e3 * tol and r.position_error <= EXACT_TOL and r.orientation_error <= EXACT_TOL:
                roots.append(r)
    roots.sort(key=lambda r: (abs(r.gamma), r.gamma, BRANCHES.index(r.branch)))
    return GammaRoots(with_manipulability(arm, joint, roots), joint, angle, axis, (float(gamma_range[0]), float(gamma_range[1])),
                      intervals)


def _compiled_roots(arm, joint, angle, th_dh, T, A, ax, g, qj, ok, periodic, paired, tol) -> list[GammaRoot] | None:
    """The roots from the compiled cell (:func:`.gamma_cell.solve_cell`), sorted by |γ|; None where
    a branch stays at θ (a continuum) or the cell holds more than it keeps: the Python path answers."""
    m = arm.model.dh
    flat, n, rg, rb, rq, rin, rd, rres, rpe, roe, rman = solve_cell(
        arm.kernel_constants, A, np.ascontiguousarray(T, dtype=np.float64), ax, joint - 1, th_dh, float(angle), g, qj, ok,
        periodic, paired, tol, EXACT_TOL, m.offset, m.direction, arm.q_min, arm.q_max, False)
    if flat:
        return None
    roots = [GammaRoot(float(rg[i]), rq[i].copy(), BRANCHES[int(rb[i])], bool(rd[i]), float(rres[i]), float(rpe[i]),
                       float(roe[i]), bool(rin[i]), None, float(rman[i])) for i in range(n)]
    roots.sort(key=lambda r: (abs(r.gamma), r.gamma, BRANCHES.index(r.branch)))
    return roots


def with_manipulability(arm: "Kinematics", joint: int, roots: list[GammaRoot]) -> tuple[GammaRoot, ...]:
    """``roots`` with their locked-arm manipulability (one batched Jacobian)."""
    if not roots:
        return ()
    m = arm.manipulability(np.array([r.q for r in roots]), locked_joint=joint)
    return tuple(replace(r, manipulability=float(v)) for r, v in zip(roots, m, strict=True))


def _flat_runs(K, A, ax, b, j, th_dh, g, qj, ok, periodic, tol):
    """The continua of one branch: ``([(lo, hi, b), ...], whole)`` — runs of ≥ 3 grid nodes where
    |q_j − θ| ≤ :data:`FLAT_TOL`, each end pushed by bisection to where the branch stops existing or
    leaves the tolerance; ``whole`` when the run is the branch's every node (no isolated roots left)."""
    d = np.abs(np.mod(qj - th_dh + PI, TWO_PI) - PI)
    flat = ok & (d <= FLAT_TOL)
    n = len(g)
    if flat.sum() < 3:
        return [], False
    if periodic and flat.all():
        return [(float(g[0]), float(g[0] + TWO_PI), b)], True
    runs = []
    i = 0
    start = int(np.argmin(flat)) if periodic else 0  # a periodic grid is walked from a node off the runs
    order = [(start + k) % n for k in range(n)] if periodic else list(range(n))
    while i < n:
        if not flat[order[i]]:
            i += 1
            continue
        k = i
        while k + 1 < n and flat[order[k + 1]]:
            k += 1
        if k - i >= 2:
            lo_in, hi_in = order[i], order[k]
            glo, ghi = float(g[lo_in]), float(g[hi_in])
            if ghi < glo:
                ghi += TWO_PI
            lo = _flat_end(K, A, ax, b, j, th_dh, glo, glo - (g[1] - g[0]) if i > 0 or periodic else glo)
            hi = _flat_end(K, A, ax, b, j, th_dh, ghi, ghi + (g[1] - g[0]) if k < n - 1 or periodic else ghi)
            runs.append((lo, hi, b))
        i = k + 1
    return runs, int(flat.sum()) == int(ok.sum())


def _flat_end(K, A, ax, b, j, th_dh, g_in, g_out, iters: int = 50) -> float:
    """Bisect between ``g_in`` (flat) and ``g_out`` for the last γ where the branch is still flat."""
    for _ in range(iters if g_out != g_in else 0):
        m = 0.5 * (g_in + g_out)
        qm, okm = branch_at(K, A, ax, b, m)
        if okm and abs(float(wrap_pi(qm[j] - th_dh))) <= FLAT_TOL:
            g_in = m
        else:
            g_out = m
    return float(g_in)


def _wrist_pairs_share(arm: "Kinematics", j: int) -> bool:
    """Whether the two wrist branches of a pair share joint j (0-based) and exist together: joints
    1–3 in the paper's layout (the wrist centre fixes them). In the UR layout the pair shares joint 1
    but not where it exists (θ5's sign changes the elbow's reach), so every branch is searched."""
    P = arm.family
    return P is not None and P[KIND] != UR and j <= 2


def _interval_roots_of(arm, j, angle, K, A, ax, spans, T, axis, paired):
    """The reported continua and one representative root each (its γ of smallest |γ|)."""
    intervals, reps = [], []
    for lo, hi, b in spans:
        for bb in ((b, b + 1) if paired else (b,)):
            g0 = min((min(max(0.0, lo - s), hi - s) for s in (0.0, TWO_PI) if s == 0.0 or hi > PI), key=abs)
            r = _make_root(arm, j, angle, K, A, ax, bb, float(wrap_pi(g0)), False, 0.0, T, axis)
            if r.position_error <= EXACT_TOL and r.orientation_error <= EXACT_TOL:
                reps.append(GammaRoot(r.gamma, r.q, r.branch, False, r.residual, r.position_error, r.orientation_error,
                                      r.within_limits, (lo, hi)))
                intervals.append((lo, hi, BRANCHES[bb]))
    return tuple(intervals), reps


def _in_runs(g: np.ndarray, runs: list[tuple[float, float, int]]) -> np.ndarray | None:
    """The grid nodes inside a continuum of ``runs`` (mod 2π), or None if there is none."""
    if not runs:
        return None
    inside = np.zeros(len(g), bool)
    for lo, hi, _ in runs:
        inside |= ((g >= lo) & (g <= hi)) | ((g + TWO_PI >= lo) & (g + TWO_PI <= hi))
    return inside


def _branch_roots(K, A, ax, b, j, th_dh, g, qj, ok, periodic, tol, in_run=None):
    """Roots on one branch from its grid values: list of (γ, branch, double, residual). Brackets
    between nodes that both lie in a continuum (``in_run``) are skipped: their roots are in it."""
    n = len(g)
    d = np.mod(qj - th_dh + PI, TWO_PI) - PI  # wrap(q_j − θ) at the nodes
    idx = np.arange(n if periodic else n - 1)  # interval i runs from node idx[i] to node nxt[i]
    nxt = (idx + 1) % n
    ga, gb = g[idx], np.where(nxt > idx, g[nxt], g[nxt] + TWO_PI)
    da, db = d[idx], d[nxt]
    both = ok[idx] & ok[nxt]
    fast = both & (np.abs(np.mod(db - da + PI, TWO_PI) - PI) > MAX_STEP)
    change = both & ~fast & ((da == 0.0) | ((da * db < 0.0) & (np.abs(db - da) < PI)))
    if in_run is not None:
        fast &= ~(in_run[idx] & in_run[nxt])
        change &= ~(in_run[idx] & in_run[nxt])
    out = [_root(K, A, ax, b, j, th_dh, ga[i], gb[i], da[i], db[i], tol) for i in np.flatnonzero(change)]
    for i in np.flatnonzero(fast):  # near a wrist singularity: subdivide until the curve is resolved
        out.extend(_interval_roots(K, A, ax, b, j, th_dh, ga[i], gb[i], qj[idx[i]], qj[nxt[i]], da[i], db[i], tol, 0))
    for i in np.flatnonzero(ok[idx] ^ ok[nxt]):  # the branch ends inside: bisect for the end
        inside = bool(ok[idx[i]])
        g_in, d_in = (ga[i], da[i]) if inside else (gb[i], db[i])
        e = branch_end(K, A, ax, b, g_in, gb[i] if inside else ga[i], 60)
        d_e = float(wrap_pi(branch_at(K, A, ax, b, e)[0][j] - th_dh))
        lo, hi = (g_in, d_in), (e, d_e)
        if e < g_in:
            lo, hi = hi, lo
        if d_in * d_e <= 0.0 and abs(d_e - d_in) < PI:  # a zero, not the ±π wrap
            out.append(_root(K, A, ax, b, j, th_dh, lo[0], hi[0], lo[1], hi[1], tol))
        elif abs(d_e - d_in) < PI:  # no sign change, but a close pair may dip through zero by the end
            sgn = 1.0 if d_in > 0.0 else -1.0
            gm, qm = extremum(K, A, ax, b, j, qj[idx[i]] if inside else qj[nxt[i]], lo[0], hi[0], sgn)
            fm = float(wrap_pi(qm - th_dh))
            if sgn * fm < 0.0:
                out.append(_root(K, A, ax, b, j, th_dh, lo[0], gm, lo[1], fm, tol))
                out.append(_root(K, A, ax, b, j, th_dh, gm, hi[0], fm, hi[1], tol))
    # Local extrema of |d| at a node where the branch exists on both sides (a side may move fast: a
    # sharp peak by the wrist singularity), that a parabola through the neighbours says could reach
    # zero: tangencies and close pairs of roots.
    if periodic:
        left = np.roll(idx, 1)  # interval ending at node k (= idx[k])
        k, km, kp = idx, (idx - 1) % n, nxt
        okk = both & both[left]  # a fast side too: a sharp peak by the wrist singularity can dip through θ
    else:
        k, km, kp = idx[1:], idx[:-1], nxt[1:]
        okk = both[1:] & both[:-1]
    dm, d0, dp = d[km], d[k], d[kp]
    curv = np.abs(dm - 2.0 * d0 + dp)
    cand = (okk & (d0 != 0.0) & (np.sign(dm) == np.sign(d0)) & (np.sign(dp) == np.sign(d0))
            & (np.abs(d0) <= np.abs(dm)) & (np.abs(d0) <= np.abs(dp)) & (np.abs(d0) <= np.maximum(4.0 * curv, 1e-3)))
    if in_run is not None:
        cand &= ~(in_run[km] & in_run[k] & in_run[kp])
    for c in np.flatnonzero(cand):
        g0 = g[k[c]]
        lo = g0 - (g0 - g[km[c]]) % TWO_PI
        hi = g0 + (g[kp[c]] - g0) % TWO_PI
        sgn = float(np.sign(d0[c]))
        gm, qm = extremum(K, A, ax, b, j, qj[k[c]], lo, hi, sgn)
        fm = float(wrap_pi(qm - th_dh))
        if abs(fm) <= tol:
            out.append((gm, b, True, abs(fm)))
        elif np.sign(fm) != sgn:  # it dips through zero: two roots either side of the extremum
            out.append(_root(K, A, ax, b, j, th_dh, lo, gm, dm[c], fm, tol))
            out.append(_root(K, A, ax, b, j, th_dh, gm, hi, fm, dp[c], tol))
    return out


def _interval_roots(K, A, ax, b, j, th_dh, ga, gb, qa, qb, da, db, tol, depth):
    """Roots on [ga, gb] where the branch exists at both ends (q_j there ``qa``, ``qb``; wrap(q_j − θ)
    ``da``, ``db``): halves it while q_j moves more than :data:`MAX_STEP` across it — a test on the
    curve alone, so every θ sees the same pieces — then brackets each piece."""
    if abs(wrap_pi(qb - qa)) > MAX_STEP and depth < 24:
        m = 0.5 * (ga + gb)
        qm, okm = joint_at(K, A, ax, b, j, m)
        if okm:
            dm = float(wrap_pi(qm - th_dh))
            return (_interval_roots(K, A, ax, b, j, th_dh, ga, m, qa, qm, da, dm, tol, depth + 1)
                    + _interval_roots(K, A, ax, b, j, th_dh, m, gb, qm, qb, dm, db, tol, depth + 1))
    if da == 0.0 or (da * db < 0.0 and abs(db - da) < PI):
        return [_root(K, A, ax, b, j, th_dh, ga, gb, da, db, tol)]
    if da * db > 0.0 and min(abs(da), abs(db)) <= MAX_STEP:  # a close pair may dip through zero inside
        sgn = 1.0 if da > 0.0 else -1.0
        gm, qm = extremum(K, A, ax, b, j, qa, ga, gb, sgn)
        fm = float(wrap_pi(qm - th_dh))
        if sgn * fm < 0.0:
            return [_root(K, A, ax, b, j, th_dh, ga, gm, da, fm, tol), _root(K, A, ax, b, j, th_dh, gm, gb, fm, db, tol)]
    return []


def _root(K, A, ax, b, j, th_dh, ga, gb, fa, fb, tol):
    gam, res = refine_root(K, A, ax, b, j, th_dh, ga, gb, fa, fb, tol)
    return (gam, b, False, abs(res))


def _make_root(arm, j, angle, K, A, ax, b, gam, double, res, T, axis) -> GammaRoot:
    qd, ok = branch_at(K, A, ax, b, gam)
    q = np.mod(arm.kernel_joints(qd) + PI, TWO_PI) - PI
    q[j] = angle
    Tg = T @ rot_axis(axis, gam)
    dp, dr = pose_error(arm.fk(q), Tg)
    inside = bool(arm.within_limits(q))
    if not inside:  # an equivalent angle may be inside the limits
        q2, neq = to_limits(arm, arm.kernel_theta(q), keep=j, keep_value=angle)
        if np.all(neq > 0):
            q, inside = q2, True
    return GammaRoot(float(gam), q, BRANCHES[b], bool(double), float(res), float(dp), float(dr), inside)
