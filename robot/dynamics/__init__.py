"""The arm's rigid-body dynamics (pinocchio): the numbers a model needs (:mod:`.params`: link
inertias, gravity, rotor inertia, friction, torque and brake limits), assumed presets when the arm's
own are unknown (:mod:`.presets`), the model built from the arm's DH table with inertias from the
problem or the URDF (:mod:`.build`), and its inverse and forward dynamics, all six joints or one
held by its brake (:mod:`.model`).

Names are handed on lazily: importing this package imports none of its modules (pinocchio is
imported by :mod:`.model` and :mod:`.build` only).
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .build import dynamics_of, links_from_urdf
    from .model import COULOMB_SMOOTHING, ArmDynamics, LockedDynamics
    from .params import DynamicsParams, LinkInertia
    from .presets import PRESETS, paper_dynamics, uniform_links

__all__ = ["COULOMB_SMOOTHING", "PRESETS", "ArmDynamics", "DynamicsParams", "LinkInertia", "LockedDynamics", "dynamics_of",
           "links_from_urdf", "paper_dynamics", "uniform_links"]
__getattr__, __dir__ = lazy_face(__name__, {
    "DynamicsParams": ".params",
    "LinkInertia": ".params",
    "PRESETS": ".presets",
    "paper_dynamics": ".presets",
    "uniform_links": ".presets",
    "ArmDynamics": ".model",
    "LockedDynamics": ".model",
    "COULOMB_SMOOTHING": ".model",
    "dynamics_of": ".build",
    "links_from_urdf": ".build",
})
