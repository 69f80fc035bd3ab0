"""The stages of a planning run and the status of every stage result."""

from __future__ import annotations

from enum import StrEnum


class Stage(StrEnum):
    """Where a planning run is (or stopped): the failure (the seizure and the healthy joints'
    stop), the grasp choice, the path, its timing, the acceptance (independent verification), done."""

    FAILURE = "failure"
    GRASP = "grasp"
    PATH = "path"
    TIMING = "timing"
    ACCEPTANCE = "acceptance"
    DONE = "done"

    def __str__(self) -> str:
        return self.value


class Status(StrEnum):
    """``OK``: the stage (or the run) succeeded; ``INFEASIBLE``: the task cannot be done as stated,
    and the result's ``reason`` says why. Bad input is neither: it raises
    :class:`robot.errors.InputError`."""

    OK = "ok"
    INFEASIBLE = "infeasible"

    def __str__(self) -> str:
        return self.value
