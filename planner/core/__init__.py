"""The planner's shared vocabulary: result statuses and stages, the sampled joint trajectory, units
for messages, what each path strategy promises (:mod:`.strategy`), the casadi solver cache and
symbolic FK, the one guarded call into Ruckig, and the nominal motion a problem defines (and when
its joint seizes).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .nominal import nominal_motion, seizure_time
    from .ruckig_calls import ruckig_calculate
    from .solvers import SolverCache
    from .status import Stage, Status
    from .strategy import Promise, StrategySpec, register_spec, spec_of
    from .trajectory import DEFAULT_PERIOD, PHASES, JointTrajectory
    from .units import closeness, length
    from .version import ftplan_version

__all__ = ['DEFAULT_PERIOD', 'JointTrajectory', 'PHASES', 'Promise', 'SolverCache', 'Stage', 'Status', 'StrategySpec',
           'closeness', 'ftplan_version', 'length', 'nominal_motion', 'register_spec', 'ruckig_calculate', 'seizure_time',
           'spec_of']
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
    "nominal_motion": ".nominal",
    "seizure_time": ".nominal",
    "ftplan_version": ".version",
    "Promise": ".strategy",
    "StrategySpec": ".strategy",
    "register_spec": ".strategy",
    "spec_of": ".strategy",
})
