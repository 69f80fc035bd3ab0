"""The mission atlas as heat maps: for each locked joint, lock angle (x) against task (y), coloured
by feasible, by the smallest |γ| and by the locked arm's manipulability (:func:`plot_atlas_joint`);
and all joints' feasibility on one page (:func:`plot_atlas_overview`). The lock angles at which
every task stays feasible are marked along the top of each feasibility map.

Both read the atlas table alone — a ``pyarrow.Table`` or a mapping of column name to array with
the columns ``task``, ``joint`` (1–6), ``angle_rad``, ``feasible``, ``gamma_rad`` and
``manipulability`` — and know nothing of how it was made.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import DEG, lay_out, new_figure, save, style, suptitle

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_atlas_joint", "plot_atlas_overview", "atlas_grid"]

#: Colours of the feasibility maps: feasible, infeasible, and a cell not in the grid.
FEASIBLE, INFEASIBLE, ABSENT = "#2ca02c", "#d9d9d9", "#ffffff"
#: Colour of the band marking the lock angles at which every task stays feasible.
SAFE = "#1f77b4"
_COLUMNS = ("task", "joint", "angle_rad", "feasible", "gamma_rad", "manipulability")


def _columns(table: Any) -> dict[str, np.ndarray]:
    """The columns the maps read, as numpy arrays, from a ``pyarrow.Table`` or a mapping."""
    if isinstance(table, Mapping):
        return {c: np.asarray(table[c]) for c in _COLUMNS}
    return {c: table.column(c).to_numpy(zero_copy_only=False) for c in _COLUMNS}


def atlas_grid(table: Any, joint: int) -> tuple[list[str], np.ndarray, dict[str, np.ndarray]]:
    """One joint's cells as grids: the task names (in table order), the lock angles [rad] ascending
    and ``feasible`` / ``gamma_rad`` / ``manipulability`` each ``(tasks, angles)`` (NaN, or False,
    where the table has no cell)."""
    c = _columns(table)
    sel = c["joint"] == joint
    tasks = list(dict.fromkeys(str(t) for t in c["task"][sel]))
    angles = np.unique(c["angle_rad"][sel])
    ti = {t: i for i, t in enumerate(tasks)}
    rows = np.array([ti[str(t)] for t in c["task"][sel]], dtype=int)
    cols = np.searchsorted(angles, c["angle_rad"][sel])
    out: dict[str, np.ndarray] = {"present": np.zeros((len(tasks), len(angles)), bool)}
    out["present"][rows, cols] = True
    for name, fill in (("feasible", False), ("gamma_rad", np.nan), ("manipulability", np.nan)):
        g = np.full((len(tasks), len(angles)), fill, dtype=bool if name == "feasible" else float)
        g[rows, cols] = c[name][sel]
        out[name] = g
    return tasks, angles, out


def _safe_runs(angles: np.ndarray, ok: np.ndarray) -> list[tuple[float, float]]:
    """Maximal runs of consecutive grid angles where ``ok``: [(first, last)] [rad]."""
    runs, start = [], None
    for k, v in enumerate(ok):
        if v and start is None:
            start = k
        if start is not None and (not v or k == len(ok) - 1):
            end = k if v else k - 1
            runs.append((float(angles[start]), float(angles[end])))
            start = None
    return runs


def _extent(angles: np.ndarray, n_tasks: int) -> tuple[float, float, float, float]:
    step = float(np.min(np.diff(angles))) if len(angles) > 1 else math.radians(5.0)
    lo, hi = math.degrees(angles[0] - step / 2), math.degrees(angles[-1] + step / 2)
    return lo, hi, n_tasks - 0.5, -0.5


def _feasible_map(ax: "Axes", tasks: list[str], angles: np.ndarray, g: dict[str, np.ndarray], labels: bool) -> None:
    from matplotlib.colors import ListedColormap

    img = np.where(g["present"], np.where(g["feasible"], 1, 0), 2)
    ax.imshow(img, cmap=ListedColormap([INFEASIBLE, FEASIBLE, ABSENT]), vmin=0, vmax=2, aspect="auto",
              interpolation="nearest", extent=_extent(angles, len(tasks)))
    step = math.degrees(float(np.min(np.diff(angles)))) if len(angles) > 1 else 5.0
    for a, b in _safe_runs(angles, (g["feasible"] | ~g["present"]).all(axis=0) & g["present"].any(axis=0)):
        ax.axvspan(math.degrees(a) - step / 2, math.degrees(b) + step / 2, ymin=1.0, ymax=1.04, color=SAFE,
                   clip_on=False, lw=0)
    ax.set_yticks(range(len(tasks)), tasks if labels else [""] * len(tasks), fontsize=8)


def _value_map(ax: "Axes", cax: "Axes", fig: "Figure", tasks: list[str], angles: np.ndarray, v: np.ndarray,
               feasible: np.ndarray, cmap: str, label: str) -> None:
    import matplotlib as mpl

    cm = mpl.colormaps[cmap].with_extremes(bad=INFEASIBLE)
    data = np.where(feasible, v, np.nan)
    im = ax.imshow(np.ma.masked_invalid(data), cmap=cm, aspect="auto", interpolation="nearest",
                   extent=_extent(angles, len(tasks)))
    fig.colorbar(im, cax=cax, label=label)
    ax.set_yticks(range(len(tasks)), [""] * len(tasks))


def plot_atlas_joint(table: Any, joint: int, path: str | Path | None = None, *, title: str | None = None) -> "Figure":
    """Joint ``joint`` (1–6) locked: three maps of lock angle × task — feasible (the band on top:
    the angles where every task is), the chosen root's |γ| [°] and the locked arm's manipulability
    (grey: infeasible)."""
    tasks, angles, g = atlas_grid(table, joint)
    if not tasks:
        raise ValueError(f"the atlas has no cell with joint {joint} locked")
    fig = new_figure((15.0, 2.2 + 0.32 * len(tasks)))
    grid = fig.subplots(1, 5, gridspec_kw={"width_ratios": [1.0, 1.0, 0.035, 1.0, 0.035]})
    axes = (grid[0], grid[1], grid[3])
    _feasible_map(axes[0], tasks, angles, g, labels=True)
    _value_map(axes[1], grid[2], fig, tasks, angles, np.degrees(np.abs(g["gamma_rad"])), g["feasible"], "viridis",
               f"|γ| [{DEG}]")
    _value_map(axes[2], grid[4], fig, tasks, angles, g["manipulability"], g["feasible"], "magma", "manipulability")
    for ax, sub in zip(axes, ("feasible (blue band: every task)", "smallest |γ| of an exact root", "manipulability"),
                       strict=True):
        style(ax, f"joint {joint} locked at [{DEG}]")
        ax.set_title(sub, fontsize=10, pad=10)
    n_ok = int(g["feasible"].sum())
    safe = int(((g["feasible"] | ~g["present"]).all(axis=0)).sum())
    suptitle(fig, title or f"Joint {joint} locked: {n_ok} of {int(g['present'].sum())} cells feasible "
                           f"({len(tasks)} tasks × {len(angles)} lock angles); {safe} lock angles keep every task")
    lay_out(fig)
    return save(fig, path)


def plot_atlas_overview(table: Any, path: str | Path | None = None, *, title: str | None = None) -> "Figure":
    """Every joint's feasibility map (lock angle × task), one panel per joint, the band on top of
    each marking the lock angles at which every task stays feasible."""
    c = _columns(table)
    joints = sorted({int(j) for j in c["joint"]})
    if not joints:
        raise ValueError("the atlas has no cell")
    n_tasks = len(dict.fromkeys(str(t) for t in c["task"]))
    rows = (len(joints) + 2) // 3
    fig = new_figure((16.0, rows * (1.6 + 0.28 * n_tasks)))
    axes = np.atleast_1d(fig.subplots(rows, min(3, len(joints)), squeeze=False)).ravel()
    for k, (ax, j) in enumerate(zip(axes, joints, strict=False)):
        tasks, angles, g = atlas_grid(table, j)
        _feasible_map(ax, tasks, angles, g, labels=k % 3 == 0)
        style(ax, f"joint {j} locked at [{DEG}]")
        safe = sum(1 for ok in (g["feasible"] | ~g["present"]).all(axis=0) if ok)
        ax.set_title(f"joint {j}: {safe} of {len(angles)} lock angles keep every task", fontsize=10, pad=10)
    for ax in axes[len(joints):]:
        ax.set_visible(False)
    total, ok = len(c["feasible"]), int(np.sum(c["feasible"]))
    suptitle(fig, title or f"Mission atlas: {ok} of {total} cells feasible (green); blue band: lock angles where every "
                           "task stays feasible")
    lay_out(fig)
    return save(fig, path)
