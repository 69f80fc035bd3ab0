"""The index of the γ table's kernels (numba): for one target and joint, which grid intervals and
nodes of which branch a lock angle θ can need looking at — an interval whose q_j runs past θ, a
node on θ, an extremum of q_j near θ — so that each θ visits those alone (the tests there are
:mod:`.gamma_table_kernels`' own, on the same values). Built once per (target, joint) from the
sweep, in time linear in the grid."""

from __future__ import annotations

import numpy as np

from robot.core.jit import njit
from robot.model.family import PI, TWO_PI

from .gamma import MAX_STEP
from .gamma_kernels import wrap_pi

__all__ = ["SPAN_EPS", "table_index"]

#: Slack [rad] of the index's spans: far above the round-off that separates them from the exact tests.
SPAN_EPS = 1e-9


@njit
def _clusters(qd, ok, j):
    """``(G, 8)``: the nodes whose q_j lies within 4·SPAN_EPS (mod 2π) of two other nodes' of the same
    branch — the only ones at which a θ can find the 3 flat nodes of a continuum."""
    n = qd.shape[0]
    out = np.zeros((n, 8), np.bool_)
    v = np.empty(n)
    idx = np.empty(n, np.int64)
    for b in range(8):
        m = 0
        for i in range(n):
            if ok[i, b]:
                v[m], idx[m] = wrap_pi(qd[i, b, j]), i
                m += 1
        if m < 3:
            continue
        o = np.argsort(v[:m])
        for p in range(m):  # three in a row of the sorted circle
            a, z = v[o[p]], v[o[(p + 2) % m]]
            gap = z - a if p + 2 < m else z + TWO_PI - a
            if gap <= 4.0 * SPAN_EPS:
                for t in range(3):
                    out[idx[o[(p + t) % m]], b] = True
    return out


@njit(inline="always")
def _row(rows, nr, kind, b, i, lo, hi):
    rows[nr, 0], rows[nr, 1], rows[nr, 2], rows[nr, 3], rows[nr, 4] = kind, b, i, lo, hi
    return nr + 1


@njit
def _spans(g, qd, ok, j, periodic):
    """Every place a θ may need looking at, with the θ it may matter for: ``(kind, b, i, lo, hi)``
    rows (kind 0: interval i may change sign; 1: node i may sit on θ; 2: node i may be an extremum
    of |q_j − θ| touching θ) in (kind, branch, index) order, and the θ-independent lists per branch
    (3: fast intervals, 4: ends, 5: extremum nodes beside a fast interval, checked for every θ);
    ``irregular (8,)``: a branch with an interval too close to the fast threshold to sort (those
    branches are scanned in full for every θ)."""
    n = g.shape[0]
    m = n if periodic else n - 1
    clustered = _clusters(qd, ok, j)
    rows = np.empty((3 * 8 * n + 8, 5))
    irregular = np.zeros(8, np.bool_)
    nr = 0
    for kind in range(6):
        for b in range(8):
            for i in range(n):
                k = i + 1 if i + 1 < n else 0
                qa = qd[i, b, j]
                if kind == 1:
                    if ok[i, b] and clustered[i, b]:
                        nr = _row(rows, nr, 1.0, b, i, qa - SPAN_EPS, qa + SPAN_EPS)
                    continue
                if kind in (0, 3, 4):
                    if i >= m:
                        continue
                    both = ok[i, b] and ok[k, b]
                    step = wrap_pi(qd[k, b, j] - qa)
                    if both and abs(abs(step) - MAX_STEP) <= SPAN_EPS:
                        irregular[b] = True
                    fast = both and abs(step) > MAX_STEP
                    if kind == 0 and both and not fast:
                        nr = _row(rows, nr, 0.0, b, i, qa + min(0.0, step) - SPAN_EPS, qa + max(0.0, step) + SPAN_EPS)
                    elif (kind == 3 and fast) or (kind == 4 and ok[i, b] != ok[k, b]):
                        nr = _row(rows, nr, float(kind), b, i, 0.0, 0.0)
                    continue
                if kind in (2, 5) and (periodic or 1 <= i <= n - 2):
                    km = i - 1 if i >= 1 else n - 1
                    if not (ok[km, b] and ok[i, b] and ok[k, b]):
                        continue
                    dm, dp = wrap_pi(qd[km, b, j] - qa), wrap_pi(qd[k, b, j] - qa)
                    beside_fast = abs(dm) > MAX_STEP - SPAN_EPS or abs(dp) > MAX_STEP - SPAN_EPS
                    if kind == 5 and beside_fast:
                        nr = _row(rows, nr, 5.0, b, i, 0.0, 0.0)
                    elif kind == 2 and not beside_fast and ((dm >= -1e-12 and dp >= -1e-12) or (dm <= 1e-12 and dp <= 1e-12)):
                        r = max(4.0 * (abs(dm + dp) + 1e-12), 1e-3) + SPAN_EPS
                        nr = _row(rows, nr, 2.0, b, i, qa - r, qa + r)
    return rows[:nr], irregular


@njit
def table_index(g, qd, ok, j, periodic, thw):
    """The index of one (target, joint) for lock angles whose DH angles wrapped to [−π, π) are
    ``thw (K,)``: per θ, the rows of :func:`_spans` of kinds 0–2 whose span holds it (mod 2π), as
    ``ptr (3, K + 1)`` and ``hits (3, H, 2)`` (branch, index) in (branch, index) order; the
    θ-independent lists as ``bptr (3, 9)`` and ``bidx (3, M)`` (kinds 3–5, by branch); ``irregular``."""
    rows, irregular = _spans(g, qd, ok, j, periodic)
    K = thw.shape[0]
    order = np.argsort(thw)
    ts = thw[order]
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
                a = np.searchsorted(ts, lo + off, side="left")
                z = np.searchsorted(ts, hi + off, side="right")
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
