"""The 5-DOF arm left when one joint locks: exact IK, or the closest reachable pose and how far.

Closed form for arms of the paper's family, for **each** locked joint (see
:func:`robot.ik.locked._locked_flange`): with joint j held at θ, the pose fixes the other joints
up to two sign choices, giving at most 4 candidates, and one scalar reachability condition must
hold (for joint 2 it is the paper's missing check, erratum E6: (U c2 + V s2 − a2)² + (U s2 − V c2)²
= d4²). A candidate counts as a solution only if FK of it matches the target, checked by code that
did not make it: the arm's own DH chain product (:func:`robot.ik.kernels.confirm`, compiled but separate
from the IK algebra and its rewritten model). When none does, the closest pose is found by damped least
squares over the five free joints from every candidate, and reported with its residual.

Arms of the UR layout, and arms with no closed form, take the solutions of the 6-DOF IK (closed
form or the general solver: every solution) whose joint j sits at its locked angle — a locked-arm
solution is one of them — with that joint then set bit-exact and FK checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.checks import check_one_pose, check_tolerance, echo
from robot.core.errors import InputError
from robot.ik.locked import locked_fast, locked_many, locked_pose
from robot.ik.numeric import DEFAULT_LM, LMOptions, least_squares
from robot.ik.solutions import F64, NO_ROWS, IKSolutions, assemble, pose_batch, to_limits
from robot.model.branch import BRANCHES, Branch
from robot.model.kinematics import EXACT_TOL
from robot.model.spatial import distinct_rows, pose_error

from .gamma import AXES, GammaRoots, solve_gamma
from .gamma_kernels import branch_at, continue_gamma
from .sweep import sweep_gamma
from .virtual import VirtualChain

if TYPE_CHECKING:
    from robot.arm import Arm

    from .sweep import GammaSweep
    from .sweep_general import GeneralSweep
    from .virtual import VirtualChain

__all__ = ["EXACT_TOL", "Closest", "LockedIKResult", "LockedIKBatch", "LockedArm"]


@dataclass(frozen=True, eq=False)
class Closest:
    """The reachable pose nearest the target: joints ``q (6,)`` [rad] and the misses."""

    q: np.ndarray
    position_error: float  # m
    orientation_error: float  # rad
    branch: Branch | None


@dataclass(frozen=True, eq=False)
class LockedIKResult:
    """Locked-arm IK of one pose.

    ``solutions`` holds every exact solution inside the limits (``q[:, joint-1] == angle`` bit for
    bit). ``success`` is False when there is none; then ``nearest`` holds, per closed-form candidate
    (branch), the nearest reachable pose found from it, best first, ``closest`` is the best of them
    and ``reason`` says why. Exact solutions that violate a limit are in ``solutions.out_of_limits``.
    """

    success: bool
    solutions: IKSolutions
    nearest: tuple[Closest, ...]
    reason: str
    joint: int
    angle: float

    @property
    def closest(self) -> Closest | None:
        return self.nearest[0] if self.nearest else None

    @property
    def q(self) -> np.ndarray:
        """Exact solutions ``(k, 6)`` [rad]."""
        return self.solutions.q

    @property
    def branch(self) -> tuple[Branch | None, ...]:
        return self.solutions.branch


@dataclass(frozen=True, eq=False)
class LockedIKBatch:
    """Vectorized locked-arm IK of N poses: the 4 closed-form candidates of each.

    ``q (N, 4, 6)`` [rad] (joint ``joint`` bit-exact), ``residual (N, 4)`` the kernel's reachability
    function (0 where the candidate is exact), ``branch (N, 4, 3)`` labels (shoulder, elbow, wrist),
    ``singular (N, 4)``, ``within_limits (N, 4)``, and ``exact (N, 4)``: FK of the candidate matches
    the target within :data:`EXACT_TOL` (the arm's own DH chain product, :func:`robot.ik.kernels.confirm`).
    """

    q: np.ndarray
    residual: np.ndarray
    branch: np.ndarray
    singular: np.ndarray
    within_limits: np.ndarray
    exact: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        return self.exact & self.within_limits


@dataclass(frozen=True, eq=False)
class LockedArm:
    """``arm`` with ``joint`` (numbered 1..6) held at ``angle`` [rad]. Make it with :meth:`Arm.lock`."""

    arm: "Arm"
    joint: int
    angle: float
    #: The virtual-joint chains built so far, one per free axis (:meth:`virtual_chain`).
    _chains: dict[str, "VirtualChain"] = field(default_factory=dict, init=False, repr=False)

    def virtual_chain(self, axis: str = "x") -> "VirtualChain":
        """The 6R chain of the five healthy joints and a turn about the tool's ``axis``
        (:mod:`robot.fault.virtual`), built once per axis: its general solver's per-arm work
        (~10 ms) is not repeated for every target."""
        if axis not in self._chains:

            self._chains[axis] = VirtualChain(self.arm, self.joint, self.angle, axis)
        return self._chains[axis]

    @property
    def index(self) -> int:
        """The locked joint's array index (0-based)."""
        return self.joint - 1

    @property
    def free(self) -> np.ndarray:
        """Mask ``(6,)`` of the joints that still move."""
        m = np.ones(6, bool)
        m[self.index] = False
        return m

    @property
    def method(self) -> str:
        """The IK solver the locked arm uses (:attr:`robot.model.kinematics.Kinematics.ik_method`)."""
        return self.arm.ik_method

    def full(self, q_free: Any) -> np.ndarray:
        """Insert the locked angle: ``(..., 5) -> (..., 6)``."""
        q_free = np.asarray(q_free, dtype=np.float64)
        return np.insert(q_free, self.index, self.angle, axis=-1)

    def fk(self, q_free: Any) -> np.ndarray:
        """Tool pose from the five free joints ``(..., 5)`` -> ``(..., 4, 4)``."""
        return self.arm.fk(self.full(q_free))

    def manipulability(self, q: Any) -> np.ndarray:
        """Manipulability of the 5-DOF arm at full joint vectors ``q (..., 6)``."""
        return self.arm.manipulability(q, locked_joint=self.joint)

    # ------------------------------------------------------------------ IK
    def ik(self, T: Any, *, tol: float = EXACT_TOL, options: LMOptions = DEFAULT_LM) -> LockedIKResult:
        """Every exact solution of ``T (4, 4)`` with the joint locked, else the nearest ones. A pose
        beyond the arm's reach is a result too (no nearest pose then: ``reason`` says how far)."""
        if (type(T) is np.ndarray and T.dtype is F64 and T.shape == (4, 4) and type(tol) is float and 0.0 < tol < math.inf
                and isinstance(options, LMOptions)):
            fast = self._ik_fast(T, tol)
            if fast is not None:
                return fast
        T = check_one_pose(T)
        tol = check_tolerance(tol)
        if not isinstance(options, LMOptions):
            raise InputError(f"options: expected an LMOptions, got {type(options).__name__}")
        arm, j = self.arm, self.index
        far = arm.beyond_reach(T)
        if far is not None:
            return LockedIKResult(False, assemble(arm, NO_ROWS, np.empty((0, 6), np.int64), [], [], self.method), (),
                                  far, self.joint, self.angle)
        if arm.opw:
            th_dh = arm.kernel_angle(self.joint, self.angle)
            q, f, lab, sing, neq, exact, distinct = locked_pose(arm.kernel_constants, j, th_dh, self.angle, T, tol)
            keep = np.flatnonzero(distinct).tolist()
            labels = lab.tolist()
            if keep and bool((neq[keep] == 1).all()):  # the common case, kept lean
                sols = IKSolutions(q[keep], tuple(Branch(*labels[i]) for i in keep), sing[keep], NO_ROWS, (), self.method)
                return LockedIKResult(True, sols, (), f"{len(keep)} exact solution(s)", self.joint, self.angle)
            branches: list[Branch | None] = [Branch(*row) for row in labels]
        else:
            q, sing, branches = self._six_dof_candidates(T)
            neq = to_limits(arm, arm.kernel_theta(q), keep=j, keep_value=self.angle)[1]
            dp, dr = pose_error(arm.fk(q), T) if len(q) else (np.empty(0), np.empty(0))
            keep = _distinct(q, (dp <= tol) & (dr <= tol))
        refined = None
        if not keep:
            # No candidate is exact. Near singular sets (a wrist joint locked with the wrist centre on
            # the shoulder axis) the closed form's free choice is wrong although an exact solution
            # exists: least squares from every candidate finds it, and FK confirms it below.
            refined = self._refine(T, q, options)
            rq, rdp, rdr = refined
            good = _distinct(rq, (rdp <= tol) & (rdr <= tol))
            if good:
                q, branches = rq, branches + [None] * (len(rq) - len(branches))
                sing = np.ones(len(rq), bool)
                neq = to_limits(arm, arm.kernel_theta(rq), keep=j, keep_value=self.angle)[1]
                keep = good
        sols = assemble(arm, q[keep], neq[keep], [branches[i] for i in keep], [bool(sing[i]) for i in keep], self.method)
        if sols.success:
            return LockedIKResult(True, sols, (), f"{len(sols.q)} exact solution(s)", self.joint, self.angle)
        if len(sols.out_of_limits):
            reason = (f"the pose is reachable with joint {self.joint} locked at {math.degrees(self.angle):.4f}°, "
                      f"but every solution violates a joint limit")
            return LockedIKResult(False, sols, (), reason, self.joint, self.angle)
        assert refined is not None  # no exact candidate at all, so the refinement ran
        rq, rdp, rdr = refined
        order = np.argsort(rdp**2 + (options.orientation_scale * rdr) ** 2, kind="stable")
        nearest = tuple(Closest(rq[k], float(rdp[k]), float(rdr[k]), branches[k] if k < len(branches) else None) for k in order)
        closest = nearest[0]
        reason = (
            f"pose not reachable with joint {self.joint} locked at {math.degrees(self.angle):.4f}°: the closest reachable "
            f"pose misses by {closest.position_error * 1e3:.4g} mm and {math.degrees(closest.orientation_error):.4g}°"
        )
        return LockedIKResult(False, sols, nearest, reason, self.joint, self.angle)

    def ik_batch(self, T: Any, *, tol: float = EXACT_TOL) -> LockedIKBatch:
        """The 4 closed-form candidates of each pose ``T (N, 4, 4)``; arms of the family only."""
        T = pose_batch(T)
        tol = check_tolerance(tol)
        arm, j = self.arm, self.index
        if not arm.opw:
            raise InputError("arm: ik_batch of a locked arm needs the paper's (OPW) layout; use ik() pose by pose")
        q, f, lab, sing, inside, exact = locked_many(arm.kernel_constants, j, arm.kernel_angle(self.joint, self.angle), self.angle, T, tol)
        return LockedIKBatch(q, f, lab, sing, inside, exact)

    def solve_gamma(self, T: Any, axis: str = "x", *, gamma_range: tuple[float, float] = (-math.pi, math.pi),
                    grid: int = 720, tol: float = 1e-12) -> "GammaRoots":
        """Every fault-tolerance angle γ [rad] in ``gamma_range`` at which this arm reaches
        ``T · R_axis(γ)`` exactly, on every branch (:func:`robot.fault.gamma.solve_gamma`).

        Closed-form arms: the γ grid search with exact refinement (continua come back as intervals).
        Other arms: every root at once from the virtual-joint 6R chain (:mod:`robot.fault.virtual`;
        ``grid`` and ``tol`` unused, roots without branch labels). Each root's ``q[joint-1]`` equals
        the locked angle bit for bit and FK of the root is checked against T'(γ).
        """
        T = check_one_pose(T)
        if axis not in AXES:
            raise InputError(f"axis: expected one of 'x', 'y', 'z' (the tool's free axis), got {echo(axis)}")
        lo, hi = _gamma_range(gamma_range)
        if not self.arm.closed_form:  # every root at once through the virtual-joint chain
            return self.virtual_chain(axis).roots(T, (lo, hi))
        if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or not 8 <= int(grid) <= 10**6:
            raise InputError(f"grid: expected an integer from 8 to 10⁶ (intervals over the full turn), got {echo(grid)}")
        return solve_gamma(self.arm, self.joint, self.angle, T, axis, gamma_range=(lo, hi), grid=int(grid),
                           tol=check_tolerance(tol))

    def sweep(self, T: Any, axis: str = "x", *, roots: bool = True, n: int = 721, gamma_max: float = math.radians(2.0),
              n_within: int = 401) -> "GammaSweep | GeneralSweep":
        """The γ sweep of the target ``T (4, 4)`` about the tool's ``axis`` (paper Figs 5–8): every branch's
        joints over the full turn (``n`` samples) and finely within ±``gamma_max`` [rad] (``n_within``), the
        locked joint's compensation ranges and, with ``roots``, every exact root at the locked angle
        (:func:`.sweep.sweep_gamma`). Arms with no closed form: their solutions followed along γ."""
        return sweep_gamma(self.arm, T, self.joint, axis, n=n, gamma_max=gamma_max, n_within=n_within,
                           theta=self.angle if roots else None)

    def continue_gamma(self, W: np.ndarray, branch: Branch | int, gamma0: float, *, axis: str = "x", step: float,
                       max_step: float, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """One closed-form branch's root γ followed along the poses ``W (M, 4, 4)``, from ``gamma0`` [rad] (a
        root of the pose before ``W[0]``): at each pose the root nearest the last, bracketed on ±``step``,
        doubling up to ``max_step`` [rad], refined to ``tol`` (:func:`.gamma_kernels.continue_gamma`).

        ``branch`` is a :class:`Branch` or its index in :data:`BRANCHES`. Returns ``(gamma (M,) [rad], ok (M,))``;
        after the first pose with no root the rest stay NaN / False. Arms of the closed-form family only.
        """
        arm = self.arm
        A = np.ascontiguousarray(arm.kernel_base_inv @ W)
        return continue_gamma(arm.kernel_constants, A, AXES[axis], _branch_index(branch), self.index,
                              arm.kernel_angle(self.joint, self.angle), gamma0, step, max_step, tol)

    def branch_at(self, W: np.ndarray, branch: Branch | int, gamma: float, *, axis: str = "x") -> tuple[np.ndarray, bool]:
        """The 6-DOF IK branch ``branch`` of ``W · R_axis(gamma)`` (``W (4, 4)``, γ [rad]): joints ``(6,)`` [rad],
        not wrapped and the locked joint where the branch puts it, and whether the branch exists there."""
        arm = self.arm
        qd, ok = branch_at(arm.kernel_constants, np.ascontiguousarray(arm.kernel_base_inv @ W), AXES[axis],
                           _branch_index(branch), gamma)
        return arm.kernel_joints(qd), bool(ok)

    # ------------------------------------------------------------------ helpers
    @cached_property
    def _fast_args(self) -> tuple[np.ndarray, int, float, float, str] | None:
        """What :meth:`_ik_fast` hands its kernel, formed once: the kernel constants, the locked joint's index and
        DH angle in the IK model (:meth:`Arm.kernel_angle`) [rad], the reach [m] and the IK method; None
        when the arm has no locked closed form (not the OPW layout)."""
        arm = self.arm
        if not arm.opw:
            return None
        return arm.kernel_constants, self.index, arm.kernel_angle(self.joint, self.angle), arm.reach, arm.ik_method

    def _ik_fast(self, T: np.ndarray, tol: float) -> LockedIKResult | None:
        """:meth:`ik`'s common case (every exact candidate with one representative inside the limits) in
        one compiled call (:func:`robot.ik.locked.locked_fast`, its FK check included), else None."""
        args = self._fast_args
        if args is None:
            return None
        K, j, th_dh, reach, method = args
        q = np.empty((4, 6))
        sing = np.empty(4, bool)
        code = locked_fast(K, j, th_dh, self.angle, T, tol, reach, q, sing)
        if code < 0:
            return None
        k = code & 7
        branch = tuple([BRANCHES[(code >> (3 + 3 * i)) & 7] for i in range(k)])
        return LockedIKResult(True, IKSolutions(q[:k], branch, sing[:k], NO_ROWS, (), method), (), f"{k} exact solution(s)",
                              self.joint, self.angle)

    def _refine(self, T: np.ndarray, seeds: np.ndarray, options: LMOptions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Damped least squares over the free joints from every candidate (and the limits' centre).

        Returns ``(q (K, 6), position error (K,), orientation error (K,))``, q placed inside the
        limits where possible, the locked joint bit-exact.
        """
        arm = self.arm
        centre = 0.5 * (np.maximum(arm.q_min, -np.pi) + np.minimum(arm.q_max, np.pi))
        starts = np.vstack([seeds, centre]) if len(seeds) else centre[None]
        starts[:, self.index] = self.angle
        q, _ = least_squares(arm, T, starts, self.free, options)
        q, _ = to_limits(arm, arm.kernel_theta(q), keep=self.index, keep_value=self.angle)
        dp, dr = pose_error(arm.fk(q), T)
        return q, dp, dr

    def _six_dof_candidates(self, T: np.ndarray):
        """The arm's every 6-DOF solution of T (inside the limits or not) with joint j at its
        locked angle, within :data:`LOCKED_MATCH` — a locked-arm solution is one of them — that
        joint then set bit-exact; the rest, with it set, seed the nearest-pose search."""
        sols = self.arm.ik(T)
        q = np.vstack([sols.q, sols.out_of_limits])
        br = list(sols.branch) + list(sols.out_of_limits_branch)
        sg = np.r_[sols.singular, np.ones(len(sols.out_of_limits), bool)]
        d = np.abs(np.mod(q[:, self.index] - self.angle + np.pi, 2 * np.pi) - np.pi)
        order = np.argsort(d, kind="stable")
        q, sg, br = q[order], sg[order], [br[i] for i in order]
        q[:, self.index] = self.angle
        return q, sg, br


def _gamma_range(gamma_range: Any) -> tuple[float, float]:
    """``(lo, hi)`` [rad] with lo < hi spanning at most one turn."""
    try:
        lo, hi = (float(v) for v in gamma_range)
    except (TypeError, ValueError):
        raise InputError(f"gamma_range: expected a pair (lo, hi) of angles in rad, got {echo(gamma_range)}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi and hi - lo <= 2 * math.pi + 1e-12):
        raise InputError(f"gamma_range: expected lo < hi spanning at most 2π rad, got {echo(gamma_range)}")
    return lo, hi


def _branch_index(branch: Branch | int) -> int:
    """The index in :data:`BRANCHES` of a branch given as a :class:`Branch` or an index."""
    return int(branch) if isinstance(branch, (int, np.integer)) else BRANCHES.index(Branch(*branch))


def _distinct(q: np.ndarray, exact: np.ndarray, tol: float = 1e-9) -> list[int]:
    """Indices of the exact rows of ``q``, dropping rows that repeat an earlier one (singular poses)."""
    idx = np.flatnonzero(exact)
    return [int(idx[k]) for k in distinct_rows(q[idx], tol)]
