"""The TOPP-RA adapter: the time-optimal profile of ``s`` under the velocity and acceleration limits
(``toppra``: ``JointVelocityConstraint``, ``JointAccelerationConstraint``, ``TOPPRA``,
``ParametrizeConstAccel``), as a :class:`ReferenceProfile` with piecewise-constant ``s̈``.

This module imports ``toppra`` (which imports ``matplotlib.pyplot``) at module level; the driver
imports it only when a call gets as far as timing. It keeps no state between calls: a
:class:`ToppraRunner` lives for one call and builds its constraints there."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import toppra
import toppra.algorithm as talgo
import toppra.constraint as tcon
from toppra.interpolator import AbstractGeometricPath

from .core import SchemeFailure, Setup
from .options import TimingStatus
from .path import JointPath
from .profiles import ReferenceProfile
from .torque import toppra_torque_constraint

#: A path shorter than this [rad] is handed to TOPP-RA in a rescaled parameter σ = s / c: its
#: tolerances are absolute, so on a path 1e-9 rad long they swallow the whole motion, and no single
#: scale suits every short path; c = √L, L^¼, L^¾, 1, L are tried in turn (each run takes ~1 ms).
SHORT_PATH = 1e-3


class ToppraPath(AbstractGeometricPath):
    """The free joints of a :class:`JointPath` on ``[s_start, length]`` [rad], as toppra wants a path,
    in the parameter σ = s / ``scale`` (derivatives scaled by ``scale``^order)."""

    def __init__(self, path: JointPath, s_start: float, scale: float = 1.0) -> None:
        self._path, self.scale = path, float(scale)
        self._interval = np.array([float(s_start), path.length]) / self.scale

    def __call__(self, path_positions: Any, order: int = 0) -> np.ndarray:
        """The free joints (order 0) or their σ-derivative at ``path_positions`` (scalar or ``(K,)``)."""
        x = np.asarray(path_positions, dtype=np.float64)
        out = self._path.free_derivatives(np.atleast_1d(x).reshape(-1) * self.scale)[order] * self.scale**order
        return out[0] if x.ndim == 0 else out

    @property
    def dof(self) -> int:
        return self._path.dof

    @property
    def path_interval(self) -> np.ndarray:
        return self._interval

    @property
    def waypoints(self) -> tuple[np.ndarray, np.ndarray]:
        return self._path.knots / self.scale, self._path.waypoints[:, list(self._path.free)]


class ToppraRunner:
    """TOPP-RA for one call: counts its ``runs`` and builds each set of constraints once per call
    (they hold nothing but the limits)."""

    def __init__(self, st: Setup) -> None:
        self.st = st
        self.runs = 0
        self._constraints: dict[tuple[float, float], list[Any]] = {}

    def constraints(self, av: float, aa: float) -> list[Any]:
        """``[JointVelocityConstraint(av·v), JointAccelerationConstraint(aa·a)]``, and the torque
        constraint (limits times ``aa``) when the call has torque limits."""
        found = self._constraints.get((av, aa))
        if found is None:
            found = [tcon.JointVelocityConstraint(self.st.v * av), tcon.JointAccelerationConstraint(self.st.a * aa)]
            if self.st.torque is not None and self.st.torque_rows is not None:
                found.append(toppra_torque_constraint(self.st.torque, self.st.path, self.st.torque_rows, aa))
            self._constraints[(av, aa)] = found
        return found

    def __call__(self, s_start: float, av: float, aa: float) -> ReferenceProfile:
        """TOPP-RA from ``s_start`` [rad] (speed v0) to the path's end (rest) with limits ``av·v``,
        ``aa·a``. Raises :class:`SchemeFailure` when there is no profile, saying why."""
        st = self.st
        L = st.path.length
        if not s_start < L:
            raise SchemeFailure(TimingStatus.INFEASIBLE_START, f"the start speed {st.v0:g} rad/s needs a run-up of {s_start:.4g} rad "
                           f"but the path is {L:.4g} rad long")
        first: SchemeFailure | None = None
        for c in ((1.0,) if L >= SHORT_PATH else (L ** 0.5, L ** 0.25, L ** 0.75, 1.0, L)):
            try:
                return self._run(s_start, av, aa, c)
            except SchemeFailure as f:
                first = first or f
        assert first is not None
        raise first

    def _run(self, s_start: float, av: float, aa: float, c: float) -> ReferenceProfile:
        """One TOPP-RA run in the parameter σ = s / c."""
        st, L = self.st, self.st.path.length
        toppath = ToppraPath(st.path, s_start, c)
        sigma = np.linspace(s_start / c, L / c, st.n_grid + 1)
        sigma[0], sigma[-1] = toppath.path_interval          # exactly on the path interval (toppra demands it)
        grid = sigma * c
        grid[0], grid[-1] = s_start, L
        self.runs += 1
        try:
            algo = talgo.TOPPRA(self.constraints(av, aa), toppath, gridpoints=sigma,
                                solver_wrapper=st.opts.solver_wrapper, parametrizer="ParametrizeConstAccel")
            traj = algo.compute_trajectory(st.v0 / c, 0.0)
        except (ValueError, AssertionError, toppra.exceptions.ToppraError) as exc:   # pragma: no cover - defensive
            raise SchemeFailure(TimingStatus.TOPPRA_FAILED, f"TOPP-RA raised {type(exc).__name__}: {exc}") from None
        data = algo.problem_data
        if traj is None:
            raise SchemeFailure(TimingStatus.TOPPRA_FAILED, self._why_none(data, grid))
        return self._reference(np.asarray(data.sd_vec, dtype=np.float64) * c, grid)

    def _why_none(self, data: Any, grid: np.ndarray) -> str:
        """Why TOPP-RA returned no trajectory, from its controllable sets ``K``."""
        st = self.st
        code = getattr(data, "return_code", None)
        msg = f"TOPP-RA found no parameterization ({getattr(code, 'value', code)})"
        K = getattr(data, "K", None)
        if K is not None and np.all(np.isfinite(K[0])) and st.v0 > 0:
            msg += (f": the start speed {st.v0:g} rad/s exceeds the fastest from which the path can still "
                    f"be followed and stopped, {math.sqrt(max(K[0, 1], 0.0)):.6g} rad/s")
        elif K is not None and not np.all(np.isfinite(K)):
            bad = int(np.max(np.nonzero(~np.all(np.isfinite(K), axis=1))[0]))
            msg += f": no controllable speed at s = {grid[bad]:.6g} rad (stage {bad} of {st.n_grid})"
        return msg

    def _reference(self, sd: np.ndarray, grid: np.ndarray) -> ReferenceProfile:
        """TOPP-RA's speeds ``sd`` at ``grid`` as a reference with constant s̈ between gridpoints."""
        v0 = self.st.v0
        if not np.all(np.isfinite(sd)) or sd[-1] != 0.0:
            raise SchemeFailure(TimingStatus.TOPPRA_FAILED, "TOPP-RA returned a non-finite or non-resting velocity profile")
        if abs(sd[0] - v0) > 1e-9 * max(1.0, v0):
            raise SchemeFailure(TimingStatus.TOPPRA_FAILED, f"TOPP-RA could only start at {sd[0]:.9g} rad/s, not the requested start "
                           f"speed {v0:.9g} rad/s (it lowers an infeasible start speed silently)")
        ds = np.diff(grid)
        vs = sd[:-1] + sd[1:]
        if np.any(vs <= 0):
            k = int(np.argmax(vs <= 0))
            raise SchemeFailure(TimingStatus.TOPPRA_FAILED, f"TOPP-RA's profile stops inside the path (s = {grid[k]:.6g} rad)")
        dt = 2 * ds / vs
        u = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)
        t = np.concatenate([[0.0], np.cumsum(dt)])
        return ReferenceProfile(t=t, s=grid, v=sd, u=u)
