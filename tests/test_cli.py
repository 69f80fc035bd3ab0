"""The ftplan command: plan with plots, sweep, workspace, check, verify; exit codes; JSON output."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main

from .conftest import check_written_plan, ur5_problem_copy

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"
PNG = b"\x89PNG\r\n\x1a\n"


def test_plan_writes_csv_json_and_plots(tmp_path, capsys):
    rc = main(["plan", str(PROBLEMS / "paper_case2.toml"), "-o", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "joint 2 seizes at 52.0547°" in out and "γ = -10.0000°" in out and "verified" in out
    for name in ("joint_motion.png", "tool_path.png", "gamma_sweep.png"):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 20_000, name
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t_s", "phase", "joint1_q_rad"] and header[25] == "joint6_qddd_rad_s3"
    assert header[26:] == [f"joint{j}_tau_nm" for j in range(1, 7)]  # the file's [robot.dynamics]: the joint torques
    d = check_written_plan(tmp_path)
    assert set(d["files"]) == {"trajectory.csv", "tool_path.png", "joint_motion.png", "gamma_sweep.png"}
    assert d["failure"]["t_fail_s"] == pytest.approx(1.330, abs=5e-4)
    assert {"candidates", "reason"} <= set(d["grasp"]) and d["grasp"]["candidates"][0]["terms"]
    assert d["timing"]["lower_bound"] > 0 and d["timing"]["ratio"] <= 1.25


def test_plan_json_to_stdout(tmp_path, capsys):
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--json", "--no-plots"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and d["grasp"]["chosen"]["gamma_rad"] == pytest.approx(0.0, abs=1e-9) and d["failure"]["joint"] == 2


def test_infeasible_plan_exits_1_with_the_reason(tmp_path, capsys):
    assert main(["plan", str(PROBLEMS / "infeasible.toml"), "-o", str(tmp_path), "--no-plots"]) == 1
    out = capsys.readouterr().out
    assert "INFEASIBLE at the grasp stage" in out and "nearest exact γ outside the envelope: 25.4073°" in out


def test_sweep_reports_the_paper_figures(tmp_path, capsys):
    assert main(["sweep", str(PROBLEMS / "paper_sweep.toml"), "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "S-E+W-: joint 2 spans 47.35° … 123.23° over ±180°; 59.18° … 60.82° within ±2°" in out  # Figs 5, 6
    assert "γ =   -1.4694° on S-E+W- — in the envelope" in out
    rep = json.loads((tmp_path / "sweep.json").read_text())
    paper = [r for r in rep["roots"] if r["in_envelope"]]
    assert len(paper) >= 1 and round(min(abs(r["gamma_deg"]) for r in paper), 4) == 1.4694
    lo, hi = rep["compensation_range_within_deg"]["S-E+W-"]
    assert round(lo, 1) == 59.2 and round(hi, 1) == 60.8  # paper Fig. 6
    for name in ("sweep_locked_joint.png", "sweep_all_joints.png"):
        assert (tmp_path / name).read_bytes().startswith(PNG)


def test_workspace_ratio(tmp_path, capsys):
    assert main(["workspace", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--samples", "20000", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert 0 < d["ratio"] < 1 and d["locked_joint"] == 2
    assert (tmp_path / "workspace.png").read_bytes().startswith(PNG)


def test_bad_arguments_exit_2(tmp_path, capsys):
    assert main(["workspace", str(PROBLEMS / "paper_case1.toml"), "--samples", "10"]) == 2
    assert "--samples" in capsys.readouterr().err
    assert main(["verify", str(tmp_path), "--problem", str(PROBLEMS / "paper_case1.toml")]) == 2
    assert "plan.json: no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["fly"])
    assert e.value.code == 2


def test_progress_is_quiet_when_piped(tmp_path, capsys):
    main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"])
    assert capsys.readouterr().err == ""  # stderr is not a terminal under pytest


def test_verbose_logs_the_summarys_candidate_count_and_each_failed_attempt(tmp_path, capsys):
    """``-v`` on panel_collision: the grasp stage's whole-arm check rejects 2 of its 4 candidates.
    The grasp line, the path line and the summary all say 2 feasible (they said 4, 1 and 2), and the
    line's failure on candidate 1 is logged — strategy, candidate, stage, reason, what comes next —
    before the approach that replaces it is planned."""
    rc = main(["plan", str(PROBLEMS / "panel_collision.toml"), "-v", "--no-plots", "-o", str(tmp_path)])
    cap = capsys.readouterr()
    assert rc == 0, cap.out + cap.err
    n = int(re.search(r"candidate 1 of (\d+) feasible", cap.out).group(1))
    assert n == 2
    log = cap.err.splitlines()
    grasp = next(x for x in log if x.startswith("ftplan.pipeline: grasp ok"))
    assert f"best of {n} feasible candidate(s) (2 more rejected: every arm configuration there collides)" in grasp
    path = next(x for x in log if x.startswith("ftplan.pipeline: path: planning the path"))
    assert f"to the {n} feasible grasp candidate(s) (1 distinct pose: a wrist-flip twin" in path
    failed = [k for k, x in enumerate(log) if re.match(
        r"ftplan\.pipeline: path: line on candidate 1 \(γ = -18\.6062° on branch S-E\+W-\) failed at the acceptance stage: "
        r"failed verification: link4 ↔ obstacle:panel penetrate by \d+\.\d\d mm at t = \d\.\d{3} s .*; next: approach on candidate 1$", x)]
    assert len(failed) == 1, cap.err
    approach = next(k for k, x in enumerate(log) if x.startswith("ftplan.pipeline: path ok") and "pre-grasp" in x)
    chose = next(k for k, x in enumerate(log) if x.startswith("ftplan.pipeline: path: chose approach on candidate 1: "))
    assert failed[0] < approach < chose
    assert "  tried   : candidate 1, γ = -18.6062° on branch S-E+W- by line fails" in cap.out
    assert "  chosen  : approach on candidate 1: the first strategy in the order (line, approach, free) to succeed" in cap.out
    d = json.loads((tmp_path / "plan.json").read_text(encoding="utf-8"))
    assert d["selection"]["candidates"] == n and d["selection"]["poses"] == 1
    assert d["selection"]["tried"] == [{"candidate": 0, "strategy": "line", "outcome": "acceptance"},
                                       {"candidate": 0, "strategy": "approach", "outcome": "accepted"}]


@pytest.mark.parametrize("name, safe", [("a/b", "a_b"), ("../../etc", "etc"), ("", "problem"), (".hidden", "hidden")])
def test_the_default_output_directory_stays_inside_ftplan_out(name, safe):
    from planner.cli import _safe_name

    assert _safe_name(name) == safe


def test_version_and_help_on_every_option(capsys):
    from planner.cli import _parser

    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("ftplan ")
    ap = _parser()
    subs = next(a for a in ap._actions if a.dest == "cmd").choices
    assert set(subs) == {"plan", "sweep", "workspace", "check", "verify", "view", "atlas", "simulate"}
    for parser in [ap, *subs.values()]:
        for action in parser._actions:
            if action.dest not in ("help", "cmd"):
                assert action.help and len(action.help) > 10, f"{parser.prog}: {action.option_strings or action.dest}"


def test_an_infeasible_run_leaves_no_stale_trajectory_or_plots(tmp_path, capsys):
    """Issue 10, item 2: a feasible plan, then an infeasible one into the same directory: the old
    trajectory and motion plots are gone, plan.json says infeasible, and the γ sweep is there."""
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path)]) == 0
    assert (tmp_path / "trajectory.csv").exists() and (tmp_path / "joint_motion.png").exists()
    (tmp_path / "notes.txt").write_text("mine")  # not an ftplan file: left alone
    assert main(["plan", str(PROBLEMS / "infeasible.toml"), "-o", str(tmp_path)]) == 1
    names = sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith("."))
    assert names == ["gamma_sweep.png", "notes.txt", "plan.json"], names
    d = check_written_plan(tmp_path)
    assert d["success"] is False and d["reason"] and set(d["files"]) == {"gamma_sweep.png"}
    assert not any(p.name.startswith(".ftplan-tmp") for p in tmp_path.iterdir())  # the temporary folder is gone


def test_a_directory_another_run_holds_is_refused(tmp_path, capsys):
    """Issue 10, item 3: while one run holds the directory, a second is refused (exit 2) and
    writes nothing, so no mix of two runs is ever written."""
    from planner.output.files import OutputDir

    with OutputDir(tmp_path, ("plan.json",)):
        assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"]) == 2
        assert "another ftplan run is writing into this directory" in capsys.readouterr().err
        assert not (tmp_path / "plan.json").exists()
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"]) == 0


def test_an_unusable_output_directory_is_refused_before_planning(tmp_path, capsys, monkeypatch):
    """Issue 10, item 7: exit 2 at once (not after planning) when the directory cannot be made or written."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(blocker / "out"), "--no-plots"]) == 2
    assert "cannot create the output directory" in capsys.readouterr().err
    import planner.stages.pipeline

    def no_planning(*a, **k):
        raise AssertionError("planned into an unwritable directory")

    monkeypatch.setattr(planner.stages.pipeline, "plan", no_planning)
    monkeypatch.setattr("os.access", lambda *a, **k: False)  # root writes anywhere: pretend it cannot
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path / "ro"), "--no-plots"]) == 2
    assert "not writable" in capsys.readouterr().err


def test_verify_names_a_trajectory_that_is_a_directory(tmp_path, capsys):
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"]) == 0
    (tmp_path / "trajectory.csv").unlink()
    (tmp_path / "trajectory.csv").mkdir()
    capsys.readouterr()
    # a plan whose trajectory cannot be read fails verification, naming the file (its page says so too)
    assert main(["verify", str(tmp_path), "--problem", str(PROBLEMS / "paper_case1.toml")]) == 1
    out = capsys.readouterr().out
    assert "FAILED verification" in out and "trajectory.csv: is a directory (expected the plan's trajectory.csv)" in out


def test_start_equal_to_goal_is_a_zero_length_plan(tmp_path, capsys):
    """Issue 10, item 6: the arm is already there: a plan of one sample, verified, exit 0."""
    f = tmp_path / "same.toml"
    text = (PROBLEMS / "paper_case1.toml").read_text().replace("[5, 60, 65, 10, -120, 90]", "[0, 60, 30, 10, -80, 30]")
    f.write_text(text)
    assert main(["plan", str(f), "-o", str(tmp_path / "out")]) == 0  # with plots: only the γ sweep has anything to draw
    assert "already at the grasp" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "out").glob("*.png")) == ["gamma_sweep.png"]
    rows = (tmp_path / "out" / "trajectory.csv").read_text().splitlines()
    assert len(rows) == 2 and rows[1].startswith("0.0,line,")
    assert main(["verify", str(tmp_path / "out"), "--problem", str(f)]) == 0


def test_the_ros_export_round_trips_into_the_same_samples(tmp_path, capsys):
    from planner.output.files import read_csv, read_ros

    assert main(["plan", str(PROBLEMS / "paper_case2.toml"), "-o", str(tmp_path), "--no-plots", "--format", "both"]) == 0
    a, names = read_csv(tmp_path / "trajectory.csv")
    b, ros_names = read_ros(tmp_path / "trajectory.ros.json")
    assert names == ros_names == ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
    np.testing.assert_allclose(b.t, a.t, rtol=0, atol=1e-9)  # time_from_start {sec, nanosec}: to the nanosecond
    for k in ("q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(b, k), getattr(a, k))  # bit for bit
    msg = json.loads((tmp_path / "trajectory.ros.json").read_text())
    assert set(msg) == {"header", "joint_names", "points"}
    assert set(msg["points"][1]) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
    assert msg["points"][1]["time_from_start"] == {"sec": 0, "nanosec": 4_000_000}


def test_help_and_check_load_no_solver():
    """`ftplan --help` and `ftplan check` import what they need: no numba, scipy, casadi, toppra."""
    import subprocess
    import sys

    code = ("import sys; from planner.cli import main; rc = main(['check', {f!r}]); "
            "heavy = sorted(m for m in ('numba', 'scipy', 'casadi', 'toppra', 'matplotlib', 'fcl', 'trimesh') if m in sys.modules); "
            "print(rc, heavy)")
    p = subprocess.run([sys.executable, "-c", code.format(f=str(PROBLEMS / "paper_case2.toml"))], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0 and p.stdout.strip().splitlines()[-1] == "0 []", p.stdout + p.stderr


def test_a_killed_run_leaves_nothing_the_next_run_keeps(tmp_path, capsys):
    """A run killed mid-way leaves its temporary folder: the next run into the directory removes it."""
    (tmp_path / ".ftplan-tmp-killed").mkdir()
    (tmp_path / ".ftplan-tmp-killed" / "trajectory.csv").write_text("half")
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"]) == 0
    assert not any(p.name.startswith(".ftplan-tmp") for p in tmp_path.iterdir())


def test_a_commit_cut_short_leaves_no_plan_json_describing_a_mix(tmp_path, monkeypatch):
    """The previous plan.json goes first and the new one comes last: cut between, there is no
    plan.json at all (verify then says so) rather than an old one beside new files."""
    import os

    from planner.output.files import OutputDir

    for name, text in (("plan.json", "old"), ("trajectory.csv", "old")):
        (tmp_path / name).write_text(text)
    real, calls = os.replace, []

    def crash_second(a, b):
        calls.append(b)
        if len(calls) == 2:
            raise OSError("disk full")
        real(a, b)

    with OutputDir(tmp_path, ("plan.json", "trajectory.csv", "trajectory.ros.json")) as od:
        for name in ("trajectory.csv", "trajectory.ros.json", "plan.json"):
            od.file(name).write_text("new")
        monkeypatch.setattr("os.replace", crash_second)
        with pytest.raises(OSError):
            od.commit(last="plan.json")
    assert not (tmp_path / "plan.json").exists()
    assert (tmp_path / "trajectory.csv").read_text() == "new"


def test_a_disk_that_fails_while_writing_is_one_line_not_a_bug(tmp_path, monkeypatch, capsys):
    def full(*a, **k):
        raise OSError(28, "No space left on device", str(a[1]))

    monkeypatch.setattr("os.replace", full)
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and err.count("\n") == 1 and "internal error" not in err
    assert not (tmp_path / "plan.json").exists()


@pytest.mark.parametrize("args, words", [
    (["--samples", "100000000"], "--samples: expected 1000 to 10,000,000"),
    (["--samples", "10"], "--samples"),
    (["--voxel-mm", "0.001"], "--voxel-mm: expected a voxel edge of 1 mm to 10 m"),
    (["--voxel-mm", "nan"], "--voxel-mm"),
    (["-o", " "], "-o/--out: an empty path"),
])
def test_workspace_options_beyond_their_range_are_refused(tmp_path, capsys, args, words):
    assert main(["workspace", str(PROBLEMS / "paper_case1.toml"), "--no-plots", *(["-o", str(tmp_path)] if "-o" not in args else []),
                 *args]) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1, err


def test_check_says_when_the_start_collides(capsys):
    """A locked arm's start is known before planning: check says when it collides (the plan will be
    infeasible), and stays quiet when it does not."""
    assert main(["check", str(PROBLEMS / "panel_everything_collides.toml")]) == 0
    out = capsys.readouterr().out
    assert "note: the locked arm starts in collision: link4 ↔ obstacle:wall penetrate by 12.00 mm at t = 0.000 s" in out
    assert main(["check", str(PROBLEMS / "panel_collision.toml")]) == 0
    assert "collides" not in capsys.readouterr().out


def test_check_lists_the_urdf_meshes_and_refuses_one_missing_from_its_package(tmp_path, capsys):
    """check names the mesh files it used, relative to the problem file; a mesh deleted from the
    problem's own package is an error naming its path (not the installed example-robot-data's copy)."""
    f = ur5_problem_copy(tmp_path)
    assert main(["check", str(f)]) == 0
    lines = capsys.readouterr().out.splitlines()
    coll = "urdf/example-robot-data/robots/ur_description/meshes/ur5/collision"
    parts = ("base", "shoulder", "upperarm", "forearm", "wrist1", "wrist2", "wrist3")
    assert lines[1] == "  URDF meshes: " + ", ".join(f"{coll}/{n}.stl" for n in parts) and len(lines) == 2
    gone = tmp_path / coll / "forearm.stl"
    gone.unlink()
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "ur5.toml: robot.urdf: " in err and f"no file {gone.resolve()} (package 'example-robot-data'" in err, err
    assert err.count("\n") == 1


def test_a_problem_that_is_not_a_regular_file_is_refused_by_every_command(tmp_path):
    """Issue 18, item 9: a FIFO (`ftplan check FIFO` blocked forever), a directory or a device as
    the problem file: every command refuses it at once, exit 2, one line naming the path. In a child
    process with a timeout, so a regression fails instead of hanging the suite."""
    import os
    import subprocess
    import sys

    files = {"fifo": tmp_path / "fifo.toml", "directory": tmp_path / "dir.toml"}
    os.mkfifo(files["fifo"])
    files["directory"].mkdir()
    if Path("/dev/null").exists():
        files["device"] = Path("/dev/null")
    plan_dir = tmp_path / "plan"
    plan_dir.mkdir()
    code = ("import contextlib, io, json, sys\nfrom planner.cli import main\nout = []\n"
            "for f in sys.argv[2:]:\n"
            "    for cmd in (['check', f], ['plan', f, '-o', sys.argv[1]], ['sweep', f, '-o', sys.argv[1]],\n"
            "                ['workspace', f, '-o', sys.argv[1]], ['verify', sys.argv[1], '--problem', f],\n"
            "                ['view', sys.argv[1], '--problem', f]):\n"
            "        err = io.StringIO()\n"
            "        with contextlib.redirect_stderr(err):\n"
            "            rc = main(cmd)\n"
            "        out.append([cmd[0], f, rc, err.getvalue()])\n"
            "print(json.dumps(out))\n")
    p = subprocess.run([sys.executable, "-c", code, str(plan_dir), *map(str, files.values())], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    got = json.loads(p.stdout)
    kinds = {str(f): {"fifo": "a named pipe (FIFO)", "directory": "a directory", "device": "a character device"}[k]
             for k, f in files.items()}
    assert len(got) == 6 * len(files)
    for cmd, f, rc, err in got:
        assert rc == 2 and err == f"ftplan: error: {f}: is {kinds[f]}, not a regular file (expected a TOML problem file)\n", \
            (cmd, f, rc, err)
    assert not any(plan_dir.iterdir())  # nothing written


_FAR = """
name = "far"
[robot]
preset = "paper"
[failure]
joint = 2
[start]
q_deg = [0, 60, 30, 10, -80, 30]
[goal]
position_m = [127, 0, 0.5]
euler_zyx_deg = [90, 0, 0]
[envelope]
gamma_deg = [-10, 10]
"""


@pytest.mark.parametrize("goal, slide, far", [
    ("position_m = [127, 0, 0.5]", "", 127.001),              # the goal: 127 m away
    ("position_mm = [0, 3000, 0]", "", 3.0),                  # just beyond the paper arm's reach
    ("position_mm = [0, 3000, 0]", "slide_mm = [-100, 100]", 2.9),  # the slide brings it closer, not close enough
    ("position_mm = [0, 3000, 0]", "slide_mm = [-2000, 0]", None),  # a grasp along the rod is within reach
    ("position_mm = [500, 0, 800]", "", None),                # within reach: check says ok, as before
])
def test_check_says_unreachable_for_a_goal_beyond_the_arms_reach(tmp_path, capsys, goal, slide, far):
    """Issue 18, item 18: `ftplan check` said "ok" for a goal 127 m away; now it says unreachable,
    with the distance and the reach, and exits 1 (as `ftplan plan` would), without any solver."""
    from planner.problem.loader import load_problem

    f = tmp_path / "far.toml"
    f.write_text(_FAR.replace("position_m = [127, 0, 0.5]", goal) + slide + "\n")  # the slide runs along world y
    reach = load_problem(f).arm.reach
    rc = main(["check", str(f)])
    out, err = capsys.readouterr()
    if far is None:
        assert rc == 0 and ": ok — far" in out and ": unreachable" not in out, out + err
        return
    key = "goal.position_m" if "position_m " in goal else "goal.position_mm"
    assert rc == 1 and not err, out + err
    assert out == (f"{f}: {key}: unreachable: " + ("the nearest grasp of the slide range" if slide else "the goal")
                   + f" lies {far:.4g} m from the arm's base, beyond the arm's reach of at most {reach:.4g} m "
                   "(expected a goal within reach)\n"), out


def test_a_collision_in_the_nominal_motion_is_printed_by_plan_and_verify(tmp_path, capsys):
    """Issue 18, item 1: capture_lock2 with the nominal wrist at 180° drives the gripper 44.6 mm
    into the forearm at t = 2.244 s; plan and verify printed only "verified … clearance min 25.4
    mm" (the warning was in plan.json alone). Both print it now, and the clearance as certified ≥ X
    (closest measured Y at t, pair); with nominal_clearance = "reject" verify refuses the plan."""
    text = (PROBLEMS / "capture_lock2.toml").read_text()
    text = text.replace("[failure.nominal]\nq_deg = [0, 50, -80, 10, -120, 90]", "[failure.nominal]\nq_deg = [0, 50, -80, 10, 180, 90]")
    f = tmp_path / "nominal180.toml"
    f.write_text(text)
    out_dir = tmp_path / "out"
    assert main(["plan", str(f), "-o", str(out_dir), "--no-plots"]) == 0
    warning = "WARNING : before the path, during the nominal, link4 ↔ gripper penetrate by 44.61 mm at t = 2.244 s"
    out = capsys.readouterr().out
    assert warning in out and "clearance: certified ≥ " in out and "(closest measured " in out, out
    assert json.loads((out_dir / "plan.json").read_text())["acceptance"]["warnings"][0].startswith(warning[10:])
    assert main(["verify", "--problem", str(f), str(out_dir)]) == 0
    out = capsys.readouterr().out
    assert warning in out and "clearance: certified ≥ " in out, out
    strict = tmp_path / "strict.toml"
    strict.write_text(text.replace('paths = ["line", "approach", "free"]', 'paths = ["line", "approach", "free"]\n'
                                   'nominal_clearance = "reject"'))
    assert main(["verify", "--problem", str(strict), str(out_dir)]) == 1
    out = capsys.readouterr().out
    assert "FAILED" in out and "link4 ↔ gripper penetrate by 44.61 mm at t = 2.244 s" in out and "nominal_clearance" in out, out
    # and plan refuses it at once, before any path is planned (the same for every candidate)
    assert main(["plan", str(strict), "-o", str(tmp_path / "strict"), "--no-plots"]) == 1
    out = capsys.readouterr().out
    assert "INFEASIBLE" in out and "link4 ↔ gripper penetrate by 44.61 mm at t = 2.244 s" in out and "tried" not in out, out
    assert json.loads((tmp_path / "strict" / "plan.json").read_text())["attempts"] == []


def test_verify_and_view_hold_a_plan_to_the_problem_it_was_written_for(tmp_path, capsys):
    """Issue 18 items 3–4: plan.json's figures are those of the problem it records. verify checks
    the samples against the problem given all the same and fails the plan, naming the difference
    (its claims cannot be compared); view refuses another problem file in one line, exit 2."""
    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots"]) == 0
    f = tmp_path / "stricter.toml"
    f.write_text((PROBLEMS / "paper_case1.toml").read_text().replace('name = "paper_case1"', 'name = "paper_case1_again"'))
    capsys.readouterr()
    assert main(["verify", str(tmp_path), "--problem", str(f)]) == 1
    out = capsys.readouterr().out
    assert "plan.json: was written for problem 'paper_case1', not for" in out and "differ at problem.name" in out, out
    assert main(["view", str(tmp_path), "--problem", str(PROBLEMS / "paper_case2.toml")]) == 2
    err = capsys.readouterr().err
    assert "was written for problem 'paper_case1', not for" in err and err.count("\n") == 1, err
    assert main(["view", str(tmp_path), "--problem", str(PROBLEMS / "paper_case1.toml")]) == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "view.html")
