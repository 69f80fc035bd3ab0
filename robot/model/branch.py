"""IK branch labels of the 6R arms ftplan solves in closed form: shoulder, elbow, wrist (each ±1)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Branch order of the 8 solutions: index = 4·i_s + 2·i_e + i_w, +1 before −1.
BRANCH_SIGNS = np.array([(s, e, w) for s in (1, -1) for e in (1, -1) for w in (1, -1)], dtype=np.int8)


class Branch(NamedTuple):
    """IK branch labels, each ±1 (docs/design.md, "IK branches").

    shoulder: +1 is the paper's eq. 3 (wrist centre in front of the shoulder), −1 its eq. 4;
    elbow: the sign of the square root in eq. 16; wrist: the sign of sin θ5.
    The paper always uses ``Branch(-1, +1, -1)`` (:data:`PAPER_BRANCH`).
    """

    shoulder: int
    elbow: int
    wrist: int

    def __str__(self) -> str:
        f = lambda v: "+" if v > 0 else "-"
        return f"S{f(self.shoulder)}E{f(self.elbow)}W{f(self.wrist)}"


def on_branch(branch: Branch | None) -> str:
    """``" on branch S+E-W+"`` for a closed form's IK branch, ``""`` for none (an arm solved by the
    general solver has no branches): the phrase every message puts after a γ or a failure."""
    return "" if branch is None else f" on branch {branch}"


#: The 8 branches in the order of :attr:`IKBatch.q`'s second axis.
BRANCHES: tuple[Branch, ...] = tuple(Branch(*(int(v) for v in row)) for row in BRANCH_SIGNS)
PAPER_BRANCH = Branch(-1, 1, -1)
