"""The files of a mission atlas: ``atlas.parquet`` and ``atlas.csv`` (the table, one row per cell)
and ``atlas.json`` (the summary), written as every ftplan run writes (:class:`~.files.OutputDir`:
locked, written aside, moved in at once, ``atlas.json`` last). This module takes a
``pyarrow.Table`` and a summary dict and knows nothing of how they were made.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robot.core.checks import echo
from robot.core.errors import InputError

from .files import OutputDir, dumps

ATLAS_JSON, ATLAS_PARQUET, ATLAS_CSV = "atlas.json", "atlas.parquet", "atlas.csv"
#: The heat maps: every joint's feasibility on one page, and one page per locked joint.
OVERVIEW_PNG = "atlas_overview.png"
JOINT_PNGS = tuple(f"atlas_joint{j}.png" for j in range(1, 7))
ATLAS_FILES = (ATLAS_PARQUET, ATLAS_CSV, *JOINT_PNGS, OVERVIEW_PNG, ATLAS_JSON)


def write_atlas(directory: str | Path, table: Any, summary: dict[str, Any], *, plots: bool = False) -> list[Path]:
    """Write ``table`` (a ``pyarrow.Table``) as atlas.parquet and atlas.csv, with ``plots`` its heat
    maps (:mod:`planner.output.plots.atlas`: the overview and one page per locked joint), and
    ``summary`` as atlas.json into ``directory`` (made if missing), all in one commit: an earlier
    run's files of these names not written now (a joint no longer in the grid) go. Returns the
    paths, atlas.json last."""
    import pyarrow.csv as pcsv
    import pyarrow.parquet as pq

    if not isinstance(directory, (str, Path)) or not str(directory).strip():
        raise InputError(f"directory: expected a directory to write the atlas into, got {echo(directory)}")
    with OutputDir(Path(directory), ATLAS_FILES) as od:
        pq.write_table(table, od.file(ATLAS_PARQUET))
        pcsv.write_csv(table, od.file(ATLAS_CSV))
        if plots and table.num_rows:
            from .plots.atlas import plot_atlas_joint, plot_atlas_overview

            for j in sorted({int(x) for x in table.column("joint").to_pylist()}):
                plot_atlas_joint(table, j, od.file(JOINT_PNGS[j - 1]))
            plot_atlas_overview(table, od.file(OVERVIEW_PNG))
        od.file(ATLAS_JSON).write_text(dumps(summary) + "\n", encoding="utf-8")
        names = od.commit(last=ATLAS_JSON)
    return [Path(directory) / n for n in names]
