"""Mission files (docs/mission-format.md): the demo, one-line errors naming the file and the key,
unknown keys at every table, the lock-angle grid rule, and a cell's problem equal to the problem
file it stands for."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import planner
from planner import ProblemError, load_mission, problem_from_dict
from planner.problem import FailureGrid, Mission, MissionTask, mission_from_dict
from planner.problem.mission_spec import GRID_TOL, grid
from robot import Arm
from robot.core.errors import InputError

from .conftest import ROOT

DEMO = ROOT / "problems" / "mission_demo.toml"
DEG = math.pi / 180.0  # the problem files' factor

# Every table of a mission once; "#@path" marks where a key of table `path` may be added.
BASE = """name = "m"
#@top
[robot]
preset = "paper"
#@robot
[robot.limits]
v_max_deg_s = 30
#@robot.limits
[envelope]
axis = "x"
#@envelope
[planner]
waypoints = 50
#@planner
[planner.weights]
gamma = 1.0
#@planner.weights
[failures]
joints = [2, 5]
step_deg = 30
#@failures
[atlas]
level = "grasp"
#@atlas
[[tasks]]
name = "rod"
#@tasks[0]
[tasks.goal]
position_mm = [1020, 0, -200]
rotation = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]
#@tasks[0].goal
[tasks.start]
q_deg = [0, 30, 60, 0, -60, 0]
#@tasks[0].start
[tasks.envelope]
gamma_deg = [-30, 30]
#@tasks[0].envelope
[tasks.planner]
period_ms = 4
#@tasks[0].planner
[tasks.geometry]
exclude = ["rod"]
#@tasks[0].geometry
[[tasks.geometry.gripper]]
kind = "box"
name = "finger"
size_mm = [10, 150, 10]
position_mm = [0, 85, 0]
#@tasks[0].geometry.gripper[0]
[[tasks.geometry.target]]
kind = "cylinder"
name = "rod"
frame = "goal"
radius_mm = 10
length_mm = 300
euler_zyx_deg = [0, 90, 0]
#@tasks[0].geometry.target[0]
[[tasks.geometry.target]]
kind = "box"
name = "client"
size_mm = [700, 1000, 700]
position_mm = [1450, 0, -200]
[[tasks]]
name = "park"
description = "fold the arm"
#@tasks[1]
[tasks.goal]
q_deg = [0, 10, 160, 0, 10, 0]
#@tasks[1].goal
"""
TABLES = re.findall(r"^#@(\S+)$", BASE, flags=re.M)


def _text(marker: str = "", add: str = "", replace: tuple[str, str] | None = None) -> str:
    text = BASE
    if replace is not None:
        assert replace[0] in text, replace
        text = text.replace(replace[0], replace[1], 1)
    if marker:
        text = text.replace(f"#@{marker}\n", add.strip() + "\n", 1)
    return text


def _load(tmp_path: Path, text: str, name: str = "mission.toml") -> Mission:
    f = tmp_path / name
    f.write_text(text)
    return load_mission(f)


def _error(tmp_path: Path, text: str) -> str:
    with pytest.raises(ProblemError) as info:
        _load(tmp_path, text)
    msg = str(info.value)
    assert "\n" not in msg and "Traceback" not in msg
    return msg


# ------------------------------------------------------------------------------------ the demo
def test_the_demo_mission_loads_a_dozen_tasks_with_starts_and_some_geometry():
    m = load_mission(DEMO)
    assert m.name == "mission_demo" and m.level == "feasibility" and m.source == str(DEMO)
    assert len(m.tasks) == 12 and len({t.name for t in m.tasks}) == 12
    assert all(t.has_start and t.start_q is not None for t in m.tasks)
    assert all(len(t.description) > 20 for t in m.tasks)
    assert sum(t.geometry is not None for t in m.tasks) >= 3
    assert m.failures.joints == (1, 2, 3, 4, 5, 6)
    for j in m.failures.joints:  # ±180° limits at 5°: one turn, half-open, 72 angles
        a = m.failures.angles[j]
        assert len(a) == 72 and a[0] == -math.pi and a[-1] == 175 * DEG
    assert m.cells == 12 * 6 * 72
    assert all(t.problem.arm is m.arm for t in m.tasks)


def test_every_demo_goal_is_reachable_by_the_healthy_arm():
    m = load_mission(DEMO)
    arm = Arm.paper()
    for t in m.tasks:
        sols = arm.ik(t.T)
        assert len(sols.q), t.name
        for q in sols.q:
            assert np.abs(arm.fk(q) - t.T).max() < 1e-9, t.name


def test_the_demo_is_a_valid_mission_at_every_level():
    import tomllib

    data = tomllib.loads(DEMO.read_text())
    for level in ("feasibility", "grasp", "plan"):
        data["atlas"]["level"] = level
        assert mission_from_dict(data, source=str(DEMO), base_dir=DEMO.parent).level == level


def test_the_names_are_exported():
    assert planner.load_mission is load_mission and planner.Mission is Mission
    assert {"load_mission", "Mission"} <= set(planner.__all__)
    import planner.problem as pp

    assert {"load_mission", "mission_from_dict", "Mission", "MissionTask", "FailureGrid"} <= set(pp.__all__)


# ------------------------------------------------------------------------------------ errors
TASK0 = "[[tasks]]\nname = \"rod\"\n"
CASES = {
    "missing_robot": (_text(replace=('[robot]\npreset = "paper"\n#@robot\n[robot.limits]\nv_max_deg_s = 30\n', "")), "robot",
                      "missing"),
    "robot_without_its_arm": (_text(replace=('preset = "paper"\n', "")), "robot.preset", "give robot.preset"),
    "unknown_preset": (_text(replace=('preset = "paper"', 'preset = "papr"')), "robot.preset", "did you mean 'paper'"),
    "robot_limits_crossed": (_text("robot.limits", "q_min_deg = 10\nq_max_deg = -10"), "robot.limits.q_max_deg", "q_min < q_max"),
    "no_tasks": (BASE.split("[[tasks]]")[0], "tasks", "at least one [[tasks]]"),
    "tasks_not_tables": (BASE.split("[[tasks]]")[0].replace('name = "m"', 'name = "m"\ntasks = 3'), "tasks", "array of tables"),
    "failure_table_at_the_top": (_text("top", "failure = 1"), "failure", "did you mean 'failures'"),
    "top_name_newline": (_text(replace=('name = "m"', 'name = "a\\nb"')), "name", "control character"),
    "toml_syntax": (_text(replace=("step_deg = 30", "step_deg = = 30")), "", "TOML syntax error"),
    # [[tasks]]
    "task_without_name": (_text(replace=(TASK0, "[[tasks]]\n")), "tasks[0].name", "missing"),
    "task_name_typo": (_text(replace=(TASK0, "[[tasks]]\nnmae = \"rod\"\n")), "tasks[0].nmae", "did you mean 'name'"),
    "task_names_repeated": (_text(replace=('name = "park"', 'name = "rod"')), "tasks[1].name", "unique"),
    "task_name_newline": (_text(replace=('name = "rod"', 'name = "r\\nod"')), "tasks[0].name", "printable"),
    "task_name_empty": (_text(replace=('name = "rod"', 'name = ""')), "tasks[0].name", "not empty"),
    "task_name_too_long": (_text(replace=('name = "rod"', f'name = "{"r" * 101}"')), "tasks[0].name", "at most 100"),
    "task_name_not_a_string": (_text(replace=('name = "park"', "name = 7")), "tasks[1].name", "expected a string"),
    "task_without_goal": (_text(replace=("[tasks.goal]\nq_deg = [0, 10, 160, 0, 10, 0]\n", "")), "tasks[1].goal", "missing"),
    "task_failure_table": (_text("tasks[1]", "[tasks.failure]\njoint = 2"), "tasks[1].failure", "unknown key"),
    "goal_five_angles": (_text(replace=("q_deg = [0, 10, 160, 0, 10, 0]", "q_deg = [0, 10, 160, 0, 10]")), "tasks[1].goal.q_deg",
                         "expected 6 numbers, got 5"),
    "goal_outside_limits": (_text("robot.limits", "q_max_deg = 150"), "tasks[1].goal.q_deg", "outside its limits"),
    "goal_pose_without_rotation": (_text(replace=("rotation = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]\n", "")), "tasks[0].goal.rotation",
                                   "missing"),
    "goal_not_a_table": (_text(replace=("[tasks.goal]\nq_deg = [0, 10, 160, 0, 10, 0]\n", "goal = 3\n")), "tasks[1].goal",
                         "expected a table"),
    "goal_both_ways": (_text("tasks[1].goal", "position_mm = [1, 2, 3]"), "tasks[1].goal.position_mm", "not both"),
    "start_wrong_type": (_text(replace=("q_deg = [0, 30, 60, 0, -60, 0]", 'q_deg = "ready"')), "tasks[0].start.q_deg", "expected a list"),
    "start_no_unit": (_text(replace=("q_deg = [0, 30, 60, 0, -60, 0]", "q = [0, 30, 60, 0, -60, 0]")), "tasks[0].start.q",
                      "needs its unit"),
    "start_with_velocity": (_text("tasks[0].start", "qd_deg_s = [0, 0, 0, 0, 0, 0]"), "tasks[0].start.qd_deg_s", "at rest"),
    "start_outside_limits": (_text("robot.limits", "q_min_deg = [-180, 31, -180, -180, -180, -180]"), "tasks[0].start.q_deg",
                             "joint 2 at 30° is outside its limits"),
    "task_gamma_reversed": (_text(replace=("gamma_deg = [-30, 30]", "gamma_deg = [30, -30]")), "tasks[0].envelope.gamma_deg",
                            "low <= high"),
    "task_envelope_unit": (_text(replace=("gamma_deg = [-30, 30]", "gamma_mm = [-30, 30]")), "tasks[0].envelope.gamma_mm",
                           "gamma_deg or gamma_rad"),
    "task_planner_mode": (_text("tasks[0].planner", 'mode = "optimisation"'), "tasks[0].planner.mode", "did you mean 'optimization'"),
    "task_clearance_weight_without_geometry": (_text("tasks[1]", "[tasks.planner.weights]\nclearance = 1.0"),
                                               "tasks[1].planner.weights.clearance", "no [geometry]"),
    "geometry_without_target": (_text(replace=("[[tasks.geometry.target]]\nkind = \"box\"", "[[tasks.geometry.obstacles]]\nkind = \"box\""))
                                .replace('[[tasks.geometry.target]]\nkind = "cylinder"', '[[tasks.geometry.obstacles]]\nkind = "cylinder"'),
                                "tasks[0].geometry.target", "at least one"),
    "geometry_radius_negative": (_text(replace=("radius_mm = 10", "radius_mm = -10")), "tasks[0].geometry.target[0].radius_mm",
                                 "positive"),
    "geometry_exclude_unknown": (_text(replace=('exclude = ["rod"]', 'exclude = ["rd"]')), "tasks[0].geometry.exclude",
                                 "did you mean 'rod'"),
    # mission-wide defaults
    "envelope_axis": (_text(replace=('axis = "x"', 'axis = "w"')), "envelope.axis", "expected one of"),
    "envelope_not_a_table": (_text(replace=('[envelope]\naxis = "x"\n', "")).replace('name = "m"', 'name = "m"\nenvelope = 2'),
                             "envelope", "expected a table"),
    "envelope_clearance_for_a_task_without_geometry": (_text("envelope", "min_clearance_mm = 5"), "envelope.min_clearance_mm",
                                                       "tasks[1], 'park', which takes it from the mission's [envelope]"),
    "planner_waypoints": (_text(replace=("waypoints = 50", "waypoints = 0")), "planner.waypoints", "out of range"),
    "planner_weight_huge": (_text(replace=("gamma = 1.0", "gamma = 1e308")), "planner.weights.gamma", "too large"),
    # [failures]
    "joints_seven": (_text(replace=("joints = [2, 5]", "joints = [2, 7]")), "failures.joints", "1..6"),
    "joints_empty": (_text(replace=("joints = [2, 5]", "joints = []")), "failures.joints", "1..6"),
    "joints_twice": (_text(replace=("joints = [2, 5]", "joints = [2, 2]")), "failures.joints", "twice"),
    "joints_not_a_list": (_text(replace=("joints = [2, 5]", "joints = 2")), "failures.joints", "a list"),
    "joints_boolean": (_text(replace=("joints = [2, 5]", "joints = [true]")), "failures.joints", "1..6"),
    "step_zero": (_text(replace=("step_deg = 30", "step_deg = 0")), "failures.step_deg", "positive"),
    "step_no_unit": (_text(replace=("step_deg = 30", "step = 30")), "failures.step", "needs its unit"),
    "step_wrong_unit": (_text(replace=("step_deg = 30", "step_mm = 30")), "failures.step_mm", "step_deg or step_rad"),
    "step_two_units": (_text("failures", "step_rad = 0.1"), "failures.step_rad", "one unit"),
    "step_nan": (_text(replace=("step_deg = 30", "step_deg = nan")), "failures.step_deg", "finite"),
    "step_tiny": (_text(replace=("step_deg = 30", "step_deg = 1e-6")), "failures.step_deg", "at most 1,000,000"),
    "angle_min_above_max": (_text("failures", "angle_min_deg = 10\nangle_max_deg = -10"), "failures.angle_max_deg",
                            "angle_min <= angle_max"),
    "angle_range_beyond_a_joint": (_text("failures", "angle_min_deg = 100\nangle_max_deg = 120").replace(
        "v_max_deg_s = 30", "v_max_deg_s = 30\nq_max_deg = [180, 90, 180, 180, 180, 180]"), "failures.angle_min_deg",
        "joint 2's limits [-180°, 90°] hold no angle of [100°, 120°]"),
    "angle_not_a_number": (_text("failures", 'angle_max_rad = "pi"'), "failures.angle_max_rad", "expected a number"),
    # [atlas]
    "level_unknown": (_text(replace=('level = "grasp"', 'level = "plann"')), "atlas.level", "did you mean 'plan'"),
    "level_not_a_string": (_text(replace=('level = "grasp"', "level = 3")), "atlas.level", "expected a string"),
    "plan_without_a_start": (_text(replace=('level = "grasp"', 'level = "plan"')), "tasks[1].start",
                             "task 'park' has no start, and level \"plan\""),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_bad_value_is_one_line_naming_the_file_and_the_key(name, tmp_path):
    text, key, words = CASES[name]
    msg = _error(tmp_path, text)
    f = tmp_path / "mission.toml"
    assert msg.startswith(f"{f}: {key}" + (":" if key else "")), msg
    assert words in msg, msg


@pytest.mark.parametrize("table", TABLES)
def test_every_table_rejects_an_unknown_key(table, tmp_path):
    msg = _error(tmp_path, _text(table, "bogus_key = 1"))
    key = "bogus_key" if table == "top" else f"{table}.bogus_key"
    assert msg.startswith(f"{tmp_path / 'mission.toml'}: {key}: unknown key"), msg


def test_the_base_mission_is_valid(tmp_path):
    m = _load(tmp_path, BASE)
    assert [t.name for t in m.tasks] == ["rod", "park"] and m.level == "grasp"
    rod, park = m.tasks
    assert rod.envelope.axis == "x" and rod.envelope.gamma_range == (-30 * DEG, 30 * DEG)
    assert park.envelope.gamma_range == (-math.pi, math.pi) and park.description == "fold the arm"
    assert rod.planner.waypoints == 50 and rod.planner.period == 0.004 and rod.planner.weights.gamma == 1.0
    assert park.planner.waypoints == 50 and "period_ms" not in park.problem.data["planner"]
    assert not park.has_start and park.start_q is None
    assert np.array_equal(park.problem.start_q, np.zeros(6))  # the grasp stage's default reference
    assert park.goal_q is not None and np.abs(park.T - m.arm.fk(park.goal_q)).max() == 0.0


def test_a_tasks_key_replaces_the_mission_default_of_the_same_quantity_in_any_unit(tmp_path):
    text = _text(replace=("gamma_deg = [-30, 30]", "gamma_rad = [-0.5, 0.25]")).replace('axis = "x"', 'axis = "x"\ngamma_deg = [-60, 60]')
    rod, park = _load(tmp_path, text).tasks
    assert rod.envelope.gamma_range == (-0.5, 0.25) and park.envelope.gamma_range == (-60 * DEG, 60 * DEG)


def test_a_mission_in_code_names_the_task_without_a_start_for_level_plan(tmp_path):
    m = _load(tmp_path, BASE)
    Mission(m.arm, m.tasks, m.failures, "grasp")
    with pytest.raises(ProblemError, match=r"tasks\[1\]\.start: missing: task 'park'"):
        Mission(m.arm, m.tasks, m.failures, "plan")
    with pytest.raises(ProblemError, match="unique"):
        Mission(m.arm, (m.tasks[0], m.tasks[0]), m.failures)
    with pytest.raises(ProblemError, match="atlas.level"):
        Mission(m.arm, m.tasks, m.failures, "everything")
    with pytest.raises(ProblemError, match="printable"):
        MissionTask("a\tb", m.tasks[0].problem)


# ------------------------------------------------------------------------------------ the grid
def test_the_grid_includes_its_upper_end_within_1e_9_of_a_step():
    assert np.allclose(grid(0.0, 1.0, 0.25), [0, 0.25, 0.5, 0.75, 1.0], atol=0, rtol=0)
    g = grid(0.0, 1.0 + 0.5 * GRID_TOL, 0.25)
    assert len(g) == 5 and g[-1] == 1.0
    g = grid(0.0, 1.0 - 0.5 * GRID_TOL, 0.25)  # the last step lands just beyond the end: clipped to it
    assert len(g) == 5 and g[-1] == 1.0 - 0.5 * GRID_TOL
    assert len(grid(0.0, 1.0 - 2 * GRID_TOL, 0.25)) == 4
    g = grid(10 * DEG, 47 * DEG, 10 * DEG)  # a step that does not divide the range: the end is left out
    assert len(g) == 4 and g[-1] == 40 * DEG
    assert list(grid(0.3, 0.3, 0.1)) == [0.3]  # one angle
    assert list(grid(0.3, 0.35, 1.0)) == [0.3]


def test_grid_angles_are_exactly_what_a_problem_files_degrees_read():
    g = grid(-math.pi, math.pi, 5 * DEG)
    assert len(g) == 72 and g[0] == -math.pi and g[-1] == 175 * DEG
    for k, deg in enumerate(range(-180, 180, 5)):
        assert g[k] == deg * DEG


def test_a_full_turn_or_more_is_one_turn_half_open():
    assert len(grid(-math.pi, math.pi, 5 * DEG)) == 72  # -180° and +180° are one lock
    g = grid(-270 * DEG, 270 * DEG, 5 * DEG)  # holds [-180°, 180°): that turn
    assert len(g) == 72 and g[0] == -math.pi and g[-1] == 175 * DEG
    g = grid(0.0, 540 * DEG, 90 * DEG)  # does not: the turn from its low end
    assert list(g) == [0.0, 90 * DEG, 180 * DEG, 270 * DEG]
    g = grid(-90 * DEG, 270 * DEG, 90 * DEG)  # exactly a turn, not around 0
    assert list(g) == [-90 * DEG, 0.0, 90 * DEG, 180 * DEG]
    assert len(grid(-179 * DEG, 179 * DEG, 1 * DEG)) == 359  # short of a turn: both ends


def test_the_grid_is_clipped_to_each_joints_limits_and_a_joint_outside_is_named(tmp_path):
    arm = Arm.paper(q_min=np.radians([-180, -90, -180, -180, -180, -180]), q_max=np.radians([180, 90, 180, 180, 180, 180]))
    fg = FailureGrid.regular(arm, (1, 2), step=10 * DEG, angle_min=-120 * DEG, angle_max=200 * DEG)
    assert fg.angles[1][0] == -120 * DEG and fg.angles[1][-1] == 180 * DEG and len(fg.angles[1]) == 31
    assert fg.angles[2][0] == -90 * DEG and fg.angles[2][-1] == 90 * DEG and len(fg.angles[2]) == 19
    assert fg.count == 50 and list(fg)[:2] == [(1, -120 * DEG), (1, -110 * DEG)]
    fg = FailureGrid.regular(arm, (2,), step=30 * DEG)  # the default: the joint's own limits
    assert list(fg.angles[2]) == [d * DEG for d in (-90, -60, -30, 0, 30, 60, 90)]
    with pytest.raises(planner.problem.FieldError, match="joint 2's limits"):
        FailureGrid.regular(arm, (1, 2), angle_min=-170 * DEG, angle_max=-100 * DEG)
    text = _text("failures", "angle_min_deg = -45\nangle_max_rad = 1.0")
    a = _load(tmp_path, text).failures.angles
    assert a[2][0] == -45 * DEG and a[2][-1] == 45 * DEG and len(a[2]) == 4 and a[2].flags.writeable is False


def test_failures_default_to_every_joint_over_its_limits_at_5_degrees(tmp_path):
    text = _text(replace=("[failures]\njoints = [2, 5]\nstep_deg = 30\n", ""))
    fg = _load(tmp_path, text).failures
    assert fg.joints == (1, 2, 3, 4, 5, 6) and all(len(fg.angles[j]) == 72 for j in fg.joints)


# ------------------------------------------------------------------------------------ a cell's problem
HAND_WRITTEN = """
name = "rod, joint 5 at 30°, by hand"
[robot]
preset = "paper"
[robot.limits]
v_max_deg_s = 30
[failure]
joint = 5
mode = "locked"
angle_deg = 30
[start]
q_deg = [0, 30, 60, 0, 30, 0]
[goal]
position_mm = [1020, 0, -200]
rotation = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]
[envelope]
axis = "x"
gamma_deg = [-30, 30]
[planner]
waypoints = 50
period_ms = 4
[planner.weights]
gamma = 1.0
[geometry]
exclude = ["rod"]
[[geometry.gripper]]
kind = "box"
name = "finger"
size_mm = [10, 150, 10]
position_mm = [0, 85, 0]
[[geometry.target]]
kind = "cylinder"
name = "rod"
frame = "goal"
radius_mm = 10
length_mm = 300
euler_zyx_deg = [0, 90, 0]
[[geometry.target]]
kind = "box"
name = "client"
size_mm = [700, 1000, 700]
position_mm = [1450, 0, -200]
"""


def _same_problem(a: planner.Problem, b: planner.Problem) -> None:
    assert np.array_equal(a.goal.pose, b.goal.pose)
    assert a.envelope == b.envelope and a.clearance == b.clearance and a.planner == b.planner
    assert (a.failure.joint, a.failure.mode, a.failure.angle) == (b.failure.joint, b.failure.mode, b.failure.angle)
    assert np.array_equal(a.start_q, b.start_q) and a.start_qd is None and b.start_qd is None
    for lim in ("q_min", "q_max", "v_max", "a_max", "j_max"):
        assert np.array_equal(getattr(a.arm, lim), getattr(b.arm, lim)), lim
    assert (a.geometry is None) == (b.geometry is None)
    if a.geometry is not None and b.geometry is not None:
        assert a.geometry.exclude == b.geometry.exclude
        for sa, sb in zip(a.geometry.gripper + a.geometry.target, b.geometry.gripper + b.geometry.target, strict=True):
            assert (sa.kind, sa.name, sa.extents, sa.radius, sa.length) == (sb.kind, sb.name, sb.extents, sb.radius, sb.length)
            assert np.array_equal(sa.pose, sb.pose)


def test_a_cells_problem_is_the_hand_written_problem_file(tmp_path):
    m = _load(tmp_path, BASE)
    angle = m.failures.angles[5][7]  # -180° + 7·30°
    p = m.tasks[0].problem_for(5, angle)
    f = tmp_path / "by_hand.toml"
    f.write_text(HAND_WRITTEN)
    _same_problem(p, planner.load_problem(f))
    assert p.arm is m.arm  # not re-parsed
    assert p.failure.angle == 30 * DEG and p.start_q[4] == 30 * DEG
    again = problem_from_dict(p.data, source=p.source, base_dir=tmp_path)  # its data is the cell's problem file
    _same_problem(p, again)
    assert p.data["failure"] == {"joint": 5, "mode": "locked", "angle_rad": angle}
    assert m.tasks[0].problem.failure.angle == 0.0 and "failure" not in BASE.split("[[tasks]]")[1]


def test_a_cell_of_a_task_without_a_start_starts_at_zero_with_the_joint_locked(tmp_path):
    park = _load(tmp_path, BASE).tasks[1]
    p = park.problem_for(2, -math.pi)
    assert list(p.start_q) == [0.0, -math.pi, 0.0, 0.0, 0.0, 0.0]
    _same_problem(p, problem_from_dict(p.data, base_dir=tmp_path))


def test_a_cell_outside_the_joints_limits_is_refused(tmp_path):
    rod = _load(tmp_path, BASE).tasks[0]
    with pytest.raises(ProblemError, match="failure.angle: .*outside joint 3's limits"):
        rod.problem_for(3, 4.0)
    with pytest.raises(InputError, match="joint"):
        rod.problem_for(7, 0.0)


def test_every_demo_cell_problem_matches_its_own_data():
    m = load_mission(DEMO)
    for t in m.tasks[::4]:
        for j in (1, 4, 6):
            p = t.problem_for(j, float(m.failures.angles[j][17]))
            _same_problem(p, problem_from_dict(p.data, source=str(DEMO), base_dir=DEMO.parent))


def test_the_format_documents_example_loads(tmp_path):
    text = (ROOT / "docs" / "mission-format.md").read_text()
    example = re.findall(r"```toml\n(.*?)```", text, flags=re.S)[1]
    m = _load(tmp_path, example)
    assert [t.name for t in m.tasks] == ["handle", "park"] and m.cells == 2 * 2 * 36
    assert m.failures.angles[2][-1] == 170 * DEG and m.tasks[1].envelope.gamma_range == (-math.pi, math.pi)


def test_shipped_missions_are_not_taken_for_problem_files():
    from bench.adversarial_cases import shipped

    from .fuzz import PROBLEMS
    from .test_problems import FILES

    missions = sorted(PROBLEMS.glob("mission*.toml"))
    assert DEMO in missions
    for f in missions:
        assert f not in FILES and f not in shipped()
        load_mission(f)
        with pytest.raises(ProblemError, match="unknown key"):
            planner.load_problem(f)
