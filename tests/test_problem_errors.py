"""Malformed problem files: exit code 2, one line naming the file and the key, no traceback."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner import ProblemError, load_problem, problem_from_dict
from planner.cli import main
from robot.core.errors import FtplanError

from .conftest import GOOD_PROBLEM, UR5_URDF_REL, ur5_problem_copy, without_velocities

GOOD = GOOD_PROBLEM


def _edit(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new)


GEOM = """
[[geometry.gripper]]
kind = "box"
name = "finger"
size_mm = [10, 150, 10]
[[geometry.target]]
kind = "mesh"
name = "part"
file = "nowhere/part.stl"
"""

# (file text, key the message must name, words it must contain)
CASES = {
    "missing_robot": (GOOD.replace('[robot]\npreset = "paper"\n', ""), "robot", "missing"),
    "missing_goal": (GOOD.replace("[goal]\nq_deg = [5, 60, 65, 10, -120, 90]\n", ""), "goal", "missing"),
    "missing_joint": (_edit("joint = 2\n", ""), "failure.joint", "missing"),
    "unknown_top_key": (GOOD + "\n[planer]\nwaypoints = 5\n", "planer", "did you mean 'planner'"),
    "unknown_key": (_edit("angle_deg = 60", "angle_deg = 60\njiont = 2"), "failure.jiont", "did you mean 'joint'"),
    "unknown_envelope_key": (_edit("gamma_deg = [-10, 10]", "gamma_deg = [-10, 10]\naxes = 'x'"), "envelope.axes", "did you mean 'axis'"),
    "wrong_type_joint": (_edit("joint = 2", 'joint = "two"'), "failure.joint", "expected an integer"),
    "wrong_type_q": (_edit("q_deg = [0, 60, 30, 10, -80, 30]", 'q_deg = "zero"'), "start.q_deg", "expected a list"),
    "wrong_length_q": (_edit("q_deg = [0, 60, 30, 10, -80, 30]", "q_deg = [0, 60, 30]"), "start.q_deg", "expected 6"),
    "string_in_q": (_edit("q_deg = [0, 60, 30, 10, -80, 30]", 'q_deg = [0, 60, "a", 10, -80, 30]'), "start.q_deg[2]", "expected a number"),
    "wrong_unit": (_edit("gamma_deg = [-10, 10]", "gamma_mm = [-10, 10]"), "envelope.gamma_mm", "gamma_deg or gamma_rad"),
    "no_unit": (_edit("angle_deg = 60", "angle = 60"), "failure.angle", "needs its unit"),
    "two_units": (_edit("angle_deg = 60", "angle_deg = 60\nangle_rad = 1.0"), "failure.angle_rad", "one unit"),
    "nan": (_edit("angle_deg = 60", "angle_deg = nan"), "failure.angle_deg", "finite"),
    "inf_in_list": (_edit("q_deg = [0, 60, 30, 10, -80, 30]", "q_deg = [0, 60, inf, 10, -80, 30]"), "start.q_deg[2]", "finite"),
    "joint_7": (_edit("joint = 2", "joint = 7"), "failure.joint", "1..6"),
    "joint_0": (_edit("joint = 2", "joint = 0"), "failure.joint", "1..6"),
    "velocity_limit_zero": (_edit('preset = "paper"', 'preset = "paper"\n[robot.limits]\nv_max_deg_s = 0'), "robot.limits.v_max_deg_s", "positive"),
    "limits_crossed": (_edit('preset = "paper"', 'preset = "paper"\n[robot.limits]\nq_min_deg = 10\nq_max_deg = -10'), "robot.limits.q_max", "q_min < q_max"),
    "non_orthonormal": (GOOD.replace("[goal]\nq_deg = [5, 60, 65, 10, -120, 90]",
                                     "[goal]\nposition_mm = [0, 0, 1000]\nrotation = [[1, 0, 0], [0, 1, 0.2], [0, 0, 1]]"),
                        "goal.rotation", "not orthonormal"),
    "reflection": (GOOD.replace("[goal]\nq_deg = [5, 60, 65, 10, -120, 90]",
                                "[goal]\nposition_mm = [0, 0, 1000]\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]"),
                   "goal.rotation", "reflection"),
    "quaternion_not_unit": (GOOD.replace("[goal]\nq_deg = [5, 60, 65, 10, -120, 90]",
                                         "[goal]\nposition_mm = [0, 0, 1000]\nquaternion = [1, 1, 0, 0]"),
                            "goal.quaternion", "unit quaternion"),
    "pose_without_rotation": (GOOD.replace("[goal]\nq_deg = [5, 60, 65, 10, -120, 90]", "[goal]\nposition_mm = [0, 0, 1000]"),
                              "goal.rotation", "missing"),
    "goal_both_ways": (_edit("q_deg = [5, 60, 65, 10, -120, 90]", "q_deg = [5, 60, 65, 10, -120, 90]\nposition_mm = [0, 0, 1]"),
                       "goal.position_mm", "not both"),
    "mesh_missing": (GOOD + GEOM, "geometry.target[0].file", "mesh file not found"),
    "toml_syntax": (GOOD.replace("joint = 2", "joint = = 2"), "", "TOML syntax error"),
    "unknown_preset": (_edit('preset = "paper"', 'preset = "paperr"'), "robot.preset", "did you mean 'paper'"),
    "unknown_mode": (_edit("angle_deg = 60", 'angle_deg = 60\nmode = "stuck"'), "failure.mode", "expected one of"),
    "lock_disagrees_with_start": (_edit("angle_deg = 60", "angle_deg = 61"), "failure.angle", "expected them equal"),
    "gamma_range_reversed": (_edit("gamma_deg = [-10, 10]", "gamma_deg = [10, -10]"), "envelope.gamma_deg", "low <= high"),
    "negative_clearance": (_edit("gamma_deg = [-10, 10]", "gamma_deg = [-10, 10]\nmin_clearance_mm = -1"),
                           "envelope.min_clearance_mm", ">= 0"),
    "zero_waypoints": (GOOD + "\n[planner]\nwaypoints = 0\n", "planner.waypoints", "out of range"),
    "bad_planner_mode": (GOOD + '\n[planner]\nmode = "optimisation"\n', "planner.mode", "did you mean 'optimization'"),
    "start_outside_limits": (_edit('preset = "paper"', 'preset = "paper"\n[robot.limits]\nq_min_deg = [2, -180, -180, -180, -180, -180]'),
                             "start.q", "outside its limits"),
    "dh_and_preset": (_edit('preset = "paper"', 'preset = "paper"\n[robot.dh]\na_m = [0, 0, 0, 0, 0, 0]'), "robot.preset",
                      "exactly one"),
    "gamma_beyond_half_turn": (_edit("gamma_deg = [-10, 10]", "gamma_deg = [170, 530]"), "envelope.gamma_deg", "outside [-180°, 180°]"),
    "gamma_empty_range": (_edit("gamma_deg = [-10, 10]", "gamma_deg = [0, 0]"), "envelope.gamma_deg", "empty range"),
    "optimization_without_closed_form": (_edit('preset = "paper"', '[robot.dh]\na_mm = [0, 985, 0, 30, 0, 0]\nalpha_deg = [-90, 0, 90, -90, 90, 0]\n'
                                               'd_mm = [0, 0, 0, -765, 0, 382]') + '[planner]\nmode = "optimization"\n',
                                         "planner.mode", "no closed form"),
    "obstacles_only": (GOOD + '[[geometry.gripper]]\nkind = "sphere"\nradius_mm = 5\n[[geometry.obstacles]]\nkind = "sphere"\n'
                       'radius_mm = 5\nposition_m = [1, 1, 1]\n', "geometry.target", "at least one"),
    "period_tiny": (GOOD + "\n[planner]\nperiod_ms = 0.000001\n", "planner.period_ms", "between 0.1 ms and 0.1 s"),
    "jerk_limit_absurd": (_edit('preset = "paper"', 'preset = "paper"\n[robot.limits]\nj_max_deg_s3 = 0.001'),
                          "robot.limits.j_max_deg_s3", "outside any arm's"),
    "velocity_limit_absurd": (_edit('preset = "paper"', 'preset = "paper"\n[robot.limits]\nv_max_deg_s = 1e300'),
                              "robot.limits.v_max_deg_s", "outside any arm's"),
    "huge_weight": (GOOD + "\n[planner.weights]\ngamma = 1e308\n", "planner.weights.gamma", "too large"),
    "bool_as_number": (_edit("angle_deg = 60", "angle_deg = true"), "failure.angle_deg", "expected a number"),
    "table_expected": (_edit("[envelope]\ngamma_deg = [-10, 10]", "").replace('name = "t"', 'name = "t"\nenvelope = 3'),
                       "envelope", "expected a table"),
    "seizure_never_reached": (_edit("angle_deg = 60", 'mode = "at_angle"\nangle_deg = 170'), "failure.angle_deg", "never reaches"),
    # issue 10: input that was silently ignored, or reached the planner
    "misspelled_robot_table": (_edit('preset = "paper"', 'preset = "paper"\n[robot.limit]\nq_max_deg = 20'), "robot.limit",
                               "unknown key; did you mean 'limits'?"),
    "misspelled_required_key": (_edit("joint = 2", "jiont = 2"), "failure.jiont", "did you mean 'joint'? (joint is required)"),
    "misspelled_required_unit": (_edit("q_deg = [0, 60, 30, 10, -80, 30]", "q_dge = [0, 60, 30, 10, -80, 30]"), "start.q_dge",
                                 "expected q_deg or q_rad"),
    "shape_far_away": (GOOD + '[[geometry.gripper]]\nkind = "sphere"\nradius_mm = 5\n[[geometry.target]]\nkind = "sphere"\n'
                       'radius_mm = 5\nposition_mm = [0, -9.2e18, 0]\n', "geometry.target[0].position_mm", "within 10000 m"),
    "max_step_tiny": (GOOD + "\n[planner]\nmax_step_mm = 0.001\n", "planner.max_step_mm", "more than 100,000 waypoints"),
    "seizure_time_beyond_the_motion": (_edit("angle_deg = 60", 'mode = "at_time"\ntime_s = 1000\n[failure.nominal]\nq_deg = [5, 60, 65, 10, -120, 90]'),
                                       "failure.time_s", "outside the nominal motion"),
    "unknown_path_strategy": (GOOD + '\n[planner]\npaths = ["lien"]\n', "planner.paths", "did you mean 'line'?"),
    "attitude_tolerance_zero": (GOOD + "\n[planner]\nmax_attitude_deviation_deg = 0\n", "planner.max_attitude_deviation_deg", "positive"),
    "preset_with_a_name": (_edit('preset = "paper"', 'preset = "paper"\nname = "mine"'), "robot.name", "its own name"),
    # issue 10, review: settings that would have no effect, and keys that could not be named
    "clearance_without_geometry": (_edit("gamma_deg = [-10, 10]", "gamma_deg = [-10, 10]\nmin_clearance_mm = 5"),
                                   "envelope.min_clearance_mm", "no [geometry]"),
    "clearance_weight_without_geometry": (GOOD + "\n[planner.weights]\nclearance = 1.0\n", "planner.weights.clearance",
                                          "no [geometry]"),
    "optimization_weights_in_continuation": (GOOD + "\n[planner.optimization]\nsmooth = 2.0\n", "planner.optimization",
                                             "need mode 'optimization'"),
    "line_tilt_in_continuation": (GOOD + "\n[planner]\nline_tilt_deg = 5\n", "planner.line_tilt_deg", "needs mode = 'optimization'"),
    "empty_key": (GOOD.replace('name = "t"', '"" = 1\nname = "t"'), '"": unknown key', "expected one of"),
    "euler_beyond_a_turn": (GOOD.replace("[goal]\nq_deg = [5, 60, 65, 10, -120, 90]",
                                         "[goal]\nposition_mm = [0, 0, 1000]\neuler_zyx_deg = [1e20, 0, 0]"),
                            "goal.euler_zyx_deg", "within one turn"),
    "name_too_long": (GOOD.replace('name = "t"', 'name = "' + "n" * 5000 + '"'), "name", "at most 200"),
    "name_with_a_newline": (GOOD.replace('name = "t"', 'name = "a\\nb"'), "name", "control character"),
    "date_for_a_number": (_edit("angle_deg = 60", "angle_deg = 1979-05-27"), "failure.angle_deg", "a date 1979-05-27"),
    "start_faster_than_its_limit": (_edit("q_deg = [0, 60, 30, 10, -80, 30]", "q_deg = [0, 60, 30, 10, -80, 30]\n"
                                          "qd_deg_s = [0, 0, 1000, 0, 0, 0]"), "start.qd_deg_s", "beyond its speed limit"),
    # the arm's own bodies and the path strategies
    "robot_geometry_unknown_key": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = 50\nradius_mm = 3'),
                                   "robot.geometry.radius_mm", "unknown"),
    "robot_geometry_no_radii": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nallowed = []'),
                                "robot.geometry.link_radius_mm", "six link radii"),
    "robot_geometry_negative_radius": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = [0, -5, 0, 5, 0, 5]'),
                                       "robot.geometry.link_radius_mm", ""),
    "robot_geometry_huge_radius": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = 20000'),
                                   "robot.geometry.link_radius_mm", "up to 10 m"),
    "robot_geometry_zero_radii": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = 0'),
                                  "robot.geometry.link_radius_mm", "every radius is 0"),
    "robot_geometry_urdf_on_dh": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nsource = "urdf"'),
                                  "robot.geometry.source", "needs an arm read from robot.urdf"),
    "robot_geometry_bad_pair": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = 50\nallowed = [["link2"]]'),
                                "robot.geometry.allowed", "pairs"),
    "robot_geometry_unknown_body": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = 50\n'
                                          'allowed = [["link2", "link9"]]'), "robot.geometry.allowed[0]", "no body or shape named 'link9'"),
    "robot_geometry_self_pair": (_edit('preset = "paper"', 'preset = "paper"\n[robot.geometry]\nlink_radius_mm = 50\n'
                                       'allowed = [["link4", "link6"], ["link2", "link2"]]'), "robot.geometry.allowed[1]",
                                 "'link2' paired with itself"),
    "unknown_strategy": (GOOD + '\n[planner]\npaths = ["line", "fre"]\n', "planner.paths", "did you mean 'free'"),
    "approach_too_long": (GOOD + '\n[planner]\napproach_m = 50\n', "planner.approach_m", "expected 0 to 10 m"),
    "free_resolution_tiny": (GOOD + '\n[planner]\nfree_resolution_deg = 1e-12\n', "planner.free_resolution_deg", "expected 0.0001 to 0.1"),
    "free_checks_not_integer": (GOOD + '\n[planner]\nfree_checks = 1.5\n', "planner.free_checks", "integer"),
    "nominal_clearance_unknown": (GOOD + '\n[planner]\nnominal_clearance = "error"\n', "planner.nominal_clearance", "'reject'"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_file_exits_2_naming_file_and_key(name, tmp_path, capsys):
    text, key, words = CASES[name]
    f = tmp_path / f"{name}.toml"
    f.write_text(text)
    rc = main(["plan", str(f), "-o", str(tmp_path / "out"), "--no-plots"])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.startswith(f"ftplan: error: {f}: "), err
    if key:
        assert f": {key}" in err, err
    assert words in err, err
    assert "Traceback" not in err and err.count("\n") == 1


@pytest.mark.parametrize("content", [b"solid nothing\nendsolid\n", b"\x00\x01not a mesh at all" * 10, b""])
def test_a_file_that_is_not_a_mesh_is_caught_by_check(tmp_path, capsys, content):
    (tmp_path / "part.stl").write_bytes(content)
    f = tmp_path / "p.toml"
    f.write_text(GOOD + GEOM.replace("nowhere/part.stl", "part.stl"))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "geometry.target[0].file" in err and "mesh" in err and err.count("\n") == 1


def _mesh_problem(tmp_path, data: bytes, scale: str = "") -> Path:
    (tmp_path / "part.stl").write_bytes(data)
    f = tmp_path / "p.toml"
    f.write_text(GOOD + GEOM.replace("nowhere/part.stl", "part.stl") + scale)
    return f


CLAMP = (Path(__file__).resolve().parents[1] / "problems" / "meshes" / "clamp.stl").read_bytes()


@pytest.mark.parametrize("what, data, scale, key, words", [
    ("flat two-triangle mesh", None, "", "geometry.target[0].file", "flat"),
    ("truncated binary STL", CLAMP[: len(CLAMP) // 2 + 7], "", "geometry.target[0].file", "truncated"),
    ("scale 1e300", CLAMP, "scale = 1e300\n", "geometry.target[0].scale", "between 1e-9 and 1e6"),
    ("scale 1e-300", CLAMP, "scale = 1e-300\n", "geometry.target[0].scale", "between 1e-9 and 1e6"),
    ("scale 1e6 (a 24 km part)", CLAMP, "scale = 1e6\n", "geometry.target[0].scale", "would span"),
])
def test_unusable_meshes_are_named_by_check(tmp_path, capsys, what, data, scale, key, words):
    """Issue 10, items 7, 12, 13: a mesh error names the key (no missing optional dependency, no
    overflow), and `check` catches it."""
    if data is None:
        import trimesh

        buf = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]]).export(file_type="stl")
        data = buf if isinstance(buf, bytes) else buf.encode()
    f = _mesh_problem(tmp_path, data, scale)
    assert main(["check", str(f)]) == 2, what
    err = capsys.readouterr().err
    assert f": {key}" in err and words in err and err.count("\n") == 1, err
    assert "No module named" not in err


def test_a_long_value_is_echoed_cut(tmp_path, capsys):
    """Issue 10, item 9: a long value is cut in the message, saying how long it was; a string
    beyond any key's use is refused by its length alone."""
    f = tmp_path / "long.toml"
    f.write_text(_edit("angle_deg = 60", f'angle_deg = 60\nmode = "{"y" * 4000}"'))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "failure.mode" in err and "(4002 characters)" in err and len(err) < 600
    f.write_text(_edit("angle_deg = 60", f'angle_deg = 60\nmode = "{"y" * 100_000}"'))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "failure.mode: a string of 100,000 characters (expected at most 4,096)" in err and len(err) < 600


@pytest.mark.parametrize("text", [
    "a" + ".a" * 6000 + " = 1\n",                       # a 6,000-level dotted key
    "[" + ".".join(["t"] * 5000) + "]\nx = 1\n",        # a 5,000-level table header
    "x = " + "[" * 50_000 + "]" * 50_000 + "\n",         # 50,000 nested arrays
    "x = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n",   # 5,000 nested inline tables
])
def test_deeply_nested_toml_is_refused_before_parsing(tmp_path, capsys, text):
    """Issue 10, item 8: such files took tomllib seconds to minutes; now one quick line."""
    import time

    f = tmp_path / "deep.toml"
    f.write_text(text)
    t0 = time.perf_counter()
    assert main(["check", str(f)]) == 2
    assert time.perf_counter() - t0 < 30  # a bound on a hang, not a speed figure
    err = capsys.readouterr().err
    assert "nested" in err and err.count("\n") == 1


def test_a_huge_file_is_refused_before_parsing(tmp_path, capsys):
    f = tmp_path / "big.toml"
    f.write_text(GOOD + "# " + "x" * (2 << 20) + "\n")
    assert main(["check", str(f)]) == 2
    assert "too large for a problem file" in capsys.readouterr().err


def test_a_byte_order_mark_is_not_a_syntax_error(tmp_path, capsys):
    f = tmp_path / "bom.toml"
    f.write_bytes("\ufeff".encode() + GOOD.encode())
    assert main(["check", str(f)]) == 0


def test_check_accepts_every_good_file_and_rejects_a_bad_one(tmp_path, capsys):
    f = tmp_path / "good.toml"
    f.write_text(GOOD)
    assert main(["check", str(f)]) == 0
    assert "ok" in capsys.readouterr().out
    assert main(["check", str(tmp_path / "absent.toml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_a_real_process_prints_no_traceback(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(CASES["unknown_key"][0])
    p = subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(f), "--no-plots", "-o", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr and "failure.jiont" in p.stderr
    p = subprocess.run([sys.executable, "-m", "planner.cli", "--debug", "check", str(f)], capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and "Traceback" in p.stderr  # --debug shows it


def test_errors_carry_source_and_key():
    with pytest.raises(ProblemError) as e:
        problem_from_dict({"robot": {"preset": "paper"}, "failure": {"joint": 9}}, source="mine")
    assert e.value.source == "mine" and e.value.key == "failure.joint"


# --- random TOML: the loader raises nothing but the library's error -------------------------------
_scalars = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                     st.text(max_size=8), st.just("paper"), st.just("x"))
_values = st.recursive(_scalars, lambda c: st.one_of(st.lists(c, max_size=7), st.dictionaries(st.sampled_from(
    ["preset", "joint", "angle_deg", "q_deg", "q_rad", "gamma_deg", "mode", "axis", "position_mm", "rotation", "kind",
     "size_mm", "radius_mm", "waypoints", "period_s", "x"]), c, max_size=4)), max_leaves=12)
_sections = ["robot", "failure", "start", "goal", "envelope", "planner", "geometry", "name", "junk"]


def _mutate(base: dict, data) -> dict:
    d = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for _ in range(data.draw(st.integers(1, 4))):
        sec = data.draw(st.sampled_from(_sections))
        if data.draw(st.booleans()) and isinstance(d.get(sec), dict):
            key = data.draw(st.sampled_from(sorted(d[sec]) + ["extra", "q_deg", "angle_deg", "joint"]))
            d[sec][key] = data.draw(_values)
        else:
            d[sec] = data.draw(_values)
    return d


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_random_problem_dicts_raise_only_library_errors(data):
    import tomllib

    base = tomllib.loads(GOOD)
    d = _mutate(base, data)
    try:
        problem_from_dict(d)
    except FtplanError:
        pass


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.sampled_from(list('[]=."\'\n abc123_-,{}#')), max_size=80))
def test_random_text_raises_only_library_errors(tmp_path_factory, text):
    f = Path(tmp_path_factory.mktemp("fuzz")) / "p.toml"
    f.write_text(text)
    try:
        load_problem(f)
    except FtplanError:
        pass


@pytest.mark.parametrize("q, words", [([float("nan")] * 6, "non-finite"), ([0, 1, 2], "shape"), ("x", "numbers")])
def test_a_problem_built_in_code_is_validated_too(q, words):
    import numpy as np

    from planner import Failure, Goal, Problem
    from robot import Arm

    with pytest.raises(ProblemError, match=words) as e:
        Problem(Arm.paper(), Failure(2), q, Goal(np.eye(4)))
    assert "start_q" in str(e.value)


@pytest.mark.parametrize("kind", ["fifo", "device", "directory", "exclude_twice"])
def test_a_mesh_that_is_not_a_regular_file_is_named(tmp_path, capsys, kind):
    import os

    f = tmp_path / "p.toml"
    text = GOOD + GEOM.replace("nowhere/part.stl", "part.stl")
    if kind == "fifo":
        os.mkfifo(tmp_path / "part.stl")
        key, words = "geometry.target[0].file", "not a regular file"
    elif kind == "device":
        os.symlink("/dev/zero", tmp_path / "part.stl")
        key, words = "geometry.target[0].file", "not a regular file"
    elif kind == "directory":
        (tmp_path / "part.stl").mkdir()
        key, words = "geometry.target[0].file", "is a directory"
    else:
        text = GOOD + GEOM.replace('kind = "mesh"\nname = "part"\nfile = "nowhere/part.stl"', 'kind = "sphere"\nname = "part"\n'
                                   'radius_mm = 5\nposition_mm = [0, 0, 900]') + '[geometry]\nexclude = ["part", "part"]\n'
        key, words = "geometry.exclude", "named twice"
    f.write_text(text)
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert f": {key}" in err and words in err and err.count("\n") == 1, err


def test_a_urdf_joint_without_a_velocity_limit_asks_for_v_max(tmp_path, capsys):
    """A URDF velocity of 0 or none is refused naming robot.limits.v_max_deg_s (no silent default);
    the file with v_max_deg_s given loads."""
    f = ur5_problem_copy(tmp_path)
    without_velocities(tmp_path / UR5_URDF_REL)
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ftplan: error: {f}: robot.limits.v_max_deg_s: ") and err.count("\n") == 1, err
    assert "joints 'shoulder_lift_joint', 'wrist_3_joint': no velocity limit" in err and "[robot.limits] v_max_deg_s" in err
    f.write_text(f.read_text().replace("[robot.limits]\n", "[robot.limits]\nv_max_deg_s = 90\n"))
    assert main(["check", str(f)]) == 0
    assert load_problem(f).arm.v_max.tolist() == pytest.approx([math.pi / 2] * 6)


def _special(tmp_path: Path, kind: str, name: str) -> Path:
    """A path named ``name`` in tmp_path that is a FIFO, a directory or (a link to) /dev/null."""
    import os

    p = tmp_path / name
    if kind == "fifo":
        os.mkfifo(p)
    elif kind == "directory":
        p.mkdir()
    else:
        if not Path("/dev/null").exists():
            pytest.skip("no /dev/null on this system")
        os.symlink("/dev/null", p)
    return p


_KINDS = {"fifo": "a named pipe (FIFO)", "directory": "a directory", "device": "a character device"}


def _load_in_a_process(f: Path) -> str:
    """load_problem(f) in a child process with a timeout (a FIFO opened for reading would block
    this one forever): the ProblemError's message, or what went wrong instead."""
    code = ("import sys\nfrom planner import ProblemError, load_problem\ntry:\n    load_problem(sys.argv[1])\n"
            "except ProblemError as exc:\n    print(exc)\nelse:\n    print('loaded')\n")
    p = subprocess.run([sys.executable, "-c", code, str(f)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and not p.stderr, p.stdout + p.stderr
    return p.stdout.strip()


@pytest.mark.parametrize("kind", sorted(_KINDS))
def test_a_problem_file_that_is_not_a_regular_file_is_refused_at_once(tmp_path, kind):
    """Issue 18, item 9: a FIFO (which blocked the reader forever), a directory or a device given
    as the problem file: one message naming the path and what was expected."""
    f = _special(tmp_path, kind, "p.toml")
    assert _load_in_a_process(f) == f"{f}: is {_KINDS[kind]}, not a regular file (expected a TOML problem file)"


@pytest.mark.parametrize("kind", sorted(_KINDS))
def test_a_urdf_that_is_not_a_regular_file_is_refused_unopened(tmp_path, kind):
    """Issue 18, item 9: robot.urdf naming a FIFO, a directory or a device is named as such (it
    was 'no such URDF file'), and never opened."""
    u = _special(tmp_path, kind, "arm.urdf")
    f = tmp_path / "p.toml"
    f.write_text(_edit('preset = "paper"', 'urdf = "arm.urdf"\n[robot.limits]\na_max_deg_s2 = 60\nj_max_deg_s3 = 300'))
    msg = _load_in_a_process(f)
    assert msg.startswith(f"{f}: robot.urdf: {u.resolve()}: ") and f"is {_KINDS[kind]}, not a regular file" in msg, msg
    assert msg.endswith("(expected a URDF file)"), msg
