"""The geometric joint path: a chord-length cubic spline of the free joints, its derivatives and the
exact sups of their magnitudes (overall and on windows of the parameter)."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

#: Consecutive waypoints closer than this (joint-space distance, rad) are one waypoint.
SAME_WAYPOINT = 1e-12
#: Waypoints kept at least this far apart [rad] (the first and the last always kept): the spline's
#: second and third derivatives grow as the waypoints' round-off over the spacing squared and
#: cubed, so on a very short path (a goal 1e-7 rad away) waypoints 1e-9 rad apart would make a
#: straight path look violently curved. A normal path (waypoints ~1e-2 rad apart) keeps them all.
MIN_SPACING = 1e-6


def _kept(Wf: np.ndarray) -> np.ndarray:
    """Which waypoints ``(N, nf)`` the spline goes through: repeats merged, the rest thinned to
    :data:`MIN_SPACING` along the way, the first and the last kept."""
    if len(Wf) < 2 or bool(np.all(np.linalg.norm(np.diff(Wf, axis=0), axis=1) >= MIN_SPACING)):
        return np.ones(len(Wf), bool)  # the usual path: every waypoint
    keep = np.zeros(len(Wf), bool)
    keep[0] = True
    last = Wf[0]
    for i in range(1, len(Wf)):
        if np.linalg.norm(Wf[i] - last) >= MIN_SPACING:
            keep[i], last = True, Wf[i]
    if len(Wf) > 1 and np.linalg.norm(Wf[-1] - Wf[0]) > SAME_WAYPOINT:
        if not keep[-1]:  # the end replaces the last kept one, unless that is the start
            k = int(np.flatnonzero(keep)[-1])
            keep[k] = k == 0
            keep[-1] = True
    return keep


class JointPath:
    """The geometric path: a not-a-knot cubic spline of the free joints in the chord-length
    parameter ``s ∈ [0, length]`` [rad], the locked joint held. ``path(s, order)`` gives the full
    ``(..., 6)`` joint vector (order 0) or its s-derivative (orders 1..3; the locked column 0).

    ``waypoints (N, 6)`` [rad]; ``locked_joint`` 1..6 or None (its column must be constant: the
    caller checks). Attributes: ``free`` (0-based indices of the free joints), ``first``/``last``
    (the first and last waypoint, bit for bit), ``waypoints`` (with repeats merged), ``knots``
    (cumulative chord length [rad]), ``length`` [rad], ``locked_angle`` [rad] or None."""

    def __init__(self, waypoints: np.ndarray, locked_joint: int | None = None) -> None:
        W = np.asarray(waypoints, dtype=np.float64)
        self.locked_joint = locked_joint
        self.free = tuple(i for i in range(6) if locked_joint is None or i != locked_joint - 1)
        self.locked_angle = None if locked_joint is None else float(W[0, locked_joint - 1])
        Wf = W[:, list(self.free)]
        keep = _kept(Wf)
        self.first = W[0].copy()
        self.last = W[-1].copy()
        self.waypoints = W[keep]
        self.knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(Wf[keep], axis=0), axis=1))])
        self.length = float(self.knots[-1])
        self._spline: CubicSpline | None = None
        self._c = np.zeros((4, 0, len(self.free)))
        if len(self.knots) >= 2:
            self._spline = CubicSpline(self.knots, Wf[keep], bc_type="not-a-knot")
            self._c = np.ascontiguousarray(self._spline.c)      # (4, pieces, nf), highest power first

    @property
    def dof(self) -> int:
        """Number of free joints."""
        return len(self.free)

    def free_derivatives(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(p, p', p'', p''')`` of the free joints at ``s (K,)`` [rad], each ``(K, nf)``
        (right-continuous at the knots)."""
        s = np.asarray(s, dtype=np.float64)
        i = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.knots) - 2)
        d = (s - self.knots[i])[:, None]
        c3, c2, c1, c0 = self._c[0, i], self._c[1, i], self._c[2, i], self._c[3, i]
        p = ((c3 * d + c2) * d + c1) * d + c0
        p1 = (3.0 * c3 * d + 2.0 * c2) * d + c1
        p2 = 6.0 * c3 * d + 2.0 * c2
        p3 = 6.0 * c3
        return p, p1, p2, p3

    def __call__(self, s: Any, order: int = 0) -> np.ndarray:
        """The full joint vector (order 0) or its s-derivative (order 1..3) at ``s (...)``: ``(..., 6)``."""
        s_arr = np.asarray(s, dtype=np.float64)
        flat = s_arr.reshape(-1)
        out = np.zeros((flat.size, 6))
        if order == 0:
            out[:] = self.first
        if self._spline is not None:
            out[:, list(self.free)] = self.free_derivatives(flat)[order]
        return out.reshape(s_arr.shape + (6,))

    def scipy_eval(self, s: np.ndarray) -> np.ndarray:
        """The free joints at ``s (K,)`` by scipy's own spline evaluation, ``(K, nf)``: an
        independent re-evaluation for the path-deviation figure."""
        if self._spline is None:
            return np.broadcast_to(self.first[list(self.free)], (len(s), self.dof)).copy()
        return np.asarray(self._spline(s))

    def sup_abs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact ``max_s |p'|, |p''|, |p'''|`` per free joint over the whole spline, each ``(nf,)``."""
        c3, c2, c1 = self._c[0], self._c[1], self._c[2]
        h = np.diff(self.knots)[:, None]

        def d1(x: np.ndarray) -> np.ndarray:
            out: np.ndarray = (3 * c3 * x + 2 * c2) * x + c1
            return out

        cand = [np.abs(c1), np.abs(d1(h))]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(c3 != 0, -c2 / (3 * c3), 0.0)      # vertex of the quadratic p'
        inside = (x > 0) & (x < h)
        cand.append(np.where(inside, np.abs(d1(np.clip(x, 0, h))), 0.0))
        Q1 = np.max(np.maximum.reduce(cand), axis=0)
        Q2 = np.max(np.maximum(np.abs(2 * c2), np.abs(6 * c3 * h + 2 * c2)), axis=0)
        Q3 = np.max(np.abs(6 * c3), axis=0)
        return Q1, Q2, Q3

    def sup_abs_on(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact ``max |p'|, |p''|, |p'''|`` per free joint on each window ``[lo_k, hi_k]`` [rad],
        ``(M, nf)`` each."""
        lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
        x = self.knots
        last = len(x) - 2
        k0 = np.clip(np.searchsorted(x, lo, side="right") - 1, 0, last)
        k1 = np.clip(np.searchsorted(x, hi, side="left") - 1, k0, last)
        nf = self._c.shape[2]
        Q1, Q2, Q3 = (np.zeros((len(lo), nf)) for _ in range(3))
        for m in range(int(np.max(k1 - k0)) + 1 if len(lo) else 0):
            k = np.minimum(k0 + m, k1)
            a = (np.maximum(lo, x[k]) - x[k])[:, None]
            b = np.maximum(a, (np.minimum(hi, x[k + 1]) - x[k])[:, None])
            c3, c2, c1 = self._c[0, k], self._c[1, k], self._c[2, k]
            with np.errstate(divide="ignore", invalid="ignore"):
                y = np.clip(np.where(c3 != 0, -c2 / (3 * c3), a), a, b)      # vertex of the quadratic p'
            for z in (a, b, y):
                Q1 = np.maximum(Q1, np.abs((3 * c3 * z + 2 * c2) * z + c1))
            Q2 = np.maximum(Q2, np.maximum(np.abs(6 * c3 * a + 2 * c2), np.abs(6 * c3 * b + 2 * c2)))
            Q3 = np.maximum(Q3, np.abs(6 * c3))
        return Q1, Q2, Q3

    def third_range_on(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed ``min p'''`` and ``max p'''`` per free joint on each window ``[lo_k, hi_k]``
        [rad] (``p'''`` is constant on each piece and jumps at the knots), ``(M, nf)`` each."""
        lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
        x, last = self.knots, len(self.knots) - 2
        k0 = np.clip(np.searchsorted(x, lo, side="right") - 1, 0, last)
        k1 = np.clip(np.searchsorted(x, hi, side="left") - 1, k0, last)
        p3 = 6.0 * self._c[0]                                  # (pieces, nf)
        low, high = p3[k0].copy(), p3[k0].copy()
        for m in range(1, int(np.max(k1 - k0)) + 1 if len(lo) else 0):
            v = p3[np.minimum(k0 + m, k1)]
            low, high = np.minimum(low, v), np.maximum(high, v)
        return low, high
