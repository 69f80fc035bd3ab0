"""The grasp envelope around the nominal goal and the grasp objective's weights (SI: rad, m).

The grasp is ``T0 · Trans(s·e_axis) · R_u(t1) · R_v(t2) · R_axis(γ)`` around the nominal tool pose
T0: a turn γ about the tool's free axis within ``gamma_range``, a slide s along it within
``slide_range`` (a rod may be grasped anywhere along it) and a tilt (t1, t2) of the axis about the
other two tool axes with t1² + t2² ≤ ``tilt``² (u, v the next two axes cyclically).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from robot.core.checks import check_scalar, echo
from robot.model.spatial import AXES, rot_axis, translation

from .errors import FieldError

#: The largest objective weight accepted: beyond it the NLPs overflow (a weight of 1e308 gives inf).
MAX_WEIGHT = 1e6


def too_large(weight: float) -> str:
    """What is wrong with a weight above :data:`MAX_WEIGHT` (grasp and trajectory-optimization weights)."""
    return f"{weight:g} is too large (expected a weight in [0, {MAX_WEIGHT:g}]; only ratios between weights matter)"


#: The largest length [m] a task states (a slide, a clearance, a position): beyond any arm's.
MAX_LENGTH = 1e4


def _pair(v: Any, name: str) -> tuple[float, float]:
    try:
        lo, hi = v
    except (TypeError, ValueError):
        raise FieldError(name, f"expected a pair (low, high), got {echo(v)}") from None
    lo, hi = check_scalar(lo, f"{name}[0]"), check_scalar(hi, f"{name}[1]")
    if lo > hi:
        raise FieldError(name, "expected [low, high] with low <= high")
    return lo, hi


@dataclass(frozen=True)
class Envelope:
    """The task's grasp envelope: ``axis`` the tool's free axis ("x", "y" or "z"), ``gamma_range``
    [rad] (within one turn), ``slide_range`` [m], ``tilt`` [rad] in [0, π/2]. (The clearance the
    whole path keeps is the problem's, :class:`planner.problem.spec.ClearanceOptions`.)"""

    axis: str = "x"
    gamma_range: tuple[float, float] = (-math.pi, math.pi)
    slide_range: tuple[float, float] = (0.0, 0.0)
    tilt: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.axis, str) or self.axis not in AXES:
            raise FieldError("envelope.axis", f"expected 'x', 'y' or 'z', got {echo(self.axis)}")
        for name in ("gamma_range", "slide_range"):
            object.__setattr__(self, name, _pair(getattr(self, name), f"envelope.{name}"))
        lo, hi = self.gamma_range
        if lo < -math.pi - 1e-12 or hi > math.pi + 1e-12:
            raise FieldError("envelope.gamma_range", "outside [-180°, 180°] (expected a range of γ within one turn centred "
                             "on 0, e.g. [-10°, 10°])")
        if max(map(abs, self.slide_range)) > MAX_LENGTH:
            raise FieldError("envelope.slide_range", f"beyond {MAX_LENGTH:g} m (expected a slide along the grasped feature)")
        object.__setattr__(self, "tilt", check_scalar(self.tilt, "envelope.tilt", nonneg=True))
        if self.tilt > 0.5 * math.pi:
            raise FieldError("envelope.tilt", f"{math.degrees(self.tilt):.6g}° (expected a tilt tolerance of 0° to 90°)")

    def pose(self, T0: np.ndarray, gamma: float, slide: float = 0.0, tilt: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """``T0 · Trans(s·e_axis) · R_u(t1) · R_v(t2) · R_axis(γ)`` (4, 4)."""
        return self.base(T0, slide, tilt) @ rot_axis(self.axis, gamma)

    def base(self, T0: np.ndarray, slide: float, tilt: tuple[float, float]) -> np.ndarray:
        """The pose before the γ rotation: ``T0 · Trans(s·e_axis) · R_u(t1) · R_v(t2)``."""
        k = AXES[self.axis]
        e = np.zeros(3)
        e[k] = slide
        u, v = "xyz"[(k + 1) % 3], "xyz"[(k + 2) % 3]
        return T0 @ translation(e) @ rot_axis(u, tilt[0]) @ rot_axis(v, tilt[1])

    def contains(self, gamma: float, slide: float, tilt: tuple[float, float], rel: float = 1e-9) -> bool:
        """Whether a grasp (γ [rad], slide [m], tilt (t1, t2) [rad]) lies in the envelope."""
        (g0, g1), (s0, s1) = self.gamma_range, self.slide_range
        return (g0 <= gamma <= g1 and s0 <= slide <= s1
                and math.hypot(*tilt) <= self.tilt * (1 + rel) + 1e-15)


@dataclass(frozen=True)
class GraspWeights:
    """Objective weights, each in [0, :data:`MAX_WEIGHT`]: w_γ [1/rad²], w_s [1/m²], w_t [1/rad²],
    w_m [per unit of manipulability], w_c [1/m] rewarding clearance up to ``clearance_cap`` [m],
    and w_q [1/rad²] on the joint motion ‖q − q_ref‖² from the arm's current configuration (it also
    decides between otherwise equal roots, such as the two wrist flips)."""

    gamma: float = 1.0
    slide: float = 1.0
    tilt: float = 1.0
    manipulability: float = 0.0
    clearance: float = 0.0
    clearance_cap: float = 0.05
    motion: float = 1e-3

    def __post_init__(self) -> None:
        for f in fields(self):
            v = check_scalar(getattr(self, f.name), f"weights.{f.name}", nonneg=True, positive=f.name == "clearance_cap")
            if f.name != "clearance_cap" and v > MAX_WEIGHT:
                raise FieldError(f"weights.{f.name}", too_large(v))
            object.__setattr__(self, f.name, v)
