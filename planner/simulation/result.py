"""What a tracking simulation measured (:class:`SimulationResult`, data only) and the figures of it
that plan.json keeps (:meth:`SimulationResult.to_dict`); :func:`measure` derives the tool's errors
and speeds, the brake's torque and the base's reaction from the simulated joint motion."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from planner.problem.simulation import SimulationSpec
from robot.model.spatial import rotation_angle

if TYPE_CHECKING:
    from robot.dynamics import ArmDynamics


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated tracking of a plan, sampled at each controller tick ``t (K,)`` [s].

    Joints ``(K, 6)``: ``q``, ``qd``, ``qdd`` actual [rad, rad/s, rad/s²]; ``q_ref``, ``qd_ref`` the
    reference; ``joint_error`` = q_ref − q [rad]; ``torque`` [N·m] the controller's (clipped) torque
    held from that tick, the locked column the brake's torque where ``braked (K,)``. Tool ``(K,)``:
    ``position_error`` [m] and ``attitude_error`` [rad] (actual vs reference FK), ``tool_speed`` and
    ``tool_speed_ref`` [m/s], ``tool_rate`` and ``tool_rate_ref`` [rad/s]; ``base_wrench (K, 6)``
    [N, N·m] what the arm exerts on its base (world frame, moment about the origin).

    Figures: ``max_position_error`` [m], ``max_attitude_error`` [rad]; ``torque_peak (6,)`` each
    motor's peak |τ| [N·m] (NaN for a joint whose motor never drove it) against ``torque_limit (6,)``
    (the motors' ``torque_max``, inf when none); ``brake_peak`` [N·m] against ``brake_limit``;
    ``saturation_time (6,)`` [s] each motor spent clipped; ``engaged_at`` [s] when the brake held
    (None: never), ``brake_impulse`` [N·m·s] of its engagement (0 when it held from the start);
    ``wall_time`` [s] of the whole :func:`~planner.simulation.simulate` call and
    ``real_time_factor`` (simulated s ÷ wall s). The settings: ``spec``, ``kp``, ``kd (6,)`` used,
    ``joint`` (1..6) and ``lock_angle`` [rad] where the brake holds, ``t_fail`` [s] (None: locked
    from the start), ``assumed`` (the dynamics' numbers are assumed)."""

    spec: SimulationSpec
    joint: int
    lock_angle: float
    t_fail: float | None
    assumed: bool
    kp: np.ndarray
    kd: np.ndarray
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    joint_error: np.ndarray
    torque: np.ndarray
    braked: np.ndarray
    position_error: np.ndarray
    attitude_error: np.ndarray
    tool_speed: np.ndarray
    tool_speed_ref: np.ndarray
    tool_rate: np.ndarray
    tool_rate_ref: np.ndarray
    base_wrench: np.ndarray
    max_position_error: float
    max_attitude_error: float
    torque_peak: np.ndarray
    torque_limit: np.ndarray
    brake_peak: float
    brake_limit: float
    saturation_time: np.ndarray
    engaged_at: float | None
    brake_impulse: float
    wall_time: float
    real_time_factor: float

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def to_dict(self) -> dict[str, Any]:
        """The figures for plan.json's ``simulation`` block (no per-sample arrays); SI, units in the keys."""
        s = self.spec
        jerr = np.abs(self.joint_error).max(axis=0) if len(self.t) else np.zeros(6)
        peak = np.abs(self.base_wrench).max(axis=0) if len(self.t) else np.zeros(6)
        ratio = [None if not (math.isfinite(lim) and math.isfinite(p)) else p / lim
                 for p, lim in zip(self.torque_peak.tolist(), self.torque_limit.tolist(), strict=True)]
        return {
            "assumed": self.assumed, "scenario": s.scenario, "integrator": s.integrator, "step_s": s.step,
            "control_period_s": s.control_period, "feedforward": s.feedforward, "saturate": s.saturate,
            "gains_from": "explicit" if s.kp is not None else "bandwidth", "bandwidth_rad_s": s.bandwidth,
            "damping": s.damping, "kp_Nm_rad": self.kp.tolist(), "kd_Nms_rad": self.kd.tolist(),
            "locked_joint": self.joint, "lock_angle_rad": self.lock_angle, "t_fail_s": self.t_fail,
            "t_start_s": float(self.t[0]), "t_end_s": float(self.t[-1]), "samples": len(self.t),
            "max_position_error_m": self.max_position_error, "max_attitude_error_rad": self.max_attitude_error,
            "max_joint_error_rad": jerr.tolist(), "torque_peak_Nm": _finite(self.torque_peak),
            "torque_limit_Nm": _finite(self.torque_limit), "torque_peak_over_limit": ratio,
            "brake_peak_Nm": self.brake_peak, "brake_limit_Nm": _finite(np.array([self.brake_limit]))[0],
            "brake_engaged_s": self.engaged_at, "brake_impulse_Nms": self.brake_impulse,
            "saturation_time_s": self.saturation_time.tolist(),
            "max_tool_speed_m_s": float(self.tool_speed.max()), "max_tool_rate_rad_s": float(self.tool_rate.max()),
            "max_base_force_N": float(np.linalg.norm(self.base_wrench[:, :3], axis=1).max()),
            "max_base_moment_Nm": float(np.linalg.norm(self.base_wrench[:, 3:], axis=1).max()),
            "max_base_wrench": peak.tolist(), "wall_time_s": self.wall_time, "real_time_factor": self.real_time_factor,
        }


def _finite(x: np.ndarray) -> list[float | None]:
    """Numbers as a list, NaN and inf as None (strict JSON)."""
    return [float(v) if math.isfinite(v) else None for v in np.asarray(x, dtype=np.float64).tolist()]


def tool_figures(dyn: "ArmDynamics", q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray,
                 qd_ref: np.ndarray) -> dict[str, np.ndarray]:
    """The tool's errors and speeds ``(K,)`` from the actual and reference joints ``(K, 6)``."""
    arm = dyn.arm
    T, Tr = arm.fk(q), arm.fk(q_ref)
    J, Jr = arm.jacobian(q), arm.jacobian(q_ref)
    tw, twr = np.einsum("kij,kj->ki", J, qd), np.einsum("kij,kj->ki", Jr, qd_ref)
    return {"position_error": np.linalg.norm(T[:, :3, 3] - Tr[:, :3, 3], axis=1),
            "attitude_error": np.asarray(rotation_angle(Tr, T), dtype=np.float64).reshape(len(q)),
            "tool_speed": np.linalg.norm(tw[:, :3], axis=1), "tool_speed_ref": np.linalg.norm(twr[:, :3], axis=1),
            "tool_rate": np.linalg.norm(tw[:, 3:], axis=1), "tool_rate_ref": np.linalg.norm(twr[:, 3:], axis=1)}


def reactions(dyn: "ArmDynamics", q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The base's reaction wrench ``(K, 6)`` [N, N·m] (:meth:`~robot.dynamics.ArmDynamics.base_wrench`)
    and the joint torques ``(K, 6)`` [N·m] without friction (pinocchio's RNEA) of the actual motion
    ``(K, 6)``, in one pass. A locked joint's column (its velocity and acceleration 0) is the
    brake's torque: the full model's RNEA with the joint still, as
    :meth:`~robot.dynamics.LockedDynamics.rnea` gives it (friction, with q̇ = 0, adds nothing)."""
    model, data = dyn.model, dyn.data
    n = len(q)
    tau, f, R, p = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 3, 3)), np.empty((n, 3))
    for i in range(n):
        tau[i] = pin.rnea(model, data, q[i], qd[i], qdd[i])
        f[i] = data.f[1].vector            # what the base applies to link 1, in joint 1's frame
        M = data.oMi[1]
        R[i], p[i] = M.rotation, M.translation
    lin = np.einsum("kij,kj->ki", R, f[:, :3])
    ang = np.einsum("kij,kj->ki", R, f[:, 3:]) + np.cross(p, lin)
    return -np.hstack([lin, ang]), tau
