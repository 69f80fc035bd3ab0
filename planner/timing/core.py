"""What every scheme shares: the problem of one call (:class:`_Setup`), a candidate profile and its
check against the limits, and the internal failure that becomes a ``TimingResult``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .options import TimingOptions
from .path import JointPath
from .profiles import _Profile


@dataclass
class _Setup:
    """One call's problem: the ``path``, the free joints' limits ``v, a, j`` ``(nf,)`` [rad/s,
    rad/s², rad/s³], the period ``h`` [s], the start speed ``v0`` [rad/s] along s, the options and
    TOPP-RA's stage count ``n_grid``."""

    path: JointPath
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    h: float
    v0: float
    opts: TimingOptions
    n_grid: int


class _Failure(Exception):
    """A scheme (or the whole call) cannot go on: ``status`` and ``reason`` for the result."""

    def __init__(self, status: str, reason: str) -> None:
        super().__init__(reason)
        self.status, self.reason = status, reason


@dataclass
class _Check:
    """Max |value|/limit per order (``rv, ra, rj``) over samples, difference quotients and switch
    instants; for the window fit, ``need_tau`` [s] (the window that would make every sampled jerk
    hold) and how far the jerk fails regardless of the window (``jerk_blocked``)."""

    rv: float
    ra: float
    rj: float
    need_tau: float = 0.0
    jerk_blocked: float = 0.0

    def ok(self, tol: float) -> bool:
        """Every limit holds to relative ``tol``."""
        return max(self.rv, self.ra, self.rj) <= 1.0 + tol

    def describe(self) -> str:
        """How far it misses, in words."""
        return f"velocity x{self.rv:.4g}, acceleration x{self.ra:.4g}, jerk x{self.rj:.4g}"


@dataclass
class _Candidate:
    """A scheme's profile with its check; ``window`` [s] (the averaging window, 0 for Ruckig) and
    ``scale`` (the time-scaling factor k, 1 when unused)."""

    name: str
    profile: _Profile
    check: _Check
    window: float = 0.0
    scale: float = 1.0

    @property
    def duration(self) -> float:
        """Its end time [s]."""
        return self.profile.end


def sample_times(st: _Setup, prof: _Profile) -> np.ndarray:
    """The output samples' times ``k·h`` [s]: up to the first at or after the profile's end."""
    K = math.ceil(prof.end / st.h - 1e-9)
    return np.arange(K + 1) * st.h


def check_profile(st: _Setup, prof: _Profile, want_tau: bool = False) -> _Check:
    """Every limit on exact values of ``s(t)``: at the output samples, on both sides of every switch
    instant, and the difference quotients of consecutive samples."""
    h = st.h
    ts = sample_times(st, prof)
    ev = prof.events()
    s, sd, sdd, sddd = prof.eval(np.concatenate([ts, ev]), "right")
    sl, sdl, sddl, sdddl = prof.eval(ev, "left")
    s, sd, sdd, sddd = (np.concatenate([a, b]) for a, b in zip((s, sd, sdd, sddd), (sl, sdl, sddl, sdddl), strict=True))
    _, p1, p2, p3 = st.path.free_derivatives(s)
    qd = p1 * sd[:, None]
    qdd = p1 * sdd[:, None] + p2 * (sd * sd)[:, None]
    rest = 3 * p2 * (sd * sdd)[:, None] + p3 * (sd ** 3)[:, None]
    qddd = p1 * sddd[:, None] + rest
    rv = float(np.max(np.abs(qd) / st.v))
    ra = float(np.max(np.abs(qdd) / st.a))
    rj = float(np.max(np.abs(qddd) / st.j))
    n = len(ts)
    if n > 1:   # difference quotients of the samples: what an independent check of the samples sees
        q = st.path.free_derivatives(s[:n])[0]
        rv = max(rv, float(np.max(np.abs(np.diff(q, axis=0)) / h / st.v)))
        ra = max(ra, float(np.max(np.abs(np.diff(qd[:n], axis=0)) / h / st.a)))
        rj = max(rj, float(np.max(np.abs(np.diff(qdd[:n], axis=0)) / h / st.j)))
    out = _Check(rv, ra, rj)
    if want_tau:
        jl = st.j * (1.0 - st.opts.margin)
        room = jl - np.abs(rest)
        out.jerk_blocked = float(np.max(np.abs(rest) / jl))
        if np.all(room > 0):
            tau = getattr(prof, "tau", 1.0)
            out.need_tau = float(np.max(np.abs(p1 * (sddd * tau)[:, None]) / room))
    return out
