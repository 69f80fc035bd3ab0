"""casadi solvers built once and reused, in an object the caller owns (no module-level state)."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any


class SolverCache:
    """Built solvers by key: the grasp NLP per (arm, joint, axis, clearance surrogate) and the
    trajectory optimization per (arm, joint, axis, waypoint count, …). Building one costs 20–30 ms.

    :func:`planner.pipeline.plan` makes a fresh cache for each call unless given one; a mission
    loop planning many problems for the same arm passes one cache to every call and drops it when
    done. Keys hold the arm and geometry objects themselves (compared by identity), so a cache
    keeps them alive until it is dropped or :meth:`clear`-ed; at most ``max_entries`` solvers are
    kept (least recently used first out)."""

    def __init__(self, max_entries: int = 32) -> None:
        self.max_entries = int(max_entries)
        self._store: OrderedDict[Hashable, Any] = OrderedDict()
        self.hits = 0

    def get(self, key: Hashable, build: Callable[[], Any]) -> tuple[Any, bool]:
        """``(solver, built_now)``: the solver stored under ``key``, else ``build()``'s, stored."""
        if key in self._store:
            self._store.move_to_end(key)
            self.hits += 1
            return self._store[key], False
        value = build()
        self._store[key] = value
        while len(self._store) > self.max_entries:
            self._store.popitem(last=False)
        return value, True

    def clear(self) -> None:
        """Drop every solver (and the references to the arms and geometry they were built for)."""
        self._store.clear()

    def __len__(self) -> int:
        return len(self._store)
