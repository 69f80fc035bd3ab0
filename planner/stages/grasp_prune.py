"""The clearance surrogate's terms that can matter over one grasp envelope (a proof, not a guess).

The surrogate (:class:`planner.stages.grasp_nlp.ClearanceSurrogate`) is a soft minimum over every
(gripper point, target piece) pair of a soft maximum over the piece's plane distances; its cost in
the NLP grows with the number of (plane, point) terms. Two kinds of term weigh nothing at any pose
of the envelope, so they are left out:

* a pair whose distance stays far above the level where the clearance counts (``min_clearance``,
  or the clearance cap when the weights reward clearance): its soft-min weight is below
  e^(−β·margin) wherever the clearance is at or below that level (above it the constraint is slack);
* within a pair kept, a plane whose distance stays far below another plane's of the same piece:
  its soft-max weight is below e^(−β·margin) everywhere.

:func:`plane_bounds` bounds each (plane, point) distance over the whole envelope (every γ in the
range, every slide, every tilt): exactly in γ and the slide, the tilt by the largest motion it gives a
point (‖R_u(t1) R_v(t2) − I‖ ≤ |t1| + |t2| ≤ √2·tilt, times the point's distance to the tool origin).
With the :func:`soft_margin` each kind of left-out term moves the surrogate by less than
:data:`NEGLIGIBLE` [m] where it counts: the NLP's answer is the one with every term to the solver's
precision, and the verdict on every candidate stays FCL's (:mod:`planner.stages.grasp`)."""

from __future__ import annotations

import math

import numpy as np

from planner.problem.envelope import Envelope
from robot.model.spatial import AXES

from .grasp_nlp import ClearanceSurrogate

#: What leaving out the far pairs may change the surrogate by [m] where it counts.
NEGLIGIBLE = 1e-15


def soft_margin(sur: ClearanceSurrogate) -> float:
    """[m] beyond which the terms left out, summed over all m·n of them, weigh less than
    NEGLIGIBLE·β: ln(m·n / (β·NEGLIGIBLE)) / β (0.124 m for 42 planes and 110 points at β = 300)."""
    return math.log(max(sur.planes.shape[0] * len(sur.points), 1) / (sur.beta * NEGLIGIBLE)) / sur.beta


def _cos_range(phi: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of cos(γ − φ) over γ in [lo, hi], elementwise (exact: the ends, and ±1 where
    φ or φ + π lies in the range)."""
    ends = np.stack([np.cos(lo - phi), np.cos(hi - phi)])
    inside = lambda a: np.mod(a - lo, 2 * math.pi) <= hi - lo
    return np.where(inside(phi + math.pi), -1.0, ends.min(axis=0)), np.where(inside(phi), 1.0, ends.max(axis=0))


def plane_bounds(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) bounds ``(m, n)`` [m] of each plane's distance n·x − b to each gripper point x
    over every tool pose T(γ, s, t) of ``env`` around ``T0 (4, 4)``.

    A plane (n, b) and a point p of the tool frame: n·(T(γ, s, t) p) − b = c0 + s·m_k + m·R_t R_k(γ) p
    with m = R0ᵀ n, c0 = n·o0 − b; m·R_k(γ) p = m_k p_k + A cos(γ − φ) with A, φ from the two other
    axes, and |m·(R_t − I) v| ≤ √2·tilt·|p|."""
    k = AXES[env.axis]
    u, v = (k + 1) % 3, (k + 2) % 3
    P = np.asarray(sur.points, dtype=float)
    M = sur.planes[:, :3] @ T0[:3, :3]  # the planes' normals in T0's frame
    c0 = sur.planes[:, :3] @ T0[:3, 3] - sur.planes[:, 3]
    a = M[:, None, u] * P[None, :, u] + M[:, None, v] * P[None, :, v]
    b = M[:, None, v] * P[None, :, u] - M[:, None, u] * P[None, :, v]
    cmin, cmax = _cos_range(np.arctan2(b, a), *env.gamma_range)
    A = np.hypot(a, b)
    s_lo, s_hi = env.slide_range
    slide = np.stack([s_lo * M[:, k], s_hi * M[:, k]])
    tilt = math.sqrt(2.0) * env.tilt * np.linalg.norm(P, axis=1)[None, :]
    base = c0[:, None] + M[:, None, k] * P[None, :, k]
    return (base + slide.min(axis=0)[:, None] + A * cmin - tilt,
            base + slide.max(axis=0)[:, None] + A * cmax + tilt)


def pair_bounds(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) bounds ``(pieces, n)`` [m] of each (piece, point) pair's distance, the largest
    of the piece's plane distances, over the envelope: at least the largest of the planes' lower
    bounds, at most the largest of their upper bounds (pieces in the order of ``np.unique(piece)``)."""
    lo, hi = plane_bounds(sur, T0, env)
    pieces = np.unique(sur.piece)
    return (np.stack([lo[sur.piece == pc].max(axis=0) for pc in pieces]),
            np.stack([hi[sur.piece == pc].max(axis=0) for pc in pieces]))


def relevant_terms(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope, level: float) -> np.ndarray:
    """The (plane, point) terms ``(m, n)`` bool that can matter somewhere in the envelope: of the
    pairs whose lower bound is within :func:`soft_margin` of ``level`` [m] (at least the pair with the
    lowest), the planes whose upper bound is within the margin of the pair's lower bound (at least
    the plane giving that bound)."""
    lo, hi = plane_bounds(sur, T0, env)
    margin = soft_margin(sur)
    pieces = np.unique(sur.piece)
    pair_lo = np.stack([lo[sur.piece == pc].max(axis=0) for pc in pieces])  # pieces × n
    near = pair_lo <= level + margin
    near.flat[int(np.argmin(pair_lo))] = True
    at = np.searchsorted(pieces, sur.piece)  # each plane's row in pair_lo
    return near[at] & (hi > pair_lo[at] - margin)


def pruned(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope, level: float) -> ClearanceSurrogate:
    """``sur`` counting only its :func:`relevant_terms` over ``env`` (``sur`` itself when every term
    is relevant)."""
    keep = relevant_terms(sur, T0, env, level)
    if sur.mask is not None:
        keep &= sur.mask
    if keep.all():
        return sur
    return ClearanceSurrogate(sur.points, sur.planes, sur.piece, sur.beta, keep)
