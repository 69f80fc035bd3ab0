"""The paper's arm family, decided from a standard DH table, and the packed constants the compiled
IK kernels read (numpy only: deciding the family compiles nothing).

The family is the paper's joint layout in standard DH with any lengths and signs:

    alpha = (−90°, 0, +90°, −90°, +90°, any),  a4 = a5 = d5 = 0,  a2 ≠ 0,  a3² + d4² > 0,

with free a1, a2, a3, d1, d2 + d3 (shoulder offset ``doff``), d4 and d6; a6 and alpha6 form a
constant flange-to-tool transform (see :mod:`robot.ik_closed` for the solution).
"""

from __future__ import annotations

import math

import numpy as np

from .dh import DHTable

PI = math.pi
TWO_PI = 2.0 * math.pi

# Layout of the parameter vector P passed to the kernels.
A1, A2, A3, D1, DOFF, D4, D6, L3SQ, SCALE = range(9)
#: Number of floats in a packed constant vector K (see :func:`pack_constants`).
K_SIZE = 9 + 16 + 16 + 6 + 6 + 6 + 24 + 16 + 16

def family_params(dh: DHTable, tol: float = 1e-12) -> np.ndarray | None:
    """Kernel parameter vector ``P (9,)`` of a standard table, or ``None`` if not of the family."""
    fam = np.array([-0.5 * PI, 0.0, 0.5 * PI, -0.5 * PI, 0.5 * PI])
    da = np.mod(dh.alpha[:5] - fam + PI, TWO_PI) - PI
    if np.any(np.abs(da) > tol) or abs(dh.a[3]) > tol or abs(dh.a[4]) > tol or abs(dh.d[4]) > tol:
        return None
    if abs(dh.a[1]) <= tol or math.hypot(dh.a[2], dh.d[3]) <= tol:
        return None
    a1, a2, a3, d1, doff, d4, d6 = dh.a[0], dh.a[1], dh.a[2], dh.d[0], dh.d[1] + dh.d[2], dh.d[3], dh.d[5]
    scale = abs(a1) + abs(a2) + abs(a3) + abs(d1) + abs(doff) + abs(d4) + abs(d6)
    P = np.array([a1, a2, a3, d1, doff, d4, d6, a3 * a3 + d4 * d4, scale], dtype=np.float64)
    P.setflags(write=False)
    return P


def pack_constants(P, base_inv, tool_inv, offset, q_min, q_max, dh_packed, base, tool) -> np.ndarray:
    """One read-only vector K (:data:`K_SIZE`) of everything the kernels need about an arm: the
    family parameters (``P``, zeros when ``None``), the frames the IK works in, the limits, and the
    DH table with base and tool for the independent FK check."""
    P = np.zeros(9) if P is None else P
    parts = [P, base_inv.ravel(), tool_inv.ravel(), offset, q_min, q_max, dh_packed.ravel(), base.ravel(), tool.ravel()]
    K = np.concatenate(parts).astype(np.float64)
    K.setflags(write=False)
    return K
