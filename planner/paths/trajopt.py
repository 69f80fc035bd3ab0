"""Trajectory optimization of the locked arm's Cartesian line (casadi), polished to exact roots.

:func:`planner.line.cartesian_line` turns each slerped waypoint W_i about the free tool axis by
the one γ_i its IK branch allows. With a tilt tolerance (the free axis may tilt off the slerped
one by up to ``tilt`` [rad]) every waypoint has a 2-D family of exact solutions, and one joint
optimization over all waypoints can do better. :func:`optimize_line` solves it:

Decision: the five free joints at every interior waypoint (the first and last waypoints are the
start configuration and the goal, fixed). Constraints per interior waypoint: the tool position is
the line's position (3 equalities); the tool's free axis a = R_rel[:, k] (R_rel = W_iᵀ·R_tool,
k = AXES[axis]) lies within ``tilt`` of the slerped axis: ``a_u = a_v = 0`` (2 equalities) for
tilt = 0, ``a_k ≥ cos(tilt)`` (1 inequality) otherwise; joint limits as bounds.

Objective (see :func:`objective`; h = 1/(M−1), so every term is an integral over the path
parameter s ∈ [0, 1] and the weights mean the same for any waypoint count M)::

    J = w_γ·h·Σ γ_i² + w_s·Σ ‖q_{i+1} − 2q_i + q_{i−1}‖² / h³ + w_t·h·Σ tilt_i² − w_m·mean_i m(q_i)

γ_i = 2·atan2(R_rel[v, u] − R_rel[u, v], 1 + tr R_rel) is the twist of the tool about the free
axis (swing–twist decomposition; u, v the next two axes cyclically, for axis x: y, z), tilt_i the
angle between the two free axes, m the locked arm's manipulability sqrt(det(JᵀJ)) of the 6×5 Jacobian, and the smoothness
sum runs over the interior waypoints with the fixed ends included in the differences.

Polish: the NLP's answer is only as accurate as its tolerance. At each interior waypoint its tilt
is read as (t1, t2) with the axis of W_i·R_u(t1)·R_v(t2) (u, v the next two axes cyclically,
:meth:`planner.grasp.Envelope.base`'s convention), and γ becomes the exact root on the path's IK
branch nearest the NLP's (:meth:`robot.fault.locked.LockedArm.continue_gamma`), so the final joints reach
W_i·R_u(t1)·R_v(t2)·R_axis(γ_i) to FK precision with the locked joint bit-exact. If the NLP or the
polish fails, or the polished objective is not below the continuation's, the continuation is
returned unchanged: the answer is never worse.

Solver: ipopt (exact Hessian, MUMPS), fed the per-waypoint SX derivatives (one casadi Function,
``.map(N)``-ed over the waypoints, assembled block-diagonally); built once per (arm, joint, axis,
M, tilt > 0, w_m > 0) in about 0.03 s. Measured on the paper's case 1 line (100 interior waypoints,
500 variables), warm-started from the continuation: ipopt 0.02 s at tilt 0 (1 iteration) and
0.09 s at tilt 2° (13 iterations; 0.04 s / 0.27 s with the manipulability term). sqpmethod + qrqp
was no faster (0.12 s at tilt 2°, 7 iterations) and fails at tilt 0, where the warm start is
already the solution ("Search_Direction_Becomes_Too_Small"), so ipopt is used. Letting casadi
differentiate the mapped graph itself cost 1.1 s per solve; expanding it to SX, 1.6–5 s to build.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from planner.core.solvers import SolverCache, arm_key
from planner.core.symbolic import fk_frames_sx
from robot import BRANCHES, Arm
from robot.core.checks import check_joint_number, check_joints, check_scalar
from robot.core.errors import InputError
from robot.fault.locked import LockedArm
from robot.model.spatial import AXES, angle_diff, pose_error, rot_axis, rotation_angle

from .line import TOL, CartesianPath

#: How far [rad] the exact root may lie from the NLP's γ and still count as its polish.
POLISH_TOL = 1e-6
#: How far [rad] the polished joints may differ from the NLP's (a larger gap means another branch).
BRANCH_TOL = 1e-4
#: Final checks: FK position on the line [m], FK vs target [m, rad].
EXACT = 1e-9


@dataclass(frozen=True)
class TrajOptWeights:
    """Objective weights (see the module docstring): ``gamma`` [1/rad²] on ∫γ² ds, ``smooth``
    [1/rad²] on ∫‖d²q/ds²‖² ds, ``tilt`` [1/rad²] on ∫tilt² ds, ``manipulability`` on the mean
    manipulability (rewarded)."""

    gamma: float = 1.0
    smooth: float = 1.0
    tilt: float = 0.0
    manipulability: float = 0.0

    def __post_init__(self) -> None:
        for name in ("gamma", "smooth", "tilt", "manipulability"):
            v = check_scalar(getattr(self, name), f"weights.{name}")
            if v < 0:
                raise InputError(f"weights.{name}: expected a weight >= 0, got {v}")
            object.__setattr__(self, name, v)

    def as_array(self) -> np.ndarray:
        return np.array([self.gamma, self.smooth, self.tilt, self.manipulability])


@dataclass(frozen=True, eq=False)
class TrajOptResult:
    """Outcome of :func:`optimize_line`.

    ``success``: ``path`` is a valid line (checked independently: FK on the straight line within
    1e-9 m, FK on ``path.targets`` within 1e-9 m / rad, locked joint bit-exact, every target's tilt
    ≤ the tolerance, joint limits). ``improved``: ``path`` is the optimized line; otherwise it is the
    continuation and ``status`` / ``reason`` say why (``"optimized"``, ``"not_improved"``,
    ``"nlp_failed"``, ``"polish_failed"``, ``"check_failed"``). ``objective_continuation`` and
    ``objective_optimized`` are :func:`objective` of the continuation and of the polished NLP
    answer (NaN when there is none), ``terms_*`` their terms. ``tilt (M,)`` [rad]: the tilt of each
    target's free axis off the slerped one; ``tilt_angles (M, 2)`` [rad]: (t1, t2) of each target.
    ``nlp_status``: the solver's return status; ``solve_time`` [s]: the NLP solve alone;
    ``build_time`` [s]: building the solver (0 when cached); ``iterations``: NLP iterations;
    ``checks``: the final checks' figures (m, rad); ``candidate``: the polished NLP line whether
    chosen or not (None when the NLP or the polish failed)."""

    success: bool
    status: str
    reason: str
    improved: bool
    path: CartesianPath
    objective_continuation: float
    objective_optimized: float
    terms_continuation: dict[str, float]
    terms_optimized: dict[str, float]
    tilt: np.ndarray
    tilt_angles: np.ndarray
    nlp_status: str
    solve_time: float
    build_time: float = 0.0
    iterations: int = 0
    checks: dict[str, float] = field(default_factory=dict)
    candidate: CartesianPath | None = None

    @property
    def objective(self) -> float:
        """The objective of the returned ``path``."""
        return self.objective_optimized if self.improved else self.objective_continuation

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python summary (no arrays but ``q``, ``gamma`` and ``tilt`` as lists)."""
        p = self.path
        return {
            "success": self.success, "status": self.status, "reason": self.reason, "improved": self.improved,
            "objective_continuation": self.objective_continuation, "objective_optimized": self.objective_optimized,
            "terms_continuation": dict(self.terms_continuation), "terms_optimized": dict(self.terms_optimized),
            "nlp_status": self.nlp_status, "solve_time": self.solve_time, "build_time": self.build_time,
            "iterations": self.iterations, "checks": dict(self.checks),
            "tilt": self.tilt.tolist(), "gamma": p.gamma.tolist(), "q": p.q.tolist(),
            "attitude_deviation": p.attitude_deviation, "max_joint_step": p.max_joint_step,
            "position_error": p.position_error, "orientation_error": p.orientation_error,
        }


# ------------------------------------------------------------------------------------ objective
def _uvw(k: int) -> tuple[int, int]:
    return (k + 1) % 3, (k + 2) % 3


def twist_tilt(line: np.ndarray, T: np.ndarray, axis: str = "x") -> tuple[np.ndarray, np.ndarray]:
    """Twist γ [rad] about the free axis and tilt [rad] of the free axis of poses ``T (M, 4, 4)``
    relative to ``line (M, 4, 4)`` (swing–twist decomposition of R_rel = R_lineᵀ·R_T) -> ``(M,), (M,)``."""
    k = AXES[axis]
    u, v = _uvw(k)
    Rr = np.swapaxes(line[:, :3, :3], 1, 2) @ T[:, :3, :3]
    tr = np.trace(Rr, axis1=1, axis2=2)
    gamma = 2.0 * np.arctan2(Rr[:, v, u] - Rr[:, u, v], 1.0 + tr)
    a = Rr[:, :, k]
    tilt = np.arctan2(np.hypot(a[:, u], a[:, v]), a[:, k])
    return gamma, tilt


def objective(arm: Arm, joint: int, q: np.ndarray, line: np.ndarray, *, axis: str = "x",
              weights: TrajOptWeights = TrajOptWeights()) -> tuple[float, dict[str, float]]:
    """The module docstring's J for joints ``q (M, 6)`` [rad] along ``line (M, 4, 4)`` -> ``(J, terms)``.

    Terms: ``gamma`` = w_γ·h·Σγ², ``smooth`` = w_s·Σ‖Δ²q‖²/h³, ``tilt`` = w_t·h·Σtilt², ``manipulability``
    = −w_m·mean m (h = 1/(M−1); γ and tilt from FK of ``q``, sums over every waypoint)."""
    q = check_joints(q, "q")
    line = np.asarray(line, dtype=np.float64)
    if q.ndim != 2 or len(q) < 3 or line.shape != (len(q), 4, 4):
        raise InputError(f"q, line: expected shapes (M >= 3, 6) and (M, 4, 4), got {q.shape} and {line.shape}")
    if axis not in AXES:
        raise InputError(f"axis: expected 'x', 'y' or 'z', got {axis!r}")
    M = len(q)
    h = 1.0 / (M - 1)
    gamma, tilt = twist_tilt(line, arm.fk(q), axis)
    d2 = q[2:] - 2.0 * q[1:-1] + q[:-2]
    m = arm.manipulability(q, locked_joint=joint)
    terms = {
        "gamma": weights.gamma * h * float(np.sum(gamma**2)),
        "smooth": weights.smooth * float(np.sum(d2**2)) / h**3,
        "tilt": weights.tilt * h * float(np.sum(tilt**2)),
        "manipulability": -weights.manipulability * float(np.mean(m)),
    }
    return float(sum(terms.values())), terms


# ------------------------------------------------------------------------------------ the NLP
def _waypoint_functions(arm: Arm, joint: int, axis: str, tilted: bool, manip: bool, h: float, M: int):
    """One waypoint's pieces and their exact derivatives in the free joints ``qf (5)``, given the
    slerped pose ``W (16, column-major)``, the locked angle θ and the weights ``w (4)``:

    - ``obj(qf, W, θ, w) -> (o, ∇o)`` with o = w_γ·h·γ² + w_t·h·tilt² − w_m·m/M (its share of J);
    - ``con(qf, W, θ) -> (c, vec(∂c/∂qf))``: c = [position miss (3), a_u, a_v] or [.., a_k] if tilted;
    - ``hess(qf, W, θ, w, λ_f, λ_c) -> triu(∇²(λ_f·o + λ_cᵀc))``;

    the last two as their structural nonzeros (column-major), followed by the two sparsities.
    """
    k = AXES[axis]
    u, v = _uvw(k)
    j = joint - 1
    qf = ca.SX.sym("qf", 5)
    Wv = ca.SX.sym("W", 16)
    theta = ca.SX.sym("theta")
    w = ca.SX.sym("w", 4)
    W = ca.reshape(Wv, 4, 4)
    q = ca.vertcat(*[theta if i == j else qf[i if i < j else i - 1] for i in range(6)])
    F = fk_frames_sx(arm, q)
    Tt = F[6] @ ca.SX(arm.tool)
    Rr = W[:3, :3].T @ Tt[:3, :3]
    a = Rr[:, k]
    cons = ca.vertcat(Tt[:3, 3] - W[:3, 3], *([a[k]] if tilted else [a[u], a[v]]))
    gamma = 2.0 * ca.atan2(Rr[v, u] - Rr[u, v], 1.0 + Rr[0, 0] + Rr[1, 1] + Rr[2, 2])
    # tilt² = atan2(r, a_k)² with r² = a_u² + a_v²; its series near r = 0 keeps derivatives finite there
    r2 = a[u] ** 2 + a[v] ** 2
    c = a[k]
    tilt2 = ca.if_else(r2 < 1e-8, r2 / c**2 - (2.0 / 3.0) * r2**2 / c**4, ca.atan2(ca.sqrt(ca.fmax(r2, 1e-8)), c) ** 2)
    obj = w[0] * h * gamma**2 + w[2] * h * tilt2
    if manip:  # left out when unweighted: its Hessian is the costly part
        cols = []
        for i in range(6):
            if i != j:
                z, o = F[i][:3, 2], F[i][:3, 3]
                cols.append(ca.vertcat(ca.cross(z, Tt[:3, 3] - o), z))
        J = ca.horzcat(*cols)
        obj = obj - w[3] * ca.sqrt(ca.fmax(ca.det(J.T @ J), 1e-30)) / M
    lf = ca.SX.sym("lam_f")
    lc = ca.SX.sym("lam_c", cons.numel())
    H = ca.triu(ca.hessian(lf * obj + ca.dot(lc, cons), qf)[0])
    Jc = ca.jacobian(cons, qf)
    return (ca.Function("wp_obj", [qf, Wv, theta, w], [obj, ca.gradient(obj, qf)]),
            ca.Function("wp_con", [qf, Wv, theta], [cons, Jc.nz[:]]),
            ca.Function("wp_hess", [qf, Wv, theta, w, lf, lc], [H.nz[:]]),
            Jc.sparsity(), H.sparsity())


def _solver(arm: Arm, joint: int, axis: str, M: int, tilted: bool, manip: bool, max_iter: int = 200) -> ca.Function:
    """The ipopt NLP for an M-waypoint line, built once per key. x = vec(Q), Q (5, N = M−2): the free
    joints of the interior waypoints; p = [vec(W interior) (16·N), q_start free (5), q_goal free (5),
    θ, weights (4)]. ipopt gets exact derivatives assembled from the per-waypoint SX ones mapped over
    the waypoints (block-diagonal) plus the constant smoothness Hessian: no AD of the mapped graph."""
    N = M - 2
    h = 1.0 / (M - 1)
    fo, fc, fh, sp_jw, sp_hw = _waypoint_functions(arm, joint, axis, tilted, manip, h, M)
    fo, fc, fh = fo.map(N), fc.map(N), fh.map(N)
    nc = 4 if tilted else 5
    x = ca.MX.sym("x", 5 * N)
    p = ca.MX.sym("p", 16 * N + 15)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nc * N)
    Q = ca.reshape(x, 5, N)
    Wp = ca.reshape(p[: 16 * N], 16, N)
    qs, qg, theta, w = p[16 * N: 16 * N + 5], p[16 * N + 5: 16 * N + 10], p[16 * N + 10], p[16 * N + 11:]
    TH, WW = ca.repmat(theta, 1, N), ca.repmat(w, 1, N)
    o, go = fo(Q, Wp, TH, WW)
    Qa = ca.horzcat(qs, Q, qg)
    d2 = Qa[:, 2:] - 2.0 * Qa[:, 1:-1] + Qa[:, :-2]
    smooth = w[1] * ca.sumsqr(d2) / h**3
    f = ca.sum2(o) + smooth
    cons, jv = fc(Q, Wp, TH)
    g = ca.vec(cons)
    eye = ca.DM.eye(N)  # block-diagonal patterns: their nonzeros come in the order the mapped blocks give them
    sp_j = ca.kron(eye, ca.DM(sp_jw, 1.0)).sparsity()
    sp_h = ca.kron(eye, ca.DM(sp_hw, 1.0)).sparsity()
    rows = list(range(N)) + list(range(1, N)) + list(range(N - 1))
    cols = list(range(N)) + list(range(N - 1)) + list(range(1, N))
    D = ca.DM.triplet(rows, cols, ca.DM([-2.0] * N + [1.0] * (2 * N - 2)), N, N)  # interior second differences
    Hs = ca.triu(ca.kron(ca.mtimes(D.T, D), ca.DM.eye(5))) * (2.0 / h**3)
    hb = fh(Q, Wp, TH, WW, ca.repmat(lam_f, 1, N), ca.reshape(lam_g, nc, N))
    hess = ca.MX(sp_h, ca.vec(hb)) + lam_f * w[1] * ca.MX(Hs)
    opts: dict[str, Any] = {
        "print_time": False, "error_on_fail": False,
        "ipopt": {"print_level": 0, "sb": "yes", "max_iter": max_iter, "tol": 1e-8, "constr_viol_tol": 1e-10,
                  "acceptable_tol": 1e-6, "acceptable_iter": 3, "mu_init": 1e-4, "bound_push": 1e-9, "bound_frac": 1e-9},
        "grad_f": ca.Function("grad_f", [x, p], [f, ca.vec(go) + ca.gradient(smooth, x)]),
        "jac_g": ca.Function("jac_g", [x, p], [g, ca.MX(sp_j, ca.vec(jv))]),
        "hess_lag": ca.Function("hess_lag", [x, p, lam_f, lam_g], [hess]),
    }
    return ca.nlpsol("trajopt", "ipopt", {"x": x, "p": p, "f": f, "g": g}, opts)


# ------------------------------------------------------------------------------------ driver
def optimize_line(
    arm: Arm, joint: int, path: CartesianPath, *, axis: str = "x", tilt: float = 0.0,
    weights: TrajOptWeights = TrajOptWeights(), max_iter: int = 200, jump_threshold: float = 0.2,
    solvers: SolverCache | None = None,
) -> TrajOptResult:
    """Optimize the continuation line ``path (M waypoints)`` (from :func:`planner.line.cartesian_line`
    with the same ``arm``, ``joint`` 1..6 and ``axis``) with the free axis allowed to tilt by ``tilt``
    [rad] (< π/2); see the module docstring. ``max_iter``: NLP iterations; ``jump_threshold`` [rad]
    bounds any joint's change between waypoints of the optimized line. Never returns a line worse
    than ``path``; infeasible or unhelpful optimization is a result (``improved`` False), not an error.
    ``solvers``: where the built NLP is kept for reuse (default: built for this call)."""
    joint = check_joint_number(joint)
    if axis not in AXES:
        raise InputError(f"axis: expected 'x', 'y' or 'z', got {axis!r}")
    tilt = check_scalar(tilt, "tilt")
    if not 0.0 <= tilt < 0.5 * math.pi:
        raise InputError(f"tilt: expected a tolerance in [0, π/2) rad, got {tilt}")
    if not isinstance(weights, TrajOptWeights):
        raise InputError(f"weights: expected a TrajOptWeights, got {type(weights).__name__}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InputError(f"max_iter: expected an integer >= 1, got {max_iter!r}")
    jump_threshold = check_scalar(jump_threshold, "jump_threshold", positive=True)
    _check_path(arm, joint, path, axis)
    j = joint - 1
    M = len(path.q)
    N = M - 2
    free = np.delete(np.arange(6), j)
    W = path.line
    obj_c, terms_c = objective(arm, joint, path.q, W, axis=axis, weights=weights)

    def fallback(status: str, why: str, nlp_status: str, t_solve: float, t_build: float, iters: int,
                 obj_o: float = math.nan, terms_o: dict[str, float] | None = None,
                 candidate: CartesianPath | None = None) -> TrajOptResult:
        checks = _checks(arm, joint, path.q, W, path.targets, axis, tilt, math.inf)
        ok = not checks.pop("_failures")
        return TrajOptResult(ok, status, why, False, path, obj_c, obj_o, terms_c, terms_o or {}, np.zeros(M),
                             np.zeros((M, 2)), nlp_status, t_solve, t_build, iters, checks, candidate)

    # ---- solve
    X, nlp_status, t_solve, t_build, iters = _solve(arm, joint, path, axis, tilt, weights, int(max_iter), solvers)
    if X is None:
        return fallback("nlp_failed", f"optimization did not improve on continuation (nlp status {nlp_status}): "
                        "returned the continuation", nlp_status, t_solve, t_build, iters)
    q_nlp = np.tile(path.q[0], (N, 1))
    q_nlp[:, free] = X

    # ---- polish: exact γ root on the branch at the NLP's tilt
    polished = _polish(arm, joint, path, axis, tilt, q_nlp)
    if isinstance(polished, str):
        return fallback("polish_failed", f"optimization did not improve on continuation (nlp status {nlp_status}; "
                        f"polish failed: {polished}): returned the continuation", nlp_status, t_solve, t_build, iters)
    q, gamma, tangles, targets = polished
    c1, s1, c2, s2 = np.cos(tangles[:, 0]), np.sin(tangles[:, 0]), np.cos(tangles[:, 1]), np.sin(tangles[:, 1])
    tilt_arr = np.arctan2(np.hypot(s2, s1 * c2), c1 * c2)  # the angle of a = (c1·c2, s2, −s1·c2) off e_k
    obj_o, terms_o = objective(arm, joint, q, W, axis=axis, weights=weights)
    steps = np.abs(np.diff(q, axis=0)).max(axis=1)
    dp, dr = pose_error(arm.fk(q), targets)
    att = float(rotation_angle(W, targets).max())
    reason = (f"optimized {M} waypoints on branch {path.branch}: objective {obj_o:.6g} vs continuation {obj_c:.6g} "
              f"({nlp_status}, {iters} iterations, {t_solve:.3f} s); attitude within {math.degrees(att):.3f}° of the "
              f"slerped line, tilt ≤ {math.degrees(float(tilt_arr.max())):.4f}°")
    cand = replace(path, q=q, gamma=gamma, targets=targets, attitude_deviation=att,
                   max_joint_step=float(steps.max(initial=0.0)), position_error=float(dp.max()),
                   orientation_error=float(dr.max()), reason=reason)
    if not obj_o < obj_c - 1e-12 * (1.0 + abs(obj_c)):
        return fallback("not_improved", f"optimization did not improve on continuation (nlp status {nlp_status}; "
                        f"objective {obj_o:.12g} vs {obj_c:.12g}): returned the continuation", nlp_status,
                        t_solve, t_build, iters, obj_o, terms_o, cand)
    checks = _checks(arm, joint, q, W, targets, axis, tilt, jump_threshold)
    failures = checks.pop("_failures")
    if failures:
        return fallback("check_failed", f"optimization did not improve on continuation (nlp status {nlp_status}; "
                        f"the optimized line failed its checks: {'; '.join(failures)}): returned the continuation",
                        nlp_status, t_solve, t_build, iters, obj_o, terms_o, cand)
    return TrajOptResult(True, "optimized", reason, True, cand, obj_c, obj_o, terms_c, terms_o, tilt_arr, tangles,
                         nlp_status, t_solve, t_build, iters, checks, cand)


def _solve(arm: Arm, joint: int, path: CartesianPath, axis: str, tilt: float, weights: TrajOptWeights, max_iter: int,
           solvers: SolverCache | None) -> tuple[np.ndarray | None, str, float, float, int]:
    """The NLP from the continuation's waypoints: ``(X (N, 5) the interior waypoints' free joints or
    None when it failed, status, solve time [s], build time [s] (0 when reused), iterations)``."""
    M = len(path.q)
    N = M - 2
    free = np.delete(np.arange(6), joint - 1)
    W = path.line
    t0 = time.perf_counter()
    key = ("trajopt", arm_key(arm), joint, axis, M, tilt > 0, weights.manipulability > 0, max_iter)
    nlp, built = (SolverCache() if solvers is None else solvers).get(
        key, lambda: _solver(arm, joint, axis, M, tilt > 0, weights.manipulability > 0, max_iter))
    t_build = time.perf_counter() - t0 if built else 0.0
    p = np.concatenate([np.transpose(W[1:-1], (0, 2, 1)).reshape(-1), path.q[0, free], path.q[-1, free],
                        [float(path.q[0, joint - 1])], weights.as_array()])
    x0 = path.q[1:-1][:, free].reshape(-1)
    if tilt > 0:
        lbg, ubg = np.tile([0.0, 0.0, 0.0, math.cos(tilt)], N), np.tile([0.0, 0.0, 0.0, np.inf], N)
    else:
        lbg = ubg = np.zeros(5 * N)
    t0 = time.perf_counter()
    sol = nlp(x0=x0, p=p, lbx=np.tile(arm.q_min[free], N), ubx=np.tile(arm.q_max[free], N), lbg=lbg, ubg=ubg)
    t_solve = time.perf_counter() - t0
    st = nlp.stats()
    status, iters = str(st.get("return_status", "?")), int(st.get("iter_count", 0))
    return (np.array(sol["x"]).reshape(N, 5) if st["success"] else None), status, t_solve, t_build, iters


def _check_path(arm: Arm, joint: int, path: CartesianPath, axis: str) -> None:
    if not isinstance(path, CartesianPath):
        raise InputError(f"path: expected a CartesianPath, got {type(path).__name__}")
    if not path.success or path.branch is None:
        raise InputError(f"path: expected a successful line, got a failed one ({path.reason})")
    q = np.asarray(path.q)
    if q.ndim != 2 or q.shape[1] != 6 or len(q) < 3 or path.line.shape != (len(q), 4, 4):
        raise InputError(f"path: expected q (M >= 3, 6) and line (M, 4, 4), got {q.shape} and {path.line.shape}")
    if not np.all(np.isfinite(q)) or not np.all(np.isfinite(path.gamma)):
        raise InputError("path: q or gamma contains NaN or inf")
    col = q[:, joint - 1]
    if np.any(col != col[0]):
        raise InputError(f"joint: joint {joint} is not locked along path.q (it moves by {np.ptp(col):.3g} rad)")
    if arm.family is None:
        raise InputError("arm: the exact polish needs the closed-form family")
    made = path.line @ rot_axis(axis, path.gamma)
    if float(rotation_angle(made, path.targets).max()) > 1e-9:
        raise InputError(f"axis: path.targets are not path.line turned about the tool {axis} axis")
    dp, dr = pose_error(arm.fk(q), path.targets)
    if max(float(dp.max()), float(dr.max())) > EXACT:
        raise InputError("arm: FK of path.q misses path.targets: the path was made for another arm")


def _polish(arm: Arm, joint: int, path: CartesianPath, axis: str, tilt: float, q_nlp: np.ndarray):
    """Exact joints for the NLP's interior answer ``q_nlp (N, 6)``: -> (q (M, 6), γ (M,), (t1, t2) (M, 2),
    targets (M, 4, 4)) or a string saying why not."""
    k = AXES[axis]
    u, v = _uvw(k)
    j = joint - 1
    theta = float(path.q[0, j])
    W = path.line
    M = len(W)
    N = M - 2
    Rr = np.swapaxes(W[1:-1, :3, :3], 1, 2) @ arm.fk(q_nlp)[:, :3, :3]
    a = Rr[:, :, k]
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    if tilt == 0.0:
        t1 = t2 = np.zeros(N)
    else:
        ang = np.arctan2(np.hypot(a[:, u], a[:, v]), a[:, k])
        over = ang > tilt  # the NLP may overshoot its inequality by its tolerance: pull back onto it
        if np.any(over):
            e = np.zeros(3)
            e[k] = 1.0
            perp = a[over] - a[over, k:k + 1] * e
            perp /= np.linalg.norm(perp, axis=1, keepdims=True)
            a[over] = math.cos(tilt) * e + math.sin(tilt) * (1.0 - 1e-12) * perp
            a[over] /= np.linalg.norm(a[over], axis=1, keepdims=True)
        t2 = np.arctan2(a[:, u], np.hypot(a[:, k], a[:, v]))
        t1 = np.arctan2(-a[:, v], a[:, k])
    Ru = rot_axis("xyz"[u], t1)
    Rv = rot_axis("xyz"[v], t2)
    base = W[1:-1] @ Ru @ Rv
    R2 = np.swapaxes(base[:, :3, :3], 1, 2) @ arm.fk(q_nlp)[:, :3, :3]
    g_nlp = np.arctan2(R2[:, v, u], R2[:, u, u])
    locked = LockedArm(arm, j + 1, theta)  # (not arm.lock: the path's angle was checked where it was made)
    b = BRANCHES.index(path.branch)
    q = path.q.copy()
    gamma = np.zeros(M)
    gamma[[0, -1]] = path.gamma[[0, -1]]
    for i in range(N):
        g, ok = locked.continue_gamma(base[i:i + 1], b, float(g_nlp[i]), axis=axis, step=1e-9, max_step=1e-3, tol=TOL)
        if not ok[0]:
            return f"waypoint {i + 1}: no exact γ on branch {path.branch} near the NLP's {math.degrees(g_nlp[i]):.6f}°"
        if abs(g[0] - g_nlp[i]) > POLISH_TOL:
            return (f"waypoint {i + 1}: the exact γ lies {abs(g[0] - g_nlp[i]):.3g} rad from the NLP's "
                    f"(> {POLISH_TOL:g})")
        qi, okb = locked.branch_at(base[i], b, float(g[0]), axis=axis)
        d = angle_diff(qi, q_nlp[i])
        if not okb or np.abs(d).max() > BRANCH_TOL:
            return f"waypoint {i + 1}: the NLP left branch {path.branch} (joints differ by {np.abs(d).max():.3g} rad)"
        q[i + 1] = q_nlp[i] + d
        q[i + 1, j] = theta
        gamma[i + 1] = g[0]
    targets = path.targets.copy()
    targets[1:-1] = base @ rot_axis(axis, gamma[1:-1])
    tangles = np.zeros((M, 2))
    tangles[1:-1, 0], tangles[1:-1, 1] = t1, t2
    return q, gamma, tangles, targets


def _checks(arm: Arm, joint: int, q: np.ndarray, W: np.ndarray, targets: np.ndarray, axis: str,
            tilt: float, jump_threshold: float) -> dict[str, Any]:
    """Independent checks of a final line (from FK, the line and the targets alone); ``"_failures"``
    lists what failed. A target's tilt may exceed ``tilt`` by its relative 1e-9 plus 1e-12 rad of rounding."""
    T = arm.fk(q)
    on_line = float(np.linalg.norm(T[:, :3, 3] - W[:, :3, 3], axis=1).max())
    dp, dr = pose_error(T, targets)
    _, tilt_t = twist_tilt(W, targets, axis)
    fails = []
    if on_line > EXACT:
        fails.append(f"the tool leaves the line by {on_line:.3g} m")
    if max(float(dp.max()), float(dr.max())) > EXACT:
        fails.append(f"FK misses the targets by {float(dp.max()):.3g} m, {float(dr.max()):.3g} rad")
    if np.any(q[:, joint - 1] != q[0, joint - 1]):
        fails.append(f"joint {joint} moves")
    if float(tilt_t.max()) > tilt * (1.0 + 1e-9) + 1e-12:
        fails.append(f"a target tilts by {float(tilt_t.max()):.6g} rad > {tilt:g}")
    if not np.all(arm.within_limits(q)):
        fails.append("a joint leaves its limits")
    step = float(np.abs(np.diff(q, axis=0)).max())
    if step > jump_threshold:
        fails.append(f"joints jump by {step:.3g} rad (> jump_threshold {jump_threshold:g})")
    return {"line_position_error": on_line, "position_error": float(dp.max()), "orientation_error": float(dr.max()),
            "max_tilt": float(tilt_t.max()), "max_joint_step": step, "_failures": fails}
