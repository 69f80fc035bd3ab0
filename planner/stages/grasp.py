"""Choosing the grasp: an optimization over the task's grasp envelope (casadi), seeded from every
exact fault-tolerance root, checked with FCL.

The envelope around the nominal grasp ``T0`` (a tool pose): a rotation γ about the free tool axis
within ``gamma_range``, a slide ``s`` along that axis within ``slide_range`` (a rod may be grasped
anywhere along it) and a tilt (t1, t2) of the axis about the other two tool axes with
t1² + t2² ≤ ``tilt``²:

    T(γ, s, t) = T0 · Trans(s·e_axis) · R_u(t1) · R_v(t2) · R_axis(γ)

Decision: (γ, s, t1, t2) and the five free joints. Constraints: FK(q) = T(γ, s, t) exactly, joint
limits, clearance ≥ ``min_clearance``. Objective (minimized):

    w_γ·γ² + w_s·s² + w_t·(t1² + t2²) − w_m·m(q) − w_c·min(clearance, cap)

with m the locked arm's manipulability (:meth:`robot.Arm.manipulability`). The clearance inside
the NLP is a smooth surrogate (soft minimum of signed distances from gripper sample points to the
target's convex pieces); every candidate's clearance is then measured by FCL
(:mod:`robot.collision`) and that figure decides feasibility and ranking.

Global in practice: for every (slide, tilt) grid point every root of :meth:`LockedArm.solve_gamma`
in the envelope, on every branch, seeds one sqpmethod solve; each solution's γ is then polished to an
exact root on its branch at the optimized (s, t), so the reported joints reach the pose to FK
precision. The ranked candidates carry every objective term and their active constraints. An
envelope that fixes the slide and the tilt leaves the NLP nothing to move (the roots are isolated),
so then the seeds' exact roots are the candidates and no NLP is built.

The NLP is built once per (arm, joint, axis, surrogate) and kept in the caller's
:class:`planner.SolverCache` under the numbers it is built from, so a plan of the same problem,
or another task with the same arm and scene, reuses it. The NLP itself, and the closed-form
derivatives of its clearance surrogate, are in :mod:`planner.stages.grasp_nlp`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial
from typing import Any

import numpy as np
from casadi import DM

from planner.core.results import GraspCandidate, GraspResult
from planner.core.solvers import SolverCache, arm_key, content_key
from planner.core.status import Status
from planner.problem.envelope import Envelope, GraspWeights
from robot import Arm, Branch
from robot.core.checks import check_joint_number, check_joints, check_one_pose, check_scalar
from robot.core.errors import InputError
from robot.fault.sweep import GammaSweep
from robot.model.branch import on_branch
from robot.model.spatial import angle_diff

from .grasp_nlp import ClearanceSurrogate, grasp_nlp
from .grasp_prune import pruned

#: Solutions equal within this (rad, m) are one candidate.
SAME = 1e-7
#: Two NLP answers this near in every coordinate (rad, m) on one branch polish to one candidate.
SAME_ANSWER = 1e-10
#: Arms with no closed form: the exact root a seed or an NLP answer polishes to lies this near its joints [rad].
SAME_CONFIGURATION = 0.5


class GraspGeometry:
    """The grasp's collision model: the measured clearance [m] of the gripper at a tool pose (the
    verdict) and the smooth surrogate the NLP uses. Build with :func:`grasp_geometry`."""

    def __init__(self, clearance: Callable[[np.ndarray], float], surrogate: ClearanceSurrogate) -> None:
        self.clearance = clearance
        self.surrogate = surrogate

    def measured_once(self) -> GraspGeometry:
        """This geometry with a memo of its verdicts, for one :func:`choose_grasp` call: a tool pose
        that rounds to one measured before at :data:`SAME_POSE` (so within it in every entry) gets
        that clearance — a seed's two wrist flips, a candidate's twin: one pose, one FCL query."""
        seen: dict[bytes, float] = {}

        def clearance(T: np.ndarray) -> float:
            key = np.round(np.asarray(T, dtype=float)[:3] / SAME_POSE).astype(np.int64).tobytes()
            if key not in seen:
                seen[key] = self.clearance(T)
            return seen[key]
        return GraspGeometry(clearance, self.surrogate)


#: Two tool poses within this in every entry (rad, m) have one FCL clearance (within ~1e-12 m).
SAME_POSE = 1e-12


@dataclass
class PolishMemo:
    """What the seed loop of one :func:`choose_grasp` call has polished: ``known``, the candidates
    so far (a root equal to one of them is not measured again; None: every root is measured, as with
    geometry, where each seed's answer is tightened), and the NLP answers polished so far, each with
    its candidate or None (no root on its branch there)."""

    known: list[GraspCandidate] | None = None
    answers: list[tuple[np.ndarray, Branch | None, GraspCandidate | None]] = field(default_factory=list)

    def answer(self, x: np.ndarray, branch: Branch | None) -> tuple[bool, GraspCandidate | None]:
        """(seen, candidate): whether an answer within :data:`SAME_ANSWER` of ``x`` (every
        coordinate) on ``branch`` was polished before, and its candidate (None: it had no root)."""
        for xo, b, c in self.answers:
            if b == branch and np.abs(x - xo).max() <= SAME_ANSWER:
                return True, c
        return False, None

    def remember(self, x: np.ndarray, branch: Branch | None, cand: GraspCandidate | None) -> None:
        """Keep NLP answer ``x`` on ``branch`` and what it polished to."""
        self.answers.append((np.array(x, dtype=float), branch, cand))

    def known_as(self, branch: Branch | None, gamma: float, slide: float, tilt: tuple[float, float],
                 q: np.ndarray) -> GraspCandidate | None:
        """The known candidate that the root (branch, γ, s, t, q) is (within :data:`SAME`), or None."""
        return next((o for o in self.known or () if _same_root(branch, gamma, slide, tilt, q, o)), None)


#: The surrogate's size: at most this many gripper surface points, and planes per counted shape
#: (a hull with more faces is replaced by its 26-plane outer bounding polytope, which contains it,
#: so the surrogate stays a lower bound). Its cost in the NLP grows with their product.
SURROGATE_POINTS = 120
SURROGATE_PLANES = 26
#: The 26 outward directions of the bounding polytope: the axes, the face and the body diagonals.
_KDOP = np.array([(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)], float)
_KDOP /= np.linalg.norm(_KDOP, axis=1, keepdims=True)


def _planes(shape: Any, sections: int) -> np.ndarray:
    """Outward half-spaces ``(m, 4)`` rows ``(n, b)``, n·x ≤ b, whose intersection contains ``shape``."""
    hull = shape.to_trimesh(sections=sections).convex_hull
    n = np.asarray(hull.face_normals)
    rows = np.unique(np.round(np.c_[n, np.einsum("ij,ij->i", n, np.asarray(hull.triangles)[:, 0])], 9), axis=0)
    if len(rows) <= SURROGATE_PLANES:
        return rows
    V = np.asarray(hull.vertices)
    return np.c_[_KDOP, (V @ _KDOP.T).max(axis=0)]


def _shape_key(shape: Any, sections: int) -> tuple[Any, ...]:
    """What :func:`_planes` of ``shape`` depends on: its kind and numbers (pose, sizes, mesh)."""
    empty = np.zeros(0)
    return ("surrogate planes", shape.kind, sections,
            content_key(shape.pose, empty if shape.extents is None else shape.extents, [shape.radius, shape.length],
                        empty if shape.vertices is None else shape.vertices, empty if shape.faces is None else shape.faces))


def grasp_geometry(scene: Any, *, spacing: float = 0.01, sections: int = 16,
                   solvers: SolverCache | None = None) -> GraspGeometry:
    """A :class:`GraspGeometry` from a :class:`robot.collision.ClearanceScene`.

    The verdict is the scene's signed clearance (FCL, certified lower bound) to the target — its
    excluded grasped feature left out — and every obstacle. The surrogate samples the gripper's
    surface every ``spacing`` [m] (coarser when that gives more than :data:`SURROGATE_POINTS`) and
    bounds every other counted shape by the planes of its convex hull (curved shapes faceted with
    ``sections`` segments; at most :data:`SURROGATE_PLANES` planes each). ``solvers``: where each
    shape's planes are kept for the next plan (a convex hull costs up to 30 ms; default: not kept).
    """
    from robot.collision.distance import sample_points  # python-fcl: only for a problem with geometry

    spacing = check_scalar(spacing, "spacing", positive=True)
    pts = sample_points(scene.gripper, spacing)
    while len(pts) > SURROGATE_POINTS:
        spacing *= math.sqrt(len(pts) / SURROGATE_POINTS) * 1.05
        pts = sample_points(scene.gripper, spacing)
    planes, piece = [], []
    for k, (_, shp) in enumerate(scene.counted_shapes()):
        rows = (_planes(shp, sections) if solvers is None else
                solvers.piece(_shape_key(shp, sections), partial(_planes, shp, sections)))
        planes.append(rows)
        piece.append(np.full(len(rows), k))
    if not planes:
        raise InputError("geometry: nothing to keep clear of (every target shape is excluded and there are no obstacles)")
    sur = ClearanceSurrogate(np.ascontiguousarray(pts), np.vstack(planes), np.concatenate(piece))
    return GraspGeometry(scene.distance, sur)


# ------------------------------------------------------------------------------------ driver
def choose_grasp(
    arm: Arm,
    T0: Any,
    joint: int,
    theta: float,
    *,
    envelope: Envelope = Envelope(),
    weights: GraspWeights = GraspWeights(),
    geometry: GraspGeometry | None = None,
    min_clearance: float = 0.0,
    q_ref: Any = None,
    slide_samples: int = 3,
    tilt_samples: int = 4,
    solvers: SolverCache | None = None,
    warm: GraspResult | None = None,
) -> GraspResult:
    """Choose the grasp for joint ``joint`` (1..6) locked at ``theta`` [rad] around the nominal
    tool pose ``T0 (4, 4)``; ``q_ref (6,)`` [rad] is the arm's current configuration (default: all
    free joints at 0 and the locked one at θ). See the module docstring. Infeasible is a result.
    ``min_clearance`` [m]: the FCL clearance a feasible grasp keeps (with ``geometry``). ``solvers``:
    where the NLP is kept for reuse (default: built for this call). ``warm``: a previous result of
    the same arm, joint and envelope that the caller opts into (a replanning loop, an atlas stepping
    θ): the search is seeded from the roots nearest its best :data:`WARM_SEEDS` feasible candidates
    instead of the (slide, tilt) grid — a few NLP solves instead of dozens, the answer the best of
    the basins near the previous ones (the same answer for the same problem); a result with no
    feasible candidate, or no such root now, falls back to the grid. Default None: the grid."""

    T0 = check_one_pose(T0, "T0")
    joint = check_joint_number(joint)
    theta = check_scalar(theta, "theta")
    need = check_scalar(min_clearance, "min_clearance", nonneg=True)
    q_ref = np.zeros(6) if q_ref is None else check_joints(q_ref, "q_ref").reshape(6).copy()
    q_ref[joint - 1] = theta
    locked = arm.lock(joint, theta)
    seeds = [] if warm is None else _warm_seeds(locked, T0, envelope, warm)
    seeds = seeds or _seeds(locked, T0, envelope, slide_samples, tilt_samples)
    if not seeds:
        return _infeasible(arm, locked, T0, envelope, "no exact fault-tolerance root inside the envelope")
    level = need if weights.clearance == 0 else max(need, weights.clearance_cap)  # where the clearance counts
    solve = _solve_from(arm, joint, envelope, None if geometry is None else pruned(geometry.surrogate, T0, envelope, level),
                        weights.manipulability > 0, solvers)
    free = np.delete(np.arange(6), joint - 1)
    w = [weights.gamma, weights.slide, weights.tilt, weights.manipulability, weights.clearance, weights.motion]
    p_fixed = np.concatenate([T0.ravel(order="F"), [theta], w, [weights.clearance_cap, need, envelope.tilt**2]])
    fixed = _bounds(arm, free, envelope, need, geometry is not None)
    candidates: list[GraspCandidate] = []
    memo = PolishMemo(candidates if geometry is None else None)  # the NLP answers polished so far
    geometry = None if geometry is None else geometry.measured_once()
    for gam, s, t, q, branch in seeds:
        x0 = np.r_[gam, s, t[0], t[1], q[free]]
        x, status = solve(x0, dict(p=np.r_[p_fixed, _near(q_ref, q)[free]], **fixed))
        cand = _polish(arm, locked, T0, envelope, weights, geometry, need, x, branch, status, (gam, s, t, q), q_ref,
                       memo=memo)
        found = [cand]
        if cand is not None and geometry is not None and cand.feasible:  # keep the NLP's own answer too: more margin
            found.insert(0, _tighten(arm, locked, T0, envelope, weights, geometry, need, x, branch, status,
                                     (gam, s, t, q), q_ref, cand))
        for c in found:
            if c is not None and not any(_same(c, o) for o in candidates):
                candidates.append(c)
    for c in [c for c in candidates if c.feasible]:  # both wrist flips (an NLP may fail on one)
        if c.branch is None:
            continue  # an arm with no closed form: no branches, no twins
        flip = Branch(c.branch.shoulder, c.branch.elbow, -c.branch.wrist)
        if not any(o.branch == flip and np.abs(o.pose - c.pose).max() <= 1e-12 for o in candidates):
            xt = np.r_[c.gamma, c.slide, c.tilt[0], c.tilt[1], np.delete(c.q, joint - 1)]
            twin = _polish(arm, locked, T0, envelope, weights, geometry, need, xt,
                           flip, c.nlp_status + " (wrist-flip twin)", (c.gamma, c.slide, c.tilt, c.q), q_ref)
            if twin is not None and twin.branch == flip and np.abs(twin.pose - c.pose).max() <= 1e-12:
                candidates.append(twin)
    ranked = sorted(candidates, key=lambda c: (not c.feasible, c.objective))
    if not ranked or not ranked[0].feasible:
        why = ranked[0].rejected if ranked else "no candidate survived"
        res = _infeasible(arm, locked, T0, envelope, f"every root in the envelope is rejected ({why})")
        return GraspResult(False, Status.INFEASIBLE, res.reason, None, tuple(ranked), res.diagnostics)
    win = ranked[0]
    return GraspResult(True, Status.OK, winner_reason(ranked, envelope), win, tuple(ranked), {"seeds": len(seeds)})


def _bounds(arm: Arm, free: np.ndarray, env: Envelope, need: float, geometry: bool) -> dict[str, DM]:
    """The grasp NLP's bounds on x and g, as casadi's DM once per call (not converted per seed)."""
    (g_lo, g_hi), (s_lo, s_hi), tl = env.gamma_range, env.slide_range, env.tilt
    return {"lbx": DM(np.r_[g_lo, s_lo, -tl, -tl, arm.q_min[free]]), "ubx": DM(np.r_[g_hi, s_hi, tl, tl, arm.q_max[free]]),
            "lbg": DM(np.r_[np.zeros(6), -np.inf, 0.0 if geometry else need - 1.0]), "ubg": DM(np.r_[np.zeros(6), 0.0, np.inf])}


#: The candidates' ``nlp_status`` when the envelope fixes the slide and the tilt (no NLP is run).
EXACT_ROOT = "exact root (the envelope fixes the slide and tilt: no NLP)"


def _solve_from(arm: Arm, joint: int, envelope: Envelope, sur: ClearanceSurrogate | None, manipulability: bool,
                solvers: SolverCache | None) -> Callable[[np.ndarray, dict[str, Any]], tuple[np.ndarray, str]]:
    """``solve(x0, bounds) -> (x, status)``: the grasp NLP from ``x0`` (kept in ``solvers`` under the
    numbers it is built from: the arm's, the joint, the axis and the surrogate's — ``sur``, the
    geometry's counting only the terms that can matter over the envelope — and whether it has the
    manipulability term: without it for a weight of 0, the same numbers cheaper). When the envelope
    fixes the slide and the tilt, the seed itself: at a fixed (s, t) the exact roots are isolated, and
    :func:`_polish` answers with the seed's root whatever the NLP did, so it is neither built nor run."""
    (s_lo, s_hi), tl = envelope.slide_range, envelope.tilt
    if not (s_hi > s_lo or tl > 0):
        return lambda x0, _: (x0, EXACT_ROOT)
    key = ("grasp", arm_key(arm), joint, envelope.axis, None if sur is None else sur.key(), manipulability)
    solver, _ = (SolverCache() if solvers is None else solvers).get(
        key, lambda: grasp_nlp(arm, joint, envelope.axis, sur, manipulability))

    def solve(x0: np.ndarray, bounds: dict[str, Any]) -> tuple[np.ndarray, str]:
        sol = solver(x0=x0, **bounds)
        st = solver.stats()
        return (np.array(sol["x"]).ravel() if st["success"] else x0), str(st["return_status"])
    return solve


def winner_reason(ranked: list[GraspCandidate], envelope: Envelope) -> str:
    """The grasp stage's reason for the ``ranked`` candidates (feasible first): the winner, and of
    how many feasible candidates it is the best (the count the summary prints)."""
    win, (s_lo, s_hi) = ranked[0], envelope.slide_range
    return (f"γ = {math.degrees(win.gamma):.4f}°{on_branch(win.branch)}"
            + (f", slide {win.slide * 1e3:.1f} mm" if s_hi > s_lo else "")
            + (f", tilt {math.degrees(math.hypot(*win.tilt)):.3f}°" if envelope.tilt > 0 else "")
            + (f", clearance {win.clearance * 1e3:.1f} mm" if win.clearance is not None else "")
            + f", manipulability {win.manipulability:.4f}; best of {sum(c.feasible for c in ranked)} feasible candidate(s)")


def _seeds(locked, T0, env: Envelope, slide_samples: int, tilt_samples: int):
    """(γ, s, t, q, branch) for every exact root in the envelope at every (slide, tilt) grid point."""
    s_lo, s_hi = env.slide_range
    slides = np.linspace(s_lo, s_hi, max(1, slide_samples)) if s_hi > s_lo else np.array([s_lo])
    tilts = [(0.0, 0.0)]
    if env.tilt > 0:  # the centre and a ring at the full tilt; the NLP moves freely in between
        ring = np.linspace(0, 2 * math.pi, max(1, tilt_samples), endpoint=False)
        tilts += [(env.tilt * math.cos(a), env.tilt * math.sin(a)) for a in ring]
    out: list[tuple[float, float, tuple[float, float], np.ndarray, Branch]] = []
    for s in slides:
        for t in tilts:
            roots = locked.solve_gamma(env.base(T0, float(s), t), env.axis, gamma_range=env.gamma_range)
            out.extend((r.gamma, float(s), t, r.q, r.branch) for r in roots.roots if r.within_limits)
    return out


#: A warm start seeds from this many of the previous result's best feasible candidates.
WARM_SEEDS = 4


def _warm_seeds(locked, T0, env: Envelope, warm: GraspResult):
    """(γ, s, t, q, branch) seeds of a warm start: at each of the best :data:`WARM_SEEDS` feasible
    candidates' (slide, tilt) of ``warm`` (clipped to the envelope), the exact root on its branch
    nearest its γ (θ or the target may have moved since; an arm with no closed form: the root
    nearest its joints)."""
    out: list[tuple[float, float, tuple[float, float], np.ndarray, Branch]] = []
    for c in [c for c in warm.candidates if c.feasible][:WARM_SEEDS]:
        s = min(max(c.slide, env.slide_range[0]), env.slide_range[1])
        h = math.hypot(*c.tilt)
        t = c.tilt if h <= env.tilt else (c.tilt[0] * env.tilt / h, c.tilt[1] * env.tilt / h)
        roots = [r for r in locked.solve_gamma(env.base(T0, s, t), env.axis, gamma_range=env.gamma_range).roots
                 if r.within_limits and r.branch == c.branch]
        r = min(roots, key=lambda r: abs(r.gamma - c.gamma) if c.branch is not None
                else float(np.abs(angle_diff(r.q, c.q)).max()), default=None)
        if r is not None and not any(o[4] == r.branch and o[0] == r.gamma and o[1] == s and o[2] == t for o in out):
            out.append((r.gamma, s, t, r.q, r.branch))
    return out


def _near(q_ref: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``q_ref`` shifted by whole turns per joint to lie within π of ``q`` (joint motion is modulo 2π)."""
    return q + angle_diff(q_ref, q)


def _polish(arm, locked, T0, env, weights, geometry, need, x, branch, status, seed, q_ref, memo=None, trial=False):
    """Make the NLP's answer exact: at its (s, t), the root on its branch nearest its γ; measure it.
    None when there is no such root, or when it is one of the ``memo``'s known candidates already
    (then it is not measured again: seeds of one basin polish to the same root). ``memo``: the NLP
    answers polished so far (a :class:`PolishMemo`, extended here); an answer within
    :data:`SAME_ANSWER` of one of them (every coordinate) on its branch is that candidate (or, when
    that one had no root, falls back to its own seed without looking again). ``trial``: a trial
    point of :func:`_tighten`, most of them dropped — with a manipulability weight of 0 (its term
    −0·m, −0.0 whatever m) the manipulability is left NaN, for :func:`_with_manipulability` to fill
    in on the one kept."""
    gam0, s0, t0, _ = seed
    s, t = float(x[1]), (float(x[2]), float(x[3]))
    lo, hi = env.gamma_range
    r, moved = None, False
    if abs(s - s0) <= SAME and abs(t[0] - t0[0]) <= SAME and abs(t[1] - t0[1]) <= SAME:
        s, t = s0, t0  # the envelope pose did not move: the seed root is the exact answer
        r = _root_near(locked, env.base(T0, s, t), env.axis, branch, gam0, lo, hi, seed[3])
    else:
        seen, hit = (False, None) if memo is None else memo.answer(x, branch)
        if hit is not None:
            return hit
        if not seen:  # (an answer polished before to no root on its branch: to the seed again)
            r = _root_near(locked, env.base(T0, s, t), env.axis, branch, float(x[0]), lo, hi,
                           np.insert(np.asarray(x[4:], dtype=float), locked.index, locked.angle))
            if r is None and memo is not None:
                memo.remember(x, branch, None)
        moved = r is not None and memo is not None
        if r is None:  # the NLP left the branch's feasible set: keep the exact seed instead
            s, t, status = s0, t0, status + " (kept seed)"
            r = _root_near(locked, env.base(T0, s, t), env.axis, branch, gam0, lo, hi, seed[3])
    if r is None:
        return None
    twin = None if memo is None else memo.known_as(r.branch, r.gamma, s, t, r.q)
    if twin is not None:
        if moved:
            memo.remember(x, branch, twin)
        return None
    manip = math.nan if trial and weights.manipulability == 0 else float(arm.manipulability(r.q, locked_joint=locked.joint))
    pose = env.pose(T0, r.gamma, s, t)
    clearance = None if geometry is None else float(geometry.clearance(arm.fk(r.q)))
    term = {
        "gamma": weights.gamma * r.gamma**2,
        "slide": weights.slide * s**2,
        "tilt": weights.tilt * (t[0] ** 2 + t[1] ** 2),
        "manipulability": -0.0 if math.isnan(manip) else -weights.manipulability * manip,
        "clearance": 0.0 if clearance is None else -weights.clearance * min(clearance, weights.clearance_cap),
        "motion": weights.motion * float(np.sum((r.q - _near(q_ref, r.q)) ** 2)),
    }
    rejected = None
    if clearance is not None and clearance < need:
        rejected = f"clearance {clearance * 1e3:.2f} mm < min_clearance {need * 1e3:.2f} mm (FCL)"
    active = _active(arm, locked, env, need, r, s, t, clearance)
    cand = GraspCandidate(r.gamma, s, t, r.q, r.branch, pose, float(sum(term.values())), term, manip, clearance, active,
                          rejected is None, rejected, r.position_error, r.orientation_error, status)
    if moved:
        memo.remember(x, branch, cand)
    return cand


def _tighten(arm, locked, T0, env, weights, geometry, need, x, branch, status, seed, q_ref, cand, steps: int = 8):
    """The NLP's clearance is a smooth lower bound, so with geometry it may stop short: farther
    along the slide or tilt than FCL requires. Walk back along the segment from its (γ, s, t) to the
    seed's by bisection while FCL still measures ``min_clearance``, polishing every trial point to an
    exact root; keep the point with the lowest objective (the NLP's own answer if nothing beats it)."""
    gam0, s0, t0, _ = seed
    if abs(cand.slide - s0) <= SAME and abs(cand.tilt[0] - t0[0]) <= SAME and abs(cand.tilt[1] - t0[1]) <= SAME:
        return cand

    def at(lam: float):
        xl = np.array(x, dtype=float)
        xl[0] = gam0 + lam * (cand.gamma - gam0)
        xl[1] = s0 + lam * (cand.slide - s0)
        xl[2] = t0[0] + lam * (cand.tilt[0] - t0[0])
        xl[3] = t0[1] + lam * (cand.tilt[1] - t0[1])
        c = _polish(arm, locked, T0, env, weights, geometry, need, xl, branch, status + " (tightened by FCL)", seed, q_ref,
                    trial=True)
        return c if c is not None and c.feasible and c.branch == branch else None

    best, lo, hi = cand, 0.0, 1.0
    for lam in [0.0] + [None] * steps:
        mid = lam if lam is not None else 0.5 * (lo + hi)
        c = at(mid)
        if c is not None:
            hi = mid
            if c.objective < best.objective:
                best = c
            if mid == 0.0:
                break  # the seed itself clears: nothing nearer to find
        else:
            lo = mid
    return best if best is cand else _with_manipulability(arm, locked, best)


def _with_manipulability(arm, locked, c: GraspCandidate) -> GraspCandidate:
    """``c`` with its manipulability measured (a :func:`_polish` trial point leaves it NaN)."""
    if not math.isnan(c.manipulability):
        return c
    return replace(c, manipulability=float(arm.manipulability(c.q, locked_joint=locked.joint)))


def _root_near(locked, T_base, axis, branch, gamma, lo, hi, q_hint, window=math.radians(3.0)):
    """The exact root on ``branch`` nearest ``gamma`` within ±window (clipped to [lo, hi]), or None.
    An arm with no closed form has no branches (``branch`` None): the root whose joints lie nearest
    ``q_hint (6,)`` instead, within :data:`SAME_CONFIGURATION` rad."""
    a, b = max(lo, gamma - window), min(hi, gamma + window)
    if b <= a:
        return None
    roots = [r for r in locked.solve_gamma(T_base, axis, gamma_range=(a, b)).roots if r.branch == branch and r.within_limits]
    if branch is None:
        near = [(float(np.abs(angle_diff(r.q, q_hint)).max()), r) for r in roots]
        return min((dr for dr in near if dr[0] <= SAME_CONFIGURATION), key=lambda dr: dr[0], default=(0.0, None))[1]
    return min(roots, key=lambda r: abs(r.gamma - gamma), default=None)


def _active(arm, locked, env, need, r, s, t, clearance, tol=1e-6) -> tuple[str, ...]:
    act = []
    lo, hi = env.gamma_range
    if hi - lo < 2 * math.pi - 1e-9 and min(abs(r.gamma - lo), abs(r.gamma - hi)) <= tol:
        act.append("gamma_range")
    if env.slide_range[1] > env.slide_range[0] and min(abs(s - env.slide_range[0]), abs(s - env.slide_range[1])) <= tol:
        act.append("slide_range")
    if env.tilt > 0 and abs(math.hypot(*t) - env.tilt) <= tol:
        act.append("tilt")
    for i in np.flatnonzero((np.abs(r.q - arm.q_min) <= tol) | (np.abs(r.q - arm.q_max) <= tol)):
        if i != locked.index:
            act.append(f"joint {i + 1} limit")
    if clearance is not None and abs(clearance - need) <= 1e-4:
        act.append("min_clearance")
    return tuple(act)


def _same(a: GraspCandidate, b: GraspCandidate) -> bool:
    return _same_root(a.branch, a.gamma, a.slide, a.tilt, a.q, b)


def _same_root(branch, gamma, slide, tilt, q, b: GraspCandidate) -> bool:
    """Whether the root (branch, γ, s, t, q) is candidate ``b`` (within :data:`SAME`)."""
    return (branch == b.branch and abs(gamma - b.gamma) <= SAME and abs(slide - b.slide) <= SAME
            and abs(tilt[0] - b.tilt[0]) <= SAME and abs(tilt[1] - b.tilt[1]) <= SAME
            and (branch is not None or float(np.abs(angle_diff(q, b.q)).max()) <= SAME))


def _infeasible(arm, locked, T0, env: Envelope, headline: str) -> GraspResult:
    """Say why nothing in the envelope works: compensation range against θ, the nearest root outside
    (the γ sweep of ``T0`` that tells the ranges, with θ's roots, is carried on the result)."""

    th = math.degrees(locked.angle)
    ranges = {}
    sw = locked.sweep(T0, env.axis) if arm.closed_form else None  # closed forms: branches' ranges and θ's roots
    for c in sw.curves if isinstance(sw, GammaSweep) else ():
        if c.joint_range:  # shift each branch's range by whole turns to sit nearest θ
            a, b = (math.degrees(v) for v in c.joint_range)
            k = round((th - 0.5 * (a + b)) / 360.0)
            ranges[str(c.branch)] = (a + 360.0 * k, b + 360.0 * k)
    all_roots = locked.solve_gamma(T0, env.axis).roots
    lo, hi = env.gamma_range
    outside = [r for r in all_roots if r.within_limits and not (lo <= r.gamma <= hi)]
    nearest = min(outside, key=lambda r: min(abs(r.gamma - lo), abs(r.gamma - hi)), default=None)
    parts = [headline]
    far = arm.beyond_reach(T0)
    if far is not None:
        parts.append(far)
    elif not all_roots and not arm.closed_form:
        parts.append(f"no γ of the full turn makes the target reachable with joint {locked.joint} locked at {th:.4f}° "
                     "(every root of the virtual-joint chain checked)")
    elif not all_roots:
        covered = [b for b, (a, c) in ranges.items() if a <= th <= c]
        parts.append(f"joint {locked.joint} locked at {th:.4f}° lies outside the compensation range of every branch"
                     if not covered else f"joint {locked.joint} at {th:.4f}° is only reachable on {covered} outside the joint limits")
    elif nearest is not None:
        parts.append(f"nearest exact γ outside the envelope: {math.degrees(nearest.gamma):.4f}°{on_branch(nearest.branch)}")
    diagnostics = {"compensation_range_deg": ranges, "locked_angle_deg": th,
                   "nearest_gamma_outside_deg": None if nearest is None else math.degrees(nearest.gamma)}
    return GraspResult(False, Status.INFEASIBLE, "; ".join(parts), None, (), diagnostics, sweep=sw)
