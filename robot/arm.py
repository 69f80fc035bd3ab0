"""The :class:`Arm` facade: an arm's kinematics (:class:`robot.model.kinematics.Kinematics`) plus its
inverse kinematics, healthy (:meth:`Arm.ik`) and with one joint locked (:meth:`Arm.lock`).

The IK modules are imported when first used, so building an arm and its forward kinematics
compiles nothing (the IK kernels are numba-compiled, cached on disk after the first run).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

from robot.core.checks import check_joint_number, check_scalar
from robot.core.errors import InputError
from robot.model.kinematics import PAPER_DH, Kinematics

if TYPE_CHECKING:
    from robot.fault.gamma_table import GammaTable
    from robot.fault.locked import LockedArm
    from robot.ik.general import GeneralSolver
    from robot.ik.solutions import IKBatch, IKSolutions

__all__ = ["Arm", "PAPER_DH"]


@dataclass(frozen=True, eq=False)
class Arm(Kinematics):
    """A 6R serial arm with FK, Jacobian, manipulability (:class:`Kinematics`) and IK.

    Build with :meth:`paper`, :meth:`from_dh` or :meth:`from_urdf`. ``ik_method`` says which IK
    solver the arm gets, decided from its joint axes: ``"opw"``, ``"ur"`` (closed forms) or ``"general"``.
    """

    @cached_property
    def general_solver(self) -> "GeneralSolver":
        """The general 6R solver of the arm's own table, for arms with no closed form (built on first
        use; its per-arm work cached here)."""
        from robot.ik.solutions import general_solver

        return general_solver(self)

    def ik(self, T: Any) -> "IKSolutions":
        """Every IK solution of one tool pose ``T (4, 4)``; see :func:`robot.ik.solutions.solve`."""
        from robot.ik.solutions import solve

        return solve(self, T, None if self.closed_form else self.general_solver)

    def ik_batch(self, T: Any) -> "IKBatch":
        """Vectorized IK of poses ``T (N, 4, 4)`` -> :class:`robot.ik.IKBatch` with ``q (N, 8, 6)``."""
        from robot.ik.solutions import solve_batch

        return solve_batch(self, T, None if self.closed_form else self.general_solver)

    def lock(self, joint: int, angle: float) -> "LockedArm":
        """The 5-DOF arm with ``joint`` (numbered 1..6) held at ``angle`` [rad], inside its limits."""
        from robot.fault.locked import LockedArm

        j = check_joint_number(joint)
        a = check_scalar(angle, "angle")
        lo, hi = float(self.q_min[j - 1]), float(self.q_max[j - 1])
        if not lo - 1e-12 <= a <= hi + 1e-12:
            raise InputError(f"angle: {a:.6g} rad is outside joint {j}'s limits [{lo:.6g}, {hi:.6g}] rad")
        return LockedArm(self, j, a)

    def gamma_table(self, T: Any, joint: int, thetas: Any, *, axis: str = "x",
                    gamma_range: tuple[float, float] = (-3.141592653589793, 3.141592653589793)) -> "GammaTable":
        """For targets ``T (N, 4, 4)`` and ``joint`` (1..6) locked at each of ``thetas (K,)`` [rad]: feasible
        within ``gamma_range`` [rad], the smallest-|γ| exact root, its branch, joints and the locked arm's
        manipulability, each ``(N, K)`` (:func:`robot.fault.gamma_table.gamma_table`); cell by cell what
        ``self.lock(joint, θ).solve_gamma(T, axis, gamma_range=…).smallest()`` answers."""
        from robot.fault.gamma_table import gamma_table

        return gamma_table(self, T, joint, thetas, axis=axis, gamma_range=gamma_range)

    def __repr__(self) -> str:
        return f"Arm(name={self.name!r}, {self.ik_method} IK)"
