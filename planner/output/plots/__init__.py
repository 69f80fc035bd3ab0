"""The planner's pictures, as PNGs for a reader of the paper (Mu et al., 2016):

* the γ sweep — :func:`plot_locked_joint` (Figs 5, 6: the locked joint on every IK branch) and
  :func:`plot_all_joints` (Figs 7, 8: all six joints of one branch), in :mod:`.gamma`; for an arm
  with no closed form :func:`plot_general_sweep` and :func:`plot_general_all_joints` (its solutions
  followed along γ), in :mod:`.gamma_general`;
* the motion — :func:`plot_joint_motion` (Figs 11, 14, 17, 20: the joints against their limits),
  in :mod:`.motion`, and :func:`plot_tool_path` (Figs 12–13, 18–19: the tool and its errors from
  the straight line), in :mod:`.toolpath`;
* the workspace — :func:`plot_workspace` (Figs 2–3, and the region the failure loses), in
  :mod:`.workspace`;
* the mission atlas — :func:`plot_atlas_joint` (one locked joint: lock angle × task, by feasible,
  |γ| and manipulability) and :func:`plot_atlas_overview` (every joint's feasibility), in :mod:`.atlas`.

Every function takes the planner's results (SI units: m, rad, s), draws in degrees, mm and s, and
returns the :class:`matplotlib.figure.Figure`, saving it as a PNG when given a path. matplotlib is
imported only when a plot is drawn: ``import planner.plots`` stays free of it. Figures are built
on the Agg canvas directly, never through ``pyplot``, and laid out by matplotlib's constrained
layout, run once per figure.
"""

from ._common import DPI, FIGSIZE, MOTION_FIGSIZE, PATH_FIGSIZE, WORKSPACE_FIGSIZE
from .atlas import plot_atlas_joint, plot_atlas_overview
from .gamma import plot_all_joints, plot_locked_joint
from .gamma_general import plot_general_all_joints, plot_general_sweep
from .motion import plot_joint_motion
from .toolpath import plot_tool_path
from .workspace import plot_workspace

__all__ = ["DPI", "FIGSIZE", "MOTION_FIGSIZE", "PATH_FIGSIZE", "WORKSPACE_FIGSIZE", "plot_all_joints", "plot_atlas_joint",
           "plot_atlas_overview",
           "plot_general_all_joints", "plot_general_sweep", "plot_joint_motion", "plot_locked_joint", "plot_tool_path",
           "plot_workspace"]
