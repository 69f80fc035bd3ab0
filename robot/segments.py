"""Closest points of two segments (a point is a segment of zero length), in closed form.

Spheres and capsules are points and segments grown by a radius, so their signed distance is the
segments' distance less the radii: exact, and never handed to FCL (whose EPA hangs on nearly
concentric spheres, and on a sphere centred on a capsule's axis).
"""

from __future__ import annotations

import numpy as np

__all__ = ["closest_points"]


def _clamp(x: float) -> float:
    return 0.0 if x < 0.0 else 1.0 if x > 1.0 else x


def closest_points(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The distance [m] between segments ``p0–p1`` and ``q0–q1`` (each (3,)) and a closest point
    on each: the minimum of |p(s) − q(t)| over s, t ∈ [0, 1] (Ericson, *Real-Time Collision
    Detection*, 5.1.9, with the degenerate cases handled)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    tiny = 1e-300
    if a <= tiny and e <= tiny:
        s = t = 0.0
    elif a <= tiny:
        s, t = 0.0, _clamp(f / e)
    else:
        c = float(d1 @ r)
        if e <= tiny:
            s, t = _clamp(-c / a), 0.0
        else:
            b = float(d1 @ d2)
            denom = a * e - b * b
            s = _clamp((b * f - c * e) / denom) if denom > 1e-15 * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                s, t = _clamp(-c / a), 0.0
            elif t > 1.0:
                s, t = _clamp((b - c) / a), 1.0
    cp, cq = p0 + s * d1, q0 + t * d2
    return float(np.linalg.norm(cp - cq)), cp, cq
