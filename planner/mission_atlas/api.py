""":func:`atlas` — every cell of a mission (task × locked joint × lock angle) answered at the
mission's level, on the engine asked for — and its result, :class:`Atlas`.

The table is the same whatever the engine, the number of workers or how often the run was
interrupted and resumed: the cells are cut into the same chunks (:mod:`.cells`), each chunk is
computed the same way in any process (:mod:`.levels`) and the chunks' rows are put back in cell
order.
"""

from __future__ import annotations

import math
import platform
import time
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from planner.core.version import ftplan_version
from planner.output.atlas_files import write_atlas
from planner.output.files import OutputDir, sha256
from planner.problem.mission_spec import Mission
from robot.core.checks import echo
from robot.core.errors import InputError

from .cells import Chunk, chunk_size, chunks
from .engines import ENGINES, EngineOptions, check_options
from .levels import SCHEMA
from .parts import PartStore, run_key

#: The layout version of atlas.json.
ATLAS_FORMAT = 1
Progress = Callable[[int, int], Any]


def versions() -> dict[str, str | None]:
    """The versions that made an atlas (None: not installed)."""
    out: dict[str, str | None] = {"ftplan": ftplan_version(), "python": platform.python_version()}
    for name in ("numpy", "pyarrow", "dask", "distributed"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


@dataclass(frozen=True, eq=False)
class Atlas:
    """A mission's atlas: ``mission``, ``table`` (a ``pyarrow.Table``, one row per cell in cell
    order: task order, then joint, then lock angle ascending; columns of
    :data:`planner.mission_atlas.levels.SCHEMA`: ``task``, ``joint`` (1–6), ``angle_rad``, ``angle_deg``,
    ``feasible``, ``reason`` ("" when feasible), ``gamma_rad`` (NaN when infeasible), ``branch``
    ("" when none), ``manipulability``, ``clearance_m`` (NaN when not computed), ``duration_s``
    (NaN unless level plan), ``strategy``, ``verified``, ``level``) and the run's ``settings``."""

    mission: Mission
    table: pa.Table
    settings: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.table, pa.Table):
            raise InputError(f"table: expected a pyarrow.Table, got {type(self.table).__name__}")
        missing = [c for c in ("task", "joint", "angle_rad", "feasible") if c not in self.table.column_names]
        if missing:
            raise InputError(f"table: missing the column(s) {', '.join(missing)}")

    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame``."""
        return self.table.to_pandas()

    def _col(self, name: str) -> np.ndarray:
        return self.table.column(name).to_numpy(zero_copy_only=False)

    def safe_intervals(self, joint: int) -> list[tuple[float, float]]:
        """The lock angles of ``joint`` (1–6) at which **every** task is feasible, as maximal runs
        of consecutive grid angles ``(first, last)`` [rad], ascending. Runs are not joined across
        ±180° (a full-turn grid's last and first angles are reported as two runs)."""
        js = self._col("joint")
        if isinstance(joint, bool) or not isinstance(joint, (int, np.integer)) or int(joint) not in set(js.tolist()):
            raise InputError(f"joint: expected one of the atlas's joints {sorted(set(js.tolist()))}, got {echo(joint)}")
        sel = js == int(joint)
        a, ok = self._col("angle_rad")[sel], self._col("feasible")[sel].astype(bool)
        n_tasks = len(set(self._col("task")[sel].tolist()))
        u, inv = np.unique(a, return_inverse=True)
        every = np.ones(len(u), bool)
        np.logical_and.at(every, inv, ok)
        every &= np.bincount(inv, minlength=len(u)) == n_tasks  # a task with no row at an angle is not feasible there
        out: list[tuple[float, float]] = []
        k = 0
        while k < len(u):
            if not every[k]:
                k += 1
                continue
            s = k
            while k + 1 < len(u) and every[k + 1]:
                k += 1
            out.append((float(u[s]), float(u[k])))
            k += 1
        return out

    def survival(self) -> dict[str, float]:
        """Per task (in table order), the fraction of its cells that are feasible."""
        names, ok = self._col("task"), self._col("feasible").astype(bool)
        u, first, inv = np.unique(names, return_index=True, return_inverse=True)
        frac = np.bincount(inv, weights=ok, minlength=len(u)) / np.bincount(inv, minlength=len(u))
        return {str(u[i]): float(frac[i]) for i in np.argsort(first)}

    def summary(self) -> dict[str, Any]:
        """What atlas.json holds: per joint the safe intervals (rad and degrees), per task the
        survival fraction, the run's settings, the versions, the mission file's SHA-256, the rows."""
        joints = sorted({int(j) for j in self._col("joint").tolist()})
        safe = {}
        for j in joints:
            iv = self.safe_intervals(j)
            safe[str(j)] = {"rad": [list(x) for x in iv], "deg": [[math.degrees(a), math.degrees(b)] for a, b in iv]}
        m = self.mission
        return {"format": "ftplan-atlas", "format_version": ATLAS_FORMAT,
                "mission": {"name": m.name, "source": m.source, "sha256": self.settings.get("mission_sha256"),
                            "level": m.level, "tasks": [t.name for t in m.tasks], "joints": list(m.failures.joints)},
                "rows": self.table.num_rows, "safe_intervals": safe, "survival": self.survival(),
                "settings": dict(self.settings), "versions": versions()}

    def save(self, directory: str | Path, *, plots: bool = False) -> list[Path]:
        """Write atlas.parquet, atlas.csv, with ``plots`` the heat maps (atlas_overview.png and
        atlas_joint<j>.png), and atlas.json (:meth:`summary`) into ``directory``, atomically
        (:func:`planner.output.atlas_files.write_atlas`). Returns the paths, atlas.json last."""
        return write_atlas(directory, self.table, self.summary(), plots=plots)


def _mission_sha(m: Mission) -> str | None:
    p = Path(m.source)
    return sha256(p) if m.source not in ("<code>", "<dict>") and p.is_file() else None


def _check(mission: Any, progress: Any, out: Any, resume: Any) -> None:
    if not isinstance(mission, Mission):
        raise InputError(f"mission: expected a planner.Mission (load_mission(path)), got {type(mission).__name__}")
    if progress is not None and not callable(progress):
        raise InputError(f"progress: expected a callable (done_cells, total_cells), got {type(progress).__name__}")
    if out is not None and (not isinstance(out, (str, Path)) or not str(out).strip()):
        raise InputError(f"out: expected a folder to write the parts into, got {echo(out)}")
    if not isinstance(resume, bool):
        raise InputError(f"resume: expected True or False, got {echo(resume)}")
    if resume and out is None:
        raise InputError("resume: resuming reads the parts of an earlier run from its folder (expected out= with resume=True)")


def atlas(mission: Mission, *, engine: str = "local", workers: int | None = None, client: Any = None,
          scheduler: str | None = None, progress: Progress | None = None, out: str | Path | None = None,
          resume: bool = False) -> Atlas:
    """The atlas of ``mission`` at its level (``mission.level``). ``engine``: ``"local"`` (this
    process), ``"processes"`` (``workers`` spawned processes) or ``"dask"`` (``client``, or the
    scheduler at ``scheduler`` = ``tcp://HOST:PORT``, or a LocalCluster of ``workers`` processes
    started and closed here); see :mod:`planner.mission_atlas.engines`. ``progress(done_cells,
    total_cells)`` is called after each chunk. ``out``: a folder where each finished chunk is
    written as a Parquet part (``out/parts/``, locked against another run for the run's time);
    ``resume`` reuses the parts of an interrupted run there. Ctrl-C stops the engine (work
    cancelled, cluster closed) and raises ``KeyboardInterrupt``."""
    _check(mission, progress, out, resume)
    opts = EngineOptions(workers, client, scheduler)
    check_options(engine, opts)
    size = chunk_size(mission)
    cks = chunks(mission, size)
    total = sum(c.cells for c in cks)
    t0 = time.perf_counter()
    with ExitStack() as stack:
        store = None
        results: dict[int, pa.Table] = {}
        if out is not None:
            stack.enter_context(OutputDir(Path(out), ()))  # the folder is ours (locked) for the run
            store = PartStore(Path(out), run_key(mission, size))
            results = store.start(cks, resume)
        resumed = len(results)
        count = [sum(results[c].num_rows for c in results)]
        if progress is not None and resumed:
            progress(count[0], total)

        def done(chunk: Chunk, rows: pa.Table) -> None:
            if store is not None:
                store.write(chunk, rows)
            results[chunk.id] = rows
            count[0] += chunk.cells
            if progress is not None:
                progress(count[0], total)

        info = ENGINES[engine](mission, [c for c in cks if c.id not in results], done, opts)
    table = pa.concat_tables([results[c.id] for c in cks]) if cks else SCHEMA.empty_table()
    settings = {"engine": engine, **info, "level": mission.level, "cells": total, "chunks": len(cks), "chunk_cells": size,
                "resumed_chunks": resumed, "wall_s": time.perf_counter() - t0, "mission_sha256": _mission_sha(mission),
                "out": None if out is None else str(out)}
    return Atlas(mission, table, settings)
