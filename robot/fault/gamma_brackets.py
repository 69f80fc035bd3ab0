"""The brackets of one lock angle θ on one branch (numba): the steps of
:func:`robot.fault.gamma._branch_roots` on a sweep of the locked joint, in its order and with its
arithmetic — sign changes of wrap(q_j − θ) between grid nodes, fast intervals in their pieces, the
close pairs by a branch's ends and at extrema of q_j — each kept as a bracket (or a tangency) for
:mod:`.gamma_cell` to refine and check. :func:`branch_found` scans the whole grid;
:func:`branch_indexed` visits only what the γ table's index (:mod:`.gamma_table_index`) says can
matter at θ, with the same tests on the same values. The extrema and pieces that do not depend on θ
come from :mod:`.gamma_table_pieces` (``pc``: the branch ends with their extrema, the pieces of fast
intervals with theirs — ``(lptr, lbad, leaf, lx)`` — and the cache of node extrema).
"""

from __future__ import annotations

import numpy as np

from robot.core.jit import njit
from robot.model.family import PI, TWO_PI

from .gamma_kernels import wrap_pi
from .gamma_limits import FLAT_TOL, MAX_STEP
from .gamma_table_pieces import LEAF_CAP, extremum_of_end, extremum_of_leaf, extremum_of_node, leaves_of

__all__ = ["MAX_FOUND", "branch_found", "branch_indexed", "mod2pi", "new_found"]

#: Candidates (bracketed roots before the checks) kept per cell.
MAX_FOUND = 256


@njit
def new_found(G):
    """Room for one θ's brackets — ``fg (MAX_FOUND, 4)`` (lo, hi, wrap(q_j − θ) at both; a tangency:
    γ, γ), ``fb`` branch, ``fd`` tangency, ``fr`` its residual — and scratch ``d (G,)``, ``lists (4, G)``."""
    return (np.empty((MAX_FOUND, 4)), np.empty(MAX_FOUND, np.int64), np.empty(MAX_FOUND, np.bool_), np.empty(MAX_FOUND),
            np.empty(G), np.empty((4, G), np.int64))


@njit(inline="always")
def mod2pi(a):
    """``np.mod(a, 2π)`` bit for bit, without fmod for |a| < 4π (the common case): fmod's result
    there is ``a`` or ``a ∓ 2π``, each exact (Sterbenz), and numpy then adds 2π to a negative one."""
    if a > 0.0:
        if a < TWO_PI:
            return a
        if a < 2.0 * TWO_PI:
            return a - TWO_PI
        return np.mod(a, TWO_PI)
    if a == 0.0:
        return 0.0
    if a >= -TWO_PI:
        r = a
    elif a >= -2.0 * TWO_PI:
        r = a + TWO_PI
    else:
        return np.mod(a, TWO_PI)
    if r < 0.0:
        return r + TWO_PI
    return 0.0


@njit
def _push(fg, fb, fd, fr, nf, gam, b, double, res):
    """A root found without refining (a tangency at an extremum): γ, its branch, residual."""
    if nf < fg.shape[0]:
        fg[nf, 0], fg[nf, 1], fb[nf], fd[nf], fr[nf] = gam, gam, b, double, res
    return nf + 1


@njit
def _root(K, A, axis, b, j, th, ga, gb, fa, fb_, tol, fg, fb, fd, fr, nf):
    """A bracket [ga, gb] of a root on branch b (wrap(q_j − θ) ``fa``, ``fb_`` at its ends), kept to
    be refined by :func:`.gamma_kernels.refine_root` if its γ can matter (:func:`_cell`)."""
    if nf < fg.shape[0]:
        fg[nf, 0], fg[nf, 1], fg[nf, 2], fg[nf, 3], fb[nf], fd[nf], fr[nf] = ga, gb, fa, fb_, b, False, np.nan
    return nf + 1


@njit
def _pair_from(K, A, axis, b, j, th, a, c, fa, fc, sgn, gm, qm, tol, fg, fb, fd, fr, nf):
    """A close pair of roots in [a, c] (no sign change at its ends): both, either side of the
    extremum (``gm``, q_j there ``qm``), if sgn·(q_j − θ) dips through zero there."""
    fm = wrap_pi(qm - th)
    if sgn * fm < 0.0:
        nf = _root(K, A, axis, b, j, th, a, gm, fa, fm, tol, fg, fb, fd, fr, nf)
        nf = _root(K, A, axis, b, j, th, gm, c, fm, fc, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _leaves_roots(K, A, axis, b, j, th, da, db, leaf, lx, r0, r1, tol, fg, fb, fd, fr, nf):
    """robot.fault.gamma._interval_roots's brackets on the pieces ``leaf[r0:r1]`` of one fast
    interval (:func:`.gamma_table_pieces.leaves_of`; wrap(q_j − θ) is ``da``, ``db`` at its ends)."""
    for r in range(r0, r1):
        a, c = leaf[r, 0], leaf[r, 1]
        fa = da if r == r0 else wrap_pi(leaf[r, 2] - th)
        fc = db if r == r1 - 1 else wrap_pi(leaf[r, 3] - th)
        if fa == 0.0 or (fa * fc < 0.0 and abs(fc - fa) < PI):
            nf = _root(K, A, axis, b, j, th, a, c, fa, fc, tol, fg, fb, fd, fr, nf)
        elif fa * fc > 0.0 and min(abs(fa), abs(fc)) <= MAX_STEP:
            sgn = 1.0 if fa > 0.0 else -1.0
            gm, qm = extremum_of_leaf(lx, K, A, axis, b, j, r, leaf, sgn)
            nf = _pair_from(K, A, axis, b, j, th, a, c, fa, fc, sgn, gm, qm, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _fast_live(K, A, axis, b, j, th, ga, gb, qa, qb, da, db, tol, fg, fb, fd, fr, nf):
    """A fast interval of a branch the index cannot sort: its pieces made here; −1 if too many."""
    leaf = np.empty((LEAF_CAP, 4))
    end = leaves_of(K, A, axis, b, j, ga, gb, qa, qb, leaf, 0)
    if end < 0:
        return -1
    lx = np.full((LEAF_CAP, 2, 2), np.nan)
    return _leaves_roots(K, A, axis, b, j, th, da, db, leaf, lx, 0, end, tol, fg, fb, fd, fr, nf)


@njit
def _end_roots(K, A, axis, b, j, th, g, d, qj, ok, pc, n, i, tol, fg, fb, fd, fr, nf):
    """The bracket by branch b's end in interval i (robot.fault.gamma._branch_roots, third loop),
    from the end :func:`.gamma_table_pieces.branch_ends` found once (``pc``) and the extremum of q_j
    from the inside node to the end (cached there: :func:`.gamma_table_pieces.extremum_of_end`)."""
    ends = pc[0]
    slot = ends[0][i, b]
    k = i + 1 if i + 1 < n else 0
    ga, gb = g[i], (g[k] if k > i else g[k] + TWO_PI)
    inside = ok[i, b]
    g_in, d_in = (ga, d[i]) if inside else (gb, d[k])
    ee = ends[1][slot]
    d_e = wrap_pi(ends[2][slot] - th)
    lo_g, lo_d, hi_g, hi_d = g_in, d_in, ee, d_e
    if ee < g_in:
        lo_g, lo_d, hi_g, hi_d = ee, d_e, g_in, d_in
    if d_in * d_e <= 0.0 and abs(d_e - d_in) < PI:
        return _root(K, A, axis, b, j, th, lo_g, hi_g, lo_d, hi_d, tol, fg, fb, fd, fr, nf)
    if abs(d_e - d_in) < PI:
        sgn = 1.0 if d_in > 0.0 else -1.0
        gm, qm = extremum_of_end(ends, slot, K, A, axis, b, j, qj[i, b] if inside else qj[k, b], lo_g, hi_g, sgn)
        nf = _pair_from(K, A, axis, b, j, th, lo_g, hi_g, lo_d, hi_d, sgn, gm, qm, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _extremum_roots(K, A, axis, b, j, th, g, d, qj, nc, n, k, tol, fg, fb, fd, fr, nf):
    """The extremum of |d| at node k that may reach zero (robot.fault.gamma._branch_roots, last loop);
    the extremum of q_j there from the cache ``nc`` (:func:`.gamma_table_pieces.extremum_of_node`)."""
    km, kp = (k - 1 if k >= 1 else n - 1), (k + 1 if k + 1 < n else 0)
    dm, d0, dp = d[km], d[k], d[kp]
    g0 = g[k]
    lo = g0 - (g0 - g[km]) % TWO_PI
    hi = g0 + (g[kp] - g0) % TWO_PI
    sgn = float(np.sign(d0))
    gm, qm = extremum_of_node(nc, K, A, axis, b, j, k, qj[k, b], lo, hi, sgn)
    fm = wrap_pi(qm - th)
    if abs(fm) <= tol:
        return _push(fg, fb, fd, fr, nf, gm, b, True, abs(fm))
    if np.sign(fm) != sgn:
        nf = _root(K, A, axis, b, j, th, lo, gm, dm, fm, tol, fg, fb, fd, fr, nf)
        nf = _root(K, A, axis, b, j, th, gm, hi, fm, dp, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def branch_found(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, lists, fg, fb, fd, fr, nf):
    """robot.fault.gamma._branch_roots for branch b at θ = ``th`` (``d (G,)``, ``lists (4, G)``
    scratch): the count of brackets so far, or −1 when the branch stays at θ over 3 nodes or more
    (a continuum, robot.fault.gamma._flat_runs). One pass over the grid lists the intervals with a
    sign change, those moving fast, those where the branch ends and the nodes at an extremum that
    may touch θ; each list is then worked in grid order, as _branch_roots works them."""
    n = g.shape[0]
    flat = 0
    for i in range(n):
        d[i] = mod2pi(qj[i, b] - th + PI) - PI
        if ok[i, b] and abs(d[i]) <= FLAT_TOL:
            flat += 1
    if flat >= 3:
        return -1
    nc = nq = ne = nx = 0
    for i in range(n if periodic else n - 1):
        k = i + 1 if i + 1 < n else 0
        oi, ok_ = ok[i, b], ok[k, b]
        da, db = d[i], d[k]
        if oi and ok_:
            if abs(mod2pi(db - da + PI) - PI) > MAX_STEP:
                lists[1, nq] = i
                nq += 1
            elif da == 0.0 or (da * db < 0.0 and abs(db - da) < PI):
                lists[0, nc] = i
                nc += 1
        elif oi != ok_:
            lists[2, ne] = i
            ne += 1
        if periodic or i >= 1:  # node i between its neighbours (the cheap tests first)
            km = i - 1 if i >= 1 else n - 1
            dm = d[km]
            if abs(da) <= abs(dm) and abs(da) <= abs(db) and da != 0.0 and oi and ok_ and ok[km, b]:
                if (np.sign(dm) == np.sign(da) and np.sign(db) == np.sign(da)
                        and abs(da) <= max(4.0 * abs(dm - 2.0 * da + db), 1e-3)):
                    lists[3, nx] = i
                    nx += 1
    for c in range(nc):
        i = lists[0, c]
        k = i + 1 if i + 1 < n else 0
        nf = _root(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), d[i], d[k], tol, fg, fb, fd, fr, nf)
    for c in range(nq):
        i = lists[1, c]
        k = i + 1 if i + 1 < n else 0
        nf = _fast_live(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), qj[i, b], qj[k, b], d[i], d[k], tol,
                        fg, fb, fd, fr, nf)
        if nf < 0:
            return -1
    for c in range(ne):
        nf = _end_roots(K, A, axis, b, j, th, g, d, qj, ok, pc, n, lists[2, c], tol, fg, fb, fd, fr, nf)
    for c in range(nx):
        nf = _extremum_roots(K, A, axis, b, j, th, g, d, qj, pc[2], n, lists[3, c], tol, fg, fb, fd, fr, nf)
    return nf


@njit(inline="always")
def _dv(qj, b, th, i):
    """d at node i: the same expression as the full scan's (bit for bit)."""
    return mod2pi(qj[i, b] - th + PI) - PI


@njit
def branch_indexed(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, index, c, cur, fg, fb, fd, fr, nf):
    """:func:`_branch_found` from the index (:func:`table_index`): the same tests on the same values,
    only where the index says a test can pass at this θ; ``cur (3,)`` walks θ's lists branch by branch."""
    ptr, hits, bptr, bidx, irregular = index
    lptr, lbad, leaf, lx = pc[1]
    n = g.shape[0]
    for kk in range(3):  # past the branches not searched (a wrist-flip pair's second)
        while cur[kk] < ptr[kk, c + 1] and hits[kk, cur[kk], 0] < b:
            cur[kk] += 1
    flat = 0
    end1 = ptr[1, c + 1]
    while cur[1] < end1 and hits[1, cur[1], 0] == b:
        i = hits[1, cur[1], 1]
        if abs(_dv(qj, b, th, i)) <= FLAT_TOL:
            flat += 1
        cur[1] += 1
    if flat >= 3:
        return -1
    end0 = ptr[0, c + 1]
    while cur[0] < end0 and hits[0, cur[0], 0] == b:
        i = hits[0, cur[0], 1]
        cur[0] += 1
        k = i + 1 if i + 1 < n else 0
        da, db = _dv(qj, b, th, i), _dv(qj, b, th, k)
        if abs(mod2pi(db - da + PI) - PI) <= MAX_STEP and (da == 0.0 or (da * db < 0.0 and abs(db - da) < PI)):
            nf = _root(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), da, db, tol, fg, fb, fd, fr, nf)
    for s in range(bptr[0, b], bptr[0, b + 1]):
        i = bidx[0, s]
        k = i + 1 if i + 1 < n else 0
        da, db = _dv(qj, b, th, i), _dv(qj, b, th, k)
        if abs(mod2pi(db - da + PI) - PI) > MAX_STEP:
            if lbad[s]:
                return -1
            nf = _leaves_roots(K, A, axis, b, j, th, da, db, leaf, lx, lptr[s], lptr[s + 1], tol, fg, fb, fd, fr, nf)
    for s in range(bptr[1, b], bptr[1, b + 1]):
        i = bidx[1, s]
        k = i + 1 if i + 1 < n else 0
        d[i], d[k] = _dv(qj, b, th, i), _dv(qj, b, th, k)
        nf = _end_roots(K, A, axis, b, j, th, g, d, qj, ok, pc, n, i, tol, fg, fb, fd, fr, nf)
    end2 = ptr[2, c + 1]
    s = bptr[2, b]
    while (cur[2] < end2 and hits[2, cur[2], 0] == b) or s < bptr[2, b + 1]:  # the two lists merged in node order
        a = hits[2, cur[2], 1] if cur[2] < end2 and hits[2, cur[2], 0] == b else n
        z = bidx[2, s] if s < bptr[2, b + 1] else n
        if a <= z:
            k = a
            cur[2] += 1
            if a == z:
                s += 1
        else:
            k = z
            s += 1
        km, kp = (k - 1 if k >= 1 else n - 1), (k + 1 if k + 1 < n else 0)
        dm, d0, dp = _dv(qj, b, th, km), _dv(qj, b, th, k), _dv(qj, b, th, kp)
        if (abs(d0) <= abs(dm) and abs(d0) <= abs(dp) and d0 != 0.0 and np.sign(dm) == np.sign(d0)
                and np.sign(dp) == np.sign(d0) and abs(d0) <= max(4.0 * abs(dm - 2.0 * d0 + dp), 1e-3)):
            d[km], d[k], d[kp] = dm, d0, dp
            nf = _extremum_roots(K, A, axis, b, j, th, g, d, qj, pc[2], n, k, tol, fg, fb, fd, fr, nf)
    return nf
