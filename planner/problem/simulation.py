"""The tracking simulation's settings as plain data (:class:`SimulationSpec`): ``[simulation]`` of a
problem file, or ``ftplan simulate``'s. Validated here; the simulation itself is
:mod:`planner.simulation`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import FieldError

SCENARIOS = ("post_failure", "whole")
INTEGRATORS = ("semi_implicit_euler", "rk4")
#: The accepted integrator steps and controller periods [s].
STEP_RANGE = (1e-5, 0.05)


def _gains(x: Any, name: str) -> np.ndarray | None:
    if x is None:
        return None
    try:
        v = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise FieldError(name, f"expected a number or 6 numbers, got {x!r}") from None
    v = np.full(6, float(v)) if v.ndim == 0 else v
    if v.shape != (6,) or not np.all(np.isfinite(v)) or np.any(v < 0):
        raise FieldError(name, f"expected 6 finite gains >= 0 (one per joint), got {np.asarray(x).tolist()}")
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class SimulationSpec:
    """How to simulate a plan's tracking.

    ``scenario``: ``"post_failure"`` (the locked arm from the seizure on: pinocchio's reduced model)
    or ``"whole"`` (all six joints servoed from the start; the brake engages when the *actual*
    locked joint reaches the seizure angle). ``integrator``: ``"semi_implicit_euler"`` or ``"rk4"``,
    fixed ``step`` [s] (1 ms). ``control_period`` [s] (1 ms): the controller's zero-order hold, a
    whole number of steps. Gains: PD per joint from ``bandwidth`` [rad/s] and ``damping`` (ζ),
    ``kp = ω²·m_jj``, ``kd = 2ζω·m_jj`` with ``m_jj`` the joint's largest inertia along the path;
    or explicit ``kp`` [N·m/rad] and ``kd`` [N·m·s/rad] ``(6,)``. ``feedforward``: add the
    computed torque (RNEA of the reference). ``saturate``: clip commanded torques at the motors'
    limits (when the dynamics give limits)."""

    scenario: str = "post_failure"
    integrator: str = "semi_implicit_euler"
    step: float = 1e-3
    control_period: float = 1e-3
    bandwidth: float = 10.0
    damping: float = 1.0
    kp: Any = None
    kd: Any = None
    feedforward: bool = False
    saturate: bool = True

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise FieldError("simulation.scenario", f"expected one of {', '.join(map(repr, SCENARIOS))}, got {self.scenario!r}")
        if self.integrator not in INTEGRATORS:
            raise FieldError("simulation.integrator", f"expected one of {', '.join(map(repr, INTEGRATORS))}, got {self.integrator!r}")
        lo, hi = STEP_RANGE
        for name in ("step", "control_period"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
                raise FieldError(f"simulation.{name}", f"expected a period in [{lo:g}, {hi:g}] s, got {v!r}")
            object.__setattr__(self, name, float(v))
        ratio = self.control_period / self.step
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise FieldError("simulation.step", f"the integrator step {self.step:g} s must divide the controller period "
                             f"{self.control_period:g} s a whole number of times (expected step <= control_period)")
        for name, rng in (("bandwidth", (1e-3, 1e4)), ("damping", (0.0, 10.0))):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not rng[0] <= v <= rng[1]:
                raise FieldError(f"simulation.{name}", f"expected a number in [{rng[0]:g}, {rng[1]:g}], got {v!r}")
            object.__setattr__(self, name, float(v))
        kp, kd = _gains(self.kp, "simulation.kp"), _gains(self.kd, "simulation.kd")
        if (kp is None) != (kd is None):
            raise FieldError("simulation.kp" if kp is None else "simulation.kd", "explicit gains need both kp and kd "
                             "(expected both, or neither: gains from bandwidth and damping)")
        object.__setattr__(self, "kp", kp)
        object.__setattr__(self, "kd", kd)
        for name in ("feedforward", "saturate"):
            if not isinstance(getattr(self, name), bool):
                raise FieldError(f"simulation.{name}", f"expected true or false, got {getattr(self, name)!r}")

    @property
    def substeps(self) -> int:
        """Integrator steps per controller period."""
        return int(round(self.control_period / self.step))
