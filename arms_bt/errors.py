"""The exception tree of arms-bt.

Every error that arms-bt raises on purpose derives from :class:`ArmsBtError`.
The command line maps :class:`InputError` to exit status 2 (the user's input
is wrong), :class:`TaskFailed` to exit status 1 (the input is fine but the
task could not be done) and anything else to an internal error.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["ArmsBtError", "InputError", "InternalError", "TaskFailed"]


class ArmsBtError(Exception):
    """The root of every error that arms-bt raises on purpose."""


class InputError(ArmsBtError):
    """Bad input (a task file, a scene, an option): exit status 2.

    ``diagnostics`` holds the located :class:`arms_bt.dsl.Diagnostic` values
    behind the error, when there are any.
    """

    def __init__(self, message: str, *, diagnostics: Sequence[Any] = ()) -> None:
        super().__init__(message)
        self.diagnostics: tuple[Any, ...] = tuple(diagnostics)


class TaskFailed(ArmsBtError):
    """The input was valid but the task could not be verified or executed: exit status 1."""


class InternalError(ArmsBtError):
    """A bug in arms-bt: something that its own checks should have prevented."""
