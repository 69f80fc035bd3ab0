"""Inertias when the arm's own are not known: :func:`uniform_links` (each link a uniform solid
cylinder along its DH segment, or a solid sphere where the segment has no length) and the
:data:`PAPER` preset, the paper arm's assumed values.

The paper (Mu et al., 2016) prints no masses, inertias or torque limits: its simulation used the
arm's CAD model, which is not published. :func:`paper_dynamics` is therefore an assumption — a 2 m
space arm of carbon-fibre booms (radius 6 cm) with motor housings at the joints — and every
output built on it says **assumed**. The masses: 6, 14, 5, 10, 4 and 3 kg for links 1–6 (42 kg,
the order of a small free-flying servicer's arm); torque limits 120 N·m on joints 1–3 and 40 N·m
on the wrist; brakes holding 150 and 50 N·m; no gravity (in orbit); no rotor inertia or friction.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.core.errors import InputError

from .params import DynamicsParams, LinkInertia

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

#: The paper arm's assumed masses [kg], link 1..6.
PAPER_MASSES = (6.0, 14.0, 5.0, 10.0, 4.0, 3.0)
#: Its assumed torque limits [N·m] and brakes' holding torques [N·m], joint 1..6.
PAPER_TORQUE_MAX = (120.0, 120.0, 120.0, 40.0, 40.0, 40.0)
PAPER_BRAKE_MAX = (150.0, 150.0, 150.0, 50.0, 50.0, 50.0)
#: A boom's radius and a joint housing's radius [m].
PAPER_RADIUS = 0.06
HOUSING_RADIUS = 0.08
#: A DH segment shorter than this [m] is a joint housing (a sphere), not a boom.
SHORT = 1e-6


def _segment(arm: "Kinematics", k: int) -> np.ndarray:
    """Link k's segment in DH frame k (k = 0..5): from frame k−1's origin to frame k's, ``(3,)``
    (the vector from the origin back to frame k−1's origin, negated)."""
    a, al, d = arm.dh.a[k], arm.dh.alpha[k], arm.dh.d[k]
    return np.array([a, d * math.sin(al), d * math.cos(al)])


def uniform_links(arm: "Kinematics", masses: Sequence[float], radius: float = PAPER_RADIUS,
                  housing_radius: float = HOUSING_RADIUS) -> tuple[LinkInertia, ...]:
    """Six links of ``masses`` [kg], each a uniform solid cylinder of ``radius`` [m] along its DH
    segment (centre of mass at the segment's middle), or a solid sphere of ``housing_radius`` [m]
    at the frame's origin where the segment is shorter than :data:`SHORT`."""
    if len(masses) != 6:
        raise InputError(f"masses: expected 6 link masses [kg], got {len(masses)}", "masses")
    for nm, r in (("radius", radius), ("housing_radius", housing_radius)):
        if not (isinstance(r, (int, float)) and math.isfinite(r) and r > 0):
            raise InputError(f"{nm}: expected a radius > 0 m, got {r!r}", nm)
    out = []
    for k, m in enumerate(masses):
        seg = _segment(arm, k)
        L = float(np.linalg.norm(seg))
        name = f"link{k + 1}"
        if L < SHORT:
            out.append(LinkInertia(float(m), np.zeros(3), np.eye(3) * 0.4 * m * housing_radius ** 2, name))
            continue
        u = seg / L
        axial, transverse = 0.5 * m * radius ** 2, m * (3 * radius ** 2 + L ** 2) / 12.0
        inertia = axial * np.outer(u, u) + transverse * (np.eye(3) - np.outer(u, u))
        out.append(LinkInertia(float(m), -0.5 * seg, inertia, name))
    return tuple(out)


def paper_dynamics(arm: "Kinematics", **overrides: Any) -> DynamicsParams:
    """The paper arm's assumed dynamics (see the module docstring) on ``arm``'s DH table; any field
    of :class:`DynamicsParams` can be overridden (``gravity``, ``torque_max`` …)."""
    kw: dict[str, Any] = dict(
        links=uniform_links(arm, PAPER_MASSES), gravity=np.zeros(3), torque_max=PAPER_TORQUE_MAX,
        brake_torque_max=PAPER_BRAKE_MAX, assumed=True,
        source="assumed (the paper prints no masses): uniform carbon-fibre booms of 6 cm radius and joint housings, "
               "links 6/14/5/10/4/3 kg")
    kw.update(overrides)
    return DynamicsParams(**kw)


#: The named presets of ``[robot.dynamics] preset``.
PRESETS = {"paper": paper_dynamics}
