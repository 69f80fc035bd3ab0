"""Pictures of the γ sweep: the paper's Figs 5–6 (the locked joint on every IK branch) and Figs 7–8
(all six joints of one branch), from a :class:`planner.sweep.GammaSweep`.

matplotlib is imported here only, and only when a plot is drawn: ``import planner`` (and even
``import planner.plots``) stays free of it. Figures are built with the Agg canvas directly, never
through ``pyplot``, so no window opens and no figure is left registered anywhere.

Angles on the plots are in degrees. A joint angle is periodic, so each panel shows it in one 360°
frame chosen to cut the curves as rarely as possible; where a curve does cross the frame's edge it
is broken there (and at NaN gaps, where a branch does not exist) instead of being joined by a
spurious vertical line. The locked angle θ is drawn in the same frame, so every root is a crossing
of θ's line.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robot import BRANCHES, PAPER_BRANCH, Branch
from robot.errors import InputError
from robot.spatial import angle_diff

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from planner.sweep import GammaSweep

__all__ = ["DPI", "FIGSIZE", "plot_all_joints", "plot_locked_joint"]

#: Figure size [in] and resolution of the saved PNGs: 1200 × 720 px, readable at 100 % zoom.
FIGSIZE = (10.0, 6.0)
DPI = 120

_MINUS = "\u2212"
#: One colour per shoulder/elbow pair (the same in every plot); wrist + solid, wrist − dashed.
_COLORS = {(1, 1): "#1f77b4", (1, -1): "#9467bd", (-1, 1): "#d62728", (-1, -1): "#2ca02c"}
_MAX_LABELS = 6  # root annotations per panel
_SPARSE = 40  # fewer samples than this in a panel: show the samples as dots
_FULL_CIRCLE = 360.0 - 1e-6  # a range this wide [deg] is every angle

Window = str | float | tuple[float, float] | None


# ------------------------------------------------------------------------------------ public
def plot_locked_joint(
    sweep: GammaSweep, path: str | Path | None = None, *, branches: Iterable[Branch | str] | None = None,
    window: Window = None, highlight: Branch | str | None = None, target: str | np.ndarray | None = None,
) -> Figure:
    """The locked joint's angle q_j(γ) [deg] against γ [deg] on every IK branch (paper Figs 5, 6).

    ``window=None`` draws two panels: the full turn (Fig. 5) and the zoom |γ| ≤ ``sweep.gamma_max``
    (Fig. 6). ``window="full"``, ``"zoom"``, a half-width ``w`` [rad] or ``(lo, hi)`` [rad] draws one
    panel of that γ interval. ``branches`` (Branch or ``"S-E+W-"``) limits the curves drawn; branches
    whose curves coincide (wrist-flip pairs for joints 1–3, always) are drawn once with a combined
    label such as ``"S−E+ (W±)"``. The sweep's locked angle θ, if any, is a horizontal line; its
    roots are marked and annotated with their γ. The ``highlight`` branch (default:
    :data:`robot.PAPER_BRANCH` where it exists, else the branch of the smallest-|γ| root) is drawn
    bold with its compensation range shaded. ``target`` (a 4×4 pose in metres, or a text) names the
    target in the title. ``path`` saves a PNG of :data:`FIGSIZE` at :data:`DPI` (parent folders are
    created). Returns the Figure.
    """
    mpl = _mpl()
    _check_sweep(sweep)
    j = sweep.joint - 1
    hl = _parse_branch(highlight, "highlight") if highlight is not None else _default_branch(sweep)
    wanted = list(BRANCHES) if branches is None else [_parse_branch(b, "branches") for b in branches]
    if hl not in wanted:
        wanted.append(hl)
    groups = _groups(sweep, wanted, j, hl)
    hl_group = next((g for g in groups if hl in g.members), None)
    gm = sweep.gamma_max
    theta = None if sweep.theta is None else math.degrees(sweep.theta)
    no_root = theta is not None and not _roots(sweep)

    fig = mpl.Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    mpl.FigureCanvasAgg(fig)
    if window is None:
        gs = fig.add_gridspec(1, 2, width_ratios=[2.1, 1.0])
        panels = [(fig.add_subplot(gs[0, 0]), (-math.pi, math.pi)), (fig.add_subplot(gs[0, 1]), (-gm, gm))]
    else:
        panels = [(fig.add_subplot(1, 1, 1), _window(sweep, window))]
    legend: dict[str, Any] = {}
    placers = []
    for k, (ax, win) in enumerate(panels):
        placers.append(_locked_panel(ax, sweep, groups, hl_group, win, legend,
                                     zoom_mark=gm if (k == 0 and len(panels) == 2) else None))
        if k == 1:
            ax.set_ylabel("")
    _legend(fig, legend)

    th = f" locked at θ = {_num(theta, 4)}°" if theta is not None else ""
    head = f"Joint {sweep.joint}{th}: q{sweep.joint} vs the fault-tolerance angle γ, every IK branch"
    if theta is None:
        head += " (no locked angle given)"
    elif no_root:
        head += " — no root"
    fig.suptitle(head + "\n" + _subtitle(sweep, target), fontsize=11.5)
    _layout(fig)
    for place in placers:
        place()
    return _finish(fig, path)


def plot_all_joints(
    sweep: GammaSweep, path: str | Path | None = None, *, branch: Branch | str | None = None, window: Window = None,
    target: str | np.ndarray | None = None,
) -> Figure:
    """All six joints [deg] of one IK branch against γ [deg] (paper Figs 7, 8): six panels sharing the
    γ axis, the roots on that branch as vertical lines with the joint values there marked, the locked
    joint's panel tinted, with θ and the compensation range. ``branch`` defaults as
    :func:`plot_locked_joint`'s highlight; ``window=None`` or ``"full"`` is the full turn (Fig. 7),
    ``"zoom"`` is |γ| ≤ ``sweep.gamma_max`` (Fig. 8), else a half-width or ``(lo, hi)`` [rad].
    ``target`` and ``path`` as in :func:`plot_locked_joint`. Returns the Figure.
    """
    mpl = _mpl()
    _check_sweep(sweep)
    j = sweep.joint - 1
    b = _parse_branch(branch, "branch") if branch is not None else _default_branch(sweep)
    lo, hi = _window(sweep, "full" if window is None else window)
    c = sweep.curve(b)
    g = np.degrees(sweep.gamma)
    sel = _select(sweep.gamma, lo, hi)
    color = _COLORS[(b.shoulder, b.elbow)]
    roots = [r for r in _roots(sweep) if Branch(*r.branch) == b and lo - 1e-12 <= r.gamma <= hi + 1e-12]
    theta = None if sweep.theta is None else math.degrees(sweep.theta)
    sparse = int(sel.sum()) < _SPARSE
    exists = bool(np.any(c.exists[sel]))

    fig = mpl.Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    mpl.FigureCanvasAgg(fig)
    axes = fig.subplots(3, 2, sharex=True)
    axes[0, 0].set_xlim(math.degrees(lo), math.degrees(hi))
    legend: dict[str, Any] = {}
    locked = None
    for k in range(6):
        ax = axes[k // 2, k % 2]
        u = np.degrees(c.q[sel, k])
        frame = _frame([u], theta if k == j else None)
        x, y = _wrapped(g[sel], u, frame)
        (line,) = ax.plot(x, y, color=color, lw=1.8, marker="." if sparse else None, ms=4, zorder=3)
        if _cuts([u], frame):  # the curve wraps: it leaves at the top and comes back at the bottom
            ax.set_ylim(frame, frame + 360.0)
        legend.setdefault(f"branch {_label(b)}", line)
        if k == j:
            ax.set_facecolor("#fffbf0")
            ax.set_ylabel(f"q{k + 1} [deg]\nlocked", fontsize=9, fontweight="bold")
            if theta is not None:
                legend.setdefault(f"θ = {_num(theta, 4)}° (locked angle)",
                                  ax.axhline(_into(theta, frame), color="k", lw=1.1, ls="-.", zorder=4))
            y0, y1 = ax.get_ylim()
            if not _cuts([u], frame):
                ax.set_ylim(y0 - 0.1 * (y1 - y0), y1 + 0.1 * (y1 - y0))  # room for the range's labels
            rng = _panel_range(sweep, c, j, lo, hi)
            if rng is not None:
                legend.setdefault(f"{_label(b)} compensation range", _band(ax, rng, frame, color))
                locked = (ax, rng, frame, x, y)
        else:
            ax.set_ylabel(f"q{k + 1} [deg]", fontsize=9)
        for n, r in enumerate(roots):
            gd = math.degrees(r.gamma)
            legend.setdefault("root γ", ax.axvline(gd, color="0.15", ls="--", lw=0.9, zorder=2))
            ax.plot([gd], [_into(math.degrees(r.q[k]), frame)], "o", ms=5.5, mfc=color, mec="k", mew=0.8, zorder=5)
            if k < 2 and n < _MAX_LABELS:
                ax.annotate(f"{_num(gd, 2 if hi - lo > math.radians(20) else 3)}°", (gd, 1.0),
                            xycoords=("data", "axes fraction"), xytext=(2, -3), textcoords="offset points",
                            rotation=90, ha="left", va="top", fontsize=7.5, color="0.15", zorder=6,
                            bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.75})
        if not exists:
            ax.set_ylim(frame, frame + 360.0)
            ax.text(0.5, 0.5, f"branch {_label(b)} has no IK solution in this γ window", transform=ax.transAxes,
                    ha="center", va="center", fontsize=9, color="#b00000", zorder=8,
                    bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "none", "alpha": 0.9})
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        _angle_ticks(ax, "y")
    for ax in axes[-1]:
        ax.set_xlabel(f"γ [deg] (target turned about its tool {sweep.axis} axis)", fontsize=9)
    _angle_ticks(axes[0, 0], "x")
    _legend(fig, legend)

    th = f", joint {sweep.joint} locked at θ = {_num(theta, 4)}°" if theta is not None else ""
    head = f"Branch {_label(b)}: all six joints vs γ{th} — {_window_name(lo, hi)}"
    if roots:
        digits = 2 if hi - lo > math.radians(20) else 3
        shown = ", ".join(f"{_num(math.degrees(r.gamma), digits)}°" for r in roots[:3]) + (", …" if len(roots) > 3 else "")
        head += f"; root{'s' if len(roots) > 1 else ''} γ = {shown}"
    elif theta is not None:
        head += "; no root on this branch here"
    fig.suptitle(head + "\n" + _subtitle(sweep, target), fontsize=11.5)
    if locked is not None:  # the compensation range's labels, where they hide least
        _layout(fig)
        ax, rng, frame, x, y = locked
        space = _Space(ax)
        space.add_curve(x, y)
        if theta is not None:
            space.add_hline(_into(theta, frame))
        if j < 2:  # the roots' labels along the top edge
            for r in roots[:_MAX_LABELS]:
                u = float(space.frac_x(math.degrees(r.gamma)))
                space.add_box((u - 0.005, 0.6, u + 0.03, 1.0))
        _band_labels(ax, rng, frame, color, _range_fmt(lo, hi), space)
    return _finish(fig, path)


# ------------------------------------------------------------------------------------ matplotlib
class _Mpl:
    """matplotlib, imported on first use. Figures get the Agg canvas directly: no pyplot, no
    window, no global backend switch."""

    def __init__(self) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.Figure, self.FigureCanvasAgg = Figure, FigureCanvasAgg


_MPL: _Mpl | None = None


def _mpl() -> _Mpl:
    global _MPL
    if _MPL is None:
        _MPL = _Mpl()
    return _MPL


def _finish(fig: Figure, path: str | Path | None) -> Figure:
    if path is not None:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p, format="png", dpi=DPI)  # never registered with pyplot: nothing to close
    return fig


# ------------------------------------------------------------------------------------ inputs
def _check_sweep(sweep: Any) -> None:
    for name in ("gamma", "joint", "axis", "gamma_max", "curves", "theta", "roots"):
        if not hasattr(sweep, name):
            raise InputError(f"sweep: expected a planner.sweep.GammaSweep (from sweep_gamma), got {type(sweep).__name__}")


def _parse_branch(b: Any, name: str) -> Branch:
    if isinstance(b, str):
        s = b.strip().upper().replace(_MINUS, "-").replace(" ", "")
        if len(s) == 6 and s[0::2] == "SEW" and all(ch in "+-" for ch in s[1::2]):
            return Branch(*(1 if ch == "+" else -1 for ch in s[1::2]))
        raise InputError(f"{name}: expected a branch like 'S-E+W-', got {b!r}")
    try:
        br = Branch(*(int(v) for v in b))
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a Branch or a string like 'S-E+W-', got {b!r}") from None
    if br not in BRANCHES:
        raise InputError(f"{name}: every sign must be +1 or -1, got {tuple(b)!r}")
    return br


def _window(sweep: GammaSweep, window: Window) -> tuple[float, float]:
    if isinstance(window, str):
        if window == "full":
            return -math.pi, math.pi
        if window == "zoom":
            return -sweep.gamma_max, sweep.gamma_max
        raise InputError(f"window: expected 'full', 'zoom', a half-width or (lo, hi) in rad, got {window!r}")
    if isinstance(window, numbers.Real):
        w = float(window)
        if not (w > 0 and math.isfinite(w)):
            raise InputError(f"window: a half-width must be positive and finite [rad], got {window!r}")
        return -min(w, math.pi), min(w, math.pi)
    try:
        lo, hi = (float(v) for v in window)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise InputError(f"window: expected 'full', 'zoom', a half-width or (lo, hi) in rad, got {window!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"window: expected (lo, hi) [rad] with lo < hi, got {window!r}")
    return max(lo, -math.pi), min(hi, math.pi)


def _default_branch(sweep: GammaSweep) -> Branch:
    if sweep.curve(PAPER_BRANCH).exists.any():
        return PAPER_BRANCH
    rs = _roots(sweep)
    if rs:
        return Branch(*min(rs, key=lambda r: abs(r.gamma)).branch)
    for c in sweep.curves:
        if c.exists.any():
            return Branch(*c.branch)
    return PAPER_BRANCH


def _roots(sweep: GammaSweep) -> list[Any]:
    return [] if sweep.roots is None else list(sweep.roots.roots)


# ------------------------------------------------------------------------------------ curves
@dataclass
class _Group:
    """Branches whose locked-joint curves coincide, drawn as one line."""

    members: tuple[Branch, ...]
    label: str
    colors: tuple[str, ...]  # one per shoulder/elbow pair among the members, the highlighted first
    q: np.ndarray  # (G,) the locked joint [rad], unwrapped, NaN where absent

    @property
    def ls(self) -> Any:
        """Solid for a wrist + first member or a wrist-flip pair, dashed for a wrist − first member:
        groups of one colour then always differ in style."""
        first = self.members[0]
        pair = any(b.wrist != first.wrist and b[:2] == first[:2] for b in self.members)
        return "-" if first.wrist > 0 or pair else (0, (5, 2))


def _groups(sweep: GammaSweep, wanted: list[Branch], j: int, hl: Branch) -> list[_Group]:
    """The curves of joint j to draw: branches with identical curves (wrist-flip pairs for joints
    1–3, and on arms like the paper's other coincidences too) become one group."""
    live = [b for b in BRANCHES if b in wanted and sweep.curve(b).exists.any()]
    clusters: list[list[Branch]] = []
    for b in live:
        for cl in clusters:
            if _same(sweep.curve(cl[0]), sweep.curve(b), j):
                cl.append(b)
                break
        else:
            clusters.append([b])
    out = []
    for cl in clusters:
        cl.sort(key=lambda b: (b != hl, BRANCHES.index(b)))
        colors = tuple(dict.fromkeys(_COLORS[(b.shoulder, b.elbow)] for b in cl))
        out.append(_Group(tuple(cl), _group_label(cl), colors, sweep.curve(cl[0]).q[:, j]))
    return out


def _group_label(members: list[Branch]) -> str:
    """"S−E+W−"; a product set as "S−E+ (W±)" or "S+ (E±W±)"; anything else "S+E+W+ ≡ S−E−W+"."""
    if len(members) == 1:
        return _label(members[0])
    signs = [sorted({b[k] for b in members}, reverse=True) for k in range(3)]
    if len(members) == math.prod(len(v) for v in signs):
        fixed = "".join(f"{n}{_sign(v[0])}" for n, v in zip("SEW", signs, strict=True) if len(v) == 1)
        free = "".join(f"{n}±" for n, v in zip("SEW", signs, strict=True) if len(v) == 2)
        return f"{fixed} ({free})" if fixed else "every branch"
    return " ≡ ".join(_label(b) for b in members)  # the highlighted branch first


def _same(a: Any, b: Any, j: int) -> bool:
    if not np.array_equal(a.exists, b.exists):
        return False
    d = angle_diff(a.q[a.exists, j], b.q[b.exists, j])
    return bool(np.all(np.abs(d) < 1e-7))


def _draw_group(ax: Axes, x: np.ndarray, y: np.ndarray, gr: _Group, bold: bool, sparse: bool) -> Any:
    """One group's line, in its first member's colour; the highlighted group bold and solid."""
    lw, alpha, z = (2.6, 1.0, 3.5) if bold else (1.4, 0.85, 2.5)
    return ax.plot(x, y, color=gr.colors[0], ls="-" if bold else gr.ls, lw=lw, alpha=alpha, zorder=z,
                   marker="." if sparse else None, ms=4)[0]


def _select(gamma: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Grid points in [lo, hi] plus one on either side, so the curves reach the panel's edges."""
    inside = (gamma >= lo - 1e-12) & (gamma <= hi + 1e-12)
    idx = np.flatnonzero(inside)
    if idx.size == 0:  # a window narrower than the grid step: the two bracketing points
        k = int(np.searchsorted(gamma, lo))
        idx = np.array([max(k - 1, 0), min(k, gamma.size - 1)])
    sel = np.zeros(gamma.shape, bool)
    sel[max(idx[0] - 1, 0): min(idx[-1] + 2, gamma.size)] = True
    return sel


def _frame(series: list[np.ndarray], ref: float | None) -> float:
    """The lower edge [deg] of the 360° frame that cuts the curves (unwrapped, deg) the fewest
    times, keeping ``ref`` (θ) away from its edges; ties go to [−180°, 180°)."""
    best, best_cost = -180.0, math.inf
    for lo in np.arange(-360.0, 1.0, 15.0):
        cost = 1000.0 * _cuts(series, float(lo)) + abs(lo + 180.0) / 360.0
        if ref is not None:
            off = (ref - lo) % 360.0
            cost += 500.0 * (min(off, 360.0 - off) < 20.0) + abs(off - 180.0) / 720.0
        if cost < best_cost:
            best, best_cost = float(lo), cost
    return best


def _cuts(series: list[np.ndarray], lo: float) -> int:
    """How often the curves (unwrapped, deg) cross the edges of the frame [lo, lo + 360)."""
    return sum(int(np.nansum(np.abs(np.diff(np.floor((u - lo) / 360.0))))) for u in series)


def _into(v: float, lo: float) -> float:
    return lo + (v - lo) % 360.0


def _wrapped(x: np.ndarray, u: np.ndarray, lo: float) -> tuple[np.ndarray, np.ndarray]:
    """Unwrapped angles ``u`` [deg] shown in [lo, lo + 360): the curve is carried to the frame's edge
    and broken wherever it wraps; NaN gaps stay gaps."""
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


# ------------------------------------------------------------------------------------ panels
def _locked_panel(ax: Axes, sweep: GammaSweep, groups: list[_Group], hl: _Group | None, win: tuple[float, float],
                  legend: dict[str, Any], zoom_mark: float | None) -> Callable[[], None]:
    """One panel of :func:`plot_locked_joint` over the γ window ``win`` [rad]."""
    lo, hi = win
    full = _is_full(lo, hi)
    g = np.degrees(sweep.gamma)
    sel = _select(sweep.gamma, lo, hi)
    inside = ((sweep.gamma >= lo - 1e-12) & (sweep.gamma <= hi + 1e-12))[sel]
    sparse = int(sel.sum()) < _SPARSE
    theta = None if sweep.theta is None else math.degrees(sweep.theta)
    th_txt = "" if theta is None else _num(theta, 4)
    us = [np.degrees(gr.q[sel]) for gr in groups]
    frame = _frame(us, theta)
    ax.set_xlim(math.degrees(lo), math.degrees(hi))
    xy = []
    for gr, u in zip(groups, us, strict=True):
        x, y = _wrapped(g[sel], u, frame)
        xy.append((x, y))
        legend.setdefault(gr.label, _draw_group(ax, x, y, gr, gr is hl, sparse))
    thf = None if theta is None else _into(theta, frame)
    roots = _panel_roots(sweep, groups, lo, hi)
    n_roots = len(_panel_roots(sweep, groups, -math.pi, math.pi))

    # y limits: the full turn shows every curve; a zoom frames the highlighted curve (and θ when it
    # has a root there or is near), naming what falls outside
    notes: list[str] = []
    if not full and hl is not None:
        x, y = xy[groups.index(hl)]
        tol = 1e-9
        yin = y[(x >= math.degrees(lo) - tol) & (x <= math.degrees(hi) + tol) & np.isfinite(y)]
        if yin.size:
            y0, y1 = float(yin.min()), float(yin.max())
            rng0 = _panel_range(sweep, sweep.curve(hl.members[0]), sweep.joint - 1, lo, hi)
            if rng0 is not None and math.degrees(rng0[1] - rng0[0]) < _FULL_CIRCLE:  # show the whole range
                a0 = _into(math.degrees(rng0[0]), frame)
                y0, y1 = min(y0, a0), max(y1, a0 + math.degrees(rng0[1] - rng0[0]))
            span = max(y1 - y0, 0.1)
            if thf is not None and (any(r[1] is hl for r in roots) or y0 - span <= thf <= y1 + span):
                y0, y1 = min(y0, thf), max(y1, thf)
            pad = max(0.12 * (y1 - y0), 0.05)
            ax.set_ylim(y0 - pad, y1 + pad)
            for gr, u in zip(groups, us, strict=True):
                v = _into_arr(u[inside & np.isfinite(u)], frame)
                if gr is not hl and v.size and (v.min() > y1 + pad or v.max() < y0 - pad):
                    notes.append(f"{gr.label} ≈ {_num(float(v.mean()), 1)}°")
            if thf is not None and not (y0 - pad <= thf <= y1 + pad):
                notes.append(f"θ = {th_txt}° ({'above' if thf > y1 else 'below'})")
    if thf is not None and (full or ax.get_ylim()[0] <= thf <= ax.get_ylim()[1]):
        legend.setdefault(f"θ = {th_txt}° (locked angle)",
                          ax.axhline(thf, color="k", lw=1.1, ls="-.", zorder=4))
    if full and _cuts(us, frame):  # curves wrap: they leave at the top and come back at the bottom
        ax.set_ylim(frame, frame + 360.0)
    drawn = [u for u in us if np.any(np.isfinite(u[inside]))]
    if not drawn:
        ax.set_ylim(frame, frame + 360.0)
        ax.text(0.5, 0.5, "no IK solution at any γ here:\nthe target is out of reach\non every branch",
                transform=ax.transAxes, ha="center", va="center", fontsize=10, color="#b00000", zorder=8,
                bbox={"boxstyle": "round,pad=0.4", "fc": "white", "ec": "#b00000", "alpha": 0.9})
    ax.set_ylim(*ax.get_ylim())  # freeze the limits: labels are placed in them
    ya, yb = ax.get_ylim()
    theta_shown = thf is not None and ya <= thf <= yb
    rng = None
    if hl is not None:
        rng = _panel_range(sweep, sweep.curve(hl.members[0]), sweep.joint - 1, lo, hi)
        if rng is not None:
            legend.setdefault(f"{hl.label} compensation range", _band(ax, rng, frame, hl.colors[0]))
    if zoom_mark is not None:
        ax.axvspan(-math.degrees(zoom_mark), math.degrees(zoom_mark), color="0.55", alpha=0.25, lw=0, zorder=0)
    if thf is not None and roots:
        for gam, gr, double in roots:
            ax.plot([math.degrees(gam)], [thf], "D" if double else "o", ms=8, mfc=gr.colors[0], mec="k", mew=1.1,
                    zorder=6)
        legend.setdefault(f"root: q{sweep.joint} = θ ({n_roots} in ±180°)",
                          ax.plot([], [], "o", ms=8, mfc="white", mec="k", mew=1.1)[0])
        if any(r[2] for r in roots):
            legend.setdefault("double root (tangency)", ax.plot([], [], "D", ms=7, mfc="white", mec="k", mew=1.1)[0])
    ax.set_title("full turn" if full else "zoom: " + _window_name(lo, hi), fontsize=10)
    ax.set_xlabel(f"γ [deg] (target turned about its tool {sweep.axis} axis)", fontsize=9)
    ax.set_ylabel(f"q{sweep.joint} [deg] (locked joint)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.tick_params(labelsize=8)
    _angle_ticks(ax, "x")
    _angle_ticks(ax, "y")

    def place() -> None:
        """The labels, once the layout is known: each where it hides the least."""
        space = _Space(ax)
        for x, y in xy:
            space.add_curve(x, y)
        if theta_shown and thf is not None:
            space.add_hline(thf)
        if zoom_mark is not None:
            w = math.degrees(zoom_mark)
            text = f"zoom ±{_num(w, 3)}° →"
            ax.annotate(text, (w, 0.0), xycoords=("data", "axes fraction"), xytext=(3, 4),
                        textcoords="offset points", fontsize=8, color="0.35")
            tw, th = space.text_size(text, 8)
            u = float(space.frac_x(w))
            space.add_box((u, 0.0, u + tw + 0.01, th + 0.01))
        if rng is not None and hl is not None:
            _band_labels(ax, rng, frame, hl.colors[0], _range_fmt(lo, hi), space)
        if thf is not None and roots:
            _annotate_roots(ax, roots, hl, lo, hi, thf, space)
        elif theta_shown and drawn:
            what = "outside every branch's range: no root" if n_roots == 0 else "no root in this window"
            text = f"θ = {th_txt}°: {what}"
            tw, th = space.text_size(text, 8.5)
            v = float(space.frac_y(thf))
            cands = [(u0, v0) for v0 in (v + 0.01, v - 0.01 - th) for u0 in (0.01, 0.5 - tw / 2, 0.99 - tw)]
            u0, v0 = min(cands, key=lambda c: space.cost((c[0], c[1], c[0] + tw, c[1] + th)))
            space.add_box((u0, v0, u0 + tw, v0 + th))
            ax.text(u0, v0, text, transform=ax.transAxes, fontsize=8.5, color="#b00000", fontweight="bold",
                    va="bottom", ha="left", zorder=8,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85})
        if notes:
            _corner_note(ax, "off scale:\n" + "\n".join(notes), space)

    return place


def _panel_roots(sweep: GammaSweep, groups: list[_Group], lo: float, hi: float) -> list[tuple[float, _Group, bool]]:
    """Roots in [lo, hi] on the drawn groups, once per group (coinciding branches share roots)."""
    pts: list[tuple[float, _Group, bool]] = []
    for r in _roots(sweep):
        if not (lo - 1e-12 <= r.gamma <= hi + 1e-12):
            continue
        gr = next((gr for gr in groups if Branch(*r.branch) in gr.members), None)
        if gr is None or any(p[1] is gr and abs(p[0] - r.gamma) < 1e-9 for p in pts):
            continue
        pts.append((r.gamma, gr, bool(r.double)))
    return pts


def _annotate_roots(ax: Axes, pts: list[tuple[float, _Group, bool]], hl: _Group | None, lo: float, hi: float,
                    thf: float, space: _Space) -> None:
    """Label the most useful few roots (the highlighted branch's, then by |γ|) with their γ, above or
    below θ's line, wherever the label hides less."""
    order = sorted(pts, key=lambda p: (p[1] is not hl, abs(p[0])))[:_MAX_LABELS]
    digits = 2 if math.degrees(hi - lo) > 20 else 3
    v = float(space.frac_y(thf))
    for gam, gr, double in order:
        gd = math.degrees(gam)
        txt = f"γ = {_num(gd, digits)}°" + (" (double)" if double else "")
        w, h = space.text_size(txt, 8)
        u = float(space.frac_x(gd))
        u0 = min(max(u - w / 2, 0.0), 1.0 - w)
        gap = 9.0 / space.hpx
        cands = []  # (penalty, box): above/below θ's line, nudged sideways, or a second row out
        for tier in (0, 1):
            for shift in (0.0, -0.35, 0.35, -0.7, 0.7):
                uu = min(max(u0 + shift * w, 0.0), 1.0 - w)
                lift = gap + tier * (h + 4.0 / space.hpx)
                for up in (True, False):
                    box = (uu, v + lift, uu + w, v + lift + h) if up else (uu, v - lift - h, uu + w, v - lift)
                    cands.append((space.cost(box) + 40.0 * tier + 15.0 * abs(shift) + (0 if up else 1), box))
        box = min(cands, key=lambda c: c[0])[1]
        space.add_box(box)
        far = abs((box[1] + box[3]) / 2 - v) > gap + h or abs((box[0] + box[2]) / 2 - u) > w / 2
        ax.annotate(txt, (gd, thf), xytext=(box[0] + w / 2, box[1] + h / 2), textcoords="axes fraction",
                    ha="center", va="center", fontsize=8, color=gr.colors[0], fontweight="bold", zorder=7,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
                    arrowprops={"arrowstyle": "-", "color": gr.colors[0], "lw": 0.8, "shrinkA": 0, "shrinkB": 5}
                    if far else None)


def _panel_range(sweep: GammaSweep, c: Any, j: int, lo: float, hi: float) -> tuple[float, float] | None:
    """The locked joint's range [rad] over the panel's γ window: the sweep's own numbers for the full
    turn and for ±γ_max (sampled finely there), else from the grid points inside the window."""
    if _is_full(lo, hi):
        return c.joint_range
    if abs(lo + sweep.gamma_max) < 1e-12 and abs(hi - sweep.gamma_max) < 1e-12:
        return c.joint_range_within
    v = c.q[(sweep.gamma >= lo - 1e-12) & (sweep.gamma <= hi + 1e-12), j]
    v = v[np.isfinite(v)]
    return (float(v.min()), float(v.max())) if v.size else None


def _band(ax: Axes, rng: tuple[float, float], lo: float, color: str) -> Any:
    """Shade the range (rad, unwrapped) in the frame [lo, lo+360), dotted lines at its ends."""
    a, b = math.degrees(rng[0]), math.degrees(rng[1])
    if b - a >= _FULL_CIRCLE:
        spans = [(lo, lo + 360.0)]
    else:
        a2 = _into(a, lo)
        b2 = a2 + (b - a)
        spans = [(a2, b2)] if b2 <= lo + 360.0 else [(a2, lo + 360.0), (lo, b2 - 360.0)]
        for val in (a, b):
            ax.axhline(_into(val, lo), color=color, lw=0.8, ls=":", alpha=0.9, zorder=1)
    ylim = ax.get_ylim()
    patch = None
    for s0, s1 in spans:
        patch = ax.axhspan(s0, s1, color=color, alpha=0.13, lw=0, zorder=1)
    ax.set_ylim(ylim)
    return patch


def _band_labels(ax: Axes, rng: tuple[float, float], lo: float, color: str, fmt: str, space: _Space) -> None:
    """Label the range's two ends where the labels hide the least: inside or just outside the band,
    at the panel's right or left edge."""
    a, b = math.degrees(rng[0]), math.degrees(rng[1])
    if b - a >= _FULL_CIRCLE:
        text = "compensation range: every angle\n(the curve winds a full turn)"
        w, h = space.text_size(text, 8)
        box = space.best_spot(w, h)
        space.add_box(box)
        ax.text(box[0], box[3], text, transform=ax.transAxes, ha="left", va="top", fontsize=8, color=color,
                fontweight="bold", zorder=7, bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none",
                                                   "alpha": 0.8})
        return
    a2 = _into(a, lo)
    for yv, top in ((a2, False), (a2 + (b - a) if a2 + (b - a) <= lo + 360.0 else a2 + (b - a) - 360.0, True)):
        text = f"{yv:{fmt}}°".replace("-", _MINUS)
        w, h = space.text_size(text, 8)
        v = float(space.frac_y(yv))
        best = None
        for k, (side, inward) in enumerate((r, i) for i in (True, False) for r in ("right", "left")):
            below = top == inward  # the top end's label sits below its line when inside the band
            u0 = 1.0 - w - 0.005 if side == "right" else 0.005
            box = (u0, v - h - 0.004 if below else v + 0.004, u0 + w, v - 0.004 if below else v + h + 0.004)
            cost = space.cost(box) + 0.5 * k
            if best is None or cost < best[0]:
                best = (cost, side, below, box)
        assert best is not None
        _, side, below, box = best
        space.add_box(box)
        ax.annotate(text, (1.0 if side == "right" else 0.0, yv), xycoords=("axes fraction", "data"),
                    xytext=(-3 if side == "right" else 3, -2 if below else 2), textcoords="offset points", ha=side,
                    va="top" if below else "bottom", fontsize=8, color=color, fontweight="bold", zorder=7)


class _Space:
    """What is drawn where in a panel (axes-fraction points), to put labels where they hide least."""

    def __init__(self, ax: Axes) -> None:
        self.ax = ax
        pos = ax.get_position()
        self.wpx = pos.width * ax.figure.bbox.width  # call after the layout has run
        self.hpx = pos.height * ax.figure.bbox.height
        self.xl, self.yl = ax.get_xlim(), ax.get_ylim()
        self.u: list[np.ndarray] = []
        self.v: list[np.ndarray] = []
        self.boxes: list[tuple[float, float, float, float]] = []

    def frac_x(self, x: Any) -> Any:
        return (np.asarray(x, dtype=float) - self.xl[0]) / (self.xl[1] - self.xl[0])

    def frac_y(self, y: Any) -> Any:
        return (np.asarray(y, dtype=float) - self.yl[0]) / (self.yl[1] - self.yl[0])

    def text_size(self, text: str, fontsize: float) -> tuple[float, float]:
        px = fontsize * self.ax.figure.dpi / 72.0
        lines = text.split("\n")
        return (max(map(len, lines)) * 0.6 * px + 6) / self.wpx, (len(lines) * 1.2 * px + 4) / self.hpx

    def add_curve(self, x: np.ndarray, y: np.ndarray) -> None:
        u, v = self.frac_x(x), self.frac_y(y)
        if u.size >= 2:  # densify, so steep segments fill the boxes they cross
            t = np.linspace(0.0, 1.0, 12)[:-1]
            u = np.append((u[:-1, None] + t * (u[1:] - u[:-1])[:, None]).ravel(), u[-1])
            v = np.append((v[:-1, None] + t * (v[1:] - v[:-1])[:, None]).ravel(), v[-1])
        ok = np.isfinite(u) & np.isfinite(v)
        self.u.append(u[ok])
        self.v.append(v[ok])

    def add_hline(self, y: float, halo: float = 0.0) -> None:
        u = np.linspace(0.0, 1.0, 200)
        for dv in (-halo, 0.0, halo) if halo else (0.0,):
            self.u.append(u)
            self.v.append(np.full_like(u, float(self.frac_y(y)) + dv))

    def add_box(self, box: tuple[float, float, float, float]) -> None:
        self.boxes.append(box)

    def cost(self, box: tuple[float, float, float, float]) -> float:
        """Curve points under ``box`` (axes fraction), plus a heavy price per label it overlaps."""
        n = 0
        if self.u:
            if len(self.u) > 1:  # merge once, not per query
                self.u, self.v = [np.concatenate(self.u)], [np.concatenate(self.v)]
            u, v = self.u[0], self.v[0]
            n = int(np.count_nonzero((u >= box[0]) & (u <= box[2]) & (v >= box[1]) & (v <= box[3])))
        m = 0.004
        hits = sum(box[0] < b[2] + m and b[0] < box[2] + m and box[1] < b[3] + m and b[1] < box[3] + m
                   for b in self.boxes)
        out = (box[0] < -1e-9) or (box[1] < -1e-9) or (box[2] > 1 + 1e-9) or (box[3] > 1 + 1e-9)
        return n + 10_000.0 * hits + 1e6 * out

    def best_spot(self, w: float, h: float) -> tuple[float, float, float, float]:
        """The box of size (w, h) that hides least, preferring the edges and corners of the panel."""
        best = None
        for u0 in np.linspace(0.01, max(0.99 - w, 0.01), 9):
            for v0 in np.linspace(0.01, max(0.99 - h, 0.01), 9):
                box = (float(u0), float(v0), float(u0 + w), float(v0 + h))
                edge = min(u0, 1 - u0 - w) + min(v0, 1 - v0 - h)
                c = self.cost(box) + 20.0 * edge
                if best is None or c < best[0]:
                    best = (c, box)
        assert best is not None
        return best[1]


def _corner_note(ax: Axes, text: str, space: _Space) -> None:
    """Put a small note where in the panel it hides least."""
    w, h = space.text_size(text, 7.5)
    box = space.best_spot(w, h)
    space.add_box(box)
    ax.text(box[0], box[3], text, transform=ax.transAxes, ha="left", va="top", fontsize=7.5, color="0.3", zorder=8,
            bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.8", "alpha": 0.9})


def _layout(fig: Figure) -> None:
    """Run the constrained layout now, so labels can be placed in the axes' final sizes."""
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)


def _legend(fig: Figure, legend: dict[str, Any]) -> None:
    fig.legend(list(legend.values()), list(legend.keys()), loc="outside lower center", ncol=min(4, len(legend)),
               frameon=False, fontsize=9, handlelength=2.6)


# ------------------------------------------------------------------------------------ text
def _sign(v: int) -> str:
    return "+" if v > 0 else _MINUS


def _label(b: Branch) -> str:
    return str(Branch(*b)).replace("-", _MINUS)


def _num(v: float, digits: int) -> str:
    """A number with up to ``digits`` decimals, trailing zeros dropped, with a real minus sign."""
    s = f"{v:.{digits}f}".rstrip("0").rstrip(".") if digits > 0 else f"{v:.0f}"
    s = "0" if s in ("-0", "") else s
    return s.replace("-", _MINUS)


def _is_full(lo: float, hi: float) -> bool:
    return lo <= -math.pi + 1e-12 and hi >= math.pi - 1e-12


def _range_fmt(lo: float, hi: float) -> str:
    return ".1f" if hi - lo > math.radians(20) else ".2f"


def _window_name(lo: float, hi: float) -> str:
    if _is_full(lo, hi):
        return "full turn"
    return f"γ ∈ [{_num(math.degrees(lo), 3)}°, {_num(math.degrees(hi), 3)}°]"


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
    from robot.spatial import euler_zyx_from_matrix

    p = ", ".join(_num(v, 1) for v in T[:3, 3] * 1000.0)
    e = ", ".join(_num(v, 1) for v in np.degrees(euler_zyx_from_matrix(T[:3, :3])))
    return f"target p = [{p}] mm, ZYX = [{e}]°"


# ------------------------------------------------------------------------------------ axes
def _into_arr(v: np.ndarray, lo: float) -> np.ndarray:
    return lo + np.mod(v - lo, 360.0)


def _angle_ticks(ax: Axes, which: str) -> None:
    """Ticks at round angles: multiples of 45° on wide axes, else matplotlib's nice steps."""
    from matplotlib.ticker import MaxNLocator, MultipleLocator

    axis = ax.xaxis if which == "x" else ax.yaxis
    a, b = ax.get_xlim() if which == "x" else ax.get_ylim()
    if abs(b - a) >= 180:
        axis.set_major_locator(MultipleLocator(45 if abs(b - a) <= 400 else 90))
    else:
        axis.set_major_locator(MaxNLocator(nbins=8, steps=[1, 2, 2.5, 5, 10]))
