"""The examples run as written (smoke tests) and print what they promise. Each runs in a fresh
directory, so those that write files (into ./ftplan-out/examples/<name> by default) write there."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EXPECT = {
    "paper_kinematics.py": "γ",
    "mission_loop.py": "17 of 30 planned (every task with a grasp); 13 without a grasp",
    "collision_aware_grasp.py": "would leave",
    "capture_with_locked_joint.py": "view     : open",
    "panel_collision.py": "wrote (with the panel)",
}
#: What the examples that write files leave in ./ftplan-out/examples/<name>/.
WRITES = {
    "capture_with_locked_joint.py": ("plan.json", "trajectory.csv", "tool_path.png", "joint_motion.png", "view.html"),
    "panel_collision.py": ("with_panel/plan.json", "with_panel/view.html", "without_panel/plan.json", "without_panel/view.html"),
}


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_example_runs(name, tmp_path):
    p = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert EXPECT[name] in p.stdout and "Traceback" not in p.stderr
    out = tmp_path / "ftplan-out" / "examples" / Path(name).stem
    for f in WRITES.get(name, ()):
        assert (out / f).is_file(), f"{name} did not write {f}"


def test_every_example_is_covered():
    assert {f.name for f in EXAMPLES.glob("*.py")} == set(EXPECT)
