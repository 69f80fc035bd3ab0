"""IK front end: joint-limit handling and result types for the 6-DOF arm.

Closed forms for arms with the paper's (OPW) or the UR layout (:mod:`robot.ik.closed`,
:mod:`robot.ik.ur`), the general 6R solver for any other arm (:mod:`robot.ik.general`: every
solution, up to 16), behind the same calls.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.checks import check_one_pose, check_pose_batch
from robot.model.branch import BRANCHES, PAPER_BRANCH, Branch
from robot.model.kinematics import EXACT_TOL
from robot.model.spatial import distinct_rows, invert, pose_error

from .closed import ik6_fast, ik6_many, ik6_pose
from .general import GeneralSolver
from .kernels import LIMIT_TOL, TWO_PI, fit_limits, transforms_fast
from .numeric import LMOptions, least_squares

#: Newton (LM) steps that take a near-layout arm's closed-form solution onto its own FK.
POLISH = LMOptions(max_iter=6, tol=1e-15, lam0=1e-12)
#: Newton steps from a calibrated arm's nominal solutions (1e-3 rad away) onto its own FK.
POLISH_SEEDS = LMOptions(max_iter=20, tol=1e-15, lam0=1e-12)

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

    from .general import GeneralSolver

__all__ = ["NO_ROWS", "BRANCHES", "PAPER_BRANCH", "Branch", "IKSolutions", "IKBatch", "to_limits", "assemble", "solve", "solve_batch",
           "pose_batch", "general_solver", "F64"]


@dataclass(frozen=True, eq=False)
class IKSolutions:
    """Every IK solution of one pose.

    ``q (k, 6)`` [rad] lists the solutions inside the joint limits — where a joint's range exceeds
    360°, every equivalent angle inside it is a separate row — with ``branch[i]`` (``None`` for
    arms solved by the general solver) and ``singular[i]``. Solutions that exist but
    violate a limit are in ``out_of_limits (m, 6)`` (wrapped to [−π, π)) with
    ``out_of_limits_branch``. ``method`` is the solver, as :attr:`robot.model.kinematics.Kinematics.ik_method`.
    """

    q: np.ndarray
    branch: tuple[Branch | None, ...]
    singular: np.ndarray
    out_of_limits: np.ndarray
    out_of_limits_branch: tuple[Branch | None, ...]
    method: str

    @property
    def success(self) -> bool:
        return len(self.q) > 0

    @property
    def reason(self) -> str:
        if self.success:
            return f"{len(self.q)} solution(s) within the joint limits"
        if len(self.out_of_limits):
            return f"{len(self.out_of_limits)} solution(s) exist but all violate a joint limit"
        return "pose is outside the workspace: no IK solution"

    def __len__(self) -> int:
        return len(self.q)

    def of_branch(self, branch: Branch) -> np.ndarray:
        """The rows of ``q`` on ``branch`` ``(j, 6)``."""
        b = Branch(*branch)
        return self.q[[i for i, x in enumerate(self.branch) if x == b]]


@dataclass(frozen=True, eq=False)
class IKBatch:
    """Vectorized IK of N poses, all 8 branches in :data:`BRANCHES` order.

    ``q (N, 8, 6)`` [rad]: each joint is its wrap to [−π, π) when that is inside its limits, else
    the lowest equivalent inside them (else the wrap). ``reachable (N, 8)``: the branch
    exists for the pose; ``within_limits (N, 8)``; ``singular (N, 8)``. ``valid`` = both.
    ``method`` is the solver that made them (:attr:`robot.model.kinematics.Kinematics.ik_method`); arms
    without a closed form have up to 16 columns instead of 8, in no branch order.
    """

    q: np.ndarray
    reachable: np.ndarray
    within_limits: np.ndarray
    singular: np.ndarray
    method: str = "opw"

    @property
    def valid(self) -> np.ndarray:
        return self.reachable & self.within_limits

    branches = BRANCHES


# ------------------------------------------------------------------------------------ helpers
def to_limits(arm: "Kinematics", q_dh: np.ndarray, keep: int = -1, keep_value: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """User angles inside the limits from DH angles ``q_dh (..., 6)``.

    Returns ``(q (..., 6), neq (..., 6))``: each joint is its wrap to [−π, π) when that is inside the
    limits, else the lowest equivalent inside; ``neq`` counts the equivalents inside (0 = none).
    Joint ``keep`` (0-based) is set to ``keep_value`` bit for bit.
    """
    flat = np.ascontiguousarray(q_dh, dtype=np.float64).reshape(-1, 6)
    out = np.empty_like(flat)
    neq = np.empty(flat.shape, np.int64)
    m = arm.model.dh
    fit_limits(flat, m.offset, m.direction, arm.q_min, arm.q_max, keep, keep_value, out, neq)
    return out.reshape(q_dh.shape), neq.reshape(q_dh.shape)


def expand_equivalents(q: np.ndarray, neq: np.ndarray, q_min: np.ndarray) -> list[tuple[float, ...]]:
    """Every joint vector equal to ``q (6,)`` modulo 2π per joint inside the limits (``neq`` per joint)."""
    if np.all(neq == 1):
        return [tuple(q.tolist())]
    per_joint = []
    for v, n, lo in zip(q.tolist(), neq.tolist(), q_min.tolist(), strict=True):
        if n == 1:
            per_joint.append([v])
            continue
        low = v - TWO_PI * math.floor((v - lo + LIMIT_TOL) / TWO_PI)
        per_joint.append([low + TWO_PI * m for m in range(n)])
    return [tuple(c) for c in itertools.product(*per_joint)]


def assemble(
    arm: "Kinematics", q: np.ndarray, neq: np.ndarray, branch: list[Branch | None], singular: list[bool], method: str
) -> IKSolutions:
    """:class:`IKSolutions` from candidate rows ``q (k, 6)`` in user angles with their ``neq (k, 6)``."""
    if bool(np.all(neq == 1)):  # every row inside the limits with one representative a joint: the rows as they are
        return IKSolutions(q=np.array(q, dtype=np.float64).reshape(-1, 6), branch=tuple(branch),
                           singular=np.array(singular, dtype=bool), out_of_limits=np.empty((0, 6)), out_of_limits_branch=(),
                           method=method)
    qs, br, sg, bad, bad_br = [], [], [], [], []
    for i in range(len(q)):
        if np.any(neq[i] == 0):
            bad.append(q[i])
            bad_br.append(branch[i])
            continue
        eq = expand_equivalents(q[i], neq[i], arm.q_min)
        qs.extend(eq)
        br.extend([branch[i]] * len(eq))
        sg.extend([singular[i]] * len(eq))
    return IKSolutions(
        q=np.array(qs, dtype=np.float64).reshape(-1, 6), branch=tuple(br), singular=np.array(sg, dtype=bool),
        out_of_limits=np.array(bad, dtype=np.float64).reshape(-1, 6), out_of_limits_branch=tuple(bad_br), method=method,
    )


#: No joint vectors, ``(0, 6)``, read-only.
NO_ROWS = np.empty((0, 6))
NO_ROWS.setflags(write=False)
F64 = np.dtype(np.float64)


# ------------------------------------------------------------------------------------ solvers
def solve(arm: "Kinematics", T: Any, general: "GeneralSolver | None" = None) -> IKSolutions:
    """Every IK solution of the tool pose ``T (4, 4)``: the closed form on all 8 branches for arms
    with the OPW or UR layout; otherwise the general 6R solver (every solution, up to 16; its
    guarantee in :mod:`robot.ik.general`): ``general``, the arm's own (:attr:`robot.arm.Arm.general_solver`,
    built once per arm), or one built for this call (:func:`general_solver`)."""
    if type(T) is np.ndarray and T.dtype is F64 and T.shape == (4, 4) and arm.closed_form and not arm.model.deviation > 0.0:
        fast = _closed_fast(arm, T)
        if fast is not None:
            return fast
    T = check_one_pose(T)
    method = arm.ik_method
    if arm.beyond_reach(T) is not None:
        return assemble(arm, NO_ROWS, np.empty((0, 6), np.int64), [], [], method)
    if not arm.closed_form:
        q, neq = to_limits(arm, _with_nominal_seeds(arm, T, general_theta(arm, T, general)))
        return assemble(arm, q, neq, [None] * len(q), [False] * len(q), method)
    q, idx, sing, neq, simple = ik6_pose(arm.kernel_constants, T)
    branch = tuple(BRANCHES[i] for i in idx.tolist())
    if arm.model.deviation > 0.0 and len(q):  # a layout within rounding: onto the arm's own FK
        q = least_squares(arm, T, q, options=POLISH)[0]
    if simple:  # the common case, kept lean: every solution has one representative inside the limits
        return IKSolutions(q, branch, sing, NO_ROWS, (), method)
    return assemble(arm, q, neq, list(branch), sing.tolist(), method)


def _closed_fast(arm: "Kinematics", T: np.ndarray) -> IKSolutions | None:
    """:func:`solve`'s common case in one compiled call (:func:`.closed.ik6_fast`: the boundary checks,
    the closed form, the limits), or None where that kernel leaves the pose to the full path."""
    q = np.empty((8, 6))
    sing = np.empty(8, bool)
    mask = ik6_fast(arm.kernel_constants, T, arm.reach, q, sing)
    if mask < 0:
        return None
    if mask == 255:
        return IKSolutions(q, BRANCHES, sing, NO_ROWS, (), arm.ik_method)
    branch = tuple(b for i, b in enumerate(BRANCHES) if mask >> i & 1)
    return IKSolutions(q[: len(branch)], branch, sing[: len(branch)], NO_ROWS, (), arm.ik_method)


def _with_nominal_seeds(arm: "Kinematics", T: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The general solver's DH angles ``theta (k, 6)`` of ``T``, plus, for a calibrated arm (one with a
    :attr:`~robot.model.kinematics.Kinematics.nominal` closed-form twin), its twin's solutions polished
    by Newton steps onto the arm's own FK: those within :data:`~robot.model.kinematics.EXACT_TOL` of
    ``T`` and not already found (1e-7 rad). Where a tiny tilt (1e-5 rad) leaves the elimination's
    eigenproblem ill-conditioned, the twin's solutions, which move continuously with the tilt, still
    lead to every solution near them."""
    twin = arm.nominal
    if twin is None:
        return theta
    seeds = solve(twin, T).q
    seeds = seeds[distinct_rows(seeds, 1e-7)]  # ±2π limits list each solution up to 32 times: one Newton run each
    if not len(seeds):
        return theta
    q, _ = least_squares(arm, T, seeds, options=POLISH_SEEDS)
    dp, dr = pose_error(arm.fk(q), T)
    th = arm.dh.theta(q[(dp <= EXACT_TOL) & (dr <= EXACT_TOL)])
    for row in th:
        if not len(theta) or np.abs(np.mod(theta - row + math.pi, TWO_PI) - math.pi).max(axis=1).min() > 1e-7:
            theta = np.vstack([theta, row[None]])
    return theta


def general_solver(arm: "Kinematics") -> "GeneralSolver":
    """A general 6R solver of the arm's own table (its per-arm work, ~10 ms, is done here: keep it)."""

    return GeneralSolver(arm.dh.packed[:, :3], arm.near_points[1])


def general_theta(arm: "Kinematics", T: np.ndarray, solver: "GeneralSolver | None" = None) -> np.ndarray:
    """Every solution's DH angles ``(k, 6)`` of the tool pose ``T`` by the general 6R solver ``solver``
    (the arm's, :func:`general_solver`, built for this call when None)."""
    solver = general_solver(arm) if solver is None else solver
    return solver.solve(arm.kernel_base_inv @ T @ invert(arm.tool)).theta


def solve_batch(arm: "Kinematics", T: Any, general: "GeneralSolver | None" = None) -> IKBatch:
    """Vectorized IK of ``T (N, 4, 4)`` (or one (4, 4), as N = 1).

    Closed-form arms: all 8 branches, a compiled parallel loop over poses. Other arms: the general
    solver pose by pose, up to 16 solutions a pose (``q (N, 16, 6)``, no branch order).
    """
    T = pose_batch(T)
    if not arm.closed_form:
        return _general_batch(arm, T, general_solver(arm) if general is None else general)
    q, ok, sing, inside = ik6_many(arm.kernel_constants, T)
    return IKBatch(q=q, reachable=ok, within_limits=inside, singular=sing, method=arm.ik_method)


def pose_batch(T: Any) -> np.ndarray:
    """Poses ``T (N, 4, 4)`` as :func:`robot.core.checks.check_pose_batch` returns them (the same array when it
    is already float64 and C-contiguous), checked in one compiled loop (:func:`.kernels.transforms_fast`) when
    every pose passes by a clear margin; otherwise by that check itself, which decides and says why."""
    if (type(T) is np.ndarray and T.dtype is F64 and T.ndim == 3 and T.shape[1:] == (4, 4) and len(T)
            and T.flags.c_contiguous and transforms_fast(T)):
        return T
    return check_pose_batch(T)


def _general_batch(arm: "Kinematics", T: np.ndarray, solver: "GeneralSolver") -> IKBatch:
    N = T.shape[0]
    q_dh = np.zeros((N, 16, 6))
    ok = np.zeros((N, 16), bool)
    for i in range(N):
        if arm.beyond_reach(T[i]) is None:
            th = _with_nominal_seeds(arm, T[i], general_theta(arm, T[i], solver))[:16]
            q_dh[i, : len(th)] = th
            ok[i, : len(th)] = True
    q, neq = to_limits(arm, q_dh)
    return IKBatch(q=q, reachable=ok, within_limits=np.all(neq > 0, axis=-1) & ok, singular=np.zeros((N, 16), bool),
                   method="general")
