"""How lengths read, in the terminal and on the plots alike: the unit that keeps the digits few."""

from __future__ import annotations


def length_unit(m: float) -> tuple[float, str]:
    """A scale and unit for lengths up to ``m`` [m]: pm, nm, µm or mm."""
    m = abs(m)
    if m < 1e-9:
        return 1e12, "pm"
    if m < 1e-6:
        return 1e9, "nm"
    if m < 1e-3:
        return 1e6, "µm"
    return 1e3, "mm"


def length(m: float) -> str:
    """A length [m] for a person, e.g. ``0.70 pm``, ``4.9 nm``, ``12 mm``."""
    if m == 0:
        return "0 mm"
    scale, unit = length_unit(m)
    return f"{m * scale:.2g} {unit}"
