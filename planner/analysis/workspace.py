"""A problem's workspaces: the healthy arm's and the locked arm's (paper Figs 2–3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from planner.problem.spec import Problem
from robot.model.workspace import Workspace, sample_workspace

from .sweep import locked_angle


@dataclass(frozen=True, eq=False)
class WorkspaceReport:
    """Healthy and failed workspaces (:class:`robot.model.workspace.Workspace`) and their volume ratio."""

    healthy: Workspace
    failed: Workspace
    ratio: float

    def to_dict(self) -> dict[str, Any]:
        return {"healthy_volume_m3": self.healthy.volume, "failed_volume_m3": self.failed.volume, "ratio": self.ratio,
                "samples": len(self.healthy.points), "voxel_m": self.healthy.voxel,
                "locked_joint": self.failed.locked_joint, "locked_angle_rad": self.failed.locked_angle}


def workspace_problem(problem: Problem, *, n: int = 200_000, voxel: float = 0.1, seed: int = 0) -> WorkspaceReport:
    """Monte-Carlo workspaces of the healthy arm and of the arm with the problem's joint locked."""
    h = sample_workspace(problem.arm, n, voxel=voxel, seed=seed)
    f = sample_workspace(problem.arm, n, locked_joint=problem.joint, locked_angle=locked_angle(problem), voxel=voxel, seed=seed)
    return WorkspaceReport(h, f, f.ratio_to(h))
