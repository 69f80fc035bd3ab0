"""The planner's shared vocabulary: result statuses and stages, the sampled joint trajectory, units
for messages, what each path strategy promises (:mod:`.strategy`), the casadi solver cache and
symbolic FK, and the one guarded call into Ruckig.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .ruckig_calls import ruckig_calculate
    from .solvers import SolverCache
    from .status import Stage, Status
    from .strategy import Promise, StrategySpec, register_spec, spec_of
    from .trajectory import DEFAULT_PERIOD, PHASES, JointTrajectory
    from .units import closeness, length

__all__ = ['DEFAULT_PERIOD', 'JointTrajectory', 'PHASES', 'SolverCache', 'Stage', 'Status', 'closeness', 'length', 'ruckig_calculate',
           'Promise', 'StrategySpec', 'register_spec', 'spec_of']
__getattr__, __dir__ = lazy_face(__name__, {
    "Stage": ".status",
    "Status": ".status",
    "JointTrajectory": ".trajectory",
    "DEFAULT_PERIOD": ".trajectory",
    "PHASES": ".trajectory",
    "SolverCache": ".solvers",
    "length": ".units",
    "closeness": ".units",
    "ruckig_calculate": ".ruckig_calls",
    "Promise": ".strategy",
    "StrategySpec": ".strategy",
    "register_spec": ".strategy",
    "spec_of": ".strategy",
})
