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

