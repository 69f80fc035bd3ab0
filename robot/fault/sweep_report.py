"""The JSON-ready report of a γ sweep (:class:`.sweep.GammaSweep` or :class:`.sweep_general.GeneralSweep`), in degrees."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["sweep_report"]


def sweep_report(sw: Any, names: list[str], gamma_range: tuple[float, float] | None) -> dict[str, Any]:
    """A sweep's JSON-ready report in degrees, its curves under ``names`` (branches, or the general
    arm's followed solutions); ``gamma_range`` [rad] (an envelope) marks the roots inside it."""
    def deg(r: tuple[float, float] | None) -> list[float] | None:
        return None if r is None else [math.degrees(r[0]), math.degrees(r[1])]

    lo, hi = gamma_range if gamma_range is not None else (-math.inf, math.inf)
    roots = [] if sw.roots is None else list(sw.roots.roots)
    return {
        "joint": sw.joint, "axis": sw.axis, "gamma_max_deg": math.degrees(sw.gamma_max),
        "locked_angle_deg": None if sw.theta is None else math.degrees(sw.theta),
        "compensation_range_deg": {n: deg(c.joint_range) for n, c in zip(names, sw.curves)},
        "compensation_range_within_deg": {n: deg(c.joint_range_within) for n, c in zip(names, sw.curves)},
        "roots": [{"gamma_deg": math.degrees(r.gamma), "branch": str(r.branch), "q_deg": np.degrees(r.q).tolist(),
                   "within_limits": bool(r.within_limits), "in_envelope": bool(lo <= r.gamma <= hi)} for r in roots],
    }
