"""The tracking simulation (:mod:`planner.simulation`): its integrators converge at their order, the
feed-forward tracks far better than PD alone, energy balances, the brake never lets the failed
joint past the seizure angle and holds it there, the recorded torques are the model's, saturation
clips, the figures for plan.json are strict JSON, and the plots are written."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from planner.core.trajectory import JointTrajectory
from planner.problem.simulation import SimulationSpec
from planner.simulation import ENGAGE_TOL, SimulationResult, simulate
from robot import Arm
from robot.core.errors import InputError
from robot.dynamics import dynamics_of, paper_dynamics

G = np.array([0.0, 0.0, -9.81])
Q0 = np.array([0.1, 0.5, 0.9, 0.2, -1.2, 0.4])
DQ = np.array([0.4, 0.4, -0.5, 0.3, 0.6, -0.5])


@pytest.fixture(scope="module")
def dyn():
    arm = Arm.paper()
    return dynamics_of(arm, paper_dynamics(arm))


def _profile(t, T):
    """A smooth rest-to-rest profile s(t) in [0, 1] and its three derivatives."""
    w = math.pi / T
    return (0.5 * (1 - np.cos(w * t)), 0.5 * w * np.sin(w * t), 0.5 * w * w * np.cos(w * t), -0.5 * w ** 3 * np.sin(w * t))


def _reference(T=0.6, h=0.004, locked=2, angle=None, t_fail=None):
    """Joints Q0 -> Q0 + DQ in ``T`` s sampled every ``h`` s; joint ``locked`` still at ``angle``
    (default Q0's) throughout, or — with ``t_fail`` — moving until it, then still at its angle there."""
    t = np.arange(round(T / h) + 1) * h
    s = _profile(t, T)
    q, qd, qdd, qddd = (Q0 * (k == 0) + DQ * s[k][:, None] for k in range(4))
    c = locked - 1
    if t_fail is None:
        q[:, c], qd[:, c], qdd[:, c], qddd[:, c] = Q0[c] if angle is None else angle, 0, 0, 0
        return JointTrajectory(t, q, qd, qdd, qddd, locked_joint=locked, locked_angle=float(q[0, c]))
    stop = t >= t_fail - 1e-12
    theta = Q0[c] + DQ[c] * _profile(np.array([t_fail]), T)[0][0]
    q[stop, c], qd[stop, c], qdd[stop, c], qddd[stop, c] = theta, 0, 0, 0
    return JointTrajectory(t, q, qd, qdd, qddd)


def _slope(h, err):
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


@pytest.mark.parametrize("integrator, period, order", [("semi_implicit_euler", 0.01, 1.0), ("rk4", 0.05, 4.0)])
def test_the_integrators_converge_at_their_order(dyn, integrator, period, order):
    """With feed-forward and the exact initial state, at a fixed controller period, the motion
    converges to a very fine-step solution (RK4 at period/128) as the integrator's order says."""
    ref = _reference()
    kw = dict(joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    fine = simulate(dyn, ref, SimulationSpec(integrator="rk4", step=period / 128, control_period=period, feedforward=True), **kw)
    h, err = [], []
    for n in (1, 2, 4, 8) if integrator == "rk4" else (2, 4, 8, 16):
        r = simulate(dyn, ref, SimulationSpec(integrator=integrator, step=period / n, control_period=period, feedforward=True), **kw)
        h.append(period / n)
        err.append(float(np.abs(r.q - fine.q).max()))
    assert abs(_slope(h, err) - order) < 0.3, (h, err)
    assert err[-1] < 1e-3  # and the finest is close to it


def test_feedforward_tracks_far_better_than_pd_alone(dyn):
    ref = _reference()
    kw = dict(joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    pd = simulate(dyn, ref, SimulationSpec(), **kw)
    ff = simulate(dyn, ref, SimulationSpec(feedforward=True), **kw)
    assert pd.max_position_error > 1e-3  # PD alone lags by millimetres
    assert ff.max_position_error < 0.05 * pd.max_position_error
    assert ff.max_attitude_error < 0.05 * pd.max_attitude_error


def test_energy_balance_of_the_inverse_dynamics():
    """d/dt(½q̇ᵀMq̇) = q̇ᵀ(τ − g) along a smooth q(t), τ the RNEA (gravity, no friction): the work of
    the motors against gravity is the kinetic energy's change (4th-order central differences)."""
    arm = Arm.paper()
    dyn = dynamics_of(arm, paper_dynamics(arm, gravity=G))
    w = np.array([1.1, 0.7, 1.3, 0.9, 1.7, 0.5])

    def state(t):
        return Q0 + DQ * np.sin(w * t), DQ * w * np.cos(w * t), -DQ * w * w * np.sin(w * t)

    def kinetic(t):
        q, qd, _ = state(t)
        return 0.5 * qd @ dyn.mass_matrix(q) @ qd

    h = 1e-3
    for t in (0.2, 0.9, 1.7):
        dk = (-kinetic(t + 2 * h) + 8 * kinetic(t + h) - 8 * kinetic(t - h) + kinetic(t - 2 * h)) / (12 * h)
        q, qd, qdd = state(t)
        power = qd @ (dyn.rnea(q, qd, qdd, friction=False) - dyn.gravity(q))
        assert abs(dk - power) <= 1e-6 * abs(power)
        assert abs(power) > 1e-2


def test_free_motion_keeps_its_energy(dyn):
    """No torque (zero gains, no feed-forward, no gravity or friction): the locked arm coasts and
    RK4 keeps ½q̇ᵀMq̇ to 1e-6."""
    ref = _reference(T=0.3)
    qd0 = np.array([0.3, 0.0, -0.4, 0.5, 0.2, -0.6])
    moving = JointTrajectory(ref.t, ref.q.copy(), np.tile(qd0, (len(ref.t), 1)), np.zeros_like(ref.q), np.zeros_like(ref.q))
    spec = SimulationSpec(integrator="rk4", step=1e-3, kp=0.0, kd=0.0, saturate=False)
    r = simulate(dyn, moving, spec, joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    e = 0.5 * np.einsum("ki,kij,kj->k", r.qd, dyn.mass_matrix(r.q), r.qd)
    assert np.abs(r.q[-1] - r.q[0]).max() > 0.05  # it did move
    assert np.abs(e - e[0]).max() <= 1e-6 * e[0]
    assert np.all(r.qd[:, 1] == 0) and np.all(r.q[:, 1] == ref.q[0, 1])


def _arriving(T=0.8, t_fail=0.4):
    """Like :func:`_reference` with a seizure at ``t_fail``, but joint 2 arrives there at rest (its own
    rest-to-rest move ends at ``t_fail``) while the others move on."""
    ref = _reference(T=T, t_fail=t_fail)
    t = ref.t
    s = _profile(np.minimum(t, t_fail), t_fail)
    cols = [ref.q.copy(), ref.qd.copy(), ref.qdd.copy(), ref.qddd.copy()]
    for k in range(4):
        cols[k][:, 1] = Q0[1] * (k == 0) + DQ[1] * s[k] * (t < t_fail - 1e-12 if k else 1)
    return JointTrajectory(t, *cols)


@pytest.mark.parametrize("feedforward", [False, True])
@pytest.mark.parametrize("arrives", ["moving", "at rest"])
def test_whole_the_failed_joint_never_passes_the_seizure_angle_and_stays(dyn, feedforward, arrives):
    """The brake engages when the actual joint crosses the angle (moving), or comes within
    ENGAGE_TOL of it (arriving at rest); from then on the joint is held there, never beyond."""
    T, t_fail = (0.8, 0.4) if arrives == "moving" else (1.2, 0.8)
    ref = _reference(T=T, t_fail=t_fail) if arrives == "moving" else _arriving(T, t_fail)
    angle = float(ref.q[-1, 1])
    r = simulate(dyn, ref, SimulationSpec(scenario="whole", feedforward=feedforward), joint=2, angle=angle, t_fail=t_fail)
    side = np.sign(Q0[1] - angle)
    assert r.engaged_at is not None and r.braked.any() and not r.braked[0]
    assert np.all(side * (r.q[:, 1] - angle) >= 0)  # never beyond
    held = r.braked
    assert np.all(r.q[held, 1] == r.lock_angle) and np.all(r.qd[held, 1] == 0)
    assert abs(r.lock_angle - angle) <= ENGAGE_TOL
    assert np.all(held[np.argmax(held):])  # once held, held to the end
    if arrives == "moving":
        assert r.brake_impulse != 0.0 and r.lock_angle == angle  # it stopped a moving joint, at the angle
    elif feedforward:  # it tracks its reference to rest at the angle: within the tolerance, barely moving
        assert r.engaged_at >= t_fail and abs(r.brake_impulse) < 0.05 * abs(simulate(
            dyn, _reference(T=0.8, t_fail=0.4), SimulationSpec(scenario="whole", feedforward=True), joint=2,
            angle=float(_reference(T=0.8, t_fail=0.4).q[-1, 1]), t_fail=0.4).brake_impulse)


def test_whole_without_a_seizure_during_the_motion_is_post_failure(dyn):
    ref = _reference(T=0.2)
    kw = dict(joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    a = simulate(dyn, ref, SimulationSpec(scenario="whole"), **kw)
    b = simulate(dyn, ref, SimulationSpec(), **kw)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.torque, b.torque) and a.engaged_at == a.t[0]


def test_the_brake_column_is_the_locked_models_rnea_of_the_actual_motion(dyn):
    ref = _reference(T=0.3)
    r = simulate(dyn, ref, SimulationSpec(), joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    ld = dyn.lock(2, r.lock_angle)
    f = ld.free
    expect = ld.rnea(r.q[:, f], r.qd[:, f], r.qdd[:, f])
    assert np.abs(r.torque[:, 1] - expect[:, 1]).max() < 1e-9
    assert np.abs(r.torque[:, 1]).max() > 0.1
    assert abs(r.brake_peak - np.abs(expect[:, 1]).max()) < 1e-9
    assert np.isnan(r.torque_peak[1]) and np.all(np.isfinite(np.delete(r.torque_peak, 1)))
    # the free joints' torques move the arm as recorded: the locked model's RNEA gives them back
    assert np.abs(expect[:-1][:, f] - r.torque[:-1][:, f]).max() < 1e-6


def test_saturation_clips_at_the_motor_limits_and_counts_the_time():
    arm = Arm.paper()
    weak = dynamics_of(arm, paper_dynamics(arm, torque_max=0.5))
    ref = _reference(T=0.4)
    kw = dict(joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    clipped = simulate(weak, ref, SimulationSpec(feedforward=True), **kw)
    free = simulate(weak, ref, SimulationSpec(feedforward=True, saturate=False), **kw)
    motors = [0, 2, 3, 4, 5]
    assert np.abs(clipped.torque[:, motors]).max() <= 0.5
    assert np.abs(free.torque[:, motors]).max() > 0.5
    assert clipped.saturation_time.max() > 0 and clipped.saturation_time[1] == 0
    assert clipped.max_position_error > free.max_position_error


def test_to_dict_is_strict_json_with_the_settings(dyn):
    ref = _reference(T=0.2)
    r = simulate(dyn, ref, SimulationSpec(integrator="rk4", feedforward=True), joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    assert isinstance(r, SimulationResult) and r.real_time_factor > 0
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert d["assumed"] is True and d["integrator"] == "rk4" and d["scenario"] == "post_failure"
    assert d["step_s"] == 1e-3 and d["control_period_s"] == 1e-3 and len(d["kp_Nm_rad"]) == 6
    assert d["torque_peak_Nm"][1] is None and d["max_position_error_m"] == r.max_position_error
    assert all(not isinstance(v, list) or len(v) <= 6 for v in d.values())  # no per-sample arrays


def test_plots_are_written_also_for_a_motion_of_no_length(dyn, tmp_path):
    pytest.importorskip("matplotlib")
    from planner.output.plots.simulation import NAMES, write_simulation_plots

    ref = _reference(T=0.4, t_fail=0.2)
    angle = float(ref.q[-1, 1])
    for scenario, t_fail in (("whole", 0.2), ("post_failure", float(ref.t[-1]))):
        r = simulate(dyn, ref, SimulationSpec(scenario=scenario), joint=2, angle=angle, t_fail=t_fail)
        out = write_simulation_plots(r, tmp_path / scenario)
        assert [p.name for p in out] == list(NAMES)
        assert all(p.stat().st_size > 10_000 for p in out)
        assert not list((tmp_path / scenario).glob(".*"))  # no temporary file left
    assert len(r.t) == 1  # the post-failure motion of no length


def test_the_base_reaction_is_the_models_base_wrench():
    """The one-pass reactions (base wrench and brake torque) equal ArmDynamics.base_wrench and RNEA."""
    from planner.simulation.result import reactions

    arm = Arm.paper()
    dyn = dynamics_of(arm, paper_dynamics(arm, gravity=G))
    rng = np.random.default_rng(3)
    Q, V, A = (rng.uniform(-2, 2, (12, 6)) for _ in range(3))
    wrench, tau = reactions(dyn, Q, V, A)
    assert np.abs(wrench - dyn.base_wrench(Q, V, A)).max() < 1e-9
    assert np.abs(tau - dyn.rnea(Q, V, A, friction=False)).max() < 1e-9
    assert np.abs(wrench).max() > 1.0


def test_feedforward_includes_friction_and_the_plant_feels_it():
    """With viscous and Coulomb friction the feed-forward (RNEA with friction) still tracks: the plant
    subtracts the same friction the reference's torque carries, and the motors give it."""
    arm = Arm.paper()
    rubbing = dynamics_of(arm, paper_dynamics(arm, viscous=2.0, coulomb=0.5))
    ref = _reference(T=0.8)
    kw = dict(joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    ff = simulate(rubbing, ref, SimulationSpec(feedforward=True), **kw)
    pd = simulate(rubbing, ref, SimulationSpec(), **kw)
    smooth = simulate(dynamics_of(arm, paper_dynamics(arm)), ref, SimulationSpec(feedforward=True), **kw)
    assert ff.max_position_error < 0.05 * pd.max_position_error and ff.saturation_time.max() == 0
    motors = [0, 2, 3, 4, 5]
    inner = slice(20, -20)  # away from the rests, where the sign of q̇ turns
    friction = (2.0 * ff.qd_ref + 0.5 * np.sign(ff.qd_ref))[inner][:, motors]
    extra = (ff.torque - smooth.torque)[inner][:, motors]
    assert np.abs(extra - friction).max() < 0.05 * np.abs(friction).max()


def test_post_failure_starts_at_the_seizure_in_the_references_state(dyn):
    ref = _reference(T=0.6, t_fail=0.3)
    angle = float(ref.q[-1, 1])
    r = simulate(dyn, ref, SimulationSpec(), joint=2, angle=angle, t_fail=0.3)
    k0 = int(np.argmax(ref.t >= 0.3 - 1e-12))
    assert r.t[0] == ref.t[k0] and np.array_equal(r.q[0], ref.q[k0]) and np.array_equal(r.qd[0], ref.qd[k0])
    assert r.t[-1] == pytest.approx(ref.t[-1]) and np.all(r.q[:, 1] == angle) and r.braked.all()


@pytest.mark.parametrize("change, key", [(dict(dyn="arm"), "dyn"), (dict(spec={}), "spec"), (dict(t_fail=9.0), "t_fail"),
                                         (dict(joint=7), "joint"), (dict(angle=math.nan), "angle")])
def test_bad_arguments_are_named(dyn, change, key):
    from robot.core.errors import InputError

    ref = _reference(T=0.2)
    kw = dict(dyn=dyn, reference=ref, spec=SimulationSpec(), joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    kw.update(change)
    with pytest.raises(InputError, match=key):
        simulate(kw.pop("dyn"), kw.pop("reference"), kw.pop("spec"), **kw)


def test_a_diverging_simulation_is_named_not_a_nan_error_elsewhere(dyn):
    """Gains far too stiff for the step blow the state up: the error says so and names the spec
    (it was an FK error on NaN naming ``q``)."""
    ref = _reference(T=0.4)
    spec = SimulationSpec(kp=1e12, kd=1e12, saturate=False)
    with pytest.raises(InputError, match="spec: the simulation diverged.*at a 1 ms step") as exc:
        simulate(dyn, ref, spec, joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    assert exc.value.argument == "spec"


def test_stiff_friction_is_integrated_stably_at_the_default_step():
    """Friction too stiff for an explicit step (the wrist's smoothed Coulomb sign, a large viscous
    term): semi-implicit Euler at 1 ms agrees with a fine step (it diverged, or chattered ~10x off)."""
    arm = Arm.paper()
    rubbing = dynamics_of(arm, paper_dynamics(arm, viscous=50.0, coulomb=2.0))
    ref = _reference(T=0.6)
    kw = dict(joint=2, angle=float(ref.q[0, 1]), t_fail=None)
    coarse = simulate(rubbing, ref, SimulationSpec(feedforward=True), **kw)
    fine = simulate(rubbing, ref, SimulationSpec(feedforward=True, step=2e-5), **kw)
    assert np.all(np.isfinite(coarse.q)) and np.all(np.isfinite(coarse.qd))
    assert coarse.max_attitude_error < 2 * fine.max_attitude_error + 1e-5
    assert np.abs(coarse.qd - fine.qd).max() < 0.02
