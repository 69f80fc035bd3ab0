"""The tracking simulation (ftplan issue 20): a plan's joint trajectory through the arm's multibody
model (pinocchio, :mod:`robot.dynamics`) under a PD controller per joint, with optional
feed-forward and torque saturation, the failed joint held by its brake (:func:`simulate`, in
:mod:`.api`); the integration loop in :mod:`.engine`, the reference between the plan's samples in
:mod:`.reference`, and what was measured in :mod:`.result` (:class:`SimulationResult`)."""

from .api import gains, simulate
from .engine import ENGAGE_TOL
from .result import SimulationResult

__all__ = ["ENGAGE_TOL", "SimulationResult", "gains", "simulate"]
