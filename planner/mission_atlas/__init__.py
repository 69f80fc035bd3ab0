"""The mission atlas: for a :class:`~planner.problem.mission_spec.Mission`, every task × locked
joint × lock angle answered at the mission's level (feasibility, grasp or plan), in this process,
in a pool of processes or on a Dask cluster, with the same table whatever the engine
(:func:`atlas`, :class:`Atlas`). The cells and their chunks: :mod:`.cells`; what a chunk computes:
:mod:`.levels`; where it runs: :mod:`.engines`; finished chunks on disk, for resuming: :mod:`.parts`.

Names are handed on lazily: importing this package imports none of its modules (nor pyarrow).
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .api import Atlas, atlas
    from .engines import CONNECT_TIMEOUT

__all__ = ["CONNECT_TIMEOUT", "Atlas", "atlas"]
__getattr__, __dir__ = lazy_face(__name__, {"Atlas": ".api", "atlas": ".api", "CONNECT_TIMEOUT": ".engines"})
