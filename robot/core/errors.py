"""The library's one exception family.

Misuse (bad shapes, NaN, a joint number outside 1..6, a malformed DH table) raises a subclass of
:class:`FtplanError` whose message names the offending argument. Infeasible tasks are *results*
(``success = False``), never exceptions.
"""

from __future__ import annotations


class FtplanError(ValueError):
    """Base class of every error ftplan raises on purpose."""


class InputError(FtplanError):
    """An argument has the wrong shape, type or value. The message names the argument; ``argument``
    (when given) names it for programs, e.g. ``"scale"`` of a mesh."""

    def __init__(self, message: str, argument: str | None = None) -> None:
        super().__init__(message)
        self.argument = argument
