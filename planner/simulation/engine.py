"""The integration loop: a fixed-step integrator (semi-implicit Euler or RK4) under a controller
whose torque is held over each of its periods (zero-order hold), on one pinocchio model at a time
(:class:`Plant`: the whole arm, or the arm with the failed joint held by its brake), and the brake
that switches from the one to the other (:class:`Brake`).

Lean by design: every array the loop touches is made before it, the per-step arithmetic writes
into them (``out=``), and pinocchio's ABA is called directly on the model's own data.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from robot.dynamics.model import COULOMB_SMOOTHING

#: The brake engages when the joint comes within this of the seizure angle [rad] (0.0057°) once its
#: reference has reached it, without crossing it (a joint converging onto the angle).
ENGAGE_TOL = 1e-4


@dataclass(eq=False)
class Plant:
    """One model the loop integrates: pinocchio ``model``/``data``, the six-joint columns ``cols`` of
    its joints, the controller's per-tick affine part ``base (N+1, n)`` (feed-forward plus ``kp·q_ref
    + kd·q̇_ref``), gains ``kp, kd (n,)``, clip bounds ``lo, hi (n,)`` [N·m], friction ``viscous``,
    ``coulomb (n,)`` (None: none). Its histories ``q, v, a, tau, raw (N+1, n)`` are filled for the
    ticks it ran, ``first``..``last``."""

    model: Any
    data: Any
    cols: list[int]
    base: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    viscous: np.ndarray | None = None
    coulomb: np.ndarray | None = None
    first: int = 0
    last: int = -1
    hist: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        shape = (len(self.base), len(self.cols))
        self.hist = {k: np.zeros(shape) for k in ("q", "v", "a", "tau", "raw")}
        self.scratch = tuple(np.zeros(len(self.cols)) for _ in range(4))
        self.clip = bool(np.any(np.isfinite(self.lo)) or np.any(np.isfinite(self.hi)))

        #: Joint accelerations (n,) under ``tau`` at ``q, v``: pinocchio's ABA itself, bound once, or
        #: with friction opposing (its sign smoothed).
        self.accel: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] = (
            functools.partial(pin.aba, self.model, self.data) if self.viscous is None or self.coulomb is None
            else self._rubbing)

    def _rubbing(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        b, c = self.viscous, self.coulomb
        assert b is not None and c is not None
        return pin.aba(self.model, self.data, q, v, tau - b * v - c * np.tanh(v / COULOMB_SMOOTHING))


Step = Callable[[Plant, np.ndarray, np.ndarray, np.ndarray, float, np.ndarray], np.ndarray]


def euler(p: Plant, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float, tmp: np.ndarray) -> np.ndarray:
    """One semi-implicit (symplectic) Euler step of ``h`` [s] in place: v += h·a(q, v); q += h·v.
    Returns a(q, v) at the step's start (friction taken at the step's end: :func:`_implicit_friction`)."""
    a = p.accel(q, v, tau)
    if p.viscous is not None and p.coulomb is not None:
        a = _implicit_friction(p, q, v, a, h)
    np.multiply(a, h, out=tmp)
    v += tmp
    np.multiply(v, h, out=tmp)
    q += tmp
    return a


def _implicit_friction(p: Plant, q: np.ndarray, v: np.ndarray, a: np.ndarray, h: float) -> np.ndarray:
    """The step's acceleration with friction taken at its end, linearized: ``(M + h·D)·a' = M·a``,
    ``D = ∂τ_f/∂q̇ (n,)`` (viscous ``b``, the smoothed Coulomb sign's slope ``c·sech²(q̇/ε)/ε``).
    Friction taken at the start is unstable once ``h·D`` passes ``2·M``: a joint of small inertia
    with any Coulomb friction (``ε`` = 1e-3 rad/s) would chatter, with large viscous friction diverge."""
    b, c = p.viscous, p.coulomb
    assert b is not None and c is not None
    slope = b + c / COULOMB_SMOOTHING * (1.0 - np.tanh(v / COULOMB_SMOOTHING) ** 2)
    if not np.any(slope > 0.0):
        return a
    M = pin.crba(p.model, p.data, q)
    M = np.triu(M) + np.triu(M, 1).T
    return np.asarray(np.linalg.solve(M + h * np.diag(slope), M @ a))


def rk4(p: Plant, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float, tmp: np.ndarray) -> np.ndarray:
    """One classical Runge–Kutta step of ``h`` [s] in place, ``tau`` held. Returns a at the start.
    The stages' velocities and the trial positions live in the plant's scratch arrays."""
    v2, v3, v4, x = p.scratch
    a1 = p.accel(q, v, tau)
    np.multiply(a1, 0.5 * h, out=v2)
    v2 += v
    np.multiply(v, 0.5 * h, out=x)
    x += q
    a2 = p.accel(x, v2, tau)
    np.multiply(a2, 0.5 * h, out=v3)
    v3 += v
    np.multiply(v2, 0.5 * h, out=x)
    x += q
    a3 = p.accel(x, v3, tau)
    np.multiply(a3, h, out=v4)
    v4 += v
    np.multiply(v3, h, out=x)
    x += q
    a4 = p.accel(x, v4, tau)
    q += _rk_sum(v, v2, v3, v4, h, x)      # q += h/6·(v + 2(v2 + v3) + v4)
    v += _rk_sum(a1, a2, a3, a4, h, x)     # v += h/6·(a1 + 2(a2 + a3) + a4)
    return a1


def _rk_sum(k1: np.ndarray, k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, h: float, out: np.ndarray) -> np.ndarray:
    """``h/6·(k1 + 2(k2 + k3) + k4)`` into ``out`` (returned): RK4's weighted sum of its stages."""
    np.add(k2, k3, out=out)
    out *= 2.0
    out += k1
    out += k4
    out *= h / 6.0
    return out


STEPS: dict[str, Step] = {"semi_implicit_euler": euler, "rk4": rk4}


@dataclass(eq=False)
class Brake:
    """The failed joint's brake in the ``whole`` scenario: column ``c`` (0-based), the seizure
    ``angle`` [rad], the ``side`` (±1) the joint starts on, and ``t_ref`` [s] when its reference
    reaches the angle. :meth:`hit` says it engages: the joint crossed the angle, or came within
    :data:`ENGAGE_TOL` of it at or after ``t_ref``; ``by_time``: at ``t_ref`` wherever it is (a
    seizure at a time)."""

    c: int
    angle: float
    side: float
    t_ref: float
    by_time: bool = False
    qp: np.ndarray = field(default_factory=lambda: np.zeros(6))
    vp: np.ndarray = field(default_factory=lambda: np.zeros(6))
    crossed: bool = False

    def before(self, q: np.ndarray, v: np.ndarray) -> None:
        """Keep the state before a step (to find where in it the joint crossed the angle)."""
        np.copyto(self.qp, q)
        np.copyto(self.vp, v)

    def hit(self, q: np.ndarray, t: float) -> bool:
        if self.by_time:
            self.crossed = False
            return t >= self.t_ref - 1e-12
        x = float(q[self.c])
        self.crossed = self.side * (x - self.angle) <= 0.0
        return self.crossed or (t >= self.t_ref and abs(x - self.angle) <= ENGAGE_TOL)

    def engage(self, full: Plant, step: Step, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float) -> tuple[float, float, float]:
        """Stop the joint: on a crossing, redo the step up to where it crossed (the fraction σ of
        ``h`` the secant through the step's ends gives) and set the joint at the angle; then the
        plastic impact ``v⁺ = v⁻ − M⁻¹e_j (e_jᵀM⁻¹e_j)⁻¹ e_jᵀv⁻``. Returns the lock angle [rad],
        the brake's impulse ``−(e_jᵀM⁻¹e_j)⁻¹ e_jᵀv⁻`` [N·m·s] and the step time left, (1 − σ)·h [s]."""
        c, rest, lock = self.c, 0.0, float(q[self.c])
        if self.crossed:
            x0, x1 = float(self.qp[c]), float(q[c])
            sigma = 1.0 if x1 == x0 else min(1.0, max(0.0, (self.angle - x0) / (x1 - x0)))
            np.copyto(q, self.qp)
            np.copyto(v, self.vp)
            if sigma > 0.0:
                step(full, q, v, tau, sigma * h, np.empty(6))
            q[c], lock, rest = self.angle, self.angle, (1.0 - sigma) * h
        M = pin.crba(full.model, full.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        w = np.linalg.solve(M, np.eye(6)[c])
        impulse = -float(v[c]) / float(w[c])
        v += w * impulse
        v[c] = 0.0
        return lock, impulse, rest


def run(p: Plant, q: np.ndarray, v: np.ndarray, i0: int, sub: int, h: float, step: Step,
        brake: Brake | None = None, t0: float = 0.0, period: float = 0.0) -> tuple[int, int] | None:
    """Ticks ``i0``.. of plant ``p`` from the state ``q, v`` (n,) (updated in place): at each tick
    record the state, the controller's torque (clipped), held over ``sub`` steps of ``h`` [s]. With
    a ``brake``: stop at the step where it engages, returning (tick, step in it); else None."""
    H = p.hist
    Qh, Vh, Ah, Th, Rh = H["q"], H["v"], H["a"], H["tau"], H["raw"]
    kp, kd, base, lo, hi, clip = p.kp, p.kd, p.base, p.lo, p.hi, p.clip
    t1, t2 = np.empty(len(q)), np.empty(len(q))
    n = len(base) - 1
    p.first = i0
    for i in range(i0, n + 1):
        p.last = i
        Qh[i] = q
        Vh[i] = v
        raw, tau = Rh[i], Th[i]
        np.multiply(kp, q, out=t1)
        np.multiply(kd, v, out=t2)
        np.subtract(base[i], t1, out=raw)
        raw -= t2
        if clip:
            np.minimum(raw, hi, out=tau)
            np.maximum(tau, lo, out=tau)
        else:
            tau[:] = raw
        if i == n:
            Ah[i] = p.accel(q, v, tau)
            break
        for s in range(sub):
            if brake is not None:
                brake.before(q, v)
            a = step(p, q, v, tau, h, t1)
            if s == 0:
                Ah[i] = a
            if brake is not None and brake.hit(q, t0 + i * period + (s + 1) * h):
                return i, s
    return None
