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
:data:`TIE_GAMMA`), in the order ``solve_gamma`` sorts its roots, with their manipulability, for
the caller's tie rule (the larger locked-arm manipulability, then the branch order).
"""

from __future__ import annotations

import numpy as np

from robot.core.jit import njit

from .gamma_brackets import MAX_FOUND, branch_found, branch_indexed, new_found
from .gamma_cell import cell_roots
from .gamma_kernels import wrap_pi
from .gamma_limits import TIE_GAMMA
from .gamma_table_index import table_index
from .gamma_table_pieces import branch_ends, fast_leaves, leaf_cache, node_cache

__all__ = ["table_cells", "MAX_TIES"]

#: At most this many tied roots are handed back per cell (8 branches, each at ±γ).
MAX_TIES = 16


@njit
def _cell(K, A, T, axis, j, th, angle, g, qj, ok, pc, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax,
          index, c, out_q, out_b, out_g, out_m):
    """One θ (the ``c``-th of the index, :func:`table_index`): the roots inside the limits tied for
    the smallest |γ| into ``out_q (MAX_TIES, 6)``, ``out_b``, ``out_g``, ``out_m`` (manipulability); returns (ties, roots checked
    exact, flat): the brackets collected here, then refined and checked lazily (:func:`.gamma_cell.cell_roots`)."""
    fg, fb, fd, fr, d, lists = new_found(g.shape[0])
    nf = 0
    ptr, hits, bptr, bidx, irregular = index
    cur = np.zeros(3, np.int64)
    for kk in range(3):
        cur[kk] = ptr[kk, c]
    for b in range(0, 8, 2 if paired else 1):
        if irregular[b]:
            nf = branch_found(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, lists, fg, fb, fd, fr, nf)
        else:
            nf = branch_indexed(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, index, c, cur,
                                 fg, fb, fd, fr, nf)
        if nf < 0:
            return 0, 0, True
    if nf > MAX_FOUND:
        return 0, 0, True  # more brackets than kept: the Python path answers
    r = cell_roots(K, A, T, axis, j, th, angle, fg, fb, fd, fr, nf, periodic, paired, tol, exact_tol, offset, sign, qmin,
                   qmax, True)
    nr = r[0]
    nt = _ties(r[1], r[2], r[3], r[4], r[9], nr, out_q, out_b, out_g, out_m)
    if nt < 0:
        out_b[:] = -1
        return 0, nr, True  # more ties than kept: the Python path answers
    return nt, nr, False


@njit
def _after(g1, b1, g2, b2):
    """Whether (|g1|, g1, b1) sorts after (|g2|, g2, b2)."""
    if abs(g1) != abs(g2):
        return abs(g1) > abs(g2)
    if g1 != g2:
        return g1 > g2
    return b1 > b2


@njit
def _ties(rg, rb, rq, rin, rm, nr, out_q, out_b, out_g, out_m):
    """The roots inside the limits whose |γ| is within TIE_GAMMA of the smallest, in the order
    :class:`robot.fault.gamma.GammaRoots` sorts them (|γ|, γ, branch): every one (a branch may hold
    two, at ±γ); −1 if more than MAX_TIES tie."""
    best = np.inf
    for r in range(nr):
        if rin[r] and abs(rg[r]) < best:
            best = abs(rg[r])
    nt = 0
    for r in range(nr):
        if not (rin[r] and abs(rg[r]) <= best + TIE_GAMMA):
            continue
        if nt == MAX_TIES:
            return -1
        p = nt  # insertion by (|γ|, γ, branch)
        while p > 0 and _after(out_g[p - 1], out_b[p - 1], rg[r], rb[r]):
            out_q[p, :] = out_q[p - 1, :]
            out_b[p], out_g[p], out_m[p] = out_b[p - 1], out_g[p - 1], out_m[p - 1]
            p -= 1
        out_q[p, :] = rq[r, :]
        out_b[p], out_g[p], out_m[p] = rb[r], rg[r], rm[r]
        nt += 1
    return nt


@njit
def table_cells(K, A, T, axis, j, ths, angles, g, qj, ok, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax):
    """Every θ of ``ths (K,)`` (DH angles; ``angles`` the same in joint angles) for one target, from
    the locked joint's sweep ``qj, ok (G, 8)``: ``(ties (K,), roots (K,), flat (K,), q (K, MAX_TIES,
    6), branch (K, MAX_TIES), gamma (K, MAX_TIES), manipulability (K, MAX_TIES))``."""
    thw = np.empty(ths.shape[0])
    for c in range(ths.shape[0]):
        thw[c] = wrap_pi(ths[c])
    index = table_index(g, qj, ok, periodic, thw)
    lptr, lbad, leaf = fast_leaves(K, A, axis, j, g, qj, index[2], index[3])
    pc = (branch_ends(K, A, axis, j, g, qj, ok, periodic, paired), (lptr, lbad, leaf, leaf_cache(lptr[-1])),
          node_cache(g.shape[0]))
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
    tm = np.full((n, MAX_TIES), np.nan)
    for c in range(n):  # serial: a worker's one core (the engines run workers side by side)
        a, r, f = _cell(K, A, T, axis, j, ths[c], angles[c], g, qj, ok, pc, periodic, paired, tol, exact_tol,
                        offset, sign, qmin, qmax, index, c, tq[c], tb[c], tg[c], tm[c])
        nt[c], nr[c], flat[c] = a, r, f
    return nt, nr, flat, tq, tb, tg, tm
