"""A seeded fuzzer of problem files: mutate every shipped problem, run ``ftplan check`` and ``ftplan
plan`` on it in-process, and hold the command line to its promises:

- every exit code is 0, 1 or 2 (never 3, an internal error; never a traceback);
- an exit 2 prints one line naming the file (``ftplan: error: FILE: …``);
- ``check`` saying ok implies ``plan`` does not exit 2 or 3;
- every success re-verifies from its files (``ftplan verify``) and passes an independent numpy
  check of ``trajectory.csv``: the limits, the locked joint constant, a uniform time grid, and
  Δq/h against the trapezoid of qd within :data:`FD_TOL` of the joint's peak velocity (the failed
  joint exempt across the seizure, where its velocity drops to 0: the failure itself).

``tests/test_fuzz.py`` runs it for about a minute in CI; ``python -m tests.fuzz --files 10000``
runs it at scale and prints the counts.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import math
import random
import shutil
import sys
import time
import tomllib
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
#: Δq/h may differ from the trapezoid of the sampled qd by this fraction of the joint's peak |qd|.
FD_TOL = 0.02


# ------------------------------------------------------------------------------------ TOML out
def _scalar(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(_scalar(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_scalar(x)}" for k, x in v.items()) + "}"
    return json.dumps(str(v))


def _key(k: str) -> str:
    return k if k and all(c.isalnum() or c in "_-" for c in k) else json.dumps(k, ensure_ascii=False)


def dumps(d: dict[str, Any]) -> str:
    """TOML text for a parsed problem (tables as sections, lists of tables as ``[[…]]``)."""
    out: list[str] = []

    def table(t: dict[str, Any], path: list[str]) -> None:
        plain = {k: v for k, v in t.items() if not isinstance(v, dict) and not _tables(v)}
        for k, v in plain.items():
            out.append(f"{_key(k)} = {_scalar(v)}")
        for k, v in t.items():
            if isinstance(v, dict):
                out.append(f"\n[{'.'.join(_key(p) for p in path + [k])}]")
                table(v, path + [k])
            elif _tables(v):
                for item in v:
                    out.append(f"\n[[{'.'.join(_key(p) for p in path + [k])}]]")
                    table(item, path + [k])

    table(d, [])
    return "\n".join(out) + "\n"


def _tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


# ------------------------------------------------------------------------------------ mutations
_WORDS = ["paper", "x", "locked", "at_angle", "at_time", "line", "optimization", "box", "mesh", "sphere", "", "é" * 3]


def _typo(k: str, rng: random.Random) -> str:
    if not k:
        return "x"
    i = rng.randrange(len(k))
    op = rng.randrange(4)
    if op == 0:
        return k[:i] + k[i + 1:] or "y"
    if op == 1:
        return k[:i] + rng.choice("abcdefghijklmnopqrstuvwxyz_") + k[i:]
    if op == 2 and len(k) > 1:
        j = min(i + 1, len(k) - 1)
        return k[:i] + k[j] + k[i] + k[j + 1:]
    swaps = {"_deg": "_rad", "_rad": "_deg", "_mm": "_m", "_m": "_mm", "_s": "_ms", "_ms": "_s", "_deg_s": "_rad_s"}
    for a, b in swaps.items():
        if k.endswith(a):
            return k[: -len(a)] + rng.choice([b, "_kg", ""])
    return k + "_"


def _value(v: Any, rng: random.Random) -> Any:
    """A changed value: scaled, signed, of another type, shorter or longer."""
    op = rng.randrange(10)
    if isinstance(v, bool) or op == 0:
        return rng.choice([True, False, 0, 1.5, "1", [], {}, "x" * rng.choice([1, 100, 100_000])])
    if isinstance(v, (int, float)):
        choices = [v * 10 ** rng.randint(-6, 6), -v, 0, v + rng.uniform(-1, 1), float("nan"), float("inf"), 1e300, -1e300,
                   10**30, int(v) if isinstance(v, float) and math.isfinite(v) else v, rng.uniform(-400, 400)]
        return rng.choice(choices)
    if isinstance(v, str):
        return rng.choice(_WORDS + [_typo(v, rng), v.upper(), v * 50])
    if isinstance(v, list):
        if not v:
            return [0]
        w = list(v)
        op2 = rng.randrange(5)
        if op2 == 0:
            return w[:-1]
        if op2 == 1:
            return w + [w[-1]]
        if op2 == 2:
            return [w]
        i = rng.randrange(len(w))
        w[i] = _value(w[i], rng)
        return w
    if isinstance(v, dict):
        return mutate_table(v, rng, 1)
    return v


def mutate_table(t: dict[str, Any], rng: random.Random, n: int) -> dict[str, Any]:
    t = dict(t)
    for _ in range(n):
        if not t:
            t["x"] = 1
            continue
        k = rng.choice(list(t))
        op = rng.randrange(7)
        if op == 0:
            del t[k]
        elif op == 1:
            t[_typo(k, rng)] = t.pop(k)
        elif op == 2:
            t[rng.choice(["extra", "q_deg", "angle_deg", "joint", "mode", "kind", "file", "scale"])] = _value(t[k], rng)
        elif isinstance(t[k], dict) and op < 5:
            t[k] = mutate_table(t[k], rng, 1)
        elif _tables(t[k]) and op < 5:
            items = [dict(x) for x in t[k]]
            j = rng.randrange(len(items))
            items[j] = mutate_table(items[j], rng, 1)
            t[k] = items + ([items[j]] if rng.random() < 0.2 else [])
        else:
            t[k] = _value(t[k], rng)
    return t


def mutate(text: str, rng: random.Random) -> str:
    """A mutated problem file: most mutations edit the parsed tables; some edit the text itself."""
    if rng.random() < 0.1:
        cut = rng.randrange(len(text) + 1)
        return rng.choice([text[:cut], text[:cut] + rng.choice(["=", "[", "]]", '"', "\\", "\x00", "{a=", "."]) + text[cut:]])
    d = tomllib.loads(text)
    return dumps(mutate_table(copy.deepcopy(d), rng, rng.choice([1, 1, 1, 2, 3])))


# ------------------------------------------------------------------------------------ running
@dataclass
class Tally:
    files: int = 0
    check: Counter = field(default_factory=Counter)
    plan: Counter = field(default_factory=Counter)
    verified: int = 0
    numpy_checked: int = 0
    violations: list[str] = field(default_factory=list)

    def line(self) -> str:
        return (f"{self.files} files; check exit codes {dict(sorted(self.check.items()))}; plan exit codes "
                f"{dict(sorted(self.plan.items()))}; successes re-verified {self.verified}, numpy-checked "
                f"{self.numpy_checked}; violations {len(self.violations)}")


def _run(argv: list[str]) -> tuple[int, str]:
    from planner.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse
            rc = int(exc.code or 0)
    return rc, err.getvalue()


def numpy_check(csv: Path, problem: Any) -> list[str]:
    """An independent check of a written trajectory with numpy alone (see the module docstring)."""
    arm, j = problem.arm, problem.joint - 1
    rows = [line.split(",") for line in csv.read_text().splitlines()[1:]]
    a = np.array([[float(x) for x in [r[0], *r[2:]]] for r in rows])
    t, q, qd, qdd, qddd = a[:, 0], a[:, 1:7], a[:, 7:13], a[:, 13:19], a[:, 19:25]
    out = []
    h = problem.planner.period
    if np.abs(t - np.arange(len(t)) * h).max() > 1e-12 * max(1.0, t[-1]):
        out.append("time is not the uniform grid k·period")
    slack = 1 + 1e-6
    for name, x, lim in (("velocity", qd, arm.v_max), ("acceleration", qdd, arm.a_max), ("jerk", qddd, arm.j_max)):
        if np.any(np.abs(x) > lim * slack):
            out.append(f"{name} over its limit")
    if np.any(q < arm.q_min - 1e-9) or np.any(q > arm.q_max + 1e-9):
        out.append("a position limit is left")
    after = np.ones(len(t), bool) if not problem.failure.during_motion else np.array([r[1] not in ("nominal",) for r in rows])
    if np.any(q[after, j] != q[-1, j]):
        out.append("the locked joint moves")
    if len(t) > 1:
        err = np.abs(np.diff(q, axis=0) / h - 0.5 * (qd[1:] + qd[:-1]))
        seizure = np.array([a == "nominal" and b != "nominal" for a, b in zip([r[1] for r in rows[:-1]], [r[1] for r in rows[1:]])])
        err[seizure, j] = 0.0  # the failed joint's velocity drops to 0 at the seizure: the failure, not a planned motion
        peak = np.maximum(np.abs(qd).max(axis=0), 1e-9)
        if np.any(err > FD_TOL * peak + 1e-9):
            out.append(f"Δq/h disagrees with qd by {float((err / peak).max()) * 100:.3g}% of the peak")
    return out


def run_one(path: Path, out: Path, tally: Tally) -> None:
    from planner.problem.loader import load_problem

    tally.files += 1
    rc_c, err_c = _run(["check", str(path)])
    rc_p, err_p = _run(["plan", str(path), "-o", str(out), "--no-plots"])
    tally.check[rc_c] += 1
    tally.plan[rc_p] += 1
    where = f"{path.name}: "
    for cmd, rc, err in (("check", rc_c, err_c), ("plan", rc_p, err_p)):
        if rc not in (0, 1, 2):
            tally.violations.append(where + f"{cmd} exits {rc}: {err.strip()[:300]}")
        if rc == 2 and (err.count("\n") != 1 or not err.startswith(f"ftplan: error: {path}")):
            tally.violations.append(where + f"{cmd} exit 2 without one line naming the file: {err.strip()[:300]!r}")
        if "Traceback" in err:
            tally.violations.append(where + f"{cmd} printed a traceback")
    if rc_c == 0 and rc_p in (2, 3):
        tally.violations.append(where + f"check ok but plan exits {rc_p}: {err_p.strip()[:300]}")
    if rc_p == 0:
        rc_v, err_v = _run(["verify", str(out), "--problem", str(path)])
        tally.verified += rc_v == 0
        if rc_v != 0:
            tally.violations.append(where + f"a success does not re-verify (exit {rc_v}): {err_v.strip()[:200]}")
        bad = numpy_check(out / "trajectory.csv", load_problem(path))
        tally.numpy_checked += 1
        tally.violations += [where + b for b in bad]
    shutil.rmtree(out, ignore_errors=True)


def fuzz(workdir: Path, *, seed: int = 0, files: int | None = None, seconds: float | None = None,
         keep: Path | None = None) -> Tally:
    """Mutate the shipped problems round-robin from ``seed`` until ``files`` are run or ``seconds`` pass."""
    rng = random.Random(seed)
    sources = sorted(f for f in PROBLEMS.glob("*.toml") if not f.name.startswith("mission"))  # mission_*: missions
    shutil.copytree(PROBLEMS / "meshes", workdir / "meshes", dirs_exist_ok=True)
    tally = Tally()
    t0 = time.perf_counter()
    i = 0
    while (files is None or i < files) and (seconds is None or time.perf_counter() - t0 < seconds):
        src = sources[i % len(sources)]
        f = workdir / f"{src.stem}_{i}.toml"
        f.write_text(mutate(src.read_text(), rng), encoding="utf-8")
        before = len(tally.violations)
        run_one(f, workdir / "out", tally)
        if keep is not None and len(tally.violations) > before:
            shutil.copy(f, keep / f.name)
        f.unlink()
        i += 1
    return tally


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Fuzz ftplan's problem files (see tests/fuzz.py).")
    ap.add_argument("--files", type=int, default=10_000, help="mutated files to run")
    ap.add_argument("--seed", type=int, default=0, help="seed of the mutations")
    ap.add_argument("--keep", type=Path, help="copy every file that broke a promise into this folder")
    args = ap.parse_args(argv)
    import tempfile

    if args.keep:
        args.keep.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        tally = fuzz(Path(d), seed=args.seed, files=args.files, keep=args.keep)
    print(tally.line() + f"; {time.perf_counter() - t0:.0f} s")
    for v in tally.violations[:50]:
        print("  -", v)
    return 1 if tally.violations else 0


if __name__ == "__main__":
    sys.exit(main())
