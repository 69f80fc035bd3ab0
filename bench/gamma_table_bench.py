"""Benchmark of the γ table (``Arm.gamma_table``, issue 19 item 1): cells per CPU-second, and the
same cells one by one through ``solve_gamma``.

The acceptance scenario: the paper arm, 20 seeded random targets (T = FK(q), q uniform within the
limits), every joint locked at each of 72 angles (5° over the turn, the joint's limits), the full γ
turn about the tool x axis — 8,640 cells. For each joint it reports the table's wall time and
process CPU time (the kernels are serial: one core), cells per CPU-second, and the per-cell
``arm.lock(j, θ).solve_gamma(T).smallest()`` rate on a sample of cells with how many of them agree
(feasible, γ to 1e-9 rad, branch). Then the same for a UR5 (``Arm.preset("ur5")``) and, on
fewer cells, an arm with no closed form (the offset-wrist problem's arm: answered cell by cell
through the virtual-joint chain). Each table runs 5 times and the median run is reported; then
``solve_gamma(T).smallest()``'s median over 50 targets (and the same roots by solve_gamma's Python
steps, the reference the compiled cell replaced), for joint 2 at 60° and for every joint. Every
kernel runs once before any timing. Nothing is asserted:
the machine is shared; the script prints a table and optionally writes JSON.

Run from the repository root::

    python bench/gamma_table_bench.py [--targets 20] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robot import BRANCHES, Arm  # noqa: E402
from robot.fault.gamma import GRID, grid_for, roots_on_grid  # noqa: E402
from robot.fault.gamma_kernels import sweep_joint  # noqa: E402

#: Runs of each table; the median run's CPU time is reported (and the best).
REPEATS = 5


def targets(arm: Arm, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(arm.q_min, -math.pi), np.minimum(arm.q_max, math.pi)
    return arm.fk(rng.uniform(lo, hi, (n, 6)))


def angles(arm: Arm, joint: int, step_deg: float = 5.0) -> np.ndarray:
    lo, hi = max(arm.q_min[joint - 1], -math.pi), min(arm.q_max[joint - 1], math.pi - 1e-9)
    s = math.radians(step_deg)
    return np.arange(math.ceil(lo / s), math.floor(hi / s) + 1) * s


def one_joint(arm: Arm, T: np.ndarray, joint: int, axis: str, sample: int) -> dict:
    th = angles(arm, joint)
    arm.gamma_table(T[:1], joint, th[:2], axis=axis)  # warm-up
    runs = []
    for _ in range(REPEATS):
        w0, c0 = time.perf_counter(), time.process_time()
        tab = arm.gamma_table(T, joint, th, axis=axis)
        runs.append((time.process_time() - c0, time.perf_counter() - w0))
    cpu, wall = sorted(runs)[REPEATS // 2]  # the median run (by CPU time)
    best = min(runs)[0]
    rng = np.random.default_rng(joint)
    cells = [(int(rng.integers(len(T))), int(rng.integers(len(th)))) for _ in range(sample)]
    agree = 0
    c1 = time.process_time()
    for n, k in cells:
        r = arm.lock(joint, float(th[k])).solve_gamma(T[n], axis).smallest()
        same = (r is None) == (not tab.feasible[n, k])
        if same and r is not None:
            b = -1 if r.branch is None else BRANCHES.index(r.branch)
            same = abs(r.gamma - tab.gamma[n, k]) <= 1e-9 and b == tab.branch[n, k]
        agree += same
    per_cell = (time.process_time() - c1) / max(1, len(cells))
    return {"joint": joint, "cells": int(tab.feasible.size), "feasible": float(tab.feasible.mean()), "wall_s": wall,
            "cpu_s": cpu, "best_cpu_s": best, "cells_per_cpu_s": tab.feasible.size / cpu, "solve_gamma_cell_ms": per_cell * 1e3,
            "speedup_vs_solve_gamma": per_cell / (cpu / tab.feasible.size), "sample": len(cells), "agree": int(agree)}


def arm_rows(name: str, arm: Arm, T: np.ndarray, axis: str, joints: range, sample: int) -> list[dict]:
    rows = []
    for j in joints:
        r = one_joint(arm, T, j, axis, sample)
        rows.append({"arm": name, **r})
        print(f"{name:>9} joint {j}: {r['cells']:5d} cells  {r['cells_per_cpu_s']:8.0f} cells/CPU-s  "
              f"(wall {r['wall_s']:.3f} s, cpu {r['cpu_s']:.3f} s, feasible {r['feasible']:.2f})  "
              f"solve_gamma {r['solve_gamma_cell_ms']:.3f} ms/cell (the table {r['speedup_vs_solve_gamma']:.0f}x faster);  "
              f"{r['agree']}/{r['sample']} sampled cells agree", flush=True)
    return rows


def smallest_median(arm: Arm, T: np.ndarray, joint: int = 2, angle: float = math.radians(60.0), reps: int = 300,
                    compiled: bool = True) -> float:
    """Median [ms] of ``arm.lock(joint, angle).solve_gamma(T).smallest()`` over the targets, or of the
    same roots by solve_gamma's Python steps (``compiled=False``, the reference the kernel replaced)."""
    lk = arm.lock(joint, angle)

    def once(t: np.ndarray) -> None:
        if compiled:
            lk.solve_gamma(t).smallest()
            return
        A = np.ascontiguousarray(arm.kernel_base_inv @ t)
        g, periodic = grid_for((-math.pi, math.pi), GRID)
        qj, ok = sweep_joint(arm.kernel_constants, A, 0, g, joint - 1)
        roots_on_grid(arm, joint, lk.angle, t, "x", g, qj, ok, periodic, (-math.pi, math.pi), compiled=False).smallest()

    once(T[0])
    ts = []
    for i in range(reps):
        t0 = time.perf_counter()
        once(T[i % len(T)])
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts) * 1e3)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--targets", type=int, default=20)
    ap.add_argument("--sample", type=int, default=40, help="cells re-solved one by one per joint")
    ap.add_argument("--json", type=Path, metavar="PATH")
    a = ap.parse_args(argv)
    paper = Arm.paper()
    rows = arm_rows("paper", paper, targets(paper, a.targets, 19), "x", range(1, 7), a.sample)
    total_cells = sum(r["cells"] for r in rows)
    total_cpu = sum(r["cpu_s"] for r in rows)
    print(f"paper arm, {a.targets} targets x 6 joints x 72 angles: {total_cells} cells in {total_cpu:.3f} CPU-s = "
          f"{total_cells / total_cpu:.0f} cells per CPU-second (target >= 20,000)")
    ur = Arm.preset("ur5")
    rows += arm_rows("ur5", ur, targets(ur, max(2, a.targets // 4), 5), "x", range(1, 7, 2), a.sample // 2)
    from planner import load_problem

    general = load_problem(ROOT / "problems" / "offset_wrist_lock2.toml").arm
    rows += arm_rows("general", general, targets(general, 2, 3), "x", range(2, 3), 8)
    T50 = targets(paper, 50, 7)
    med = smallest_median(paper, T50)
    ref = smallest_median(paper, T50, compiled=False, reps=60)
    print(f"solve_gamma(T).smallest(), full turn, one target, joint 2 at 60°: median {med:.3f} ms (target <= 0.3 ms; "
          f"solve_gamma's Python steps {ref:.3f} ms)")
    per_joint = {j: smallest_median(paper, T50, j, 0.3, reps=150) for j in range(1, 7)}
    print("  the same, each joint at 0.3 rad: " + ", ".join(f"joint {j} {v:.3f} ms" for j, v in per_joint.items()))
    if a.json:
        a.json.write_text(json.dumps({"rows": rows, "paper_cells_per_cpu_s": total_cells / total_cpu,
                                      "smallest_median_ms": med, "smallest_python_steps_ms": ref,
                                      "smallest_per_joint_ms": per_joint}, indent=2) + "\n")
        print(f"figures written to {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
