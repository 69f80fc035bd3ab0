"""The arm's pinocchio model against independent ones: its FK against the arm's own (the paper arm,
the PUMA preset, a joint counting the other way, a URDF arm); a planar two-link arm's RNEA against
the textbook closed form; the UR5's RNEA and brake holding torque against pinocchio's own URDF
model; the locked arm's reduced model against the full one on the free joints."""

import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from robot import Arm
from robot.core.errors import InputError
from robot.dynamics import DynamicsParams, LinkInertia, dynamics_of, paper_dynamics

UR5 = Path(__file__).resolve().parents[1] / "problems/urdf/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
G = np.array([0.0, 0.0, -9.81])
RNG = np.random.default_rng(20)


def _ur5():
    arm = Arm.from_urdf(UR5, tip_link="tool0", a_max=2, j_max=10)
    return arm, dynamics_of(arm, DynamicsParams(gravity=G))


def _arms():
    paper = Arm.paper()
    puma = Arm.preset("puma560")
    flipped = Arm.from_dh(_rows(paper), direction=[1, -1, 1, 1, -1, 1])
    return {"paper": paper, "puma560": puma, "direction -1": flipped}


def _rows(arm):
    d = arm.dh
    return [(d.a[k], d.alpha[k], d.d[k], d.offset[k]) for k in range(6)]


@pytest.mark.parametrize("name", ["paper", "puma560", "direction -1", "ur5 urdf"])
def test_the_models_fk_is_the_arms(name):
    if name == "ur5 urdf":
        arm, dyn = _ur5()
    else:
        arm = _arms()[name]
        dyn = dynamics_of(arm, paper_dynamics(arm))
    Q = RNG.uniform(-math.pi, math.pi, (20, 6))
    assert np.abs(dyn.tool_pose(Q) - arm.fk(Q)).max() < 1e-12


def test_a_joint_counting_the_other_way_turns_the_model_the_other_way():
    """The −1 joints really are reversed (the FK test above would pass trivially if both were)."""
    rows = _rows(Arm.paper())
    plain, flipped = Arm.from_dh(rows), Arm.from_dh(rows, direction=[1, -1, 1, 1, -1, 1])
    q = np.array([0.3, 0.4, -0.2, 0.5, 0.6, -0.7])
    qm = q * np.array([1, -1, 1, 1, -1, 1])
    dyn = dynamics_of(flipped, paper_dynamics(flipped))
    assert np.abs(dyn.tool_pose(q) - plain.fk(qm)).max() < 1e-12
    assert np.abs(dyn.tool_pose(q) - plain.fk(q)).max() > 1e-3


def _planar(l1=0.7, l2=0.5, m1=3.0, m2=2.0, lc1=0.3, lc2=0.2, i1=0.04, i2=0.02):
    """A 6R arm whose joints all turn about world z: links 1, 2 of lengths l1, l2 with masses at lc1,
    lc2 from their joints and isotropic inertias; links 3-6 massless (rotor inertia only)."""
    arm = Arm.from_dh([(l1, 0, 0), (l2, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0)], name="planar")
    links = [LinkInertia(m1, [-(l1 - lc1), 0, 0], np.eye(3) * i1, "link1"),
             LinkInertia(m2, [-(l2 - lc2), 0, 0], np.eye(3) * i2, "link2")]
    links += [LinkInertia(0.0, [0, 0, 0], np.zeros((3, 3)), f"link{k}") for k in range(3, 7)]
    params = DynamicsParams(links=tuple(links), gravity=np.array([0.0, -9.81, 0.0]), armature=[0, 0, 0.1, 0.1, 0.1, 0.1])
    return dynamics_of(arm, params), (l1, m1, m2, lc1, lc2, i1, i2)


def _two_link(q, qd, qdd, l1, m1, m2, lc1, lc2, i1, i2, g=9.81):
    """The textbook planar two-link arm (gravity along −y): τ = M(q)q̈ + C(q, q̇)q̇ + g(q)."""
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    m11 = m1 * lc1 ** 2 + i1 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2) + i2
    m12 = m2 * (lc2 ** 2 + l1 * lc2 * c2) + i2
    m22 = m2 * lc2 ** 2 + i2
    h = m2 * l1 * lc2 * s2
    g1 = (m1 * lc1 + m2 * l1) * g * math.cos(q[0]) + m2 * lc2 * g * math.cos(q[0] + q[1])
    g2 = m2 * lc2 * g * math.cos(q[0] + q[1])
    t1 = m11 * qdd[0] + m12 * qdd[1] - h * (2 * qd[0] * qd[1] + qd[1] ** 2) + g1
    t2 = m12 * qdd[0] + m22 * qdd[1] + h * qd[0] ** 2 + g2
    return np.array([t1, t2])


def test_planar_two_link_rnea_is_the_closed_form():
    dyn, p = _planar()
    for _ in range(10):
        q, qd, qdd = np.zeros(6), np.zeros(6), np.zeros(6)
        q[:2], qd[:2], qdd[:2] = RNG.uniform(-3, 3, 2), RNG.uniform(-2, 2, 2), RNG.uniform(-5, 5, 2)
        tau = dyn.rnea(q, qd, qdd, friction=False)
        assert np.abs(tau[:2] - _two_link(q[:2], qd[:2], qdd[:2], *p)).max() < 1e-9
        assert np.abs(tau[2:]).max() < 1e-9  # the massless links feel nothing while they stand still


def test_ur5_rnea_is_pinocchios_own_urdf_model():
    arm, dyn = _ur5()
    ref = pin.buildModelFromUrdf(str(UR5))
    assert ref.nq == 6
    ref.gravity = pin.Motion(G, np.zeros(3))
    data = ref.createData()
    for _ in range(10):
        q, qd, qdd = RNG.uniform(-3, 3, 6), RNG.uniform(-2, 2, 6), RNG.uniform(-5, 5, 6)
        assert np.abs(dyn.rnea(q, qd, qdd, friction=False) - pin.rnea(ref, data, q, qd, qdd)).max() < 1e-9


def test_ur5_brake_holds_what_a_static_rnea_of_the_urdf_model_needs():
    arm, dyn = _ur5()
    ref = pin.buildModelFromUrdf(str(UR5))
    ref.gravity = pin.Motion(G, np.zeros(3))
    data = ref.createData()
    q = np.array([0.4, -0.97, 1.2, -0.5, 0.8, 0.3])
    ld = dyn.lock(2, q[1])
    static = pin.rnea(ref, data, q, np.zeros(6), np.zeros(6))
    assert abs(ld.holding_torque(q[ld.free]) - static[1]) < 1e-9
    assert abs(static[1]) > 1.0  # the shoulder carries the arm: a test that can fail


def test_the_locked_models_rnea_is_the_full_models_on_the_free_joints():
    arm = Arm.paper()
    dyn = dynamics_of(arm, paper_dynamics(arm, gravity=G))
    for joint in (2, 5):
        ld = dyn.lock(joint, 0.7)
        for _ in range(5):
            q5, v5, a5 = RNG.uniform(-3, 3, 5), RNG.uniform(-2, 2, 5), RNG.uniform(-5, 5, 5)
            red = pin.rnea(ld.model, ld.data, q5, v5, a5)
            full = dyn.rnea(ld.expand(q5), ld.expand(v5, 0.0), ld.expand(a5, 0.0), friction=False)
            assert np.abs(red - full[ld.free]).max() < 1e-9
            assert np.abs(ld.rnea(q5, v5, a5) - full).max() < 1e-9


def test_a_calibrated_urdf_keeps_its_centres_of_mass(tmp_path):
    """A UR5 whose elbow axis is tilted by 1 mrad (a calibration): its DH origins lie far out along
    the nearly parallel axes, but each centre of mass is near its physical link, and the model's
    torques are pinocchio's own URDF model's."""
    text = UR5.read_text().replace('<origin rpy="0.0 0.0 0.0" xyz="0.0 -0.1197 0.425"/>',
                                   '<origin rpy="0.001 0.0 0.0" xyz="0.0 -0.1197 0.425"/>')
    assert text != UR5.read_text()
    f = tmp_path / "ur5_calibrated.urdf"
    f.write_text(text)
    arm = Arm.from_urdf(f, tip_link="tool0", a_max=2, j_max=10)
    assert np.abs(arm.dh.d).max() > 10.0                           # the DH origins are far out
    g = np.array([0.0, 0.0, -9.81])
    dyn = dynamics_of(arm, DynamicsParams(gravity=g))
    ref = pin.buildModelFromUrdf(str(f))
    ref.gravity = pin.Motion(g, np.zeros(3))
    data = ref.createData()
    idx = [ref.joints[ref.getJointId(n)].idx_q for n in arm.joint_names]
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, v, a = rng.uniform(-3, 3, (3, 6))
        Q, V, A = np.zeros(ref.nq), np.zeros(ref.nv), np.zeros(ref.nv)
        Q[idx], V[idx], A[idx] = q, v, a
        np.testing.assert_allclose(dyn.rnea(q, v, a), pin.rnea(ref, data, Q, V, A)[idx], rtol=0, atol=1e-9)


def test_huge_inertias_are_judged_without_overflow():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        LinkInertia(1.0, [0, 0, 0], np.diag([1e308, 1e308, 1e308]))
        with pytest.raises(InputError, match="triangle"):
            LinkInertia(1.0, [0, 0, 0], np.diag([1e306, 1e306, 1e308]))
