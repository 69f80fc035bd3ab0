"""The grasp optimization: exact answers, weights that steer, infeasibility that explains itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.stages.grasp import Envelope, GraspWeights, choose_grasp
from robot import PAPER_BRANCH, InputError
from robot.model.spatial import pose_error

from .conftest import DEG

PAPER_T = np.array([5, 60, 65, 10, -120, 90]) * DEG
PAPER_Q0 = np.array([0, 30, 30, 10, -80, 30]) * DEG


def test_paper_case2_chooses_minus_10_on_the_papers_branch(arm):
    T0 = arm.fk(PAPER_T)
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=Envelope(gamma_range=(-10.5 * DEG, 10.5 * DEG)), q_ref=PAPER_Q0)
    assert r.success and r.status == "ok"
    w = r.winner
    assert w.branch == PAPER_BRANCH and round(math.degrees(w.gamma), 4) == -10.0
    assert w.q[1] == 52.0547 * DEG
    dp, dr = pose_error(arm.fk(w.q), w.pose)
    assert dp <= 1e-9 and dr <= 1e-9
    assert set(w.terms) == {"gamma", "slide", "tilt", "manipulability", "clearance", "motion"}
    assert math.isclose(w.objective, sum(w.terms.values()))
    assert [c.objective for c in r.candidates if c.feasible] == sorted(c.objective for c in r.candidates if c.feasible)


def test_envelope_without_roots_is_infeasible_and_says_why(arm):
    T0 = arm.fk(PAPER_T)
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=Envelope(gamma_range=(-5 * DEG, 5 * DEG)))
    assert not r.success and r.status == "infeasible" and r.winner is None
    assert "nearest exact γ outside the envelope: -10.0000°" in r.reason
    assert math.isclose(r.diagnostics["nearest_gamma_outside_deg"], -10.0000148, abs_tol=1e-6)


def test_locked_angle_outside_every_compensation_range(arm):
    q0 = np.array([0.1, 1.0, 0.6, 0.3, -1.2, 0.5])
    T0 = arm.fk(q0)
    from planner.analysis.sweep import sweep_gamma

    ranges = [c.joint_range for c in sweep_gamma(arm, T0, joint=2).curves if c.joint_range]
    covered = lambda th: any(lo - 0.02 <= th + 2 * np.pi * k <= hi + 0.02 for lo, hi in ranges for k in (-1, 0, 1))
    theta = next(th for th in np.linspace(-np.pi, np.pi, 721) if not covered(th))
    r = choose_grasp(arm, T0, 2, theta)
    assert not r.success and "outside the compensation range of every branch" in r.reason
    assert r.diagnostics["compensation_range_deg"]


def _two_root_target(arm):
    """A target whose smallest-|γ| root is not its most dexterous one (seeded search)."""
    rng = np.random.default_rng(77)
    for _ in range(200):
        q0 = rng.uniform(-np.pi, np.pi, 6)
        theta = q0[1] + rng.uniform(-0.3, 0.3)
        roots = [x for x in arm.lock(2, theta).solve_gamma(arm.fk(q0)).roots if x.within_limits]
        if len(roots) >= 2:
            m = [float(arm.manipulability(x.q, locked_joint=2)) for x in roots]
            if m[0] < 0.7 * max(m):
                return arm.fk(q0), theta, roots, m
    raise AssertionError("no suitable target found")


def test_manipulability_weight_moves_the_choice_to_the_more_dexterous_root(arm):
    T0, theta, roots, m = _two_root_target(arm)
    plain = choose_grasp(arm, T0, 2, theta, weights=GraspWeights(motion=0.0))
    assert plain.success and math.isclose(abs(plain.winner.gamma), abs(roots[0].gamma), abs_tol=1e-12)
    dexterous = choose_grasp(arm, T0, 2, theta, weights=GraspWeights(motion=0.0, manipulability=1e3))
    assert dexterous.winner.manipulability > plain.winner.manipulability
    assert math.isclose(dexterous.winner.manipulability, max(c.manipulability for c in dexterous.candidates), rel_tol=1e-9)


def test_slide_and_tilt_are_optimized_and_stay_exact(arm):
    T0 = arm.fk(PAPER_T)
    env = Envelope(gamma_range=(-12 * DEG, 12 * DEG), slide_range=(-0.05, 0.05), tilt=3 * DEG)
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, q_ref=PAPER_Q0)
    assert r.success
    fixed = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=Envelope(gamma_range=(-12 * DEG, 12 * DEG)), q_ref=PAPER_Q0)
    assert r.winner.objective <= fixed.winner.objective + 1e-12  # a larger envelope is never worse
    for c in r.candidates:
        assert env.slide_range[0] - 1e-12 <= c.slide <= env.slide_range[1] + 1e-12
        assert math.hypot(*c.tilt) <= env.tilt + 1e-9
        dp, dr = pose_error(arm.fk(c.q), env.pose(T0, c.gamma, c.slide, c.tilt))
        assert dp <= 1e-9 and dr <= 1e-9 and c.q[1] == 52.0547 * DEG


@pytest.mark.parametrize("kw, word", [
    (dict(envelope=dict(axis="w")), "envelope.axis"),
    (dict(envelope=dict(gamma_range=(1.0, -1.0))), "envelope.gamma_range"),
    (dict(envelope=dict(slide_range=(0.1, -0.1))), "envelope.slide_range"),
    (dict(envelope=dict(tilt=-0.1)), "envelope.tilt"),
    (dict(joint=7), "joint"),
    (dict(theta=float("nan")), "theta"),
])
def test_bad_grasp_arguments(arm, kw, word):
    args = dict(joint=2, theta=0.9)
    with pytest.raises(InputError, match=word):
        env = Envelope(**kw.pop("envelope")) if "envelope" in kw else Envelope()
        args.update(kw)
        choose_grasp(arm, arm.fk(PAPER_T), args["joint"], args["theta"], envelope=env)


def _blocked_scene(arm):
    """A finger along tool +y and a target whose flange sits where the finger goes at the smallest
    root (γ = −10°); the rod being grasped (along tool x) is excluded from the clearance."""
    from robot.collision.distance import Body, ClearanceScene, Shape
    from robot.model.spatial import rot_x, rot_y, translation

    T0 = arm.fk(PAPER_T)
    T_small = T0 @ rot_x(-10.0000148 * DEG)
    grip = Body("gripper", [Shape.box([0.01, 0.15, 0.01], pose=translation([0, 0.085, 0]), name="finger")])
    target = Body("target", [Shape.cylinder(0.01, 0.4, pose=T0 @ rot_y(np.pi / 2), name="rod"),
                             Shape.box([0.02, 0.02, 0.02], pose=T_small @ translation([0, 0.10, 0]), name="flange")])
    return T0, ClearanceScene(grip, target, exclude=["rod"])


def test_collision_rejects_the_smallest_root_and_fcl_confirms_the_winner(arm):
    from planner.stages.grasp import grasp_geometry

    T0, scene = _blocked_scene(arm)
    geo = grasp_geometry(scene)
    need = 0.005
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, geometry=geo, min_clearance=need, q_ref=PAPER_Q0)
    smallest = min(r.candidates, key=lambda c: abs(c.gamma))
    assert round(math.degrees(smallest.gamma), 4) == -10.0
    assert not smallest.feasible and smallest.clearance < 0 and "FCL" in smallest.rejected
    w = r.winner
    assert r.success and w.feasible and abs(w.gamma) > abs(smallest.gamma)
    c = scene.clearance(arm.fk(w.q))  # the verdict, measured again on the returned joints
    assert c.distance >= need and not c.in_collision
    assert math.isclose(c.distance, w.clearance, abs_tol=1e-9)
    # without the geometry the optimizer would have taken the colliding root
    plain = choose_grasp(arm, T0, 2, 52.0547 * DEG, q_ref=PAPER_Q0)
    assert round(math.degrees(plain.winner.gamma), 4) == -10.0


def test_clearance_blocking_every_root_is_reported(arm):
    from planner.stages.grasp import grasp_geometry

    T0, scene = _blocked_scene(arm)
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, geometry=grasp_geometry(scene), min_clearance=0.5)
    assert not r.success and "rejected" in r.reason and "clearance" in r.reason
    assert r.candidates and not any(c.feasible for c in r.candidates)


def test_the_surrogate_stays_small_and_contains_each_shape(arm):
    """A big gripper and a finely faceted target: the NLP's surrogate is capped (points, planes per
    shape), and each capped shape's planes still contain the shape (the surrogate stays a lower bound)."""
    from planner.stages.grasp import SURROGATE_PLANES, SURROGATE_POINTS, grasp_geometry
    from robot.collision.distance import Body, ClearanceScene, Shape
    from robot.model.spatial import translation

    grip = Body("gripper", [Shape.box([0.3, 0.3, 0.3], name="palm")])
    ball = Shape.sphere(0.05, pose=translation([1.0, 0.2, 0.5]), name="ball")
    scene = ClearanceScene(grip, Body("target", [ball, Shape.cylinder(0.02, 0.3, pose=translation([1, 0, 0]), name="rod")]))
    s = grasp_geometry(scene, sections=64).surrogate
    assert len(s.points) <= SURROGATE_POINTS
    for pc in np.unique(s.piece):
        assert (s.piece == pc).sum() <= SURROGATE_PLANES
    rows = s.planes[s.piece == 0]
    V = np.asarray(ball.to_trimesh(sections=64).vertices)
    assert np.all(V @ rows[:, :3].T <= rows[:, 3] + 1e-9)


def test_the_nlp_is_kept_by_its_numbers_never_shared_by_a_different_scene():
    """The grasp NLP is cached under the numbers it is built from: an arm and a scene built again
    (new objects, the same numbers) reuse it; a scene that differs gets its own, whose answer is the
    one a fresh cache gives."""
    from planner.core.solvers import SolverCache
    from planner.stages.grasp import grasp_geometry
    from robot import Arm

    env = Envelope(slide_range=(-0.01, 0.01))
    cache, answers = SolverCache(), []
    for _ in range(2):
        arm = Arm.paper()
        T0, scene = _blocked_scene(arm)
        answers.append(choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, geometry=grasp_geometry(scene),
                                    min_clearance=0.005, q_ref=PAPER_Q0, solvers=cache))
    assert len(cache) == 1 and cache.hits == 1
    assert answers[0].winner.gamma == answers[1].winner.gamma and answers[0].winner.slide == answers[1].winner.slide
    from robot.collision.distance import Body, ClearanceScene, Shape
    from robot.model.spatial import translation

    grip = Body("gripper", [Shape.box([0.01, 0.15, 0.01], pose=translation([0, 0.085, 0]), name="finger")])
    other = ClearanceScene(grip, Body("target", [Shape.box([0.05, 0.05, 0.05], pose=T0 @ translation([0, -0.2, 0]),
                                                           name="block")]))
    moved = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, geometry=grasp_geometry(other), min_clearance=0.005,
                         q_ref=PAPER_Q0, solvers=cache)
    fresh = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, geometry=grasp_geometry(other), min_clearance=0.005,
                         q_ref=PAPER_Q0)
    assert len(cache) == 2
    assert [(c.gamma, c.slide, c.branch) for c in moved.candidates] == [(c.gamma, c.slide, c.branch) for c in fresh.candidates]


def test_an_envelope_fixing_slide_and_tilt_builds_no_nlp(arm):
    """At a fixed slide and tilt the exact roots are isolated: the seeds are the candidates, no
    NLP is built (a cold plan of such a problem pays no casadi build)."""
    from planner.core.solvers import SolverCache
    from planner.stages.grasp import EXACT_ROOT

    cache = SolverCache()
    r = choose_grasp(arm, arm.fk(PAPER_T), 2, 52.0547 * DEG, q_ref=PAPER_Q0, solvers=cache)
    assert r.success and round(math.degrees(r.winner.gamma), 4) == -10.0 and r.winner.branch == PAPER_BRANCH
    assert len(cache) == 0 and all(c.nlp_status.startswith(EXACT_ROOT) for c in r.candidates)


def test_the_surrogates_planes_are_kept_per_shape_by_its_numbers(arm, monkeypatch):
    """grasp_geometry with a cache: the planes of each shape are built once and reused for the same
    numbers (the surrogate bit for bit the one built without a cache); a moved shape gets its own."""
    from planner.core.solvers import SolverCache
    from planner.stages.grasp import grasp_geometry
    from robot.collision.distance import Body, ClearanceScene, Shape
    from robot.model.spatial import translation

    def scene(x):
        grip = Body("gripper", [Shape.box([0.01, 0.15, 0.01], pose=translation([0, 0.085, 0]), name="finger")])
        return ClearanceScene(grip, Body("target", [Shape.sphere(0.05, pose=translation([x, 0.2, 0.5]), name="ball")]))

    from planner.stages import grasp as g

    built, planes = [], g._planes
    monkeypatch.setattr(g, "_planes", lambda shp, sections: built.append(shp.name) or planes(shp, sections))
    cache = SolverCache()
    first, again = grasp_geometry(scene(1.0), solvers=cache), grasp_geometry(scene(1.0), solvers=cache)
    assert built == ["ball"]  # built once
    plain = grasp_geometry(scene(1.0))
    assert first.surrogate.key() == again.surrogate.key() == plain.surrogate.key()
    moved = grasp_geometry(scene(1.1), solvers=cache)
    assert moved.surrogate.key() != first.surrogate.key()
    assert np.array_equal(moved.surrogate.planes, grasp_geometry(scene(1.1)).surrogate.planes)


def test_the_nlps_clearance_derivatives_are_casadis_with_a_fraction_of_the_work():
    """With a surrogate the grasp NLP's Jacobian and Lagrangian Hessian chain the clearance's closed
    -form derivatives (in the tool pose) through the kinematics: equal to casadi's automatic
    differentiation of the same problem at random points (1e-8 relative), in under half its instructions;
    the same with a mask leaving out some terms and some whole pairs (a pruned surrogate)."""
    from planner.stages.grasp_nlp import ClearanceSurrogate
    from robot import Arm

    rng = np.random.default_rng(7)
    arm = Arm.paper()
    n = rng.normal(size=(12, 3))
    planes = np.c_[n / np.linalg.norm(n, axis=1, keepdims=True), rng.uniform(0.1, 0.3, 12)]
    planes[6:, 3] += planes[6:, :3] @ np.array([0.6, 0.1, 0.4])  # two pieces: one around the origin, one moved
    sur = ClearanceSurrogate(rng.uniform(-0.1, 0.1, size=(60, 3)), planes, np.repeat([0, 1], 6), beta=40.0)
    mask = rng.uniform(size=(12, 60)) < 0.6  # some (plane, point) terms left out, some pairs with none
    mask[:6, :10] = False
    for masked in (ClearanceSurrogate(sur.points, planes, sur.piece, 40.0, mask), sur):
        solver = _check_derivatives(arm, masked, rng)
    assert solver.get_function("nlp_hess_l").n_instructions() < 0.5 * _ad_hess(solver).n_instructions()


def _ad_hess(solver):
    import casadi as ca

    x, p, lam_f, lam_g = ca.SX.sym("x", 9), ca.SX.sym("p", 31), ca.SX.sym("lam_f"), ca.SX.sym("lam_g", 8)
    f, g = solver.oracle()(x, p)
    return ca.Function("ad_hess", [x, p, lam_f, lam_g], [ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0]])


def _check_derivatives(arm, sur, rng):
    """The grasp NLP of ``sur``: its Jacobian and Hessian are casadi's automatic ones at random points."""
    import casadi as ca

    from planner.stages.grasp_nlp import grasp_nlp

    solver = grasp_nlp(arm, 2, "x", sur)
    x, p = ca.SX.sym("x", 9), ca.SX.sym("p", 31)
    f, g = solver.oracle()(x, p)
    ad_hess = _ad_hess(solver)
    ad_jac = ca.Function("ad_jac", [x, p], [ca.gradient(f, x), ca.jacobian(g, x)])
    hess, jac = solver.get_function("nlp_hess_l"), solver.get_function("nlp_jac_fg")
    T0 = arm.fk(PAPER_T)
    for _ in range(3):
        xv = np.r_[rng.uniform(-0.3, 0.3, 4), PAPER_T[[0, 2, 3, 4, 5]] + rng.uniform(-0.3, 0.3, 5)]
        pv = np.r_[T0.ravel(order="F"), 52 * DEG, rng.uniform(0.1, 1.0, 6), 0.02, 0.005, 0.01, rng.uniform(-1, 1, 5)]
        lf, lg = rng.uniform(0.5, 2.0), rng.normal(size=8)
        want, got = np.array(ad_hess(xv, pv, lf, lg)), np.array(hess(xv, pv, lf, lg))
        assert np.allclose(got, want, rtol=1e-8, atol=1e-8 * np.abs(want).max())
        gf, jg = (np.array(v) for v in ad_jac(xv, pv))
        out = jac(xv, pv)
        assert np.allclose(np.array(out[1]).ravel(), gf.ravel(), rtol=1e-8, atol=1e-10)
        assert np.allclose(np.array(out[3]), jg, rtol=1e-8, atol=1e-10)
    return solver


def test_a_warm_start_gives_the_same_answer_from_a_handful_of_seeds(arm):
    """choose_grasp(warm=previous result): seeded from the previous best feasible candidates instead
    of the grid — the same winner for the same problem (with and without a scene) from at most
    WARM_SEEDS seeds; a θ stepped by 0.5° (an atlas) finds the cold search's winner too."""
    from planner.stages.grasp import WARM_SEEDS, grasp_geometry

    env = Envelope(gamma_range=(-math.pi / 4, math.pi / 4), slide_range=(-0.05, 0.05), tilt=5 * DEG)
    T0, theta = arm.fk(PAPER_T), 52.0547 * DEG
    Tb, scene = _blocked_scene(arm)
    cases = [dict(T0=T0, envelope=env), dict(T0=Tb, envelope=Envelope(slide_range=(-0.01, 0.01)),
                                             geometry=grasp_geometry(scene), min_clearance=0.005)]
    for kw in cases:
        cold = choose_grasp(arm, joint=2, theta=theta, q_ref=PAPER_Q0, **kw)
        warm = choose_grasp(arm, joint=2, theta=theta, q_ref=PAPER_Q0, warm=cold, **kw)
        assert cold.success and warm.success and warm.diagnostics["seeds"] <= WARM_SEEDS < cold.diagnostics["seeds"]
        a, b = cold.winner, warm.winner
        assert a.branch == b.branch and abs(a.gamma - b.gamma) <= 1e-9 and abs(a.slide - b.slide) <= 1e-9
        assert np.allclose(a.tilt, b.tilt, atol=1e-9) and abs(a.objective - b.objective) <= 1e-9
    step = theta + 0.5 * DEG
    cold = choose_grasp(arm, T0, 2, step, envelope=env, q_ref=PAPER_Q0)
    warm = choose_grasp(arm, T0, 2, step, envelope=env, q_ref=PAPER_Q0,
                        warm=choose_grasp(arm, T0, 2, theta, envelope=env, q_ref=PAPER_Q0))
    assert warm.winner.branch == cold.winner.branch and abs(warm.winner.objective - cold.winner.objective) <= 1e-9


def test_seeds_of_one_basin_are_polished_once(arm, monkeypatch):
    """Dozens of seeds converge to a few NLP answers: each distinct answer (1e-10, per branch) is
    polished to its exact root once — the root finder is called once per distinct answer, not once
    per seed."""
    from planner.stages import grasp as g

    answers, calls, now = [], [], []
    polish, root_near = g._polish, g._root_near

    def spy_polish(*a, **k):
        if k.get("memo") is None:
            return polish(*a, **k)
        answers.append((np.array(a[7], dtype=float), a[8]))  # the seed loop's (x, branch)
        now.append(float(a[7][0]))
        try:
            return polish(*a, **k)
        finally:
            now.pop()

    def spy_root_near(*a, **k):
        if now and a[4] == now[-1]:  # at the NLP answer's γ
            calls.append(a[4])
        return root_near(*a, **k)

    monkeypatch.setattr(g, "_polish", spy_polish)
    monkeypatch.setattr(g, "_root_near", spy_root_near)
    env = Envelope(gamma_range=(-math.pi / 4, math.pi / 4), slide_range=(-0.05, 0.05), tilt=5 * DEG)
    r = choose_grasp(arm, arm.fk(PAPER_T), 6, PAPER_Q0[5], envelope=env, q_ref=PAPER_Q0)
    distinct: list[tuple[np.ndarray, object]] = []
    for x, b in answers:
        if not any(b == e and np.abs(x - d).max() <= g.SAME_ANSWER for d, e in distinct):
            distinct.append((x, b))
    assert r.success and len(answers) > 3 * len(distinct)
    assert len(calls) <= len(distinct)


def test_manipulability_determinant_is_zero_at_an_exact_singularity() -> None:
    """The grasp NLP's det(JᵀJ) by elimination: equal to numpy's on a positive definite matrix,
    and 0 (with finite derivatives), not 0/0's NaN, when a pivot is exactly zero (two equal columns
    of J, as at an exact wrist singularity)."""
    import casadi as ca

    from planner.stages.grasp_nlp import _det_spd

    A = ca.SX.sym("A", 5, 5)
    S = (A + A.T) / 2
    d = _det_spd(S)
    f = ca.Function("det", [A], [d, ca.gradient(d, ca.vec(A))])
    J = np.random.default_rng(3).normal(size=(6, 5))
    value, _ = f(J.T @ J)
    assert float(value) == pytest.approx(np.linalg.det(J.T @ J), rel=1e-12)
    J[:, 3] = J[:, 0]                      # an exactly repeated column: the second pivot
    J[:, 1] = J[:, 0]                      # of the elimination is exactly 0
    value, grad = f(J.T @ J)
    assert float(value) == 0.0
    assert np.all(np.isfinite(np.asarray(grad)))


def test_the_surrogates_terms_are_pruned_with_a_proof_and_the_answer_is_the_same(arm, monkeypatch):
    """The plane bounds hold at every pose of the envelope (random γ, slide, tilt); a term left out
    is never within the soft margin where it could weigh (its pair's distance near min_clearance, its
    plane near the pair's largest), so the kept terms hold every pair that can bind; a far obstacle's
    pairs are all left out; and choose_grasp's candidates with the pruned surrogate are those with
    every term (1e-12)."""
    from planner.stages import grasp as g
    from planner.stages.grasp_prune import plane_bounds, pruned, relevant_terms, soft_margin
    from robot.collision.distance import Body, ClearanceScene, Shape
    from robot.model.spatial import translation

    T0, scene = _blocked_scene(arm)
    far = Shape.box([0.2, 0.2, 0.2], pose=T0 @ translation([0, 0, 0.6]), name="far")
    scene = ClearanceScene(scene.gripper, scene.target, obstacles=[Body("wall", [far])], exclude=["rod"])
    geo = g.grasp_geometry(scene)
    sur, need = geo.surrogate, 0.005
    env = Envelope(gamma_range=(-math.pi / 4, math.pi / 4), slide_range=(-0.01, 0.01), tilt=3 * DEG)
    lo, hi = plane_bounds(sur, T0, env)
    keep, margin = relevant_terms(sur, T0, env, need), soft_margin(sur)
    rng = np.random.default_rng(5)
    for _ in range(300):
        r, a = env.tilt * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        T = env.pose(T0, rng.uniform(*env.gamma_range), rng.uniform(*env.slide_range), (r * math.cos(a), r * math.sin(a)))
        D = (sur.points @ T[:3, :3].T + T[:3, 3]) @ sur.planes[:, :3].T - sur.planes[:, 3]  # n × m
        assert np.all(lo <= D.T + 1e-12) and np.all(D.T <= hi + 1e-12)
        for pc in np.unique(sur.piece):
            rows = sur.piece == pc
            pair = D[:, rows].max(axis=1)  # each point's distance to the piece
            near = pair <= need + margin  # a pair that could bind: every plane within the margin of its max kept
            assert np.all(keep[rows][:, near] | (D[near][:, rows].T < pair[near] - margin))
            assert np.all(keep[rows][:, near].any(axis=0))
    assert not keep[sur.piece == sur.piece.max()].any() and keep.any()  # the far wall (the last piece) is never near
    kw = dict(envelope=env, geometry=geo, min_clearance=need, q_ref=PAPER_Q0)
    cut = choose_grasp(arm, T0, 2, 52.0547 * DEG, **kw)
    assert pruned(sur, T0, env, need).counted()[1] < 0.5 * sur.counted()[1]
    monkeypatch.setattr(g, "pruned", lambda s, *_: s)
    full = choose_grasp(arm, T0, 2, 52.0547 * DEG, **kw)
    assert cut.success and full.success
    numbers = lambda c: np.array([c.gamma, c.slide, *c.tilt, c.objective])
    assert cut.winner.branch == full.winner.branch and np.abs(numbers(cut.winner) - numbers(full.winner)).max() <= 1e-12
    # every answer of a converged solve is the other's (a stalled solve's last step is at the rounding's mercy)
    for one, other in ((cut, full), (full, cut)):
        for c in (c for c in one.candidates if c.nlp_status.startswith("Solve_Succeeded")):
            assert any(o.branch == c.branch and o.feasible == c.feasible and np.abs(numbers(o) - numbers(c)).max() <= 1e-12
                       for o in other.candidates)


def test_without_a_manipulability_weight_the_nlp_has_no_manipulability_term(arm, monkeypatch):
    """w_m = 0: the NLP is built without the manipulability term (its −0·m adds only exact zeros) —
    the same objective and Jacobian bit for bit and the Hessian to rounding at random points, a
    quarter of the Hessian's instructions, its own cache entry, and choose_grasp's winner the one of
    the NLP with the term (1e-12)."""
    from planner.core.solvers import SolverCache
    from planner.stages import grasp as g
    from planner.stages.grasp_nlp import grasp_nlp

    full, lean = grasp_nlp(arm, 2, "x", None, True), grasp_nlp(arm, 2, "x", None, False)
    rng, T0 = np.random.default_rng(2), arm.fk(PAPER_T)
    for _ in range(5):
        x = np.r_[rng.uniform(-0.3, 0.3, 4), PAPER_T[[0, 2, 3, 4, 5]] + rng.uniform(-0.3, 0.3, 5)]
        p = np.r_[T0.ravel(order="F"), 52 * DEG, 1, 1, 1, 0, 0, 1e-3, 0.05, 0, 0.01, rng.uniform(-1, 1, 5)]
        for a_, b_ in zip(full.get_function("nlp_jac_fg")(x, p), lean.get_function("nlp_jac_fg")(x, p)):
            assert np.array_equal(np.array(a_), np.array(b_))
        lam = rng.normal(size=8)
        h1, h2 = (np.array(s.get_function("nlp_hess_l")(x, p, 1.0, lam)) for s in (full, lean))
        assert np.abs(h1 - h2).max() <= 1e-14 * np.abs(h1).max()
    assert lean.get_function("nlp_hess_l").n_instructions() < 0.3 * full.get_function("nlp_hess_l").n_instructions()
    env = Envelope(gamma_range=(-math.pi / 4, math.pi / 4), slide_range=(-0.05, 0.05), tilt=5 * DEG)
    cache = SolverCache()
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, q_ref=PAPER_Q0, solvers=cache)
    choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, q_ref=PAPER_Q0, solvers=cache,
                 weights=GraspWeights(manipulability=0.5))
    assert len(cache) == 2  # one NLP per term set
    monkeypatch.setattr(g, "grasp_nlp", lambda *a: grasp_nlp(*a[:4], True))
    w = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, q_ref=PAPER_Q0).winner
    assert r.winner.branch == w.branch
    assert np.allclose([r.winner.gamma, r.winner.slide, *r.winner.tilt, r.winner.objective],
                       [w.gamma, w.slide, *w.tilt, w.objective], rtol=0, atol=1e-12)


def test_tightening_measures_manipulability_only_on_the_point_it_keeps(arm, monkeypatch):
    """With a manipulability weight of 0 the tightening's trial points (most dropped) leave the
    manipulability unmeasured: it is measured inside the tightening only for a point kept; every
    candidate returned, a tightened one too, carries its measured manipulability bit for bit."""
    from planner.stages import grasp as g
    from robot import Arm

    T0, scene = _blocked_scene(arm)
    env = Envelope(gamma_range=(-math.pi / 4, math.pi / 4), slide_range=(-0.01, 0.01), tilt=3 * DEG)
    inside, measured, manip, tighten = [], [], Arm.manipulability, g._tighten
    monkeypatch.setattr(Arm, "manipulability", lambda self, q, **k: measured.append(bool(inside)) or manip(self, q, **k))

    def spy(*a, **k):
        inside.append(1)
        try:
            return tighten(*a, **k)
        finally:
            inside.pop()
    monkeypatch.setattr(g, "_tighten", spy)
    r = choose_grasp(arm, T0, 2, 52.0547 * DEG, envelope=env, geometry=g.grasp_geometry(scene), min_clearance=0.005,
                     q_ref=PAPER_Q0)
    tightened = sum("tightened by FCL" in c.nlp_status for c in r.candidates)
    assert r.success and tightened >= 1
    assert sum(measured) <= tightened  # (every trial point measured: 35 here)
    for c in r.candidates:
        assert c.manipulability == float(manip(arm, c.q, locked_joint=2))
        assert c.terms["manipulability"] == 0.0 and c.objective == sum(c.terms.values())
