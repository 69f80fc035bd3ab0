"""Path strategies, tried in order for each grasp candidate: the paper's Cartesian line
(:mod:`.line`, with the optional trajectory optimization of :mod:`.trajopt`), the pre-grasp and
approach, and a free joint-space path (joint moves in :mod:`.joint`, OMPL in :mod:`.sampling`).
The strategy contract and registry live in :mod:`.registry`.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .line import CartesianPath, cartesian_line
    from .registry import PathRequest, PathResult, PathSegment, PathStrategy, strategies
    from .sampling import FreePathOptions, plan_free
    from .trajopt import TrajOptResult, TrajOptWeights, optimize_line

__all__ = [
    'CartesianPath', 'FreePathOptions', 'PathRequest', 'PathResult', 'PathSegment', 'PathStrategy',
    'TrajOptResult', 'TrajOptWeights', 'cartesian_line', 'optimize_line', 'plan_free', 'strategies',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "PathRequest": ".registry",
    "PathResult": ".registry",
    "PathSegment": ".registry",
    "PathStrategy": ".registry",
    "strategies": ".registry",
    "CartesianPath": ".line",
    "cartesian_line": ".line",
    "TrajOptResult": ".trajopt",
    "TrajOptWeights": ".trajopt",
    "optimize_line": ".trajopt",
    "FreePathOptions": ".sampling",
    "plan_free": ".sampling",
})
