"""Reading one table of a problem file: typed values, units in the key names, one-line errors.

:class:`Table` wraps a parsed TOML table with its file and key path. Every read records the key as
known; :meth:`Table.finish` then rejects every other key with the closest known one as a
suggestion. A missing required key whose typo is present gets the same suggestion. Section parsers
read their optional keys first and their required keys last, so that every known key is recorded
by the time a required one turns out to be missing. :func:`built` makes a problem dataclass from a
table's values and names its :class:`FieldError` by the file's key (:func:`file_key` does it for
a field of the whole problem).
"""

from __future__ import annotations

import datetime as dt
import difflib
import json
import math
import re
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from robot.core.checks import echo
from robot.core.errors import InputError

from .errors import FieldError, ProblemError

_T = TypeVar("_T")

#: Unit suffixes per quantity kind and their factor to SI.
UNITS: dict[str, dict[str, float]] = {
    "angle": {"deg": math.pi / 180.0, "rad": 1.0},
    "length": {"mm": 1e-3, "m": 1.0},
    "time": {"s": 1.0, "ms": 1e-3},
    "velocity": {"deg_s": math.pi / 180.0, "rad_s": 1.0},
    "acceleration": {"deg_s2": math.pi / 180.0, "rad_s2": 1.0},
    "jerk": {"deg_s3": math.pi / 180.0, "rad_s3": 1.0},
}


#: Every unit suffix of a key (``deg``, ``mm``, ``deg_s`` …).
_UNIT_SUFFIXES = frozenset(u for units in UNITS.values() for u in units)
#: Problem fields whose file keys are named otherwise.
_KEYS = {"clearance.min_clearance": "envelope.min_clearance", "start_q": "start.q", "start_qd": "start.qd"}


def file_key(data: Mapping[str, Any], field: str) -> str:
    """The file's key for a problem field (``clearance.min_clearance`` → ``envelope.min_clearance_mm``,
    ``start.q`` → ``start.q_deg``): the key ``data`` holds, with the unit it was written in."""
    if not field:
        return field
    *sections, family = _KEYS.get(field, field).split(".")
    sec: Any = data
    for part in sections:
        sec = sec.get(part) if isinstance(sec, Mapping) else None
    if isinstance(sec, Mapping):
        given = [k for k in sec if k == family or (k.startswith(family + "_") and k[len(family) + 1:] in _UNIT_SUFFIXES)]
        family = given[0] if given else family
    return ".".join([*sections, family])


class Table:
    """One TOML table being read: remembers which keys were used and knows the file and key path."""

    def __init__(self, data: Any, path: str, src: str, base_dir: Path | None) -> None:
        if not isinstance(data, Mapping):
            raise ProblemError(src, path or "(top level)", f"expected a table, got {typename(data)}")
        self.data, self.path, self.src, self.base_dir = data, path, src, base_dir
        self.known: set[str] = set()

    def key(self, k: str) -> str:
        """The dotted path of key ``k``, quoted as TOML quotes it when it is not a bare key (``""``)."""
        if not re.fullmatch(r"[A-Za-z0-9_-]+(\[[0-9]+\])*", k):
            k = json.dumps(k, ensure_ascii=False)
        return f"{self.path}.{k}" if self.path else k

    def err(self, k: str, what: str) -> ProblemError:
        return ProblemError(self.src, self.key(k), what)

    def missing(self, names: Iterable[str], what: str) -> ProblemError:
        """The error for a missing required key (one of ``names``): a present unknown key that is a
        likely typo of it is named instead ("did you mean …?")."""
        names = list(names)
        unknown = [k for k in self.data if k not in self.known]
        for n in names:
            hint = difflib.get_close_matches(n, unknown, n=1, cutoff=0.7)
            if hint:
                return self.err(hint[0], f"unknown key; did you mean {n!r}? ({n} is required)")
        return self.err(names[0], f"missing ({what})")

    # -- plain values
    def raw(self, k: str, default: Any = None) -> Any:
        self.known.add(k)
        return self.data.get(k, default)

    def string(self, k: str, default: str | None = None, choices: Iterable[str] | None = None,
               required: bool = False, max_len: int = 4096) -> str | None:
        """A string value (one of ``choices`` when given), at most ``max_len`` characters."""
        self.known.add(k)
        choices = None if choices is None else tuple(choices)
        if k not in self.data:
            if required:
                raise self.missing([k], f"expected one of {', '.join(map(repr, choices))}" if choices else "expected a string")
            return default
        v = self.data[k]
        if not isinstance(v, str):
            raise self.err(k, f"expected a string, got {typename(v)} {echo(v)}")
        if len(v) > max_len:
            raise self.err(k, f"a string of {len(v):,} characters (expected at most {max_len:,})")
        if choices is not None and v not in choices:
            hint = difflib.get_close_matches(v, choices, n=1)
            raise self.err(k, f"unknown value {echo(v)}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                           + f" (expected one of {', '.join(map(repr, choices))})")
        return v

    def integer(self, k: str, default: int | None = None, lo: int | None = None, hi: int | None = None,
                required: bool = False) -> int | None:
        self.known.add(k)
        rng = f"{lo}..{hi}" if lo is not None and hi is not None else f">= {lo}" if lo is not None else ""
        if k not in self.data:
            if required:
                raise self.missing([k], f"expected an integer {rng}".rstrip())
            return default
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.err(k, f"expected an integer, got {typename(v)} {echo(v)}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise self.err(k, f"{echo(v)} is out of range (expected {rng})")
        return v

    def number(self, k: str, default: float | None = None, *, positive: bool = False, nonneg: bool = False) -> float | None:
        self.known.add(k)
        if k not in self.data:
            return default
        return number(self.data[k], self, k, positive=positive, nonneg=nonneg)

    def table(self, k: str, required: bool = False) -> "Table | None":
        self.known.add(k)
        if k not in self.data:
            if required:
                raise self.missing([k], "a required table")
            return None
        return Table(self.data[k], self.key(k), self.src, self.base_dir)

    def tables(self, k: str) -> list["Table"]:
        """An array of tables (``[[k]]``), possibly absent."""
        self.known.add(k)
        v = self.data.get(k, [])
        if isinstance(v, Mapping):
            v = [v]
        if not isinstance(v, list):
            raise self.err(k, f"expected an array of tables ([[{self.key(k)}]]), got {typename(v)}")
        return [Table(x, f"{self.key(k)}[{i}]", self.src, self.base_dir) for i, x in enumerate(v)]

    # -- quantities with units in the key name
    def quantity(self, family: str, kind: str, default: Any = None, *, shape: tuple[int, ...] | None = (),
                 required: bool = False, positive: bool = False, nonneg: bool = False, broadcast: int | None = None) -> Any:
        """The value of ``family_<unit>`` in SI. ``shape`` () for a scalar, (n,) for a list (a scalar
        broadcasts to ``broadcast`` entries if given), (n, m) for a matrix."""
        units = UNITS[kind]
        names = [f"{family}_{u}" for u in units]
        self.known.update(names)
        given = [n for n in names if n in self.data]
        if len(given) > 1:
            raise self.err(given[1], f"given together with {given[0]} (expected one unit)")
        if not given:
            wrong = [k for k in self.data if k.startswith(family + "_") and k not in names and k not in self.known]
            if wrong:
                raise self.err(wrong[0], f"unknown unit for {family} ({article(kind)} {kind}: expected {' or '.join(names)})")
            if family in self.data:
                raise self.err(family, f"the key needs its unit ({article(kind)} {kind}: expected {' or '.join(names)})")
            if required:
                raise self.missing(names, f"expected {' or '.join(names)}")
            return default
        k = given[0]
        factor = units[k[len(family) + 1:]]
        v = self.data[k]
        if broadcast is not None and not isinstance(v, list):
            return np.full(broadcast, number(v, self, k, positive=positive, nonneg=nonneg) * factor)
        arr = array(v, self, k, shape, positive=positive, nonneg=nonneg)
        return arr * factor if arr.ndim else float(arr) * factor

    def given(self, family: str, kind: str, fallback: str | None = None) -> str:
        """The key the file used for a quantity (``gamma_deg`` or ``gamma_rad``), for messages."""
        for u in UNITS[kind]:
            if f"{family}_{u}" in self.data:
                return f"{family}_{u}"
        return fallback or f"{family}_{next(iter(UNITS[kind]))}"

    def written(self, family: str) -> str:
        """The key the file wrote for ``family`` (``period_ms``, or ``waypoints`` for a key without a
        unit), else the one it would be (its first unit's), for messages."""
        if family in self.data:
            return family
        names = self.names(family)
        return next((n for n in names if n in self.data), names[0])

    def names(self, family: str) -> list[str]:
        """The keys that may state ``family``: one per unit of its kind, or the family itself."""
        for units in UNITS.values():
            names = [f"{family}_{u}" for u in units]
            if any(n in self.known or n in self.data for n in names):
                return names
        return [family]

    def finish(self, extra_known: Iterable[str] = ()) -> None:
        """Unknown keys are errors, with the closest known key as a suggestion."""
        known = self.known | set(extra_known)
        for k in self.data:
            if k not in known:
                hint = difflib.get_close_matches(k, sorted(known), n=1, cutoff=0.6)
                raise self.err(k, "unknown key" + (f"; did you mean {hint[0]!r}?" if hint else "")
                               + f" (expected one of {', '.join(sorted(known))})")


def article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


def typename(v: Any) -> str:
    kinds = {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "an array", dict: "a table",
             dt.datetime: "a date-time", dt.date: "a date", dt.time: "a time"}
    return kinds.get(type(v), type(v).__name__)


def number(v: Any, t: Table, k: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise t.err(k, f"expected a number, got {typename(v)} {echo(v)}")
    try:
        x = float(v)
    except OverflowError:  # an integer beyond any float
        raise t.err(k, f"{echo(v)} is too large to be a number") from None
    if not math.isfinite(x):
        raise t.err(k, f"expected a finite number, got {x}")
    if positive and x <= 0:
        raise t.err(k, f"expected a positive number, got {echo(v)}")
    if nonneg and x < 0:
        raise t.err(k, f"expected a number >= 0, got {echo(v)}")
    return x


def array(v: Any, t: Table, k: str, shape: tuple[int, ...] | None, *, positive: bool = False, nonneg: bool = False) -> np.ndarray:
    """A nested list of numbers of ``shape`` (None: any 1-D length) as float64."""
    if shape == ():
        return np.asarray(number(v, t, k, positive=positive, nonneg=nonneg))

    def walk(x: Any, idx: str) -> Any:
        if isinstance(x, list):
            return [walk(y, f"{idx}[{i}]") for i, y in enumerate(x)]
        return number(x, t, f"{k}{idx}", positive=positive, nonneg=nonneg)

    if not isinstance(v, list):
        want = "a list" if shape is None or len(shape) == 1 else "a nested list"
        raise t.err(k, f"expected {want} of {'' if shape is None else 'x'.join(map(str, shape)) + ' '}numbers, "
                       f"got {typename(v)} {echo(v)}")
    if shape is not None and len(v) != shape[0]:  # before walking: a huge list is refused at once
        raise t.err(k, f"expected {'x'.join(map(str, shape))} numbers, got {len(v)} entries")
    vals = walk(v, "")
    try:
        arr = np.asarray(vals, dtype=np.float64)
    except ValueError:
        raise t.err(k, "rows have different lengths") from None
    if shape is not None and arr.shape != shape:
        raise t.err(k, f"expected {'x'.join(map(str, shape))} numbers, got shape {'x'.join(map(str, arr.shape)) or 'scalar'}")
    if shape is None and arr.ndim != 1:
        raise t.err(k, f"expected a flat list of numbers, got shape {arr.shape}")
    return arr


def _named(t: Table, exc: FieldError, aliases: Mapping[str, str] | None = None) -> ProblemError:
    """A dataclass's :class:`FieldError` as the file's error: the field (``planner.period``,
    within the dataclass read from table ``t``) named by the key the file wrote (``period_ms``),
    ``aliases`` mapping fields to keys named differently (``gamma_range`` → ``gamma``)."""
    rest = exc.field.split(".", 1)[1] if "." in exc.field else exc.field
    rest = (aliases or {}).get(rest, rest)
    head, _, family = rest.rpartition(".")
    sub = t
    for part in head.split(".") if head else ():
        sub = Table(sub.data.get(part, {}), sub.key(part), sub.src, sub.base_dir)
    if exc.missing:
        return sub.missing(sub.names(family), exc.what)
    return sub.err(sub.written(family), exc.what)


def built(t: Table, make: Callable[[], _T], aliases: Mapping[str, str] | None = None) -> _T:
    """``make()`` (a dataclass of the problem, from table ``t``'s values), its errors named by the file's keys."""
    try:
        return make()
    except FieldError as exc:
        raise _named(t, exc, aliases) from None
    except InputError as exc:  # a robot-level check of one value (its type or sign): the table's reading rules it out
        raise ProblemError(t.src, "", str(exc)) from None
