"""The γ table: for targets ``T (N, 4, 4)`` and one joint, every lock angle θ of a grid answered
together — feasible within a γ range, the smallest-|γ| exact root (ties: :func:`.gamma.pick_smallest`),
its branch, its joints, the locked arm's manipulability.

Per target, one sweep of the locked joint on every branch against γ (:func:`.gamma_kernels.sweep_joint`) and one
bisection of every branch's ends serve all θ; each θ is then answered by
:func:`.gamma_table_kernels.table_cells`, which repeats :func:`.gamma.roots_on_grid`'s steps on the
shared sweep, so a cell agrees with ``arm.lock(joint, θ).solve_gamma(T, gamma_range=…).smallest()``.
Cells where a branch stays at θ over an interval of γ (a continuum) and arms with no closed form
(the virtual-joint chain, :mod:`.virtual`) are answered by ``solve_gamma`` itself, cell by cell.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.checks import check_joint_number, echo
from robot.core.errors import InputError
from robot.model.branch import BRANCHES
from robot.model.family import KIND, PI, UR
from robot.model.kinematics import EXACT_TOL
from robot.model.spatial import AXES

from .gamma import GRID, GammaRoots, grid_for, pick_smallest_rows, roots_on_grid
from .gamma_kernels import sweep_joint
from .gamma_table_kernels import table_cells

if TYPE_CHECKING:
    from robot.arm import Arm

__all__ = ["GammaTable", "gamma_table"]


@dataclass(frozen=True, eq=False)
class GammaTable:
    """The answers of a γ table, each ``(N, K)`` for N targets and K lock angles: ``feasible``, the
    chosen root's ``gamma`` [rad] (NaN where infeasible), ``branch`` (index into
    :data:`robot.BRANCHES`, −1 where infeasible or the arm has no branch labels), the locked arm's
    ``manipulability`` (NaN where infeasible), ``q (N, K, 6)`` [rad] and ``continuum`` (the root
    stands for an interval of γ that all work). ``thetas (K,)`` [rad], ``joint`` numbered 1–6."""

    feasible: np.ndarray
    gamma: np.ndarray
    branch: np.ndarray
    manipulability: np.ndarray
    q: np.ndarray
    continuum: np.ndarray
    joint: int
    thetas: np.ndarray
    axis: str
    gamma_range: tuple[float, float]


def gamma_table(arm: "Arm", T: Any, joint: int, thetas: Any, *, axis: str = "x",
                gamma_range: tuple[float, float] = (-PI, PI), grid: int = GRID, tol: float = 1e-12) -> GammaTable:
    """The γ table of ``arm`` for targets ``T (N, 4, 4)`` (or one ``(4, 4)``), ``joint`` (1–6) locked
    at each of ``thetas (K,)`` [rad] (inside the joint's limits); see the module doc."""
    Ts, ths, j, lo, hi = _inputs(arm, T, joint, thetas, axis, gamma_range)
    N, K = len(Ts), len(ths)
    out = {"feasible": np.zeros((N, K), bool), "gamma": np.full((N, K), np.nan), "branch": np.full((N, K), -1),
           "manipulability": np.full((N, K), np.nan), "q": np.full((N, K, 6), np.nan), "continuum": np.zeros((N, K), bool)}
    for n in range(N):
        if arm.closed_form:
            _closed_form_target(arm, Ts[n], j, ths, axis, (lo, hi), grid, tol, out, n)
        else:
            from .locked import LockedArm  # no closed form: the virtual-joint chain, cell by cell

            for k, th in enumerate(ths):
                _put(out, n, k, LockedArm(arm, j, float(th)).solve_gamma(Ts[n], axis, gamma_range=(lo, hi)))
    return GammaTable(out["feasible"], out["gamma"], out["branch"], out["manipulability"], out["q"], out["continuum"],
                      j, ths, axis, (lo, hi))


def _inputs(arm: "Arm", T: Any, joint: int, thetas: Any, axis: str,
            gamma_range: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, int, float, float]:
    from .locked import _gamma_range  # the same range rule as solve_gamma

    Ts = np.asarray(T, dtype=np.float64)
    if Ts.shape == (4, 4):
        Ts = Ts[None]
    if Ts.ndim != 3 or Ts.shape[1:] != (4, 4) or not np.all(np.isfinite(Ts)):
        raise InputError(f"T: expected finite poses of shape (N, 4, 4), got shape {Ts.shape}")
    j = check_joint_number(joint)
    ths = np.atleast_1d(np.asarray(thetas, dtype=np.float64))
    if ths.ndim != 1 or not np.all(np.isfinite(ths)):
        raise InputError(f"thetas: expected finite lock angles (K,) in rad, got shape {ths.shape}")
    lo_j, hi_j = float(arm.q_min[j - 1]), float(arm.q_max[j - 1])
    if len(ths) and not (ths.min() >= lo_j - 1e-12 and ths.max() <= hi_j + 1e-12):
        raise InputError(f"thetas: {ths.min():.6g}..{ths.max():.6g} rad leaves joint {j}'s limits [{lo_j:.6g}, {hi_j:.6g}] rad")
    if axis not in AXES:
        raise InputError(f"axis: expected one of 'x', 'y', 'z' (the tool's free axis), got {echo(axis)}")
    lo, hi = _gamma_range(gamma_range)
    return Ts, ths, j, lo, hi


def _closed_form_target(arm: "Arm", T: np.ndarray, joint: int, ths: np.ndarray, axis: str,
                        gamma_range: tuple[float, float], grid: int, tol: float, out: dict[str, np.ndarray], n: int) -> None:
    """Row ``n`` of the table: one sweep of T, every θ from it."""
    Kc, ax, j = arm.kernel_constants, AXES[axis], joint - 1
    A = np.ascontiguousarray(arm.kernel_base_inv @ T)
    g, periodic = grid_for(gamma_range, grid)
    qj, ok = sweep_joint(Kc, A, ax, g, j)
    m = arm.model.dh
    th_dh = m.direction[j] * ths + m.offset[j]
    paired = arm.family is not None and arm.family[KIND] != UR and j <= 2
    nt, _, flat, tq, tb, tg, manip = table_cells(Kc, A, np.ascontiguousarray(T), ax, j, th_dh, ths, g, qj, ok, periodic,
                                                 paired, tol, EXACT_TOL, m.offset, m.direction, arm.q_min, arm.q_max)
    has = np.flatnonzero(nt > 0)
    c = pick_smallest_rows(tg[has], tb[has], manip[has])
    out["feasible"][n, has] = True
    out["gamma"][n, has], out["branch"][n, has] = tg[has, c], tb[has, c]
    out["manipulability"][n, has], out["q"][n, has] = manip[has, c], tq[has, c]
    for k in np.flatnonzero(flat):  # a continuum (or too many brackets): as solve_gamma answers it
        _put(out, n, int(k), roots_on_grid(arm, joint, float(ths[k]), T, axis, g, qj, ok, periodic, gamma_range, tol))


def _put(out: dict[str, np.ndarray], n: int, k: int, roots: GammaRoots) -> None:
    """Cell (n, k) from ``solve_gamma``'s roots, by the same choice (:meth:`GammaRoots.smallest`)."""
    r = roots.smallest()
    if r is None:
        return
    out["feasible"][n, k] = True
    out["gamma"][n, k] = r.gamma
    out["branch"][n, k] = -1 if r.branch is None else BRANCHES.index(r.branch)
    out["manipulability"][n, k] = r.manipulability
    out["q"][n, k] = r.q
    out["continuum"][n, k] = r.interval is not None

