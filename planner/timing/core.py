"""What every scheme shares: the problem of one call (:class:`Setup`), a candidate profile and its
check against the limits, and the internal failure that becomes a ``TimingResult``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .options import TimingOptions, TimingStatus
from .path import JointPath
from .profiles import Profile, Side
from .torque import TorqueLimits, sample_torques, torque_ratios


@dataclass
class Setup:
    """One call's problem: the ``path``, the free joints' limits ``v, a, j`` ``(nf,)`` [rad/s,
    rad/s², rad/s³], the period ``h`` [s], the start speed ``v0`` [rad/s] along s, the options and
    TOPP-RA's stage count ``n_grid``; ``torque`` the joint torque limits (None: none) and
    ``torque_rows (6,)`` [N·m] the limits TOPP-RA sees (lowered by the most friction can take)."""

    path: JointPath
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    h: float
    v0: float
    opts: TimingOptions
    n_grid: int
    torque: TorqueLimits | None = None
    torque_rows: np.ndarray | None = None


class SchemeFailure(Exception):
    """A scheme (or the whole call) cannot go on: ``status`` and ``reason`` for the result."""

    def __init__(self, status: TimingStatus, reason: str) -> None:
        super().__init__(reason)
        self.status, self.reason = status, reason


@dataclass
class ProfileCheck:
    """What the check measured on a profile. Limits: max |value|/limit per order (``rv, ra, rj``)
    over samples, difference quotients and both sides of every switch instant. Resolution:
    ``cv, ca``, the trapezoid inconsistencies of the samples (max ``|Δq/h − (q̇_k + q̇_{k+1})/2|``
    over the peak sampled |q̇|, and the same for q̈ against Δq̇/h), ``duration`` [s] and ``ramp``
    [s] (``max|s̈| / max|s⃛|``: how long a ramp at the peak jerk takes to build the peak
    acceleration); ``stretch``: the time scaling k the resolution rules still ask for (1 when
    met). For the window fit: ``need_tau`` [s] (the window that would make every sampled jerk
    hold) and how far the jerk fails regardless of the window (``jerk_blocked``)."""

    rv: float
    ra: float
    rj: float
    need_tau: float = 0.0
    jerk_blocked: float = 0.0
    cv: float = 0.0
    ca: float = 0.0
    duration: float = math.inf
    ramp: float = math.inf
    stretch: float = 1.0
    rt: float = 0.0
    rt_dynamic: float = 0.0

    def limits_ok(self, tol: float) -> bool:
        """Every limit holds to relative ``tol`` (the torques' too: ``rt``, max |τ|/limit)."""
        return max(self.rv, self.ra, self.rj, self.rt) <= 1.0 + tol

    @property
    def resolved(self) -> bool:
        """The samples resolve the motion (every resolution rule met)."""
        return self.stretch <= 1.0

    def ok(self, tol: float) -> bool:
        """Every limit holds to relative ``tol`` and the samples resolve the motion."""
        return self.limits_ok(tol) and self.resolved

    def describe(self) -> str:
        """How far it misses, in words."""
        out = []
        if not self.limits_ok(0.0):
            torque = f", torque x{self.rt:.4g}" if self.rt > 0 else ""
            out.append(f"exceeds a limit (velocity x{self.rv:.4g}, acceleration x{self.ra:.4g}, jerk x{self.rj:.4g}{torque})")
        if not self.resolved:
            out.append(f"under-resolved ({self.duration:.4g} s long, ramps of {self.ramp:.4g} s, samples "
                       f"inconsistent by {100 * self.cv:.3g} % in velocity and {100 * self.ca:.3g} % in "
                       f"acceleration: it would need {self.stretch:.4g} times longer)")
        return " and ".join(out) or "passes"


@dataclass
class Candidate:
    """A scheme's profile with its check; ``window`` [s] (the averaging window, 0 for Ruckig),
    ``scale`` (the time-scaling factor k, 1 when unused) and ``plain``: the LP's own average, as
    long, when ``profile`` is its smoothed one (unchecked: the driver's snap tries it when the
    smoothed one cannot end a sample sooner)."""

    name: str
    profile: Profile
    check: ProfileCheck
    window: float = 0.0
    scale: float = 1.0
    plain: Profile | None = None

    @property
    def duration(self) -> float:
        """Its end time [s]."""
        return self.profile.end


def sample_times(st: Setup, prof: Profile) -> np.ndarray:
    """The output samples' times ``k·h`` [s]: up to the first at or after the profile's end.
    Raises :class:`SchemeFailure` ("too_long") rather than allocate more than ``options.max_samples``."""
    K = math.ceil(prof.end / st.h - 1e-9) if math.isfinite(prof.end) else math.inf
    if not K + 1 <= st.opts.max_samples:
        raise SchemeFailure(TimingStatus.TOO_LONG, f"a candidate profile lasts {prof.end:.4g} s: more than {st.opts.max_samples:,} samples "
                       f"at the period {st.h:g} s")
    return np.arange(K + 1) * st.h


#: Samples checked at once (bounds the check's memory on long motions).
_CHUNK = 1 << 15


class _Maxima:
    """Running maxima of :func:`check_profile` over the points it evaluates."""

    def __init__(self, st: Setup, want_tau: bool) -> None:
        self.st, self.want_tau = st, want_tau
        self.rv = self.ra = self.rj = 0.0
        self.sdd = self.sddd = 0.0
        self.jerk_blocked = self.need_tau = 0.0
        self.room_ok = True
        self.ev = self.ea = self.peak_qd = self.peak_qdd = 0.0
        self.rt = self.rt_dynamic = 0.0

    def points(self, prof: Profile, t: np.ndarray, side: Side = "right") -> tuple[np.ndarray, ...]:
        """Limits (and the window fit's figures) at ``t``; returns ``(q, q̇, q̈)`` of the free joints."""
        st = self.st
        s, sd, sdd, sddd = prof.eval(t, side)
        p, p1, p2, p3 = st.path.free_derivatives(s)
        qd = p1 * sd[:, None]
        qdd = p1 * sdd[:, None] + p2 * (sd * sd)[:, None]
        rest = 3 * p2 * (sd * sdd)[:, None] + p3 * (sd ** 3)[:, None]
        qddd = p1 * sddd[:, None] + rest
        self.rv = max(self.rv, float(np.max(np.abs(qd) / st.v, initial=0.0)))
        self.ra = max(self.ra, float(np.max(np.abs(qdd) / st.a, initial=0.0)))
        self.rj = max(self.rj, float(np.max(np.abs(qddd) / st.j, initial=0.0)))
        self.sdd = max(self.sdd, float(np.max(np.abs(sdd), initial=0.0)))
        self.sddd = max(self.sddd, float(np.max(np.abs(sddd), initial=0.0)))
        if st.torque is not None and len(t):
            torques, static = sample_torques(st.torque, st.path, p, qd, qdd)
            rt, need = torque_ratios(torques, static, st.torque.limits)
            self.rt, self.rt_dynamic = max(self.rt, rt), max(self.rt_dynamic, need)
        if self.want_tau and len(t):
            jl = st.j * (1.0 - st.opts.margin)
            room = jl - np.abs(rest)
            self.jerk_blocked = max(self.jerk_blocked, float(np.max(np.abs(rest) / jl)))
            self.room_ok = self.room_ok and bool(np.all(room > 0))
            if self.room_ok:
                tau = getattr(prof, "tau", 1.0)
                self.need_tau = max(self.need_tau, float(np.max(np.abs(p1 * (sddd * tau)[:, None]) / room)))
        return p, qd, qdd

    def samples(self, prof: Profile, t: np.ndarray, extra: np.ndarray) -> None:
        """Limits at consecutive samples ``t`` (and at the ``extra`` instants, evaluated with them in
        one pass), on the samples' difference quotients, and their consistency."""
        st, h = self.st, self.st.h
        n = len(t)
        q, qd, qdd = (x[:n] for x in self.points(prof, np.concatenate([t, extra])))
        self.peak_qd = max(self.peak_qd, float(np.max(np.abs(qd))))
        self.peak_qdd = max(self.peak_qdd, float(np.max(np.abs(qdd))))
        if n < 2:
            return
        dq, dqd, dqdd = (np.diff(x, axis=0) / h for x in (q, qd, qdd))
        self.rv = max(self.rv, float(np.max(np.abs(dq) / st.v)))
        self.ra = max(self.ra, float(np.max(np.abs(dqd) / st.a)))
        self.rj = max(self.rj, float(np.max(np.abs(dqdd) / st.j)))
        self.ev = max(self.ev, float(np.max(np.abs(dq - 0.5 * (qd[1:] + qd[:-1])))))
        self.ea = max(self.ea, float(np.max(np.abs(dqd - 0.5 * (qdd[1:] + qdd[:-1])))))

    def result(self, prof: Profile) -> ProfileCheck:
        """The figures, with the time scaling the resolution rules still ask for."""
        o, h = self.st.opts, self.st.h
        cv = self.ev / self.peak_qd if self.peak_qd > 0 else 0.0
        ca = self.ea / self.peak_qdd if self.peak_qdd > 0 else 0.0
        ramp = self.sdd / self.sddd if self.sddd > 0 else math.inf
        need = [o.min_motion_periods * h / prof.end if prof.end > 0 else math.inf,
                o.min_ramp_periods * h / ramp, ca / o.max_acceleration_inconsistency,
                math.sqrt(cv / o.max_velocity_inconsistency)]
        return ProfileCheck(self.rv, self.ra, self.rj, self.need_tau if self.room_ok else 0.0, self.jerk_blocked,
                            cv, ca, prof.end, ramp, max(1.0, *need), self.rt, self.rt_dynamic)


def check_profile(st: Setup, prof: Profile, want_tau: bool = False) -> ProfileCheck:
    """Every limit on exact values of ``s(t)``: at the output samples, on both sides of every switch
    instant, and the difference quotients of consecutive samples; and the resolution of the samples
    (``options.min_motion_periods``, ``min_ramp_periods``, ``max_*_inconsistency``). ``want_tau``:
    also the window fit's figures. Memory is bounded: the samples are checked in chunks."""
    m = _Maxima(st, want_tau)
    ev = prof.events()
    m.points(prof, ev, "left")
    ts = sample_times(st, prof)
    for i0 in range(0, max(len(ts) - 1, 1), _CHUNK):       # consecutive chunks share one sample
        m.samples(prof, ts[i0:i0 + _CHUNK + 1], ev if i0 == 0 else ev[:0])    # the events' right side once
    return m.result(prof)
