"""Every inverse-kinematics solution (at most 16) of a general 6R arm: Raghavan & Roth's elimination
in Manocha & Canny's eigenvalue form, with the loop re-ordered when a special geometry degenerates it.

Method (the equations are in :mod:`robot.ik.general_eqs`)
---------------------------------------------------------
The arm is normalized by its length scale L = Σ(|a_i| + |d_i|). For one ordering of the loop (a
*formulation*: which joint plays θ3, forwards or backwards), the 14 equations, linear in
X = (s4, c4, 1) ⊗ (s5, c5, 1) with coefficients in (s3, c3, 1) and in Y = (s1, c1, 1) ⊗ (s2, c2, 1), are fitted
exactly; Y is eliminated with the left null space of its 14×8 matrix Qy; the half-angle substitution
and x4 times the 6 equations give the 12×12 M(x3) = M0 + M1·x3 + M2·x3², linearized as a 24×24
companion eigenproblem. Its leading coefficient is made invertible by a change of the θ3 origin
(x3 = (y + t)/(1 − t·y), an exact Möbius map; with M2 singular, θ3 = π is an eigenvalue "at infinity" and
becomes finite); QZ in homogeneous form is the last resort. Every real eigenvalue gives θ3; θ4, θ5
come from the eigenvector's monomial structure, or, for a cluster (several solutions sharing θ3),
from the null space of M at the cluster's mean split by the shift x4 + ρ·x5 on the monomials; θ1, θ2
from Y = Qy⁺·(…); θ6 from the pose. Every candidate is polished by Levenberg–Marquardt steps (damping
‖e‖²: quadratic convergence, also at singular solutions) on the pose error of the original chain and
kept only if max(position error / L, orientation error) ≤ ``tol``; near-equal rows merge (see below).

Degenerate geometry
-------------------
Special arms (parallel or intersecting axes, spherical wrists, virtual chains with a tool-axis joint)
spoil some formulations: M(x) singular for every x (a singular pencil), Qy rank-deficient (θ1, θ2 then
come from the pose's invariants about axis 1, :func:`_shoulder_pair`), spurious real eigenvalues, or
solutions sharing θ3. Six orderings are available (forwards from joints 1, 5, 6, backwards from 1, 2,
6), each joint playing θ3 in one of them; the constant links between roles need not be in DH form, so
T⁻¹ is simply part of C1, C2 or W. Per arm the orderings are ranked on random planted poses (regular
pencil, planted solution found, certified); per pose the best is run, then the next ones (solutions
merged) until one run is **certified**: regular pencil, rank Qy = 8, every θ3 cluster split into as
many distinct shift eigenvalues as its size, and every simple, confidently real eigenvalue polishing
into a solution without jumping (> 1e-3 rad). ``degenerate`` is True when no ordering certifies, or
when a returned solution is at a singular configuration (Jacobian σ_min/σ_max < 1e-7: a multiple root
or a self-motion may hide others); ``note`` says why. When every ordering's pencil is singular (a
continuum: self-motion, e.g. coincident or four concurrent axes), or nothing was found uncertified,
multi-start damped least squares adds candidates (at most 16 rows are returned). Rows closer than
1e-7 rad, or than tol/σ_min(J) (≤ 1e-3 rad, where FK cannot tell them apart at ``tol``), are one solution.

Guarantee
---------
Every returned row satisfies FK within ``tol`` and rows are distinct (> 1e-7 rad in some joint). With
``degenerate = False`` the certified formulation's regular pencil was solved by a backward-stable
eigensolver and every real eigenvalue processed, so every real solution is returned unless (a) its θ3
eigenvalue is so ill-conditioned (κ ≳ 1e8) that it lands more than 1e-4 off the real axis, (b) Newton
cannot polish its estimate to ``tol`` (same conditioning), or (c) two solutions lie closer than the
merge radius (reported once). Near-double roots (poses near the workspace boundary or a singular
configuration) are where (a)–(c) happen; there ``degenerate`` is usually True. A multiple root is
returned once. With ``degenerate = True`` the rows are valid solutions, but some may be missing (for
a continuum: at most 16 of its points).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from robot.core.checks import check_array, check_one_pose, check_tolerance
from robot.core.errors import InputError
from robot.model.spatial import pose_residual

from .general_eqs import Formulation, Pencil, dh_link, formulations, rz, trig3
from .general_kernels import last_angle, polish
from .numeric import damped_step

__all__ = ["GeneralIK", "GeneralSolver", "general_ik"]

#: Eigenvalues with |Im x| / (1 + |x|²) below NEAR_REAL give candidates; below CONFIDENT (and alone) they must solve.
NEAR_REAL, CONFIDENT = 1e-4, 1e-10
#: θ3 values [rad] within CLUSTER form one cluster; a null vector's singular value is below NULL_TOL (relative).
CLUSTER, NULL_TOL = 1e-5, 1e-7
#: Rows closer than DEDUPE [rad] in every joint (mod 2π) are one solution; a candidate moving farther than
#: JUMP [rad] under polishing left its eigenvalue's solution.
DEDUPE, JUMP = 1e-7, 1e-3
#: Newton steps at most, and the pose error (normalized) at which a row counts as polished; the shift ρ in
#: x4 + ρ·x5; changes of the θ3 origin [rad] tried for the companion form.
NEWTON_STEPS, CONVERGED, RHO, SHIFTS = 8, 1e-13, 0.6180339887, (0.0, 0.7, -1.9)
#: Largest condition number (1-norm) of the companion's leading coefficient (it multiplies the eigenvalue
#: errors); when no shift gets below it, QZ on the pencil (backward stable, slower).
COND_MAX = 1e5
#: Probe poses per arm for ranking the formulations; relative σ_min of the Jacobian at a singular solution.
N_PROBES, SINGULAR = 4, 1e-7
#: θ3 eigenvalues within STRUCTURAL [rad] of a formulation's structural spurious values are not required to solve.
STRUCTURAL = 1e-3
#: At most this many rows are returned (a continuum's points); rows closer than tol/σ_min(J) [rad] merge, up to MERGE_MAX.
K_MAX, MERGE_MAX = 16, 1e-3


@dataclass(frozen=True)
class GeneralIK:
    """Every IK solution of one pose.

    ``theta (k, 6)``: DH joint angles θ_i [rad] in [−π, π), k ≤ 16, every distinct solution;
    ``residual (k,)``: max(position error [m] / scale, orientation error [rad]) of FK(theta) vs T;
    ``degenerate``: completeness not certified (``note`` says why)."""

    theta: np.ndarray
    residual: np.ndarray
    degenerate: bool
    note: str


@dataclass
class _Run:
    """One formulation's candidates ``theta (n, 6)`` for one pose, which of them must solve (``confident``),
    their residuals once polished, whether the run certifies completeness and why not."""

    theta: np.ndarray
    confident: np.ndarray
    certified: bool
    why: str = ""
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))
    jacobian: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 6)))
    group: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # unsplit θ3 cluster of each row, or −1
    t3: np.ndarray = field(default_factory=lambda: np.zeros(0))  # θ3-role angle [rad] each row came from
    eigs: np.ndarray = field(default_factory=lambda: np.zeros(0))  # every near-real θ3 eigenvalue [rad]


def wrap(theta: np.ndarray) -> np.ndarray:
    """Angles [rad] wrapped to [−π, π) (also when the modulo rounds up to 2π)."""
    w = np.mod(theta + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w >= np.pi, w - 2.0 * np.pi, w)


class GeneralSolver:
    """The per-arm part of :func:`general_ik` (exact fits, formulation ranking); :meth:`solve` per pose.

    ``dh (6, 3)`` or ``(6, 4)``: standard-DH rows (a [m], α [rad], d [m][, ignored offset]); ``slides (6,)``
    [m] (default 0) moves DH frame i−1 by s_i along its z axis for the solver's own loop (the same arm: it
    keeps a calibrated arm's far-away common-normal feet, d in the hundreds of metres, out of the
    arithmetic; :meth:`solve` still takes poses in DH frame 0). Attributes: ``scale`` [m] = Σ of the
    loop links' |translation| components (Σ(|a| + |d|) without slides; 1 if zero), ``P (6, 4)`` the
    normalized rows, ``D (6, 4, 4)`` the normalized loop links, ``order`` the formulations
    best first, ``ranking`` one line per formulation scored on the probe poses, ``spurious`` per formulation
    the θ3 role values [rad] that are eigenvalues for every probe pose without giving solutions there (e.g.
    a wrist singularity θ5 ∈ {0, π} of a PUMA): no confidence is required of them."""

    def __init__(self, dh: np.ndarray, slides: np.ndarray | None = None) -> None:
        arr = check_array(dh, "dh")
        if arr.ndim != 2 or arr.shape[0] != 6 or arr.shape[1] not in (3, 4):
            raise InputError(f"dh: expected 6 rows of (a, alpha, d[, offset]), got an array of shape {arr.shape}")
        s = np.zeros(7)
        if slides is not None:
            s[:6] = check_array(slides, "slides", (6,), allow_batch=False)
        self.slide0 = float(s[0])
        # the loop's constant links Tz(−s_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)·Tz(s_{i+1}): each DH frame slid along its z axis
        # (Tz commutes with the joint's Rz), which brings far-away common-normal feet back to the arm
        links = np.stack([dh_link(a, al, d - s[i]) @ dh_link(0.0, 0.0, s[i + 1]) for i, (a, al, d) in enumerate(arr[:, :3])])
        scale = float(np.abs(links[:, :3, 3]).sum())
        self.scale = scale if scale > 0.0 else 1.0
        self.P = np.zeros((6, 4))
        self.P[:, :3] = arr[:, :3]
        self.P[:, [0, 2]] /= self.scale
        links[:, :3, 3] /= self.scale
        self.D = links
        self._forms = formulations(links)
        self.spurious: list[np.ndarray] = [np.zeros(0)] * len(self._forms)
        self.order, self.ranking = self._rank()

    def _rank(self) -> tuple[list[Formulation], list[str]]:
        """Formulations best first, scored on planted probe poses; the first perfect one ends the search. Also
        records each formulation's structural spurious θ3 eigenvalues (:attr:`spurious`)."""
        probes = np.random.default_rng(12345).uniform(-np.pi, np.pi, (N_PROBES, 6))
        poses = self.fk(probes)
        scored, lines = [], []
        for i, f in enumerate(self._forms):
            runs = [self._attempt(f, T, 1e-9) for T in poses]
            self.spurious[i] = _structural(runs)
            if len(self.spurious[i]):
                runs = [self._attempt(f, T, 1e-9) for T in poses]
            score = np.zeros(3)
            for q, run in zip(probes, runs):
                sol = run.theta[run.residual <= 1e-9]
                found = bool(np.any(np.abs(wrap(sol - q)).max(axis=1) < 1e-6)) if len(sol) else False
                score += [run.why != "singular pencil", found, run.certified]
            lines.append(f"{f.name}: regular {score[0]:.0f}/{N_PROBES}, planted found {score[1]:.0f}, certified {score[2]:.0f}"
                         + (f", spurious θ3 {np.round(self.spurious[i], 4).tolist()}" if len(self.spurious[i]) else ""))
            scored.append((tuple(score), -i, f))
            if np.all(score == N_PROBES):
                return [f, *[g for g in self._forms if g is not f]], lines
        scored.sort(key=lambda s: (s[0], s[1]), reverse=True)
        return [s[2] for s in scored if s[0][0] > 0] or [s[2] for s in scored], lines

    def fk(self, theta: np.ndarray) -> np.ndarray:
        """FK of the normalized arm: ``θ (k, 6)`` -> ``(k, 4, 4)`` (positions in units of :attr:`scale`)."""
        A = rz(np.ascontiguousarray(theta, dtype=np.float64).reshape(-1, 6)) @ self.D
        X = A[:, 0]
        for i in range(1, 6):
            X = X @ A[:, i]
        return X

    def solve(self, T: np.ndarray, *, tol: float = 1e-9) -> GeneralIK:
        """Every solution of the pose ``T (4, 4)`` (frame 6 in frame 0, metres); see :func:`general_ik`."""
        T = check_one_pose(T, "T")
        tol = check_tolerance(tol)
        Tn = T.copy()
        Tn[2, 3] -= self.slide0  # the first frame slid along its z axis: Tz(−s_1)·T
        Tn[:3, 3] /= self.scale
        runs: list[_Run] = []
        for f in self.order:
            runs.append(self._attempt(f, Tn, tol))
            if runs[-1].certified:
                break
        notes = [f"{f.name}: {r.why}" for f, r in zip(self.order, runs) if not r.certified]
        theta, res, jac = (np.concatenate(x) for x in zip(*[(r.theta, r.residual, r.jacobian) for r in runs]))
        singular_all = all(r.why == "singular pencil" for r in runs)
        if not runs[-1].certified and (singular_all or not np.any(res <= tol)):  # candidates from multi-start
            more, more_res, _, more_jac = self._polish(self._multistart(Tn), Tn)
            theta, res, jac = np.concatenate([theta, more]), np.concatenate([res, more_res]), np.concatenate([jac, more_jac])
            notes = ["every ordering's pencil is singular (a continuum of solutions?)"] if singular_all else notes
            notes.append("candidates from multi-start damped least squares")
        sol, res, singular = self._keep(theta, res, jac, tol)
        if singular:
            notes.append(f"{singular} solution(s) at a singular configuration (a multiple root or self-motion may hide others)")
        if runs[-1].certified and not singular:
            return GeneralIK(sol, res, False, f"certified by the {self.order[len(runs) - 1].name}")
        if runs[-1].certified:
            notes.insert(0, f"solved by the {self.order[len(runs) - 1].name}")
        return GeneralIK(sol, res, True, "; ".join(notes))

    def _attempt(self, f: Formulation, Tn: np.ndarray, tol: float) -> _Run:
        """:meth:`_run`, its candidates polished; a confident candidate that fails or jumps uncertifies it."""
        run = self._run(f, Tn)
        run.theta, run.residual, moved, run.jacobian = self._polish(run.theta, Tn)
        failed = (run.residual > tol) | (moved > JUMP)
        bad = run.confident & failed
        if run.certified and np.any(bad):
            run.certified, run.why = False, f"{int(bad.sum())} confident candidate(s) did not solve"
        for g in np.unique(run.group[run.group >= 0]):
            rows = run.group == g
            d = np.abs(wrap(run.theta[rows][:, None] - run.theta[rows][None])).max(axis=2) + np.eye(int(rows.sum()))
            if run.certified and (np.any(failed[rows]) or np.any(d <= JUMP)):
                run.certified, run.why = False, f"a cluster of {int(rows.sum())} θ3 eigenvalues did not split"
        return run

    def _run(self, f: Formulation, Tn: np.ndarray) -> _Run:
        """Candidates ``θ (n, 6)`` of one formulation for the normalized pose ``Tn``."""
        pen = f.pencil(Tn)
        eig = _eigen(pen.M)
        if eig is None:
            return _Run(np.zeros((0, 6)), np.zeros(0, bool), False, "singular pencil")
        t3, dist, V = eig
        near = dist < NEAR_REAL
        t3, dist, V = t3[near], dist[near], _realify(V[near])
        labels = _clusters(t3)
        sizes = np.bincount(labels) if len(labels) else np.zeros(0, int)
        certified, why = pen.rank == 8, "" if pen.rank == 8 else f"rank Qy = {pen.rank}"
        tc, vc, split = _split_clusters(pen.M, t3, labels, sizes)
        spur = self.spurious[self._forms.index(f)]
        if len(spur) and len(t3):  # structural spurious eigenvalues: never confident, clusters need not split
            structural = np.min(np.abs(wrap(t3[:, None] - spur[None, :])), axis=1) < STRUCTURAL
            dist = np.where(structural, np.inf, dist)
            split |= np.array([np.any(structural[labels == lab]) for lab in np.flatnonzero(sizes > 1)], bool)
        # a cluster's own eigenvectors are arbitrary mixtures when it split cleanly; otherwise they are tried too,
        # and the cluster counts as resolved if they polish into distinct solutions (close but simple eigenvalues)
        alone = sizes[labels] == 1
        group, eigs = np.full(len(t3), -1), t3.copy()
        if len(split) and not np.all(split):
            unsplit = np.zeros(len(sizes), bool)
            unsplit[np.flatnonzero(sizes > 1)[~split]] = True
            group[unsplit[labels]] = labels[unsplit[labels]]
        mine = alone | (group >= 0)
        conf = np.concatenate([((dist < CONFIDENT) & alone)[mine], np.zeros(len(tc), bool)])
        group = np.concatenate([group[mine], np.full(len(tc), -1)])
        t3, V = np.concatenate([t3[mine], tc]), np.concatenate([V[mine], vc])
        phi, idx = _recover(pen, t3, V)
        return _Run(f.to_theta(phi), conf[idx], certified, why, group=group[idx], t3=phi[:, 2], eigs=eigs)

    def _polish(self, theta: np.ndarray, Tn: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Levenberg–Marquardt (damping ‖e‖²) on the pose error from ``θ (n, 6)``: returns the polished rows
        wrapped, their residuals, how far [rad] each moved and their Jacobians ``(n, 6, 6)``."""
        return polish(self.D, np.ascontiguousarray(Tn), np.ascontiguousarray(theta, dtype=np.float64), NEWTON_STEPS, CONVERGED)

    def _error(self, th: np.ndarray, Tn: np.ndarray, jacobian: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Pose errors ``(n, 6)`` [Δp; rotation vector of R_T·Rᵀ] of ``θ (n, 6)`` and, if asked, the geometric
        Jacobians ``(n, 6, 6)`` (else an empty array)."""
        A = rz(th) @ self.D
        F = np.empty((len(th), 7, 4, 4))
        F[:, 0] = np.eye(4)
        for i in range(6):
            F[:, i + 1] = F[:, i] @ A[:, i]
        p = F[:, 6, :3, 3]
        e = pose_residual(Tn, F[:, 6])
        if not jacobian:
            return e, np.zeros(0)
        z, r = F[:, :6, :3, 2], p[:, None, :] - F[:, :6, :3, 3]
        J = np.empty((len(th), 6, 6))
        J[:, 0], J[:, 1], J[:, 2] = (z[..., 1] * r[..., 2] - z[..., 2] * r[..., 1], z[..., 2] * r[..., 0] - z[..., 0] * r[..., 2],
                                     z[..., 0] * r[..., 1] - z[..., 1] * r[..., 0])
        J[:, 3:] = np.swapaxes(z, 1, 2)
        return e, J

    def _keep(self, th: np.ndarray, res: np.ndarray, jac: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, int]:
        """The distinct rows of ``θ (n, 6)`` (wrapped) solving within ``tol``, best residual kept, sorted, at most
        :data:`K_MAX`, and how many are at a singular configuration (Jacobians ``jac (n, 6, 6)``). Rows closer than
        1e-7 rad, or than tol/σ_min(J) (≤ 1e-3 rad: FK cannot tell them apart at tol), are one solution."""
        order = np.flatnonzero(res <= tol)
        order = order[np.argsort(res[order], kind="stable")]
        th, res, jac = th[order], res[order], jac[order]
        s = np.linalg.svd(jac, compute_uv=False) if len(th) else np.ones((0, 6))
        # one solution: within DEDUPE, or within tol/σ_min(J), where FK cannot tell rows apart at tol
        radius = np.clip(tol / np.maximum(s[:, -1], 1e-300), DEDUPE, MERGE_MAX)
        dist = np.abs(wrap(th[:, None, :] - th[None, :, :])).max(axis=2)
        close = dist <= np.maximum(radius[:, None], radius[None, :])
        kept = list(range(len(th)))
        if np.count_nonzero(close) > len(th):  # some duplicates: keep the first (best) of each group
            kept = []
            for i in range(len(th)):
                if not np.any(close[i, kept]):
                    kept.append(i)
        kept = kept[:K_MAX]
        lex = np.lexsort(th[kept].T[::-1])
        th, res, s = th[kept][lex], res[kept][lex], s[kept][lex]
        return th, res, int(np.sum(s[:, -1] < SINGULAR * s[:, 0]))

    def _multistart(self, Tn: np.ndarray, n: int = 64, iters: int = 100) -> np.ndarray:
        """Damped least squares (accept/reject Levenberg–Marquardt) from ``n`` seeded random starts -> ``(n, 6)``."""
        th = np.random.default_rng(0).uniform(-np.pi, np.pi, (n, 6))
        lam = np.full(n, 1e-2)
        e, J = self._error(th, Tn, jacobian=True)
        cost = np.einsum("ki,ki->k", e, e)
        for _ in range(iters):
            trial = th + damped_step(J, e, lam)
            e2, J2 = self._error(trial, Tn, jacobian=True)
            c2 = np.einsum("ki,ki->k", e2, e2)
            acc = c2 < cost
            th[acc], e[acc], J[acc], cost[acc] = trial[acc], e2[acc], J2[acc], c2[acc]
            lam = np.where(acc, np.maximum(lam / 5.0, 1e-15), np.minimum(lam * 4.0, 1e8))
            if np.all((cost < 1e-28) | (lam >= 1e8)):
                break
        return th


def _structural(runs: list[_Run]) -> np.ndarray:
    """θ3 values [rad] that are (near-real) eigenvalues in every run but never the source of a solution."""
    if not runs or any(not len(r.eigs) for r in runs):
        return np.zeros(0)
    out: list[float] = []
    for v in runs[0].eigs:
        everywhere = all(np.min(np.abs(wrap(r.eigs - v))) < STRUCTURAL for r in runs[1:])
        solves = any(np.any((np.abs(wrap(r.t3 - v)) < STRUCTURAL) & (r.residual <= 1e-9)) for r in runs)
        if everywhere and not solves and all(abs(wrap(np.array(v - w))) >= STRUCTURAL for w in out):
            out.append(float(v))
    return np.array(out)


def _eigen(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Eigenvalues of M(x) = M0 + x·M1 + x²·M2 (``M (3, 12, 12)``) as θ3 = 2·atan(x) [rad] (real parts), their
    distance from the real axis |Im x| / (1 + |x|²), and monomial vectors ``(24, 12)`` (complex); None for a
    singular pencil. Companion form after a change of the θ3 origin making the leading coefficient invertible."""
    eye, zero = np.eye(12), np.zeros((12, 12))
    for delta in SHIFTS:
        t = np.tan(delta / 2.0)
        lead = t * t * M[0] - t * M[1] + M[2]  # the leading coefficient of (1 − t·y)²·M((y + t)/(1 − t·y))
        try:
            inv = np.linalg.inv(lead)
        except np.linalg.LinAlgError:
            continue
        if not np.abs(lead).sum(axis=0).max() * np.abs(inv).sum(axis=0).max() < COND_MAX:
            continue
        comp = np.zeros((24, 24))
        comp[:12, 12:] = eye
        comp[12:, :12] = -inv @ (M[0] + t * M[1] + t * t * M[2])
        comp[12:, 12:] = -inv @ (-2.0 * t * M[0] + (1.0 - t * t) * M[1] + 2.0 * t * M[2])
        y, Z = np.linalg.eig(comp)
        return _angles(y, np.ones_like(y), Z, delta)
    xr = 0.371 + 0.83j
    s = np.linalg.svd(M[0] + xr * M[1] + xr * xr * M[2], compute_uv=False)
    if s[-1] < 1e-11 * s[0]:
        return None
    (al, be), Z = scipy.linalg.eig(np.block([[zero, eye], [-M[0], -M[1]]]), np.block([[eye, zero], [zero, M[2]]]), homogeneous_eigvals=True)
    return _angles(al, be, Z, 0.0)


def _angles(al: np.ndarray, be: np.ndarray, Z: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Homogeneous eigenvalues y = α/β of the linearization with vectors ``Z (24, 24)`` = [v; y·v] -> (θ3 =
    2·atan(y) + δ wrapped, |Im y| / (1 + |y|²), v ``(24, 12)`` from the larger half)."""
    n = np.sqrt(np.abs(al) ** 2 + np.abs(be) ** 2)
    al, be = al / n, be / n
    big = np.abs(al) > np.abs(be)
    ref = np.where(big, al, be)
    ph = np.conj(ref) / np.abs(ref)
    t3 = wrap(2.0 * np.arctan2((al * ph).real, (be * ph).real) + delta)
    return t3, np.abs((al * np.conj(be)).imag), np.where(big[None, :], Z[12:], Z[:12]).T


def _realify(V: np.ndarray) -> np.ndarray:
    """Vectors ``(n, 12)`` real up to a complex phase -> real, unit norm."""
    if not len(V):
        return np.zeros((0, 12))
    ph = V[np.arange(len(V)), np.argmax(np.abs(V), axis=1)]
    R = (V * (np.conj(ph) / np.abs(ph))[:, None]).real
    return R / np.linalg.norm(R, axis=1, keepdims=True)


def _clusters(t: np.ndarray) -> np.ndarray:
    """Cluster labels ``(n,)`` of angles ``t (n,)`` [rad] chained within :data:`CLUSTER` (mod 2π)."""
    if not len(t):
        return np.zeros(0, int)
    o = np.argsort(t)
    lab = np.concatenate([[0], np.cumsum(np.diff(t[o]) >= CLUSTER)])
    if lab[-1] > 0 and t[o[0]] + 2.0 * np.pi - t[o[-1]] < CLUSTER:
        lab[lab == lab[-1]] = 0
    labels = np.empty(len(t), int)
    labels[o] = lab  # 0..k−1, every value used (the wrap-around merge relabels the last one)
    return labels


def _split_clusters(M: np.ndarray, t: np.ndarray, labels: np.ndarray, sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solutions sharing θ3 (clusters of ``t (n,)`` by ``labels`` of ``sizes``): the null space of M at each
    cluster's mean split by the shift x4 + ρ·x5 on the monomials. Returns (θ3 ``(r,)``, real monomial vectors
    ``(r, 12)``, per cluster whether it split into as many distinct solutions as its size)."""
    big = np.flatnonzero(sizes > 1)
    if not len(big):
        return np.zeros(0), np.zeros((0, 12)), np.zeros(0, bool)
    tc = np.angle(np.bincount(labels, weights=np.cos(t)) + 1j * np.bincount(labels, weights=np.sin(t)))[big]  # circular means
    b, a = np.cos(tc / 2.0), np.sin(tc / 2.0)
    Mc = (b * b)[:, None, None] * M[0] + (a * b)[:, None, None] * M[1] + (a * a)[:, None, None] * M[2]
    _, s, Vh = np.linalg.svd(Mc)
    S = np.array([0, 1, 3, 4, 6, 7])  # x4^i·x5^j with i ≤ 2, j ≤ 1: ·x4 -> +3, ·x5 -> +1
    nullity = np.clip(np.sum(s < NULL_TOL * s[:, :1], axis=1), 1, 6)
    vecs: list[np.ndarray] = [np.zeros((0, 12))] * len(big)
    split = np.zeros(len(big), bool)
    for r in np.unique(nullity):
        cs = np.flatnonzero(nullity == r)
        N = np.swapaxes(Vh[cs, 12 - r:], 1, 2)  # (c, 12, r) null bases
        if r == 1:
            for c, n in zip(cs, N):
                vecs[c] = n.T
            continue
        Q, R = np.linalg.qr(N[:, S])
        A = np.swapaxes(Q, 1, 2) @ (N[:, S + 3] + RHO * N[:, S + 1])
        d = np.abs(np.diagonal(R, axis1=1, axis2=2))
        lam, C = _small_eigs(A, R, d.min(axis=1) > 1e-8 * d.max(axis=1))
        fin = np.isfinite(lam)
        real = fin & (np.abs(lam.imag) < 1e-8 * (1.0 + np.abs(lam)))
        lamf = np.where(fin, lam, 0.0)
        gaps = np.abs(lamf[:, :, None] - lamf[:, None, :]) + np.eye(r)
        split[cs] = (sizes[big[cs]] == r) & np.all(fin, axis=1) & np.all(gaps > 1e-6, axis=(1, 2))
        V = _realify(np.swapaxes(N @ C, 1, 2).reshape(-1, 12)).reshape(len(cs), r, 12)
        for k, c in enumerate(cs):
            vecs[c] = V[k, real[k]]
    return np.concatenate([np.full(len(v), t) for v, t in zip(vecs, tc)]), np.concatenate(vecs), split


def _small_eigs(A: np.ndarray, R: np.ndarray, good: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of the pencils ``(A, R) (c, r, r)``: batched as R⁻¹·A where R is well conditioned (``good``), QZ otherwise."""
    lam = np.zeros(A.shape[:2], complex)
    vec = np.zeros(A.shape, complex)
    if np.any(good):
        lam[good], vec[good] = np.linalg.eig(np.linalg.solve(R[good], A[good]))
    for c in np.flatnonzero(~good):
        lam[c], vec[c] = scipy.linalg.eig(A[c], R[c])
    return lam, vec


def _half_angles(V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(φ4, φ5) [rad] of monomial vectors ``V (n, 12)`` ∝ x4^i·x5^j (index 3i + j), x = tan(φ/2)."""
    v = V.reshape(-1, 4, 3)
    out = []
    for lo, hi in ((v[:, :3, :], v[:, 1:, :]), (v[:, :, :2], v[:, :, 1:])):
        a, b, c = (lo * lo).sum((1, 2)), (lo * hi).sum((1, 2)), (hi * hi).sum((1, 2))
        # x = b/a = c/b: atan(b/a) when |x| ≤ 1, else ±π/2 − atan(b/c)
        out.append(2.0 * np.where(a >= c, np.arctan2(b, a), np.sign(b) * np.pi / 2.0 - np.arctan2(b, c)))
    return out[0], out[1]


def _recover(pen: Pencil, t3: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Role angles ``φ (m, 6)`` from θ3-role angles ``t3 (n,)`` and monomial vectors ``V (n, 12)``, and the
    input row ``(m,)`` each came from."""
    t4, t5 = _half_angles(V)
    if pen.rank == 8:
        Y = (trig3(t3, t4, t5) @ pen.Pc) @ pen.Qy_pinv.T  # (s1s2, s1c2, s1, c1s2, c1c2, c1, s2, c2)
        pairs = [(np.arctan2(Y[:, 2], Y[:, 5]), np.arctan2(Y[:, 6], Y[:, 7]), np.arange(len(t3)))]
    else:
        pairs = _shoulder_pair(pen, t3, t4, t5)
    rows, index = [np.zeros((0, 6))], [np.zeros(0, int)]
    for t1, t2, idx in pairs:
        phi = np.stack([t1, t2, t3[idx], t4[idx], t5[idx], np.zeros_like(t1)], axis=1)
        phi[:, 5] = last_angle(phi, np.ascontiguousarray(pen.W), np.ascontiguousarray(pen.C))  # Rz(φ6)·e1 from W·e1
        rows.append(phi)
        index.append(idx)
    return np.concatenate(rows), np.concatenate(index)


def _shoulder_pair(pen: Pencil, t3: np.ndarray, t4: np.ndarray, t5: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(φ1, φ2, source row) when Qy is rank-deficient. With k = C2·A3·A4·A5·(e3, e4) known,
    Rz(φ1)·C1·Rz(φ2)·k = W·(e3, e4); the quantities invariant under Rz(φ1) (z components, |p|², l·p, (l×p)_z)
    are linear in (c2, s2): least squares, or the two points of the unit circle on the line when they have
    rank 1; then φ1 aligns the xy projections."""
    n = len(t3)
    K = pen.C[1] @ rz(t3) @ pen.C[2] @ rz(t4) @ pen.C[3] @ rz(t5) @ pen.C[4]
    R1, q1 = pen.C[0][:3, :3], pen.C[0][:3, 3]
    ul, up = K[:, :3, 2], K[:, :3, 3]
    wl, wp = pen.W[:3, 2], pen.W[:3, 3]
    terms = (([(R1[2], ul)], 0.0, wl[2]), ([(R1[2], up)], q1[2], wp[2]),
             ([(2.0 * R1.T @ q1, up)], q1 @ q1 + np.einsum("ni,ni->n", up, up), wp @ wp),
             ([(R1.T @ q1, ul)], np.einsum("ni,ni->n", ul, up), wl @ wp),
             ([(R1[2], np.cross(ul, up)), (R1.T @ np.cross(q1, [0.0, 0.0, 1.0]), ul)], 0.0, np.cross(wl, wp)[2]))
    A = np.zeros((n, len(terms), 3))  # A[..., :2]·(c2, s2) + A[..., 2] = 0
    for k, (gh, const, rhs) in enumerate(terms):
        A[:, k, 2] = const - rhs
        for g, h in gh:
            hz = h[:, 2] * g[2]  # g·Rz(φ)·h = cos φ·(g·h − hz gz) + sin φ·g·(e3 × h) + hz gz
            A[:, k] += np.stack([h @ g - hz, h[:, 0] * g[1] - h[:, 1] * g[0], hz], axis=1)
    found = [(k, c, s) for k in range(n) for c, s in _circle_points(A[k])]
    if not found:
        return []
    idx = np.array([f[0] for f in found])
    t2 = np.arctan2([f[2] for f in found], [f[1] for f in found])
    a = R1[None] @ (rz(t2)[:, :3, :3] @ np.stack([ul[idx], up[idx]], axis=2))  # (m, 3, 2): l, p in frame 1
    a[:, :, 1] += q1
    w = np.stack([wl, wp], axis=1)
    cross = np.sum(a[:, 0] * w[None, 1] - a[:, 1] * w[None, 0], axis=1)
    dot = np.sum(a[:, 0] * w[None, 0] + a[:, 1] * w[None, 1], axis=1)
    return [(np.arctan2(cross, dot), t2, idx)]


def _circle_points(A: np.ndarray) -> list[tuple[float, float]]:
    """Points (c, s) of the unit circle on the lines ``A[:, :2]·(c, s) + A[:, 2] = 0`` (least squares)."""
    U, s, Vt = np.linalg.svd(A[:, :2])
    if s[0] < 1e-9:
        return []
    if s[1] > 1e-6 * s[0]:
        cs = np.linalg.lstsq(A[:, :2], -A[:, 2], rcond=None)[0]
        return [(float(cs[0] / np.hypot(*cs)), float(cs[1] / np.hypot(*cs)))] if np.hypot(*cs) > 0.0 else []
    h = float(-(U[:, 0] @ A[:, 2]) / s[0])  # the one determined direction: Vt[0]·(c, s) = h
    if abs(h) > 1.0 + 1e-9:
        return []
    n, m, r = Vt[0], np.array([-Vt[0][1], Vt[0][0]]), np.sqrt(max(0.0, 1.0 - h * h))
    return [(float(h * n[0] + r * m[0]), float(h * n[1] + r * m[1])), (float(h * n[0] - r * m[0]), float(h * n[1] - r * m[1]))]


def general_ik(dh: np.ndarray, T: np.ndarray, *, tol: float = 1e-9) -> GeneralIK:
    """Every IK solution (at most 16) of a 6R arm.

    ``dh (6, 3)`` or ``(6, 4)``: standard-DH rows (a [m], alpha [rad], d [m][, ignored offset]); the chain is
    A1(θ1)···A6(θ6) = T with A_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i). ``T (4, 4)``: pose of frame 6 in frame 0.
    Only rows whose FK matches T within ``tol`` (position relative to Σ(|a| + |d|), orientation in rad) are
    returned. Builds a :class:`GeneralSolver` (keep one to solve many poses of one arm)."""
    return GeneralSolver(dh).solve(T, tol=tol)
