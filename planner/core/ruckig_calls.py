"""Calling Ruckig (community edition) with every failure as a value, for the nominal motion, the
stop and the timing's schemes. Never uses ``intermediate_positions`` (it calls a remote server)."""

from __future__ import annotations

from typing import Any

from ruckig import RuckigError


def ruckig_calculate(otg: Any, inp: Any, traj: Any) -> Any:
    """``otg.calculate(inp, traj)`` with every failure as a value: Ruckig raises ``RuckigError`` on
    bad input, and its Python ``Result`` enum cannot name some error codes (e.g. -101, a trajectory
    duration beyond its numerical range, as with a velocity limit of 1e-9), which surfaces as
    ``ValueError``. Returns a ``ruckig.Result`` or a string saying what went wrong."""
    try:
        return otg.calculate(inp, traj)
    except RuckigError as exc:
        return f"Ruckig rejected the input: {exc}"
    except ValueError as exc:
        return f"Ruckig error code {str(exc).split(' is not')[0]} (e.g. a duration beyond its numerical range)"
