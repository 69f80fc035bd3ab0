"""The ``ftplan`` command line: argument parsing and printing only.

    ftplan plan FILE [-o DIR] [--format csv|ros|both] [--json] [--no-plots] [--html]
    ftplan sweep FILE [-o DIR] [--json] [--no-plots]
    ftplan workspace FILE [-o DIR] [--samples N] [--voxel-mm MM] [--json] [--no-plots]
    ftplan check FILE
    ftplan verify DIR --problem FILE
    ftplan view DIR --problem FILE [-o OUT]
    ftplan atlas MISSION [-o DIR] [--workers N | --dask local:N | --scheduler tcp://HOST:PORT] [--resume] [--json] [--no-plots]

Exit codes: 0 success, 1 the task is infeasible (or a written plan fails verification — ``view``
still draws it, saying so —, or check finds the goal beyond the arm's reach; the reason is
printed), 2 bad input (``FILE: key.path: what is wrong (what was expected)``) or a file that
cannot be written, 3 an internal error. No traceback unless ``--debug``. Progress goes to stderr
on a terminal; the ``ftplan`` logger's warnings always (a first run's "compiling the IK kernels"),
its stage lines with ``-v``. Each subcommand imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import re
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

OK, INFEASIBLE, BAD_INPUT, INTERNAL = 0, 1, 2, 3


def _parser() -> argparse.ArgumentParser:
    from planner.core.version import ftplan_version

    ap = argparse.ArgumentParser(prog="ftplan", description="Fault-tolerant motion planning for a 6-DOF arm after a joint "
                                 "locks: what the arm can still do, the best grasp, and a verified jerk-limited trajectory.")
    ap.add_argument("--version", action="version", version=f"ftplan {ftplan_version()}", help="print the version and exit")
    ap.add_argument("--debug", action="store_true", help="show the traceback of an error instead of one line")
    ap.add_argument("-v", "--verbose", action="store_true", help="log each planning stage to stderr")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    p = sub.add_parser("plan", help="plan a problem file end to end", description="Plan a problem file: the failure, the "
                       "grasp, the path, its timing, the independent verification; write the trajectory, plan.json and plots.")
    p.add_argument("file", help="the problem file (TOML; see docs/problem-format.md)")
    _out(p)
    p.add_argument("--format", choices=("csv", "ros", "both"), default="csv",
                   help="trajectory file: trajectory.csv (default), trajectory.ros.json (a ROS JointTrajectory), or both")
    p.add_argument("--json", action="store_true", help="print plan.json to stdout instead of the summary")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--html", action="store_true", help="also write view.html: the motion in 3-D, one self-contained page")
    p.add_argument("--simulate", action="store_true", help="also simulate the plan's tracking (PD control on the arm's "
                   "dynamics: the problem's [simulation], docs/simulation.md) and write its figures")
    m = sub.add_parser("simulate", help="simulate a written plan's tracking on the arm's dynamics (paper Figs 13–15)",
                       description="Re-verify a written plan, then run it through the arm's dynamic model (pinocchio) "
                       "with a PD controller per joint: the tool's tracking error, the torques, the brake's load, the base's "
                       "reaction. Writes the figures into DIR and the figures' numbers into DIR/plan.json's simulation block.")
    m.add_argument("dir", help="the output directory of 'ftplan plan'")
    m.add_argument("--problem", required=True, help="the problem file the plan was made for (its [robot.dynamics], [simulation])")
    m.add_argument("--scenario", choices=("post_failure", "whole"), help="override [simulation] scenario")
    m.add_argument("--integrator", choices=("semi_implicit_euler", "rk4"), help="override [simulation] integrator")
    m.add_argument("--feedforward", action=argparse.BooleanOptionalAction, default=None,
                   help="computed-torque feed-forward on (or off with --no-feedforward), overriding [simulation]")
    m.add_argument("--json", action="store_true", help="print the simulation block to stdout instead of the summary")
    m.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    s = sub.add_parser("sweep", help="the fault-tolerance angle sweep of the problem's goal (paper Figs 5–8)",
                       description="Sweep γ over a full turn for the problem's goal with its joint locked: every branch, "
                       "the compensation ranges and every exact root.")
    s.add_argument("file", help="the problem file (TOML)")
    _out(s)
    s.add_argument("--json", action="store_true", help="print sweep.json to stdout instead of the summary")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    w = sub.add_parser("workspace", help="healthy vs failed workspace and their volume ratio (paper Figs 2–3)",
                       description="Monte-Carlo workspaces of the healthy arm and of the arm with the problem's joint locked.")
    w.add_argument("file", help="the problem file (TOML)")
    _out(w)
    w.add_argument("--samples", type=int, default=200_000,
                   help="joint configurations sampled per workspace (default 200000; 1000 to 10,000,000)")
    w.add_argument("--voxel-mm", type=float, default=100.0, help="voxel edge [mm] of the volume estimate (default 100; 1 to 10000)")
    w.add_argument("--json", action="store_true", help="print workspace.json to stdout instead of the summary")
    w.add_argument("--no-plots", action="store_true", help="skip the PNG plot")
    c = sub.add_parser("check", help="validate a problem file without planning",
                       description="Validate a problem file: every key, unit and range, meshes, that the failure can happen "
                       "and that the goal lies within the arm's reach.")
    c.add_argument("file", help="the problem file (TOML)")
    v = sub.add_parser("verify", help="re-verify a written plan against its problem",
                       description="Re-verify the files 'ftplan plan' wrote against the problem, from the files alone.")
    v.add_argument("dir", help="the output directory of 'ftplan plan'")
    v.add_argument("--problem", required=True, help="the problem file the plan was made for")
    h = sub.add_parser("view", help="write the 3-D page (view.html) of a written plan",
                       description="Write view.html, the planned motion in 3-D as one self-contained HTML page, for the "
                       "files 'ftplan plan' wrote, read back as 'ftplan verify' reads them.")
    h.add_argument("dir", help="the output directory of 'ftplan plan'")
    h.add_argument("--problem", required=True, help="the problem file the plan was made for")
    h.add_argument("-o", "--out", help="the page to write (default: DIR/view.html; a directory: view.html in it)")
    a = sub.add_parser("atlas", help="which tasks of a mission survive each joint locked at each angle",
                       description="The mission atlas: every task of a mission file with each joint of its failure grid "
                       "locked at each angle, at the mission's level (feasibility, grasp or plan); a table (Parquet and "
                       "CSV), atlas.json and heat maps.")
    a.add_argument("file", help="the mission file (TOML; see docs/mission-format.md)")
    _out(a)
    eng = a.add_mutually_exclusive_group()
    eng.add_argument("--workers", type=int, metavar="N", help="a pool of N local worker processes (default: in-process)")
    eng.add_argument("--dask", metavar="local:N", help="a Dask LocalCluster of N worker processes, started and closed by the run")
    eng.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a running Dask cluster (dask-scheduler / dask-worker)")
    a.add_argument("--resume", action="store_true", help="reuse the chunks an interrupted run of this mission wrote into DIR/parts")
    a.add_argument("--json", action="store_true", help="print atlas.json to stdout instead of the summary")
    a.add_argument("--no-plots", action="store_true", help="skip the heat maps")
    return ap


def _out(p: argparse.ArgumentParser) -> None:
    p.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                   help="log each planning stage to stderr (as ftplan -v COMMAND)")
    p.add_argument("-o", "--out", help="output directory (default: ftplan-out/<problem name>); "
                   "the run replaces all of its kind's files there")


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    from robot.core.errors import FtplanError

    _log_to_stderr(args.verbose)
    try:
        return {"plan": _plan, "sweep": _sweep, "workspace": _workspace, "check": _check, "verify": _verify,
                "view": _view, "atlas": _atlas, "simulate": _simulate}[args.cmd](args)
    except FtplanError as exc:
        if args.debug:
            raise
        print(f"ftplan: error: {exc}", file=sys.stderr)
        return BAD_INPUT
    except BrokenPipeError:  # the reader went away (e.g. | head): not an error of ours
        sys.stderr.close()
        return OK
    except OSError as exc:  # the machine, not the input nor a bug: a full disk, a file removed under us
        if args.debug:
            raise
        print(f"ftplan: error: {exc.filename or 'the output'}: {exc.strerror or exc}", file=sys.stderr)
        return BAD_INPUT
    except KeyboardInterrupt:
        print("ftplan: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: say so in one line unless debugging
        if args.debug:
            raise
        print(f"ftplan: internal error: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", file=sys.stderr)
        return INTERNAL


def main_exit() -> None:
    """The console script: :func:`main` as the process exit code."""
    sys.exit(main())


class _Stderr(logging.StreamHandler):
    """The ``ftplan`` logger's lines on the current ``sys.stderr`` (one handler however often main runs)."""

    def emit(self, record: logging.LogRecord) -> None:
        self.stream = sys.stderr
        super().emit(record)


_STDERR = _Stderr()
_STDERR.setFormatter(logging.Formatter("%(name)s: %(message)s"))


def _log_to_stderr(verbose: bool) -> None:
    """The ``ftplan`` logger on stderr: its warnings always (e.g. that numba is compiling the
    kernels), each planning stage too with ``-v``."""
    lg = logging.getLogger("ftplan")
    if _STDERR not in lg.handlers:
        lg.addHandler(_STDERR)
    lg.setLevel(logging.INFO if verbose else logging.WARNING)


class _Progress:
    """Stage events on stderr, only when it is a terminal."""

    def __init__(self, quiet: bool = False) -> None:
        self.on = not quiet and sys.stderr.isatty()
        self.t0 = time.perf_counter()

    def __call__(self, event: Any) -> None:
        msg = getattr(event, "message", event)
        if self.on:
            print(f"[{time.perf_counter() - self.t0:6.2f} s] {msg} …", file=sys.stderr, flush=True)


def _outdir(args: argparse.Namespace, name: str) -> Path:
    from robot.core.errors import InputError

    if args.out is not None and not args.out.strip():
        raise InputError("-o/--out: an empty path (expected an output directory)")
    return Path(args.out) if args.out else Path("ftplan-out") / _safe_name(name)


def _safe_name(name: str) -> str:
    """A problem name as one directory name: no separators, no leading dots, no control characters."""
    return re.sub(r"[^\w.+-]+", "_", name).strip("._")[:100] or "problem"


def _emit(d: dict[str, Any]) -> None:
    print(json.dumps(d, indent=1, allow_nan=False, ensure_ascii=False))


# ------------------------------------------------------------------------------------ commands
def _check(args: argparse.Namespace) -> int:
    from planner.problem.loader import load_problem
    from planner.problem.spec import unreachable

    p = load_problem(args.file)
    far = unreachable(p)  # the arm's reach alone: check stays cheap
    if far:
        print(f"{args.file}: {far}")
        return INFEASIBLE
    f = p.failure
    when = f" at {math.degrees(f.angle):.4f}°" if f.angle is not None else f" at t = {f.time} s"
    print(f"{args.file}: ok — {p.name}: {p.arm.name} arm (IK: {p.arm.ik_class}), joint {f.joint} {f.mode}{when}, envelope γ ∈ "
          f"[{math.degrees(p.envelope.gamma_range[0]):.4f}°, {math.degrees(p.envelope.gamma_range[1]):.4f}°]"
          + (", with geometry" if p.geometry is not None else "")
          + (", with the arm's own bodies" if p.robot_geometry is not None else ""))
    if p.arm.urdf is not None:
        print(f"  URDF meshes: {_mesh_files(p.arm.urdf.geometry, Path(args.file).resolve().parent) or 'none'}")
    if p.dynamics is not None:
        print(f"  dynamics: {_dynamics_said(p)}")
    if not f.during_motion and (p.geometry is not None or p.robot_geometry is not None):  # the start is known now
        from planner.stages.pipeline import start_clash
        from planner.stages.steps import failure_stage

        clash = start_clash(p, failure_stage(p))
        if clash:
            print(f"  note: {clash}: planning will be infeasible")
    return OK


def _dynamics_said(p: Any) -> str:
    """The problem's dynamics in a line: where the inertias come from, gravity, the limits."""
    d = p.dynamics
    mass = "" if d.links is None else f", {sum(x.mass for x in d.links):.4g} kg"

    def lims(x: Any) -> str:
        return "none" if not any(math.isfinite(v) for v in x) else "[" + ", ".join(f"{v:g}" for v in x) + "] N·m"
    said = d.source or "the links given"
    assumed = "ASSUMED, " if d.assumed and not said.startswith("assumed") else ""
    return (f"{assumed}{said}{mass}; gravity {list(map(float, d.gravity))} m/s²; "
            f"torque limits {lims(d.torque_max)}, brakes {lims(d.brake_torque_max)}"
            + (f"; simulation: {p.simulation.scenario}, {p.simulation.integrator}" if p.simulation is not None else ""))


def _mesh_files(geometry: Any, folder: Path) -> str:
    """The mesh files a URDF's geometry uses, each once, relative to ``folder`` when inside it."""
    names = dict.fromkeys(g.filename for g in geometry if g.filename is not None)
    return ", ".join(str(Path(n).relative_to(folder)) if Path(n).is_relative_to(folder) else n for n in names)


def _plan(args: argparse.Namespace) -> int:
    from planner.output.files import JSON_NAME, OutputDir
    from planner.output.summary import summary
    from planner.output.writers import PLAN_FILES, commit_plan
    from planner.problem.loader import load_problem
    from planner.stages.pipeline import plan

    prog = _Progress(args.json)
    prog("reading the problem")
    p = load_problem(args.file)
    formats = ("csv", "ros") if args.format == "both" else (args.format,)
    with OutputDir(_outdir(args, p.name), PLAN_FILES) as od:  # writable and ours before any planning
        r = plan(p, progress=prog)
        sim = None
        if args.simulate and r.success and r.record is not None:
            from planner.stages.dynamics import simulate_plan

            prog("simulating the tracking")
            sim = simulate_plan(p, r.record)
        if not args.no_plots:
            prog("drawing the plots")
        if args.html:
            prog("drawing the 3-D view")
        paths, d = commit_plan(od, r, formats=formats, plots=not args.no_plots, html=args.html, simulation=sim)
    if args.json:
        _emit(d)
    else:
        print(summary(r))
        if sim is not None:
            from planner.output.simulation_files import simulation_lines

            print("\n".join(simulation_lines(sim)))
        print(f"  wrote   : {', '.join(str(q) for q in [od.path / JSON_NAME] + [q for q in paths if q.name != JSON_NAME])}")
    return OK if r.success else INFEASIBLE


def _sweep(args: argparse.Namespace) -> int:
    from planner.analysis.sweep import sweep_problem
    from planner.output.files import OutputDir
    from planner.output.writers import SWEEP_FILES, write_sweep, zoom
    from planner.problem.loader import load_problem

    p = load_problem(args.file)
    with OutputDir(_outdir(args, p.name), SWEEP_FILES) as od:
        sw = sweep_problem(p, **zoom(p))
        rep = write_sweep(od, p, sw, plots=not args.no_plots)
        names = od.commit(last="sweep.json")
    if args.json:
        _emit(rep)
        return OK
    print(f"{p.name}: joint {p.joint} locked at {rep['locked_angle_deg']:.4f}°, γ about the tool {sw.axis}-axis")
    for b, rng in rep["compensation_range_deg"].items():
        w = rep["compensation_range_within_deg"][b]
        print(f"  {b}: joint {p.joint} spans " + ("nothing" if rng is None else f"{rng[0]:.2f}° … {rng[1]:.2f}°")
              + " over ±180°; " + ("nothing" if w is None else f"{w[0]:.2f}° … {w[1]:.2f}°") + f" within ±{rep['gamma_max_deg']:.0f}°")
    print(f"  {len(rep['roots'])} exact root(s):")
    for x in rep["roots"]:
        on = "" if x["branch"] == "None" else f" on {x['branch']}"
        print(f"    γ = {x['gamma_deg']:9.4f}°{on}" + ("" if x["within_limits"] else " (outside joint limits)")
              + (" — in the envelope" if x["in_envelope"] else ""))
    print(f"  wrote: {', '.join(str(od.path / n) for n in names)}")
    return OK


def _workspace(args: argparse.Namespace) -> int:
    from planner.analysis.workspace import workspace_problem
    from planner.output.files import OutputDir
    from planner.output.writers import WORKSPACE_FILES, write_workspace
    from planner.problem.loader import load_problem
    from robot.core.errors import InputError

    p = load_problem(args.file)
    if not 1000 <= args.samples <= 10_000_000:
        raise InputError(f"--samples: expected 1000 to 10,000,000 samples, got {args.samples:,}")
    if not math.isfinite(args.voxel_mm) or not 1.0 <= args.voxel_mm <= 10_000.0:
        raise InputError(f"--voxel-mm: expected a voxel edge of 1 mm to 10 m, got {args.voxel_mm:g}")
    prog = _Progress(args.json)
    with OutputDir(_outdir(args, p.name), WORKSPACE_FILES) as od:
        prog(f"sampling {args.samples} configurations twice")
        w = workspace_problem(p, n=args.samples, voxel=args.voxel_mm * 1e-3)
        rep = write_workspace(od, p, w, plots=not args.no_plots)
        names = od.commit(last="workspace.json")
    if args.json:
        _emit(rep)
        return OK
    print(f"{p.name}: healthy workspace {w.healthy.volume:.3f} m³, joint {p.joint} locked {w.failed.volume:.3f} m³ "
          f"({w.ratio * 100:.1f}% of it; {len(w.healthy.points)} samples, {w.healthy.voxel * 1e3:.0f} mm voxels)")
    print(f"  wrote: {', '.join(str(od.path / n) for n in names)}")
    return OK


def _verify(args: argparse.Namespace) -> int:
    from planner.output.written import verify_written
    from planner.problem.loader import load_problem

    p = load_problem(args.problem)
    d = Path(args.dir)
    w = verify_written(d, p, same_problem=False)  # the files, the samples against the problem, plan.json's claims
    plan, rec, v = w.plan, w.record, w.verification
    if w.infeasible and not w.failures:
        print(f"{d}: the plan is infeasible ({plan.get('reason')}); nothing to verify")
        return INFEASIBLE
    if not w.ok or v is None or rec is None:
        print(f"{d}: FAILED verification against {args.problem}:")
        for f in w.failures:
            print(f"  - {f}")
        return INFEASIBLE
    from planner.core.units import length
    from planner.output.summary import clearance_line

    fig, tr = v.figures, rec.trajectory
    dev = fig.get("path_deviation")
    print(f"{d}: verified against {args.problem}: {len(tr)} samples, {tr.duration:.3f} s, limits hold, locked joint exact"
          + ("" if dev is None else f", tool within {length(dev, bound=True)} of the line") + ", goal reached")
    line = clearance_line(fig, v.clearance_pair, v.measured_pair, p.clearance.min_clearance)
    if line:
        print(f"  clearance: {line}")
    for warning in v.warnings:
        print(f"  WARNING : {warning}")
    return OK


def _simulate(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from planner.output import files as io
    from planner.output.simulation_files import SIMULATION_PLOTS, simulation_block, simulation_lines, write_simulation
    from planner.output.written import plan_dir, verify_written
    from planner.problem.loader import load_problem
    from planner.problem.simulation import SimulationSpec
    from planner.stages.dynamics import simulate_plan

    p = load_problem(args.problem)
    d = plan_dir(args.dir)
    w = verify_written(d, p)  # only a verified plan is simulated
    if not w.ok or w.record is None:
        why = f"the plan is infeasible ({w.plan.get('reason')})" if w.infeasible and not w.failures else "; ".join(w.failures)
        print(f"ftplan: {d}: not simulated: {why}", file=sys.stderr)
        return INFEASIBLE
    spec = p.simulation or SimulationSpec()
    over = {k: v for k, v in (("scenario", args.scenario), ("integrator", args.integrator), ("feedforward", args.feedforward))
            if v is not None}
    sim = simulate_plan(p, w.record, replace(spec, **over))
    with io.OutputDir(d, (*SIMULATION_PLOTS, io.JSON_NAME)) as od:
        names = write_simulation(od, sim, plots=not args.no_plots)
        plan = dict(w.plan)
        plan["simulation"] = simulation_block(sim)
        files = {k: v for k, v in plan.get("files", {}).items() if k not in SIMULATION_PLOTS}
        plan["files"] = {**files, **od.manifest(names)}
        od.file(io.JSON_NAME).write_text(io.dumps(plan), encoding="utf-8")
        od.commit(last=io.JSON_NAME)
    if args.json:
        _emit(plan["simulation"])
    else:
        print(f"{d}: verified against {args.problem}, simulated:")
        print("\n".join(simulation_lines(sim)))
        if names:
            print(f"  wrote   : {', '.join(str(d / n) for n in names)}; {d / io.JSON_NAME} (its simulation block)")
    return OK


def _resimulate(w: Any, p: Any) -> Any:
    """A verified plan whose plan.json has a simulation block, simulated again with its settings
    (for the page's tracking chart), or None."""
    from planner.output.simulation_files import spec_of_block

    spec = spec_of_block(w.plan.get("simulation")) if w.ok and w.record is not None and p.dynamics is not None else None
    if spec is None:
        return None
    from planner.stages.dynamics import simulate_plan

    return simulate_plan(p, w.record, spec)


def _view(args: argparse.Namespace) -> int:
    from planner.output.files import JSON_NAME, OutputDir
    from planner.output.view3d import write_html
    from planner.output.view_plan import VIEW_NAME, not_verified, plan_dir, view_of_written
    from planner.output.written import verify_written
    from planner.problem.loader import load_problem
    from robot.core.errors import InputError

    p = load_problem(args.problem)
    d = plan_dir(args.dir)
    if args.out is not None and not args.out.strip():
        raise InputError("-o/--out: an empty path (expected the page to write)")
    out = Path(args.out) if args.out else d / VIEW_NAME
    if out.is_dir():
        out = out / VIEW_NAME
    if not out.parent.is_dir():
        raise InputError(f"{out}: no directory {out.parent} to write it into (expected an existing directory)")
    w = verify_written(d, p)  # the verification ftplan verify runs: the page shows its verdict
    sim = _resimulate(w, p)
    if out.resolve() != (d / VIEW_NAME).resolve() or not (d / JSON_NAME).is_file():
        out = write_html(out, view_of_written(w, p, simulation=sim))
    else:  # into the plan's own directory: under its lock, so no plan run replaces the plan while its view is drawn
        with OutputDir(d, (VIEW_NAME,)) as od:
            write_html(od.file(VIEW_NAME), view_of_written(w, p, simulation=sim))
            od.commit()
    print(out)
    if w.ok:
        return OK
    why = f"the plan is infeasible ({w.plan.get('reason')})" if w.infeasible and not w.failures else not_verified(w.failures)
    print(f"ftplan: {d}: {why}; the page says so", file=sys.stderr)
    return INFEASIBLE


def _engine(args: argparse.Namespace) -> dict[str, Any]:
    """The engine the flags ask for, as :func:`planner.atlas` keywords."""
    from robot.core.errors import InputError

    if args.workers is not None:
        if not 1 <= args.workers <= 1024:
            raise InputError(f"--workers: expected 1 to 1024 worker processes, got {args.workers}")
        return {"engine": "processes", "workers": args.workers}
    if args.dask is not None:
        m = re.fullmatch(r"local:(\d+)", args.dask.strip())
        if m is None or not 1 <= int(m.group(1)) <= 1024:
            raise InputError(f"--dask: expected local:N with N from 1 to 1024 workers (a LocalCluster), got {args.dask!r}")
        return {"engine": "dask", "workers": int(m.group(1))}
    if args.scheduler is not None:
        return {"engine": "dask", "scheduler": args.scheduler}
    return {"engine": "local"}


class _CellProgress:
    """Cells done: a tqdm bar on a terminal, else a plain line at each tenth (and at the end)."""

    def __init__(self, quiet: bool) -> None:
        self.tty, self.quiet = sys.stderr.isatty(), quiet
        self.bar: Any = None
        self.said = -1
        self.t0 = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        if self.tty:
            if self.bar is None:
                from tqdm import tqdm

                self.bar = tqdm(total=total, unit="cell", file=sys.stderr, dynamic_ncols=True, leave=False)
            self.bar.update(done - self.bar.n)
            return
        tenth = 10 * done // max(1, total)
        if tenth > self.said:
            self.said = tenth
            print(f"atlas: {done:,} of {total:,} cells ({100 * done // max(1, total)} %), "
                  f"{time.perf_counter() - self.t0:.1f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _atlas(args: argparse.Namespace) -> int:
    from planner import atlas
    from planner.problem.mission import load_mission

    m = load_mission(args.file)
    kw = _engine(args)
    out = _outdir(args, m.name)
    prog = _CellProgress(args.json)
    try:
        result = atlas(m, progress=prog, out=out, resume=args.resume, **kw)
    except KeyboardInterrupt:
        prog.close()
        print(f"ftplan: interrupted; the chunks finished are in {out / 'parts'}: rerun with --resume to go on", file=sys.stderr)
        return 130
    prog.close()
    paths = result.save(out, plots=not args.no_plots)
    summary = result.summary()
    if args.json:
        _emit(summary)
        return OK
    _print_atlas(m, result, summary, paths)
    return OK


def _print_atlas(m: Any, result: Any, summary: dict[str, Any], paths: list[Path]) -> None:
    st = summary["settings"]
    print(f"{m.name}: {len(m.tasks)} tasks × {len(m.failures.joints)} joints, {summary['rows']:,} cells at level "
          f"{m.level} ({st['engine']}, {st['wall_s']:.1f} s" + (f", {st['resumed_chunks']} chunks resumed" if st["resumed_chunks"] else "")
          + ")")
    for j in m.failures.joints:
        iv = summary["safe_intervals"][str(j)]["deg"]
        said = ", ".join(f"{a:.0f}°" if a == b else f"{a:.0f}° … {b:.0f}°" for a, b in iv)
        print(f"  joint {j} locked: " + (f"every task stays feasible at {said}" if iv else "no lock angle keeps every task"))
    width = max(len(t) for t in summary["survival"])
    print("  tasks, the share of the failure grid each survives:")
    for t, f in summary["survival"].items():
        print(f"    {t:<{width}}  {100 * f:5.1f} %")
    print(f"  wrote: {', '.join(str(p) for p in paths)}")


if __name__ == "__main__":  # pragma: no cover
    main_exit()
