"""The tracking simulation of a plan (:func:`simulate`), after the paper's (Mu et al. 2016, Figs
13–15 and 19–21): the planned joint trajectory through the arm's multibody model, a PD controller
on each joint, and what the tool and the joints did.

* **Reference** between the plan's samples: the Taylor expansion from the earlier sample with its
  jerk (:mod:`.reference`), evaluated at each controller tick.
* **Controller**: zero-order hold at ``spec.control_period``; per joint
  ``τ = τ_ff + kp·(q_ref − q) + kd·(q̇_ref − q̇)``, ``kp = ω²·m_jj``, ``kd = 2ζω·m_jj`` with ``m_jj``
  the joint's largest diagonal inertia ``M(q)_jj`` (armature included) along the reference samples
  simulated (the locked arm's, equal to the full arm's diagonal, for ``post_failure``), or the
  spec's explicit gains. ``τ_ff`` (``spec.feedforward``) the RNEA of the reference, friction
  included (computed torque on the reference). ``spec.saturate`` clips at the motors' finite
  ``torque_max``.
* **Integrators**: semi-implicit Euler or RK4 at the fixed ``spec.step``, the torque held.
* **Scenarios**: ``post_failure`` — the locked arm (pinocchio's reduced model) from the first
  sample at or after ``t_fail`` (t = the trajectory's start when the joint is locked from the
  start), its exact state the reference's there. ``whole`` — all six joints servoed from the start
  on the full model; the **brake** engages when the *actual* failed joint reaches the seizure angle:
  when it crosses it (the step is redone up to the crossing, the secant's fraction of it, and the
  joint set at the angle), or when it comes within :data:`~.engine.ENGAGE_TOL` of it at or after
  ``t_fail`` (then held where it is). Engagement is a plastic impact (the joint's velocity to 0
  through the mass matrix, ``v⁺ = v⁻ − M⁻¹e_j (e_jᵀM⁻¹e_j)⁻¹ e_jᵀv⁻``, its impulse recorded), then
  the reduced model at the lock angle, so the joint never moves past the seizure angle. A joint
  locked from the start (``t_fail`` None) makes ``whole`` the same as ``post_failure``. A seizure
  at a time (``seize="at_time"``: the problem's ``mode = "at_time"``) engages at ``t_fail`` wherever
  the actual joint is then (no crossing test): the locked arm is then the reduced model at that
  actual angle, which may differ from the plan's.
* **Output**: one sample per controller tick (and the final state); the brake's torque is the full
  model's RNEA with the locked joint still under the actual motion and accelerations.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from planner.core.trajectory import JointTrajectory
from planner.problem.simulation import SimulationSpec
from robot.core.checks import check_joint_number
from robot.core.errors import InputError

from .engine import STEPS, Brake, Plant, run
from .reference import Ticks, first_locked, hold_locked, reference_at, tick_count
from .result import SimulationResult, reactions, tool_figures

if TYPE_CHECKING:
    from robot.dynamics import ArmDynamics

#: The gains' inertias are taken at no more than this many reference samples, evenly spread.
GAIN_SAMPLES = 200


def gains(dyn: "ArmDynamics", spec: SimulationSpec, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """PD gains ``kp`` [N·m/rad], ``kd`` [N·m·s/rad] ``(6,)``: the spec's own, or from its bandwidth
    ω and damping ζ and each joint's largest ``M_jj`` over the reference samples ``q (K, 6)``."""
    if spec.kp is not None and spec.kd is not None:
        return np.array(spec.kp, dtype=np.float64), np.array(spec.kd, dtype=np.float64)
    idx = np.unique(np.linspace(0, len(q) - 1, min(len(q), GAIN_SAMPLES)).round().astype(int))
    model, data = dyn.model, dyn.data
    m = np.zeros(6)
    for x in q[idx]:
        np.maximum(m, pin.crba(model, data, np.ascontiguousarray(x)).diagonal(), out=m)
    w, z = spec.bandwidth, spec.damping
    return w * w * m, 2.0 * z * w * m


def _plant(model: Any, cols: list[int], base: np.ndarray, kp: np.ndarray, kd: np.ndarray, lim: np.ndarray,
           dyn: "ArmDynamics") -> Plant:
    p = dyn.params
    b, c = np.asarray(p.viscous, dtype=np.float64)[cols], np.asarray(p.coulomb, dtype=np.float64)[cols]
    rubs = bool(np.any(b != 0) or np.any(c != 0))
    return Plant(model, model.createData(), cols, np.ascontiguousarray(base[:, cols]), kp[cols].copy(), kd[cols].copy(),
                 -lim[cols], lim[cols].copy(), b if rubs else None, c if rubs else None)


def _check(dyn: Any, reference: Any, spec: Any, joint: int, angle: float, t_fail: float | None) -> int:
    from robot.dynamics import ArmDynamics

    if not isinstance(dyn, ArmDynamics):
        raise InputError(f"dyn: expected a robot.dynamics.ArmDynamics, got {type(dyn).__name__}", "dyn")
    if not isinstance(reference, JointTrajectory) or len(reference) < 1:
        raise InputError("reference: expected a planner JointTrajectory with at least one sample", "reference")
    if not isinstance(spec, SimulationSpec):
        raise InputError(f"spec: expected a planner.problem.simulation.SimulationSpec, got {type(spec).__name__}", "spec")
    if not math.isfinite(angle):
        raise InputError(f"angle: expected a finite lock angle [rad], got {angle!r}", "angle")
    if t_fail is not None and not (math.isfinite(t_fail) and reference.t[0] <= t_fail <= reference.t[-1]):
        raise InputError(f"t_fail: expected a time within the reference [{reference.t[0]:g}, {reference.t[-1]:g}] s, "
                         f"got {t_fail!r}", "t_fail")
    return check_joint_number(joint)


def simulate(dyn: "ArmDynamics", reference: JointTrajectory, spec: SimulationSpec, *, joint: int, angle: float,
             t_fail: float | None, seize: str = "at_angle") -> SimulationResult:
    """Simulate ``reference`` (the plan's whole trajectory) tracked by ``dyn``'s arm under ``spec``,
    joint ``joint`` (1..6) seizing at ``angle`` [rad] at ``t_fail`` [s] (None: locked from the
    start); ``seize``: what makes the joint seize in the ``whole`` scenario, ``"at_angle"`` (the
    actual joint reaching ``angle``) or ``"at_time"`` (the clock reaching ``t_fail``). See the
    module docstring for the model, controller, brake and what is sampled."""
    wall0 = time.perf_counter()
    if seize not in ("at_angle", "at_time"):
        raise InputError(f"seize: expected 'at_angle' or 'at_time', got {seize!r}", "seize")
    j = _check(dyn, reference, spec, joint, float(angle), t_fail)
    c, angle = j - 1, float(angle)
    side = float(np.sign(reference.q[0, c] - angle))
    whole = spec.scenario == "whole" and t_fail is not None and side != 0.0
    k0 = 0 if whole else first_locked(reference, t_fail)
    t0, cp = float(reference.t[k0]), spec.control_period
    n = tick_count(float(reference.t[-1]) - t0, cp)
    ref = reference_at(reference, t0, n, cp)
    ref = hold_locked(ref, j, angle, t_fail if whole and t_fail is not None else -math.inf, side)
    kp, kd = gains(dyn, spec, reference.q[k0:])
    base = kp * ref.q + kd * ref.qd
    if spec.feedforward:
        base += dyn.rnea(ref.q, ref.qd, ref.qdd)
    tmax = np.asarray(dyn.params.torque_max, dtype=np.float64)
    lim = np.where(np.isfinite(tmax), tmax, np.inf) if spec.saturate else np.full(6, np.inf)
    ld, step, sub, h = dyn.lock(j, angle), STEPS[spec.integrator], spec.substeps, spec.step
    plants: list[Plant] = []
    engaged_at: float | None = t0
    impulse = 0.0
    if whole:
        full = _plant(dyn.model, list(range(6)), base, kp, kd, lim, dyn)
        q, v = reference.q[0].copy(), reference.qd[0].copy()
        brake = Brake(c, angle, side, float(t_fail), by_time=seize == "at_time")  # type: ignore[arg-type]
        plants.append(full)
        hit = run(full, q, v, 0, sub, h, step, brake, t0, cp)
        engaged_at = None
        if hit is not None:
            i, s = hit
            lock, impulse, rest = brake.engage(full, step, q, v, full.hist["tau"][i], h)
            engaged_at = t0 + i * cp + (s + 1) * h - rest
            ld = dyn.lock(j, lock) if lock != angle else ld
            red = _plant(ld.model, ld.free, base, kp, kd, lim, dyn)
            q5, v5, tau5 = q[ld.free], v[ld.free], full.hist["tau"][i][ld.free].copy()
            _finish_tick(red, q5, v5, tau5, rest, sub - s - 1, h, step)
            run(red, q5, v5, i + 1, sub, h, step)
            plants.append(red)
    else:
        red = _plant(ld.model, ld.free, base, kp, kd, lim, dyn)
        f = ld.free
        run(red, reference.q[k0, f].copy(), reference.qd[k0, f].copy(), 0, sub, h, step)
        plants.append(red)
    return _result(dyn, spec, j, ld.angle, t_fail, kp, kd, ref, plants, engaged_at, impulse, lim, wall0)


def _finish_tick(p: Plant, q: np.ndarray, v: np.ndarray, tau: np.ndarray, rest: float, steps: int, h: float,
                 step: Any) -> None:
    """The rest of the tick the brake engaged in, on the locked arm: ``rest`` [s] of the step, then
    ``steps`` whole steps, the tick's torque held."""
    tmp = np.empty(len(q))
    if rest > 0.0:
        step(p, q, v, tau, rest, tmp)
    for _ in range(steps):
        step(p, q, v, tau, h, tmp)


def _joined(plants: list[Plant], n: int, angle: float, c: int) -> dict[str, np.ndarray]:
    """The plants' histories as six-joint rows ``(n+1, 6)``; ``braked (n+1,)`` the rows of the locked arm."""
    out: dict[str, np.ndarray] = {k: np.zeros((n + 1, 6)) for k in ("q", "v", "a", "tau", "raw")}
    out["q"][:, c] = angle
    braked = np.zeros(n + 1, dtype=bool)
    for p in plants:
        rows = slice(p.first, p.last + 1)
        for k, a in p.hist.items():
            out[k][rows][:, p.cols] = a[rows]
        if len(p.cols) < 6:
            braked[rows] = True
    out["braked"] = braked
    return out


def _check_finite(spec: SimulationSpec, t: np.ndarray, *hist: np.ndarray) -> None:
    """Raise :class:`InputError` naming ``spec`` when the simulated state left the floats (an
    integration that diverged: gains too stiff for the step), at the first tick it did."""
    bad = ~np.all(np.isfinite(np.hstack(hist)) & (np.abs(np.hstack(hist)) < 1e150), axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise InputError(f"spec: the simulation diverged: the arm's state is no longer finite at t = {t[k]:.4g} s "
                         f"(the integration is unstable at a {1e3 * spec.step:g} ms step: the gains kp, kd, the "
                         "bandwidth or the joints' friction too stiff for it; expected a smaller step, or lower gains)",
                         "spec")


def _result(dyn: "ArmDynamics", spec: SimulationSpec, j: int, angle: float, t_fail: float | None, kp: np.ndarray,
            kd: np.ndarray, ref: Ticks, plants: list[Plant], engaged_at: float | None, impulse: float,
            lim: np.ndarray, wall0: float) -> SimulationResult:
    """Measure the simulated motion (see :class:`SimulationResult`)."""
    n, c = len(ref.t) - 1, j - 1
    h = _joined(plants, n, angle, c)
    q, v, a, braked = h["q"], h["v"], h["a"], h["braked"]
    _check_finite(spec, ref.t, q, v, a)
    torque = h["tau"]
    wrench, held = reactions(dyn, q, v, a)
    torque[braked, c] = held[braked, c]
    motor = np.ones((n + 1, 6), dtype=bool)
    motor[braked, c] = False
    peak = np.where(motor.any(axis=0), np.where(motor, np.abs(torque), 0.0).max(axis=0), np.nan)
    sat = (np.abs(h["raw"]) > lim) & motor
    sat[-1] = False  # the last tick's torque is never applied
    tool = tool_figures(dyn, q, v, ref.q, ref.qd)
    wall = time.perf_counter() - wall0
    dur = float(ref.t[-1] - ref.t[0])
    return SimulationResult(
        spec=spec, joint=j, lock_angle=angle, t_fail=t_fail, assumed=bool(dyn.params.assumed), kp=kp, kd=kd, t=ref.t,
        q=q, qd=v, qdd=a, q_ref=ref.q, qd_ref=ref.qd, joint_error=ref.q - q, torque=torque, braked=braked,
        base_wrench=wrench, max_position_error=float(tool["position_error"].max()),
        max_attitude_error=float(tool["attitude_error"].max()), torque_peak=peak,
        torque_limit=np.asarray(dyn.params.torque_max, dtype=np.float64).copy(),
        brake_peak=float(np.abs(torque[braked, c]).max()) if braked.any() else 0.0,
        brake_limit=float(dyn.params.brake_torque_max[c]), saturation_time=sat.sum(axis=0) * spec.control_period,
        engaged_at=engaged_at, brake_impulse=impulse, wall_time=wall, real_time_factor=dur / wall if wall > 0 else math.inf,
        **tool)
