"""End-to-end wall time of the main job, Python start-up included: ``ftplan plan
problems/paper_case2.toml`` in a fresh process, with and without the plots.

Run: python bench/cli_bench.py [--runs N]. Prints each run and the median against the 3 s target.
The first run after a source change recompiles numba kernels and is reported apart.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET = 4.0  # issue 9: the main job may take up to 4 s once plots are drawn in-process
#: The installed console script beside this interpreter (what a user runs), else the module.
_SCRIPT = Path(sys.executable).parent / "ftplan"
COMMAND = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "planner.cli"]


def run(args: list[str]) -> float:
    out = tempfile.mkdtemp(prefix="ftplan-bench-")
    try:
        t0 = time.perf_counter()
        p = subprocess.run([*COMMAND, "plan", str(ROOT / "problems" / "paper_case2.toml"), "-o", out, *args],
                           capture_output=True, text=True, cwd=ROOT)
        dt = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(f"ftplan failed ({p.returncode}): {p.stderr or p.stdout}")
        return dt
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; command: {' '.join(COMMAND)}")
    warm = run([])
    print(f"warm-up run (may include numba compilation): {warm:.2f} s")
    for label, extra in (("with plots", []), ("--no-plots", ["--no-plots"])):
        times = [run(extra) for _ in range(a.runs)]
        med = statistics.median(times)
        print(f"ftplan plan problems/paper_case2.toml {label:>10}: median {med:.2f} s, min {min(times):.2f} s, "
              f"max {max(times):.2f} s over {a.runs} runs  (target {TARGET:.1f} s: {med / TARGET:.2f} x)")


if __name__ == "__main__":
    main()
