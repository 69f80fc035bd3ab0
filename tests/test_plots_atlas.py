"""The atlas heat maps (issue 19, item 3): one locked joint's three maps and the overview, from an
atlas table alone (a mapping of columns here); the grid they draw is the table's; a band marks the
lock angles where every task stays feasible."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.output.plots import plot_atlas_joint, plot_atlas_overview
from planner.output.plots.atlas import _safe_runs, atlas_grid


def _table() -> dict[str, np.ndarray]:
    tasks, joints, angles = ["a", "b", "c"], [2, 5], np.radians(np.arange(-180, 180, 30.0))
    rows = [(t, j, th) for t in tasks for j in joints for th in angles]
    task = np.array([r[0] for r in rows])
    joint = np.array([r[1] for r in rows])
    ang = np.array([r[2] for r in rows])
    feasible = (np.abs(ang) < 1.2) | ((task == "a") & (joint == 5))    # every task between −60° and 60°
    return {"task": task, "joint": joint, "angle_rad": ang, "feasible": feasible,
            "gamma_rad": np.where(feasible, 0.1 * ang, np.nan), "manipulability": np.where(feasible, 0.3, np.nan)}


def test_the_grid_is_the_tables():
    t = _table()
    tasks, angles, g = atlas_grid(t, 2)
    assert tasks == ["a", "b", "c"] and len(angles) == 12 and g["present"].all()
    k = int(np.argmin(np.abs(angles - math.radians(30))))
    assert g["feasible"][:, k].all() and g["gamma_rad"][1, k] == pytest.approx(0.1 * math.radians(30))
    assert _safe_runs(angles, g["feasible"].all(axis=0)) == [(math.radians(-60), math.radians(60))]


def test_the_maps_draw(tmp_path):
    t = _table()
    fig = plot_atlas_joint(t, 2, tmp_path / "j2.png")
    assert (tmp_path / "j2.png").stat().st_size > 10_000
    assert "5 lock angles keep every task" in fig.texts[0].get_text()
    ax = fig.axes[0]
    assert [x.get_text() for x in ax.get_yticklabels()] == ["a", "b", "c"]
    assert any(p.get_facecolor()[:3] != (1, 1, 1) for p in ax.patches)  # the band of every task
    fig = plot_atlas_overview(t, tmp_path / "all.png")
    assert (tmp_path / "all.png").stat().st_size > 10_000 and "of 72 cells feasible" in fig.texts[0].get_text()
    with pytest.raises(ValueError, match="no cell with joint 3"):
        plot_atlas_joint(t, 3)
