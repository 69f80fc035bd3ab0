"""How lengths read, in the terminal and on the plots alike: the unit that keeps the digits few;
and how a pair of bodies' closeness reads in messages."""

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


def closeness(d: float, need: float) -> str:
    """A pair's signed distance ``d`` [m] against the clearance ``need`` [m]: "penetrate by 12.00 mm"
    or "come within 9.99 mm" (more decimals where 2 would print the two alike)."""
    if d < 0:
        return f"penetrate by {-d * 1e3:.2f} mm"
    n = 2
    while n < 6 and round(d * 1e3, n) == round(need * 1e3, n):
        n += 1
    return f"come within {d * 1e3:.{n}f} mm"


def self_hint(pair: str) -> str:
    """For a pair "a ↔ b" of the arm's own bodies: how to allow it if they cannot really touch; "" else."""
    sides = pair.split(" ↔ ")
    if len(sides) != 2 or any(x.startswith(("obstacle:", "target")) for x in sides):
        return ""
    return (f"; a self-collision: if {sides[0]} and {sides[1]} cannot touch (a mesh's convex hull is larger than the "
            f"mesh), allow the pair: [robot.geometry] allowed = [[\"{sides[0]}\", \"{sides[1]}\"]]")
