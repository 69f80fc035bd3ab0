"""Checks of the plot functions' arguments: each raises :class:`robot.errors.InputError` naming the
argument, before anything is drawn. The planner's own types are imported here lazily (whoever
passes one has imported them already)."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.errors import InputError

from ._common import MINUS

if TYPE_CHECKING:
    from robot import Arm, Branch
    from robot.fault.sweep import GammaSweep
    from robot.model.workspace import Workspace

#: A γ window: "full", "zoom", a half-width [rad], (lo, hi) [rad], or None (the figure's default).
Window = str | float | tuple[float, float] | None


def finite(v: Any, name: str) -> float:
    """``v`` as a float, if it is a finite real number (not a bool)."""
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(float(v)):
        raise InputError(f"{name}: expected a finite number, got {v!r}")
    return float(v)


def check_sweep(sweep: Any) -> GammaSweep:
    from robot.fault.sweep import GammaSweep

    if not isinstance(sweep, GammaSweep):
        raise InputError(f"sweep: expected a planner.sweep.GammaSweep (from sweep_gamma), got {type(sweep).__name__}")
    return sweep


def parse_branch(b: Any, name: str) -> Branch:
    """A :class:`robot.Branch` from a Branch, a sign triple or a text like ``"S-E+W-"``."""
    from robot import BRANCHES, Branch

    if isinstance(b, str):
        s = b.strip().upper().replace(MINUS, "-").replace(" ", "")
        if len(s) == 6 and s[0::2] == "SEW" and all(ch in "+-" for ch in s[1::2]):
            return Branch(*(1 if ch == "+" else -1 for ch in s[1::2]))
        raise InputError(f"{name}: expected a branch like 'S-E+W-', got {b!r}")
    try:
        br = Branch(*(int(v) for v in b))
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a Branch or a string like 'S-E+W-', got {b!r}") from None
    if br not in BRANCHES:
        raise InputError(f"{name}: every sign must be +1 or -1, got {tuple(b)!r}")
    return br


def window(sweep: GammaSweep, win: Window) -> tuple[float, float]:
    """The γ interval (lo, hi) [rad] a window names, inside [−π, π]."""
    bad = f"window: expected 'full', 'zoom', a half-width or (lo, hi) in rad, got {win!r}"
    if isinstance(win, str):
        if win == "full":
            return -math.pi, math.pi
        if win == "zoom":
            return -sweep.gamma_max, sweep.gamma_max
        raise InputError(bad)
    if isinstance(win, numbers.Real) and not isinstance(win, bool):
        w = float(win)
        if not (w > 0 and math.isfinite(w)):
            raise InputError(f"window: a half-width must be positive and finite [rad], got {win!r}")
        return -min(w, math.pi), min(w, math.pi)
    try:
        lo, hi = (float(v) for v in np.asarray(win, dtype=object).ravel())  # exactly two numbers, else it raises
    except (TypeError, ValueError):
        raise InputError(bad) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"window: expected (lo, hi) [rad] with lo < hi, got {win!r}")
    return max(lo, -math.pi), min(hi, math.pi)


def check_gamma(v: Any, name: str) -> float | None:
    """An optional γ [rad] within one turn."""
    if v is None:
        return None
    g = finite(v, name)
    if abs(g) > math.pi + 1e-9:
        raise InputError(f"{name}: expected γ in [−π, π] rad, got {g!r}")
    return g


def check_traj(traj: Any) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """``t (K,)`` and ``q, qd, qdd, qddd (K, 6)`` of a JointTrajectory, as float arrays, checked."""
    from planner.core.trajectory import JointTrajectory

    if not isinstance(traj, JointTrajectory):
        raise InputError(f"traj: expected a planner.trajectory.JointTrajectory, got {type(traj).__name__}")
    names = ("q", "qd", "qdd", "qddd")
    try:
        t = np.asarray(traj.t, dtype=np.float64)
        arrs = tuple(np.asarray(getattr(traj, n), dtype=np.float64) for n in names)
    except (TypeError, ValueError):
        raise InputError("traj: its samples are not numeric arrays") from None
    if t.ndim != 1 or t.size < 2:
        raise InputError(f"traj: t must have shape (K,) with K ≥ 2 samples, got {t.shape}")
    for n, x in zip(names, arrs, strict=True):
        if x.shape != (t.size, 6):
            raise InputError(f"traj: {n} must have shape ({t.size}, 6) to match t, got {x.shape}")
    if not (np.all(np.isfinite(t)) and all(np.all(np.isfinite(x)) for x in arrs)):
        raise InputError("traj: the samples contain NaN or inf")
    if np.any(np.diff(t) <= 0):
        raise InputError("traj: t must increase strictly")
    return t, arrs


def check_arm(arm: Any) -> Arm:
    from robot import Arm

    if not isinstance(arm, Arm):
        raise InputError(f"arm: expected a robot.Arm, got {type(arm).__name__}")
    return arm


def check_events(events: Any, t: np.ndarray) -> list[tuple[str, float]]:
    """``events`` {label: time [s]} as (label, time) pairs sorted by time, each within ``t``'s span."""
    if events is None:
        return []
    if not isinstance(events, Mapping):
        raise InputError(f"events: expected a dict {{label: time [s]}}, got {type(events).__name__}")
    out = []
    for k, v in events.items():
        if not isinstance(k, str):
            raise InputError(f"events: labels must be texts, got {k!r}")
        te = finite(v, f"events[{k!r}]")
        if not t[0] - 1e-9 <= te <= t[-1] + 1e-9:
            raise InputError(f"events: {k!r} at {te} s is outside the trajectory's time span "
                             f"[{t[0]:.3f}, {t[-1]:.3f}] s")
        out.append((k, te))
    return sorted(out, key=lambda e: e[1])


def check_locked_joint(v: Any) -> int | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or not 1 <= int(v) <= 6:
        raise InputError(f"locked_joint: expected a joint number 1..6, got {v!r}")
    return int(v)


def check_poses(T: Any, name: str) -> np.ndarray:
    """Poses ``(M, 4, 4)`` [m], finite."""
    try:
        A = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected poses (M, 4, 4) [m], got {type(T).__name__}") from None
    if A.ndim != 3 or A.shape[1:] != (4, 4) or len(A) < 1:
        raise InputError(f"{name}: expected poses of shape (M, 4, 4) [m], got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise InputError(f"{name}: the poses contain NaN or inf")
    return A


def check_line(line: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(p_start, p_goal)``: two finite points (3,) [m]."""
    bad = f"line: expected (p_start, p_goal), two points (3,) [m], got {type(line).__name__}"
    try:
        a, c = (np.asarray(v, dtype=np.float64) for v in line)
    except (TypeError, ValueError):
        raise InputError(bad) from None
    if a.shape != (3,) or c.shape != (3,):
        raise InputError(f"line: expected (p_start, p_goal), two points (3,) [m], got shapes {a.shape}, {c.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(c))):
        raise InputError("line: the points contain NaN or inf")
    return a, c


def check_workspace(ws: Any, name: str) -> tuple[Workspace, np.ndarray]:
    """The Workspace and its points ``(n, 3)`` [m], finite, n ≥ 1."""
    from robot.model.workspace import Workspace

    if not isinstance(ws, Workspace):
        raise InputError(f"{name}: expected a robot.workspace.Workspace (from sample_workspace), got {type(ws).__name__}")
    try:
        P = np.asarray(ws.points, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: points are not numeric") from None
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 1:
        raise InputError(f"{name}: points must have shape (n, 3) [m] with n ≥ 1, got {P.shape}")
    if not np.all(np.isfinite(P)):
        raise InputError(f"{name}: points contain NaN or inf")
    if not (isinstance(ws.voxel, numbers.Real) and ws.voxel > 0):
        raise InputError(f"{name}: voxel must be a positive edge length [m], got {ws.voxel!r}")
    return ws, P


def check_count(v: Any, name: str) -> int:
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or int(v) < 1:
        raise InputError(f"{name}: expected a positive whole number, got {v!r}")
    return int(v)

