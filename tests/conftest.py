"""Shared fixtures and helpers. Random tests are seeded; failures print a copy-paste repro."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from robot import Arm

ROOT = Path(__file__).resolve().parents[1]
PRINTED = Path(__file__).parent / "data" / "printed_numbers.json"
SCHEMA = ROOT / "docs" / "plan.schema.json"
DEG = math.pi / 180.0
#: The smallest valid problem file (the paper's case 1): the tests of bad input edit it.
GOOD_PROBLEM = """
name = "t"
[robot]
preset = "paper"
[failure]
joint = 2
angle_deg = 60
[start]
q_deg = [0, 60, 30, 10, -80, 30]
[goal]
q_deg = [5, 60, 65, 10, -120, 90]
[envelope]
gamma_deg = [-10, 10]
"""


@pytest.fixture(scope="session")
def arm() -> Arm:
    return Arm.paper()


@pytest.fixture(scope="session")
def printed() -> dict:
    """The paper's printed numbers (docs/design.md, "The paper's arm"), kept in tests/data."""
    return json.loads(PRINTED.read_text())


def check_written_plan(d: Path) -> dict:
    """Everything `ftplan plan` wrote into ``d`` is well formed: plan.json valid against
    docs/plan.schema.json with no key containing a space, and every trajectory file on a strictly
    uniform grid t_k = k·period, its phases in order, no ``-0``, and the same as plan.json records.
    Returns plan.json."""
    import jsonschema

    from planner.output.files import read_csv, read_ros

    plan = json.loads((d / "plan.json").read_text())
    jsonschema.validate(plan, json.loads(SCHEMA.read_text()))
    _no_spaces_in_keys(plan, "plan.json")
    h = plan["problem"]["si"]["planner"]["period_s"]
    for name, read in (("trajectory.csv", read_csv), ("trajectory.ros.json", read_ros)):
        f = d / name
        if not f.exists():
            continue
        tr, names = read(f)
        assert names == plan["trajectory"]["joint_names"]
        tol = 0.0 if name.endswith(".csv") else 5e-10  # ROS time: integer nanoseconds
        np.testing.assert_allclose(tr.t, np.arange(len(tr.t)) * h, rtol=0, atol=tol, err_msg=f"{name}: not on the grid k·{h}")
        np.testing.assert_array_equal(tr.q[-1], plan["trajectory"]["goal_q_rad"])
        if name.endswith(".csv"):
            text = f.read_text()
            assert ",-0," not in text and ",-0.0," not in text and not any(line.endswith(",-0.0") for line in text.splitlines())
            order = list(dict.fromkeys(tr.phase))
            assert order == [p["name"] for p in plan["trajectory"]["phases"]], order
            assert all(tr.phase[k] == order[i] for i, ph in enumerate(order) for k in np.flatnonzero(tr.phase == ph))
    return plan


def _no_spaces_in_keys(x, where: str) -> None:
    if isinstance(x, dict):
        for k, v in x.items():
            assert " " not in k, f"{where}: a key with a space: {k!r}"
            _no_spaces_in_keys(v, f"{where}.{k}")
    elif isinstance(x, list):
        for v in x:
            _no_spaces_in_keys(v, where)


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


#: The shipped UR5 URDF, relative to the problems folder (its meshes beside it, as a ROS package).
UR5_URDF_REL = Path("urdf/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf")


def ur5_problem_copy(dst: Path, *, dynamics: bool = False) -> Path:
    """problems/ur5_urdf_lock2.toml and problems/urdf/ (the UR5 package, URDF and meshes) copied
    under ``dst`` in the same layout, for tampering with; the copied problem file. Its
    ``[robot.dynamics]`` table is left out unless ``dynamics``: the tampered URDFs test the arm's
    kinematics, and some are no dynamic model (pinocchio refuses a joint without a velocity limit)."""
    import re
    import shutil

    shutil.copytree(ROOT / "problems" / "urdf", dst / "urdf")
    f = dst / "ur5.toml"
    text = (ROOT / "problems" / "ur5_urdf_lock2.toml").read_text()
    if not dynamics:
        text, n = re.subn(r"^\[robot\.dynamics\].*?(?=^\[)", "", text, flags=re.S | re.M)
        assert n == 1
    f.write_text(text)
    return f


def without_velocities(urdf: Path) -> None:
    """Edit the UR5 URDF at ``urdf``: shoulder_lift's velocity limit 0, wrist_3's left out."""
    head, lift, tail = urdf.read_text().partition('<joint name="shoulder_lift_joint"')
    lift_body, end, rest = tail.partition("</joint>")
    w_head, w3, w_tail = rest.partition('<joint name="wrist_3_joint"')
    assert lift and w3 and lift_body.count('velocity="3.15"') == 1 and ' velocity="3.2"' in w_tail
    urdf.write_text(head + lift + lift_body.replace('velocity="3.15"', 'velocity="0"') + end + w_head + w3
                    + w_tail.replace(' velocity="3.2"', "", 1))


def tilted_ur5(urdf: Path, joint: str, *, axis_tilt: float = 0.0, roll: float = 0.0) -> None:
    """Edit the UR5 URDF at ``urdf`` as a calibration would: ``joint``'s axis (0 1 0) tilted by
    ``axis_tilt`` [rad] towards its frame's z, and/or its origin's roll (rpy[0]) raised by ``roll``."""
    text = urdf.read_text()
    head, mark, tail = text.partition(f'<joint name="{joint}"')
    body, end, rest = tail.partition("</joint>")
    assert mark and body.count('<axis xyz="0 1 0"/>') == 1 and body.count('<origin rpy="0.0 ') == 1
    body = body.replace('<axis xyz="0 1 0"/>', f'<axis xyz="0 {math.cos(axis_tilt)!r} {math.sin(axis_tilt)!r}"/>')
    body = body.replace('<origin rpy="0.0 ', f'<origin rpy="{roll!r} ')
    urdf.write_text(head + mark + body + end + rest)
