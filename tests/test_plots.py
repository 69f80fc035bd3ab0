"""The γ-sweep plots (paper Figs 5–8): each writes a real, non-blank PNG of the promised size, says
what it shows, never joins a curve across a gap or a 2π wrap, and keeps matplotlib out of
``import planner``."""

from __future__ import annotations

import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

pytest.importorskip("matplotlib", reason="the plots need matplotlib")

from planner.plots import DPI, FIGSIZE, plot_all_joints, plot_locked_joint
from planner.sweep import sweep_gamma
from robot import InputError
from robot.spatial import translation

from .conftest import DEG

W, H = round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI)


# ------------------------------------------------------------------------------------ helpers
def read_png(path) -> np.ndarray:
    """The pixels (H, W, C) of a PNG, after checking its signature, header size and chunk CRCs."""
    from PIL import Image  # pillow comes with matplotlib

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    assert data[12:16] == b"IHDR"
    w, h = struct.unpack(">II", data[16:24])
    pos = 8
    while pos < len(data):  # every chunk's CRC
        (n,) = struct.unpack(">I", data[pos: pos + 4])
        (crc,) = struct.unpack(">I", data[pos + 8 + n: pos + 12 + n])
        assert zlib.crc32(data[pos + 4: pos + 8 + n]) == crc, f"bad CRC in chunk {data[pos + 4: pos + 8]!r}"
        pos += 12 + n
    with Image.open(path) as im:
        im.load()
        px = np.asarray(im)
    assert px.shape[:2] == (h, w)
    return px


def assert_png(path, w=W, h=H):
    assert path.is_file() and path.stat().st_size > 10_000, path
    px = read_png(path)
    assert px.shape[:2] == (h, w)
    grey = px[..., :3].astype(float).mean(axis=2) / 255.0
    assert grey.std() > 0.05, "the image is (nearly) blank"
    assert (grey < 0.9).mean() > 0.01, "hardly anything is drawn"
    assert (np.ptp(px[..., :3].astype(int), axis=2) > 60).mean() > 0.002, "no coloured curves drawn"


def texts(fig) -> str:
    """Every piece of text in the figure: titles, labels, legend, annotations."""
    from matplotlib.text import Text

    return "\n".join(t.get_text() for t in fig.findobj(Text))


def legend_labels(fig) -> list[str]:
    return [t.get_text() for leg in fig.legends for t in leg.get_texts()]


def max_jump(fig) -> float:
    """The largest step [deg] between neighbouring finite points of any drawn curve."""
    m = 0.0
    for ax in fig.axes:
        for ln in ax.get_lines():
            y = np.asarray(ln.get_ydata(), float)
            if y.size > 2:
                d = np.abs(np.diff(y))
                d = d[np.isfinite(d)]
                m = max(m, float(d.max()) if d.size else 0.0)
    return m


# ------------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def target(arm, printed):
    return arm.fk(np.array(printed["fault_tolerance_q3_35"]["target_q_deg"]) * DEG)


@pytest.fixture(scope="module")
def paper_sweep(arm, target):
    return sweep_gamma(arm, target, joint=2, theta=59.4 * DEG)


# ------------------------------------------------------------------------------------ the paper's example
def test_fig5_fig6_locked_joint_png(paper_sweep, target, tmp_path):
    path = tmp_path / "new" / "dir" / "fig5_6.png"  # parent folders are created
    fig = plot_locked_joint(paper_sweep, path, target=target)
    assert_png(path)
    assert len(fig.axes) == 2  # the full turn and the ±gamma_max zoom
    t = texts(fig)
    assert "Joint 2 locked at θ = 59.4°" in t and "full turn" in t and "zoom" in t
    assert "target p = [" in t and "about its tool x axis" in t
    assert "γ [deg]" in t and "q2 [deg]" in t
    assert "γ = −1.47°" in t and "γ = −1.469°" in t  # the paper's root (−1.45° sampled), annotated
    assert "47.3°" in t and "123.2°" in t and "59.18°" in t and "60.82°" in t  # Figs 5, 6 ranges
    labels = legend_labels(fig)
    # joints 1-3: each wrist-flip pair is one curve with one label
    assert {"S+E+ (W±)", "S+E− (W±)", "S−E+ (W±)", "S−E− (W±)"} <= set(labels)
    assert not any("W+" in s or "W−" in s for s in labels)
    assert any(s.startswith("root") for s in labels) and "θ = 59.4° (locked angle)" in labels
    assert max_jump(fig) < 30.0


def test_fig7_fig8_all_joints_png(paper_sweep, target, tmp_path):
    fig = plot_all_joints(paper_sweep, tmp_path / "fig7.png", target=target)
    assert_png(tmp_path / "fig7.png")
    assert len(fig.axes) == 6
    t = texts(fig)
    assert "Branch S−E+W−" in t and "joint 2 locked at θ = 59.4°" in t and "full turn" in t
    assert all(f"q{k} [deg]" in t for k in range(1, 7))
    # the roots on the paper's branch as vertical lines: −1.47° and −76.66°
    vert = {round(float(ln.get_xdata()[0]), 2) for ax in fig.axes for ln in ax.get_lines()
            if len(ln.get_xdata()) == 2 and ln.get_xdata()[0] == ln.get_xdata()[1]}
    assert {-1.47, -76.66} <= vert
    assert max_jump(fig) < 30.0  # q6 wraps through ±180° on this branch: split, not joined

    fig = plot_all_joints(paper_sweep, tmp_path / "fig8.png", window="zoom", target=target)
    assert_png(tmp_path / "fig8.png")
    assert "γ ∈ [−2°, 2°]" in texts(fig) and "60.82°" in texts(fig)
    lo, hi = fig.axes[0].get_xlim()
    assert (lo, hi) == (-2.0, 2.0)


def test_single_window_and_options(paper_sweep, tmp_path):
    fig = plot_locked_joint(paper_sweep, tmp_path / "w.png", window=10 * DEG, branches=["S-E+W-", "S+E+W+"],
                            target="FK(5, 60, 35, 10, −120, 90)°")
    assert_png(tmp_path / "w.png")
    assert len(fig.axes) == 1 and fig.axes[0].get_xlim() == (-10.0, 10.0)
    assert "FK(5, 60, 35, 10, −120, 90)°" in texts(fig)
    assert set(legend_labels(fig)) >= {"S−E+W−", "S+E+W+"}  # half a flip pair: no (W±) label
    fig = plot_locked_joint(paper_sweep, window="full", highlight="S+E-W+")
    assert "S+E− (W±) compensation range" in legend_labels(fig)
    assert not (tmp_path / "none.png").exists()


# ------------------------------------------------------------------------------------ other cases
def test_no_roots_when_theta_is_outside_every_range(arm, target, tmp_path):
    s = sweep_gamma(arm, target, joint=2, theta=40 * DEG)  # ranges: −42..31, 47..123, 57..133, 149..222
    assert s.roots is not None and len(s.roots) == 0
    fig = plot_locked_joint(s, tmp_path / "none.png", target=target)
    assert_png(tmp_path / "none.png")
    t = texts(fig)
    assert "no root" in fig._suptitle.get_text() and "outside every branch's range" in t
    assert not any(s.startswith("root") for s in legend_labels(fig))
    fig = plot_all_joints(s, tmp_path / "none_all.png")
    assert_png(tmp_path / "none_all.png")
    assert "no root on this branch" in fig._suptitle.get_text()


def test_wrist_joint_5(arm, target, tmp_path):
    s = sweep_gamma(arm, target, joint=5, theta=-121.4 * DEG)
    assert len(s.roots) > 0
    fig = plot_locked_joint(s, tmp_path / "j5.png", target=target)
    assert_png(tmp_path / "j5.png")
    t = texts(fig)
    assert "Joint 5 locked at θ = −121.4°" in t and "q5 [deg]" in t
    labels = legend_labels(fig)
    # wrist joints: the flip pairs differ (no "(W±)"); on the paper's arm other branches coincide
    assert not any("(W±)" in s for s in labels)
    assert "S−E+W− ≡ S+E−W−" in labels  # the highlighted (paper's) branch named first
    assert max_jump(fig) < 30.0
    fig = plot_all_joints(s, tmp_path / "j5_all.png", target=target)
    assert_png(tmp_path / "j5_all.png")
    assert "joint 5 locked" in texts(fig)


def test_wrapping_joint_6_is_split_not_joined(arm, target, tmp_path):
    s = sweep_gamma(arm, target, joint=6, theta=89.76 * DEG)
    fig = plot_locked_joint(s, tmp_path / "j6.png")
    assert_png(tmp_path / "j6.png")
    assert max_jump(fig) < 30.0
    ys = [np.asarray(ln.get_ydata(), float) for ln in fig.axes[0].get_lines()]
    assert any(np.isnan(y).any() for y in ys)  # the wraps are breaks in the lines
    assert "every angle" in texts(fig)  # the paper's branch winds a full turn


def test_unreachable_target_still_plots(arm, tmp_path):
    s = sweep_gamma(arm, translation([5.0, 0.0, 0.0]), joint=2, theta=0.5)
    assert not any(c.exists.any() for c in s.curves)
    plot_locked_joint(s, tmp_path / "far.png")
    plot_all_joints(s, tmp_path / "far_all.png")
    for p in ("far.png", "far_all.png"):
        assert read_png(tmp_path / p).shape[:2] == (H, W)


def test_bad_arguments(paper_sweep):
    for kw in ({"window": "wide"}, {"window": -1.0}, {"window": (1.0, 0.0)}, {"branches": ["S+E+"]},
               {"highlight": (2, 1, 1)}, {"target": np.eye(3)}):
        with pytest.raises(InputError):
            plot_locked_joint(paper_sweep, **kw)
    with pytest.raises(InputError):
        plot_all_joints(paper_sweep, branch="SEW")
    with pytest.raises(InputError):
        plot_all_joints(object())


def test_import_planner_leaves_matplotlib_alone():
    code = ("import sys, planner, planner.sweep, planner.plots; "
            "sys.exit(1 if any(m.split('.')[0] == 'matplotlib' for m in sys.modules) else 0)")
    assert subprocess.run([sys.executable, "-c", code], check=False, capture_output=True).returncode == 0


def test_figures_use_the_agg_canvas_and_no_pyplot(paper_sweep, tmp_path):
    fig = plot_locked_joint(paper_sweep, tmp_path / "a.png")
    assert type(fig.canvas).__name__ == "FigureCanvasAgg"  # no GUI backend, no window, no pyplot state
    assert not hasattr(fig, "number")  # pyplot numbers the figures it manages: it never saw this one
