"""Path strategies, tried in order for each grasp candidate: the paper's Cartesian line
(:mod:`.line_strategy` on :mod:`.line`, with the optional trajectory optimization of
:mod:`.trajopt`), the pre-grasp and approach (:mod:`.approach`), and a free joint-space path
(:mod:`.free`); the joint moves they share in :mod:`.joint`, OMPL in :mod:`.sampling`. The
strategy contract's data is in :mod:`.contract`, the protocol and the registry in :mod:`.registry`;
what each strategy promises, as data, in :mod:`planner.core.strategy`.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .contract import PathRequest, PathResult, PathSegment
    from .line import CartesianPath, cartesian_line
    from .registry import PathStrategy, register_strategy, strategies, unregister_strategy
    from .sampling import FreePathOptions, plan_free
    from .trajopt import TrajOptResult, TrajOptWeights, optimize_line

__all__ = [
    'CartesianPath', 'FreePathOptions', 'PathRequest', 'PathResult', 'PathSegment', 'PathStrategy',
    'TrajOptResult', 'TrajOptWeights', 'cartesian_line', 'optimize_line', 'plan_free', 'register_strategy', 'strategies',
    'unregister_strategy',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "PathRequest": ".contract",
    "PathResult": ".contract",
    "PathSegment": ".contract",
    "PathStrategy": ".registry",
    "register_strategy": ".registry",
    "unregister_strategy": ".registry",
    "strategies": ".registry",
    "CartesianPath": ".line",
    "cartesian_line": ".line",
    "TrajOptResult": ".trajopt",
    "TrajOptWeights": ".trajopt",
    "optimize_line": ".trajopt",
    "FreePathOptions": ".sampling",
    "plan_free": ".sampling",
})
