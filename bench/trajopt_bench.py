"""Benchmark of the trajectory-optimization mode against the continuation line it starts from.

On the paper's arm (``Arm.paper()``), every case is a locked-arm straight line
``planner.line.cartesian_line(arm, joint, q_start, T_goal, n=100)`` (the continuation), handed to
``planner.trajopt.optimize_line(arm, joint, path, axis="x", tilt=..., weights=TrajOptWeights())``
for each tilt tolerance in ``TILTS_DEG``. The cases are those of ``bench/timing_bench.py`` (its
helpers are imported, not copied):

- paper case 1: joint 2 locked at 60°, q0 = [0, 60, 30, 10, -80, 30]° to FK([5, 60, 65, 10, -120, 90]°);
- paper case 2: joint 2 seizes at 52.0547° on the way [0, 30, 30, 10, -80, 30]° -> qf, the healthy
  joints stop, the grasp is chosen with |γ| <= 10°, and the line runs from the stopped configuration
  to the chosen grasp pose;
- seeded random feasible lines over all six locked joints (``timing_bench.random_cases``: q0 uniform
  inside the limits, the goal FK(q0 + d) with |d_i| in [0.15, 0.5] rad on the free joints; samples
  whose line fails are redrawn).

Per case and tilt: the objective of the continuation and of the returned line (both as reported by
``TrajOptResult``), their ratio, the status, the "never worse" check (returned objective <=
continuation objective + 1e-12 relative; also re-computed here with ``planner.trajopt.objective``
and compared with the reported figures), the attitude deviation before / after [deg] (``CartesianPath
.attitude_deviation``: max |γ_i| for the continuation, the max rotation off the slerp for the
optimized line, tilt included), the NLP solve and build time [ms], and the jerk-limited duration of
``planner.timing.time_parameterize(q, v_max, a_max, j_max, locked_joint=joint)`` for the continuation
and for the returned joints. Each returned line's timed trajectory is verified independently with
``planner.verify.verify`` (the call of ``planner.motion.plan_line``: start pose, the original goal
pose, the straight line, at rest). A returned line that *is* the continuation (not improved) reuses
the continuation's timing and verification.

Violations (exit code 1, final line "FAIL: ..."): a returned objective worse than the continuation's,
reported and re-computed objectives that disagree, an invalid returned line (``success`` False), a
not-improved result whose path is not the continuation, an exception, a timing or verification
failure of a returned line, a paper case that could not be built. Otherwise the final line is "ok".

Run from the repository root::

    python bench/trajopt_bench.py [--quick] [--seed N]

``--quick``: the paper cases and 10 random lines (spread over the six locked joints), tilt 2° only.
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import math
import os
import platform
import sys
import time
import traceback
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench/: timing_bench's case generators
import timing_bench as tb

from planner.paths.line import CartesianPath, cartesian_line
from planner.paths.trajopt import TrajOptResult, TrajOptWeights, objective, optimize_line
from planner.timing import TimingResult, time_parameterize
from planner.verify.acceptance import Verification, verify
from robot import Arm

N_POINTS = tb.N_POINTS  # interior waypoints of every line (paper eq. 19)
AXIS = "x"
TILTS_DEG = (0.0, 1.0, 2.0)
QUICK_TILTS_DEG = (2.0,)
WEIGHTS = TrajOptWeights()
#: "Never worse": returned objective <= continuation objective + NEVER_WORSE_REL * |continuation objective|.
NEVER_WORSE_REL = 1e-12
#: Reported vs re-computed objective must agree to this (relative, plus the same absolute).
RECOMPUTE_REL = 1e-9
STATUSES = ("optimized", "not_improved", "nlp_failed", "polish_failed", "check_failed")
#: optimize_line calls per paper case and tilt (solve time: the median).
PAPER_REPEATS = 3


@dataclass(frozen=True)
class Config:
    per_joint: int  # random lines drawn per locked joint
    n_random: int  # random lines kept (round-robin over the joints)
    tilts_deg: tuple[float, ...]


FULL = Config(per_joint=10, n_random=60, tilts_deg=TILTS_DEG)
QUICK = Config(per_joint=2, n_random=10, tilts_deg=QUICK_TILTS_DEG)


@dataclass
class Line:
    """One case: the continuation line, its timing and verification."""

    name: str
    joint: int
    q0: np.ndarray
    T_goal: np.ndarray
    path: CartesianPath | None = None
    timing: TimingResult | None = None
    ver: Verification | None = None


@dataclass
class Run:
    """One optimize_line call (case x tilt) and what was measured on it."""

    case: Line
    tilt_deg: float
    result: TrajOptResult | None = None
    solve_ms: list[float] = field(default_factory=list)
    build_ms: float = 0.0
    timing: TimingResult | None = None
    ver: Verification | None = None
    obj_recomputed: float = math.nan
    obj_c_recomputed: float = math.nan
    violations: list[str] = field(default_factory=list)

    # ---- derived figures
    @property
    def j_cont(self) -> float:
        return self.result.objective_continuation if self.result is not None else math.nan

    @property
    def j_opt(self) -> float:
        return self.result.objective if self.result is not None else math.nan

    @property
    def j_ratio(self) -> float:
        c, o = self.j_cont, self.j_opt
        if c == 0.0:
            return 1.0 if o == 0.0 else math.inf
        return o / c

    @property
    def status(self) -> str:
        return self.result.status if self.result is not None else "error"

    @property
    def att_before(self) -> float:
        return math.degrees(self.case.path.attitude_deviation)

    @property
    def att_after(self) -> float:
        return math.degrees(self.result.path.attitude_deviation) if self.result is not None else math.nan

    @property
    def dur_cont(self) -> float:
        t = self.case.timing
        return t.duration if t is not None and t.success else math.nan

    @property
    def dur_opt(self) -> float:
        t = self.timing
        return t.duration if t is not None and t.success else math.nan

    @property
    def verified(self) -> bool:
        return self.ver is not None and self.ver.ok


# ------------------------------------------------------------------------------------ helpers
def version(pkg: str) -> str:
    try:
        return md.version(pkg)
    except md.PackageNotFoundError:
        return "absent"


def time_and_verify(arm: Arm, joint: int, path: CartesianPath, T_goal: np.ndarray) -> tuple[TimingResult, Verification | None]:
    """Jerk-limited timing of ``path.q`` and the independent verification, as ``planner.motion.plan_line`` does it."""
    tm = time_parameterize(path.q, arm.v_max, arm.a_max, arm.j_max, locked_joint=joint)
    if not tm.success or tm.trajectory is None:
        return tm, None
    traj = replace(tm.trajectory, pose=arm.fk(tm.trajectory.q))
    ver = verify(arm, traj, start_pose=arm.fk(path.q[0]), goal_pose=np.asarray(T_goal, float),
                 line=(path.line[0, :3, 3], path.line[-1, :3, 3]), at_rest=True)
    return tm, ver


def round_robin(cases: Sequence[Any], n: int) -> list[Any]:
    """Up to ``n`` cases taken in turn from each locked joint (so a short list still spans the joints)."""
    by_joint: dict[int, list[Any]] = {}
    for c in cases:
        by_joint.setdefault(c.joint, []).append(c)
    out: list[Any] = []
    k = 0
    while len(out) < n and any(k < len(v) for v in by_joint.values()):
        out += [v[k] for _, v in sorted(by_joint.items()) if k < len(v)]
        k += 1
    return out[:n]


def pct(x: Sequence[float], q: float) -> float:
    a = np.asarray([v for v in x if np.isfinite(v)], float)
    return float(np.percentile(a, q)) if a.size else math.nan


def three(x: Sequence[float], fmt: str, worst: str = "max") -> str:
    """'median / p90 / worst' of ``x`` (finite values)."""
    a = [v for v in x if np.isfinite(v)]
    if not a:
        return "-"
    w = max(a) if worst == "max" else min(a)
    return f"{pct(a, 50):{fmt}} / {pct(a, 90):{fmt}} / {w:{fmt}}"


# ------------------------------------------------------------------------------------ the cases
def build_cases(arm: Arm, cfg: Config, seed: int) -> tuple[list[Line], list[Line], dict[str, Any]]:
    papers, info = tb.paper_cases(arm)
    randoms, draws = tb.random_cases(arm, tb.Config(per_joint=cfg.per_joint, repeats=0, max_draws=400), seed)
    randoms = round_robin(randoms, cfg.n_random)
    info["draws"] = {j: (d["draws"], d["accepted"]) for j, d in draws.items()}
    info["randoms_per_joint"] = {j: sum(c.joint == j for c in randoms) for j in tb.JOINTS}
    mk = lambda c: Line(c.name, c.joint, np.asarray(c.q0, float), np.asarray(c.T_goal, float))
    return [mk(c) for c in papers], [mk(c) for c in randoms], info


def prepare(arm: Arm, lines: Sequence[Line]) -> list[str]:
    """The continuation line of every case, its timing and verification; returns problems found."""
    problems = []
    for c in lines:
        c.path = cartesian_line(arm, c.joint, c.q0, c.T_goal, axis=AXIS, n=N_POINTS)
        if not c.path.success:
            problems.append(f"{c.name}: the continuation line failed: {c.path.reason}")
            continue
        c.timing, c.ver = time_and_verify(arm, c.joint, c.path, c.T_goal)
    return problems


def warm_up(arm: Arm) -> float:
    """casadi / ipopt loading and numba on a short line (another waypoint count: no n=100 solver is cached)."""
    t0 = time.perf_counter()
    L = cartesian_line(arm, 2, tb.CASE1_Q0, arm.fk(tb.QF), axis=AXIS, n=8)
    for tilt in (0.0, math.radians(1.0)):
        optimize_line(arm, 2, L, axis=AXIS, tilt=tilt, weights=WEIGHTS)
    time_parameterize(L.q, arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    return time.perf_counter() - t0


def run_one(arm: Arm, c: Line, tilt_deg: float, repeats: int) -> Run:
    run = Run(c, tilt_deg)
    v = run.violations
    try:
        for k in range(repeats):
            r = optimize_line(arm, c.joint, c.path, axis=AXIS, tilt=math.radians(tilt_deg), weights=WEIGHTS)
            run.solve_ms.append(r.solve_time * 1e3)
            if k == 0:
                run.result, run.build_ms = r, r.build_time * 1e3
    except Exception as exc:  # a crash is a violation, not the end of the benchmark
        v.append(f"optimize_line raised {type(exc).__name__}: {exc}")
        traceback.print_exc()
        return run
    r = run.result
    if r.status not in STATUSES:
        v.append(f"unknown status {r.status!r}")
    if not r.success:
        v.append(f"the returned line is invalid (success False): {r.reason}")
    if not r.improved and r.path is not c.path:
        v.append("not improved, yet the returned path is not the continuation")
    # never worse, as reported and as re-computed here
    jc, jo = r.objective_continuation, r.objective
    if not jo <= jc + NEVER_WORSE_REL * abs(jc):
        v.append(f"never worse: objective {jo!r} > continuation {jc!r}")
    run.obj_c_recomputed = objective(arm, c.joint, c.path.q, c.path.line, axis=AXIS, weights=WEIGHTS)[0]
    run.obj_recomputed = objective(arm, c.joint, r.path.q, c.path.line, axis=AXIS, weights=WEIGHTS)[0]
    for what, rep, rec in (("continuation", jc, run.obj_c_recomputed), ("returned", jo, run.obj_recomputed)):
        if not abs(rep - rec) <= RECOMPUTE_REL * (1.0 + abs(rec)):
            v.append(f"{what} objective reported {rep!r} but re-computed {rec!r}")
    if not run.obj_recomputed <= run.obj_c_recomputed + NEVER_WORSE_REL * abs(run.obj_c_recomputed):
        v.append(f"never worse (re-computed): {run.obj_recomputed!r} > {run.obj_c_recomputed!r}")
    # timing and independent verification of the returned joints
    if r.path is c.path:
        run.timing, run.ver = c.timing, c.ver
    else:
        run.timing, run.ver = time_and_verify(arm, c.joint, r.path, c.T_goal)
    if run.timing is None or not run.timing.success:
        v.append(f"time parameterization failed: {run.timing.reason if run.timing is not None else '?'}")
    elif not run.verified:
        v.append("verification failed: " + "; ".join(run.ver.failures if run.ver is not None else ("none",)))
    return run


# ------------------------------------------------------------------------------------ output
def paper_table(runs: Sequence[Run]) -> list[str]:
    head = (f"  {'case':<13} {'tilt':>4} {'status':<13} {'J cont':>10} {'J opt':>10} {'ratio':>7} {'nw':<3} "
            f"{'att before':>10} {'att after':>9} {'solve ms':>8} {'build ms':>8} {'it':>3} "
            f"{'dur cont':>8} {'dur opt':>8} {'dur ratio':>9} {'verif':<5}")
    out = [head]
    for r in runs:
        nw = "NO" if any(s.startswith("never worse") for s in r.violations) else "yes"
        it = r.result.iterations if r.result is not None else 0
        out.append(f"  {r.case.name:<13} {r.tilt_deg:>3g}° {r.status:<13} {r.j_cont:>10.5g} {r.j_opt:>10.5g} "
                   f"{r.j_ratio:>7.4f} {nw:<3} {r.att_before:>10.4f} {r.att_after:>9.4f} {pct(r.solve_ms, 50):>8.1f} "
                   f"{r.build_ms:>8.1f} {it:>3} {r.dur_cont:>8.3f} {r.dur_opt:>8.3f} {r.dur_opt / r.dur_cont:>9.4f} "
                   f"{'yes' if r.verified else 'NO':<5}")
    return out


def aggregate_table(by_tilt: dict[float, list[Run]]) -> list[str]:
    tilts = list(by_tilt)
    rows: list[tuple[str, list[str]]] = []

    def row(label: str, f) -> None:
        rows.append((label, [f(by_tilt[t]) for t in tilts]))

    row("lines", lambda rs: f"{len(rs)}")
    row("J continuation  med / p90 / max", lambda rs: three([r.j_cont for r in rs], ".4g"))
    row("J optimized     med / p90 / max", lambda rs: three([r.j_opt for r in rs], ".4g"))
    row("J ratio opt/cont  med / p90 / worst", lambda rs: three([r.j_ratio for r in rs], ".4f"))
    row("J ratio best (min)", lambda rs: f"{min(r.j_ratio for r in rs):.4f}")
    for s in STATUSES:
        row(f"status {s}", lambda rs, s=s: f"{sum(r.status == s for r in rs)}")
    row("errors (exceptions)", lambda rs: f"{sum(r.status == 'error' for r in rs)}")
    row("never-worse violations (must be 0)",
        lambda rs: f"{sum(any(v.startswith('never worse') for v in r.violations) for r in rs)}")
    row("objective reported != re-computed",
        lambda rs: f"{sum(any('re-computed' in v and 'reported' in v for v in r.violations) for r in rs)}")
    row("att. dev. before [deg] med / p90 / max", lambda rs: three([r.att_before for r in rs], ".3f"))
    row("att. dev. after  [deg] med / p90 / max", lambda rs: three([r.att_after for r in rs], ".3f"))
    row("NLP solve [ms] med / p90 / max", lambda rs: three([x for r in rs for x in r.solve_ms[:1]], ".1f"))
    row("NLP iterations med / p90 / max", lambda rs: three([float(r.result.iterations) for r in rs if r.result], ".0f"))
    row("NLP build [ms] med (count built)",
        lambda rs: (f"{pct([r.build_ms for r in rs if r.build_ms > 0], 50):.1f} ({sum(r.build_ms > 0 for r in rs)})"
                    if any(r.build_ms > 0 for r in rs) else "cached (0)"))
    row("duration cont [s] med / p90 / max", lambda rs: three([r.dur_cont for r in rs], ".3f"))
    row("duration opt  [s] med / p90 / max", lambda rs: three([r.dur_opt for r in rs], ".3f"))
    row("duration ratio opt/cont med / p90 / max", lambda rs: three([r.dur_opt / r.dur_cont for r in rs], ".4f"))
    row("duration ratio best (min)", lambda rs: f"{np.nanmin([r.dur_opt / r.dur_cont for r in rs]):.4f}")
    row("verify fails after timing (must be 0)", lambda rs: f"{sum(not r.verified for r in rs)}")
    w0 = max(len(label) for label, _ in rows)
    w = max(28, *(len(c) for _, cells in rows for c in cells))
    out = [f"  {'metric':<{w0}} " + " ".join(f"{f'tilt {t:g}°':>{w}}" for t in tilts)]
    out += [f"  {label:<{w0}} " + " ".join(f"{c:>{w}}" for c in cells) for label, cells in rows]
    return out


def repro(c: Line, tilt_deg: float) -> str:
    arr = lambda x: "[" + ", ".join(repr(float(v)) for v in x) + "]"
    return (f"python -c \"import math, numpy as np; from robot import Arm; from planner.paths.line import cartesian_line; "
            f"from planner.paths.trajopt import optimize_line; arm = Arm.paper(); "
            f"L = cartesian_line(arm, {c.joint}, np.array({arr(c.q0)}), np.array({c.T_goal.tolist()!r}), n={N_POINTS}); "
            f"r = optimize_line(arm, {c.joint}, L, axis='{AXIS}', tilt=math.radians({tilt_deg!r})); print(r.status, r.reason)\"")


# ------------------------------------------------------------------------------------ main
def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="paper cases + 10 random lines, tilt 2° only")
    ap.add_argument("--seed", type=int, default=2016, help="master seed of the random lines (default 2016)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    arm = Arm.paper()
    t_start = time.perf_counter()
    load0 = os.getloadavg()

    t0 = time.perf_counter()
    papers, randoms, info = build_cases(arm, cfg, args.seed)
    problems = prepare(arm, [*papers, *randoms])
    t_cases = time.perf_counter() - t0
    if len(papers) < 2:
        problems.append(f"paper case 2 could not be built: {info.get('failure_stop')}; {info.get('grasp_reason')}")
    warm_s = warm_up(arm)

    t0 = time.perf_counter()
    paper_runs: list[Run] = []
    by_tilt: dict[float, list[Run]] = {t: [] for t in cfg.tilts_deg}
    for tilt in cfg.tilts_deg:  # tilt-major: every tilted solver is built by the first line of its joint
        for c in papers:
            if c.path is not None and c.path.success:
                paper_runs.append(run_one(arm, c, tilt, PAPER_REPEATS))
        for c in randoms:
            if c.path is not None and c.path.success:
                by_tilt[tilt].append(run_one(arm, c, tilt, 1))
    t_runs = time.perf_counter() - t0
    paper_runs.sort(key=lambda r: (r.case.name, r.tilt_deg))

    load1 = os.getloadavg()
    print(f"ftplan trajectory-optimization benchmark ({'quick' if args.quick else 'full'} run, seed {args.seed}) on Arm.paper()")
    print(f"continuation: cartesian_line(arm, joint, q0, T_goal, axis='{AXIS}', n={N_POINTS}); optimization: "
          f"optimize_line(..., tilt, weights={WEIGHTS}); tilts {', '.join(f'{t:g}°' for t in cfg.tilts_deg)}")
    print(f"random lines: {len(randoms)} of timing_bench.random_cases (per_joint={cfg.per_joint}, round-robin), per joint "
          f"{info['randoms_per_joint']}; draws per joint (drawn, accepted) {info['draws']}")
    if len(papers) > 1:
        print(f"paper case 2: {info.get('failure_stop')}; grasp γ = {info.get('grasp_gamma_deg', math.nan):.6f}°")
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, load {' '.join(f'{x:.2f}' for x in load0)} -> "
          f"{' '.join(f'{x:.2f}' for x in load1)}; python {platform.python_version()}, numpy {np.__version__}, "
          f"casadi {version('casadi')}, toppra {version('toppra')}, ruckig {version('ruckig')}")
    print(f"cases + continuation timing: {t_cases:.1f} s; warm-up (casadi/ipopt load, short line): {warm_s:.2f} s; "
          f"optimization + timing + verification: {t_runs:.1f} s")
    print("\nJ: TrajOptResult.objective_continuation and .objective (of the returned line); nw: never worse; att: "
          "attitude deviation [deg]; solve: median of "
          f"{PAPER_REPEATS} calls; build: first call (0 = cached); dur: jerk-limited duration [s]; verif: planner.verify")
    print("\npaper cases")
    for line in paper_table(paper_runs):
        print(line)
    print(f"\nrandom lines (median / p90 / worst over {len(randoms)} lines)")
    for line in aggregate_table(by_tilt):
        print(line)

    all_runs = [*paper_runs, *(r for rs in by_tilt.values() for r in rs)]
    bad = [r for r in all_runs if r.violations]
    cont_bad = [c for c in (*papers, *randoms) if c.ver is None or not c.ver.ok]
    if cont_bad:
        print(f"\ninfo: {len(cont_bad)} continuation lines failed timing or verification: "
              + ", ".join(c.name for c in cont_bad))
    if bad:
        print("\nviolations (copy-paste repro):")
        for r in bad:
            print(f"  {r.case.name} (joint {r.case.joint}) tilt {r.tilt_deg:g}°: {'; '.join(r.violations)}")
            print(f"    {repro(r.case, r.tilt_deg)}")
    for p in problems:
        print(f"  problem: {p}")
    print(f"\nbenchmark wall time {time.perf_counter() - t_start:.1f} s (after imports)")

    fails = list(problems)
    n_nw = sum(any(v.startswith("never worse") for v in r.violations) for r in all_runs)
    n_ver = sum(not r.verified for r in all_runs)
    if n_nw:
        fails.append(f"{n_nw} never-worse violations")
    if n_ver:
        fails.append(f"{n_ver} returned lines fail timing or verification")
    other = len(bad) - sum(any(v.startswith("never worse") for v in r.violations) or not r.verified for r in bad)
    if other:
        fails.append(f"{other} other violations (see above)")
    if fails:
        print("FAIL: " + "; ".join(fails))
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
