"""The compiled kernels (numba) of the γ table: many lock angles θ of one target answered from one
sweep of the target's branches against γ.

:func:`table_cells` does, for every cell (θ), the steps of :func:`robot.fault.gamma.roots_on_grid`
on the shared sweep, in the same order and with the same arithmetic — brackets of wrap(q_j − θ)
on the grid, fast intervals subdivided, a branch's ends (their bisection depends on the target
alone and is done once: :func:`branch_ends`), extrema that may touch θ, each bracket refined by
the same regula falsi, every root FK-checked and placed inside the limits — so a cell's roots are
the roots ``solve_gamma`` returns for that θ. Each θ visits only the intervals and nodes where the
index (:mod:`.gamma_table_index`) says a test can pass, and the search for a close pair of roots
by a branch's end runs only where q_j's excursion there comes within :data:`END_MARGIN` of θ
(``solve_gamma`` always runs it; elsewhere it finds no root). A cell where a branch stays at θ over
three grid nodes (a continuum) is handed back (``flat``) for the Python path to answer.

Per cell it returns the smallest-|γ| roots inside the limits that tie (|γ| within
:data:`TIE_GAMMA`), sorted by branch index, for the caller's tie rule (the larger locked-arm
manipulability, then the branch order).
"""

from __future__ import annotations

import numpy as np

from robot.core.jit import njit
from robot.ik.kernels import LIMIT_TOL, confirm, fit_limits
from robot.model.family import PI, TWO_PI

from .gamma import FLAT_TOL, MAX_STEP, TIE_GAMMA
from .gamma_kernels import branch_at, branch_end, extremum, refine_root, wrap_pi
from .gamma_table_index import table_index

__all__ = ["branch_ends", "table_cells", "MAX_TIES"]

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
def branch_ends(K, A, axis, j, g, qd, ok, periodic):
    """Where each branch stops existing inside a grid interval, for every interval ``i`` (node i to
    the next) whose two nodes disagree on existence (NaN elsewhere), each ``(I, 8)``: the bisected
    end γ ``e``, q_j there ``qe`` (DH angle) and the least and largest excursion of q_j from its
    value at the existing node over the interval to the end (``lo``, ``hi`` [rad]: golden-section
    extrema and the two ends). All depend on the target only, not on θ."""
    n = g.shape[0]
    m = n if periodic else n - 1
    e = np.full((m, 8), np.nan)
    qe = np.full((m, 8), np.nan)
    lo = np.full((m, 8), np.nan)
    hi = np.full((m, 8), np.nan)
    for b in range(8):
        for i in range(m):
            k = (i + 1) % n
            if ok[i, b] == ok[k, b]:
                continue
            ga, gb = g[i], (g[k] if k > i else g[k] + TWO_PI)
            inside = ok[i, b]
            g_in = ga if inside else gb
            ee = branch_end(K, A, axis, b, g_in, gb if inside else ga, 60)
            e[i, b] = ee
            qe[i, b] = branch_at(K, A, axis, b, ee)[0][j]
            q_in = qd[i, b, j] if inside else qd[k, b, j]
            a, c = min(g_in, ee), max(g_in, ee)
            h_e = wrap_pi(qe[i, b] - q_in)
            # the excursion's extremes: the golden-section extrema and the two ends (0 at the node, h_e)
            lo[i, b] = min(0.0, h_e, extremum(K, A, axis, b, j, q_in, a, c, 1.0)[1])
            hi[i, b] = max(0.0, h_e, extremum(K, A, axis, b, j, q_in, a, c, -1.0)[1])
    return e, qe, lo, hi


#: A branch's end is searched for a close pair of roots only where q_j comes within this [rad] of θ.
END_MARGIN = 1e-6


@njit
def _push(fg, fb, fd, fr, nf, gam, b, double, res):
    if nf < fg.shape[0]:
        fg[nf], fb[nf], fd[nf], fr[nf] = gam, b, double, res
    return nf + 1


@njit
def _root(K, A, axis, b, j, th, ga, gb, fa, fb_, tol, fg, fb, fd, fr, nf):
    gam, res = refine_root(K, A, axis, b, j, th, ga, gb, fa, fb_, tol)
    return _push(fg, fb, fd, fr, nf, gam, b, False, abs(res))


@njit
def _pair(K, A, axis, b, j, th, a, c, fa, fc, sgn, tol, fg, fb, fd, fr, nf):
    """A close pair of roots in [a, c] (no sign change at its ends): both, either side of the
    extremum, if the extremum of sgn·(q_j − θ) dips through zero."""
    gm, fm = extremum(K, A, axis, b, j, th, a, c, sgn)
    if sgn * fm < 0.0:
        nf = _root(K, A, axis, b, j, th, a, gm, fa, fm, tol, fg, fb, fd, fr, nf)
        nf = _root(K, A, axis, b, j, th, gm, c, fm, fc, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _fast(K, A, axis, b, j, th, ga, gb, da, db, tol, fg, fb, fd, fr, nf):
    """robot.fault.gamma._interval_roots, depth first and left first with a stack (same order)."""
    st = np.empty((64, 5))
    st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4] = ga, gb, da, db, 0.0
    top = 1
    while top > 0:
        top -= 1
        a, c, fa, fc, depth = st[top, 0], st[top, 1], st[top, 2], st[top, 3], st[top, 4]
        if abs(wrap_pi(fc - fa)) > MAX_STEP and depth < 24:
            mid = 0.5 * (a + c)
            qm, okm = branch_at(K, A, axis, b, mid)
            if okm:
                fm = wrap_pi(qm[j] - th)
                st[top, 0], st[top, 1], st[top, 2], st[top, 3], st[top, 4] = mid, c, fm, fc, depth + 1
                st[top + 1, 0], st[top + 1, 1], st[top + 1, 2], st[top + 1, 3], st[top + 1, 4] = a, mid, fa, fm, depth + 1
                top += 2
                continue
        if fa == 0.0 or (fa * fc < 0.0 and abs(fc - fa) < PI):
            nf = _root(K, A, axis, b, j, th, a, c, fa, fc, tol, fg, fb, fd, fr, nf)
        elif fa * fc > 0.0 and min(abs(fa), abs(fc)) <= MAX_STEP:
            nf = _pair(K, A, axis, b, j, th, a, c, fa, fc, 1.0 if fa > 0.0 else -1.0, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _end_roots(K, A, axis, b, j, th, g, d, ok, e, qe, elo, ehi, n, i, tol, fg, fb, fd, fr, nf):
    """The bracket by branch b's end in interval i (robot.fault.gamma._branch_roots, third loop). The
    search for a close pair there runs only where q_j's excursion over the interval (``elo``,
    ``ehi``, from :func:`branch_ends`) comes within :data:`END_MARGIN` of θ: elsewhere that search,
    run, finds q_j on θ's side throughout and no root."""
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
        if (d_in + elo[i, b] > END_MARGIN) if sgn > 0.0 else (d_in + ehi[i, b] < -END_MARGIN):
            return nf
        nf = _pair(K, A, axis, b, j, th, lo_g, hi_g, lo_d, hi_d, sgn, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _extremum_roots(K, A, axis, b, j, th, g, d, n, k, tol, fg, fb, fd, fr, nf):
    """The extremum of |d| at node k that may reach zero (robot.fault.gamma._branch_roots, last loop)."""
    km, kp = (k - 1 if k >= 1 else n - 1), (k + 1 if k + 1 < n else 0)
    dm, d0, dp = d[km], d[k], d[kp]
    g0 = g[k]
    lo = g0 - (g0 - g[km]) % TWO_PI
    hi = g0 + (g[kp] - g0) % TWO_PI
    sgn = float(np.sign(d0))
    gm, fm = extremum(K, A, axis, b, j, th, lo, hi, sgn)
    if abs(fm) <= tol:
        return _push(fg, fb, fd, fr, nf, gm, b, True, abs(fm))
    if np.sign(fm) != sgn:
        nf = _root(K, A, axis, b, j, th, lo, gm, dm, fm, tol, fg, fb, fd, fr, nf)
        nf = _root(K, A, axis, b, j, th, gm, hi, fm, dp, tol, fg, fb, fd, fr, nf)
    return nf


@njit
def _branch_found(K, A, axis, b, j, th, g, qd, ok, e, qe, elo, ehi, periodic, tol, d, lists, fg, fb, fd, fr, nf):
    """robot.fault.gamma._branch_roots for branch b at θ = ``th`` (``d (G,)``, ``lists (4, G)``
    scratch): the count of brackets so far, or −1 when the branch stays at θ over 3 nodes or more
    (a continuum, robot.fault.gamma._flat_runs). One pass over the grid lists the intervals with a
    sign change, those moving fast, those where the branch ends and the nodes at an extremum that
    may touch θ; each list is then worked in grid order, as _branch_roots works them."""
    n = g.shape[0]
    flat = 0
    for i in range(n):
        d[i] = _mod2pi(qd[i, b, j] - th + PI) - PI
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
        nf = _fast(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), d[i], d[k], tol, fg, fb, fd, fr, nf)
    for c in range(ne):
        nf = _end_roots(K, A, axis, b, j, th, g, d, ok, e, qe, elo, ehi, n, lists[2, c], tol, fg, fb, fd, fr, nf)
    for c in range(nx):
        nf = _extremum_roots(K, A, axis, b, j, th, g, d, n, lists[3, c], tol, fg, fb, fd, fr, nf)
    return nf


@njit(inline="always")
def _dv(qd, b, j, th, i):
    """d at node i: the same expression as the full scan's (bit for bit)."""
    return _mod2pi(qd[i, b, j] - th + PI) - PI


@njit
def _branch_indexed(K, A, axis, b, j, th, g, qd, ok, e, qe, elo, ehi, periodic, tol, d, index, c, cur, fg, fb, fd, fr, nf):
    """:func:`_branch_found` from the index (:func:`table_index`): the same tests on the same values,
    only where the index says a test can pass at this θ; ``cur (3,)`` walks θ's lists branch by branch."""
    ptr, hits, bptr, bidx, irregular = index
    n = g.shape[0]
    for kk in range(3):  # past the branches not searched (a wrist-flip pair's second)
        while cur[kk] < ptr[kk, c + 1] and hits[kk, cur[kk], 0] < b:
            cur[kk] += 1
    flat = 0
    end1 = ptr[1, c + 1]
    while cur[1] < end1 and hits[1, cur[1], 0] == b:
        i = hits[1, cur[1], 1]
        if abs(_dv(qd, b, j, th, i)) <= FLAT_TOL:
            flat += 1
        cur[1] += 1
    if flat >= 3:
        return -1
    end0 = ptr[0, c + 1]
    while cur[0] < end0 and hits[0, cur[0], 0] == b:
        i = hits[0, cur[0], 1]
        cur[0] += 1
        k = i + 1 if i + 1 < n else 0
        da, db = _dv(qd, b, j, th, i), _dv(qd, b, j, th, k)
        if abs(_mod2pi(db - da + PI) - PI) <= MAX_STEP and (da == 0.0 or (da * db < 0.0 and abs(db - da) < PI)):
            nf = _root(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), da, db, tol, fg, fb, fd, fr, nf)
    for s in range(bptr[0, b], bptr[0, b + 1]):
        i = bidx[0, s]
        k = i + 1 if i + 1 < n else 0
        da, db = _dv(qd, b, j, th, i), _dv(qd, b, j, th, k)
        if abs(_mod2pi(db - da + PI) - PI) > MAX_STEP:
            nf = _fast(K, A, axis, b, j, th, g[i], (g[k] if k > i else g[k] + TWO_PI), da, db, tol, fg, fb, fd, fr, nf)
    for s in range(bptr[1, b], bptr[1, b + 1]):
        i = bidx[1, s]
        k = i + 1 if i + 1 < n else 0
        d[i], d[k] = _dv(qd, b, j, th, i), _dv(qd, b, j, th, k)
        nf = _end_roots(K, A, axis, b, j, th, g, d, ok, e, qe, elo, ehi, n, i, tol, fg, fb, fd, fr, nf)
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
        dm, d0, dp = _dv(qd, b, j, th, km), _dv(qd, b, j, th, k), _dv(qd, b, j, th, kp)
        if (abs(d0) <= abs(dm) and abs(d0) <= abs(dp) and d0 != 0.0 and np.sign(dm) == np.sign(d0)
                and np.sign(dp) == np.sign(d0) and abs(d0) <= max(4.0 * abs(dm - 2.0 * d0 + dp), 1e-3)):
            d[km], d[k], d[kp] = dm, d0, dp
            nf = _extremum_roots(K, A, axis, b, j, th, g, d, n, k, tol, fg, fb, fd, fr, nf)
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


@njit
def _cell(K, A, T, axis, j, th, angle, g, qd, ok, e, qe, elo, ehi, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax,
          index, c, out_q, out_b, out_g):
    """One θ (the ``c``-th of the index, :func:`table_index`): the roots inside the limits tied for
    the smallest |γ| into ``out_q (MAX_TIES, 6)``, ``out_b``, ``out_g``; returns (ties, roots checked
    exact, flat)."""
    fg = np.empty(MAX_FOUND)
    fb = np.empty(MAX_FOUND, np.int64)
    fd = np.empty(MAX_FOUND, np.bool_)
    fr = np.empty(MAX_FOUND)
    d = np.empty(g.shape[0])
    lists = np.empty((4, g.shape[0]), np.int64)
    nf = 0
    step = 2 if paired else 1
    ptr, hits, bptr, bidx, irregular = index
    cur = np.zeros(3, np.int64)
    for kk in range(3):
        cur[kk] = ptr[kk, c]
    for b in range(0, 8, step):
        if irregular[b]:
            nf = _branch_found(K, A, axis, b, j, th, g, qd, ok, e, qe, elo, ehi, periodic, tol, d, lists, fg, fb, fd, fr, nf)
        else:
            nf = _branch_indexed(K, A, axis, b, j, th, g, qd, ok, e, qe, elo, ehi, periodic, tol, d, index, c, cur,
                                 fg, fb, fd, fr, nf)
        if nf < 0:
            return 0, 0, True
    if nf > MAX_FOUND:
        return 0, 0, True  # more brackets than kept: the Python path answers
    seen_b = np.empty(2 * nf, np.int64)
    seen_g = np.empty(2 * nf)
    ns = 0
    rg = np.empty(2 * nf)
    rb = np.empty(2 * nf, np.int64)
    rq = np.empty((2 * nf, 6))
    rin = np.empty(2 * nf, np.bool_)
    nr = 0
    q = np.empty((1, 6))
    qc = np.empty((1, 6))
    qfit = np.empty((1, 6))
    neq = np.empty((1, 6), np.int64)
    exact = np.empty(1, np.bool_)
    scratch = np.empty((4, 4, 4))
    Tg = np.empty((4, 4))
    for f in range(nf):
        for bb in range(fb[f], fb[f] + (2 if paired else 1)):
            gw = wrap_pi(fg[f]) if periodic else fg[f]
            dup = False
            for s in range(ns):
                if seen_b[s] == bb and abs(wrap_pi(gw - seen_g[s])) < 1e-9:
                    dup = True
                    break
            if dup:
                continue
            seen_b[ns], seen_g[ns] = bb, gw
            ns += 1
            if not fr[f] <= 1e3 * tol:
                continue
            inside = _joints_of(K, A, axis, bb, gw, j, angle, offset, sign, qmin, qmax, qc, q, qfit, neq)
            _t_gamma(T, axis, gw, Tg)
            confirm(K, qc, Tg, exact_tol, exact, scratch)
            if not exact[0]:
                continue
            rg[nr], rb[nr], rin[nr] = gw, bb, inside
            rq[nr, :] = q[0, :]
            nr += 1
    return _ties(rg, rb, rq, rin, nr, out_q, out_b, out_g), nr, False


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
def table_cells(K, A, T, axis, j, ths, angles, g, qd, ok, e, qe, elo, ehi, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax):
    """Every θ of ``ths (K,)`` (DH angles; ``angles`` the same in joint angles) for one target:
    ``(ties (K,), roots (K,), flat (K,), q (K, MAX_TIES, 6), branch (K, MAX_TIES), gamma (K, MAX_TIES))``."""
    thw = np.empty(ths.shape[0])
    for c in range(ths.shape[0]):
        thw[c] = wrap_pi(ths[c])
    index = table_index(g, qd, ok, j, periodic, thw)
    return _cells(K, A, T, axis, j, ths, angles, g, qd, ok, e, qe, elo, ehi, periodic, paired, tol, exact_tol, offset, sign,
                  qmin, qmax, index)


@njit
def _cells(K, A, T, axis, j, ths, angles, g, qd, ok, e, qe, elo, ehi, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax,
           index):
    n = ths.shape[0]
    nt = np.zeros(n, np.int64)
    nr = np.zeros(n, np.int64)
    flat = np.zeros(n, np.bool_)
    tq = np.zeros((n, MAX_TIES, 6))
    tb = np.full((n, MAX_TIES), -1, np.int64)
    tg = np.full((n, MAX_TIES), np.nan)
    for c in range(n):  # serial: a worker's one core (the engines run workers side by side)
        a, r, f = _cell(K, A, T, axis, j, ths[c], angles[c], g, qd, ok, e, qe, elo, ehi, periodic, paired, tol, exact_tol,
                        offset, sign, qmin, qmax, index, c, tq[c], tb[c], tg[c])
        nt[c], nr[c], flat[c] = a, r, f
    return nt, nr, flat, tq, tb, tg
