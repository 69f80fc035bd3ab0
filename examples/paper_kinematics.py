"""The paper's arm in a few lines of API: FK against the printed numbers, all IK branches, the
locked-joint IK that the paper's eqs 1–15 get silently wrong (docs/design.md, erratum E6), and the exact
fault-tolerance angles that make the paper's targets reachable.

Run: ``python examples/paper_kinematics.py``
"""

from __future__ import annotations

import numpy as np

from robot import PAPER_BRANCH, Arm
from robot.model import euler_zyx_from_matrix, pose_error

DEG = np.pi / 180


def main() -> None:
    arm = Arm.paper()
    print("FK of the paper's joint vectors (mm, ZYX Euler rad):")
    for q in ([0, 60, 30, 10, -80, 30], [5, 60, 65, 10, -120, 90], [0, 30, 30, 10, -80, 30]):
        T = arm.fk(np.array(q) * DEG)
        print(f"  q = {q!s:28} p = {np.round(T[:3, 3] * 1e3, 4)}  euler = {np.round(euler_zyx_from_matrix(T[:3, :3]), 4)}")

    qf = np.array([5, 60, 65, 10, -120, 90]) * DEG
    T = arm.fk(qf)
    sols = arm.ik(T)
    print(f"\nAll {len(sols)} IK solutions of FK(qf), qf = [5, 60, 65, 10, -120, 90]° (paper's branch marked *):")
    for q, b, sing in zip(sols.q, sols.branch, sols.singular):
        dp, dr = pose_error(arm.fk(q), T)
        mark = "*" if b == PAPER_BRANCH else " "
        print(f"  {mark} {b}  q = {np.round(q / DEG, 4)}°  |FK - T| = {dp:.1e} m, {dr:.1e} rad{'  singular' if sing else ''}")

    target = arm.fk(np.array([5, 60, 35, 10, -120, 90]) * DEG)
    r = arm.lock(2, 59.4 * DEG).ik(target)
    print("\nJoint 2 locked at 59.4°, target FK([5, 60, 35, 10, -120, 90]):")
    print(f"  as given: {r.reason}")
    roots = arm.lock(2, 59.4 * DEG).solve_gamma(target)
    best = next(x for x in roots.roots if x.branch == PAPER_BRANCH)
    print(f"  {len(roots)} exact fault-tolerance angles; on the paper's branch γ = {best.gamma / DEG:.4f}° "
          f"(the paper sampled -1.45°), q = {np.round(best.q / DEG, 4)}°")

    roots = arm.lock(2, 52.0547 * DEG).solve_gamma(T)
    best = next(x for x in roots.roots if x.branch == PAPER_BRANCH)
    print("Joint 2 locked at 52.0547°, target FK(qf) (paper eq. 22: γ = -10°):")
    print(f"  γ = {best.gamma / DEG:.7f}°, q = {np.round(best.q / DEG, 4)}°, "
          f"|FK - T·Rx(γ)| = {best.position_error:.1e} m, {best.orientation_error:.1e} rad")


if __name__ == "__main__":
    main()
