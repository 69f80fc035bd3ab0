"""The defects a reader of the paper found in the shipped problems' plots, each pinned by a test
that fails on the old drawing: the recovery line shown alone, the chosen root drawn apart, roots on
a zoom panel's edge kept whole, the zoom band behind the curves, labels that do not collide,
off-scale position limits named, the compensation range printed and plotted alike, the lost
workspace drawn, and the terminal's unit strings."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("matplotlib", reason="the plots need matplotlib")

from planner.analysis.sweep import sweep_gamma
from planner.output.plots import (
    plot_all_joints,
    plot_joint_motion,
    plot_locked_joint,
    plot_tool_path,
    plot_workspace,
)
from robot import Arm, Branch

from .conftest import DEG

QF = np.array([5, 60, 65, 10, -120, 90]) * DEG  # the paper's goal (cases 1, 2)


# ------------------------------------------------------------------------------------ helpers
def artists(fig, gid: str) -> list:
    return fig.findobj(lambda a: a.get_gid() == gid)


def all_text(fig) -> str:
    from matplotlib.text import Text

    return "\n".join(t.get_text() for t in fig.findobj(Text))


def number(text: str) -> float:
    return float(text.replace("−", "-").rstrip("°").split()[0])


def collisions(fig) -> list[str]:
    """Pairs of drawn texts (tick labels included, texts inside legends as their legend's box) that
    overlap, after a draw."""
    from matplotlib.legend import Legend
    from matplotlib.text import Text

    fig.canvas.draw()
    rd = fig.canvas.get_renderer()
    legends = [leg for leg in fig.findobj(Legend) if leg.get_visible()]
    skip = {id(t) for leg in legends for t in leg.findobj(Text)}
    boxes = [(f"legend {k}", leg.get_window_extent(rd)) for k, leg in enumerate(legends)]
    for ax in fig.axes:
        for axis in ax._axis_map.values():  # the tick labels matplotlib draws: those in the view
            lo, hi = sorted(axis.get_view_interval())
            for tick in axis.get_major_ticks():
                for lab in (tick.label1, tick.label2):
                    skip.add(id(lab))
                    if lo - 1e-9 <= tick.get_loc() <= hi + 1e-9 and lab.get_visible() and lab.get_text():
                        boxes.append((f"tick {lab.get_text()!r}", lab.get_window_extent(rd)))
    for t in fig.findobj(Text):  # a 3-D text knows its place on the canvas only while it is drawn
        if id(t) not in skip and t.get_visible() and t.get_text().strip() and type(t).__name__ != "Text3D":
            boxes.append((repr(t.get_text()), t.get_window_extent(rd)))
    out = []
    for i, (n1, b1) in enumerate(boxes):
        for n2, b2 in boxes[i + 1:]:
            if b1.x0 < b2.x1 - 1 and b2.x0 < b1.x1 - 1 and b1.y0 < b2.y1 - 1 and b2.y0 < b1.y1 - 1:
                out.append(f"{n1} overlaps {n2}")
    return out


# ------------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def case2_sweep(arm):
    """paper_case2's sweep: joint 2 seizes at 52.0547°, the root γ = −10.0000148° lies on the edge
    of the ±10.0001° zoom; its printed range (−314.33° … −152.57°) is a turn off [−180°, 180°)."""
    return sweep_gamma(arm, arm.fk(QF), joint=2, theta=52.0547 * DEG, gamma_max=10.0001 * DEG)


@pytest.fixture(scope="module")
def edge_root(case2_sweep):
    r = min(case2_sweep.roots.roots, key=lambda r: abs(r.gamma + 10 * DEG))
    assert abs(math.degrees(r.gamma) + 10.0) < 1e-3 and Branch(*r.branch)[:2] == (-1, 1)  # S−E+, either wrist
    return r


@pytest.fixture(scope="module")
def case2_fig(case2_sweep, edge_root):
    return plot_locked_joint(case2_sweep, highlight="S-E+W-", chosen=edge_root.gamma, target="paper_case2's goal")


@pytest.fixture(scope="module")
def failure_case(arm):
    from planner import Envelope, Failure, Goal, PlannerOptions, Problem, plan

    r = plan(Problem(arm, Failure(2, "at_angle", 52.0547 * DEG, nominal_q=QF), np.array([0, 30, 30, 10, -80, 30]) * DEG,
                     Goal(arm.fk(QF), QF), Envelope(gamma_range=(-10.0001 * DEG, 10.0001 * DEG)), PlannerOptions(waypoints=100)))
    assert r.success, r.reason
    return r


# ------------------------------------------------------------------------------------ γ sweep
def test_a_root_on_the_zoom_panels_edge_is_inside_its_limits(case2_fig, edge_root):
    full, zoom = case2_fig.axes
    lo, hi = zoom.get_xlim()
    g = math.degrees(edge_root.gamma)
    assert lo < g - 0.2 and hi > 10.2  # a margin beyond ±10° on both sides, the root well inside
    assert full.get_xlim() == (-180.0, 180.0)
    star = [a for a in artists(case2_fig, "chosen root") if a.axes is zoom]
    assert len(star) == 1 and lo < star[0].get_xdata()[0] < hi


def test_the_chosen_root_is_drawn_apart_and_named(case2_fig, case2_sweep, edge_root):
    stars = artists(case2_fig, "chosen root")
    others = artists(case2_fig, "root")
    assert len(stars) == 2 and others  # one per panel; the other roots as before
    for s in stars:
        assert s.get_marker() == "*" and s.get_xdata()[0] == pytest.approx(math.degrees(edge_root.gamma))
        assert all(s.get_marker() != o.get_marker() and s.get_markersize() > o.get_markersize() for o in others)
        assert s.get_zorder() > max(o.get_zorder() for o in others)
    legend = [t.get_text() for t in case2_fig.legends[0].get_texts()]
    assert any(t.startswith("chosen: γ = −10°") and "S−E+ (W±)" in t for t in legend)
    assert sum(t.startswith("chosen") for t in legend) == 1  # one entry for both panels
    bold = [t for t in artists(case2_fig, "chosen label")]
    assert bold and all(t.get_fontweight() == "bold" for t in bold)
    # without ``chosen``: no star; a ``chosen`` that is no root: a dotted line, named so
    assert not artists(plot_locked_joint(case2_sweep), "chosen root")
    fig = plot_locked_joint(case2_sweep, chosen=0.3)
    assert not artists(fig, "chosen root") and artists(fig, "chosen gamma")
    assert any("no root of this sweep" in t.get_text() for t in fig.legends[0].get_texts())


def test_the_chosen_root_in_the_all_joints_figure(case2_sweep, edge_root):
    fig = plot_all_joints(case2_sweep, branch="S-E+W-", chosen=edge_root.gamma, window="zoom")
    lines = artists(fig, "chosen root")
    assert len(lines) == 6 and all(ln.get_linestyle() == "-" for ln in lines)  # one per panel, solid
    lo, hi = fig.axes[0].get_xlim()
    assert lo < math.degrees(edge_root.gamma) < hi


def test_the_zoom_band_and_the_range_lie_behind_the_curves(case2_fig):
    full = case2_fig.axes[0]
    curves = [ln for ln in full.get_lines() if len(ln.get_xdata()) > 2]
    (zoom_band,) = [a for a in artists(case2_fig, "zoom band") if a.axes is full]
    bands = artists(case2_fig, "range band")
    assert curves and bands
    lowest = min(ln.get_zorder() for ln in curves)
    assert zoom_band.get_zorder() < lowest and all(b.get_zorder() < lowest for b in bands)
    assert zoom_band.get_alpha() <= 0.1  # light: the curves show through it


@pytest.mark.parametrize("theta_deg, hl", [(52.0547, "S-E+W-"), (59.4, "S-E+W-")])
def test_the_plotted_range_is_the_printed_one_in_its_frame(arm, theta_deg, hl):
    """The labels read what ``ftplan sweep`` prints (``GammaSweep.to_dict``, 2 decimals), and the
    band lies at those very numbers on the y axis: the same 360° frame."""
    target = arm.fk(QF) if theta_deg != 59.4 else arm.fk(np.array([5, 60, 35, 10, -120, 90]) * DEG)
    s = sweep_gamma(arm, target, joint=2, theta=theta_deg * DEG, gamma_max=(10.0001 if theta_deg != 59.4 else 2) * DEG)
    fig = plot_locked_joint(s, highlight=hl)
    printed = s.to_dict()
    for ax, key in zip(fig.axes, ("compensation_range_deg", "compensation_range_within_deg"), strict=True):
        want = printed[key][hl]
        labels = sorted(number(t.get_text()) for t in artists(fig, "range label") if t.axes is ax)
        assert labels == [round(want[0], 2), round(want[1], 2)]
        (band,) = [b for b in artists(fig, "range band") if b.axes is ax]
        ys = band.get_path().vertices @ band.get_patch_transform().get_matrix()[:2, :2].T
        y = ys[:, 1] + band.get_patch_transform().get_matrix()[1, 2]
        assert (y.min(), y.max()) == pytest.approx(tuple(want), abs=1e-9)
        y0, y1 = ax.get_ylim()
        assert y0 <= want[0] and want[1] <= y1  # on the axis, in the frame the terminal prints


@pytest.mark.parametrize("joint, theta_deg", [(2, 52.0547), (4, 25.0), (6, 47.0), (5, -95.0), (1, 5.0)])
def test_labels_do_not_collide_in_the_sweep_figures(arm, joint, theta_deg):
    s = sweep_gamma(arm, arm.fk(QF), joint=joint, theta=theta_deg * DEG, gamma_max=30 * DEG)
    chosen = s.roots.roots[0].gamma if s.roots and len(s.roots) else None
    for fig in (plot_locked_joint(s, chosen=chosen), plot_all_joints(s, chosen=chosen)):
        assert collisions(fig) == []


# ------------------------------------------------------------------------------------ motion
def test_position_limits_are_drawn_on_scale_and_named_off_it(arm, failure_case):
    tr = failure_case.trajectory
    fig = plot_joint_motion(tr, arm, locked_joint=2)  # ±180° limits, the motion within −125° … 90°
    notes = [t.get_text() for t in artists(fig, "off-scale limit")]
    assert sorted(notes) == ["180 j1–6 ↑ off scale", "−180 j1–6 ↓ off scale"]
    assert all(t.axes is fig.axes[0] for t in artists(fig, "off-scale limit"))
    # a limit near the motion is on the scale: drawn, labelled, not noted
    near = Arm.paper(q_max=np.radians([180, 180, 180, 180, 180, 100]), q_min=np.full(6, -math.pi))
    fig = plot_joint_motion(tr, near, locked_joint=2)
    lines = {ln.get_gid() for ln in fig.axes[0].get_lines() if (ln.get_gid() or "").startswith("limit joint")}
    assert lines == {"limit joint 6"}
    assert [t.get_text() for t in artists(fig, "limit label") if t.axes is fig.axes[0]] == ["100 j6"]
    assert sorted(t.get_text() for t in artists(fig, "off-scale limit")) == ["180 j1–5 ↑ off scale",
                                                                           "−180 j1–6 ↓ off scale"]
    lo, hi = fig.axes[0].get_ylim()
    assert lo < 100 < hi
    assert collisions(fig) == []


def test_the_recovery_line_has_its_own_view_with_its_ends(arm, failure_case):
    tr, stop, motion = failure_case.trajectory, failure_case.failure.stop, failure_case.path
    fig = plot_tool_path(tr, arm, motion.line, line_start=float(stop.stop.t[-1]), events={"joint 2 seizes": stop.t_fail})
    views = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(views) == 2
    whole, alone = views
    assert alone.get_legend().get_title().get_text().startswith("The straight line alone")
    a, c = motion.line.line[0, :3, 3] * 1000.0, motion.line.line[-1, :3, 3] * 1000.0
    (start,), (end,) = artists(fig, "line start"), artists(fig, "line end")
    assert np.allclose(np.ravel(start.get_data_3d()), a) and np.allclose(np.ravel(end.get_data_3d()), c)
    length = float(np.linalg.norm(c - a))
    spans = [float(np.diff(get())[0]) for get in (alone.get_xlim, alone.get_ylim, alone.get_zlim)]
    assert max(spans) < 1.5 * length  # the line fills its view, equal scale
    assert np.allclose(spans, spans[0])
    assert max(float(np.diff(whole.get_xlim())[0]), length) > 5 * length  # in the whole view it is short
    assert collisions(fig) == []


def test_units_are_the_terminals(arm, failure_case, case2_fig):
    tr, stop = failure_case.trajectory, failure_case.failure.stop
    figs = [case2_fig, plot_joint_motion(tr, arm, locked_joint=2),
            plot_tool_path(tr, arm, failure_case.path.line, line_start=float(stop.stop.t[-1]))]
    for fig in figs:
        t = all_text(fig)
        assert "deg" not in t and "um" not in t.replace("umn", "")  # "°", "°/s", "µm", never "deg"/"um"
    labels = [ax.get_ylabel() for ax in figs[1].axes]
    assert labels == ["angle\n[°]", "velocity\n[°/s]", "acceleration\n[°/s²]", "jerk\n[°/s³]"]


# ------------------------------------------------------------------------------------ workspace
def test_the_workspace_shows_the_lost_region(arm):
    from robot.model.workspace import sample_workspace

    h = sample_workspace(arm, 4000, seed=3)
    f = sample_workspace(arm, 4000, locked_joint=2, locked_angle=60 * DEG, seed=3)
    fig = plot_workspace(h, f, max_points=10_000)  # nothing subsampled
    # the expected: healthy samples whose voxel has no locked-arm sample in it or next to it
    v = h.voxel
    reached = {tuple(k) for k in np.floor(f.points / v).astype(int)}
    near = {(i + a, j + b, k + c) for i, j, k in reached for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)}
    cells = [tuple(k) for k in np.floor(h.points / v).astype(int)]
    lost = [p for p, cell in zip(h.points, cells, strict=True) if cell not in near]
    n_voxels = len({cell for cell in cells if cell not in near})
    assert 0 < len(lost) < len(h.points)
    views = artists(fig, "lost")
    assert len(views) == 3
    for art in views:
        assert len(art.get_offsets()) == len(lost)
        assert art.get_zorder() > artists(fig, "healthy")[0].get_zorder()
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any(t.startswith(f"lost: {n_voxels * v**3:.2f}".rstrip("0").rstrip(".")) and f"({n_voxels:,} voxels)" in t
               for t in legend)
    assert artists(fig, "lost 3d")
    lost_mm = np.array(lost) * 1000.0
    got = np.asarray(views[0].get_offsets())
    assert np.allclose(np.sort(got[:, 0]), np.sort(lost_mm[:, 0]))


def test_all_joints_marks_each_root_on_its_own_branchs_curve(arm):
    """Joint 1 locked: a root's γ is shared by the four coinciding branches; each panel marks the
    drawn branch's own joint value there, on its curve."""
    s = sweep_gamma(arm, arm.fk(QF), joint=1, theta=5 * DEG)
    fig = plot_all_joints(s, branch="S-E+W-")
    for ax in fig.axes:
        (curve,) = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
        x, y = np.asarray(curve.get_xdata(), float), np.asarray(curve.get_ydata(), float)
        ok = np.isfinite(x) & np.isfinite(y)
        marks = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 1 and ln.get_marker() in ("o", "*")]
        assert marks
        for m in marks:
            gx, gy = float(m.get_xdata()[0]), float(m.get_ydata()[0])
            assert abs((gy - np.interp(gx, x[ok], y[ok]) + 180.0) % 360.0 - 180.0) < 1.0, ax.get_ylabel()
