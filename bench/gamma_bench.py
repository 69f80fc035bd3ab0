"""Benchmark of the fault-tolerance angle search (γ roots) against a brute-force dense sweep.

What it measures, on the paper's arm (``Arm.paper()``), axis "x" (the paper's tool x-axis), on
seeded random targets spread over all six locked joints: T = FK(q0) with q0 uniform in
[-pi, pi]^6, and the locked angle theta = q0[j-1] + an offset uniform in [-0.5, 0.5] rad (wrapped
to [-pi, pi)), so some targets are reachable at some γ and some are not:

1. Time per target of ``arm.lock(j, theta).solve_gamma(T)`` (every root) and of
   ``robot.fault.sweep.sweep_gamma(arm, T, j, theta=theta)`` (the figure sweeps + every root): median
   and p90 [ms] over every timed call (``LockedArm`` built inside the timing: theta differs per
   target).
2. Completeness against a dense sweep of 72 000 γ (0.005° steps over the full turn, the compiled
   ``robot.gamma.sweep_kernel``): per branch, a dense crossing is a sign change of
   wrap(q_j − theta) between consecutive samples where the branch exists at both and |Δ| < 0.5 rad
   (not a 2π wrap, not a jump near a singularity). A crossing is *missed* when none of our roots on
   that branch lies within 0.006° of it. Our roots with no crossing within 0.006° are *unmatched*
   and re-checked independently (|q_j(γ) − theta| <= 1e-12 from the dense kernel at that γ, and
   numpy FK of the root's q against T·R_x(γ) <= 1e-9 m and rad); *spurious* are those that fail.
3. Accuracy over every root: max |residual|, max FK position and orientation error (recomputed).
4. "Smallest γ that makes the pose reachable": ``solve_gamma(...).smallest()`` time per target
   against the best peer figure of the project brief, and how often our smallest |γ| equals the
   dense sweep's smallest crossing |γ| (within 0.006°).
5. Grasp optimization (``planner.grasp.choose_grasp``) per feasible target: with the full γ range and
   no geometry, and with a collision scene that blocks each target's smallest root.

Every kernel is called once before any timing (warm-up). The machine is shared and noisy, so
medians and p90 are reported. Nothing is asserted: the script prints a table (PASS/MISS against
the issue's targets) and any root-finder failure as a copy-paste repro, optionally writes JSON,
and exits 0 unless it crashes.

Run from the repository root::

    python bench/gamma_bench.py [--quick] [--json out.json] [--seed N]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench/: the shared helpers of ik_bench
from ik_bench import Row, fraction, print_table, rng_for, timed

from robot.fault.sweep import sweep_gamma

_SWEEP_DEFAULTS = sweep_gamma.__kwdefaults__ or {}
SWEEP_SAMPLES = f"{_SWEEP_DEFAULTS.get('n')} + {_SWEEP_DEFAULTS.get('n_within')}"
from robot import BRANCHES, Arm  # noqa: E402
from robot.fault.gamma import AXES, GammaRoot  # noqa: E402
from robot.fault.gamma_kernels import sweep_kernel  # noqa: E402
from robot.model.spatial import pose_error, rot_axis  # noqa: E402

AXIS = "x"
JOINTS = range(1, 7)
#: Dense reference sweep: samples over the full turn (0.005° steps).
DENSE = 72_000
#: A dense sign change counts as a crossing only when the curve moves less than this between samples [rad].
JUMP = 0.5
#: A root and a dense crossing match within this [rad] (0.006°).
MATCH = math.radians(0.006)
#: Independent check of a root: |q_j(γ) − θ| [rad] and FK error [m, rad].
RES_TOL, FK_TOL = 1e-12, 1e-9
#: Targets: sweep + roots median [ms]; the best peer's "smallest γ" time [ms] and its optimality.
SWEEP_TARGET_MS = 5.0
PEER_MS, PEER_OPTIMAL = 3.0, 0.96


@dataclass(frozen=True)
class Config:
    per_joint: int  # targets per locked joint
    repeats: int  # timed passes over all targets (every call pooled)


FULL = Config(per_joint=40, repeats=5)
QUICK = Config(per_joint=10, repeats=2)


@dataclass
class Target:
    joint: int
    theta: float
    q0: np.ndarray
    T: np.ndarray


@dataclass
class Check:
    """One target's comparison of our roots with the dense sweep."""

    n_roots: int = 0
    n_double: int = 0
    n_cross: int = 0
    missed: list[tuple[int, float]] = field(default_factory=list)  # (branch index, crossing γ)
    unmatched: int = 0
    unmatched_exact: int = 0
    spurious: list[tuple[int, float, float, float]] = field(default_factory=list)  # (branch, γ, |q_j − θ|, FK error)
    jumps: int = 0  # dense sign changes skipped as jumps (JUMP <= |Δ| < π)
    ours_min: float | None = None  # |γ| of solve_gamma(...).smallest()
    dense_min: float | None = None  # smallest |γ| of a dense crossing
    ours_min_exact: bool = True  # our smallest root passed the independent check (or was matched)
    max_res: float = 0.0
    max_dp: float = 0.0
    max_dr: float = 0.0
    locked_bit_exact: bool = True


def wrap(x: np.ndarray | float) -> np.ndarray | float:
    return np.mod(np.asarray(x) + np.pi, 2.0 * np.pi) - np.pi


def make_targets(arm: Arm, cfg: Config, seed: int) -> list[Target]:
    out = []
    for j in JOINTS:
        rng = rng_for(seed, 1, j)
        q0 = rng.uniform(-np.pi, np.pi, size=(cfg.per_joint, 6))
        theta = wrap(q0[:, j - 1] + rng.uniform(-0.5, 0.5, size=cfg.per_joint))
        T = arm.fk(q0)
        out += [Target(j, float(theta[i]), q0[i], T[i]) for i in range(cfg.per_joint)]
    return out


def ms(t: np.ndarray, pct: float = 50.0) -> float:
    return float(np.percentile(t, pct) * 1e3)


# ------------------------------------------------------------------------------------ the dense reference
def dense_crossings(arm: Arm, tg: Target, g: np.ndarray) -> tuple[list[np.ndarray], int]:
    """Per branch, the γ [rad, in [-π, π)] of every dense crossing; and the number of skipped jumps."""
    j = tg.joint - 1
    A = np.ascontiguousarray(arm.kernel_base_inv @ tg.T)
    qd, ok = sweep_kernel(arm.kernel_constants, A, AXES[AXIS], g)
    d = wrap(qd[:, :, j] - arm.dh.offset[j] - tg.theta)  # (G, 8)
    dn, okn = np.roll(d, -1, axis=0), np.roll(ok, -1, axis=0)  # periodic: last sample -> first
    both = ok & okn
    step = 2.0 * np.pi / len(g)
    sign = (d == 0.0) | (d * dn < 0.0)
    small = np.abs(dn - d) < JUMP
    jumps = int(np.count_nonzero(both & sign & ~small & (np.abs(dn - d) < np.pi)))
    cross = both & sign & small
    out = []
    for b in range(8):
        i = np.flatnonzero(cross[:, b])
        di, dni = d[i, b], dn[i, b]
        frac = np.where(di == 0.0, 0.0, di / np.where(di == dni, 1.0, di - dni))
        out.append(wrap(g[i] + step * frac))
    return out, jumps


def independent(arm: Arm, tg: Target, r: GammaRoot) -> tuple[float, float]:
    """|q_j(γ) − θ| from the dense kernel at the root's γ (inf where the branch is absent) and the
    numpy FK error of the root's q against T·R(γ) (max of position [m] and rotation [rad])."""
    j, b = tg.joint - 1, BRANCHES.index(r.branch)
    A = np.ascontiguousarray(arm.kernel_base_inv @ tg.T)
    qd, ok = sweep_kernel(arm.kernel_constants, A, AXES[AXIS], np.array([r.gamma]))
    res = float(abs(wrap(qd[0, b, j] - arm.dh.offset[j] - tg.theta))) if ok[0, b] else math.inf
    dp, dr = pose_error(arm.fk(r.q), tg.T @ rot_axis(AXIS, r.gamma))
    return res, float(max(dp, dr))


def check_target(arm: Arm, tg: Target, g: np.ndarray) -> Check:
    roots = arm.lock(tg.joint, tg.theta).solve_gamma(tg.T, AXIS)
    cross, jumps = dense_crossings(arm, tg, g)
    c = Check(n_roots=len(roots), n_double=sum(r.double for r in roots.roots), n_cross=sum(len(x) for x in cross), jumps=jumps)
    by_branch: list[list[GammaRoot]] = [[] for _ in range(8)]
    for r in roots.roots:
        by_branch[BRANCHES.index(r.branch)].append(r)
        dp, dr = pose_error(arm.fk(r.q), tg.T @ rot_axis(AXIS, r.gamma))
        c.max_res = max(c.max_res, abs(r.residual))
        c.max_dp, c.max_dr = max(c.max_dp, float(dp), r.position_error), max(c.max_dr, float(dr), r.orientation_error)
        c.locked_bit_exact &= bool(r.q[tg.joint - 1] == tg.theta)
    exact_of: dict[int, bool] = {}
    for b in range(8):
        gr = np.array([r.gamma for r in by_branch[b]])
        for gc in cross[b]:
            if gr.size == 0 or np.abs(wrap(gr - gc)).min() > MATCH:
                c.missed.append((b, float(gc)))
        for r in by_branch[b]:
            if cross[b].size and np.abs(wrap(cross[b] - r.gamma)).min() <= MATCH:
                exact_of[id(r)] = True
                continue
            c.unmatched += 1
            res, fk = independent(arm, tg, r)
            exact_of[id(r)] = ok = res <= RES_TOL and fk <= FK_TOL
            if ok:
                c.unmatched_exact += 1
            else:
                c.spurious.append((b, r.gamma, res, fk))
    s = roots.smallest()
    if s is not None:
        c.ours_min, c.ours_min_exact = abs(s.gamma), exact_of[id(s)]
    allc = np.concatenate(cross)
    if allc.size:
        c.dense_min = float(np.abs(allc).min())
    return c


# ------------------------------------------------------------------------------------ sections
def warm_up(arm: Arm, g: np.ndarray) -> float:
    """Every kernel and code path once (numba compile / cache load); returns the time it took [s]."""
    t0 = time.perf_counter()
    for tg in make_targets(arm, Config(per_joint=2, repeats=1), 999):
        arm.lock(tg.joint, tg.theta).solve_gamma(tg.T, AXIS).smallest()
        sweep_gamma(arm, tg.T, tg.joint, AXIS, theta=tg.theta)
        check_target(arm, tg, g)
    return time.perf_counter() - t0


def bench_timing(arm: Arm, cfg: Config, targets: Sequence[Target]) -> tuple[list[Row], float, np.ndarray]:
    """Rows, median of the smallest-γ call [ms], and each joint's sweep times."""
    sec = f"1. time per target  {len(targets)} targets x {cfg.repeats} passes, every call pooled"
    def solve(tg: Target) -> object:
        return arm.lock(tg.joint, tg.theta).solve_gamma(tg.T, AXIS)

    def sweep(tg: Target) -> object:
        return sweep_gamma(arm, tg.T, tg.joint, AXIS, theta=tg.theta)

    def small(tg: Target) -> object:
        return arm.lock(tg.joint, tg.theta).solve_gamma(tg.T, AXIS).smallest()

    def curves(tg: Target) -> object:
        return sweep_gamma(arm, tg.T, tg.joint, AXIS)

    ts, tw, tm, tl, tc = [], [], [], [], []
    for _ in range(cfg.repeats):  # interleaved passes, so a burst of load hits every figure alike
        ts.append(timed(solve, targets)[0])
        tw.append(timed(sweep, targets)[0])
        tm.append(timed(small, targets)[0])
        tl.append(timed(lambda tg: arm.lock(tg.joint, tg.theta), targets)[0])
        tc.append(timed(curves, targets)[0])
    ts, tw, tm, tl, tc = (np.stack(x) for x in (ts, tw, tm, tl, tc))  # (repeats, N)
    sweep_med = ms(tw)
    rows = [
        Row(sec, "solve_gamma (all roots) median", ms(ts), "ms", note=f"p90 {ms(ts, 90):.3g} ms; lock(j, theta) included"),
        Row(sec, "solve_gamma (all roots) p90", ms(ts, 90), "ms"),
        Row(sec, "sweep_gamma(theta=...) sweep + all roots median", sweep_med, "ms", f"<= {SWEEP_TARGET_MS:g} ms",
            sweep_med <= SWEEP_TARGET_MS, f"p90 {ms(tw, 90):.3g} ms; {SWEEP_SAMPLES} sweep samples"),
        Row(sec, "sweep_gamma(theta=...) p90", ms(tw, 90), "ms"),
        Row(sec, "  of which sweep_gamma without theta (info)", ms(tc), "ms", note=f"p90 {ms(tc, 90):.3g} ms; curves only, no roots"),
        Row(sec, "  arm.lock(j, theta) alone (info)", ms(tl) * 1e3, "us"),
    ]
    joint = np.array([tg.joint for tg in targets])
    return rows, ms(tm), np.array([ms(tw[:, joint == j]) for j in JOINTS])


def completeness_rows(targets: Sequence[Target], checks: Sequence[Check], sweep_by_joint: np.ndarray, dense_s: np.ndarray) -> list[Row]:
    rows: list[Row] = []
    groups = [(f"locked joint {j}", [c for tg, c in zip(targets, checks) if tg.joint == j]) for j in JOINTS]
    groups.append(("all joints", list(checks)))
    for gi, (name, cs) in enumerate(groups):
        sec = f"2. completeness vs dense sweep ({DENSE} γ, 0.005° steps)  {name}, {len(cs)} targets"
        missed = sum(len(c.missed) for c in cs)
        spurious = sum(len(c.spurious) for c in cs)
        unmatched = sum(c.unmatched for c in cs)
        exact = sum(c.unmatched_exact for c in cs)
        feasible = fraction(np.array([c.n_roots > 0 for c in cs]))
        rows += [
            Row(sec, "targets with at least one root", 100.0 * feasible, "%",
                note=f"dense sweep: {100.0 * fraction(np.array([c.n_cross > 0 for c in cs])):.1f}%"),
            Row(sec, "roots found (ours, all branches)", float(sum(c.n_roots for c in cs)), "",
                note=f"of which double (tangency) {sum(c.n_double for c in cs)}"),
            Row(sec, "dense crossings", float(sum(c.n_cross for c in cs)), "",
                note=f"sign changes skipped as jumps (|Δ| >= {JUMP:g} rad): {sum(c.jumps for c in cs)}"),
            Row(sec, "missed (dense crossing, no root within 0.006°)", float(missed), "", "= 0", missed == 0),
            Row(sec, "unmatched roots (no dense crossing)", float(unmatched), "",
                note=f"{exact} of them exact by the independent check (|q_j-θ| <= {RES_TOL:g}, FK <= {FK_TOL:g})"),
            Row(sec, "spurious (unmatched and not exact)", float(spurious), "", "= 0", spurious == 0),
        ]
        if gi < 6:
            rows.append(Row(sec, "  sweep_gamma(theta=...) median (info)", float(sweep_by_joint[gi]), "ms"))
        else:
            rows.append(Row(sec, "  dense reference check per target (info)", float(np.median(dense_s) * 1e3), "ms",
                            note=f"p90 {np.percentile(dense_s, 90) * 1e3:.3g} ms; {DENSE} γ x 8 branches + matching"))
    return rows


def accuracy_rows(checks: Sequence[Check]) -> list[Row]:
    sec = "3. accuracy over every root (FK recomputed in numpy against T·Rx(γ))"
    res = max((c.max_res for c in checks), default=0.0)
    dp = max((c.max_dp for c in checks), default=0.0)
    dr = max((c.max_dr for c in checks), default=0.0)
    bit = all(c.locked_bit_exact for c in checks)
    return [
        Row(sec, "max |residual| |q_j(γ) − θ|", res, "rad", f"<= {RES_TOL:g}", res <= RES_TOL),
        Row(sec, "max FK position error", dp, "m", f"<= {FK_TOL:g}", dp <= FK_TOL),
        Row(sec, "max FK orientation error", dr, "rad", f"<= {FK_TOL:g}", dr <= FK_TOL),
        Row(sec, "roots with q[j-1] == θ bit for bit", 100.0 if bit else 0.0, "%", note="all roots" if bit else "NOT all roots"),
    ]


def smallest_rows(checks: Sequence[Check], small_ms: float) -> list[Row]:
    sec = "4. smallest γ that makes the pose reachable  solve_gamma(...).smallest()"
    feas = [c for c in checks if c.ours_min is not None or c.dense_min is not None]
    equal = smaller = larger = absent = 0
    for c in feas:
        if c.ours_min is None or c.dense_min is None:
            absent += 1
        elif abs(c.ours_min - c.dense_min) <= MATCH:
            equal += 1
        elif c.ours_min < c.dense_min and c.ours_min_exact:
            smaller += 1
        else:
            larger += 1
    frac = equal / len(feas) if feas else float("nan")
    ratio = PEER_MS / small_ms
    return [
        Row(sec, "time per target median (ours)", small_ms, "ms", note="lock + every root + pick the smallest"),
        Row(sec, "best peer (project brief)", PEER_MS, "ms", note=f"at {100 * PEER_OPTIMAL:.0f}% optimal"),
        Row(sec, "smallest |γ| = dense smallest |γ| (0.006°)", 100.0 * frac, "%", "= 100%", frac == 1.0,
            f"of {len(feas)} feasible targets; ours smaller and exact {smaller}, larger {larger}, one side empty {absent}"),
        Row(sec, "speed-up  peer 3 ms / ours", ratio, "x",
            note=f"ours {small_ms:.3g} ms at {100 * frac:.1f}% vs peer {PEER_MS:g} ms at {100 * PEER_OPTIMAL:.0f}%"),
    ]


GRASP_TARGET_MS = 50.0


def _finger_scene(arm: Arm, tg: Target, root_gamma: float):
    """A finger along tool +y and a target block where that finger sits at the root γ (so the
    optimizer must reject that root), the grasped rod along tool x excluded."""
    from robot.collision.distance import Body, ClearanceScene, Shape
    from robot.model.spatial import rot_x, rot_y, translation

    grip = Body("gripper", [Shape.box([0.01, 0.15, 0.01], pose=translation([0, 0.085, 0]), name="finger")])
    block = tg.T @ rot_x(root_gamma) @ translation([0, 0.10, 0])
    target = Body("target", [Shape.cylinder(0.01, 0.4, pose=tg.T @ rot_y(np.pi / 2), name="rod"),
                             Shape.box([0.02, 0.02, 0.02], pose=block, name="block")])
    return ClearanceScene(grip, target, exclude=["rod"])


def grasp_rows(arm: Arm, cfg: Config, targets: Sequence[Target]) -> list[Row]:
    """choose_grasp per target: plain (full γ range, no geometry) and with a collision scene that
    blocks the smallest root (FCL verdict, surrogate in the NLP; the NLP for a scene is built once
    per scene, which is counted: each target has its own scene)."""
    from planner.stages.grasp import choose_grasp, grasp_geometry

    sec = "5. grasp optimization  choose_grasp (casadi sqpmethod from every root, FCL verdict)"
    feas = [tg for tg in targets if arm.lock(tg.joint, tg.theta).solve_gamma(tg.T, AXIS).smallest() is not None]
    plain, geo, warm, ok_geo, rejected_first = [], [], [], 0, 0
    for _ in range(max(1, cfg.repeats // 2)):
        plain.append(timed(lambda tg: choose_grasp(arm, tg.T, tg.joint, tg.theta), feas)[0])
    need = 0.005
    for tg in feas:
        first = arm.lock(tg.joint, tg.theta).solve_gamma(tg.T, AXIS).smallest()
        g = grasp_geometry(_finger_scene(arm, tg, first.gamma))
        t0 = time.perf_counter()
        r = choose_grasp(arm, tg.T, tg.joint, tg.theta, geometry=g, min_clearance=need)
        geo.append(time.perf_counter() - t0)
        t0 = time.perf_counter()  # the same scene again: its NLP is built, as in a mission's repeated plans
        choose_grasp(arm, tg.T, tg.joint, tg.theta, geometry=g, min_clearance=need)
        warm.append(time.perf_counter() - t0)
        if r.success:
            ok_geo += 1
            rejected_first += abs(r.winner.gamma - first.gamma) > 1e-9
    plain_a, geo_a, warm_a = np.concatenate(plain), np.array(geo), np.array(warm)
    n = len(feas)
    return [
        Row(sec, "feasible targets (at least one root)", n, ""),
        Row(sec, "plain: time per target median", ms(plain_a), "ms", f"<= {GRASP_TARGET_MS:g} ms", ms(plain_a) <= GRASP_TARGET_MS,
            f"p90 {ms(plain_a, 90):.3g} ms; full γ range, every root a seed"),
        Row(sec, "with collision scene: time per target median", ms(warm_a), "ms", f"<= {GRASP_TARGET_MS:g} ms",
            ms(warm_a) <= GRASP_TARGET_MS, f"p90 {ms(warm_a, 90):.3g} ms; the scene's NLP already built"),
        Row(sec, "  first call with a new scene (info)", ms(geo_a), "ms",
            note=f"p90 {ms(geo_a, 90):.3g} ms; builds the scene's NLP (casadi)"),
        Row(sec, "with collision scene: a grasp found", 100.0 * ok_geo / max(n, 1), "%", note="the rest: every root blocked or too close"),
        Row(sec, "with collision scene: blocked smallest root avoided", 100.0 * rejected_first / max(ok_geo, 1), "%",
            "= 100%", rejected_first == ok_geo),
    ]


def repro_lines(targets: Sequence[Target], checks: Sequence[Check]) -> list[str]:
    lines = []
    for tg, c in zip(targets, checks):
        for b, gc in c.missed:
            lines.append(f"missed: joint {tg.joint}, branch {BRANCHES[b]}, dense crossing γ = {math.degrees(gc):+.5f} deg")
            lines.append(f"  {repro(tg)}")
        for b, gr, res, fk in c.spurious:
            lines.append(f"spurious: joint {tg.joint}, branch {BRANCHES[b]}, γ = {math.degrees(gr):+.6f} deg, "
                         f"|q_j-θ| = {res:.3g} rad, FK error = {fk:.3g}")
            lines.append(f"  {repro(tg)}")
    return lines


def repro(tg: Target) -> str:
    q0 = "[" + ", ".join(repr(float(x)) for x in tg.q0) + "]"
    return (f"python -c \"import numpy as np; from robot import Arm; arm = Arm.paper(); "
            f"r = arm.lock({tg.joint}, {tg.theta!r}).solve_gamma(arm.fk(np.array({q0})), 'x'); "
            "print([(round(float(np.degrees(x.gamma)), 6), x.branch, x.residual, x.orientation_error) "
            "for x in r.roots if x.residual > 1e-12])\"")


# ------------------------------------------------------------------------------------ main
def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller run (10 targets per joint instead of 40)")
    ap.add_argument("--json", type=Path, metavar="PATH", help="also write the figures as JSON to PATH")
    ap.add_argument("--seed", type=int, default=2016, help="master seed of every random stream (default 2016)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL

    arm = Arm.paper()
    g = -np.pi + 2.0 * np.pi * np.arange(DENSE) / DENSE
    load0 = os.getloadavg()
    warm_s = warm_up(arm, g)
    targets = make_targets(arm, cfg, args.seed)

    rows, small_ms, sweep_by_joint = bench_timing(arm, cfg, targets)
    checks, dense_s = [], []
    for tg in targets:
        t0 = time.perf_counter()
        checks.append(check_target(arm, tg, g))
        dense_s.append(time.perf_counter() - t0)
    rows += completeness_rows(targets, checks, sweep_by_joint, np.array(dense_s))
    rows += accuracy_rows(checks)
    rows += smallest_rows(checks, small_ms)
    rows += grasp_rows(arm, cfg, targets)

    load1 = os.getloadavg()
    header = [
        f"ftplan γ-root benchmark ({'quick' if args.quick else 'full'} run, seed {args.seed}) on Arm.paper(), axis {AXIS!r}",
        (f"targets: {cfg.per_joint} per locked joint x 6 = {len(targets)}; T = FK(q0), q0 ~ U[-pi, pi]^6, "
         f"theta = q0[j-1] + U[-0.5, 0.5] rad"),
        (f"machine: {platform.machine()}, {os.cpu_count()} CPUs, numba threads {numba.get_num_threads()}, load average "
         f"{' '.join(f'{x:.2f}' for x in load0)} -> {' '.join(f'{x:.2f}' for x in load1)} "
         "(start -> end; shared and noisy: medians reported)"),
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}",
        f"warm-up (every kernel called once before timing: numba compile / cache load): {warm_s:.2f} s",
    ]
    print_table(rows, header)
    failures = repro_lines(targets, checks)
    print("\nroot-finder failures (missed or spurious), copy-paste repro:" if failures else "\nroot-finder failures: none")
    for line in failures:
        print(f"  {line}")
    if args.json:
        env = {"mode": "quick" if args.quick else "full", "seed": args.seed, "python": platform.python_version(),
               "numpy": np.__version__, "numba": numba.__version__, "machine": platform.machine(), "cpu_count": os.cpu_count(),
               "numba_threads": numba.get_num_threads(), "load_average": list(load0), "load_average_end": list(load1), "warm_up_s": warm_s}
        doc = {"environment": env, "config": asdict(cfg), "rows": [asdict(r) for r in rows], "failures": failures}
        args.json.write_text(json.dumps(doc, indent=2) + "\n")
        print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
