"""ftplan's kinematics: arms, FK, Jacobian, manipulability, closed-form IK (healthy and with one
joint locked) and workspace sampling. Knows arms, nothing of tasks. SI units: m, rad, s.

Importing ``robot`` compiles nothing: the IK kernels (numba) load when IK is first used.
"""

import logging
from typing import Any

from robot.core.errors import FtplanError, InputError
from robot.model.branch import BRANCHES, PAPER_BRANCH, Branch
from robot.model.kinematics import Kinematics

from .arm import PAPER_DH, Arm

logging.getLogger("ftplan").addHandler(logging.NullHandler())

__all__ = [
    "Arm", "Kinematics", "PAPER_DH", "FtplanError", "InputError", "Branch", "BRANCHES", "PAPER_BRANCH", "IKBatch",
    "IKSolutions",
]


def __getattr__(name: str) -> Any:
    if name in ("IKBatch", "IKSolutions"):  # their module loads the compiled kernels
        from .ik import solutions as ik

        return getattr(ik, name)
    raise AttributeError(f"module 'robot' has no attribute {name!r}")
