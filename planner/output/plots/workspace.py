"""The workspace figure (paper Figs 2–3): the healthy arm's and the locked arm's sampled tool
positions, and the region the failure loses — where only the healthy arm reaches — in its own
colour, seen from above, the front and the side, and in 3-D."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._common import (
    MM,
    WORKSPACE_FIGSIZE,
    few_ticks,
    fig_legend,
    lay_out,
    new_figure,
    num,
    save,
    style,
    suptitle,
)
from ._inputs import check_count, check_workspace

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D  # mplot3d ships no type stubs

    from robot.model.workspace import Workspace

HEALTHY, FAILED, LOST = "#9fb8d6", "#f08020", "#7b1fa2"
_VIEWS = (((0, 1), "x–y (from above)"), ((0, 2), "x–z (from the front)"), ((1, 2), "y–z (from the side)"))
_MAX_3D = 4000  # points per cloud in the 3-D view


@dataclass(frozen=True, eq=False)
class Lost:
    """What the failure loses, on the healthy workspace's voxel grid (edge ``voxel`` [m]): the voxels
    the healthy arm's samples reach with no locked-arm sample in them or in any of their 26
    neighbours (so that a voxel the locked arm's samples merely happened to miss does not count),
    as ``n_voxels``; ``inside (n,)`` marks the healthy samples that lie in them. ``gained`` counts
    the voxels the locked arm's samples reach with no healthy sample in or next to them: sampling
    noise, as the locked arm's workspace lies inside the healthy one."""

    inside: np.ndarray
    n_voxels: int
    voxel: float
    gained: int

    @property
    def volume(self) -> float:
        """m³."""
        return self.n_voxels * self.voxel**3


def lost_region(healthy: np.ndarray, failed: np.ndarray, voxel: float) -> Lost:
    """The region lost between the tool positions ``healthy (n, 3)`` and ``failed (m, 3)`` [m] on
    the voxel grid of edge ``voxel`` [m] (see :class:`Lost`)."""
    ih = np.floor(healthy / voxel).astype(np.int64)
    jf = np.floor(failed / voxel).astype(np.int64)
    kh, first_h, which = np.unique(_keys(ih), return_index=True, return_inverse=True)  # the healthy voxels
    kf, first_f = np.unique(_keys(jf), return_index=True)
    near_f = np.unique(np.concatenate([_keys(jf[first_f] + d) for d in _NEIGHBOURS]))  # in or next to a locked one
    near_h = np.unique(np.concatenate([_keys(ih[first_h] + d) for d in _NEIGHBOURS]))
    lost = ~np.isin(kh, near_f, assume_unique=True)  # per healthy voxel
    gained = int(np.count_nonzero(~np.isin(kf, near_h, assume_unique=True)))
    return Lost(lost[which.ravel()], int(lost.sum()), float(voxel), gained)


_NEIGHBOURS = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)], dtype=np.int64)
_NEIGHBOURS.setflags(write=False)  # a constant: the 27 offsets of a voxel and its neighbours


def _keys(ijk: np.ndarray) -> np.ndarray:
    """One integer per voxel index triple ``(n, 3)`` (each within ±2²⁰)."""
    o = ijk + (1 << 20)
    return (o[:, 0] << 42) | (o[:, 1] << 21) | o[:, 2]


def plot_workspace(
    healthy: Workspace, failed: Workspace | None = None, path: str | Path | None = None, *, title: str | None = None,
    max_points: int = 20_000,
) -> Figure:
    """The workspaces (paper Figs 2–3): the healthy arm's sampled tool positions [mm] in a light
    colour, the region the failure loses in its own colour over them (the healthy samples in the
    voxels no locked-arm sample reaches, see :class:`Lost`), and the locked arm's positions over
    both; seen from above (x–y), the front (x–z) and the side (y–z), plus a 3-D view of the locked
    arm's cloud and the lost region. Volumes [m³], their ratio and the lost volume are in the
    title and the legend. Each cloud is subsampled to ``max_points`` (seeded, so the picture is
    reproducible). ``path`` saves a PNG of :data:`WORKSPACE_FIGSIZE`. Returns the Figure.
    """
    healthy, Ph = check_workspace(healthy, "healthy")
    failed, Pf = (None, None) if failed is None else check_workspace(failed, "failed")
    m = check_count(max_points, "max_points")
    lost = None if Pf is None else lost_region(Ph, Pf, healthy.voxel)
    rng = np.random.default_rng(0)
    ih = _pick(len(Ph), m, rng)
    h = Ph[ih] * 1000.0
    f = None if Pf is None else Pf[_pick(len(Pf), m, rng)] * 1000.0
    gone = None if lost is None else h[lost.inside[ih]]
    extent = float(max(np.abs(Ph).max(), 0.0 if Pf is None else np.abs(Pf).max())) * 1050.0

    fig = new_figure(WORKSPACE_FIGSIZE)
    grid = fig.add_gridspec(2, 2)
    for n, ((i, j), name) in enumerate(_VIEWS):
        ax = fig.add_subplot(grid[n // 2, n % 2])
        _view(ax, h, f, gone, (i, j), extent)
        ax.set_title(name, fontsize=10, y=1.0)
    ax3: Axes3D = fig.add_subplot(grid[1, 1], projection="3d")
    _view_3d(ax3, h if f is None else f, gone, extent, rng)
    _legend(fig, healthy, failed, len(h), None if f is None else len(f), lost)
    suptitle(fig, f"{title or _default_title(failed)}\n{_subtitle(healthy, failed, lost)}")
    lay_out(fig)
    return save(fig, path)


def _pick(n: int, m: int, rng: np.random.Generator) -> np.ndarray:
    """At most ``m`` of ``n`` indices, in order, drawn without replacement."""
    return np.arange(n) if n <= m else np.sort(rng.choice(n, size=m, replace=False))


def _view(ax: Axes, h: np.ndarray, f: np.ndarray | None, gone: np.ndarray | None, ij: tuple[int, int],
          extent: float) -> None:
    """One projection [mm]: the healthy cloud, the lost region over it, the locked arm's on top."""
    i, j = ij
    ax.plot(h[:, i], h[:, j], ls="none", marker=".", ms=2.0, mew=0, color=HEALTHY, alpha=0.5, rasterized=True,
            zorder=1, gid="healthy")
    if gone is not None and len(gone):
        ax.scatter(gone[:, i], gone[:, j], s=2.5, c=LOST, alpha=0.45, lw=0, rasterized=True, zorder=2, gid="lost")
    if f is not None:
        ax.plot(f[:, i], f[:, j], ls="none", marker=".", ms=2.0, mew=0, color=FAILED, alpha=0.45, rasterized=True,
                zorder=3, gid="failed")
    ax.plot([0.0], [0.0], "k+", ms=9, mew=1.5, zorder=5)
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    style(ax, f"{'xyz'[i]} [{MM}]", f"{'xyz'[j]} [{MM}]")


def _view_3d(ax: Axes3D, cloud: np.ndarray, gone: np.ndarray | None, extent: float, rng: np.random.Generator) -> None:
    """The 3-D view [mm]: the healthy ``cloud`` alone, or the locked arm's and the lost region."""
    parts = [(cloud, HEALTHY if gone is None else FAILED, "healthy 3d" if gone is None else "failed 3d")]
    if gone is not None:
        parts.append((gone, LOST, "lost 3d"))
    shown = []
    for P, color, gid in parts:
        Q = P[_pick(len(P), _MAX_3D, rng)]
        ax.scatter(Q[:, 0], Q[:, 1], Q[:, 2], s=2.5, c=color, alpha=0.4, lw=0, rasterized=True, gid=gid)
        shown.append(len(Q))
    for setlim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setlim(-extent, extent)
    ax.set_box_aspect((1, 1, 1), zoom=0.95)
    for setlab, n in zip((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), "xyz", strict=True):
        setlab(f"{n} [{MM}]", fontsize=8, labelpad=4)
    few_ticks(ax, 4)
    what = "healthy arm" if gone is None else "locked arm and lost region"
    ax.set_title(f"3-D: {what} ({' + '.join(f'{n:,}' for n in shown)} points)", fontsize=10, y=1.0)


def _legend(fig: Figure, healthy: Workspace, failed: Workspace | None, n_h: int, n_f: int | None,
            lost: Lost | None) -> None:
    from matplotlib.lines import Line2D

    def dot(color: str) -> Line2D:
        return Line2D([], [], ls="none", marker="o", ms=8, color=color)

    handles = {f"healthy arm: {num(healthy.volume, 2)} m³ ({n_h:,} of {len(healthy.points):,} points shown)":
               dot(HEALTHY)}
    if failed is not None and lost is not None:
        handles[f"{_locked_text(failed)}: {num(failed.volume, 2)} m³ ({n_f:,} of {len(failed.points):,} points "
                f"shown)"] = dot(FAILED)
        handles[f"lost: {num(lost.volume, 2)} m³ ({lost.n_voxels:,} voxels) the healthy arm reaches, the locked arm not "
                "within a voxel"] = dot(LOST)
    fig_legend(fig, handles, ncol=1)


def _locked_text(ws: Workspace, short: bool = False) -> str:
    if ws.locked_joint is None:
        return "the second arm" if short else "second arm (no joint locked)"
    ang = "" if ws.locked_angle is None else f" at {num(math.degrees(ws.locked_angle), 2)}°"
    return f"joint {ws.locked_joint} locked{ang}"


def _default_title(failed: Workspace | None) -> str:
    title = "Workspace of the healthy arm"
    return title if failed is None else title + f" and of the arm with {_locked_text(failed, short=True)}"


def _subtitle(healthy: Workspace, failed: Workspace | None, lost: Lost | None) -> str:
    n_h = len(healthy.points)
    n_f = n_h if failed is None else len(failed.points)
    counts = (f"{n_h:,} samples" if failed is None else f"{n_h:,} samples each" if n_f == n_h
              else f"{n_h:,} and {n_f:,} samples")
    sub = f"volume = occupied {num(healthy.voxel * 1000.0, 1)} mm voxels of {counts}: healthy {num(healthy.volume, 2)} m³"
    if failed is None or lost is None:
        return sub
    sub += f", locked {num(failed.volume, 2)} m³ = {num(100.0 * failed.ratio_to(healthy), 1)} %"
    if not math.isclose(failed.voxel, healthy.voxel):
        sub += f" (its voxels are {num(failed.voxel * 1000.0, 1)} mm: not like for like)"
    if lost.gained:
        sub += f"\n{lost.gained:,} voxel{'s' if lost.gained > 1 else ''} only the locked arm reaches (sampling noise)"
    return sub
