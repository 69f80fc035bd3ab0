"""Closest points of two segments (a point is a segment of zero length), in closed form.

Spheres and capsules are points and segments grown by a radius, so their signed distance is the
segments' distance less the radii: exact, and never handed to FCL (whose EPA hangs on nearly
concentric spheres, and on a sphere centred on a capsule's axis).

The squared distance |p(s) − q(t)|² is a convex quadratic on [0, 1]², so its minimum is at the
interior stationary point (when that lies inside) or on an edge, at that edge's clamped 1-D
minimiser (a point against a segment). All five candidates are measured and the least kept: every
candidate is a realised pair of points, so the answer never exceeds the true distance by more than
rounding. The stationary point is solved with cross products, which do not cancel as
``a·e − b²`` does for nearly parallel segments; within 1e-10 rad of parallel it is left out (an
edge candidate is then within 1e-10 × length of it). The classic clamping scheme (Ericson, 5.1.9),
which chooses s = 0 for nearly parallel segments, over-estimated their distance by up to ~1e-7 m.
"""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit

__all__ = ["closest_points", "segment_distances", "pair_distances"]

#: Below this angle [rad] the segments count as parallel (their interior stationary point is not used).
PARALLEL = 1e-10


@njit
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else 1.0 if x > 1.0 else x


@njit
def _closest_st(p0, p1, q0, q1):
    """(squared distance, s, t) of the closest points p0 + s (p1 − p0), q0 + t (q1 − q0)."""
    u0, u1, u2 = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
    v0, v1, v2 = q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]
    w0, w1, w2 = p0[0] - q0[0], p0[1] - q0[1], p0[2] - q0[2]
    a = u0 * u0 + u1 * u1 + u2 * u2
    e = v0 * v0 + v1 * v1 + v2 * v2
    b = u0 * v0 + u1 * v1 + u2 * v2
    c = u0 * w0 + u1 * w1 + u2 * w2
    f = v0 * w0 + v1 * w1 + v2 * w2
    best, bs, bt = np.inf, 0.0, 0.0
    # the candidates in this order, the first least one kept: the interior stationary point (by
    # cross products: n = u × v, s = −(w × v)·n/|n|², t = −(w × u)·n/|n|²), an end of p against
    # segment q, an end of q against segment p (scalars, no arrays: this runs for every pair bound)
    n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
    nn = n0 * n0 + n1 * n1 + n2 * n2
    if nn > PARALLEL * PARALLEL * a * e and nn > 0.0:
        s = -((w1 * v2 - w2 * v1) * n0 + (w2 * v0 - w0 * v2) * n1 + (w0 * v1 - w1 * v0) * n2) / nn
        t = -((w1 * u2 - w2 * u1) * n0 + (w2 * u0 - w0 * u2) * n1 + (w0 * u1 - w1 * u0) * n2) / nn
        if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
            sq = _sq(w0, w1, w2, u0, u1, u2, v0, v1, v2, s, t)
            if sq < best:
                best, bs, bt = sq, s, t
    for k in range(4):
        if k < 2:
            s = float(k)
            t = _clamp01((f + s * b) / e) if e > 0.0 else 0.0
        else:
            t = float(k - 2)
            s = _clamp01((t * b - c) / a) if a > 0.0 else 0.0
        sq = _sq(w0, w1, w2, u0, u1, u2, v0, v1, v2, s, t)
        if sq < best:
            best, bs, bt = sq, s, t
    return best, bs, bt


@njit
def _sq(w0, w1, w2, u0, u1, u2, v0, v1, v2, s, t):
    """|w + s u − t v|²."""
    d0, d1, d2 = w0 + s * u0 - t * v0, w1 + s * u1 - t * v1, w2 + s * u2 - t * v2
    return d0 * d0 + d1 * d1 + d2 * d2


@njit
def _distances(P0, P1, Q0, Q1):
    out = np.empty(P0.shape[0])
    for i in range(P0.shape[0]):
        out[i] = math.sqrt(_closest_st(P0[i], P1[i], Q0[i], Q1[i])[0])
    return out


@njit
def _pair_distances(ends, i, j):
    out = np.empty((ends.shape[0], i.shape[0]))
    for n in range(ends.shape[0]):
        for p in range(i.shape[0]):
            a, b = ends[n, i[p]], ends[n, j[p]]
            out[n, p] = math.sqrt(_closest_st(a[0], a[1], b[0], b[1])[0])
    return out


def closest_points(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The distance [m] between segments ``p0–p1`` and ``q0–q1`` (each (3,)) and a closest point
    on each: the minimum of |p(s) − q(t)| over s, t ∈ [0, 1]."""
    p0, p1, q0, q1 = (np.ascontiguousarray(x, dtype=np.float64) for x in (p0, p1, q0, q1))
    _, s, t = _closest_st(p0, p1, q0, q1)
    cp, cq = p0 + s * (p1 - p0), q0 + t * (q1 - q0)
    return float(np.linalg.norm(cp - cq)), cp, cq  # the points' own distance: (cq − cp)/d is a unit normal


def segment_distances(P0: np.ndarray, P1: np.ndarray, Q0: np.ndarray, Q1: np.ndarray) -> np.ndarray:
    """The distances [m] of segments ``P0[i]–P1[i]`` and ``Q0[i]–Q1[i]`` (each (M, 3)) -> ``(M,)``."""
    P0, P1, Q0, Q1 = (np.ascontiguousarray(np.reshape(x, (-1, 3)), dtype=np.float64) for x in (P0, P1, Q0, Q1))
    return _distances(P0, P1, Q0, Q1)


def pair_distances(ends: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """For samples of ``M`` segments ``ends (N, M, 2, 3)``, the distances of segments ``i[p]`` and
    ``j[p]`` (each (P,)) of each sample -> ``(N, P)``."""
    return _pair_distances(np.ascontiguousarray(ends, dtype=np.float64), np.ascontiguousarray(i, dtype=np.int64),
                           np.ascontiguousarray(j, dtype=np.int64))
