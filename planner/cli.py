"""The ``ftplan`` command line.

    ftplan plan FILE [-o DIR] [--json] [--no-plots]   whole pipeline: trajectory.csv, plan.json, plots
    ftplan sweep FILE [-o DIR] [--json]               the γ sweep (paper Figs 5–8) of the problem's goal
    ftplan workspace FILE [-o DIR] [--samples N]      healthy vs failed workspace (Figs 2–3)
    ftplan check FILE                                 validate only
    ftplan verify DIR --problem FILE                  re-verify a written plan

Exit codes: 0 success, 1 the task is infeasible (or a written plan fails verification; the reason
is printed), 2 bad input (``FILE: key.path: what is wrong (what was expected)``). No traceback
unless ``--debug``. Progress goes to stderr on a terminal and stays quiet when piped.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Sequence

OK, INFEASIBLE, BAD_INPUT = 0, 1, 2
CSV_NAME, JSON_NAME = "trajectory.csv", "plan.json"


class _Progress:
    """Stage messages on stderr, only when it is a terminal."""

    def __init__(self, quiet: bool = False) -> None:
        self.on = not quiet and sys.stderr.isatty()
        self.t0 = time.perf_counter()

    def __call__(self, msg: str) -> None:
        if self.on:
            print(f"[{time.perf_counter() - self.t0:6.2f} s] {msg} …", file=sys.stderr, flush=True)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="ftplan", description="Fault-tolerant motion planning for a robot arm with a locked joint.")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    p = sub.add_parser("plan", help="plan a problem file end to end")
    p.add_argument("file")
    p.add_argument("-o", "--out", help="output directory (default: ftplan-out/<problem name>)")
    p.add_argument("--json", action="store_true", help="print plan.json to stdout instead of the summary")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    s = sub.add_parser("sweep", help="the fault-tolerance angle sweep of the problem's goal (Figs 5–8)")
    s.add_argument("file")
    s.add_argument("-o", "--out")
    s.add_argument("--json", action="store_true")
    s.add_argument("--no-plots", action="store_true")
    w = sub.add_parser("workspace", help="healthy vs failed workspace and their volume ratio (Figs 2–3)")
    w.add_argument("file")
    w.add_argument("-o", "--out")
    w.add_argument("--samples", type=int, default=200_000)
    w.add_argument("--voxel-mm", type=float, default=100.0)
    w.add_argument("--json", action="store_true")
    w.add_argument("--no-plots", action="store_true")
    c = sub.add_parser("check", help="validate a problem file")
    c.add_argument("file")
    v = sub.add_parser("verify", help="re-verify a written plan against its problem")
    v.add_argument("dir")
    v.add_argument("--problem", required=True)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    from robot.errors import FtplanError

    try:
        return {"plan": _plan, "sweep": _sweep, "workspace": _workspace, "check": _check, "verify": _verify}[args.cmd](args)
    except FtplanError as exc:
        if args.debug:
            raise
        print(f"ftplan: error: {exc}", file=sys.stderr)
        return BAD_INPUT
    except BrokenPipeError:  # the reader went away (e.g. | head): not an error of ours
        sys.stderr.close()
        return OK
    except KeyboardInterrupt:
        print("ftplan: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: say so in one line unless debugging
        if args.debug:
            raise
        print(f"ftplan: internal error: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", file=sys.stderr)
        return 3


def _outdir(args: argparse.Namespace, name: str) -> Path:
    from robot.errors import InputError

    d = Path(args.out) if args.out else Path("ftplan-out") / _safe_name(name)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{d}: cannot create the output directory ({exc.strerror})") from None
    return d


def _safe_name(name: str) -> str:
    """A problem name as one directory name: no separators, no leading dots, no control characters."""
    import re

    return re.sub(r"[^\w.+-]+", "_", name).strip("._")[:100] or "problem"


def _check(args: argparse.Namespace) -> int:
    from .problem import load_problem

    p = load_problem(args.file)
    f = p.failure
    print(f"{args.file}: ok — {p.name}: {p.arm.name} arm, joint {f.joint} {f.mode}"
          + (f" at {math.degrees(f.angle):.4f}°" if f.angle is not None else f" at t = {f.time} s")
          + f", envelope γ ∈ [{math.degrees(p.envelope.gamma_range[0]):.4f}°, {math.degrees(p.envelope.gamma_range[1]):.4f}°]"
          + (", with geometry" if p.geometry is not None else ""))
    return OK


def _plan(args: argparse.Namespace) -> int:
    from .api import plan
    from .problem import load_problem

    prog = _Progress(args.json)
    worker = None if args.no_plots else _PlotWorker.start()  # it imports matplotlib while we plan
    try:
        prog("reading the problem")
        p = load_problem(args.file)
        out = _outdir(args, p.name)
        r = plan(p, progress=prog)
        d = r.to_dict()
        files = []
        if r.success and r.trajectory is not None:
            write_csv(out / CSV_NAME, r.trajectory)
            files.append(CSV_NAME)
            if not args.no_plots:
                prog("drawing the plots")
                files += _plan_plots(r, out, worker)
                worker = None
    finally:
        if worker is not None:
            worker.cancel()
    d["files"] = files
    (out / JSON_NAME).write_text(json.dumps(d, indent=1, allow_nan=False))
    files.insert(0, JSON_NAME)
    if args.json:
        print(json.dumps(d, indent=1, allow_nan=False))
    else:
        print(r.summary())
        print(f"  wrote   : {', '.join(str(out / f) for f in files)}")
    return OK if r.success else INFEASIBLE


#: A plot job: (file name, function of planner.plots, positional arguments, keyword arguments).
PlotJob = tuple[str, str, tuple[Any, ...], dict[str, Any]]


def _plan_plots(r: Any, out: Path, worker: "_PlotWorker | None" = None) -> list[str]:
    """joint_motion.png (Figs 11/14/17/20), tool_path.png (Figs 12–13, 18–19), gamma_sweep.png (Figs 5–6)."""
    from .api import sweep_problem

    p = r.problem
    events: dict[str, float] = {}
    t_line = r.segments["line"][0]
    if r.stop is not None:
        events[f"joint {p.joint} seizes"] = float(r.stop.t_fail)
        events["line starts"] = t_line
    verb = "locked at" if p.failure.mode == "locked" else "seizes at"
    head = f"{p.name}: joint {p.joint} {verb} {math.degrees(r.locked_angle):.4f}°, γ = {math.degrees(r.gamma):.4f}°"
    win = r.grasp.winner  # the sweep of the chosen grasp: at its slide and tilt, before its γ turn
    base = p.envelope.base(p.goal.pose, win.slide, win.tilt)
    moved = [f"slide {win.slide * 1e3:.1f} mm"] if win.slide else []
    moved += [f"tilt {math.degrees(math.hypot(*win.tilt)):.2f}°"] if any(win.tilt) else []
    target = f"{p.name}'s goal" + (f" ({', '.join(moved)})" if moved else "")
    jobs: list[PlotJob] = [
        ("tool_path.png", "plot_tool_path", (r.trajectory, p.arm, r.motion.line),
         {"title": f"Tool path — {head}", "events": events, "line_start": t_line if t_line > 0 else None}),
        ("joint_motion.png", "plot_joint_motion", (r.trajectory, p.arm),
         {"title": f"Joint motion — {head}", "events": events, "locked_joint": p.joint}),
        ("gamma_sweep.png", "plot_locked_joint", (sweep_problem(p, T=base, theta=r.locked_angle, **_zoom(p)),),
         {"highlight": r.branch, "target": target}),
    ]
    _draw(jobs, out, worker, theirs=2)  # the early worker (matplotlib imported meanwhile) takes the first two
    return [name for name, *_ in jobs]


def _job(fn: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    """``draw(path)`` for one plot function of :mod:`planner.plots`."""
    from . import plots

    return lambda path: getattr(plots, fn)(*args, path=path, **kwargs)


class _PlotWorker:
    """A forked process that imports matplotlib and :mod:`planner.plots` while the parent plans,
    then draws the jobs the parent sends it (pickled through a pipe). POSIX with two or more cores
    only; :meth:`start` returns None otherwise. It never prints; its exit code says whether every
    job was drawn."""

    def __init__(self, pid: int, fd: int) -> None:
        self.pid, self.fd = pid, fd

    @classmethod
    def start(cls) -> "_PlotWorker | None":
        import os

        if not hasattr(os, "fork") or len(os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else ()) < 2:
            return None
        r, w = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            os.close(w)
            code = 1
            try:
                import pickle

                import matplotlib.backends.backend_agg  # noqa: F401
                import matplotlib.figure  # noqa: F401

                from . import plots  # noqa: F401

                with os.fdopen(r, "rb") as fh:
                    data = fh.read()
                if data:
                    for path, fn, a, kw in pickle.loads(data):
                        _job(fn, a, kw)(Path(path))
                    code = 0
            except BaseException:  # the parent redraws whatever failed; it reports the error
                code = 1
            finally:
                os._exit(code)
        os.close(r)
        return cls(pid, w)

    def send(self, jobs: list[Any]) -> None:
        import os
        import pickle

        data = pickle.dumps(jobs, protocol=pickle.HIGHEST_PROTOCOL)
        try:
            with os.fdopen(self.fd, "wb") as fh:
                fh.write(data)
        except BrokenPipeError:
            pass
        self.fd = -1

    def wait(self) -> bool:
        import os

        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1
        _, status = os.waitpid(self.pid, 0)
        return status == 0

    def cancel(self) -> None:
        """Nothing to draw: closing the pipe unblocks the worker, which exits."""
        self.wait()


def _zoom(p: Any) -> dict[str, float]:
    """The sweep's zoom window: the envelope's γ range when it is narrower than a full turn."""
    lo, hi = p.envelope.gamma_range
    return {"gamma_max": max(abs(lo), abs(hi))} if hi - lo < 2 * math.pi - 1e-9 else {}


def _draw(jobs: "list[PlotJob]", out: Path, worker: "_PlotWorker | None" = None, theirs: int | None = None) -> None:
    """Draw the plot jobs into ``out``. Rendering is CPU-bound matplotlib work: a :class:`_PlotWorker`
    (the one given, else one forked now if there are two jobs or more) draws the first ``theirs``
    (default: all but the last) while this process draws the rest; a worker that fails has its
    share redrawn here, so any error surfaces normally."""
    if worker is None and len(jobs) > 1:
        worker = _PlotWorker.start()
    k = 0 if worker is None else (len(jobs) - 1 if theirs is None else theirs)
    if worker is not None:
        worker.send([(str(out / name), fn, a, kw) for name, fn, a, kw in jobs[:k]])
    for name, fn, a, kw in jobs[k:]:
        _job(fn, a, kw)(out / name)
    if worker is not None and not worker.wait():
        for name, fn, a, kw in jobs[:k]:
            _job(fn, a, kw)(out / name)


def _sweep(args: argparse.Namespace) -> int:
    from .api import sweep_problem
    from .problem import load_problem

    p = load_problem(args.file)
    sw = sweep_problem(p, **_zoom(p))
    rep = {"problem": p.name, **sw.to_dict(p.envelope.gamma_range)}
    out = _outdir(args, p.name)
    (out / "sweep.json").write_text(json.dumps(rep, indent=1))
    files = [str(out / "sweep.json")]
    if not args.no_plots:
        _draw([("sweep_locked_joint.png", "plot_locked_joint", (sw,), {"target": p.name}),
               ("sweep_all_joints.png", "plot_all_joints", (sw,), {"target": p.name})], out)
        files += [str(out / "sweep_locked_joint.png"), str(out / "sweep_all_joints.png")]
    if args.json:
        print(json.dumps(rep, indent=1))
        return OK
    print(f"{p.name}: joint {p.joint} locked at {rep['locked_angle_deg']:.4f}°, γ about the tool {sw.axis}-axis")
    for b, rng in rep["compensation_range_deg"].items():
        w = rep["compensation_range_within_deg"][b]
        print(f"  {b}: joint {p.joint} spans " + ("nothing" if rng is None else f"{rng[0]:.2f}° … {rng[1]:.2f}°")
              + " over ±180°; " + ("nothing" if w is None else f"{w[0]:.2f}° … {w[1]:.2f}°") + f" within ±{rep['gamma_max_deg']:.0f}°")
    print(f"  {len(rep['roots'])} exact root(s):")
    for x in rep["roots"]:
        print(f"    γ = {x['gamma_deg']:9.4f}° on {x['branch']}" + ("" if x["within_limits"] else " (outside joint limits)")
              + (" — in the envelope" if x["in_envelope"] else ""))
    if files:
        print(f"  wrote: {', '.join(files)}")
    return OK


def _workspace(args: argparse.Namespace) -> int:
    from robot.errors import InputError

    from .api import workspace_problem
    from .problem import load_problem

    p = load_problem(args.file)
    if args.samples < 1000:
        raise InputError(f"--samples: expected at least 1000 samples, got {args.samples}")
    if not args.voxel_mm > 0:
        raise InputError(f"--voxel-mm: expected a positive voxel edge, got {args.voxel_mm}")
    prog = _Progress(args.json)
    prog(f"sampling {args.samples} configurations twice")
    w = workspace_problem(p, n=args.samples, voxel=args.voxel_mm * 1e-3)
    rep = {"problem": p.name, **w.to_dict()}
    out = _outdir(args, p.name)
    (out / "workspace.json").write_text(json.dumps(rep, indent=1))
    files = [str(out / "workspace.json")]
    if not args.no_plots:
        from . import plots

        plots.plot_workspace(w.healthy, w.failed, out / "workspace.png",
                             title=f"{p.name}: healthy arm vs joint {p.joint} locked at {math.degrees(w.failed.locked_angle):.2f}°")
        files.append(str(out / "workspace.png"))
    if args.json:
        print(json.dumps(rep, indent=1))
        return OK
    print(f"{p.name}: healthy workspace {w.healthy.volume:.3f} m³, joint {p.joint} locked {w.failed.volume:.3f} m³ "
          f"({w.ratio * 100:.1f}% of it; {len(w.healthy.points)} samples, {w.healthy.voxel * 1e3:.0f} mm voxels)")
    if files:
        print(f"  wrote: {', '.join(files)}")
    return OK


# ------------------------------------------------------------------------------------ files
CSV_COLUMNS = (["t_s"] + [f"q{i}_rad" for i in range(1, 7)] + [f"qd{i}_rad_s" for i in range(1, 7)]
               + [f"qdd{i}_rad_s2" for i in range(1, 7)] + [f"qddd{i}_rad_s3" for i in range(1, 7)])


def write_csv(path: Path, traj: Any) -> None:
    """t and q, qd, qdd, qddd per joint, one row per sample, full precision (%.17g round-trips)."""
    import numpy as np

    data = np.column_stack([traj.t, traj.q, traj.qd, traj.qdd, traj.qddd])
    np.savetxt(path, data, delimiter=",", header=",".join(CSV_COLUMNS), comments="", fmt="%.17g")


def read_csv(path: Path) -> Any:
    """A :class:`planner.trajectory.JointTrajectory` from :func:`write_csv`'s file."""
    import numpy as np

    from robot.errors import InputError

    from .trajectory import JointTrajectory

    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().strip().split(",")
        if header != CSV_COLUMNS:
            raise InputError(f"{path}: header: not an ftplan trajectory (expected the columns {','.join(CSV_COLUMNS[:3])},…)")
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an empty body: numpy warns, we say it below
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file (expected the plan's {CSV_NAME})") from None
    except InputError:
        raise
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: malformed numbers ({exc})") from None
    if data.shape[0] < 2 or data.shape[1] != len(CSV_COLUMNS):
        raise InputError(f"{path}: expected at least 2 rows of {len(CSV_COLUMNS)} columns, got {data.shape[0]} x {data.shape[1]}")
    return JointTrajectory(data[:, 0], data[:, 1:7], data[:, 7:13], data[:, 13:19], data[:, 19:25])


def _verify(args: argparse.Namespace) -> int:
    import numpy as np

    from robot.errors import InputError

    from .problem import load_problem
    from .verify import VerifyTolerances, verify, verify_joined

    p = load_problem(args.problem)
    d = Path(args.dir)
    where = d / JSON_NAME
    try:
        plan = json.loads(where.read_text())
    except FileNotFoundError:
        raise InputError(f"{where}: no such file (expected a directory written by 'ftplan plan')") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: not JSON ({exc})") from None
    if not isinstance(plan, dict):
        raise InputError(f"{where}: expected a JSON object written by 'ftplan plan', got {type(plan).__name__}")
    if not plan.get("success"):
        print(f"{d}: the plan is infeasible ({plan.get('reason')}); nothing to verify")
        return INFEASIBLE
    traj = read_csv(d / CSV_NAME)
    try:
        ch, seg = plan["choice"], plan["segments"]
        gamma, slide = float(ch["gamma_rad"]), float(ch["slide_m"])
        tilt = (float(ch["tilt_rad"][0]), float(ch["tilt_rad"][1]))
        t_line = float(seg["line"][0])
        t_fail = float(seg["stop"][0]) if "stop" in seg else None
        gamma_top = float(plan["gamma_rad"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InputError(f"{where}: choice/segments/gamma_rad: missing or malformed ({type(exc).__name__}: {exc})") from None
    numbers = (gamma, slide, *tilt, t_line, gamma_top) + (() if t_fail is None else (t_fail,))
    if not all(math.isfinite(x) for x in numbers):
        raise InputError(f"{where}: choice/segments: a non-finite number (expected finite γ, slide, tilt and times)")
    env = p.envelope
    fails = []
    lo, hi = env.gamma_range
    if not lo <= gamma <= hi or not env.slide_range[0] <= slide <= env.slide_range[1] or math.hypot(*tilt) > env.tilt * (1 + 1e-9):
        fails.append("the recorded grasp lies outside the problem's envelope")
    if gamma_top != gamma:
        fails.append(f"plan.json says γ = {math.degrees(gamma_top):.6f}° but its choice is γ = {math.degrees(gamma):.6f}°")
    if traj.t[0] != 0.0:
        fails.append(f"the trajectory starts at t = {traj.t[0]:.6g} s, not 0")
    if p.failure.during_motion != (t_fail is not None):
        fails.append("the plan is for " + ("a joint already locked" if t_fail is None else "a failure during motion")
                     + ", the problem for " + ("a failure during motion" if p.failure.during_motion else "a joint already locked"))
        return _verdict(d, args.problem, fails, None, traj)
    goal = env.pose(p.goal.pose, gamma, slide, tilt)  # re-derived from the problem, not read from the plan
    k = int(np.argmax(traj.t >= t_line - 1e-12))
    line = (p.arm.fk(traj.q[k])[:3, 3], goal[:3, 3])
    tol = VerifyTolerances(path_deviation=p.planner.path_deviation)
    if t_fail is not None:
        fails += _check_nominal(p, traj, t_fail)
        angle = float(traj.q[-1, p.joint - 1])
        if p.failure.mode == "at_angle" and angle != p.failure.angle:
            fails.append(f"joint {p.joint} ends at {math.degrees(angle):.6f}°, not the seizure angle")
        v = verify_joined(p.arm, traj, joint=p.joint, angle=angle, t_fail=t_fail, t_line=t_line, goal_pose=goal, line=line, tol=tol)
    else:
        from dataclasses import replace

        traj = replace(traj, locked_joint=p.joint, locked_angle=p.failure.angle)
        v = verify(p.arm, traj, start_pose=p.arm.fk(p.start_q), goal_pose=goal, line=line, tol=tol,
                   at_rest=True if p.start_qd is None or not np.any(p.start_qd) else "end")
    if p.geometry is not None:
        scene = p.geometry.scene()
        step = max(1, len(traj.t) // 200)
        idx = np.flatnonzero(traj.t >= t_line - 1e-12)[::step]
        dmin = min(float(scene.clearance(p.arm.fk(traj.q[i])).distance) for i in idx)
        if not dmin >= env.min_clearance:
            fails.append(f"clearance {dmin * 1e3:.2f} mm < min_clearance {env.min_clearance * 1e3:.2f} mm along the line")
    fails += list(v.failures)
    return _verdict(d, args.problem, fails, v, traj)


def _check_nominal(p: Any, traj: Any, t_fail: float) -> list[str]:
    """The samples before the failure against the problem's own nominal motion (Ruckig from the
    start at rest to the nominal end, as the problem defines it) and its seizure time or angle."""
    import numpy as np

    from .failure import nominal_motion

    f = p.failure
    nom = nominal_motion(p.arm, p.start_q, p.nominal_q)
    out = []
    if f.mode == "at_time" and abs(t_fail - float(f.time)) > 1e-9:
        out.append(f"the joint seizes at t = {t_fail:.6f} s in the plan, at {f.time:.6f} s in the problem")
    if f.mode == "at_angle":
        t_ref = nom.get_first_time_at_position(p.joint - 1, float(f.angle))
        if t_ref is None or abs(t_fail - float(t_ref)) > 1e-9:
            out.append(f"the joint seizes at t = {t_fail:.6f} s in the plan; the problem's nominal motion reaches the angle "
                       + ("never" if t_ref is None else f"at {float(t_ref):.6f} s"))
    before = traj.t < t_fail
    if before.any():
        q_ref = np.array([nom.at_time(float(t))[0] for t in traj.t[before]])
        miss = float(np.abs(q_ref - traj.q[before]).max())
        if miss > 1e-9:
            out.append(f"the samples before the failure leave the problem's nominal motion by {miss:.3g} rad")
    return out


def _verdict(d: Path, problem: str, fails: list[str], v: Any, traj: Any) -> int:
    if fails or v is None:
        print(f"{d}: FAILED verification against {problem}:")
        for f in fails:
            print(f"  - {f}")
        return INFEASIBLE
    fig = v.figures
    dev = fig.get("path_deviation", fig.get("line_path_deviation", float("nan")))
    print(f"{d}: verified against {problem}: {len(traj.t)} samples, {traj.t[-1]:.3f} s, limits hold, "
          f"locked joint exact, tool within {dev * 1e6:.2g} µm of the line, goal reached")
    return OK


def main_exit() -> None:
    """The console script: :func:`main` as the process exit code. Every file is written and closed
    by then, so the interpreter's teardown (a third of a second of module finalizers: numba, llvmlite,
    casadi) is skipped once stdout and stderr are flushed."""
    import os

    code = main()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, ValueError):
        pass
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    main_exit()
