"""The γ sweep's curves as they are drawn: which branches coincide, in which 360° frame a joint's
angle is shown, and how a curve is broken where it wraps. Pure numpy, no matplotlib.

A joint angle is periodic, so a panel shows it in one frame [lo, lo + 360°). The frame is chosen
to hold the highlighted branch's compensation range exactly as :meth:`GammaSweep.compensation_range`
gives it (and the terminal prints it), then to cut the curves as rarely as possible. Where a curve
does cross the frame's edge it is broken there, never joined by a vertical line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot import BRANCHES, PAPER_BRANCH, Branch
from robot.model.spatial import angle_diff

from ._common import BRANCH_COLORS, MINUS, is_full

if TYPE_CHECKING:
    from robot.fault.gamma import GammaRoot
    from robot.fault.sweep import BranchCurve, GammaSweep

#: A range at least this wide [°] is every angle.
FULL_CIRCLE = 360.0 - 1e-6


@dataclass(frozen=True, eq=False)
class Group:
    """Branches whose locked-joint curves coincide, drawn as one line: ``q (G,)`` [rad], unwrapped,
    NaN where absent; one colour per shoulder/elbow pair among the members, the highlighted first."""

    members: tuple[Branch, ...]
    label: str
    colors: tuple[str, ...]
    q: np.ndarray

    @property
    def ls(self) -> Any:
        """Solid for a wrist + first member or a wrist-flip pair, dashed for a wrist − first member:
        groups of one colour then always differ in style."""
        first = self.members[0]
        pair = any(b.wrist != first.wrist and b[:2] == first[:2] for b in self.members)
        return "-" if first.wrist > 0 or pair else (0, (5, 2))


@dataclass(frozen=True)
class PanelRoot:
    """A root in a panel: γ [rad], the group it lies on, whether it is a double root (tangency)."""

    gamma: float
    group: Group
    double: bool


def root_branch(root: Any) -> Branch:
    """The branch of a closed-form γ root (the sweep's arms always have branches)."""
    assert root.branch is not None
    return Branch(*root.branch)


def sign(v: int) -> str:
    return "+" if v > 0 else MINUS


def label(b: Branch) -> str:
    """``S−E+W−``, with real minus signs."""
    return str(Branch(*b)).replace("-", MINUS)


def roots(sweep: GammaSweep) -> list[GammaRoot]:
    return [] if sweep.roots is None else list(sweep.roots.roots)


def default_branch(sweep: GammaSweep, chosen: float | None = None) -> Branch:
    """The branch to highlight: the chosen root's, else :data:`robot.PAPER_BRANCH` where it exists,
    else the smallest-|γ| root's, else the first that exists."""
    rs = roots(sweep)
    if chosen is not None and rs:
        return root_branch(min(rs, key=lambda r: abs(r.gamma - chosen)))
    if sweep.curve(PAPER_BRANCH).exists.any():
        return PAPER_BRANCH
    if rs:
        return root_branch(min(rs, key=lambda r: abs(r.gamma)))
    return next((Branch(*c.branch) for c in sweep.curves if c.exists.any()), PAPER_BRANCH)


def groups(sweep: GammaSweep, wanted: list[Branch], j: int, hl: Branch) -> list[Group]:
    """The curves of joint index ``j`` to draw: branches with identical curves (wrist-flip pairs for
    joints 1–3, and on arms like the paper's other coincidences too) become one group."""
    live = [b for b in BRANCHES if b in wanted and sweep.curve(b).exists.any()]
    clusters: list[list[Branch]] = []
    for b in live:
        home = next((cl for cl in clusters if _same(sweep.curve(cl[0]), sweep.curve(b), j)), None)
        if home is None:
            clusters.append([b])
        else:
            home.append(b)
    out = []
    for cl in clusters:
        cl.sort(key=lambda b: (b != hl, BRANCHES.index(b)))
        colors = tuple(dict.fromkeys(BRANCH_COLORS[(b.shoulder, b.elbow)] for b in cl))
        out.append(Group(tuple(cl), group_label(cl), colors, sweep.curve(cl[0]).q[:, j]))
    return out


def group_label(members: list[Branch]) -> str:
    """``S−E+W−``; a product set as ``S−E+ (W±)`` or ``S+ (E±W±)``; else ``S+E+W+ ≡ S−E−W+``."""
    if len(members) == 1:
        return label(members[0])
    signs = [sorted({b[k] for b in members}, reverse=True) for k in range(3)]
    if len(members) == math.prod(len(v) for v in signs):
        fixed = "".join(f"{n}{sign(v[0])}" for n, v in zip("SEW", signs, strict=True) if len(v) == 1)
        free = "".join(f"{n}±" for n, v in zip("SEW", signs, strict=True) if len(v) == 2)
        return f"{fixed} ({free})" if fixed else "every branch"
    return " ≡ ".join(label(b) for b in members)  # the highlighted branch first


def _same(a: BranchCurve, b: BranchCurve, j: int) -> bool:
    if not np.array_equal(a.exists, b.exists):
        return False
    d = angle_diff(a.q[a.exists, j], b.q[b.exists, j])
    return bool(np.all(np.abs(d) < 1e-7))


def panel_roots(sweep: GammaSweep, gs: list[Group], lo: float, hi: float) -> list[PanelRoot]:
    """Roots with γ in [lo, hi] [rad] on the drawn groups, once per group (coinciding branches
    share their roots)."""
    pts: list[PanelRoot] = []
    for r in roots(sweep):
        if not lo - 1e-12 <= r.gamma <= hi + 1e-12:
            continue
        gr = next((g for g in gs if root_branch(r) in g.members), None)
        if gr is None or any(p.group is gr and abs(p.gamma - r.gamma) < 1e-9 for p in pts):
            continue
        pts.append(PanelRoot(float(r.gamma), gr, bool(r.double)))
    return pts


def chosen_root(pts: list[PanelRoot], chosen: float | None, hl: Group | None) -> PanelRoot | None:
    """The root that is the chosen γ [rad]: on the highlighted group, within 1e-6 rad."""
    if chosen is None:
        return None
    near = [p for p in pts if abs(p.gamma - chosen) < 1e-6]
    near.sort(key=lambda p: (p.group is not hl, abs(p.gamma - chosen)))
    return near[0] if near else None


def panel_range(sweep: GammaSweep, c: BranchCurve, j: int, lo: float, hi: float) -> tuple[float, float] | None:
    """The locked joint's range [rad] over the γ window [lo, hi]: the sweep's own numbers for the
    full turn and for ±γ_max (what the terminal prints), else from the grid points in the window."""
    if is_full(lo, hi):
        return c.joint_range
    if abs(lo + sweep.gamma_max) < 1e-12 and abs(hi - sweep.gamma_max) < 1e-12:
        return c.joint_range_within
    v = c.q[(sweep.gamma >= lo - 1e-12) & (sweep.gamma <= hi + 1e-12), j]
    v = v[np.isfinite(v)]
    if not v.size:
        return None
    v = v + (math.remainder(float(v[0]), 2 * math.pi) - float(v[0]))  # start in [−π, π], as the sweep does
    return float(v.min()), float(v.max())


def select(gamma: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Grid points in [lo, hi] plus one on either side, so the curves reach the panel's edges."""
    inside = (gamma >= lo - 1e-12) & (gamma <= hi + 1e-12)
    idx = np.flatnonzero(inside)
    if idx.size == 0:  # a window narrower than the grid step: the two bracketing points
        k = int(np.searchsorted(gamma, lo))
        idx = np.array([max(k - 1, 0), min(k, gamma.size - 1)])
    sel = np.zeros(gamma.shape, bool)
    sel[max(idx[0] - 1, 0): min(idx[-1] + 2, gamma.size)] = True
    return sel


def frame(series: list[np.ndarray], ref: float | None = None, hold: tuple[float, float] | None = None) -> float:
    """The lower edge [°] of the 360° frame for curves ``series`` (unwrapped, °): one that holds the
    range ``hold`` [°] as it is (when narrower than a turn), then cuts the curves the fewest times,
    keeps ``ref`` (θ) off its edges, and is nearest to [−180°, 180°)."""
    cands = np.arange(-720.0, 361.0, 15.0)
    if hold is not None and hold[1] - hold[0] < FULL_CIRCLE:
        a, b = hold
        ok = cands[(cands <= a + 1e-9) & (cands + 360.0 >= b - 1e-9)]
        cands = ok if ok.size else np.array([0.5 * (a + b) - 180.0])
    best, best_cost = -180.0, math.inf
    for lo in cands:
        cost = 1000.0 * cuts(series, float(lo)) + abs(lo + 180.0) / 360.0
        if ref is not None:
            off = (ref - lo) % 360.0
            cost += 500.0 * (min(off, 360.0 - off) < 20.0) + abs(off - 180.0) / 720.0
        if cost < best_cost:
            best, best_cost = float(lo), cost
    return best


def cuts(series: list[np.ndarray], lo: float) -> int:
    """How often the curves (unwrapped, °) cross the edges of the frame [lo, lo + 360)."""
    return sum(int(np.nansum(np.abs(np.diff(np.floor((u - lo) / 360.0))))) for u in series)


def into(v: float, lo: float) -> float:
    """The angle ``v`` [°] in the frame [lo, lo + 360)."""
    return lo + (v - lo) % 360.0


def into_arr(v: np.ndarray, lo: float) -> np.ndarray:
    return lo + np.mod(v - lo, 360.0)


def wrapped(x: np.ndarray, u: np.ndarray, lo: float) -> tuple[np.ndarray, np.ndarray]:
    """Unwrapped angles ``u`` [°] against ``x``, shown in [lo, lo + 360): the curve is carried to the
    frame's edge and broken (NaN) wherever it wraps; NaN gaps stay gaps."""
    k = np.floor((u - lo) / 360.0)
    y = u - 360.0 * k
    dk = np.diff(k)
    cross = np.flatnonzero(np.isfinite(dk) & (dk != 0))
    if cross.size == 0:
        return x, y
    xs, ys, start = [], [], 0
    for i in cross:
        xs.append(x[start: i + 1])
        ys.append(y[start: i + 1])
        if abs(dk[i]) == 1:  # one wrap: meet the edge on both sides
            edge = lo + 360.0 * max(k[i], k[i + 1])
            t = (edge - u[i]) / (u[i + 1] - u[i])
            xc = x[i] + t * (x[i + 1] - x[i])
            xs.append(np.array([xc, np.nan, xc]))
            ys.append(np.array([edge - 360.0 * k[i], np.nan, edge - 360.0 * k[i + 1]]))
        else:
            xs.append(np.array([np.nan]))
            ys.append(np.array([np.nan]))
        start = int(i) + 1
    xs.append(x[start:])
    ys.append(y[start:])
    return np.concatenate(xs), np.concatenate(ys)
