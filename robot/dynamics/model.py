"""The arm's rigid-body dynamics with pinocchio: :class:`ArmDynamics` (all six joints) and
:class:`LockedDynamics` (one joint held by its brake: pinocchio's reduced model at the lock angle).

The model is built joint by joint from the arm's DH table, so its kinematics are the arm's own
(FK equal to :meth:`Kinematics.fk` to rounding): joint k's placement is frame k−1's fixed part
``Tz(d)·Tx(a)·Rx(α)`` (the base transform for joint 1) times ``Rz(offset)``, and it turns about
its z axis (``JointModelRZ``) or about −z when it counts the other way (``direction = −1``). Link
k's inertia sits on joint k at the placement of DH frame k, tool-less. Rotor inertia is
pinocchio's ``armature`` (in RNEA, CRBA and ABA alike); friction, ``τ_f = b·q̇ + c·sign(q̇)``, is
added here (pinocchio's RNEA has none). Torques are per joint in N·m about the joint's positive
direction; arrays are indexed from 0, joints numbered 1..6 where a person names them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from robot.core.checks import check_joint_number
from robot.core.errors import InputError

from .params import DynamicsParams

if TYPE_CHECKING:
    from robot.model.kinematics import Kinematics

#: Coulomb friction's sign is smoothed as ``tanh(q̇ / COULOMB_SMOOTHING)`` in forward dynamics
#: (rad/s): a fixed-step integrator chatters on a discontinuous sign. Inverse dynamics (the torque a
#: motion needs) uses the exact sign.
COULOMB_SMOOTHING = 1e-3
#: FK of the built model must match the arm's to this [m, rad] (checked at build time).
FK_TOL = 1e-9


def _se3(T: np.ndarray) -> Any:
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _fixed_part(a: float, alpha: float, d: float) -> np.ndarray:
    """``Tz(d)·Tx(a)·Rx(α)`` (4, 4): DH frame k from joint k's rotated frame."""
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0, 0, a], [0, c, -s, 0], [0, s, c, d], [0, 0, 0, 1]])


def _rz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def build_model(arm: "Kinematics", params: DynamicsParams, links: Any) -> Any:
    """The pinocchio model of ``arm`` with ``links`` (6 :class:`LinkInertia` in DH frames) and
    ``params``' gravity and armature; a frame ``"tool"`` on joint 6 at the arm's tool."""
    dh = arm.dh
    model = pin.Model()
    model.name = arm.name
    parent, place, frame = 0, np.asarray(arm.base, dtype=np.float64), 0
    for k in range(6):
        joint = pin.JointModelRZ() if dh.direction[k] > 0 else pin.JointModelRevoluteUnaligned(np.array([0.0, 0.0, -1.0]))
        jid = model.addJoint(parent, joint, _se3(place @ _rz(dh.offset[k])), arm.joint_names[k])
        fixed = _fixed_part(dh.a[k], dh.alpha[k], dh.d[k])
        L = links[k]
        model.appendBodyToJoint(jid, pin.Inertia(L.mass, np.array(L.com), np.array(L.inertia)), _se3(fixed))
        frame = model.addBodyFrame(f"link{k + 1}", jid, _se3(fixed), model.addJointFrame(jid, frame))
        parent, place = jid, fixed
    model.addFrame(pin.Frame("tool", parent, frame, _se3(place @ np.asarray(arm.tool)), pin.FrameType.OP_FRAME), False)
    model.gravity = pin.Motion(np.asarray(params.gravity, dtype=np.float64), np.zeros(3))
    model.armature = np.asarray(params.armature, dtype=np.float64).copy()
    model.lowerPositionLimit = np.asarray(arm.q_min, dtype=np.float64).copy()
    model.upperPositionLimit = np.asarray(arm.q_max, dtype=np.float64).copy()
    return model


def _rows(x: Any, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.shape[-1:] != (n,) or a.ndim > 2:
        raise InputError(f"{name}: expected shape ({n},) or (N, {n}), got {a.shape}", name)
    return np.ascontiguousarray(a.reshape(-1, n))


@dataclass(frozen=True, eq=False)
class ArmDynamics:
    """Rigid-body dynamics of ``arm`` (6 joints) with ``params``; ``links`` the 6 inertias used (from
    ``params`` or the arm's URDF, in DH frames). Batched methods take ``(6,)`` or ``(N, 6)`` and
    return the same leading shape."""

    arm: "Kinematics"
    params: DynamicsParams
    links: tuple[Any, ...]

    @cached_property
    def model(self) -> Any:
        """The pinocchio model (built once; see the module docstring)."""
        return build_model(self.arm, self.params, self.links)

    @cached_property
    def data(self) -> Any:
        """pinocchio data of :attr:`model` (scratch; one per object: not for threads at once)."""
        return self.model.createData()

    # ------------------------------------------------------------------ inverse dynamics
    def friction(self, qd: np.ndarray, smooth: bool = False) -> np.ndarray:
        """Friction torque ``b·q̇ + c·sign(q̇)`` [N·m], ``(..., 6)``; ``smooth`` uses
        ``tanh(q̇/COULOMB_SMOOTHING)`` for the sign."""
        p = self.params
        sign = np.tanh(qd / COULOMB_SMOOTHING) if smooth else np.sign(qd)
        return p.viscous * qd + p.coulomb * sign

    def rnea(self, q: Any, qd: Any, qdd: Any, friction: bool = True) -> np.ndarray:
        """Joint torques [N·m] that move the arm with ``q, q̇, q̈``: ``M(q)q̈ + C(q, q̇)q̇ + g(q)``
        (armature included) plus friction; ``(6,)`` or ``(N, 6)`` each."""
        Q, V, A = (_rows(x, 6, nm) for x, nm in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
        out = np.empty_like(Q)
        m, d = self.model, self.data
        for i in range(len(Q)):
            out[i] = pin.rnea(m, d, Q[i], V[i], A[i])
        if friction:
            out += self.friction(V)
        return out.reshape(np.shape(q))

    def gravity(self, q: Any) -> np.ndarray:
        """The static torques [N·m] that hold the arm still at ``q`` (no friction): ``g(q)``."""
        Q = _rows(q, 6, "q")
        out = np.array([pin.computeGeneralizedGravity(self.model, self.data, x) for x in Q])
        return out.reshape(np.shape(q))

    def mass_matrix(self, q: Any) -> np.ndarray:
        """The joint-space inertia ``M(q)`` (armature included), ``(6, 6)`` or ``(N, 6, 6)`` [kg·m²]."""
        Q = _rows(q, 6, "q")
        out = np.empty((len(Q), 6, 6))
        for i, x in enumerate(Q):
            M = pin.crba(self.model, self.data, x)
            out[i] = np.triu(M) + np.triu(M, 1).T
        return out.reshape(np.shape(q)[:-1] + (6, 6))

    def base_wrench(self, q: Any, qd: Any, qdd: Any) -> np.ndarray:
        """The wrench the arm exerts on its base [N, N·m], ``(6,)`` or ``(N, 6)`` rows ``[f; n]``:
        in the world frame, the moment about the world origin. Gravity included (a spacecraft,
        without gravity, feels the motion's reaction alone)."""
        Q, V, A = (_rows(x, 6, nm) for x, nm in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
        out = np.empty_like(Q)
        m, d = self.model, self.data
        for i in range(len(Q)):
            pin.rnea(m, d, Q[i], V[i], A[i])
            f = d.oMi[1].act(d.f[1])       # what the base applies to link 1, in the world frame
            out[i, :3], out[i, 3:] = -f.linear, -f.angular
        return out.reshape(np.shape(q))

    # ------------------------------------------------------------------ forward dynamics
    def aba(self, q: Any, qd: Any, tau: Any) -> np.ndarray:
        """Joint accelerations [rad/s²] under torques ``tau`` [N·m] (friction, smoothed, opposing):
        ``(6,)`` or ``(N, 6)`` each."""
        Q, V, T = (_rows(x, 6, nm) for x, nm in ((q, "q"), (qd, "qd"), (tau, "tau")))
        T = T - self.friction(V, smooth=True)
        out = np.empty_like(Q)
        for i in range(len(Q)):
            out[i] = pin.aba(self.model, self.data, Q[i], V[i], T[i])
        return out.reshape(np.shape(q))

    # ------------------------------------------------------------------ kinematics (for checks)
    def tool_pose(self, q: Any) -> np.ndarray:
        """The tool frame's pose by pinocchio's own FK, ``(4, 4)`` or ``(N, 4, 4)``."""
        Q = _rows(q, 6, "q")
        fid = self.model.getFrameId("tool")
        out = np.empty((len(Q), 4, 4))
        for i, x in enumerate(Q):
            pin.framesForwardKinematics(self.model, self.data, x)
            out[i] = self.data.oMf[fid].homogeneous
        return out.reshape(np.shape(q)[:-1] + (4, 4))

    def lock(self, joint: int, angle: float) -> "LockedDynamics":
        """The arm with ``joint`` (1..6) held at ``angle`` [rad]: pinocchio's reduced model."""
        return LockedDynamics(self, check_joint_number(joint), float(angle))


@dataclass(frozen=True, eq=False)
class LockedDynamics:
    """The 5-DOF arm left when ``joint`` (1..6) is held at ``angle`` [rad] by its brake. Its
    :attr:`model` is ``pin.buildReducedModel`` of the full one; vectors are the 5 free joints in
    order (``free`` their 0-based indices in the 6)."""

    full: ArmDynamics
    joint: int
    angle: float

    @property
    def free(self) -> list[int]:
        return [k for k in range(6) if k != self.joint - 1]

    @cached_property
    def model(self) -> Any:
        q_ref = np.zeros(6)
        q_ref[self.joint - 1] = self.angle
        red = pin.buildReducedModel(self.full.model, [self.joint], q_ref)
        red.armature = np.asarray(self.full.params.armature, dtype=np.float64)[self.free].copy()
        return red

    @cached_property
    def data(self) -> Any:
        return self.model.createData()

    def expand(self, x5: Any, fill: float | None = None) -> np.ndarray:
        """Free-joint rows ``(..., 5)`` as 6-joint rows: the locked column the lock angle (``fill``
        None) or ``fill``."""
        x5 = np.asarray(x5, dtype=np.float64)
        out = np.full(x5.shape[:-1] + (6,), self.angle if fill is None else fill)
        out[..., self.free] = x5
        return out

    def aba(self, q5: np.ndarray, qd5: np.ndarray, tau5: np.ndarray) -> np.ndarray:
        """Free joints' accelerations ``(5,)`` under their torques ``(5,)`` (friction opposing, smoothed)."""
        p = self.full.params
        fr = p.viscous[self.free] * qd5 + p.coulomb[self.free] * np.tanh(qd5 / COULOMB_SMOOTHING)
        return pin.aba(self.model, self.data, q5, qd5, tau5 - fr)

    def rnea(self, q5: Any, qd5: Any, qdd5: Any) -> np.ndarray:
        """All six joints' torques ``(…, 6)`` [N·m] for a motion of the free joints: the motors' and,
        in the locked column, the brake's (the full model with the locked joint still, so the same
        numbers as the reduced model's RNEA on the free joints)."""
        fill = np.zeros(np.shape(q5)[:-1] + (6,))
        return self.full.rnea(self.expand(q5), self.expand(qd5, 0.0) + fill, self.expand(qdd5, 0.0))

    def holding_torque(self, q5: Any) -> float:
        """The brake's static holding torque [N·m] with the free joints at rest at ``q5 (5,)``: the
        locked joint's component of ``g(q)``."""
        return float(self.full.gravity(self.expand(q5))[self.joint - 1])
