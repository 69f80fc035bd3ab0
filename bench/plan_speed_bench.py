"""Grasp-stage and whole-plan speed with a scene, against a reference revision in the same run.

What it measures (ftplan issue 21, items 1 and 2), once for this tree and once for ``--reference``
(a git revision, default ``main``: exported with ``git archive`` into a temporary directory and
measured there by this same script in a subprocess, on the same machine in the same run):

1. ``choose_grasp`` on the paper arm, goal FK([5, 60, 65, 10, -120, 90]°), each joint j locked at
   the start q0 = [0, 30, 30, 10, -80, 30]°'s angle, envelope axis x, γ ±45°, slide ±50 mm, tilt 5°,
   q_ref = q0, one :class:`planner.SolverCache` shared (warm: each case solved once before timing):
   the median over the cases with a grasp of each case's median of 9 calls (target ≤ 50 ms). Then
   the same envelope with the capture scene (``problems/capture_lock2.toml``'s gripper, fixture and
   panels; joint 2 at 41°, min clearance 10 mm; the median of 9 calls, target ≤ 100 ms). Each
   no-scene winner is checked against a dense grid of the envelope (11 slides × 25 tilts, every
   exact root at each: the winner's objective must be no worse, 1e-9).
2. ``plan`` on the issue's 30-task trial with the scene of ``bench/clearance_bench.py`` (link
   capsules, a gripper, four obstacles; paths line, approach, free), one cache shared, after one
   warm-up pass: median (target ≤ 300 ms) and worst (≤ 1 s) over the tasks with a grasp; the
   shipped ``panel_collision`` (≤ 300 ms), ``capture_lock2`` (≤ 1 s) and ``mesh_grasp`` (3× faster
   than the reference), warm, cache shared, median of 7.
3. Every plan of the trial and of every shipped problem compared with the reference's: the same
   outcome, strategy, branch and γ (1e-9 rad), the duration equal or shorter (1e-9 s).

The machine is shared: wall times are noisy; both sides run in the same invocation.

Measured on the branch graspspeed against c749427 (2 shared cores, load ~1-1.5), reference -> now:
choose_grasp 70 -> 70 ms without a scene, 405 -> 429 ms with the capture scene (both NLP-solve
bound: unchanged, targets 50 and 100 ms not met); the trial with a scene 1330 -> 132 ms median and
1617 -> 385 ms worst (targets met); panel_collision 1347 -> 464 ms, capture_lock2 2916 -> 1010 ms,
mesh_grasp 319 -> 210 ms (targets 300 ms, 1 s and 3x not met); 4 of 4 winners no worse than the
grid; 49 of 49 plans the same.

Measured on the branch validfast against c2fb894 (load ~1): the validity check and the clearance
compiled (:mod:`robot.collision.valid_kernel`, the exact path's numbers): panel_collision 482 ->
283 ms, capture_lock2 1246 -> 865 ms (targets 300 ms and 1 s met), mesh_grasp 175 -> 170 ms, the
trial with a scene 143 -> 87 ms median and 433 -> 230 ms worst; choose_grasp unchanged (not this
branch's); 49 of 49 plans the same. panel_collision's OMPL validity checks: ~30 µs each before; now
a median ~3.5 µs where no pair bound is within the margin (64 % of them), ~12 µs with one pair to
measure.

Measured on main against c749427 (the revision issue 21 was filed at), after the pruned grasp
surrogate, the lean grasp verdict (``ClearanceScene.distance``) and the batched swept clearance,
in three runs (load 0.9-1.8; the machine's speed wanders by 1.5x within minutes): choose_grasp
86-124 -> 33-57 ms without a scene, 659-992 -> 70-139 ms with the capture scene (100 ms met in
one of three runs, 104 ms in the median-of-9 one); the trial 91-115 ms median, 238-296 ms worst;
panel_collision 248-276 ms, capture_lock2 618-855 ms, mesh_grasp 106-170 ms (2.3-4.6x faster than
the reference in the same run, 4.6x in the median-of-7 run; 113 ms the median of 15 warm plans on
a quiet machine); 4 of 4 winners no worse than the grid; 49 of 49 plans the same.

Run from the repository root::

    python bench/plan_speed_bench.py [--reference REV] [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve()
Q0 = [0, 30, 30, 10, -80, 30]
QF = [5, 60, 65, 10, -120, 90]
TIMED = ("panel_collision", "capture_lock2", "mesh_grasp")
#: Timed calls of each choose_grasp case (their median): tens of ms each, where one slow call of
#: three on this shared machine moved the median by half.
GRASP_REPEATS = 9
#: Timed plans of each shipped problem in TIMED (their median), for the same reason.
SHIPPED_REPEATS = 7


def _median_ms(f: Any, repeats: int) -> float:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        out.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(out)


def _outcome(r: Any) -> dict[str, Any]:
    c = r.candidate
    return {"success": bool(r.success), "stage": str(r.stage.value),
            "strategy": None if r.path is None else str(r.path.strategy),
            "gamma": None if c is None else float(c.gamma), "branch": None if c is None else str(c.branch),
            "duration": None if r.trajectory is None else float(r.trajectory.duration)}


def _grid_best(arm: Any, T0: Any, joint: int, theta: float, env: Any, q_ref: Any) -> float:
    """The lowest objective over every exact root on a dense (slide, tilt) grid of ``env`` (no scene)."""
    import numpy as np

    from planner.problem.envelope import GraspWeights
    from robot.model.spatial import angle_diff

    w, locked, best = GraspWeights(), arm.lock(joint, theta), math.inf
    tilts = [(0.0, 0.0)] + [(r * math.cos(a), r * math.sin(a)) for r in np.linspace(env.tilt / 3, env.tilt, 3)
                            for a in np.linspace(0, 2 * math.pi, 8, endpoint=False)]
    for s in np.linspace(*env.slide_range, 11):
        for t in tilts:
            for r in locked.solve_gamma(env.base(T0, float(s), t), env.axis, gamma_range=env.gamma_range).roots:
                if r.within_limits:
                    near = r.q + angle_diff(q_ref, r.q)
                    f = (w.gamma * r.gamma**2 + w.slide * s**2 + w.tilt * (t[0]**2 + t[1]**2)
                         - w.manipulability * float(arm.manipulability(r.q, locked_joint=joint))
                         + w.motion * float(np.sum((r.q - near) ** 2)))
                    best = min(best, f)
    return best


def grasp_figures(repeats: int) -> dict[str, Any]:
    import numpy as np

    from planner import SolverCache, load_problem
    from planner.problem.envelope import Envelope
    from planner.stages.grasp import choose_grasp, grasp_geometry
    from planner.stages.scenes import build_scenes
    from robot import Arm

    arm, cache = Arm.paper(), SolverCache()
    q0, T0 = np.deg2rad(Q0), Arm.paper().fk(np.deg2rad(QF))
    env = Envelope(gamma_range=(-math.pi / 4, math.pi / 4), slide_range=(-0.05, 0.05), tilt=math.radians(5))
    plain, checks = [], []
    for j in range(1, 7):
        def call(j: int = j) -> Any:
            return choose_grasp(arm, T0, j, float(q0[j - 1]), envelope=env, q_ref=q0, solvers=cache)
        r = call()
        if not r.success:
            continue
        plain.append(_median_ms(call, repeats))
        grid = _grid_best(arm, T0, j, float(q0[j - 1]), env, q0)
        checks.append({"joint": j, "objective": r.winner.objective, "grid": grid, "gamma": r.winner.gamma})
    p = load_problem("problems/capture_lock2.toml")  # of the measured tree (the working directory)
    geo = grasp_geometry(build_scenes(p).world)
    scene_env = Envelope(gamma_range=p.envelope.gamma_range, slide_range=(-0.05, 0.05), tilt=math.radians(5))

    def capture() -> Any:
        return choose_grasp(p.arm, p.goal.pose, 2, math.radians(41), envelope=scene_env, geometry=geo,
                            min_clearance=p.clearance.min_clearance, q_ref=p.start_q, solvers=cache)
    w = capture().winner
    return {"plain_ms": plain, "scene_ms": _median_ms(capture, repeats), "checks": checks,
            "scene_winner": None if w is None else [w.gamma, w.slide, *w.tilt]}


def trial_figures(quick: bool) -> dict[str, Any]:
    from planner import SolverCache, plan, problem_from_dict  # first: the measured tree's (PYTHONPATH)

    sys.path.insert(0, str(HERE.parent))
    from clearance_bench import task  # type: ignore[import-not-found]

    cache = SolverCache()
    shifts = (10, 20) if quick else (-20, -10, 0, 10, 20)
    tasks = [(j, dq) for j in range(1, 7) for dq in shifts]
    paths = ["line", "approach", "free"]
    for j, dq in tasks:  # warm: the solvers built, the numba kernels loaded
        plan(problem_from_dict(task(j, dq, paths, True)), solvers=cache)
    times, plans = [], []
    for j, dq in tasks:
        p = problem_from_dict(task(j, dq, paths, True))
        t0 = time.perf_counter()
        r = plan(p, solvers=cache)
        dt = (time.perf_counter() - t0) * 1e3
        if r.stage.value != "grasp":
            times.append(dt)
        plans.append({"task": f"joint {j} {dq:+d}°", **_outcome(r)})
    return {"ms": times, "plans": plans}


def shipped_figures(root: Path, repeats: int) -> dict[str, Any]:
    from planner import ProblemError, SolverCache, load_problem, plan

    cache, out, plans = SolverCache(), {}, []
    for f in sorted((root / "problems").glob("*.toml")):
        try:
            p = load_problem(f)
        except ProblemError:  # a mission file (mission_demo.toml), not a problem
            continue
        r = plan(p, solvers=cache)
        plans.append({"task": f.stem, **_outcome(r)})
        if f.stem in TIMED:
            out[f.stem] = _median_ms(lambda f=f: plan(load_problem(f), solvers=cache), repeats)
    return {"ms": out, "plans": plans}


def measure(root: Path, quick: bool) -> dict[str, Any]:
    os.chdir(root)
    return {"grasp": grasp_figures(GRASP_REPEATS), "trial": trial_figures(quick), "shipped": shipped_figures(root, SHIPPED_REPEATS)}


def _run(root: Path, quick: bool) -> dict[str, Any]:
    env = dict(os.environ, PYTHONPATH=str(root))
    with tempfile.NamedTemporaryFile(suffix=".json") as fh:
        cmd = [sys.executable, str(HERE), "--measure", str(root), "--out", fh.name] + (["--quick"] if quick else [])
        subprocess.run(cmd, check=True, env=env, cwd=root)
        return json.loads(Path(fh.name).read_text())


def _same(a: dict[str, Any], b: dict[str, Any]) -> str:
    """"" when plan ``b`` (now) is the same as ``a`` (reference), else what differs."""
    for k in ("success", "stage", "strategy", "branch"):
        if a[k] != b[k]:
            return f"{k} {a[k]} -> {b[k]}"
    if a["gamma"] is not None and abs(a["gamma"] - b["gamma"]) > 1e-9:
        return f"γ {a['gamma']!r} -> {b['gamma']!r}"
    if a["duration"] is not None and b["duration"] > a["duration"] + 1e-9:
        return f"duration {a['duration']!r} -> {b['duration']!r} (longer)"
    return ""


def report(ref: dict[str, Any], now: dict[str, Any]) -> None:
    med = statistics.median
    rows = [("choose_grasp, no scene, median ms", med(ref["grasp"]["plain_ms"]), med(now["grasp"]["plain_ms"]), 50.0),
            ("choose_grasp, capture scene, ms", ref["grasp"]["scene_ms"], now["grasp"]["scene_ms"], 100.0),
            ("plan, 30-task trial with scene, median ms", med(ref["trial"]["ms"]), med(now["trial"]["ms"]), 300.0),
            ("plan, 30-task trial with scene, worst ms", max(ref["trial"]["ms"]), max(now["trial"]["ms"]), 1000.0)]
    targets = {"panel_collision": 300.0, "capture_lock2": 1000.0}
    for name in TIMED:
        a, b = ref["shipped"]["ms"][name], now["shipped"]["ms"][name]
        rows.append((f"plan {name}, warm, median ms", a, b, targets.get(name, a / 3)))
    print(f"{'figure':45} {'reference':>10} {'now':>10} {'speed-up':>9} {'target':>9}  met")
    for what, a, b, goal in rows:
        print(f"{what:45} {a:10.1f} {b:10.1f} {a / b:8.2f}× {goal:9.1f}  {'yes' if b <= goal else 'NO'}")
    worse = [c for c in now["grasp"]["checks"] if c["objective"] > c["grid"] + 1e-9]
    print(f"\nchoose_grasp against the dense grid: {len(now['grasp']['checks']) - len(worse)} of "
          f"{len(now['grasp']['checks'])} winners no worse" + "".join(f"; joint {c['joint']} worse by {c['objective'] - c['grid']:.3g}"
                                                              for c in worse))
    diffs = []
    for part in ("trial", "shipped"):
        for a, b in zip(ref[part]["plans"], now[part]["plans"], strict=True):
            why = _same(a, b)
            if why:
                diffs.append(f"{a['task']}: {why}")
    n = len(ref["trial"]["plans"]) + len(ref["shipped"]["plans"])
    print(f"plans the same as the reference's (outcome, strategy, branch, γ to 1e-9, duration no longer): "
          f"{n - len(diffs)} of {n}" + "".join(f"\n  DIFFERENT {d}" for d in diffs))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", default="main", help="the git revision to compare with (default main)")
    ap.add_argument("--quick", action="store_true", help="the trial's tasks shifted by +10° and +20° only")
    ap.add_argument("--measure", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure:
        Path(args.out).write_text(json.dumps(measure(Path(args.measure), args.quick)))
        return
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} (shared: wall times are noisy)")
    root = HERE.parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(root), "archive", args.reference], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", args.reference], check=True,
                             capture_output=True, text=True).stdout.strip()
        print(f"reference: {args.reference} ({rev}), measured first; then this tree")
        ref = _run(Path(tmp), args.quick)
    now = _run(root, args.quick)
    report(ref, now)


if __name__ == "__main__":
    main()
