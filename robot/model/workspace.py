"""Monte-Carlo workspace of the healthy arm and of the arm with one joint locked (paper Figs 2–3).

Joint vectors are drawn uniformly inside the position limits (the locked joint held), the tool
positions recorded, and the reachable volume estimated by counting occupied voxels. Both arms'
estimates use the same voxel size so their ratio is meaningful; the estimate converges from below
as the sample count grows (report it with the sample count).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robot.core.checks import check_joint_number, check_scalar
from robot.core.errors import InputError

if TYPE_CHECKING:
    from .kinematics import Kinematics


@dataclass(frozen=True, eq=False)
class Workspace:
    """Sampled tool positions ``points (n, 3)`` [m] and the voxel-volume estimate ``volume`` [m³]."""

    points: np.ndarray
    voxel: float  # edge length [m]
    volume: float  # m³
    n_voxels: int
    locked_joint: int | None
    locked_angle: float | None

    def ratio_to(self, other: "Workspace") -> float:
        """This workspace's volume as a fraction of ``other``'s."""
        return self.volume / other.volume if other.volume > 0 else float("nan")


def sample_workspace(
    arm: "Kinematics",
    n: int = 200_000,
    *,
    locked_joint: int | None = None,
    locked_angle: float | None = None,
    voxel: float = 0.1,
    seed: int = 0,
    batch: int = 100_000,
) -> Workspace:
    """Sample ``n`` configurations (seeded) and estimate the reachable volume with ``voxel``-sized cells."""
    if locked_joint is not None:
        j = check_joint_number(locked_joint, "locked_joint") - 1
        th = check_scalar(locked_angle, "locked_angle")
    voxel = check_scalar(voxel, "voxel", positive=True)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= int(n) <= 10**7:

        raise InputError(f"n: expected a sample count from 1 to 10⁷, got {n!r}")
    rng = np.random.default_rng(seed)
    lo = np.maximum(arm.q_min, -np.pi)
    hi = np.minimum(arm.q_max, np.pi)
    pts = []
    for start in range(0, int(n), batch):
        q = rng.uniform(lo, hi, size=(min(batch, int(n) - start), 6))
        if locked_joint is not None:
            q[:, j] = th
        pts.append(arm.fk(q)[:, :3, 3])
    P = np.concatenate(pts)
    cells = np.unique(np.floor(P / voxel).astype(np.int64), axis=0)
    return Workspace(P, voxel, float(len(cells)) * voxel**3, len(cells), locked_joint, None if locked_joint is None else th)
