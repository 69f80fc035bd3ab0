"""The result of a planning run (:class:`PlanResult`), its plain-JSON form (``plan.json``, whose
layout ``docs/plan.schema.json`` documents) and its summary for a person."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.core.status import Stage, Status
from planner.verify.acceptance import PlanRecord, Verification
from robot.model.branch import on_branch

if TYPE_CHECKING:
    from planner.core.trajectory import JointTrajectory
    from planner.paths.registry import PathResult
    from planner.problem.spec import Problem
    from robot import Branch

    from .grasp import GraspCandidate, GraspResult
    from .pipeline import FailureResult



@dataclass(frozen=True)
class Attempt:
    """A (grasp candidate, path strategy) pair that was tried and failed: the candidate's rank
    ``index`` among the feasible ones, the ``stage`` it failed at and why."""

    index: int
    candidate: "GraspCandidate"
    strategy: str
    stage: Stage
    reason: str

    def describe(self) -> str:
        c = self.candidate
        return f"γ = {math.degrees(c.gamma):.4f}°{on_branch(c.branch)} by {self.strategy} fails: {self.reason}"

    def to_dict(self) -> dict[str, Any]:
        return {"candidate": self.index, "gamma_rad": self.candidate.gamma, "branch": str(self.candidate.branch),
                "strategy": self.strategy, "stage": self.stage.value, "reason": self.reason}


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Everything :func:`planner.pipeline.plan` decided and measured.

    ``status`` OK or INFEASIBLE, ``stage`` where it stopped (``Stage.DONE`` on success), ``reason``
    in words. The stage results: ``failure``, ``grasp`` (every candidate, ranked), ``path``,
    ``timing`` and ``acceptance`` of the winning attempt; ``candidate`` the grasp candidate the path
    reached (on the arm's own branch); ``attempts`` every (candidate, strategy) tried before, with
    why it failed. ``trajectory`` (None unless ``success``) is the whole motion on one grid, each
    sample labelled with its phase. ``stage_times`` [s] per stage and in total."""

    success: bool
    status: Status
    stage: Stage
    reason: str
    problem: "Problem"
    failure: "FailureResult | None" = None
    grasp: "GraspResult | None" = None
    candidate: "GraspCandidate | None" = None
    path: "PathResult | None" = None
    timing: Any = None
    acceptance: Verification | None = None
    trajectory: "JointTrajectory | None" = None
    attempts: tuple[Attempt, ...] = ()
    stage_times: dict[str, float] = field(default_factory=dict)

    # -- the choice
    @property
    def gamma(self) -> float | None:
        """The fault-tolerance angle [rad] of the grasp used."""
        return None if self.candidate is None else self.candidate.gamma

    @property
    def branch(self) -> "Branch | None":
        return None if self.candidate is None else self.candidate.branch

    @property
    def goal_q(self) -> np.ndarray | None:
        """The joints [rad] the motion ends at (the grasp)."""
        return None if self.trajectory is None else self.trajectory.q[-1].copy()

    @property
    def goal_pose(self) -> np.ndarray | None:
        return None if self.candidate is None else self.candidate.pose

    @property
    def locked_angle(self) -> float | None:
        return None if self.failure is None else self.failure.angle

    @property
    def phases(self) -> dict[str, tuple[float, float]]:
        """Each phase's first and last sample time [s]: ``nominal``, ``stop`` and the path's."""
        tr = self.trajectory
        if tr is None:
            return {}
        out: dict[str, tuple[float, float]] = {}
        for name in dict.fromkeys(str(x) for x in tr.phase):
            idx = np.flatnonzero(tr.phase_mask(name))
            out[name] = (float(tr.t[idx[0]]), float(tr.t[idx[-1]]))
        return out

    @property
    def path_start(self) -> float:
        """The time [s] the fault-tolerant path starts (where the stop ends; 0 for a joint already locked)."""
        tr = self.trajectory
        if tr is None or self.failure is None or self.failure.prefix is None or not len(self.failure.prefix):
            return 0.0
        return float(self.failure.prefix.t[-1])

    @property
    def record(self) -> PlanRecord | None:
        """What this plan claims, for :func:`planner.verify.verify_plan` (None without a trajectory)."""
        if self.trajectory is None or self.candidate is None or self.path is None or self.failure is None:
            return None
        c = self.candidate
        return PlanRecord(self.trajectory, c.gamma, c.slide, c.tilt, self.path.strategy, self.failure.t_fail,
                          self.failure.angle)

    @property
    def report(self) -> dict[str, Any]:
        """The acceptance figures, with the timing's lower bounds (names fixed; None where not measured)."""
        out: dict[str, Any] = {} if self.acceptance is None else dict(self.acceptance.figures)
        tm = self.timing
        ok = tm is not None and tm.success
        for k in ("duration", "toppra_duration", "ruckig_p2p_duration", "lower_bound", "ratio"):
            out[f"path_{k}" if k == "duration" else k] = float(getattr(tm, k)) if ok else None
        segs = () if self.path is None else self.path.segments
        out["waypoints"] = sum(len(g.waypoints) for g in segs) if segs else None
        return out

    # -- for people and for files
    def summary(self) -> str:
        """A few lines for a person: what failed, what was chosen and why, duration, margins."""
        from planner.output.summary import summary

        return summary(self)

    def to_dict(self) -> dict[str, Any]:
        """The ``plan.json`` layout (strict JSON after :func:`planner.io.plain`: no NaN or inf)."""
        from planner.output.files import plain
        from planner.output.summary import plan_dict

        return plain(plan_dict(self))
