"""Strategies are plugins: a strategy defined and registered here, in the test module alone, runs
through plan, plan.json, the summary and verify_plan with no other edit; verify holds it to what
its spec promises (tests/test_structure.py finds no import cycle anywhere)."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace

import numpy as np
import pytest

from planner import plan, save_plan, summary, verify_plan
from planner.core.status import Status
from planner.core.strategy import Promise, StrategySpec, find_spec, spec_of, strategy_names
from planner.output.files import JSON_NAME, read_plan
from planner.paths.contract import PathRequest, PathResult, PathSegment
from planner.paths.registry import register_strategy, strategies, unregister_strategy
from planner.problem.loader import problem_from_dict
from planner.problem.spec import PlannerOptions
from robot.core.errors import InputError

#: The toy's spec: one joint-space phase of its own label, ending on the goal.
TOY = StrategySpec("toy", "toy glide", (("glide",),), {"glide": Promise.JOINT_MOVE})


@dataclass(frozen=True)
class ToyOptions:
    """The toy's own options: how many waypoints its straight joint move has."""

    waypoints: int = 50


class ToyStrategy:
    """A straight joint-space move from the start to the grasp candidate's own configuration."""

    spec = TOY
    name = TOY.name

    def options_from(self, options: PlannerOptions) -> ToyOptions:
        return ToyOptions(max(2, options.waypoints // 2))

    def plan(self, request: PathRequest) -> PathResult:
        r, o = request, self.options_from(request.options)
        if r.goal_q is None or not np.all(np.isfinite(r.goal_q)):
            return PathResult(False, Status.INFEASIBLE, "no configuration at the grasp", self.name)
        q0, q1 = np.asarray(r.q_start, float), np.asarray(r.goal_q, float)
        W = q0 + np.linspace(0.0, 1.0, o.waypoints)[:, None] * (q1 - q0)
        W[-1] = q1
        W[:, r.joint - 1] = r.angle  # the locked joint bit for bit
        return PathResult(True, Status.OK, f"a toy glide of {o.waypoints} waypoints", self.name, (PathSegment("glide", W),))


@pytest.fixture
def toy():
    """The toy strategy, registered for one test and forgotten after."""
    s = register_strategy(ToyStrategy())
    yield s
    unregister_strategy(s.name)
    assert "toy" not in strategy_names() and find_spec("toy") is None


def _problem(paths: list[str]):
    """The paper arm, joint 2 locked 10° off the paper's start, its goal FK(qf), |γ| ≤ 45°."""
    return problem_from_dict({"robot": {"preset": "paper"}, "failure": {"joint": 2, "mode": "locked"},
                              "start": {"q_deg": [0, 40, 30, 10, -80, 30]}, "goal": {"q_deg": [5, 60, 65, 10, -120, 90]},
                              "envelope": {"axis": "x", "gamma_deg": [-45, 45]}, "planner": {"paths": paths}}, source="toy")


def test_a_strategy_registered_from_a_test_runs_through_plan_files_summary_and_verify(toy, tmp_path):
    p = _problem(["toy"])
    assert p.planner.paths == ("toy",) and strategies(p.planner.paths) == [toy]
    r = plan(p)
    assert r.success, r.reason
    assert r.path.strategy == "toy" and set(r.trajectory.phase.tolist()) == {"glide"}
    assert verify_plan(p, r).ok
    text = summary(r)
    assert "the toy glide" in text and "verified" in text, text
    written = save_plan(r, tmp_path, plots=True, html=True)
    assert tmp_path / JSON_NAME in written and tmp_path / "view.html" in written
    d = json.loads((tmp_path / JSON_NAME).read_text())
    assert d["path"]["strategy"] == "toy" and d["path"]["reason"] == "a toy glide of 50 waypoints"
    assert (tmp_path / "joint_motion.png").exists() and not (tmp_path / "tool_path.png").exists()  # no straight line
    _, rec, mismatch = read_plan(tmp_path)
    assert not mismatch and rec is not None and rec.strategy == "toy"
    v = verify_plan(p, rec)
    assert v.ok, v.failures


def test_verify_holds_a_plugin_to_its_spec(toy):
    """Relabelled to a phase sequence its spec does not allow (the approach's), the toy's plan
    fails; so does a plan claiming a strategy the problem does not allow."""
    p = _problem(["toy", "free"])
    r = plan(p)
    assert r.success and r.path.strategy == "toy", r.reason
    rec = r.record
    n = len(rec.trajectory)
    ph = np.where(np.arange(n) < n // 2, "transfer", "approach")
    v = verify_plan(p, replace(rec, trajectory=replace(rec.trajectory, phase=ph)))
    assert not v.ok and any("[transfer, approach] are not what the toy strategy makes ([glide])" in f for f in v.failures), v.failures
    v = verify_plan(p, replace(rec, strategy="line"))
    assert not v.ok and any("'line' is not one the problem allows" in f for f in v.failures), v.failures


def test_without_registration_the_name_is_unknown_and_specs_must_fit():
    with pytest.raises(InputError, match="unknown path strategy 'toy'"):
        _problem(["toy"])
    with pytest.raises(InputError, match=r"unknown path strategy 'toy' \(expected one of 'line', 'approach', 'free'"):
        spec_of("toy")
    with pytest.raises(InputError, match="already means a joint move"):  # a label means one thing everywhere
        register_strategy(replace_spec(ToyStrategy(), StrategySpec("toy", "toy", (("transfer",),), {"transfer": Promise.ON_LINE})))
    assert find_spec("toy") is None
    with pytest.raises(InputError, match="already registered"):
        register_strategy(replace_spec(ToyStrategy(), StrategySpec("line", "mine", (("glide",),), {"glide": Promise.JOINT_MOVE})))
    with pytest.raises(InputError, match="not with a move to the goal"):
        StrategySpec("still", "still", (("wait",),), {"wait": Promise.STANDS_STILL})
    with pytest.raises(InputError, match="the failure's"):
        StrategySpec("stop", "stop", (("stop",),), {"stop": Promise.JOINT_MOVE})


def replace_spec(strategy: ToyStrategy, spec: StrategySpec) -> ToyStrategy:
    """``strategy`` with another spec (and its name)."""
    strategy.spec, strategy.name = spec, spec.name  # type: ignore[misc]
    return strategy


def test_the_built_in_specs_say_what_the_output_reads():
    assert strategy_names()[:3] == ("line", "approach", "free")
    assert [spec_of(n).title for n in ("line", "approach", "free")] == ["line", "transfer and approach", "free path"]
    assert [spec_of(n).line_phase for n in ("line", "approach", "free")] == ["line", "approach", None]

