"""Dynamics through the whole pipeline: torque limits that bind slow a plan that still verifies,
the verifier catches torques a plan breaks, and the UR5 from its URDF with gravity seizing during
motion: its brake holds what a static RNEA needs, and in the `whole` scenario the locked joint
never moves past the seizure angle."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from planner.problem.errors import ProblemError
from planner.problem.loader import problem_from_dict
from planner.problem.simulation import SimulationSpec
from planner.problem.toml_file import read_toml
from planner.stages.dynamics import problem_dynamics, simulate_plan
from planner.stages.pipeline import plan
from planner.verify import verify_plan
from robot.dynamics import dynamics_of

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def _problem(name: str, edit=None):
    data = copy.deepcopy(read_toml(PROBLEMS / name))
    if edit is not None:
        edit(data)
    return problem_from_dict(data, source=str(PROBLEMS / name), base_dir=PROBLEMS)


@pytest.fixture(scope="module")
def case1():
    p = _problem("paper_case1.toml")
    r = plan(p)
    assert r.success, r.reason
    return p, r


def test_binding_torque_limits_slow_the_plan_and_it_verifies(case1):
    p0, r0 = case1
    peak = np.abs(r0.acceptance.torques.tau).max(axis=0)
    tight = [float(x) for x in np.where(np.arange(6) < 3, 0.6 * peak, 40.0)]
    tight[1] = 150.0                                              # joint 2 is locked: its brake, not a motor

    def edit(d):
        d["robot"]["dynamics"]["torque_max_nm"] = tight
    p = _problem("paper_case1.toml", edit)
    r = plan(p)
    assert r.success, r.reason
    assert r.trajectory.duration > r0.trajectory.duration * 1.05
    rep = r.acceptance.torques
    own = dynamics_of(p.arm, p.dynamics).rnea(r.trajectory.q, r.trajectory.qd, r.trajectory.qdd)   # recomputed here
    np.testing.assert_allclose(rep.tau, own, rtol=0, atol=1e-9)
    lim = np.array(tight)
    free = [0, 2, 3, 4, 5]
    assert np.all(np.abs(own[:, free]) <= lim[free] * (1 + 1e-9))
    assert np.max(np.abs(own[:, free]) / lim[free]) > 0.95          # they bind
    assert r.acceptance.figures["jerk_utilization"] <= 1 + 1e-6
    assert r.acceptance.ok


def test_the_verifier_catches_torques_above_the_limits(case1):
    p0, r0 = case1
    peak = np.abs(r0.acceptance.torques.tau).max(axis=0)

    def edit(d):
        d["robot"]["dynamics"]["torque_max_nm"] = [float(x) for x in np.maximum(0.5 * peak, 1e-3)]
        d["robot"]["dynamics"]["brake_torque_max_nm"] = float(0.5 * peak[1])
    v = verify_plan(_problem("paper_case1.toml", edit), r0.record)
    assert not v.ok
    said = " ".join(v.failures)
    assert "'s motor torque reaches" in said and "(x2.0000" in said and "joint 2's brake torque" in said and "assumed inertias" in said


def _ur5_seizing(d):
    d["failure"] = {"joint": 2, "mode": "at_angle", "angle_deg": -52.0, "nominal": {"q_deg": [84.0, -49.2, -47.6, 7.3, 60.9, -119.0]}}
    d["start"] = {"q_deg": [95.4, -55.6, -25.8, -1.7, 42.4, -105.4]}
    d["goal"] = {"q_deg": [80.0, -52.0, -60.0, 10.0, 65.0, -110.0]}


@pytest.fixture(scope="module")
def ur5():
    p = _problem("ur5_urdf_lock2.toml", _ur5_seizing)
    r = plan(p)
    assert r.success, r.reason
    return p, r


def test_ur5_brake_holds_what_a_static_rnea_of_pinocchios_urdf_model_needs(ur5):
    import pinocchio as pin

    p, r = ur5
    ref = pin.buildModelFromUrdf(p.arm.urdf.path)
    ref.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    data = ref.createData()
    q = np.zeros(ref.nq)
    idx = [ref.joints[ref.getJointId(n)].idx_q for n in p.arm.joint_names]
    q[idx] = r.trajectory.q[-1]
    static = pin.rnea(ref, data, q, np.zeros(ref.nv), np.zeros(ref.nv))[idx]
    rep = r.acceptance.torques
    assert rep.holding == pytest.approx(static[1], abs=1e-9)
    assert abs(rep.holding) > 5.0                                  # gravity loads the shoulder's brake
    assert problem_dynamics(p).lock(2, r.record.locked_angle).holding_torque(np.delete(r.trajectory.q[-1], 1)) == pytest.approx(
        static[1], abs=1e-9)


def test_ur5_whole_scenario_the_locked_joint_stays_within_the_brake_model(ur5):
    p, r = ur5
    angle = r.record.locked_angle
    sim = simulate_plan(p, r.record, SimulationSpec(scenario="whole", feedforward=True))
    j = 1
    start_side = math.copysign(1.0, p.start_q[j] - angle)
    assert sim.engaged_at is not None and abs(sim.engaged_at - r.record.t_fail) < 0.02     # it tracks: it seizes when planned
    assert np.all(start_side * (sim.q[:, j] - angle) >= -1e-12)   # never past the seizure angle
    held = sim.braked
    assert held.any() and np.all(held[np.argmax(held):])
    assert np.all(sim.q[held, j] == sim.lock_angle) and np.all(sim.qd[held, j] == 0)
    assert abs(sim.lock_angle - angle) <= 1e-4
    assert sim.brake_peak <= p.dynamics.brake_torque_max[j]
    assert np.degrees(sim.max_attitude_error) < 2.0        # the impact of the seizure: 1.2° here


def test_ur5_pd_alone_sags_under_gravity_and_the_brake_catches_the_joint_where_it_reaches_the_angle(ur5):
    """Without feed-forward nothing holds the arm up but the PD's error: the shoulder sags, reaches
    the seizure angle before the plan does, and seizes there — never beyond it."""
    p, r = ur5
    angle = r.record.locked_angle
    sim = simulate_plan(p, r.record, SimulationSpec(scenario="whole"))
    start_side = math.copysign(1.0, p.start_q[1] - angle)
    assert sim.engaged_at is not None and sim.engaged_at < r.record.t_fail
    assert np.all(start_side * (sim.q[:, 1] - angle) >= -1e-12)
    assert np.all(sim.q[sim.braked, 1] == angle)


def test_a_simulation_that_diverges_is_one_error_naming_the_files_simulation_table(case1):
    p, r = case1
    with pytest.raises(ProblemError, match=r"paper_case1.toml: simulation: the simulation diverged") as exc:
        simulate_plan(p, r, SimulationSpec(kp=1e12, kd=1e12, saturate=False))
    assert exc.value.key == "simulation"


def test_a_seizure_at_a_time_engages_at_that_time_where_the_actual_joint_is():
    """mode = "at_time": the clock, not the angle, seizes the joint — in the whole scenario the brake
    engages at t_fail even if the actual joint (sagging under gravity, PD only) is elsewhere, and
    holds it there."""
    def edit(d):
        _ur5_seizing(d)
        d["failure"] = {"joint": 2, "mode": "at_time", "time_s": 0.5, "nominal": d["failure"]["nominal"]}
    p = _problem("ur5_urdf_lock2.toml", edit)
    r = plan(p)
    assert r.success, r.reason
    sim = simulate_plan(p, r, SimulationSpec(scenario="whole"))
    assert abs(sim.engaged_at - r.record.t_fail) <= 2e-3                       # at the time, not before
    k = int(np.argmax(sim.braked))
    assert sim.lock_angle == sim.q[k, 1] and abs(sim.lock_angle - r.record.locked_angle) > 1e-4   # where it actually was
    assert np.all(sim.q[sim.braked, 1] == sim.lock_angle)
