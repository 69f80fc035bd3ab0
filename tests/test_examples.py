"""The examples run as written (smoke tests) and print what they promise."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EXPECT = {
    "paper_kinematics.py": "γ",
    "mission_loop.py": "feasible",
    "collision_aware_grasp.py": "would leave",
}


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_example_runs(name):
    p = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert EXPECT[name] in p.stdout and "Traceback" not in p.stderr


def test_every_example_is_covered():
    assert {f.name for f in EXAMPLES.glob("*.py")} == set(EXPECT)
