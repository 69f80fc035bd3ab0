"""The index of the γ table's kernels (numba): for one target and joint, which grid intervals and
nodes of which branch a lock angle θ can need looking at — an interval whose q_j runs past θ, a
node on θ, an extremum of q_j near θ — so that each θ visits those alone (the tests there are
:mod:`.gamma_table_kernels`' own, on the same values). Built once per (target, joint) from the
sweep, in time linear in the grid."""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit
from robot.model.family import PI, TWO_PI

from .gamma_kernels import wrap_pi
from .gamma_limits import MAX_STEP

__all__ = ["SPAN_EPS", "table_index"]

#: Slack [rad] of the index's spans: far above the round-off that separates them from the exact tests.
SPAN_EPS = 1e-9


@njit
def _clusters(qj, ok, periodic):
    """``(G, 8)``: the nodes of three in a row (along γ, around the turn on a periodic grid) where
    the branch exists and q_j stays within 4·SPAN_EPS (mod 2π) — the only nodes at which a θ can
    find a continuum (robot.fault.gamma._flat_runs: three nodes in a row within FLAT_TOL of θ)."""
    n = qj.shape[0]
    out = np.zeros((n, 8), np.bool_)
    for b in range(8):
        for i in range(n if periodic else n - 2):
            i1, i2 = (i + 1) % n, (i + 2) % n
            if not (ok[i, b] and ok[i1, b] and ok[i2, b]):
                continue
            d1, d2 = wrap_pi(qj[i1, b] - qj[i, b]), wrap_pi(qj[i2, b] - qj[i, b])
            if max(0.0, d1, d2) - min(0.0, d1, d2) <= 4.0 * SPAN_EPS:
                out[i, b] = out[i1, b] = out[i2, b] = True
    return out


@njit(inline="always")
def _row(rows, nr, kind, b, i, lo, hi):
    rows[nr, 0], rows[nr, 1], rows[nr, 2], rows[nr, 3], rows[nr, 4] = kind, b, i, lo, hi
    return nr + 1


@njit
def _spans(g, qj, ok, periodic):
    """Every place a θ may need looking at, with the θ it may matter for: ``(kind, b, i, lo, hi)``
    rows (kind 0: interval i may change sign; 1: node i may sit on θ; 2: node i may be an extremum
    of |q_j − θ| touching θ) in (kind, branch, index) order, and the θ-independent lists per branch
    (3: fast intervals, 4: ends, 5: extremum nodes beside a fast interval, checked for every θ);
    ``irregular (8,)``: a branch with an interval too close to the fast threshold to sort (those
    branches are scanned in full for every θ)."""
    n = g.shape[0]
    m = n if periodic else n - 1
    clustered = _clusters(qj, ok, periodic)
    step = np.zeros((n, 8))  # wrap(q_j(next node) − q_j(node)) where both exist
    for i in range(m):
        k = i + 1 if i + 1 < n else 0
        for b in range(8):
            if ok[i, b] and ok[k, b]:
                step[i, b] = wrap_pi(qj[k, b] - qj[i, b])
    rows = np.empty((3 * 8 * n + 8, 5))
    irregular = np.zeros(8, np.bool_)
    nr = 0
    for kind in range(6):
        for b in range(8):
            for i in range(n):
                k = i + 1 if i + 1 < n else 0
                qa = qj[i, b]
                if kind == 1:
                    if ok[i, b] and clustered[i, b]:
                        nr = _row(rows, nr, 1.0, b, i, qa - SPAN_EPS, qa + SPAN_EPS)
                    continue
                if kind in (0, 3, 4):
                    if i >= m:
                        continue
                    both = ok[i, b] and ok[k, b]
                    st = step[i, b]
                    if kind == 0 and both and abs(abs(st) - MAX_STEP) <= SPAN_EPS:
                        irregular[b] = True
                    fast = both and abs(st) > MAX_STEP
                    if kind == 0 and both and not fast:
                        nr = _row(rows, nr, 0.0, b, i, qa + min(0.0, st) - SPAN_EPS, qa + max(0.0, st) + SPAN_EPS)
                    elif (kind == 3 and fast) or (kind == 4 and ok[i, b] != ok[k, b]):
                        nr = _row(rows, nr, float(kind), b, i, 0.0, 0.0)
                    continue
                if kind in (2, 5) and (periodic or 1 <= i <= n - 2):
                    km = i - 1 if i >= 1 else n - 1
                    if not (ok[km, b] and ok[i, b] and ok[k, b]):
                        continue
                    dm, dp = -step[km, b], step[i, b]  # to the neighbours (within rounding: the tests have slack)
                    beside_fast = abs(dm) > MAX_STEP - SPAN_EPS or abs(dp) > MAX_STEP - SPAN_EPS
                    if kind == 5 and beside_fast:
                        nr = _row(rows, nr, 5.0, b, i, 0.0, 0.0)
                    elif kind == 2 and not beside_fast and ((dm >= -1e-12 and dp >= -1e-12) or (dm <= 1e-12 and dp <= 1e-12)):
                        r = max(4.0 * (abs(dm + dp) + 1e-12), 1e-3) + SPAN_EPS
                        nr = _row(rows, nr, 2.0, b, i, qa - r, qa + r)
    return rows[:nr], irregular


#: Buckets over [−π, π) of the sorted lock angles, so that a span finds its first θ in O(1).
NBUCKET = 512


@njit
def _buckets(ts):
    """``(NBUCKET + 1,)``: the first index of sorted ``ts`` at or after each bucket's start."""
    out = np.empty(NBUCKET + 1, np.int64)
    s = 0
    for t in range(NBUCKET + 1):
        x = -PI + t * (TWO_PI / NBUCKET)
        while s < ts.shape[0] and ts[s] < x:
            s += 1
        out[t] = s
    return out


@njit
def _first(ts, bucket, x, after):
    """``np.searchsorted(ts, x, side="right" if after else "left")`` from the buckets."""
    t = int(math.floor((x + PI) * (NBUCKET / TWO_PI))) - 1  # one bucket early: rounding of the start
    s = bucket[min(max(t, 0), NBUCKET)]
    K = ts.shape[0]
    while s < K and (ts[s] <= x if after else ts[s] < x):
        s += 1
    return s


@njit
def table_index(g, qj, ok, periodic, thw):
    """The index of one (target, joint) for lock angles whose DH angles wrapped to [−π, π) are
    ``thw (K,)``: per θ, the rows of :func:`_spans` of kinds 0–2 whose span holds it (mod 2π), as
    ``ptr (3, K + 1)`` and ``hits (3, H, 2)`` (branch, index) in (branch, index) order; the
    θ-independent lists as ``bptr (3, 9)`` and ``bidx (3, M)`` (kinds 3–5, by branch); ``irregular``."""
    rows, irregular = _spans(g, qj, ok, periodic)
    K = thw.shape[0]
    order = np.argsort(thw)
    ts = thw[order]
    bucket = _buckets(ts)
    count = np.zeros((3, K), np.int64)
    for p in range(2):  # count, then fill
        if p == 1:
            ptr = np.zeros((3, K + 1), np.int64)
            for kk in range(3):
                for c in range(K):
                    ptr[kk, c + 1] = ptr[kk, c] + count[kk, c]
            hits = np.empty((3, max(1, ptr[:, K].max()), 2), np.int64)
            fill = ptr[:, :K].copy()
        for r in range(rows.shape[0]):
            kind = int(rows[r, 0])
            if kind > 2:
                continue
            lo = wrap_pi(rows[r, 3])
            hi = rows[r, 4] + (lo - rows[r, 3])
            for off in (0.0, -TWO_PI):
                if off != 0.0 and hi <= PI:
                    break
                a = _first(ts, bucket, lo + off, False)
                z = _first(ts, bucket, hi + off, True)
                for s in range(a, z):
                    c = order[s]
                    if p == 0:
                        count[kind, c] += 1
                    else:
                        hits[kind, fill[kind, c], 0] = int(rows[r, 1])
                        hits[kind, fill[kind, c], 1] = int(rows[r, 2])
                        fill[kind, c] += 1
    bptr = np.zeros((3, 9), np.int64)
    nb = 0
    for r in range(rows.shape[0]):
        if rows[r, 0] > 2:
            bptr[int(rows[r, 0]) - 3, int(rows[r, 1]) + 1] += 1
            nb += 1
    for kk in range(3):
        for b in range(8):
            bptr[kk, b + 1] += bptr[kk, b]
    bidx = np.empty((3, max(1, nb)), np.int64)
    bfill = bptr[:, :8].copy()
    for r in range(rows.shape[0]):
        if rows[r, 0] > 2:
            kk, b = int(rows[r, 0]) - 3, int(rows[r, 1])
            bidx[kk, bfill[kk, b]] = int(rows[r, 2])
            bfill[kk, b] += 1
    return ptr, hits, bptr, bidx, irregular
