"""Time parameterization of a joint path: TOPP-RA under velocity and acceleration limits, then a
jerk-limited profile of the path parameter, so the arm stays exactly on the path.

The path
    A cubic spline ``p(s)`` (scipy ``CubicSpline``, not-a-knot) through the free joints'
    waypoints, knots at the cumulative joint-space chord length (docs/design.md §5: uniform knots make
    the cubic overshoot); ``s ∈ [0, L]`` [rad]. The locked joint is not a degree of freedom: its
    output column is the waypoints' value, bit for bit, with derivatives exactly 0.

The scheme: one scalar problem, every output sample is ``q = p(s(t))``
    With ``ṡ, s̈, s⃛`` the derivatives of ``s(t)``: ``q̇ = p'ṡ``, ``q̈ = p's̈ + p''ṡ²`` and
    ``q⃛ = p's⃛ + 3p''ṡs̈ + p'''ṡ³``, so per-joint limits become state-dependent bounds on
    ``ṡ, s̈, s⃛``. TOPP-RA (``toppra``: ``JointVelocityConstraint``, ``JointAccelerationConstraint``,
    ``TOPPRA``, ``ParametrizeConstAccel``) gives the time-optimal profile under v and a; it is the
    upper bound on ṡ for everything below. Candidates, in order (``options.schemes``):

    ``"lp"`` (the usual winner on curved paths)
        One LP (HiGHS) in the squared speeds ``x_i = ṡ²`` at gridpoints ``s_i`` that a jerk-limited
        guess passes every τ = ``options.lp_spacing`` (10 ms; ~100 points for a 1 s motion, at
        most ``lp_max_intervals`` = 150, so τ is longer on motions over 1.5 s; longer too when the 8
        or more intervals would otherwise last less than ``min_motion_periods``, and on a re-solve
        for the resolution).
        ``s(t)`` is the moving average over τ of a reference with constant ``s̈ = u_i`` between
        gridpoints, each interval lasting ≥ τ, so every jump of ``u`` becomes exactly one ramp with
        ``s⃛ = Δu/τ``; averaged once more over τ₂ = ``options.lp_smoothing``·τ (half of it), the
        jerk is continuous. The first average alone chattered: where an interval lasts longer than
        τ its ramp is followed by a stretch of zero jerk, so a ramp of ``u`` built from many jumps
        was a train of jerk pulses, 0 to the limit and back at every gridpoint (42-47 jumps per
        joint in the UR5 line's 1.07 s); the second average fills those gaps, never exceeds the
        first's jerk or acceleration, and costs τ₂ of duration (with the shorter τ, the durations
        are no longer than before: bench/timing_bench.py). It only damps the pulses, though: the
        intervals last from τ to ~1.25 τ (mid-motion the guess is faster than the LP), and a
        fixed window cannot fill gaps of varying length (paper case 2's line: a median jump of the
        jerk of 6 % of joint 1's limit between samples, the UR5 line's 7.8 %). So the reference is
        first moved onto uniform knots (:func:`.profiles.uniform_reference`,
        ``options.lp_uniform_knots``): every τ' = T/⌊T/τ⌋ ≥ τ, with ``u'_k`` the chord of the
        first average's acceleration through its values at the reference's knots, corrected by a
        constant and a linear term so that it still ends at rest at L; averaged over τ' and then
        over τ + τ₂ − τ' (as long in all), every ramp meets the next and the jerk follows the
        chord's slope (below 0.5 % on both lines; the benchmark's worst line 18 % → 2.4 %). The
        plain average is kept where the smoothed one misses a limit, and is snapped instead where
        the smoothed one cannot end a sample sooner, so no motion gets longer. The profile is C³
        (jerk piecewise linear), non-decreasing and ends exactly at ``(L, 0, 0)``; with a start
        speed the reference starts at ``v0·(τ + τ₂)/2``.
        Rows: ṡ under the velocity limits and under TOPP-RA's profile; the acceleration limits at
        both ends of every interval; the jerk of every ramp, ``p'·Δu/τ`` plus the coupling
        ``ṡ(3p''s̈ + p'''ṡ²)`` with its sign: linear in the gridpoint's speed once x is fixed, it
        is held at TOPP-RA's speed (above ṡ) and at rest, with the spread of p', s̈ and p''' over
        the ramp added (where the coupling is small, folded into ``|p'|·|Δu|/τ``); every interval
        ≥ τ (tangents of √x, conservative). Objective: max Σ x_i·Δs_i. All limits are shrunk by
        ``options.margin`` (0.2 %). The rows before, ``|p'||Δu|/τ + |coupling| ≤ j``, forbade
        ramps the arm can take where the coupling pulls against them (the benchmark's random lines
        1.162 → 1.127 times the lower bound, median; within 2-6 % of a fine NLP's jerk-limited
        optimum on the lines it solved); they stay as a second opinion where the LP lands above
        1.25 times the lower bound (long, sharply curved transfers, where p''' jumps by much at the
        knots and its whole range on a ramp costs more than those rows' candidate repaired).
    ``"ruckig"`` (optimal on straight joint lines)
        Ruckig (community edition, 1 DOF: ``s`` from ``(0, start_speed, 0)`` to ``(L, 0, 0)``,
        never ``intermediate_positions``) with constant path limits ``V, A, J`` from the exact sups
        of ``|p'|, |p''|, |p'''|``: ``|p'|V ≤ v``, ``|p'|A + |p''|V² ≤ a``,
        ``|p'|J + 3|p''|VA + |p'''|V³ ≤ j`` everywhere on the path.
    ``"filtered"`` (fallback, only when nothing before it passed)
        The TOPP-RA profile itself, moving-averaged with the smallest window that meets the jerk
        limits (for a trapezoid this is exactly the jerk-limited S-curve).

    A candidate that misses a limit by a little, or whose samples do not resolve the motion (below),
    is repaired: from rest by uniform time scaling ``s(t/k)`` (velocity, acceleration and jerk
    divided by k, k², k³ exactly, every duration multiplied by k); with a start speed (which
    scaling would change) by re-solving: the LP with a wider margin or a longer window τ, Ruckig
    with its path acceleration and jerk divided by k², k³, the fallback with a longer window. The
    candidate that ends at the earliest sample is returned: from rest, each is compressed (k < 1) to
    end one sample earlier when every limit and resolution rule still holds (the samples run to the
    first at or after the motion's end, so a motion ending just past one would last a period
    more), the shortest first and then every other that could still end sooner than it (paper case
    2's line: Ruckig's 0.9391 s snaps to 0.936 s where the LP's 0.9374 s could not).

Before any solver: can it fit? (``"too_long"``)
    A trajectory has at most ``options.max_samples`` samples (:data:`MAX_SAMPLES` = 10⁶: 67
    minutes at 4 ms; 10⁶ rows of a trajectory file are already ~0.5 GB of CSV, 10⁷ samples would be
    ~2 GB of arrays). Before TOPP-RA or any scheme runs, a cheap rigorous lower bound on the
    duration (:mod:`.bounds`: per free joint its total variation along the waypoints over v, and
    from rest the rest-to-rest bounds ``2√(R/a)`` and ``(12R/j)^(1/3)`` on its largest excursion
    R) is compared with the cap, so a hopeless call (e.g. v = a = 10⁻³, j = 10⁻², 1 rad at a
    period of 0.1 ms: ≥ 10⁷ samples) fails at once, in about a millisecond, saying which joint and
    limit make it so. Ruckig's point-to-point bound, the stretched candidates and the chosen one are
    held to the same cap, and TOPP-RA's duration less 10 % (its discretization can overestimate: a
    first stage from rest at constant acceleration takes up to twice its time).

The samples resolve the motion (``options``: numbers and why)
    With very large limits the time-optimal motion can be a few periods long (1 rad in 16-20 ms at
    j = 10⁷ rad/s³: 5-6 samples, the difference quotients 10 % of the peak away from the sampled
    velocity), which samples cannot describe. So every candidate must also meet, on its own samples:

    * ``min_motion_periods`` = 50: the motion lasts at least 50 periods (51 samples). For the
      bang-bang jerk profile (all ramps, no plateau: the worst case) the velocity trapezoid error is
      at most ``(4/3)(h/T)²`` of the peak, 0.05 % at 50 periods, and the samples show the motion's
      shape to 2 % of its duration.
    * ``min_ramp_periods`` = 4: ``max|s̈| / max|s⃛|`` (how long a ramp at the peak jerk takes to
      build the peak acceleration; for the bang-bang profile, each of its four ramps) is at least 4
      periods. In s, the trapezoid rule then misses by at most ``h²/(12·T_ramp·T_speed)`` in velocity
      (0.5 % of the peak for the bang-bang profile) and ``h/(4·T_ramp)`` in acceleration (6 %: the
      error is first order where the jerk jumps, ``|Δs⃛|·h/8`` per switch). The paper arm at 4 ms
      has 31 periods or more on every benchmark line, so it is never stretched for this.
    * ``max_velocity_inconsistency`` = 1 %: ``max |Δq/h − (q̇_k + q̇_{k+1})/2|`` over consecutive
      samples and free joints, over the trajectory's own peak |q̇| (one scale for all joints: all are
      radians of the same path parameter). The rule is second order, so this is the figure that
      says the samples resolve the motion; the benchmark's lines sit at 0.003 % or less.
    * ``max_acceleration_inconsistency`` = 5 %: the same for q̇ against q̈, over the peak |q̈|.
      First order at every jerk switch, so it is looser: 1 % would need about 25 periods per ramp
      and stretch sound motions (a curved path with the paper arm's jerk x3 and acceleration x0.5:
      +34 % at 4 ms, x3.2 at 10 ms), while 5 % still rejects the under-resolved motion above (21-28 %). The benchmark's
      lines sit at 0.4 % or less.

    The check evaluates these exactly (``TimingResult.velocity_consistency``,
    ``acceleration_consistency`` report them on the output) and the repairs stretch until they hold.

What is guaranteed (checked on exact analytic values of ``s(t)`` before ``success`` is returned)
    * On the path exactly: every sample is ``q = p(s)`` (``trajectory.s`` holds s);
      ``max_path_deviation`` re-evaluates the spline independently (expect ~1e-16 rad).
    * Every velocity, acceleration and jerk limit, to relative ``options.limit_tol`` (1e-9): at
      every output sample; on both sides of every instant where ``s⃛`` switches; and for every
      difference quotient of consecutive samples (``Δq/h ≤ v``, ``Δq̇/h ≤ a``, ``Δq̈/h ≤ j``).
      Between checked instants ``s⃛`` is constant (linear for the LP's second average) and the
      state moves smoothly, so velocity and acceleration can pass the checked values only by
      O(h²); the jerk also steps where ``s``
      crosses a spline knot (``p'''`` is piecewise constant), seen only at the neighbouring
      samples. The LP keeps ``options.margin`` (0.2 %) from every limit besides. For ``"ruckig"``
      the limits hold at every instant by construction (exact sups of the path derivatives).
    * The samples resolve the motion: the four rules above, on the samples returned.
    * The locked joint is constant bit for bit with zero derivatives.
    * Boundary states: the first sample is the first waypoint with ``q̇ = p'(0)·start_speed``,
      ``q̈ = p''(0)·start_speed²`` (``s̈(0) = 0``); from the end of the motion on, samples are the
      last waypoint exactly, at rest. Samples are uniform, ``t_k = k·period``; the trajectory ends
      at the first sample at or after the end of the motion.
    Not guaranteed: time optimality under jerk limits; ``ratio`` measures it against the bounds.

Lower bounds beside the duration: ``toppra_duration`` (TOPP-RA alone, v and a only: jerk can only
slow it, up to TOPP-RA's discretization) and ``ruckig_p2p_duration`` (Ruckig from the same start
state to the last waypoint at rest, synchronized, same per-joint v/a/j, free to leave the path).

Infeasible is a result (``success = False``, ``status`` and ``reason``), never an exception;
``toppra``'s ``None`` never leaks. Misuse raises :class:`robot.errors.InputError` naming the
argument.

Smoothness: :mod:`.smoothness` counts the jerk's switches (a jump between consecutive samples by
more than half the joint's limit, :func:`jerk_switches`, :func:`jerk_switch_rate` per second); the
shipped problems' plans switch at most a few times per second per joint (tests/test_timing_jerk.py).

Layout: :mod:`.path` (the spline), :mod:`.profiles` (profiles of s(t)), :mod:`.topp` (the TOPP-RA
adapter, imported only when a call gets that far), :mod:`.lp`, :mod:`.otg` (Ruckig: the 1-DOF
scheme, the point-to-point bound, :func:`ruckig_calculate`), :mod:`.filtered`, :mod:`.core` (the
check), :mod:`.driver` (one call), :mod:`.options`, :mod:`.smoothness` and :mod:`.api`.
"""

from .api import time_parameterize
from .options import MAX_SAMPLES, TimingOptions, TimingResult, TimingStatus
from .otg import ruckig_calculate
from .path import SAME_WAYPOINT, JointPath
from .smoothness import JERK_SWITCH_FRACTION, jerk_switch_rate, jerk_switches
from .torque import TorqueLimits

__all__ = [
    "JERK_SWITCH_FRACTION", "MAX_SAMPLES", "SAME_WAYPOINT", "JointPath", "TimingOptions", "TimingResult",
    "TimingStatus", "TorqueLimits", "jerk_switch_rate", "jerk_switches", "ruckig_calculate", "time_parameterize",
]
