"""The numbers of the γ search that its Python steps (:mod:`.gamma`) and its compiled kernels share."""

from __future__ import annotations

__all__ = ["FLAT_TOL", "GRID", "MAX_STEP", "TIE_GAMMA", "TIE_MANIPULABILITY", "TIE_MANIPULABILITY_ABS"]

#: Grid intervals on which a branch's locked-joint angle moves more than this [rad] are subdivided.
MAX_STEP = 0.25
#: Default grid: intervals over the full turn.
GRID = 720
#: Roots whose |γ| differ by no more than this [rad] tie; so do manipulabilities within this fraction
#: of the larger, or within TIE_MANIPULABILITY_ABS (near a singularity the measure is ~0 on every
#: branch, and what separates two branches there is rounding).
TIE_GAMMA, TIE_MANIPULABILITY, TIE_MANIPULABILITY_ABS = 1e-9, 1e-9, 1e-12
#: A branch whose locked joint stays within this [rad] of θ at 3 or more grid nodes in a row is flat there.
FLAT_TOL = 1e-10
