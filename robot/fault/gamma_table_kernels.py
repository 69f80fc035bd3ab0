"""The compiled kernels (numba) of the γ table: many lock angles θ of one target answered from one
sweep of the locked joint on the target's branches against γ.

:func:`table_cells` does, for every cell (θ), the steps of :func:`robot.fault.gamma.roots_on_grid`
on the shared sweep, in the same order and with the same arithmetic — brackets of wrap(q_j − θ)
on the grid, fast intervals in pieces, a branch's ends, extrema that may touch θ, each bracket
refined by the same regula falsi, every root FK-checked and placed inside the limits — so a cell's
roots are the roots ``solve_gamma`` returns for that θ. What depends on the target alone (the
branch ends, the pieces of fast intervals, the extrema of q_j: :mod:`.gamma_table_pieces`) is
worked out once for all θ; each θ visits only the intervals and nodes where the index
(:mod:`.gamma_table_index`) says a test can pass. A cell where a branch stays at θ over three grid
nodes (a continuum), or with more brackets or pieces than kept, is handed back (``flat``) for the
Python path to answer.

Per cell it returns the smallest-|γ| roots inside the limits that tie (|γ| within
:data:`TIE_GAMMA`), sorted by branch index, for the caller's tie rule (the larger locked-arm
manipulability, then the branch order).
"""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit
from robot.ik.kernels import LIMIT_TOL, confirm, fit_limits
from robot.model.family import PI, TWO_PI

from .gamma import FLAT_TOL, MAX_STEP, TIE_GAMMA
from .gamma_kernels import branch_at, refine_root, wrap_pi
from .gamma_table_index import table_index
from .gamma_table_pieces import LEAF_CAP, branch_ends, extremum_of_leaf, extremum_of_node, fast_leaves, leaves_of, new_pieces

__all__ = ["table_cells", "MAX_TIES"]

#: At most this many tied roots are handed back per cell (8 branches).
MAX_TIES = 8
#: Candidates (bracketed roots before the checks) kept per cell.
MAX_FOUND = 256


@njit(inline="always")
def _mod2pi(a):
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
def _end_roots(K, A, axis, b, j, th, g, d, ok, pc, n, i, tol, fg, fb, fd, fr, nf):
    """The bracket by branch b's end in interval i (robot.fault.gamma._branch_roots, third loop),
    from the end and the extrema :func:`.gamma_table_pieces.branch_ends` found once (``pc``)."""
    e, qe, xg, xq = pc[0], pc[1], pc[2], pc[3]
    k = i + 1 if i + 1 < n else 0
    ga, gb = g[i], (g[k] if k > i else g[k] + TWO_PI)
    inside = ok[i, b]
    g_in, d_in = (ga, d[i]) if inside else (gb, d[k])
    ee = e[i, b]
    d_e = wrap_pi(qe[i, b] - th)
    lo_g, lo_d, hi_g, hi_d = g_in, d_in, ee, d_e
    if ee < g_in:
        lo_g, lo_d, hi_g, hi_d = ee, d_e, g_in, d_in
    if d_in * d_e <= 0.0 and abs(d_e - d_in) < PI:
        return _root(K, A, axis, b, j, th, lo_g, hi_g, lo_d, hi_d, tol, fg, fb, fd, fr, nf)
    if abs(d_e - d_in) < PI:
        sgn = 1.0 if d_in > 0.0 else -1.0
        s = 0 if sgn > 0.0 else 1
        nf = _pair_from(K, A, axis, b, j, th, lo_g, hi_g, lo_d, hi_d, sgn, xg[i, b, s], xq[i, b, s], tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _extremum_roots(K, A, axis, b, j, th, g, d, qj, nx, n, k, tol, fg, fb, fd, fr, nf):
    """The extremum of |d| at node k that may reach zero (robot.fault.gamma._branch_roots, last loop);
    the extremum of q_j there from the cache ``nx`` (:func:`.gamma_table_pieces.extremum_of_node`)."""
    km, kp = (k - 1 if k >= 1 else n - 1), (k + 1 if k + 1 < n else 0)
    dm, d0, dp = d[km], d[k], d[kp]
    g0 = g[k]
    lo = g0 - (g0 - g[km]) % TWO_PI
    hi = g0 + (g[kp] - g0) % TWO_PI
    sgn = float(np.sign(d0))
    gm, qm = extremum_of_node(nx, K, A, axis, b, j, k, qj[k, b], lo, hi, sgn)
    fm = wrap_pi(qm - th)
    if abs(fm) <= tol:
        return _push(fg, fb, fd, fr, nf, gm, b, True, abs(fm))
    if np.sign(fm) != sgn:
        nf = _root(K, A, axis, b, j, th, lo, gm, dm, fm, tol, fg, fb, fd, fr, nf)
        nf = _root(K, A, axis, b, j, th, gm, hi, fm, dp, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _branch_found(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, lists, fg, fb, fd, fr, nf):
    """robot.fault.gamma._branch_roots for branch b at θ = ``th`` (``d (G,)``, ``lists (4, G)``
    scratch): the count of brackets so far, or −1 when the branch stays at θ over 3 nodes or more
    (a continuum, robot.fault.gamma._flat_runs). One pass over the grid lists the intervals with a
    sign change, those moving fast, those where the branch ends and the nodes at an extremum that
    may touch θ; each list is then worked in grid order, as _branch_roots works them."""
    n = g.shape[0]
    flat = 0
    for i in range(n):
        d[i] = _mod2pi(qj[i, b] - th + PI) - PI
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
            if abs(_mod2pi(db - da + PI) - PI) > MAX_STEP:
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
        nf = _end_roots(K, A, axis, b, j, th, g, d, ok, pc, n, lists[2, c], tol, fg, fb, fd, fr, nf)
    for c in range(nx):
        nf = _extremum_roots(K, A, axis, b, j, th, g, d, qj, pc[8], n, lists[3, c], tol, fg, fb, fd, fr, nf)
    return nf


@njit(inline="always")
def _dv(qj, b, th, i):
    """d at node i: the same expression as the full scan's (bit for bit)."""
    return _mod2pi(qj[i, b] - th + PI) - PI


@njit
def _branch_indexed(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, index, c, cur, fg, fb, fd, fr, nf):
    """:func:`_branch_found` from the index (:func:`table_index`): the same tests on the same values,
    only where the index says a test can pass at this θ; ``cur (3,)`` walks θ's lists branch by branch."""
    ptr, hits, bptr, bidx, irregular = index
    lptr, lbad, leaf, lx = pc[4], pc[5], pc[6], pc[7]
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
        if abs(_mod2pi(db - da + PI) - PI) <= MAX_STEP and (da == 0.0 or (da * db < 0.0 and abs(db - da) < PI)):
            nf = _root(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), da, db, tol, fg, fb, fd, fr, nf)
    for s in range(bptr[0, b], bptr[0, b + 1]):
        i = bidx[0, s]
        k = i + 1 if i + 1 < n else 0
        da, db = _dv(qj, b, th, i), _dv(qj, b, th, k)
        if abs(_mod2pi(db - da + PI) - PI) > MAX_STEP:
            if lbad[s]:
                return -1
            nf = _leaves_roots(K, A, axis, b, j, th, da, db, leaf, lx, lptr[s], lptr[s + 1], tol, fg, fb, fd, fr, nf)
    for s in range(bptr[1, b], bptr[1, b + 1]):
        i = bidx[1, s]
        k = i + 1 if i + 1 < n else 0
        d[i], d[k] = _dv(qj, b, th, i), _dv(qj, b, th, k)
        nf = _end_roots(K, A, axis, b, j, th, g, d, ok, pc, n, i, tol, fg, fb, fd, fr, nf)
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
            nf = _extremum_roots(K, A, axis, b, j, th, g, d, qj, pc[8], n, k, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _joints_of(K, A, axis, b, gam, j, angle, offset, sign, qmin, qmax, qc, q, qfit, neq):
    """robot.fault.gamma._make_root's joints: ``qc (1, 6)`` wrapped with joint j at ``angle`` (what FK
    checks), ``q (1, 6)`` the same placed inside the limits where an equivalent is; returns whether
    ``q`` is inside them."""
    qd = branch_at(K, A, axis, b, gam)[0]
    for k in range(6):
        qc[0, k] = _mod2pi((qd[k] - offset[k]) * sign[k] + PI) - PI
    qc[0, j] = angle
    inside = True
    for k in range(6):
        q[0, k] = qc[0, k]
        if not (qc[0, k] >= qmin[k] - LIMIT_TOL and qc[0, k] <= qmax[k] + LIMIT_TOL):
            inside = False
    if inside:
        return True
    th = np.empty((1, 6))
    for k in range(6):
        th[0, k] = qc[0, k] * sign[k] + offset[k]
    fit_limits(th, offset, sign, qmin, qmax, j, angle, qfit, neq)
    if np.all(neq > 0):
        q[0, :] = qfit[0, :]
        return True
    return False


@njit
def _t_gamma(T, axis, gam, out):
    """out = T · R_axis(γ) (columns i, j of T rotate, as :func:`robot.model.spatial.rot_axis`)."""
    c, s = np.cos(gam), np.sin(gam)
    i, k = (axis + 1) % 3, (axis + 2) % 3
    out[:] = T
    for r in range(4):
        out[r, i] = T[r, i] * c + T[r, k] * s
        out[r, k] = -T[r, i] * s + T[r, k] * c


#: Brackets whose least |γ| lies this far [rad] beyond the smallest root's are not refined: room
#: for the tie window and for the 1e-9 rad duplicate test of roots found twice.
LAZY_MARGIN = TIE_GAMMA + 1e-8


@njit
def _cell(K, A, T, axis, j, th, angle, g, qj, ok, pc, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax,
          index, c, out_q, out_b, out_g):
    """One θ (the ``c``-th of the index, :func:`table_index`): the roots inside the limits tied for
    the smallest |γ| into ``out_q (MAX_TIES, 6)``, ``out_b``, ``out_g``; returns (ties, roots checked
    exact, flat). The brackets are collected first, then refined and checked in the order of the
    least |γ| each can hold, until no bracket left can hold a root tied with the smallest found."""
    fg = np.empty((MAX_FOUND, 4))
    fb = np.empty(MAX_FOUND, np.int64)
    fd = np.empty(MAX_FOUND, np.bool_)
    fr = np.empty(MAX_FOUND)
    d = np.empty(g.shape[0])
    lists = np.empty((4, g.shape[0]), np.int64)
    nf = 0
    ptr, hits, bptr, bidx, irregular = index
    cur = np.zeros(3, np.int64)
    for kk in range(3):
        cur[kk] = ptr[kk, c]
    for b in range(0, 8, 2 if paired else 1):
        if irregular[b]:
            nf = _branch_found(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, lists, fg, fb, fd, fr, nf)
        else:
            nf = _branch_indexed(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, index, c, cur,
                                 fg, fb, fd, fr, nf)
        if nf < 0:
            return 0, 0, True
    if nf > MAX_FOUND:
        return 0, 0, True  # more brackets than kept: the Python path answers
    nm = 2 if paired else 1
    lb = np.empty(nf)
    for f in range(nf):
        lb[f] = _least_abs(fg[f, 0], fg[f, 1], periodic)
    order = np.argsort(lb)
    done = np.zeros(nf, np.bool_)
    gw_m = np.empty((nf, nm))
    pass_m = np.zeros((nf, nm), np.bool_)
    in_m = np.zeros((nf, nm), np.bool_)
    q_m = np.empty((nf, nm, 6))
    rg = np.empty(2 * nf)
    rb = np.empty(2 * nf, np.int64)
    rq = np.empty((2 * nf, 6))
    rin = np.empty(2 * nf, np.bool_)
    p, bound, nr = 0, np.inf, 0
    while True:
        while p < nf and lb[order[p]] <= bound:
            f = order[p]
            p += 1
            best = _check(K, A, T, axis, j, th, angle, fg, fb, fd, fr, f, nm, periodic, tol, exact_tol, offset, sign, qmin,
                          qmax, gw_m, pass_m, in_m, q_m)
            done[f] = True
            bound = min(bound, best + LAZY_MARGIN)
        nr, best = _kept(fb, done, nf, nm, gw_m, pass_m, in_m, q_m, rg, rb, rq, rin)
        if p >= nf or lb[order[p]] > best + LAZY_MARGIN:
            break
        bound = best + LAZY_MARGIN
    return _ties(rg, rb, rq, rin, nr, out_q, out_b, out_g), nr, False


@njit(inline="always")
def _least_abs(lo, hi, periodic):
    """The least |γ| (|wrap(γ)| on a periodic grid) of γ in [lo, hi]."""
    if periodic:
        if math.ceil(lo / TWO_PI) <= math.floor(hi / TWO_PI):
            return 0.0
        return min(abs(wrap_pi(lo)), abs(wrap_pi(hi)))
    if lo <= 0.0 <= hi:
        return 0.0
    return min(abs(lo), abs(hi))


@njit
def _check(K, A, T, axis, j, th, angle, fg, fb, fd, fr, f, nm, periodic, tol, exact_tol, offset, sign, qmin, qmax,
           gw_m, pass_m, in_m, q_m):
    """Refine bracket f (unless it is a root already), then check each branch it stands for
    (robot.fault.gamma.roots_on_grid's tests: residual, joints inside the limits, FK): into the
    ``_m`` arrays; returns the least |γ| of its roots that pass inside the limits (inf if none)."""
    if fd[f]:
        gam, res = fg[f, 0], fr[f]
    else:
        gam, res = refine_root(K, A, axis, fb[f], j, th, fg[f, 0], fg[f, 1], fg[f, 2], fg[f, 3], tol)
        res = abs(res)
    gw = wrap_pi(gam) if periodic else gam
    best = np.inf
    q = np.empty((1, 6))
    qc = np.empty((1, 6))
    qfit = np.empty((1, 6))
    neq = np.empty((1, 6), np.int64)
    exact = np.empty(1, np.bool_)
    scratch = np.empty((4, 4, 4))
    Tg = np.empty((4, 4))
    for m in range(nm):
        bb = fb[f] + m
        gw_m[f, m] = gw
        if not res <= 1e3 * tol:
            continue
        inside = _joints_of(K, A, axis, bb, gw, j, angle, offset, sign, qmin, qmax, qc, q, qfit, neq)
        _t_gamma(T, axis, gw, Tg)
        confirm(K, qc, Tg, exact_tol, exact, scratch)
        if not exact[0]:
            continue
        pass_m[f, m], in_m[f, m] = True, inside
        q_m[f, m, :] = q[0, :]
        if inside and abs(gw) < best:
            best = abs(gw)
    return best


@njit
def _kept(fb, done, nf, nm, gw_m, pass_m, in_m, q_m, rg, rb, rq, rin):
    """The checked roots in the order found, each once (a root found twice, same branch within
    1e-9 rad, counts at its first finding), into ``rg, rb, rq, rin``: (count, least |γ| inside)."""
    seen_b = np.empty(2 * nf, np.int64)
    seen_g = np.empty(2 * nf)
    ns = nr = 0
    best = np.inf
    for f in range(nf):
        if not done[f]:
            continue
        for m in range(nm):
            bb, gw = fb[f] + m, gw_m[f, m]
            dup = False
            for s in range(ns):
                if seen_b[s] == bb and abs(wrap_pi(gw - seen_g[s])) < 1e-9:
                    dup = True
                    break
            if dup:
                continue
            seen_b[ns], seen_g[ns] = bb, gw
            ns += 1
            if not pass_m[f, m]:
                continue
            rg[nr], rb[nr], rin[nr] = gw, bb, in_m[f, m]
            rq[nr, :] = q_m[f, m, :]
            nr += 1
            if in_m[f, m] and abs(gw) < best:
                best = abs(gw)
    return nr, best


@njit
def _ties(rg, rb, rq, rin, nr, out_q, out_b, out_g):
    """The roots inside the limits whose |γ| is within TIE_GAMMA of the smallest, by branch index."""
    best = np.inf
    for r in range(nr):
        if rin[r] and abs(rg[r]) < best:
            best = abs(rg[r])
    nt = 0
    for b in range(8):
        for r in range(nr):
            if nt < MAX_TIES and rin[r] and rb[r] == b and abs(rg[r]) <= best + TIE_GAMMA:
                out_q[nt, :] = rq[r, :]
                out_b[nt], out_g[nt] = b, rg[r]
                nt += 1
                break
    return nt


@njit
def table_cells(K, A, T, axis, j, ths, angles, g, qj, ok, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax):
    """Every θ of ``ths (K,)`` (DH angles; ``angles`` the same in joint angles) for one target, from
    the locked joint's sweep ``qj, ok (G, 8)``: ``(ties (K,), roots (K,), flat (K,), q (K, MAX_TIES,
    6), branch (K, MAX_TIES), gamma (K, MAX_TIES))``."""
    thw = np.empty(ths.shape[0])
    for c in range(ths.shape[0]):
        thw[c] = wrap_pi(ths[c])
    index = table_index(g, qj, ok, periodic, thw)
    e, qe, xg, xq = branch_ends(K, A, axis, j, g, qj, ok, periodic)
    lptr, lbad, leaf = fast_leaves(K, A, axis, j, g, qj, index[2], index[3])
    nx, lx = new_pieces(g.shape[0], lptr[-1])
    pc = (e, qe, xg, xq, lptr, lbad, leaf, lx, nx)
    return _cells(K, A, T, axis, j, ths, angles, g, qj, ok, pc, periodic, paired, tol, exact_tol, offset, sign,
                  qmin, qmax, index)


@njit
def _cells(K, A, T, axis, j, ths, angles, g, qj, ok, pc, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax,
           index):
    n = ths.shape[0]
    nt = np.zeros(n, np.int64)
    nr = np.zeros(n, np.int64)
    flat = np.zeros(n, np.bool_)
    tq = np.zeros((n, MAX_TIES, 6))
    tb = np.full((n, MAX_TIES), -1, np.int64)
    tg = np.full((n, MAX_TIES), np.nan)
    for c in range(n):  # serial: a worker's one core (the engines run workers side by side)
        a, r, f = _cell(K, A, T, axis, j, ths[c], angles[c], g, qj, ok, pc, periodic, paired, tol, exact_tol,
                        offset, sign, qmin, qmax, index, c, tq[c], tb[c], tg[c])
        nt[c], nr[c], flat[c] = a, r, f
    return nt, nr, flat, tq, tb, tg
