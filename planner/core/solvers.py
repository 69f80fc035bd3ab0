"""casadi solvers built once and reused, in an object the caller owns (no module-level state)."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

import numpy as np


def content_key(*arrays: Any) -> tuple[tuple[tuple[int, ...], bytes], ...]:
    """A hashable key equal exactly when the float arrays are equal bit for bit (shape and values):
    what a solver built from those numbers depends on."""
    out = []
    for a in arrays:
        v = np.ascontiguousarray(np.asarray(a, dtype=float))
        out.append((v.shape, v.tobytes()))
    return tuple(out)


def arm_key(arm: Any) -> tuple[tuple[tuple[int, ...], bytes], ...]:
    """What a symbolic model of ``arm`` is built from: its base, DH table and tool (the joint
    limits enter a solve as bounds). Two arms loaded from the same file share it, so a problem
    loaded again reuses the solvers built for the first."""
    return content_key(arm.base, arm.dh.packed, arm.tool)


class SolverCache:
    """Built solvers by key: the grasp NLP per (arm, joint, axis, clearance surrogate) and the
    trajectory optimization per (arm, joint, axis, waypoint count, …). Building one costs 20 ms
    (no geometry) to 1 s (a clearance surrogate of many points and planes).

    :func:`planner.pipeline.plan` makes a fresh cache for each call unless given one; a mission
    loop planning many problems for the same arm passes one cache to every call and drops it when
    done. Keys hold the numbers a solver was built from (:func:`arm_key`, :func:`content_key` of
    the surrogate's points and planes), never object identities (the planes bounding each shape are
kept too, :meth:`piece`), so a problem loaded again (a new
    :class:`robot.Arm` with the same table, the same scene) finds its solvers, and two problems
    whose arm or scene differ in any number never share one. At most ``max_entries`` solvers are
    kept (least recently used first out)."""

    def __init__(self, max_entries: int = 32, max_pieces: int = 256) -> None:
        self.max_entries, self.max_pieces = int(max_entries), int(max_pieces)
        self._store: OrderedDict[Hashable, Any] = OrderedDict()
        self._pieces: OrderedDict[Hashable, Any] = OrderedDict()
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

    def piece(self, key: Hashable, build: Callable[[], Any]) -> Any:
        """A part a solver is built from (the clearance surrogate's planes of one shape), stored under
        ``key`` apart from the solvers (so many of them never push a solver out), else ``build()``'s."""
        if key in self._pieces:
            self._pieces.move_to_end(key)
            return self._pieces[key]
        value = self._pieces[key] = build()
        while len(self._pieces) > self.max_pieces:
            self._pieces.popitem(last=False)
        return value

    def clear(self) -> None:
        """Drop every solver and piece."""
        self._store.clear()
        self._pieces.clear()

    def __len__(self) -> int:
        return len(self._store)
