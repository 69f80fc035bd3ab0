"""ftplan's kinematics: arms, FK, Jacobian, manipulability, closed-form IK (healthy and with one
joint locked) and workspace sampling. Knows arms, nothing of tasks. SI units: m, rad, s."""

import logging

from .arm import Arm, PAPER_DH
from .errors import FtplanError, InputError
from .ik import BRANCHES, PAPER_BRANCH, Branch, IKBatch, IKSolutions

logging.getLogger("ftplan").addHandler(logging.NullHandler())

__all__ = [
    "Arm", "PAPER_DH", "FtplanError", "InputError", "Branch", "BRANCHES", "PAPER_BRANCH", "IKBatch", "IKSolutions",
]
