"""What one chunk of an atlas computes, by level: a registry ``{level: (mission, chunk) -> table}``.

``"feasibility"``: :meth:`robot.Arm.gamma_table` per (task, joint) piece — feasible within the
task's γ range, the smallest-|γ| exact root, its branch, the locked arm's manipulability.
``"grasp"``: the pipeline's failure and grasp stages on each cell's problem
(:meth:`~planner.problem.mission_spec.MissionTask.problem_for`), as :func:`planner.plan` calls
them (the task's geometry, clearance and weights honoured). ``"plan"``: :func:`planner.plan` on each
cell's problem. A chunk's solvers live in one :class:`~planner.core.solvers.SolverCache` made for
the chunk and dropped after it (no state outlives a chunk), so a chunk's rows are the same in any
process. Every level returns the rows as a ``pyarrow.Table`` of :data:`SCHEMA`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import pyarrow as pa

from planner.core.solvers import SolverCache
from planner.problem.mission_spec import Mission
from planner.stages.pipeline import plan
from planner.stages.scenes import build_scenes
from planner.stages.steps import failure_stage, grasp_stage
from robot.model.branch import BRANCHES

from .cells import Chunk, Piece

#: The columns of an atlas, one row per cell (SI, units in the names).
SCHEMA = pa.schema([
    ("task", pa.string()), ("joint", pa.int8()), ("angle_rad", pa.float64()), ("angle_deg", pa.float64()),
    ("feasible", pa.bool_()), ("reason", pa.string()), ("gamma_rad", pa.float64()), ("branch", pa.string()),
    ("manipulability", pa.float64()), ("clearance_m", pa.float64()), ("duration_s", pa.float64()),
    ("strategy", pa.string()), ("verified", pa.bool_()), ("level", pa.string()),
])
NAN = float("nan")


class _Rows:
    """Rows gathered column by column, then one table of :data:`SCHEMA`."""

    def __init__(self, level: str) -> None:
        self.level = level
        self.cols: dict[str, list[Any]] = {f.name: [] for f in SCHEMA}

    def add(self, task: str, joint: int, angle: float, *, feasible: bool, reason: str = "", gamma: float = NAN,
            branch: str = "", manipulability: float = NAN, clearance: float = NAN, duration: float = NAN,
            strategy: str = "", verified: bool = False) -> None:
        """One cell's row."""
        self.extend(task, joint, [angle], [feasible], reason=[reason], gamma=[gamma], branch=[branch],
                    manipulability=[manipulability], clearance=[clearance], duration=[duration], strategy=[strategy],
                    verified=[verified])

    def extend(self, task: str, joint: int, angles: Any, feasible: Any, *, reason: Sequence[str], gamma: Any,
               branch: Sequence[str], manipulability: Any, clearance: Any = None, duration: Any = None,
               strategy: Sequence[str] | None = None, verified: Sequence[bool] | None = None) -> None:
        """The rows of one (task, joint) piece: each column a sequence of the piece's length (K,)
        (clearance, duration, strategy, verified: NaN, NaN, "", False where not given); γ is NaN
        where the cell is not feasible."""
        n = len(angles)
        ok = [bool(v) for v in feasible]
        a = [float(x) for x in angles]
        cols = self.cols
        for name, vals in (("task", [task] * n), ("joint", [joint] * n), ("angle_rad", a),
                           ("angle_deg", [math.degrees(x) for x in a]), ("feasible", ok), ("reason", list(reason)),
                           ("gamma_rad", [float(g) if v else NAN for g, v in zip(gamma, ok, strict=True)]),
                           ("branch", list(branch)), ("manipulability", [float(m) for m in manipulability]),
                           ("clearance_m", [NAN] * n if clearance is None else [float(c) for c in clearance]),
                           ("duration_s", [NAN] * n if duration is None else [float(d) for d in duration]),
                           ("strategy", [""] * n if strategy is None else list(strategy)),
                           ("verified", [False] * n if verified is None else [bool(v) for v in verified]),
                           ("level", [self.level] * n)):
            cols[name] += vals

    def table(self) -> pa.Table:
        return pa.Table.from_pydict(self.cols, schema=SCHEMA)


def _label(branch: Any) -> str:
    return "" if branch is None else str(branch)


def _num(x: float | None) -> float:
    return NAN if x is None else float(x)


def feasibility(mission: Mission, chunk: Chunk) -> pa.Table:
    """The γ table of each piece of ``chunk`` (one sweep per (task, joint))."""
    rows = _Rows("feasibility")
    for pc in chunk.pieces:
        task = mission.tasks[pc.task]
        angles = mission.failures.angles[pc.joint][pc.start:pc.stop]
        env = task.envelope
        lo, hi = env.gamma_range
        gt = mission.arm.gamma_table(task.T, pc.joint, angles, axis=env.axis, gamma_range=(lo, hi))
        why = f"no exact γ root in [{math.degrees(lo):.6g}°, {math.degrees(hi):.6g}°]"
        labels = [str(BRANCHES[b]) if ok and b >= 0 else "" for ok, b in zip(gt.feasible[0], gt.branch[0].tolist(), strict=True)]
        rows.extend(task.name, pc.joint, angles, gt.feasible[0], reason=["" if ok else why for ok in gt.feasible[0]],
                    gamma=gt.gamma[0], branch=labels, manipulability=gt.manipulability[0])
    return rows.table()


def _cells(mission: Mission, pc: Piece) -> list[tuple[Any, float]]:
    return [(mission.tasks[pc.task], float(a)) for a in mission.failures.angles[pc.joint][pc.start:pc.stop]]


def grasp(mission: Mission, chunk: Chunk) -> pa.Table:
    """The failure and grasp stages of each cell, called as :func:`planner.plan` calls them."""
    rows, solvers = _Rows("grasp"), SolverCache()
    for pc in chunk.pieces:
        for task, a in _cells(mission, pc):
            p = task.problem_for(pc.joint, a)
            fr = failure_stage(p)
            if not fr.success:
                rows.add(task.name, pc.joint, a, feasible=False, reason=fr.reason)
                continue
            gr = grasp_stage(p, fr, build_scenes(p), solvers=solvers)
            w = gr.winner
            if not gr.success or w is None:
                rows.add(task.name, pc.joint, a, feasible=False, reason=gr.reason)
                continue
            rows.add(task.name, pc.joint, a, feasible=True, gamma=float(w.gamma), branch=_label(w.branch),
                     manipulability=float(w.manipulability), clearance=_num(w.clearance))
    return rows.table()


def plan_level(mission: Mission, chunk: Chunk) -> pa.Table:
    """:func:`planner.plan` on each cell, from the task's start with the joint locked."""
    rows, solvers = _Rows("plan"), SolverCache()
    for pc in chunk.pieces:
        for task, a in _cells(mission, pc):
            r = plan(task.problem_for(pc.joint, a), solvers=solvers)
            c = r.candidate
            if not r.success or c is None or r.trajectory is None:
                rows.add(task.name, pc.joint, a, feasible=False, reason=r.reason)
                continue
            rows.add(task.name, pc.joint, a, feasible=True, gamma=float(c.gamma), branch=_label(c.branch),
                     manipulability=float(c.manipulability), clearance=_num(c.clearance),
                     duration=float(r.trajectory.duration), strategy="" if r.path is None else str(r.path.strategy),
                     verified=bool(r.acceptance is not None and r.acceptance.ok))
    return rows.table()


#: level -> what a chunk computes.
LEVEL_FUNCTIONS: dict[str, Callable[[Mission, Chunk], pa.Table]] = {
    "feasibility": feasibility, "grasp": grasp, "plan": plan_level,
}


def solve_chunk(mission: Mission, chunk: Chunk) -> pa.Table:
    """The rows of ``chunk`` at the mission's level, in cell order."""
    return LEVEL_FUNCTIONS[mission.level](mission, chunk)

