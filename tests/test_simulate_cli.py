"""The dynamics in what ftplan writes: the torque columns and blocks of a plan, `ftplan plan
--simulate`, `ftplan simulate DIR`, the tracking chart of the 3-D page, and that nothing of a
simulation is left beside a newer plan."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main
from planner.output.files import read_csv
from planner.output.simulation_files import SIMULATION_PLOTS
from planner.problem import load_problem
from robot.dynamics import dynamics_of

from .conftest import check_written_plan

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
CASE1 = PROBLEMS / "paper_case1.toml"


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    d = tmp_path_factory.mktemp("case1")
    assert main(["plan", str(CASE1), "-o", str(d), "--simulate", "--html"]) == 0
    return d


def test_a_plan_with_dynamics_writes_the_verifiers_torques(simulated):
    plan = check_written_plan(simulated)
    dyn_block = plan["acceptance"]["dynamics"]
    assert dyn_block["assumed"] is True and dyn_block["locked_joint"] == 2
    header = (simulated / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[-6:] == [f"joint{k}_tau_nm" for k in range(1, 7)]
    tr, _ = read_csv(simulated / "trajectory.csv")
    tau = np.loadtxt(simulated / "trajectory.csv", delimiter=",", skiprows=1, usecols=range(26, 32))
    p = load_problem(CASE1)
    own = dynamics_of(p.arm, p.dynamics).rnea(tr.q, tr.qd, tr.qdd)     # recomputed here, from the CSV's samples
    np.testing.assert_allclose(tau, own, rtol=0, atol=1e-9)
    motors = np.abs(tau)
    motors[:, 1] = 0.0                       # joint 2 is locked from the start: its column is the brake's load
    assert motors.max(axis=0) == pytest.approx(dyn_block["peak_torque_nm"], abs=1e-9)
    assert dyn_block["brake_torque_peak_nm"] == pytest.approx(np.abs(tau[:, 1]).max(), abs=1e-9)
    fig = plan["acceptance"]["figures"]
    assert 0 < fig["torque_utilization"] < 1 and fig["brake_torque_peak"] == pytest.approx(np.abs(tau[:, 1]).max())


def test_plan_simulate_writes_its_figures_and_block(simulated, capsys):
    plan = json.loads((simulated / "plan.json").read_text())
    sim = plan["simulation"]
    assert sim["scenario"] == "post_failure" and sim["assumed"] is True and not sim["feedforward"]
    assert 0 < sim["max_attitude_error_rad"] < np.radians(2.0)       # the paper's "< 2°" at the default gains
    for name in SIMULATION_PLOTS:
        assert (simulated / name).stat().st_size > 10_000 and name in plan["files"]
    page = (simulated / "view.html").read_text()
    assert '"tracking":[' in page and "tool attitude error" in page


def test_simulate_a_written_plan_updates_its_block_and_verify_still_passes(simulated, capsys):
    assert main(["simulate", str(simulated), "--problem", str(CASE1), "--feedforward", "--integrator", "rk4"]) == 0
    out = capsys.readouterr().out
    assert "simulated" in out and "within" in out
    plan = check_written_plan(simulated)
    assert plan["simulation"]["feedforward"] is True and plan["simulation"]["integrator"] == "rk4"
    assert plan["simulation"]["max_attitude_error_rad"] < np.radians(0.05)
    assert main(["verify", str(simulated), "--problem", str(CASE1)]) == 0


def test_a_plan_without_simulate_leaves_no_simulation_behind(tmp_path):
    assert main(["plan", str(CASE1), "-o", str(tmp_path), "--simulate"]) == 0
    assert all((tmp_path / n).exists() for n in SIMULATION_PLOTS)
    assert main(["plan", str(CASE1), "-o", str(tmp_path)]) == 0
    assert not any((tmp_path / n).exists() for n in SIMULATION_PLOTS)
    assert "simulation" not in json.loads((tmp_path / "plan.json").read_text())


def test_simulate_without_dynamics_is_one_line_and_exit_2(tmp_path, capsys):
    src = PROBLEMS / "lock_joint3.toml"
    assert main(["plan", str(src), "-o", str(tmp_path), "--no-plots"]) == 0
    capsys.readouterr()
    assert main(["simulate", str(tmp_path), "--problem", str(src)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "robot.dynamics" in err[0] and "Traceback" not in err[0]


def test_simulate_refuses_a_plan_that_does_not_verify(simulated, tmp_path, capsys):
    import shutil

    d = tmp_path / "tampered"
    shutil.copytree(simulated, d)
    csv = d / "trajectory.csv"
    lines = csv.read_text().splitlines()
    cells = lines[5].split(",")
    cells[2] = repr(float(cells[2]) + 1e-3)
    lines[5] = ",".join(cells)
    csv.write_text("\n".join(lines) + "\n")
    assert main(["simulate", str(d), "--problem", str(CASE1)]) == 1
    assert "not simulated" in capsys.readouterr().err


def test_view_of_a_simulated_plan_draws_its_tracking_chart(simulated, tmp_path):
    out = tmp_path / "page.html"
    assert main(["view", str(simulated), "--problem", str(CASE1), "-o", str(out)]) == 0
    page = out.read_text()
    assert '"tracking":[' in page and '"trackingNote":"simulated: ' in page
    plain = tmp_path / "plain"
    assert main(["plan", str(CASE1), "-o", str(plain), "--no-plots"]) == 0
    assert main(["view", str(plain), "--problem", str(CASE1)]) == 0
    assert '"tracking":null' in (plain / "view.html").read_text()


def test_the_summary_says_when_the_simulated_brake_load_is_above_its_limit():
    """The tracking can load the brake beyond what the plan did: the line says the brake would slip
    (it only said "holds up to X of L")."""
    from planner.core.trajectory import JointTrajectory
    from planner.output.simulation_files import simulation_lines
    from planner.problem.simulation import SimulationSpec
    from planner.simulation import simulate
    from robot import Arm
    from robot.dynamics import paper_dynamics

    arm = Arm.paper()
    weak = dynamics_of(arm, paper_dynamics(arm, gravity=[0, 0, -9.81], brake_torque_max=1.0))
    t = np.arange(51) * 0.004
    q = np.tile(np.radians([0, 60, 30, 10, -80, 30]), (len(t), 1))
    z = np.zeros_like(q)
    ref = JointTrajectory(t, q, z, z.copy(), z.copy(), locked_joint=2, locked_angle=float(q[0, 1]))
    sim = simulate(weak, ref, SimulationSpec(feedforward=True), joint=2, angle=float(q[0, 1]), t_fail=None)
    brake = next(line for line in simulation_lines(sim) if line.lstrip().startswith("brake"))
    assert sim.brake_peak > 1.0 and "ABOVE its holding limit" in brake and "would slip" in brake
