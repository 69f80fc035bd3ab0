"""The 30-task trial of issue 12, through the API as a mission planner would run it: the paper arm,
the paper's goal FK(qf) from q0 with joint j (1..6) shifted by −20, −10, 0, 10, 20° and locked
there, |γ| ≤ 45°, every path strategy. Every task with a fault-tolerant grasp must be planned,
verified and say which strategy and candidate it used; the 13 without one must say why."""

from __future__ import annotations

import numpy as np
import pytest

from planner import plan
from planner.problem.loader import problem_from_dict
from planner.verify.acceptance import verify_plan

Q0 = [0, 30, 30, 10, -80, 30]
QF = [5, 60, 65, 10, -120, 90]
TASKS = [(j, dq) for j in range(1, 7) for dq in (-20, -10, 0, 10, 20)]
#: The tasks with no exact fault-tolerance root in the envelope (the grasp stage says so).
NO_GRASP = {(1, -10), (1, 0), (3, -20), (3, -10), (3, 0), (3, 10), (3, 20), (4, 10), (4, 20), (5, -10), (5, 0), (5, 10), (5, 20)}


def _problem(j: int, dq: float, paths: list[str]):
    q = list(Q0)
    q[j - 1] += dq
    return problem_from_dict({"robot": {"preset": "paper"}, "failure": {"joint": j, "mode": "locked"}, "start": {"q_deg": q},
                              "goal": {"q_deg": QF}, "envelope": {"axis": "x", "gamma_deg": [-45, 45]},
                              "planner": {"paths": paths}})


@pytest.fixture(scope="module")
def trial():
    return {t: plan(_problem(*t, ["line", "approach", "free"])) for t in TASKS}


def test_every_task_with_a_grasp_is_planned_and_verified(trial):
    assert len(NO_GRASP) == 13
    for (j, dq), r in trial.items():
        if (j, dq) in NO_GRASP:
            assert not r.success and r.stage.value == "grasp", (j, dq, r.reason)
            assert "no exact fault-tolerance root inside the envelope" in r.reason
            continue
        assert r.success, (j, dq, r.reason)
        assert r.path.strategy in ("line", "approach", "free") and r.path.strategy in r.reason
        assert r.candidate is not None and r.candidate.feasible
        v = verify_plan(r.problem, r)  # independently, once more
        assert v.ok, (j, dq, v.failures)
        assert np.all(r.trajectory.q[:, j - 1] == r.trajectory.q[0, j - 1])


def test_the_strategies_are_tried_in_order_and_say_why(trial):
    """A plan that used approach or free records why the line (and approach) failed first."""
    later = [r for r in trial.values() if r.success and r.path.strategy != "line"]
    assert later, "the trial needs more than the line"
    for r in later:
        tried = [a.strategy for a in r.attempts]
        assert "line" in tried and all(a.reason for a in r.attempts)
        if r.path.strategy == "free":
            assert "approach" in tried


def test_the_line_alone_plans_fewer(trial):
    """With the paper's method alone (paths = ["line"]) the same tasks plan only in part: the
    other strategies are what closes the gap."""
    line_only = sum(plan(_problem(j, dq, ["line"])).success for j, dq in TASKS if (j, dq) not in NO_GRASP)
    assert line_only < sum(r.success for r in trial.values()) == 17
