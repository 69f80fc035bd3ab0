"""Making an :class:`~robot.dynamics.model.ArmDynamics`: the links' inertias from the problem's
numbers or from the arm's URDF (pinocchio's URDF loader; each link's inertia, with everything
fixed to it, moved into the arm's DH frame), then the checks that a physical arm passes — centres
of mass on their links, every joint moving some inertia."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from robot.core.errors import InputError

from .model import ArmDynamics
from .params import DynamicsParams, LinkInertia, check_inertia

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

#: A centre of mass farther than this from its link's DH segment [m] (at least) is refused: more
#: than the arm's reach away, it is a unit slip (mm for m), not a link.
MIN_COM_REACH = 0.1


def links_from_urdf(arm: "Kinematics") -> tuple[LinkInertia, ...]:
    """The six links' inertias from the ``<inertial>`` elements of the arm's URDF, as pinocchio's
    loader gathers them (links fixed to a chain link count with it; links behind joints off the
    chain, e.g. gripper fingers, count with their parent at q = 0), in the arm's DH frames."""
    chain = arm.urdf
    if chain is None:
        raise InputError(f"{arm.name}: no link inertias (expected [robot.dynamics] links, a preset, or an arm read from a URDF "
                         "with <inertial> elements)", "links")
    try:
        model = pin.buildModelFromUrdf(chain.path)
    except (RuntimeError, ValueError) as exc:
        raise InputError(f"{chain.path}: pinocchio cannot read it for dynamics: {exc}", "links") from None
    names = [j.name for j in chain.joints]
    missing = [n for n in names if not model.existJointName(n)]
    if missing:  # pragma: no cover - the same file the arm was read from
        raise InputError(f"{chain.path}: pinocchio's model has no joint {missing[0]!r}", "links")
    keep = {model.getJointId(n) for n in names}
    lock = [j for j in range(1, model.njoints) if j not in keep]
    if lock:
        model = pin.buildReducedModel(model, lock, pin.neutral(model))
    off = arm.urdf_offsets
    out = []
    for k, n in enumerate(names):
        inert = model.inertias[model.getJointId(n)]
        R, p = off[k + 1][:3, :3], off[k + 1][:3, 3]
        out.append(LinkInertia(float(inert.mass), R @ inert.lever + p, R @ inert.inertia @ R.T, f"link{k + 1}"))
    if not sum(x.mass for x in out) > 0:
        raise InputError(f"{chain.path}: the chain's links have no <inertial> elements (expected mass and inertia for "
                         "dynamics, or [robot.dynamics] links in the problem file)", "links")
    return tuple(out)


def _check_coms(arm: "Kinematics", links: tuple[LinkInertia, ...]) -> None:
    """Every centre of mass within the arm's reach (at least :data:`MIN_COM_REACH`) of its link, at
    q = 0: link k runs from a point on joint k's axis near the arm to one on joint k+1's (the tool
    point for link 6; :attr:`Kinematics.near_points`, which stay near the arm where a calibrated
    arm's DH origins lie far out along nearly parallel axes)."""
    far = max(MIN_COM_REACH, arm.reach)
    F = arm.link_frames(np.zeros(6))
    ends = np.vstack([arm.near_points[0], arm.fk(np.zeros(6))[:3, 3]])
    for k, L in enumerate(links):
        a, b = ends[k], ends[k + 1]
        p = F[k + 1, :3, :3] @ L.com + F[k + 1, :3, 3]
        ab = b - a
        n2 = float(ab @ ab)
        t = 0.0 if n2 == 0 else min(1.0, max(0.0, float((p - a) @ ab) / n2))
        gap = float(np.linalg.norm(p - a - t * ab))
        if L.mass > 0 and gap > far:
            raise InputError(f"{L.name}.com: the centre of mass {L.com.tolist()} m lies {gap:.4g} m from the link "
                             f"(expected within the arm's reach, {far:.4g} m, in metres in DH frame {k + 1})", L.name + ".com")


def _check_moving(dyn: ArmDynamics) -> None:
    """Every joint moves some inertia: the joint-space inertia is positive definite at q = 0 and at
    random joint angles."""
    Q = np.vstack([np.zeros(6), np.random.default_rng(7).uniform(-math.pi, math.pi, (4, 6))])
    for q in Q:
        M = dyn.mass_matrix(q)
        w = np.linalg.eigvalsh(M)
        if not w[0] > 1e-12 * max(1.0, float(w[-1])):
            diag = np.diag(M)
            k = int(np.argmin(diag))
            raise InputError(f"links: the arm's inertia matrix is singular at q = {np.round(np.degrees(q), 3).tolist()}°: "
                             f"joint {k + 1} moves (almost) no inertia (expected a mass on link {k + 1} or beyond it, or a "
                             "rotor inertia armature_kg_m2)", "links")


def dynamics_of(arm: "Kinematics", params: DynamicsParams) -> ArmDynamics:
    """The dynamic model of ``arm`` with ``params``; its links from ``params.links`` or, when
    None, the arm's URDF. Raises :class:`InputError` naming the field that is wrong."""
    if not isinstance(params, DynamicsParams):
        raise InputError(f"params: expected DynamicsParams, got {type(params).__name__}", "params")
    links = params.links if params.links is not None else links_from_urdf(arm)
    for L in links:
        check_inertia(L.mass, L.inertia, L.name)
    _check_coms(arm, links)
    dyn = ArmDynamics(arm, params, links)
    _check_moving(dyn)
    gap = float(np.abs(dyn.tool_pose(np.zeros(6)) - arm.fk(np.zeros(6))).max())
    if not gap <= 1e-9:  # pragma: no cover - built from the same table
        raise InputError(f"{arm.name}: the dynamic model's FK misses the arm's by {gap:.3g}", "links")
    return dyn
