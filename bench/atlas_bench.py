"""Benchmark of the mission atlas (issue 19, item 8): how fast cells go, in-process and on Dask.

1. In-process, for each level on the demo mission (``problems/mission_demo.toml``): cells per
   second of wall time and per CPU-second — feasibility over the whole grid (5,184 cells; and the
   same tasks at a 1° grid, 25,920 cells), grasp and plan on a sample of cells (a coarse grid of the
   same tasks: they take ~0.1–1 s a cell). Each feasibility figure is the median of 3 runs after a
   full warm-up run.
2. A real ``distributed.LocalCluster`` with 1 and 2 worker processes (one thread each), started
   once and warmed (every worker has compiled and loaded its kernels) before the timed runs: wall
   time of the feasibility atlas on each (median of 3), for both grids, and the speed-up of 2
   workers over 1. On a 2-core machine the client and scheduler share the cores with the workers.
3. Scheduler overhead per chunk: what one Dask worker takes more than this process for the same
   chunks (shipping the mission, scheduling, returning the rows), divided by the chunks.
4. From those measured figures, a written estimate of a 64-worker cluster's time for a 10⁶-cell
   feasibility mission: cells / (64 · per-worker rate) + chunks · overhead / 64 (the formula is
   printed with its numbers).

Nothing is asserted; the machine is shared, so the figures are what this run measured.

    python bench/atlas_bench.py [--json out.json] [--no-dask]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner import atlas, load_mission  # noqa: E402
from planner.mission_atlas.cells import CHUNK_CELLS  # noqa: E402
from planner.problem import FailureGrid  # noqa: E402

DEMO = ROOT / "problems" / "mission_demo.toml"


def timed(f):
    w, c = time.perf_counter(), time.process_time()
    r = f()
    return r, time.perf_counter() - w, time.process_time() - c


def median_run(f, n: int = 3):
    """The run of median wall time of ``n``: (result, wall, cpu)."""
    runs = sorted((timed(f) for _ in range(n)), key=lambda r: r[1])
    return runs[n // 2]


def missions(m) -> dict:
    """The demo mission and its tasks on a 1° failure grid."""
    return {"demo_5deg": m, "demo_1deg": replace(m, failures=FailureGrid.regular(m.arm, step=math.radians(1.0)))}


def in_process(m) -> dict:
    out = {}
    for name, mm in missions(m).items():
        atlas(mm)  # warm-up: every kernel of every joint loads
        a, wall, cpu = median_run(lambda mm=mm: atlas(mm))
        out[f"feasibility_{name}"] = {"cells": a.table.num_rows, "chunks": a.settings["chunks"], "wall_s": wall, "cpu_s": cpu,
                                      "cells_per_s": a.table.num_rows / wall, "cells_per_cpu_s": a.table.num_rows / cpu}
    for level, n in (("grasp", 8), ("plan", 4)):
        grid = FailureGrid((2, 5), {2: m.failures.angles[2][::36][:2], 5: m.failures.angles[5][::36][:2]})
        tasks = tuple(t for t in m.tasks if t.has_start)[: max(1, n // 4)]
        mm = replace(m, tasks=tasks, failures=grid, level=level)
        atlas(replace(mm, tasks=tasks[:1], failures=FailureGrid((2,), {2: grid.angles[2][:1]})))  # warm-up: one cell
        a, wall, cpu = timed(lambda mm=mm: atlas(mm))
        out[level] = {"cells": a.table.num_rows, "wall_s": wall, "cpu_s": cpu, "cells_per_s": a.table.num_rows / wall,
                      "cells_per_cpu_s": a.table.num_rows / cpu}
    return out


def on_dask(m, inp: dict) -> dict:
    from distributed import Client, LocalCluster

    res: dict = {}
    for n in (1, 2):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cl, Client(cl) as c:
            for name, mm in missions(m).items():
                atlas(mm, engine="dask", client=c)  # warm: every worker imports, compiles / loads its kernels
                a, wall, _ = median_run(lambda c=c, mm=mm: atlas(mm, engine="dask", client=c))
                res.setdefault(name, {})[f"workers_{n}"] = {"wall_s": wall, "cells_per_s": a.table.num_rows / wall,
                                                           "chunks": a.settings["chunks"]}
    for name, r in res.items():
        r["speedup_2_over_1"] = r["workers_1"]["wall_s"] / r["workers_2"]["wall_s"]
        # one worker does the same work as this process: what it takes more is the scheduling of its chunks
        local = inp[f"feasibility_{name}"]["wall_s"]
        r["overhead_per_chunk_s"] = max(0.0, (r["workers_1"]["wall_s"] - local) / r["workers_1"]["chunks"])
    return res


def estimate(inp: dict, dk: dict | None) -> str:
    rate = inp["feasibility_demo_1deg"]["cells_per_cpu_s"]
    over = dk["demo_1deg"]["overhead_per_chunk_s"] if dk else 0.01
    cells, workers = 1_000_000, 64
    chunk = CHUNK_CELLS["feasibility"]  # a mission this large is cut at the most cells a chunk holds (chunk_size)
    chunks = cells / chunk
    t = cells / (workers * rate) + chunks * over / workers
    return (f"10⁶ feasibility cells on 64 workers: 10⁶ / (64 × {rate:,.0f} cells/CPU-s) + {chunks:,.0f} chunks of {chunk} cells × "
            f"{over * 1e3:.1f} ms / 64 = {t:.1f} s (plus each worker's start-up and first kernel load, ~10–30 s once)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", type=Path)
    ap.add_argument("--no-dask", action="store_true")
    a = ap.parse_args(argv)
    m = load_mission(DEMO)
    inp = in_process(m)
    for level, r in inp.items():
        print(f"in-process {level:>21}: {r['cells']:6d} cells, {r['cells_per_s']:9.1f} cells/s wall, "
              f"{r['cells_per_cpu_s']:9.1f} cells/CPU-s")
    dk = None if a.no_dask else on_dask(m, inp)
    for name, r in (dk or {}).items():
        print(f"Dask LocalCluster, feasibility {name} ({r['workers_1']['chunks']} chunks): 1 worker "
              f"{r['workers_1']['wall_s']:.3f} s, 2 workers {r['workers_2']['wall_s']:.3f} s: speed-up "
              f"{r['speedup_2_over_1']:.2f}x (target >= 1.6x); scheduler overhead {r['overhead_per_chunk_s'] * 1e3:.1f} ms a chunk")
    print(estimate(inp, dk))
    if a.json:
        a.json.write_text(json.dumps({"in_process": inp, "dask": dk, "estimate": estimate(inp, dk)}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
