"""The γ sweep of the paper's Figs 5–8 as a robot result: every joint of every IK branch as the target
turns about a tool axis (T · R_axis(γ), γ over the full turn and finely inside ±γ_max), the locked joint's
compensation range per branch, and the exact roots (:mod:`.gamma`). Arms with no closed form have no
branches: their solutions are followed along γ instead (:mod:`.sweep_general`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.checks import check_joint_number, check_one_pose, check_scalar
from robot.core.errors import InputError
from robot.model.branch import BRANCHES, Branch

from .gamma import AXES, GammaRoots, roots_on_grid
from .gamma_kernels import sweep_kernel, unwrap_branches
from .sweep_general import GeneralSweep, sweep_general
from .sweep_report import sweep_report

if TYPE_CHECKING:
    from robot.arm import Arm

__all__ = ["BranchCurve", "GammaSweep", "sweep_gamma", "sweep_report"]


@dataclass(frozen=True, eq=False)
class BranchCurve:
    """One IK branch along the sweep: joints ``q (G, 6)`` [rad], unwrapped along γ (gaps bridged, so
    a piece after a gap continues the one before it; NaN where the branch does not exist);
    ``exists (G,)``; ``joint_range`` (min, max) of the locked joint
    over the sweep and ``joint_range_within`` over |γ| ≤ γ_max [rad] (None where it never exists)."""

    branch: Branch
    q: np.ndarray
    exists: np.ndarray
    joint_range: tuple[float, float] | None
    joint_range_within: tuple[float, float] | None


@dataclass(frozen=True, eq=False)
class GammaSweep:
    """``sweep_gamma``'s report. ``gamma (G,)`` [rad], sorted, fine inside ±γ_max; ``curves`` on the 8 branches in
    :data:`robot.BRANCHES` order; ``roots`` when a locked angle was given."""

    gamma: np.ndarray
    joint: int
    axis: str
    gamma_max: float
    curves: tuple[BranchCurve, ...]
    theta: float | None
    roots: GammaRoots | None

    def curve(self, branch: Branch) -> BranchCurve:
        return self.curves[BRANCHES.index(Branch(*branch))]

    def compensation_range(self, branch: Branch, within: bool = False) -> tuple[float, float] | None:
        """(min, max) [rad] of the locked joint on ``branch`` over the sweep (or |γ| ≤ γ_max)."""
        c = self.curve(branch)
        return c.joint_range_within if within else c.joint_range

    def to_dict(self, gamma_range: tuple[float, float] | None = None) -> dict[str, Any]:
        """JSON-ready report in degrees: the compensation ranges per branch (full turn and within
        ±γ_max) and every root; ``gamma_range`` [rad] (an envelope) marks the roots inside it."""
        return sweep_report(self, [str(c.branch) for c in self.curves], gamma_range)


def _window_values(v: np.ndarray, win: np.ndarray) -> np.ndarray:
    """The window's values, re-unwrapped from its own first sample (a piece of curve inside the
    window must not inherit a 2π offset from the turn before it)."""
    w = v[win]
    ok = np.isfinite(w)
    if not ok.any():
        return w
    first = w[ok][0]
    return w + (np.mod(first + math.pi, 2 * math.pi) - math.pi - first) if np.isfinite(first) else w


def _range(v: np.ndarray) -> tuple[float, float] | None:
    """(min, max) [rad] of an unwrapped curve, shifted by whole turns so that min lies in [−π, π)."""
    v = v[np.isfinite(v)]
    if not v.size:
        return None
    lo, hi = float(v.min()), float(v.max())
    k = math.floor((lo + math.pi) / (2 * math.pi))
    return lo - 2 * math.pi * k, hi - 2 * math.pi * k


def sweep_gamma(
    arm: "Arm", T: Any, joint: int, axis: str = "x", *, n: int = 721, gamma_max: float = math.radians(2.0),
    theta: float | None = None, n_within: int = 401,
) -> "GammaSweep | GeneralSweep":
    """Sweep γ over [−180°, 180°] (``n`` samples, both ends included) for the target ``T (4, 4)``.

    ``joint`` is numbered 1..6. ``gamma_max`` [rad] bounds the window of the second compensation
    range (paper Fig. 6: ±2°), sampled with ``n_within`` more points; ``gamma`` is the sorted union. With ``theta`` (the locked angle,
    rad) the exact roots are found too (:meth:`robot.fault.locked.LockedArm.solve_gamma`); see also
    :meth:`robot.fault.locked.LockedArm.sweep`. Arms with no closed form get a :class:`.sweep_general.GeneralSweep`.
    """
    T = check_one_pose(T)
    j = check_joint_number(joint) - 1
    if axis not in AXES:
        raise InputError(f"axis: expected one of 'x', 'y', 'z' (the tool's free axis), got {axis!r}")
    gamma_max = check_scalar(gamma_max, "gamma_max", positive=True)
    if int(n) < 3 or int(n_within) < 3:
        raise InputError(f"n: expected at least 3 samples, got n={n}, n_within={n_within}")
    if not arm.closed_form:  # no IK branches: the solutions followed along γ (.sweep_general)
        th = None if theta is None else arm.lock(j + 1, check_scalar(theta, "theta")).angle
        return sweep_general(arm, T, j + 1, axis, gamma_max, int(n), int(n_within), th)
    A = np.ascontiguousarray(arm.kernel_base_inv @ T)
    # one grid: the full turn (both ends) merged with the fine window, so curves, ranges and plots
    # all see the window finely; without its repeated end it is a periodic grid for the roots
    g = np.union1d(np.linspace(-math.pi, math.pi, int(n)), np.linspace(-gamma_max, gamma_max, int(n_within)))
    qd_p, ok_p = sweep_kernel(arm.kernel_constants, A, AXES[axis], g[:-1])
    qd, ok = np.concatenate([qd_p, qd_p[:1]]), np.concatenate([ok_p, ok_p[:1]])
    q = unwrap_branches(qd, ok, arm.model.dh.offset, arm.model.dh.direction)  # (G, 8, 6) user angles
    win = np.abs(g) <= gamma_max + 1e-15
    curves = tuple(BranchCurve(br, q[:, b], ok[:, b].copy(), _range(q[:, b, j]), _range(_window_values(q[:, b, j], win)))
                   for b, br in enumerate(BRANCHES))
    roots = None
    if theta is not None:
        locked = arm.lock(j + 1, check_scalar(theta, "theta"))  # validates θ against the joint's limits
        roots = roots_on_grid(arm, locked.joint, locked.angle, T, axis, g[:-1], qd_p[:, :, locked.joint - 1], ok_p, True,
                              (-math.pi, math.pi))
    return GammaSweep(g, j + 1, axis, gamma_max, curves, None if theta is None else float(theta), roots)
