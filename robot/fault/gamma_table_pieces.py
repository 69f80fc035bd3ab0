"""The θ-independent pieces of the γ table (numba): what one target's sweep of the locked joint
says about the curves q_j(γ) themselves, worked out once and shared by every lock angle θ.

- :func:`branch_ends`: where each branch stops existing inside a grid interval and q_j there;
- :func:`fast_leaves`: each interval where a branch moves fast (near a wrist or shoulder
  singularity), halved while q_j moves more than :data:`.gamma.MAX_STEP` across a piece — a test on
  the curve, so the pieces are the same for every θ (:func:`robot.fault.gamma._interval_roots`
  makes them the same way);
- a cache of the extrema of q_j by the branch ends, on those pieces and at grid nodes, filled the
  first time a θ needs one (:func:`extremum_of_end`, :func:`extremum_of_node`, :func:`extremum_of_leaf`).

Every extremum is :func:`.gamma_kernels.extremum` with the same reference and interval as
``solve_gamma`` uses, so a cell's roots are the roots ``solve_gamma`` returns.
"""

from __future__ import annotations

import numpy as np

from robot.core.jit import njit
from robot.model.family import TWO_PI

from .gamma_kernels import branch_end, extremum, joint_at, wrap_pi
from .gamma_limits import MAX_STEP

__all__ = ["LEAF_CAP", "NODE_CAP", "branch_ends", "extremum_of_end", "extremum_of_leaf", "extremum_of_node", "fast_leaves", "leaf_cache",
           "leaves_of", "node_cache"]

#: At most this many pieces per fast interval (more: the cell is answered by the Python path).
LEAF_CAP = 128


@njit
def branch_ends(K, A, axis, j, g, qj, ok, periodic, paired):
    """Where each branch stops existing inside a grid interval: ``(eid, e, qe, xg, xq)`` — ``eid (I, 8)``
    the slot of interval ``i`` (node i to the next) of branch b if its two nodes disagree on
    existence (−1 elsewhere); per slot the bisected end γ ``e``, q_j there ``qe`` (DH angle), and room
    for the extrema of q_j from the existing node to the end, ``xg, xq (E, 2)`` (γ and q_j of the
    minimum of wrap(q_j − q_node), then of the maximum; NaN until :func:`extremum_of_end` fills
    them). ``paired``: only the first of each wrist-flip pair (the branches searched). All depend
    on the target only, not on θ."""
    n = g.shape[0]
    m = n if periodic else n - 1
    eid = np.full((m, 8), -1, np.int32)
    ne = 0
    for b in range(0, 8, 2 if paired else 1):
        for i in range(m):
            if ok[i, b] != ok[(i + 1) % n, b]:
                eid[i, b] = ne
                ne += 1
    e = np.empty(max(1, ne))
    qe = np.empty(max(1, ne))
    for b in range(0, 8, 2 if paired else 1):
        for i in range(m):
            s = eid[i, b]
            if s < 0:
                continue
            k = (i + 1) % n
            ga, gb = g[i], (g[k] if k > i else g[k] + TWO_PI)
            inside = ok[i, b]
            g_in = ga if inside else gb
            e[s] = branch_end(K, A, axis, b, g_in, gb if inside else ga, 60)
            qe[s] = joint_at(K, A, axis, b, j, e[s])[0]
    return eid, e, qe, np.full((max(1, ne), 2), np.nan), np.full((max(1, ne), 2), np.nan)


@njit
def extremum_of_end(ends, slot, K, A, axis, b, j, q_in, lo, hi, sgn):
    """The extremum of q_j on [lo, hi] from a branch's existing node (q_j there ``q_in``) to its end
    ``slot`` of :func:`branch_ends`: (γ, q_j), from its cache or computed into it."""
    xg, xq = ends[3], ends[4]
    s = 0 if sgn > 0.0 else 1
    if xg[slot, s] != xg[slot, s]:
        xg[slot, s], xq[slot, s] = extremum(K, A, axis, b, j, q_in, lo, hi, sgn)
    return xg[slot, s], xq[slot, s]


@njit
def leaves_of(K, A, axis, b, j, ga, gb, qa, qb, leaf, start):
    """The pieces of the fast interval [ga, gb] (q_j ``qa``, ``qb`` at its ends), depth first and left
    first, into ``leaf[start:]`` as rows (a, c, q_j(a), q_j(c)); returns the end row, or −1 if they
    do not fit. A piece is halved while |wrap(q_j(c) − q_j(a))| > MAX_STEP, to depth 24, where the
    branch exists at its midpoint."""
    st = np.empty((64, 5))
    st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4] = ga, gb, qa, qb, 0.0
    top = 1
    r = start
    while top > 0:
        top -= 1
        a, c, q_a, q_c, depth = st[top, 0], st[top, 1], st[top, 2], st[top, 3], st[top, 4]
        if abs(wrap_pi(q_c - q_a)) > MAX_STEP and depth < 24:
            mid = 0.5 * (a + c)
            qm, okm = joint_at(K, A, axis, b, j, mid)
            if okm:
                st[top, 0], st[top, 1], st[top, 2], st[top, 3], st[top, 4] = mid, c, qm, q_c, depth + 1
                st[top + 1, 0], st[top + 1, 1], st[top + 1, 2], st[top + 1, 3], st[top + 1, 4] = a, mid, q_a, qm, depth + 1
                top += 2
                continue
        if r >= leaf.shape[0]:
            return -1
        leaf[r, 0], leaf[r, 1], leaf[r, 2], leaf[r, 3] = a, c, q_a, q_c
        r += 1
    return r


@njit
def fast_leaves(K, A, axis, j, g, qj, bptr, bidx):
    """The pieces of every fast interval of the index's θ-independent list (``bidx[0]``, by branch
    from ``bptr[0]``): ``lptr (S + 1,)`` (entry s's pieces are ``leaf[lptr[s]:lptr[s + 1]]``;
    ``lbad (S,)`` marks an entry whose pieces did not fit) and ``leaf (L, 4)``."""
    n = g.shape[0]
    S = bptr[0, 8]
    lptr = np.zeros(S + 1, np.int64)
    lbad = np.zeros(max(1, S), np.bool_)
    leaf = np.empty((max(1, S) * LEAF_CAP, 4))
    for b in range(8):
        for s in range(bptr[0, b], bptr[0, b + 1]):
            i = bidx[0, s]
            k = i + 1 if i + 1 < n else 0
            end = leaves_of(K, A, axis, b, j, g[i], (g[k] if k > i else g[k] + TWO_PI), qj[i, b], qj[k, b],
                            leaf[: lptr[s] + LEAF_CAP], lptr[s])
            lbad[s] = end < 0
            lptr[s + 1] = lptr[s] if end < 0 else end
    return lptr, lbad, leaf


#: Node extrema cached per target (more are computed each time asked).
NODE_CAP = 256


@njit
def node_cache(G):
    """An empty cache of extrema of q_j between a grid node's neighbours: ``(nid (G, 8), values (NODE_CAP,
    2, 2), used (1,))`` — ``nid`` the slot of (node, branch) or −1, values [sign: minimum, maximum][γ, q_j]."""
    return np.full((G, 8), -1, np.int32), np.full((NODE_CAP, 2, 2), np.nan), np.zeros(1, np.int64)


@njit
def leaf_cache(L):
    """An empty cache of the extrema of q_j on :func:`fast_leaves`' pieces: ``(L, 2, 2)``, NaN."""
    return np.full((max(1, L), 2, 2), np.nan)


@njit
def _cached(cache, K, A, axis, b, j, ref, lo, hi, sgn):
    s = 0 if sgn > 0.0 else 1
    if cache[s, 0] != cache[s, 0]:
        cache[s, 0], cache[s, 1] = extremum(K, A, axis, b, j, ref, lo, hi, sgn)
    return cache[s, 0], cache[s, 1]


@njit
def extremum_of_node(nc, K, A, axis, b, j, k, qk, lo, hi, sgn):
    """The extremum of q_j between node k's neighbours ``lo``, ``hi`` (reference q_j(node k) = ``qk``):
    (γ, q_j), from the cache ``nc`` (:func:`node_cache`) or computed into it."""
    nid, vals, used = nc
    slot = nid[k, b]
    if slot < 0:
        if used[0] == NODE_CAP:
            return extremum(K, A, axis, b, j, qk, lo, hi, sgn)
        slot = used[0]
        nid[k, b] = slot
        used[0] += 1
    return _cached(vals[slot], K, A, axis, b, j, qk, lo, hi, sgn)


@njit
def extremum_of_leaf(lx, K, A, axis, b, j, r, leaf, sgn):
    """The extremum of q_j on piece ``r`` of :func:`fast_leaves` (reference its start's q_j): (γ, q_j),
    from the cache ``lx (L, 2, 2)`` or computed into it."""
    return _cached(lx[r], K, A, axis, b, j, leaf[r, 2], leaf[r, 0], leaf[r, 1], sgn)
