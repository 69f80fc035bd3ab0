"""Collision geometry and clearance: shapes and meshes (:mod:`.shapes`), certified distances between
convex bodies (:mod:`.distance`; one pair of shapes in :mod:`.pair`, python-fcl checked by exact
support functions; closed forms for spheres and capsules in :mod:`.segments`), the arm's link bodies (:mod:`.bodies`) and whole-arm
clearance against the world and itself (:mod:`.clearance`; its validity check and clearance compiled where
they can decide in :mod:`.valid_kernel`, the exact path's numbers).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .bodies import ArmBodies, LinkBody
    from .clearance import ArmScene, lever_arms
    from .distance import Clearance, ClearanceOptions, ClearanceScene, load_mesh
    from .shapes import Body, Shape

__all__ = [
    'ArmBodies', 'ArmScene', 'Body', 'Clearance', 'ClearanceOptions', 'ClearanceScene', 'LinkBody', 'Shape',
    'lever_arms', 'load_mesh',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "Body": ".shapes",
    "Shape": ".shapes",
    "Clearance": ".distance",
    "ClearanceOptions": ".distance",
    "ClearanceScene": ".distance",
    "load_mesh": ".distance",
    "ArmBodies": ".bodies",
    "LinkBody": ".bodies",
    "ArmScene": ".clearance",
    "lever_arms": ".clearance",
})
