"""Profiles of the path parameter ``s(t)`` [rad] over time [s]: a piecewise-constant-acceleration
reference (TOPP-RA's or the LP's), its moving average, one Ruckig 1-DOF profile, and a uniform
time scaling of any of them. Each evaluates ``(s, ṡ, s̈, s⃛)`` exactly at given times and lists its
``events``: the instants where ``s⃛`` may switch (between them ``s⃛`` is constant)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np

Side = Literal["left", "right"]
State = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class Profile(Protocol):
    """``s(t)`` on ``[0, end]`` [s]; at rest at the path's end from ``end`` on."""

    end: float

    def eval(self, t: np.ndarray, side: Side = "right") -> State:
        """``(s, ṡ, s̈, s⃛)`` at times ``t (K,)`` [s], each ``(K,)``; ``side``: the limit taken at an event."""
        ...

    def events(self) -> np.ndarray:
        """Instants in ``[0, end]`` [s] where ``s⃛`` may switch."""
        ...


@dataclass
class ReferenceProfile:
    """A reference ``s_r(t)`` (TOPP-RA's or the LP's): knots ``t`` [s], ``s`` [rad], ``v = ṡ``
    [rad/s] (each ``(n+1,)``) and the constant ``u = s̈`` [rad/s²] on each interval ``(n,)``."""

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    u: np.ndarray

    @property
    def duration(self) -> float:
        """Its end time [s]."""
        return float(self.t[-1])


class FilteredProfile:
    """Moving average (window ``tau`` [s]) of the reference, with a constant-speed prefix before
    t = 0 (``s_r = s_0 + v0·t``, ``s_0 = v0·(τ + τ₂)/2``) and rest at ``length`` after its end. It is
    C², and every jump of the reference's ``u`` becomes one ramp of jerk ``Δu/τ`` lasting exactly τ.

    ``tau2`` [s] (0: none): a second moving average, over τ₂ ≤ τ, of the first. The jerk becomes
    continuous (piecewise linear): each ramp's jerk rises and falls over τ₂, and where the intervals
    of the reference last longer than τ the gaps of zero jerk between consecutive ramps are filled
    (their jerk averaged over τ₂), so a ramp of ``u`` built from many jumps reads as one smooth jerk
    pulse, not a train of pulses. ``|s⃛|`` and ``|s̈|`` are averages of the first filter's, never
    above its largest; the motion lasts τ₂ longer."""

    def __init__(self, ref: ReferenceProfile, tau: float, v0: float, length: float, tau2: float = 0.0) -> None:
        self.tau, self.tau2, self.length = tau, tau2, length
        w = tau + tau2
        self.T0 = np.concatenate([[-w], ref.t])
        self.S0 = np.concatenate([[ref.s[0] - v0 * w], ref.s])
        self.V0 = np.concatenate([[v0], ref.v])
        self.U = np.concatenate([[0.0], ref.u, [0.0]])
        dt = np.diff(self.T0)
        S, V, U = self.S0[:-1], self.V0[:-1], self.U[:-1]
        # The two integrals as prefix sums carried in two doubles (hi + lo): the profile is their
        # second difference over windows of ~0.1 s divided by τ·τ₂, so a plain cumsum's round-off
        # (eps·|Q|, |Q| ~ s·T²/2) would come back as ~1e-12 rad of noise in s over a long motion.
        self.Ph, self.Pl = _prefix(*_two_prod(S, dt), V * dt ** 2 / 2 + U * dt ** 3 / 6)
        ph, pl = self.Ph[:-1], self.Pl[:-1]
        qh, qe = _two_prod(ph, dt)
        self.Qh, self.Ql = _prefix(qh, qe, pl * dt + S * dt ** 2 / 2 + V * dt ** 3 / 6 + U * dt ** 4 / 24)
        self.end = float(ref.t[-1] + w)

    def _ref(self, t: np.ndarray, shift: float, side: Side) -> tuple[np.ndarray, ...]:
        """At ``t - shift``: the double integral and the integral each as a large part (a prefix
        sum's leading double) and a small one, then the position, speed and acceleration. The offset
        from the knot is ``(t - knot) - shift``, not ``(t - shift) - knot``: a rounding of ``t - shift``
        differs from one sample to the next and would come back multiplied by 1/(τ·τ₂)."""
        i = np.clip(np.searchsorted(self.T0, t - shift, side=side) - 1, 0, len(self.T0) - 1)
        d = (t - self.T0[i]) - shift
        S, V, U = self.S0[i], self.V0[i], self.U[i]
        p_small = self.Pl[i] + (S + (V / 2 + U / 6 * d) * d) * d
        q_small = self.Ql[i] + (self.Ph[i] + self.Pl[i] + (S / 2 + (V / 6 + U / 24 * d) * d) * d) * d
        return self.Qh[i], q_small, self.Ph[i], p_small, S + (V + U / 2 * d) * d, V + U * d, U

    def eval(self, t: np.ndarray, side: Side = "right") -> State:
        t = np.asarray(t, dtype=np.float64)
        if self.tau2 > 0:
            a, b = self._ref(t, 0.0, side), self._ref(t, self.tau, side)
            c, e = self._ref(t, self.tau2, side), self._ref(t, self.tau + self.tau2, side)
            k = 1.0 / (self.tau * self.tau2)
            # large parts first (nearby prefix sums: their differences are exact), then the rest
            s, sd = (((a[m] - b[m]) - (c[m] - e[m]) + ((a[m + 1] - b[m + 1]) - (c[m + 1] - e[m + 1]))) * k
                     for m in (0, 2))
            sdd, sddd = ((a[m] - b[m] - c[m] + e[m]) * k for m in (4, 5))
        else:
            a, b = self._ref(t, 0.0, side), self._ref(t, self.tau, side)
            k = 1.0 / self.tau
            s = ((a[2] - b[2]) + (a[3] - b[3])) * k
            sd, sdd, sddd = ((a[m] - b[m]) * k for m in (4, 5, 6))
        s = np.clip(s, 0.0, self.length)
        sd = np.maximum(sd, 0.0)
        done = t >= self.end
        s[done], sd[done], sdd[done], sddd[done] = self.length, 0.0, 0.0, 0.0
        return s, sd, sdd, sddd

    def events(self) -> np.ndarray:
        shifts = (0.0, self.tau) if self.tau2 <= 0 else (0.0, self.tau, self.tau2, self.tau + self.tau2)
        e = np.concatenate([self.T0 + x for x in shifts])
        return e[(e >= 0) & (e <= self.end)]


def _two_prod(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``a·b`` as ``(p, e)`` with ``p + e`` exact (Dekker's product; no fma needed)."""
    p = a * b
    sa, sb = _SPLIT * a, _SPLIT * b
    ah, bh = sa - (sa - a), sb - (sb - b)
    al, bl = a - ah, b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _prefix(big: np.ndarray, err: np.ndarray, small: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The prefix sums ``[0, x₀, x₀ + x₁, …]`` of ``x = big + err + small`` as ``(hi, lo)``: ``hi``
    numpy's sequential cumsum of ``big``, ``lo`` every rounding it made (Knuth's two-sum) plus the
    cumsum of the small terms."""
    hi = np.concatenate([[0.0], np.cumsum(big)])
    prev, x, new = hi[:-1], big, hi[1:]
    bv = new - prev
    rounding = (prev - (new - bv)) + (x - bv)
    lo = np.concatenate([[0.0], np.cumsum(rounding + err + small)])
    return hi, lo


_SPLIT = 134217729.0  # 2**27 + 1


class RuckigProfile:
    """One Ruckig 1-DOF profile of s (seven constant-jerk phases), from ``ruckig.Profile``."""

    def __init__(self, profile: Any, length: float) -> None:
        self.length = length
        self.Tk = np.concatenate([[0.0], np.cumsum(profile.t)])
        self.J = np.asarray(profile.j, dtype=np.float64)
        self.A, self.V, self.P = (np.asarray(x, dtype=np.float64) for x in (profile.a, profile.v, profile.p))
        self.end = float(self.Tk[-1])

    def eval(self, t: np.ndarray, side: Side = "right") -> State:
        t = np.asarray(t, dtype=np.float64)
        i = np.clip(np.searchsorted(self.Tk, t, side=side) - 1, 0, 6)
        d = np.clip(t - self.Tk[i], 0.0, None)
        J, A, V, P = self.J[i], self.A[i], self.V[i], self.P[i]
        s = np.clip(P + (V + (A / 2 + J / 6 * d) * d) * d, 0.0, self.length)
        sd, sdd, sddd = np.maximum(V + (A + J / 2 * d) * d, 0.0), A + J * d, J.copy()
        done = t >= self.end
        s[done], sd[done], sdd[done], sddd[done] = self.length, 0.0, 0.0, 0.0
        return s, sd, sdd, sddd

    def events(self) -> np.ndarray:
        return self.Tk.copy()


class ScaledProfile:
    """``s(t/k)`` of a profile that starts at rest: velocity, acceleration and jerk divided by k,
    k², k³ exactly, every duration multiplied by k."""

    def __init__(self, base: Profile, k: float) -> None:
        self.base, self.k = base, k
        self.end = base.end * k

    def eval(self, t: np.ndarray, side: Side = "right") -> State:
        s, sd, sdd, sddd = self.base.eval(np.asarray(t) / self.k, side)
        k = self.k
        return s, sd / k, sdd / k ** 2, sddd / k ** 3

    def events(self) -> np.ndarray:
        return self.base.events() * self.k


def uniform_reference(ref: ReferenceProfile, tau: float, v0: float) -> ReferenceProfile | None:
    """A reference on uniform knots, every ``τ' = T/M >= tau`` [s] (``T`` the duration of ``ref``,
    ``M = ⌊T/τ⌋``), whose moving average over τ' follows the chord ``a*`` of ``ref`` averaged over
    ``tau``: ``a*`` is piecewise linear through ``(t_0, 0), (t_{i+1}, u_i)`` (the average's value at
    each knot ``t_{i+1}`` of ``ref``, where its intervals last at least ``tau``). The average of ``ref``
    itself ramps over τ and then holds wherever an interval lasts longer than τ, so its jerk pulses
    between the ramp's ``Δu/τ`` and 0 along the motion (chatter, which a second average of a fixed
    window only damps); ``a*`` ramps over the whole interval, and on uniform knots every ramp of the
    new average meets the next: its jerk is the slope of ``a*``, smooth where ``u`` is, never above
    ``max |Δu_i| / τ``. ``u'_k = a*((k+1)τ')`` corrected by the least change (a constant and a
    linear term in k) that keeps the end at rest at the same position (``v0`` [rad/s] the start
    speed, kept). None when fewer than 2 knots fit or a speed turns negative."""
    T = ref.duration
    M = int(T // tau)
    if M < 2 or len(ref.u) < 2:
        return None
    tp = T / M
    tk = np.arange(1, M + 1) * tp
    up = np.interp(tk, ref.t, np.concatenate([[0.0], ref.u]))
    # the ends: v'_M = v0 + τ' Σ u'_k = 0 and s'_M = s_0 + τ'² Σ_k (M - k - 1/2) u'_k + v0 T = s_n
    k = np.arange(M)
    A = np.stack([np.full(M, tp), tp * tp * (M - k - 0.5)])
    b = np.array([-v0, ref.s[-1] - ref.s[0] - v0 * T])
    up = up + A.T @ np.linalg.solve(A @ A.T, b - A @ up)
    v = v0 + tp * np.concatenate([[0.0], np.cumsum(up)])
    v[-1] = 0.0
    if np.any(v[1:-1] <= 0.0):
        return None
    s = ref.s[0] + tp * np.concatenate([[0.0], np.cumsum(0.5 * (v[:-1] + v[1:]))])
    s[-1] = ref.s[-1]
    return ReferenceProfile(t=np.concatenate([[0.0], tk]), s=s, v=v, u=up)
