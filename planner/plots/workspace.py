"""The workspace figure (paper Figs 2–3): the healthy arm's and the locked arm's sampled tool
positions, and the region the failure loses — the voxels only the healthy arm reaches — in its
own colour, seen from above, the front and the side, and in 3-D."""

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
    from mpl_toolkits.mplot3d import Axes3D  # type: ignore[import-untyped]  # mplot3d ships no type stubs

    from robot.workspace import Workspace

HEALTHY, FAILED, LOST = "#9fb8d6", "#f08020", "#7b1fa2"
_VIEWS = (((0, 1), "x–y (from above)"), ((0, 2), "x–z (from the front)"), ((1, 2), "y–z (from the side)"))
_MAX_3D = 4000  # points per cloud in the 3-D view


@dataclass(frozen=True, eq=False)
class Lost:
    """The voxels the healthy arm's samples reach and the locked arm's do not: their centres
    ``centres (n, 3)`` [m], edge ``voxel`` [m], and how many voxels only the locked arm's samples
    reach (``gained``: sampling noise, the locked arm's workspace lies inside the healthy one)."""

    centres: np.ndarray
    voxel: float
    gained: int

    @property
    def volume(self) -> float:
        """m³."""
        return len(self.centres) * self.voxel**3


def lost_voxels(healthy: np.ndarray, failed: np.ndarray, voxel: float) -> Lost:
    """Voxel the tool positions ``healthy (n, 3)`` and ``failed (m, 3)`` [m] on one grid of edge
    ``voxel`` [m] (the healthy workspace's, as its volume is counted) and take the difference."""
    h = np.unique(np.floor(healthy / voxel).astype(np.int64), axis=0)
    f = np.unique(np.floor(failed / voxel).astype(np.int64), axis=0)
    both = np.concatenate([h, f])
    _, idx, counts = np.unique(both, axis=0, return_index=True, return_counts=True)
    only_h = both[idx[(counts == 1) & (idx < len(h))]]
    gained = int(np.count_nonzero((counts == 1) & (idx >= len(h))))
    return Lost((only_h + 0.5) * voxel, float(voxel), gained)


def plot_workspace(
    healthy: Workspace, failed: Workspace | None = None, path: str | Path | None = None, *, title: str | None = None,
    max_points: int = 20_000,
) -> Figure:
    """The workspaces (paper Figs 2–3): the healthy arm's sampled tool positions [mm] in a light
    colour, over them the locked arm's, and over both the region the failure loses — the voxels
    only the healthy arm reaches (on the healthy workspace's voxel grid) — as voxel centres in
    their own colour; seen from above (x–y), the front (x–z) and the side (y–z), plus a 3-D view of
    the locked arm's cloud and the lost voxels. Volumes [m³] and their ratio in the title. Each
    cloud is subsampled to ``max_points`` (seeded, so the picture is reproducible); the lost voxels
    are all drawn. ``path`` saves a PNG of :data:`WORKSPACE_FIGSIZE`. Returns the Figure.
    """
    healthy, Ph = check_workspace(healthy, "healthy")
    failed, Pf = (None, None) if failed is None else check_workspace(failed, "failed")
    m = check_count(max_points, "max_points")
    lost = None if Pf is None else lost_voxels(Ph, Pf, healthy.voxel)
    rng = np.random.default_rng(0)
    h = _subsample(Ph, m, rng) * 1000.0
    f = None if Pf is None else _subsample(Pf, m, rng) * 1000.0
    extent = float(max(np.abs(Ph).max(), 0.0 if Pf is None else np.abs(Pf).max())) * 1050.0

    fig = new_figure(WORKSPACE_FIGSIZE)
    grid = fig.add_gridspec(2, 2)
    for n, ((i, j), name) in enumerate(_VIEWS):
        ax = fig.add_subplot(grid[n // 2, n % 2])
        _view(ax, h, f, lost, (i, j), extent)
        ax.set_title(name, fontsize=10, y=1.0)
    ax3: Axes3D = fig.add_subplot(grid[1, 1], projection="3d")  # type: ignore[assignment]  # add_subplot is typed to return Axes
    _view_3d(ax3, h, f, lost, extent, rng)
    _legend(fig, healthy, failed, len(h), None if f is None else len(f), lost)
    suptitle(fig, f"{title or _default_title(failed)}\n{_subtitle(healthy, failed, lost)}")
    lay_out(fig)
    return save(fig, path)


def _subsample(P: np.ndarray, m: int, rng: np.random.Generator) -> np.ndarray:
    return P if len(P) <= m else P[np.sort(rng.choice(len(P), size=m, replace=False))]


def _view(ax: Axes, h: np.ndarray, f: np.ndarray | None, lost: Lost | None, ij: tuple[int, int], extent: float) -> None:
    """One projection [mm]: the healthy cloud, the locked arm's over it, the lost voxels on top."""
    i, j = ij
    ax.plot(h[:, i], h[:, j], ls="none", marker=".", ms=2.0, mew=0, color=HEALTHY, alpha=0.5, rasterized=True,
            zorder=1, gid="healthy")
    if f is not None:
        ax.plot(f[:, i], f[:, j], ls="none", marker=".", ms=2.0, mew=0, color=FAILED, alpha=0.45, rasterized=True,
                zorder=2, gid="failed")
    if lost is not None and len(lost.centres):
        c = lost.centres * 1000.0
        ax.scatter(c[:, i], c[:, j], s=3.0, marker="s", c=LOST, alpha=0.35, lw=0, rasterized=True, zorder=3,
                   gid="lost")
    ax.plot([0.0], [0.0], "k+", ms=9, mew=1.5, zorder=5)
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    style(ax, f"{'xyz'[i]} [{MM}]", f"{'xyz'[j]} [{MM}]")


def _view_3d(ax: Axes3D, h: np.ndarray, f: np.ndarray | None, lost: Lost | None, extent: float,
             rng: np.random.Generator) -> None:
    """The 3-D view [mm]: the healthy cloud alone, or the locked arm's cloud and the lost voxels."""
    if f is None or lost is None:
        clouds = [(h, HEALTHY, "healthy")]
    else:
        clouds = [(f, FAILED, "failed"), (lost.centres * 1000.0, LOST, "lost")]
    shown = []
    for P, color, gid in clouds:
        Q = _subsample(P, _MAX_3D, rng)
        ax.scatter(Q[:, 0], Q[:, 1], Q[:, 2], s=2.5, c=color, alpha=0.4, lw=0, rasterized=True, gid=f"{gid} 3d")
        shown.append(len(Q))
    for setlim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setlim(-extent, extent)
    ax.set_box_aspect((1, 1, 1), zoom=0.95)
    for setlab, n in zip((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), "xyz", strict=True):
        setlab(f"{n} [{MM}]", fontsize=8, labelpad=-2)
    few_ticks(ax, 3)
    what = "healthy arm" if len(clouds) == 1 else "locked arm and lost voxels"
    ax.set_title(f"3-D: {what} ({', '.join(f'{n:,}' for n in shown)} points)", fontsize=10, y=1.0)


def _legend(fig: Figure, healthy: Workspace, failed: Workspace | None, n_h: int, n_f: int | None,
            lost: Lost | None) -> None:
    from matplotlib.lines import Line2D

    def dot(color: str, marker: str = "o") -> Line2D:
        return Line2D([], [], ls="none", marker=marker, ms=8, color=color)

    handles = {f"healthy arm: {num(healthy.volume, 2)} m³ ({n_h:,} of {len(healthy.points):,} points shown)":
               dot(HEALTHY)}
    if failed is not None and lost is not None:
        handles[f"{_locked_text(failed)}: {num(failed.volume, 2)} m³ ({n_f:,} of {len(failed.points):,} points "
                f"shown)"] = dot(FAILED)
        handles[f"lost — only the healthy arm reaches: {len(lost.centres):,} voxels = {num(lost.volume, 2)} m³"] = \
            dot(LOST, "s")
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
        sub += f"; {lost.gained:,} voxels only the locked arm's samples hit (sampling noise)"
    return sub
