"""The sampled joint trajectory every planner stage hands on (SI: s, rad, rad/s, rad/s², rad/s³)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Default sample period [s].
DEFAULT_PERIOD = 0.004


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Samples ``t (K,)`` and ``q, qd, qdd, qddd (K, 6)``; ``locked_joint`` (1..6 or None) and its
    ``locked_angle`` [rad] — when set, ``q[:, locked_joint-1]`` equals it bit for bit and its
    derivatives are exactly 0. ``pose (K, 4, 4)`` is the tool pose at each sample (filled by the
    planner), ``s (K,)`` the path parameter where the trajectory follows a path (else empty)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray
    locked_joint: int | None = None
    locked_angle: float | None = None
    pose: np.ndarray = field(default_factory=lambda: np.empty((0, 4, 4)))
    s: np.ndarray = field(default_factory=lambda: np.empty(0))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    @property
    def period(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    def __len__(self) -> int:
        return len(self.t)

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t.tolist(), "q": self.q.tolist(), "qd": self.qd.tolist(), "qdd": self.qdd.tolist(),
                "qddd": self.qddd.tolist(), "locked_joint": self.locked_joint, "locked_angle": self.locked_angle}
