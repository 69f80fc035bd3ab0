""":meth:`ArmScene.valid` and :meth:`ArmScene.clearance` compiled for the common case: the pairs
placed and measured on packed arrays, without a Python object per pair.

The same operations in the same order as the exact path of :mod:`.clearance` (the parts placed as
:func:`.placing._placed_kernel` places them, each only when one of its pairs is measured; the
cores' GJK :func:`.pair._gjk_nb` warm-started along the same centre difference; spheres and
capsules by the same closed form), so the same numbers bit for bit and the same answers. What the
compiled path cannot decide it leaves to the exact one: a pair whose GJK bounds do not meet within
the tolerance (FCL and the depth search follow there), cores that touch (a penetration depth is
needed), a configuration that is not finite, a negative margin. One step is not the exact path's:
:func:`_valid_kernel` first bounds the pairs from frames summed plainly (:func:`_frames_plain`, no
BLAS call), and a configuration whose every such bound clears the margin by :data:`PLAIN_SLACK`
(far beyond the two frames' rounding) is valid at once: the exact path would measure no pair there.

A scene's packed arrays (:func:`pack`, two buffers: a compiled call costs per argument) are the
placing's (DH table, part frames and poses, bounding segments, pairs) and the parts' core kinds
(:data:`.pair._K_BOX` …), support parameters, hull vertices (all hulls' rows one after the other,
``voff`` their offsets), radii, half lengths, the hulls' vertex means (a hull's centre is its
pose's origin plus the rotated mean) and the world parts' poses.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from robot.core.jit import njit

from .pair import _K_HULL, _K_POINT, _K_SEG, Solid, _gjk_nb
from .placing import _frames, _link_into
from .segments import _closest_st

__all__ = ["Packed", "pack", "VALID", "INVALID", "UNSURE", "valid_one", "clearance_many"]

#: :func:`valid_one`'s answers: every pair apart by the margin, one pair closer, not decided here.
INVALID, VALID, UNSURE = 0, 1, 2
#: :func:`_pair`'s kinds of answer: GJK's bounds, the closed form with cores apart, with cores meeting.
_GJK, _ROUND_APART, _ROUND_MEET = 0, 1, 2


class Packed(NamedTuple):
    """A scene's arrays in two buffers (a compiled call costs per argument: OMPL makes thousands):
    ``f`` float64, ``i`` int64, laid out by :func:`pack` and read back by :func:`_unpack`."""

    f: np.ndarray
    i: np.ndarray


#: The header of :attr:`Packed.i`: n_arm, n parts, the DH table's shape (2), world segments, pairs, hull rows.
_HEAD = 7
#: The float arrays, in :attr:`Packed.f`'s order (their offsets follow the header).
_FLOATS = 14


def pack(one: tuple[np.ndarray, ...], solids: list[Solid], n_arm: int) -> Packed:
    """The packed arrays of a scene: ``one`` its arrays for :func:`.placing.placed_one` (DH table,
    base, tool, part frames, part poses, bounding segments of the arm's and the world's, pairs,
    pair radii) and ``solids`` its parts (the arm's ``n_arm`` first, the world's placed)."""
    P, base, tool, frame, T_local, ends_local, ends_world, pi, pj, radii = one
    n = len(solids)
    V = [s.Vc for s in solids]
    voff = np.zeros(n + 1, dtype=np.int64)
    voff[1:] = np.cumsum([len(v) for v in V])
    vmean = np.zeros((n, 3))
    for k, s in enumerate(solids):
        if s.kind == "convex":
            vmean[k] = s.V.mean(axis=0)  # as Solid.centre computes it
    floats = [P, base, tool, T_local, ends_local, ends_world, radii, [s.p for s in solids], np.concatenate(V + [np.zeros((0, 3))]),
              [s.radius for s in solids], [s.half for s in solids], vmean, [s.R for s in solids], [s.t for s in solids]]
    flat = [np.asarray(x, dtype=np.float64).ravel() for x in floats]
    off = np.concatenate([[0], np.cumsum([len(x) for x in flat])])
    head = [n_arm, n, P.shape[0], P.shape[1], len(ends_world), len(pi), int(voff[-1])]
    ints: list[np.ndarray] = [np.array(head + off.tolist(), dtype=np.int64), frame, pi, pj,
                              np.array([s.code for s in solids], dtype=np.int64), voff]
    return Packed(np.ascontiguousarray(np.concatenate(flat)), np.ascontiguousarray(np.concatenate(ints), dtype=np.int64))


@njit
def _unpack(fb, ib):
    """:func:`pack`'s arrays back, as views of the two buffers."""
    n_arm, n, pr, pc, nw, npair, nv = ib[0], ib[1], ib[2], ib[3], ib[4], ib[5], ib[6]
    o = ib[_HEAD:_HEAD + _FLOATS + 1]
    P = fb[o[0]:o[1]].reshape((pr, pc))
    base, tool = fb[o[1]:o[2]].reshape((4, 4)), fb[o[2]:o[3]].reshape((4, 4))
    T_local = fb[o[3]:o[4]].reshape((n_arm, 4, 4))
    ends_local, ends_world = fb[o[4]:o[5]].reshape((n_arm, 2, 3)), fb[o[5]:o[6]].reshape((nw, 2, 3))
    radii, prm, V = fb[o[6]:o[7]], fb[o[7]:o[8]].reshape((n, 3)), fb[o[8]:o[9]].reshape((nv, 3))
    rad, half, vmean = fb[o[9]:o[10]], fb[o[10]:o[11]], fb[o[11]:o[12]].reshape((n, 3))
    Rw, tw = fb[o[12]:o[13]].reshape((n, 3, 3)), fb[o[13]:o[14]].reshape((n, 3))
    k = _HEAD + _FLOATS + 1
    frame, pi, pj = ib[k:k + n_arm], ib[k + n_arm:k + n_arm + npair], ib[k + n_arm + npair:k + n_arm + 2 * npair]
    k += n_arm + 2 * npair
    code, voff = ib[k:k + n], ib[k + n:k + 2 * n + 1]
    return (P, base, tool, frame, T_local, ends_local, ends_world, pi, pj, radii,
            code, prm, V, voff, rad, half, vmean, Rw, tw, n_arm)


@njit
def _pose(k, Tn, n_arm, Rw, tw):
    """Part k's rotation and position (the arm's from ``Tn (n_arm, 4, 4)``, as Solid.place takes them)."""
    if k < n_arm:
        return np.ascontiguousarray(Tn[k, :3, :3]), Tn[k, :3, 3].copy()
    return Rw[k], tw[k]


@njit
def _centre(code, R, t, vmean):
    """Solid.centre: the position, a hull's plus its rotated vertex mean."""
    if code != _K_HULL:
        return t
    return t + np.dot(R, vmean)


@njit
def _ends(R, t, half):
    """A round core's segment ends (a sphere's both its centre), as the closed form takes them."""
    z = np.ascontiguousarray(R[:, 2])
    return t - half * z, t + half * z


@njit
def _pair(i, j, Tn, n_arm, code, prm, V, voff, rad, half, vmean, Rw, tw, tol, max_iter):
    """Pair (i, j) measured as the exact path measures it -> (kind, separated, distance [m], gap [m],
    point on i, point on j): GJK's (the lower bound less the radii, and upper − lower) unless both
    are round (the closed form; its points only when the cores are apart)."""
    Ra, ta = _pose(i, Tn, n_arm, Rw, tw)
    Rb, tb = _pose(j, Tn, n_arm, Rw, tw)
    ra, rb = rad[i], rad[j]
    ka, kb = code[i], code[j]
    if (ka == _K_POINT or ka == _K_SEG) and (kb == _K_POINT or kb == _K_SEG):
        p0, p1 = _ends(Ra, ta, half[i])
        q0, q1 = _ends(Rb, tb, half[j])
        _, s, u = _closest_st(p0, p1, q0, q1)
        cp, cq = p0 + s * (p1 - p0), q0 + u * (q1 - q0)
        dv = cp - cq
        d = math.sqrt(np.dot(dv, dv))
        if d > 0.0:
            nv = (cq - cp) / d
            return _ROUND_APART, True, d - ra - rb, 0.0, cp + ra * nv, cq - rb * nv
        return _ROUND_MEET, True, d - ra - rb, 0.0, cp, cq
    n0 = _centre(kb, Rb, tb, vmean[j]) - _centre(ka, Ra, ta, vmean[i]) + 1e-300
    sep, lo, up, nv, pa, pb = _gjk_nb(ka, Ra, ta, prm[i], V[voff[i]:voff[i + 1]], kb, Rb, tb, prm[j],
                                      V[voff[j]:voff[j + 1]], n0, tol, max_iter)
    return _GJK, sep, lo - (ra + rb), up - lo, pa + ra * nv, pb - rb * nv


@njit
def _ends_bounds(F, frame, ends_local, ends_world, pi, pj, radii, n_arm):
    """The pair bounds ``(P,)`` of frames ``F`` (as :func:`.placing._placed_kernel` computes them) and
    the largest coordinate of a bounding segment [m]."""
    ends = np.empty((n_arm + ends_world.shape[0], 2, 3))
    for k in range(n_arm):
        B = F[frame[k]]
        for e in range(2):
            for i in range(3):
                ends[k, e, i] = (B[i, 0] * ends_local[k, e, 0] + B[i, 1] * ends_local[k, e, 1]
                                 + B[i, 2] * ends_local[k, e, 2]) + B[i, 3]
    ends[n_arm:] = ends_world
    lb = np.empty(pi.shape[0])
    for p in range(pi.shape[0]):
        a, b = ends[pi[p]], ends[pj[p]]
        lb[p] = math.sqrt(_closest_st(a[0], a[1], b[0], b[1])[0]) - radii[p]
    return lb, np.max(np.abs(ends)) if ends.size else 0.0


@njit
def _bounds(P, base, tool, q, frame, ends_local, ends_world, pi, pj, radii, n_arm):
    """The frames of ``q`` and the pair bounds ``(P,)``, as :func:`.placing._placed_kernel` computes them."""
    F = _frames(P, base, tool, q)
    return F, _ends_bounds(F, frame, ends_local, ends_world, pi, pj, radii, n_arm)[0]


@njit
def _frames_plain(P, base, tool, q):
    """:func:`.placing._frames` with the 4 × 4 products summed in plain order instead of by BLAS
    (which fuses multiply-adds): a few times faster, the same frames to rounding."""
    F = np.empty((8, 4, 4))
    F[0] = base
    A = np.empty((4, 4))
    for i in range(7):
        if i < 6:
            _link_into(A, P, i, q)
        else:
            A[:] = tool
        for r in range(4):
            for c in range(4):
                F[i + 1, r, c] = F[i, r, 0] * A[0, c] + F[i, r, 1] * A[1, c] + F[i, r, 2] * A[2, c] + F[i, r, 3] * A[3, c]
    return F


#: How far [m], per metre of the scene's largest coordinate (plus one), :func:`_frames_plain`'s
#: pair bounds may be from :func:`_frames`'s: a bound is within a few rounding errors of the
#: segments' distance (1-Lipschitz in their ends, and |√a − √b| ≤ √|a − b| near zero: ~1e-8 m
#: at an arm's size), so a hundred times that.
PLAIN_SLACK = 1e-6


@njit
def _place(T, placed, F, frame, T_local, i, j, n_arm):
    """Arm parts i and j placed into ``T (n_arm, 4, 4)`` as :func:`.placing._placed_kernel` places
    them, each when first needed (``placed`` marks those done)."""
    for k in (i, j):
        if k < n_arm and not placed[k]:
            T[k] = F[frame[k]].copy() @ T_local[k]
            placed[k] = True


@njit
def _valid_kernel(fb, ib, q, margin, tol, max_iter):
    for e in range(q.shape[0]):
        if not np.isfinite(q[e]):
            return UNSURE
    (P, base, tool, frame, T_local, ends_local, ends_world, pi, pj, radii,
     code, prm, V, voff, rad, half, vmean, Rw, tw, n_arm) = _unpack(fb, ib)
    lb, size = _ends_bounds(_frames_plain(P, base, tool, q), frame, ends_local, ends_world, pi, pj, radii, n_arm)
    if lb.shape[0] == 0 or np.min(lb) >= margin + PLAIN_SLACK * (1.0 + size):
        return VALID  # every exact bound is at least the margin too: the exact path measures no pair
    F, lb = _bounds(P, base, tool, q, frame, ends_local, ends_world, pi, pj, radii, n_arm)
    close = np.flatnonzero(lb < margin)
    if close.shape[0] == 0:
        return VALID
    T = np.empty((n_arm, 4, 4))
    placed = np.zeros(n_arm, dtype=np.bool_)
    for p in close[np.argsort(lb[close], kind="mergesort")]:
        _place(T, placed, F, frame, T_local, pi[p], pj[p], n_arm)
        kind, sep, d, gap, _, _ = _pair(pi[p], pj[p], T, n_arm, code, prm, V, voff, rad, half, vmean, Rw, tw, tol, max_iter)
        if kind != _GJK:
            if d < margin:
                return INVALID
        elif not sep:
            return INVALID
        elif d >= margin:  # a certified lower bound
            continue
        elif gap <= tol:
            return INVALID
        else:
            return UNSURE
    return VALID


def valid_one(k: Packed, q: np.ndarray, margin: float, tol: float, max_iter: int) -> int:
    """:data:`VALID`, :data:`INVALID` or :data:`UNSURE` for ``q (6,)`` [rad] and ``margin`` ≥ 0 [m]."""
    return int(_valid_kernel(k.f, k.i, q, margin, tol, max_iter))


@njit
def _clearance_kernel(fb, ib, Q, tol, max_iter):
    (P, base, tool, frame, T_local, ends_local, ends_world, pi, pj, radii,
     code, prm, V, voff, rad, half, vmean, Rw, tw, n_arm) = _unpack(fb, ib)
    N = Q.shape[0]
    dist = np.full(N, np.inf)
    best = np.full(N, -1, dtype=np.int64)
    pa, pb = np.zeros((N, 3)), np.zeros((N, 3))
    done = np.zeros(N, dtype=np.bool_)
    measured = np.zeros(N, dtype=np.int64)
    T = np.empty((n_arm, 4, 4))
    placed = np.zeros(n_arm, dtype=np.bool_)
    for n in range(N):
        F, lb = _bounds(P, base, tool, Q[n], frame, ends_local, ends_world, pi, pj, radii, n_arm)
        placed[:] = False
        ok = True
        for p in np.argsort(lb, kind="mergesort"):
            if best[n] >= 0 and lb[p] >= dist[n]:
                break
            _place(T, placed, F, frame, T_local, pi[p], pj[p], n_arm)
            kind, sep, d, gap, a, b = _pair(pi[p], pj[p], T, n_arm, code, prm, V, voff, rad, half, vmean, Rw, tw, tol, max_iter)
            measured[n] += 1
            if kind == _ROUND_MEET or kind == _GJK and not (sep and gap <= tol):
                ok = False  # FCL, a depth or a normal of meeting cores: the exact path's
                break
            if best[n] < 0 or d < dist[n]:
                dist[n], best[n], pa[n], pb[n] = d, p, a, b
        if not ok:
            dist[n], best[n] = np.inf, -1
        done[n] = ok
    return dist, best, pa, pb, done, measured


def clearance_many(k: Packed, Q: np.ndarray, tol: float, max_iter: int) -> tuple[np.ndarray, ...]:
    """For finite configurations ``Q (N, 6)`` [rad]: per sample the least distance [m] (+inf with no
    pair), its pair's index (−1 none), the pair's points ``(N, 3)`` each, whether the sample was
    decided here (else the exact path measures it) and the pairs measured."""
    return _clearance_kernel(k.f, k.i, np.ascontiguousarray(Q, dtype=np.float64), tol, max_iter)
