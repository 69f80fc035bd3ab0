"""One lock angle θ of one target, compiled (numba): the brackets of :mod:`.gamma_brackets` refined
and checked as :func:`robot.fault.gamma.roots_on_grid` checks them — |q_j − θ| ≤ 1e3·tol, the
joints placed inside the limits where an equivalent is, FK within the exact tolerance of T·R(γ) — each
root kept once (a root found twice, same branch within 1e-9 rad, counts at its first finding).

:func:`cell_roots` works the brackets in the order of the least |γ| each can hold; asked for the
smallest root only (``lazy``) it stops when no bracket left can hold a root tied with the smallest
found (:data:`LAZY_MARGIN`), otherwise it checks them all. :func:`solve_cell` is one θ of one target
from its sweep (every branch scanned): what :meth:`robot.LockedArm.solve_gamma` runs on arms with a
closed form.
"""

from __future__ import annotations

import math

import numpy as np

from robot.core.jit import njit
from robot.ik.kernels import LIMIT_TOL, fit_limits, fk_error, locked_manipulability
from robot.model.family import PI, TWO_PI

from .gamma_brackets import MAX_FOUND, branch_found, mod2pi, new_found
from .gamma_kernels import branch_at, refine_root, wrap_pi
from .gamma_limits import TIE_GAMMA
from .gamma_table_pieces import branch_ends, leaf_cache, node_cache

__all__ = ["LAZY_MARGIN", "cell_roots", "solve_cell"]


@njit
def _joints_of(K, A, axis, b, gam, j, angle, offset, sign, qmin, qmax, qc, q, qfit, neq):
    """robot.fault.gamma._make_root's joints: ``qc (1, 6)`` wrapped with joint j at ``angle`` (what FK
    checks), ``q (1, 6)`` the same placed inside the limits where an equivalent is; returns whether
    ``q`` is inside them."""
    qd = branch_at(K, A, axis, b, gam)[0]
    for k in range(6):
        qc[0, k] = mod2pi((qd[k] - offset[k]) * sign[k] + PI) - PI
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
def cell_roots(K, A, T, axis, j, th, angle, fg, fb, fd, fr, nf, periodic, paired, tol, exact_tol, offset, sign, qmin,
               qmax, lazy):
    """The roots of brackets ``fg, fb, fd, fr [:nf]`` (:mod:`.gamma_brackets`) at θ (``th`` its DH
    angle, ``angle`` the joint's): ``(count, gamma, branch, q, inside, double, residual,
    position_error, orientation_error, manipulability)``, each array's first ``count`` rows the roots in the order
    found, and ``manipulability`` (the locked arm's, :func:`robot.ik.kernels.locked_manipulability`);
    ``lazy``: only those that can tie for the smallest |γ| inside the limits."""
    nm = 2 if paired else 1
    lb = np.empty(nf)
    for f in range(nf):
        lb[f] = _least_abs(fg[f, 0], fg[f, 1], periodic)
    order = np.argsort(lb)
    done = np.zeros(nf, np.bool_)
    gw_f = np.empty(nf)
    res_f = np.empty(nf)
    pass_m = np.zeros((nf, nm), np.bool_)
    in_m = np.zeros((nf, nm), np.bool_)
    err_m = np.zeros((nf, nm, 3))
    q_m = np.empty((nf, nm, 6))
    out = (np.empty(2 * nf), np.empty(2 * nf, np.int64), np.empty((2 * nf, 6)), np.empty(2 * nf, np.bool_),
           np.empty(2 * nf, np.bool_), np.empty(2 * nf), np.empty((2 * nf, 3)))
    scr = (np.empty((1, 6)), np.empty((1, 6)), np.empty((1, 6)), np.empty((1, 6), np.int64), np.empty((4, 4, 4)),
           np.empty((4, 4)))  # _check's scratch: joints, wrapped joints, fitted joints, equivalents, FK, T·R(γ)
    p, bound, nr = 0, np.inf, 0
    while True:
        while p < nf and lb[order[p]] <= bound:
            f = order[p]
            p += 1
            best = _check(K, A, T, axis, j, th, angle, fg, fb, fd, fr, f, nm, periodic, tol, exact_tol, offset, sign,
                          qmin, qmax, gw_f, res_f, pass_m, in_m, err_m, q_m, scr)
            done[f] = True
            if lazy:
                bound = min(bound, best + LAZY_MARGIN)
        nr, best = _kept(fb, fd, done, nf, nm, gw_f, res_f, pass_m, in_m, err_m, q_m, out)
        if p >= nf or lb[order[p]] > best + LAZY_MARGIN:
            break
        bound = best + LAZY_MARGIN
    rg, rb, rq, rin, rd, rres, rerr = out
    return nr, rg, rb, rq, rin, rd, rres, rerr[:, 0], rerr[:, 1], rerr[:, 2]


@njit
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
           gw_f, res_f, pass_m, in_m, err_m, q_m, scr):
    """Refine bracket f (unless it is a root already), then check each branch it stands for
    (robot.fault.gamma.roots_on_grid's tests: residual, joints inside the limits, FK): into the
    ``_m`` arrays (``scr``: scratch); returns the least |γ| of its roots that pass inside the limits
    (inf if none)."""
    if fd[f]:
        gam, res = fg[f, 0], fr[f]
    else:
        gam, res = refine_root(K, A, axis, fb[f], j, th, fg[f, 0], fg[f, 1], fg[f, 2], fg[f, 3], tol)
        res = abs(res)
    gw = wrap_pi(gam) if periodic else gam
    gw_f[f], res_f[f] = gw, res
    best = np.inf
    if not res <= 1e3 * tol:
        return best
    q, qc, qfit, neq, scratch, Tg = scr
    _t_gamma(T, axis, gw, Tg)
    for m in range(nm):
        bb = fb[f] + m
        inside = _joints_of(K, A, axis, bb, gw, j, angle, offset, sign, qmin, qmax, qc, q, qfit, neq)
        dp, dr = fk_error(K, qc[0], Tg, scratch)
        if not (dp <= exact_tol and dr <= exact_tol):
            continue
        pass_m[f, m], in_m[f, m] = True, inside
        err_m[f, m, 0], err_m[f, m, 1] = dp, dr
        err_m[f, m, 2] = locked_manipulability(K, q[0], j)
        q_m[f, m, :] = q[0, :]
        if inside and abs(gw) < best:
            best = abs(gw)
    return best


@njit
def _kept(fb, fd, done, nf, nm, gw_f, res_f, pass_m, in_m, err_m, q_m, out):
    """The checked roots in the order found, each once, into ``out``: (count, least |γ| inside)."""
    rg, rb, rq, rin, rd, rres, rerr = out
    seen_b = np.empty(2 * nf, np.int64)
    seen_g = np.empty(2 * nf)
    ns = nr = 0
    best = np.inf
    for f in range(nf):
        if not done[f]:
            continue
        for m in range(nm):
            bb, gw = fb[f] + m, gw_f[f]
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
            rg[nr], rb[nr], rin[nr], rd[nr], rres[nr] = gw, bb, in_m[f, m], fd[f], res_f[f]
            rq[nr, :] = q_m[f, m, :]
            rerr[nr, :] = err_m[f, m, :]
            nr += 1
            if in_m[f, m] and abs(gw) < best:
                best = abs(gw)
    return nr, best


@njit
def solve_cell(K, A, T, axis, j, th, angle, g, qj, ok, periodic, paired, tol, exact_tol, offset, sign, qmin, qmax, lazy):
    """One θ of one target from the locked joint's sweep ``qj, ok (G, 8)``, every branch scanned:
    ``(flat, ...)`` and :func:`cell_roots`' tuple; ``flat`` (a continuum, or more brackets or pieces
    than kept) says the Python path must answer."""
    pc = (branch_ends(K, A, axis, j, g, qj, ok, periodic, paired),
          (np.zeros(1, np.int64), np.zeros(1, np.bool_), np.empty((1, 4)), leaf_cache(0)), node_cache(g.shape[0]))
    fg, fb, fd, fr, d, lists = new_found(g.shape[0])
    nf = 0
    for b in range(0, 8, 2 if paired else 1):
        nf = branch_found(K, A, axis, b, j, th, g, qj, ok, pc, periodic, tol, d, lists, fg, fb, fd, fr, nf)
        if nf < 0 or nf > MAX_FOUND:
            return (True,) + cell_roots(K, A, T, axis, j, th, angle, fg, fb, fd, fr, 0, periodic, paired, tol,
                                        exact_tol, offset, sign, qmin, qmax, lazy)
    return (False,) + cell_roots(K, A, T, axis, j, th, angle, fg, fb, fd, fr, nf, periodic, paired, tol, exact_tol,
                                 offset, sign, qmin, qmax, lazy)
