"""How smooth a sampled jerk profile is: its switches.

A **switch** of joint i is a pair of consecutive samples whose jerks differ by more than half that
joint's jerk limit, ``|q⃛_i[k+1] − q⃛_i[k]| > JERK_SWITCH_FRACTION · j_max_i`` (one sample to the
next, whatever the period). A time-optimal jerk-limited motion switches a few times by nature (a
rest-to-rest S-curve: at most 8 times, jerk 0 → +j → 0 → −j → 0 …), a chattering one at almost
every ramp of its reference (the LP's profile with one moving average: ~45 times in the UR5 line's
1.07 s). :func:`jerk_switch_rate` divides the count by the trajectory's duration (at least 1 s, so
one S-curve of a short motion does not read as chatter)."""

from __future__ import annotations

from typing import Any

import numpy as np

#: A jump of the jerk between consecutive samples larger than this fraction of the limit is a switch.
JERK_SWITCH_FRACTION = 0.5


def jerk_switches(qddd: Any, j_max: Any) -> np.ndarray:
    """Switches per joint, ``(6,)`` ints, of the sampled jerk ``qddd (K, 6)`` [rad/s³] under the
    limits ``j_max (6,)`` [rad/s³]."""
    x = np.asarray(qddd, dtype=np.float64)
    if len(x) < 2:
        return np.zeros(x.shape[1] if x.ndim == 2 else 6, dtype=int)
    jumps = np.abs(np.diff(x, axis=0)) > JERK_SWITCH_FRACTION * np.asarray(j_max, dtype=np.float64)
    out: np.ndarray = jumps.sum(axis=0)
    return out


def jerk_switch_rate(t: Any, qddd: Any, j_max: Any) -> np.ndarray:
    """Switches per second per joint, ``(6,)``: :func:`jerk_switches` of the samples at times
    ``t (K,)`` [s] over the duration ``t[-1] − t[0]``, taken as at least 1 s."""
    tt = np.asarray(t, dtype=np.float64)
    duration = float(tt[-1] - tt[0]) if len(tt) else 0.0
    out: np.ndarray = jerk_switches(qddd, j_max) / max(duration, 1.0)
    return out


#: :func:`jerk_chatter` looks at the samples in this middle fraction of the motion's duration.
CHATTER_MIDDLE = 0.8


def jerk_chatter(t: Any, qddd: Any, j_max: Any, middle: float = CHATTER_MIDDLE) -> np.ndarray:
    """How much the jerk chatters, per joint ``(6,)``: the median over consecutive samples of
    ``|q⃛_i[k+1] − q⃛_i[k]| / j_max_i``, over the pairs of samples at times ``t (K,)`` [s] inside the
    ``middle`` fraction of the duration (the start and end ramps left out). A smooth profile's jerk
    is constant or changes by a little between most samples (≈ 0); one that zig-zags from sample to
    sample reads as the typical jump (paper case 2's line before the LP's smoothing: ~0.2 on
    joint 1). Zeros when fewer than two samples lie there."""
    tt = np.asarray(t, dtype=np.float64)
    x = np.asarray(qddd, dtype=np.float64)
    width = x.shape[1] if x.ndim == 2 else 6
    if len(tt) < 3:
        return np.zeros(width)
    t0, t1 = float(tt[0]), float(tt[-1])
    lo, hi = t0 + 0.5 * (1 - middle) * (t1 - t0), t1 - 0.5 * (1 - middle) * (t1 - t0)
    inside = (tt[:-1] >= lo) & (tt[1:] <= hi)
    if not np.any(inside):
        return np.zeros(width)
    jumps = np.abs(np.diff(x, axis=0))[inside] / np.asarray(j_max, dtype=np.float64)
    out: np.ndarray = np.median(jumps, axis=0)
    return out
