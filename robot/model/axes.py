"""An arm's joint axes as lines in space, and standard-DH tables built from those lines.

Which closed form an arm gets is a property of its axes (parallel, orthogonal, intersecting, their
offsets), not of how its DH table happens to be written: the same PUMA 560 has tables with every
sign pattern of its twists. :func:`axis_lines` reads the axes of any arm at q = 0;
:func:`dh_from_lines` writes the standard table of those lines with the frame choices a closed form
asks for — each joint's z axis turned the way the form wants (which may reverse the joint: its
``direction`` becomes −1) and each common normal's sense picked so the twists get the form's signs.
The result describes the same arm exactly: FK of both agree to rounding (checked by the caller,
:func:`fk_gap`).

Frames (standard DH): frame i−1 has z along joint i's axis; x_i is the common normal from axis i to
axis i+1, the origin of frame i where it meets axis i+1. Where two axes are parallel the normal is
placed through the previous origin (d = 0); frame 0's origin is where the first normal meets axis 1
(d1 = 0) and x0 = x1 (offset1 = 0); frame 6 is frame 5 turned by θ6 (a6 = α6 = d6 = 0); base and tool
transforms carry the rest.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .dh import DHTable, chain_frames, chain_tool
from .spatial import invert

#: Two axes count as parallel (or orthogonal) when the sine (cosine) of their angle is below this.
ANGLE_TOL = 1e-12
#: A length below this, relative to the arm's size, counts as zero (axes meeting, a normal of length 0).
LENGTH_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class Model:
    """A standard-DH description of an arm: ``T(q) = base · A1(θ1) ⋯ A6(θ6) · tool``,
    θ = direction · q + offset (``dh`` carries both)."""

    dh: DHTable
    base: np.ndarray
    tool: np.ndarray
    #: How far [m and rad, the larger] this model's FK may lie from the arm's own (0: the same arm to
    #: rounding; > 0 when a layout's exact angles and zeros replaced values within rounding of them).
    deviation: float = 0.0


def axis_lines(dh: DHTable, base: np.ndarray, tool: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The joint axes at q = 0 in the world: points ``(6, 3)`` on them, unit directions ``(6, 3)``
    (a positive q turns right-handed about its direction) and the tool pose ``(4, 4)``."""
    F = chain_frames(dh.packed, base, np.zeros((1, 6)))[0]
    points = F[:6, :3, 3].copy()
    dirs = F[:6, :3, 2] * dh.direction[:, None]
    return points, dirs, F[6] @ tool


def _closest(p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closest points of the non-parallel lines (p, u) and (q, v), unit directions."""
    w = p - q
    b, d, e = float(u @ v), float(u @ w), float(v @ w)
    c = np.cross(u, v)
    den = float(c @ c)  # = 1 − b², without its cancellation for nearly parallel lines
    s = (b * e - d) / den
    t = (e - b * d) / den
    return p + s * u, q + t * v


def _normal(o: np.ndarray, z0: np.ndarray, x_prev: np.ndarray | None, p: np.ndarray, z1: np.ndarray, scale: float,
            parallel: bool = False):
    """The common normal from the axis (o, z0) to the axis (p, z1): ``(x, a, d, origin)``; with
    ``parallel`` the axes are taken as parallel (a layout's exact value for a pair within rounding of it)."""
    c = np.cross(z0, z1)
    if not parallel and np.linalg.norm(c) > ANGLE_TOL:
        A, B = _closest(o, z0, p, z1)
        x = c / np.linalg.norm(c)
        return x, float((B - A) @ x), float((A - o) @ z0), B
    w = p - o
    w = w - (w @ z0) * z0
    n = float(np.linalg.norm(w))
    if n > LENGTH_TOL * scale:
        return w / n, n, 0.0, o + w
    if x_prev is None:  # the first two axes coincide: any normal will do
        h = np.eye(3)[int(np.argmin(np.abs(z0)))]
        x_prev = np.cross(z0, h) / np.linalg.norm(np.cross(z0, h))
    return x_prev, 0.0, 0.0, o.copy()


def _frame(x: np.ndarray, z: np.ndarray, o: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, o
    return T


def dh_from_lines(points: np.ndarray, dirs: np.ndarray, tip: np.ndarray, *, flip: Sequence[bool] = (False,) * 6,
                  twist_sign: Sequence[int] = (0,) * 5, parallel: Sequence[bool] = (False,) * 5) -> Model:
    """The standard-DH model of the joint axes ``(points (6, 3), dirs (6, 3))`` with tool pose ``tip``.

    ``flip[i]`` turns joint i+1's z axis against its direction (that joint's ``direction`` = −1);
    ``twist_sign[i]`` (+1, −1, or 0 for any) picks the sense of the common normal x_{i+1} so the
    twist α_{i+1} gets that sign (a_{i+1} changes sign with it); ``parallel[i]`` builds axes i+1 and
    i+2 as parallel (a layout's pair within rounding of parallel: the caller measures the model's gap).
    Nearly parallel axes that are not flagged give a correct but ill-conditioned table (the common
    normal's foot far away): check the model's FK (:func:`fk_gap`).
    """
    scale = 1.0 + float(np.abs(points).sum())
    eps = np.where(np.asarray(flip, bool), -1.0, 1.0)
    z = dirs / np.linalg.norm(dirs, axis=1)[:, None] * eps[:, None]
    xs: list[np.ndarray] = []
    a, alpha, d, off = np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6)
    first_parallel = parallel[0] or np.linalg.norm(np.cross(z[0], z[1])) <= ANGLE_TOL
    o = points[0] - ((points[0] - points[1]) @ z[0]) * z[0] if first_parallel else None
    o = _closest(points[0], z[0], points[1], z[1])[0] if o is None else o
    origins = [o]
    for i in range(1, 6):
        x, ai, di, oi = _normal(origins[-1], z[i - 1], xs[-1] if xs else None, points[i], z[i], scale, bool(parallel[i - 1]))
        al = math.atan2(float(np.cross(z[i - 1], z[i]) @ x), float(z[i - 1] @ z[i]))
        if twist_sign[i - 1] and abs(al) > ANGLE_TOL and math.copysign(1.0, al) != twist_sign[i - 1]:
            x, ai, al = -x, -ai, -al
        xs.append(x)
        a[i - 1], alpha[i - 1], d[i - 1] = ai, al, di
        origins.append(oi)
    xs.insert(0, xs[0])  # x0 = x1: offset 1 is 0
    for i in range(1, 6):
        off[i - 1] = math.atan2(float(np.cross(xs[i - 1], xs[i]) @ z[i - 1]), float(xs[i - 1] @ xs[i]))
    frames = [_frame(xs[i], z[i], origins[i]) for i in range(6)]
    base = frames[0]
    tool = invert(frames[5]) @ tip  # frame 6 at q = 0 is frame 5 (θ6 = offset6 = 0)
    return Model(DHTable(a, alpha, d, off, eps), base, tool)


def fk_gap(m1: Model, m2: Model, *, samples: int = 32, seed: int = 0) -> float:
    """The largest difference of two models' tool poses at random joint vectors: rotation-matrix
    entries, and positions [m]."""
    rng = np.random.default_rng(seed)
    Q = rng.uniform(-math.pi, math.pi, (samples, 6))
    T1 = chain_tool(m1.dh.packed, m1.base, m1.tool, Q)
    T2 = chain_tool(m2.dh.packed, m2.base, m2.tool, Q)
    return float(max(np.abs(T1[:, :3, :3] - T2[:, :3, :3]).max(), np.abs(T1[:, :3, 3] - T2[:, :3, 3]).max()))
