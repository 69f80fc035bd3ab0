"""The cells of a mission's atlas in one fixed order, and the chunks they are cut into.

A cell is (task, joint, lock angle). The order is the task order of the mission, then the joint
order of its failure grid, then the grid's angles (ascending). A :class:`Chunk` is a run of
consecutive cells, several whole (task, joint) pairs where the level is fast, a few cells where
it is slow, so that one chunk is ≥ ~50 ms of work and the scheduling of chunks costs little. The
chunks depend only on the mission and the level, so chunk ids are stable across runs (resume).
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.problem.mission_spec import Mission

#: Cells per chunk by level: the γ table answers ~30,000 cells per CPU-second (a (task, joint) pair of
#: 72 angles ~2–5 ms), so 2,048 cells are ~70 ms; a grasp cell is ~0.05–1 s (with a scene), a plan
#: cell ~0.05–5 s.
CHUNK_CELLS = {"feasibility": 2048, "grasp": 4, "plan": 2}
#: A smaller mission is cut into at least MIN_CHUNKS chunks (so that a cluster's workers share it),
#: of no fewer than CHUNK_FLOOR cells each (so that scheduling still costs little).
MIN_CHUNKS = 16
CHUNK_FLOOR = {"feasibility": 512, "grasp": 4, "plan": 2}


def chunk_size(mission: Mission) -> int:
    """Cells per chunk for ``mission`` (by its level and size alone, so chunks are stable across runs)."""
    level = mission.level
    total = len(mission.tasks) * sum(len(mission.failures.angles[j]) for j in mission.failures.joints)
    return min(CHUNK_CELLS[level], max(CHUNK_FLOOR[level], -(-total // MIN_CHUNKS)))


@dataclass(frozen=True)
class Piece:
    """The angles ``start:stop`` (indices into the grid of ``joint``, 1–6) of task number ``task``
    (index into ``mission.tasks``)."""

    task: int
    joint: int
    start: int
    stop: int

    @property
    def cells(self) -> int:
        return self.stop - self.start


@dataclass(frozen=True)
class Chunk:
    """Chunk number ``id`` (0, 1, … in cell order): its ``pieces`` in cell order."""

    id: int
    pieces: tuple[Piece, ...]

    @property
    def cells(self) -> int:
        return sum(p.cells for p in self.pieces)


def chunks(mission: Mission, size: int | None = None) -> tuple[Chunk, ...]:
    """The mission's cells cut into chunks of about ``size`` cells (default: :func:`chunk_size`):
    (task, joint) pairs of at most ``size`` angles are grouped whole until a chunk
    holds ≥ ``size`` cells; a longer pair is cut into pieces of ``size`` angles, each a chunk."""
    n = chunk_size(mission) if size is None else int(size)
    if n < 1:
        raise ValueError(f"size: expected at least 1 cell per chunk, got {n}")
    out: list[Chunk] = []
    group: list[Piece] = []

    def close() -> None:
        if group:
            out.append(Chunk(len(out), tuple(group)))
            group.clear()

    for i in range(len(mission.tasks)):
        for j in mission.failures.joints:
            K = len(mission.failures.angles[j])
            if K > n:
                close()
                for a in range(0, K, n):
                    out.append(Chunk(len(out), (Piece(i, j, a, min(a + n, K)),)))
                continue
            group.append(Piece(i, j, 0, K))
            if sum(p.cells for p in group) >= n:
                close()
    close()
    return tuple(out)

