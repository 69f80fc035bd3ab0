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
ATLAS_FILES = (ATLAS_PARQUET, ATLAS_CSV, ATLAS_JSON)


def write_atlas(directory: str | Path, table: Any, summary: dict[str, Any]) -> list[Path]:
    """Write ``table`` (a ``pyarrow.Table``) as atlas.parquet and atlas.csv and ``summary`` as
    atlas.json into ``directory`` (made if missing). Returns the paths, atlas.json last."""
    import pyarrow.csv as pcsv
    import pyarrow.parquet as pq

    if not isinstance(directory, (str, Path)) or not str(directory).strip():
        raise InputError(f"directory: expected a directory to write the atlas into, got {echo(directory)}")
    with OutputDir(Path(directory), ATLAS_FILES) as od:
        pq.write_table(table, od.file(ATLAS_PARQUET))
        pcsv.write_csv(table, od.file(ATLAS_CSV))
        od.file(ATLAS_JSON).write_text(dumps(summary) + "\n", encoding="utf-8")
        names = od.commit(last=ATLAS_JSON)
    return [Path(directory) / n for n in names]
