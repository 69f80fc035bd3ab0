"""The sampled joint trajectory every planner stage hands on (SI: s, rad, rad/s, rad/s², rad/s³)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

#: Default sample period [s].
DEFAULT_PERIOD = 0.004
#: The most samples a trajectory (and each of its pieces) may have: 10⁶ (67 minutes at 4 ms, 100 s
#: at 0.1 ms); a longer motion is a failure, decided before it is sampled (for the timing, before
#: any solver runs, from a cheap lower bound on the duration). Why so few: 10⁶ rows of a trajectory
#: file are already about 0.5 GB of CSV, and 10⁷ samples would be about 2 GB of arrays (t, s and q,
#: q̇, q̈, q⃛ for six joints in float64) before the checks' temporaries.
MAX_SAMPLES = 1_000_000
#: Phase labels of a planned motion, in the order they happen: the nominal motion the arm was
#: executing, the healthy joints' stop after the seizure, then the fault-tolerant path (labelled
#: with its strategy's phases, e.g. ``"line"``: :mod:`planner.core.strategy`).
PHASES = ("nominal", "stop")


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Samples ``t (K,)`` and ``q, qd, qdd, qddd (K, 6)``; ``locked_joint`` (1..6 or None) and its
    ``locked_angle`` [rad] — when set, ``q[:, locked_joint-1]`` equals it bit for bit and its
    derivatives are exactly 0. ``phase (K,)`` labels each sample (``"nominal"``, ``"stop"``, the
    path strategy's phases; empty when unlabelled). ``pose (K, 4, 4)`` is the tool pose at each
    sample (filled by the planner), ``s (K,)`` the path parameter where the trajectory follows a
    path (else empty)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray
    locked_joint: int | None = None
    locked_angle: float | None = None
    pose: np.ndarray = field(default_factory=lambda: np.empty((0, 4, 4)))
    s: np.ndarray = field(default_factory=lambda: np.empty(0))
    phase: np.ndarray = field(default_factory=lambda: np.empty(0, dtype="<U16"))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    @property
    def period(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    def __len__(self) -> int:
        return len(self.t)

    def labelled(self, name: str) -> "JointTrajectory":
        """This trajectory with every sample labelled ``name``."""
        return replace(self, phase=np.full(len(self.t), name, dtype="<U16"))

    def phase_mask(self, name: str) -> np.ndarray:
        """Which samples ``(K,)`` belong to phase ``name``."""
        return np.asarray(self.phase) == name if len(self.phase) == len(self.t) else np.zeros(len(self.t), bool)

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t.tolist(), "q": self.q.tolist(), "qd": self.qd.tolist(), "qdd": self.qdd.tolist(),
                "qddd": self.qddd.tolist(), "locked_joint": self.locked_joint, "locked_angle": self.locked_angle,
                "phase": [str(p) for p in self.phase]}


def join(pieces: list[JointTrajectory], period: float) -> JointTrajectory:
    """One trajectory on the uniform grid t_k = k·``period`` from pieces that follow each other.

    Each piece is on the grid already (its times are k·period, absolute; a piece whose times start
    at 0 after others is shifted to begin where the previous one ended). A piece whose first sample
    repeats the previous piece's last one (same time and q) drops it. Times are rebuilt as
    ``arange(K)·period`` so the grid is exact. The joined trajectory has no single locked joint
    (the nominal piece moves every joint); the phase labels are kept."""
    t: list[np.ndarray] = []
    arrays: dict[str, list[np.ndarray]] = {k: [] for k in ("q", "qd", "qdd", "qddd", "phase")}
    end: tuple[float, np.ndarray] | None = None
    for p in pieces:
        if len(p) == 0:
            continue
        tp = p.t.copy()
        first = 0
        if end is not None:
            if tp[0] < end[0] - 0.5 * period:  # relative times: start where the previous piece ended
                tp = tp - tp[0] + end[0]
            if abs(tp[0] - end[0]) <= 1e-9 * period and np.array_equal(p.q[0], end[1]):
                first = 1
            elif abs(tp[0] - end[0] - period) > 1e-6 * period:
                raise ValueError(f"join: a piece starts at {tp[0]:.9g} s, not on the grid after {end[0]:.9g} s")
        t.append(tp[first:])
        phase = p.phase if len(p.phase) == len(p) else np.full(len(p), "", dtype="<U16")
        for k in ("q", "qd", "qdd", "qddd"):
            arrays[k].append(getattr(p, k)[first:])
        arrays["phase"].append(np.asarray(phase, dtype="<U16")[first:])
        end = (float(tp[-1]), p.q[-1])
    tt = np.concatenate(t) if t else np.empty(0)
    k0 = int(round(tt[0] / period)) if len(tt) else 0
    q, qd, qdd, qddd, ph = (np.concatenate(arrays[k]) if arrays[k] else np.empty((0, 6)) for k in
                            ("q", "qd", "qdd", "qddd", "phase"))
    return JointTrajectory((k0 + np.arange(len(tt))) * period, q, qd, qdd, qddd, phase=ph)
