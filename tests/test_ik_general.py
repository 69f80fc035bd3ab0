"""robot.ik_general: every IK solution of a general 6R arm (Raghavan & Roth / Manocha & Canny).

Checked against planted solutions (random arms and poses, industrial arms, the paper arm's
"virtual" chains: five healthy joints plus a rotation about the tool x axis), against an independent
dense search (many-start Gauss–Newton on another residual, :func:`numeric_all_solutions`), and on an arm and pose
with 16 real solutions. Every returned row is re-checked here by FK of the original DH table."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from robot.core.errors import InputError
from robot.ik.general import GeneralSolver, general_ik
from robot.ik.general_eqs import FIT_TOL, dh_link, formulations, right_misfit
from robot.model.axes import dh_from_lines
from robot.model.dh import chain_frames, chain_jacobian, chain_tool
from robot.model.spatial import pose_error, rot_x

DEG = math.pi / 180.0
PUMA560 = np.stack([[0, 0.4318, 0.0203, 0, 0, 0], np.array([90, 0, -90, 90, -90, 0]) * DEG, [0, 0, 0.15005, 0.4318, 0, 0]], axis=1)
UR5 = np.stack([[0, -0.425, -0.39225, 0, 0, 0], np.array([90, 0, 0, 90, -90, 0]) * DEG, [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]], axis=1)
PAPER = np.stack([[0, 0.985, 0, 0, 0, 0], np.array([-90, 0, 90, -90, 90, 0]) * DEG, [0, 0, 0, -0.765, 0, 0.382]], axis=1)

#: An arm and pose with 16 real solutions, found by a search over random arms (hill climbing on the
#: number of real solutions) and confirmed by the dense search; rows (a [m], α [rad], d [m]).
SIXTEEN_DH = np.array([[-1.59, 1.806, 0.55], [0.164, -1.492, 1.092], [-0.94, 1.62, -0.464],
                       [0.031, -1.717, 0.091], [-1.549, -0.999, 1.298], [-0.334, -1.319, -0.046]])
SIXTEEN_T = np.array([[-0.6765231251830501, -0.6076937794680285, 0.41596241595656513, 0.3460450633238211],
                      [0.6727206375070938, -0.28017510713073657, 0.6847984033395004, -0.20329274666116817],
                      [-0.2996054154460608, 0.7431084575888934, 0.5983530858074091, -0.1038089413425719],
                      [0.0, 0.0, 0.0, 1.0]])
SIXTEEN_THETA = np.array([
    (-2.069495948173, 1.374636877611, -2.891286090059, -1.674406237135, 2.262941273531, -0.568327905447),
    (-1.985416255830, 3.097158546247, 0.329086425353, 0.170338167084, -1.466740084176, -0.082567970976),
    (-1.955446249829, 0.601293061356, 2.105489452502, -2.813766011419, 0.849943738994, 0.289836615310),
    (-1.695861206215, -2.596594059034, -0.594056071974, -0.562200792848, -0.239227853269, -0.402663767802),
    (-1.223682347848, -2.900313056550, -1.390208149918, -0.188117632531, 1.037488426577, -0.254686825812),
    (-1.118997233482, 1.148487062369, 0.273417442941, 2.887612663886, -0.529184319296, 0.782677157088),
    (-0.795964803546, 0.192867381082, -1.035131437683, -2.664566985843, -1.327659400826, 0.343307531644),
    (-0.692337630333, -1.309021323049, -3.028901261707, 0.803273852319, 2.405138812524, 0.882083212713),
    (0.770962754149, 1.934173672264, 0.878190384855, -3.056686000858, -1.240415604657, -3.043214148281),
    (0.829670379273, -1.019136903235, 2.632447605709, 0.143425240766, 1.816678069476, 2.657239303181),
    (1.346697100574, -2.725703244472, -0.003898367660, 1.112285260514, -2.546750209754, -2.354499795843),
    (1.599651020378, 0.413624910281, -0.681359976728, -1.388242878797, -2.415833635772, 3.126371102559),
    (1.627607711730, -1.516963300873, -2.458289862205, -0.785871478658, 0.182075219403, 3.031888081911),
    (1.705528918354, 1.423033036974, -2.843501049184, -3.006584945580, 0.663389261760, -2.039279789213),
    (1.907228427446, -0.834128395064, -1.386483189540, -0.603738275299, -1.396465790172, -2.815009505646),
    (2.038170234914, 1.754311121760, -2.344985253181, -2.539008976723, 1.196954930596, -2.093233039031)])


# ------------------------------------------------------------------------------------------ helpers
def packed(dh: np.ndarray) -> np.ndarray:
    """(6, 4) rows (a, α, d, 0) for robot.dh."""
    P = np.zeros((6, 4))
    P[:, :3] = np.asarray(dh)[:, :3]
    return P


def fk(dh: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Frame 6 in frame 0 for DH angles ``theta (k, 6)`` -> ``(k, 4, 4)``."""
    return chain_tool(packed(dh), np.eye(4), np.eye(4), np.atleast_2d(theta))


def scale(dh: np.ndarray) -> float:
    return float(np.sum(np.abs(dh[:, 0]) + np.abs(dh[:, 2])))


def residuals(dh: np.ndarray, theta: np.ndarray, T: np.ndarray) -> np.ndarray:
    """max(position error / scale, orientation error) of each row, independently of the module."""
    dp, dr = pose_error(fk(dh, theta), T[None])
    return np.maximum(dp / scale(dh), dr)


def wrapped(x: np.ndarray) -> np.ndarray:
    return np.mod(x + np.pi, 2.0 * np.pi) - np.pi


def nearest(theta: np.ndarray, q: np.ndarray) -> float:
    """Distance (max over joints, mod 2π) from ``q (6,)`` to the closest row of ``theta``."""
    return float(np.abs(wrapped(theta - q)).max(axis=1).min()) if len(theta) else math.inf


def random_arm(rng: np.random.Generator) -> np.ndarray:
    return np.stack([rng.uniform(-1, 1, 6), rng.uniform(-np.pi, np.pi, 6), rng.uniform(-1, 1, 6)], axis=1)


def sigma_ratio(dh: np.ndarray, theta: np.ndarray) -> float:
    s = np.linalg.svd(chain_jacobian(packed(dh), np.eye(4), np.eye(4), np.atleast_2d(theta))[0], compute_uv=False)
    return float(s[-1] / s[0])


def check_result(dh: np.ndarray, T: np.ndarray, r, tol: float = 1e-9) -> None:
    """Shapes, range, FK of every row within tol, no duplicates (1e-7 rad mod 2π), k ≤ 16."""
    k = len(r.theta)
    assert r.theta.shape == (k, 6) and r.residual.shape == (k,) and k <= 16
    assert np.all(r.theta >= -np.pi) and np.all(r.theta < np.pi)
    if k:
        assert residuals(dh, r.theta, T).max() <= tol, r.note
        assert np.all(r.residual <= tol)
    for i in range(k):
        for j in range(i):
            assert np.abs(wrapped(r.theta[i] - r.theta[j])).max() > 1e-7


def _gn_residual(P: np.ndarray, th: np.ndarray, T: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The 12 entries ``[p − p_T; vec(R − R_T)]`` of the pose residual of ``θ (n, 6)`` (a residual the
    solver does not use: no rotation vector) and, if asked, their Jacobian ``(n, 12, 6)``: turning joint
    i moves p by z_i × (p − o_i) and R by [z_i]× R (frames from robot.model.dh, not the solver's chain)."""
    F = chain_frames(P, np.eye(4), np.ascontiguousarray(th))
    p, R = F[:, 6, :3, 3], F[:, 6, :3, :3]
    r = np.concatenate([p - T[:3, 3], (R - T[:3, :3]).reshape(-1, 9)], axis=1)
    if not jacobian:
        return r, np.zeros(0)
    z, o = F[:, :6, :3, 2], F[:, :6, :3, 3]
    dp = np.cross(z, p[:, None, :] - o)  # (n, 6, 3)
    dR = np.cross(z[:, :, None, :], R.transpose(0, 2, 1)[:, None, :, :]).transpose(0, 1, 3, 2)  # [z]× R, column by column
    return r, np.concatenate([dp, dR.reshape(len(th), 6, 9)], axis=2).transpose(0, 2, 1)


def numeric_all_solutions(dh, T, n_starts=2000, seed=0) -> np.ndarray:
    """Independent dense check: Gauss–Newton with a backtracking line search on the 12-entry pose residual
    (:func:`_gn_residual`; not the solver's damped least squares on its rotation vector) from ``n_starts``
    uniform random joint vectors (normalized arm); rows solving within 1e-10 (:func:`residuals`) wrapped and
    deduplicated at 1e-6 rad."""
    dh = np.asarray(dh, dtype=np.float64)
    L = scale(dh) or 1.0
    P = packed(dh)
    P[:, [0, 2]] /= L
    Tn = np.array(T, dtype=np.float64)
    Tn[:3, 3] /= L
    th = np.random.default_rng(seed).uniform(-np.pi, np.pi, (n_starts, 6))
    r, J = _gn_residual(P, th, Tn)
    cost = np.einsum("ki,ki->k", r, r)
    active = np.arange(n_starts)  # rows neither solved nor stuck
    for _ in range(150):
        step = -(np.linalg.pinv(J) @ r[..., None])[..., 0]
        step *= np.minimum(1.0, 1.0 / np.maximum(np.abs(step).max(axis=1), 1e-300))[:, None]  # at most 1 rad a joint
        todo = np.ones(len(active), bool)
        for alpha in 0.5 ** np.arange(12):  # halve the step until the residual falls
            k = np.flatnonzero(todo)
            rt, _ = _gn_residual(P, th[active[k]] + alpha * step[k], Tn, jacobian=False)
            down = np.einsum("ki,ki->k", rt, rt) < cost[active[k]]
            th[active[k[down]]] += alpha * step[k[down]]
            todo[k[down]] = False
            if not todo.any():
                break
        active = active[~todo]  # a row whose residual no step lowers is done (solved or stuck)
        if not len(active):
            break
        r, J = _gn_residual(P, th[active], Tn)
        before, cost[active] = cost[active], np.einsum("ki,ki->k", r, r)
        # solved, or creeping into a local minimum (a solution's basin converges quadratically)
        keep = (cost[active] > 1e-26) & ((cost[active] < 0.999 * before) | (cost[active] < 1e-12))
        active, r, J = active[keep], r[keep], J[keep]
        if not len(active):
            break
    out: list[np.ndarray] = []
    for q in wrapped(th[residuals(dh, th, T) < 1e-10]):
        if all(np.abs(wrapped(q - k)).max() > 1e-6 for k in out):
            out.append(q)
    return np.array(out).reshape(-1, 6)


def dh_from_axes(pts: np.ndarray, dirs: np.ndarray, tip: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Standard DH rows (a, α, d, offset), base and tool of the chain turning about the lines at q = 0."""
    m = dh_from_lines(pts, dirs, tip)
    assert np.all(m.dh.direction == 1.0)
    return m.dh.packed[:, :4], m.base, m.tool


def virtual_chain(dh: np.ndarray, j: int, angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 6R chain of joint ``j`` (0-based) locked at ``angle``: the five healthy joints and a rotation about
    the tool (frame 6) x axis, in standard DH with base and tool (via dh_from_axes: robot.geometry.dh_from_lines)."""
    q0 = np.zeros(6)
    q0[j] = angle
    F = chain_frames(packed(dh), np.eye(4), q0[None])[0]
    free = [i for i in range(6) if i != j]
    pts = np.array([F[i, :3, 3] for i in free] + [F[6, :3, 3]])
    dirs = np.array([F[i, :3, 2] for i in free] + [F[6, :3, 0]])
    return dh_from_axes(pts, dirs, F[6])


def virtual_fk(dh: np.ndarray, j: int, angle: float, q_free: np.ndarray, gamma: float) -> np.ndarray:
    return chain_tool(packed(dh), np.eye(4), rot_x(gamma), np.insert(q_free, j, angle)[None])[0]


# ------------------------------------------------------------------------------------------ tests
def test_random_arms_planted_solution_found():
    """100 random arms × 20 planted poses: the planted solution is among the rows; every row solves."""
    rng = np.random.default_rng(2024)
    missed, counts, times = 0, np.zeros(17, int), []
    for _ in range(100):
        dh = random_arm(rng)
        solver = GeneralSolver(dh)
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, 6)
            T = fk(dh, q)[0]
            t0 = time.perf_counter()
            r = solver.solve(T)
            times.append(time.perf_counter() - t0)
            check_result(dh, T, r)
            missed += nearest(r.theta, q) > 1e-6
            counts[len(r.theta)] += 1
    print(f"\nrandom arms: solution counts {dict((k, int(c)) for k, c in enumerate(counts) if c)}, "
          f"time per pose median {np.median(times) * 1e3:.3f} ms, p90 {np.percentile(times, 90) * 1e3:.3f} ms")
    assert missed == 0


def test_counts_agree_with_the_dense_search():
    """10 random arms × 3 poses: the same solution set as many-start damped least squares."""
    rng = np.random.default_rng(7)
    for _ in range(10):
        dh = random_arm(rng)
        solver = GeneralSolver(dh)
        for _ in range(3):
            T = fk(dh, rng.uniform(-np.pi, np.pi, 6))[0]
            r = solver.solve(T)
            dense = numeric_all_solutions(dh, T, n_starts=1000)  # 2000 (the default) agreed on 100 poses too
            assert len(r.theta) == len(dense), (len(r.theta), len(dense))
            assert all(nearest(r.theta, q) < 1e-6 for q in dense)
            assert not r.degenerate


def test_sixteen_real_solutions():
    for q in SIXTEEN_THETA:
        assert residuals(SIXTEEN_DH, q[None], SIXTEEN_T)[0] < 1e-9
    r = general_ik(SIXTEEN_DH, SIXTEEN_T)
    check_result(SIXTEEN_DH, SIXTEEN_T, r)
    assert len(r.theta) == 16 and not r.degenerate
    assert all(nearest(r.theta, q) < 1e-6 for q in SIXTEEN_THETA)


@pytest.mark.parametrize("name, dh, counts", [("PUMA 560", PUMA560, {8}), ("UR5", UR5, {2, 4, 6, 8}), ("paper", PAPER, {8})])
def test_industrial_arms(name, dh, counts):
    """200 random planted poses each: planted found, 8 solutions (the UR5 has fewer where an elbow branch
    is out of reach: checked against the dense search on the first such poses)."""
    rng = np.random.default_rng(31)
    solver = GeneralSolver(dh)
    seen, dense_checked = {}, 0
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = fk(dh, q)[0]
        r = solver.solve(T)
        check_result(dh, T, r)
        assert nearest(r.theta, q) < 1e-6 or (r.degenerate and sigma_ratio(dh, q) < 1e-5), (name, r.note)
        seen[len(r.theta)] = seen.get(len(r.theta), 0) + 1
        if len(r.theta) < 8 and dense_checked < 3:
            assert len(numeric_all_solutions(dh, T, n_starts=1000)) == len(r.theta)
            dense_checked += 1
    print(f"\n{name}: counts {seen}, ranking {solver.order[0].name}")
    assert set(seen) <= counts and seen.get(8, 0) >= 100


@pytest.mark.parametrize("j", range(6))
def test_virtual_chains_of_the_paper_arm(j):
    """Joint j+1 locked: five healthy joints + the tool-x rotation γ; the planted (q_free, γ) is found on 50
    poses (or, when the planted configuration is singular, the result says degenerate)."""
    rng = np.random.default_rng(100 + j)
    angle = rng.uniform(-np.pi, np.pi)
    dv, base, tool = virtual_chain(PAPER, j, angle)
    solver = GeneralSolver(dv)
    inv_base, inv_tool = np.linalg.inv(base), np.linalg.inv(tool)
    degenerate = 0
    for _ in range(50):
        q_free, gamma = rng.uniform(-np.pi, np.pi, 5), rng.uniform(-np.pi, np.pi)
        T = inv_base @ virtual_fk(PAPER, j, angle, q_free, gamma) @ inv_tool
        r = solver.solve(T)
        check_result(dv, T, r)
        planted = np.append(q_free, gamma) + dv[:, 3]
        degenerate += r.degenerate
        assert nearest(r.theta, planted) < 1e-6 or (r.degenerate and sigma_ratio(dv, planted) < 1e-5), r.note
    print(f"\nvirtual chain, joint {j + 1} locked: {solver.order[0].name}; degenerate {degenerate}/50")


def test_virtual_chain_counts_agree_with_the_dense_search():
    rng = np.random.default_rng(5)
    for j in range(6):
        dv = virtual_chain(PAPER, j, rng.uniform(-np.pi, np.pi))[0]
        T = fk(dv, rng.uniform(-np.pi, np.pi, 6))[0]
        r = general_ik(dv, T)
        dense = numeric_all_solutions(dv, T, n_starts=1000)
        assert len(r.theta) == len(dense) and all(nearest(r.theta, q) < 1e-6 for q in dense)


def test_dh_from_axes_is_fk_equivalent():
    """Random lines, and lines with parallel, intersecting and coincident neighbours: base · A(q + offset) · tool
    equals the product of exponentials about the given lines."""
    rng = np.random.default_rng(3)

    def poe(pts, dirs, tip, q):
        X = np.eye(4)
        for p, w, a in zip(pts, dirs / np.linalg.norm(dirs, axis=1)[:, None], q):
            K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
            R = np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K
            G = np.eye(4)
            G[:3, :3], G[:3, 3] = R, p - R @ p
            X = X @ G
        return X @ tip

    cases = [(rng.normal(size=(6, 3)), rng.normal(size=(6, 3))) for _ in range(5)]
    pts, dirs = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    dirs[2], dirs[3] = dirs[1], -dirs[1]  # 2 ∥ 3 ∥ 4
    pts[4] = pts[3] + 0.7 * dirs[4] / np.linalg.norm(dirs[4])  # 4 and 5 intersect
    dirs[5], pts[5] = dirs[4], pts[4] + 2.0 * dirs[4]  # 5 and 6 coincide
    cases.append((pts, dirs))
    for pts, dirs in cases:
        tip = np.eye(4)
        tip[:3, 3] = rng.normal(size=3)
        tip[:3, :3] = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        if np.linalg.det(tip[:3, :3]) < 0:
            tip[:3, 0] *= -1
        dh, base, tool = dh_from_axes(pts, dirs, tip)
        for q in rng.uniform(-np.pi, np.pi, (5, 6)):
            X = base @ chain_tool(dh, np.eye(4), np.eye(4), q[None])[0] @ tool
            assert np.abs(X - poe(pts, dirs, tip, q)).max() < 1e-12


@pytest.mark.parametrize("which", ["coaxial 2-3", "four concurrent axes"])
def test_a_continuum_is_reported_degenerate(which):
    """A self-motion for every pose: joints 2 and 3 of a PUMA-like arm made coaxial (a2 = 0, α2 = 0), or
    axes 3..6 through one point (a3 = d4 = 0 on the paper arm, whose wrist is spherical)."""
    dh = PUMA560.copy() if which == "coaxial 2-3" else PAPER.copy()
    dh[1 if which == "coaxial 2-3" else 3, 0 if which == "coaxial 2-3" else 2] = 0.0
    rng = np.random.default_rng(9)
    solver = GeneralSolver(dh)
    for _ in range(3):
        T = fk(dh, rng.uniform(-np.pi, np.pi, 6))[0]
        r = solver.solve(T)
        check_result(dh, T, r)
        assert r.degenerate and ("continuum" in r.note or "self-motion" in r.note) and len(r.theta) > 0


def test_rank_deficient_qy_still_gives_every_solution():
    """PUMA 560 with joint 1 playing θ3: Qy has rank 3, so θ1, θ2 come from the invariants about axis 1."""
    solver = GeneralSolver(PUMA560)
    form = next(f for f in solver._forms if f.joints[2] == 0)
    rng = np.random.default_rng(8)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = solver.fk(q[None])[0]
        assert form.pencil(T).rank == 3
        run = solver._attempt(form, T, 1e-9)
        sol = run.theta[run.residual <= 1e-9]
        assert nearest(sol, q) < 1e-6
        assert len(solver._keep(run.theta, run.residual, run.jacobian, 1e-9)[0]) == 8


def test_exact_fits():
    """The left side's fit is checked at construction (it raises otherwise); the right side's at a random pose."""
    rng = np.random.default_rng(4)
    for dh in (random_arm(rng), PUMA560, PAPER):
        solver = GeneralSolver(dh)
        T = solver.fk(rng.uniform(-np.pi, np.pi, (1, 6)))[0]
        for f in formulations(np.stack([dh_link(*row) for row in solver.P[:, :3]])):
            assert right_misfit(f, T) < FIT_TOL


def test_offsets_ignored_and_tolerance_respected():
    rng = np.random.default_rng(12)
    dh = random_arm(rng)
    q = rng.uniform(-np.pi, np.pi, 6)
    T = fk(dh, q)[0]
    r3 = general_ik(dh, T)
    r4 = general_ik(np.concatenate([dh, rng.normal(size=(6, 1))], axis=1), T)
    np.testing.assert_allclose(r3.theta, r4.theta, atol=1e-12)
    T_off = T.copy()
    T_off[:3, 3] += 1e-6  # unreachable by the planted rows at 1e-9, reachable by nearby ones
    assert all(general_ik(dh, T_off, tol=1e-9).residual <= 1e-9)


@pytest.mark.parametrize("bad", [np.zeros((5, 3)), np.zeros((6, 2)), np.full((6, 3), np.nan), "dh"])
def test_bad_dh_raises(bad):
    with pytest.raises(InputError):
        GeneralSolver(bad)


def test_bad_pose_raises():
    solver = GeneralSolver(PAPER)
    with pytest.raises(InputError):
        solver.solve(np.eye(3))
    with pytest.raises(InputError):
        solver.solve(np.eye(4), tol=-1.0)


def _numpy_polish(solver: GeneralSolver, theta: np.ndarray, Tn: np.ndarray):
    """The vectorized numpy Newton loop the compiled polish replaced (the reference it must agree with)."""
    from robot.ik.general import CONVERGED, NEWTON_STEPS, wrap
    from robot.ik.numeric import damped_step

    th = wrap(np.where(np.isfinite(theta), theta, 0.0))
    start, active = th.copy(), np.arange(len(th))
    res = np.full(len(th), np.inf)
    for it in range(NEWTON_STEPS + 1):
        e, J = solver._error(th[active], Tn, jacobian=True)
        res[active] = np.maximum(np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1))
        ee = np.einsum("ki,ki->k", e, e)
        go = (ee > CONVERGED**2) & ((it < 3) | (ee < 1e-6))
        active, e, J, ee = active[go], e[go], J[go], ee[go]
        if not len(active) or it == NEWTON_STEPS:
            break
        step = damped_step(J, e, ee + 1e-13)
        th[active] += np.clip(np.where(np.isfinite(step), step, 0.0), -1.0, 1.0)
    return wrap(th), res, np.abs(wrap(th - start)).max(axis=1)


def test_compiled_polish_agrees_with_the_numpy_loop():
    """The compiled Newton polish (robot.ik.general_kernels.polish) takes the same steps as the numpy loop it
    replaced: same rows to rounding, the same residuals' verdicts, the same moves, from near and far starts."""
    rng = np.random.default_rng(8)
    for _ in range(5):
        dh = np.stack([rng.uniform(-1, 1, 6), rng.uniform(-math.pi, math.pi, 6), rng.uniform(-1, 1, 6)], axis=1)
        s = GeneralSolver(dh)
        q = rng.uniform(-math.pi, math.pi, 6)
        Tn = s.fk(q[None])[0]
        starts = np.vstack([q + rng.normal(0, 1e-3, (4, 6)), rng.uniform(-math.pi, math.pi, (4, 6)), [[np.nan] * 6]])
        th, res, moved, jac = s._polish(starts, Tn)
        th0, res0, moved0 = _numpy_polish(s, starts, Tn)
        assert np.all((res <= 1e-9) == (res0 <= 1e-9))
        ok = res0 <= 1e-9
        assert np.abs(wrap_diff := np.mod(th[ok] - th0[ok] + math.pi, 2 * math.pi) - math.pi).max(initial=0.0) < 1e-10, wrap_diff
        assert np.allclose(moved[ok], moved0[ok], atol=1e-10)
        assert jac.shape == (len(starts), 6, 6)


def test_compiled_last_angle_agrees_with_the_numpy_chain():
    """φ6 from the compiled chain (general_kernels.last_angle) equals the numpy loop it replaced, to rounding."""
    from robot.ik.general_kernels import last_angle

    rng = np.random.default_rng(9)
    s = GeneralSolver(np.stack([rng.uniform(-1, 1, 6), rng.uniform(-math.pi, math.pi, 6), rng.uniform(-1, 1, 6)], axis=1))
    C, W = s.order[0].chain(s.fk(rng.uniform(-math.pi, math.pi, (1, 6)))[0])
    phi = rng.uniform(-math.pi, math.pi, (20, 6))
    c, sn = np.cos(phi[:, :5]), np.sin(phi[:, :5])
    w = np.broadcast_to(W[:3, 0], (len(phi), 3))
    for r in range(5):
        x, y = c[:, r] * w[:, 0] + sn[:, r] * w[:, 1], c[:, r] * w[:, 1] - sn[:, r] * w[:, 0]
        w = np.stack([x, y, w[:, 2]], axis=1) @ C[r, :3, :3]
    d = np.mod(last_angle(phi, W, C) - np.arctan2(w[:, 1], w[:, 0]) + math.pi, 2 * math.pi) - math.pi
    assert np.abs(d).max() < 1e-12
