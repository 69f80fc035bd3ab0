"""The timing benchmark's reference run: ``bench/timing_bench.py`` of another git revision (default
``main``), exported with ``git archive`` into a temporary directory and run there in a subprocess on
the same machine in the same invocation (same seed, same mode), then every headline figure printed
beside this tree's with the issue's target and whether it is met (ftplan issue 21, item 6). The
reference's planner is measured by this tree's bench scripts (copied over its own, so a figure
added here has its reference too: the jerk chatter); by its own when they fail there.

The random lines compared are those planned and verified in both runs (the same draws: the path
stage is the same code unless the reference changed it). Figures: ratio ours / LB median, p90 and
max (targets 1.05 and 1.10), the timing stage's wall time median and p90 (target 30 ms), the whole
``plan_line`` median, jerk switches per second median, p90 and max (no chatter: p90 at most 5 /s,
the shipped segments' bound in tests/test_timing_jerk.py), the jerk chatter (the worst joint's
median jump of the jerk between consecutive samples over the line's middle, as a fraction of its
limit: median, p90 and max over the lines; no chatter: p90 at most 2 %, which the LP's plain
average exceeded where its intervals last longer than its window), the lines that got longer than
the reference (target 0), and the paper's two cases' durations."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

#: The issue's targets: median and p90 of ours / LB, the timing stage's median wall time [ms], and
#: the worst line's jerk switches per second at p90 (no chatter).
RATIO_MEDIAN, RATIO_P90, TIMING_MS, SWITCH_P90 = 1.05, 1.10, 30.0, 5.0
#: No chatter: the worst joint's median jump of the jerk between samples, p90 over the lines.
CHATTER_P90 = 0.02
#: The bench scripts copied from this tree over the reference's own.
SCRIPTS = ("timing_bench.py", "timing_recheck.py", "timing_reference.py", "timing_optimum.py", "ik_bench.py")


def run_reference(rev: str, quick: bool, seed: int) -> tuple[dict[str, Any], str]:
    """The figures of ``bench/timing_bench.py`` at revision ``rev`` (its ``--json`` document) and the
    revision's short hash."""
    root = Path(__file__).resolve().parents[1]
    rev_short = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", rev], check=True, capture_output=True,
                               text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(root), "archive", rev], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        out = Path(tmp) / "reference.json"
        cmd = [sys.executable, "bench/timing_bench.py", "--json", str(out), "--seed", str(seed)] + (["--quick"] if quick else [])
        env = dict(os.environ, PYTHONPATH=tmp, TIMING_BENCH_REFERENCE="")     # no reference of its own
        bench = Path(tmp) / "bench"
        own = {name: (bench / name).read_bytes() for name in SCRIPTS if (bench / name).exists()}
        for name in SCRIPTS:
            (bench / name).write_bytes((root / "bench" / name).read_bytes())
        done = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True)
        if done.returncode != 0 or not out.exists():      # this tree's scripts need what the reference lacks
            for name, text in own.items():
                (bench / name).write_bytes(text)
            done = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True)
        if done.returncode != 0 or not out.exists():
            raise SystemExit(f"the reference run at {rev} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
        return json.loads(out.read_text()), rev_short


def _ok(case: dict[str, Any]) -> bool:
    return bool(case["verified"] and not case["check_failures"])


def _pct(vals: Sequence[float], q: float) -> float:
    v = [x for x in vals if math.isfinite(x)]
    return float(np.percentile(v, q)) if v else math.nan


def _figures(cases: dict[str, dict[str, Any]], names: Sequence[str]) -> dict[str, float]:
    """The compared figures over the random lines ``names`` and the paper's cases."""
    sel = [cases[n] for n in names]
    ratio = [c["ratio"] for c in sel]
    timing = [c["stage_ms"].get("timing", math.nan) for c in sel]
    sw = [c["switch_rate"] for c in sel]
    ch = [c.get("chatter", math.nan) for c in sel]
    out = {"ratio median": _pct(ratio, 50), "ratio p90": _pct(ratio, 90), "ratio max": _pct(ratio, 100),
           "timing stage median [ms]": _pct(timing, 50), "timing stage p90 [ms]": _pct(timing, 90),
           "plan_line median [ms]": _pct([c["wall_ms"] for c in sel], 50),
           "jerk switches median [1/s]": _pct(sw, 50), "jerk switches p90 [1/s]": _pct(sw, 90),
           "jerk switches max [1/s]": _pct(sw, 100),
           "jerk chatter median [x limit]": _pct(ch, 50), "jerk chatter p90 [x limit]": _pct(ch, 90),
           "jerk chatter max [x limit]": _pct(ch, 100)}
    for name in ("paper case 1", "paper case 2"):
        if name in cases:
            out[f"{name} duration [s]"] = cases[name]["duration"]
            out[f"{name} jerk chatter [x limit]"] = cases[name].get("chatter", math.nan)
    return out


def compare(ref: dict[str, Any], now: dict[str, Any], rev: str) -> list[str]:
    """The table of every figure beside its reference, with its target and whether it is met."""
    rc = {c["name"]: c for c in ref["cases"]}
    nc = {c["name"]: c for c in now["cases"]}
    names = [n for n in nc if n.startswith("random") and n in rc and _ok(nc[n]) and _ok(rc[n])]
    fr, fn = _figures(rc, names), _figures(nc, names)
    if any(math.isfinite(nc[n].get("optimum", math.nan)) for n in names):   # the reference against the same estimate
        for key, cases in (("ref", rc), ("now", nc)):
            r = [cases[n]["duration"] / nc[n]["optimum"] for n in names if math.isfinite(nc[n].get("optimum", math.nan))]
            b = [cases[n]["duration"] / max(nc[n]["lb"], nc[n].get("jerk_bound", math.nan)) for n in names
                 if math.isfinite(nc[n].get("jerk_bound", math.nan))]
            (fr if key == "ref" else fn).update({"ratio / NLP optimum median": _pct(r, 50), "ratio / NLP optimum p90": _pct(r, 90),
                                                 "ratio / max(LB, jerk bound) median": _pct(b, 50),
                                                 "ratio / max(LB, jerk bound) p90": _pct(b, 90)})
    longer = [n for n in nc if n in rc and _ok(nc[n]) and _ok(rc[n]) and nc[n]["duration"] > rc[n]["duration"] + 1e-9]
    targets = {"ratio median": ("<= 1.05", lambda x: x <= RATIO_MEDIAN), "ratio p90": ("<= 1.10", lambda x: x <= RATIO_P90),
               "timing stage median [ms]": (f"<= {TIMING_MS:g} ms", lambda x: x <= TIMING_MS),
               "jerk switches p90 [1/s]": (f"<= {SWITCH_P90:g} /s", lambda x: x <= SWITCH_P90),
               "jerk chatter p90 [x limit]": (f"<= {CHATTER_P90:g}", lambda x: x <= CHATTER_P90)}
    lines = [f"\nagainst the reference {rev} (same machine, same run, same seed; the {len(names)} random lines verified in both):",
             f"  {'figure':<34} {'reference':>10} {'now':>10}  {'target':<12} result"]
    for k, v in fn.items():
        tgt, test = targets.get(k, ("", None))
        verdict = "" if test is None else ("PASS" if test(v) else "MISS")
        lines.append(f"  {k:<34} {fr[k]:>10.4g} {v:>10.4g}  {tgt:<12} {verdict}".rstrip())
    lines.append(f"  {'cases longer than the reference':<34} {'':>10} {len(longer):>10}  {'= 0':<12} "
                 f"{'PASS' if not longer else 'MISS'}  {', '.join(longer)}".rstrip())
    met = [k for k, (_, test) in targets.items() if test(fn[k])]
    missed = [k for k in targets if k not in met]
    lines.append(f"  targets met: {', '.join(met) or 'none'}; not met: {', '.join(missed) or 'none'}")
    return lines
