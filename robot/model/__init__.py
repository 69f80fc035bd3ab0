"""An arm's kinematic model: rotations and poses (:mod:`.spatial`), DH tables and their FK chain
(:mod:`.dh`), joint axes as lines and DH from lines (:mod:`.axes`), the closed forms' layouts
(:mod:`.family`), URDF chains (:mod:`.urdf`), IK branch labels, :class:`Kinematics` (FK, Jacobian,
manipulability, limits) and Monte-Carlo workspace sampling. Nothing here solves IK.

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .axes import Model, dh_from_lines
    from .branch import BRANCHES, PAPER_BRANCH, Branch, on_branch
    from .kinematics import EXACT_TOL, PAPER_DH, Kinematics
    from .spatial import (
        AXES,
        angle_diff,
        euler_zyx_from_matrix,
        invert,
        matrix_from_euler_zyx,
        pose_error,
        rot_axis,
        rot_x,
        rot_y,
        rot_z,
        rotation_angle,
        translation,
        wrap_angle,
    )
    from .urdf import UrdfChain, load_urdf
    from .workspace import Workspace, sample_workspace

__all__ = [
    'AXES', 'BRANCHES', 'Branch', 'EXACT_TOL', 'Kinematics', 'Model', 'PAPER_BRANCH', 'PAPER_DH', 'UrdfChain',
    'Workspace', 'angle_diff', 'dh_from_lines', 'euler_zyx_from_matrix', 'invert', 'load_urdf',
    'matrix_from_euler_zyx', 'on_branch', 'pose_error', 'rot_axis', 'rot_x', 'rot_y', 'rot_z',
    'rotation_angle', 'sample_workspace', 'translation', 'wrap_angle',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "Kinematics": ".kinematics",
    "PAPER_DH": ".kinematics",
    "EXACT_TOL": ".kinematics",
    "BRANCHES": ".branch",
    "PAPER_BRANCH": ".branch",
    "Branch": ".branch",
    "on_branch": ".branch",
    "Model": ".axes",
    "dh_from_lines": ".axes",
    "UrdfChain": ".urdf",
    "load_urdf": ".urdf",
    "Workspace": ".workspace",
    "sample_workspace": ".workspace",
    "AXES": ".spatial",
    "angle_diff": ".spatial",
    "invert": ".spatial",
    "pose_error": ".spatial",
    "rot_axis": ".spatial",
    "rot_x": ".spatial",
    "rot_y": ".spatial",
    "rot_z": ".spatial",
    "rotation_angle": ".spatial",
    "translation": ".spatial",
    "wrap_angle": ".spatial",
    "euler_zyx_from_matrix": ".spatial",
    "matrix_from_euler_zyx": ".spatial",
})
