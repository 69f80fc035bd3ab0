"""The clearance surrogate's pairs that can matter over one grasp envelope (a proof, not a guess).

The surrogate (:class:`planner.stages.grasp_nlp.ClearanceSurrogate`) is a soft minimum over every
(gripper point, target piece) pair of the point's largest plane distance to the piece; its cost in
the NLP grows with the number of pairs. A pair whose distance stays far above where the clearance
matters at every pose of the envelope weighs nothing in that soft minimum, so it can be left out:

* :func:`pair_bounds` bounds each pair's distance over the whole envelope (every γ in the range,
  every slide, every tilt) — exactly in γ and the slide, the tilt by the largest motion it gives a
  point (‖R_u(t1) R_v(t2) − I‖ ≤ |t1| + |t2| ≤ √2·tilt, times the point's distance to the tool origin);
* :func:`relevant_pairs` keeps a pair when its lower bound is within :func:`soft_margin` of the level
  where the clearance counts (``min_clearance``, or the clearance cap when the weight rewards
  clearance): a pair left out lies at least that margin above the soft minimum wherever the
  clearance is at or below that level, so its soft-min weight e^(−β·margin) changes the surrogate by
  less than :data:`NEGLIGIBLE` [m] there (and above it the constraint is slack).

The answer of the NLP with the kept pairs is the one with all of them to the solver's precision;
the verdict on every candidate stays FCL's (:mod:`planner.stages.grasp`)."""

from __future__ import annotations

import math

import numpy as np

from planner.problem.envelope import Envelope
from robot.model.spatial import AXES

from .grasp_nlp import ClearanceSurrogate

#: What leaving out the far pairs may change the surrogate by [m] where it counts.
NEGLIGIBLE = 1e-15


def soft_margin(sur: ClearanceSurrogate) -> float:
    """[m] above which a pair's soft-min weight summed over every pair stays below
    :data:`NEGLIGIBLE`·β: ln(pairs / (β·NEGLIGIBLE)) / β (0.12 m for 770 pairs at β = 300)."""
    pairs = len(np.unique(sur.piece)) * len(sur.points)
    return math.log(max(pairs, 1) / (sur.beta * NEGLIGIBLE)) / sur.beta


def _cos_range(phi: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of cos(γ − φ) over γ in [lo, hi], elementwise (exact: the ends, and ±1 where
    φ or φ + π lies in the range)."""
    ends = np.stack([np.cos(lo - phi), np.cos(hi - phi)])
    inside = lambda a: np.mod(a - lo, 2 * math.pi) <= hi - lo
    return np.where(inside(phi + math.pi), -1.0, ends.min(axis=0)), np.where(inside(phi), 1.0, ends.max(axis=0))


def pair_bounds(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) bounds ``(pieces, n)`` [m] of each (piece, point) pair's distance (the largest
    of the piece's plane distances) over every tool pose T(γ, s, t) of ``env`` around ``T0 (4, 4)``.

    A plane (n, b) and a point p of the tool frame: n·(T(γ, s, t) p) − b = c0 + s·m_k + m·R_t R_k(γ) p
    with m = R0ᵀ n, c0 = n·o0 − b; m·R_k(γ) p = m_k p_k + A cos(γ − φ) with A, φ from the two other
    axes, and |m·(R_t − I) v| ≤ √2·tilt·|p|. The piece's distance, the largest over its planes, is at
    least the largest of their lower bounds and at most the largest of their upper bounds."""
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
    lo = base + slide.min(axis=0)[:, None] + A * cmin - tilt
    hi = base + slide.max(axis=0)[:, None] + A * cmax + tilt
    pieces = np.unique(sur.piece)
    return (np.stack([lo[sur.piece == pc].max(axis=0) for pc in pieces]),
            np.stack([hi[sur.piece == pc].max(axis=0) for pc in pieces]))


def relevant_pairs(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope, level: float) -> np.ndarray:
    """The pairs ``(pieces, n)`` bool that can come within :func:`soft_margin` of ``level`` [m] (the
    clearance that counts: min_clearance, or the cap when clearance is rewarded) somewhere in the
    envelope; at least the pair with the lowest bound."""
    lo, _ = pair_bounds(sur, T0, env)
    keep = lo <= level + soft_margin(sur)
    keep.flat[int(np.argmin(lo))] = True
    return keep


def pruned(sur: ClearanceSurrogate, T0: np.ndarray, env: Envelope, level: float) -> ClearanceSurrogate:
    """``sur`` counting only its :func:`relevant_pairs` over ``env`` (``sur`` itself when every pair
    is relevant)."""
    keep = relevant_pairs(sur, T0, env, level)
    if sur.pairs is not None:
        keep &= sur.pairs
    if keep.all():
        return sur
    return ClearanceSurrogate(sur.points, sur.planes, sur.piece, sur.beta, keep)
