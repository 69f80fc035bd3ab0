"""Joint torque limits in the timing: what a call is given (:class:`TorqueLimits`), TOPP-RA's
torque constraint built from it, and the torques of a profile's samples for the check.

The torque of a path motion ``q = p(s)`` is ``τ = M(q)(p's̈ + p''ṡ²) + C(q, p')p'ṡ² + g(q) + τ_f(q̇)``:
TOPP-RA's second-order form in ``(s̈, ṡ²)`` for the rigid part (pinocchio's RNEA: its ``a``, ``b``,
``c`` from three calls per gridpoint). Friction is not of that form (viscous friction is linear
in ṡ, Coulomb's sign constant), so TOPP-RA sees the limits lowered by the most friction can take,
``b·v_max + c`` per joint (conservative); the check then recomputes the exact torques, friction
included, at every sample of every candidate, and a candidate that misses is repaired like any other
limit (from rest: stretched ``s(t/k)``, the rigid dynamic torques falling as 1/k²).

The locked joint's limit is its brake's holding torque: its motor is not moving it, but the brake
must hold what the motion loads it with (``τ`` of the full model with the locked joint still).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from robot.core.errors import InputError

#: ``(q, q̇, q̈) (N, 6) each -> τ (N, 6)`` [N·m].
InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
#: A limit this large or larger [N·m] is no limit (left out of TOPP-RA's rows).
NO_LIMIT = 1e12


@dataclass(frozen=True, eq=False)
class TorqueLimits:
    """What the timing needs to keep joint torques inside their limits: ``rigid`` the rigid-body
    inverse dynamics (no friction), ``friction`` ``q̇ (N, 6) -> τ_f (N, 6)``, ``limits (6,)`` [N·m]
    (``inf``: none; the locked joint's is its brake's)."""

    rigid: InverseDynamics
    friction: Callable[[np.ndarray], np.ndarray]
    limits: Any

    def __post_init__(self) -> None:
        lim = np.asarray(self.limits, dtype=np.float64)
        if lim.shape != (6,) or np.any(np.isnan(lim)) or np.any(lim <= 0):
            raise InputError(f"torque.limits: expected 6 limits > 0 N·m (inf: none), got {np.asarray(self.limits).tolist()}",
                             "torque")
        lim = lim.copy()
        lim.setflags(write=False)
        object.__setattr__(self, "limits", lim)
        if not callable(self.rigid) or not callable(self.friction):
            raise InputError("torque: expected callables rigid(q, qd, qdd) and friction(qd)", "torque")

    def torques(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Torques with friction ``(N, 6)`` [N·m] of six-joint states ``(N, 6)``."""
        return self.rigid(q, qd, qdd) + self.friction(qd)


def friction_bound(torque: TorqueLimits, v_max: np.ndarray) -> np.ndarray:
    """The most friction can take of each joint's torque ``(6,)`` [N·m] at speeds up to ``v_max (6,)``
    (friction grows with speed: ``b·v + c``)."""
    return np.abs(torque.friction(np.asarray(v_max, dtype=np.float64)[None]))[0]


def toppra_torque_constraint(torque: TorqueLimits, path: Any, limits: np.ndarray, scale: float = 1.0) -> Any:
    """TOPP-RA's second-order constraint ``-L ≤ τ_rigid ≤ L`` on the free joints' path (``path.free``,
    ``path.first`` the full joint vector), ``limits (6,)`` [N·m] already lowered for friction, each
    multiplied by ``scale``; joints without a limit are left out."""
    import toppra.constraint as tcon

    rows = [k for k in range(6) if limits[k] < NO_LIMIT]
    free = list(path.free)
    base = np.asarray(path.first, dtype=np.float64)
    eye = np.eye(6)[rows]
    F = np.vstack([eye, -eye])
    g = np.concatenate([limits[rows], limits[rows]]) * scale

    def inv_dyn(q5: np.ndarray, v5: np.ndarray, a5: np.ndarray) -> np.ndarray:
        q, v, a = base.copy(), np.zeros(6), np.zeros(6)
        q[free], v[free], a[free] = q5, v5, a5
        return np.asarray(torque.rigid(q[None], v[None], a[None]))[0]

    return tcon.SecondOrderConstraint(inv_dyn, lambda _q: F, lambda _q: g, dof=len(free),
                                      discretization_scheme=tcon.DiscretizationType.Interpolation)


def sample_torques(torque: TorqueLimits, path: Any, p: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Torques at samples of the free joints ``p, q̇, q̈ (N, nf)``: the whole ``(N, 6)`` with friction
    and the static part ``(N, 6)`` (the rigid torque at rest, ``g(q)``)."""
    free = list(path.free)
    n = len(p)
    Q = np.empty((n, 6))
    Q[:] = path.first
    Q[:, free] = p
    V, A = np.zeros((n, 6)), np.zeros((n, 6))
    V[:, free], A[:, free] = qd, qdd
    tau = torque.torques(Q, V, A)
    static = torque.rigid(Q, np.zeros((n, 6)), np.zeros((n, 6)))
    return tau, static


def torque_ratios(tau: np.ndarray, static: np.ndarray, limits: np.ndarray) -> tuple[float, float]:
    """``(max |τ|/L, the stretch² the dynamic part needs)`` over samples and joints: the second is
    ``max |τ − g|/(L − |g|)`` (inf where the static torque alone reaches the limit)."""
    if len(tau) == 0:
        return 0.0, 0.0
    lim = np.where(np.isfinite(limits), limits, np.inf)
    r = float(np.max(np.abs(tau) / lim))
    room = lim - np.abs(static)
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.where(room > 0, np.abs(tau - static) / room, np.inf)
    need = np.where(np.isfinite(lim), need, 0.0)
    return r, float(np.max(need))


def friction_speed_caps(torque: TorqueLimits, v_max: np.ndarray, moving: np.ndarray,
                        static: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """Each joint's speed cap ``(6,)`` [rad/s]: where friction at ``v_max`` would leave TOPP-RA's
    lowered limit at or below the largest static load ``static (6,)`` [N·m] along the path (zeros:
    none) — no rest on the path would be feasible for it — the speed at which friction takes half of
    what the static load and Coulomb friction leave; and why a ``moving (6,)`` joint cannot move at
    all ("" if every one can): its Coulomb friction alone takes its whole limit. Friction is
    ``b·|v| + c`` (read off at 1 and 2 rad/s, where the smoothed sign is 1)."""
    lim = np.asarray(torque.limits, dtype=np.float64)
    g = np.zeros(6) if static is None else np.abs(np.asarray(static, dtype=np.float64))
    f1 = friction_bound(torque, np.ones(6))
    b = np.maximum(friction_bound(torque, np.full(6, 2.0)) - f1, 0.0)
    c = np.maximum(f1 - b, 0.0)
    caps = np.asarray(v_max, dtype=np.float64).copy()
    for k in range(6):
        if not np.isfinite(lim[k]) or lim[k] - friction_bound(torque, caps)[k] > g[k]:
            continue
        if c[k] >= lim[k]:
            if moving[k]:
                return caps, (f"joint {k + 1}'s Coulomb friction {c[k]:.6g} N·m takes all of its torque limit "
                              f"{lim[k]:.6g} N·m: it cannot move")
            continue
        room = lim[k] - c[k] - g[k] if lim[k] - c[k] > g[k] else lim[k] - c[k]
        if b[k] > 0:
            caps[k] = min(caps[k], 0.5 * room / b[k])
    return caps, ""


def static_peak(torque: TorqueLimits, path: Any, n: int = 200) -> np.ndarray:
    """The largest static load ``|g(q)| (6,)`` [N·m] at ``n`` points along the path and its waypoints."""
    free = list(path.free)
    pts = [path.waypoints[:, free]]
    if path.length > 0:
        pts.append(np.asarray(path(np.linspace(0.0, path.length, n)))[:, free])
    p = np.vstack(pts)
    _, g = sample_torques(torque, path, p, np.zeros_like(p), np.zeros_like(p))
    return np.asarray(np.abs(g).max(axis=0))


def rest_torque_error(torque: TorqueLimits, path: Any, start_speed: float) -> str:
    """Why the torque at the path's start (at ``start_speed`` [rad/s] along it, else at rest) or at
    its end (at rest) is above a limit, whatever the timing ("" if it is not): the static load
    ``g(q)`` a motor or the locked joint's brake must hold there."""
    nf = len(path.free)
    v, a = np.zeros((2, nf)), np.zeros((2, nf))
    if path.length > 0:         # a path of no length has no derivatives (and no start speed: the timing says so)
        _, p1, p2, _ = path.free_derivatives(np.array([0.0]))
        v[0], a[0] = p1[0] * start_speed, p2[0] * start_speed ** 2
    p = np.vstack([path.first[list(path.free)], path.last[list(path.free)]])
    tau, _ = sample_torques(torque, path, p, v, a)
    lim = np.where(np.isfinite(torque.limits), torque.limits, np.inf)
    r = np.abs(tau) / lim
    i, k = np.unravel_index(int(np.argmax(r)), r.shape)
    if r[i, k] <= 1.0 + 1e-9:
        return ""
    who = "brake" if path.locked_joint == k + 1 else "motor"
    where = ("at the path's start" + (f" at {start_speed:g} rad/s" if start_speed > 0 else ", at rest")) if i == 0 \
        else "at the path's end, at rest"
    return (f"joint {k + 1}'s {who} must hold {abs(tau[i, k]):.6g} N·m {where}, above its limit "
            f"{lim[k]:.6g} N·m (x{r[i, k]:.4f}): no timing of this path keeps its torques")
