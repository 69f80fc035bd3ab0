"""The problem's two errors: :class:`FieldError`, raised by the dataclasses (it names the field as
the code spells it), and :class:`ProblemError`, what a user of a problem sees (the file or
``<code>``, the key, what is wrong); the loader maps the one to the other, naming the file's key
with its unit (``planner.period`` → ``planner.period_ms``)."""

from __future__ import annotations

from robot.core.errors import InputError


class ProblemError(InputError):
    """A problem file or problem dict is malformed. ``source`` (the file or ``<dict>``), ``key``
    (dotted path) and ``what`` are kept apart for programs; ``str()`` is the one-line message."""

    def __init__(self, source: str, key: str, what: str) -> None:
        self.source, self.key, self.what = source, key, what
        super().__init__(f"{source}: {key}: {what}" if key else f"{source}: {what}")


class FieldError(InputError):
    """A dataclass of the problem breaks one of its rules: ``field`` (the dotted attribute path,
    e.g. ``planner.period``), ``what`` (what is wrong, in words that hold for any unit the value
    was written in), ``missing`` when the rule is that the field must be given. ``str()`` is
    ``"field: what"``."""

    def __init__(self, field: str, what: str, *, missing: bool = False) -> None:
        self.field, self.what, self.missing = field, what, missing
        super().__init__(f"{field}: {what}")
