"""How a command ends, in one place: exit codes, a run's status and the phase it reached.

The CLI returns an :class:`ExitCode`; the report's ``status`` is the :class:`RunStatus` that agrees with it
(:meth:`RunStatus.of_exit`), and its ``phase`` the :class:`RunPhase` reached; ``arms-bt eval`` counts rows
by the same statuses. Both are string enums, so a report's JSON holds their plain values.
"""

from __future__ import annotations

from enum import IntEnum, StrEnum

__all__ = ["ExitCode", "RunPhase", "RunStatus"]


class ExitCode(IntEnum):
    """The exit status of every ``arms-bt`` command."""

    OK = 0
    FAILED = 1  # the task failed or cannot be verified (fmt --check: a file is not formatted)
    INPUT = 2  # bad input: a task file, a scene, an option
    INTERNAL = 3  # an internal error (one line, no traceback)
    OUTPUT = 4  # an output could not be written at the end (printed after the outcome)
    BUSY = 5  # another run holds the lock on the same outputs
    INTERRUPTED = 130  # SIGINT (128 + 2): the arms hold, the report says interrupted
    TERMINATED = 143  # SIGTERM (128 + 15)


class RunStatus(StrEnum):
    """A verify's or run's outcome, as its report (and an eval row) says it."""

    SUCCESS = "success"
    FAILURE = "failure"
    ERROR = "error"
    INTERRUPTED = "interrupted"

    @classmethod
    def of_exit(cls, code: int) -> RunStatus:
        """The status that agrees with an exit status (0 success, 1 failure, 2 and 3 error, else interrupted)."""
        if code == ExitCode.OK:
            return cls.SUCCESS
        if code == ExitCode.FAILED:
            return cls.FAILURE
        if code in (ExitCode.INPUT, ExitCode.INTERNAL):
            return cls.ERROR
        return cls.INTERRUPTED


class RunPhase(StrEnum):
    """How far a verify or run got: a report written early says where the process was when it stopped."""

    START_UP = "start-up"
    VERIFICATION = "verification"
    EXECUTION = "execution"
    DONE = "done"
