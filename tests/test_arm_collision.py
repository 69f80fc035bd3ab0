"""Whole-arm clearance (robot.bodies, robot.arm_collision, robot.segments) and the certified swept
check between samples (planner.verify_clearance), against distances worked out by hand.

Primitive pairs are placed in the local frame of one arm body (link 2 of the paper arm, a capsule
along its frame's −x axis from −a2 to 0; or the gripper on the tool frame), at seeded random joint
angles, so the analytic distance is the same whatever the pose: ArmScene must find it through the
link frames, and the pair function (robot.collision.pair.pair_distance) on the same world shapes.
Certified distances are exact to ClearanceOptions.tol (1e-9 m): compared at TOL = 1e-9 m.
"""

from __future__ import annotations

import math
import tomllib
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest

from planner.problem.scenes import arm_scene
from robot import Arm
from robot.collision.bodies import TOOL_FRAME, ArmBodies, LinkBody
from robot.collision.clearance import ArmScene, lever_arms
from robot.collision.pair import ClearanceOptions, Solid, pair_distance
from robot.collision.segments import closest_points
from robot.collision.shapes import Body, Shape
from robot.core.errors import InputError

from .conftest import ROOT
from .test_collision import rot, tr  # the same pose helpers

TOL = 1e-9
ARM = Arm.paper()
A2 = 0.985  # the paper arm's a2: link 2 is the segment from (−A2, 0, 0) to 0 in frame 2
R2 = 0.05  # link 2's radius in these tests
OPT = ClearanceOptions()


def seg_pose(p0, p1) -> tuple[float, np.ndarray]:
    """Length and pose (z along p0 → p1, centred) of a capsule around the segment p0–p1."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    z = (p1 - p0) / np.linalg.norm(p1 - p0)
    x = np.cross(z, [0.3, 0.5, 0.7])
    x /= np.linalg.norm(x)
    c = 0.5 * (p0 + p1)
    return float(np.linalg.norm(p1 - p0)), tr(c[0], c[1], c[2], R=np.column_stack([x, np.cross(z, x), z]))


def capsule(p0, p1, r, pose=None, name="cap") -> Shape:
    length, T = seg_pose(p0, p1)
    return Shape.capsule(r, length, (np.eye(4) if pose is None else pose) @ T, name)


def box(lo, hi, pose=None, name="box") -> Shape:
    """The axis-aligned box [lo, hi] of the local frame, placed by ``pose``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return Shape.box(hi - lo, (np.eye(4) if pose is None else pose) @ tr(*(0.5 * (lo + hi))), name)


def hull_of_box(lo, hi, pose=None, name="hull") -> Shape:
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return Shape.convex(corners, pose, name)


def ref_segment_distance(p0, p1, q0, q1) -> float:
    """min |p(s) − q(t)| over s, t ∈ [0, 1], independently of robot.segments and exactly: the
    minimiser of the convex quadratic is its interior stationary point or an edge's clamped 1-D
    minimiser, each found in rational arithmetic (the floats are exact rationals), then measured."""
    P0, P1, Q0, Q1 = ([Fraction(float(c)) for c in x] for x in (p0, p1, q0, q1))
    dot = lambda x, y: sum(a * b for a, b in zip(x, y))
    u, v, w = [b - a for a, b in zip(P0, P1)], [b - a for a, b in zip(Q0, Q1)], [a - b for a, b in zip(P0, Q0)]
    a, b, e, c, f = dot(u, u), dot(u, v), dot(v, v), dot(u, w), dot(v, w)
    clamp = lambda x: min(Fraction(1), max(Fraction(0), x))
    cands = []
    den = a * e - b * b
    if den != 0:
        s, t = (b * f - c * e) / den, (a * f - b * c) / den
        if 0 <= s <= 1 and 0 <= t <= 1:
            cands.append((s, t))
    for s in (Fraction(0), Fraction(1)):
        cands.append((s, clamp((f + s * b) / e) if e else Fraction(0)))
    for t in (Fraction(0), Fraction(1)):
        cands.append((clamp((t * b - c) / a) if a else Fraction(0), t))
    sq = min(sum((wi + s * ui - t * vi) ** 2 for wi, ui, vi in zip(w, u, v)) for s, t in cands)
    return math.sqrt(sq)


# ------------------------------------------------------------------------------------------------
# robot.segments
# ------------------------------------------------------------------------------------------------

def test_segment_closest_points_match_brute_candidates():
    rng = np.random.default_rng(1)
    for n in range(3000):
        p0, p1, q0, q1 = rng.normal(size=(4, 3))
        if n % 4 == 1:  # parallel and nearly parallel
            q1 = q0 + (p1 - p0) * rng.uniform(-2, 2) + rng.normal(size=3) * 10.0 ** -rng.integers(6, 16)
        elif n % 4 == 2:  # degenerate: a point
            q1 = q0.copy()
        elif n % 4 == 3:  # collinear
            q0, q1 = p0 + (p1 - p0) * rng.uniform(-2, 2), p0 + (p1 - p0) * rng.uniform(-2, 2)
        d, cp, cq = closest_points(p0, p1, q0, q1)
        assert d == pytest.approx(ref_segment_distance(p0, p1, q0, q1), abs=1e-9), n
        assert np.linalg.norm(cp - cq) == d
        for c, a, b in ((cp, p0, p1), (cq, q0, q1)):  # the points lie on their segments
            L = np.linalg.norm(b - a)
            assert np.linalg.norm(c - a) + np.linalg.norm(c - b) <= L + 1e-9


# ------------------------------------------------------------------------------------------------
# primitives through ArmScene (link 2 of the paper arm) and through the pair function
# ------------------------------------------------------------------------------------------------

#: (case, world shape from the frame-2 pose F, exact signed distance). Link 2: segment (−A2, 0, 0)–0, radius R2.
LINK_CASES = [
    ("capsule parallel", lambda F: capsule([-0.8, 0.2, 0], [-0.3, 0.2, 0], 0.03, F), 0.2 - R2 - 0.03),
    ("capsule collinear end to end", lambda F: capsule([0.1, 0, 0], [0.4, 0, 0], 0.03, F), 0.1 - R2 - 0.03),
    ("capsule parallel beyond the end", lambda F: capsule([0.3, 0.4, 0], [0.6, 0.4, 0], 0.03, F), 0.5 - R2 - 0.03),
    ("capsule skew", lambda F: capsule([-0.5, 0.25, -0.4], [-0.5, 0.25, 0.4], 0.03, F), 0.25 - R2 - 0.03),
    ("capsule skew oblique", lambda F: capsule([-0.7, 0.25, -0.2], [-0.3, 0.25, 0.2], 0.03, F), 0.25 - R2 - 0.03),
    ("capsule skew end to end", lambda F: capsule([0.1, 0.2, 0.3], [0.1, 0.2, 0.9], 0.03, F), math.sqrt(0.14) - R2 - 0.03),
    ("capsule crossing", lambda F: capsule([-0.5, 0, -0.4], [-0.5, 0, 0.4], 0.03, F), -(R2 + 0.03)),
    ("capsule penetrating", lambda F: capsule([-0.5, 0.05, -0.4], [-0.5, 0.05, 0.4], 0.03, F), 0.05 - R2 - 0.03),
    ("capsule overlapping collinear", lambda F: capsule([-0.2, 0, 0], [0.4, 0, 0], 0.03, F), -(R2 + 0.03)),
    ("sphere beside", lambda F: Shape.sphere(0.04, F @ tr(-0.5, 0.3, 0)), 0.3 - R2 - 0.04),
    ("sphere beyond the end", lambda F: Shape.sphere(0.04, F @ tr(0.2, 0.1, 0.2)), 0.3 - R2 - 0.04),
    ("sphere centred on the axis", lambda F: Shape.sphere(0.04, F @ tr(-0.5, 0, 0)), -(R2 + 0.04)),
    ("sphere centred on the end", lambda F: Shape.sphere(0.04, F @ tr(0, 0, 0)), -(R2 + 0.04)),
    ("sphere penetrating", lambda F: Shape.sphere(0.04, F @ tr(-0.5, 0.06, 0)), 0.06 - R2 - 0.04),
    ("box face", lambda F: box([-0.7, 0.3, -0.1], [-0.3, 0.5, 0.1], F), 0.3 - R2),
    ("box edge along the link", lambda F: box([-0.7, 0.2, 0.1], [-0.3, 0.4, 0.3], F), math.hypot(0.2, 0.1) - R2),
    ("box edge across the end", lambda F: box([0.1, 0.2, -0.1], [0.3, 0.4, 0.1], F), math.hypot(0.1, 0.2) - R2),
    ("box corner", lambda F: box([0.1, 0.2, 0.15], [0.3, 0.4, 0.35], F), math.sqrt(0.01 + 0.04 + 0.0225) - R2),
    ("box rotated, edge on", lambda F: Shape.box([0.1, 0.1, 0.4], F @ tr(-0.5, 0.2 + 0.05 * math.sqrt(2), 0, R=rot("z", math.pi / 4))),
     0.2 - R2),
    ("box penetrating shallow", lambda F: box([-0.7, 0.02, -0.2], [-0.3, 0.3, 0.2], F), 0.02 - R2),
    ("box penetrating deep", lambda F: box([-0.6, -0.1, -0.15], [-0.4, 0.2, 0.15], F), -0.15),
    ("hull face", lambda F: hull_of_box([-0.7, 0.3, -0.1], [-0.3, 0.5, 0.1], F), 0.3 - R2),
    ("hull edge", lambda F: hull_of_box([0.1, 0.2, -0.1], [0.3, 0.4, 0.1], F), math.hypot(0.1, 0.2) - R2),
    ("hull corner", lambda F: hull_of_box([0.1, 0.2, 0.15], [0.3, 0.4, 0.35], F), math.sqrt(0.0725) - R2),
    ("hull penetrating", lambda F: hull_of_box([-0.6, -0.1, -0.15], [-0.4, 0.2, 0.15], F), -0.15),
]

QS = np.random.default_rng(5).uniform(-math.pi, math.pi, (3, 6))


def link2_scene(world: Shape | list[Shape]) -> ArmScene:
    bodies = ArmBodies.capsules(ARM, [0, R2, 0, 0, 0, 0])
    shapes = (world,) if isinstance(world, Shape) else tuple(world)
    return ArmScene(ARM, bodies, [Body("obstacle:o", shapes)])


@pytest.mark.parametrize("case, make, exact", LINK_CASES, ids=[c[0] for c in LINK_CASES])
def test_link_capsule_against_primitives(case, make, exact):
    for q in QS:
        F2 = ARM.link_frames(q)[2]
        shape = make(F2)
        c = link2_scene(shape).clearance(q)
        assert c.distance[0] == pytest.approx(exact, abs=TOL), (case, q)
        hit = c.closest[0]
        assert hit is not None and hit.certified and (hit.body_a, hit.body_b) == ("link2", "obstacle:o")
        if exact > 0:  # the points are on the shapes and that far apart
            assert np.linalg.norm(hit.point_b - hit.point_a) == pytest.approx(exact, abs=1e-6)
        # the pair function on the same world shapes (link 2 built here, not by ArmBodies)
        link = capsule([-A2, 0, 0], [0, 0, 0], R2, F2)
        for A, B in ((link, shape), (shape, link)):
            d, *_, ok = pair_distance(Solid(A, "a"), Solid(B, "b"), OPT)
            assert ok and d == pytest.approx(exact, abs=TOL), (case, q)


#: (case, world shape from the tool pose T, exact distance) against a gripper box of half extents
#: (0.02, 0.03, 0.05) or a gripper sphere of radius 0.03, both at the tool frame's origin.
GRIPPER_BOX = Shape.box([0.04, 0.06, 0.1], name="finger")
GRIPPER_SPHERE = Shape.sphere(0.03, name="ball")
GRIPPER_CASES = [
    ("box-box face", GRIPPER_BOX, lambda T: box([-0.1, 0.13, -0.1], [0.1, 0.23, 0.1], T), 0.1),
    ("box-box corner", GRIPPER_BOX, lambda T: box([0.05, 0.06, 0.08], [0.15, 0.16, 0.18], T), math.sqrt(3 * 0.03**2)),
    ("box-box edge on face", GRIPPER_BOX, lambda T: Shape.box([0.1, 0.1, 0.1], T @ tr(0, 0, 0.15 + 0.05 * math.sqrt(2),
                                                                                        R=rot("x", math.pi / 4))), 0.1),
    ("box-box penetrating", GRIPPER_BOX, lambda T: box([-0.1, 0.02, -0.2], [0.1, 0.2, 0.2], T), -0.01),
    ("box-hull corner", GRIPPER_BOX, lambda T: hull_of_box([0.05, 0.06, 0.08], [0.15, 0.16, 0.18], T), math.sqrt(3 * 0.03**2)),
    ("sphere-box face", GRIPPER_SPHERE, lambda T: box([-0.1, 0.1, -0.1], [0.1, 0.2, 0.1], T), 0.07),
    ("sphere-box corner", GRIPPER_SPHERE, lambda T: box([0.05, 0.06, 0.08], [0.15, 0.16, 0.18], T), math.sqrt(0.0125) - 0.03),
    ("sphere-box centre inside", GRIPPER_SPHERE, lambda T: box([-0.1, -0.02, -0.1], [0.1, 0.2, 0.1], T), -0.05),
    ("sphere-capsule", GRIPPER_SPHERE, lambda T: capsule([-0.2, 0.1, 0.0], [0.2, 0.1, 0.0], 0.02, T), 0.1 - 0.05),
]


@pytest.mark.parametrize("case, grip, make, exact", GRIPPER_CASES, ids=[c[0] for c in GRIPPER_CASES])
def test_gripper_on_the_tool_frame_against_primitives(case, grip, make, exact):
    arm = Arm.from_dh([(float(ARM.dh.a[i]), float(ARM.dh.alpha[i]), float(ARM.dh.d[i])) for i in range(6)],
                      tool=tr(0.01, -0.02, 0.15, R=rot("x", 0.3)), base=tr(0.1, 0.2, 0.3, R=rot("z", 0.4)))
    bodies = ArmBodies((LinkBody("gripper", TOOL_FRAME, (grip,)),), frozenset(), "gripper")
    for q in QS:
        T = arm.fk(q)
        shape = make(T)
        c = ArmScene(arm, bodies, [Body("obstacle:o", (shape,))]).clearance(q)
        assert c.distance[0] == pytest.approx(exact, abs=TOL), (case, q)
        g = Shape(grip.kind, grip.name, T @ grip.pose, grip.extents, grip.radius, grip.length)
        d, *_, ok = pair_distance(Solid(g, "gripper"), Solid(shape, "o"), OPT)
        assert ok and d == pytest.approx(exact, abs=TOL), case


# ------------------------------------------------------------------------------------------------
# self-collision
# ------------------------------------------------------------------------------------------------

FOLD = np.array([0.3, 0.2, math.pi / 2, 0.0, 0.0, 0.0])  # link 4 back along link 2, link 6 back along link 4


def test_paper_arm_folding_link6_onto_link2_is_a_self_collision():
    F = ARM.link_frames(FOLD)
    # link 6 (o5 → o6) lies on link 2 (o1 → o2): the fold this test is about
    assert ref_segment_distance(F[1, :3, 3], F[2, :3, 3], F[5, :3, 3], F[6, :3, 3]) < 1e-12
    scene = ArmScene(ARM, ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03]))
    assert set(scene.pairs) == {("link2", "link6")}
    c = scene.clearance(FOLD)
    assert c.distance[0] == pytest.approx(-(0.05 + 0.03), abs=TOL)
    assert c.labels == ("link2 ↔ link6",) and not scene.valid(FOLD)


def test_self_distance_is_the_segments_distance_at_random_configurations():
    scene = ArmScene(ARM, ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03]))
    Q = np.random.default_rng(2).uniform(-math.pi, math.pi, (200, 6))
    c = scene.clearance(Q)
    F = ARM.link_frames(Q)
    for n in range(len(Q)):
        exact = ref_segment_distance(F[n, 1, :3, 3], F[n, 2, :3, 3], F[n, 5, :3, 3], F[n, 6, :3, 3]) - 0.08
        assert c.distance[n] == pytest.approx(exact, abs=TOL)


def test_adjacent_links_never_count_and_allowed_pairs_are_skipped():
    far = Body("obstacle:far", (Shape.sphere(0.1, tr(5, 5, 5), "far"),))
    # links 2 and 4 overlap all along at the fold, and links 4 and 6 too: adjacent, never counted
    scene = ArmScene(ARM, ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0]), [far])
    assert ("link2", "link4") not in scene.pairs and ("link4", "link2") not in scene.pairs
    assert scene.clearance(FOLD).labels == ("link2 ↔ obstacle:far",) and scene.valid(FOLD)
    bodies = ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03])
    assert {frozenset(("link2", "link4")), frozenset(("link4", "link6"))} <= bodies.allowed
    for allowed in (("link2", "link6"), ("link6.d", "link2.a")):  # by body or by shape name
        scene = ArmScene(ARM, bodies.allowing([allowed]), [far])
        assert scene.pairs == (("link2", "obstacle:far"), ("link4", "obstacle:far"), ("link6", "obstacle:far"))
        c = scene.clearance(FOLD)
        assert c.distance[0] > 4 and scene.valid(FOLD)


# ------------------------------------------------------------------------------------------------
# the swept check between samples
# ------------------------------------------------------------------------------------------------

THETA_P = 0.4  # the plate's angle about the base axis


def plate_problem(z: float = 0.0, radii=(0, 20, 0, 0, 0, 0)):
    """Paper case 1 with link 2 a 20 mm capsule, a 10 mm cube gripper, a far target, min_clearance
    10 mm and a 1 mm plate standing radially (x: 0.3 … 0.9 m from the base axis) at THETA_P, z ± 0.2 m."""
    from planner.problem.loader import problem_from_dict

    src = ROOT / "problems" / "paper_case1.toml"
    data = tomllib.loads(src.read_text())
    data["robot"]["geometry"] = {"link_radius_mm": list(radii)}
    data["robot"]["limits"] = {"j_max_deg_s3": 1}  # so that a 1.2 s step's Taylor midpoint is within 1 mm
    data["envelope"]["min_clearance_mm"] = 10
    c, s = math.cos(THETA_P), math.sin(THETA_P)
    data["geometry"] = {
        "gripper": [{"kind": "box", "name": "finger", "size_mm": [10, 10, 10]}],
        "target": [{"kind": "box", "name": "far", "size_mm": [10, 10, 10], "position_mm": [-2000, -2000, 0]}],
        "obstacles": [{"kind": "box", "name": "plate", "size_mm": [600, 1, 400], "position_mm": [600 * c, 600 * s, 1000 * z],
                       "euler_zyx_deg": [math.degrees(THETA_P), 0, 0]}],
    }
    return problem_from_dict(data, source=str(src), base_dir=src.parent)


def sweep_joint1(theta0: float, v: float, a: float, jerk: float, h: float, n: int):
    """Samples t_k = k h of joint 1 moving as the cubic θ0 + v t + a t²/2 + jerk t³/6 (so q̇, q̈,
    q⃛ are exactly consistent with each other and with any jerk limit ≥ |jerk|), the other joints at 0."""
    from planner.core.trajectory import JointTrajectory

    t = np.arange(n) * h
    q, qd, qdd, qddd = (np.zeros((n, 6)) for _ in range(4))
    q[:, 0] = theta0 + v * t + a * t**2 / 2 + jerk * t**3 / 6
    qd[:, 0] = v + a * t + jerk * t**2 / 2
    qdd[:, 0] = a + jerk * t
    qddd[:, 0] = jerk
    return JointTrajectory(t, q, qd, qdd, qddd, phase=np.full(n, "line", dtype="<U16"))


#: (θ0, v, a, jerk, h): three samples, joint 1 crossing THETA_P between samples 1 and 2, within
#: the arm's limits (v 30°/s, a 60°/s², jerk 1°/s³ as plate_problem sets); the second has q̈, q⃛ ≠ 0.
SWEEPS = [(THETA_P - 0.9, 0.5, 0.0, 0.0, 1.2), (THETA_P - 0.6, 0.2, 0.12, 0.5 * math.radians(1.0), 1.2)]


@pytest.mark.parametrize("sweep", SWEEPS)
def test_swept_check_catches_a_thin_plate_between_two_samples(sweep):
    from planner.verify.clearance import swept_clearance

    problem = plate_problem()
    tr_ = sweep_joint1(*sweep, n=3)
    assert tr_.q[1, 0] < THETA_P - 0.1 and tr_.q[2, 0] > THETA_P + 0.1
    crossing = float(np.interp(THETA_P, tr_.q[:, 0], tr_.t)) if sweep[2] == 0 else None
    scene = arm_scene(problem)
    d = scene.clearance(tr_.q).distance
    need = problem.clearance.min_clearance
    assert np.all(d >= need) and need == pytest.approx(0.01)  # every sample is clear
    rep = swept_clearance(problem, tr_, np.arange(3), need, scene)
    assert rep.sample_min == pytest.approx(d.min()) and rep.sample_min >= need
    assert rep.swept_min < 0 and rep.swept_pair == "link2 ↔ obstacle:plate"
    assert tr_.t[1] < rep.swept_time < tr_.t[2]
    if crossing is not None:
        assert abs(rep.swept_time - crossing) < 0.05
    # the reported time is inside the plate: the configuration there penetrates it
    t = rep.swept_time
    q = np.zeros(6)
    q[0] = sweep[0] + sweep[1] * t + sweep[2] * t**2 / 2 + sweep[3] * t**3 / 6
    assert scene.clearance(q).distance[0] < 0
    # moved out of the way (0.35 m down), the same motion passes, after refining
    low = plate_problem(z=-0.35)
    rep = swept_clearance(low, tr_, np.arange(3), need, arm_scene(low))
    assert rep.swept_min >= need and rep.refined >= 1 and rep.certified


def test_verify_names_the_pair_the_time_and_the_depth_between_samples():
    from planner.verify.acceptance import _clearance

    problem = plate_problem()
    tr_ = sweep_joint1(*SWEEPS[0], n=3)
    fig: dict[str, float] = {}
    fails, warnings, _pair = _clearance(problem, tr_, fig, None)
    assert len(fails) == 1 and not warnings
    msg = fails[0]
    assert msg.startswith("link2 ↔ obstacle:plate penetrate by ") and "between the samples, at t = 1.8" in msg, msg
    assert "on the motion interpolated between them" in msg  # measured there, not a bound
    assert "(min_clearance 10.00 mm)" in msg
    assert fig["clearance_min"] < 0 and 1.2 < fig["clearance_min_time"] < 2.4
    fails, _, _pair = _clearance(plate_problem(z=-0.35), tr_, {}, None)
    assert fails == []


def test_halving_stops_at_max_depth_and_returns_the_deepest_bound(monkeypatch):
    """A distance that stays exactly what it is at the samples cannot be certified 1e-7 m below it
    (the bound is the samples' less the speed bound times half an interval): the halving stops after
    MAX_DEPTH levels, having measured every midpoint (the interval's middle twice, on each sample's
    polynomial: 2^MAX_DEPTH in all), and returns the bound of a deepest interval — as "not proved",
    never as a shortfall. Joint 1 turns link 2 under a ball on its axis: the distance is constant."""
    from planner.verify import clearance as vc

    arm = Arm.paper(j_max=np.radians(1.0))
    scene = ArmScene(arm, ArmBodies.capsules(arm, [0, 0.02, 0, 0, 0, 0]), [Body("obstacle:ball", (Shape.sphere(0.1, tr(0, 0, 0.5)),))])
    tr_ = sweep_joint1(0.0, 0.5, 0.0, 0.0, 0.01, 2)
    d = 0.5 - 0.1 - 0.02
    assert scene.clearance(tr_.q).distance == pytest.approx([d, d], abs=TOL)
    calls: list[int] = []
    real = vc._Sweep.points
    monkeypatch.setattr(vc._Sweep, "points", lambda self, tr_, bs, ss: calls.extend(bs) or real(self, tr_, bs, ss))
    problem = SimpleNamespace(arm=arm)
    rep = vc.swept_clearance(problem, tr_, np.arange(2), d - 1e-7, scene)
    assert len(calls) == 2**vc.MAX_DEPTH and rep.refined == 1
    assert rep.shortfall is None and rep.unproved is not None and rep.measured_min == pytest.approx(d, abs=TOL)
    S = vc._Sweep(problem, scene).speed(vc._speed_bounds(tr_, 0, arm.j_max))
    assert S > 0.1
    leaf = d - 0.5 * S * 0.01 / 2**vc.MAX_DEPTH  # a deepest interval's bound, from exact distances
    taylor = float(arm.j_max @ lever_arms(arm, scene.bodies).sum(axis=1)) * 0.01**3 / 6  # the midpoints' allowance
    assert leaf - taylor <= rep.swept_min <= leaf
    assert 0 < rep.swept_time < 0.01


# ------------------------------------------------------------------------------------------------
# URDF bodies
# ------------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ur5():
    from planner.problem.loader import problem_from_dict

    src = ROOT / "problems" / "ur5_urdf_lock2.toml"
    data = tomllib.loads(src.read_text())
    data["robot"]["geometry"] = {"source": "urdf"}
    return problem_from_dict(data, source=str(src), base_dir=src.parent)


def _ur5_placed():
    """The UR5 of problems/ur5_urdf_lock2.toml placed by a base transform, with an extra tool."""
    path = ROOT / "problems" / "urdf" / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
    return Arm.from_urdf(path, tip_link="tool0", base=tr(0.3, -0.2, 0.5, R=rot("z", 0.7) @ rot("x", 0.2)), tool=tr(0, 0, 0.1))


@pytest.mark.parametrize("placed", [False, True], ids=["problem", "base and tool"])
def test_urdf_bodies_follow_the_urdf_link_frames(ur5, placed):
    import trimesh

    arm = _ur5_placed() if placed else ur5.arm
    chain = arm.urdf
    bodies = ArmBodies.from_urdf(arm) if placed else arm_scene(ur5).bodies
    assert bodies.source == "urdf"
    collision = [g for g in chain.geometry if g.role == "collision"]
    assert sorted(b.name for b in bodies.bodies) == sorted({g.link for g in collision})
    Q = np.vstack([np.zeros(6), np.random.default_rng(3).uniform(-math.pi, math.pi, (6, 6))])
    P = bodies.poses(arm, Q)  # (N, n_bodies, 4, 4) in the world
    world = tr(0.3, -0.2, 0.5, R=rot("z", 0.7) @ rot("x", 0.2)) if placed else np.eye(4)  # T_world_base_link
    U = world @ chain.frames(Q)  # the URDF chain's own frames, in the world
    assert np.abs(arm.fk(Q) - U[:, 6] @ chain.fixed[6] @ (tr(0, 0, 0.1) if placed else np.eye(4))).max() < 1e-12
    for b, body in enumerate(bodies.bodies):
        elements = [g for g in collision if g.link == body.name]
        assert len(elements) == len(body.shapes)
        k, T_k_link = chain.link_frames[body.name]
        assert body.frame == k
        for g, s in zip(elements, body.shapes):
            if g.kind == "mesh":  # the hull's vertices are the file's vertices, scaled
                V = np.asarray(trimesh.load(g.filename, force="mesh").vertices) * np.asarray(g.size)
                gap = np.abs(s.vertices[:, None, :] - V[None]).max(axis=2).min(axis=1)
                assert gap.max() < 1e-12
                pts = s.vertices[:: max(1, len(s.vertices) // 20)]
            else:
                pts = np.zeros((1, 3))
            ph = np.hstack([pts, np.ones((len(pts), 1))])
            ours = np.einsum("nij,pj->npi", P[:, b] @ s.pose, ph)
            theirs = np.einsum("nij,pj->npi", U[:, k] @ T_k_link @ g.origin, ph)
            assert np.abs(ours - theirs).max() < 1e-9, body.name


UR5_Q = {"zero": [0, 0, 0, 0, 0, 0], "start": [95.4, -55.6, -25.8, -1.7, 42.4, -105.4], "goal": [84.0, -49.2, -47.6, 7.3, 60.9, -119.0],
         "upright": [0, -90, 0, -90, 0, 0], "elbow up": [0, -90, 90, -90, -90, 0], "reach": [45, -45, 45, -90, 90, 30]}


def test_no_self_collision_of_the_ur5_at_ordinary_configurations(ur5):
    scene = arm_scene(ur5)
    names = [b.name for b in scene.bodies.bodies]
    assert {("upper_arm_link", "wrist_1_link"), ("forearm_link", "wrist_2_link"), ("wrist_1_link", "wrist_3_link"),
            ("base_link", "upper_arm_link")} <= set(scene.pairs)  # meshes: not joined by the DH model's zero-length link 1
    for what, q in UR5_Q.items():
        c = scene.clearance(np.radians(q))
        assert c.distance[0] > 0.005 and c.certified, (what, c.labels)
    assert len(names) == 8


# ------------------------------------------------------------------------------------------------
# lever arms
# ------------------------------------------------------------------------------------------------

def _probe_points(s: Shape, rng) -> np.ndarray:
    """Points of a shape (its frame): the core's extreme points pushed out by the radius."""
    if s.kind == "box":
        assert s.extents is not None
        P = 0.5 * np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s.extents
    elif s.kind == "convex":
        P = np.asarray(s.vertices)
    else:
        half = 0.5 * s.length if s.kind in ("capsule", "cylinder") else 0.0
        u = rng.normal(size=(64, 3))
        u /= np.linalg.norm(u, axis=1)[:, None]
        ends = np.array([[0, 0, -half], [0, 0, half]])
        P = (ends[:, None, :] + s.radius * u[None]).reshape(-1, 3)
    return P @ s.pose[:3, :3].T + s.pose[:3, 3]


def _arms():
    ur5_dh = [(0, math.pi / 2, 0.089159), (-0.425, 0, 0), (-0.39225, 0, 0), (0, math.pi / 2, 0.10915), (0, -math.pi / 2, 0.09465),
              (0, 0, 0.0823)]
    odd = [(0.1, 0.3, 0.2), (0.4, -0.7, 0.05), (0.05, 1.1, -0.3), (0.2, 0.4, 0.35), (0.03, -1.3, 0.1), (0.07, 0.2, 0.15)]
    tool = tr(0.02, 0.05, 0.12, R=rot("y", 0.5))
    grip = Body("gripper", (Shape.box([0.04, 0.2, 0.05], tr(0, 0.1, 0.02), "finger"), Shape.sphere(0.03, tr(0, 0.2, 0), "tip")))
    yield "paper", ARM, ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03]).with_gripper(grip)
    ur = Arm.from_dh(ur5_dh, tool=tool)
    yield "ur5 dh", ur, ArmBodies.capsules(ur, [0.06, 0.05, 0.04, 0.04, 0.04, 0.035]).with_gripper(grip)
    general = Arm.from_dh(odd, tool=tool, base=tr(0.3, -0.2, 0.1, R=rot("x", 0.3)), direction=[1, -1, 1, 1, -1, 1])
    yield "general", general, ArmBodies.capsules(general, [0.05, 0.04, 0.03, 0.03, 0.02, 0.02]).with_gripper(grip)
    ur = _ur5_placed()
    yield "ur5 urdf", ur, ArmBodies.from_urdf(ur).with_gripper(grip)


@pytest.mark.parametrize("which", ["paper", "ur5 dh", "general", "ur5 urdf"])
def test_lever_arms_bound_every_body_point_speed(which):
    name, arm, bodies = next(a for a in _arms() if a[0] == which)
    rng = np.random.default_rng(4)
    L = lever_arms(arm, bodies)
    pts = [np.vstack([_probe_points(s, rng) for s in b.shapes]) for b in bodies.bodies]
    eps = 1e-6
    worst = np.zeros_like(L)  # per joint alone: the fastest probe point, rad/s → m/s
    for _ in range(60):
        q = rng.uniform(-math.pi, math.pi, 6)
        qd = rng.normal(size=6) * rng.uniform(0.1, 2.0, 6)
        for dq in [qd] + [np.eye(6)[j] for j in range(6)]:
            Pp, Pm = bodies.poses(arm, q + eps * dq)[0], bodies.poses(arm, q - eps * dq)[0]
            for b, P in enumerate(pts):
                ph = np.hstack([P, np.ones((len(P), 1))])
                v = np.linalg.norm((ph @ Pp[b].T - ph @ Pm[b].T)[:, :3], axis=1) / (2 * eps)
                assert v.max() <= np.abs(dq) @ L[:, b] * (1 + 1e-6) + 1e-9, (name, bodies.bodies[b].name)
                if np.count_nonzero(dq) == 1:
                    j = int(np.flatnonzero(dq)[0])
                    worst[j, b] = max(worst[j, b], v.max())
    assert np.all((L == 0) == (worst == 0)), name  # a lever arm exactly where the joint moves the body


def test_lever_arms_are_tight_along_and_next_to_the_axes():
    """The paper arm: link 6 lies on joint 6's axis (it moves its points only by its radius), link 2
    is a2 + r from joint 2's and from joint 1's axis (the double-counted bound says 2 a2 + r)."""
    bodies = ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03])
    L = lever_arms(ARM, bodies)
    i2, i4, i6 = (bodies.names.index(n) for n in ("link2", "link4", "link6"))
    assert L[1, i2] == pytest.approx(A2 + 0.05, abs=1e-12)
    assert L[0, i2] == pytest.approx(A2 + 0.05, abs=1e-12)
    assert L[5, i6] == pytest.approx(0.03, abs=1e-12)
    assert L[4, i6] == pytest.approx(0.382 + 0.03, abs=1e-12)
    assert L[3, i4] == pytest.approx(0.04, abs=1e-12)  # link 4 lies along joint 4's axis
    assert np.all(L[:, i2][2:] == 0) and np.all(L[4:, i4] == 0)


# ------------------------------------------------------------------------------------------------
# culling: never skips a pair closer than the best so far
# ------------------------------------------------------------------------------------------------

def mixed_scene() -> ArmScene:
    rng = np.random.default_rng(8)
    grip = Body("gripper", (Shape.box([0.04, 0.2, 0.05], tr(0, 0.1, 0.02), "finger"),
                            Shape.cylinder(0.03, 0.1, tr(0, -0.05, 0.05, R=rot("x", 1.0)), "wrist"),
                            hull_of_box([-0.03, -0.03, -0.2], [0.03, 0.03, 0.0], tr(R=rot("y", 0.3)), "palm")))
    bodies = ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03]).with_gripper(grip)
    world = []
    for n in range(14):
        x, y, z = rng.uniform([-1.5, -1.5, -1.0], [1.5, 1.5, 1.0])
        T = tr(x, y, z, R=rot("z", rng.uniform(0, 6)) @ rot("x", rng.uniform(0, 6)))
        kind = n % 5
        size = rng.uniform(0.03, 0.4, 3)
        shape = (Shape.box(size, T, f"s{n}") if kind == 0 else Shape.sphere(size[0], T, f"s{n}") if kind == 1 else
                 Shape.cylinder(size[0], size[1], T, f"s{n}") if kind == 2 else Shape.capsule(size[0] / 3, size[1], T, f"s{n}")
                 if kind == 3 else Shape.convex(rng.normal(size=(12, 3)) * size, T, f"s{n}"))
        world.append(Body(f"obstacle:o{n}", (shape,)))
    return ArmScene(ARM, bodies, world)


def brute(scene: ArmScene, q) -> list[tuple[float, bool]]:
    """Every counted pair measured by the pair function, in the order of scene._pairs."""
    T, _ = scene._placed(q)
    parts, n = scene._arm + scene._world, len(scene._arm)
    out = []
    for i, j in scene._pairs:
        A = Solid(parts[i].solid.shape, "a")
        A.place(T[0, i])
        B = Solid(parts[j].solid.shape, "b")
        if j < n:
            B.place(T[0, j])
        d, *_, ok = pair_distance(A, B, OPT)
        out.append((d, ok))
    return out


def test_culling_finds_the_closest_pair_and_its_bounds_hold():
    scene = mixed_scene()
    Q = np.random.default_rng(9).uniform(-math.pi, math.pi, (150, 6))
    c = scene.clearance(Q)
    _, lb = scene._placed(Q)
    assert c.measured < 3 * len(Q)  # the culling culls
    for k, q in enumerate(Q):
        every = brute(scene, q)
        d = np.array([x for x, _ in every])
        slack = 2e-9 if all(ok for _, ok in every) else 1e-6
        assert c.distance[k] == pytest.approx(d.min(), abs=slack), k
        assert np.all(lb[k] <= d + slack), k  # the bounding capsules never claim more than the shapes (d: within tol)
        for m in (0.0, 0.02, 0.1):
            if abs(d.min() - m) > slack:
                assert scene.valid(q, m) == (d.min() >= m), (k, m)


def test_bodies_across_a_link_without_a_body_are_not_adjacent():
    """Only zero-length links join bodies: with link 4 (0.765 m) given no radius, links 2 and 6 are
    still 0.765 m of arm apart and fold onto each other; with link 6 (0.382 m) given none, the
    gripper is 0.382 m from link 4 and, at q = 0 (link 6 folded back along link 4), lies on it.
    (Counting consecutive bodies as adjacent skipped both.)"""
    scene = ArmScene(ARM, ArmBodies.capsules(ARM, [0, 0.05, 0, 0, 0, 0.03]))
    assert scene.pairs == (("link2", "link6"),)
    assert scene.clearance(FOLD).distance[0] == pytest.approx(-0.08, abs=TOL)
    grip = Body("gripper", (Shape.box([0.02, 0.02, 0.02], name="finger"),))
    bodies = ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0]).with_gripper(grip)
    scene = ArmScene(ARM, bodies)
    assert set(scene.pairs) == {("link2", "gripper"), ("link4", "gripper")}
    c = scene.clearance(np.zeros(6))
    assert c.labels == ("link4 ↔ gripper",) and c.distance[0] == pytest.approx(-(0.04 + 0.01), abs=TOL)
    # zero-length links do join: link 3 between links 2 and 4, link 5 between 4 and 6
    bodies = ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03]).with_gripper(grip)
    assert {frozenset(p) for p in (("link2", "link4"), ("link4", "link6"), ("link6", "gripper"))} <= bodies.allowed
    assert set(ArmScene(ARM, bodies).pairs) == {("link2", "link6"), ("link2", "gripper"), ("link4", "gripper")}


# ------------------------------------------------------------------------------------------------
# the swept check's ingredients: speed bounds, the Taylor midpoint, the pairs' relative speeds
# ------------------------------------------------------------------------------------------------

def jerk_limited(rng, J: np.ndarray, h: float, pieces: int = 5):
    """A random motion on [0, h] whose jerk is piecewise constant within ±J (exactly integrated):
    a function of τ (m,) -> q, q̇, q̈ each (m, 6)."""
    q0, v0, a0 = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6) * 3
    cuts = np.sort(np.concatenate([[0.0], rng.uniform(0, h, pieces - 1), [h]]))
    jerk = rng.uniform(-1, 1, (pieces, 6)) * J
    extreme = rng.uniform(size=(pieces, 6)) < 0.5  # bang-bang pieces, the bounds' worst case
    jerk[extreme] = (np.sign(jerk) * J)[extreme]
    state = [(q0, v0, a0)]
    for i in range(pieces - 1):
        q, v, a = state[-1]
        dt = cuts[i + 1] - cuts[i]
        state.append((q + v * dt + a * dt**2 / 2 + jerk[i] * dt**3 / 6, v + a * dt + jerk[i] * dt**2 / 2, a + jerk[i] * dt))

    def at(tau):
        tau = np.atleast_1d(tau)
        i = np.clip(np.searchsorted(cuts, tau, side="right") - 1, 0, pieces - 1)
        dt = (tau - cuts[i])[:, None]
        q, v, a = (np.array([state[k][m] for k in i]) for m in range(3))
        return (q + v * dt + a * dt**2 / 2 + jerk[i] * dt**3 / 6, v + a * dt + jerk[i] * dt**2 / 2, a + jerk[i] * dt)

    return at


def test_speed_bounds_and_the_taylor_midpoint_hold_for_jerk_limited_motions():
    from planner.core.trajectory import JointTrajectory
    from planner.verify import clearance as vc

    rng = np.random.default_rng(11)
    J = ARM.j_max
    for _ in range(200):
        h = rng.choice([0.004, 0.05, 0.5])
        at = jerk_limited(rng, J, h)
        (q, qd, qdd) = at(np.array([0.0, h]))
        tr_ = JointTrajectory(np.array([0.0, h]), q, qd, qdd, np.zeros((2, 6)))
        tau = np.linspace(0, h, 401)
        qt, qdt, _ = at(tau)
        V = vc._speed_bounds(tr_, 0, J)
        assert np.all(np.abs(qdt) <= V * (1 + 1e-12) + 1e-15)
        for x in tau[1:-1:7]:
            pred, err = vc._predict(tr_, 0, float(x), J)
            true = at(np.array([x]))[0][0]
            assert np.all(np.abs(true - pred) <= err * (1 + 1e-9) + 1e-14)
            assert np.all(err <= J * (h / 2) ** 3 / 6 * (1 + 1e-12))  # from the nearer sample


def test_a_self_pair_moves_only_with_the_joints_between_its_bodies():
    """Link 2 and link 6 turn together with joints 1 and 2: their distance does not change with
    them, and changes with joints 3..6 at most at link 6's lever arms about those joints."""
    from planner.verify import clearance as vc

    scene = ArmScene(ARM, ArmBodies.capsules(ARM, [0, 0.05, 0, 0.04, 0, 0.03]))
    sw = vc._Sweep(SimpleNamespace(arm=ARM), scene)
    assert sw.speed(np.eye(6)[0]) == 0 and sw.speed(np.eye(6)[1]) == 0
    L = lever_arms(ARM, scene.bodies)
    assert sw.speed(np.ones(6)) == pytest.approx(L[2:, scene.bodies.names.index("link6")].sum())
    rng = np.random.default_rng(12)
    eps = 1e-6
    for _ in range(300):
        q, qd = rng.uniform(-math.pi, math.pi, 6), rng.normal(size=6)
        d = scene.clearance(np.array([q - eps * qd, q + eps * qd])).distance
        if np.all(d > 0):
            assert abs(d[1] - d[0]) / (2 * eps) <= sw.speed(np.abs(qd)) * (1 + 1e-6)


def _ball_problem(radius_mm: float, link_mm: float, limits: dict | None = None):
    """Paper case 1 with link 2 a ``link_mm`` capsule, a ball of ``radius_mm`` on link 2's axis
    (0.49 m out) at THETA_P about the base axis, min_clearance 0."""
    from planner.problem.loader import problem_from_dict

    src = ROOT / "problems" / "paper_case1.toml"
    data = tomllib.loads(src.read_text())
    data["robot"]["geometry"] = {"link_radius_mm": [0, link_mm, 0, 0, 0, 0]}
    if limits:
        data["robot"]["limits"] = limits
    data["envelope"]["min_clearance_mm"] = 0
    c, s = math.cos(THETA_P), math.sin(THETA_P)
    data["geometry"] = {
        "gripper": [{"kind": "box", "name": "finger", "size_mm": [10, 10, 10]}],
        "target": [{"kind": "box", "name": "far", "size_mm": [10, 10, 10], "position_mm": [-2000, -2000, 0]}],
        "obstacles": [{"kind": "sphere", "name": "ball", "radius_mm": radius_mm, "position_mm": [490 * c, 490 * s, 0]}],
    }
    return problem_from_dict(data, source=str(src), base_dir=src.parent)


def test_a_bound_is_never_reported_as_a_penetration():
    """Issue 18, item 2: a 4.92 mm ball against a 1 µm link capsule was said to "penetrate by 5.63
    mm" — deeper than the two radii together allow: a subsample's distance less the jerk limit's
    allowance (a bound) was reported as if measured. Link 2 sweeps through the ball between two 4 ms
    samples at 10 rad/s, the documented-valid jerk limit 1e7 rad/s³ making the allowance ~10 mm: the
    penetration reported is one measured on the interpolated motion, at most the radii's sum."""
    from planner.verify.acceptance import _clearance

    fast = {"v_max_rad_s": 1e3, "a_max_rad_s2": 1e5, "j_max_rad_s3": 1e7}
    problem = _ball_problem(4.92, 0.001, fast)
    h, v = 0.004, 10.0
    tr_ = sweep_joint1(THETA_P - 0.5 * h * v - 20 * h * v, v, 0.0, 0.0, h, 41)  # the ball's centre mid-interval
    scene = arm_scene(problem)
    assert scene.clearance(tr_.q).distance.min() > 0  # no sample touches it
    fails, _, _ = _clearance(problem, tr_, {}, None)
    assert len(fails) == 1 and "penetrate by " in fails[0] and "between the samples, at t = " in fails[0], fails
    depth = float(fails[0].split("penetrate by ")[1].split(" mm")[0])
    assert 4.0 < depth <= 4.921 + 1e-3, fails


def test_not_proved_is_said_so_never_as_a_penetration():
    """Issue 18, item 2: where the jerk limit lets the motion between samples stray farther than the
    margin, the check can neither prove the interval clear nor find it short: it says "not proved"
    with the closest distance measured, never "penetrate". Link 2 passes 20 mm from a 5 mm ball
    (min_clearance 0) with jerk limits of 1e7 rad/s³ (so ±13 mrad at the middle of a 4 ms step)."""
    from planner.verify.acceptance import _clearance
    from planner.verify.clearance import swept_clearance

    fast = {"v_max_rad_s": 1e3, "a_max_rad_s2": 1e5, "j_max_rad_s3": 1e7}
    problem = _ball_problem(5.0, 0.001, fast)
    h, v = 0.004, 10.0
    tr_ = sweep_joint1(THETA_P - 0.5 * h * v - 20 * h * v, v, 0.0, 0.0, h, 41)
    tr_.q[:, 1] = -0.025 / 0.49  # joint 2 tips link 2 ~25 mm under the ball's centre
    rep = swept_clearance(problem, tr_, np.arange(41), 0.0, arm_scene(problem))
    assert rep.shortfall is None and rep.unproved is not None and rep.measured_min > 0.015
    assert rep.swept_min < 0  # the bound alone goes below: not a collision
    fails, _, _ = _clearance(problem, tr_, {}, None)
    assert len(fails) == 1 and "not proved between t = " in fails[0] and "penetrate" not in fails[0], fails
    assert "closest measured " in fails[0] and "shorter [planner] period or lower jerk limits" in fails[0]
    # with the arm's ordinary jerk limits the same samples are proved clear
    slow = _ball_problem(5.0, 0.001, {"v_max_rad_s": 20.0, "a_max_rad_s2": 1e3, "j_max_rad_s3": 1.0})
    rep = swept_clearance(slow, tr_, np.arange(41), 0.0, arm_scene(slow))
    assert rep.unproved is None and rep.shortfall is None and rep.swept_min >= 0

def test_lever_arms_of_a_calibrated_urdf_stay_the_arms_size(tmp_path):
    """Issue 18, item 8: a UR5 URDF with the elbow's axis tilted 1e-3 rad has an exact DH table with
    d ≈ 817 m (the common normals of nearly parallel axes lie far out). The lever arms through
    the DH origins were hundreds of metres, and the certified sampling between samples slowed
    ~70×; through the axes' near points they bound every body point's speed and stay within
    0.2 m of the nominal arm's. Capsules along such a table's segments are refused, naming the fix."""
    from .conftest import UR5_URDF_REL, tilted_ur5, ur5_problem_copy

    ur5_problem_copy(tmp_path)
    tilted_ur5(tmp_path / UR5_URDF_REL, "elbow_joint", axis_tilt=1e-3)
    arm = Arm.from_urdf(tmp_path / UR5_URDF_REL, tip_link="tool0")
    assert np.abs(arm.dh.d).max() > 100.0 and arm.ik_method == "general"
    bodies = ArmBodies.from_urdf(arm)
    L = lever_arms(arm, bodies)
    nominal = _ur5_placed()
    L0 = lever_arms(nominal, ArmBodies.from_urdf(nominal))
    assert L.max() < 1.5 and np.abs(L - L0).max() < 0.2  # both at most ~1.2 m, the UR5's size
    rng = np.random.default_rng(8)
    pts = [np.vstack([_probe_points(s, rng) for s in b.shapes]) for b in bodies.bodies]
    eps = 1e-6
    for _ in range(30):
        q = rng.uniform(-math.pi, math.pi, 6)
        dq = rng.normal(size=6)
        Pp, Pm = bodies.poses(arm, q + eps * dq)[0], bodies.poses(arm, q - eps * dq)[0]
        for b, P in enumerate(pts):
            ph = np.hstack([P, np.ones((len(P), 1))])
            v = np.linalg.norm((ph @ Pp[b].T - ph @ Pm[b].T)[:, :3], axis=1) / (2 * eps)
            assert v.max() <= np.abs(dq) @ L[:, b] * (1 + 1e-6) + 1e-9, bodies.bodies[b].name
    with pytest.raises(InputError, match=r"radii: capsules follow the DH table's segments, which for this arm run up to "
                                         r"\d+(\.\d+)? m out .*expected the URDF's collision meshes \(source = \"urdf\"\)"):
        ArmBodies.capsules(arm, [0.05] * 6)


def test_one_configuration_is_placed_compiled_with_the_batchs_numbers():
    """valid() and a one-row clearance() place the parts by a compiled kernel (OMPL asks one
    configuration at a time): poses and pair bounds bit for bit those of the batched numpy path,
    for capsules, a gripper box on the tool frame and obstacles; so the same verdicts and distances."""
    from robot.collision import placing
    from robot.model.spatial import translation

    grip = Body("gripper", (Shape.box([0.04, 0.08, 0.06], translation([0, 0, 0.03]), "palm"),))
    bodies = ArmBodies.capsules(ARM, [0, 0.06, 0, 0.05, 0, 0.04]).with_gripper(grip)
    world = [Body("obstacle:o", (Shape.box([1.4, 0.02, 1.4], translation([0.3, -0.55, -0.5]), "panel"),
                                 Shape.cylinder(0.05, 1.5, translation([-0.6, 0.45, -0.5]), "post")))]
    scene = ArmScene(ARM, bodies, world)
    Q = np.random.default_rng(3).uniform(ARM.q_min, ARM.q_max, (200, 6))
    T, lb = scene._placed(Q)  # the batched path (more than one row)
    calls = []
    kernel = placing.placed_one
    for n, q in enumerate(Q):
        T1, lb1 = kernel(scene._one[0], scene._one[1], scene._one[2], q, *scene._one[3:])
        calls.append(np.array_equal(T1[0], T[n]) and np.array_equal(lb1[0], lb[n]))
    assert all(calls)
    one = [float(scene.clearance(q[None]).distance[0]) for q in Q[:40]]
    assert one == scene.clearance(Q[:40]).distance.tolist()


def test_a_plans_scenes_read_each_mesh_once(monkeypatch):
    """build_scenes makes three scenes (the world's, the arm's, the arm's with the grasped feature)
    of the same shapes: each shape spec is built (a mesh read, its hull made) once for all three,
    and the scenes measure what scenes built on their own measure."""
    from planner.problem.loader import load_problem
    from planner.problem.scenes import world_scene
    from planner.problem.spec import ShapeSpec
    from planner.stages.scenes import build_scenes

    p = load_problem("problems/mesh_grasp.toml")
    built, build = [], ShapeSpec.build
    monkeypatch.setattr(ShapeSpec, "build", lambda self: built.append(self.name) or build(self))
    sc = build_scenes(p)
    assert sorted(built) == sorted(set(built)) and len(built) > 0
    monkeypatch.undo()
    Q = np.random.default_rng(1).uniform(p.arm.q_min, p.arm.q_max, (30, 6))
    for mine, alone in ((sc.arm, arm_scene(p)), (sc.arm_grasped, arm_scene(p, grasped=True))):
        assert mine.clearance(Q).distance.tolist() == alone.clearance(Q).distance.tolist()
    T = p.arm.fk(Q[:5])
    assert [sc.world.clearance(t).distance for t in T] == [world_scene(p.geometry).clearance(t).distance for t in T]


@pytest.mark.parametrize("name", ["panel_collision", "capture_lock2", "mesh_grasp"])
def test_compiled_valid_and_clearance_give_the_exact_paths_answers(name):
    """ArmScene.valid and .clearance run compiled (robot.collision.valid_kernel) where they can:
    at random configurations of a shipped problem's scenes (with and without the grasped feature)
    and margins at, just above and just below each one's clearance and its least pair bound, the
    same verdicts as the exact path (each pair's Solid placed, GJK, FCL when unsure), the same
    distances, pairs and points bit for bit; the compiled path decides nearly all of them itself;
    and its quick frames (plain sums, not BLAS) are the exact ones to far within its slack."""
    from planner.problem.loader import load_problem
    from planner.stages.scenes import build_scenes
    from robot.collision import placing
    from robot.collision import valid_kernel as vk

    p = load_problem(f"problems/{name}.toml")
    sc = build_scenes(p)
    rng = np.random.default_rng(7)
    for scene in (sc.arm, sc.arm_grasped):
        Q = rng.uniform(p.arm.q_min, p.arm.q_max, (150, 6))
        Q[:50] = p.start_q + rng.normal(0.0, 0.3, (50, 6))  # near the start: mostly clear
        c = scene.clearance(Q)
        T, lb = scene._placed(Q)
        verdicts, unsure = [], 0
        for q, d, b in zip(Q, c.distance, np.abs(lb.min(axis=1))):
            d = abs(float(d))  # at the clearance, and at the least pair bound (the culling's edge)
            for m in (0.0, 0.01, d, np.nextafter(d, 1.0), np.nextafter(d, 0.0), d + 1e-10, max(d - 1e-10, 0.0),
                      b, np.nextafter(b, 1.0), np.nextafter(b, 0.0), b + 1e-7, max(b - 1e-7, 0.0)):
                verdicts.append(scene.valid(q, m) == scene._valid_exact(q, m))
                unsure += vk.valid_one(scene._packed, q, float(m), 1e-9, 200) == vk.UNSURE
        assert all(verdicts) and unsure <= 0.02 * len(verdicts)
        for n, hit in enumerate(c.closest):
            exact = scene._closest_exact(T[n], lb[n])[0]
            assert (hit is None) == (exact is None)
            if hit is not None:
                assert (hit.distance, hit.label) == (exact.distance, exact.label)
                assert np.array_equal(hit.point_a, exact.point_a) and np.array_equal(hit.point_b, exact.point_b)
        done = vk.clearance_many(scene._packed, Q, 1e-9, 200)[4]
        assert done.mean() >= 0.9
        o = scene._one
        gap = max(float(np.abs(vk._frames_plain(o[0], o[1], o[2], q) - placing._frames(o[0], o[1], o[2], q)).max()) for q in Q)
        assert gap < 1e-3 * vk.PLAIN_SLACK


def test_overlapping_boxes_never_reach_fcls_signed_distance():
    """Two boxes face to face, overlapping by ~1.6e-9 m (the gripper's palm against a block): FCL's
    signed distance (libccd's EPA) threw an uncaught C++ std::logic_error there, which aborted the
    whole process from clearance()'s exact path (no Python exception to catch). pair_distance now
    asks FCL only when GJK finds the cores apart; the depth search finds this overlap, certified.
    Run in a subprocess: the failure was the interpreter's abort."""
    import os
    import subprocess
    import sys

    code = """if True:
        from robot import Arm
        from robot.collision.bodies import TOOL_FRAME, ArmBodies, LinkBody
        from robot.collision.clearance import ArmScene
        from robot.collision.shapes import Body, Shape
        W = [[0.6509322125173354, -0.4155686744849436, 0.6352872826478693, 1.1015357943053772],
             [0.25719921175021493, 0.908089613039411, 0.33048724659962414, 0.39750566656670694],
             [-0.714237929672147, -0.05172940630588758, 0.6979887164853639, -0.18239322181923612], [0.0, 0.0, 0.0, 1.0]]
        q = [0.30000000135074734, -0.3999999996569094, 0.49999999883700985, 0.1999999998129142, 0.6999999996605354,
             -0.10000000022767633]
        bodies = ArmBodies((LinkBody("gripper", TOOL_FRAME, (Shape.box([0.1, 0.2, 0.3], None, "palm"),)),), frozenset(), "gripper")
        scene = ArmScene(Arm.paper(), bodies, [Body("obstacle:o", (Shape.box([0.1, 0.2, 0.3], W, "block"),))])
        c = scene.clearance([q])
        print(repr(float(c.distance[0])), c.certified, scene.valid(q, 0.0), scene._valid_exact(q, 0.0))
    """
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    d, certified, valid, exact = out.stdout.split()
    assert -2e-9 < float(d) < -1e-9 and certified == "True" and valid == exact == "False"


def test_a_urdf_scenes_batch_and_one_row_pair_bounds_agree_bit_for_bit():
    """The batched _placed summed the bounding segments' ends by einsum, the one-row kernel (valid,
    clearance) in placing._placed_kernel's order: for a URDF's collision meshes (hull segments in
    general directions, not the DH capsules' axis-aligned ones) the pair bounds differed by ~4e-16 m
    (up to 2.5e-10 m on a calibrated arm's far-out DH frames), so the exact path on the batch's bounds
    could measure other pairs than the compiled path. Now the same sums: bit for bit."""
    from robot.collision import placing
    from robot.model.spatial import translation

    arm = _ur5_placed()
    world = [Body("obstacle:o", (Shape.box([1.4, 0.02, 1.4], translation([0.3, -0.55, 0.5]), "panel"),
                                 Shape.cylinder(0.05, 1.5, translation([-0.6, 0.45, 0.5]), "post")))]
    scene = ArmScene(arm, ArmBodies.from_urdf(arm), world)
    Q = np.random.default_rng(4).uniform(arm.q_min, arm.q_max, (100, 6))
    T, lb = scene._placed(Q)
    o = scene._one
    for n, q in enumerate(Q):
        T1, lb1 = placing.placed_one(o[0], o[1], o[2], q, *o[3:])
        assert np.array_equal(T1[0], T[n]) and np.array_equal(lb1[0], lb[n]), n


def _depth_first(problem, tr_, idx, need, scene, coarse=frozenset()):
    """The swept check as it was before its halving went breadth first (ftplan issue 21): each
    interval halved depth first, one configuration measured at a time (``scene.clearance(q[None])``),
    the budget spent in that order. The reference the batched check must equal field for field."""
    from planner.verify import clearance as vc

    sw = vc._Sweep(problem, scene)
    cert = [True]

    def measure(b, s):
        q, err = vc._taylor(tr_, b, s, sw.j_max)
        c = scene.clearance(q[None])
        cert[0] &= c.certified
        return vc._Point(s, float(c.distance[0]), c.labels[0], float(np.max(err @ sw.W.T)))

    def half(b, S, p0, p1, depth, budget):
        t0, dt = float(tr_.t[b]), abs(p1.s - p0.s)
        vt = np.maximum(np.abs(tr_.qd[b] + tr_.qdd[b] * p0.s), np.abs(tr_.qd[b] + tr_.qdd[b] * p1.s))
        low = max(0.5 * (p0.d - p0.e + p1.d - p1.e - S * dt), 0.5 * (p0.d + p1.d - float(np.max(vt @ sw.W.T)) * dt) - max(p0.e, p1.e))
        m = p0 if p0.d <= p1.d else p1
        out = vc._Found(low, t0 + 0.5 * (p0.s + p1.s), m.pair, m.d, t0 + m.s, m.pair)
        if m.d < need:
            out.low, out.t_low, out.short = m.d, t0 + m.s, (m.d, t0 + m.s, m.pair)
            return out
        if low >= need:
            return out
        far = p0 if abs(p0.s) >= abs(p1.s) else p1
        if far.d - far.e < need or depth >= vc.MAX_DEPTH or budget[0] <= 0:
            out.open_, out.n_open = (t0 + min(p0.s, p1.s), t0 + max(p0.s, p1.s), low, far.e), 1
            return out
        budget[0] -= 1
        pm = measure(b, 0.5 * (p0.s + p1.s))
        out = half(b, S, p0, pm, depth + 1, budget)
        out.fold(half(b, S, pm, p1, depth + 1, budget))
        return out

    c = scene.clearance(tr_.q[idx])
    d, names = np.full(len(tr_), math.nan), [""] * len(tr_)
    d[idx] = c.distance
    for i, label in zip(idx.tolist(), c.labels):
        names[i] = label
    k = int(idx[np.argmin(d[idx])])
    acc, refined = vc._Found(meas=float(d[k]), t_meas=float(tr_.t[k]), pair_meas=names[k]), 0
    a = idx[:-1][np.diff(idx) == 1]
    h = np.asarray(tr_.t[a + 1] - tr_.t[a], dtype=float)
    S = sw.speeds(vc._speed_bounds(tr_, a, sw.j_max))
    low = 0.5 * (d[a] + d[a + 1] - S * h)
    pairs = [names[i] if d[i] <= d[i + 1] else names[i + 1] for i in a]
    budget = [vc.MAX_EVALUATIONS]
    for m in np.flatnonzero(low < need):
        i = int(a[m])
        if i in coarse or min(d[i], d[i + 1]) < need:
            j = i if d[i] <= d[i + 1] else i + 1
            if d[j] < need:
                acc.fold(vc._Found(float(d[j]), float(tr_.t[j]), names[j]))
            else:
                span = (float(tr_.t[i]), float(tr_.t[i + 1]), float(low[m]), math.nan)
                acc.fold(vc._Found(float(low[m]), float(tr_.t[i] + 0.5 * h[m]), pairs[m], open_=span, n_open=1))
            continue
        refined += 1
        budget[0] -= 2
        hm = float(tr_.t[i + 1] - tr_.t[i])
        ends = (vc._Point(0.0, float(d[i]), names[i], 0.0), vc._Point(0.0, float(d[i + 1]), names[i + 1], 0.0))
        out = vc._Found()
        out.fold(half(i, float(S[m]), ends[0], measure(i, 0.5 * hm), 1, budget))
        out.fold(half(i + 1, float(S[m]), measure(i + 1, -0.5 * hm), ends[1], 1, budget))
        acc.fold(out)
    ok = np.flatnonzero(low >= need)
    if len(ok):
        n = int(ok[np.argmin(low[ok])])
        acc.fold(vc._Found(float(low[n]), float(tr_.t[a[n]] + 0.5 * h[n]), pairs[n]))
    return vc.SweptReport(float(d[k]), float(tr_.t[k]), names[k], acc.low, acc.t_low, acc.pair_low, refined, d, tuple(names),
                          c.certified and cert[0], acc.meas, acc.t_meas, acc.pair_meas, acc.short, acc.open_, acc.n_open)


def _same_report(a, b) -> list[str]:
    """The fields where two SweptReports differ (bit for bit; NaN equal to NaN)."""
    out = []
    for k, x in a.__dict__.items():
        y = b.__dict__[k]
        if isinstance(x, np.ndarray):
            same = x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
        else:
            same = repr(x) == repr(y)  # floats by their shortest repr: exact, and nan == nan
        if not same:
            out.append(f"{k}: {x!r} != {y!r}")
    return out


@pytest.mark.parametrize("budget", [None, 3000, 60, 7], ids=["budget", "3000", "60", "7"])
def test_the_batched_sweep_gives_the_depth_first_report(monkeypatch, budget):
    """Ftplan issue 21: the swept check halves breadth first, each level's middles measured in one
    batch, then folds what it found depth first, spending the budget in that order: the report is
    the depth-first check's, field for field and bit for bit — with a shortfall (a plate between
    two samples), with spans not proved (a ball the jerk limits let the motion reach), proved after
    halving, across a seizure (``coarse``), and when the budget runs out part way (then the
    breadth-first pass has halved past what the budget lets count: its extra pieces are left out;
    where a level needs more than the budget, the pass stops and the rest is halved one piece at
    a time)."""
    from planner.verify import clearance as vc

    fast = {"v_max_rad_s": 1e3, "a_max_rad_s2": 1e5, "j_max_rad_s3": 1e7}
    ball = _ball_problem(5.0, 0.001, fast)
    h, v = 0.004, 10.0
    near = sweep_joint1(THETA_P - 0.5 * h * v - 20 * h * v, v, 0.0, 0.0, h, 41)
    near.q[:, 1] = -0.025 / 0.49
    cases = [(plate_problem(), sweep_joint1(*SWEEPS[0], n=3), 0.01, frozenset()),
             (plate_problem(z=-0.35), sweep_joint1(*SWEEPS[1], n=3), 0.01, frozenset()),
             (ball, near, 0.0, frozenset()), (ball, near, 0.0, frozenset({20})),
             (_ball_problem(5.0, 0.001, {"v_max_rad_s": 20.0, "a_max_rad_s2": 1e3, "j_max_rad_s3": 1.0}), near, 0.0, frozenset())]
    runs = [(p, t, need, coarse, arm_scene(p), np.arange(len(t))) for p, t, need, coarse in cases]
    arm = Arm.paper(j_max=np.radians(1.0))  # the distance constant: halved to MAX_DEPTH (4096 measurements)
    axis = ArmScene(arm, ArmBodies.capsules(arm, [0, 0.02, 0, 0, 0, 0]), [Body("obstacle:ball", (Shape.sphere(0.1, tr(0, 0, 0.5)),))])
    runs.append((SimpleNamespace(arm=arm), sweep_joint1(0.0, 0.5, 0.0, 0.0, 0.01, 2), 0.38 - 1e-7, frozenset(), axis, np.arange(2)))
    full = [vc.swept_clearance(p, t, idx, need, scene, coarse) for p, t, need, coarse, scene, idx in runs]
    if budget is not None:
        monkeypatch.setattr(vc, "MAX_EVALUATIONS", budget)
    kinds, changed = set(), 0
    for (problem, tr_, need, coarse, scene, idx), whole in zip(runs, full):
        rep = vc.swept_clearance(problem, tr_, idx, need, scene, coarse)
        assert _same_report(_depth_first(problem, tr_, idx, need, scene, coarse), rep) == []
        kinds |= {"short"} if rep.shortfall else set()
        kinds |= {"open"} if rep.n_unproved else set()
        kinds |= {"proved"} if rep.refined and rep.swept_min >= need else set()
        changed += _same_report(whole, rep) != []
    assert kinds == {"short", "open", "proved"} if budget is None else changed > 0  # the budget ran out somewhere


@pytest.mark.parametrize("name", ["panel_collision", "mesh_grasp"])
def test_minimum_gives_the_clearances_distances_and_labels(name):
    """ArmScene.minimum (the swept check's batches) answers what ArmScene.clearance answers — the
    distances bit for bit, the closest pairs' labels, certified — without a PairPoint per sample,
    at random configurations, one at a time and in a batch."""
    from planner.problem.loader import load_problem

    p = load_problem(ROOT / "problems" / f"{name}.toml")
    Q = np.random.default_rng(3).uniform(p.arm.q_min, p.arm.q_max, (60, 6))
    for scene in (arm_scene(p), arm_scene(p, grasped=True)):
        for q in (Q, Q[7:8]):
            c = scene.clearance(q)
            d, labels, ok = scene.minimum(q)
            assert np.array_equal(d, c.distance, equal_nan=True) and labels == list(c.labels) and ok == c.certified
