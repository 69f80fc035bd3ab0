"""The γ sweep of an arm with no closed form (:mod:`robot.fault.sweep_general`): its solutions followed
along γ as curves, the locked angle, the exact roots, the chosen one."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._common import DEG, FIGSIZE, JOINT_COLORS, MINUS, lay_out, new_figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from robot.fault.sweep_general import GeneralSweep

_CURVE_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
                 "#7f7f7f", "#bcbd22", "#aec7e8", "#ff9896", "#98df8a", "#c5b0d5", "#ffbb78", "#c49c94")


def _deg(x: float) -> str:
    return f"{x:.2f}".replace("-", MINUS) + DEG


def _wrapped(v: np.ndarray) -> np.ndarray:
    """Angles [°] wrapped to [−180, 180), NaN where a curve wraps (so no line crosses the plot)."""
    w = np.mod(v + 180.0, 360.0) - 180.0
    jump = np.r_[False, np.abs(np.diff(w)) > 180.0]
    return np.where(jump, np.nan, w)


def plot_general_sweep(sweep: "GeneralSweep", path: str | Path | None = None, *, target: str = "the target",
                       chosen: float | None = None) -> "Figure":
    """q_j(γ) [°] of every followed solution curve against γ [°], with θ, the exact roots (dots) and
    the ``chosen`` γ [rad] (a star). ``path`` saves a PNG. Returns the Figure."""
    fig = new_figure(FIGSIZE)
    ax = fig.add_subplot(1, 1, 1)
    j = sweep.joint - 1
    g = np.degrees(sweep.gamma)
    for k, c in enumerate(sweep.curves):
        ax.plot(g, _wrapped(np.degrees(c.q[:, j])), color=_CURVE_COLORS[k % len(_CURVE_COLORS)], lw=1.4, label=c.label)
    if sweep.theta is not None:
        th = math.degrees(sweep.theta)
        ax.axhline(th, color="black", ls="-.", lw=1.0, label=f"θ = {_deg(th)} (locked angle)")
    if sweep.roots is not None and len(sweep.roots):
        rg = np.degrees([r.gamma for r in sweep.roots.roots])
        rq = _wrapped(np.degrees([r.q[j] for r in sweep.roots.roots]))
        ax.plot(rg, rq, "o", ms=7, mfc="white", mec="black", label=f"exact root ({len(rg)})")
        if chosen is not None:
            ax.plot([math.degrees(chosen)], _wrapped(np.degrees([sweep.theta or 0.0])), "*", ms=16, color=JOINT_COLORS[2], mec="black",
                    label=f"chosen: γ = {math.degrees(chosen):.4f}°")
    ax.set_xlim(-180, 180)
    ax.set_xlabel(f"γ [{DEG}] (target turned about its tool {sweep.axis} axis)")
    ax.set_ylabel(f"q{sweep.joint} [{DEG}] (locked joint)")
    ax.grid(alpha=0.3)
    ax.set_title(f"Joint {sweep.joint} vs the fault-tolerance angle γ, {target}\n"
                 f"no closed form: every IK solution followed along γ ({len(sweep.curves)} curves)", fontsize=11)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    lay_out(fig)
    return save(fig, path)


def plot_general_all_joints(sweep: "GeneralSweep", path: str | Path | None = None, *, target: str = "the target") -> "Figure":
    """All six joints of every followed curve against γ [°] (one panel a joint)."""
    fig = new_figure(FIGSIZE)
    g = np.degrees(sweep.gamma)
    for i in range(6):
        ax = fig.add_subplot(2, 3, i + 1)
        for k, c in enumerate(sweep.curves):
            ax.plot(g, _wrapped(np.degrees(c.q[:, i])), color=_CURVE_COLORS[k % len(_CURVE_COLORS)], lw=1.0)
        if sweep.roots is not None:
            for r in sweep.roots.roots:
                ax.axvline(math.degrees(r.gamma), color="black", ls="--", lw=0.6)
        ax.set_xlim(-180, 180)
        ax.set_title(f"q{i + 1}" + (" (locked)" if i == sweep.joint - 1 else ""), fontsize=9)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
        if i >= 3:
            ax.set_xlabel(f"γ [{DEG}]", fontsize=8)
    fig.suptitle(f"All six joints vs γ, {target}: every IK solution followed along γ (dashed: exact roots)", fontsize=11)
    lay_out(fig)
    return save(fig, path)
