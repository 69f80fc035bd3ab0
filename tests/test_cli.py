"""The ftplan command: plan with plots, sweep, workspace, check, verify; exit codes; JSON output."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from planner.cli import main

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
    assert header[:3] == ["t_s", "phase", "joint1_q_rad"] and header[-1] == "joint6_qddd_rad_s3" and len(header) == 26
    d = json.loads((tmp_path / "plan.json").read_text())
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


@pytest.mark.parametrize("name, safe", [("a/b", "a_b"), ("../../etc", "etc"), ("", "problem"), (".hidden", "hidden")])
def test_the_default_output_directory_stays_inside_ftplan_out(name, safe):
    from planner.cli import _safe_name

    assert _safe_name(name) == safe
