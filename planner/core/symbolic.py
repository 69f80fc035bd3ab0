"""The arm's kinematics as casadi SX expressions, for the NLPs of :mod:`planner.grasp` and
:mod:`planner.trajopt` (the same standard-DH chain as :mod:`robot.dh`, written symbolically)."""

from __future__ import annotations

import math
from typing import Any

import casadi as ca

from robot import Kinematics


def rot_sx(axis: int, a: Any) -> Any:
    """Homogeneous rotation about tool axis ``axis`` (0, 1, 2) by the SX angle ``a``: (4, 4) SX."""
    c, s = ca.cos(a), ca.sin(a)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = ca.SX.eye(4)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def dh_sx(a: float, alpha: float, d: float, th: Any) -> Any:
    """The standard-DH link transform Rz(θ)·Tz(d)·Tx(a)·Rx(α) for an SX angle θ: (4, 4) SX."""
    ct, st, ca_, sa = ca.cos(th), ca.sin(th), math.cos(alpha), math.sin(alpha)
    return ca.vertcat(
        ca.horzcat(ct, -st * ca_, st * sa, a * ct),
        ca.horzcat(st, ct * ca_, -ct * sa, a * st),
        ca.horzcat(0, sa, ca_, d),
        ca.horzcat(0, 0, 0, 1),
    )


def fk_frames_sx(arm: Kinematics, q: Any) -> list[Any]:
    """Symbolic world frames 0..6 of ``arm`` for SX joints ``q (6,)``; the tool is ``frames[6]·tool``."""
    F = [ca.SX(arm.base)]
    for i, (a, alpha, d, off, sign) in enumerate(arm.dh.packed.tolist()):
        F.append(F[-1] @ dh_sx(a, alpha, d, sign * q[i] + off))
    return F
