"""Benchmark of the locked-arm straight line with its jerk-limited time parameterization.

What it measures, on the paper's arm (``Arm.paper()``), every motion planned by
``planner.pipeline.plan_line(arm, joint, q_start, T_goal, n=100)`` (path + timing + acceptance):

1. The paper's two trajectory cases.
   Case 1: joint 2 locked at 60°, q0 = [0, 60, 30, 10, -80, 30]° to the goal FK(qf),
   qf = [5, 60, 65, 10, -120, 90]°.
   Case 2: the arm executes [0, 30, 30, 10, -80, 30]° -> qf; joint 2 seizes at 52.0547°
   (``planner.failure.failure_stop``, the healthy joints stop jerk-limited), the grasp is chosen
   with |γ| <= 10° (``planner.grasp.choose_grasp``, ``q_ref`` = where the arm stopped), and the
   line runs from where the arm stopped to the chosen grasp pose.
2. Seeded random feasible lines over all six locked joints: q0 uniform in the joint limits (kept
   ``EDGE`` rad away from them), joint j locked at q0[j-1], the goal FK(q0 + d) with d on the five
   free joints of magnitude uniform in [0.15, 0.5] rad and random sign (so the goal lies on the
   start's branch). A sample whose line fails (``stage == "line"``: the locked arm cannot keep the
   line) is redrawn, and the draws are counted.

Per case: our duration, TOPP-RA alone (velocity and acceleration only), Ruckig point-to-point from
the start to the goal state, the lower bound LB = max of the two, ratio ours / LB, planning wall
time (``time.perf_counter`` around the whole ``plan_line`` call, median over repeated calls; the
library's per-stage ``timings`` as info), max tool deviation from the straight line (from the
verification), final pose error, attitude deviation max |γ_i| along the line (the paper: "< 2°"),
verified, jerk switches per second (the worst joint; ``planner.timing.smoothness``: a jump of the
jerk between consecutive samples by more than half the limit), jerk chatter (the worst joint's
median |jump| of the jerk between consecutive samples over the middle 80 % of the line, a fraction
of its limit: ``timing_recheck.chatter``; the switches count only jumps over half the limit and
missed the pulsing of the LP's plain average), and with ``--optimum`` the ratio to an NLP's
estimate of the jerk-limited optimum along the path (``timing_optimum``: a few seconds a line). Aggregates over the random lines
that were planned and verified (the failed ones are counted by stage and listed with a repro, so
one failure never turns a median into nan): median, p90 and max ratio (targets: median <= 1.05 and
p90 <= 1.10, ftplan issue 21 item 6), wall time median and p90 (target <= 100 ms; the timing stage's
median <= 30 ms), fraction verified, the worst deviation and pose error,
limit utilizations and the locked joint's motion, both from the verification figures and re-checked
here directly from the trajectory arrays (numpy only: limits on q, qd, qdd, qddd at every sample and
on difference quotients, relative 1e-6; the trapezoid rule of the samples against their own peak
velocity and acceleration, to the timing's resolution tolerances; the locked column bit-exact with
zero derivatives; numpy FK of the samples against the straight segment and the goal pose).

Every code path is called once before any timing (warm-up: numba compile / cache load, toppra and
casadi imports). Timed calls are interleaved passes over all cases, so a burst of load on this
shared, noisy 2-core machine hits every case alike; medians and p90 are reported. Nothing is
asserted: the script prints a table (PASS/MISS against the issue's targets; the chatter's: p90 at most
2 % of a limit), a per-case table and
every failed case (timing or verification, or the direct re-check) as a copy-paste repro,
optionally writes JSON, and exits 0 unless it crashes.

First, the same script of ``--reference`` (a git revision, default main; '' for none) runs on the
same machine in the same invocation (``timing_reference``), and every headline figure is printed
beside its reference with its target and whether it is met.

Measured on the branch lineratio against main eefc2cd (full run, 51 lines verified in both, load
~3.5 on 2 shared cores), reference -> now: ratio median 1.154 -> 1.144, p90 1.220 -> 1.194, max
1.599 -> 1.417 (the quick run's 15: 1.169 -> 1.145 and 1.214 -> 1.190); timing stage median 52.9 ->
38.7 ms, p90 68.5 -> 45.3 ms (CPU time of time_parameterize alone on the 60 lines: 31.2 -> 25.8
ms median); jerk switches per second median 1.34 -> 1.35, p90 2.45 -> 2.67, max 23.9 -> 23.3; the
paper's cases 2.124 s and 0.940 s unchanged; no line longer. Targets 1.05 / 1.10 / 30 ms not met.
The 1.05 is out of reach of any timing against this bound: on 7 lines a time-domain NLP (ipopt,
250 steps, limits at the steps, casadi) of the jerk-limited optimum along the path lasts
1.05-1.19 x LB (median 1.12; TOPP-RA, the bound on most lines, ignores the jerk), and ours lasts
1.02-1.06 x that optimum.

Measured on the branch jerksmooth against main b073394 (full run with --optimum, the same 51 lines
verified in both, load ~1.5-3 on 2 shared cores), reference -> now: jerk chatter median 0.0127 ->
0.0072, p90 0.0240 -> 0.0123 (target 0.02 met), max 0.185 -> 0.024; jerk switches per second median
1.35 -> 0.63, max 23.3 -> 2.45; paper case 2's line 0.940 -> 0.936 s, its chatter 0.058 -> 0.0037
(joint 1: 0.058 -> 0.002); paper case 1 2.124 s unchanged; ratio median 1.144 -> 1.144, p90 1.194 ->
1.194, max 1.417 -> 1.414; no line longer. Timing stage median 24.4 -> 25.6 ms in a run against
de4c781 (the same timing code; in this one 24.5 -> 38.3 ms, another bench loading the machine during
its second half); the timing's CPU time on the 62 lines, main and this branch alternated twice: 34.4
/ 22.8 ms against 25.7 / 24.4 ms median. The NLP's optimum lasts 1.115 x LB (median; p90 1.163,
range 1.000-1.208; 15 of the 51 lines within 1.05 x), ours 1.019 x it (p90 1.029; 1.17 on random j3
#10): matching the estimate on every line would give a median ratio of 1.115, so the 1.05 / 1.10
targets stay MISS against this bound (the estimate is local and held at the steps only: evidence,
not a proof). The valid jerk-reach bound (timing_optimum.jerk_reach_bound) raises LB on 38 of the 51
lines (median x1.041, max x1.092): against max(LB, it) ours lasts 1.079 (median; p90 1.162) and the
NLP's optimum 1.060; it proves ours / LB > 1.05 for any timing on 17 of the lines (not on half of
them: no proof that the median target is out of reach).

Run from the repository root::

    python bench/timing_bench.py [--quick] [--json out.json] [--seed N] [--reference REV] [--optimum]
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import json
import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench/: the shared helpers of ik_bench
from ik_bench import Row, fraction, print_table, rng_for, timed
from timing_optimum import estimate_optimum, optimum_rows
from timing_recheck import CHATTER_MIDDLE, DEV_TOL, LIMIT_REL, POSE_TOL, recheck
from timing_reference import CHATTER_P90, RATIO_MEDIAN, RATIO_P90, TIMING_MS, compare, run_reference

from planner.core.results import PlanResult
from planner.stages.failure import failure_stop
from planner.stages.grasp import Envelope, choose_grasp
from planner.stages.pipeline import plan_line
from planner.timing import JERK_SWITCH_FRACTION, TimingOptions
from robot import Arm
from robot.core.errors import InputError

JOINTS = range(1, 7)
DEG = math.pi / 180.0
#: Interior waypoints of every line (paper eq. 19).
N_POINTS = 100
#: Random starts stay this far inside the position limits [rad] (away from ±180°).
EDGE = 0.3
#: Magnitude range of the goal's perturbation of each free joint [rad].
PERTURB = (0.15, 0.5)
#: Targets (ftplan issue 21, item 6): ratio ours / LB median and p90 over the random lines, the
#: timing stage's median [ms] (timing_reference); the whole plan_line's median [ms].
RATIO_TARGET, RATIO_P90_TARGET, TIMING_TARGET_MS = RATIO_MEDIAN, RATIO_P90, TIMING_MS
WALL_TARGET_MS = 100.0
#: The paper's attitude deviation along the line [deg] ("< 2°").
PAPER_ATTITUDE_DEG = 2.0

CASE1_Q0 = np.array([0, 60, 30, 10, -80, 30]) * DEG
CASE2_Q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG
QF = np.array([5, 60, 65, 10, -120, 90]) * DEG
CASE2_LOCK = 52.0547 * DEG
#: |γ| <= 10° at the paper's printed precision: the exact root is -10.0000148° (52.0547° is itself rounded).
CASE2_GAMMA = (-10.0001 * DEG, 10.0001 * DEG)


@dataclass(frozen=True)
class Config:
    per_joint: int  # random feasible lines per locked joint
    repeats: int  # timed passes over every case (each call pooled)
    max_draws: int  # give up on a joint after this many samples


FULL = Config(per_joint=10, repeats=5, max_draws=400)
QUICK = Config(per_joint=3, repeats=2, max_draws=120)


@dataclass
class Case:
    """One planned line and what was measured on it."""

    name: str
    joint: int
    q0: np.ndarray
    T_goal: np.ndarray
    q_goal: np.ndarray | None = None  # the joint vector the goal was made from (random cases)
    result: PlanResult | None = None
    wall_s: list[float] = field(default_factory=list)
    stage_s: dict[str, list[float]] = field(default_factory=dict)
    check: dict[str, float] = field(default_factory=dict)  # the bench's own re-check
    check_failures: list[str] = field(default_factory=list)


# ------------------------------------------------------------------------------------ helpers
def ms(t: Sequence[float] | np.ndarray, pct: float = 50.0) -> float:
    return float(np.percentile(np.asarray(t, float), pct) * 1e3) if len(t) else float("nan")


def version(pkg: str) -> str:
    try:
        return md.version(pkg)
    except md.PackageNotFoundError:
        return "absent"


def arr(x: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(v)) for v in x) + "]"


def repro(case: Case) -> str:
    if case.q_goal is not None:
        goal = f"arm.fk(np.array({arr(case.q_goal)}))"
    else:
        goal = f"np.array({case.T_goal.tolist()!r})"
    return (f"python -c \"import numpy as np; from robot import Arm; from planner.stages.pipeline import plan_line; arm = Arm.paper(); "
            f"r = plan_line(arm, {case.joint}, np.array({arr(case.q0)}), {goal}, n={N_POINTS}); "
            f"print(r.success, r.stage, r.reason)\"")


def failed(case: Case) -> bool:
    return case.result is None or not case.result.success or bool(case.check_failures)


# ------------------------------------------------------------------------------------ the cases
def paper_cases(arm: Arm) -> tuple[list[Case], dict[str, Any]]:
    """Case 1 and case 2 (failure stop and grasp choice done here, timed as info)."""
    info: dict[str, Any] = {}
    c1 = Case("paper case 1", 2, CASE1_Q0.copy(), arm.fk(QF))
    t0 = time.perf_counter()
    fs = failure_stop(arm, CASE2_Q0, QF, 2, at_angle=CASE2_LOCK)
    info["failure_stop_s"] = time.perf_counter() - t0
    info["failure_stop"] = fs.reason
    t0 = time.perf_counter()
    grasp = choose_grasp(arm, arm.fk(QF), 2, CASE2_LOCK, envelope=Envelope(gamma_range=CASE2_GAMMA), q_ref=fs.q_stopped)
    info["choose_grasp_s"] = time.perf_counter() - t0
    info["grasp_success"] = bool(grasp.success)
    info["grasp_reason"] = grasp.reason
    cases = [c1]
    if fs.success and grasp.success:
        info["grasp_gamma_deg"] = math.degrees(grasp.winner.gamma)
        cases.append(Case("paper case 2", 2, np.asarray(fs.q_stopped, float).copy(), np.asarray(grasp.winner.pose, float)))
    return cases, info


def random_cases(arm: Arm, cfg: Config, seed: int) -> tuple[list[Case], dict[int, dict[str, Any]]]:
    """Per locked joint: draw samples until ``per_joint`` lines pass the line stage (or ``max_draws``)."""
    lo, hi = arm.q_min + EDGE, arm.q_max - EDGE
    cases: list[Case] = []
    draws: dict[int, dict[str, Any]] = {}
    for j in JOINTS:
        rng = rng_for(seed, 1, j)
        d = {"draws": 0, "line_failed": 0, "input_error": 0, "messages": []}
        got = 0
        while got < cfg.per_joint and d["draws"] < cfg.max_draws:
            d["draws"] += 1
            q0 = rng.uniform(lo, hi)
            step = rng.uniform(*PERTURB, size=6) * rng.choice([-1.0, 1.0], size=6)
            step[j - 1] = 0.0
            qg = q0 + step
            out = (qg > arm.q_max - 1e-9) | (qg < arm.q_min + 1e-9)
            qg[out] = q0[out] - step[out]
            case = Case(f"random j{j} #{got + 1}", j, q0, arm.fk(qg), q_goal=qg)
            try:
                r = plan_line(arm, j, q0, case.T_goal, n=N_POINTS)
            except InputError as exc:  # e.g. a start pose off its own IK solutions: not a line to plan
                d["input_error"] += 1
                if len(d["messages"]) < 3:
                    d["messages"].append(f"{exc} | {repro(case)}")
                continue
            if r.stage == "path":
                d["line_failed"] += 1
                continue
            case.result = r
            cases.append(case)
            got += 1
        d["accepted"] = got
        draws[j] = d
    return cases, draws


def warm_up(arm: Arm, seed: int) -> float:
    """Every code path once before timing; returns the time it took [s]."""
    t0 = time.perf_counter()
    plan_line(arm, 2, CASE1_Q0, arm.fk(QF), n=N_POINTS)
    fs = failure_stop(arm, CASE2_Q0, QF, 2, at_angle=CASE2_LOCK)
    choose_grasp(arm, arm.fk(QF), 2, CASE2_LOCK, envelope=Envelope(gamma_range=CASE2_GAMMA), q_ref=fs.q_stopped)
    rng = rng_for(seed, 999)
    for j in JOINTS:
        q0 = rng.uniform(arm.q_min + EDGE, arm.q_max - EDGE)
        qg = q0 + 0.2 * (np.arange(6) != j - 1)
        try:
            plan_line(arm, j, q0, arm.fk(qg), n=N_POINTS)
        except InputError:
            pass
    return time.perf_counter() - t0


def time_cases(arm: Arm, cfg: Config, cases: Sequence[Case]) -> None:
    """Interleaved timed passes over every case; the first pass's result is kept where none is."""
    for _ in range(cfg.repeats):
        t, res = timed(lambda c: plan_line(arm, c.joint, c.q0, c.T_goal, n=N_POINTS), cases)
        for c, dt, r in zip(cases, t, res, strict=True):
            c.wall_s.append(float(dt))
            for k, v in r.stage_times.items():
                c.stage_s.setdefault(k, []).append(v)
            if c.result is None:
                c.result = r


# ------------------------------------------------------------------------------------ figures
def figures(case: Case) -> dict[str, Any]:
    r = case.result
    tm, ver = r.timing, r.acceptance
    vf = ver.figures if ver is not None else {}
    nan = float("nan")
    return {
        "name": case.name, "joint": case.joint, "success": bool(r.success), "stage": r.stage,
        "duration": tm.duration if tm is not None and tm.success else nan,
        "toppra": tm.toppra_duration if tm is not None else nan,
        "ruckig_p2p": tm.ruckig_p2p_duration if tm is not None else nan,
        "lb": tm.lower_bound if tm is not None else nan,
        "ratio": tm.ratio if tm is not None and tm.success else nan,
        "scheme": "+".join(x.scheme for x in tm.segments) if tm is not None else "",
        "wall_ms": ms(case.wall_s), "wall_p90_ms": ms(case.wall_s, 90),
        "stage_ms": {k: ms(v) for k, v in case.stage_s.items()},
        "dev_mm": (vf.get("path_deviation") or nan) * 1e3,
        "pose_pos": vf.get("goal_position_error") or nan, "pose_rot": vf.get("goal_orientation_error") or nan,
        "attitude_deg": math.degrees(r.path.line.attitude_deviation) if r.path is not None else nan,
        "verified": bool(ver is not None and ver.ok),
        "util_v": vf.get("velocity_utilization", nan), "util_a": vf.get("acceleration_utilization", nan),
        "util_j": vf.get("jerk_utilization", nan),
        "util_fd": max(vf.get(f"{n}_utilization_fd", nan) for n in ("velocity", "acceleration", "jerk")),
        "locked_motion": vf.get("locked_joint_motion", nan),
        "switch_rate": case.check.get("jerk_switch_rate", nan),
        "chatter": case.check.get("jerk_chatter", nan),
        "optimum": case.check.get("optimum", nan), "optimum_raw": case.check.get("optimum_raw", nan),
        "optimum_util": case.check.get("optimum_util", nan), "jerk_bound": case.check.get("jerk_bound", nan),
        "check": dict(case.check), "check_failures": list(case.check_failures),
        "failures": list(ver.failures) if ver is not None else [], "reason": r.reason,
    }


def paper_rows(case: Case, f: dict[str, Any], info: dict[str, Any]) -> list[Row]:
    sec = f"1. {case.name}  joint 2 locked at {math.degrees(case.q0[1]):.4f}°, n = {N_POINTS}"
    pose = max(f["pose_pos"], f["pose_rot"], f["check"].get("goal_position_error", 0.0), f["check"].get("goal_orientation_error", 0.0))
    att = f["attitude_deg"]
    rows = [
        Row(sec, "duration (ours, jerk-limited)", f["duration"], "s", note=f"scheme {f['scheme']}"),
        Row(sec, "TOPP-RA alone (v, a only)", f["toppra"], "s"),
        Row(sec, "Ruckig point-to-point", f["ruckig_p2p"], "s"),
        Row(sec, "LB = max(TOPP-RA, Ruckig p2p)", f["lb"], "s"),
        Row(sec, "ratio ours / LB", f["ratio"], "",
            note=f"the targets {RATIO_TARGET:g} (median) and {RATIO_P90_TARGET:g} (p90) are over the random lines"),
        *([Row(sec, "ratio ours / NLP optimum (--optimum)", f["duration"] / f["optimum"], "",
               note=f"the estimate {f['optimum']:.4f} s = {f['optimum'] / f['lb']:.4f} x LB (raw {f['optimum_raw']:.4f} s); "
                    f"the jerk-reach bound {f['jerk_bound']:.4f} s")]
          if math.isfinite(f["optimum"]) else []),
        Row(sec, "planning wall time median", f["wall_ms"], "ms", f"<= {WALL_TARGET_MS:g} ms", bool(f["wall_ms"] <= WALL_TARGET_MS),
            f"p90 {f['wall_p90_ms']:.3g} ms; " + ", ".join(f"{k} {v:.3g}" for k, v in f["stage_ms"].items()) + " ms"),
        Row(sec, "jerk switches per second (worst joint)", f["switch_rate"], "1/s", note=SWITCH_NOTE),
        Row(sec, "jerk chatter (worst joint)", f["chatter"], "x limit", f"<= {CHATTER_P90:g}", bool(f["chatter"] <= CHATTER_P90),
            CHATTER_NOTE),
        Row(sec, "max path deviation", f["dev_mm"], "mm", f"<= {DEV_TOL * 1e3:g} mm", bool(f["dev_mm"] <= DEV_TOL * 1e3),
            f"re-check {f['check'].get('path_deviation', float('nan')) * 1e3:.3g} mm"),
        Row(sec, "final pose error (max of m, rad)", pose, "", f"<= {POSE_TOL:g}", bool(pose <= POSE_TOL),
            f"verify {f['pose_pos']:.3g} m, {f['pose_rot']:.3g} rad; re-check included"),
        Row(sec, "attitude deviation max |γ_i| along the line", att, "deg",
            note=f"paper: < {PAPER_ATTITUDE_DEG:g}°; ours is {'within' if att < PAPER_ATTITUDE_DEG else 'above'} it"),
        Row(sec, "verified (verify + direct re-check)", 100.0 * (f["verified"] and not f["check_failures"]), "%", "= 100%",
            bool(f["verified"] and not f["check_failures"]), "; ".join(f["failures"] + f["check_failures"])),
    ]
    if case.name == "paper case 2":
        rows += [
            Row(sec, "  grasp γ chosen (|γ| <= 10°) (info)", info.get("grasp_gamma_deg", float("nan")), "deg",
                note="envelope ±10.0001°: the exact root is -10.0000148° since the 52.0547° lock is itself rounded, "
                     "so ±10° is stated at the paper's printed precision"),
            Row(sec, "  failure_stop (info)", info["failure_stop_s"] * 1e3, "ms", note=info["failure_stop"]),
            Row(sec, "  choose_grasp (info)", info["choose_grasp_s"] * 1e3, "ms", note="not part of the planning time"),
        ]
    return rows


#: What a jerk switch is (planner.timing.smoothness), for the notes.
SWITCH_NOTE = (f"a switch: |jerk[k+1] - jerk[k]| > {JERK_SWITCH_FRACTION:g} x the joint's jerk limit between consecutive samples; "
               "per second of the trajectory (at least 1 s)")


#: What the chatter is (timing_recheck.chatter), for the notes.
CHATTER_NOTE = (f"the median of |jerk[k+1] - jerk[k]| / the joint's jerk limit over consecutive samples in the middle "
                f"{CHATTER_MIDDLE:g} of the line; a smooth jerk ~0.01, the LP's plain average up to 0.18")


def median_p90(vals: Any) -> tuple[float, float, float, int]:
    """Median, p90 and max of the finite values, and how many there are (nan when none)."""
    v = np.asarray([x for x in vals if np.isfinite(x)], float)
    if not v.size:
        return float("nan"), float("nan"), float("nan"), 0
    return float(np.median(v)), float(np.percentile(v, 90)), float(v.max()), int(v.size)


def failures_by_stage(bad: Sequence[dict[str, Any]]) -> dict[str, int]:
    """How many of the failed cases ``bad`` failed at each stage (``re-check``: the bench's own)."""
    out: dict[str, int] = {}
    for f in bad:
        key = str(f["stage"]) if not f["success"] else "re-check"
        out[key] = out.get(key, 0) + 1
    return out


def safety(fs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Worst limit, deviation, pose and locked-joint figures over the cases ``fs`` (verify and re-check)."""
    nan = float("nan")

    def worst(vals: Any, fn: Any = max) -> float:
        vals = [v for v in vals if np.isfinite(v)]
        return float(fn(vals)) if vals else nan

    out: dict[str, Any] = {
        "dev": worst(f["dev_mm"] for f in fs),
        "dev_chk": worst(f["check"].get("path_deviation", nan) * 1e3 for f in fs),
        "pose_v": worst(max(f["pose_pos"], f["pose_rot"]) for f in fs),
        "pose_c": worst(max(f["check"].get("goal_position_error", nan), f["check"].get("goal_orientation_error", nan)) for f in fs),
        "room": worst((f["check"].get("position_room_rel", nan) for f in fs), min),
        "locked": worst(f["locked_motion"] for f in fs),
        "moves": sum(bool(f["check"].get("locked_joint_moves", 0.0)) for f in fs),
        "fd": worst(f["check"].get(f"{k}_utilization_fd", nan) for f in fs for k in ("velocity", "acceleration", "jerk")),
        "incons_v": worst(f["check"].get("velocity_inconsistency", nan) for f in fs),
        "incons_a": worst(f["check"].get("acceleration_inconsistency", nan) for f in fs),
        "samples": worst((f["check"].get("samples", nan) for f in fs), min),
    }
    out["pose"] = worst([out["pose_v"], out["pose_c"]])
    for k in ("util_v", "util_a", "util_j", "util_fd"):
        out[k] = worst(f[k] for f in fs)
    for k in ("velocity", "acceleration", "jerk"):
        out[k] = worst(f["check"].get(f"{k}_utilization", nan) for f in fs)
    out["util_max"] = worst([out[k] for k in ("util_v", "util_a", "util_j", "util_fd", "velocity", "acceleration", "jerk", "fd")])
    return out


def aggregate_rows(cases: Sequence[Case], fs: Sequence[dict[str, Any]], draws: dict[int, dict[str, Any]], quick: bool) -> list[Row]:
    n = len(cases)
    sec = f"2. random feasible lines  {n} lines over locked joints 1..6, n = {N_POINTS}"
    drawn = sum(d["draws"] for d in draws.values())
    line_failed = sum(d["line_failed"] for d in draws.values())
    input_err = sum(d["input_error"] for d in draws.values())
    passed = [bool(f["verified"] and not f["check_failures"]) for f in fs]   # planned, verified, re-checked
    good = [f for f, ok in zip(fs, passed, strict=True) if ok]
    bad = [f for f, ok in zip(fs, passed, strict=True) if not ok]
    med_ratio, p90_ratio, max_ratio, n_ratio = median_p90(f["ratio"] for f in good)
    wall_ok = np.concatenate([c.wall_s for c, ok in zip(cases, passed, strict=True) if ok]) if good else np.zeros(0)
    wall = np.concatenate([c.wall_s for c in cases]) if cases else np.zeros(0)
    keys = list(dict.fromkeys(k for c in cases for k in c.stage_s))
    stages = {k: np.concatenate([c.stage_s.get(k, []) for c in cases]) for k in keys}
    verified = np.array(passed, dtype=bool)
    # limits, deviation, pose, locked joint: over the trajectories plan_line returned (success); the
    # trajectories it refused (failed verification) are shown beside them in the notes
    sr = safety([f for f in fs if f["success"]])
    su = safety([f for f in fs if not f["success"] and "position_room_rel" in f["check"]])
    n_ret, n_unret = sum(f["success"] for f in fs), sum(not f["success"] and "position_room_rel" in f["check"] for f in fs)

    def unret(key: str, fmt: str) -> str:
        return f"; the {n_unret} refused (failed verification): {format(su[key], fmt)}" if n_unret else ""

    med_att, _, max_att, n_att = median_p90(f["attitude_deg"] for f in fs)
    med_sw, p90_sw, max_sw, n_sw = median_p90(f["switch_rate"] for f in good)
    med_ch, p90_ch, max_ch, n_ch = median_p90(f["chatter"] for f in good)
    opt_rows = [Row(sec, *r) for r in optimum_rows(good)]
    per_joint = ", ".join(f"j{j} {d['accepted']}/{d['draws']}" for j, d in draws.items())
    med_wall = ms(wall_ok)
    schemes: dict[str, int] = {}
    for f in good:
        schemes[f["scheme"]] = schemes.get(f["scheme"], 0) + 1
    by_stage = failures_by_stage(bad)
    over = f"over the {len(good)} of {n} lines planned and verified ({len(bad)} failed: listed below)"
    return [
        Row(sec, "lines planned (passed the line stage)", float(n), "", "" if quick else ">= 50", None if quick else n >= 50,
            f"accepted/drawn per joint: {per_joint}" + ("; quick run: the full run plans >= 50" if quick else "")),
        Row(sec, "samples drawn", float(drawn), "",
            note=f"redrawn: {line_failed} failed at the line stage, {input_err} raised InputError"),
        Row(sec, "lines failed (planning, verification or re-check)", float(len(bad)), "", "= 0", not bad,
            ", ".join(f"{v} at {k}" for k, v in sorted(by_stage.items())) or "none"),
        Row(sec, "ratio ours / LB median", med_ratio, "", f"<= {RATIO_TARGET:g}", bool(med_ratio <= RATIO_TARGET),
            f"{over}; p90 {p90_ratio:.4g}; {n_ratio} with a ratio"),
        Row(sec, "ratio ours / LB p90", p90_ratio, "", f"<= {RATIO_P90_TARGET:g}", bool(p90_ratio <= RATIO_P90_TARGET), over),
        Row(sec, "ratio ours / LB max", max_ratio, "",
            note="schemes: " + ", ".join(f"{k or '-'} {v}" for k, v in sorted(schemes.items()))),
        Row(sec, "planning wall time median", med_wall, "ms", f"<= {WALL_TARGET_MS:g} ms", bool(med_wall <= WALL_TARGET_MS),
            f"{len(wall_ok)} calls pooled ({len(good)} planned and verified lines x passes); line + timing + verification; "
            f"all {len(wall)} calls: median {ms(wall):.3g} ms"),
        Row(sec, "planning wall time p90", ms(wall_ok, 90), "ms",
            note=f"max {ms(wall_ok, 100):.3g} ms; all calls p90 {ms(wall, 90):.3g} ms"),
        Row(sec, "jerk switches per second median (worst joint)", med_sw, "1/s",
            note=f"p90 {p90_sw:.3g}, max {max_sw:.3g}, over {n_sw} lines; {SWITCH_NOTE}"),
        Row(sec, "jerk chatter p90 (worst joint)", p90_ch, "x limit", f"<= {CHATTER_P90:g}", bool(p90_ch <= CHATTER_P90),
            f"median {med_ch:.3g}, max {max_ch:.3g}, over {n_ch} lines; {CHATTER_NOTE}"),
        *opt_rows,
        *[Row(sec, f"  of which {k} median", ms(v), "ms", f"<= {TIMING_TARGET_MS:g} ms" if k == "timing" else "",
              bool(ms(v) <= TIMING_TARGET_MS) if k == "timing" else None, f"p90 {ms(v, 90):.3g} ms") for k, v in stages.items()],
        Row(sec, "verified (verify + direct re-check)", 100.0 * fraction(verified), "%", "= 100%", bool(verified.all()) if n else False,
            f"{int(verified.sum())} of {n}"),
        Row(sec, "max path deviation", sr["dev"], "mm", f"<= {DEV_TOL * 1e3:g} mm", bool(max(sr["dev"], sr["dev_chk"]) <= DEV_TOL * 1e3),
            f"over the {n_ret} returned; re-check {sr['dev_chk']:.3g} mm" + unret("dev", ".3g")),
        Row(sec, "max final pose error (m or rad)", sr["pose"], "", f"<= {POSE_TOL:g}", bool(sr["pose"] <= POSE_TOL),
            f"verify {sr['pose_v']:.3g}, re-check {sr['pose_c']:.3g}" + unret("pose", ".3g")),
        Row(sec, "max limit utilization (every sample, every kind)", sr["util_max"], "x limit", f"<= 1 + {LIMIT_REL:g}",
            bool(sr["util_max"] <= 1.0 + LIMIT_REL and sr["room"] >= -LIMIT_REL),
            f"verify: v {sr['util_v']:.7f}, a {sr['util_a']:.7f}, j {sr['util_j']:.7f}, diff. quotients {sr['util_fd']:.7f}; "
            f"re-check: v {sr['velocity']:.7f}, a {sr['acceleration']:.7f}, j {sr['jerk']:.7f}, "
            f"diff. quotients {sr['fd']:.7f}"),
        Row(sec, "max trapezoid miss of the samples, velocity", 100 * sr["incons_v"], "% of peak",
            f"<= {100 * TimingOptions().max_velocity_inconsistency:g}%",
            bool(sr["incons_v"] <= TimingOptions().max_velocity_inconsistency),
            f"|dq/h - (qd_k + qd_k+1)/2| over the peak |qd|; acceleration {100 * sr['incons_a']:.3g} % "
            f"(<= {100 * TimingOptions().max_acceleration_inconsistency:g} %); fewest samples {sr['samples']:.0f}"),
        Row(sec, "min position room (fraction of the joint range)", sr["room"], "", f">= -{LIMIT_REL:g}", bool(sr["room"] >= -LIMIT_REL),
            "re-check from the samples" + unret("room", ".3g")),
        Row(sec, "locked joint motion (max over lines)", sr["locked"], "rad", "= 0 bit-exact",
            bool(sr["locked"] == 0.0 and sr["moves"] == 0),
            f"re-check: {sr['moves']} lines with the locked column not bit-exact or nonzero derivatives" + unret("moves", "d")),
        Row(sec, "attitude deviation max |γ_i| median (info)", med_att, "deg",
            note=f"max {max_att:.3g}°, over the {n_att} lines with a path; paper's cases: < 2°"),
    ]


def case_table(fs: Sequence[dict[str, Any]]) -> list[str]:
    head = (f"  {'case':<16} {'j':>1} {'dur s':>7} {'TOPPRA':>7} {'Ruckig':>7} {'LB s':>7} {'ratio':>6} {'wall ms':>8} "
            f"{'dev mm':>8} {'pose err':>9} {'att deg':>7} {'sw/s':>5} {'chat':>6} {'ok':<3} scheme")
    lines = [head]
    for f in fs:
        pose = max(f["pose_pos"], f["pose_rot"])
        lines.append(f"  {f['name']:<16} {f['joint']:>1} {f['duration']:>7.3f} {f['toppra']:>7.3f} {f['ruckig_p2p']:>7.3f} "
                     f"{f['lb']:>7.3f} {f['ratio']:>6.3f} {f['wall_ms']:>8.1f} {f['dev_mm']:>8.1e} {pose:>9.1e} "
                     f"{f['attitude_deg']:>7.3f} {f['switch_rate']:>5.1f} {f['chatter']:>6.4f} "
                     f"{'yes' if f['verified'] and not f['check_failures'] else 'NO':<3} {f['scheme']}")
    return lines


# ------------------------------------------------------------------------------------ main
def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller run (3 random lines per joint instead of 10, 2 timed passes)")
    ap.add_argument("--json", type=Path, metavar="PATH", help="also write the figures as JSON to PATH")
    ap.add_argument("--optimum", action="store_true",
                    help="also estimate each line's jerk-limited optimum (timing_optimum: an NLP, a few s per line)")
    ap.add_argument("--seed", type=int, default=2016, help="master seed of every random stream (default 2016)")
    ap.add_argument("--reference", default=os.environ.get("TIMING_BENCH_REFERENCE", "main"), metavar="REV",
                    help="the git revision run first, in this same invocation, for every figure's reference (default main; '' none)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    ref = run_reference(args.reference, args.quick, args.seed) if args.reference else None

    arm = Arm.paper()
    load0 = os.getloadavg()
    t_start = time.perf_counter()
    warm_s = warm_up(arm, args.seed)

    papers, info = paper_cases(arm)
    randoms, draws = random_cases(arm, cfg, args.seed)
    time_cases(arm, cfg, [*papers, *randoms])
    for c in (*papers, *randoms):
        recheck(arm, c)
        if args.optimum:
            estimate_optimum(arm, c)
    pf = [figures(c) for c in papers]
    rf = [figures(c) for c in randoms]

    rows: list[Row] = []
    for c, f in zip(papers, pf, strict=True):
        rows += paper_rows(c, f, info)
    if len(papers) < 2:
        rows.append(Row("1. paper case 2", "planned", 0.0, "", "planned", False,
                        f"failure stop or grasp failed: {info.get('failure_stop')}; {info.get('grasp_reason')}"))
    rows += aggregate_rows(randoms, rf, draws, args.quick)

    load1 = os.getloadavg()
    header = [
        (f"ftplan timing benchmark ({'quick' if args.quick else 'full'} run, seed {args.seed}) on Arm.paper(): "
         f"plan_line(arm, joint, q0, T_goal, n={N_POINTS}) = line + timing + verification"),
        (f"random lines: {cfg.per_joint} per locked joint x 6; q0 ~ U[q_min + {EDGE}, q_max - {EDGE}], joint j locked at q0[j-1], "
         f"goal FK(q0 + d), |d_i| ~ U{list(PERTURB)} rad with random sign on the free joints; {cfg.repeats} timed passes"),
        (f"machine: {platform.machine()}, {os.cpu_count()} CPUs, numba threads {numba.get_num_threads()}, load average "
         f"{' '.join(f'{x:.2f}' for x in load0)} -> {' '.join(f'{x:.2f}' for x in load1)} "
         "(start -> end; shared and noisy: medians reported)"),
        (f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, toppra {version('toppra')}, "
         f"ruckig {version('ruckig')}, scipy {version('scipy')}, casadi {version('casadi')}"),
        f"warm-up (every code path once before timing: numba compile / cache load, imports): {warm_s:.2f} s",
    ]
    print_table(rows, header)
    print("\nper case (durations in s; dev = max tool deviation from the line; pose err = max of goal position [m] and "
          "orientation [rad] error; att = max |γ_i|):")
    for line in case_table([*pf, *rf]):
        print(line)

    failures: list[str] = []
    for c, f in zip([*papers, *randoms], [*pf, *rf], strict=True):
        if failed(c):
            why = "; ".join(([f"stage {f['stage']}: {f['reason']}"] if not f["success"] else []) + f["check_failures"])
            failures += [f"{c.name} (joint {c.joint}): {why}", f"  {repro(c)}"]
    print("\nfailed cases (timing, verification or the direct re-check), copy-paste repro:" if failures else "\nfailed cases: none")
    for line in failures:
        print(f"  {line}")
    notes = [m for d in draws.values() for m in d["messages"]]
    if notes:
        print("\nsamples that raised InputError (redrawn; first few per joint):")
        for m in notes:
            print(f"  {m}")
    total = time.perf_counter() - t_start
    print(f"\nbenchmark wall time {total:.1f} s (after imports)")
    env = {"mode": "quick" if args.quick else "full", "seed": args.seed, "python": platform.python_version(),
           "numpy": np.__version__, "numba": numba.__version__, "toppra": version("toppra"), "ruckig": version("ruckig"),
           "scipy": version("scipy"), "casadi": version("casadi"), "machine": platform.machine(), "cpu_count": os.cpu_count(),
           "numba_threads": numba.get_num_threads(), "load_average": list(load0), "load_average_end": list(load1),
           "warm_up_s": warm_s, "total_s": total}
    doc = {"environment": env, "config": asdict(cfg), "rows": [asdict(r) for r in rows], "paper_info": info,
           "cases": [*pf, *rf], "draws": draws, "failures": failures}
    if ref is not None:
        print("\n".join(compare(ref[0], json.loads(json.dumps(doc, default=float)), f"{args.reference} ({ref[1]})")))
    if args.json:
        args.json.write_text(json.dumps(doc, indent=2, default=float) + "\n")
        print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
