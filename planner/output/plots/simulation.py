"""The tracking simulation's figures, in the style of the paper's Figs 13–15 and 19–21 (Mu et al.
2016): the tool's tracking error, the tool's speed, each joint's control torque against its limit
(the brake's against its holding limit), and the joints' tracking errors with the base's reaction
wrench. :func:`write_simulation_plots` writes all four, each PNG atomically."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.errors import InputError

from ._common import (
    DEG,
    DEG_S,
    JOINT_COLORS,
    MM,
    MOTION_FIGSIZE,
    SEC,
    SPARSE,
    XYZ_COLORS,
    fig_legend,
    lay_out,
    new_figure,
    num,
    rule,
    save,
    style,
    suptitle,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from planner.simulation import SimulationResult

#: The paper's bound on the tool's attitude error in its simulation [°] ("less than 2°").
PAPER_ATTITUDE_BOUND_DEG = 2.0
#: The files :func:`write_simulation_plots` writes.
NAMES = ("simulation_tool_error.png", "simulation_tool_speed.png", "simulation_torques.png",
         "simulation_joints_base.png")
_ACTUAL, _REF = "#1f77b4", "0.45"


def _check(r: Any) -> SimulationResult:
    from planner.simulation import SimulationResult

    if not isinstance(r, SimulationResult):
        raise InputError(f"result: expected a planner.simulation.SimulationResult, got {type(r).__name__}")
    return r


def _heading(r: SimulationResult, what: str) -> str:
    s = r.spec
    ctl = (f"PD ω = {num(s.bandwidth, 2)} rad/s, ζ = {num(s.damping, 2)}" if s.kp is None else "PD (explicit gains)")
    ctl += " + feed-forward" if s.feedforward else ""
    head = (f"{what} — {s.scenario.replace('_', '-')} simulation, joint {r.joint} locked at "
            f"{num(math.degrees(r.lock_angle), 2)}{DEG}; {ctl}; {s.integrator.replace('_', '-')} "
            f"{num(s.step * 1e3, 3)} ms, control {num(s.control_period * 1e3, 3)} ms")
    return head + (" — assumed inertias" if r.assumed else "")


def _events(axes: list[Axes], r: SimulationResult, legend: dict[str, Any]) -> None:
    """The seizure and the brake's engagement as vertical markers on every panel."""
    marks = []
    if r.t_fail is not None and r.t[0] <= r.t_fail <= r.t[-1]:
        marks.append(("seizure (reference)", r.t_fail, ":"))
    if r.engaged_at is not None and r.engaged_at > r.t[0]:
        marks.append(("brake engages", r.engaged_at, "--"))
    for ax in axes:
        for lab, te, ls in marks:
            legend.setdefault(lab, rule(ax, te, True, color="0.2", ls=ls, lw=1.1, zorder=4))


def _line(ax: Axes, t: np.ndarray, y: np.ndarray, **kw: Any) -> Any:
    (ln,) = ax.plot(t, y, marker="." if len(t) < SPARSE else None, ms=4, **kw)
    return ln


def _finish(fig: Figure, axes: list[Axes], r: SimulationResult, legend: dict[str, Any], title: str,
            path: Path | None) -> Figure:
    _events(axes, r, legend)
    lo, hi = float(r.t[0]), float(r.t[-1])
    axes[0].set_xlim(lo, hi if hi > lo else lo + 1e-3)
    for ax in axes:
        spec = ax.get_subplotspec()
        if spec is not None and spec.is_last_row():
            ax.set_xlabel(f"time [{SEC}]", fontsize=9)
    fig_legend(fig, legend)
    suptitle(fig, title)
    lay_out(fig)
    return save(fig, path)


def plot_tool_error(r: SimulationResult, path: Path | None = None) -> Figure:
    """(a) The tool's tracking error against time: position [mm] and attitude [°], the paper's
    "< 2°" dashed on the attitude panel."""
    r = _check(r)
    fig = new_figure((10.0, 6.5))
    axes = list(fig.subplots(2, 1, sharex=True))
    legend: dict[str, Any] = {}
    legend["simulated"] = _line(axes[0], r.t, r.position_error * 1e3, color=_ACTUAL, lw=1.5)
    _line(axes[1], r.t, np.degrees(r.attitude_error), color=_ACTUAL, lw=1.5)
    legend[f"paper's bound, < {num(PAPER_ATTITUDE_BOUND_DEG, 1)}{DEG}"] = rule(
        axes[1], PAPER_ATTITUDE_BOUND_DEG, color="#d62728", ls="--", lw=1.2)
    top = max(float(np.degrees(r.attitude_error).max()), PAPER_ATTITUDE_BOUND_DEG) * 1.1
    axes[1].set_ylim(0.0, top)
    axes[0].set_ylim(0.0, float(r.position_error.max()) * 1e3 * 1.1 or 1.0)
    style(axes[0], None, f"position error [{MM}]")
    style(axes[1], None, f"attitude error [{DEG}]")
    sub = (f"peak {num(r.max_position_error * 1e3, 3)} {MM}, {num(math.degrees(r.max_attitude_error), 4)}{DEG}")
    return _finish(fig, axes, r, legend, _heading(r, "Tool tracking error") + "\n" + sub, path)


def plot_tool_speed(r: SimulationResult, path: Path | None = None) -> Figure:
    """(b) The tool's speed against time: linear [m/s] and angular [°/s], actual and reference."""
    r = _check(r)
    fig = new_figure((10.0, 6.5))
    axes = list(fig.subplots(2, 1, sharex=True))
    legend: dict[str, Any] = {}
    for ax, act, ref, lab in ((axes[0], r.tool_speed, r.tool_speed_ref, "linear speed [m/s]"),
                              (axes[1], np.degrees(r.tool_rate), np.degrees(r.tool_rate_ref), f"angular speed [{DEG_S}]")):
        legend["reference (plan)"] = _line(ax, r.t, ref, color=_REF, lw=2.4, ls=(0, (5, 2)))
        legend["simulated"] = _line(ax, r.t, act, color=_ACTUAL, lw=1.3)
        style(ax, None, lab)
    return _finish(fig, axes, r, legend, _heading(r, "Tool speed"), path)


def plot_torques(r: SimulationResult, path: Path | None = None) -> Figure:
    """(c) Each joint's control torque [N·m] against its ±limit (dashed); the locked joint's panel
    also the brake's torque against its holding limit."""
    r = _check(r)
    fig = new_figure(MOTION_FIGSIZE)
    axes = list(fig.subplots(3, 2, sharex=True).ravel())
    legend: dict[str, Any] = {}
    c = r.joint - 1
    for k, ax in enumerate(axes):
        motor = ~r.braked if k == c else np.ones(len(r.t), dtype=bool)
        y = np.where(motor, r.torque[:, k], np.nan)
        legend["motor torque (joint's colour)"] = _line(ax, r.t, y, color=JOINT_COLORS[k], lw=1.4)
        peak = float(np.nanmax(np.abs(y))) if motor.any() else 0.0
        scale = [peak]
        text = [f"joint {k + 1}{' (locked)' if k == c else ''}: peak {num(peak, 2)}"]
        lines: list[tuple[float, str, Any, str]] = [(float(r.torque_limit[k]), JOINT_COLORS[k], "--", "motor limit ±")]
        if k == c and r.braked.any():
            yb = np.where(r.braked, r.torque[:, k], np.nan)
            legend["brake torque"] = _line(ax, r.t, yb, color="k", lw=1.6)
            scale.append(float(np.nanmax(np.abs(yb))))
            text.append(f"brake {num(scale[-1], 2)}")
            lines.append((r.brake_limit, "k", (0, (2, 2)), "brake holding limit ±"))
        top = max(scale) * 1.15 or 1.0  # a motion of no torque: a unit scale
        for lim, color, ls, lab in lines:
            if not math.isfinite(lim):
                continue
            text[-1 if lab.startswith("brake") else 0] += f" of ±{num(lim, 1)}"
            if lim <= 3.0 * top:  # a limit far off the curves is named, not drawn (the curves would be flat)
                for sgn in (1, -1):
                    legend[lab] = rule(ax, sgn * lim, color=color, ls=ls, lw=1.0)
                top = max(top, lim * 1.08)
        ax.set_ylim(-top, top)
        ax.set_title(", ".join(text) + " N·m", fontsize=9)
        style(ax, None, "torque [N·m]")
    sub = ("brake peak " + num(r.brake_peak, 2) + " N·m" + ("" if not math.isfinite(r.brake_limit) else
                                                             f" of {num(r.brake_limit, 1)} N·m"))
    sat = r.saturation_time
    if np.any(sat > 0):
        sub += "; saturated " + ", ".join(f"joint {k + 1} {num(float(s), 3)} s" for k, s in enumerate(sat) if s > 0)
    return _finish(fig, axes, r, legend, _heading(r, "Control torques") + "\n" + sub, path)


def plot_joints_base(r: SimulationResult, path: Path | None = None) -> Figure:
    """(d) The joints' tracking errors [°] and the base's reaction force [N] and moment [N·m]."""
    r = _check(r)
    fig = new_figure(MOTION_FIGSIZE)
    axes = list(fig.subplots(3, 1, sharex=True))
    legend: dict[str, Any] = {}
    for k in range(6):
        legend[f"joint {k + 1}"] = _line(axes[0], r.t, np.degrees(r.joint_error[:, k]), color=JOINT_COLORS[k], lw=1.3,
                                         ls=(0, (6, 3)) if k == r.joint - 1 else "-")
    xyz = []   # the base's x, y, z: a legend of their own in the force panel (their colours are joints' colours too)
    for m in range(3):
        xyz.append(_line(axes[1], r.t, r.base_wrench[:, m], color=XYZ_COLORS[m], lw=1.3))
        _line(axes[2], r.t, r.base_wrench[:, 3 + m], color=XYZ_COLORS[m], lw=1.3)
    for ax in axes[1:]:
        ax.legend(xyz, ["x", "y", "z"], loc="upper left", ncol=3, fontsize=8, title="world axis", title_fontsize=8)
    style(axes[0], None, f"joint error\nq_ref − q [{DEG}]")
    style(axes[1], None, "base force [N]")
    style(axes[2], None, "base moment\n(about the origin) [N·m]")
    return _finish(fig, axes, r, legend, _heading(r, "Joint errors and base reaction"), path)


def write_simulation_plots(result: SimulationResult, out_dir: str | Path) -> list[Path]:
    """The four figures (:data:`NAMES`) into ``out_dir`` (created), each written to a temporary
    file beside it and moved into place (``os.replace``) -> their paths."""
    r = _check(result)
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for name, draw in zip(NAMES, (plot_tool_error, plot_tool_speed, plot_torques, plot_joints_base), strict=True):
        final = d / name
        tmp = d / f".{name}.tmp{os.getpid()}"
        try:
            draw(r, tmp)
            os.replace(tmp, final)
        finally:
            if tmp.exists():
                tmp.unlink()
        out.append(final)
    return out
