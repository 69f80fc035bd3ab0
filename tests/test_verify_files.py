"""Issue 10: `ftplan verify` reads a written plan it did not make. Whatever is wrong with the files
(plan.json of the wrong shape or types, a trajectory that is not the one the manifest lists, a ROS
file that disagrees with the CSV), the answer is one clear line and a non-zero exit, never a
traceback and never a pass."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
PROBLEM = str(PROBLEMS / "paper_case1.toml")


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("written")
    assert main(["plan", PROBLEM, "-o", str(d), "--no-plots", "--format", "both"]) == 0
    return d


def _copy(written: Path, tmp_path: Path) -> Path:
    d = tmp_path / "plan"
    shutil.copytree(written, d, ignore=shutil.ignore_patterns(".ftplan*"))
    return d


def _set(path: tuple[str, ...], value):
    def edit(p):
        o = p
        for k in path[:-1]:
            o = o[k]
        if value is KeyError:
            del o[path[-1]]
        else:
            o[path[-1]] = value
        return p
    return edit


BAD_PLANS = {
    "not an object": (lambda p: [1], "format_version"),
    "no version": (_set(("format_version",), KeyError), "format_version"),
    "a later version": (_set(("format_version",), 99), "format_version 1"),
    "success a string": (_set(("success",), "no"), "success"),
    "gamma a boolean": (_set(("grasp", "chosen", "gamma_rad"), False), "gamma_rad"),
    "gamma a string": (_set(("grasp", "chosen", "gamma_rad"), "0"), "gamma_rad"),
    "gamma beyond a float": (_set(("grasp", "chosen", "gamma_rad"), 10**400), "gamma"),
    "one tilt angle": (_set(("grasp", "chosen", "tilt_rad"), [0]), "tilt_rad"),
    "three tilt angles": (_set(("grasp", "chosen", "tilt_rad"), [0, 0, 5]), "tilt_rad"),
    "tilt a string": (_set(("grasp", "chosen", "tilt_rad"), "00"), "tilt_rad"),
    "t_fail a string": (_set(("failure", "t_fail_s"), "x"), "t_fail_s"),
    "chosen null": (_set(("grasp", "chosen"), None), "grasp.chosen"),
    "a null manifest entry": (_set(("files", "trajectory.csv"), None), "files"),
    "manifest a list": (_set(("files",), []), "files"),
    "manifest a string": (_set(("files",), "abc"), "files"),
    "no trajectory in the manifest": (lambda p: {**p, "files": {}}, "lists no trajectory file"),
    "strategy a list": (_set(("path", "strategy"), [1]), "strategy"),
    "angle a string": (_set(("failure", "angle_rad"), "nan"), "angle_rad"),
    "phases malformed": (_set(("trajectory", "phases"), [{"name": 1}]), None),
    "NaN in the JSON": (lambda p: json.dumps(p).replace('"slide_m": 0.0', '"slide_m": NaN'), "not strict JSON"),
    "nested too deeply": (lambda p: "[" * 100000 + "]" * 100000, "nested too deeply"),
}


@pytest.mark.parametrize("case", sorted(BAD_PLANS))
def test_a_malformed_plan_json_is_one_clear_error(case, written, tmp_path, capsys):
    edit, expected = BAD_PLANS[case]
    d = _copy(written, tmp_path)
    p = edit(json.loads((d / "plan.json").read_text()))
    (d / "plan.json").write_text(p if isinstance(p, str) else json.dumps(p))
    capsys.readouterr()
    rc = main(["verify", str(d), "--problem", PROBLEM])
    out, err = capsys.readouterr()
    assert rc in (1, 2), (case, rc, out, err)
    assert "Traceback" not in out + err and "verified against" not in out
    if rc == 2:
        assert err.count("\n") == 1 and "plan.json" in err, err
        if expected:
            assert expected in err, err
    elif expected:
        assert expected in out, out


def _only(d: Path, name: str) -> None:
    """Keep the plan's ``name`` trajectory file only: drop the other and its manifest entry."""
    other = "trajectory.csv" if name == "trajectory.ros.json" else "trajectory.ros.json"
    (d / other).unlink()
    p = json.loads((d / "plan.json").read_text())
    del p["files"][other]
    (d / "plan.json").write_text(json.dumps(p))


def test_a_ros_only_plan_is_verified(written, tmp_path, capsys):
    """`--format ros` writes no CSV: verify reads the ROS message (phases from plan.json, jerk from
    the accelerations' differences) and passes it."""
    d = _copy(written, tmp_path)
    _only(d, "trajectory.ros.json")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 0, capsys.readouterr()
    assert "verified against" in capsys.readouterr().out


@pytest.mark.parametrize("claim", [0.1, 1.5, "high"])
def test_a_ros_only_plans_jerk_claim_is_held_to_the_differences(claim, written, tmp_path, capsys):
    """The message carries no jerk, but a recorded peak far below what the accelerations' differences
    reach (or above the limit) is not the plan's."""
    d = _copy(written, tmp_path)
    _only(d, "trajectory.ros.json")
    p = json.loads((d / "plan.json").read_text())
    p["acceptance"]["figures"]["jerk_utilization"] = claim
    (d / "plan.json").write_text(json.dumps(p))
    capsys.readouterr()
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    assert "plan.json: acceptance.figures.jerk_utilization = " in capsys.readouterr().out


def test_a_ros_only_plan_run_from_the_cli_is_verified(tmp_path, capsys):
    assert main(["plan", PROBLEM, "-o", str(tmp_path), "--no-plots", "--format", "ros"]) == 0
    assert not (tmp_path / "trajectory.csv").exists()
    assert main(["verify", str(tmp_path), "--problem", PROBLEM]) == 0, capsys.readouterr()


def _tamper_ros(f: Path, k: int = 40, joint: int = 2, dq: float = 1e-3) -> None:
    msg = json.loads(f.read_text())
    msg["points"][k]["positions"][joint] += dq
    f.write_text(json.dumps(msg))


def test_a_tampered_ros_file_is_caught_beside_the_csv(written, tmp_path, capsys):
    d = _copy(written, tmp_path)
    _tamper_ros(d / "trajectory.ros.json")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    out = capsys.readouterr().out
    assert "trajectory.ros.json is not the file" in out and "does not hold the samples of trajectory.csv" in out


def test_a_tampered_ros_only_plan_fails_even_with_its_hash_rewritten(written, tmp_path, capsys):
    """The manifest's hash brought up to date with the edit: the motion itself is then checked."""
    from planner.output.files import sha256

    d = _copy(written, tmp_path)
    _only(d, "trajectory.ros.json")
    _tamper_ros(d / "trajectory.ros.json")
    p = json.loads((d / "plan.json").read_text())
    p["files"]["trajectory.ros.json"]["sha256"] = sha256(d / "trajectory.ros.json")
    (d / "plan.json").write_text(json.dumps(p))
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    assert "FAILED verification" in capsys.readouterr().out


def test_renamed_joint_columns_are_not_the_plan(written, tmp_path, capsys):
    d = _copy(written, tmp_path)
    _only(d, "trajectory.csv")
    f = d / "trajectory.csv"
    f.write_text(f.read_text().replace("joint1_", "shoulder_"))
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    out = capsys.readouterr().out
    assert "joint names" in out and "SHA-256 differs" in out


def test_a_negative_zero_in_the_csv_is_reported(written, tmp_path, capsys):
    d = _copy(written, tmp_path)
    _only(d, "trajectory.csv")
    f = d / "trajectory.csv"
    rows = f.read_text().splitlines()
    cells = rows[-1].split(",")
    cells[rows[0].split(",").index("joint6_qddd_rad_s3")] = "-0.0"  # the last jerk of the rest sample is zero
    rows[-1] = ",".join(cells)
    f.write_text("\n".join(rows) + "\n")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    assert "contains -0" in capsys.readouterr().out


def _rewrite_hash(d: Path, name: str) -> None:
    from planner.output.files import sha256

    p = json.loads((d / "plan.json").read_text())
    p["files"][name]["sha256"] = sha256(d / name)
    (d / "plan.json").write_text(json.dumps(p))


def test_ros_times_off_the_grid_are_refused_not_rounded(written, tmp_path, capsys):
    """Review 2: ±1.99 ms on two points of every six keeps the median step: the times must still be
    the grid's to the nanosecond, or a controller interpolating by time runs 200x too fast."""
    d = _copy(written, tmp_path)
    _only(d, "trajectory.ros.json")
    f = d / "trajectory.ros.json"
    msg = json.loads(f.read_text())
    for k in range(6, len(msg["points"]) - 2, 6):
        for j, dt in ((k, 1_990_000), (k + 1, -1_990_000)):
            tfs = msg["points"][j]["time_from_start"]
            ns = tfs["sec"] * 1_000_000_000 + tfs["nanosec"] + dt
            tfs["sec"], tfs["nanosec"] = divmod(ns, 1_000_000_000)
    f.write_text(json.dumps(msg))
    _rewrite_hash(d, "trajectory.ros.json")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    assert "time base not uniform" in capsys.readouterr().out


def test_joint_names_must_be_the_problem_arms(written, tmp_path, capsys):
    """Review 2: the names swapped everywhere (CSV header and plan.json): a controller maps by name."""
    d = _copy(written, tmp_path)
    _only(d, "trajectory.csv")
    f = d / "trajectory.csv"
    f.write_text(f.read_text().replace("joint1_", "tmp_").replace("joint2_", "joint1_").replace("tmp_", "joint2_"))
    p = json.loads((d / "plan.json").read_text())
    p["trajectory"]["joint_names"][:2] = ["joint2", "joint1"]
    (d / "plan.json").write_text(json.dumps(p))
    _rewrite_hash(d, "trajectory.csv")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    assert "a controller maps them by name" in capsys.readouterr().out


def test_a_trajectory_file_the_manifest_does_not_list_is_reported(written, tmp_path, capsys):
    d = _copy(written, tmp_path)
    _only(d, "trajectory.csv")
    shutil.copy(written / "trajectory.ros.json", d / "trajectory.ros.json")  # a stale file beside the plan
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    assert "trajectory.ros.json is here but plan.json does not list it" in capsys.readouterr().out


def test_plan_json_claims_are_held_to_the_trajectory(written, tmp_path, capsys):
    """Ten seconds of rest appended (hash rewritten): the motion is safe but plan.json's account is not."""
    d = _copy(written, tmp_path)
    _only(d, "trajectory.csv")
    f = d / "trajectory.csv"
    rows = f.read_text().splitlines()
    last = rows[-1].split(",")
    h = float(rows[2].split(",")[0]) - float(rows[1].split(",")[0])
    for _ in range(2500):
        rows.append(",".join([repr(round((len(rows) - 1) * h, 12)), *last[1:]]))
    f.write_text("\n".join(rows) + "\n")
    _rewrite_hash(d, "trajectory.csv")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 1
    out = capsys.readouterr().out
    assert "plan.json claims" in out and "samples" in out


def test_a_directory_in_place_of_an_output_file_is_refused_before_planning(tmp_path, capsys):
    (tmp_path / "trajectory.ros.json").mkdir()
    assert main(["plan", PROBLEM, "-o", str(tmp_path), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "a directory where this run writes its trajectory.ros.json" in err and err.count("\n") == 1


def _at(*path):
    """An edit of the ROS message at ``path`` (keys and indices): ``fn(value) -> new value``."""
    def edit(fn):
        def apply(msg):
            o = msg
            for k in path[:-1]:
                o = o[k]
            o[path[-1]] = fn(o[path[-1]])
        return apply
    return edit


def _add_key(*path):
    def apply(msg):
        o = msg
        for k in path:
            o = o[k]
        o["extra"] = 0
    return apply


def _nanosec_past_a_second(msg):
    tfs = msg["points"][40]["time_from_start"]
    tfs["sec"], tfs["nanosec"] = tfs["sec"] - 1, tfs["nanosec"] + 1_000_000_000


# Issue 18 item 5: each edit keeps the numbers a float reader sees (or moves one by a nanosecond):
# only holding the file to the message's types can catch it.
BAD_ROS = {
    "a position a string": (_at("points", 40, "positions", 2)(str), "points[40].positions[2]"),
    "a velocity a boolean": (_at("points", 40, "velocities", 0)(lambda v: False), "points[40].velocities[0]"),
    "accelerations nested": (_at("points", 40, "accelerations")(lambda a: [[x] for x in a]), "points[40].accelerations[0]"),
    "positions a string": (_at("points", 40, "positions")(json.dumps), "points[40].positions"),
    "positions too few": (_at("points", 40, "positions")(lambda a: a[:5]), "points[40].positions"),
    "effort a string": (_at("points", 40, "effort")(lambda e: "none"), "points[40].effort"),
    "sec a float": (_at("points", 40, "time_from_start", "sec")(float), "points[40].time_from_start.sec"),
    "sec beyond int32": (_at("points", 40, "time_from_start", "sec")(lambda s: s + 2**32), "points[40].time_from_start.sec"),
    "nanosec a float": (_at("points", 40, "time_from_start", "nanosec")(float), "points[40].time_from_start.nanosec"),
    "nanosec negative": (_at("points", 40, "time_from_start", "nanosec")(lambda n: n - 2**32), "points[40].time_from_start.nanosec"),
    "nanosec a second or more": (_nanosec_past_a_second, "points[40].time_from_start.nanosec"),
    "nanosec + 1": (_at("points", 40, "time_from_start", "nanosec")(lambda n: n + 1), "points[40].time_from_start"),
    "a key in a point": (_add_key("points", 40), "points[40]: unknown key 'extra'"),
    "a key in time_from_start": (_add_key("points", 40, "time_from_start"), "points[40].time_from_start: unknown key"),
    "a key in the message": (_add_key(), "unknown key 'extra'"),
    "a key in the header": (_add_key("header"), "header: unknown key 'extra'"),
    "a key in the stamp": (_add_key("header", "stamp"), "header.stamp: unknown key 'extra'"),
    "stamp nanosec a float": (_at("header", "stamp", "nanosec")(float), "header.stamp.nanosec"),
    "frame_id a number": (_at("header", "frame_id")(lambda f: 0), "header.frame_id"),
    "a joint name a number": (_at("joint_names", 0)(lambda n: 1), "joint_names[0]"),
    "no time_from_start": (lambda m: m["points"][40].pop("time_from_start"), "points[40]: missing time_from_start"),
    "no points": (lambda m: m.update(points=[]), "points"),
}


@pytest.mark.parametrize("both", [False, True], ids=["ros only", "beside the csv"])
@pytest.mark.parametrize("case", sorted(BAD_ROS))
def test_the_ros_file_is_held_to_the_message_types(case, both, written, tmp_path, capsys):
    """Its hash rewritten, so only the type check can tell: a verification failure (exit 1) naming
    the file, the point and the field, never a traceback."""
    edit, expected = BAD_ROS[case]
    d = _copy(written, tmp_path)
    if not both:
        _only(d, "trajectory.ros.json")
    f = d / "trajectory.ros.json"
    msg = json.loads(f.read_text())
    edit(msg)
    f.write_text(json.dumps(msg))
    _rewrite_hash(d, "trajectory.ros.json")
    capsys.readouterr()
    rc = main(["verify", str(d), "--problem", PROBLEM])
    out, err = capsys.readouterr()
    assert rc == 1, (case, rc, out, err)
    assert "Traceback" not in out + err and "verified against" not in out and not err
    assert f"trajectory.ros.json: {expected}" in out, out


def test_the_ros_file_as_written_meets_the_message_types(written, tmp_path, capsys):
    """The same check passes the writer's own file, alone and beside the CSV (and re-dumped by
    another JSON writer, its hash rewritten: the check is of the values, not the text)."""
    d = _copy(written, tmp_path)
    assert main(["verify", str(d), "--problem", PROBLEM]) == 0, capsys.readouterr()
    f = d / "trajectory.ros.json"
    f.write_text(json.dumps(json.loads(f.read_text())))
    _rewrite_hash(d, "trajectory.ros.json")
    _only(d, "trajectory.ros.json")
    assert main(["verify", str(d), "--problem", PROBLEM]) == 0, capsys.readouterr()
    assert "verified against" in capsys.readouterr().out


# Issue 18 item 3: plan.json is not hashed (it holds the others' hashes), so any of its claims can be
# edited with every hash still right. Each edit here keeps the files consistent; verify recomputes
# the claim and names the field that is not what the trajectory and the problem say.
def _scale(path: tuple[str, ...], k: float):
    def edit(p):
        o = p
        for key in path[:-1]:
            o = o[key]
        o[path[-1]] = o[path[-1]] * k
        return p
    return edit


def _nudge_q(p):
    p["grasp"]["chosen"]["q_rad"][3] += 1e-3
    return p


def _own_pair_failed(p):
    p["attempts"] = [{"candidate": 0, "gamma_rad": 0.0, "branch": "S-E+W-", "strategy": "line", "stage": "timing",
                      "reason": "made up"}]
    return p


CLAIMS = {
    "clearance_min": (_set(("acceptance", "figures", "clearance_min"), 5.0), "acceptance.figures.clearance_min = 5 m but the trajectory's is None"),
    "clearance_pair": (_set(("acceptance", "clearance_pair"), "nothing ↔ nowhere"), "acceptance.clearance_pair = 'nothing ↔ nowhere'"),
    "a utilization": (_scale(("acceptance", "figures", "velocity_utilization"), 0.5), "acceptance.figures.velocity_utilization"),
    "a deviation": (_scale(("acceptance", "figures", "path_deviation"), 1e3), "acceptance.figures.path_deviation"),
    "attitude": (_set(("acceptance", "figures", "attitude_deviation"), 0.0), "acceptance.figures.attitude_deviation = 0 rad"),
    "lower bound": (_set(("acceptance", "figures", "duration_lower_bound"), 1.0), "acceptance.figures.duration_lower_bound"),
    "a figure unknown": (_set(("acceptance", "figures", "speed"), 1.0), "acceptance.figures.speed: not a figure"),
    "warnings": (_set(("acceptance", "warnings"), ["all is well"]), "acceptance.warnings = ['all is well']"),
    "failures": (_set(("acceptance", "failures"), ["x"]), "acceptance.ok"),
    "branch": (_set(("grasp", "chosen", "branch"), "XYZ"), "grasp.chosen.branch = 'XYZ' but the trajectory ends on branch S-E+W-"),
    "q_rad": (_nudge_q, "grasp.chosen.q_rad"),
    "pose": (_set(("grasp", "chosen", "pose"), np.eye(4).tolist()), "grasp.chosen.pose is not the grasp pose"),
    "index": (_set(("grasp", "chosen", "index"), 1), "grasp.chosen is not grasp.candidates[1]"),
    "feasible": (_set(("grasp", "chosen", "feasible"), False), "grasp.chosen.feasible"),
    "manipulability": (_scale(("grasp", "chosen", "manipulability"), 2.0), "grasp.chosen.manipulability"),
    "clearance_m": (_set(("grasp", "chosen", "clearance_m"), 0.5), "grasp.chosen.clearance_m = 0.5 m but the gripper's at its q_rad is None"),
    "objective": (_scale(("grasp", "chosen", "objective"), 0.5), "grasp.chosen.objective"),
    "failure joint": (_set(("failure", "joint"), 3), "failure.joint = 3"),
    "q_start": (_set(("failure", "q_start_rad"), [0.5, 1.0471975511965976, 0, 0, 0, 0]), "failure.q_start_rad"),
    "line ends": (_set(("path", "line", "end_point_m"), [0.0, 0.0, 0.0]), "path.line.start_point_m, end_point_m"),
    "line branch": (_set(("path", "line", "branch"), "S+E+W+"), "path.line.branch = 'S+E+W+'"),
    "its own pair failed": (_own_pair_failed, "attempts records candidate 1 by line as failed, but that is the plan"),
    "an attempt malformed": (_set(("attempts",), [{"candidate": "first"}]), "attempts[0]"),
    "timing": (_set(("timing", "duration"), 1.0), "timing.duration = 1 s but the path takes 2.124 s"),
    "timing ratio": (_scale(("timing", "ratio"), 0.9), "timing.ratio"),
    "status": (_set(("status",), "infeasible"), "status = 'infeasible'"),
    "measured pair": (_set(("acceptance", "clearance_measured_pair"), "link2 ↔ link6"), "acceptance.clearance_measured_pair = 'link2 ↔ link6'"),
    "selection order": (_set(("selection", "order"), "best-duration"), "selection.order, strategies = 'best-duration'"),
    "selection strategies": (_set(("selection", "strategies"), ["free"]), "selection.order, strategies = 'strategy-major', ['free']"),
    "selection winner": (_set(("selection", "winner"), {"candidate": 0, "strategy": "free"}), "selection.winner = "),
    "selection tried": (_set(("selection", "tried"), []), "selection.tried = []"),
    "selection missing": (_set(("selection",), None), "selection = None"),
}


@pytest.mark.parametrize("case", sorted(CLAIMS))
def test_plan_json_claims_are_recomputed_not_believed(case, written, tmp_path, capsys):
    edit, expected = CLAIMS[case]
    d = _copy(written, tmp_path)
    (d / "plan.json").write_text(json.dumps(edit(json.loads((d / "plan.json").read_text()))))
    capsys.readouterr()
    rc = main(["verify", str(d), "--problem", PROBLEM])
    out, err = capsys.readouterr()
    assert rc == 1 and "FAILED verification" in out and not err, (case, rc, out, err)
    assert f"plan.json: {expected}" in out, out


def test_recorded_figures_agree_exactly_with_the_recomputed_ones(written):
    """The recomputation is the planner's own check on the same samples: every figure to the
    stated tolerance (the ROS file alone: all but the jerk figures, which it does not carry)."""
    from planner.output.written import verify_written
    from planner.problem.loader import load_problem
    from planner.verify.claims import FIGURE_ABS, FIGURE_REL

    w = verify_written(written, load_problem(PROBLEM))
    assert w.ok and w.verification is not None
    rec = w.plan["acceptance"]["figures"]
    for k, x in w.verification.figures.items():
        assert (x is None and rec[k] is None) or abs(rec[k] - x) <= FIGURE_ABS + FIGURE_REL * abs(x), k


class _Nope:
    """A strategy that never finds a path: the plan's line wins after it, and plan.json records the attempt."""

    from planner.core.strategy import Promise, StrategySpec

    spec = StrategySpec("nope", "no path", (("nowhere",),), {"nowhere": Promise.JOINT_MOVE})
    name = "nope"

    def options_from(self, options):
        return None

    def plan(self, request):
        from planner.core.status import Status
        from planner.paths.contract import PathResult

        return PathResult(False, Status.INFEASIBLE, "never finds one", self.name)


def test_the_attempts_before_the_plan_cannot_be_erased(tmp_path, capsys):
    """`attempts = []` for a plan whose strategy comes second: it cannot have been chosen before
    the first strategy failed on its candidate."""
    from planner.paths.registry import register_strategy, unregister_strategy

    f = tmp_path / "two.toml"
    f.write_text(Path(PROBLEM).read_text().replace("[planner]", '[planner]\npaths = ["nope", "line"]', 1))
    assert "[planner]" in Path(PROBLEM).read_text()
    register_strategy(_Nope())
    try:
        d = tmp_path / "out"
        assert main(["plan", str(f), "-o", str(d), "--no-plots"]) == 0
        p = json.loads((d / "plan.json").read_text())
        assert [(a["candidate"], a["strategy"]) for a in p["attempts"]] == [(0, "nope")]
        assert main(["verify", str(d), "--problem", str(f)]) == 0, capsys.readouterr()
        p["attempts"] = []
        (d / "plan.json").write_text(json.dumps(p))
        capsys.readouterr()
        assert main(["verify", str(d), "--problem", str(f)]) == 1
        assert "plan.json: attempts = [] but the plan (candidate 1 by line) is only chosen after candidate 1 by nope failed" \
            in capsys.readouterr().out
    finally:
        unregister_strategy("nope")


@pytest.fixture(scope="module")
def seized(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("seized")
    assert main(["plan", str(PROBLEMS / "paper_case2.toml"), "-o", str(d), "--no-plots"]) == 0
    return d


def _bump(path: tuple[str, ...], k: int, dx: float):
    def edit(p):
        o = p
        for key in path:
            o = o[key]
        o[k] += dx
        return p
    return edit


SEIZURE_CLAIMS = {
    "q_fail": (_bump(("failure", "q_fail_rad"), 0, 1e-3), "failure.q_fail_rad"),
    "qd_fail": (_bump(("failure", "qd_fail_rad_s"), 2, 1e-3), "failure.qd_fail_rad_s"),
    "stop_end": (_scale(("failure", "stop_end_s"), 1.1), "failure.stop_end_s = 2.2352 s but the stop ends at 2.032 s"),
    "q_start": (_bump(("failure", "q_start_rad"), 4, 1e-3), "failure.q_start_rad"),
}


@pytest.mark.parametrize("case", sorted(SEIZURE_CLAIMS))
def test_the_recorded_seizure_is_the_problems(case, seized, tmp_path, capsys):
    """A seizure during motion: the state at the seizure and when the stop ends are re-derived
    (planner.verify.reference), not read from plan.json."""
    edit, expected = SEIZURE_CLAIMS[case]
    d = _copy(seized, tmp_path)
    (d / "plan.json").write_text(json.dumps(edit(json.loads((d / "plan.json").read_text()))))
    capsys.readouterr()
    assert main(["verify", str(d), "--problem", str(PROBLEMS / "paper_case2.toml")]) == 1
    assert f"plan.json: {expected}" in capsys.readouterr().out


@pytest.fixture(scope="module")
def seized_accelerating(tmp_path_factory) -> tuple[Path, str]:
    """A ROS-only plan of paper case 2 started at joint 2 = 51.9°: the joint seizes 0.15° into the
    move, still accelerating, so its acceleration drops to 0 at the seizure (the failure itself)."""
    d = tmp_path_factory.mktemp("seized_accelerating")
    text = (PROBLEMS / "paper_case2.toml").read_text()
    f = d / "problem.toml"
    f.write_text(text.replace("q_deg = [0, 30, 30, 10, -80, 30]", "q_deg = [0, 51.9, 30, 10, -80, 30]", 1))
    assert f.read_text() != text
    assert main(["plan", str(f), "-o", str(d / "plan"), "--no-plots", "--format", "ros"]) == 0
    return d / "plan", str(f)


def test_a_ros_only_plan_of_a_seizure_during_motion_is_verified(seized_accelerating, capsys):
    """The ROS message carries no jerk: it is rebuilt from the accelerations' differences. The one
    across the seizure is the failed joint stopping instantly (no motion held to limits), not the
    nominal motion's last jerk; verify judges what plan's acceptance judged: each phase's
    differences of q̈ within the jerk limit (to the same 1e-6), the seizure at its junction."""
    d, problem = seized_accelerating
    msg = json.loads((d / "trajectory.ros.json").read_text())
    t_fail = json.loads((d / "plan.json").read_text())["failure"]["t_fail_s"]
    k = next(i for i, p in enumerate(msg["points"]) if p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"]
             >= t_fail - 1e-9)
    assert msg["points"][k - 1]["accelerations"][1] > 0.1 and msg["points"][k]["accelerations"][1] == 0.0
    capsys.readouterr()
    assert main(["verify", str(d), "--problem", problem]) == 0, capsys.readouterr()
    assert "verified against" in capsys.readouterr().out


def test_a_ros_only_plan_with_an_acceleration_beyond_the_jerk_limit_fails(seized_accelerating, tmp_path, capsys):
    """One acceleration of the line raised by a fifth of what the jerk limit allows in a period,
    where the line's jerk is (nearly) at its limit: the acceleration still agrees with the velocities (that
    check allows h·J·3/8), only the rebuilt jerk exceeds its limit — and it fails, hash rewritten."""
    from planner.problem import load_problem

    d0, problem = seized_accelerating
    d = tmp_path / "plan"
    shutil.copytree(d0, d, ignore=shutil.ignore_patterns(".ftplan*"))
    plan = json.loads((d / "plan.json").read_text())
    h, jmax = plan["problem"]["si"]["planner"]["period_s"], load_problem(problem).arm.j_max  # [s], [rad/s³] (6,)
    line = next(p for p in plan["trajectory"]["phases"] if p["name"] == "line")
    f = d / "trajectory.ros.json"
    msg = json.loads(f.read_text())
    t = np.array([p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in msg["points"]])
    qdd = np.array([p["accelerations"] for p in msg["points"]])
    fd = np.diff(qdd, axis=0) / h / jmax  # the jerk over each interval, of its limit
    inside = np.flatnonzero((t[:-1] >= line["t0_s"] + 1e-9) & (t[1:] <= line["t1_s"] + 1e-9))
    k, j = np.unravel_index(int(np.argmax(np.abs(fd[inside]))), fd[inside].shape)
    k = int(inside[k])
    assert abs(fd[k, j]) > 0.98  # near time-optimal: the jerk is at its limit there, nearly (0.989 on uniform knots)
    msg["points"][k + 1]["accelerations"][j] += 0.2 * h * jmax[j] * np.sign(fd[k, j])
    f.write_text(json.dumps(msg))
    _rewrite_hash(d, "trajectory.ros.json")
    capsys.readouterr()
    assert main(["verify", str(d), "--problem", problem]) == 1
    out = capsys.readouterr().out
    assert f"line: joint {j + 1} jerk by finite differences reaches {abs(fd[k, j]) + 0.2:.6f} x its limit" in out, out
    assert out.count("\n  - ") == 1, out  # nothing else: the acceleration still agrees with the velocities
