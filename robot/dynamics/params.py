"""The numbers a dynamic model needs, as data: each link's mass, centre of mass and inertia
(:class:`LinkInertia`), and the arm's gravity, rotor inertia, friction and torque limits
(:class:`DynamicsParams`). They are checked when made (physically possible, SI units); nothing here
computes dynamics.

Frames: link k's centre of mass and inertia are in the arm's DH frame k (the frame after joint k,
:meth:`robot.model.kinematics.Kinematics.link_frames`), the inertia about the centre of mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot.core.errors import InputError

#: The triangle inequality of principal moments (I1 + I2 ≥ I3) and positive definiteness hold to
#: this, relative to the largest moment (rounding in a user's numbers).
INERTIA_TOL = 1e-9


def _frozen(a: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    try:
        arr = np.array(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected numbers of shape {shape}, got {a!r}", name) from None
    if arr.shape != shape:
        raise InputError(f"{name}: expected shape {shape}, got {arr.shape}", name)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: expected finite numbers, got {arr.tolist()}", name)
    arr.setflags(write=False)
    return arr


def check_inertia(mass: float, inertia: np.ndarray, name: str) -> None:
    """A rigid body's inertia about its centre of mass ``(3, 3)`` [kg·m²]: symmetric, positive
    definite and its principal moments obeying the triangle inequality (zero for a massless link)."""
    if mass == 0.0:
        if np.any(inertia != 0):
            raise InputError(f"{name}.inertia: a massless link has no inertia (expected zeros, or a mass > 0)", name + ".inertia")
        return
    scale = float(np.max(np.abs(inertia)))
    if not np.allclose(inertia, inertia.T, rtol=0.0, atol=INERTIA_TOL * scale):
        raise InputError(f"{name}.inertia: expected a symmetric 3x3 matrix, got {inertia.tolist()}", name + ".inertia")
    if scale == 0.0:
        raise InputError(f"{name}.inertia: a link of mass {mass:g} kg with no inertia (expected a positive definite matrix)",
                         name + ".inertia")
    unit = inertia / scale                               # scaled: no overflow near 1e308
    mu = np.linalg.eigvalsh(0.5 * (unit + unit.T))
    said = ", ".join(f"{m * scale:.6g}" for m in mu)
    if not mu[0] > INERTIA_TOL:
        raise InputError(f"{name}.inertia: expected a positive definite matrix, its principal moments are {said} kg·m²",
                         name + ".inertia")
    if mu[0] + mu[1] < mu[2] * (1 - INERTIA_TOL):
        raise InputError(f"{name}.inertia: principal moments {said} kg·m² break the triangle inequality (expected "
                         "I1 + I2 >= I3: no rigid body has them)", name + ".inertia")


@dataclass(frozen=True, eq=False)
class LinkInertia:
    """One link's rigid-body inertia: ``mass`` [kg] (≥ 0), ``com (3,)`` [m] its centre of mass and
    ``inertia (3, 3)`` [kg·m²] about the centre of mass, both in the link's frame (DH frame k)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    name: str = "link"

    def __post_init__(self) -> None:
        m = self.mass
        if isinstance(m, bool) or not isinstance(m, (int, float, np.floating, np.integer)) or not math.isfinite(m):
            raise InputError(f"{self.name}.mass: expected a finite number of kg, got {m!r}", self.name + ".mass")
        if m < 0:
            raise InputError(f"{self.name}.mass: expected a mass >= 0 kg, got {m}", self.name + ".mass")
        object.__setattr__(self, "mass", float(m))
        object.__setattr__(self, "com", _frozen(self.com, (3,), self.name + ".com"))
        inertia = self.inertia
        if np.shape(inertia) == (3,):          # principal moments about the link frame's axes
            inertia = np.diag(np.asarray(inertia, dtype=np.float64))
        object.__setattr__(self, "inertia", _frozen(inertia, (3, 3), self.name + ".inertia"))
        check_inertia(self.mass, self.inertia, self.name)


def _per_joint(x: Any, name: str, *, positive: bool = False, allow_inf: bool = False) -> np.ndarray:
    """A per-joint vector ``(6,)`` (a scalar applies to every joint), ≥ 0 (> 0 with ``positive``)."""
    try:
        v = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number or 6 numbers, got {x!r}", name) from None
    v = np.full(6, float(v)) if v.ndim == 0 else v
    if v.shape != (6,):
        raise InputError(f"{name}: expected a number or 6 numbers (one per joint), got shape {v.shape}", name)
    ok = ~np.isnan(v) & (np.isfinite(v) | allow_inf)
    ok &= (v > 0) if positive else (v >= 0)
    if not np.all(ok):
        i = int(np.argmin(ok))
        rule = "> 0" if positive else ">= 0"
        raise InputError(f"{name}: joint {i + 1} has {v[i]}; expected a finite number {rule}", name)
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class DynamicsParams:
    """What the arm's dynamic model is built from.

    ``links``: 6 :class:`LinkInertia` (link k moves with joint k), or None to take them from the
    arm's URDF (its ``<inertial>`` elements). ``gravity (3,)`` [m/s²] in the world frame (zero for
    a space arm). Per joint ``(6,)``: ``armature`` [kg·m²] rotor inertia reflected to the joint,
    ``viscous`` [N·m·s/rad] and ``coulomb`` [N·m] friction, ``torque_max`` [N·m] the motor's limit
    (``inf``: none), ``brake_torque_max`` [N·m] what the brake holds (``inf``: no limit given).
    ``assumed``: the values are a plausible preset, not the arm's own (every output says so);
    ``source``: where they come from, in words."""

    links: tuple[LinkInertia, ...] | None = None
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    armature: Any = 0.0
    viscous: Any = 0.0
    coulomb: Any = 0.0
    torque_max: Any = math.inf
    brake_torque_max: Any = math.inf
    assumed: bool = False
    source: str = ""

    def __post_init__(self) -> None:
        if self.links is not None:
            links = tuple(self.links)
            if len(links) != 6 or not all(isinstance(x, LinkInertia) for x in links):
                raise InputError(f"links: expected 6 LinkInertia (one per joint), got {len(links)}", "links")
            object.__setattr__(self, "links", links)
        object.__setattr__(self, "gravity", _frozen(self.gravity, (3,), "gravity"))
        for name in ("armature", "viscous", "coulomb"):
            object.__setattr__(self, name, _per_joint(getattr(self, name), name))
        for name in ("torque_max", "brake_torque_max"):
            object.__setattr__(self, name, _per_joint(getattr(self, name), name, positive=True, allow_inf=True))

    @property
    def has_torque_limits(self) -> bool:
        """Any motor torque limit given."""
        return bool(np.any(np.isfinite(self.torque_max)))

    def limits(self, locked_joint: int | None) -> np.ndarray:
        """The torque limit of every joint ``(6,)`` [N·m] with ``locked_joint`` (1..6) held by its brake:
        the motors' :attr:`torque_max`, the locked joint's :attr:`brake_torque_max`."""
        out = np.array(self.torque_max, dtype=np.float64)
        if locked_joint is not None:
            out[locked_joint - 1] = self.brake_torque_max[locked_joint - 1]
        return out
