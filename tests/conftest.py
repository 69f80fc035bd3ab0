"""Shared fixtures and helpers. Random tests are seeded; failures print a copy-paste repro."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from robot import Arm

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
PRINTED = SHARED / "paper" / "printed_numbers.json"
DEG = math.pi / 180.0


@pytest.fixture(scope="session")
def arm() -> Arm:
    return Arm.paper()


@pytest.fixture(scope="session")
def printed() -> dict:
    """The paper's printed numbers (design.md §1), shipped beside the repo as shared/paper."""
    if PRINTED.exists():
        return json.loads(PRINTED.read_text())
    return json.loads((Path(__file__).parent / "data" / "printed_numbers.json").read_text())


def angdiff(a, b):
    """Elementwise a − b wrapped to [−π, π)."""
    return np.mod(np.asarray(a) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi


def repro(**kw) -> str:
    """A copy-paste line that rebuilds the failing case."""
    parts = []
    for k, v in kw.items():
        if isinstance(v, np.ndarray):
            v = np.array2string(v, separator=", ", precision=17, max_line_width=10_000)
            parts.append(f"{k} = np.array({v})")
        else:
            parts.append(f"{k} = {v!r}")
    return "repro: " + "; ".join(parts)


def random_family_arm(rng: np.random.Generator, *, offsets: bool = True, frames: bool = True) -> tuple[Arm, dict]:
    """A random arm of the paper's family: any lengths and signs, offsets, base and tool."""
    def length():
        return float(rng.choice([-1, 1]) * rng.uniform(0.05, 1.2))

    a1, a2, a3, d1, d2, d3, d4, d6, a6 = (length() if rng.random() < 0.8 else 0.0 for _ in range(9))
    a2 = length()
    d4 = length()
    alpha6 = float(rng.uniform(-np.pi, np.pi)) if rng.random() < 0.5 else 0.0
    off = rng.uniform(-np.pi, np.pi, 6) if offsets else np.zeros(6)
    rows = [
        (a1, -np.pi / 2, d1, off[0]), (a2, 0.0, d2, off[1]), (a3, np.pi / 2, d3, off[2]),
        (0.0, -np.pi / 2, d4, off[3]), (0.0, np.pi / 2, 0.0, off[4]), (a6, alpha6, d6, off[5]),
    ]
    base = tool = None
    if frames:
        base, tool = random_transform(rng), random_transform(rng)
    spec = dict(rows=rows, base=base, tool=tool)
    return Arm.from_dh(rows, base=base, tool=tool), spec


def random_transform(rng: np.random.Generator, scale: float = 0.5) -> np.ndarray:
    """A random rigid transform (uniform rotation via a random unit quaternion)."""
    qv = rng.normal(size=4)
    w, x, y, z = qv / np.linalg.norm(qv)
    R = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T
