"""Arms benchmark: IK per family, the general 6R solver, EAIK, and the γ roots two ways.

What it measures, in one run, on poses made by FK of seeded uniform random joint vectors in
[-π, π]^6 (so the original q is a known solution):

1. Per arm (the paper's arm, the PUMA 560 as published, a KUKA-like table with reversed joints —
   all "opw" —, the UR5 from its DH table and from its URDF — "ur" —, and a random 6R arm —
   "general"): ``arm.ik(T)`` latency (median, p90 µs), ``arm.ik_batch(T)`` throughput (poses/s),
   how often the original q is among the solutions, the worst FK error and the solution counts.
2. The general solver on 100 random 6R arms × 10 poses: latency per pose (median, p90; target
   p90 ≤ 1 ms for all 16), each pose timed in three passes over the whole set and its least time
   taken (the first pass's figures beside it) and planted-solution rate, against the multi-start damped least squares it
   replaces (``robot.ik_numeric.numeric_ik``, 48 starts) on the same poses: its latency and how many
   of the general solver's solutions it finds.
3. EAIK (``pip install eaik``, a bench-only dependency) where it applies (paper, PUMA, UR5): its
   ``IK`` latency on the same poses, timed call for call interleaved with ``arm.ik`` (target: ours ≤ 1.5×
   EAIK's and ≤ 6 µs), and whether it finds the same solution set.
4. Every γ root of a target: the virtual-joint 6R chain (``robot.gamma_virtual``) against the γ
   sweep (``LockedArm.solve_gamma``), same targets (each joint locked, 5 targets a joint), per
   target ms and the roots missed / extra of one against the other.

Every solver is called once before timing. Medians and p90 are reported; nothing is asserted.

Run from the repository root::

    python bench/arms_bench.py [--quick] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robot import Arm
from robot.fault.virtual import VirtualChain
from robot.ik.numeric import numeric_ik
from robot.model.spatial import pose_error

D = math.pi / 180
ROOT = Path(__file__).resolve().parents[1]
PUMA = [(0, 90 * D, 0), (0.4318, 0, 0), (0.0203, -90 * D, 0.15005), (0, 90 * D, 0.4318), (0, -90 * D, 0), (0, 0, 0)]
UR5 = [(0, 90 * D, 0.089159), (-0.425, 0, 0), (-0.39225, 0, 0), (0, 90 * D, 0.10915), (0, -90 * D, 0.09465), (0, 0, 0.0823)]
KUKA = [(0.025, -90 * D, 0.400, 0), (0.315, 0, 0, -90 * D), (0.035, -90 * D, 0, 0), (0, 90 * D, 0.365, 0),
        (0, -90 * D, 0, 0), (0, 0, 0.080, 0)]
UR5_URDF = ROOT / "problems/urdf/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"


def random_arm(rng: np.random.Generator) -> Arm:
    rows = [(rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi), rng.uniform(-1, 1), 0.0) for _ in range(6)]
    return Arm.from_dh(rows)


def arms() -> dict[str, Arm]:
    return {
        "paper": Arm.paper(),
        "puma560": Arm.from_dh(PUMA),
        "kuka-like": Arm.from_dh(KUKA, direction=[-1, 1, 1, -1, 1, -1]),
        "ur5 (DH)": Arm.from_dh(UR5),
        "ur5 (URDF)": Arm.from_urdf(UR5_URDF, tip_link="tool0", q_min=-math.pi, q_max=math.pi),
        "random 6R": random_arm(np.random.default_rng(7)),
    }


def _pct(x: list[float], p: float) -> float:
    return float(np.percentile(np.asarray(x), p)) if x else math.nan


def _planted(q: np.ndarray, q0: np.ndarray) -> bool:
    return bool(len(q)) and float(np.abs(np.mod(q - q0 + math.pi, 2 * math.pi) - math.pi).max(axis=1).min()) <= 1e-6


def per_arm(arm: Arm, n: int, rng: np.random.Generator) -> dict:
    Q = rng.uniform(-math.pi, math.pi, (n, 6))
    T = arm.fk(Q)
    arm.ik(T[0])
    arm.ik_batch(T[:2])
    lat, found, worst, counts = [], 0, 0.0, []
    for i in range(n):
        t = time.perf_counter_ns()
        s = arm.ik(T[i])
        lat.append((time.perf_counter_ns() - t) / 1e3)
        found += _planted(s.q, Q[i])
        counts.append(len(s.q))
        if len(s.q):
            dp, dr = pose_error(arm.fk(s.q), T[i])
            worst = max(worst, float(dp.max()), float(dr.max()))
    reps = []
    for _ in range(3 if arm.closed_form else 1):
        t = time.perf_counter()
        arm.ik_batch(T)
        reps.append(n / (time.perf_counter() - t))
    return dict(method=arm.ik_method, poses=n, ik_median_us=_pct(lat, 50), ik_p90_us=_pct(lat, 90),
                batch_poses_per_s=float(np.median(reps)), planted_found=found / n, worst_fk=worst,
                counts=np.bincount(counts).tolist())


PASSES = 3  # the general solver's timing passes over every pose (see general_vs_multistart)


def general_vs_multistart(n_arms: int, n_poses: int, n_ms: int) -> dict:
    """The general solver on random arms: every pose timed in :data:`PASSES` passes over the whole set
    (so no call is timed right after the same pose's); a pose's latency is its least time (the
    machine is shared: the least of three is the solver's cost, a single pass carries the other
    processes' load), the first pass's figures reported beside it."""
    rng = np.random.default_rng(11)
    cases = []
    for _ in range(n_arms):
        arm = random_arm(rng)
        Q = rng.uniform(-math.pi, math.pi, (n_poses, 6))
        cases.append((arm, Q, arm.fk(Q)))
        arm.ik(cases[-1][2][0])  # the solver's per-arm work (ranking its formulations), outside the timing
    lat = np.full((PASSES, n_arms * n_poses), math.inf)
    planted = total = sixteen = 0
    for p in range(PASSES):
        for a, (arm, Q, T) in enumerate(cases):
            for i in range(n_poses):
                t = time.perf_counter_ns()
                s = arm.ik(T[i])
                lat[p, a * n_poses + i] = (time.perf_counter_ns() - t) / 1e6
                if p == 0:
                    planted += _planted(s.q, Q[i])
                    total += 1
                    sixteen += len(s.q) == 16
    ms_lat, ms_found, ms_total = [], 0, 0
    for arm, _, T in cases[:n_ms]:  # the old fallback on a subset: slower by far
        for i in range(min(2, n_poses)):
            s = arm.ik(T[i])
            t = time.perf_counter_ns()
            m = numeric_ik(arm, T[i], n_starts=48)
            ms_lat.append((time.perf_counter_ns() - t) / 1e6)
            ms_total += len(s.q)
            ms_found += sum(_planted(m, q) for q in s.q)
    least = lat.min(axis=0).tolist()
    return dict(poses=total, median_ms=_pct(least, 50), p90_ms=_pct(least, 90), p99_ms=_pct(least, 99),
                first_pass_median_ms=_pct(lat[0].tolist(), 50), first_pass_p90_ms=_pct(lat[0].tolist(), 90),
                planted_found=planted / total, poses_with_16=sixteen, multistart_median_ms=_pct(ms_lat, 50),
                multistart_found=f"{ms_found} of {ms_total}")


def eaik_compare(arm: Arm, n: int, rng: np.random.Generator) -> dict | None:
    try:
        from eaik.IK_DH import DhRobot
    except ImportError:
        return None
    if not (np.allclose(arm.base, np.eye(4)) and np.allclose(arm.tool, np.eye(4)) and np.all(arm.dh.offset == 0)
            and np.all(arm.dh.direction == 1)):
        return None
    bot = DhRobot(np.array(arm.dh.alpha), np.array(arm.dh.a), np.array(arm.dh.d))
    if not bot.hasKnownDecomposition():
        return dict(eaik=f"no decomposition known ({bot.getKinematicFamily()})")
    Q = rng.uniform(-math.pi, math.pi, (n, 6))
    T = arm.fk(Q)
    bot.IK(T[0])
    arm.ik(T[0])
    lat, ours_lat, same, found = [], [], 0, 0
    for i in range(n):  # interleaved, call for call: the shared machine's load falls on both alike
        t = time.perf_counter_ns()
        r = bot.IK(T[i])
        lat.append((time.perf_counter_ns() - t) / 1e3)
        t = time.perf_counter_ns()
        arm.ik(T[i])
        ours_lat.append((time.perf_counter_ns() - t) / 1e3)
        qe = np.array(r.Q)[~np.array(r.is_LS, bool)] if r.num_solutions else np.zeros((0, 6))
        ours = arm.ik(T[i]).q
        found += _planted(qe, Q[i])
        same += len(qe) == len(ours) and all(_planted(ours, q) for q in qe)
    Tb = arm.fk(rng.uniform(-math.pi, math.pi, (20_000, 6)))  # batched, both at a size that runs on every core
    bot.IK_batched(Tb[:100])
    arm.ik_batch(Tb)
    t = time.perf_counter()
    bot.IK_batched(Tb)
    eb = len(Tb) / (time.perf_counter() - t)
    t = time.perf_counter()
    arm.ik_batch(Tb)
    ob = len(Tb) / (time.perf_counter() - t)
    ratio = _pct(ours_lat, 50) / _pct(lat, 50)
    return dict(eaik_median_us=_pct(lat, 50), ours_interleaved_median_us=_pct(ours_lat, 50), ours_over_eaik=ratio,
                target_met=bool(ratio <= 1.5 and _pct(ours_lat, 50) <= 6.0), eaik_planted=found / n, same_solution_set=same / n,
                eaik_batch_poses_per_s=eb, ours_batch_20000_poses_per_s=ob)


def gamma_two_ways(arm: Arm, per_joint: int, rng: np.random.Generator) -> dict:
    sweep_ms, virt_ms, roots, missed, extra = [], [], 0, 0, 0
    for j in range(1, 7):
        theta = float(rng.uniform(-2, 2))
        locked = arm.lock(j, theta)
        chain = VirtualChain(arm, j, theta)  # built once a locked joint, outside the timing
        locked.solve_gamma(arm.fk(np.zeros(6)))
        chain.roots(arm.fk(np.zeros(6)))
        for _ in range(per_joint):
            q = rng.uniform(-math.pi, math.pi, 6)
            q[j - 1] = theta + rng.uniform(-0.3, 0.3)
            T = arm.fk(q)
            t = time.perf_counter()
            a = locked.solve_gamma(T)
            sweep_ms.append((time.perf_counter() - t) * 1e3)
            t = time.perf_counter()
            b = chain.roots(T)
            virt_ms.append((time.perf_counter() - t) * 1e3)
            ga, gb = list(a.gamma), list(b.gamma)
            roots += len(ga)
            missed += sum(not any(abs(x - y) < 1e-7 for y in gb) for x in ga)
            extra += sum(not any(abs(x - y) < 1e-7 for y in ga) for x in gb)
    return dict(targets=len(sweep_ms), sweep_roots=roots, sweep_median_ms=_pct(sweep_ms, 50),
                virtual_median_ms=_pct(virt_ms, 50), virtual_missed=missed, virtual_extra=extra)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer poses (a smoke run)")
    ap.add_argument("--json", type=Path, help="also write the figures here")
    args = ap.parse_args()
    n = 100 if args.quick else 1000
    rng = np.random.default_rng(3)
    out: dict = {"arms": {}, "eaik": {}, "gamma": {}}
    print(f"{'arm':12} {'method':8} {'ik µs (p90)':>14} {'batch poses/s':>14} {'planted':>8} {'worst FK':>9}  counts")
    built = arms()
    for name, arm in built.items():
        r = per_arm(arm, n // 10 if not arm.closed_form else n, rng)
        out["arms"][name] = r
        print(f"{name:12} {r['method']:8} {r['ik_median_us']:7.1f} ({r['ik_p90_us']:5.1f}) {r['batch_poses_per_s']:14.3g} "
              f"{r['planted_found']:8.3f} {r['worst_fk']:9.1e}  {r['counts']}")
        e = eaik_compare(arm, n, rng)
        if e is not None and "eaik" in e:
            out["eaik"][name] = e
            print(f"{'':12} EAIK     {e['eaik']}")
        elif e is not None:
            out["eaik"][name] = e
            print(f"{'':12} EAIK     {e['eaik_median_us']:7.1f} µs, ours {e['ours_interleaved_median_us']:.1f} µs interleaved "
                  f"({e['ours_over_eaik']:.2f}×; target ≤ 1.5× and ≤ 6 µs: {'PASS' if e['target_met'] else 'MISS'}), "
                  f"planted {e['eaik_planted']:.3f}, "
                  f"same solution set as ours on {e['same_solution_set']:.1%} of poses; batched 20,000 poses: "
                  f"EAIK {e['eaik_batch_poses_per_s']:.3g}/s, ours {e['ours_batch_20000_poses_per_s']:.3g}/s")
    g = general_vs_multistart(20 if args.quick else 100, 3 if args.quick else 10, 5 if args.quick else 20)
    out["general"] = g
    print(f"\ngeneral 6R, {g['poses']} poses on random arms, each pose's least of {PASSES} passes: {g['median_ms']:.2f} ms "
          f"median, {g['p90_ms']:.2f} ms p90, {g['p99_ms']:.2f} ms p99 (target p90 ≤ 1 ms: "
          f"{'PASS' if g['p90_ms'] <= 1.0 else 'MISS'}); first pass alone {g['first_pass_median_ms']:.2f} / "
          f"{g['first_pass_p90_ms']:.2f} ms; planted found {g['planted_found']:.2%}, "
          f"{g['poses_with_16']} poses with 16 real solutions")
    print(f"old multi-start fallback (48 starts): {g['multistart_median_ms']:.1f} ms median, found {g['multistart_found']} "
          "of the general solver's solutions")
    print(f"\n{'γ roots':12} {'targets':>7} {'roots':>6} {'sweep ms':>9} {'virtual ms':>10} {'missed':>6} {'extra':>6}")
    for name in ("paper", "puma560", "ur5 (DH)"):
        r = gamma_two_ways(built[name], 2 if args.quick else 5, rng)
        out["gamma"][name] = r
        print(f"{name:12} {r['targets']:7d} {r['sweep_roots']:6d} {r['sweep_median_ms']:9.2f} {r['virtual_median_ms']:10.2f} "
              f"{r['virtual_missed']:6d} {r['virtual_extra']:6d}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
