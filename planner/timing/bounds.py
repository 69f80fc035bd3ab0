"""A cheap, rigorous lower bound on the duration of any timing of the path, from the waypoints and
the limits alone (no TOPP-RA, no Ruckig): it decides before any solver runs whether the motion can
fit in the sample cap.

Per free joint ``i`` with limits ``v, a, j``, every trajectory that follows the path visits the
waypoints' values ``w_i^0, w_i^1, …`` in order, so (with ``T`` the duration):

* its total variation is at least ``TV_i = Σ_k |w_i^{k+1} − w_i^k|``, and ``|q̇_i| ≤ v``:
  ``T ≥ TV_i / v``;
* from rest (``start_speed = 0``) it also ends at rest, so between the instants where it takes its
  smallest and its largest value (its largest single excursion, at least the waypoints' range
  ``R_i``) its velocity is zero at both ends. A segment of length τ with ``q̇ = 0`` at both ends
  and ``|q̈| ≤ a`` has ``|q̇(t)| ≤ a·min(t, τ − t)``, so it covers at most ``a·τ²/4``; with
  ``|q⃛| ≤ j``, ``q̇ − j·t(τ − t)/2`` is convex and zero at both ends, so ``|q̇| ≤ j·t(τ − t)/2``
  and it covers at most ``j·τ³/12``: ``T ≥ 2·√(R_i/a)`` and ``T ≥ (12·R_i/j)^(1/3)``.

With a start speed only the first bound is used (the start need not be a rest point)."""

from __future__ import annotations

import math

import numpy as np

from .path import JointPath

#: The bound is shrunk by this relative amount, against rounding and the check's own slack.
_SLACK = 1e-6


def duration_lower_bound(path: JointPath, v: np.ndarray, a: np.ndarray, j: np.ndarray,
                         v0: float) -> tuple[float, str]:
    """``(T_min [s], what it comes from)`` for the free joints' limits ``v, a, j (nf,)`` [rad/s,
    rad/s², rad/s³] and start speed ``v0`` [rad/s]; ``(0, "")`` for a path that does not move."""
    W = path.waypoints[:, list(path.free)]                     # (M, nf), in the order visited
    if len(W) < 2:
        return 0.0, ""
    tv = np.sum(np.abs(np.diff(W, axis=0)), axis=0)
    rng = np.max(W, axis=0) - np.min(W, axis=0)
    terms = {"velocity": tv / v}
    if v0 == 0:
        terms["acceleration"] = 2.0 * np.sqrt(rng / a)
        terms["jerk"] = np.cbrt(12.0 * rng / j)
    best, why = 0.0, ""
    for kind, t in terms.items():
        i = int(np.argmax(t))
        if t[i] > best:
            best = float(t[i])
            joint = path.free[i] + 1
            if kind == "velocity":
                why = f"joint {joint} travels {tv[i]:.4g} rad in all at up to {v[i]:.4g} rad/s"
            else:
                lim = a[i] if kind == "acceleration" else j[i]
                unit = "rad/s²" if kind == "acceleration" else "rad/s³"
                why = f"joint {joint} sweeps {rng[i]:.4g} rad from rest to rest with {kind} up to {lim:.4g} {unit}"
    return best * (1.0 - _SLACK), why


def min_samples_for(duration: float, period: float) -> int:
    """Samples of a trajectory of ``duration`` [s] at ``period`` [s]: ``t_k = k·period`` up to the
    first at or after the end."""
    k = duration / period
    return math.ceil(k - 1e-9) + 1 if k < 1e15 else 10 ** 15
