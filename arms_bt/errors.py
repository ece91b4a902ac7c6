"""The exception tree of arms-bt.

Every error that arms-bt raises on purpose derives from :class:`ArmsBtError`.
The command line maps :class:`InputError` to exit status 2 (the user's input
is wrong), :class:`TaskFailed` to exit status 1 (the input is fine but the
task could not be done), :class:`OutputFailed` to 4 (an output could not be
written at the end), :class:`OutputBusy` to 5 (another run is writing the same
outputs) and anything else to an internal error (3).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["ArmsBtError", "InputError", "InternalError", "OutputBusy", "OutputFailed", "TaskFailed", "Unsupported"]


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


class OutputBusy(ArmsBtError):
    """Another arms-bt run holds the lock on an output of this command: exit status 5, nothing touched."""


class OutputFailed(ArmsBtError):
    """An output (report, recording, picture) could not be written at the end: exit status 4.

    Printed after the task's outcome, which it does not hide.
    """


class InternalError(ArmsBtError):
    """A bug in arms-bt: something that its own checks should have prevented."""


class Unsupported(ArmsBtError):
    """A valid request arms-bt cannot carry out yet: a behaviour with no motion, an object with no manipulation set.

    Verification records it as the reason the node fails (so a ``choose`` can fall back to another route);
    at the top it means exit status 1.
    """
