"""The filtered fallback: TOPP-RA's own profile, moving-averaged with the smallest window that meets
the jerk limits (for a trapezoid this is exactly the jerk-limited S-curve)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .core import Candidate, ProfileCheck, Setup, check_profile
from .profiles import FilteredProfile, ReferenceProfile

#: TOPP-RA from ``s_start`` [rad] with limits scaled by ``(av, aa)``: the adapter's runner.
ToppFn = Callable[[float, float, float], ReferenceProfile]


def filtered_scheme(st: Setup, lb_ref: ReferenceProfile, topp: ToppFn) -> Candidate | None:
    """TOPP-RA's profile ``lb_ref`` averaged over the smallest window that meets the jerk limits;
    where averaging breaks a velocity or acceleration limit (not repairable by scaling, i.e. with a
    start speed) TOPP-RA is re-run by ``topp`` with proportionally lower limits, and where the
    samples do not resolve the motion the window grows."""
    tol, margin, v0 = st.opts.limit_tol, st.opts.margin, st.v0
    av, aa = 1.0, 1.0
    tau = float(np.max(st.a / st.j)) * 0.5
    if v0 > 0:     # the run-up s_0 = v0·τ/2 needs τ first: estimate it on a profile without run-up
        _, _, tau = fit_window(st, lb_ref, tau, free=True)
        tau *= 1.05
    ref: ReferenceProfile | None = None
    key: tuple[float, float, float] | None = None
    last: Candidate | None = None
    for _ in range(st.opts.max_refinements):
        s_start = v0 * tau / 2
        if key != (av, aa, s_start):
            ref = lb_ref if (s_start, av, aa) == (0.0, 1.0, 1.0) else topp(s_start, av, aa)
            key = (av, aa, s_start)
        assert ref is not None
        fil, chk, tau_fit = fit_window(st, ref, tau, free=v0 == 0)
        if fil is None:                       # jerk fails whatever the window: slow down
            av *= min(0.95, chk.jerk_blocked ** (-1.0 / 3.0) * 0.98)
            continue
        if v0 > 0 and tau_fit > tau * (1 + 1e-12):
            tau = tau_fit * 1.02              # the run-up depends on the window: re-run TOPP-RA
            continue
        last = Candidate("filtered", fil, chk, window=fil.tau)
        if chk.ok(tol):
            return last
        if v0 == 0 and st.opts.time_scaling:
            return last                       # the caller stretches it
        if not chk.resolved:                  # longer ramps (and the run-up they need): re-run TOPP-RA
            tau = fil.tau * chk.stretch * 1.05
        if chk.rv > 1 + tol:
            av /= chk.rv * (1 + 2 * margin)
        if max(chk.ra, chk.rt) > 1 + tol:       # the torque limits scale with aa too
            aa /= max(chk.ra, chk.rt) * (1 + 2 * margin)
    return last


def fit_window(st: Setup, ref: ReferenceProfile, tau: float, free: bool = True) -> tuple[FilteredProfile | None, ProfileCheck, float]:
    """The smallest window [s] (fixed point, from below ``tau``) at which every jerk sample holds:
    ``(profile or None when the jerk fails whatever the window, its check, the window)``. When not
    ``free`` (a start speed: the run-up was planned for ``tau``) returns the window it needs."""
    tol = st.opts.limit_tol
    L = st.path.length
    fil = FilteredProfile(ref, tau, st.v0, L)
    chk = check_profile(st, fil, want_tau=True)
    for _ in range(12):
        if chk.need_tau == 0.0 and chk.jerk_blocked >= 1.0:
            return None, chk, tau
        if chk.rj <= 1 + tol:
            return fil, chk, tau
        if not free:
            return fil, chk, max(chk.need_tau, tau)
        if chk.need_tau <= tau * (1 + 1e-9):
            return fil, chk, tau              # not the window's fault: the caller repairs it
        tau = chk.need_tau
        fil = FilteredProfile(ref, tau, st.v0, L)
        chk = check_profile(st, fil, want_tau=True)
    return fil, chk, tau
