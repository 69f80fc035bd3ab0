"""IK benchmark of ftplan's closed-form solvers against a generic numerical baseline.

What it measures, all on the paper's arm (``Arm.paper()``) and on poses made by FK of seeded
uniform random joint vectors in [-pi, pi]^6, so every pose is reachable and its original joint
vector is a known solution:

1. Batched IK throughput, ``arm.ik_batch(T)`` on all 8 branches: poses/s (median of repeats), the
   numba thread count, the fraction of poses whose original q is among the reachable solutions
   (mod 2 pi, tol 1e-6) and the worst FK error over every reachable branch.
2. Single-pose latency of ``arm.ik(T)``: median and p90 per call [us], timed with
   ``time.perf_counter_ns`` around each call; with EAIK installed (``pip install -e ".[bench]"``), its
   single-pose ``IK`` on the same poses timed call for call interleaved with ours (target: ours ≤ 1.5×
   EAIK's and ≤ 6 µs).
3. Locked-joint IK, joint 1..6 each held at a seeded random angle theta, on poses FK(q) with
   ``q[j-1] = theta``: ``arm.lock(j, theta).ik(T)`` latency (target ≤ 8 µs pooled) and success rate
   (``LockedArm`` built once per joint, outside the timing), and ``.ik_batch(T)`` throughput.
4. A generic numerical baseline on a subset of the same poses: multi-start
   ``scipy.optimize.least_squares`` (method "lm", finite-difference Jacobian) on the pose residual
   [position m; rotation vector rad], every start run to the end (the closed form returns every
   solution, so the baseline gets the chance to find several). Without scipy it falls back to
   ``robot.ik_numeric.least_squares`` (batched LM) and says so. Then the speed-ups closed form vs.
   numerical, for 6-DOF and locked.

Every kernel is called once before any timing (warm-up: numba compilation or cache load), and the
garbage collector is paused inside timed calls. The machine is shared and noisy, so medians (and
p90) are reported, never means or minima. No figure is asserted: the script prints a table (with
PASS/MISS against the issue's targets), optionally writes JSON, and exits 0 unless it crashes.

Run from the repository root::

    python bench/ik_bench.py [--quick] [--json out.json] [--seed N] [--baseline auto|scipy|ours]
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TypeVar

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout, no install needed

from robot import Arm
from robot.fault.locked import EXACT_TOL
from robot.ik.locked import locked_many, locked_pose
from robot.ik.numeric import least_squares as lm_least_squares
from robot.model.spatial import pose_error

#: Original q counts as found when a solution equals it modulo 2 pi per joint within this [rad].
MATCH_TOL = 1e-6
#: Poses per chunk when checking FK of many solutions (bounds the memory of ``Arm.fk``).
FK_CHUNK = 5000
JOINTS = range(1, 7)

In = TypeVar("In")
Out = TypeVar("Out")
#: ``(arm, T (4, 4), q0 (K, 6), free (6,) bool) -> q (K, 6)``: one multi-start numerical solve.
Solver = Callable[[Arm, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Config:
    n_batch: int  # poses for the batched 6-DOF throughput and its success check
    n_latency: int  # poses timed one by one (6-DOF, and per locked joint)
    n_locked_batch: int  # poses per locked joint for the batched locked throughput
    n_base: int  # poses for the 6-DOF numerical baseline
    n_base_locked: int  # poses per locked joint for the locked numerical baseline
    n_starts: int  # random starts per numerical solve
    repeats: int  # repeats of each batched timing (median reported)


FULL = Config(n_batch=100_000, n_latency=5000, n_locked_batch=20_000, n_base=200, n_base_locked=50, n_starts=8, repeats=7)
QUICK = Config(n_batch=10_000, n_latency=2000, n_locked_batch=5000, n_base=50, n_base_locked=10, n_starts=8, repeats=5)


@dataclass
class Row:
    """One printed figure; ``ok`` is None when there is no target."""

    section: str
    metric: str
    value: float
    unit: str
    target: str = ""
    ok: bool | None = None
    note: str = ""


# ------------------------------------------------------------------------------------ helpers
def rng_for(seed: int, *stream: int) -> np.random.Generator:
    """An independent seeded generator per use, so a section's data never depends on another's."""
    return np.random.default_rng([seed, *stream])


def timed(fn: Callable[[In], Out], inputs: Iterable[In]) -> tuple[np.ndarray, list[Out]]:
    """Call ``fn`` on each input; returns the wall time of each call [s] and the results.

    ``time.perf_counter_ns`` around each call, garbage collector paused while timing.
    """
    times: list[int] = []
    results: list[Out] = []
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        for x in inputs:
            t0 = time.perf_counter_ns()
            r = fn(x)
            t1 = time.perf_counter_ns()
            times.append(t1 - t0)
            results.append(r)
    finally:
        if was_enabled:
            gc.enable()
    return np.array(times, dtype=np.float64) * 1e-9, results


def timed_repeat(fn: Callable[[In], Out], x: In, repeats: int) -> tuple[np.ndarray, Out]:
    """``fn(x)`` ``repeats`` times -> the wall time of each call [s] and the last result. Each result is dropped
    before the next call, as a caller's loop would drop it (holding every 40 MB batch alive makes each call
    fault in fresh pages, which halves the figure); garbage collector paused while timing."""
    times: list[int] = []
    was_enabled = gc.isenabled()
    gc.disable()
    r = None
    try:
        for _ in range(repeats):
            r = None
            t0 = time.perf_counter_ns()
            r = fn(x)
            times.append(time.perf_counter_ns() - t0)
    finally:
        if was_enabled:
            gc.enable()
    assert r is not None
    return np.array(times, dtype=np.float64) * 1e-9, r


def random_poses(arm: Arm, rng: np.random.Generator, n: int, lock: tuple[int, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``n`` joint vectors uniform in [-pi, pi]^6 (joint ``lock[0]`` set to ``lock[1]``) and their FK poses."""
    q = rng.uniform(-np.pi, np.pi, size=(n, 6))
    if lock is not None:
        q[:, lock[0] - 1] = lock[1]
    return q, np.concatenate([arm.fk(q[s:s + FK_CHUNK]) for s in range(0, n, FK_CHUNK)])


def matches(q: np.ndarray, q_ref: np.ndarray, tol: float = MATCH_TOL) -> np.ndarray:
    """Whether joint vectors ``q (..., 6)`` equal ``q_ref`` (broadcast) modulo 2 pi per joint -> ``(...)``."""
    d = np.mod(q - q_ref + np.pi, 2.0 * np.pi) - np.pi
    return np.abs(d).max(axis=-1) <= tol


def fk_error(arm: Arm, q: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """FK error of solutions ``q (N, K, 6)`` against poses ``T (N, 4, 4)``: position [m], rotation [rad], each ``(N, K)``."""
    parts = [pose_error(arm.fk(q[s:s + FK_CHUNK]), T[s:s + FK_CHUNK, None]) for s in range(0, len(q), FK_CHUNK)]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, rad) of a rotation matrix ``(3, 3)``, robust at angle ~ pi."""
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s, c = float(np.linalg.norm(v)), 0.5 * (np.trace(R) - 1.0)
    angle = math.atan2(s, c)
    if s > 1e-9:
        return v * (angle / s)
    if c > 0.0:  # angle ~ 0: the skew part is the rotation vector to first order
        return v
    B = 0.5 * (R + np.eye(3))  # angle ~ pi: B = axis axisᵀ; take its largest column
    k = int(np.argmax(np.diag(B)))
    axis = B[:, k] / math.sqrt(max(B[k, k], 1e-300))
    return angle * axis


def pose_residual(arm: Arm, q: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The baseline's 6-DOF residual ``[p(q) - p_T [m]; rotvec(R(q) R_Tᵀ) [rad]]`` of one ``q (6,)``."""
    F = arm.fk(q)
    return np.concatenate([F[:3, 3] - T[:3, 3], rotation_vector(F[:3, :3] @ T[:3, :3].T)])


def scipy_solver(arm: Arm, T: np.ndarray, q0: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Multi-start ``scipy.optimize.least_squares`` (LM, 2-point FD Jacobian) over the ``free`` joints."""
    from scipy.optimize import least_squares

    out = q0.copy()
    for k, start in enumerate(q0):
        q = start.copy()

        def residual(x: np.ndarray, q: np.ndarray = q) -> np.ndarray:
            q[free] = x
            return pose_residual(arm, q, T)

        res = least_squares(residual, start[free], method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
        out[k, free] = res.x
    return out


def ours_solver(arm: Arm, T: np.ndarray, q0: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Our batched Levenberg–Marquardt from every start at once (``robot.ik_numeric.least_squares``)."""
    return lm_least_squares(arm, T, q0, free)[0]


def pick_baseline(choice: str) -> tuple[str, Solver]:
    """The baseline to run: scipy when importable (or asked for), else ours."""
    if choice in ("auto", "scipy"):
        try:
            import scipy.optimize  # noqa: F401
        except ImportError:
            if choice == "scipy":
                raise
        else:
            return "scipy.optimize.least_squares (method='lm', 2-point FD Jacobian)", scipy_solver
    return "robot.ik_numeric.least_squares (batched LM, analytic Jacobian)", ours_solver


def fraction(x: np.ndarray) -> float:
    return float(np.mean(x)) if np.size(x) else float("nan")


def us(t: np.ndarray, pct: float = 50.0) -> float:
    """Percentile of call times ``t`` [s] in microseconds."""
    return float(np.percentile(t, pct) * 1e6)


def throughput_rows(section: str, label: str, n: int, t: np.ndarray, target: float | None = None) -> list[Row]:
    """Poses/s from the median of repeated batched calls ``t`` [s] on ``n`` poses."""
    rate = n / float(np.median(t))
    spread = f"median of {len(t)}; range {n / t.max():.3g}..{n / t.min():.3g}"
    if target is None:
        return [Row(section, label, rate, "poses/s", note=spread)]
    return [Row(section, label, rate, "poses/s", f">= {target:.0e}", rate >= target, spread)]


def full_success_row(section: str, metric: str, value: float) -> Row:
    return Row(section, metric, 100.0 * value, "%", "= 100%", value == 1.0)


# ------------------------------------------------------------------------------------ sections
def warm_up(arm: Arm, baseline: Solver) -> float:
    """Call every kernel and code path once (numba compile / cache load); returns the time it took [s]."""
    t0 = time.perf_counter()
    q, T = random_poses(arm, rng_for(0, 999), 16)
    arm.ik_batch(T)
    arm.ik(T[0])
    baseline(arm, T[0], q[:1] + 0.1, np.ones(6, bool))
    for j in JOINTS:
        locked = arm.lock(j, float(q[0, j - 1]))
        locked.ik(T[0])
        locked.ik_batch(T[:1])
        free = np.arange(6) != j - 1
        baseline(arm, T[0], q[:1] + 0.1 * free, free)
    return time.perf_counter() - t0


def bench_batch(arm: Arm, cfg: Config, q: np.ndarray, T: np.ndarray) -> list[Row]:
    sec = f"1. batched IK  arm.ik_batch, {len(T)} poses x 8 branches"
    t, batch = timed_repeat(arm.ik_batch, T, cfg.repeats)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        t1, _ = timed_repeat(arm.ik_batch, T, cfg.repeats)
    finally:
        numba.set_num_threads(threads)
    found = np.any(batch.reachable & matches(batch.q, q[:, None, :]), axis=1)
    dp, dr = fk_error(arm, batch.q, T)
    dp, dr = dp[batch.reachable], dr[batch.reachable]
    return [
        *throughput_rows(sec, f"throughput ({threads} numba threads)", len(T), t, 1e6),
        *throughput_rows(sec, "  throughput on 1 thread (info)", len(T), t1),
        Row(sec, "numba threads", float(threads), "", note=f"os.cpu_count() = {os.cpu_count()}"),
        full_success_row(sec, "original q among reachable solutions", fraction(found)),
        Row(sec, "reachable branches per pose (mean)", float(batch.reachable.sum(axis=1).mean()), ""),
        Row(sec, "max FK error, reachable branches: position", float(dp.max()), "m", f"<= {EXACT_TOL:g}", bool(dp.max() <= EXACT_TOL)),
        Row(sec, "max FK error, reachable branches: rotation", float(dr.max()), "rad", f"<= {EXACT_TOL:g}", bool(dr.max() <= EXACT_TOL)),
    ]


def bench_single(arm: Arm, q: np.ndarray, T: np.ndarray) -> tuple[list[Row], float, float]:
    """Rows, median latency [us] and the fraction of poses whose original q was returned."""
    sec = f"2. single-pose IK  arm.ik, {len(T)} poses"
    t, res = timed(arm.ik, list(T))
    found = fraction(np.array([bool(np.any(matches(r.q, qi))) for r, qi in zip(res, q)]))
    med = us(t)
    rows = [
        Row(sec, "latency median", med, "us", "<= 6 us", med <= 6.0),
        Row(sec, "latency p90", us(t, 90), "us"),
        full_success_row(sec, "original q among solutions", found),
        *eaik_rows(arm, T),
    ]
    return rows, med, found


def eaik_rows(arm: Arm, T: np.ndarray) -> list[Row]:
    """``arm.ik`` against EAIK's single-pose ``IK`` (bench extra ``eaik``), timed call for call interleaved
    on the same poses so the shared machine's load falls on both alike; nothing without EAIK."""
    sec = f"2b. arm.ik vs EAIK  interleaved, {len(T)} poses"
    try:
        from eaik.IK_DH import DhRobot
    except ImportError:
        return [Row(sec, "EAIK not installed (pip install -e '.[bench]')", math.nan, "")]
    bot = DhRobot(np.array(arm.dh.alpha), np.array(arm.dh.a), np.array(arm.dh.d))
    bot.IK(T[0])
    t_eaik, t_ours = [], []
    for x in T:
        t0 = time.perf_counter_ns()
        bot.IK(x)
        t1 = time.perf_counter_ns()
        arm.ik(x)
        t2 = time.perf_counter_ns()
        t_eaik.append(t1 - t0)
        t_ours.append(t2 - t1)
    e, o = float(np.median(t_eaik)) / 1e3, float(np.median(t_ours)) / 1e3
    return [Row(sec, "EAIK IK latency median (reference)", e, "us"),
            Row(sec, "arm.ik latency median, interleaved", o, "us", "<= 6 us", o <= 6.0),
            Row(sec, "arm.ik / EAIK", o / e, "x", "<= 1.5x", o / e <= 1.5)]


@dataclass
class LockedCase:
    joint: int
    theta: float
    q: np.ndarray
    T: np.ndarray


def locked_cases(arm: Arm, cfg: Config, seed: int) -> list[LockedCase]:
    """Per joint: a seeded random lock angle and reachable poses with that joint at it."""
    cases = []
    for j in JOINTS:
        rng = rng_for(seed, 2, j)
        theta = float(rng.uniform(-np.pi, np.pi))
        q, T = random_poses(arm, rng, max(cfg.n_latency, cfg.n_locked_batch, cfg.n_base_locked), (j, theta))
        cases.append(LockedCase(j, theta, q, T))
    return cases


def bench_locked(arm: Arm, cfg: Config, cases: Sequence[LockedCase]) -> tuple[list[Row], float, float]:
    """Rows, pooled median latency [us] over all joints, pooled success rate."""
    rows: list[Row] = []
    all_t, all_ok = [], []
    for c in cases:
        sec = f"3. locked IK  arm.lock({c.joint}, {math.degrees(c.theta):+.2f} deg)"
        locked = arm.lock(c.joint, c.theta)
        T1 = c.T[:cfg.n_latency]
        t, res = timed(locked.ik, list(T1))
        ok = np.array([r.success for r in res])
        found = np.array([bool(np.any(matches(r.q, qi))) for r, qi in zip(res, c.q)])
        j0, th_dh = c.joint - 1, c.theta + float(arm.dh.offset[c.joint - 1])  # the kernels' arguments
        K = arm.kernel_constants
        t_kernel, _ = timed(lambda T, K=K, j0=j0, th_dh=th_dh, th=c.theta: locked_pose(K, j0, th_dh, th, T, 1e-9), list(T1))
        Tb = c.T[:cfg.n_locked_batch]
        tb, resb = timed(locked.ik_batch, [Tb] * cfg.repeats)
        tk, _ = timed(lambda T, K=K, j0=j0, th_dh=th_dh, th=c.theta: locked_many(K, j0, th_dh, th, T, 1e-9), [Tb] * cfg.repeats)
        rows += [
            Row(sec, f".ik latency median ({len(T1)} poses)", us(t), "us", note=f"p90 {us(t, 90):.1f} us"),
            Row(sec, "  of which kernel locked_pose (info)", us(t_kernel), "us"),
            full_success_row(sec, ".ik success", fraction(ok)),
            full_success_row(sec, ".ik original q among solutions", fraction(found)),
            *throughput_rows(sec, f".ik_batch throughput ({len(Tb)} poses)", len(Tb), tb),
            *throughput_rows(sec, "  kernel locked_many only (info)", len(Tb), tk),
            full_success_row(sec, ".ik_batch poses with a valid candidate", fraction(resb[-1].valid.any(axis=1))),
        ]
        all_t.append(t)
        all_ok.append(ok)
    t_all, ok_all = np.concatenate(all_t), np.concatenate(all_ok)
    sec = "3. locked IK  all joints pooled"
    med = us(t_all)
    rows += [
        Row(sec, ".ik latency median", med, "us", "<= 8 us", med <= 8.0, note=f"p90 {us(t_all, 90):.1f} us"),
        full_success_row(sec, ".ik success", fraction(ok_all)),
    ]
    return rows, med, fraction(ok_all)


@dataclass
class BaselineStats:
    solve_s: np.ndarray  # wall time of each multi-start solve [s]
    found_any: np.ndarray  # a start reached FK error <= EXACT_TOL
    found_orig: np.ndarray  # an exact start equals the original q (mod 2 pi)


def run_baseline(arm: Arm, solver: Solver, cfg: Config, seed: int, q: np.ndarray, T: np.ndarray, lock: int | None) -> BaselineStats:
    """Multi-start numerical IK of each pose; ``lock`` (1..6) holds that joint at its value in ``q``."""
    free = np.ones(6, bool)
    if lock is not None:
        free[lock - 1] = False
    starts = []
    for i in range(len(T)):
        q0 = rng_for(seed, 3, lock or 0, i).uniform(-np.pi, np.pi, size=(cfg.n_starts, 6))
        q0[:, ~free] = q[i, ~free]
        starts.append(q0)
    t, sols = timed(lambda i: solver(arm, T[i], starts[i], free), range(len(T)))
    qs = np.stack(sols)  # (n, K, 6)
    dp, dr = fk_error(arm, qs, T)
    exact = (dp <= EXACT_TOL) & (dr <= EXACT_TOL)
    return BaselineStats(t, exact.any(axis=1), (exact & matches(qs, q[:, None, :])).any(axis=1))


def baseline_rows(sec: str, s: BaselineStats, n_starts: int) -> list[Row]:
    med = float(np.median(s.solve_s) * 1e3)
    return [
        Row(sec, "per-solve time median", med, "ms",
            note=f"{n_starts} starts, {med / n_starts:.3g} ms per start; p90 {np.percentile(s.solve_s, 90) * 1e3:.3g} ms"),
        Row(sec, f"found a solution (FK error <= {EXACT_TOL:g})", 100.0 * fraction(s.found_any), "%"),
        Row(sec, "found the original solution", 100.0 * fraction(s.found_orig), "%"),
    ]


def residual_row(sec: str, arm: Arm, q: np.ndarray, T: np.ndarray) -> Row:
    """Cost of one evaluation of the baseline's residual (``Arm.fk`` + rotation vector), to read its solve time by."""
    t, _ = timed(lambda i: pose_residual(arm, q[i], T[i]), range(len(T)))
    return Row(sec, "  one pose_residual evaluation (info)", us(t), "us",
               note="scipy baseline's cost unit: n_free + 1 per LM step (FD Jacobian)")


def speedup_row(label: str, closed_us: float, numeric: BaselineStats, closed_success: float) -> Row:
    ratio = float(np.median(numeric.solve_s)) * 1e6 / closed_us
    note = (f"closed form {closed_us:.1f} us at {100 * closed_success:.1f}% success vs numerical "
            f"{np.median(numeric.solve_s) * 1e3:.2f} ms at {100 * fraction(numeric.found_any):.1f}%")
    return Row("5. speed-up  numerical / closed-form time", label, ratio, "x", ">= 100x @ 100%",
               ratio >= 100.0 and closed_success == 1.0, note)


# ------------------------------------------------------------------------------------ output
def print_table(rows: Sequence[Row], header: Sequence[str]) -> None:
    print("\n".join(header))
    section = None
    for r in rows:
        if r.section != section:
            section = r.section
            print(f"\n{section}")
            print(f"  {'metric':<46} {'value':>12} {'unit':<8} {'target':<15} {'result':<6} note")
        verdict = "" if r.ok is None else ("PASS" if r.ok else "MISS")
        print(f"  {r.metric:<46} {r.value:>12.4g} {r.unit:<8} {r.target:<15} {verdict:<6} {r.note}".rstrip())
    verdicts = [r.ok for r in rows if r.ok is not None]
    print(f"\ntargets: {sum(verdicts)} PASS, {len(verdicts) - sum(verdicts)} MISS (figures only; nothing is asserted)")


def environment(args: argparse.Namespace, baseline: str, warm_s: float) -> dict:
    import importlib.metadata as md

    def version(pkg: str) -> str:
        try:
            return md.version(pkg)
        except md.PackageNotFoundError:
            return "absent"

    return {
        "mode": "quick" if args.quick else "full", "seed": args.seed, "baseline": baseline,
        "python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__, "scipy": version("scipy"),
        "machine": platform.machine(), "cpu_count": os.cpu_count(), "numba_threads": numba.get_num_threads(),
        "load_average": list(os.getloadavg()), "warm_up_s": warm_s,
    }


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller run (10^4 poses, 50 baseline poses)")
    ap.add_argument("--json", type=Path, metavar="PATH", help="also write the figures as JSON to PATH")
    ap.add_argument("--seed", type=int, default=2016, help="master seed of every random stream (default 2016)")
    ap.add_argument("--baseline", choices=("auto", "scipy", "ours"), default="auto", help="numerical baseline (auto: scipy if importable)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL

    arm = Arm.paper()
    baseline_name, solver = pick_baseline(args.baseline)
    warm_s = warm_up(arm, solver)
    env = environment(args, baseline_name, warm_s)

    q, T = random_poses(arm, rng_for(args.seed, 1), cfg.n_batch)
    rows = bench_batch(arm, cfg, q, T)
    single, single_us, single_ok = bench_single(arm, q[:cfg.n_latency], T[:cfg.n_latency])
    rows += single
    cases = locked_cases(arm, cfg, args.seed)
    locked, locked_us, locked_ok = bench_locked(arm, cfg, cases)
    rows += locked

    sec = f"4. numerical baseline  {cfg.n_starts} random starts per solve, all run"
    free6 = run_baseline(arm, solver, cfg, args.seed, q[:cfg.n_base], T[:cfg.n_base], None)
    rows += baseline_rows(f"{sec}; 6-DOF, {cfg.n_base} poses", free6, cfg.n_starts)
    if solver is scipy_solver:
        rows.append(residual_row(f"{sec}; 6-DOF, {cfg.n_base} poses", arm, q[:cfg.n_base], T[:cfg.n_base]))
    per_joint = [run_baseline(arm, solver, cfg, args.seed, c.q[:cfg.n_base_locked], c.T[:cfg.n_base_locked], c.joint) for c in cases]
    pooled = BaselineStats(*(np.concatenate([getattr(s, f) for s in per_joint]) for f in ("solve_s", "found_any", "found_orig")))
    rows += baseline_rows(f"{sec}; locked (5 free joints), {cfg.n_base_locked} poses x 6 joints", pooled, cfg.n_starts)
    rows += [
        speedup_row("6-DOF: baseline solve / arm.ik", single_us, free6, single_ok),
        speedup_row("locked: baseline solve / lock(j).ik", locked_us, pooled, locked_ok),
    ]

    env["load_average_end"] = list(os.getloadavg())
    load = " -> ".join(" ".join(f"{x:.2f}" for x in env[k]) for k in ("load_average", "load_average_end"))
    header = [
        f"ftplan IK benchmark ({env['mode']} run, seed {args.seed}) on Arm.paper()",
        f"machine: {env['machine']}, {env['cpu_count']} CPUs, numba threads {env['numba_threads']}, "
        f"load average {load} (start -> end; shared and noisy: medians reported)",
        f"python {env['python']}, numpy {env['numpy']}, numba {env['numba']}, scipy {env['scipy']}",
        f"baseline: {baseline_name}",
        f"warm-up (every kernel called once before timing: numba compile / cache load): {warm_s:.2f} s",
    ]
    print_table(rows, header)
    if args.json:
        args.json.write_text(json.dumps({"environment": env, "config": asdict(cfg), "rows": [asdict(r) for r in rows]}, indent=2) + "\n")
        print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
