"""The γ sweep figures, from a :class:`planner.sweep.GammaSweep`: the locked joint on every IK
branch (paper Figs 5, 6: :func:`plot_locked_joint`) and all six joints of one branch (Figs 7, 8:
:func:`plot_all_joints`).

Angles are shown in degrees, each panel's joint angle in one 360° frame (see :mod:`._angles`). The
locked angle θ is drawn in the same frame, so every root is a crossing of θ's line; the roots' γ
are labelled above the panel, the compensation range's ends right of it, with the same numbers
(two decimals) that ``ftplan sweep`` prints.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.output.plots import _angles as A
from robot import BRANCHES, Branch
from robot.core.errors import InputError
from robot.model.spatial import euler_zyx_from_matrix

from ._common import (
    BRANCH_COLORS,
    DEG,
    FIGSIZE,
    SPARSE,
    angle_ticks,
    fig_legend,
    fixed,
    is_full,
    lay_out,
    new_figure,
    num,
    rule,
    save,
    style,
    suptitle,
)
from ._inputs import Window, check_gamma, check_sweep, parse_branch
from ._inputs import window as parse_window
from ._labels import EdgeLabels, note

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from robot.fault.sweep import GammaSweep

_MAX_LABELS = 6  # root labels per panel
_MARGIN = 0.04  # of a zoom window's width, left and right of it: roots on its edges stay whole


@dataclass(eq=False)
class _Ctx:
    """What every panel of one figure shares."""

    sweep: GammaSweep
    groups: list[A.Group]
    hl: A.Group | None
    chosen: float | None  # γ [rad]
    legend: dict[str, Any] = field(default_factory=dict)
    placers: list[EdgeLabels] = field(default_factory=list)

    @property
    def theta(self) -> float | None:
        """θ [°]."""
        return None if self.sweep.theta is None else math.degrees(self.sweep.theta)

    @property
    def j(self) -> int:
        return self.sweep.joint - 1


# ------------------------------------------------------------------------------------ public
def plot_locked_joint(
    sweep: GammaSweep, path: str | Path | None = None, *, branches: Iterable[Branch | str] | None = None,
    window: Window = None, highlight: Branch | str | None = None, target: str | np.ndarray | None = None,
    chosen: float | None = None,
) -> Figure:
    """The locked joint's angle q_j(γ) [°] against γ [°] on every IK branch (paper Figs 5, 6).

    ``window=None`` draws two panels: the full turn (Fig. 5) and the zoom |γ| ≤ ``sweep.gamma_max``
    (Fig. 6). ``window="full"``, ``"zoom"``, a half-width ``w`` [rad] or ``(lo, hi)`` [rad] draws one
    panel of that γ interval (a zoom shows a little more on either side, shaded). ``branches``
    (Branch or ``"S-E+W-"``) limits the curves drawn; branches whose curves coincide (wrist-flip
    pairs for joints 1–3, always) are drawn once with a combined label such as ``"S−E+ (W±)"``. The
    sweep's locked angle θ, if any, is a horizontal line; its roots are marked, their γ labelled
    above the panel. The ``highlight`` branch (default: the ``chosen`` root's, else
    :data:`robot.PAPER_BRANCH` where it exists, else the branch of the smallest-|γ| root) is drawn
    bold with its compensation range shaded and its ends labelled. ``chosen`` [rad] is the γ the
    planner picked: that root is drawn as a star and named in the legend. ``target`` (a 4×4 pose [m]
    or a text) names the target in the title. ``path`` saves a PNG of :data:`FIGSIZE` at
    :data:`DPI` (parent folders are created). Returns the Figure.
    """
    sweep = check_sweep(sweep)
    ch = check_gamma(chosen, "chosen")
    hl = parse_branch(highlight, "highlight") if highlight is not None else A.default_branch(sweep, ch)
    wanted = list(BRANCHES) if branches is None else [parse_branch(b, "branches") for b in branches]
    if hl not in wanted:
        wanted.append(hl)
    gs = A.groups(sweep, wanted, sweep.joint - 1, hl)
    ctx = _Ctx(sweep, gs, next((g for g in gs if hl in g.members), None), ch)
    head = _locked_title(ctx)
    sub = _subtitle(sweep, target)  # checks ``target`` before anything is drawn

    fig = new_figure(FIGSIZE)
    gm = sweep.gamma_max
    if window is None:
        grid = fig.add_gridspec(1, 2, width_ratios=[2.1, 1.0])
        panels = [(fig.add_subplot(grid[0, 0]), (-math.pi, math.pi)), (fig.add_subplot(grid[0, 1]), (-gm, gm))]
    else:
        panels = [(fig.add_subplot(1, 1, 1), parse_window(sweep, window))]
    for k, (ax, win) in enumerate(panels):
        _locked_panel(ax, ctx, win, zoom_mark=gm if (k == 0 and len(panels) == 2) else None)
        if k == 1:
            ax.set_ylabel("")
    fig_legend(fig, ctx.legend)
    suptitle(fig, head + "\n" + sub)
    return _finish(fig, ctx, path)


def plot_all_joints(
    sweep: GammaSweep, path: str | Path | None = None, *, branch: Branch | str | None = None, window: Window = None,
    target: str | np.ndarray | None = None, chosen: float | None = None,
) -> Figure:
    """All six joints [°] of one IK branch against γ [°] (paper Figs 7, 8): six panels sharing the γ
    axis, the roots on that branch as vertical lines with the joint values there marked, the locked
    joint's panel tinted, with θ and the compensation range. ``branch`` and ``chosen`` [rad] default
    and mark as in :func:`plot_locked_joint`; ``window=None`` or ``"full"`` is the full turn
    (Fig. 7), ``"zoom"`` is |γ| ≤ ``sweep.gamma_max`` (Fig. 8), else a half-width or ``(lo, hi)``
    [rad]. ``target`` and ``path`` as in :func:`plot_locked_joint`. Returns the Figure.
    """
    sweep = check_sweep(sweep)
    ch = check_gamma(chosen, "chosen")
    b = parse_branch(branch, "branch") if branch is not None else A.default_branch(sweep, ch)
    lo, hi = parse_window(sweep, "full" if window is None else window)
    sub = _subtitle(sweep, target)
    gr = A.Group((b,), A.label(b), (BRANCH_COLORS[(b.shoulder, b.elbow)],), sweep.curve(b).q[:, sweep.joint - 1])
    ctx = _Ctx(sweep, [gr], gr, ch)
    x0, x1 = _xlim(lo, hi)
    pts = A.panel_roots(sweep, [gr], math.radians(x0), math.radians(x1))
    star = A.chosen_root(pts, ch, gr)

    fig = new_figure(FIGSIZE)
    axes = fig.subplots(3, 2, sharex=True)
    axes[0, 0].set_xlim(x0, x1)
    for k in range(6):
        ax = axes[k // 2, k % 2]
        _joint_panel(ax, ctx, b, k, (lo, hi), pts, star)
    for ax in axes[-1]:
        ax.set_xlabel(f"γ [{DEG}] (target turned about its tool {sweep.axis} axis)", fontsize=9)
    angle_ticks(axes[0, 0], "x")
    if not is_full(lo, hi):
        for ax in axes.flat:
            _shade_outside(ax, lo, hi)
    fig_legend(fig, ctx.legend)
    suptitle(fig, _all_title(ctx, b, lo, hi, pts) + "\n" + sub)
    return _finish(fig, ctx, path)


def _finish(fig: Figure, ctx: _Ctx, path: str | Path | None) -> Figure:
    lay_out(fig)
    for p in ctx.placers:
        p.place()
    return save(fig, path)


# ------------------------------------------------------------------------------------ locked joint
def _locked_panel(ax: Axes, ctx: _Ctx, win: tuple[float, float], zoom_mark: float | None) -> None:
    """One panel of :func:`plot_locked_joint` over the γ window ``win`` [rad]."""
    sweep, lo, hi = ctx.sweep, win[0], win[1]
    full = is_full(lo, hi)
    x0, x1 = _xlim(lo, hi)
    sel = A.select(sweep.gamma, math.radians(x0), math.radians(x1))
    us = [np.degrees(g.q[sel]) for g in ctx.groups]
    rng = None if ctx.hl is None else A.panel_range(sweep, sweep.curve(ctx.hl.members[0]), ctx.j, lo, hi)
    rng_d = None if rng is None else (math.degrees(rng[0]), math.degrees(rng[1]))
    fr = A.frame(us, ctx.theta, rng_d)
    ax.set_xlim(x0, x1)
    xy = [A.wrapped(np.degrees(sweep.gamma[sel]), u, fr) for u in us]
    sparse = int(sel.sum()) < SPARSE
    for g, (x, y) in zip(ctx.groups, xy, strict=True):
        ctx.legend.setdefault(g.label, _draw_group(ax, x, y, g, g is ctx.hl, sparse))
    drawn = any(np.any(np.isfinite(y)) for _, y in xy)
    thf = None if ctx.theta is None else A.into(ctx.theta, fr)
    notes = _locked_ylim(ax, ctx, xy, us, sel, fr, thf, rng_d, full, (x0, x1))
    if full and A.cuts(us, fr):  # curves wrap: they leave at the top and come back at the bottom
        ax.set_ylim(fr, fr + 360.0)
    if not drawn:
        ax.set_ylim(fr, fr + 360.0)
        ax.text(0.5, 0.5, "no IK solution at any γ here:\nthe target is out of reach\non every branch",
                transform=ax.transAxes, ha="center", va="center", fontsize=10, color="#b00000", zorder=8)
    side = EdgeLabels(ax, "right", fontsize=8)
    top = EdgeLabels(ax, "top", fontsize=8)
    ctx.placers += [side, top]
    every = "" if rng_d is None or ctx.hl is None else _band(ax, ctx, rng_d, ctx.hl.colors[0], side)
    if zoom_mark is not None:
        _zoom_mark(ax, ctx, zoom_mark)
    if not full:
        _shade_outside(ax, lo, hi)
    pts = A.panel_roots(sweep, ctx.groups, math.radians(x0), math.radians(x1))
    _theta_line(ax, ctx, thf, side, full, n_here=len(pts), drawn=drawn)
    if thf is not None and pts:
        _mark_roots(ax, ctx, pts, thf, top)
    _chosen_elsewhere(ax, ctx, pts)
    if notes:
        note(ax, notes, "off scale", xy)
    rows = top.stack()
    title = ("full turn" if full else "zoom: " + _window_name(lo, hi)) + (f" — {every}" if every else "")
    ax.set_title(title, fontsize=10, y=1.0, pad=6.0 + rows * top.row_height())
    style(ax, f"γ [{DEG}] (target turned about its tool {sweep.axis} axis)", f"q{sweep.joint} [{DEG}] (locked joint)")
    angle_ticks(ax, "x")
    angle_ticks(ax, "y")


def _locked_ylim(ax: Axes, ctx: _Ctx, xy: list[tuple[np.ndarray, np.ndarray]], us: list[np.ndarray], sel: np.ndarray,
                 fr: float, thf: float | None, rng_d: tuple[float, float] | None, full: bool,
                 xl: tuple[float, float]) -> list[str]:
    """A zoom's y limits: the highlighted curve, its whole compensation range, and θ when it has a
    root there or is near; returns the notes naming what falls outside. The full turn keeps the
    limits of its data."""
    if full or ctx.hl is None:
        return []
    x, y = xy[ctx.groups.index(ctx.hl)]
    yin = y[(x >= xl[0] - 1e-9) & (x <= xl[1] + 1e-9) & np.isfinite(y)]
    if not yin.size:
        return []
    y0, y1 = float(yin.min()), float(yin.max())
    if rng_d is not None and rng_d[1] - rng_d[0] < A.FULL_CIRCLE:
        y0, y1 = min(y0, rng_d[0]), max(y1, rng_d[1])
    span = max(y1 - y0, 0.1)
    if thf is not None and y0 - span <= thf <= y1 + span:
        y0, y1 = min(y0, thf), max(y1, thf)
    pad = max(0.12 * (y1 - y0), 0.05)
    ax.set_ylim(y0 - pad, y1 + pad)
    inside = ((ctx.sweep.gamma >= math.radians(xl[0])) & (ctx.sweep.gamma <= math.radians(xl[1])))[sel]
    notes = []
    for g, u in zip(ctx.groups, us, strict=True):
        v = A.into_arr(u[inside & np.isfinite(u)], fr)
        if g is not ctx.hl and v.size and (v.min() > y1 + pad or v.max() < y0 - pad):
            notes.append(f"{g.label} ≈ {num(float(v.mean()), 1)}{DEG}")
    if thf is not None and not y0 - pad <= thf <= y1 + pad:
        notes.append(f"θ = {num(ctx.theta or 0.0, 4)}{DEG} ({'above' if thf > y1 else 'below'})")
    return notes


def _draw_group(ax: Axes, x: np.ndarray, y: np.ndarray, g: A.Group, bold: bool, sparse: bool) -> Any:
    """One group's line in its first member's colour; the highlighted group bold and solid."""
    lw, alpha, z = (2.6, 1.0, 3.5) if bold else (1.4, 0.85, 2.5)
    return ax.plot(x, y, color=g.colors[0], ls="-" if bold else g.ls, lw=lw, alpha=alpha, zorder=z,
                   marker="." if sparse else None, ms=4)[0]


def _band(ax: Axes, ctx: _Ctx, rng: tuple[float, float], color: str, side: EdgeLabels) -> str:
    """The compensation range [°], as the sweep gives it, shaded behind the curves, its ends dotted
    and labelled right of the panel. Returns "" or, when the curve winds a full turn (the range
    is every angle, the whole panel shaded), a note saying so."""
    a, b = rng
    y0, y1 = ax.get_ylim()
    ctx.legend.setdefault(f"{ctx.hl.label if ctx.hl else ''} compensation range",
                          ax.axhspan(y0, y1, color=color, alpha=0.10, lw=0, zorder=0.5, gid="range band")
                          if b - a >= A.FULL_CIRCLE else
                          ax.axhspan(a, b, color=color, alpha=0.10, lw=0, zorder=0.5, gid="range band"))
    ax.set_ylim(y0, y1)
    if b - a >= A.FULL_CIRCLE:
        return "compensation range: every angle (the curve winds a full turn)"
    for v in (a, b):
        rule(ax, v, color=color, lw=0.8, ls=":", alpha=0.9, zorder=0.6)
        if y0 <= v <= y1:
            side.add(v, f"{fixed(v, 2)}{DEG}", color=color, bold=True, gid="range label")
    return ""


def _zoom_mark(ax: Axes, ctx: _Ctx, gm: float) -> None:
    """The zoom panel's γ window on the full turn: a light band behind everything, outlined."""
    from matplotlib.patches import Patch

    w = math.degrees(gm)
    ax.axvspan(-w, w, color="0.5", alpha=0.06, lw=0, zorder=0.1, gid="zoom band")
    for v in (-w, w):
        rule(ax, v, True, color="0.45", lw=0.8, ls=(0, (4, 3)), zorder=0.2)
    key = Patch(fc=(0.5, 0.5, 0.5, 0.15), ec="0.45", ls=(0, (4, 3)), lw=0.8)
    ctx.legend.setdefault(f"zoom window ±{num(w, 3)}{DEG} (right panel)", key)


def _shade_outside(ax: Axes, lo: float, hi: float) -> None:
    """Grey the strips of a zoom panel beyond its γ window [rad]."""
    x0, x1 = ax.get_xlim()
    for a, b in ((x0, math.degrees(lo)), (math.degrees(hi), x1)):
        ax.axvspan(a, b, color="0.88", lw=0, zorder=0.05, gid="outside window")
    ax.set_xlim(x0, x1)


def _theta_line(ax: Axes, ctx: _Ctx, thf: float | None, side: EdgeLabels, full: bool, n_here: int,
                drawn: bool) -> None:
    """θ's line where it is on the scale, named in the legend (with "no root" when there is none);
    labelled right of the panel when the frame shows it a turn away from θ's own value."""
    if thf is None or ctx.theta is None:
        return
    y0, y1 = ax.get_ylim()
    if not (full or y0 <= thf <= y1):
        return
    key = f"θ = {num(ctx.theta, 4)}{DEG} (locked angle)"
    n_all = len(A.panel_roots(ctx.sweep, ctx.groups, -math.pi, math.pi))
    if n_here == 0 and drawn:
        key += ": outside every branch's range, no root" if n_all == 0 else ": no root in this window"
    ctx.legend.setdefault(key, rule(ax, thf, color="k", lw=1.1, ls="-.", zorder=4))
    turns = round((thf - ctx.theta) / 360.0)
    if turns:
        side.add(thf, f"θ {'+' if turns > 0 else '−'} {360 * abs(turns)}{DEG}", color="k")


def _mark_roots(ax: Axes, ctx: _Ctx, pts: list[A.PanelRoot], thf: float, top: EdgeLabels) -> None:
    """The roots on θ's line (the chosen one a star) where the line is in view, unclipped so that a
    root on the panel's edge shows whole; their γ labelled above the panel."""
    star = A.chosen_root(pts, ctx.chosen, ctx.hl)
    y0, y1 = ax.get_ylim()
    shown = y0 <= thf <= y1
    for p in pts:
        if p is star or not shown:
            continue
        ax.plot([math.degrees(p.gamma)], [thf], "D" if p.double else "o", ms=8, mfc=p.group.colors[0], mec="k",
                mew=1.1, zorder=6, clip_on=False, gid="root")[0].set_in_layout(False)
    n_all = len(A.panel_roots(ctx.sweep, ctx.groups, -math.pi, math.pi))
    ctx.legend.setdefault(f"root: q{ctx.sweep.joint} = θ ({n_all} in ±180{DEG})",
                          ax.plot([], [], "o", ms=8, mfc="white", mec="k", mew=1.1)[0])
    if any(p.double for p in pts):
        ctx.legend.setdefault("double root (tangency)", ax.plot([], [], "D", ms=7, mfc="white", mec="k", mew=1.1)[0])
    x0, x1 = ax.get_xlim()
    digits = 2 if x1 - x0 > 20 else 3
    if star is not None and shown:
        h = ax.plot([math.degrees(star.gamma)], [thf], "*", ms=17, mfc=star.group.colors[0], mec="k", mew=1.1,
                    zorder=7, clip_on=False, gid="chosen root")[0]
        h.set_in_layout(False)
        ctx.legend.setdefault(f"chosen: γ = {num(math.degrees(star.gamma), 4)}{DEG} on {star.group.label}", h)
    order = sorted(pts, key=lambda p: (p is not star, p.group is not ctx.hl, abs(p.gamma)))[:_MAX_LABELS]
    for p in order:
        top.add(math.degrees(p.gamma), f"γ = {num(math.degrees(p.gamma), digits)}{DEG}"
                + (" (double)" if p.double else ""), color=p.group.colors[0], bold=p is star,
                gid="chosen label" if p is star else "root label")


def _chosen_elsewhere(ax: Axes, ctx: _Ctx, pts: list[A.PanelRoot]) -> None:
    """A chosen γ that is no root of this sweep (the plan and the sweep disagree): a dotted line
    there, named so in the legend, rather than nothing."""
    x0, x1 = ax.get_xlim()
    if ctx.chosen is None or A.chosen_root(pts, ctx.chosen, ctx.hl) is not None:
        return
    gd = math.degrees(ctx.chosen)
    if x0 <= gd <= x1:
        line = rule(ax, gd, True, color="k", lw=1.2, ls=":", zorder=4.5, gid="chosen gamma")
        ctx.legend.setdefault(f"chosen γ = {num(gd, 3)}{DEG} (no root of this sweep there)", line)


# ------------------------------------------------------------------------------------ all joints
def _joint_panel(ax: Axes, ctx: _Ctx, b: Branch, k: int, win: tuple[float, float], pts: list[A.PanelRoot],
                 star: A.PanelRoot | None) -> None:
    """Joint ``k`` (index) of branch ``b`` against γ in one panel of :func:`plot_all_joints`."""
    sweep, g = ctx.sweep, np.degrees(ctx.sweep.gamma)
    c = sweep.curve(b)
    x0, x1 = ax.get_xlim()
    sel = A.select(sweep.gamma, math.radians(x0), math.radians(x1))
    u = np.degrees(c.q[sel, k])
    locked = k == ctx.j
    rng = A.panel_range(sweep, c, k, *win) if locked else None
    rng_d = None if rng is None else (math.degrees(rng[0]), math.degrees(rng[1]))
    fr = A.frame([u], ctx.theta if locked else None, rng_d)
    x, y = A.wrapped(g[sel], u, fr)
    color = BRANCH_COLORS[(b.shoulder, b.elbow)]
    line = ax.plot(x, y, color=color, lw=1.8, marker="." if int(sel.sum()) < SPARSE else None, ms=4, zorder=3)[0]
    ctx.legend.setdefault(f"branch {A.label(b)}", line)
    if A.cuts([u], fr) or not np.any(c.exists[sel]):  # it wraps (or is absent): show the whole frame
        ax.set_ylim(fr, fr + 360.0)
    ax.set_ylabel(f"q{k + 1} [{DEG}]" + ("\nlocked" if locked else ""), fontsize=9,
                  fontweight="bold" if locked else "normal")
    if locked:
        _locked_joint_extras(ax, ctx, fr, rng_d, u, (x, y))
    _root_lines(ax, ctx, pts, star, k, fr, top_row=k < 2)
    if not np.any(c.exists[sel]):
        ax.text(0.5, 0.5, f"branch {A.label(b)} has no IK solution in this γ window", transform=ax.transAxes,
                ha="center", va="center", fontsize=9, color="#b00000", zorder=8)
    style(ax)
    angle_ticks(ax, "y")


def _locked_joint_extras(ax: Axes, ctx: _Ctx, fr: float, rng_d: tuple[float, float] | None, u: np.ndarray,
                         xy: tuple[np.ndarray, np.ndarray]) -> None:
    """The locked joint's panel: tinted, θ's line, the compensation range with its ends labelled."""
    ax.set_facecolor("#fffbf0")
    if not A.cuts([u], fr):
        y0, y1 = ax.get_ylim()
        if rng_d is not None and rng_d[1] - rng_d[0] < A.FULL_CIRCLE:
            y0, y1 = min(y0, rng_d[0]), max(y1, rng_d[1])
        ax.set_ylim(y0 - 0.06 * (y1 - y0), y1 + 0.06 * (y1 - y0))
    side = EdgeLabels(ax, "right", fontsize=8)
    ctx.placers.append(side)
    thf = None if ctx.theta is None else A.into(ctx.theta, fr)
    _theta_line(ax, ctx, thf, side, True, n_here=1, drawn=True)
    if rng_d is not None and ctx.hl is not None and _band(ax, ctx, rng_d, ctx.hl.colors[0], side):
        note(ax, ["compensation range: every angle", "(the curve winds a full turn)"], None, [xy])


def _root_lines(ax: Axes, ctx: _Ctx, pts: list[A.PanelRoot], star: A.PanelRoot | None, k: int, fr: float,
                top_row: bool) -> None:
    """Each root on the branch as a vertical line with joint ``k``'s value there marked; the top row
    labels their γ above the panel."""
    top = EdgeLabels(ax, "top", fontsize=7.5)
    ctx.placers.append(top)
    x0, x1 = ax.get_xlim()
    digits = 2 if x1 - x0 > 20 else 3
    b = ctx.hl.members[0] if ctx.hl is not None else None  # the figure's one branch: its own roots' joints
    roots = {round(r.gamma, 12): r for r in A.roots(ctx.sweep) if A.root_branch(r) == b}
    for p in pts:
        gd = math.degrees(p.gamma)
        is_star = p is star
        ln = rule(ax, gd, True, color="k" if is_star else "0.15", ls="-" if is_star else "--",
                  lw=1.4 if is_star else 0.9, zorder=2, gid="chosen root" if is_star else "root")
        ctx.legend.setdefault(f"chosen: γ = {num(gd, 4)}{DEG}" if is_star else "root γ", ln)
        r = roots.get(round(p.gamma, 12))
        if r is not None:
            ax.plot([gd], [A.into(math.degrees(r.q[k]), fr)], "*" if is_star else "o", ms=11 if is_star else 5.5,
                    mfc=p.group.colors[0], mec="k", mew=0.8, zorder=5, clip_on=False)[0].set_in_layout(False)
        if top_row and len(top.labels) < _MAX_LABELS:
            top.add(gd, f"{num(gd, digits)}{DEG}", bold=is_star, gid="chosen label" if is_star else "root label")
    top.stack()


# ------------------------------------------------------------------------------------ text
def _xlim(lo: float, hi: float) -> tuple[float, float]:
    """The panel's γ limits [°] for the window [lo, hi] [rad]: a zoom gets a small margin."""
    a, b = math.degrees(lo), math.degrees(hi)
    if is_full(lo, hi):
        return a, b
    m = _MARGIN * (b - a)
    return a - m, b + m


def _window_name(lo: float, hi: float) -> str:
    if is_full(lo, hi):
        return "full turn"
    return f"γ ∈ [{num(math.degrees(lo), 3)}{DEG}, {num(math.degrees(hi), 3)}{DEG}]"


def _locked_title(ctx: _Ctx) -> str:
    s = ctx.sweep
    th = f" locked at θ = {num(ctx.theta, 4)}{DEG}" if ctx.theta is not None else ""
    head = f"Joint {s.joint}{th}: q{s.joint} vs the fault-tolerance angle γ, every IK branch"
    if ctx.theta is None:
        return head + " (no locked angle given)"
    return head + (" — no root" if not A.roots(s) else "")


def _all_title(ctx: _Ctx, b: Branch, lo: float, hi: float, pts: list[A.PanelRoot]) -> str:
    th = f", joint {ctx.sweep.joint} locked at θ = {num(ctx.theta, 4)}{DEG}" if ctx.theta is not None else ""
    head = f"Branch {A.label(b)}: all six joints vs γ{th} — {_window_name(lo, hi)}"
    inside = [p for p in pts if lo - 1e-12 <= p.gamma <= hi + 1e-12]
    if inside:
        digits = 2 if hi - lo > math.radians(20) else 3
        shown = ", ".join(f"{num(math.degrees(p.gamma), digits)}{DEG}" for p in inside[:3])
        head += f"; root{'s' if len(inside) > 1 else ''} γ = {shown}" + (", …" if len(inside) > 3 else "")
    elif ctx.theta is not None:
        head += "; no root on this branch here"
    return head


def _subtitle(sweep: GammaSweep, target: str | np.ndarray | None) -> str:
    return f"{_target_text(target)}, turned by γ about its tool {sweep.axis} axis: T·R{sweep.axis}(γ)"


def _target_text(target: str | np.ndarray | None) -> str:

    if target is None:
        return "target T"
    if isinstance(target, str):
        return target
    T = np.asarray(target, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InputError(f"target: expected a 4×4 pose [m] or a text, got an array of shape {T.shape}")

    p = ", ".join(num(v, 1) for v in T[:3, 3] * 1000.0)
    e = ", ".join(num(v, 1) for v in np.degrees(euler_zyx_from_matrix(T[:3, :3])))
    return f"target p = [{p}] mm, ZYX = [{e}]{DEG}"
