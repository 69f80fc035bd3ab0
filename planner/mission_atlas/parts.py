"""Finished chunks on disk: one Parquet part per chunk in ``OUT/parts/``, for resuming a run.

Each part (``parts/chunk-00012.parquet``) is written to a temporary name and moved in with
``os.replace``, so a run killed at any moment (Ctrl-C, kill -9) leaves only whole parts. A part's
metadata holds the run key (:func:`run_key`: a hash of the mission's contents and cells, the
level, the chunk size and the versions of ftplan, numpy and pyarrow) and its chunk id. A resumed
run reads the parts with its key and runs the other chunks; a part with another key is refused
(it belongs to another mission, level or version). A run that does not resume starts afresh: the
parts of an earlier run are removed first.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from planner.core.version import ftplan_version
from planner.problem.mission_spec import Mission
from robot.core.errors import InputError

from .cells import Chunk
from .levels import SCHEMA

PARTS = "parts"
KEY = b"ftplan_atlas_key"
CHUNK = b"ftplan_atlas_chunk"
#: The layout of a part; a change makes the old parts another run's.
PART_FORMAT = 1


def run_key(mission: Mission, chunk_cells: int) -> str:
    """The SHA-256 (hex) of what decides a run's rows: the mission's data and cells (each task's
    name, pose, envelope and problem; the failure grid), its level, the chunk size and versions."""
    h = hashlib.sha256()
    h.update(json.dumps(dict(mission.data), sort_keys=True, default=repr).encode())
    for t in mission.tasks:
        h.update(t.name.encode() + b"\0" + np.ascontiguousarray(t.T, dtype=np.float64).tobytes() + repr(t.envelope).encode())
        h.update(json.dumps(dict(t.problem.data), sort_keys=True, default=repr).encode())
    for j in mission.failures.joints:
        h.update(bytes([j]) + np.ascontiguousarray(mission.failures.angles[j], dtype=np.float64).tobytes())
    h.update(f"{mission.level}|{chunk_cells}|{PART_FORMAT}|{ftplan_version()}|{np.__version__}|{pa.__version__}".encode())
    return h.hexdigest()


def part_name(chunk_id: int) -> str:
    return f"chunk-{chunk_id:05d}.parquet"


class PartStore:
    """The parts folder of one run (``out/parts``) under run key ``key``."""

    def __init__(self, out: Path, key: str) -> None:
        self.dir, self.key = Path(out) / PARTS, key

    def start(self, chunks: tuple[Chunk, ...], resume: bool) -> dict[int, pa.Table]:
        """Make the folder; with ``resume`` the rows of the parts already written, by chunk id
        (a part of another run: :class:`InputError`); without, remove every part there."""
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{self.dir}: cannot create the parts folder ({exc.strerror})") from None
        for tmp in self.dir.glob(".chunk-*.tmp*"):  # a write cut short
            tmp.unlink(missing_ok=True)
        found = sorted(self.dir.glob("chunk-*.parquet"))
        if not resume:
            for p in found:
                p.unlink()
            return {}
        cells = {c.id: c.cells for c in chunks}
        out: dict[int, pa.Table] = {}
        for p in found:
            cid, rows = self._read(p)
            if cid not in cells or rows.num_rows != cells[cid]:
                raise self._foreign(p)
            out[cid] = rows
        return out

    def _read(self, p: Path) -> tuple[int, pa.Table]:
        try:
            rows = pq.read_table(p)
        except (OSError, pa.ArrowException):
            raise InputError(f"{p}: an unreadable part (drop --resume to start afresh, or use another folder)") from None
        meta = rows.schema.metadata or {}
        if meta.get(KEY) != self.key.encode() or CHUNK not in meta or not rows.schema.remove_metadata().equals(SCHEMA):
            raise self._foreign(p)
        return int(meta[CHUNK]), rows.replace_schema_metadata(None)

    @staticmethod
    def _foreign(p: Path) -> InputError:
        return InputError(f"{p}: a part of another run (another mission, level or ftplan version): drop --resume to "
                          "start afresh, or use another folder")

    def write(self, chunk: Chunk, rows: pa.Table) -> None:
        """Write the chunk's rows as its part, atomically."""
        final = self.dir / part_name(chunk.id)
        tmp = self.dir / f".{final.name}.tmp{os.getpid()}"
        pq.write_table(rows.replace_schema_metadata({KEY: self.key.encode(), CHUNK: str(chunk.id).encode()}), tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, final)
