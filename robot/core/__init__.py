"""The ground floor of :mod:`robot`: the exception family, boundary checks that return float64
arrays and name the bad argument, and numba's ``njit`` with an on-disk cache where one can be written.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from .faces import lazy_face

if TYPE_CHECKING:
    from .checks import (
        check_array,
        check_joint_number,
        check_joints,
        check_one_pose,
        check_pose_batch,
        check_scalar,
        check_tolerance,
        check_transform,
        echo,
    )
    from .errors import FtplanError, InputError
    from .faces import lazy_face

__all__ = [
    'FtplanError', 'InputError', 'check_array', 'check_joint_number', 'check_joints', 'check_one_pose',
    'check_pose_batch', 'check_scalar', 'check_tolerance', 'check_transform', 'echo', 'lazy_face',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "FtplanError": ".errors",
    "InputError": ".errors",
    "check_array": ".checks",
    "check_joint_number": ".checks",
    "check_joints": ".checks",
    "check_one_pose": ".checks",
    "check_pose_batch": ".checks",
    "check_scalar": ".checks",
    "check_tolerance": ".checks",
    "check_transform": ".checks",
    "echo": ".checks",
    "lazy_face": ".faces",
})
