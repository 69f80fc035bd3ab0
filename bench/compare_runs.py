"""Behaviour unchanged? Run two checkouts of ftplan through their command line and compare the outputs.

Only the command line and the examples are run (``ftplan plan`` by the checkout's own console-script
entry point, read from its pyproject.toml), so this works whatever the package's internal layout::

    python bench/compare_runs.py run --repo /work/base --out /tmp/before
    python bench/compare_runs.py run --repo /work/main --out /tmp/after
    python bench/compare_runs.py compare /tmp/before /tmp/after

``run`` plans every ``REPO/problems/*.toml`` into ``OUT/<stem>`` (``--no-plots``; plots are not compared)
and runs every ``REPO/examples/*.py`` (into ``OUT/examples/<stem>/out`` when it takes an output folder),
with ``REPO/.venv/bin/python`` when it exists, cwd = REPO and PYTHONPATH = REPO. Each run's command, exit
code, wall time, stdout and stderr go to ``run.log`` (stdout also to ``stdout.txt``), the summary to
``OUT/runs.json``. ``compare`` checks exit codes, stdout and every CSV byte for byte, every plan.json
after dropping the volatile keys below, other JSON byte for byte; it prints a table and exits 1 on any
difference. Infeasible problems (non-zero exit by design) are compared like the rest.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

#: plan.json keys dropped wherever they occur: they measure the computation, not its result.
VOLATILE_KEYS = frozenset({
    "stage_times_s",   # wall-clock seconds per pipeline stage and in total (planner.pipeline)
    "wall_time",       # timing segment's wall-clock seconds (planner.timing.driver)
    "planning_time",   # free path's wall-clock seconds (planner.free_path.FreePath), should it be written
    "solve_time",      # trajectory optimization's NLP solve seconds (planner.trajopt)
    "build_time",      # trajectory optimization's solver build seconds, 0 when cached (planner.trajopt)
    "ftplan_version",  # the installed package's version string, not the code's behaviour
})
#: Files listed in plan.json's "files" manifest that are not compared: plots (their hashes go too).
UNCOMPARED_SUFFIXES = (".png",)
#: Compared file kinds: CSV and JSON byte for byte (plan.json normalised), the 3-D page byte for byte.
COMPARED_SUFFIXES = (".csv", ".json", ".html")
#: Volatile text in stdout and in plan.json's strings (timings of the computation); each (pattern, replacement).
#: Not a blanket "in X s": ftplan's summary says "the others stop in 0.700 s", which is a result.
VOLATILE_TEXT = (
    (re.compile(r"(\d+ iterations), \d+(\.\d+)? s\)"), r"\1, <T> s)"),  # trajopt's reason: "(Solve_Succeeded, 13 iterations, 0.029 s)"
    (re.compile(r"(rad), \d+(\.\d+)?(e[+-]?\d+)? s, (\d+ planner checks)"), r"\1, <T> s, \4"),  # free path: "2.8 rad, 0.6 s, 7236 planner"
    (re.compile(r"planned in \d+(\.\d+)? s, files written in \d+(\.\d+)? s"), "planned in <T> s, files written in <T> s"),  # capture
    (re.compile(r"^(\s*planning)\s.*$", re.M), r"\1 <T>"),  # panel_collision: the "planning" row of its table
    (re.compile(r"^(\s*\d+\s+\d\s+[+-]\d+\s+\S+\s+\S+\s+\S+\s+\S+)\s+\d+\.\d+(?=  )", re.M), r"\1 <T>"),  # mission_loop trial row
)
DEFAULT_ENTRY = "planner.cli:main_exit"


# ---------------------------------------------------------------------------------------------- run
def interpreter(repo: Path) -> str:
    """The checkout's own venv interpreter, else the current one."""
    py = repo / ".venv" / "bin" / "python"
    return str(py) if py.exists() else sys.executable


def entry_point(repo: Path) -> str:
    """``module:function`` of the ``ftplan`` console script in the checkout's pyproject.toml."""
    try:
        data = tomllib.loads((repo / "pyproject.toml").read_text(encoding="utf-8"))
        return str(data["project"]["scripts"]["ftplan"])
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return DEFAULT_ENTRY


def cli_command(py: str, entry: str) -> list[str]:
    """An argv prefix that runs the console script's entry point with ``py`` (what ``ftplan`` does)."""
    mod, fn = entry.split(":")
    code = f"import sys, importlib; sys.argv[0] = 'ftplan'; sys.exit(getattr(importlib.import_module({mod!r}), {fn!r})())"
    return [py, "-c", code]


def execute(cmd: list[str], repo: Path, folder: Path, timeout: float) -> dict[str, Any]:
    """Run ``cmd`` in ``repo`` with PYTHONPATH=repo; write run.log, stdout.txt, stderr.txt into ``folder``."""
    env = {**os.environ, "PYTHONPATH": str(repo), "MPLBACKEND": "Agg"}
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, cwd=repo, env=env, capture_output=True, text=True, timeout=timeout)
        code, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as exc:
        code, out, err = None, _text(exc.stdout), _text(exc.stderr) + f"\n[compare_runs: timed out after {timeout:g} s]\n"
    wall = time.perf_counter() - t0
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "stdout.txt").write_text(out, encoding="utf-8")
    (folder / "stderr.txt").write_text(err, encoding="utf-8")
    log = f"$ (cd {repo}; PYTHONPATH={repo} {' '.join(cmd)})\nexit code: {code}\nwall time: {wall:.2f} s\n"
    (folder / "run.log").write_text(f"{log}\n--- stdout\n{out}\n--- stderr\n{err}", encoding="utf-8")
    return {"cmd": cmd, "exit_code": code, "wall_s": round(wall, 3)}


def _text(b: bytes | str | None) -> str:
    return b.decode("utf-8", "replace") if isinstance(b, bytes) else (b or "")


def takes_out_dir(script: Path) -> bool:
    """Whether an example takes an output folder as its argument (its docstring's ``[OUTPUT_DIR]``, or argv[1])."""
    text = script.read_text(encoding="utf-8")
    return "[OUTPUT_DIR]" in text or "sys.argv[1]" in text


def run_problems(repo: Path, out: Path, a: argparse.Namespace) -> dict[str, Any]:
    """``ftplan plan`` every problem file into ``out/<stem>``."""
    base = cli_command(interpreter(repo), entry_point(repo))
    extra = ["--format", a.format] + ([] if a.plots else ["--no-plots"])
    runs: dict[str, Any] = {}
    for toml in sorted(f for f in (repo / "problems").glob("*.toml") if not f.name.startswith("mission")):  # mission_*: missions
        cmd = [*base, "plan", str(toml.relative_to(repo)), "-o", str(out / toml.stem), *extra]
        runs[toml.stem] = execute(cmd, repo, out / toml.stem, a.timeout)
        print(f"  problem {toml.stem:<28} exit {runs[toml.stem]['exit_code']}  {runs[toml.stem]['wall_s']:7.2f} s", flush=True)
    return runs


def run_examples(repo: Path, out: Path, a: argparse.Namespace) -> dict[str, Any]:
    """Every example script, into ``out/examples/<stem>/out`` when it takes a folder."""
    py, runs = interpreter(repo), {}
    for script in sorted((repo / "examples").glob("*.py")):
        folder = out / "examples" / script.stem
        target = [str(folder / "out")] if takes_out_dir(script) else []
        runs[script.stem] = {**execute([py, str(script.relative_to(repo)), *target], repo, folder, a.timeout), "out_dir": bool(target)}
        print(f"  example {script.stem:<28} exit {runs[script.stem]['exit_code']}  {runs[script.stem]['wall_s']:7.2f} s", flush=True)
    return runs


def cmd_run(a: argparse.Namespace) -> int:
    """The ``run`` command: plan the problems, run the examples, write runs.json."""
    repo, out = Path(a.repo).resolve(), Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    print(f"{repo} -> {out} ({os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; python {interpreter(repo)})")
    summary: dict[str, Any] = {"repo": str(repo), "out": str(out), "python": interpreter(repo), "entry": entry_point(repo),
                               "load_average": os.getloadavg()[0], "problems": run_problems(repo, out, a)}
    summary["examples"] = {} if a.no_examples else run_examples(repo, out, a)
    (out / "runs.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out / 'runs.json'}")
    return 0


# ------------------------------------------------------------------------------------------ compare
class Side:
    """One run's output folder and how to neutralise its own paths (repo and out) in text."""

    def __init__(self, root: Path) -> None:
        self.root = root.resolve()
        self.runs = json.loads((self.root / "runs.json").read_text(encoding="utf-8"))
        pairs = ((self.runs["out"], "<OUT>"), (self.runs["repo"], "<REPO>"))
        # the longer path first (out may lie in repo); whole names only (/work/base is not in /work/baseline)
        self.subs = [(re.compile(re.escape(p) + r"(?![\w.-])"), tag) for p, tag in sorted(pairs, key=lambda p: -len(p[0]))]

    def text(self, s: str) -> str:
        """``s`` with this side's absolute paths replaced and the volatile timings masked."""
        for path, tag in self.subs:
            s = path.sub(tag, s)
        for pattern, repl in VOLATILE_TEXT:
            s = pattern.sub(repl, s)
        return s


def first_diff(a: Any, b: Any, path: str = "") -> str | None:
    """The first key path where two JSON values differ, with both values; None when equal."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{path}/{k}: {'<missing>' if k not in a else _short(a[k])} != {'<missing>' if k not in b else _short(b[k])}"
            if (d := first_diff(a[k], b[k], f"{path}/{k}")) is not None:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: length {len(a)} != {len(b)}"
        return next((d for i, (x, y) in enumerate(zip(a, b)) if (d := first_diff(x, y, f"{path}[{i}]")) is not None), None)
    return None if a == b and type(a) is type(b) else f"{path or '/'}: {_short(a)} != {_short(b)}"


def _short(v: Any, n: int = 100) -> str:
    s = json.dumps(v, ensure_ascii=False) if not isinstance(v, str) else repr(v)
    return s if len(s) <= n else s[: n - 1] + "…"


def normalise_plan(v: Any, side: Side) -> Any:
    """plan.json without the volatile keys and the uncompared files, this side's paths replaced."""
    if isinstance(v, dict):
        return {k: normalise_plan(x, side) for k, x in v.items() if k not in VOLATILE_KEYS and not k.endswith(UNCOMPARED_SUFFIXES)}
    if isinstance(v, list):
        return [normalise_plan(x, side) for x in v]
    return side.text(v) if isinstance(v, str) else v


def text_diff(a: str, b: str, what: str) -> str | None:
    """The first differing line of two texts."""
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb), start=1):
        if x != y:
            k = next((j for j, (u, v) in enumerate(zip(x, y)) if u != v), min(len(x), len(y)))
            return f"{what} line {i} col {k + 1}: {_short(x[max(0, k - 30):k + 50])} != {_short(y[max(0, k - 30):k + 50])}"
    return None if len(la) == len(lb) else f"{what}: {len(la)} lines != {len(lb)}"


def compare_file(rel: str, a: Path, b: Path, sa: Side, sb: Side) -> str | None:
    """One file on both sides: plan.json normalised, other JSON parsed, the rest byte for byte."""
    if a.name == "plan.json":
        return first_diff(normalise_plan(json.loads(a.read_bytes()), sa), normalise_plan(json.loads(b.read_bytes()), sb))
    ba, bb = a.read_bytes(), b.read_bytes()
    if ba == bb:
        return None
    if a.suffix == ".json":
        return first_diff(json.loads(ba), json.loads(bb)) or "same JSON, different bytes"
    return text_diff(ba.decode("utf-8", "replace"), bb.decode("utf-8", "replace"), "") or "different bytes"


def compared_files(folder: Path) -> set[str]:
    """The compared files under ``folder`` (relative paths); nothing the harness itself wrote."""
    if not folder.is_dir():
        return set()
    return {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.suffix in COMPARED_SUFFIXES}


def compare_item(kind: str, name: str, sa: Side, sb: Side) -> tuple[int, str | None]:
    """Exit code, stdout and the files of one problem or example: (files compared, first difference)."""
    ra, rb = sa.runs[kind].get(name), sb.runs[kind].get(name)
    if ra is None or rb is None:
        return 0, f"run only in {'AFTER' if ra is None else 'BEFORE'}"
    if ra["exit_code"] != rb["exit_code"]:
        return 0, f"exit code {ra['exit_code']} != {rb['exit_code']}"
    sub = Path(name) if kind == "problems" else Path("examples") / name
    fa, fb = sa.root / sub, sb.root / sub
    diffs = [text_diff(sa.text((fa / "stdout.txt").read_text(encoding="utf-8")), sb.text((fb / "stdout.txt").read_text(encoding="utf-8")),
                       "stdout")]
    files = sorted(compared_files(fa) | compared_files(fb))
    for rel in files:
        if not (fa / rel).is_file() or not (fb / rel).is_file():
            diffs.append(f"{rel}: only in {'BEFORE' if (fa / rel).is_file() else 'AFTER'}")
        elif (d := compare_file(rel, fa / rel, fb / rel, sa, sb)) is not None:
            diffs.append(f"{rel}: {d}")
    found = [d for d in diffs if d is not None]
    return len(files), None if not found else found[0] + (f" (+{len(found) - 1} more)" if len(found) > 1 else "")


def cmd_compare(a: argparse.Namespace) -> int:
    """The ``compare`` command: a table of every problem and example; 1 if anything differs."""
    sa, sb = Side(Path(a.before)), Side(Path(a.after))
    print(f"BEFORE {sa.root} (repo {sa.runs['repo']})\nAFTER  {sb.root} (repo {sb.runs['repo']})")
    print(f"{'kind':<8} {'name':<30} {'exit':>4} {'files':>5}  result")
    bad = 0
    for kind in ("problems", "examples"):
        for name in sorted(set(sa.runs[kind]) | set(sb.runs[kind])):
            n, diff = compare_item(kind, name, sa, sb)
            bad += diff is not None
            code = (sa.runs[kind].get(name) or sb.runs[kind][name])["exit_code"]
            print(f"{kind[:-1]:<8} {name:<30} {code!s:>4} {n:>5}  {'identical' if diff is None else 'DIFFERS: ' + diff}")
    print(f"{'all identical' if not bad else f'{bad} differ'}; dropped plan.json keys: {', '.join(sorted(VOLATILE_KEYS))}")
    return 1 if bad else 0


def parse(argv: list[str] | None) -> argparse.Namespace:
    """The command line: ``run`` and ``compare``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="plan every problem and run every example of one checkout")
    r.add_argument("--repo", required=True, help="the checkout (its problems/, examples/ and .venv/)")
    r.add_argument("--out", required=True, help="the output folder")
    r.add_argument("--format", default="both", choices=("csv", "ros", "both"), help="ftplan plan --format (default both)")
    r.add_argument("--plots", action="store_true", help="draw the plots too (default --no-plots; never compared)")
    r.add_argument("--no-examples", action="store_true", help="skip examples/*.py")
    r.add_argument("--timeout", type=float, default=900.0, help="seconds per run (default 900)")
    c = sub.add_parser("compare", help="compare two run folders")
    c.add_argument("before")
    c.add_argument("after")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    a = parse(argv)
    return cmd_run(a) if a.command == "run" else cmd_compare(a)


if __name__ == "__main__":
    sys.exit(main())
