"""What each command writes into its output directory, and the plots drawn for it.

``ftplan plan`` (and :func:`save_plan`, which it uses): ``plan.json`` always (also when infeasible:
the reason), ``trajectory.csv`` and/or ``trajectory.ros.json`` on success, the plots:
``tool_path.png``, ``joint_motion.png`` (on success) and ``gamma_sweep.png`` (whenever the locked
angle is known), and with ``--html`` the 3-D page ``view.html`` (an infeasible plan's too: where
the locked arm starts and why no plan leaves from there). ``ftplan sweep``:
``sweep.json`` and two plots; ``ftplan workspace``: ``workspace.json`` and a plot. Everything is
written through an :class:`planner.io.OutputDir`, so a run replaces all of its kind's files at once.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.analysis.sweep import sweep_problem
from planner.core.results import PlanResult
from planner.core.strategy import spec_of
from planner.core.trajectory import PHASES, JointTrajectory
from planner.output import files as io
from planner.output import plots as pl
from robot.core.checks import echo
from robot.core.errors import InputError
from robot.fault.sweep_general import GeneralSweep

from .simulation_files import SIMULATION_PLOTS, simulation_block, write_simulation
from .summary import plan_dict
from .view3d import write_html
from .view_plan import VIEW_NAME, view_of_result

if TYPE_CHECKING:
    from planner.analysis.workspace import WorkspaceReport
    from robot.fault.sweep import GammaSweep

#: The γ window [rad] a sweep is drawn finely in unless the envelope is narrower (sweep_gamma's default).
SWEEP_WINDOW = math.radians(2.0)
PLOTS = ("tool_path.png", "joint_motion.png", "gamma_sweep.png")
PLAN_FILES = (io.JSON_NAME, io.CSV_NAME, io.ROS_NAME, *PLOTS, VIEW_NAME, *SIMULATION_PLOTS)
#: The trajectory files a plan can be written as: ``"csv"`` trajectory.csv, ``"ros"`` trajectory.ros.json.
TRAJECTORY_FORMATS = {"csv": io.CSV_NAME, "ros": io.ROS_NAME}
SWEEP_FILES = ("sweep.json", "sweep_locked_joint.png", "sweep_all_joints.png")
WORKSPACE_FILES = ("workspace.json", "workspace.png")


def save_plan(result: PlanResult, directory: str | Path, *, formats: Iterable[str] = ("csv",), plots: bool = True,
              html: bool = False, simulation: Any = None) -> list[Path]:
    """Write what ``ftplan plan`` writes for ``result`` (:func:`planner.plan`'s) into ``directory``
    (made if missing): ``plan.json``; on success the trajectory in each of ``formats`` (``"csv"``
    trajectory.csv, ``"ros"`` trajectory.ros.json); with ``plots`` the PNGs; with ``html`` the 3-D
    page view.html (also of an infeasible plan); with ``simulation`` (a
    :class:`planner.simulation.SimulationResult` of the plan) its block in plan.json and its figures.
    As the CLI does: locked against another run into the same directory, written
    aside and moved in at once, plan.json last, and every file of a plan this run did not write
    (e.g. an earlier run's plots) removed. Returns the paths written, plan.json last."""
    _check(result)
    formats = _formats(formats)
    if not isinstance(directory, (str, Path)) or not str(directory).strip():
        raise InputError(f"directory: expected a directory to write the plan into, got {echo(directory)}")
    with io.OutputDir(Path(directory), PLAN_FILES) as od:
        return commit_plan(od, result, formats=formats, plots=plots, html=html, simulation=simulation)[0]


def commit_plan(od: io.OutputDir, r: PlanResult, *, formats: Iterable[str] = ("csv",), plots: bool = True,
                html: bool = False, simulation: Any = None) -> tuple[list[Path], dict[str, Any]]:
    """:func:`save_plan` into an output directory already held (``ftplan plan`` holds it while it
    plans): write, then commit; returns the paths moved in (plan.json last) and plan.json's dictionary."""
    d = write_plan(od, r, formats=formats, plots=plots, html=html, simulation=simulation)
    return [od.path / n for n in od.commit(last=io.JSON_NAME)], d


def _check(r: Any) -> None:
    if not isinstance(r, PlanResult):
        raise InputError(f"result: expected a planner.PlanResult (what planner.plan returns), got {type(r).__name__}")


def _formats(formats: Iterable[str]) -> tuple[str, ...]:
    """``formats`` checked: a name of :data:`TRAJECTORY_FORMATS` or several, at least one."""
    fmts = (formats,) if isinstance(formats, str) else tuple(formats)
    bad = [f for f in fmts if f not in TRAJECTORY_FORMATS]
    if bad or not fmts:
        raise InputError(f"formats: expected one or more of {', '.join(map(repr, TRAJECTORY_FORMATS))}, got {echo(formats)}")
    return fmts


def write_plan(od: io.OutputDir, r: PlanResult, *, formats: Iterable[str] = ("csv",), plots: bool = True,
               html: bool = False, max_json_bytes: int | None = None, simulation: Any = None) -> dict[str, Any]:
    """Write a plan's files into ``od`` (not yet committed; see :func:`save_plan`), with ``html``
    the 3-D page (of an infeasible plan too); returns the plan.json dictionary. A JSON file
    (trajectory.ros.json, plan.json) larger than ``max_json_bytes`` (default
    :data:`~planner.output.files.MAX_JSON_BYTES`, what ``ftplan verify`` reads) is refused with an
    :class:`InputError` before anything is committed: ftplan never writes a plan it cannot read back."""
    _check(r)
    fmts = _formats(formats)
    cap = io.MAX_JSON_BYTES if max_json_bytes is None else max_json_bytes
    written: list[str] = []
    if r.success and r.trajectory is not None:
        names = r.problem.arm.joint_names
        tau = None if r.acceptance is None or r.acceptance.torques is None else r.acceptance.torques.tau
        ros = _capped(io.ROS_NAME, io.dumps(io.ros_message(r.trajectory, names, tau=tau)), r, cap) if "ros" in fmts else ""
        if "csv" in fmts:
            io.write_csv(od.file(io.CSV_NAME), r.trajectory, names, tau)
            written.append(io.CSV_NAME)
        if "ros" in fmts:
            od.file(io.ROS_NAME).write_text(ros, encoding="utf-8")
            written.append(io.ROS_NAME)
    if plots:
        written += plan_plots(r, od)
    if simulation is not None:
        written += write_simulation(od, simulation, plots)
    if html:  # an infeasible plan's too: the start state and why
        write_html(od.file(VIEW_NAME), view_of_result(r, simulation=simulation))
        written.append(VIEW_NAME)
    d = plan_dict(r)
    if simulation is not None:
        d["simulation"] = simulation_block(simulation)
    d["files"] = od.manifest(written)
    od.file(io.JSON_NAME).write_text(_capped(io.JSON_NAME, io.dumps(d), r, cap), encoding="utf-8")
    return d


def _capped(name: str, text: str, r: PlanResult, cap: int) -> str:
    """``text``, the JSON file ``name`` of the plan ``r``, or an :class:`InputError` when it has
    more than ``cap`` bytes (in UTF-8): the problem file's ``[planner] period_s`` sets the samples."""
    size = len(text) if text.isascii() else len(text.encode("utf-8"))
    if size <= cap:
        return text
    h = r.problem.planner.period
    k = 0 if r.trajectory is None else len(r.trajectory.t)
    raise InputError(f"{r.problem.source}: [planner] period_s: {name} would be {size:,} bytes ({k:,} samples at the period "
                     f"{h:g} s), more than the {cap:,} bytes ftplan verify reads (expected a longer period_s: at "
                     f"least {h * size / cap:.3g} s)")


def plan_plots(r: PlanResult, od: io.OutputDir) -> list[str]:
    """joint_motion.png (Figs 11/14/17/20), tool_path.png (Figs 12–13, 18–19), gamma_sweep.png
    (Figs 5–6; also for an infeasible plan whose locked angle is known). A plan of one sample (the
    arm already at the grasp) has no motion to draw."""
    p = r.problem
    out: list[str] = []
    if r.success and r.trajectory is not None and r.candidate is not None and len(r.trajectory) > 1:
        events, head = _events(r), _head(r)
        spec = spec_of(r.path.strategy) if r.path else None
        if spec is None or spec.line_phase is not None:  # a path without a straight line has no tool-path figure
            line, start = (r.path.line if r.path else None), r.path_start
            if spec is not None and not spec.own_line:  # the line from where its phase starts (e.g. the approach's)
                k = int(np.argmax(np.asarray(r.trajectory.phase) == spec.line_phase))
                line, start = None, float(r.trajectory.t[max(k - 1, 0)])
            pl.plot_tool_path(r.trajectory, p.arm, line, od.file("tool_path.png"),
                                 title=f"Tool path — {head}", events=events, line_start=start if start > 0 else None,
                                 attitude_bound=p.planner.max_attitude_deviation)
            out.append("tool_path.png")
        pl.plot_joint_motion(r.trajectory, p.arm, od.file("joint_motion.png"), title=f"Joint motion — {head}",
                                events=events, locked_joint=p.joint)
        out.append("joint_motion.png")
    if r.failure is not None and r.failure.success:
        sw = _grasp_sweep(r)
        if sw is None:  # the sweep of the grasp used (before its γ turn), in the envelope's window
            c = r.candidate
            base = p.goal.pose if c is None else p.envelope.base(p.goal.pose, c.slide, c.tilt)
            sw = sweep_problem(p, T=base, theta=r.failure.angle, **zoom(p))
        if isinstance(sw, GeneralSweep):  # no IK branches: the solutions followed along γ
            pl.plot_general_sweep(sw, od.file("gamma_sweep.png"), target=f"{p.name}'s goal", chosen=r.gamma)
        else:
            pl.plot_locked_joint(sw, od.file("gamma_sweep.png"), highlight=r.branch, target=_target(r), chosen=r.gamma)
        out.append("gamma_sweep.png")
    return out


def _grasp_sweep(r: PlanResult) -> Any:
    """The sweep the grasp stage made (of the nominal grasp, when it found none), when it is the one
    gamma_sweep.png draws: no candidate chosen, the locked angle's roots, the plot's window; else None."""
    sw = None if r.grasp is None else r.grasp.sweep
    if sw is None or r.candidate is not None or r.failure is None:
        return None
    window = zoom(r.problem).get("gamma_max", SWEEP_WINDOW)
    return sw if sw.theta == r.failure.angle and sw.gamma_max == window else None


def _events(r: PlanResult) -> dict[str, float]:
    """The times marked on ``r``'s plots (:func:`plot_events`)."""
    f, tr = r.failure, r.trajectory
    if tr is None:
        return {}
    return plot_events(tr, r.problem.joint, None if f is None or f.stop is None else float(f.stop.t_fail))


def plot_events(traj: JointTrajectory, joint: int, t_fail: float | None) -> dict[str, float]:
    """The times [s] marked on a plan's plots, {label: time}: the seizure of ``joint`` at ``t_fail``
    (None: locked from the start, no seizure to mark) and where each phase of the path begins
    ("approach starts"), for whatever phases its strategy has; a phase the trajectory begins with
    needs no marker. The nominal motion and the stop are the failure's, marked by the seizure."""
    if len(traj) < 2:
        return {}
    out = {} if t_fail is None else {f"joint {joint} seizes": float(t_fail)}
    ph = np.asarray(traj.phase)
    for name in dict.fromkeys(str(x) for x in ph if x not in PHASES):
        k = int(np.argmax(ph == name))
        if k > 0:
            out[f"{name} starts"] = float(traj.t[k - 1])
    return out


def _head(r: PlanResult) -> str:
    p = r.problem
    verb = "locked at" if p.failure.mode == "locked" else "seizes at"
    g = "" if r.gamma is None else f", γ = {math.degrees(r.gamma):.4f}°"
    return f"{p.name}: joint {p.joint} {verb} {math.degrees(r.locked_angle or 0.0):.4f}°{g}"


def _target(r: PlanResult) -> str:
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
        title = f"{p.name}: healthy arm vs joint {p.joint} locked at {math.degrees(w.failed.locked_angle or 0.0):.2f}°"
        pl.plot_workspace(w.healthy, w.failed, od.file("workspace.png"), title=title)
    od.file("workspace.json").write_text(io.dumps(rep), encoding="utf-8")
    return rep
