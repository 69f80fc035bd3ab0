"""Every Python snippet of the README runs when pasted alone into a fresh interpreter (a reader
tries one section, not the whole page in order), from the repository root, and the values its
comments show are the values returned, in the unit returned."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: What a snippet's comments claim: (the line's code, the comment's words, an expression for the
#: value they stand for, that value, its tolerance; None: equal). The comment is checked to say it.
CLAIMS = [
    ("result = plan(load_problem", "", "result.success", True, None),
    ("result.success, result.status", "True, Status.OK, Stage.DONE", "[result.success, str(result.status.name), "
     "str(result.stage.name)]", [True, "OK", "DONE"], None),
    ("result.path.strategy, [a.describe()", '"line"', "result.path.strategy", "line", None),
    ("for joint in range(1, 7)", "", "r.success", True, None),
    ("gamma = locked.solve_gamma(T)", "-0.17453318 rad (-10.0000148°)", "gamma", -0.17453318, 5e-9),
    ("gamma = locked.solve_gamma(T)", "-0.17453318 rad (-10.0000148°)", "float(np.degrees(gamma))", -10.0000148, 5e-8),
    ("assert r.success and np.all", "", "bool(r.success)", True, None),
    ("miss.success, miss.reason, miss.closest", "7.4e-8 m", "miss.closest.position_error", 7.4e-8, 0.05e-8),
    ("np.degrees(roots.smallest().gamma)", "-1.4694°", "float(np.degrees(roots.smallest().gamma))", -1.4694, 5e-5),
    ("np.degrees(sweep.compensation_range", "47.35°..123.23°",
     "[float(x) for x in np.degrees(sweep.compensation_range(PAPER_BRANCH))]", [47.35, 123.23], 5e-3),
    ("grasp.success, grasp.reason", "", "bool(grasp.success)", True, None),
    ("motion.success, motion.reason, motion.timing.ratio", "1.045 x the lower bound", "motion.timing.ratio", 1.045, 5e-4),
    ("motion.success, motion.reason, motion.timing.ratio", '"... 2.124 s, verified"', "motion.reason.endswith('2.124 s, verified')",
     True, None),
    ("motion.path.line.attitude_deviation", "0.103 rad (5.90°)", "motion.path.line.attitude_deviation", 0.103, 5e-4),
    ("motion.path.line.attitude_deviation", "0.103 rad (5.90°)", "float(np.degrees(motion.path.line.attitude_deviation))",
     5.90, 5e-3),
    ("r.acceptance.torques.brake_peak", "1.91 N·m", "r.acceptance.torques.brake_peak", 1.91, 5e-3),
    ("sim.max_attitude_error", "0.00014 rad (0.008°)", "sim.max_attitude_error", 0.00014, 5e-6),
]


def _snippets() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)


def test_the_readme_has_snippets_for_each_api_section():
    assert len(_snippets()) >= 5


def test_every_claim_names_a_line_of_a_snippet_and_its_comment_says_it():
    for code, words, *_ in CLAIMS:
        lines = [ln for s in _snippets() for ln in s.splitlines() if ln.lstrip().startswith(code)]
        assert len(lines) == 1, f"README: no single snippet line starts with {code!r}"
        assert words in lines[0].partition("#")[2], f"README: the comment of {code!r} no longer says {words!r}"


def _run_alone(code: str, probes: list[str]) -> list:
    """Run ``code`` in a fresh interpreter from the repository root; the values of ``probes`` after it."""
    probe = "\nimport json as _json\nprint('@@probe ' + _json.dumps([" + ", ".join(probes) + "]))\n"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    run = subprocess.run([sys.executable, "-c", code + probe], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=900)
    assert run.returncode == 0, f"the snippet fails when run alone:\n{code}\n{run.stderr[-3000:]}"
    return json.loads(next(ln for ln in run.stdout.splitlines() if ln.startswith("@@probe "))[8:])


@pytest.mark.parametrize("k", range(len(_snippets())), ids=lambda k: f"snippet{k + 1}")
def test_each_readme_snippet_runs_alone_and_shows_what_it_returns(k):
    code = _snippets()[k]
    mine = [c for c in CLAIMS if any(ln.lstrip().startswith(c[0]) for ln in code.splitlines())]
    got = _run_alone(code, [c[2] for c in mine])
    for (line, words, expr, want, tol), value in zip(mine, got, strict=True):
        if tol is None:
            assert value == want, f"README snippet {k + 1}: {expr} is {value!r}, the comment of {line!r} says {words!r}"
        else:
            assert value == pytest.approx(want, abs=tol), f"README snippet {k + 1}: {expr} is {value!r} ({words!r})"
