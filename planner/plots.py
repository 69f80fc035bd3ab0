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

The motion plots take the planner's results: :func:`plot_joint_motion` the joint angles and their
derivatives against the limits (Figs 11, 14, 17, 20), :func:`plot_tool_path` the tool's position,
attitude and its errors from the straight line (Figs 12–13, 18–19), :func:`plot_workspace` the
healthy and the locked arm's workspaces (Figs 2–3). Positions are shown in mm, time in s.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping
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
    from planner.trajectory import JointTrajectory
    from robot import Arm
    from robot.workspace import Workspace

__all__ = ["DPI", "FIGSIZE", "MOTION_FIGSIZE", "PATH_FIGSIZE", "WORKSPACE_FIGSIZE", "plot_all_joints",
           "plot_joint_motion", "plot_locked_joint", "plot_tool_path", "plot_workspace"]

#: Figure size [in] and resolution of the saved PNGs: 1200 × 720 px, readable at 100 % zoom.
FIGSIZE = (10.0, 6.0)
DPI = 120
#: Sizes [in] of the joint-motion, tool-path and workspace PNGs: 1200 × 1080, 1680 × 840, 1200 × 1080 px.
MOTION_FIGSIZE = (10.0, 9.0)
PATH_FIGSIZE = (14.0, 7.0)
WORKSPACE_FIGSIZE = (10.0, 9.0)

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

    fig = mpl.Figure(figsize=FIGSIZE, dpi=DPI, layout="none")  # type: ignore[arg-type]  # "none": no layout engine (valid, missing from the stubs)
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
    _arrange(fig, fig.suptitle(head + "\n" + _subtitle(sweep, target), fontsize=11.5))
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

    fig = mpl.Figure(figsize=FIGSIZE, dpi=DPI, layout="none")  # type: ignore[arg-type]  # "none": no layout engine (valid, missing from the stubs)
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
            legend.setdefault("root γ", _rule(ax, gd, True, color="0.15", ls="--", lw=0.9, zorder=2))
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
    _arrange(fig, fig.suptitle(head + "\n" + _subtitle(sweep, target), fontsize=11.5))
    if locked is not None:  # the compensation range's labels, where they hide least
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


def plot_joint_motion(
    traj: JointTrajectory, arm: Arm, path: str | Path | None = None, *, title: str | None = None,
    events: Mapping[str, float] | None = None, locked_joint: int | None = None,
) -> Figure:
    """The six joints against time [s] (paper Figs 11, 14, 17, 20): four stacked panels of the angles
    [deg], velocities [deg/s], accelerations [deg/s²] and jerks [deg/s³], one colour per joint, the
    locked joint dashed. Each joint's limits (``arm.v_max``, ``a_max``, ``j_max`` [rad/s…], shown in
    deg; the position limits where the motion comes near them) are thin lines of its colour; joints
    sharing a limit share one line, dashed in their colours in turn. ``events`` {label: time [s]}
    are vertical markers (e.g. ``{"joint 2 seizes": stop.t_fail}``). ``locked_joint`` (1..6) names
    the joint to draw as locked where the trajectory does not (a joined one, locking part-way).
    ``path`` saves a PNG of :data:`MOTION_FIGSIZE` at :data:`DPI`. Returns the Figure.
    """
    mpl = _mpl()
    t, series = _check_traj(traj)
    lim = _check_arm(arm)
    ev = _check_events(events, t)
    locked = getattr(traj, "locked_joint", None)
    if locked_joint is not None:
        if isinstance(locked_joint, bool) or not isinstance(locked_joint, numbers.Integral) or not 1 <= locked_joint <= 6:
            raise InputError(f"locked_joint: expected a joint number 1..6, got {locked_joint!r}")
        locked = int(locked_joint)
    moves = locked is not None and bool(np.ptp(series[0][:, locked - 1]) > 0)  # locks part-way
    tag = " (locks part-way)" if moves else " (locked)"
    sparse = len(t) < _SPARSE

    fig = mpl.Figure(figsize=MOTION_FIGSIZE, dpi=DPI, layout="none")  # type: ignore[arg-type]  # "none": no layout engine (valid, missing from the stubs)
    mpl.FigureCanvasAgg(fig)
    axes = fig.subplots(4, 1, sharex=True)
    axes[0].set_xlim(t[0], t[-1])
    legend: dict[str, Any] = {}
    outside: dict[Any, list[Any]] = {}  # the limits' labels, right of the panels
    peaks = []
    for row, (ax, (name, unit, y)) in enumerate(zip(axes, (
            ("angle", "deg", series[0]), ("velocity", "deg/s", series[1]),
            ("acceleration", "deg/s²", series[2]), ("jerk", "deg/s³", series[3])), strict=True)):
        yd = np.degrees(y)
        for k in range(6):
            lab = f"joint {k + 1}" + (tag if locked == k + 1 else "")
            (ln,) = ax.plot(t, yd[:, k], color=_JOINT_COLORS[k], lw=2.0 if locked == k + 1 else 1.5,
                            ls=(0, (6, 3)) if locked == k + 1 else "-", marker="." if sparse else None, ms=4,
                            drawstyle="steps-post" if row == 3 else "default", zorder=3)
            legend.setdefault(lab, ln)
        if row == 0:
            lines = _position_limits(yd, np.degrees(lim[0]), np.degrees(lim[1]))
        else:
            m = np.degrees(lim[row + 1])
            lines = [(v, ks) for v, ks in _limit_groups(m)] + [(-v, ks) for v, ks in _limit_groups(m)]
            u = np.abs(y).max(axis=0) / lim[row + 1]
            peaks.append((name, float(u.max()), int(np.argmax(u)) + 1))
        for v, ks in lines:
            h = _limit_line(ax, v, ks)
            legend.setdefault("joint limits (each joint's colour)", h)
        if lines:
            outside[ax] = _limit_labels(ax, lines, unit)
        y0, y1 = np.nanmin(yd), np.nanmax(yd)
        for v, _ in lines:
            y0, y1 = min(y0, v), max(y1, v)
        pad = 0.08 * (y1 - y0) if y1 > y0 else 1.0
        ax.set_ylim(y0 - pad, y1 + pad)
        if row == 0:
            _event_room(ax, ev)
        ax.set_ylabel(f"{name}\n[{unit}]", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        for _, te in ev:
            legend.setdefault("events", _rule(ax, te, True, color="0.2", ls=":", lw=1.3, zorder=4))
    _event_labels(axes[0], ev)
    axes[-1].set_xlabel("time [s]", fontsize=9)
    fig.legend(list(legend.values()), list(legend.keys()), loc="outside lower center",
               ncol=len(legend) if len(legend) <= 7 else (len(legend) + 1) // 2, frameon=False, fontsize=9,
               handlelength=2.6)

    if title is None:
        title = "Joint motion"
        angle = getattr(traj, "locked_angle", None) if locked_joint is None else None
        if locked is not None:
            angle = float(series[0][-1, locked - 1]) if angle is None else angle
            title += f" — joint {locked} {'locks' if moves else 'locked'} at {_num(math.degrees(angle), 2)}°"
        title += f", {_num(t[-1] - t[0], 2)} s"
    sub = "peak |value| / limit: " + ", ".join(f"{n} {u * 100:.0f} % (joint {k})" for n, u, k in peaks)
    _arrange(fig, fig.suptitle(f"{title}\n{sub}", fontsize=11.5), outside=outside)
    return _finish(fig, path)


def plot_tool_path(
    traj: JointTrajectory, arm: Arm, line: Any = None, path: str | Path | None = None, *,
    line_poses: np.ndarray | None = None, title: str | None = None, events: Mapping[str, float] | None = None,
    line_start: float | None = None,
) -> Figure:
    """The tool against time [s] (paper Figs 12–13, 18–19): its position x, y, z [mm], its attitude as
    ZYX Euler angles [deg], its distance from the straight line (in nm, µm or mm, whichever reads)
    and the angle [deg] between its attitude and the slerped one (with the paper's 2° bound), beside
    a 3-D view of the path and the line.

    ``line`` is ``(p_start, p_goal)`` (3,) [m], or the :class:`planner.line.CartesianPath` (then its
    slerped poses are ``line_poses``), or None (the ends of ``line_poses``, else the tool's poses at
    ``line_start`` and at the end). The slerp runs from the first to the last ``line_poses``
    attitude (default: the tool's at ``line_start`` and at the end), at the fraction of the line the
    tool has covered. ``line_start`` [s] is where the line begins in a joined trajectory (earlier
    samples, e.g. a stop after a failure, are drawn grey and have no errors). ``events`` as in
    :func:`plot_joint_motion`. ``path`` saves a PNG of :data:`PATH_FIGSIZE`. Returns the Figure.
    """
    mpl = _mpl()
    t, series = _check_traj(traj)
    _check_arm(arm)
    ev = _check_events(events, t)
    P = _poses(traj, arm, series[0])
    if line_poses is None and hasattr(line, "line") and not isinstance(line, np.ndarray):
        line_poses = line.line
        line = None
    W = None if line_poses is None else _check_poses(line_poses, "line_poses")
    if line_start is None:
        k0 = 0
    else:
        ls_ = _finite_scalar(line_start, "line_start")
        if not t[0] - 1e-9 <= ls_ <= t[-1]:
            raise InputError(f"line_start: {ls_} s is outside the trajectory's time span [{t[0]:.3f}, {t[-1]:.3f}] s")
        k0 = int(np.searchsorted(t, ls_ - 1e-9))
    if line is not None:
        a, c = _check_line(line)
    elif W is not None:
        a, c = W[0, :3, 3], W[-1, :3, 3]
    else:
        a, c = P[k0, :3, 3], P[-1, :3, 3]
    R0, R1 = (W[0, :3, :3], W[-1, :3, :3]) if W is not None else (P[k0, :3, :3], P[-1, :3, :3])

    from planner.line import slerp
    from robot.spatial import euler_zyx_from_matrix, rotation_angle

    pos = P[:, :3, 3]
    d = c - a
    L2 = float(d @ d)
    u = np.clip((pos - a) @ d / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(t))
    dist = np.linalg.norm(pos - (a + u[:, None] * d), axis=1)
    att = np.degrees(rotation_angle(P[:, :3, :3], slerp(R0, R1, u)))
    dist[:k0] = np.nan
    att[:k0] = np.nan
    scale, dunit = _length_unit(float(np.nanmax(dist)))
    euler = np.degrees(np.unwrap(euler_zyx_from_matrix(P[:, :3, :3]), axis=0))
    sparse = len(t) < _SPARSE

    fig = mpl.Figure(figsize=PATH_FIGSIZE, dpi=DPI, layout="none")  # type: ignore[arg-type]  # "none": no layout engine (valid, missing from the stubs)
    mpl.FigureCanvasAgg(fig)
    gs = fig.add_gridspec(2, 3, width_ratios=[1.0, 1.0, 1.15])
    ax_p = fig.add_subplot(gs[0, 0])
    ax_e = fig.add_subplot(gs[0, 1], sharex=ax_p)
    ax_d = fig.add_subplot(gs[1, 0], sharex=ax_p)
    ax_a = fig.add_subplot(gs[1, 1], sharex=ax_p)
    ax_3 = fig.add_subplot(gs[:, 2], projection="3d")
    ax_p.set_xlim(t[0], t[-1])
    mk = "." if sparse else None
    for k, (nm, col) in enumerate(zip("xyz", _XYZ_COLORS, strict=True)):
        ax_p.plot(t, pos[:, k] * 1000.0, color=col, lw=1.6, marker=mk, ms=4, label=nm)
    for k, (nm, col) in enumerate(zip(("yaw (about z)", "pitch (about y)", "roll (about x)"),
                                       _XYZ_COLORS[::-1], strict=True)):
        ax_e.plot(t, euler[:, k], color=col, lw=1.6, marker=mk, ms=4, label=nm)
    ax_d.plot(t, dist * scale, color="#8c564b", lw=1.4, marker=mk, ms=4, label="distance from the line")
    ax_a.plot(t, att, color="#9467bd", lw=1.4, marker=mk, ms=4, label="angle to the slerped attitude")
    dmax, amax = float(np.nanmax(dist)), float(np.nanmax(att))
    kd, ka = int(np.nanargmax(dist)), int(np.nanargmax(att))
    ax_d.plot([t[kd]], [dmax * scale], "o", ms=5, mfc="none", mec="#8c564b", zorder=5)
    ax_a.plot([t[ka]], [amax], "o", ms=5, mfc="none", mec="#9467bd", zorder=5)
    ax_d.set_ylim(0.0, max(dmax * scale, 1e-12) * 1.25 if dmax > 0 else 1.0)
    off = amax < 0.25 * _PAPER_ATTITUDE_BOUND
    ax_a.axhline(_PAPER_ATTITUDE_BOUND, color="k", ls="--", lw=1.0,
                 label=f"paper's bound {_num(_PAPER_ATTITUDE_BOUND, 1)}°" + (" (above, off the scale)" if off else ""))
    ax_a.set_ylim(0.0, amax * 1.3 if off else max(amax, _PAPER_ATTITUDE_BOUND) * 1.15)
    if k0 > 0:
        for ax in (ax_d, ax_a):
            ax.axvspan(t[0], t[k0], color="0.9", zorder=0, lw=0)
            ax.text(0.5 * (t[0] + t[k0]), 0.5, "before the line", transform=ax.get_xaxis_transform(), ha="center",
                    va="center", fontsize=8, color="0.45", rotation=90 if t[k0] - t[0] < 0.25 * (t[-1] - t[0]) else 0)
    for ax, ttl, ylab in (
            (ax_p, "Tool position", "position [mm]"), (ax_e, "Tool attitude (ZYX Euler angles)", "angle [deg]"),
            (ax_d, f"Off the straight line: max {_sig(dmax * scale)} {dunit} at {_num(t[kd], 2)} s"
                   + (" (round-off)" if dmax < 1e-9 else ""),
             f"distance [{dunit}]"),
            (ax_a, f"Off the slerped attitude: max {_sig(amax)}° at {_num(t[ka], 2)} s", "angle [deg]")):
        ax.set_title(ttl, fontsize=10, y=1.0)
        ax.set_ylabel(ylab, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        for _, te in ev:
            _rule(ax, te, True, color="0.2", ls=":", lw=1.3, zorder=4)
        ax.legend(fontsize=8, loc="best", framealpha=0.85)
    for ax in (ax_d, ax_a):
        ax.set_xlabel("time [s]", fontsize=9)
    for ax in (ax_p, ax_e):
        ax.tick_params(labelbottom=False)
    _event_room(ax_p, ev)
    _event_labels(ax_p, ev)
    _path_3d(ax_3, pos * 1000.0, k0, a * 1000.0, c * 1000.0, None if W is None else W[:, :3, 3] * 1000.0)

    if title is None:
        title = (f"Tool path — straight line of {_num(math.sqrt(L2) * 1000.0, 1)} mm in "
                 f"{_num(t[-1] - t[k0], 2)} s")
        if getattr(traj, "locked_joint", None) is not None:
            title += f", joint {traj.locked_joint} locked"
        if k0 > 0:
            title += f", after {_num(t[k0] - t[0], 2)} s of motion before it (grey)"
    _arrange(fig, fig.suptitle(title, fontsize=11.5))
    return _finish(fig, path)


def plot_workspace(
    healthy: Workspace, failed: Workspace | None = None, path: str | Path | None = None, *, title: str | None = None,
    max_points: int = 20_000,
) -> Figure:
    """The workspaces (paper Figs 2–3): the healthy arm's sampled tool positions [mm] and, over them
    in a contrasting colour, the locked arm's, seen from above (x–y), the front (x–z) and the side
    (y–z), plus a 3-D view; the volumes [m³] and their ratio in the title. Each cloud is subsampled
    to ``max_points`` (seeded, so the picture is reproducible). ``path`` saves a PNG of
    :data:`WORKSPACE_FIGSIZE`. Returns the Figure.
    """
    mpl = _mpl()
    Ph = _check_workspace(healthy, "healthy")
    Pf = None if failed is None else _check_workspace(failed, "failed")
    if isinstance(max_points, bool) or not isinstance(max_points, numbers.Integral) or max_points < 1:
        raise InputError(f"max_points: expected a positive whole number, got {max_points!r}")
    rng = np.random.default_rng(0)
    Ph = _subsample(Ph, int(max_points), rng) * 1000.0
    Pf = None if Pf is None else _subsample(Pf, int(max_points), rng) * 1000.0

    fig = mpl.Figure(figsize=WORKSPACE_FIGSIZE, dpi=DPI, layout="none")
    mpl.FigureCanvasAgg(fig)
    gs = fig.add_gridspec(2, 2)
    views = (((0, 1), "x–y (from above)"), ((0, 2), "x–z (from the front)"), ((1, 2), "y–z (from the side)"))
    n_h = len(healthy.points)
    n_f = n_h if failed is None else len(failed.points)
    lab_h = f"healthy arm: {_num(healthy.volume, 2)} m³ ({len(Ph):,} of {n_h:,} points shown)"
    lab_f = None
    if Pf is not None:
        lab_f = f"{_locked_text(failed)}: {_num(failed.volume, 2)} m³ ({len(Pf):,} of {n_f:,} points shown)"
    hi = float(np.abs(Ph).max() if Pf is None else max(np.abs(Ph).max(), np.abs(Pf).max())) * 1.05
    for n, ((i, j), name) in enumerate(views):
        ax = fig.add_subplot(gs[n // 2, n % 2])
        ax.plot(Ph[:, i], Ph[:, j], ls="none", marker=".", ms=2.2, mew=0, color=_WS_HEALTHY, alpha=0.45,
                rasterized=True)
        if Pf is not None:
            ax.plot(Pf[:, i], Pf[:, j], ls="none", marker=".", ms=2.2, mew=0, color=_WS_FAILED, alpha=0.45,
                    rasterized=True)
        ax.plot([0.0], [0.0], "k+", ms=9, mew=1.5, zorder=5)
        ax.set_xlim(-hi, hi)
        ax.set_ylim(-hi, hi)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{'xyz'[i]} [mm]", fontsize=9)
        ax.set_ylabel(f"{'xyz'[j]} [mm]", fontsize=9)
        ax.set_title(name, fontsize=10, y=1.0)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
    ax3 = fig.add_subplot(gs[1, 1], projection="3d")
    m3 = min(len(Ph), 6000)
    ax3.scatter(Ph[:m3, 0], Ph[:m3, 1], Ph[:m3, 2], s=2.5, c=_WS_HEALTHY, alpha=0.35, lw=0, rasterized=True)
    if Pf is not None:
        mf = min(len(Pf), 6000)
        ax3.scatter(Pf[:mf, 0], Pf[:mf, 1], Pf[:mf, 2], s=2.5, c=_WS_FAILED, alpha=0.45, lw=0, rasterized=True)
    for setlim in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
        setlim(-hi, hi)
    ax3.set_box_aspect((1, 1, 1), zoom=1.0)
    ax3.set_xlabel("x [mm]", fontsize=8)
    ax3.set_ylabel("y [mm]", fontsize=8)
    ax3.set_zlabel("z [mm]", fontsize=8)
    _few_ticks(ax3)
    ax3.set_title(f"3-D ({m3:,} points per arm)" if Pf is not None else f"3-D ({m3:,} points)", fontsize=10)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="none", marker="o", ms=8, color=_WS_HEALTHY, label=lab_h)]
    if lab_f is not None:
        handles.append(Line2D([], [], ls="none", marker="o", ms=8, color=_WS_FAILED, label=lab_f))
    fig.legend(handles, [h.get_label() for h in handles], loc="outside lower center", ncol=2, frameon=False,
               fontsize=9.5)

    if title is None:
        title = "Workspace of the healthy arm"
        if failed is not None:
            title += f" and of the arm with {_locked_text(failed, short=True)}"
    counts = (f"{n_h:,} samples" if failed is None else f"{n_h:,} samples each" if n_f == n_h
              else f"{n_h:,} and {n_f:,} samples")
    sub = f"volume = occupied {_num(healthy.voxel * 1000.0, 1)} mm voxels of {counts}: " \
          f"healthy {_num(healthy.volume, 2)} m³"
    if failed is not None:
        sub += f", locked {_num(failed.volume, 2)} m³ = {_num(100.0 * failed.ratio_to(healthy), 1)} %"
        if not math.isclose(failed.voxel, healthy.voxel):
            sub += f" (its voxels are {_num(failed.voxel * 1000.0, 1)} mm: not like for like)"
    # the 3-D view's z label and ticks reach ~0.28 in beyond its box on the right
    _arrange(fig, fig.suptitle(f"{title}\n{sub}", fontsize=11.5), extra={ax3: (0.0, 0.28, 0.0, 0.0)})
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
        # never registered with pyplot: nothing to close. zlib level 3 instead of 6: the same pixels,
        # a file ~2 % larger, written in two thirds of the time
        fig.savefig(p, format="png", dpi=DPI, pil_kwargs={"compress_level": 3})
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
    ax.set_title("full turn" if full else "zoom: " + _window_name(lo, hi), fontsize=10, y=1.0)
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


def _rule(ax: Axes, v: float, vertical: bool = False, **kw: Any) -> Any:
    """A line across the whole panel at ``v`` (data), as ``axhline``/``axvline`` draw it, for a panel
    whose limits along ``v`` are set explicitly: it leaves the data limits alone (and so skips the
    bookkeeping that makes ``axhline`` several times slower)."""
    from matplotlib.lines import Line2D

    if vertical:
        line = Line2D([v, v], [0.0, 1.0], transform=ax.get_xaxis_transform(which="grid"), **kw)
    else:
        line = Line2D([0.0, 1.0], [v, v], transform=ax.get_yaxis_transform(which="grid"), **kw)
    ax.add_artist(line)
    return line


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
            _rule(ax, _into(val, lo), color=color, lw=0.8, ls=":", alpha=0.9, zorder=1)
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


_PAD = 3.0 / 72.0  # in: the gap round every block of the layout (as matplotlib's constrained layout)
_SPACE = 0.02  # fraction of the figure shared out as extra gaps between grid cells (ditto)


def _arrange(fig: Figure, title: Any = None, *, outside: Mapping[Any, list[Any]] | None = None,
             extra: Mapping[Any, tuple[float, float, float, float]] | None = None) -> None:
    """Place the axes of the figure's grid as matplotlib's constrained layout would, but cheaply.

    Constrained layout measures every axes' full tight box (every tick built and laid out) twice
    per layout, and ``savefig`` draws the whole figure once more, unseen, to lay it out before the
    real draw: most of a plot's time. The figure sizes are fixed, so only the texts round the axes
    vary; this measures just those — the tick labels from the axes' locators and formatters, the
    axis labels, the titles, the ``outside`` texts of an axes (annotations right of it), the
    figure legends (at the bottom) and the suptitle ``title`` (shrunk if it is wider than the
    figure) — then gives each grid column and row the margins its axes need, with constrained
    layout's pads, and shares the rest out by the grid's ratios. The tick labels are measured
    again once the axes have their new sizes (their locators may pick other ticks). ``extra``
    adds margins [in] (left, right, top, bottom) to an axes: what a 3-D axes draws beyond its box.
    Labels placed afterwards see the final positions.
    """
    ruler = _Ruler(fig)
    W, H = fig.bbox.width, fig.bbox.height
    pad = _PAD * fig.dpi
    top = bottom = 0.0
    if title is not None:
        _fit_width(title, W - 2 * pad, ruler.rd)
        title.set_y(1.0 - pad / H)  # its top, as constrained layout aligns a suptitle
        top = title.get_window_extent(ruler.rd).height + 2 * pad
    for leg in fig.legends:  # all at the bottom, centred
        bottom = max(bottom, leg.get_window_extent(ruler.rd).height + 2 * pad)
    gs = fig.axes[0].get_subplotspec().get_gridspec()  # type: ignore[union-attr]
    nr, nc = gs.get_geometry()
    wr = np.asarray(gs.get_width_ratios() or [1.0] * nc, dtype=float)
    hr = np.asarray(gs.get_height_ratios() or [1.0] * nr, dtype=float)
    gap_w, gap_h = max(pad, _SPACE / 2 / nc * W), max(pad, _SPACE / 2 / nr * H)  # a cell's inner pads
    L0 = np.array([pad if c == 0 else gap_w for c in range(nc)])
    R0 = np.array([pad if c == nc - 1 else gap_w for c in range(nc)])
    T0 = np.array([pad if r == 0 else gap_h for r in range(nr)])
    B0 = np.array([pad if r == nr - 1 else gap_h for r in range(nr)])
    fixed = {ax: _fixed_deco(ax, ruler, [] if outside is None else outside.get(ax, []),
                             (0.0, 0.0, 0.0, 0.0) if extra is None else extra.get(ax, (0.0, 0.0, 0.0, 0.0)))
             for ax in fig.axes}
    for _ in range(2):
        L, R, T, B = L0.copy(), R0.copy(), T0.copy(), B0.copy()
        for ax in fig.axes:
            ss = ax.get_subplotspec()
            le, ri, to, bo = _deco(ax, ruler, fixed[ax])
            c0, c1, r0, r1 = ss.colspan.start, ss.colspan.stop - 1, ss.rowspan.start, ss.rowspan.stop - 1  # type: ignore[union-attr]
            L[c0], R[c1] = max(L[c0], L0[c0] + le), max(R[c1], R0[c1] + ri)
            T[r0], B[r1] = max(T[r0], T0[r0] + to), max(B[r1], B0[r1] + bo)
        cw = wr * max(W - L.sum() - R.sum(), 0.1 * W) / wr.sum()  # the axes' own widths and heights
        rh = hr * max(H - top - bottom - T.sum() - B.sum(), 0.1 * H) / hr.sum()
        x0 = np.cumsum(np.concatenate([[0.0], (L + cw + R)[:-1]])) + L  # column lefts
        y1 = H - top - np.cumsum(np.concatenate([[0.0], (T + rh + B)[:-1]])) - T  # row tops
        for ax in fig.axes:
            ss = ax.get_subplotspec()
            c0, c1, r0, r1 = ss.colspan.start, ss.colspan.stop - 1, ss.rowspan.start, ss.rowspan.stop - 1  # type: ignore[union-attr]
            left, right, low, high = x0[c0], x0[c1] + cw[c1], y1[r1] - rh[r1], y1[r0]
            ax.set_position((left / W, low / H, (right - left) / W, (high - low) / H))
    # the axis labels where matplotlib's draw would put them, beyond the tick labels: fixed now,
    # the draw need not measure every tick label once more to find the place
    pins: list[tuple[Any, float]] = []
    for ax in fig.axes:
        if ax.name == "rectilinear":
            ax.apply_aspect()  # an equal-aspect box shrinks inside its place, as the draw will do
            _deco(ax, ruler, fixed[ax], pins)
    for axis, off in pins:
        box = axis.axes.get_position()
        if axis is axis.axes.xaxis:
            axis.set_label_coords(0.5, -off / (box.height * H))
        else:
            axis.set_label_coords(-off / (box.width * W), 0.5)


class _Ruler:
    """Text sizes [px] as matplotlib lays texts out, through one probe text: the sizes land in
    matplotlib's own text-metrics cache, which the draw then reuses."""

    def __init__(self, fig: Figure) -> None:
        from matplotlib.text import Text

        self.rd = fig.canvas.get_renderer()  # type: ignore[attr-defined]  # the Agg canvas has it
        self.px = fig.dpi / 72.0
        self.probe = Text()
        self.probe.set_figure(fig)
        self.known: dict[tuple[str, int], tuple[float, float]] = {}

    def sizes(self, texts: list[str], prop: Any) -> list[tuple[float, float]]:
        key = hash(prop)
        if any((t, key) not in self.known for t in texts):
            self.probe.set_fontproperties(prop)
            for t in texts:
                if (t, key) not in self.known:
                    self.probe.set_text(t)
                    e = self.probe.get_window_extent(self.rd)
                    self.known[t, key] = (e.width, e.height)
        return [self.known[t, key] for t in texts]


def _fit_width(text: Any, width: float, rd: Any) -> None:
    """Shrink a text's font until it is at most ``width`` [px] wide."""
    w = text.get_window_extent(rd).width
    if w > width:
        text.set_fontsize(max(6.0, text.get_fontsize() * width / w * 0.98))


def _fixed_deco(ax: Axes, ruler: _Ruler, outside: list[Any], extra: tuple[float, float, float, float]) -> dict:
    """What of an axes' surroundings does not change when it is resized: the sizes [px] of its axis
    labels and title, and how far its ``outside`` texts (annotations left-aligned at its right edge,
    offset in points, like the limits' labels) and the ``extra`` [in] reach beyond it."""
    fig = ax.figure
    H = fig.bbox.height
    box = ax.get_position(original=True)
    out: dict[str, Any] = {"extra": [e * fig.dpi for e in extra]}
    for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
        lab = axis.label
        ext = lab.get_window_extent(ruler.rd) if lab.get_visible() and lab.get_text() else None
        out[name] = 0.0 if ext is None else axis.labelpad * ruler.px + (ext.height if name == "x" else ext.width)
    out["title"] = None
    if ax.title.get_text():  # placed relative to the axes: its height above it stays
        ext = ax.title.get_window_extent(ruler.rd)
        out["title"] = (ext.width, ext.y1 - box.y1 * H)
    for t in outside:  # left-aligned at the right edge, ``xytext`` points further right
        w = ruler.sizes([t.get_text()], t.get_fontproperties())[0][0]
        out["extra"][1] = max(out["extra"][1], t.xyann[0] * ruler.px + w)
    return out


def _deco(ax: Axes, ruler: _Ruler, fixed: dict, pins: list | None = None) -> tuple[float, float, float, float]:
    """How far [px] an axes' tick marks and labels, axis labels, title and other texts reach beyond
    its box (left, right, top, bottom). Raises the title over a y offset text, as matplotlib would.
    ``pins`` gets (axis, distance [px] of its label from the spine), where matplotlib would put it."""
    fig = ax.figure
    px = ruler.px
    box = ax.get_position(original=pins is None)  # for the labels: the box as drawn
    bw, bh = box.width * fig.bbox.width, box.height * fig.bbox.height
    le, ri, to, bo = fixed["extra"]
    if ax.name == "rectilinear":
        lift = 0.0  # of the title [px], over a y offset text
        for axis, horiz in ((ax.xaxis, True), (ax.yaxis, False)):
            tick = axis.get_major_ticks(1)[0]  # built now or at the draw: its font, pad, length
            reach = tick.get_tick_padding() * px if tick.tick1line.get_visible() else 0.0
            labels, offset = _tick_labels(axis) if tick.label1.get_visible() else ([], "")
            if labels:
                sizes = ruler.sizes([t for _, t in labels], tick.label1.get_fontproperties())
                v0, v1 = axis.get_view_interval()
                span = bw if horiz else bh
                for (v, _), (w, h) in zip(labels, sizes, strict=True):  # the end labels overhang
                    u, half = (v - v0) / (v1 - v0) * span, (w if horiz else h) / 2
                    if horiz:
                        le, ri = max(le, half - u), max(ri, u + half - span)
                    else:
                        bo, to = max(bo, half - u), max(to, u + half - span)
                reach = (tick.get_pad() + tick.get_tick_padding()) * px + max(s[1] if horiz else s[0] for s in sizes)  # type: ignore[func-returns-value,operator]
                if offset:  # "1e−5", "+1.234e3": at the axis' far end, beyond its tick labels
                    oh = ruler.sizes([offset], axis.offsetText.get_fontproperties())[0][1]
                    if horiz:
                        bo = max(bo, reach + 3 * px + oh)
                    else:
                        to, lift = max(to, 3 * px + oh), 4 * px + oh
            if pins is not None and axis.label.get_visible() and axis.label.get_text():
                pins.append((axis, reach + axis.labelpad * px))
            if horiz:
                bo = max(bo, reach + fixed["x"])
            else:
                le = max(le, reach + fixed["y"])
        if ax.title.get_text():
            ax.title.set_y(1.0 + lift / bh)
    if fixed["title"] is not None:
        tw, above = fixed["title"]
        to = max(to, above + (ax.title.get_position()[1] - 1.0) * bh)
        le, ri = max(le, (tw - bw) / 2), max(ri, (tw - bw) / 2)
    return le, ri, to, bo


def _tick_labels(axis: Any) -> tuple[list[tuple[float, str]], str]:
    """The (value, text) of the major tick labels the axis will draw, and its offset text."""
    locs = np.asarray(axis.get_majorticklocs(), dtype=float)
    lo, hi = sorted(axis.get_view_interval())
    fmt = axis.get_major_formatter()
    texts = fmt.format_ticks(locs)
    tol = 1e-9 * max(hi - lo, 1e-300)
    return [(float(v), t) for v, t in zip(locs, texts, strict=True) if lo - tol <= v <= hi + tol and t], fmt.get_offset()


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


# ------------------------------------------------------------------------------------ motion inputs
def _finite_scalar(v: Any, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(float(v)):
        raise InputError(f"{name}: expected a finite number, got {v!r}")
    return float(v)


def _check_traj(traj: Any) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """t (K,) and q, qd, qdd, qddd (K, 6) of a JointTrajectory, as float arrays, checked."""
    for name in ("t", "q", "qd", "qdd", "qddd"):
        if not hasattr(traj, name):
            raise InputError(f"traj: expected a planner.trajectory.JointTrajectory, got {type(traj).__name__}")
    try:
        t = np.asarray(traj.t, dtype=np.float64)
        arrs = tuple(np.asarray(getattr(traj, n), dtype=np.float64) for n in ("q", "qd", "qdd", "qddd"))
    except (TypeError, ValueError):
        raise InputError("traj: its samples are not numeric arrays") from None
    if t.ndim != 1 or t.size < 2:
        raise InputError(f"traj: t must have shape (K,) with K ≥ 2 samples, got {t.shape}")
    for n, x in zip(("q", "qd", "qdd", "qddd"), arrs, strict=True):
        if x.shape != (t.size, 6):
            raise InputError(f"traj: {n} must have shape ({t.size}, 6) to match t, got {x.shape}")
    if not (np.all(np.isfinite(t)) and all(np.all(np.isfinite(x)) for x in arrs)):
        raise InputError("traj: the samples contain NaN or inf")
    if np.any(np.diff(t) <= 0):
        raise InputError("traj: t must increase strictly")
    return t, arrs


def _check_arm(arm: Any) -> tuple[np.ndarray, ...]:
    """q_min, q_max, v_max, a_max, j_max (6,) [rad…] of an Arm."""
    out = []
    for name in ("q_min", "q_max", "v_max", "a_max", "j_max"):
        v = np.asarray(getattr(arm, name, None), dtype=object)
        try:
            v = v.astype(np.float64)
        except (TypeError, ValueError):
            v = np.empty(0)
        if v.shape != (6,) or not callable(getattr(arm, "fk", None)):
            raise InputError(f"arm: expected a robot.Arm (with fk and 6 {name} limits), got {type(arm).__name__}")
        out.append(v)
    return tuple(out)


def _check_events(events: Any, t: np.ndarray) -> list[tuple[str, float]]:
    if events is None:
        return []
    if not isinstance(events, Mapping):
        raise InputError(f"events: expected a dict {{label: time [s]}}, got {type(events).__name__}")
    out = []
    for k, v in events.items():
        if not isinstance(k, str):
            raise InputError(f"events: labels must be texts, got {k!r}")
        te = _finite_scalar(v, f"events[{k!r}]")
        if not t[0] - 1e-9 <= te <= t[-1] + 1e-9:
            raise InputError(f"events: {k!r} at {te} s is outside the trajectory's time span [{t[0]:.3f}, {t[-1]:.3f}] s")
        out.append((k, te))
    return sorted(out, key=lambda e: e[1])


def _check_poses(T: Any, name: str) -> np.ndarray:
    try:
        A = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected poses (M, 4, 4) [m], got {type(T).__name__}") from None
    if A.ndim != 3 or A.shape[1:] != (4, 4) or len(A) < 1:
        raise InputError(f"{name}: expected poses of shape (M, 4, 4) [m], got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise InputError(f"{name}: the poses contain NaN or inf")
    return A


def _check_line(line: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        a, c = (np.asarray(v, dtype=np.float64) for v in line)
    except (TypeError, ValueError):
        raise InputError(f"line: expected (p_start, p_goal), two points (3,) [m], got {type(line).__name__}") from None
    if a.shape != (3,) or c.shape != (3,):
        raise InputError(f"line: expected (p_start, p_goal), two points (3,) [m], got shapes {a.shape}, {c.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(c))):
        raise InputError("line: the points contain NaN or inf")
    return a, c


def _poses(traj: Any, arm: Any, q: np.ndarray) -> np.ndarray:
    """The tool poses (K, 4, 4) [m]: the trajectory's own if it has them for every sample, else FK."""
    P = np.asarray(getattr(traj, "pose", np.empty((0, 4, 4))), dtype=np.float64)
    if P.shape == (len(q), 4, 4) and np.all(np.isfinite(P)):
        return P
    return np.asarray(arm.fk(q), dtype=np.float64)


def _check_workspace(ws: Any, name: str) -> np.ndarray:
    for attr in ("points", "volume", "voxel", "locked_joint"):
        if not hasattr(ws, attr):
            raise InputError(f"{name}: expected a robot.workspace.Workspace (from sample_workspace), got {type(ws).__name__}")
    try:
        P = np.asarray(ws.points, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: points are not numeric") from None
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 1:
        raise InputError(f"{name}: points must have shape (n, 3) [m] with n ≥ 1, got {P.shape}")
    if not np.all(np.isfinite(P)):
        raise InputError(f"{name}: points contain NaN or inf")
    return P


# ------------------------------------------------------------------------------------ motion drawing
_JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
_XYZ_COLORS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue
_WS_HEALTHY, _WS_FAILED = "#3b6ea5", "#f08020"
_PAPER_ATTITUDE_BOUND = 2.0  # deg: the paper's attitude error (Figs 13, 19)
_DASH = 5.0  # points: one joint's stretch of a shared limit line


def _limit_groups(m: np.ndarray) -> list[tuple[float, tuple[int, ...]]]:
    """Distinct limit values ``m (6,)`` and the joints (1..6) that have each."""
    out: list[tuple[float, list[int]]] = []
    for k, v in enumerate(m):
        for g in out:
            if math.isclose(g[0], float(v), rel_tol=1e-9, abs_tol=1e-12):
                g[1].append(k + 1)
                break
        else:
            out.append((float(v), [k + 1]))
    return [(v, tuple(ks)) for v, ks in out]


def _position_limits(yd: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[tuple[float, tuple[int, ...]]]:
    """The position limits [deg] worth drawing: those near the motion (else they only squash it)."""
    y0, y1 = float(yd.min()), float(yd.max())
    reach = max(10.0, 0.25 * (y1 - y0))
    out = []
    for v, ks in _limit_groups(lo) + _limit_groups(hi):
        near = [k for k in ks if yd[:, k - 1].min() - reach <= v <= yd[:, k - 1].max() + reach]
        if near:
            out.append((v, tuple(near)))
    return out


def _limit_line(ax: Axes, v: float, joints: tuple[int, ...]) -> Any:
    """A thin limit line at ``v``: one colour per joint that has it, dashed in turn."""
    n = len(joints)
    h = None
    for m, k in enumerate(joints):
        ls = (0, (_DASH, 0.6 * _DASH)) if n == 1 else (m * _DASH, (_DASH, (n - 1) * _DASH))
        line = _rule(ax, v, color=_JOINT_COLORS[k - 1], lw=1.0, ls=ls, alpha=0.9, zorder=2)
        line.set_gid(f"limit joint {k}")
        h = h or line
    return h


def _joints_text(ks: tuple[int, ...]) -> str:
    if len(ks) == 1:
        return f"j{ks[0]}"
    if list(ks) == list(range(ks[0], ks[-1] + 1)):
        return f"j{ks[0]}–{ks[-1]}"
    return "j" + ",".join(str(k) for k in ks)


def _limit_labels(ax: Axes, lines: list[tuple[float, tuple[int, ...]]], unit: str) -> list[Any]:
    """The limits' values just right of the panel, as ``±30 j1–3``; returns the labels."""
    seen, out = set(), []
    for v, ks in lines:
        key = (round(abs(v), 9), ks)
        sym = key in seen or any(round(abs(w), 9) == key[0] and kk == ks for w, kk in lines if w == -v)
        seen.add(key)
        txt = (f"±{_num(abs(v), 1)}" if sym else _num(v, 1)) + f" {_joints_text(ks)}"
        out.append(ax.annotate(txt, (1.0, v), xycoords=("axes fraction", "data"), xytext=(3, 0),
                               textcoords="offset points", ha="left", va="center", fontsize=7, annotation_clip=False,
                               color=_JOINT_COLORS[ks[0] - 1] if len(ks) == 1 else "0.3"))
    return out


def _event_levels(ax: Axes, ev: list[tuple[str, float]]) -> list[int]:
    """The row of each event's label: the next row down when it is close to the previous one."""
    x0, x1 = ax.get_xlim()
    out, last, level = [], -math.inf, 0
    for _, te in ev:
        level = level + 1 if (te - last) < 0.12 * (x1 - x0) else 0
        last = te
        out.append(level)
    return out


def _event_room(ax: Axes, ev: list[tuple[str, float]]) -> None:
    """Raise the top of ``ax`` so the events' labels sit above the curves."""
    if ev:
        y0, y1 = ax.get_ylim()
        rows = max(_event_levels(ax, ev)) + 1
        ax.set_ylim(y0, y1 + (0.12 * rows + 0.02) * (y1 - y0))


def _event_labels(ax: Axes, ev: list[tuple[str, float]]) -> None:
    """The events' names at the top of ``ax``, beside their lines, staggered when close."""
    x0, x1 = ax.get_xlim()
    for (lab, te), level in zip(ev, _event_levels(ax, ev), strict=True):
        right = (te - x0) > 0.7 * (x1 - x0)
        ax.annotate(lab, (te, 1.0), xycoords=("data", "axes fraction"), xytext=(-3 if right else 3, -3 - 12 * level),
                    textcoords="offset points", ha="right" if right else "left", va="top", fontsize=8, color="0.15",
                    zorder=8, bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.7", "alpha": 0.9})


def _length_unit(m: float) -> tuple[float, str]:
    """A scale and unit for lengths up to ``m`` [m]: pm, nm, µm or mm."""
    if m < 1e-9:
        return 1e12, "pm"
    if m < 1e-6:
        return 1e9, "nm"
    if m < 1e-3:
        return 1e6, "µm"
    return 1e3, "mm"


def _path_3d(ax: Any, pos: np.ndarray, k0: int, a: np.ndarray, c: np.ndarray, way: np.ndarray | None) -> None:
    """The tool's path [mm] in 3-D with the straight line, its ends and waypoints, in equal scale."""
    ax.plot(*np.stack([a, c], axis=1), color="#e6b800", lw=6.0, alpha=0.45, solid_capstyle="round",
            label="straight line")  # a band under the tool's path, drawn first
    if k0 > 0:
        ax.plot(pos[: k0 + 1, 0], pos[: k0 + 1, 1], pos[: k0 + 1, 2], color="0.55", lw=1.6, label="before the line")
        ax.plot(*pos[k0][:, None], ls="none", marker="o", ms=7, mfc="white", mec="k", label="line start")
    ax.plot(pos[k0:, 0], pos[k0:, 1], pos[k0:, 2], color="#8c564b", lw=1.8, label="tool path")
    if way is not None:
        step = max(1, -(-len(way) // 25))  # at most ~25 marks, so the path stays visible
        ax.plot(way[::step, 0], way[::step, 1], way[::step, 2], ls="none", marker="o", ms=3, mfc="white", mec="k",
                mew=0.6, label="waypoints" if step == 1 else f"waypoints (1 in {step})")
    ax.plot(*pos[0][:, None], ls="none", marker="o", ms=7, color="#2ca02c", label="start")
    ax.plot(*pos[-1][:, None], ls="none", marker="*", ms=11, color="#d62728", label="goal")
    pts = np.vstack([pos, a, c])
    mid = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    half = max(0.5 * float(np.ptp(pts, axis=0).max()), 1.0) * 1.1
    for setlim, m in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid, strict=True):
        setlim(m - half, m + half)
    ax.set_box_aspect((1, 1, 1), zoom=0.82)
    ax.view_init(elev=22.0, azim=_across(c - a if np.any(c != a) else np.ptp(pos, axis=0)))
    for setlab, n in zip((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), "xyz", strict=True):
        setlab(f"{n} [mm]", fontsize=8)
    _few_ticks(ax)
    ax.set_title("Tool path in 3-D (equal scale)", fontsize=10)
    ax.legend(fontsize=8, loc="upper center", ncol=3, bbox_to_anchor=(0.5, 1.0), frameon=False)


def _across(d: np.ndarray, elev: float = 22.0) -> float:
    """The azimuth [deg] of a usual oblique 3-D view that shows the direction ``d`` longest (not end on)."""
    best, best_len = -60.0, -1.0
    e = math.radians(elev)
    for az in (-60.0, -30.0, 30.0, 60.0, 120.0, 150.0, -120.0, -150.0):
        v = np.array([math.cos(e) * math.cos(math.radians(az)), math.cos(e) * math.sin(math.radians(az)), math.sin(e)])
        n = float(np.linalg.norm(d - (d @ v) * v))
        if n > best_len * 1.02:  # the usual view unless another is clearly better
            best, best_len = az, n
    return best


def _few_ticks(ax: Any) -> None:
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=4))
    ax.tick_params(labelsize=7, pad=1.5)


def _sig(v: float) -> str:
    """Three significant digits, a real minus sign."""
    return f"{v:.3g}".replace("-", _MINUS)


def _subsample(P: np.ndarray, m: int, rng: np.random.Generator) -> np.ndarray:
    return P if len(P) <= m else P[np.sort(rng.choice(len(P), size=m, replace=False))]


def _locked_text(ws: Any, short: bool = False) -> str:
    if ws.locked_joint is None:
        return "the second arm" if short else "second arm (no joint locked)"
    ang = "" if ws.locked_angle is None else f" at {_num(math.degrees(ws.locked_angle), 2)}°"
    return f"joint {ws.locked_joint} locked{ang}"
