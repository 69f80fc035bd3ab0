"""Every γ root of a target at once: the locked arm with γ as a virtual sixth joint.

With joint j locked at θ, the five healthy joints and a rotation about the tool's free axis make a
6R chain: its tool pose is FK(q) · R_axis(v). The locked arm reaches T · R_axis(γ) exactly iff that
chain reaches T with v = −γ, so one 6R IK of T (:mod:`robot.ik.general`: every solution, up to 16)
gives every root on every branch, with no γ grid. The chain is written in standard DH from its axes
at q = 0 (:func:`robot.model.axes.dh_from_lines`), its FK checked against the arm's own.

Used for arms with no closed form (whose roots have no branch labels), and as an independent check
of the closed forms' γ search (same roots, same targets; ``bench/arms_bench.py``). When the chain
has a continuum (γ that does not move the locked joint) the solver says so (``degenerate``); the
closed forms' search reports such continua as intervals.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from robot.ik.general import GeneralSolver
from robot.ik.solutions import solve, to_limits
from robot.model.axes import Model, dh_from_lines, near_points
from robot.model.branch import Branch
from robot.model.kinematics import EXACT_TOL
from robot.model.spatial import AXES, invert, pose_error, rot_axis

from .gamma import GammaRoot, GammaRoots, with_manipulability

if TYPE_CHECKING:
    from robot.arm import Arm
    from robot.model.kinematics import Kinematics

__all__ = ["VirtualChain", "virtual_gamma"]


class VirtualChain:
    """The 6R chain of ``arm`` with ``joint`` (1..6) locked at ``angle`` [rad] and a virtual joint
    turning about the tool's ``axis`` (``"x"``, ``"y"``, ``"z"``): build once, :meth:`roots` per target."""

    def __init__(self, arm: "Arm", joint: int, angle: float, axis: str = "x") -> None:
        self.arm, self.joint, self.angle, self.axis = arm, joint, float(angle), axis
        j = joint - 1
        q = np.zeros(6)
        q[j] = angle
        F = arm.link_frames(q)
        free = [i for i in range(6) if i != j]
        tip = arm.fk(q)
        points = np.vstack([F[free, :3, 3], tip[:3, 3]])
        dirs = np.vstack([F[free, :3, 2] * arm.dh.direction[free, None], tip[:3, AXES[axis]]])
        self.model: Model = dh_from_lines(points, dirs, tip)
        self.twin = _coaxial(points[4], dirs[4], tip[:3, 3], tip[:3, AXES[axis]], float(np.abs(points).sum()) + 1.0)
        self.last = free[-1]
        self.solver = GeneralSolver(self.model.dh.packed[:, :3], near_points(self.model)[1])
        self._frames = (invert(self.model.base), invert(self.model.tool))

    def roots(self, T: np.ndarray, gamma_range: tuple[float, float] = (-math.pi, math.pi)) -> GammaRoots:
        """Every root γ in ``gamma_range`` [rad] of the target ``T (4, 4)``, sorted by |γ|; each
        root's q has the locked joint bit-exact and FK checked against T·R_axis(γ)."""
        lo, hi = gamma_range
        if self.twin:
            return self._continuum(T, lo, hi)
        Binv, Tinv = self._frames
        res = self.solver.solve(Binv @ T @ Tinv)
        out = []
        for th in res.theta:
            qv = self.model.dh.joints(th)
            g = -float(qv[5])
            g = g - 2 * math.pi * math.floor((g - lo) / (2 * math.pi))  # into [lo, lo + 2π)
            if g > hi + 1e-12:
                continue
            q = np.insert(qv[:5], self.joint - 1, self.angle)
            q, neq = to_limits(self.arm, self.arm.kernel_theta(q), keep=self.joint - 1, keep_value=self.angle)
            dp, dr = pose_error(self.arm.fk(q), T @ rot_axis(self.axis, g))
            if dp <= EXACT_TOL and dr <= EXACT_TOL:  # q inside the limits where an equivalent angle is (neq > 0)
                out.append(GammaRoot(g, q, _branch(self.arm, q), False, 0.0, float(dp), float(dr), bool(np.all(neq > 0))))
        if lo <= 0.0 <= hi and not any(abs(r.gamma) <= 1e-9 for r in out):
            out.extend(self._at_zero(T))  # the target as given: a near-degenerate chain may have lost it
        out.sort(key=lambda r: (abs(r.gamma), r.gamma))
        return GammaRoots(with_manipulability(self.arm, self.joint, out), self.joint, self.angle, self.axis, (float(lo), float(hi)))

    def _at_zero(self, T: np.ndarray) -> list[GammaRoot]:
        """The locked arm's exact solutions of T itself (γ = 0): the 6-DOF IK's solutions (every
        one) with the locked joint at its angle, that joint set bit-exact, FK checked."""
        j = self.joint - 1
        out = []
        for q in self.arm.ik(T).q:
            if abs(math.remainder(float(q[j]) - self.angle, 2 * math.pi)) <= 1e-9:
                q = q.copy()
                q[j] = self.angle
                dp, dr = pose_error(self.arm.fk(q), T)
                if dp <= EXACT_TOL and dr <= EXACT_TOL:
                    out.append(GammaRoot(0.0, q, _branch(self.arm, q), False, 0.0, float(dp), float(dr), True))
        return out

    def _continuum(self, T: np.ndarray, lo: float, hi: float) -> GammaRoots:
        """The turn's axis is the last free joint's: T·R(γ) is T with that joint turned by ±γ, so
        every γ works that keeps it inside its limits, if T is reachable at all: one interval."""
        reps = self._at_zero(T)
        k = self.last
        out, spans = [], []
        for r in reps:
            s = self.twin
            a, b = sorted(((self.arm.q_min[k] - r.q[k]) * s, (self.arm.q_max[k] - r.q[k]) * s))
            a, b = max(a, lo), min(b, hi)
            if a <= b:
                g0 = min(max(0.0, a), b)
                q = r.q.copy()
                q[k] += s * g0
                out.append(GammaRoot(g0, q, r.branch, False, 0.0, 0.0, 0.0, True, (a, b)))
                spans.append((a, b, r.branch))
        out.sort(key=lambda r: (abs(r.gamma), r.gamma))
        return GammaRoots(with_manipulability(self.arm, self.joint, out), self.joint, self.angle, self.axis, (float(lo), float(hi)),
                          tuple(spans))


def _coaxial(p: np.ndarray, u: np.ndarray, c: np.ndarray, v: np.ndarray, size: float, tol: float = 1e-9) -> int:
    """+1 or −1 when the lines (p, u) and (c, v) are the same line (with u = ±v), else 0."""
    u, v = u / np.linalg.norm(u), v / np.linalg.norm(v)
    if np.linalg.norm(np.cross(u, v)) > tol:
        return 0
    w = c - p
    if np.linalg.norm(w - (w @ u) * u) > tol * size:
        return 0
    return 1 if float(u @ v) > 0 else -1


def _branch(arm: "Kinematics", q: np.ndarray) -> Branch | None:
    """The closed form's branch label of the joint vector ``q``, or None (no closed form)."""
    if not arm.closed_form:
        return None

    sols = solve(arm, arm.fk(q))
    d = np.abs(np.mod(sols.q - q + math.pi, 2 * math.pi) - math.pi).max(axis=1) if len(sols.q) else np.array([])
    return sols.branch[int(np.argmin(d))] if len(d) and d.min() <= 1e-6 else None


def virtual_gamma(arm: "Arm", joint: int, angle: float, T: np.ndarray, axis: str = "x", *,
                  gamma_range: tuple[float, float] = (-math.pi, math.pi)) -> GammaRoots:
    """Every γ root of ``T`` through the virtual-joint chain (see the module doc)."""
    return VirtualChain(arm, joint, angle, axis).roots(T, gamma_range)
