"""The mission atlas (issue 19, items 3–6): the cells in a fixed order and their chunks; the same table
in-process, in a spawned process pool and on a real Dask LocalCluster; every feasibility cell as
``arm.lock(j, θ).solve_gamma(T).smallest()`` answers it, grasp and plan cells as ``choose_grasp`` and
``plan`` do; Parquet parts and resume (a foreign part refused, an interrupted run resumed); an
unreachable scheduler; safe intervals and survival on a hand-made table; the saved files."""

from __future__ import annotations

import copy
import json
import math
import time
import tomllib
from dataclasses import replace

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import planner
from planner.mission_atlas import CONNECT_TIMEOUT, Atlas, atlas
from planner.mission_atlas import cells as cells_mod
from planner.mission_atlas.cells import chunks
from planner.mission_atlas.levels import SCHEMA
from planner.mission_atlas.parts import KEY, PARTS
from planner.output.files import sha256
from planner.problem import FailureGrid, mission_from_dict
from planner.stages.grasp import choose_grasp, grasp_geometry
from planner.stages.scenes import build_scenes
from robot import BRANCHES
from robot.core.errors import InputError

from .conftest import ROOT

DEMO = ROOT / "problems" / "mission_demo.toml"
DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def small():
    """3 tasks (one with geometry and the full turn of γ, two narrow) × joints 2 and 5 × 10°: 216 cells."""
    d = copy.deepcopy(tomllib.loads(DEMO.read_text()))
    d["tasks"] = [d["tasks"][i] for i in (0, 2, 6)]
    d["failures"] = {"joints": [2, 5], "step_deg": 10}
    return mission_from_dict(d, source=str(DEMO), base_dir=DEMO.parent)


@pytest.fixture
def pairs(monkeypatch):
    """Chunks of one (task, joint) pair (36 cells) so the small mission has 6 chunks."""
    monkeypatch.setitem(cells_mod.CHUNK_CELLS, "feasibility", 36)


@pytest.fixture(scope="module")
def local(small):
    return atlas(small)


def same(a: pa.Table, b: pa.Table) -> None:
    """Identical tables: schema, row order, every value (NaN where NaN)."""
    assert a.schema.equals(b.schema)
    assert a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a.column(name).to_numpy(zero_copy_only=False), b.column(name).to_numpy(zero_copy_only=False)
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), name
        else:
            assert (x == y).all(), name


# ---------------------------------------------------------------------------------------- cells
def test_chunks_cover_every_cell_once_in_cell_order(small):
    for size in (1, 7, 36, 50, 1024):
        cks = chunks(small, size)
        assert [c.id for c in cks] == list(range(len(cks)))
        flat = [(p.task, p.joint, k) for c in cks for p in c.pieces for k in range(p.start, p.stop)]
        want = [(i, j, k) for i in range(3) for j in (2, 5) for k in range(36)]
        assert flat == want, size
        assert all(c.cells <= max(size, 36) + 35 for c in cks)
        assert chunks(small, size) == cks  # stable ids
    assert len(chunks(small, 1024)) == 1 and len(chunks(small, 36)) == 6 and len(chunks(small, 50)) == 3
    assert [c.cells for c in chunks(small, 10)] == [10, 10, 10, 6] * 6  # a pair longer than a chunk is cut


def test_table_columns_and_order(small, local):
    t = local.table
    assert t.schema.equals(SCHEMA) and t.num_rows == small.cells == 216
    d = local.to_pandas()
    assert list(d.task.unique()) == [x.name for x in small.tasks]
    assert d.joint.tolist() == ([2] * 36 + [5] * 36) * 3
    assert np.allclose(d.angle_rad, np.tile(np.r_[small.failures.angles[2], small.failures.angles[5]], 3))
    assert np.allclose(d.angle_deg, np.degrees(d.angle_rad))
    assert (d.level == "feasibility").all() and not d.verified.any() and d.strategy.eq("").all()
    assert d.clearance_m.isna().all() and d.duration_s.isna().all()
    assert 0 < d.feasible.sum() < len(d)
    assert (d.reason[d.feasible] == "").all() and d.reason[~d.feasible].str.startswith("no exact γ root in [").all()
    assert d.gamma_rad[~d.feasible].isna().all() and (d.branch[~d.feasible] == "").all()
    assert d.branch[d.feasible].isin([str(b) for b in BRANCHES]).all()
    assert "camera_port" in local.survival() and local.settings["engine"] == "local"


def test_every_feasibility_cell_is_solve_gamma_s_smallest_root(small, local):
    arm, d = small.arm, local.to_pandas()
    for row in d.itertuples():
        task = small.task(row.task)
        env = task.envelope
        r = arm.lock(row.joint, row.angle_rad).solve_gamma(task.T, env.axis, gamma_range=env.gamma_range).smallest()
        where = f"{row.task}, joint {row.joint} at {row.angle_deg:.6g}°"
        assert row.feasible == (r is not None), where
        if r is not None:
            assert abs(row.gamma_rad - r.gamma) <= 1e-9, where
            assert row.branch == str(r.branch), where
            assert abs(row.manipulability - r.manipulability) <= 1e-9 * max(1.0, r.manipulability), where


# -------------------------------------------------------------------------------------- engines
def test_same_table_in_process_in_a_process_pool_and_on_a_dask_cluster(small, pairs):
    from distributed import Client, LocalCluster

    ref = atlas(small)
    assert ref.settings["chunks"] == 6
    pool = atlas(small, engine="processes", workers=2)
    same(ref.table, pool.table)
    assert pool.settings["workers"] == 2
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        seen: list[tuple[int, int]] = []
        on = atlas(small, engine="dask", client=client, progress=lambda k, n: seen.append((k, n)))
        same(ref.table, on.table)
        assert on.settings["workers"] == 2
        assert [n for _, n in seen] == [216] * 6 and [k for k, _ in seen] == sorted(k for k, _ in seen) and seen[-1][0] == 216
        assert client.status == "running"  # a client given is the caller's: not closed
        # Again and again on one client: each run ships its own copy of the mission. With one key for
        # the same mission, a run's release of it could reach the scheduler after the next run had
        # scattered it again, and that run's chunks failed ("lost dependencies") or spun.
        keys: list[str] = []
        scatter = client.scatter

        def spy(*a, **kw):
            f = scatter(*a, **kw)
            keys.append(f.key)
            return f

        client.scatter = spy
        for _ in range(3):
            same(ref.table, atlas(small, engine="dask", client=client).table)
        assert len(set(keys)) == 3


def test_an_unreachable_scheduler_is_an_input_error_within_the_timeout(small):
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=r"tcp://127\.0\.0\.1:9: no Dask scheduler answered within"):
        atlas(small, engine="dask", scheduler="tcp://127.0.0.1:9")
    assert time.perf_counter() - t0 <= CONNECT_TIMEOUT + 10.0


@pytest.mark.parametrize("kw, match", [
    ({"engine": "gpu"}, "engine: expected one of"),
    ({"workers": 2}, "workers: the local engine"),
    ({"engine": "processes", "workers": 0}, "workers: expected a whole number"),
    ({"engine": "processes", "scheduler": "tcp://h:1"}, "only with engine='dask'"),
    ({"engine": "dask", "scheduler": "localhost"}, "scheduler: expected a Dask scheduler address"),
    ({"resume": True}, "resume: resuming reads the parts"),
    ({"progress": 3}, "progress: expected a callable"),
])
def test_bad_options_are_one_line_input_errors(small, kw, match):
    with pytest.raises(InputError, match=match):
        atlas(small, **kw)


# ---------------------------------------------------------------------------- grasp and plan
def test_grasp_level_cells_are_choose_grasp_s_answers(small):
    grid = FailureGrid((5,), {5: np.array([0.0, 90.0]) * DEG})
    m = replace(small, tasks=(small.task("grapple_fixture"), small.task("camera_port")), failures=grid, level="grasp")
    d = atlas(m).to_pandas()
    assert len(d) == 4 and (d.level == "grasp").all()
    for row in d.itertuples():
        p = m.task(row.task).problem_for(row.joint, row.angle_rad)
        scenes = build_scenes(p)
        geo = None if scenes.world is None else grasp_geometry(scenes.world)
        gr = choose_grasp(p.arm, p.goal.pose, row.joint, row.angle_rad, envelope=p.envelope, weights=p.planner.weights,
                          geometry=geo, min_clearance=p.clearance.min_clearance, q_ref=p.start_q)
        where = f"{row.task} at {row.angle_deg:g}°"
        assert row.feasible == gr.success, where
        if gr.success:
            assert abs(row.gamma_rad - gr.winner.gamma) <= 1e-9 and row.branch == str(gr.winner.branch), where
            assert abs(row.manipulability - gr.winner.manipulability) <= 1e-9, where
            if gr.winner.clearance is None:
                assert math.isnan(row.clearance_m), where
            else:
                assert abs(row.clearance_m - gr.winner.clearance) <= 1e-9, where
        else:
            assert row.reason == gr.reason and math.isnan(row.gamma_rad), where
    assert d.feasible.any() and not np.isnan(d.clearance_m[d.task == "grapple_fixture"]).all()


def test_plan_level_cells_are_plan_s_answers(small):
    grid = FailureGrid((5,), {5: np.array([90.0, 100.0]) * DEG})
    m = replace(small, tasks=(small.task("handle_vertical"), small.task("camera_port")), failures=grid, level="plan")
    d = atlas(m).to_pandas()
    assert len(d) == 4 and (d.level == "plan").all()
    for row in d.itertuples():
        r = planner.plan(m.task(row.task).problem_for(row.joint, row.angle_rad))
        where = f"{row.task} at {row.angle_deg:g}°"
        assert row.feasible == r.success, where
        if r.success:
            assert abs(row.gamma_rad - r.gamma) <= 1e-9 and row.branch == str(r.branch), where
            assert row.strategy == r.path.strategy and row.verified == r.acceptance.ok, where
            assert abs(row.duration_s - r.trajectory.duration) <= 1e-9, where
        else:
            assert row.reason == r.reason and math.isnan(row.duration_s) and not row.verified, where
    assert d.feasible.any() and d.verified[d.feasible].all()


# ------------------------------------------------------------------------------ parts, resume
def test_parts_are_written_and_a_run_resumes_from_them(small, local, pairs, tmp_path):
    a = atlas(small, out=tmp_path)
    parts = sorted((tmp_path / PARTS).glob("chunk-*.parquet"))
    assert [p.name for p in parts] == [f"chunk-{i:05d}.parquet" for i in range(6)]
    same(local.table, a.table)
    meta = pq.read_schema(parts[0]).metadata
    assert len(meta[KEY]) == 64
    for p in parts[1::2]:
        p.unlink()
    seen: list[int] = []
    b = atlas(small, out=tmp_path, resume=True, progress=lambda k, n: seen.append(k))
    same(local.table, b.table)
    assert b.settings["resumed_chunks"] == 3 and seen == [108, 144, 180, 216]
    assert len(list((tmp_path / PARTS).glob("chunk-*.parquet"))) == 6
    # without resume: afresh (every chunk run again)
    assert atlas(small, out=tmp_path).settings["resumed_chunks"] == 0


def test_a_part_of_another_run_is_refused(small, pairs, tmp_path):
    atlas(small, out=tmp_path)
    p = tmp_path / PARTS / "chunk-00002.parquet"
    t = pq.read_table(p)
    pq.write_table(t.replace_schema_metadata({**t.schema.metadata, KEY: b"0" * 64}), p)
    with pytest.raises(InputError, match=r"chunk-00002\.parquet: a part of another run .*drop --resume"):
        atlas(small, out=tmp_path, resume=True)
    other = replace(small, failures=FailureGrid((2,), {2: small.failures.angles[2]}))  # another mission: refused too
    atlas(small, out=tmp_path)
    with pytest.raises(InputError, match="a part of another run"):
        atlas(other, out=tmp_path, resume=True)


def test_an_interrupted_run_resumes_to_the_same_table(small, local, pairs, tmp_path):
    def stop(k: int, n: int) -> None:
        if k >= 72:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atlas(small, out=tmp_path, progress=stop)
    assert len(list((tmp_path / PARTS).glob("chunk-*.parquet"))) == 2
    b = atlas(small, out=tmp_path, resume=True)  # the folder's lock was released
    assert b.settings["resumed_chunks"] == 2
    same(local.table, b.table)


# ------------------------------------------------------------------------- intervals, survival
def _hand_made(small, rows):
    cols = {f.name: [] for f in SCHEMA}
    for task, joint, deg, ok in rows:
        vals = dict(task=task, joint=joint, angle_rad=deg * DEG, angle_deg=float(deg), feasible=ok, reason="" if ok else "x",
                    gamma_rad=0.0 if ok else math.nan, branch="", manipulability=math.nan, clearance_m=math.nan,
                    duration_s=math.nan, strategy="", verified=False, level="feasibility")
        for k, v in vals.items():
            cols[k].append(v)
    return Atlas(small, pa.Table.from_pydict(cols, schema=SCHEMA))


def test_safe_intervals_and_survival_on_a_hand_made_table(small):
    a_ok = [1, 1, 0, 1, 1, 1, 0, 1]
    b_ok = [1, 1, 1, 1, 0, 1, 1, 1]
    degs = [-30, -20, -10, 0, 10, 20, 30, 40]
    rows = [("a", 3, g, bool(o)) for g, o in zip(degs, a_ok)] + [("b", 3, g, bool(o)) for g, o in zip(degs, b_ok)]
    rows += [("a", 1, 0, True), ("b", 1, 0, False), ("a", 1, 10, True), ("b", 1, 10, True)]
    at = _hand_made(small, rows)
    got = [(round(x / DEG, 9), round(y / DEG, 9)) for x, y in at.safe_intervals(3)]
    assert got == [(-30, -20), (0, 0), (20, 20), (40, 40)]
    assert [(round(x / DEG, 9), round(y / DEG, 9)) for x, y in at.safe_intervals(1)] == [(10, 10)]
    assert at.survival() == {"a": 8 / 10, "b": 8 / 10}
    with pytest.raises(InputError, match="joint: expected one of the atlas's joints"):
        at.safe_intervals(4)
    missing = _hand_made(small, [("a", 2, 0, True), ("b", 2, 0, True), ("a", 2, 10, True)])
    assert [round(x / DEG) for x, _ in missing.safe_intervals(2)] == [0]  # b has no row at 10°: not safe there


def test_save_writes_the_table_and_the_summary(small, local, tmp_path):
    paths = local.save(tmp_path / "out")
    assert [p.name for p in paths] == ["atlas.csv", "atlas.parquet", "atlas.json"]
    same(local.table, pq.read_table(paths[1]))
    assert len(paths[0].read_text().splitlines()) == 217
    s = json.loads(paths[2].read_text())
    assert s["rows"] == 216 and s["mission"]["sha256"] == sha256(DEMO)
    assert set(s["safe_intervals"]) == {"2", "5"}
    for j in (2, 5):
        iv = local.safe_intervals(j)
        assert s["safe_intervals"][str(j)]["rad"] == [list(x) for x in iv]
        assert np.allclose(np.array(s["safe_intervals"][str(j)]["deg"]).reshape(-1, 2), np.degrees(iv).reshape(-1, 2))
    assert s["survival"] == local.survival()
    assert s["settings"]["engine"] == "local" and s["settings"]["level"] == "feasibility"
    assert {"ftplan", "numpy", "pyarrow", "dask"} <= set(s["versions"])


def test_ctrl_c_stops_a_process_pool_run(small, pairs):
    at: list[float] = []

    def stop(k: int, n: int) -> None:
        at.append(time.perf_counter())
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atlas(small, engine="processes", workers=2, progress=stop)
    assert len(at) == 1 and time.perf_counter() - at[0] < 5.0  # the other chunks were not waited for


def test_a_killed_dask_worker_does_not_change_the_table(small, local, monkeypatch):
    import os
    import signal

    from distributed import Client, LocalCluster

    monkeypatch.setitem(cells_mod.CHUNK_CELLS, "feasibility", 2)  # 108 chunks: work left when a worker dies
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        pids = sorted(client.run(os.getpid).values())
        killed: list[int] = []

        def kill_one(k: int, n: int) -> None:
            if not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        on = atlas(small, engine="dask", client=client, progress=kill_one)
    assert killed and on.settings["chunks"] == 108
    same(local.table, on.table)


def test_the_names_are_exported_and_stay_functions():
    """``planner.atlas`` is the function even after its package is imported (a package named
    ``planner.atlas`` would replace the function by itself on the first import of one of its modules)."""
    import planner.mission_atlas.api

    assert planner.atlas is atlas and planner.Atlas is Atlas and callable(planner.atlas)
    assert {"atlas", "Atlas"} <= set(planner.__all__)




# ------------------------------------------------------------------------------------ the command
def _coarse_demo(tmp_path):
    """The demo mission with joints 2 and 5 at 60°: 144 cells (it names no file of its own)."""
    text = DEMO.read_text().replace("joints = [1, 2, 3, 4, 5, 6]\nstep_deg = 5", "joints = [2, 5]\nstep_deg = 60", 1)
    assert "step_deg = 60" in text
    f = tmp_path / "mission_demo.toml"
    f.write_text(text)
    return f


def test_the_command_writes_the_table_the_summary_and_the_heat_maps(tmp_path, capsys):
    from planner.cli import main

    f = _coarse_demo(tmp_path)
    out = tmp_path / "atlas"
    assert main(["atlas", str(f), "-o", str(out)]) == 0
    said = capsys.readouterr()
    names = {p.name for p in out.iterdir()}
    assert {"atlas.parquet", "atlas.csv", "atlas.json", "atlas_overview.png", "atlas_joint2.png", "atlas_joint5.png"} <= names
    assert "atlas_joint1.png" not in names
    doc = json.loads((out / "atlas.json").read_text())
    assert doc["rows"] == 12 * 2 * 6 == pq.read_table(out / "atlas.parquet").num_rows
    assert "12 tasks × 2 joints, 144 cells at level feasibility" in said.out and "joint 5 locked:" in said.out
    assert "atlas: 144 of 144 cells (100 %)" in said.err  # plain progress lines when stderr is no terminal
    # a second run of fewer joints leaves no heat map of the first behind
    f.write_text(f.read_text().replace("joints = [2, 5]", "joints = [5]"))
    assert main(["atlas", str(f), "-o", str(out), "--json", "--no-plots"]) == 0
    assert json.loads(capsys.readouterr().out)["rows"] == 72
    assert not (out / "atlas_joint2.png").exists() and not (out / "atlas_overview.png").exists()


@pytest.mark.parametrize("flags, said", [
    (["--workers", "0"], "--workers: expected 1 to 1024"),
    (["--dask", "remote:2"], "--dask: expected local:N"),
    (["--scheduler", "tcp://127.0.0.1:9"], "tcp://127.0.0.1:9"),
])
def test_the_commands_engine_flags_are_checked(tmp_path, capsys, flags, said):
    from planner.cli import main

    f = _coarse_demo(tmp_path)
    assert main(["atlas", str(f), "-o", str(tmp_path / "o"), *flags]) == 2
    err = capsys.readouterr().err
    assert said in err and len(err.strip().splitlines()) == 1, err
