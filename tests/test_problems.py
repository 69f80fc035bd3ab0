"""Every shipped problem file plans (or, the infeasible one, says why), through the API and the CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from planner import load_problem, plan, plan_dict, summary
from planner.cli import main
from planner.output.files import read_csv
from planner.timing import jerk_switch_rate
from robot.model.spatial import pose_error

from .conftest import check_written_plan
from .test_timing_jerk import MAX_SWITCH_RATE

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"
FILES = sorted(f for f in PROBLEMS.glob("*.toml") if not f.name.startswith("mission"))  # mission_*: missions
INFEASIBLE = {"infeasible.toml", "panel_everything_collides.toml"}


def test_the_shipped_set_is_complete():
    names = {f.name for f in FILES}
    assert {"paper_case1.toml", "paper_case2.toml", "paper_sweep.toml", "infeasible.toml", "mesh_grasp.toml"} <= names
    assert {f"lock_joint{j}.toml" for j in range(1, 7)} <= names
    assert {"puma560_lock3.toml", "kuka_kr6_lock5.toml", "ur5_urdf_lock2.toml", "offset_wrist_lock2.toml"} <= names  # other arms


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_problem_file_plans_and_verifies(path, tmp_path, capsys):
    rc = main(["plan", str(path), "-o", str(tmp_path), "--no-plots", "--format", "both"])
    out = capsys.readouterr().out
    d = check_written_plan(tmp_path)
    if path.name in INFEASIBLE:
        assert rc == 1 and "INFEASIBLE" in out and not d["success"] and d["reason"]
        assert not (tmp_path / "trajectory.csv").exists()
        return
    assert rc == 0, out
    assert d["success"] and d["acceptance"]["ok"]
    p = load_problem(path)
    traj, _ = read_csv(tmp_path / "trajectory.csv")
    j = p.joint - 1
    phases = {x["name"]: (x["t0_s"], x["t1_s"]) for x in d["trajectory"]["phases"]}
    after = traj.t >= (phases["stop"][0] if "stop" in phases else 0.0)
    assert np.all(traj.q[after, j] == traj.q[-1, j])  # the CSV keeps the locked joint bit-exact
    chosen = d["grasp"]["chosen"]
    goal = np.array(chosen["pose"])
    assert max(pose_error(p.arm.fk(traj.q[-1]), goal)) <= 1e-9
    # the jerk does not chatter (issue 18, item 13): a few switches per second per joint at most
    rate = jerk_switch_rate(traj.t, traj.qddd, p.arm.j_max)
    assert rate.max() <= MAX_SWITCH_RATE, rate
    lo, hi = p.envelope.gamma_range
    assert lo <= chosen["gamma_rad"] <= hi
    # the written plan re-verifies from the files alone
    assert main(["verify", str(tmp_path), "--problem", str(path)]) == 0
    assert "verified" in capsys.readouterr().out


def test_paper_case2_reproduces_the_paper(printed):
    p = load_problem(PROBLEMS / "paper_case2.toml")
    r = plan(p)
    assert r.success, r.reason
    assert round(math.degrees(r.gamma), 4) == -10.0
    np.testing.assert_allclose(np.degrees(r.goal_q), printed["eq22_qq_deg"], atol=1e-4)
    assert math.degrees(r.acceptance.figures["attitude_deviation"]) < 2.0  # the paper: "< 2°"
    assert list(r.phases) == ["nominal", "stop", "line"]
    json.dumps(plan_dict(r), allow_nan=False)


def test_mesh_problem_avoids_the_clamp():
    r = plan(load_problem(PROBLEMS / "mesh_grasp.toml"))
    assert r.success, r.reason
    assert r.acceptance.figures["clearance_min"] >= 0.005 and r.candidate.clearance >= 0.005
    assert abs(r.candidate.slide) > 0.01  # the paper's grasp (no slide) is blocked by the clamp


def test_verify_catches_a_tampered_plan(tmp_path, capsys):
    path = PROBLEMS / "paper_case1.toml"
    assert main(["plan", str(path), "-o", str(tmp_path), "--no-plots"]) == 0
    csv = tmp_path / "trajectory.csv"
    lines = csv.read_text().splitlines()
    row = lines[len(lines) // 2].split(",")
    row[3] = repr(float(row[3]) + 1e-6)  # nudge joint 2 (locked; columns t_s, phase, joint1_q_rad, joint2_q_rad) in one sample
    lines[len(lines) // 2] = ",".join(row)
    csv.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["verify", str(tmp_path), "--problem", str(path)]) == 1
    out = capsys.readouterr().out
    assert "locked joint 2" in out and "trajectory.csv is not the file this plan.json was written with" in out


def test_the_papers_printed_goal_matrix_is_a_valid_goal(printed):
    """Eq. 21's T06 as printed (4 decimals, orthonormal only to 1e-4) is accepted as a goal pose:
    joint 2 locked at 52.0547° reaches it with γ ≈ 0 and lands on eq. 22's joint vector."""
    from planner import problem_from_dict

    T = np.array(printed["eq21_T06_mm"])
    d = {"robot": {"preset": "paper"}, "failure": {"joint": 2, "angle_deg": 52.0547},
         "start": {"q_deg": [0, 52.0547, 30, 10, -80, 30]},
         "goal": {"position_mm": T[:3, 3].tolist(), "rotation": T[:3, :3].tolist()},
         "envelope": {"gamma_deg": [-1, 1]}}
    r = plan(problem_from_dict(d))
    assert r.success, r.reason
    assert abs(math.degrees(r.gamma)) < 0.02
    np.testing.assert_allclose(np.degrees(r.goal_q), printed["eq22_qq_deg"], atol=0.02)


def test_goal_rotations_given_three_ways_agree():
    """The same goal as a matrix, a [w, x, y, z] quaternion and ZYX Euler angles (the paper's)."""
    from planner import problem_from_dict
    from robot import Arm
    from robot.model.spatial import euler_zyx_from_matrix

    arm = Arm.paper()
    T = arm.fk(np.deg2rad([5, 60, 65, 10, -120, 90]))
    R = T[:3, :3]
    w = 0.5 * math.sqrt(1 + np.trace(R))
    quat = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
    base = {"robot": {"preset": "paper"}, "failure": {"joint": 2, "angle_deg": 60}, "start": {"q_deg": [0, 60, 30, 10, -80, 30]}}
    for rot in ({"rotation": R.tolist()}, {"quaternion": quat}, {"euler_zyx_rad": euler_zyx_from_matrix(R).tolist()}):
        p = problem_from_dict({**base, "goal": {"position_m": T[:3, 3].tolist(), **rot}})
        np.testing.assert_allclose(p.goal.pose, T, atol=1e-12)


def test_plan_and_verify_measure_clearance_on_the_same_samples(tmp_path, capsys):
    """One sampling rule (planner.verify.clearance_samples): the figures plan records and those
    ftplan verify measures from the written files are the same numbers."""
    from planner import verify_plan
    from planner.output.files import read_plan
    from planner.verify.acceptance import clearance_samples

    path = PROBLEMS / "mesh_grasp.toml"
    assert main(["plan", str(path), "-o", str(tmp_path), "--no-plots"]) == 0
    d = json.loads((tmp_path / "plan.json").read_text())
    planned = d["acceptance"]["figures"]
    _, rec, mismatch = read_plan(tmp_path)
    assert not mismatch
    again = verify_plan(load_problem(path), rec).figures
    for k in ("clearance_min", "clearance_min_time", "clearance_samples"):
        assert planned[k] is not None and planned[k] == again[k], k
    idx = clearance_samples(rec.trajectory)
    # the stop is planned by ftplan and checked like the path (issue 18, item 1); the nominal motion apart
    assert planned["clearance_samples"] == len(idx) == int(np.sum(rec.trajectory.phase != "nominal"))
    assert np.sum(rec.trajectory.phase == "stop") > 0


def test_progress_fires_once_per_stage_in_order():
    from planner.core.status import Stage
    from planner.stages.pipeline import ProgressEvent

    events: list[ProgressEvent] = []
    r = plan(load_problem(PROBLEMS / "paper_case2.toml"), progress=events.append)
    assert r.success
    assert [e.stage for e in events] == [Stage.FAILURE, Stage.GRASP, Stage.PATH, Stage.TIMING, Stage.ACCEPTANCE]
    assert all(isinstance(e.message, str) and e.message for e in events)
    assert [e.elapsed for e in events] == sorted(e.elapsed for e in events)
    assert events[2].data["candidates"] >= 1
    # the count the summary prints ("candidate 1 of 2 feasible"); the wrist-flip twins share one pose
    assert events[2].data == {"candidates": sum(c.feasible for c in r.grasp.candidates), "poses": 1}
    assert f"of {events[2].data['candidates']} feasible" in summary(r)


def test_every_stage_result_says_success_status_stage_and_reason():
    from planner.core.status import Stage, Status

    r = plan(load_problem(PROBLEMS / "paper_case1.toml"))
    for part, stage in ((r.failure, Stage.FAILURE), (r.grasp, Stage.GRASP), (r.path, Stage.PATH), (r.timing, Stage.TIMING),
                        (r.acceptance, Stage.ACCEPTANCE)):
        assert part.success is True and part.status is Status.OK and part.stage is stage and part.reason, part
    assert r.status is Status.OK and r.stage is Stage.DONE
    bad = plan(load_problem(PROBLEMS / "infeasible.toml"))
    assert bad.status is Status.INFEASIBLE and bad.stage is Stage.GRASP and bad.grasp.status is Status.INFEASIBLE


def test_the_selection_names_a_wrist_flip_twin_as_the_candidate_used():
    """A line tried to candidate 1 may end on its wrist-flip twin's branch (candidate 2, the same
    pose): the plan used candidate 2, and ``why`` says it was tried as candidate 1."""
    from planner.stages.pipeline import _selection

    s = _selection(("line", "approach", "free"), 4, 2, [(0, "line", "acceptance"), (2, "line", "accepted")], (3, "line"))
    assert s.tried[-1] == (2, "line", "accepted") and s.winner == (3, "line") and (s.candidates, s.poses) == (4, 2)
    assert s.why == ("line on candidate 4: the first strategy in the order (line, approach, free) to succeed on any candidate, "
                     "on its best-ranked candidate; failed before: line on candidate 1 (tried as candidate 3: candidate 4 "
                     "is its wrist-flip twin, the same pose on the branch the path reached it on)")
    none = _selection(("line", "free"), 2, 2, [(0, "line", "path"), (1, "line", "timing"), (0, "free", "path"),
                                              (1, "free", "path")], None)
    assert none.winner is None
    assert none.why == ("no pair succeeded: 4 tried, strategy-major (line, free, each on every one of 2 candidate pose(s)) — "
                        "failed: line on candidates 1, 2; free on candidates 1, 2")
