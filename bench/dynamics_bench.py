"""Benchmark of the arm's rigid-body dynamics, the torque-limited timing and the tracking simulation
(ftplan issue 20, item 5).

What it measures:

1. Inverse and forward dynamics per sample, on N = 1000 seeded random states (q uniform in the
   joint limits clipped to ±π, q̇ in ±v_max, q̈ in ±a_max) of two arms: the paper's arm with its
   assumed preset (``paper_dynamics``, no gravity) and the UR5 read from
   ``problems/urdf/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf`` (tip ``tool0``,
   a_max = 2, j_max = 10, its links' inertias from the URDF, gravity [0, 0, -9.81] m/s²).
   (a) ``pin.rnea(model, data, q, v, a)`` called on the model directly, one call per sample in a
   Python loop; (b) our batched ``ArmDynamics.rnea(Q, V, A)`` (friction added, and without);
   (c) ABA the same two ways (``pin.aba`` in a loop, ``ArmDynamics.aba``). Each figure is the
   wall time of one whole pass over the N samples divided by N; the passes of every variant are
   interleaved. The forward dynamics of the inverse's torques must give back the accelerations
   (their worst miss is printed). Target: <= 5 µs a sample (the issue; pinocchio's own ~2 µs).
2. The torque-limited timing (``time_parameterize(..., torque=TorqueLimits(rigid, friction,
   limits))``) against the kinematic one, per path: the paper's case-1 and case-2 lines (planned by
   ``planner.stages.pipeline.plan(load_problem(...))``; the waypoints of every post-failure path
   segment, timed from rest at the problem's period, as the timing stage does) and seeded random
   locked-joint joint-space paths like ``tests/test_timing_torque.py``'s (20 waypoints on a chord
   with a sine bump on three joints, the locked joint's column constant, joints 1..6 locked in
   turn). Dynamics: the paper preset with viscous 0.5 N·m·s/rad and Coulomb 0.2 N·m friction (so
   the check's exact friction matters). Each path is timed three ways: without torque limits
   (free), with limits that do not bind (3x the free motion's peak |τ| per joint, the locked
   joint's the brake's) and with limits that bind (0.5x the peak on joints 1-3, 3x on 4-6).
   Reported: wall time of each call (median, p90, interleaved passes), the ratio torque-limited /
   kinematic wall time per path, the durations (binding / free must be >= 1, non-binding must equal
   free), the torque utilization recomputed here with ``dyn.rnea`` (friction included) at every
   sample of the returned trajectory (must be <= 1 + 1e-9: violations counted) against the
   timing's own ``torque_utilization``, and the duration against the torque-aware TOPP-RA lower
   bound (``TimingResult.toppra_duration``; ``.ratio`` = duration / max(TOPP-RA, Ruckig p2p)).
3. The tracking simulation's real-time factor (simulated seconds / wall seconds, wall by
   ``time.perf_counter`` around ``simulate``; the result's own ``real_time_factor`` as info) per
   integrator (semi-implicit Euler, RK4) at 1 kHz (step = control period = 1 ms), PD only and with
   feed-forward, for paper cases 1 and 2 (the plans' whole trajectories, the paper preset's
   dynamics): the post-failure scenario, and for case 2 (a failure during motion) the whole one.
   Target: >= 50x for case 2 at 1 kHz with semi-implicit Euler. Beside it the tracking errors at
   the default gains (ω = 10 rad/s, ζ = 1): the tool's max attitude error [°] against the paper's
   "< 2°" and max position error [mm].

Every code path runs once before any timing (warm-up: numba compile / cache load, pinocchio,
toppra and casadi imports, the two plans). Timed calls are interleaved passes over all variants, so
a burst of load on this shared, noisy 2-core machine hits every variant alike; medians and p90 are
reported. Nothing is asserted: the script prints a PASS/MISS table against the targets, a per-path
and a per-simulation table, optionally writes JSON, and exits 0 unless it crashes.

Run from the repository root::

    python bench/dynamics_bench.py [--quick] [--json out.json] [--seed N]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench/: the shared helpers of ik_bench
from ik_bench import Row, print_table, rng_for, timed

from planner import load_problem
from planner.core.results import PlanResult
from planner.problem.simulation import SimulationSpec
from planner.simulation import simulate
from planner.stages.pipeline import plan
from planner.timing import TimingResult, TorqueLimits, time_parameterize
from robot import Arm
from robot.core.errors import InputError
from robot.dynamics import ArmDynamics, DynamicsParams, dynamics_of, paper_dynamics

ROOT = Path(__file__).resolve().parents[1]
UR5_URDF = ROOT / "problems" / "urdf" / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
CASES = {"paper case 1": ROOT / "problems" / "paper_case1.toml", "paper case 2": ROOT / "problems" / "paper_case2.toml"}
GRAVITY = (0.0, 0.0, -9.81)
#: Targets: RNEA per sample [µs]; real-time factor of case 2 at 1 kHz (semi-implicit Euler); the paper's attitude error [°].
RNEA_TARGET_US, RTF_TARGET, PAPER_ATTITUDE_DEG = 5.0, 50.0, 2.0
#: Relative slack on a torque limit at a sample (the timing's ``limit_tol``).
TORQUE_TOL = 1e-9
#: Friction of the timing section's dynamics: viscous [N·m·s/rad], Coulomb [N·m].
VISCOUS, COULOMB = 0.5, 0.2
#: Limits from the free motion's peak |τ|: non-binding all joints, binding joints 1-3 (others at LOOSE).
LOOSE, TIGHT = 3.0, 0.5
#: Random paths: waypoints, start kept this far inside ±π [rad], chord step and bump amplitude ranges [rad].
N_WAYPOINTS, EDGE, STEP, BUMP = 20, 0.4, (0.3, 1.0), (0.1, 0.4)
PERIOD = 0.004
MODES = ("free", "loose", "bind")


@dataclass(frozen=True)
class Config:
    samples: int  # random states per RNEA / ABA pass
    rnea_repeats: int  # interleaved passes per variant
    paths: int  # random locked-joint paths
    timing_repeats: int  # interleaved timed passes over every (path, mode)
    sim_repeats: int  # interleaved timed passes over every simulation


FULL = Config(samples=1000, rnea_repeats=21, paths=20, timing_repeats=5, sim_repeats=5)
QUICK = Config(samples=1000, rnea_repeats=7, paths=6, timing_repeats=2, sim_repeats=2)


def pct(x: Sequence[float] | np.ndarray, p: float = 50.0) -> float:
    return float(np.percentile(np.asarray(x, float), p)) if len(x) else math.nan


def worst(xs: Any, f: Callable[..., float] = max) -> float:
    v = [float(x) for x in xs if x is not None and not math.isnan(float(x))]
    return f(v) if v else math.nan


# ------------------------------------------------------------------------------------ 1. RNEA and ABA
def arms() -> dict[str, ArmDynamics]:
    paper = Arm.paper()
    ur5 = Arm.from_urdf(UR5_URDF, tip_link="tool0", a_max=2.0, j_max=10.0)
    return {"paper arm (paper preset)": dynamics_of(paper, paper_dynamics(paper)),
            "UR5 (URDF links, gravity)": dynamics_of(ur5, DynamicsParams(gravity=np.array(GRAVITY)))}


def states(dyn: ArmDynamics, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    arm = dyn.arm
    lo, hi = np.maximum(arm.q_min, -math.pi), np.minimum(arm.q_max, math.pi)
    return rng.uniform(lo, hi, (n, 6)), rng.uniform(-arm.v_max, arm.v_max, (n, 6)), rng.uniform(-arm.a_max, arm.a_max, (n, 6))


def variants(dyn: ArmDynamics, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> dict[str, Callable[[None], Any]]:
    m, d = dyn.model, dyn.data
    T = dyn.rnea(Q, V, A)
    n = len(Q)

    def pin_rnea(_: None) -> None:
        for i in range(n):
            pin.rnea(m, d, Q[i], V[i], A[i])

    def pin_aba(_: None) -> None:
        for i in range(n):
            pin.aba(m, d, Q[i], V[i], T[i])

    return {"pin.rnea, Python loop": pin_rnea,
            "ArmDynamics.rnea batched": lambda _: dyn.rnea(Q, V, A),
            "ArmDynamics.rnea batched, friction=False": lambda _: dyn.rnea(Q, V, A, friction=False),
            "pin.aba, Python loop": pin_aba,
            "ArmDynamics.aba batched": lambda _: dyn.aba(Q, V, T)}


def rnea_section(cfg: Config, seed: int) -> tuple[list[Row], dict[str, Any]]:
    rows: list[Row] = []
    out: dict[str, Any] = {}
    for k, (name, dyn) in enumerate(arms().items()):
        Q, V, A = states(dyn, cfg.samples, rng_for(seed, 1, k))
        fns = variants(dyn, Q, V, A)
        for f in fns.values():  # warm-up
            f(None)
        per: dict[str, list[float]] = {v: [] for v in fns}
        def run(v: str, fns: dict[str, Callable[[None], Any]] = fns) -> Any:
            return fns[v](None)

        for _ in range(cfg.rnea_repeats):
            t, _ = timed(run, list(fns))
            for v, dt in zip(fns, t, strict=True):
                per[v].append(float(dt) / cfg.samples * 1e6)
        miss = float(np.abs(dyn.aba(Q, V, dyn.rnea(Q, V, A)) - A).max())
        sec = f"1. dynamics per sample: {name}, N = {cfg.samples} random states, {cfg.rnea_repeats} interleaved passes"
        for v, us in per.items():
            target = f"<= {RNEA_TARGET_US:g} µs" if "rnea" in v else ""
            ok = bool(pct(us) <= RNEA_TARGET_US) if target else None
            rows.append(Row(sec, f"{v} median", pct(us), "µs", target, ok, f"p90 {pct(us, 90):.3g} µs"))
        rows.append(Row(sec, "ABA(RNEA(q, q̇, q̈)) - q̈, max", miss, "rad/s²", note="forward of the inverse gives back q̈"))
        out[name] = {"per_sample_us": per, "aba_of_rnea_miss": miss, "median_us": {v: pct(x) for v, x in per.items()},
                     "p90_us": {v: pct(x, 90) for v, x in per.items()}}
    return rows, out


# ------------------------------------------------------------------------------------ 2. torque-limited timing
@dataclass
class TimedCase:
    """One path timed without, with non-binding and with binding torque limits."""

    name: str
    joint: int
    W: np.ndarray
    limits: dict[str, np.ndarray | None] = field(default_factory=dict)
    wall_s: dict[str, list[float]] = field(default_factory=lambda: {m: [] for m in MODES})
    result: dict[str, TimingResult | None] = field(default_factory=dict)
    error: str = ""


def paper_paths(plans: dict[str, PlanResult]) -> list[TimedCase]:
    out = []
    for name, r in plans.items():
        if r.path is None or r.failure is None:
            continue
        for k, seg in enumerate(r.path.segments):
            out.append(TimedCase(f"{name}" + (f" seg {k + 1}" if len(r.path.segments) > 1 else ""), r.failure.joint,
                                 np.asarray(seg.waypoints, float)))
    return out


def random_paths(arm: Arm, n: int, seed: int) -> list[TimedCase]:
    out = []
    for i in range(n):
        j = 1 + i % 6
        rng = rng_for(seed, 2, i)
        q0 = rng.uniform(-math.pi + EDGE, math.pi - EDGE, 6)
        q1 = q0 + rng.uniform(*STEP, 6) * rng.choice([-1.0, 1.0], 6)
        q1 = np.clip(q1, -math.pi + 0.1, math.pi - 0.1)
        mask = np.zeros(6)
        mask[rng.choice(6, 3, replace=False)] = rng.uniform(*BUMP, 3) * rng.choice([-1.0, 1.0], 3)
        W = np.linspace(q0, q1, N_WAYPOINTS) + np.sin(np.linspace(0, math.pi, N_WAYPOINTS))[:, None] * mask
        W[:, j - 1] = q0[j - 1]
        out.append(TimedCase(f"random j{j} #{i // 6 + 1}", j, np.clip(W, -math.pi + 0.05, math.pi - 0.05)))
    return out


def call(arm: Arm, dyn: ArmDynamics, c: TimedCase, mode: str) -> TimingResult:
    lim = c.limits.get(mode)
    torque = None if lim is None else TorqueLimits(lambda q, v, a: dyn.rnea(q, v, a, friction=False), dyn.friction, lim)
    return time_parameterize(c.W, arm.v_max, arm.a_max, arm.j_max, period=PERIOD, locked_joint=c.joint, torque=torque)


def set_limits(arm: Arm, dyn: ArmDynamics, c: TimedCase) -> None:
    """The free motion's peak torques, and the two sets of limits made from them."""
    r = call(arm, dyn, c, "free")
    c.result["free"] = r
    if not r.success or r.trajectory is None:
        c.error = f"free timing failed: {r.reason}"
        return
    tr = r.trajectory
    peak = np.abs(dyn.rnea(tr.q, tr.qd, tr.qdd)).max(axis=0)
    peak = np.where(peak > 1e-9, peak, np.inf)  # a joint that takes no torque gets no limit
    c.limits = {"free": None, "loose": LOOSE * peak, "bind": np.where(np.arange(6) < 3, TIGHT, LOOSE) * peak}


def time_paths(arm: Arm, dyn: ArmDynamics, cases: Sequence[TimedCase], repeats: int) -> None:
    """Warm each (path, mode) once, then interleaved timed passes."""
    live = [c for c in cases if not c.error]
    jobs = [(c, m) for c in live for m in MODES]
    bad: set[int] = set()
    for c, m in jobs:
        try:
            c.result[m] = call(arm, dyn, c, m)
        except InputError as exc:
            c.error = f"{m}: {exc}"
            bad.add(id(c))
    jobs = [(c, m) for c, m in jobs if id(c) not in bad]
    for _ in range(repeats):
        t, _ = timed(lambda cm: call(arm, dyn, cm[0], cm[1]), jobs)
        for (c, m), dt in zip(jobs, t, strict=True):
            c.wall_s[m].append(float(dt))


def path_figures(dyn: ArmDynamics, c: TimedCase) -> dict[str, Any]:
    f: dict[str, Any] = {"name": c.name, "joint": c.joint, "error": c.error}
    for m in MODES:
        r = c.result.get(m)
        g: dict[str, Any] = {"success": bool(r is not None and r.success), "wall_ms": pct(c.wall_s[m]) * 1e3,
                             "wall_p90_ms": pct(c.wall_s[m], 90) * 1e3}
        if r is not None:
            g.update(duration=r.duration, toppra=r.toppra_duration, lb=r.lower_bound, ratio=r.ratio,
                     over_toppra=r.duration / r.toppra_duration if r.toppra_duration > 0 else math.nan,
                     utilization=r.torque_utilization, scheme=r.scheme, reason=r.reason if not r.success else "")
        lim = c.limits.get(m)
        if r is not None and r.success and r.trajectory is not None and lim is not None:
            tr = r.trajectory
            u = np.abs(dyn.rnea(tr.q, tr.qd, tr.qdd)) / lim
            g["utilization_recomputed"] = float(u.max())
            g["violations"] = int(np.count_nonzero(u > 1.0 + TORQUE_TOL))
            g["samples"] = int(len(tr.t))
        f[m] = g
    free, bind, loose = f["free"], f["bind"], f["loose"]
    f["wall_ratio_bind"] = bind["wall_ms"] / free["wall_ms"] if free["wall_ms"] > 0 else math.nan
    f["wall_ratio_loose"] = loose["wall_ms"] / free["wall_ms"] if free["wall_ms"] > 0 else math.nan
    f["duration_ratio_bind"] = bind.get("duration", math.nan) / free.get("duration", math.nan)
    f["duration_gap_loose"] = abs(loose.get("duration", math.nan) - free.get("duration", math.nan))
    return f


def timing_rows(fs: Sequence[dict[str, Any]], n_paths: int, repeats: int) -> list[Row]:
    sec = (f"2. torque-limited timing  {len(fs)} paths (paper lines + {n_paths} random), period {PERIOD * 1e3:g} ms, "
           f"{repeats} interleaved passes; paper preset + friction b = {VISCOUS:g}, c = {COULOMB:g}")
    ok = [f for f in fs if not f["error"] and all(f[m]["success"] for m in MODES)]
    failed = [f for f in fs if f not in ok]
    rows = [Row(sec, "paths timed in all three modes", float(len(ok)), "", f"= {len(fs)}", len(ok) == len(fs),
                "; ".join(f"{f['name']}: {f['error'] or [f[m].get('reason') for m in MODES if not f[m]['success']]}"
                          for f in failed) or "none failed")]
    for m, what in (("free", "no torque limits"), ("loose", f"{LOOSE:g}x peak, not binding"), ("bind", f"{TIGHT:g}x peak on j1-3")):
        w = [f[m]["wall_ms"] for f in ok]
        rows.append(Row(sec, f"wall time, {what}, median", pct(w), "ms", note=f"p90 {pct(w, 90):.3g} ms, max {worst(w):.3g} ms "
                        "(per path the median of its passes)"))
    for m in ("loose", "bind"):
        r = [f[f"wall_ratio_{m}"] for f in ok]
        rows.append(Row(sec, f"wall ratio {m} / free, median", pct(r), "x", note=f"p90 {pct(r, 90):.3g}, max {worst(r):.3g}"))
    dr = [f["duration_ratio_bind"] for f in ok]
    rows.append(Row(sec, "duration ratio bind / free, min", worst(dr, min), "x", ">= 1", bool(worst(dr, min) >= 1.0 - 1e-12),
                    f"median {pct(dr):.4g}, max {worst(dr):.4g}"))
    gap = worst(f["duration_gap_loose"] for f in ok)
    rows.append(Row(sec, "duration |loose - free|, max", gap, "s", "<= 1e-9", bool(gap <= 1e-9), "limits that do not bind change nothing"))
    for m in ("loose", "bind"):
        u = [f[m]["utilization_recomputed"] for f in ok]
        viol = sum(f[m]["violations"] for f in ok)
        gap_u = worst(abs(f[m]["utilization_recomputed"] - f[m]["utilization"]) for f in ok)
        rows.append(Row(sec, f"torque utilization recomputed, {m}, max", worst(u), "x limit", f"<= 1 + {TORQUE_TOL:g}",
                        bool(worst(u) <= 1 + TORQUE_TOL),
                        f"max - 1 = {worst(u) - 1:.3g}, median {pct(u):.4g}; |ours - timing's| max {gap_u:.2g}"))
        rows.append(Row(sec, f"samples x joints over the limit, {m}", float(viol), "", "= 0", viol == 0,
                        f"over {sum(f[m]['samples'] for f in ok)} samples, dyn.rnea with friction"))
    for m in MODES:
        r = [f[m]["ratio"] for f in ok]
        t = [f[m]["over_toppra"] for f in ok]
        rows.append(Row(sec, f"duration / lower bound, {m}, median", pct(r), "", note=f"p90 {pct(r, 90):.4g}, max {worst(r):.4g}; "
                        f"duration / TOPP-RA{' (torque-aware)' if m != 'free' else ''} median {pct(t):.4g}, p90 {pct(t, 90):.4g}"))
    return rows


def path_table(fs: Sequence[dict[str, Any]]) -> list[str]:
    lines = [f"  {'path':<20} {'j':>1} {'free s':>7} {'bind s':>7} {'b/f':>6} {'TOPPRA b':>8} {'ratio b':>7} "
             f"{'wall f ms':>9} {'wall l ms':>9} {'wall b ms':>9} {'util l':>7} {'util b':>7} {'viol':>4}"]
    for f in fs:
        fr, lo, bi = f["free"], f["loose"], f["bind"]
        lines.append(f"  {f['name']:<20} {f['joint']:>1} {fr.get('duration', math.nan):>7.3f} {bi.get('duration', math.nan):>7.3f} "
                     f"{f['duration_ratio_bind']:>6.3f} {bi.get('toppra', math.nan):>8.3f} {bi.get('ratio', math.nan):>7.3f} "
                     f"{fr['wall_ms']:>9.1f} {lo['wall_ms']:>9.1f} {bi['wall_ms']:>9.1f} "
                     f"{lo.get('utilization_recomputed', math.nan):>7.4f} {bi.get('utilization_recomputed', math.nan):>7.4f} "
                     f"{lo.get('violations', 0) + bi.get('violations', 0):>4d}" + (f"  {f['error']}" if f["error"] else ""))
    return lines


# ------------------------------------------------------------------------------------ 3. simulation
@dataclass
class SimCase:
    case: str
    spec: SimulationSpec
    wall_s: list[float] = field(default_factory=list)
    lib_rtf: list[float] = field(default_factory=list)
    figures: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        s = self.spec
        integ = "euler" if s.integrator == "semi_implicit_euler" else s.integrator
        return f"{self.case.replace('paper ', '')}, {s.scenario}, {integ}, {'PD+FF' if s.feedforward else 'PD'}"


def sim_cases(plans: dict[str, PlanResult]) -> list[SimCase]:
    out = []
    for name, r in plans.items():
        if not r.success or r.failure is None:
            continue
        scenarios = ("post_failure", "whole") if r.failure.t_fail is not None else ("post_failure",)
        for sc in scenarios:
            for integ in ("semi_implicit_euler", "rk4"):
                for ff in (False, True):
                    out.append(SimCase(name, SimulationSpec(scenario=sc, integrator=integ, step=1e-3, control_period=1e-3,
                                                            feedforward=ff)))
    return out


def run_sims(dyn: ArmDynamics, plans: dict[str, PlanResult], cases: Sequence[SimCase], repeats: int) -> None:
    def one(c: SimCase) -> Any:
        r = plans[c.case]
        fail, ref = r.failure, r.trajectory
        if fail is None or ref is None:  # pragma: no cover - sim_cases keeps the successful plans only
            raise ValueError(f"{c.case}: no trajectory to simulate")
        return simulate(dyn, ref, c.spec, joint=fail.joint, angle=fail.angle, t_fail=fail.t_fail)

    for c in cases:  # warm-up, and the figures (deterministic)
        s = one(c)
        c.figures = {"simulated_s": float(s.t[-1] - s.t[0]), "ticks": int(len(s.t)),
                     "attitude_deg": math.degrees(s.max_attitude_error), "position_mm": s.max_position_error * 1e3,
                     "brake_impulse": s.brake_impulse, "saturation_s": float(np.max(s.saturation_time))}
    for _ in range(repeats):
        t, res = timed(one, cases)
        for c, dt, s in zip(cases, t, res, strict=True):
            c.wall_s.append(float(dt))
            c.lib_rtf.append(float(s.real_time_factor))
    for c in cases:
        sim = c.figures["simulated_s"]
        c.figures.update(label=c.label, wall_ms=pct(c.wall_s) * 1e3, wall_p90_ms=pct(c.wall_s, 90) * 1e3,
                         rtf=sim / pct(c.wall_s), rtf_p90_wall=sim / pct(c.wall_s, 90), rtf_library=pct(c.lib_rtf))


def sim_rows(cases: Sequence[SimCase], repeats: int) -> list[Row]:
    sec = (f"3. tracking simulation at 1 kHz (step = control period = 1 ms), paper preset, default gains, {repeats} passes; "
           "RTF = simulated s / wall s; euler = semi-implicit Euler, FF = feed-forward")
    rows = []
    for c in cases:
        f = c.figures
        target = c.case == "paper case 2" and c.spec.integrator == "semi_implicit_euler"
        rows.append(Row(sec, f"RTF {c.label}", f["rtf"], "x", f">= {RTF_TARGET:g}x" if target else "",
                        bool(f["rtf"] >= RTF_TARGET) if target else None,
                        f"{f['simulated_s']:.3f} s simulated in {f['wall_ms']:.1f} ms (p90 wall: {f['rtf_p90_wall']:.1f}x); "
                        f"SimulationResult.real_time_factor {f['rtf_library']:.1f}x"))
    for c in cases:
        f = c.figures
        rows.append(Row(sec, f"attitude err max {c.label}", f["attitude_deg"], "deg", f"< {PAPER_ATTITUDE_DEG:g}° (paper)",
                        bool(f["attitude_deg"] < PAPER_ATTITUDE_DEG),
                        f"position error max {f['position_mm']:.3g} mm; brake impulse {f['brake_impulse']:.3g} N·m·s; "
                        f"longest saturation {f['saturation_s']:.3g} s"))
    return rows


# ------------------------------------------------------------------------------------ main
def plan_cases() -> tuple[dict[str, PlanResult], dict[str, float]]:
    plans, wall = {}, {}
    for name, path in CASES.items():
        t0 = time.perf_counter()
        plans[name] = plan(load_problem(path))
        wall[name] = time.perf_counter() - t0
    return plans, wall


def environment(args: argparse.Namespace, load0: tuple[float, ...], load1: tuple[float, ...], total: float,
                plan_s: dict[str, float]) -> dict[str, Any]:
    return {"mode": "quick" if args.quick else "full", "seed": args.seed, "python": platform.python_version(),
            "numpy": np.__version__, "pinocchio": pin.__version__, "machine": platform.machine(), "cpu_count": os.cpu_count(),
            "load_average": list(load0), "load_average_end": list(load1), "plan_s": plan_s, "total_s": total}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller run (6 random paths instead of 20, fewer passes)")
    ap.add_argument("--json", type=Path, metavar="PATH", help="also write the figures as JSON to PATH")
    ap.add_argument("--seed", type=int, default=2016, help="master seed of every random stream (default 2016)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    load0 = os.getloadavg()
    t_start = time.perf_counter()

    rows, rnea = rnea_section(cfg, args.seed)
    plans, plan_s = plan_cases()  # also the warm-up of the planner's kernels
    arm = Arm.paper()
    dyn_t = dynamics_of(arm, paper_dynamics(arm, viscous=VISCOUS, coulomb=COULOMB))
    paths = [*paper_paths(plans), *random_paths(arm, cfg.paths, args.seed)]
    for c in paths:
        set_limits(arm, dyn_t, c)
    time_paths(arm, dyn_t, paths, cfg.timing_repeats)
    pf = [path_figures(dyn_t, c) for c in paths]
    rows += timing_rows(pf, cfg.paths, cfg.timing_repeats)
    sims = sim_cases(plans)
    run_sims(dynamics_of(arm, paper_dynamics(arm)), plans, sims, cfg.sim_repeats)
    rows += sim_rows(sims, cfg.sim_repeats)

    load1 = os.getloadavg()
    total = time.perf_counter() - t_start
    header = [
        f"ftplan dynamics benchmark ({'quick' if args.quick else 'full'} run, seed {args.seed}): RNEA / ABA per sample, "
        "torque-limited timing, tracking simulation",
        f"machine: {platform.machine()}, {os.cpu_count()} CPUs, load average {' '.join(f'{x:.2f}' for x in load0)} -> "
        f"{' '.join(f'{x:.2f}' for x in load1)} (start -> end; shared and noisy: medians reported)",
        f"python {platform.python_version()}, numpy {np.__version__}, pinocchio {pin.__version__}",
        "plans (warm-up of the planner: " + ", ".join(f"{k} {v:.1f} s, {plans[k].reason}" for k, v in plan_s.items()) + ")",
    ]
    print_table(rows, header)
    print("\nper path (durations in s; b/f = bind / free; ratio b = bind's duration / its lower bound; util = max |τ|/limit "
          "recomputed with dyn.rnea; viol = samples x joints over a limit, loose + bind):")
    for line in path_table(pf):
        print(line)
    print(f"\nbenchmark wall time {total:.1f} s (after imports)")
    if args.json:
        doc = {"environment": environment(args, load0, load1, total, plan_s), "config": asdict(cfg),
               "rows": [asdict(r) for r in rows], "rnea": rnea, "paths": pf, "simulations": [c.figures for c in sims]}
        args.json.write_text(json.dumps(doc, indent=2, default=float) + "\n")
        print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
