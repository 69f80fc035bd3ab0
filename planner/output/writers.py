"""What each command writes into its output directory, and the plots drawn for it.

``ftplan plan``: ``plan.json`` always (also when infeasible: the reason), ``trajectory.csv`` and/or
``trajectory.ros.json`` on success, the plots: ``tool_path.png``, ``joint_motion.png`` (on
success) and ``gamma_sweep.png`` (whenever the locked angle is known), and with ``--html`` the 3-D
page ``view.html`` (on success). ``ftplan sweep``:
``sweep.json`` and two plots; ``ftplan workspace``: ``workspace.json`` and a plot. Everything is
written through an :class:`planner.io.OutputDir`, so a run replaces all of its kind's files at once.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.output import files as io

from .view_plan import VIEW_NAME

if TYPE_CHECKING:
    from planner.analysis.workspace import WorkspaceReport
    from planner.stages.result import PlanResult
    from robot.fault.sweep import GammaSweep
    from robot.fault.sweep_general import GeneralSweep

PLOTS = ("tool_path.png", "joint_motion.png", "gamma_sweep.png")
PLAN_FILES = (io.JSON_NAME, io.CSV_NAME, io.ROS_NAME, *PLOTS, VIEW_NAME)
SWEEP_FILES = ("sweep.json", "sweep_locked_joint.png", "sweep_all_joints.png")
WORKSPACE_FILES = ("workspace.json", "workspace.png")
FORMATS = ("csv", "ros", "both")


def write_plan(od: io.OutputDir, r: "PlanResult", *, fmt: str = "csv", plots: bool = True, html: bool = False) -> dict[str, Any]:
    """Write a plan's files into ``od`` (not yet committed), with ``html`` the 3-D page (when there
    is a trajectory); returns the plan.json dictionary."""
    written: list[str] = []
    if r.success and r.trajectory is not None:
        names = r.problem.arm.joint_names
        if fmt in ("csv", "both"):
            io.write_csv(od.file(io.CSV_NAME), r.trajectory, names)
            written.append(io.CSV_NAME)
        if fmt in ("ros", "both"):
            od.file(io.ROS_NAME).write_text(io.dumps(io.ros_message(r.trajectory, names)), encoding="utf-8")
            written.append(io.ROS_NAME)
    if plots:
        written += plan_plots(r, od)
    if html:
        from .view3d import write_html
        from .view_plan import view_of_result

        view = view_of_result(r)
        if view is not None:
            write_html(od.file(VIEW_NAME), view)
            written.append(VIEW_NAME)
    d = r.to_dict()
    d["files"] = od.manifest(written)
    od.file(io.JSON_NAME).write_text(io.dumps(d), encoding="utf-8")
    return d


def plan_plots(r: "PlanResult", od: io.OutputDir) -> list[str]:
    """joint_motion.png (Figs 11/14/17/20), tool_path.png (Figs 12–13, 18–19), gamma_sweep.png
    (Figs 5–6; also for an infeasible plan whose locked angle is known). A plan of one sample (the
    arm already at the grasp) has no motion to draw."""
    from planner.analysis.sweep import sweep_problem
    from planner.output import plots
    from robot.fault.sweep_general import GeneralSweep

    p = r.problem
    out: list[str] = []
    if r.success and r.trajectory is not None and r.candidate is not None and len(r.trajectory) > 1:
        events, head = _events(r), _head(r)
        strategy = r.path.strategy if r.path else "line"
        if strategy != "free":  # a free path has no straight line to measure the tool against
            line, start = (r.path.line if r.path else None), r.path_start
            if strategy == "approach":  # the approach line: from where its phase starts (its CartesianPath runs backwards)
                k = int(np.argmax(np.asarray(r.trajectory.phase) == "approach"))
                line, start = None, float(r.trajectory.t[max(k - 1, 0)])
            plots.plot_tool_path(r.trajectory, p.arm, line, od.file("tool_path.png"),
                                 title=f"Tool path — {head}", events=events, line_start=start if start > 0 else None,
                                 attitude_bound=p.planner.max_attitude_deviation)
            out.append("tool_path.png")
        plots.plot_joint_motion(r.trajectory, p.arm, od.file("joint_motion.png"), title=f"Joint motion — {head}",
                                events=events, locked_joint=p.joint)
        out.append("joint_motion.png")
    if r.failure is not None and r.failure.success:
        c = r.candidate
        base = p.goal.pose if c is None else p.envelope.base(p.goal.pose, c.slide, c.tilt)
        sw = sweep_problem(p, T=base, theta=r.failure.angle, **zoom(p))
        if isinstance(sw, GeneralSweep):  # no IK branches: the solutions followed along γ
            plots.plot_general_sweep(sw, od.file("gamma_sweep.png"), target=f"{p.name}'s goal", chosen=r.gamma)
        else:
            plots.plot_locked_joint(sw, od.file("gamma_sweep.png"), highlight=r.branch, target=_target(r), chosen=r.gamma)
        out.append("gamma_sweep.png")
    return out


def _events(r: "PlanResult") -> dict[str, float]:
    """The times marked on the plots: the seizure and where each phase of the path begins."""
    f, tr = r.failure, r.trajectory
    if f is None or f.stop is None or tr is None:
        return {}
    out = {f"joint {r.problem.joint} seizes": float(f.stop.t_fail)}
    ph = np.asarray(tr.phase)
    for name in dict.fromkeys(str(x) for x in ph if x not in ("nominal", "stop")):
        k = int(np.argmax(ph == name))
        out[f"{name} starts"] = float(tr.t[max(k - 1, 0)])
    return out


def _head(r: "PlanResult") -> str:
    p = r.problem
    verb = "locked at" if p.failure.mode == "locked" else "seizes at"
    g = "" if r.gamma is None else f", γ = {math.degrees(r.gamma):.4f}°"
    return f"{p.name}: joint {p.joint} {verb} {math.degrees(r.locked_angle or 0.0):.4f}°{g}"


def _target(r: "PlanResult") -> str:
    c = r.candidate
    moved = [] if c is None or not c.slide else [f"slide {c.slide * 1e3:.1f} mm"]
    moved += [f"tilt {math.degrees(math.hypot(*c.tilt)):.2f}°"] if c is not None and any(c.tilt) else []
    return f"{r.problem.name}'s goal" + (f" ({', '.join(moved)})" if moved else "")


def zoom(p: Any) -> dict[str, float]:
    """The sweep's zoom window: the envelope's γ range when it is narrower than a full turn."""
    lo, hi = p.envelope.gamma_range
    return {"gamma_max": max(abs(lo), abs(hi))} if hi - lo < 2 * math.pi - 1e-9 and max(abs(lo), abs(hi)) > 0 else {}


def write_sweep(od: io.OutputDir, p: Any, sw: "GammaSweep | GeneralSweep", *, plots: bool = True) -> dict[str, Any]:
    rep = {"problem": p.name, **sw.to_dict(p.envelope.gamma_range)}
    if plots:
        from planner.output import plots as pl
        from robot.fault.sweep_general import GeneralSweep

        if isinstance(sw, GeneralSweep):  # no IK branches: the solutions followed along γ
            pl.plot_general_sweep(sw, od.file("sweep_locked_joint.png"), target=p.name)
            pl.plot_general_all_joints(sw, od.file("sweep_all_joints.png"), target=p.name)
        else:
            pl.plot_locked_joint(sw, od.file("sweep_locked_joint.png"), target=p.name)
            pl.plot_all_joints(sw, od.file("sweep_all_joints.png"), target=p.name)
    od.file("sweep.json").write_text(io.dumps(rep), encoding="utf-8")
    return rep


def write_workspace(od: io.OutputDir, p: Any, w: "WorkspaceReport", *, plots: bool = True) -> dict[str, Any]:
    rep = {"problem": p.name, **w.to_dict()}
    if plots:
        from planner.output import plots as pl

        title = f"{p.name}: healthy arm vs joint {p.joint} locked at {math.degrees(w.failed.locked_angle or 0.0):.2f}°"
        pl.plot_workspace(w.healthy, w.failed, od.file("workspace.png"), title=title)
    od.file("workspace.json").write_text(io.dumps(rep), encoding="utf-8")
    return rep
