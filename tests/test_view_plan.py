"""A plan's 3-D page (planner.view_plan): ``ftplan plan --html`` and ``ftplan view`` write it,
self-contained, with the trajectory's frames, the straight line where the plan's line runs, the
clearance and the world's bodies when the problem has geometry; a rerun without --html or an
infeasible one leaves no stale page; bad input is one message; and (with a Chromium) it renders."""

from __future__ import annotations

import json
import math
import re
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.core.trajectory import JointTrajectory
from planner.output import view3d
from planner.output.files import read_csv
from planner.output.view3d import frame_indices, write_html
from planner.output.view_plan import FULL_CLEARANCE, GRIPPER_COLOR, straight_line, view_from_plan, view_of_result
from planner.problem.loader import load_problem, problem_from_dict
from planner.problem.scenes import arm_scene
from planner.problem.spec import Problem

from .conftest import check_written_plan
from .test_view3d import assert_self_contained, needs_browser, page_data, page_status

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"
CASE2, MESH = PROBLEMS / "paper_case2.toml", PROBLEMS / "mesh_grasp.toml"


def _plan(tmp: Path, problem: Path, *extra: str) -> int:
    return main(["plan", str(problem), "-o", str(tmp), "--no-plots", *extra])


@pytest.fixture(scope="module")
def case2(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("case2")
    assert _plan(d, CASE2, "--html") == 0
    return d


@pytest.fixture(scope="module")
def mesh(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("mesh")
    assert _plan(d, MESH, "--html") == 0
    return d


# ------------------------------------------------------------------------------------------
# ftplan plan --html
# ------------------------------------------------------------------------------------------

def test_plan_html_writes_a_self_contained_page_of_the_trajectory(case2, capsys):
    html = (case2 / "view.html").read_text(encoding="utf-8")
    assert_self_contained(html)
    d = page_data(html)
    tr, _ = read_csv(case2 / "trajectory.csv")
    n = len(tr)
    assert d["nSamples"] == n and d["frames"] == frame_indices(n, 400).tolist() and len(d["frames"]) == min(n, 400)
    idx = np.asarray(d["frames"])
    np.testing.assert_allclose(d["t"], tr.t[idx], atol=6e-6)
    arm = load_problem(CASE2).arm
    np.testing.assert_allclose(np.reshape(d["tool"], (-1, 3)), arm.fk(tr.q[idx])[:, :3, 3] * 1e3, atol=0.051)
    assert [m["name"] for m in d["moving"]] == ["base", "link2", "link4", "link6"] and d["static"] == []
    assert d["clearance"] is None and d["closest"] is None  # no geometry: nothing to measure
    assert d["phases"]["names"] == ["nominal", "stop", "line"]
    # the line: from where the line phase starts (the arm at rest after the stop) to the goal
    k = int(np.flatnonzero(tr.phase == "line")[0]) - 1
    line = np.reshape(d["line"], (2, 3))
    np.testing.assert_allclose(line[0], arm.fk(tr.q[k])[:3, 3] * 1e3, atol=0.051)
    np.testing.assert_allclose(line[1], arm.fk(tr.q[-1])[:3, 3] * 1e3, atol=0.051)
    assert d["title"].startswith("paper_case2: joint 2 seizes at 52.0547°") and "γ = -10.0000°" in d["subtitle"]


def test_plan_json_lists_the_page(case2):
    """plan.json's manifest lists view.html (and stays valid against docs/plan.schema.json)."""
    from planner.output.files import sha256

    plan = json.loads((case2 / "plan.json").read_text())
    assert set(plan["files"]) == {"trajectory.csv", "view.html"}
    assert plan["files"]["view.html"] == {"bytes": (case2 / "view.html").stat().st_size, "sha256": sha256(case2 / "view.html")}
    check_written_plan(case2)


def test_the_summary_names_the_page(tmp_path, capsys):
    assert _plan(tmp_path, CASE2, "--html") == 0
    wrote = next(line for line in capsys.readouterr().out.splitlines() if "wrote" in line)
    assert str(tmp_path / "view.html") in wrote
    assert _plan(tmp_path, CASE2, "--html", "--json") == 0
    assert "view.html" in json.loads(capsys.readouterr().out)["files"]


def test_a_rerun_without_html_removes_the_stale_page(tmp_path, capsys):
    assert _plan(tmp_path, CASE2, "--html") == 0 and (tmp_path / "view.html").is_file()
    assert _plan(tmp_path, CASE2) == 0
    assert not (tmp_path / "view.html").exists()
    assert "view.html" not in json.loads((tmp_path / "plan.json").read_text())["files"]


def test_an_infeasible_plan_has_a_page_of_where_the_arm_starts(tmp_path, capsys):
    """Issue 18 item 4: when no plan leaves the start, that start is what a user needs to see: the
    arm there (one sample), the colliding pair, the stage and the reason."""
    assert _plan(tmp_path, PROBLEMS / "paper_case1.toml", "--html") == 0 and (tmp_path / "view.html").is_file()
    assert _plan(tmp_path, PROBLEMS / "panel_everything_collides.toml", "--html") == 1
    plan = json.loads((tmp_path / "plan.json").read_text())
    assert "view.html" in plan["files"] and not plan["success"]
    d = page_data((tmp_path / "view.html").read_text(encoding="utf-8"))
    assert d["title"].endswith("— INFEASIBLE") and d["nSamples"] == 1
    assert d["subtitle"].startswith("INFEASIBLE at the path stage: the locked arm starts in collision: link4 ↔ obstacle:wall")
    assert d["minPair"] == "link4 ↔ obstacle:wall" and d["minClearance"] == -12.0
    from planner.stages.pipeline import plan as run

    r = run(load_problem(PROBLEMS / "infeasible.toml"))
    v = view_of_result(r)
    assert not r.success and len(v.t) == 1 and "nearest exact γ outside the envelope: 25.4073°" in v.subtitle
    np.testing.assert_array_equal(v.poses.shape[:1], (1,))


# ------------------------------------------------------------------------------------------
# ftplan view
# ------------------------------------------------------------------------------------------

def test_view_writes_the_same_page_from_the_files(case2, tmp_path, capsys):
    d = tmp_path / "plan"
    shutil.copytree(case2, d)
    planned = page_data((d / "view.html").read_text(encoding="utf-8"))
    (d / "view.html").unlink()
    assert main(["view", str(d), "--problem", str(CASE2)]) == 0
    assert capsys.readouterr().out.strip() == str(d / "view.html")
    html = (d / "view.html").read_text(encoding="utf-8")
    assert_self_contained(html)
    again = page_data(html)
    np.testing.assert_allclose(again.pop("line"), planned.pop("line"), atol=0.11)  # the goal re-derived from γ: to rounding
    assert again == planned
    assert sorted(p.name for p in d.iterdir() if not p.name.startswith(".")) == ["plan.json", "trajectory.csv", "view.html"]
    # elsewhere: a file, or view.html in a directory
    out = tmp_path / "elsewhere.html"
    assert main(["view", str(d), "--problem", str(CASE2), "-o", str(out)]) == 0
    assert page_data(out.read_text(encoding="utf-8"))["nSamples"] == again["nSamples"]
    capsys.readouterr()
    assert main(["view", str(d), "--problem", str(CASE2), "-o", str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "view.html") and (tmp_path / "view.html").is_file()


def _err(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    rc = main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    return rc, err


def test_view_refuses_bad_input_in_one_line(case2, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    rc, err = _err(["view", str(empty), "--problem", str(CASE2)], capsys)
    assert rc == 2 and f"{empty / 'plan.json'}: no such file" in err and "ftplan plan" in err
    assert list(empty.iterdir()) == []  # nothing written into a directory that is not a plan's
    rc, err = _err(["view", str(tmp_path / "missing"), "--problem", str(CASE2)], capsys)
    assert rc == 2 and f"{tmp_path / 'missing'}: no such directory" in err and not (tmp_path / "missing").exists()
    rc, err = _err(["view", str(case2), "--problem", str(PROBLEMS / "paper_case1.toml")], capsys)
    assert rc == 2 and f"{case2 / 'plan.json'}: was written for problem 'paper_case2'" in err and "paper_case1.toml" in err
    rc, err = _err(["view", str(case2), "--problem", str(CASE2), "-o", str(tmp_path / "no" / "such" / "v.html")], capsys)
    assert rc == 2 and "no directory" in err


def _view(d: Path, problem: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, dict]:
    rc, err = _err(["view", str(d), "--problem", str(problem)], capsys)
    return rc, err, page_data((d / "view.html").read_text(encoding="utf-8"))


def test_view_draws_a_plan_that_fails_verification_as_not_verified(case2, mesh, tmp_path, capsys):
    """Issue 18 item 4: the view runs ftplan verify's verification first; what fails is drawn, and
    says so (exit 1), never "verified" nor a claimed figure."""
    from planner.output.files import sha256

    bad = tmp_path / "tampered"
    shutil.copytree(case2, bad)
    with open(bad / "trajectory.csv", "a", encoding="utf-8") as fh:
        fh.write("\n")  # same samples, other bytes: its SHA-256 is not the manifest's
    rc, err, d = _view(bad, CASE2, capsys)
    assert rc == 1 and "NOT verified: trajectory.csv is not the file this plan.json was written with" in err
    assert d["subtitle"].startswith("NOT verified: trajectory.csv is not the file") and d["title"].endswith("— NOT verified")
    assert "verified ·" not in d["subtitle"]
    # the ROS message alone, every velocity of the line 1.37 x, its hash brought up to date
    fast = tmp_path / "fast"
    shutil.copytree(case2, fast)
    assert _plan(fast, CASE2, "--format", "ros") == 0
    msg = json.loads((fast / "trajectory.ros.json").read_text())
    t0 = next(ph["t0_s"] for ph in json.loads((fast / "plan.json").read_text())["trajectory"]["phases"] if ph["name"] == "line")
    for pt in msg["points"]:
        if pt["time_from_start"]["sec"] + 1e-9 * pt["time_from_start"]["nanosec"] > t0 + 1e-6:
            pt["velocities"] = [v * 1.37 for v in pt["velocities"]]
    (fast / "trajectory.ros.json").write_text(json.dumps(msg))
    plan = json.loads((fast / "plan.json").read_text())
    plan["files"]["trajectory.ros.json"]["sha256"] = sha256(fast / "trajectory.ros.json")
    (fast / "plan.json").write_text(json.dumps(plan))
    capsys.readouterr()
    unreadable = tmp_path / "unreadable"  # a position a string: no trajectory to draw, the motion before the path is
    shutil.copytree(fast, unreadable)
    msg["points"][40]["positions"][2] = "0.5"
    (unreadable / "trajectory.ros.json").write_text(json.dumps(msg))
    plan["files"]["trajectory.ros.json"]["sha256"] = sha256(unreadable / "trajectory.ros.json")
    (unreadable / "plan.json").write_text(json.dumps(plan))
    rc, err, d = _view(unreadable, CASE2, capsys)
    assert rc == 1 and d["subtitle"].startswith("NOT verified: trajectory.ros.json: points[40].positions[2]: expected a real number")
    assert "drawn: the motion before the path" in d["subtitle"] and d["phases"]["names"] == ["nominal", "stop"]
    rc, err, d = _view(fast, CASE2, capsys)
    assert rc == 1 and re.match(r"NOT verified: line: joint \d [a-z ]+ reaches 1\.\d+ x its limit", d["subtitle"]), d["subtitle"]
    # an edited clearance: drawn with the clearance the trajectory has, not the claimed one
    clr = tmp_path / "clearance"
    shutil.copytree(mesh, clr)
    plan = json.loads((clr / "plan.json").read_text())
    true = plan["acceptance"]["figures"]["clearance_min"]
    plan["acceptance"]["figures"]["clearance_min"] = 5.0
    (clr / "plan.json").write_text(json.dumps(plan))
    rc, err, d = _view(clr, MESH, capsys)
    assert rc == 1 and d["subtitle"].startswith("NOT verified: plan.json: acceptance.figures.clearance_min = 5 m")
    assert "5000.0 mm" not in d["subtitle"] and f"certified ≥ {true * 1e3:.1f} mm" in d["subtitle"]


@pytest.mark.parametrize("harm", ["removed", "inf", "header"])
def test_view_draws_a_plan_whose_trajectory_cannot_be_read(case2, tmp_path, capsys, harm):
    """A trajectory file removed, holding an infinity or a header not ftplan's (hashes brought up
    to date): the page is drawn "NOT verified" naming the file, exit 1 — not exit 2 with no page
    (the adversarial run's "view refuses a failed plan")."""
    from planner.output.files import sha256

    bad = tmp_path / harm
    shutil.copytree(case2, bad)
    csv = bad / "trajectory.csv"
    if harm == "removed":
        csv.unlink()
        said = "trajectory.csv: no such file"
    else:
        lines = csv.read_text().splitlines()
        if harm == "inf":
            row = lines[300].split(",")
            row[4] = "inf"
            lines[300] = ",".join(row)
            said = "trajectory.csv: q of joint 3 at sample 299"
        else:
            lines[0] = lines[0].replace("joint3_q_rad", "joint3_q_deg")
            said = "trajectory.csv: header: not an ftplan trajectory"
        csv.write_text("\n".join(lines) + "\n")
        plan = json.loads((bad / "plan.json").read_text())
        plan["files"]["trajectory.csv"]["sha256"] = sha256(csv)
        (bad / "plan.json").write_text(json.dumps(plan))
    rc, err, d = _view(bad, CASE2, capsys)
    assert rc == 1 and d["title"].endswith("— NOT verified") and said in d["subtitle"], d["subtitle"]
    assert "the trajectory cannot be read" in d["subtitle"]
    assert main(["verify", str(bad), "--problem", str(CASE2)]) == 1
    assert said in capsys.readouterr().out


def test_view_of_an_infeasible_plan_draws_its_start(tmp_path, capsys):
    """Issue 18 item 4: an infeasible plan is viewed too (exit 1, the page written): where the
    locked arm starts, the reason with the sweep's nearest root, the envelope."""
    d = tmp_path / "infeasible"
    assert _plan(d, PROBLEMS / "infeasible.toml") == 1
    capsys.readouterr()
    rc, err, page = _view(d, PROBLEMS / "infeasible.toml", capsys)
    assert rc == 1 and "the plan is infeasible" in err
    assert page["title"].endswith("— INFEASIBLE") and page["nSamples"] == 1
    assert page["subtitle"].startswith("INFEASIBLE at the grasp stage: no exact fault-tolerance root inside the envelope")
    assert "25.4073°" in page["subtitle"] and "envelope γ ∈ [-10.0000°, 10.0000°]" in page["subtitle"]
    p = load_problem(PROBLEMS / "infeasible.toml")
    np.testing.assert_allclose(np.reshape(page["tool"], (-1, 3))[0], p.arm.fk(p.start_q)[:3, 3] * 1e3, atol=0.051)


def test_the_view_prints_the_acceptances_warnings(mesh):
    """A warning of the acceptance (e.g. a collision in the user's nominal motion) is in the
    subtitle, from plan --html and from ftplan view alike."""
    from dataclasses import replace

    from planner.output.view_plan import view_of_written
    from planner.output.written import verify_written

    p = load_problem(MESH)
    w = verify_written(mesh, p)
    assert w.ok and w.verification is not None
    said = "before the path, during the nominal, link4 ↔ gripper penetrate by 44.61 mm at t = 2.244 s"
    w = replace(w, verification=replace(w.verification, warnings=(said,)))
    assert f"warning: {said}" in view_of_written(w, p).subtitle
    assert "warning:" not in page_data((mesh / "view.html").read_text(encoding="utf-8"))["subtitle"]


# ------------------------------------------------------------------------------------------
# Geometry: clearance, the world's bodies, the arm's own bodies
# ------------------------------------------------------------------------------------------

def test_a_problem_with_geometry_shows_its_clearance_and_bodies(mesh):
    d = page_data((mesh / "view.html").read_text(encoding="utf-8"))
    plan = json.loads((mesh / "plan.json").read_text())
    assert [(m["name"], m["color"]) for m in d["static"]] == [("target/rod", "#237a3b"), ("target/clamp", view3d.TARGET_COLOR)]
    assert [m["name"] for m in d["moving"]][-1] == "gripper" and d["moving"][-1]["color"] == GRIPPER_COLOR
    assert len(d["clearance"]) == len(d["frames"]) and None not in d["clearance"]
    p = load_problem(MESH)
    tr, _ = read_csv(mesh / "trajectory.csv")
    every = arm_scene(p).clearance(tr.q).distance
    assert d["minClearance"] == round(float(every.min()) * 1e3, 2)  # every sample measured (≤ 3000 of them)
    need, bound = p.clearance.min_clearance * 1e3, plan["acceptance"]["figures"]["clearance_min"] * 1e3
    assert d["minClearance"] >= max(need, bound) - 0.01  # the acceptance's minimum bounds the motion between samples too
    assert d["minPair"] == "gripper ↔ target/clamp" and d["frames"][d["minFrame"]] == d["nSamples"] - 1  # at the grasp
    assert "clearance required ≥ 5.0 mm" in d["subtitle"] and "slide -20.0 mm" in d["subtitle"]


def _with_links_and_an_obstacle() -> Problem:
    data = tomllib.loads(MESH.read_text())
    data["robot"]["geometry"] = {"link_radius_mm": [60, 50, 45, 40, 35, 30]}
    data["geometry"]["obstacles"] = [{"kind": "box", "name": "panel", "size_mm": [400, 20, 300], "position_mm": [300, -350, -300]}]
    return problem_from_dict(data, source=str(MESH), base_dir=PROBLEMS)


def test_link_bodies_and_obstacles(mesh):
    p = _with_links_and_an_obstacle()
    tr, _ = read_csv(mesh / "trajectory.csv")
    v = view_from_plan(p, tr, title="t", subtitle="s")
    scene = arm_scene(p)
    # the link bodies, and a base plate drawn in frame 0 (no link body is there: capsules start at link 2)
    assert [m.name for m in v.moving] == ["base", "link2", "link4", "link6", "gripper"] == ["base", *scene.bodies.names]
    assert [m.color for m in v.moving] == [view3d.BASE_COLOR, *view3d.ARM_COLORS, view3d.ARM_COLORS[0], GRIPPER_COLOR]
    np.testing.assert_array_equal(v.poses[:, 1:], scene.bodies.poses(p.arm, tr.q))
    np.testing.assert_allclose(v.poses[:, 0], p.arm.link_frames(tr.q)[:, 0], atol=1e-12)
    assert np.ptp(v.moving[0].vertices[:, :2], axis=0).max() == pytest.approx(2 * 1.7 * 0.06, rel=0.02)  # sized by the largest link radius
    assert [m.name for m in v.static] == ["target/rod", "target/clamp", "obstacle:panel"]
    assert v.static[-1].color == view3d.OBSTACLE_COLOR
    full = scene.clearance(tr.q)
    assert v.clearance is not None
    np.testing.assert_allclose(v.clearance, full.distance, rtol=0, atol=1e-12)  # ≤ 3000 samples: every one
    assert v.closest == full.labels and v.line is None and v.phases == tuple(tr.phase)
    d = page_data(view3d.render_html(v))
    assert d["static"][-1]["name"] == "obstacle:panel" and len(d["clearance"]) == len(d["frames"])


def test_a_urdf_arms_own_base_body_is_drawn_and_no_stand_in():
    """With the URDF's collision meshes the base_link (frame 0) is one of the bodies: drawn as its
    mesh, and no stand-in plate besides."""
    data = tomllib.loads((PROBLEMS / "ur5_urdf_lock2.toml").read_text())
    data["robot"]["geometry"] = {"source": "urdf"}
    p = problem_from_dict(data, source=str(PROBLEMS / "ur5_urdf_lock2.toml"), base_dir=PROBLEMS)
    q = np.tile(p.start_q, (3, 1))
    z = np.zeros_like(q)
    v = view_from_plan(p, JointTrajectory(np.arange(3) * 0.004, q, z, z, z, phase=np.asarray(["line"] * 3)), title="t", subtitle="s")
    names = [m.name for m in v.moving]
    assert names[0] == "base_link" and "base" not in names and v.moving[0].color == view3d.BASE_COLOR
    assert len(v.moving[0].faces) > 12  # the mesh (its hull), not a box


def test_a_long_trajectory_is_measured_sparsely_but_keeps_its_minimum(mesh, monkeypatch):
    p = load_problem(MESH)
    tr, _ = read_csv(mesh / "trajectory.csv")
    half = FULL_CLEARANCE + 3  # there and back: the least clearance at sample half - 1, between the every-k-th ones
    s = np.linspace(0.0, len(tr) - 1, half)
    s = np.concatenate([s, s[-2::-1]])
    n = len(s)
    q = np.stack([np.interp(s, np.arange(len(tr)), tr.q[:, j]) for j in range(6)], axis=1)
    z = np.zeros_like(q)
    long = JointTrajectory(np.arange(n) * 0.004, q, z, z, z, phase=np.asarray(tr.phase)[np.round(s).astype(int)])
    scene = arm_scene(p)
    truth = scene.clearance(q).distance
    assert int(np.argmin(truth)) == half - 1 and (half - 1) % math.ceil(n / (FULL_CLEARANCE // 2)) != 0
    calls: list[int] = []
    measure = type(scene).clearance

    def counted(self: object, qq: np.ndarray) -> object:
        calls.append(len(qq))
        return measure(self, qq)

    monkeypatch.setattr(type(scene), "clearance", counted)
    v = view_from_plan(p, long, title="t", subtitle="s")
    assert v.clearance is not None and sum(calls) < n / 2  # not every sample
    assert v.min_index == half - 1 and v.clearance[half - 1] == truth.min()
    kept = frame_indices(n, 400, (half - 1,))
    assert np.all(np.isfinite(v.clearance[kept]))  # every frame the page keeps has its clearance
    d = page_data(view3d.render_html(v))
    assert d["frames"] == kept.tolist() and None not in d["clearance"]


def test_straight_line_only_for_the_strategys_line_phase():
    """From where the phase the strategy's spec names as its line starts (the approach's, the
    line's); none for a strategy without one (free)."""
    from planner.core.strategy import spec_of

    p = load_problem(CASE2)
    q = np.tile(p.start_q, (4, 1))
    z = np.zeros_like(q)
    goal = p.goal.pose
    for strategy, phases, first in (("approach", ["nominal", "stop", "approach", "approach"], 1),
                                    ("approach", ["transfer", "approach", "approach", "approach"], 0),
                                    ("line", ["line", "line", "line", "line"], 0)):
        tr = JointTrajectory(np.arange(4) * 0.004, q, z, z, z, phase=np.asarray(phases))
        line = straight_line(p.arm, tr, goal, spec_of(strategy).line_phase)
        assert line is not None and np.allclose(line, [p.arm.fk(q[first])[:3, 3], goal[:3, 3]])
    tr = JointTrajectory(np.arange(4) * 0.004, q, z, z, z, phase=np.asarray(["nominal", "stop", "transfer", "transfer"]))
    assert straight_line(p.arm, tr, goal, spec_of("free").line_phase) is None
    assert straight_line(p.arm, tr, goal, "approach") is None  # no such phase


# ------------------------------------------------------------------------------------------
# In a browser
# ------------------------------------------------------------------------------------------

@needs_browser
@pytest.mark.parametrize("which", ["case2", "mesh"])
def test_the_page_renders_without_errors(which, request, tmp_path):
    d = request.getfixturevalue(which)
    status, error, dom = page_status(d / "view.html", "#t=2.5")
    assert (status, error) == ("ok", "")
    n = page_data((d / "view.html").read_text(encoding="utf-8"))["nSamples"]
    assert re.search(rf'<span id="tlabel">2\.\d+ s \(\d+/{min(n, 400)}\)</span>', dom)


@needs_browser
def test_the_link_bodies_page_renders(mesh, tmp_path):
    p = _with_links_and_an_obstacle()
    tr, _ = read_csv(mesh / "trajectory.csv")
    page = write_html(tmp_path / "view.html", view_from_plan(p, tr, title="links", subtitle="and a panel"))
    assert page_status(page)[:2] == ("ok", "")
