"""The driver of one call: start-state checks, TOPP-RA's lower bound, the candidate schemes with
their repairs, the choice of the shortest candidate that passes, and the result."""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from planner.core.trajectory import JointTrajectory

from .bounds import duration_lower_bound, min_samples_for
from .core import Candidate, SchemeFailure, Setup, check_profile, sample_times
from .effective import effective_limits
from .options import TimingResult, TimingStatus
from .otg import p2p_duration, ruckig_scheme
from .profiles import ReferenceProfile, ScaledProfile

if TYPE_CHECKING:
    from .topp import ToppraRunner

#: TOPP-RA's duration, a gate before the schemes run, is taken this much (relative) shorter: its
#: discretization can overestimate the optimum (a first stage from rest at constant acceleration
#: takes up to twice its time: 4 % over 50 stages on a straight line), and the gate must not refuse
#: a motion that fits. The chosen candidate is held to the cap exactly.
_TOPP_SLACK = 0.1


#: The effective limits' candidates are tried only when they shorten the schemes' ramps (the longest
#: a/j over the joints) or lengthen TOPP-RA's profile by more than this (relative): otherwise the
#: schemes would plan about the same under them.
_EFFECTIVE_GAIN = 0.1


#: The LP's candidate with signed jerk rows lasting more than this times the lower bound (or missing)
#: is compared with the one with the triangle rows: far from the bound (long, sharply curved
#: transfer paths, where the third derivative jumps by much at the knots) the signed rows' range of
#: it can cost more than the triangle rows' candidate, repaired by scaling when it misses.
_SECOND_OPINION = 1.25


class TimingPlanner:
    """One call of :func:`time_parameterize` on a validated :class:`Setup`; ``wall0`` is
    ``time.perf_counter()`` at the call's start."""

    def __init__(self, st: Setup, wall0: float) -> None:
        self.st, self.wall0 = st, wall0
        self.topp: ToppraRunner | None = None
        self.lb_ref: ReferenceProfile | None = None
        self.statuses: list[str] = []       # the status of every scheme that failed outright
        self.bound = math.nan                 # the lower bound [s], once known

    @property
    def toppra_runs(self) -> int:
        """TOPP-RA runs so far in this call."""
        return 0 if self.topp is None else self.topp.runs

    # ---------------------------------------------------------------------------------- top level
    def run(self) -> TimingResult:
        """The whole call: a result, never an exception for an infeasible problem."""
        st = self.st
        if st.path.length == 0.0:
            return self._zero_length()
        bad_start = self._start_state_error()
        if bad_start:
            return self._fail(TimingStatus.INFEASIBLE_START, bad_start)
        t_est, why = duration_lower_bound(st.path, st.v, st.a, st.j, st.v0)
        over = self._over_cap(t_est, why)          # before any solver: the cheap bound
        if over is not None:
            return over
        from .topp import ToppraRunner  # imports toppra: only when a call gets this far
        self.topp = ToppraRunner(st)
        try:
            self.lb_ref = self.topp(0.0, 1.0, 1.0)
        except SchemeFailure as f:
            return self._fail(f.status, f.reason)
        t_topp = self.lb_ref.duration
        over = self._over_cap(t_topp / (1 + _TOPP_SLACK), f"TOPP-RA's {t_topp:.4g} s less {100 * _TOPP_SLACK:g} % for its "
                              "discretization: are the velocity and acceleration limits that small?", t_topp)
        if over is not None:
            return over
        t_p2p, p2p_note = p2p_duration(st)
        self.bound = max(t_topp, t_p2p) if math.isfinite(t_p2p) else t_topp
        over = self._over_cap(t_p2p, "Ruckig point to point: are the jerk limits that small?", t_topp, t_p2p)
        if over is not None:            # jerk-limited, it cannot be faster than this either
            return over
        passed, notes = self._effective_candidates()
        if not passed:
            why = "; ".join(notes) or "no scheme ran"
            status = TimingStatus.INFEASIBLE_START if st.v0 > 0 else TimingStatus.NOT_CONVERGED
            if self.statuses and all(x == TimingStatus.TOO_LONG for x in self.statuses):
                status = TimingStatus.TOO_LONG
            return self._fail(status, f"no jerk-limited profile met every limit ({why})", t_topp, t_p2p)
        best = self._shortest(passed)
        over = self._over_cap(best.duration, f"the shortest jerk-limited profile, {best.name}", t_topp, t_p2p)
        if over is not None:
            return over
        return self._result(best, t_topp, t_p2p, p2p_note, {c.name: c.duration for c in passed})

    def _effective_candidates(self) -> tuple[list[Candidate], list[str]]:
        """The candidates planned under :func:`effective_limits` when they slow TOPP-RA down (checked
        against them, so against the true limits too), and those planned under the true limits."""
        true_st, true_topp, true_ref = self.st, self.topp, self.lb_ref
        st = self.st
        v_eff, a_eff = effective_limits(st.path, st.v, st.a, st.j, st.v0)
        if np.all(v_eff >= st.v) and np.all(a_eff >= st.a):
            return self._candidates()
        window = float(np.max(a_eff / st.j)) < (1 - _EFFECTIVE_GAIN) * float(np.max(st.a / st.j))
        k = max(float(np.max(st.v / v_eff)), math.sqrt(float(np.max(st.a / a_eff))))
        if not window and st.v0 == 0 and st.torque is None and k * (1 + 1e-9) <= 1 + _EFFECTIVE_GAIN:
            return self._candidates()   # TOPP-RA under them lasts at most k times as long (s(t/k) fits them): no gain
        from .topp import ToppraRunner
        runs = self.toppra_runs
        self.st = replace(st, v=v_eff, a=a_eff)
        self.topp = ToppraRunner(self.st)
        self.topp.runs = runs
        passed: list[Candidate] = []
        notes: list[str] = []
        try:
            self.lb_ref = self.topp(0.0, 1.0, 1.0)
            assert true_ref is not None
            if window or self.lb_ref.duration > true_ref.duration * (1 + _EFFECTIVE_GAIN):   # else they change nothing
                passed, notes = self._candidates()
        except SchemeFailure as f:
            notes = [f"effective limits: {f.reason}"]
        eff_runs = self.toppra_runs
        self.st, self.topp, self.lb_ref = true_st, true_topp, true_ref
        assert self.topp is not None
        self.topp.runs = eff_runs
        more, notes2 = self._candidates()       # the true limits too: the shorter wins
        return passed + more, notes + notes2

    def _over_cap(self, duration: float, what: str, t_topp: float = math.nan,
                  t_p2p: float = math.nan) -> TimingResult | None:
        """The ``"too_long"`` failure when ``duration`` [s] (from ``what``) needs more samples than
        ``options.max_samples``; None when it fits."""
        st = self.st
        cap = st.opts.max_samples
        if math.isnan(duration) or min_samples_for(duration, st.h) <= cap:
            return None
        return self._fail(TimingStatus.TOO_LONG, f"the motion takes at least {duration:.4g} s ({what}): more than {cap} samples "
                          f"at the period {st.h:g} s", t_topp, t_p2p)

    def _start_state_error(self) -> str:
        """Why the start speed puts a joint above its velocity or acceleration limit ("" if not)."""
        st = self.st
        if st.v0 <= 0:
            return ""
        _, p1, p2, _ = st.path.free_derivatives(np.array([0.0]))
        for what, val, lim in (("velocity", np.abs(p1[0]) * st.v0, st.v),
                               ("acceleration", np.abs(p2[0]) * st.v0 ** 2, st.a)):
            if np.any(val > lim * (1 + st.opts.limit_tol)):
                k = int(np.argmax(val / lim))
                return (f"start_speed {st.v0:g} rad/s puts joint {st.path.free[k] + 1} at {val[k]:.6g}, above its "
                        f"{what} limit {lim[k]:.6g}")
        return ""

    def _candidates(self) -> tuple[list[Candidate], list[str]]:
        """Every scheme in order: the candidates that passed, and a note for each that did not."""
        tol = self.st.opts.limit_tol
        passed: list[Candidate] = []
        notes: list[str] = []
        for name in self.st.opts.schemes:
            if name == "filtered" and passed:
                continue                          # the fallback
            try:
                c = self._scheme(name)
            except SchemeFailure as f:
                notes.append(f"{name}: {f.reason}")
                self.statuses.append(f.status)
                continue
            if c is None:
                notes.append(f"{name}: no profile")
            elif c.check.ok(tol):
                passed.append(c)
            else:
                notes.append(f"{name}: {c.check.describe()}")
        return passed, notes

    def _scheme(self, name: str) -> Candidate | None:
        """One candidate, repaired if it breaks a limit or does not resolve the motion: by time
        scaling when it starts at rest; with a start speed (which scaling would change) by
        re-solving, with a wider margin or longer ramps. The LP's with signed jerk rows; when it
        misses or lasts more than ``_SECOND_OPINION`` times the lower bound, also the LP's with the
        triangle rows (the shorter that passes wins)."""
        from .filtered import filtered_scheme

        st = self.st
        assert self.lb_ref is not None and self.topp is not None
        if name == "lp":
            c = self._repaired("lp", self._re_solve(None))
            tol = st.opts.limit_tol
            if c is None or not c.check.ok(tol) or c.duration > _SECOND_OPINION * self.bound:
                other = self._repaired("lp", self._re_solve(None, signed=False), signed=False)
                if other is not None and other.check.ok(tol) and (c is None or not c.check.ok(tol) or other.duration < c.duration):
                    c = other
            return c
        if name == "ruckig":
            return self._repaired(name, ruckig_scheme(st))
        return self._repaired(name, filtered_scheme(st, self.lb_ref, self.topp))

    def _repaired(self, name: str, c: Candidate | None, signed: bool = True) -> Candidate | None:
        """The scheme ``name``'s candidate ``c`` repaired (see :meth:`_scheme`); ``signed``: the LP's rows."""
        st = self.st
        if name != "filtered" and not self._can_scale:
            c = self._re_solve(c, signed) if name == "lp" else self._re_solve_ruckig(c)
        if c is not None and not c.check.ok(st.opts.limit_tol) and self._can_scale:
            ramps = self._re_solve(c, signed) if name == "lp" and not c.check.resolved else None
            c = self._time_scale(c)
            if ramps is not None and ramps.check.ok(st.opts.limit_tol) and ramps.duration < c.duration:
                c = ramps                         # longer ramps beat stretching the whole motion
        return c

    @property
    def _can_scale(self) -> bool:
        """Repairs may stretch ``s(t/k)``: from rest only, and when the options allow it."""
        return self.st.v0 == 0 and self.st.opts.time_scaling

    def _re_solve(self, c: Candidate | None, signed: bool = True) -> Candidate | None:
        """The LP's candidate (``c`` None: the first solve), re-solved up to
        ``options.max_refinements`` times while it misses: a wider margin for a limit, longer ramps
        (the window τ times the stretch the check asks for) for the resolution; ``signed``: its jerk rows."""
        from .lp import lp_scheme

        st = self.st
        assert self.lb_ref is not None
        if c is None:
            return lp_scheme(st, self.lb_ref, signed=signed)
        margin, tau_min = st.opts.margin, 0.0
        for _ in range(st.opts.max_refinements):
            if c is None or c.check.ok(st.opts.limit_tol):
                break
            chk = c.check
            if not chk.limits_ok(st.opts.limit_tol):
                margin = min(0.45, margin + 1.5 * (max(chk.rv, chk.ra, chk.rj) - 1.0) + 1e-3)
            if not chk.resolved:
                tau_min = max(tau_min, c.window) * chk.stretch * 1.05
            c = lp_scheme(st, self.lb_ref, margin, tau_min, signed)
        return c

    def _re_solve_ruckig(self, c: Candidate | None) -> Candidate | None:
        """The Ruckig candidate re-solved with its path acceleration and jerk lowered by k², k³
        while it does not resolve the motion (its limits hold by construction)."""
        k = 1.0
        for _ in range(self.st.opts.max_refinements):
            if c is None or c.check.resolved:
                break
            k *= c.check.stretch * 1.05
            c = ruckig_scheme(self.st, stretch=k)
        return c

    # ------------------------------------------------------------------------------ the repairs
    def _shortest(self, passed: list[Candidate]) -> Candidate:
        """The candidate that ends at the earliest sample once snapped (:meth:`_snap_or_plain`): the
        shortest, and every other that could still end sooner than it (one a period longer may
        snap where the shortest cannot); on a tie the shorter before snapping."""
        ranked = sorted(passed, key=lambda c: c.duration)
        best = self._snap_or_plain(ranked[0])
        for c in ranked[1:]:
            if self._samples(c.duration) - 1 >= self._samples(best.duration):
                break                             # even snapped it ends no sooner
            out = self._snap_or_plain(c)
            if self._samples(out.duration) < self._samples(best.duration):
                best = out
        return best

    def _samples(self, duration: float) -> int:
        """The sample a motion of ``duration`` [s] ends at (see :func:`~.core.sample_times`)."""
        return math.ceil(duration / self.st.h - 1e-9)

    def _snap_or_plain(self, c: Candidate) -> Candidate:
        """:meth:`_snap` of ``c``; when it cannot end a sample sooner and ``c`` is the LP's smoothed
        profile, its plain one (as long) is checked and snapped instead, and kept when it ends
        sooner: smoothing never makes a motion longer."""
        out = self._snap(c)
        if out is not c or c.plain is None or not self._can_scale:
            return out
        alt = Candidate(c.name, c.plain, check_profile(self.st, c.plain), window=c.window)
        if not alt.check.ok(self.st.opts.limit_tol):
            return out
        alt = self._snap(alt)
        return alt if self._samples(alt.duration) < self._samples(out.duration) else out

    def _snap(self, c: Candidate) -> Candidate:
        """From rest, ``c`` compressed, ``s(t/k)`` with k < 1, to end at the sample before the one it
        ends at when every limit and resolution rule still holds (the samples run to the first at or
        after the motion's end, so a motion ending just past one lasts a period more); else ``c``."""
        st = self.st
        if not self._can_scale:
            return c
        target = (math.ceil(c.duration / st.h - 1e-9) - 1) * st.h
        f = target / c.duration
        chk, tol = c.check, st.opts.limit_tol
        if not 0 < f < 1 or max(chk.rv / f, chk.ra / f ** 2, chk.rj / f ** 3, chk.rt / f ** 2) > 1 + tol:
            return c                              # it would break a limit: not worth a check
        prof = c.profile.base if isinstance(c.profile, ScaledProfile) else c.profile
        sp = ScaledProfile(prof, c.scale * f)
        out = Candidate(c.name, sp, check_profile(st, sp), window=c.window, scale=c.scale * f)
        return out if out.check.ok(tol) and out.duration < c.duration else c

    @staticmethod
    def _scale_guess(c: Candidate) -> float:
        """The factor k to try next: limits scale exactly (v/k, a/k², j/k³); the resolution
        figures about as the check says, with 2 % to spare against the samples' alignment."""
        chk = c.check
        k = max(1.0, chk.rv, math.sqrt(max(chk.ra, 0.0)), float(max(chk.rj, 0.0) ** (1 / 3)))
        if chk.rt > 1.0:          # the rigid dynamic torques fall as 1/k² (the static part and Coulomb friction do not)
            k = max(k, math.sqrt(chk.rt_dynamic) if math.isfinite(chk.rt_dynamic) else chk.rt)
        return k if chk.resolved else max(k, chk.stretch * 1.02)

    def _time_scale(self, c: Candidate) -> Candidate:
        """``s(t/k)`` with the smallest k found (from rest only) at which every limit holds and the
        samples resolve the motion."""
        st = self.st
        tol = st.opts.limit_tol
        k = self._scale_guess(c) * (1 + 1e-9)
        prof = c.profile.base if isinstance(c.profile, ScaledProfile) else c.profile
        for _ in range(50):
            if min_samples_for(prof.end * k, st.h) > st.opts.max_samples:
                raise SchemeFailure(TimingStatus.TOO_LONG, f"stretched {k:.4g} times it would take {prof.end * k:.4g} s, more than "
                               f"{st.opts.max_samples} samples at the period {st.h:g} s")
            sp = ScaledProfile(prof, k)
            cand = Candidate(c.name + "+scaled", sp, check_profile(st, sp), window=c.window, scale=k)
            if cand.check.ok(tol):
                return cand
            k *= self._scale_guess(cand) * (1 + 1e-6)
        raise SchemeFailure(TimingStatus.NOT_CONVERGED, "time scaling did not converge")   # pragma: no cover - defensive

    # ------------------------------------------------------------------------------- the results
    def _fail(self, status: TimingStatus, reason: str, t_topp: float = math.nan, t_p2p: float = math.nan) -> TimingResult:
        """A failed result with the lower bounds [s] known so far."""
        lb = max(t_topp, t_p2p) if math.isfinite(t_topp) and math.isfinite(t_p2p) else math.nan
        return TimingResult(False, TimingStatus(status), reason, None, toppra_duration=t_topp, ruckig_p2p_duration=t_p2p,
                            lower_bound=lb, toppra_runs=self.toppra_runs,
                            wall_time=time.perf_counter() - self.wall0, path=self.st.path)

    def _zero_length(self) -> TimingResult:
        """The waypoints are one point: one sample at rest (a failure with a start speed)."""
        st = self.st
        if st.v0 > 0:
            return self._fail(TimingStatus.ZERO_LENGTH, f"the path has zero length: it cannot start at {st.v0:g} rad/s")
        z = np.zeros((1, 6))
        q = st.path.first[None].copy()
        traj = JointTrajectory(np.zeros(1), q, z.copy(), z.copy(), z.copy(), st.path.locked_joint,
                               st.path.locked_angle, s=np.zeros(1))
        return TimingResult(True, TimingStatus.ZERO_LENGTH, "the waypoints are one point: nothing to move", traj, 0.0, 0.0, 0.0,
                            0.0, 1.0, 0.0, 0.0, 0.0, 0.0, "none", path=st.path,
                            wall_time=time.perf_counter() - self.wall0)

    def _result(self, c: Candidate, t_topp: float, t_p2p: float, note: str, cands: dict[str, float]) -> TimingResult:
        """The success: ``c`` sampled, with its figures against the lower bounds ``t_topp, t_p2p`` [s]."""
        st = self.st
        traj = _sample(st, c)
        free = list(st.path.free)
        dev = float(np.max(np.linalg.norm(st.path.scipy_eval(traj.s) - traj.q[:, free], axis=1)))
        util = [float(np.max(np.abs(x[:, free]) / lim))
                for x, lim in zip((traj.qd, traj.qdd, traj.qddd), (st.v, st.a, st.j), strict=True)]
        cons = [trapezoid_inconsistency(x, dx, st.h) for x, dx in ((traj.q, traj.qd), (traj.qd, traj.qdd))]
        r_tau = math.nan
        if st.torque is not None:
            lim = np.where(np.isfinite(st.torque.limits), st.torque.limits, np.inf)
            r_tau = float(np.max(np.abs(st.torque.torques(traj.q, traj.qd, traj.qdd)) / lim))
        duration = float(traj.t[-1])
        lb = max(t_topp, t_p2p) if math.isfinite(t_p2p) else t_topp
        reason = (f"{c.name}: {duration:.4f} s = {duration / lb:.4f} x the lower bound {lb:.4f} s "
                  f"(TOPP-RA {t_topp:.4f} s, Ruckig point-to-point {t_p2p:.4f} s)")
        if note:
            reason += f"; {note}"
        return TimingResult(
            True, TimingStatus.OK, reason, traj, duration, t_topp, t_p2p, lb, duration / lb, dev, util[0], util[1], util[2],
            scheme=c.name, window=c.window, time_scale=c.scale, candidates=cands, toppra_runs=self.toppra_runs,
            wall_time=time.perf_counter() - self.wall0, path=st.path, velocity_consistency=cons[0],
            acceleration_consistency=cons[1], torque_utilization=r_tau)


def trapezoid_inconsistency(x: np.ndarray, dx: np.ndarray, h: float) -> float:
    """``max |Δx/h − (ẋ_k + ẋ_{k+1})/2|`` over consecutive samples and joints, relative to the peak
    ``|ẋ|`` (0 for fewer than 2 samples or a zero peak): ``x, dx (K, 6)``, ``h`` [s]."""
    peak = float(np.max(np.abs(dx), initial=0.0))
    if len(x) < 2 or peak == 0:
        return 0.0
    return float(np.max(np.abs(np.diff(x, axis=0) / h - 0.5 * (dx[1:] + dx[:-1])))) / peak


def _sample(st: Setup, c: Candidate) -> JointTrajectory:
    """The candidate sampled at the period: ``q = p(s(t))`` and its exact derivatives; the first
    sample is the first waypoint and every sample from the end of the motion on the last one,
    bit for bit; the locked column is the waypoints' value with zero derivatives."""
    path = st.path
    t = sample_times(st, c.profile)
    K = len(t)
    s, sd, sdd, sddd = c.profile.eval(t)
    s[0] = 0.0                                 # every profile starts there (up to rounding)
    p, p1, p2, p3 = path.free_derivatives(s)
    free = list(path.free)
    q = np.empty((K, 6))
    q[:] = path.first                          # the locked column: the waypoints' value, bit for bit
    qd, qdd, qddd = np.zeros((K, 6)), np.zeros((K, 6)), np.zeros((K, 6))
    q[:, free] = p
    q[0] = path.first
    q[s >= path.length] = path.last            # the goal waypoint exactly (the spline ends there to ~1e-16)
    qd[:, free] = p1 * sd[:, None]
    qdd[:, free] = p1 * sdd[:, None] + p2 * (sd * sd)[:, None]
    qddd[:, free] = p1 * sddd[:, None] + 3 * p2 * (sd * sdd)[:, None] + p3 * (sd ** 3)[:, None]
    return JointTrajectory(t, q, qd, qdd, qddd, path.locked_joint, path.locked_angle, s=s)
