"""The γ sweep of the paper's Figs 5–8: every joint of every IK branch as the target turns about a
tool axis, the locked joint's compensation range, and the exact roots."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robot import BRANCHES, Arm, Branch
from robot._checks import check_joint_number, check_scalar
from robot.errors import InputError
from robot.gamma import AXES, GammaRoots, roots_on_grid, sweep_kernel, unwrap_branches
from robot.ik import check_one_pose


@dataclass(frozen=True, eq=False)
class BranchCurve:
    """One IK branch along the sweep: joints ``q (G, 6)`` [rad], unwrapped along γ (gaps bridged, so
    a piece after a gap continues the one before it; NaN where the branch does not exist); ``exists (G,)``; ``joint_range`` (min, max) of the locked joint
    over the sweep and ``joint_range_within`` over |γ| ≤ γ_max [rad] (None where it never exists)."""

    branch: Branch
    q: np.ndarray
    exists: np.ndarray
    joint_range: tuple[float, float] | None
    joint_range_within: tuple[float, float] | None


@dataclass(frozen=True, eq=False)
class GammaSweep:
    """``sweep_gamma``'s report. ``gamma (G,)`` [rad]; ``curves`` on the 8 branches in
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


def _range(v: np.ndarray) -> tuple[float, float] | None:
    v = v[np.isfinite(v)]
    return (float(v.min()), float(v.max())) if v.size else None


def sweep_gamma(
    arm: Arm, T: Any, joint: int, axis: str = "x", *, n: int = 721, gamma_max: float = math.radians(2.0),
    theta: float | None = None, n_within: int = 401,
) -> GammaSweep:
    """Sweep γ over [−180°, 180°] (``n`` samples, both ends included) for the target ``T (4, 4)``.

    ``joint`` is numbered 1..6. ``gamma_max`` [rad] bounds the window of the second compensation
    range (paper Fig. 6: ±2°), sampled with ``n_within`` points. With ``theta`` (the locked angle,
    rad) the exact roots are found too (:meth:`robot.locked.LockedArm.solve_gamma`).
    """
    T = check_one_pose(T)
    j = check_joint_number(joint) - 1
    if axis not in AXES:
        raise InputError(f"axis: expected one of 'x', 'y', 'z' (the tool's free axis), got {axis!r}")
    if arm.family is None:
        raise InputError("arm: the γ sweep needs the closed-form family (this arm's IK is numerical)")
    gamma_max = check_scalar(gamma_max, "gamma_max", positive=True)
    if int(n) < 3 or int(n_within) < 3:
        raise InputError(f"n: expected at least 3 samples, got n={n}, n_within={n_within}")
    A = np.ascontiguousarray(arm._base_inv @ T)
    n, n_within = int(n), int(n_within)
    g = np.linspace(-math.pi, math.pi, n)
    gw = np.linspace(-gamma_max, gamma_max, n_within)
    # one kernel call: the full turn without its repeated end (a periodic grid the root finder
    # reuses), then the window
    qd_all, ok_all = sweep_kernel(arm._K, A, AXES[axis], np.r_[g[:-1], gw])
    qd = np.concatenate([qd_all[: n - 1], qd_all[:1]])
    ok = np.concatenate([ok_all[: n - 1], ok_all[:1]])
    qdw, okw = qd_all[n - 1:], ok_all[n - 1:]
    q = unwrap_branches(qd, ok, arm.dh.offset)  # (G, 8, 6) user angles
    qw = unwrap_branches(np.ascontiguousarray(qdw), np.ascontiguousarray(okw), arm.dh.offset)
    curves = tuple(BranchCurve(br, q[:, b], ok[:, b].copy(), _range(q[:, b, j]), _range(qw[:, b, j]))
                   for b, br in enumerate(BRANCHES))
    roots = None
    if theta is not None:
        locked = arm.lock(j + 1, check_scalar(theta, "theta"))
        roots = roots_on_grid(locked, T, axis, g[:-1], qd_all[: n - 1], ok_all[: n - 1], True, (-math.pi, math.pi))
    return GammaSweep(g, j + 1, axis, gamma_max, curves, None if theta is None else float(theta), roots)
