"""Issue 20 (problem files): ``[robot.dynamics]`` and ``[simulation]`` read into ``Problem.dynamics``
and ``Problem.simulation`` (planner/problem/dynamics_spec.py); the arm's dynamic model built at
load time, so every physical error is one ``ProblemError`` naming the file's key."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.problem import Problem, ProblemError, problem_from_dict
from planner.problem.loader import load_problem
from planner.problem.simulation import SimulationSpec
from robot import Arm
from robot.dynamics.params import DynamicsParams
from robot.dynamics.presets import PAPER_BRAKE_MAX, PAPER_MASSES, PAPER_TORQUE_MAX, uniform_links

from .conftest import GOOD_PROBLEM, ROOT, UR5_URDF_REL, ur5_problem_copy, without_velocities

PROBLEMS = ROOT / "problems"

GOOD = GOOD_PROBLEM


def _fmt(x) -> str:
    return "[" + ", ".join(_fmt(y) if isinstance(y, list) else repr(float(y)) for y in x) + "]"


def _links(**edit: Mapping[str, str | None]) -> str:
    """Six [[robot.dynamics.links]] tables: the paper arm's uniform links written out, link k's keys
    replaced or added by ``edit["k"]`` (key -> TOML value; None drops the key)."""
    out = []
    for k, L in enumerate(uniform_links(Arm.paper(), PAPER_MASSES), 1):
        keys = {"mass_kg": repr(L.mass), "com_m": _fmt(L.com.tolist()), "inertia_kg_m2": _fmt(L.inertia.tolist())}
        for key, v in edit.get(f"l{k}", {}).items():
            if v is None:
                keys.pop(key)
            else:
                keys[key] = v
        out.append("[[robot.dynamics.links]]\n" + "".join(f"{key} = {v}\n" for key, v in keys.items()))
    return "\n".join(out)


def _load(text: str, base_dir: Path | None = None) -> Problem:
    return problem_from_dict(tomllib.loads(text), source="t.toml", base_dir=base_dir)


def _error(text: str, base_dir: Path | None = None) -> ProblemError:
    with pytest.raises(ProblemError) as exc:
        _load(text, base_dir)
    return exc.value


# ------------------------------------------------------------------------------------ the shipped files
@pytest.mark.parametrize("name", ["paper_case1", "paper_case2"])
def test_the_paper_cases_state_the_assumed_preset_and_the_default_simulation(name):
    p = load_problem(PROBLEMS / f"{name}.toml")
    d = p.dynamics
    assert d is not None and d.assumed and "assumed" in d.source
    assert [L.mass for L in d.links] == list(PAPER_MASSES)
    assert d.torque_max.tolist() == list(PAPER_TORQUE_MAX) and d.brake_torque_max.tolist() == list(PAPER_BRAKE_MAX)
    assert d.gravity.tolist() == [0, 0, 0]
    s, default = p.simulation, SimulationSpec()
    assert s is not None
    for f in ("scenario", "integrator", "step", "control_period", "bandwidth", "damping", "kp", "kd", "feedforward", "saturate"):
        assert getattr(s, f) == getattr(default, f), f
    assert (s.scenario, s.integrator, s.step, s.control_period, s.bandwidth, s.damping, s.feedforward) == (
        "post_failure", "semi_implicit_euler", 1e-3, 1e-3, 10.0, 1.0, False)


def test_the_ur5_file_takes_its_links_from_the_urdf_with_ur_torques():
    from robot.dynamics.build import dynamics_of

    p = load_problem(PROBLEMS / "ur5_urdf_lock2.toml")
    d = p.dynamics
    assert d is not None and d.links is None and not d.assumed and d.source == "the URDF's <inertial> elements (ur5_robot.urdf)"
    assert d.gravity.tolist() == [0, 0, -9.81]
    assert d.torque_max.tolist() == [150, 150, 150, 28, 28, 28]
    assert d.brake_torque_max.tolist() == [300, 300, 300, 60, 60, 60]
    assert p.simulation is None
    masses = [L.mass for L in dynamics_of(p.arm, d).links]
    assert masses[:3] == pytest.approx([3.7, 8.393, 2.275])  # ur_description's ur5.urdf.xacro


# ------------------------------------------------------------------------------------ good inputs
def test_own_links_in_mm_and_principal_moments_load_as_si():
    text = GOOD + "\n[robot.dynamics]\n" + _links(l2={"com_m": None, "com_mm": "[-492.5, 0, 0]"},
                                                  l3={"inertia_kg_m2": "[0.0128, 0.0128, 0.0128]"})
    d = _load(text).dynamics
    assert d is not None and not d.assumed and d.links is not None
    np.testing.assert_allclose(d.links[1].com, [-0.4925, 0, 0], atol=1e-15)
    np.testing.assert_array_equal(d.links[2].inertia, np.eye(3) * 0.0128)
    assert d.torque_max.tolist() == [math.inf] * 6 and d.gravity.tolist() == [0, 0, 0]


def test_the_preset_with_overrides():
    text = GOOD + ('\n[robot.dynamics]\npreset = "paper"\ntorque_max_nm = 100\ngravity_m_s2 = [0, 0, -1.62]\n'
                   "friction_viscous_nm_s_rad = [1, 1, 1, 0.5, 0.5, 0.5]\narmature_kg_m2 = 0.01\nfriction_coulomb_nm = 2\n")
    d = _load(text).dynamics
    assert d is not None and d.assumed and [L.mass for L in d.links] == list(PAPER_MASSES)
    assert d.torque_max.tolist() == [100.0] * 6 and d.gravity.tolist() == [0, 0, -1.62]
    assert d.viscous.tolist() == [1, 1, 1, 0.5, 0.5, 0.5] and d.armature.tolist() == [0.01] * 6 and d.coulomb.tolist() == [2] * 6
    assert "torque_max_nm" in d.source and "gravity_m_s2" in d.source


def test_simulation_keys_in_their_units():
    text = GOOD + ('\n[robot.dynamics]\npreset = "paper"\n[simulation]\nscenario = "whole"\nintegrator = "rk4"\nstep_s = 0.0005\n'
                   "control_period_ms = 2\nkp_nm_rad = [100, 100, 100, 20, 20, 20]\nkd_nm_s_rad = 5\nfeedforward = true\nsaturate = false\n")
    s = _load(text).simulation
    assert s is not None and (s.scenario, s.integrator, s.step, s.control_period, s.substeps) == ("whole", "rk4", 5e-4, 2e-3, 4)
    assert s.kp.tolist() == [100, 100, 100, 20, 20, 20] and s.kd.tolist() == [5] * 6 and s.feedforward and not s.saturate


def test_a_simulated_urdf_arm_without_robot_dynamics_takes_the_urdf_links(tmp_path):
    f = ur5_problem_copy(tmp_path)  # without its [robot.dynamics]
    f.write_text(f.read_text() + "\n[simulation]\nstep_ms = 0.5\n")
    p = load_problem(f)
    assert p.dynamics is not None and p.dynamics.links is None and p.dynamics.gravity.tolist() == [0, 0, 0]
    assert p.simulation is not None and p.simulation.step == 5e-4


# ------------------------------------------------------------------------------------ bad inputs
DYN = GOOD + "\n[robot.dynamics]\n"
BAD = {  # file text, the key the error names, words its message holds
    "negative_mass": (DYN + _links(l3={"mass_kg": "-1"}), "robot.dynamics.links[3].mass_kg", "mass >= 0"),
    "not_positive_definite": (DYN + _links(l2={"inertia_kg_m2": "[[1, 0, 0], [0, 1, 0], [0, 0, -0.5]]"}),
                              "robot.dynamics.links[2].inertia_kg_m2", "positive definite"),
    "not_symmetric": (DYN + _links(l2={"inertia_kg_m2": "[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]"}),
                      "robot.dynamics.links[2].inertia_kg_m2", "symmetric"),
    "triangle_inequality": (DYN + _links(l5={"inertia_kg_m2": "[1, 1, 3]"}), "robot.dynamics.links[5].inertia_kg_m2",
                            "triangle inequality"),
    "inertia_shape": (DYN + _links(l5={"inertia_kg_m2": "[1, 1]"}), "robot.dynamics.links[5].inertia_kg_m2", "3x3 matrix"),
    "com_mm_given_as_m": (DYN + _links(l4={"com_m": "[150, 0, 0]"}), "robot.dynamics.links[4].com_m", "from the link"),
    "com_far_in_mm": (DYN + _links(l4={"com_m": None, "com_mm": "[150e3, 0, 0]"}), "robot.dynamics.links[4].com_mm",
                      "from the link"),
    "mass_beyond_any_arm": (DYN + _links(l3={"mass_kg": "1e300", "inertia_kg_m2": "[1e300, 1e300, 1e300]"}),
                            "robot.dynamics.links[3].mass_kg", "beyond any arm's"),
    "inertia_overflowing": (DYN + _links(l3={"inertia_kg_m2": "[[1e308, 1e308, 0], [1e308, 1e308, 0], [0, 0, 1e308]]"}),
                            "robot.dynamics.links[3].inertia_kg_m2", "beyond any arm's"),
    "com_beyond_any_arm": (DYN + _links(l3={"com_m": None, "com_mm": "[1e300, 0, 0]"}), "robot.dynamics.links[3].com_mm",
                           "beyond any arm's"),
    "gravity_beyond_any_arm": (DYN + 'preset = "paper"\ngravity_m_s2 = [0, 0, -1e300]\n', "robot.dynamics.gravity_m_s2",
                               "beyond any arm's"),
    "gain_beyond_any_arm": (DYN + 'preset = "paper"\n[simulation]\nkp_nm_rad = 1e300\nkd_nm_s_rad = 1\n', "simulation.kp_nm_rad",
                            "beyond any arm's"),
    "mass_missing": (DYN + _links(l6={"mass_kg": None}), "robot.dynamics.links[6].mass_kg", "missing"),
    "massless_arm": (DYN + _links(**{f"l{k}": {"mass_kg": "0", "inertia_kg_m2": "[0, 0, 0]"} for k in range(1, 7)}),
                     "robot.dynamics.links", "joint 1 moves (almost) no inertia"),
    "torque_max_zero": (DYN + 'preset = "paper"\ntorque_max_nm = 0\n', "robot.dynamics.torque_max_nm", "joint 1 has 0.0"),
    "torque_max_negative": (DYN + 'preset = "paper"\ntorque_max_nm = [100, 100, -5, 40, 40, 40]\n',
                            "robot.dynamics.torque_max_nm", "joint 3 has -5.0"),
    "brake_zero": (DYN + 'preset = "paper"\nbrake_torque_max_nm = [0, 1, 1, 1, 1, 1]\n', "robot.dynamics.brake_torque_max_nm",
                   "joint 1"),
    "friction_negative": (DYN + 'preset = "paper"\nfriction_coulomb_nm = -1\n', "robot.dynamics.friction_coulomb_nm", ">= 0"),
    "torque_five": (DYN + 'preset = "paper"\ntorque_max_nm = [1, 1, 1, 1, 1]\n', "robot.dynamics.torque_max_nm", "5 entries"),
    "gravity_shape": (DYN + 'preset = "paper"\ngravity_m_s2 = -9.81\n', "robot.dynamics.gravity_m_s2", "3 numbers"),
    "assumed_not_bool": (DYN + 'preset = "paper"\nassumed = 1\n', "robot.dynamics.assumed", "true or false"),
    "unknown_preset": (DYN + 'preset = "papr"\n', "robot.dynamics.preset", "did you mean 'paper'"),
    "unknown_dynamics_key": (DYN + 'preset = "paper"\ngravity = [0, 0, -9.81]\n', "robot.dynamics.gravity", "unknown key"),
    "unknown_link_key": (DYN + _links(l2={"masss": "1"}), "robot.dynamics.links[2].masss", "unknown key"),
    "unknown_simulation_key": (DYN + 'preset = "paper"\n[simulation]\nintergrator = "rk4"\n', "simulation.intergrator",
                               "did you mean 'integrator'"),
    "five_links": (DYN + _links().rsplit("[[robot.dynamics.links]]", 1)[0], "robot.dynamics.links", "5 [[robot.dynamics.links]]"),
    "links_not_tables": (DYN + "links = [1, 2, 3, 4, 5, 6]\n", "robot.dynamics.links[1]", "expected a table"),
    "preset_and_links": (DYN + 'preset = "paper"\n' + _links(), "robot.dynamics.links", "given together with preset"),
    "neither_preset_nor_links": (DYN + "gravity_m_s2 = [0, 0, -9.81]\n", "robot.dynamics.links", 'expected preset = "paper" or 6'),
    "simulation_without_dynamics": (GOOD + "\n[simulation]\nstep_ms = 1\n", "simulation", "needs [robot.dynamics]"),
    "step_above_period": (DYN + 'preset = "paper"\n[simulation]\nstep_ms = 2\ncontrol_period_ms = 1\n', "simulation.step_ms",
                          "step <= control_period"),
    "step_out_of_range": (DYN + 'preset = "paper"\n[simulation]\nstep_s = 1\n', "simulation.step_s", "expected a period"),
    "kp_without_kd": (DYN + 'preset = "paper"\n[simulation]\nkp_nm_rad = 100\n', "simulation.kd_nm_s_rad", "both kp and kd"),
    "kd_without_kp": (DYN + 'preset = "paper"\n[simulation]\nkd_nm_s_rad = [1, 1, 1, 1, 1, 1]\n', "simulation.kp_nm_rad",
                      "both kp and kd"),
    "negative_gain": (DYN + 'preset = "paper"\n[simulation]\nkp_nm_rad = -1\nkd_nm_s_rad = 1\n', "simulation.kp_nm_rad", ">= 0"),
    "bandwidth_zero": (DYN + 'preset = "paper"\n[simulation]\nbandwidth_rad_s = 0\n', "simulation.bandwidth_rad_s",
                       "expected a number in"),
    "unknown_integrator": (DYN + 'preset = "paper"\n[simulation]\nintegrator = "euler"\n', "simulation.integrator",
                           "semi_implicit_euler"),
    "feedforward_not_bool": (DYN + 'preset = "paper"\n[simulation]\nfeedforward = "yes"\n', "simulation.feedforward",
                             "true or false"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_dynamics_and_simulation_name_their_key(name):
    text, key, words = BAD[name]
    exc = _error(text)
    assert exc.key == key, str(exc)
    assert words in exc.what, str(exc)
    assert str(exc).startswith(f"t.toml: {key}: ") and "\n" not in str(exc)


def test_a_link_named_by_its_number_in_the_message():
    exc = _error(BAD["negative_mass"][0])
    assert exc.what.startswith("link 3: ") and "-1" in exc.what


# ------------------------------------------------------------------------------------ a URDF without inertials
def _toy_urdf(tmp_path: Path) -> Path:
    """A 6R chain l0..l6 with no <inertial> element."""
    joints = "".join(
        f'<joint name="j{i + 1}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="{"0 0 1" if i in (0, 3, 5) else "0 1 0"}"/>'
        '<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>' for i in range(6))
    links = "".join(f'<link name="l{i}"/>' for i in range(7))
    p = tmp_path / "toy.urdf"
    p.write_text(f'<?xml version="1.0"?><robot name="toy">{links}{joints}</robot>')
    return p


TOY = """
[robot]
urdf = "toy.urdf"
[robot.limits]
a_max_deg_s2 = 60
j_max_deg_s3 = 300
[failure]
joint = 2
angle_deg = 10
[start]
q_deg = [0, 10, 20, 0, 30, 0]
[goal]
q_deg = [5, 10, 25, 5, 35, 5]
"""


def test_a_urdf_without_inertials_asked_for_dynamics_names_the_urdf(tmp_path):
    _toy_urdf(tmp_path)
    assert _load(TOY, tmp_path).dynamics is None  # no dynamics asked for: the file loads
    exc = _error(TOY + "\n[robot.dynamics]\ngravity_m_s2 = [0, 0, -9.81]\n", tmp_path)
    assert exc.key == "robot.urdf" and "no <inertial> elements" in exc.what, str(exc)
    exc = _error(TOY + "\n[simulation]\n", tmp_path)
    assert exc.key == "simulation" and "needs [robot.dynamics]" in exc.what and "<inertial>" in exc.what, str(exc)


def test_a_urdf_arm_may_give_its_own_links(tmp_path):
    _toy_urdf(tmp_path)
    links = "".join('[[robot.dynamics.links]]\nmass_kg = 1\ncom_m = [0, 0, 0]\ninertia_kg_m2 = [0.01, 0.01, 0.01]\n'
                    for _ in range(6))
    d = _load(TOY + "\n[robot.dynamics]\n" + links + "\n[simulation]\n", tmp_path).dynamics
    assert d is not None and d.links is not None and [L.mass for L in d.links] == [1.0] * 6


def test_a_urdf_pinocchio_cannot_read_names_the_urdf(tmp_path):
    """A joint without a velocity limit loads for planning (v_max from [robot.limits]) but is no
    URDF to pinocchio: asked for dynamics, the error names robot.urdf."""
    f = ur5_problem_copy(tmp_path, dynamics=True)
    without_velocities(tmp_path / UR5_URDF_REL)
    f.write_text(f.read_text().replace("[robot.limits]\n", "[robot.limits]\nv_max_deg_s = 90\n"))
    with pytest.raises(ProblemError) as exc:
        load_problem(f)
    assert exc.value.key == "robot.urdf" and "pinocchio cannot read it for dynamics" in exc.value.what, str(exc.value)


# ------------------------------------------------------------------------------------ Problem and the CLI
def test_problem_type_checks_its_new_fields():
    p = _load(GOOD)
    kw = dict(arm=p.arm, failure=p.failure, start_q=p.start_q, goal=p.goal)
    with pytest.raises(ProblemError) as exc:
        Problem(**kw, dynamics="paper")
    assert exc.value.key == "robot.dynamics"
    with pytest.raises(ProblemError) as exc:
        Problem(**kw, simulation={"step": 1e-3})
    assert exc.value.key == "simulation"
    with pytest.raises(ProblemError) as exc:
        Problem(**kw, simulation=SimulationSpec())
    assert exc.value.key == "simulation" and "needs the arm's dynamics" in exc.value.what
    assert Problem(**kw, dynamics=DynamicsParams(), simulation=SimulationSpec()).simulation is not None


def test_a_mission_robot_has_no_dynamics_table():
    from planner.problem import mission_from_dict

    data = tomllib.loads((PROBLEMS / "mission_demo.toml").read_text())
    data["robot"]["dynamics"] = {"preset": "paper"}
    with pytest.raises(ProblemError) as exc:
        mission_from_dict(data, source="m.toml", base_dir=PROBLEMS)
    assert exc.value.key == "robot.dynamics" and "unknown key" in exc.value.what


def test_check_on_a_bad_dynamics_file_exits_2_with_one_line(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text(BAD["com_mm_given_as_m"][0])
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ftplan: error: {f}: robot.dynamics.links[4].com_m: link 4: "), err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_the_paper_case_plan_checks_its_torques_against_the_assumed_limits(tmp_path, capsys):
    """The problem's dynamics reach the plan: plan.json's acceptance states them, assumed."""
    import json

    assert main(["plan", str(PROBLEMS / "paper_case1.toml"), "-o", str(tmp_path), "--no-plots", "--json"]) == 0
    dyn = json.loads(capsys.readouterr().out)["acceptance"]["dynamics"]
    assert dyn["assumed"] is True and dyn["torque_max_nm"] == list(PAPER_TORQUE_MAX) and dyn["locked_joint"] == 2
    assert 0 < dyn["torque_utilization"] < 1
