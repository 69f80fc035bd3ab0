"""Collision geometry and signed clearance (robot.collision) against closed-form distances.

Tolerances: a *certified* distance is proven within ``ClearanceOptions.tol`` (1e-9 m) of the exact
value, so certified results are compared to analytic values at 2e-9 m. The only uncertified
results are penetration depths involving a cylinder (no finite set of candidate directions is
complete for a curved side); they are checked to be lower bounds (never above the exact value) and
within 1e-6 m, FCL's EPA tolerance.
"""

from __future__ import annotations

import math
import subprocess
import sys

import fcl
import numpy as np
import pytest
import trimesh

from robot.collision.distance import (
    Body,
    Clearance,
    ClearanceOptions,
    ClearanceScene,
    Shape,
    load_mesh,
    sample_points,
)
from robot.collision.pair import Solid, pair_distance
from robot.core.errors import InputError

from .conftest import random_transform, repro

TOL = 2e-9  # certified results: ClearanceOptions.tol (1e-9 m) plus rounding
EPA_TOL = 1e-6  # uncertified cylinder penetration depths: FCL's EPA tolerance


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


# ------------------------------------------------------------------------------------------------
# helpers: poses and closed-form distances
# ------------------------------------------------------------------------------------------------

def tr(x=0.0, y=0.0, z=0.0, R=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = (x, y, z)
    return T


def rot(axis: str, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def pair(a: Shape, b: Shape, options: ClearanceOptions | None = None):
    """(distance, point on a, point on b, normal a→b, certified) for two world-frame shapes."""
    return pair_distance(Solid(a, "A"), Solid(b, "B"), options or ClearanceOptions())


def sd_point_box(p, T, extents) -> float:
    """Signed distance from point p to a box (pose T, full extents)."""
    q = T[:3, :3].T @ (np.asarray(p) - T[:3, 3])
    d = np.abs(q) - 0.5 * np.asarray(extents)
    return float(np.linalg.norm(np.maximum(d, 0.0)) + min(d.max(), 0.0))


def sd_point_cylinder(p, T, r, length) -> float:
    q = T[:3, :3].T @ (np.asarray(p) - T[:3, 3])
    dr, dz = math.hypot(q[0], q[1]) - r, abs(q[2]) - 0.5 * length
    return math.hypot(max(dr, 0.0), max(dz, 0.0)) + min(max(dr, dz), 0.0)


def segment_ends(T, length):
    a = T[:3, 2] * 0.5 * length
    return T[:3, 3] - a, T[:3, 3] + a


def dist_point_segment(p, a, b) -> float:
    ab = b - a
    t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def dist_segment_segment(p1, q1, p2, q2) -> float:
    """Closest distance between segments p1q1 and p2q2 (Ericson, Real-Time Collision Detection 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    den = a * e - b * b
    s = np.clip((b * f - c * e) / den, 0.0, 1.0) if den > 1e-14 * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, np.clip(-c / a, 0.0, 1.0)
    elif t > 1.0:
        t, s = 1.0, np.clip((b - c) / a, 0.0, 1.0)
    return float(np.linalg.norm(p1 + s * d1 - (p2 + t * d2)))


def sd_segment_box(a, b, T, extents) -> float:
    """min over the segment of the box's signed distance (convex in the parameter: golden section)."""
    f = lambda t: sd_point_box(a + t * (b - a), T, extents)
    lo, hi, g = 0.0, 1.0, (math.sqrt(5) - 1) / 2
    for _ in range(120):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if f(m1) < f(m2):
            hi = m2
        else:
            lo = m1
    return min(f(0.0), f(1.0), f(0.5 * (lo + hi)))


SIGNS = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
BOX_EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8) if np.sum(SIGNS[i] != SIGNS[j]) == 1]


def box_corners(T, extents):
    return (SIGNS * 0.5 * np.asarray(extents)) @ T[:3, :3].T + T[:3, 3]


def box_edges(T, extents):
    P = box_corners(T, extents)
    return [(P[i], P[j]) for i, j in BOX_EDGES]


def dist_box_box(Ta, ea, Tb, eb) -> float:
    """Exact distance between two *separated* boxes: vertex–box both ways and edge–edge."""
    d = min(min(sd_point_box(p, Tb, eb) for p in box_corners(Ta, ea)),
            min(sd_point_box(p, Ta, ea) for p in box_corners(Tb, eb)))
    for p1, q1 in box_edges(Ta, ea):
        for p2, q2 in box_edges(Tb, eb):
            d = min(d, dist_segment_segment(p1, q1, p2, q2))
    return d


def check_witness(d, pa, pb, n, certified=True):
    """The returned points and normal are consistent with the distance: separated, the points
    realise a distance within tol above it; penetrating, they are the deepest points along n."""
    assert abs(np.linalg.norm(n) - 1.0) < 1e-12
    if d > 0:
        gap = np.linalg.norm(pb - pa) - d
        assert gap >= -1e-12 and (gap <= TOL or not certified)
    else:
        assert abs(n @ (pb - pa) - d) <= TOL


# ------------------------------------------------------------------------------------------------
# sphere–sphere
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("x, want", [(3.0, 1.0), (2.0, 0.0), (1.5, -0.5), (0.3, -1.7), (0.0, -2.0)])
def test_sphere_sphere_distance_and_depth(x, want):
    """Two unit spheres with centres x apart: signed distance x − 2 (1.5 m apart overlap by 0.5 m)."""
    d, pa, pb, n, ok = pair(Shape.sphere(1.0), Shape.sphere(1.0, tr(x)))
    assert ok and d == pytest.approx(want, abs=1e-15)
    check_witness(d, pa, pb, n)
    if x > 0:
        np.testing.assert_allclose(pa, [1.0, 0, 0], atol=1e-15)
        np.testing.assert_allclose(pb, [x - 1.0, 0, 0], atol=1e-15)


def test_sphere_sphere_deep_overlap_does_not_hang():
    """FCL's EPA never returns for two spheres overlapping this deeply; the closed form is used."""
    d, *_ = pair(Shape.sphere(0.5), Shape.sphere(0.2, tr(1e-6)))
    assert d == pytest.approx(1e-6 - 0.7, abs=1e-15)


def test_sphere_sphere_random(rng):
    for _ in range(50):
        ca, cb = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        ra, rb = rng.uniform(0.05, 1.0, 2)
        d, *_ = pair(Shape.sphere(ra, tr(*ca)), Shape.sphere(rb, tr(*cb)))
        assert d == pytest.approx(np.linalg.norm(ca - cb) - ra - rb, abs=1e-14), repro(ca=ca, cb=cb, ra=ra, rb=rb)


# ------------------------------------------------------------------------------------------------
# box–box
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("offset", [1.001, 1.5, 2.5, 4.0, 10.0])
def test_box_box_separated_along_an_axis(axis, offset):
    """Unit boxes ``offset`` apart along x, y or z: gap offset − 1. (Raw FCL 0.7 reports 3.1623
    for offset 4 along y or z: libccd's GJK over-estimates, FCL issue #508.)"""
    t = np.zeros(3)
    t[axis] = offset
    d, pa, pb, n, ok = pair(Shape.box([1, 1, 1]), Shape.box([1, 1, 1], tr(*t)))
    assert ok and d == pytest.approx(offset - 1.0, abs=TOL)
    check_witness(d, pa, pb, n)
    assert abs(n[axis]) == pytest.approx(1.0, abs=1e-12)


def test_raw_fcl_overestimates_where_we_are_exact():
    """Why every FCL answer is certified: on this build raw FCL over-estimates the gap between two
    unit boxes 4 m apart along y (it reports √10 = 3.1623 instead of 3), and between a convex box
    and a box 3 m apart along x (√6 = 2.449 instead of 2). GJK can only over-estimate."""
    for geom_a, t, true in [(fcl.Box(1, 1, 1), [0, 4.0, 0], 3.0),
                            (Solid(Shape.mesh(trimesh.creation.box((1, 1, 1))), "A").geom, [3.0, 0, 0], 2.0)]:
        oa = fcl.CollisionObject(geom_a, fcl.Transform())
        ob = fcl.CollisionObject(fcl.Box(1, 1, 1), fcl.Transform(np.eye(3), np.array(t, dtype=np.float64)))
        raw = fcl.distance(oa, ob, fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True),
                           fcl.DistanceResult())
        assert raw >= true - 1e-12  # an over-estimate when wrong, never an under-estimate
    for shape_a, t, true in [(Shape.box([1, 1, 1]), [0, 4.0, 0], 3.0),
                             (Shape.mesh(trimesh.creation.box((1, 1, 1))), [3.0, 0, 0], 2.0)]:
        d, *_ , ok = pair(shape_a, Shape.box([1, 1, 1], tr(*t)))
        assert ok and d == pytest.approx(true, abs=TOL)


@pytest.mark.parametrize("x, depth", [(0.8, 0.2), (0.1, 0.9), (0.0, 0.95)])  # y offset 0.05: overlap 0.95 in y
def test_box_box_penetration_depth(x, depth):
    d, pa, pb, n, ok = pair(Shape.box([1, 1, 1]), Shape.box([1, 1, 1], tr(x, 0.05, 0.02)))
    assert ok and d == pytest.approx(-depth, abs=TOL)
    check_witness(d, pa, pb, n)


def test_box_box_rotated_face_to_edge():
    """A box turned 45° about z presents an edge: gap = x − 0.5 − √2/2 (1 × 1 × 1 boxes)."""
    x = 2.0
    d, *_ , ok = pair(Shape.box([1, 1, 1]), Shape.box([1, 1, 1], tr(x, R=rot("z", math.pi / 4))))
    assert ok and d == pytest.approx(x - 0.5 - math.sqrt(0.5), abs=TOL)
    d, *_ , ok = pair(Shape.box([1, 1, 1]), Shape.box([1, 1, 1], tr(0.5 + math.sqrt(0.5) - 0.1, R=rot("z", math.pi / 4))))
    assert ok and d == pytest.approx(-0.1, abs=TOL)


def test_box_box_random_separated(rng):
    """Random boxes at random poses against the exact vertex/edge reference."""
    n = 0
    while n < 40:
        Ta, Tb = random_transform(rng, 0.8), random_transform(rng, 0.8)
        ea, eb = rng.uniform(0.05, 0.6, 3), rng.uniform(0.05, 0.6, 3)
        want = dist_box_box(Ta, ea, Tb, eb)
        if want < 1e-3:
            continue
        n += 1
        d, pa, pb, nrm, ok = pair(Shape.box(ea, Ta), Shape.box(eb, Tb))
        assert ok and abs(d - want) <= TOL, repro(Ta=Ta, ea=ea, Tb=Tb, eb=eb, got=d, want=want)
        check_witness(d, pa, pb, nrm)


# ------------------------------------------------------------------------------------------------
# cylinder / capsule vs box, curved pairs
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("t, want", [
    ((1.5, 0, 0), 0.5),       # cylinder side (r 0.5) to box face (half 0.5)
    ((0, 4.0, 0), 3.0),
    ((0, 0, 2.5), 1.5),       # cylinder cap (half length 0.5)
    ((1.5, 0, 1.5), math.sqrt(0.5**2 + 0.5**2)),   # rim to box edge: radial 1.0 − 0.5, axial 1.0 − 0.5
])
def test_cylinder_box_separated(t, want):
    d, pa, pb, n, ok = pair(Shape.cylinder(0.5, 1.0), Shape.box([1, 1, 1], tr(*t)))
    assert ok and d == pytest.approx(want, abs=TOL)
    check_witness(d, pa, pb, n)


@pytest.mark.parametrize("t, depth", [((0.8, 0.1, 0), 0.2), ((0, 0, 0.9), 0.1), ((0, 0.95, 0.2), 0.05)])
def test_cylinder_box_penetration(t, depth):
    """Uncertified (a cylinder), yet a lower bound on the signed distance within FCL's EPA tolerance."""
    d, pa, pb, n, ok = pair(Shape.cylinder(0.5, 1.0), Shape.box([1, 1, 1], tr(*t)))
    assert d <= -depth + 1e-12 and d == pytest.approx(-depth, abs=EPA_TOL)
    check_witness(d, pa, pb, n)


def test_cylinder_lying_along_x_vs_box():
    """A cylinder turned so its axis is world x: its side faces a box above it."""
    cyl = Shape.cylinder(0.1, 2.0, tr(R=rot("y", math.pi / 2)))
    d, *_ , ok = pair(cyl, Shape.box([0.2, 0.2, 0.2], tr(0.9, 0, 0.5)))
    assert ok and d == pytest.approx(0.5 - 0.1 - 0.1, abs=TOL)
    d, *_ , ok = pair(cyl, Shape.box([0.2, 0.2, 0.2], tr(1.5, 0, 0)))      # beyond the cap at x = 1
    assert ok and d == pytest.approx(1.5 - 1.0 - 0.1, abs=TOL)


@pytest.mark.parametrize("t, want", [
    ((1.5, 0, 0), 0.5),          # side: capsule radius 0.5
    ((0, 0, 3.0), 1.5),          # end: segment half 0.5 + radius 0.5 + box half 0.5
    ((0.8, 0, 0), -0.2),         # penetrating side
    ((0, 0, 1.3), -0.2),         # penetrating end
    ((1.0, 0, 1.5), math.hypot(0.5, 0.5) - 0.5),   # cap sphere to box edge
])
def test_capsule_box(t, want):
    d, pa, pb, n, ok = pair(Shape.capsule(0.5, 1.0), Shape.box([1, 1, 1], tr(*t)))
    assert ok and d == pytest.approx(want, abs=TOL)
    check_witness(d, pa, pb, n)


def test_random_curved_pairs_against_closed_forms(rng):
    """Sphere–box, sphere–cylinder, sphere–capsule, capsule–capsule and capsule–box (segment clear of
    the box) at random poses, penetrating or not; all certified."""
    for _ in range(40):
        Ta, Tb = random_transform(rng, 0.5), random_transform(rng, 0.5)
        r, r2, L, L2 = rng.uniform(0.05, 0.4, 4)
        e = rng.uniform(0.05, 0.8, 3)
        c = Ta[:3, 3]
        a1, b1 = segment_ends(Ta, L)
        a2, b2 = segment_ends(Tb, L2)
        cases = [
            (Shape.sphere(r, Ta), Shape.box(e, Tb), sd_point_box(c, Tb, e) - r),
            (Shape.sphere(r, Ta), Shape.cylinder(r2, L2, Tb), sd_point_cylinder(c, Tb, r2, L2) - r),
            (Shape.sphere(r, Ta), Shape.capsule(r2, L2, Tb), dist_point_segment(c, a2, b2) - r - r2),
            (Shape.capsule(r, L, Ta), Shape.capsule(r2, L2, Tb), dist_segment_segment(a1, b1, a2, b2) - r - r2),
        ]
        seg_box = sd_segment_box(a1, b1, Tb, e)
        if seg_box > 1e-6:
            cases.append((Shape.capsule(r, L, Ta), Shape.box(e, Tb), seg_box - r))
        for A, B, want in cases:
            d, pa, pb, n, ok = pair(A, B)
            where = repro(kind=(A.kind, B.kind), Ta=Ta, Tb=Tb, r=r, r2=r2, L=L, L2=L2, e=e, got=d, want=want)
            assert ok, where
            assert abs(d - want) <= TOL, where
            check_witness(d, pa, pb, n)


# ------------------------------------------------------------------------------------------------
# meshes
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_mesh_file_vs_primitive(tmp_path, suffix, rng):
    """A box mesh written to a file and read back (as its convex hull) behaves as the box."""
    ext = np.array([0.3, 0.2, 0.1])
    path = tmp_path / f"block{suffix}"
    trimesh.creation.box(ext).export(path)
    T_mesh = random_transform(rng, 0.2)
    block = Shape.mesh(path, T_mesh, name="block")
    assert block.kind == "convex" and len(block.vertices) == 8
    ext = np.ptp(block.vertices, axis=0)  # an STL stores float32: 0.15 reads back as 0.150000006
    np.testing.assert_allclose(ext, [0.3, 0.2, 0.1], atol=1e-7)
    for _ in range(20):
        c = rng.uniform(-0.6, 0.6, 3)
        d, pa, pb, n, ok = pair(block, Shape.sphere(0.05, tr(*c)))
        want = sd_point_box(c, T_mesh, ext) - 0.05
        assert ok and abs(d - want) <= TOL, repro(T_mesh=T_mesh, c=c, got=d, want=want)


def test_mesh_scale_for_files_in_millimetres(tmp_path):
    path = tmp_path / "block_mm.stl"
    trimesh.creation.box((300.0, 200.0, 100.0)).export(path)
    block = Shape.mesh(path, name="block", scale=1e-3)
    d, *_ , ok = pair(block, Shape.sphere(0.05, tr(0, 0, 0.5)))
    assert ok and d == pytest.approx(0.5 - 0.05 - 0.05, abs=TOL)


def l_shape() -> trimesh.Trimesh:
    """A non-convex L in the xz-plane: a 0.4 × 0.1 × 0.1 foot and a 0.1 × 0.1 × 0.4 post at x = −0.15."""
    foot = trimesh.creation.box((0.4, 0.1, 0.1))
    post = trimesh.creation.box((0.1, 0.1, 0.4), transform=tr(-0.15, 0, 0.25))
    return trimesh.util.concatenate([foot, post])


def test_non_convex_mesh_hull_is_conservative_and_pieces_are_exact(tmp_path):
    """A sphere in the L's inner corner: the hull (a wedge) contains it, so the hull's clearance is
    smaller than the true one (here negative); the two convex pieces give the exact clearance."""
    path = tmp_path / "l.stl"
    l_shape().export(path)
    ball = Shape.sphere(0.02, tr(0.1, 0, 0.15))      # 0.1 above the foot's top, 0.2 from the post
    true = min(sd_point_box([0.1, 0, 0.15], np.eye(4), [0.4, 0.1, 0.1]),
               sd_point_box([0.1, 0, 0.15], tr(-0.15, 0, 0.25), [0.1, 0.1, 0.4])) - 0.02
    hull_d, *_ = pair(Shape.mesh(path, name="l"), ball)
    assert hull_d < true - 0.01
    pieces = Shape.mesh_pieces([trimesh.creation.box((0.4, 0.1, 0.1)),
                                trimesh.creation.box((0.1, 0.1, 0.4), transform=tr(-0.15, 0, 0.25))], name="l")
    assert [p.name for p in pieces] == ["l#0", "l#1"] and {p.group for p in pieces} == {"l"}
    scene = ClearanceScene(Body("ball", [Shape.sphere(0.02)]), Body("l", pieces))
    c = scene.clearance(tr(0.1, 0, 0.15))
    assert c.certified and c.distance == pytest.approx(true, abs=TOL)
    assert c.closest.shape == "l#0"          # the foot is nearer (0.1 vs 0.15)


def test_load_mesh_accepts_a_trimesh_and_copies_it():
    m = trimesh.creation.icosphere(2, 0.1)
    out = load_mesh(m, scale=2.0)
    assert out is not m and np.allclose(np.linalg.norm(out.vertices, axis=1), 0.2)
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 0.1)


# ------------------------------------------------------------------------------------------------
# the scene: a gripper closing on a rod
# ------------------------------------------------------------------------------------------------

def gripper() -> Body:
    """Tool z is the approach axis (palm → fingertips). Fingers' inner faces at |y| = 9 mm close on
    a rod of radius 10 mm (1 mm squeeze); fingertips at tool z = +10 mm."""
    return Body("gripper", [
        Shape.box([0.02, 0.08, 0.02], tr(0, 0, -0.05), name="palm"),
        Shape.box([0.02, 0.01, 0.05], tr(0, 0.014, -0.015), name="finger_left"),
        Shape.box([0.02, 0.01, 0.05], tr(0, -0.014, -0.015), name="finger_right"),
    ])


def rod_scene(**kw) -> ClearanceScene:
    """Target: a rod (radius 10 mm, along world x at z = 0.5) with a 40 mm knob at x ∈ [0.10, 0.14];
    obstacle: a table whose top is at z = 0.35."""
    target = Body("target", [
        Shape.cylinder(0.01, 0.3, tr(0, 0, 0.5, R=rot("y", math.pi / 2)), name="rod"),
        Shape.box([0.04, 0.04, 0.04], tr(0.12, 0, 0.5), name="knob"),
    ])
    table = Body("table", [Shape.box([0.4, 0.4, 0.1], tr(0, 0, 0.3), name="top")])
    return ClearanceScene(gripper(), target, [table], **kw)


GRASP = tr(0, 0, 0.5, R=rot("x", math.pi))    # tool origin on the rod axis, approaching downwards


def test_grasped_feature_is_excluded():
    scene = rod_scene()
    c = scene.clearance(GRASP)
    assert isinstance(c, Clearance)
    assert c.in_collision and c.closest.shape == "rod" and c.closest.gripper_shape.startswith("finger")
    assert c.by_body["target"] <= -0.001 + 1e-12 and c.by_body["target"] == pytest.approx(-0.001, abs=EPA_TOL)
    c = scene.clearance(GRASP, exclude=["rod"])
    assert not c.in_collision and c.certified
    assert c.by_body == pytest.approx({"target": 0.09, "table": 0.14}, abs=TOL)
    assert c.distance == pytest.approx(0.09, abs=TOL)
    assert c.closest_pair[1:] == ("target", "knob") and c.closest.gripper_shape.startswith("finger")
    assert all(p.shape != "rod" for p in c.pairs)
    # the same exclusion set once for the scene
    c2 = rod_scene(exclude=("rod",)).clearance(GRASP)
    assert c2.distance == c.distance and c2.by_body == c.by_body


def test_gripper_moves_with_the_tool_pose():
    scene = rod_scene(exclude=["rod"])
    # 20 mm towards the knob: 90 → 70 mm
    assert scene.clearance(tr(0.02, 0, 0) @ GRASP).by_body["target"] == pytest.approx(0.07, abs=TOL)
    # lifted 100 mm: table 0.14 → 0.24; fingers now 70 mm above and 90 mm beside the knob
    c = scene.clearance(tr(0, 0, 0.1) @ GRASP)
    assert c.by_body["table"] == pytest.approx(0.24, abs=TOL)
    assert c.by_body["target"] == pytest.approx(math.hypot(0.09, 0.07), abs=TOL)
    # the gripper is symmetric under a half turn about its approach axis
    assert scene.clearance(GRASP @ tr(R=rot("z", math.pi))).distance == pytest.approx(0.09, abs=TOL)
    # a quarter turn about the approach axis: the palm (80 mm long) now lies along x, its end 60 mm
    # beside and 20 mm above the knob; the near finger's face is at x = 19 mm (81 mm from the knob)
    c = scene.clearance(GRASP @ tr(R=rot("z", math.pi / 2)))
    assert c.by_body["target"] == pytest.approx(math.hypot(0.06, 0.02), abs=TOL) and c.closest.gripper_shape == "palm"
    # nearest points are world points on the two shapes
    c = scene.clearance(GRASP)
    assert c.closest.point_other[0] == pytest.approx(0.10, abs=1e-9)
    assert c.closest.point_gripper[0] == pytest.approx(0.01, abs=1e-9)


def test_fresh_result_per_query():
    """A far pose after a near pose returns the far distance (a reused fcl.DistanceResult would keep
    the near minimum, shown first)."""
    oa = fcl.CollisionObject(fcl.Sphere(0.1), fcl.Transform())
    ob = fcl.CollisionObject(fcl.Sphere(0.1), fcl.Transform(np.eye(3), np.array([0.5, 0.0, 0.0])))
    req, res = fcl.DistanceRequest(enable_nearest_points=True), fcl.DistanceResult()
    fcl.distance(oa, ob, req, res)
    ob.setTransform(fcl.Transform(np.eye(3), np.array([5.0, 0.0, 0.0])))
    fcl.distance(oa, ob, req, res)
    assert res.min_distance == pytest.approx(0.3)           # the trap: still the near value

    scene = rod_scene(exclude=["rod"])
    near, far = tr(0.05, 0, 0) @ GRASP, tr(-1.0, 0, 2.0) @ GRASP
    d_near = scene.clearance(near).distance
    d_far = scene.clearance(far).distance
    assert d_near == pytest.approx(0.04, abs=TOL)
    assert d_far > 1.0 and d_far == pytest.approx(rod_scene(exclude=["rod"]).clearance(far).distance, abs=1e-15)
    np.testing.assert_array_equal(scene.clearances(np.stack([near, far, near])), [d_near, d_far, d_near])


def test_clearances_batch_matches_single_queries(rng):
    scene = rod_scene(exclude=["rod"])
    T = np.stack([tr(*rng.uniform(-0.05, 0.05, 3)) @ GRASP @ tr(R=rot("z", rng.uniform(-3, 3))) for _ in range(8)])
    got = scene.clearances(T)
    assert got.shape == (8,) and got.dtype == np.float64
    np.testing.assert_array_equal(got, [scene.clearance(Ti).distance for Ti in T])


def test_distance_alone_is_the_clearance_and_skips_the_pairs_farther_than_it(rng, monkeypatch):
    """ClearanceScene.distance: clearance(T).distance on poses near and far (both excludes), and a pair
    whose bounding spheres lie beyond the least distance found is never measured."""
    import robot.collision.distance as dist

    far = Body("far", [Shape.box([0.1, 0.1, 0.1], tr(5.0, 0, 0), name="wall"), Shape.sphere(0.1, tr(0, 5.0, 0), name="ball")])
    target = Body("target", [
        Shape.cylinder(0.01, 0.3, tr(0, 0, 0.5, R=rot("y", math.pi / 2)), name="rod"),
        Shape.box([0.04, 0.04, 0.04], tr(0.12, 0, 0.5), name="knob"),
    ])
    scene = ClearanceScene(gripper(), target, [Body("table", [Shape.box([0.4, 0.4, 0.1], tr(0, 0, 0.3), name="top")]), far])
    for k in range(40):
        T = tr(*rng.uniform(-0.1 if k % 2 else -0.01, 0.1 if k % 2 else 0.01, 3)) @ GRASP @ tr(R=rot("z", rng.uniform(-3, 3)))
        for ex in ((), ("rod",)):
            assert scene.distance(T, exclude=ex) == scene.clearance(T, exclude=ex).distance
    measured: list[str] = []
    real = dist.pair_distance

    def counting(a, b, opt):
        measured.append(b.name)
        return real(a, b, opt)

    monkeypatch.setattr(dist, "pair_distance", counting)
    scene.distance(GRASP)
    assert measured and "wall" not in measured and "ball" not in measured
    measured.clear()
    scene.clearance(GRASP)
    assert "wall" in measured and "ball" in measured  # the full answer measures every pair


def test_counted_shapes():
    scene = rod_scene(exclude=["rod"])
    assert [(b, s.name) for b, s in scene.counted_shapes()] == [("target", "knob"), ("table", "top")]
    assert [s.name for _, s in scene.counted_shapes(exclude=())] == ["rod", "knob", "top"]


def test_nothing_to_check_is_infinite_clearance():
    target = Body("target", [Shape.sphere(0.01, name="rod")])
    c = ClearanceScene(gripper(), target, exclude=["rod"]).clearance(GRASP)
    assert c.distance == math.inf and c.closest is None and c.closest_pair is None and not c.in_collision


def test_mesh_group_exclusion():
    pieces = Shape.mesh_pieces([trimesh.creation.box((0.1, 0.1, 0.1)),
                                trimesh.creation.box((0.1, 0.1, 0.1), transform=tr(0.5, 0, 0))], name="handle")
    target = Body("target", pieces + [Shape.box([0.1, 0.1, 0.1], tr(0, 0, 1.0), name="lid")])
    scene = ClearanceScene(Body("probe", [Shape.sphere(0.01)]), target, exclude=["handle"])
    c = scene.clearance(tr())
    assert c.closest.shape == "lid" and c.distance == pytest.approx(1.0 - 0.05 - 0.01, abs=TOL)
    assert scene.clearance(tr(), exclude=["handle#1"]).closest.shape == "handle#0"


def test_body_transformed_and_lookup():
    b = Body("b", [Shape.sphere(0.1, tr(1, 0, 0), name="s")]).transformed(tr(0, 2, 0), name="moved")
    assert b.name == "moved"
    np.testing.assert_allclose(b.shape("s").pose[:3, 3], [1, 2, 0])
    with pytest.raises(InputError, match="no shape named 'x'"):
        b.shape("x")


def test_import_robot_stays_light():
    code = "import sys, robot; assert 'fcl' not in sys.modules and 'trimesh' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# ------------------------------------------------------------------------------------------------
# surface samples
# ------------------------------------------------------------------------------------------------

def test_sample_points_lie_on_the_surfaces():
    body = Body("b", [
        Shape.sphere(0.1, tr(1, 0, 0), name="s"),
        Shape.cylinder(0.05, 0.2, tr(0, 1, 0, R=rot("x", 0.3)), name="c"),
        Shape.capsule(0.04, 0.1, tr(0, 0, 1), name="k"),
        Shape.box([0.1, 0.2, 0.3], tr(-1, 0, 0), name="b"),
    ])
    P = sample_points(body, 0.01, seed=3)
    np.testing.assert_array_equal(P, sample_points(body, 0.01, seed=3))
    assert not np.array_equal(P, sample_points(body, 0.01, seed=4))
    area = 4 * math.pi * 0.1**2 + 2 * math.pi * 0.05 * 0.2 + 2 * math.pi * 0.05**2 \
        + 4 * math.pi * 0.04**2 + 2 * math.pi * 0.04 * 0.1 + 2 * (0.02 + 0.03 + 0.06)
    assert abs(len(P) - area / 0.01**2) < 0.05 * area / 0.01**2
    T = [s.pose for s in body.shapes]
    sd = np.array([min(abs(np.linalg.norm(p - T[0][:3, 3]) - 0.1),
                       abs(sd_point_cylinder(p, T[1], 0.05, 0.2)),
                       abs(dist_point_segment(p, *segment_ends(T[2], 0.1)) - 0.04),
                       abs(sd_point_box(p, T[3], [0.1, 0.2, 0.3]))) for p in P])
    assert sd.max() < 1e-9


def test_sample_points_of_a_gripper_are_in_the_tool_frame():
    g = gripper()
    P = sample_points(g, 0.005)
    assert P.shape[1] == 3 and np.all(P[:, 2] <= 0.01 + 1e-12) and np.all(P[:, 2] >= -0.06 - 1e-12)
    assert len(sample_points(Shape.sphere(0.001), 1.0)) == 1


# ------------------------------------------------------------------------------------------------
# bad input
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("make, match", [
    (lambda: Shape("cone", "c", None, radius=1.0), r"c\.kind: expected one of box, cylinder"),
    (lambda: Shape.from_spec({"kind": "cone", "name": "c", "radius": 1}), r"c\.kind: expected one of"),
    (lambda: Shape.from_spec({"kind": "box", "name": "b", "size": [1, 1, 1]}), r"b: unknown field\(s\) \['size'\]"),
    (lambda: Shape.from_spec({"kind": "capsule", "name": "k", "radius": 1}), r"k: a capsule needs \['length'\]"),
    (lambda: Shape.sphere(0.0), r"sphere\.radius: expected a positive number, got 0"),
    (lambda: Shape.cylinder(0.1, -1.0, name="rod"), r"rod\.length: expected a positive number"),
    (lambda: Shape.capsule(float("nan"), 1.0), r"capsule\.radius: expected a finite number"),
    (lambda: Shape.box([1, 0, 1]), r"box\.extents: expected three positive edge lengths"),
    (lambda: Shape.box([1, 1]), r"box\.extents: expected shape \(3\)"),
    (lambda: Shape.box([1, np.nan, 1]), r"box\.extents: contains a non-finite value"),
    (lambda: Shape.sphere(1.0, np.diag([1.0, 1.0, 2.0, 1.0]), name="s"), r"s\.pose: rotation block is not orthonormal"),
    (lambda: Shape.sphere(1.0, tr(np.nan), name="s"), r"s\.pose: contains a non-finite value"),
    (lambda: Shape.sphere(1.0, np.stack([np.eye(4)] * 2), name="s"), r"s\.pose: expected one \(4, 4\)"),
    (lambda: Shape.mesh("/nonexistent/part.stl", name="part"), r"part\.source: mesh file not found"),
    (lambda: Shape.mesh("part.step", name="part"), r"part\.source: expected a mesh file \(\.stl, \.obj, \.ply\)"),
    (lambda: Shape.mesh(42, name="part"), r"part\.source: expected a mesh path or a trimesh\.Trimesh"),
    (lambda: Shape.mesh(trimesh.creation.box((1, 1, 1)), name="part", scale=0), r"part\.scale: expected a positive"),
    (lambda: Shape.convex(np.c_[np.random.default_rng(0).normal(size=(10, 2)), np.zeros(10)], name="flat"),
     r"flat\.points: .*(flat|hull)"),
    (lambda: Shape.convex([[0, 0, 0]], name="p"), r"p\.points: expected at least 4 points"),
    (lambda: Shape.mesh_pieces([], name="m"), r"m\.pieces: expected a non-empty list"),
    (lambda: Shape.sphere(1.0, name=""), r"shape name: expected a non-empty string"),
    (lambda: Body("b", []), r"b\.shapes: expected at least one shape"),
    (lambda: Body("b", [Shape.sphere(1.0), Shape.sphere(2.0)]), r"b\.shapes: shape names must be unique.*sphere"),
    (lambda: Body("b", ["sphere"]), r"shapes: expected Shape objects"),
    (lambda: sample_points(gripper(), 0.0), r"spacing: expected a positive number"),
    (lambda: ClearanceOptions(tol=-1.0), r"options\.tol: expected a positive number"),
])
def test_bad_input_names_the_field(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_bad_scene_and_query_input():
    g, t = gripper(), Body("target", [Shape.sphere(0.01, name="rod")])
    with pytest.raises(InputError, match=r"bodies: names must be unique.*target"):
        ClearanceScene(g, t, [Body("target", [Shape.sphere(0.1)])])
    with pytest.raises(InputError, match=r"target: expected a Body"):
        ClearanceScene(g, Shape.sphere(0.1))
    with pytest.raises(InputError, match=r"obstacles\[0\]: expected a Body"):
        ClearanceScene(g, t, [Shape.sphere(0.1)])
    with pytest.raises(InputError, match=r"exclude: the target 'target' has no shape or group named \['knob'\]"):
        ClearanceScene(g, t, exclude=["knob"])
    scene = ClearanceScene(g, t)
    with pytest.raises(InputError, match=r"exclude: .*\['bolt'\]"):
        scene.clearance(GRASP, exclude="bolt")
    with pytest.raises(InputError, match=r"T_world_tool: rotation block is not orthonormal"):
        scene.clearance(np.diag([1.0, 2.0, 1.0, 1.0]))
    with pytest.raises(InputError, match=r"T_world_tool: contains a non-finite value"):
        scene.clearance(tr(np.nan))
    with pytest.raises(InputError, match=r"T_world_tool: expected shape \(\.\.\., 4, 4\)"):
        scene.clearance(np.eye(3))
    with pytest.raises(InputError, match=r"T_world_tool: expected shape \(N, 4, 4\)"):
        scene.clearances(np.eye(4))
    with pytest.raises(InputError, match=r"T_world_tool: .*at index \(1,\)"):
        scene.clearances(np.stack([np.eye(4), np.diag([1.0, 1.0, -1.0, 1.0])]))


def test_shape_from_spec():
    s = Shape.from_spec({"kind": "capsule", "name": "k", "radius": 0.1, "length": 0.2, "pose": tr(1).tolist()})
    assert s.kind == "capsule" and s.radius == 0.1 and s.length == 0.2 and s.pose[0, 3] == 1.0
    assert Shape.from_spec({"kind": "box", "extents": [1, 2, 3]}).name == "box"


@pytest.mark.parametrize("make", [lambda S: S.cylinder(1e-6, 0.1), lambda S: S.capsule(1e-6, 0.1), lambda S: S.sphere(1e-6)])
def test_a_shape_a_micrometre_thin_has_a_surface(make):
    """Review 2: trimesh merges vertices closer than 1e-8 m, so a 1 µm cylinder had no faces and
    sampling the gripper's surface failed (exit 3). Meshes are built at unit size, then scaled."""
    from robot.collision.shapes import Shape, sample_points

    s = make(Shape)
    m = s.to_trimesh()
    assert len(m.faces) > 0 and m.area > 0
    P = sample_points(s, 0.01)
    assert len(P) >= 1 and np.all(np.isfinite(P))
    assert np.abs(np.hypot(P[:, 0], P[:, 1])).max() <= 1e-6 * (1 + 1e-9) + 1e-15


def test_a_placed_solid_moves_its_fcl_object_only_when_fcl_is_asked():
    """Placing a solid (every pair of every sample) sets no FCL transform; FCL's query sees the
    latest placement (the distance of the moved box, not of where it was built)."""
    from robot.collision.clearance import ClearanceOptions
    from robot.model.spatial import translation

    A, B = Solid(Shape.box([0.1, 0.1, 0.1], name="a"), "a"), Solid(Shape.box([0.1, 0.1, 0.1], name="b"), "b")
    sets = []

    class Spy:
        def __init__(self, obj):
            self.obj = obj

        def setTransform(self, tf):  # FCL's name
            sets.append(tf)
            self.obj.setTransform(tf)

        def __getattr__(self, name):
            return getattr(self.obj, name)

    B.obj = Spy(B.obj)
    for x in (0.3, 0.6, 0.5):
        B.place(translation([x, 0.0, 0.0]))
    assert sets == []
    B.obj = B.obj.obj  # FCL wants its own object: the spy has counted what it had to
    d, *_ = pair_distance(A, B, ClearanceOptions())
    assert math.isclose(d, 0.4, abs_tol=1e-9)
